"""The command line starts light: ``--help`` of every command and ``version`` import
no numerical code, and ``fis eval`` imports only the fuzzy package (module sets, in a
fresh interpreter; the timings are in ``python -m benchmarks cli``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from cli_helpers import COMMANDS

# Run each argument list through the console-script entry point, then print the
# modules loaded.
SCRIPT = """
import json, sys
from fuzzycoupling.cli import main
for args in json.loads(sys.argv[1]):
    sys.argv = ["fuzzycoupling", *args]
    try:
        main()
    except SystemExit as exc:
        if exc.code not in (0, None):
            raise SystemExit(f"{args}: exit {exc.code}") from None
print("\\nMODULES " + json.dumps(sorted(sys.modules)))
"""

HEAVY = ("numpy", "numba", "llvmlite", "scipy", "matplotlib", "dask", "distributed",
         "control", "pandas")
LIBRARY = ("fuzzy", "models", "coupling", "sim", "analysis", "runtime", "experiments",
           "export", "studio")


def _modules(*calls: list[str]) -> set[str]:
    r = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps(list(calls))],
                       capture_output=True, text=True, timeout=300,
                       env={**os.environ, "COLUMNS": "100"})
    assert r.returncode == 0, r.stderr
    return set(json.loads(r.stdout.rpartition("\nMODULES ")[2]))


def _roots(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


def _library(modules: set[str]) -> set[str]:
    return {m.split(".")[1] for m in modules if m.startswith("fuzzycoupling.")
            and m.count(".") >= 1} & set(LIBRARY)


def test_help_of_every_command_and_version_import_no_numerical_code() -> None:
    paths = [list(p) for p, _ in COMMANDS]
    assert len(paths) >= 20
    calls = [[*p, "--help"] for p in paths] + [["version"]]
    mods = _modules(*calls)
    assert "fuzzycoupling.cli.commands" in mods  # the commands were really loaded
    assert not _roots(mods) & set(HEAVY), sorted(_roots(mods) & set(HEAVY))
    ours = {m for m in mods if m.startswith("fuzzycoupling.")}
    assert {m for m in ours if not m.startswith("fuzzycoupling.cli")} == set(), sorted(ours)


def test_version_alone_imports_no_numerical_code() -> None:
    mods = _modules(["version"])
    assert not _roots(mods) & set(HEAVY), sorted(_roots(mods) & set(HEAVY))
    assert not _library(mods), sorted(_library(mods))


def test_fis_eval_loads_only_the_fuzzy_package(tmp_path: Path) -> None:
    from fuzzycoupling.fuzzy import paper_engine, write_fis

    fis = tmp_path / "paper.fis"
    write_fis(paper_engine(0.1), fis)
    points = tmp_path / "p.csv"
    names = [v.name for v in paper_engine(0.1).inputs]
    points.write_text(",".join(names) + "\n0.1,0.2\n-0.3,0.05\n", encoding="utf-8")
    out = tmp_path / "out.csv"
    mods = _modules(["fis", "eval", str(fis), "--points", str(points), "--out", str(out)])
    assert len(out.read_text(encoding="utf-8").splitlines()) == 3
    assert "fuzzycoupling.fuzzy" in mods
    assert _library(mods) == {"fuzzy"}, sorted(_library(mods))
    unneeded = _roots(mods) & {"matplotlib", "dask", "distributed", "control", "pandas"}
    assert not unneeded, sorted(unneeded)

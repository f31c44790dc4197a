"""The README's examples of the fuzzy engine and of simulating the test bed run as
written (in a fresh folder, with the shipped example systems and scenarios)."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
SECTIONS = ("The fuzzy engine", "Simulating the test bed")


def _blocks(section: str, lang: str) -> list[str]:
    text = README.read_text(encoding="utf-8")
    body = text.split(f"\n## {section}\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(rf"```{lang}\n(.*?)```", body, re.S)


@pytest.mark.parametrize("section", SECTIONS)
def test_readme_examples_run_as_written(section: str, tmp_path: Path) -> None:
    cli = f"{shlex.quote(sys.executable)} -c 'from fuzzycoupling.cli import main; main()'"
    for block in _blocks(section, "bash"):
        script = f'set -euo pipefail\nfuzzycoupling() {{ {cli} "$@"; }}\n{block}'
        r = subprocess.run(["bash", "-c", script], cwd=tmp_path, capture_output=True,
                           text=True, timeout=600)
        assert r.returncode == 0, (block, r.stdout, r.stderr)
        assert "Traceback" not in r.stderr
    for block in _blocks(section, "python"):
        exec(compile(block, f"README {section}", "exec"), {})
    if section == "Simulating the test bed":
        assert "calibrated = true" in (tmp_path / "my.toml").read_text(encoding="utf-8")
        assert (tmp_path / "out" / "metrics.json").is_file()
    else:
        assert (tmp_path / "out.csv").read_text(encoding="utf-8").splitlines()[2].startswith(
            "7.0,8.0,20.3413")
        assert (tmp_path / "f.csv").is_file() and (tmp_path / "out.fld").is_file()

"""The package as a user gets it: ``python -m build`` makes an sdist and a wheel that
``twine check`` accepts, the wheel holds every data file of the source package and
nothing else, and installed into a clean venv it runs.

``python -m build`` builds the sdist first and then the wheel *from the sdist*, so a
file missing from the sdist fails here too.  The build runs without isolation, on the
setuptools the lock installed, so it needs no registry.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fuzzycoupling

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "fuzzycoupling"
#: files at the top of the checkout that the sdist must carry
TOP_FILES = ("pyproject.toml", "README.md", "LICENSE", "CHANGELOG.md", "MANIFEST.in")


def _environment() -> dict[str, str]:
    """The environment less anything that would put the checkout's code on the path."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PYTHONNOUSERSITE"] = "1"
    return env


def _run(args: list[str | Path], cwd: Path, timeout: float = 900) -> str:
    done = subprocess.run([str(a) for a in args], cwd=cwd, env=_environment(),
                          capture_output=True, text=True, timeout=timeout, check=False)
    if done.returncode != 0:
        pytest.fail(f"{' '.join(map(str, args))} exited {done.returncode}:\n"
                    f"{done.stdout[-4000:]}\n{done.stderr[-4000:]}")
    return done.stdout


def _data_files() -> set[str]:
    """Every file of the source package that is not Python source or a cache."""
    found = set()
    for path in PACKAGE.rglob("*"):
        rel = path.relative_to(PACKAGE.parent)
        if (path.is_file() and path.suffix not in (".py", ".pyc", ".nbi", ".nbc")
                and "__pycache__" not in rel.parts):
            found.add(rel.as_posix())
    return found


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """sdist and wheel built from a copy of the checkout (the build writes egg-info)."""
    pytest.importorskip("build", reason="the dev extra's `build` is not installed")
    tmp = tmp_path_factory.mktemp("package")
    project = tmp / "project"
    project.mkdir()
    for name in TOP_FILES:
        shutil.copy2(ROOT / name, project / name)
    shutil.copytree(ROOT / "src", project / "src", ignore=shutil.ignore_patterns(
        "__pycache__", "*.egg-info", "*.pyc", "*.nbi", "*.nbc"))
    out = tmp / "dist"
    _run([sys.executable, "-m", "build", "--no-isolation", "--outdir", out, project], tmp)
    return out


def _one(dist: Path, pattern: str) -> Path:
    found = sorted(dist.glob(pattern))
    assert len(found) == 1, f"expected one {pattern} in {dist}, found {found}"
    return found[0]


def test_twine_check_passes(dist: Path) -> None:
    pytest.importorskip("twine", reason="the dev extra's `twine` is not installed")
    wheel, sdist = _one(dist, "*.whl"), _one(dist, "*.tar.gz")
    out = _run([sys.executable, "-m", "twine", "check", "--strict", wheel, sdist], dist)
    assert out.count("PASSED") == 2, out


def test_wheel_holds_the_data_files_and_nothing_else(dist: Path) -> None:
    wheel = _one(dist, "*.whl")
    assert wheel.name.startswith(f"fuzzycoupling-{fuzzycoupling.__version__}-")
    names = set(zipfile.ZipFile(wheel).namelist())
    info = f"fuzzycoupling-{fuzzycoupling.__version__}.dist-info/"
    stray = sorted(n for n in names if not n.startswith(("fuzzycoupling/", info)))
    assert not stray, f"the wheel holds files from outside the package: {stray}"
    missing = sorted(_data_files() - names)
    assert not missing, f"package data missing from the wheel (pyproject package-data?): {missing}"
    assert f"{info}licenses/LICENSE" in names
    sources = {p.relative_to(PACKAGE.parent).as_posix() for p in PACKAGE.rglob("*.py")
               if "__pycache__" not in p.parts}
    assert sources <= names, sorted(sources - names)


def test_installed_wheel_runs_in_a_clean_venv(dist: Path, tmp_path: Path) -> None:
    """The wheel alone in a new venv; the dependencies are this venv's, read through a
    ``.pth`` line (``.pth`` files *inside* that folder are not processed, so the
    checkout's editable install does not come along)."""
    wheel = _one(dist, "*.whl")
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], tmp_path)
    python = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps",
          "--no-index", "--quiet", wheel], tmp_path)
    purelib = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                        tmp_path).strip())
    deps = Path(np.__file__).resolve().parents[1]
    (purelib / "_fuzzycoupling_test_deps.pth").write_text(f"{deps}\n", encoding="utf-8")
    assert deps != Path(sysconfig.get_path("purelib", vars={"base": str(venv)}))

    where = _run([python, "-c", "import fuzzycoupling; print(fuzzycoupling.__file__)"],
                 tmp_path)
    assert Path(where.strip()).is_relative_to(venv), where

    cli = venv / "bin" / "fuzzycoupling"
    assert _run([cli, "version"], tmp_path).strip() == fuzzycoupling.__version__
    listed = _run([cli, "scenarios", "list"], tmp_path)
    for toml in (PACKAGE / "scenarios").glob("*.toml"):
        assert toml.stem in listed, f"shipped scenario {toml.stem} not listed"

    scenario = (PACKAGE / "scenarios" / "paper_exp1_pid.toml").read_text(encoding="utf-8")
    assert "duration = 5.0" in scenario
    short = tmp_path / "short.toml"
    short.write_text(scenario.replace("duration = 5.0", "duration = 0.05"), encoding="utf-8")
    out = tmp_path / "run"
    _run([cli, "run", short, "--out", out], tmp_path)
    rows = (out / "trace.csv").read_text(encoding="utf-8").splitlines()
    assert len(rows) == 1 + 51, f"{len(rows)} rows for 0.05 s at 1 kHz"
    assert (out / "metrics.json").is_file()


def test_the_version_has_one_home() -> None:
    """pyproject.toml reads the version from ``fuzzycoupling.__version__``."""
    from importlib.metadata import version

    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert 'dynamic = ["version"]' in text and "\nversion =" not in text.split("[tool.")[0]
    assert version("fuzzycoupling") == fuzzycoupling.__version__

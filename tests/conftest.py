"""Shared fixtures: where the MATLAB .fis corpus and the fuzzylite examples live."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def fis_testdata_dir() -> Path:
    """``../shared/testdata/fis`` beside the checkout, or ``$FUZZYCOUPLING_FIS_TESTDATA``."""
    env = os.environ.get("FUZZYCOUPLING_FIS_TESTDATA")
    return Path(env) if env else ROOT.parent / "shared" / "testdata" / "fis"


@pytest.fixture(scope="session")
def fis_dir() -> Path:
    d = fis_testdata_dir()
    if not (d / "SOURCES.md").is_file():
        pytest.skip(f"MATLAB .fis corpus not found at {d} (it ships beside the project's "
                    "development checkout, not with the package)")
    return d


def fuzzylite_testdata_dir() -> Path:
    """``../shared/testdata/fuzzylite`` beside the checkout, or
    ``$FUZZYCOUPLING_FUZZYLITE_TESTDATA``."""
    env = os.environ.get("FUZZYCOUPLING_FUZZYLITE_TESTDATA")
    return Path(env) if env else ROOT.parent / "shared" / "testdata" / "fuzzylite"


@pytest.fixture(scope="session")
def fuzzylite_dir() -> Path:
    d = fuzzylite_testdata_dir()
    if not (d / "SOURCES.md").is_file():
        pytest.skip(f"fuzzylite example systems not found at {d} (they ship beside the "
                    "project's development checkout, not with the package)")
    return d

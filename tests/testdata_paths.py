"""Where the shared test data lives: ``../shared/testdata`` beside the checkout, or the
folders the environment names.  A module of its own (not ``conftest``), so that a test
module can import it whichever ``conftest`` is loaded first."""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def fis_testdata_dir() -> Path:
    """``../shared/testdata/fis`` beside the checkout, or ``$FUZZYCOUPLING_FIS_TESTDATA``."""
    env = os.environ.get("FUZZYCOUPLING_FIS_TESTDATA")
    return Path(env) if env else ROOT.parent / "shared" / "testdata" / "fis"


def fuzzylite_testdata_dir() -> Path:
    """``../shared/testdata/fuzzylite`` beside the checkout, or
    ``$FUZZYCOUPLING_FUZZYLITE_TESTDATA``."""
    env = os.environ.get("FUZZYCOUPLING_FUZZYLITE_TESTDATA")
    return Path(env) if env else ROOT.parent / "shared" / "testdata" / "fuzzylite"

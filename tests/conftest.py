"""Shared fixtures: where the MATLAB .fis corpus and the fuzzylite examples live;
seeded random-walk test signals."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from testdata_paths import fis_testdata_dir, fuzzylite_testdata_dir


@pytest.fixture(scope="session")
def fis_dir() -> Path:
    d = fis_testdata_dir()
    if not (d / "SOURCES.md").is_file():
        pytest.skip(f"MATLAB .fis corpus not found at {d} (it ships beside the project's "
                    "development checkout, not with the package)")
    return d


@pytest.fixture(scope="session")
def fuzzylite_dir() -> Path:
    d = fuzzylite_testdata_dir()
    if not (d / "SOURCES.md").is_file():
        pytest.skip(f"fuzzylite example systems not found at {d} (they ship beside the "
                    "project's development checkout, not with the package)")
    return d


Walks = Callable[[int, int], tuple[np.ndarray, np.ndarray]]


@pytest.fixture
def random_walks() -> Walks:
    """``random_walks(seed, n)``: two independent random walks of ``n`` samples (steps
    N(0, 0.01²)), as port signals ``(a, b)`` for a coupling."""
    def walks(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        rng = np.random.default_rng(seed)
        a = np.cumsum(rng.normal(0.0, 0.01, n))
        return a, np.cumsum(rng.normal(0.0, 0.01, n))

    return walks

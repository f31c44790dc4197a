"""Fixtures of the studio's browser tests (helpers in ``studio_helpers``)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from studio_helpers import CHROMIUM_ARGS, Studio, chromium_path, start_studio, stop_studio


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Studio]:
    chromium_path()  # skip before the slow start when no browser can run the tests
    s = start_studio(tmp_path_factory.mktemp("studio"))
    yield s
    if s.proc.poll() is None:
        stop_studio(s)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    path = chromium_path()
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright is not installed (the test extra)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        yield b
        b.close()

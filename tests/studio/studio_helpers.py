"""Helpers of the studio's browser tests: Debian's chromium (headless, through
Playwright), and ``fuzzycoupling studio`` as a real subprocess on a free port.

Readiness is explicit: the server is up when it prints its URL, the page when its
elements exist; nothing waits by sleeping.
"""

from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
START_TIMEOUT = 600.0  # s: a cold start compiles the numba kernels


def artifacts_dir() -> Path:
    """Where screenshots go: ``$FUZZYCOUPLING_ARTIFACTS`` or ``test-artifacts/``."""
    d = Path(os.environ.get("FUZZYCOUPLING_ARTIFACTS", ROOT / "test-artifacts"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def chromium_path() -> str:
    """The system chromium, or a skip that says why there is none."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name) or (f"/usr/bin/{name}" if Path(f"/usr/bin/{name}").exists()
                                      else None)
        if path:
            return path
    reason = ("no system chromium (/usr/bin/chromium): `apt-get install -y chromium` "
              "(.ci/run tries it) could not install it")
    print(f"\nSKIP studio browser tests: {reason}", file=sys.stderr)
    pytest.skip(reason)


@dataclass
class Studio:
    """A running ``fuzzycoupling studio`` subprocess."""

    proc: subprocess.Popen[str]
    url: str
    stderr_path: Path
    lines: list[str] = field(default_factory=list)

    def stderr(self) -> str:
        return self.stderr_path.read_text(encoding="utf-8", errors="replace")


def _read_lines(stream: Any, out: queue.Queue[str | None]) -> None:
    with stream:  # closed at the studio's exit, by the one thread that reads it
        for line in stream:
            out.put(line)
    out.put(None)


def start_studio(tmp: Path, *args: str) -> Studio:
    """Start the studio on a free port and wait for the URL line it prints."""
    err = tmp / "studio.stderr"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    with err.open("w") as err_file:  # the child keeps its own descriptor
        proc = subprocess.Popen([sys.executable, "-m", "fuzzycoupling.cli", "studio", "--port",
                                 "0", "--no-browser", *args], stdout=subprocess.PIPE,
                                stderr=err_file, text=True, env=env, cwd=tmp)
    lines: queue.Queue[str | None] = queue.Queue()
    threading.Thread(target=_read_lines, args=(proc.stdout, lines), daemon=True).start()
    seen: list[str] = []
    while True:
        try:
            line = lines.get(timeout=START_TIMEOUT)
        except queue.Empty:
            proc.kill()
            raise RuntimeError(f"studio printed no URL in {START_TIMEOUT} s") from None
        if line is None:
            raise RuntimeError(f"studio exited {proc.wait()}: {err.read_text()}")
        seen.append(line)
        if "http://" in line:
            url = line.split("http://", 1)[1].split()[0]
            return Studio(proc, f"http://{url}", err, seen)


def stop_studio(studio: Studio) -> int:
    """Ctrl-C, as a user would; the exit code."""
    studio.proc.send_signal(signal.SIGINT)
    try:
        return studio.proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        studio.proc.kill()
        return -9

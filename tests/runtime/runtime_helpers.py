"""Launching the device server and the servo as subprocesses (loopback only, bounded)."""

from __future__ import annotations

import os
import select
import subprocess
import sys
import time
from pathlib import Path

CLI = [sys.executable, "-c", "from fuzzycoupling.cli import main; main()"]

SCENARIO = """\
name = "runtime_test"
[sim]
duration = 3.0
[environment]
type = "step"
amplitude = 1.744
[coupling]
type = "fuzzy"
[safety]
torque_limit = {torque_limit}
ramp_time = {ramp_time}
watchdog_periods = {watchdog}
device_timeout = {device_timeout}
"""


def write_scenario(tmp: Path, *, torque_limit: float = 1.0, ramp_time: float = 0.1,
                   watchdog: int = 10, device_timeout: float = 0.5,
                   extra: str = "") -> Path:
    p = tmp / "scenario.toml"
    p.write_text(SCENARIO.format(torque_limit=torque_limit, ramp_time=ramp_time,
                                 watchdog=watchdog, device_timeout=device_timeout) + extra,
                 encoding="utf-8")
    return p


class Server:
    """``fuzzycoupling device serve`` on a free loopback port."""

    def __init__(self, tmp: Path, *args: str, duration: float = 300.0) -> None:
        self.stats = tmp / "server.json"
        self.proc = subprocess.Popen(
            [*CLI, "device", "serve", *args, "--duration", str(duration),
             "--stats", str(self.stats)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert self.proc.stdout is not None
        r, _, _ = select.select([self.proc.stdout], [], [], 120.0)
        if not r:
            self.proc.kill()
            raise RuntimeError("device server did not start within 120 s")
        line = self.proc.stdout.readline().split()
        if len(line) != 3 or line[0] != "listening":
            self.proc.kill()
            raise RuntimeError(f"unexpected server output {line!r}: "
                               f"{self.proc.stderr.read() if self.proc.stderr else ''}")
        self.address = line[2]

    @property
    def url(self) -> str:
        return f"udp://{self.address}"

    def stop(self) -> str:
        if self.proc.poll() is None:
            self.proc.terminate()
        _, err = self.proc.communicate(timeout=60)
        return err


def wait_running(proc: subprocess.Popen[str], timeout: float = 60.0) -> str:
    """Block until a ``servo`` subprocess prints its readiness line (``running ...``,
    printed just before tick 0); returns it."""
    assert proc.stdout is not None
    r, _, _ = select.select([proc.stdout], [], [], timeout)
    if not r:
        proc.kill()
        raise RuntimeError(f"servo printed nothing within {timeout} s")
    line = proc.stdout.readline()
    if not line.startswith("running "):
        proc.kill()
        raise RuntimeError(f"unexpected servo output {line!r}")
    return line


def wait_handler(pid: int, signum: int, timeout: float = 60.0) -> None:
    """Block until process ``pid`` catches ``signum`` (Linux: the SigCgt mask of
    /proc/PID/status), i.e. its handler is installed."""
    deadline = time.monotonic() + timeout
    bit = 1 << (signum - 1)
    while time.monotonic() < deadline:
        try:
            status = Path(f"/proc/{pid}/status").read_text()
        except FileNotFoundError:
            break
        for line in status.splitlines():
            if line.startswith("SigCgt:") and int(line.split()[1], 16) & bit:
                return
        time.sleep(0.001)  # polling a condition, not ordering events by time
    raise RuntimeError(f"process {pid} installed no handler for signal {signum}")


def servo(scenario: Path, url: str, record: Path, *extra: str,
          popen: bool = False) -> subprocess.Popen[str] | subprocess.CompletedProcess[str]:
    cmd = [*CLI, "servo", str(scenario), "--device", url, "--record", str(record), "--quiet",
           *extra]
    env = {**os.environ, "COLUMNS": "200"}
    if popen:
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, env=env)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180, env=env)

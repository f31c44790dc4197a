"""The exported C coupling in a real C servo loop (``examples/c/servo_udp.c``) against
``fuzzycoupling device serve`` over UDP loopback: experiment 1 (adaptive, calibrated)
for 3 s, compared with ``simulate``/``run`` of the same file by the tolerance rule of
the Python closed-loop test (:func:`test_closed_loop._closed_loop_vs_simulation`)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from runtime_helpers import CLI, Server
from test_closed_loop import _closed_loop_vs_simulation

from fuzzycoupling.export import export_c
from fuzzycoupling.export.c import CFLAGS
from fuzzycoupling.sim import shipped_scenario_text

ROOT = Path(__file__).resolve().parents[2]
SERVO_C = ROOT / "examples" / "c" / "servo_udp.c"


def build_servo(scen: Path, tmp: Path) -> Path:
    """Export ``scen`` and build the C servo loop around it (the README's one line)."""
    cc = shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler (cc) on PATH")
    out = tmp / "fc"
    export_c(scen, out, prefix="fc")
    exe = tmp / "servo_udp"
    res = subprocess.run([cc, *CFLAGS.split(), f"-I{out}", str(SERVO_C), str(out / "fc.c"),
                          "-lm", "-o", str(exe)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    return exe


def test_c_servo_closes_the_loop_like_the_simulation(tmp_path: Path) -> None:
    scen = tmp_path / "exp1.toml"
    scen.write_text(shipped_scenario_text("reproduce_exp1_adaptive")
                    + "\n[safety]\nramp_time = 0.0\nwatchdog_periods = 1000\n"
                    "device_timeout = 2.0\n", encoding="utf-8")
    exe = build_servo(scen, tmp_path)

    def c_client(srv: Server, scen: Path, rec: Path, duration: float,
                 opts: list[str]) -> subprocess.CompletedProcess[str]:
        res = subprocess.run([str(exe), "--device", srv.address, "--scenario", str(scen),
                              "--record", str(rec), "--duration", str(duration),
                              "--name", "reproduce_exp1_adaptive", "--amplitude", "1.744",
                              *opts], capture_output=True, text=True, timeout=30)
        print(res.stderr.strip())
        return res

    duration = 3.0
    r = _closed_loop_vs_simulation(tmp_path, scen, duration, ("--scenario", str(scen)),
                                   client=c_client)
    # the recording reads back through `fuzzycoupling replay`; its IAE against `run`
    rec = Path(r["recording"])
    rep = subprocess.run([*CLI, "replay", str(rec)], capture_output=True, text=True,
                         timeout=120)
    assert rep.returncode == 0, rep.stderr
    iae_replay = json.loads(rec.with_suffix(".metrics.json").read_text())["iae"]
    short = tmp_path / "exp1_3s.toml"
    short.write_text(scen.read_text(encoding="utf-8").replace("duration = 5.0",
                                                              f"duration = {duration}"),
                     encoding="utf-8")
    run = subprocess.run([*CLI, "run", str(short), "--out", str(tmp_path / "run")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    iae_run = json.loads((tmp_path / "run" / "metrics.json").read_text())["iae"]
    print(f"C servo: replay IAE {iae_replay:.6g} vs run {iae_run:.6g} "
          f"(allowed {r['tol'] * duration:.3g})")
    assert abs(iae_replay - iae_run) <= r["tol"] * duration

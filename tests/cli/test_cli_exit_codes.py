"""Exit codes of every command, in-process: 2 for bad input or usage (one ``error:``
line, no traceback), 1 for a failure during a run."""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_helpers import invoke


def _utf16(tmp: Path) -> Path:
    p = tmp / "u16.toml"
    p.write_bytes("[sim]\nduration = 1.0\n".encode("utf-16"))
    return p


def _huge(tmp: Path) -> Path:
    p = tmp / "huge.toml"
    p.write_text("[sim]\nduration = 1e9\n", encoding="utf-8")
    return p


BAD_INPUT = {
    "run utf-16": lambda t: ["run", _utf16(t), "--out", t / "o"],
    "run huge": lambda t: ["run", _huge(t), "--out", t / "o"],
    "run missing": lambda t: ["run", t / "missing.toml", "--out", t / "o"],
    "run period": lambda t: ["run", _write(t, "[sim]\nperiod = 5e-324\n"), "--out", t / "o"],
    "run gear": lambda t: ["run", _write(t, "[device]\ngear_ratio = 1e300\n"), "--out",
                           t / "o"],
    "tune utf-16": lambda t: ["tune", _utf16(t), "--out", t / "t.toml"],
    "sweep utf-16": lambda t: ["sweep", _utf16(t), "--out", t / "o", "--no-progress"],
    "servo utf-16": lambda t: ["servo", _utf16(t), "--device", "sim://", "--quiet"],
    "servo huge": lambda t: ["servo", _huge(t), "--device", "sim://", "--quiet"],
    "device serve utf-16": lambda t: ["device", "serve", "--udp", "0", "--scenario",
                                      _utf16(t)],
    "replay utf-16": lambda t: ["replay", _utf16(t)],
    "fis eval missing": lambda t: ["fis", "eval", t / "missing.fis", "--points",
                                   t / "p.csv", "--out", t / "o.csv"],
    "stability wall": lambda t: ["stability", "wall", "--stiffness", "1", "--damping", "0",
                                 "--period", "-1", "--device-damping", "0.1"],
    "zwidth huge grid": lambda t: ["zwidth", "--out", t / "z", "--n", "100000"],
    "zwidth no grid": lambda t: ["zwidth", "--out", t / "z", "--n", "0"],
    "unknown option": lambda t: ["run", "paper_exp1_pid", "--bogus"],
}


def _write(tmp: Path, text: str) -> Path:
    p = tmp / "s.toml"
    p.write_text(text, encoding="utf-8")
    return p


@pytest.mark.parametrize("case", list(BAD_INPUT))
def test_bad_input_exits_2(case: str, tmp_path: Path) -> None:
    code, text = invoke(*BAD_INPUT[case](tmp_path))
    assert code == 2, text


def test_sweep_failure_during_run_exits_1(tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    import fuzzycoupling.analysis as fa

    def boom(*args: object, **kwargs: object) -> None:
        raise MemoryError("out of memory")

    monkeypatch.setattr(fa, "run_sweep", boom)
    sw = tmp_path / "sw.toml"
    sw.write_text('scenario = "paper_exp1_pid"\n[parameters]\n"coupling.K" = [1.0]\n',
                  encoding="utf-8")
    code, text = invoke("sweep", sw, "--out", tmp_path / "o", "--no-progress")
    assert code == 1, text


def test_zwidth_map_refuses_a_huge_grid_up_front() -> None:
    import numpy as np

    from fuzzycoupling.analysis import zwidth_map, zwidth_scenario

    with pytest.raises(ValueError, match=r"^zwidth_map grid points = '100000 × 100000 = "
                                         r"10000000000': "
                       r"must be at most 1000000, "):
        zwidth_map(zwidth_scenario(), np.ones(100_000), np.ones(100_000))

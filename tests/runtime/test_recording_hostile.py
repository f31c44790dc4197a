"""Hostile recordings: damaged, huge or foreign files end in a RecordingError naming
the file and line (``replay`` exits 2), never a traceback."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from typer.testing import CliRunner

import fuzzycoupling.runtime as rt
from fuzzycoupling.cli import app
from fuzzycoupling.runtime import Recorder, RecordingError, read_recording
from strategies import damaged_bytes

TOML = '[sim]\nduration = 0.05\n[environment]\ntype = "step"\namplitude = 1.0\n'


def _recording_bytes(n: int = 50) -> bytes:
    """A servo recording of ``n`` ticks, as the Recorder writes it."""
    sink = io.StringIO()
    rec = Recorder(None, {"scenario": "x", "rate": 1000.0, "scenario_toml": TOML}, sink=sink)
    for k in range(n):
        rec.push((k, k * 1e-3, k * 1e-3, k, 1e-4, 1, 1.0, 0.5, 0.1, 0.2, 0.2, 0.1, 0.0,
                  0.0, 1.0, 0.0, 0))
    rec.close({"summary": {"ok": True}})
    return sink.getvalue().encode("utf-8")


@pytest.fixture
def good() -> bytes:
    return _recording_bytes()


def _header_end(b: bytes) -> int:
    return b.index(b"tick,")


@pytest.mark.parametrize(("damage", "match"), [
    (lambda b: b.decode().encode("utf-16"), r"line 1: UTF-16"),
    (lambda b: b[:_header_end(b)] + b"\xe9" + b[_header_end(b):], r"line \d+: not UTF-8"),
    (lambda b: b.replace(b"\n1,0.001,", b"\n1,0.001,\xff", 1), r"line \d+: not UTF-8"),
    (lambda b: b.replace(b"\n3,", b"\nx,", 1), r"line \d+: not numbers"),
    (lambda b: b.replace(b"\n3,", b"\n3,1,", 1), r"line \d+: 18 cells, expected 17"),
    (lambda b: b.replace(b"\n3,", b"\n-3,", 1), r"tick = '-3': ticks are whole numbers"),
    (lambda b: b.replace(b"\n3,", b"\n2.5,", 1), r"tick = '2\.5'"),
    (lambda b: b.replace(b"\n3,", b"\nnan,", 1), r"tick = 'nan'"),
    (lambda b: b.replace(b"\n3,", b"\n1,", 1), r"tick = '1'.*increasing"),
    (lambda b: b.replace(b"\n3,", b"\n\"" + b"9" * 200_000 + b"\",", 1), r"not CSV|not numbers"),
    (lambda b: b.replace(b"tick,t,", b"tick,time,", 1), r"not a servo recording"),
    (lambda b: b"", r"no column header"),
])
def test_damaged_recordings(tmp_path: Path, good: bytes, damage: object, match: str) -> None:
    p = tmp_path / "bad.csv"
    p.write_bytes(damage(good))  # type: ignore[operator]
    with pytest.raises(RecordingError, match=match):
        read_recording(p)
    r = CliRunner().invoke(app, ["replay", str(p), "--out", str(tmp_path / "x.png")])
    assert r.exit_code == 2 and isinstance(r.exception, SystemExit)


def test_size_cap_and_missing(tmp_path: Path, good: bytes) -> None:
    p = tmp_path / "r.csv"
    p.write_bytes(good)
    with pytest.raises(RecordingError, match=rf"{len(good)} bytes, more than the 100-byte"):
        read_recording(p, max_bytes=100)
    assert len(read_recording(p, max_bytes=len(good))) == 50
    with pytest.raises(RecordingError, match=r"^no such file: .*nope.csv$"):
        read_recording(tmp_path / "nope.csv")


def test_huge_last_tick_is_refused_by_replay(tmp_path: Path, good: bytes) -> None:
    p = tmp_path / "r.csv"
    p.write_bytes(good.replace(b"\n49,", b"\n1000000000000000,", 1))
    rec = read_recording(p)
    with pytest.raises(RecordingError, match=r"last tick is 1000000000000000.*memory budget"):
        rt.recording_to_trace(rec)


def test_replay_of_good_recording_writes_strict_json(tmp_path: Path, good: bytes) -> None:
    p = tmp_path / "r.csv"
    p.write_bytes(good)
    r = CliRunner().invoke(app, ["replay", str(p), "--out", str(tmp_path / "r.png")])
    assert r.exit_code == 0, r.output
    import json

    json.loads((tmp_path / "r.metrics.json").read_text(encoding="utf-8"),
               parse_constant=lambda c: pytest.fail(f"bare {c}"))


@given(data=damaged_bytes(_recording_bytes(20)))
@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_damaged_recordings_fuzz(tmp_path: Path, data: bytes) -> None:
    p = tmp_path / "fz.csv"
    p.write_bytes(data)
    try:
        rec = read_recording(p)
    except RecordingError as exc:
        assert str(exc)
    else:
        assert all(len(v) == len(rec) for v in rec.columns.values())


def test_an_infinite_tick_is_refused(tmp_path: Path) -> None:
    """Found by the fuzz test: a tick cell of 1e30913 (inf as a float) is refused
    with the recording's error, not an OverflowError."""

    path = tmp_path / "r.csv"
    rec = Recorder(path, {"scenario": "x"})
    for k in range(3):
        rec.push((k, k * 1e-3, k * 1e-3, k, 1e-4, 1, 1.0, 0.5, 0.1, 0.2, 0.2, 0.1, 0.0, 0.0,
                  1.0, 0.0, 0))
    rec.close({})
    lines = path.read_text(encoding="utf-8").splitlines()
    i = next(j for j, ln in enumerate(lines) if ln.startswith("2,"))
    lines[i] = "1e30913" + lines[i][1:]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(RecordingError, match="tick = '1e30913'"):
        read_recording(path)

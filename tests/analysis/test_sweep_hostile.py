"""Hostile sweeps: damaged chunk files are recomputed, never trusted; huge grids and
sample counts are refused before anything is allocated; damaged sweep files end in a
SweepError naming the file and line (exit 2), not a traceback."""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from typer.testing import CliRunner

import fuzzycoupling.analysis as fa
from fuzzycoupling.analysis import SweepError, load_sweep, parse_sweep, read_results, run_sweep
from fuzzycoupling.cli import app
from fuzzycoupling.sim import ScenarioError
from strategies import damaged_bytes

SWEEP = {
    "scenario": "paper_exp2_fuzzy", "method": "grid", "chunk_size": 4,
    "parameters": {"coupling.K": [0.3, 1.0, 3.0], "coupling.dead_zone": [0.0, 0.3, 0.6],
                   "delay.feedback": [0.05, 0.1]},
}  # 18 points in 5 chunks, the last one short (2 rows)


@pytest.fixture(scope="module")
def spec() -> fa.SweepSpec:
    s = parse_sweep(SWEEP)
    return fa.SweepSpec(scenario=s.scenario.with_values(sim__duration=0.2),
                        method=s.method, keys=s.keys, points=s.points,
                        chunk_size=s.chunk_size, criterion=s.criterion)


@pytest.fixture(scope="module")
def reference(spec: fa.SweepSpec, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ref")
    run_sweep(spec, out, scheduler="sync", progress=False, maps=False)
    return out


def _cut_half_row(b: bytes) -> bytes:
    lines = b.split(b"\n")
    return b"\n".join(lines[:3]) + b"\n" + lines[3][:len(lines[3]) // 2]


DAMAGES: dict[str, Callable[[bytes], bytes]] = {
    "emptied": lambda b: b"",
    "header_only": lambda b: b.split(b"\n")[0] + b"\n",
    "short": lambda b: b"\n".join(b.split(b"\n")[:3] + b.split(b"\n")[-2:]),
    "half_written_row": _cut_half_row,
    "no_footer": lambda b: b[:b.rindex(b"#")],
    "value_edited": lambda b: b.replace(b"0.3,", b"0.4,", 1),
    "garbage": lambda b: b"\x00\xff" * 40,
    "utf16": lambda b: b.decode().encode("utf-16"),
}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_damaged_chunk_is_recomputed(spec: fa.SweepSpec, reference: Path, tmp_path: Path,
                                     damage: str) -> None:
    out = tmp_path / "run"
    shutil.copytree(reference, out)
    chunk = out / "chunks" / "chunk_00001.csv"
    chunk.write_bytes(DAMAGES[damage](chunk.read_bytes()))
    seen: list[int] = []
    r = run_sweep(spec, out, scheduler="sync", progress=False, maps=False,
                  on_chunk=seen.append)
    assert seen == [1] and r.recomputed_chunks == 1 and r.resumed_chunks == 4
    assert r.n_points == 18 and len(read_results(r.results)) == 18
    assert r.results.read_bytes() == (reference / "results.csv").read_bytes()


def test_chunk_of_another_position_is_not_trusted(spec: fa.SweepSpec, reference: Path,
                                                  tmp_path: Path) -> None:
    out = tmp_path / "run"
    shutil.copytree(reference, out)
    (out / "chunks" / "chunk_00000.csv").write_bytes(
        (out / "chunks" / "chunk_00002.csv").read_bytes())  # valid file, wrong place
    r = run_sweep(spec, out, scheduler="sync", progress=False, maps=False)
    assert r.recomputed_chunks == 1
    assert r.results.read_bytes() == (reference / "results.csv").read_bytes()


def test_damaged_chunks_fuzz(spec: fa.SweepSpec, reference: Path, tmp_path: Path) -> None:
    """Hypothesis-damaged copies of a good chunk: each is recomputed or (if the damage
    left it byte-identical) reused; results.csv is always the reference."""
    good = (reference / "chunks" / "chunk_00003.csv").read_bytes()
    ref = (reference / "results.csv").read_bytes()
    runs = 0

    @given(data=damaged_bytes(good))
    @settings(max_examples=25, deadline=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    def check(data: bytes) -> None:
        nonlocal runs
        runs += 1
        out = tmp_path / f"run{runs}"
        shutil.copytree(reference, out)
        (out / "chunks" / "chunk_00003.csv").write_bytes(data)
        r = run_sweep(spec, out, scheduler="sync", progress=False, maps=False)
        assert r.recomputed_chunks == (0 if data == good else 1)
        assert r.results.read_bytes() == ref
        shutil.rmtree(out)

    check()


def test_damaged_manifest_is_a_clear_error(spec: fa.SweepSpec, reference: Path,
                                           tmp_path: Path) -> None:
    out = tmp_path / "run"
    shutil.copytree(reference, out)
    (out / "sweep.json").write_bytes(b'{"fingerprint": ')
    with pytest.raises(SweepError, match=r"sweep\.json is damaged"):
        run_sweep(spec, out, scheduler="sync", progress=False, maps=False)


def test_read_results_names_the_line(tmp_path: Path, reference: Path) -> None:
    p = tmp_path / "r.csv"
    p.write_bytes(_cut_half_row((reference / "results.csv").read_bytes()))
    with pytest.raises(SweepError, match=r"r\.csv, line 4: \d+ cells, expected \d+"):
        read_results(p)
    p.write_text("index,stable\n0,maybe\n", encoding="utf-8")
    with pytest.raises(SweepError, match=r"line 2, column 'stable': 'maybe'"):
        read_results(p)


@pytest.mark.parametrize(("changes", "match"), [
    ({"parameters": {"coupling.K": {"start": 0.1, "stop": 1.0, "num": 100_000},
                     "coupling.B": {"start": 0.0, "stop": 1.0, "num": 100_000}}},
     r"^number of sweep points = 10000000000: must be <= 1000000 "),
    ({"parameters": {"coupling.K": {"start": 0.1, "stop": 1.0, "num": 10**12}}},
     r"^\[parameters\] 'coupling\.K' num = 1000000000000: must be <= 1000000, "),
    ({"method": "monte_carlo", "samples": 10**9,
      "parameters": {"coupling.K": {"low": 0.1, "high": 1.0}}}, r"^number of sweep points = "
                                                                r"1000000000: must be <= 1000000 "),
    ({"parameters": {"coupling.K": {"start": "a", "stop": 1.0, "num": 3}}},
     r"^\[parameters\] 'coupling\.K' start = 'a': must be a number$"),
    ({"parameters": {"coupling.K": {"start": -1.7e308, "stop": 1.7e308, "num": 3}}},
     r"^\[parameters\] 'coupling\.K' \(start, stop\) = \(-1\.7e\+308, 1\.7e\+308\): "
     r"must be a finite stop - start \(the spacing overflows\)$"),
    ({"parameters": {"coupling.K": [0.1, float("inf")]}}, r"^\[parameters\] 'coupling\.K' value "
                                                          r"1 = inf: must be finite$"),
    ({"parameters": {"coupling.K": [0.1, True]}}, r"^\[parameters\] 'coupling\.K' value 1 = "
                                                  r"True: must be a number$"),
    ({"method": "monte_carlo", "samples": 4,
      "parameters": {"coupling.K": {"low": -1.7e308, "high": 1.7e308}}},
     r"^\[parameters\] 'coupling\.K' \(low, high\) = \(-1\.7e\+308, 1\.7e\+308\): "
     r"must be a finite range \(high - low overflows\)$"),
    ({"method": "monte_carlo", "samples": 4, "seed": True,
      "parameters": {"coupling.K": {"low": 0.1, "high": 1.0}}}, r"^seed = True: must be an "
                                                                r"integer >= 0$"),
    ({"criterion": 3}, r"^criterion = 3: must be a table \[criterion\]$"),
])
def test_bad_or_huge_sweeps_refused_up_front(changes: dict[str, object], match: str) -> None:
    t0 = time.perf_counter()
    with pytest.raises(SweepError, match=match):
        parse_sweep({**SWEEP, **changes})
    assert time.perf_counter() - t0 < 5.0  # refused before allocating the grid


def test_every_grid_value_is_checked_at_load() -> None:
    with pytest.raises(ScenarioError, match=r"K = -1\.0"):
        parse_sweep({**SWEEP, "parameters": {"coupling.K": [0.5, -1.0]}})


def test_chunk_memory_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FUZZYCOUPLING_MEMORY_BUDGET", str(20 * 1024**2))
    with pytest.raises(SweepError, match=r"^chunk_size = 64: must be smaller: a batch of 18 "
                                         r"runs of \d+ steps needs .* GiB, more than the memory "
                                         r"budget of .* GiB$"):
        parse_sweep({**SWEEP, "chunk_size": 64})
    assert parse_sweep({**SWEEP, "chunk_size": 1}).n_chunks == 18


@pytest.mark.parametrize(("data", "match"), [
    ('scenario = "paper_exp2_fuzzy"\n'.encode("utf-16"), r"line 1: UTF-16"),
    (b'scenario = "caf\xe9"\n', r"line 1: not UTF-8"),
    (b'scenario = "paper_exp2_fuzzy"\n[parameters\n', r"not valid TOML"),
    (b"chunk_size = " + b"9" * 5000, r"not valid TOML"),
    (b"", r"scenario = None"),
])
def test_damaged_sweep_files(tmp_path: Path, data: bytes, match: str) -> None:
    p = tmp_path / "sw.toml"
    p.write_bytes(data)
    with pytest.raises(SweepError, match=match):
        load_sweep(p)
    r = CliRunner().invoke(app, ["sweep", str(p), "--out", str(tmp_path / "o"),
                                 "--no-progress"])
    assert r.exit_code == 2 and isinstance(r.exception, SystemExit)


@given(data=damaged_bytes(b'scenario = "paper_exp2_fuzzy"\nchunk_size = 2\n[parameters]\n'
                          b'"coupling.K" = [0.5, 1.0]\n"coupling.B" = { start = 0.0, '
                          b'stop = 0.2, num = 3 }\n'))
@settings(max_examples=60, deadline=None)
def test_damaged_sweep_files_load_or_refuse(data: bytes, tmp_path_factory:
                                            pytest.TempPathFactory) -> None:
    p = tmp_path_factory.mktemp("sw") / "sw.toml"
    p.write_bytes(data)
    try:
        s = load_sweep(p)
    except (SweepError, ScenarioError) as exc:
        assert str(exc)
    else:
        assert 1 <= len(s.points) <= fa.MAX_POINTS

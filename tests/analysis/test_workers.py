"""Local worker processes (``workers``): every result is byte for byte the one of a
single process (``workers = 1``) and of the in-thread path (``scheduler="sync"``),
sweeps resume with workers, and bad values are refused naming the field."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import fuzzycoupling.analysis as fa
from fuzzycoupling.analysis import (
    WorkerPool,
    check_workers,
    parse_sweep,
    run_sweep,
    tune,
    zwidth_map,
    zwidth_scenario,
)
from fuzzycoupling.cli import app
from fuzzycoupling.sim import load_scenario

SWEEP = {
    "scenario": "paper_exp2_fuzzy", "method": "grid", "chunk_size": 2,
    "parameters": {"coupling.K": [0.3, 1.0, 3.0], "coupling.dead_zone": [0.0, 0.3],
                   "delay.feedback": [0.05, 0.1]},
}


@pytest.fixture(scope="module")
def spec() -> fa.SweepSpec:
    s = parse_sweep(SWEEP)
    return fa.SweepSpec(scenario=s.scenario.with_values(sim__duration=0.5),
                        method=s.method, keys=s.keys, points=s.points,
                        chunk_size=s.chunk_size, criterion=s.criterion)


def _files(out: Path) -> dict[str, bytes]:
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file() and p.suffix in {".csv", ".json"}}


def test_pool_shares_the_work_with_this_process_and_keeps_order() -> None:
    with WorkerPool(3) as pool:
        pids = pool.map(os.getpid, [()] * 6)
        got = pool.map(divmod, [(i, 3) for i in range(7)])
        unordered = dict(pool.unordered(pow, [(i, (i, 2)) for i in range(5)]))
        upids = [p for _, p in pool.unordered(os.getpid, [(i, ()) for i in range(6)])]
    # this process runs its 1/workers share (the first tasks), two processes the rest
    assert pids[:2] == [os.getpid()] * 2 and os.getpid() not in pids[2:]
    assert len(set(pids[2:])) <= 2
    assert upids.count(os.getpid()) == 2
    assert got == [divmod(i, 3) for i in range(7)]
    assert unordered == {i: i * i for i in range(5)}
    with WorkerPool(1) as pool:
        assert set(pool.map(os.getpid, [()] * 3)) == {os.getpid()}
    assert check_workers(np.int64(3)) == 3


def _nested_pids() -> tuple[int, list[int]]:
    with WorkerPool(2) as inner:
        return os.getpid(), inner.map(os.getpid, [()] * 2)


def test_a_pool_inside_a_worker_runs_in_that_worker() -> None:
    with WorkerPool(2) as pool:
        runs = pool.map(_nested_pids, [()] * 4)
    in_workers = [(pid, inner) for pid, inner in runs if pid != os.getpid()]
    assert len(in_workers) == 2  # this process ran the first two itself
    for pid, inner in in_workers:
        assert inner == [pid, pid]


def test_split_covers_every_item_once() -> None:
    for workers in (1, 2, 3, 8):
        pool = WorkerPool(workers)
        for n in (0, 1, 2, 5, 64, 65):
            parts = pool.split(n)
            assert [i for a, b in parts for i in range(a, b)] == list(range(n))
            assert len(parts) == min(workers, n)


def test_zwidth_map_is_byte_identical_on_workers(tmp_path: Path) -> None:
    base = zwidth_scenario(duration=0.5)
    Ks, Bs = np.linspace(10.0, 300.0, 9), np.linspace(0.0, 0.1, 7)
    texts = []
    for tag, kw in (("sync", {"scheduler": "sync"}), ("w1", {"workers": 1}),
                    ("w2", {"workers": 2}), ("w3", {"workers": 3})):
        z = zwidth_map(base, Ks, Bs, chunk_size=10, **kw)  # type: ignore[arg-type]
        z.to_csv(tmp_path / f"{tag}.csv")
        texts.append((tmp_path / f"{tag}.csv").read_bytes())
    # the map has both verdicts, so a mixed-up chunk would show
    assert b",True," in texts[0] and b",False," in texts[0]
    assert texts[1:] == [texts[0]] * 3


def test_sweep_is_byte_identical_on_workers(spec: fa.SweepSpec, tmp_path: Path) -> None:
    ref = run_sweep(spec, tmp_path / "sync", scheduler="sync", progress=False, maps=False)
    assert ref.n_chunks == 6
    want = _files(tmp_path / "sync")
    for workers in (1, 2):
        run_sweep(spec, tmp_path / f"w{workers}", workers=workers, progress=False,
                  maps=False)
        assert _files(tmp_path / f"w{workers}") == want


def test_interrupted_sweep_on_workers_resumes_identically(spec: fa.SweepSpec,
                                                           tmp_path: Path) -> None:
    run_sweep(spec, tmp_path / "ref", workers=1, progress=False, maps=False)
    seen: list[int] = []

    def stop_after_two(i: int) -> None:
        seen.append(i)
        if len(seen) == 2:
            raise KeyboardInterrupt

    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, workers=2, progress=False, maps=False, on_chunk=stop_after_two)
    done = sorted(p.name for p in (out / "chunks").glob("chunk_*.csv"))
    assert done == sorted(f"chunk_{i:05d}.csv" for i in seen)
    (out / "chunks" / done[0]).write_text("edited")  # damaged: recomputed
    r = run_sweep(spec, out, workers=2, progress=False, maps=False)
    assert (r.resumed_chunks, r.recomputed_chunks) == (1, 1)
    assert _files(out) == _files(tmp_path / "ref")


def test_tune_is_identical_on_workers() -> None:
    s = load_scenario("paper_exp1_pid").with_values(sim__duration=0.5)
    results = [tune(s, screen=16, starts=2, max_evaluations=15, workers=w)
               for w in (1, 2)]
    a, b = (repr((r.parameters, r.iae, r.verdict, r.initial_iae, r.zn, r.zn_iae,
                  r.evaluations, r.starts, r.scenario)) for r in results)
    assert a == b
    assert results[0].evaluations > 16 + 2


def test_calibration_is_identical_on_workers() -> None:
    from fuzzycoupling.experiments import identify_plant, tune_fuzzy
    from fuzzycoupling.experiments.calibration import FUZZY_SEARCH

    plants = [json.dumps(identify_plant(workers=w)) for w in (1, 2)]
    assert plants[0] == plants[1]
    search = {**FUZZY_SEARCH, "popsize": 3, "maxiter": 2}
    fuzzy = [json.dumps(tune_fuzzy(0.7, 0.05, 0.0, search=search, workers=w))
             for w in (1, 2)]
    assert fuzzy[0] == fuzzy[1]


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_bad_workers_are_refused_naming_the_field(bad: object) -> None:
    with pytest.raises(ValueError, match=re.escape(f"workers = {bad!r}: must be an integer >= 1")):
        check_workers(bad)
    with pytest.raises(ValueError, match="workers = "):
        zwidth_map(zwidth_scenario(duration=0.1), np.ones(2), np.ones(2),
                   workers=bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="workers = "):
        tune(load_scenario("paper_exp1_pid"), workers=bad)  # type: ignore[arg-type]


def test_workers_beside_a_scheduler_is_refused(spec: fa.SweepSpec, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"^workers = 2: must be None with scheduler = 'sync': "):
        run_sweep(spec, tmp_path / "x", scheduler="sync", workers=2, progress=False)
    assert not (tmp_path / "x").exists()
    with pytest.raises(ValueError, match="^" + re.escape("workers = 2: must be None with "
                                                         "scheduler = 'tcp://127.0.0.1:1': ")):
        zwidth_map(zwidth_scenario(duration=0.1), np.ones(2), np.ones(2),
                   scheduler="tcp://127.0.0.1:1", workers=2)
    assert check_workers(None) == fa.default_workers() >= 1


def test_cli_workers(tmp_path: Path) -> None:
    runner = CliRunner()
    res = runner.invoke(app, ["zwidth", "--out", str(tmp_path / "z"), "--n", "3",
                              "--duration", "0.2", "--workers", "0"])
    assert res.exit_code == 2 and "--workers" in res.output
    res = runner.invoke(app, ["zwidth", "--out", str(tmp_path / "z"), "--n", "3",
                              "--duration", "0.2", "--workers", "2", "--scheduler", "sync"])
    assert res.exit_code == 2 and "give one or the other" in res.output
    for w in ("1", "2"):
        res = runner.invoke(app, ["zwidth", "--out", str(tmp_path / f"z{w}"), "--n", "6",
                                  "--duration", "0.3", "--workers", w])
        assert res.exit_code == 0, res.output
    assert (tmp_path / "z1" / "zwidth.csv").read_bytes() == \
        (tmp_path / "z2" / "zwidth.csv").read_bytes()


def test_spawned_workers_give_the_same_map(monkeypatch: pytest.MonkeyPatch) -> None:
    """The start method of platforms without a safe fork (macOS, Windows)."""
    import fuzzycoupling.analysis.parallel as par

    monkeypatch.setattr(par, "_start_method", lambda: "spawn")
    base = zwidth_scenario(duration=0.3)
    Ks, Bs = np.linspace(10.0, 300.0, 4), np.linspace(0.0, 0.1, 3)
    ref = zwidth_map(base, Ks, Bs, chunk_size=3, workers=1)
    got = zwidth_map(base, Ks, Bs, chunk_size=3, workers=2)
    assert np.array_equal(ref.status, got.status)
    assert ref.growth.tobytes() == got.growth.tobytes()



def _sigterm_is_default() -> tuple[int, bool]:
    import signal

    return os.getpid(), signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_workers_die_on_sigterm_whatever_the_caller_installed() -> None:
    # the pool stops its workers with SIGTERM; a handler inherited by fork (a caller's,
    # or the servo's) would swallow it and, when the stop sentinels were drained, leave
    # the pool's join waiting for ever (seen once in the suite, after a servo test)
    import signal

    old = signal.signal(signal.SIGTERM, lambda *a: None)
    try:
        with WorkerPool(2) as pool:
            runs = pool.map(_sigterm_is_default, [()] * 4)
        in_workers = [ok for pid, ok in runs if pid != os.getpid()]
        assert in_workers == [True, True]  # this process ran (and keeps) its own share
    finally:
        signal.signal(signal.SIGTERM, old)

"""A hostile-input fuzz campaign (not a speed suite): ``python -m benchmarks.fuzz``.

Kinds and default sizes (``--scale`` multiplies them):

* couplings: 1.2 M ticks over every coupling kernel, huge finite values, ints beyond
  a float, NaN/inf; counts non-finite commands and overflows that did not latch;
* packets: 200k random, mutated and forged (CRC-valid, random flags and sequence
  numbers) datagrams, and 1 MB of stream in random chunks; counts accepted packets
  with reserved flags;
* files: damaged and huge scenario, sweep and recording files through their loaders
  (and ``fuzzycoupling run`` in-process for some scenarios); counts clean errors;
* engines: 700k points through the paper's engines and every ``.fis`` of the shared
  corpus that loads (when the corpus sits beside the checkout), exact mode: finite
  hostile batches (huge, out of range) and scalar calls with NaN/inf; counts non-finite
  outputs, outputs outside the output range, refusals of finite inputs, acceptances of
  non-finite ones, and scalar results that differ from the batch's bits;
* fis files: 3000 damaged corpus ``.fis`` files through ``read_system`` and one
  evaluation of each that loads.

Every case is counted as tried / ok / clean error / traceback (an exception of
another type) / hang (over ``--hang`` s, by SIGALRM) / non-finite output.
Seeded: the same command prints the same counts.
"""

from __future__ import annotations

import argparse
import math
import random
import signal
import struct
import tempfile
import time
import zlib
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

HUGE = (1.7976931348623157e308, 1e308, 1e300, 1e200, 5e-324, 2.2250738585072014e-308)


class Hang(Exception):
    """Raised by SIGALRM when one case runs too long."""


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    def on_alarm(signum: int, frame: Any) -> None:
        raise Hang

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def attempt(tally: Counter[str], clean: tuple[type[BaseException], ...],
            fn: Callable[[], Any], hang: float, examples: list[str]) -> Any:
    """Run ``fn`` once, counting ok / clean / traceback / hang."""
    tally["tried"] += 1
    try:
        with deadline(hang):
            out = fn()
    except Hang:
        tally["hangs"] += 1
        return None
    except clean:
        tally["clean errors"] += 1
        return None
    except Exception as exc:
        tally["tracebacks"] += 1
        if len(examples) < 5:
            examples.append(f"{type(exc).__name__}: {str(exc)[:160]}")
        return None
    tally["ok"] += 1
    return out


# --------------------------------------------------------------------------- couplings
def _hostile_value(rng: random.Random) -> float | int:
    r = rng.random()
    if r < 0.35:
        return rng.uniform(-2.0, 2.0)
    if r < 0.65:
        return rng.choice((-1, 1)) * 10.0 ** rng.uniform(200, 308.25)
    if r < 0.8:
        return rng.choice(HUGE) * rng.choice((-1, 1))
    if r < 0.9:
        return rng.choice((-1, 1)) * 10 ** rng.randrange(309, 500)
    if r < 0.95:
        return rng.choice((math.nan, math.inf, -math.inf))
    return rng.uniform(-1e6, 1e6)


def fuzz_couplings(ticks: int, seed: int) -> dict[str, Any]:
    from fuzzycoupling.coupling import (
        AdamsHannafordCoupling,
        FuzzyCoupling,
        PassivityController,
        PIDCoupling,
        SpringDamperCoupling,
    )

    T = 1e-3
    makers = {
        "pid": lambda: PIDCoupling(3.5, 0.12, 0.1, T),
        "pid_limited": lambda: PIDCoupling(3.5, 0.12, 0.1, T, output_limits=(-5, 5)),
        "fuzzy": lambda: FuzzyCoupling(3.5, 0.12, 0.1, T),
        "fuzzy_limited": lambda: FuzzyCoupling(3.5, 0.12, 0.1, T, output_limits=(-5, 5)),
        "spring_damper": lambda: SpringDamperCoupling(200.0, 0.5, T),
        "spring_damper_adm": lambda: SpringDamperCoupling(200.0, 0.5, T,
                                                          causality="admittance"),
        "adams_hannaford": lambda: AdamsHannafordCoupling(200.0, 0.5, T),
        "adams_hannaford_adm": lambda: AdamsHannafordCoupling(200.0, 0.5, T,
                                                              causality="admittance"),
        "passivity": lambda: PassivityController(PIDCoupling(3.5, 0.12, 0.1, T,
                                                             output_limits=(-5, 5))),
    }
    rng = random.Random(seed)
    per = ticks // len(makers)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    for name, make in makers.items():
        c = make()
        last = 0.0
        for _ in range(per):
            a, b = _hostile_value(rng), _hostile_value(rng)
            tally["tried"] += 1
            try:
                out = c.step(a, b)
            except Exception as exc:
                tally["tracebacks"] += 1
                if len(examples) < 5:
                    examples.append(f"{name}: {type(exc).__name__}: {exc}")
                continue
            if not math.isfinite(out):
                tally["non-finite outputs"] += 1
            states = [c.state] + ([c.coupling.state] if hasattr(c, "coupling") else [])
            if c.fault:
                tally["faults latched"] += 1
                safe = last if name == "spring_damper_adm" else 0.0
                if out != safe:
                    tally["un-latched overflow"] += 1
                if rng.random() < 0.7:
                    c.reset()
                    last = 0.0
            else:
                tally["ok"] += 1
                if not all(np.isfinite(s).all() for s in states):
                    tally["un-latched overflow"] += 1
                last = out
    return {"counts": dict(tally), "examples": examples}


# --------------------------------------------------------------------------- packets
def _forge(kind: int, seq: int, flags: int) -> bytes:
    if kind == 1:
        body = struct.pack("<4sBBHIQff", b"FZCP", 1, 1, flags, seq, 0, 0.5, 0.25)
    else:
        body = struct.pack("<4sBBHIQf", b"FZCP", 1, 2, flags, seq, 0, 0.5)
    return body + struct.pack("<I", zlib.crc32(body))


def _datagram(rng: random.Random, kind: int, seq: int) -> bytes:
    r = rng.random()
    if r < 0.3:
        return rng.randbytes(rng.randrange(0, 80))
    if r < 0.6:
        b = bytearray(_forge(kind, seq, 0))
        for _ in range(rng.randrange(1, 4)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return bytes(b)
    if r < 0.8:
        flags = rng.choice((0, 0, 1, rng.randrange(65536)))
        return _forge(kind, rng.randrange(2**32), flags)
    return _forge(kind, seq, 0)  # a genuine next packet


def fuzz_packets(n_datagrams: int, stream_bytes: int, seed: int) -> dict[str, Any]:
    from fuzzycoupling.runtime.packet import (
        COMMAND_FLAGS,
        SAMPLE_FLAGS,
        PacketDecoder,
        StreamDecoder,
    )

    allowed = {1: SAMPLE_FLAGS, 2: COMMAND_FLAGS}
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    worst = 0.0
    for kind in (1, 2):
        dec = PacketDecoder(kind)
        for i in range(n_datagrams // 2):
            data = _datagram(rng, kind, i + 1)
            tally["tried"] += 1
            t0 = time.perf_counter()
            try:
                p = dec.decode(data)
            except Exception as exc:
                tally["tracebacks"] += 1
                if len(examples) < 5:
                    examples.append(f"{type(exc).__name__}: {exc}")
                continue
            worst = max(worst, time.perf_counter() - t0)
            if p is None:
                tally["clean drops"] += 1
            else:
                tally["accepted"] += 1
                if p.flags & ~allowed[kind]:
                    tally["accepted with reserved flags"] += 1
        tally["resyncs"] += dec.resyncs
    for kind in (1, 2):
        dec_s = StreamDecoder(kind)
        blob = bytearray()
        seq = 1
        while len(blob) < stream_bytes:
            blob += _datagram(rng, kind, seq) if rng.random() < 0.7 else rng.randbytes(
                rng.randrange(1, 64))
            seq += 1
        pos = 0
        while pos < len(blob):
            n = rng.randrange(1, 4096)
            tally["stream chunks tried"] += 1
            t0 = time.perf_counter()
            try:
                for p in dec_s.feed(bytes(blob[pos:pos + n])):
                    tally["stream packets accepted"] += 1
                    if p.flags & ~allowed[kind]:
                        tally["accepted with reserved flags"] += 1
            except Exception as exc:
                tally["tracebacks"] += 1
                if len(examples) < 5:
                    examples.append(f"stream: {type(exc).__name__}: {exc}")
            worst = max(worst, time.perf_counter() - t0)
            pos += n
        tally["stream bytes"] += len(blob)
        tally["stream drops"] += dec_s.counts.total
    tally["hangs (call > 1 s)"] += int(worst > 1.0)
    return {"counts": dict(tally), "examples": examples,
            "slowest call (ms)": round(worst * 1e3, 3)}


# --------------------------------------------------------------------------- files
_NUMBERS = (b"1e309", b"1e308", b"-1e308", b"5e-324", b"1e300", b"1e9", b"1e6", b"0",
            b"-1", b"nan", b"inf", b"9" * 400, b"10" + b"0" * 4400, b"1e-12")


def damage(rng: random.Random, good: bytes) -> bytes:
    """One to three typical damages of a file."""
    data = bytearray(good)
    for _ in range(rng.randrange(1, 4)):
        kind = rng.randrange(9)
        n = len(data)
        if kind == 0:
            del data[rng.randrange(n + 1):]
        elif kind == 1 and n:
            data[rng.randrange(n)] ^= rng.randrange(1, 256)
        elif kind == 2:
            i = rng.randrange(n + 1)
            data[i:i] = rng.randbytes(rng.randrange(1, 16))
        elif kind == 3:  # replace a number by a huge / tiny / non-finite one
            text = bytes(data)
            spots = [i for i in range(len(text) - 1) if text[i:i + 2] == b"= "]
            if spots:
                i = rng.choice(spots) + 2
                j = i
                while j < len(text) and text[j:j + 1] not in (b"\n", b",", b" "):
                    j += 1
                data[i:j] = rng.choice(_NUMBERS)
        elif kind == 4:
            lines = bytes(data).split(b"\n")
            i = rng.randrange(len(lines))
            if rng.random() < 0.5:
                lines.insert(i, lines[i])
            else:
                del lines[i]
            data = bytearray(b"\n".join(lines))
        elif kind == 5:
            data = bytearray(bytes(data).decode("utf-8", "replace").encode("utf-16"))
        elif kind == 6:
            data[rng.randrange(n + 1):rng.randrange(n + 1)] = b"\0"
        elif kind == 7:
            data += b"\n" + b"[" * rng.choice((10, 1000, 100_000))
        else:
            data.clear()
    return bytes(data)


def fuzz_scenarios(n: int, seed: int, hang: float, tmp: Path) -> dict[str, Any]:
    from typer.testing import CliRunner

    from fuzzycoupling.cli import app
    from fuzzycoupling.sim import (
        ScenarioError,
        compute_metrics,
        load_scenario,
        scenario_names,
        shipped_scenario_text,
        simulate,
    )

    rng = random.Random(seed)
    goods = [shipped_scenario_text(s).encode() for s in scenario_names()]
    tally: Counter[str] = Counter()
    examples: list[str] = []
    runner = CliRunner()
    p = tmp / "s.toml"
    for i in range(n):
        p.write_bytes(damage(rng, rng.choice(goods)))
        sc = attempt(tally, (ScenarioError,), lambda: load_scenario(p), hang, examples)
        if sc is not None and sc.sim.n_steps <= 20_000 and i % 4 == 0:
            tally["simulated"] += 1
            m = attempt(Counter(), (), lambda sc=sc: compute_metrics(simulate(sc)), hang,
                        examples)
            if m is not None and not all(math.isfinite(v) for v in (m.iae, m.ise, m.itae)):
                tally["non-finite metrics (unstable run; written as null)"] += 1
        if i % 20 == 0:
            tally["cli run tried"] += 1
            r = runner.invoke(app, ["run", str(p), "--out", str(tmp / "out")])
            if r.exit_code not in (0, 1, 2) or not isinstance(r.exception,
                                                              (SystemExit, type(None))):
                tally["cli tracebacks"] += 1
                if len(examples) < 5:
                    examples.append(f"cli run: {r.exception!r}")
    return {"counts": dict(tally), "examples": examples}


def fuzz_sweeps(n: int, seed: int, hang: float, tmp: Path) -> dict[str, Any]:
    from fuzzycoupling.analysis import SweepError, load_sweep
    from fuzzycoupling.sim import ScenarioError

    good = (b'scenario = "paper_exp2_fuzzy"\nmethod = "grid"\nchunk_size = 8\n'
            b'[parameters]\n"coupling.K" = [0.25, 0.5, 1.0]\n'
            b'"coupling.dead_zone" = { start = 0.0, stop = 0.5, num = 6 }\n'
            b'"delay.feedback" = { start = 0.0, stop = 0.1, num = 3 }\n')
    mc = (b'scenario = "paper_exp2_pid"\nmethod = "monte_carlo"\nsamples = 50\nseed = 3\n'
          b'[parameters]\n"coupling.K" = { low = 0.1, high = 2.0 }\n'
          b'"coupling.B" = { low = 0.01, high = 1.0, log = true }\n')
    huge = (b'scenario = "paper_exp2_pid"\n[parameters]\n'
            b'"coupling.K" = { start = 0.1, stop = 1.0, num = 100000 }\n'
            b'"coupling.B" = { start = 0.0, stop = 1.0, num = 100000 }\n')
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    p = tmp / "sw.toml"
    for _ in range(n):
        p.write_bytes(damage(rng, rng.choice((good, mc, huge))))
        attempt(tally, (SweepError, ScenarioError), lambda: load_sweep(p), hang, examples)
    return {"counts": dict(tally), "examples": examples}


def fuzz_chunks(n: int, seed: int, hang: float, tmp: Path) -> dict[str, Any]:
    import shutil

    from fuzzycoupling.analysis import SweepSpec, parse_sweep, run_sweep

    s = parse_sweep({"scenario": "paper_exp2_fuzzy", "chunk_size": 3,
                     "parameters": {"coupling.K": [0.3, 1.0, 3.0],
                                    "coupling.dead_zone": [0.0, 0.3, 0.6]}})
    spec = SweepSpec(scenario=s.scenario.with_values(sim__duration=0.05), method=s.method,
                     keys=s.keys, points=s.points, chunk_size=3, criterion=s.criterion)
    ref = tmp / "ref"
    run_sweep(spec, ref, scheduler="sync", progress=False, maps=False)
    want = (ref / "results.csv").read_bytes()
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    for k in range(n):
        out = tmp / f"c{k}"
        shutil.copytree(ref, out)
        for i in rng.sample(range(3), rng.randrange(1, 4)):
            c = out / "chunks" / f"chunk_{i:05d}.csv"
            c.write_bytes(damage(rng, c.read_bytes()))
        r = attempt(tally, (), lambda out=out: run_sweep(spec, out, scheduler="sync",
                                                         progress=False, maps=False),
                    hang, examples)
        if r is not None and r.results.read_bytes() != want:
            tally["wrong results.csv"] += 1
        shutil.rmtree(out)
    return {"counts": dict(tally), "examples": examples}


def fuzz_recordings(n: int, seed: int, hang: float, tmp: Path) -> dict[str, Any]:
    import io

    from fuzzycoupling.runtime import Recorder, RecordingError, read_recording

    sink = io.StringIO()
    rec = Recorder(None, {"scenario": "x", "rate": 1000.0,
                          "scenario_toml": "[sim]\nduration = 0.05\n"}, sink=sink)
    for k in range(40):
        rec.push((k, k * 1e-3, k * 1e-3, k, 1e-4, 1, 1.0, 0.5, 0.1, 0.2, 0.2, 0.1, 0.0,
                  0.0, 1.0, 0.0, 0))
    rec.close({"summary": {"ok": True}})
    good = sink.getvalue().encode()
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    p = tmp / "r.csv"
    for _ in range(n):
        p.write_bytes(damage(rng, good))
        attempt(tally, (RecordingError,), lambda: read_recording(p), hang, examples)
    return {"counts": dict(tally), "examples": examples}


# --------------------------------------------------------------------------- engines
def _corpus_fis() -> list[Path]:
    """The shared ``.fis`` corpus, when this checkout sits beside it (else none)."""
    root = Path(__file__).resolve().parents[2] / "shared" / "testdata"
    return sorted((root / "fis").glob("*.fis")) + sorted((root / "fuzzylite").rglob("*.fis"))


def _engines() -> list[tuple[str, Any]]:
    import warnings

    from fuzzycoupling.fuzzy import FisFormatError, FisWarning, read_system

    warnings.simplefilter("ignore", FisWarning)  # the corpus's own quirks, known
    from fuzzycoupling.sim import paper_engines

    out: list[tuple[str, Any]] = []
    for dz in (0.0, 0.1, 0.3):
        pos, neg = paper_engines(dz)
        out += [(f"paper dead zone {dz}", pos), (f"paper lower table, dead zone {dz}", neg)]
    for f in _corpus_fis():
        try:
            out.append((f.name, read_system(f)))
        except (FisFormatError, ValueError):  # refused on purpose (type-2, smooth C...)
            continue
    return out


def _engine_input(rng: random.Random, lo: float, hi: float, finite: bool) -> float:
    r = rng.random()
    if r < 0.4:
        return rng.uniform(lo, hi)
    if r < 0.55:
        return rng.choice((lo, hi, 0.0, -0.0, (lo + hi) / 2))
    if r < 0.75:
        return rng.uniform(lo - 10 * (hi - lo), hi + 10 * (hi - lo))
    if r < 0.9 or finite:
        v = rng.choice((-1, 1)) * 10.0 ** rng.uniform(10, 308.25)
        return v if math.isfinite(v) else rng.choice(HUGE)
    return rng.choice((math.nan, math.inf, -math.inf))


def fuzz_engines(points: int, seed: int) -> dict[str, Any]:
    """Exact-mode engines on hostile inputs: the documented policy is a clamp to the
    input range, a ValueError naming the input for NaN/inf, and a finite output inside
    the output range (Mamdani) for every finite input; a scalar call gives the same
    bits as the same point in a batch."""
    engines = _engines()
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    batch = 1000
    n_batches = max(1, (points * 9 // 10) // batch)
    n_scalar = points - n_batches * batch
    for b in range(n_batches):  # finite hostile batches
        name, eng = engines[b % len(engines)]
        cols = [np.array([_engine_input(rng, *v.range, True) for _ in range(batch)])
                for v in eng.inputs]
        tally["tried"] += batch
        try:
            out = eng.evaluate(*cols)
        except Exception as exc:
            tally["tracebacks"] += 1
            if len(examples) < 5:
                examples.append(f"{name}: {type(exc).__name__}: {str(exc)[:160]}")
            continue
        outs = out if isinstance(out, tuple) else (out,)
        for o, (var, y) in enumerate(zip(eng.outputs, outs, strict=True)):
            bad = ~np.isfinite(y)
            tally["non-finite outputs"] += int(bad.sum())
            if eng.output_kind(o) == "mamdani":
                lo, hi = var.range
                tally["outside the output range"] += int(((y < lo) | (y > hi))[~bad].sum())
        tally["ok"] += batch
        j = rng.randrange(batch)  # one point of each batch again, as a scalar call
        one = eng.evaluate(*[float(c[j]) for c in cols])
        one = one if isinstance(one, tuple) else (one,)
        tally["scalar = batch checked"] += 1
        if any(np.float64(a).tobytes() != np.float64(y[j]).tobytes()
               for a, y in zip(one, outs, strict=True)):
            tally["scalar != batch"] += 1
    for i in range(n_scalar):  # scalar calls, non-finite inputs included
        name, eng = engines[i % len(engines)]
        xs = [_engine_input(rng, *v.range, False) for v in eng.inputs]
        tally["tried"] += 1
        try:
            out = eng.evaluate(*xs)
        except ValueError as exc:
            if all(math.isfinite(x) for x in xs):
                tally["finite input refused"] += 1
            elif "must be finite" in str(exc) or "finite" in str(exc):
                tally["clean errors"] += 1
            else:
                tally["unclear errors"] += 1
            continue
        except Exception as exc:
            tally["tracebacks"] += 1
            if len(examples) < 5:
                examples.append(f"{name}: {type(exc).__name__}: {str(exc)[:160]}")
            continue
        if not all(math.isfinite(x) for x in xs):
            tally["non-finite input accepted"] += 1
        outs = out if isinstance(out, tuple) else (out,)
        tally["non-finite outputs"] += sum(not math.isfinite(y) for y in outs)
        tally["ok"] += 1
    return {"counts": dict(tally), "examples": examples,
            "systems": len(engines)}


def fuzz_fis_files(n: int, seed: int, hang: float, tmp: Path) -> dict[str, Any]:
    """Damaged ``.fis`` files of the corpus through ``read_system`` and, when one loads,
    one evaluation at the middle of every input range."""
    import warnings

    from fuzzycoupling.fuzzy import FisFormatError, FisWarning, read_system

    warnings.simplefilter("ignore", FisWarning)
    files = _corpus_fis()
    if not files:
        return {"counts": {"skipped (no corpus beside this checkout)": 1}, "examples": []}
    goods = [f.read_bytes() for f in files]
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    examples: list[str] = []
    p = tmp / "f.fis"
    for _ in range(n):
        p.write_bytes(damage(rng, rng.choice(goods)))
        eng = attempt(tally, (FisFormatError,), lambda: read_system(p), hang, examples)
        if eng is None:
            continue
        mids = [(v.range[0] + v.range[1]) / 2 for v in eng.inputs]
        tally["evaluated"] += 1
        out = attempt(Counter(), (ValueError,), lambda e=eng, m=mids: e.evaluate(*m), hang,
                      examples)
        outs = out if isinstance(out, tuple) else (out,)
        if out is not None and not all(math.isfinite(y) for y in outs):
            tally["non-finite outputs"] += 1
    return {"counts": dict(tally), "examples": examples}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.fuzz")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--hang", type=float, default=20.0, help="s per case")
    ap.add_argument("--only", nargs="*", default=None)
    args = ap.parse_args(argv)
    k = args.scale
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        jobs: dict[str, Callable[[], dict[str, Any]]] = {
            "couplings": lambda: fuzz_couplings(int(1_200_000 * k), args.seed),
            "packets": lambda: fuzz_packets(int(200_000 * k), int(1_048_576 * k), args.seed),
            "scenario files": lambda: fuzz_scenarios(int(3000 * k), args.seed, args.hang, tmp),
            "sweep files": lambda: fuzz_sweeps(int(2000 * k), args.seed, args.hang, tmp),
            "sweep chunks": lambda: fuzz_chunks(int(150 * k), args.seed, args.hang, tmp),
            "recordings": lambda: fuzz_recordings(int(3000 * k), args.seed, args.hang, tmp),
            "engines": lambda: fuzz_engines(int(700_000 * k), args.seed),
            "fis files": lambda: fuzz_fis_files(int(3000 * k), args.seed, args.hang, tmp),
        }
        for name, job in jobs.items():
            if args.only and name.split()[0] not in args.only:
                continue
            t0 = time.perf_counter()
            res = job()
            print(f"== {name} ({time.perf_counter() - t0:.1f} s)")
            counts = {"tracebacks": 0, "hangs": 0, **res["counts"]}
            if name == "couplings":
                counts = {"non-finite outputs": 0, "un-latched overflow": 0, **counts}
            if name == "sweep chunks":
                counts = {"wrong results.csv": 0, **counts}
            if name == "engines":
                counts = {"non-finite outputs": 0, "outside the output range": 0,
                          "scalar != batch": 0, "finite input refused": 0,
                          "non-finite input accepted": 0, "unclear errors": 0, **counts}
            for key, v in sorted(counts.items()):
                print(f"   {key}: {v}")
            for key, v in res.items():
                if key not in ("counts", "examples"):
                    print(f"   {key}: {v}")
            for e in res["examples"]:
                print(f"   example: {e}")


if __name__ == "__main__":
    main()

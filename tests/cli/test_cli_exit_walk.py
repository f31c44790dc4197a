"""Every command, walked: bad input or usage exits 2 with one ``error:`` line (or
click's usage box), a failure during the run exits 1 with one ``error:`` line; never a
traceback.  The walk covers every command the app has, so a new command needs a case."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from cli_helpers import GROUPS, LEAVES, invoke

Args = Callable[[Path], list[object]]


def _fis(t: Path) -> Path:
    from fuzzycoupling.fuzzy import paper_engine, write_fis

    p = t / "paper.fis"
    write_fis(paper_engine(0.1), p)
    return p


def _points(t: Path) -> Path:
    from fuzzycoupling.fuzzy import paper_engine

    p = t / "points.csv"
    names = [v.name for v in paper_engine(0.1).inputs]
    p.write_text(",".join(names) + "\n0.1,0.2\n", encoding="utf-8")
    return p


def _file(t: Path) -> Path:
    """A regular file, under which no folder can be made."""
    p = t / "a_file"
    p.write_text("x", encoding="utf-8")
    return p


WALL = ["--stiffness", "1", "--damping", "0", "--period", "0.001"]
PORT = ["--stiffness", "1", "--damping", "0", "--period", "0.001", "--inertia", "1",
        "--device-damping", "0.1"]
LOCKSTEP = ["--device", "sim://?lockstep=1", "--duration", "0.02", "--quiet"]
#: a device nobody serves: a servo that opened it would wait, then exit 4, not 2
NOBODY = ["--device", "udp://127.0.0.1:9", "--quiet"]
#: a server that is not refused stops at once (exit 0, not 2)
BRIEF = ["--udp", "0", "--duration", "0.05"]


def _servo_bad(option: str, value: str) -> Args:
    return lambda t: ["servo", "paper_exp1_pid", *NOBODY, option, value]


def _serve_bad(option: str, value: str) -> Args:
    brief = ["--udp", "0"] if option == "--duration" else BRIEF
    return lambda t: ["device", "serve", *brief, option, value]


#: every numeric option of ``servo`` and ``device serve``, out of range
SERVO_BAD = [("--rate", "-5"), ("--rate", "0"), ("--rate", "nan"), ("--rate", "inf"),
             ("--duration", "-1"), ("--duration", "0"), ("--duration", "nan"),
             ("--duration", "inf"), ("--cpu", "-1")]
SERVE_BAD = [("--duration", "-1"), ("--duration", "0"), ("--duration", "nan"),
             ("--delay", "-0.1"), ("--delay", "nan"), ("--jitter", "-1"),
             ("--jitter", "inf"), ("--loss", "-0.1"), ("--loss", "1"),
             ("--physics-rate", "0"), ("--physics-rate", "nan"), ("--physics-rate", "999"),
             ("--sample-rate", "0"), ("--sample-rate", "20000"),
             ("--command-timeout", "-1"), ("--command-timeout", "nan"),
             ("--spike-at", "-1"), ("--spike-duration", "-1"), ("--nan-at", "nan"),
             ("--spike-at-command", "0"), ("--nan-at-command", "-1"),
             ("--garbage-rate", "-1"), ("--cpu", "-1"), ("--udp", "-1"),
             ("--udp", "65536"), ("--baud", "0")]

BAD_INPUT: dict[tuple[str, ...], list[Args]] = {
    ("version",): [lambda t: ["version", "extra"]],
    ("scenarios", "list"): [lambda t: ["scenarios", "list", "extra"]],
    ("scenarios", "show"): [lambda t: ["scenarios", "show", "no_such_scenario"]],
    ("run",): [lambda t: ["run", t / "missing.toml", "--out", t / "o"],
               lambda t: ["run", "paper_exp1_pid"]],
    ("fis", "eval"): [lambda t: ["fis", "eval", t / "missing.fis", "--points", _points(t),
                                 "--out", t / "o.csv"],
                      lambda t: ["fis", "eval", _fis(t), "--points", t / "missing.csv",
                                 "--out", t / "o.csv"],
                      lambda t: ["fis", "eval", _fis(t), "--points", _points(t), "--out",
                                 t / "o.csv", "--compat", "nonsense"]],
    ("fis", "convert"): [lambda t: ["fis", "convert", t / "missing.fis", t / "o.fll"],
                         lambda t: ["fis", "convert", _fis(t), t / "o.xyz"],
                         lambda t: ["fis", "convert", "tiper", t / "o.fll"]],
    ("fis", "examples"): [lambda t: ["fis", "examples", "extra"]],
    ("stability", "wall"): [lambda t: ["stability", "wall", *WALL, "--device-damping",
                                       "nan"],
                            lambda t: ["stability", "wall", "--stiffness", "stiff"],
                            lambda t: ["stability", "wall", "--stiffness", "1"],
                            lambda t: ["stability", "wall", "no_such_scenario"]],
    ("stability", "twoport"): [lambda t: ["stability", "twoport", *PORT, "--causality",
                                          "sideways"]],
    ("zwidth",): [lambda t: ["zwidth", "--out", t / "z", "--k-max", "-1"],
                  lambda t: ["zwidth", "--out", t / "z", "--b-max", "inf"],
                  lambda t: ["zwidth", "--out", t / "z", "--n", "0"],
                  lambda t: ["zwidth", "no_such_scenario", "--out", t / "z"]],
    ("tune",): [lambda t: ["tune", t / "missing.toml"]],
    ("sweep",): [lambda t: ["sweep", t / "missing.toml", "--out", t / "o"]],
    ("reproduce",): [lambda t: ["reproduce", "--out", t / "r", "--duration", "inf"],
                     lambda t: ["reproduce", "--out", t / "r", "--duration", "0"]],
    ("calibrate",): [lambda t: ["calibrate"], lambda t: ["calibrate", "--out", t, "-x"]],
    ("device", "serve"): [lambda t: ["device", "serve"],
                          lambda t: ["device", "serve", "--udp", "0", "--loss", "2"],
                          lambda t: ["device", "serve", "--udp", "0", "--scenario",
                                     t / "missing.toml"],
                          *(_serve_bad(o, v) for o, v in SERVE_BAD)],
    ("servo",): [lambda t: ["servo", "paper_exp1_pid", "--device", "carrier-pigeon://"],
                 lambda t: ["servo", t / "missing.toml", *LOCKSTEP],
                 *(_servo_bad(o, v) for o, v in SERVO_BAD)],
    ("replay",): [lambda t: ["replay", t / "missing.csv"]],
    ("export", "c"): [lambda t: ["export", "c", t / "missing.fis", "--out", t / "e"],
                      lambda t: ["export", "c", "paper_exp1_pid", "--out", t / "e",
                                 "--prefix", "9x"]],
    ("studio",): [lambda t: ["studio", "--host", "192.0.2.1", "--no-browser"]],
}
CASES = [(path, i) for path in sorted(BAD_INPUT) for i in range(len(BAD_INPUT[path]))]


def test_every_command_has_a_bad_input_case() -> None:
    assert set(BAD_INPUT) == LEAVES


@pytest.mark.parametrize(("path", "i"), CASES, ids=[f"{' '.join(p)}-{i}" for p, i in CASES])
def test_bad_input_exits_2(path: tuple[str, ...], i: int, tmp_path: Path) -> None:
    code, text = invoke(*BAD_INPUT[path][i](tmp_path))
    assert code == 2, text
    assert "error:" in text or "Usage:" in text, text


@pytest.mark.parametrize("group", GROUPS, ids=lambda g: " ".join(g) or "(top)")
def test_unknown_or_missing_subcommand_exits_2(group: tuple[str, ...]) -> None:
    code, text = invoke(*group, "no-such-command")
    assert code == 2 and "No such command" in text, text
    code, text = invoke(*group)  # no command: the group's help, as a usage error
    assert code == 2 and "Usage:" in text, text


# ---------------------------------------------------------------- failures during a run
def _servo_recording(t: Path) -> Path:
    rec = t / "rec.csv"
    code, text = invoke("servo", "paper_exp1_pid", *LOCKSTEP, "--record", rec)
    assert code == 0 and rec.is_file(), text
    return rec


RUN_FAILURE: dict[str, Args] = {
    "run --out under a file": lambda t: ["run", "paper_exp1_pid", "--out", _file(t) / "o"],
    "fis eval --out in no folder": lambda t: ["fis", "eval", _fis(t), "--points",
                                              _points(t), "--out", t / "no" / "o.csv"],
    "fis convert to no folder": lambda t: ["fis", "convert", _fis(t), t / "no" / "o.fll"],
    "twoport --plot in no folder": lambda t: ["stability", "twoport", *PORT, "--plot",
                                              t / "no" / "p.png"],
    "zwidth --out under a file": lambda t: ["zwidth", "--out", _file(t) / "z", "--n", "1",
                                            "--duration", "0.01"],
    "reproduce --out under a file": lambda t: ["reproduce", "--out", _file(t) / "r",
                                               "--duration", "0.01"],
    "servo --record in no folder": lambda t: ["servo", "paper_exp1_pid", *LOCKSTEP,
                                              "--record", t / "no" / "r.csv"],
    "servo --json in no folder": lambda t: ["servo", "paper_exp1_pid", *LOCKSTEP,
                                            "--json", t / "no" / "s.json"],
    "replay --out in no folder": lambda t: ["replay", _servo_recording(t), "--out",
                                            t / "no" / "r.png"],
    "export c --out under a file": lambda t: ["export", "c", "paper_exp1_pid", "--out",
                                              _file(t) / "e"],
    "device serve --stats in no folder": lambda t: ["device", "serve", "--udp", "0",
                                                    "--duration", "0.05", "--stats",
                                                    t / "no" / "s.json"],
}


@pytest.mark.parametrize("case", list(RUN_FAILURE))
def test_failure_during_a_run_exits_1(case: str, tmp_path: Path) -> None:
    code, text = invoke(*RUN_FAILURE[case](tmp_path))
    assert code == 1, text
    assert "error:" in text, text


def _boom(exc: BaseException) -> Callable[..., None]:
    def fail(*args: object, **kwargs: object) -> None:
        raise exc

    return fail


@pytest.mark.parametrize(("module", "name", "args"), [
    ("fuzzycoupling.analysis", "tune", ["tune", "paper_exp1_pid", "--out", "t.toml"]),
    ("fuzzycoupling.experiments", "calibrate", ["calibrate", "--out", "cal"]),
    ("fuzzycoupling.analysis", "run_sweep", ["sweep", "SWEEP", "--out", "o",
                                             "--no-progress"]),
])
def test_a_library_failure_exits_1(module: str, name: str, args: list[str], tmp_path: Path,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    monkeypatch.setattr(importlib.import_module(module), name,
                        _boom(FloatingPointError("overflow in the run")))
    sweep = tmp_path / "sw.toml"
    sweep.write_text('scenario = "paper_exp1_pid"\n[parameters]\n"coupling.K" = [1.0]\n',
                     encoding="utf-8")
    full = [str(sweep) if a == "SWEEP" else str(tmp_path / a) if a in ("t.toml", "cal", "o")
            else a for a in args]
    code, text = invoke(*full)
    assert code == 1, text
    assert "error:" in text and "overflow in the run" in text, text


def test_servo_and_device_serve_check_options_before_opening(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """A bad value is refused before a port or device is opened."""
    import fuzzycoupling.runtime.device as device
    import fuzzycoupling.runtime.server as server

    def opened(*args: object, **kwargs: object) -> None:
        raise AssertionError("opened before the options were checked")

    monkeypatch.setattr(server, "_Udp", opened)
    monkeypatch.setattr(device, "UdpDevice", opened)
    for option, value in SERVE_BAD:
        if option not in ("--udp", "--baud", "--cpu"):  # click refuses those itself
            code, text = invoke(*_serve_bad(option, value)(tmp_path))
            assert code == 2 and "error:" in text, (option, value, text)
    for option, value in SERVO_BAD:
        code, text = invoke(*_servo_bad(option, value)(tmp_path))
        assert code == 2, (option, value, text)

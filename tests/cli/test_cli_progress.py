"""The compile notice (:mod:`fuzzycoupling.cli.progress`): a line as soon as numba starts
compiling inside a command, a closing line with the time, nothing when nothing compiles;
and every command that can compile carries it."""

from __future__ import annotations

import pytest

from fuzzycoupling.cli.progress import COMPILING, compile_notice


def test_notice_when_numba_compiles(capsys: pytest.CaptureFixture[str]) -> None:
    import numba

    @numba.njit(cache=False)
    def fresh(x: float) -> float:  # a function no cache holds
        return x + 1.0

    with compile_notice("a test function"):
        assert fresh(1.0) == 2.0
    err = capsys.readouterr().err
    assert COMPILING.format(what="a test function") in err
    assert "compiled a test function in" in err
    with compile_notice("a test function"):  # compiled already: silent
        assert fresh(2.0) == 3.0
    assert capsys.readouterr().err == ""


def test_nested_compilations_give_one_notice(capsys: pytest.CaptureFixture[str]) -> None:
    import numba

    @numba.njit(cache=False)
    def inner(x: float) -> float:
        return 2.0 * x

    @numba.njit(cache=False)
    def outer(x: float) -> float:
        return inner(x) + 1.0

    with compile_notice():
        assert outer(1.0) == 3.0
    err = capsys.readouterr().err
    assert err.count("compiling the simulator") == 1
    assert err.count("compiled the simulator in") == 1


@pytest.mark.parametrize("path", [("run",), ("reproduce",), ("calibrate",), ("servo",),
                                  ("replay",), ("zwidth",), ("tune",), ("sweep",),
                                  ("studio",), ("device", "serve"), ("fis", "eval"),
                                  ("export", "c")])
def test_compiling_commands_carry_the_notice(path: tuple[str, ...]) -> None:
    from typer.main import get_command

    from fuzzycoupling.cli.commands import app

    cmd = get_command(app)
    for name in path:
        cmd = cmd.commands[name]  # type: ignore[attr-defined]
    assert getattr(cmd.callback, "compile_notice", None), path

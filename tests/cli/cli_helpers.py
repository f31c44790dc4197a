"""What the command-line tests share: the app's command tree, and running it in-process
(typer's runner) with the clean-exit checks every test makes."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import typer
from typer.testing import CliRunner

from fuzzycoupling.cli import app

runner = CliRunner()
ROOT = typer.main.get_command(app)


def command_tree(cmd: Any = ROOT, path: tuple[str, ...] = ()
                 ) -> list[tuple[tuple[str, ...], Any]]:
    """``(path, command)`` of ``cmd`` and every command and group under it, depth
    first, by name."""
    out = [(path, cmd)]
    for name, sub in sorted(getattr(cmd, "commands", {}).items()):
        out += command_tree(sub, (*path, name))
    return out


COMMANDS = command_tree()
#: the paths of the commands that run (no subcommands)
LEAVES = {p for p, c in COMMANDS if not getattr(c, "commands", None)}
#: the paths of the groups, the top level ``()`` first
GROUPS = [p for p, c in COMMANDS if getattr(c, "commands", None)]


def invoke(*args: object, env: Mapping[str, str] | None = None) -> tuple[int, str]:
    """``fuzzycoupling ARGS`` in-process: the exit code and everything printed (stdout,
    then stderr).  Whatever the code, no traceback is printed, and a non-zero code is a
    clean exit (``SystemExit``), not an exception that typer turned into 1."""
    r = runner.invoke(app, [str(a) for a in args], env=env)
    text = r.output + (getattr(r, "stderr", "") or "")
    if r.exit_code != 0:
        assert isinstance(r.exception, SystemExit), (args, r.exception, text)
    assert "Traceback" not in text, text
    return r.exit_code, text

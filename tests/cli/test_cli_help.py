"""Every command's ``--help`` prints its texts whole: no RST double backticks, no
bracketed word eaten as markup, no paragraph broken where its docstring was wrapped."""

from __future__ import annotations

import inspect
import re
from typing import Any

import pytest
from cli_helpers import COMMANDS, invoke

WIDE = {"COLUMNS": "500"}  # wide enough that no text needs wrapping
IDS = [" ".join(p) or "(top)" for p, _ in COMMANDS]


def _plain(text: str) -> str:
    """A help text as it should read: white space joined, code in single backticks, no
    markup escapes."""
    return " ".join(text.replace("``", "`").replace("\\", "").split())


def _lines(output: str) -> list[str]:
    return [" ".join(line.replace("│", " ").split()) for line in output.splitlines()]


def _paragraphs(help_text: str | None) -> list[str]:
    text = inspect.cleandoc(help_text or "").partition("\f")[0]
    return [_plain(p) for p in text.split("\n\n") if p.strip()]


def _texts(cmd: Any) -> list[str]:
    """The command's own help paragraphs and each parameter's help."""
    texts = _paragraphs(cmd.help)
    texts += [_plain(p.help) for p in cmd.params if getattr(p, "help", None)]
    return texts


def test_every_command_is_walked() -> None:
    names = {p for p, _ in COMMANDS}
    for expected in [("servo",), ("fis", "eval"), ("device", "serve"), ("export", "c"),
                     ("stability", "twoport"), ("scenarios", "show"), ("version",)]:
        assert expected in names
    assert len(names) >= 20


@pytest.mark.parametrize(("path", "cmd"), COMMANDS, ids=IDS)
def test_help_prints_texts_whole(path: tuple[str, ...], cmd: Any) -> None:
    code, out = invoke(*path, "--help", env=WIDE)
    assert code == 0, out
    assert "``" not in out, out
    lines = _lines(out)
    for text in _texts(cmd):
        # each paragraph (each option's help) on one line, as written, markup-free
        assert any(text in line for line in lines), f"{text!r} not on one line in:\n{out}"
        for bracketed in re.findall(r"\[[^\]\n]+\]", text):
            assert bracketed in out, f"{bracketed!r} lost from:\n{out}"
    for name, sub in getattr(cmd, "commands", {}).items():
        first = _paragraphs(sub.help)[:1]
        if first:  # the listing shows the subcommand's first paragraph, on one line
            assert any(name in line and first[0] in line for line in lines), (name, out)


def test_servo_help_names_the_safety_table() -> None:
    _, out = invoke("servo", "--help", env=WIDE)
    assert "Scenario TOML (with an optional [safety] table) or shipped name." in out
    assert "a file without a [safety] table runs with the default limits" in out.replace(
        "A file", "a file")


@pytest.mark.parametrize(("path", "cmd"), COMMANDS, ids=IDS)
def test_help_shows_flags_as_flags(path: tuple[str, ...], cmd: Any) -> None:
    """A flag takes no value, so its help shows no type: ``--json``, not ``--json
    <bool>`` (typer's rich help prints one for every option)."""
    code, out = invoke(*path, "--help", env=WIDE)
    assert code == 0, out
    assert "<bool>" not in out, out
    flags = [p for p in cmd.params if getattr(p, "is_flag", False)]
    for flag in flags:  # each flag is still listed, with its negative form if it has one
        for opt in (*flag.opts, *flag.secondary_opts):
            assert opt in out, (opt, out)


def test_flags_keep_their_documented_forms(tmp_path: Any) -> None:
    wall = ["stability", "wall", "--stiffness", "1", "--damping", "0.1", "--period", "0.001",
            "--device-damping", "0.1"]
    code, out = invoke(*wall, "--json")
    assert code == 0 and out.lstrip().startswith("{"), out
    code, out = invoke(*wall, "--json=true")
    assert code != 0  # a flag takes no value, as before
    code, out = invoke(*wall)
    assert code == 0 and not out.lstrip().startswith("{"), out

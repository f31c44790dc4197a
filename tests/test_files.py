"""The file layer: atomic writes with the umask's mode, and the input size cap."""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from fuzzycoupling.files import atomic_write, open_input, read_bytes, read_text, write_text


@pytest.fixture
def umask() -> Iterator[None]:
    old = os.umask(0o022)
    try:
        yield
    finally:
        os.umask(old)


@pytest.mark.skipif(os.name != "posix", reason="POSIX file modes")
@pytest.mark.usefixtures("umask")
@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_written_files_get_the_umask_mode(tmp_path: Path, mask: int, mode: int) -> None:
    os.umask(mask)
    target = tmp_path / "out.txt"
    write_text(target, "a\n")
    assert stat.S_IMODE(target.stat().st_mode) == mode
    assert target.read_bytes() == b"a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_a_failed_write_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old", encoding="utf-8")
    with pytest.raises(RuntimeError), atomic_write(target) as fh:
        fh.write("new")
        raise RuntimeError
    assert target.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_write_text_keeps_line_ends_and_takes_an_encoding(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    write_text(target, "é\r\nb\n", encoding="cp1252")
    assert target.read_bytes() == b"\xe9\r\nb\n"


def test_size_cap_comes_from_the_environment(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    f = tmp_path / "in.txt"
    f.write_bytes(b"x" * 11)
    assert read_bytes(f, ValueError) == b"x" * 11
    monkeypatch.setenv("FUZZYCOUPLING_MAX_INPUT_BYTES", "10")
    with pytest.raises(ValueError, match="larger than the 10-byte limit"):
        read_bytes(f, ValueError)
    with pytest.raises(ValueError, match="larger than the 10-byte limit"):
        read_text(f, ValueError)
    assert read_bytes(f, ValueError, max_bytes=11) == b"x" * 11


def test_missing_and_unreadable_files_say_so(tmp_path: Path) -> None:
    """``no such file: PATH`` / ``cannot read PATH: <reason>``, never ``[Errno 2] ...``,
    for every reader that goes through the files layer."""
    missing = tmp_path / "none.toml"
    for read in (read_bytes, read_text, open_input):
        with pytest.raises(ValueError, match=rf"^no such file: {re.escape(str(missing))}$"):
            read(missing, ValueError)
        with pytest.raises(ValueError, match=rf"^cannot read {re.escape(str(tmp_path))}: "
                                             r"Is a directory$"):
            read(tmp_path, ValueError)

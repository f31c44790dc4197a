"""Reading input files within a size cap, and writing output files atomically.

The bottom layer every package may use (it imports nothing of fuzzycoupling):

* :func:`read_bytes` reads a file's bytes up to a size cap, and :func:`read_text`
  decodes them as UTF-8; every failure (missing file, too large, not UTF-8) becomes
  the caller's own error type, naming the file (and the line, for a decoding error).
  A file that cannot be opened reads ``no such file: PATH`` or ``cannot read PATH:
  <reason>`` (:func:`unreadable`), for every reader: :func:`open_input` is the one
  place a file is opened for reading.
* :func:`atomic_write` / :func:`write_text` / :func:`write_json` write to a temporary
  name in the same folder, ``fsync`` it and rename it over the target: a killed run
  leaves the old file or none, never a partial one.  The file gets the mode the
  umask gives a new file (0644 under umask 022), as ``open(path, "w")`` would.
* :func:`read_toml` / :func:`parse_toml` turn every TOML failure into that error too.
* :func:`json_text` is strict JSON: NaN and ±inf are written as ``null`` (checked
  with ``allow_nan=False``), since bare ``NaN`` is not JSON.

Size cap of an input file: :data:`MAX_INPUT_BYTES` (64 MiB) unless the environment
variable ``FUZZYCOUPLING_MAX_INPUT_BYTES`` gives another number of bytes.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
import tomllib
from collections.abc import Iterator, Mapping
from os import PathLike
from pathlib import Path
from typing import IO, Any, BinaryIO

__all__ = ["MAX_INPUT_BYTES", "atomic_write", "decode_utf8", "finite_or_none", "fsync_path",
           "json_text", "max_input_bytes", "open_input", "parse_toml", "read_bytes",
           "read_text", "read_toml", "unreadable", "write_json", "write_text"]

#: Default cap on the size of an input file (scenario, sweep, recording), in bytes.
MAX_INPUT_BYTES = 64 * 1024 * 1024
_CAP_ENV = "FUZZYCOUPLING_MAX_INPUT_BYTES"


def max_input_bytes() -> int:
    """The input-file size cap: ``$FUZZYCOUPLING_MAX_INPUT_BYTES`` or
    :data:`MAX_INPUT_BYTES`; a bad value of the variable raises ``ValueError``."""
    text = os.environ.get(_CAP_ENV)
    if text is None:
        return MAX_INPUT_BYTES
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"{_CAP_ENV} = {text!r}: must be a whole number of bytes >= 1")
    return value


def unreadable(path: str | PathLike[str], exc: OSError) -> str:
    """The message for a file that cannot be opened or read: ``no such file: PATH``,
    or ``cannot read PATH: <reason>`` (the reason as the system words it)."""
    if isinstance(exc, FileNotFoundError):
        return f"no such file: {path}"
    return f"cannot read {path}: {exc.strerror or exc}"


def open_input(path: str | PathLike[str], error: type[Exception]) -> BinaryIO:
    """``path`` opened for reading bytes, or ``error`` with :func:`unreadable`'s
    message (never a bare ``[Errno 2] ...``); for a reader that streams its file
    rather than :func:`read_bytes` it whole."""
    try:
        return Path(path).open("rb")
    except OSError as exc:
        raise error(unreadable(path, exc)) from None


def read_bytes(path: str | PathLike[str], error: type[Exception], *, what: str = "file",
               max_bytes: int | None = None) -> bytes:
    """The bytes of ``path``, at most ``max_bytes`` of them.

    Parameters
    ----------
    path
        File to read.
    error
        Exception type to raise (the caller's, e.g. ``ScenarioError``), with a message
        naming the file and what went wrong.
    what
        What the file is, for messages ("scenario file").
    max_bytes
        Size cap (bytes); default :func:`max_input_bytes`.
    """
    cap = max_input_bytes() if max_bytes is None else max_bytes
    p = Path(path)
    with open_input(p, error) as fh:
        try:
            data = fh.read(cap + 1)
        except OSError as exc:  # a folder on some platforms, an I/O error
            raise error(unreadable(p, exc)) from None
    if len(data) > cap:
        raise error(f"{what} {str(p)!r} is larger than the {cap}-byte limit for input "
                    f"files (set {_CAP_ENV} to raise it)")
    return data


def read_text(path: str | PathLike[str], error: type[Exception], *, what: str = "file",
              max_bytes: int | None = None) -> str:
    """The UTF-8 text of ``path`` (a leading BOM removed): :func:`read_bytes`, then
    :func:`decode_utf8`; failures as ``error``."""
    data = read_bytes(path, error, what=what, max_bytes=max_bytes)
    return decode_utf8(data, str(Path(path)), error, what=what)


def decode_utf8(data: bytes, name: str, error: type[Exception], *,
                what: str = "file") -> str:
    """``data`` as UTF-8 text (BOM removed), or ``error`` naming the line of the first
    byte that is not UTF-8."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise error(f"{what} {name!r}, line 1: UTF-16 text; save it as UTF-8")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise error(f"{what} {name!r}, line {line}: not UTF-8 text (byte "
                    f"0x{data[exc.start]:02x} at offset {exc.start}); save it as "
                    "UTF-8") from None


def parse_toml(text: str, name: str, error: type[Exception]) -> dict[str, Any]:
    """``tomllib.loads(text)``; every failure (bad syntax with its line and column, an
    integer of more than 4300 digits, nesting too deep) becomes ``error`` naming
    ``name``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{name}: not valid TOML: {exc}") from None
    except ValueError as exc:  # int() of a > 4300-digit integer
        raise error(f"{name}: not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{name}: not valid TOML: arrays or tables nested too deeply") from None


def read_toml(path: str | PathLike[str], error: type[Exception], *,
              what: str = "file") -> dict[str, Any]:
    """:func:`read_text` then :func:`parse_toml`, failures as ``error``."""
    return parse_toml(read_text(path, error, what=what), f"{what} {str(path)!r}", error)


def fsync_path(path: str | PathLike[str]) -> None:
    """``fsync`` a file or folder (a folder: so a rename in it is durable); a platform
    that cannot open folders is skipped."""
    flags = os.O_RDONLY
    if Path(path).is_dir():
        flags |= getattr(os, "O_DIRECTORY", 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _create_temporary(target: Path) -> tuple[int, Path]:
    """A new, empty file beside ``target`` and its descriptor.  Unlike
    ``tempfile.mkstemp`` (mode 0600) it is created with mode 0666 less the umask, the
    mode ``target`` gets when the file is renamed to it."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp"
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {str(target)!r}")


@contextlib.contextmanager
def atomic_write(path: str | PathLike[str], *, newline: str | None = "",
                 encoding: str = "utf-8") -> Iterator[IO[str]]:
    """A text file to write (``encoding``, UTF-8 by default); on a clean exit it is
    flushed, ``fsync``-ed and renamed to ``path`` (then the folder is ``fsync``-ed); on
    an error it is removed and ``path`` is untouched."""
    target = Path(path)
    fd, tmp = _create_temporary(target)
    try:
        with os.fdopen(fd, "w", encoding=encoding, newline=newline) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_path(target.parent)


def write_text(path: str | PathLike[str], text: str, *, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (:func:`atomic_write`), as it is (no line-end
    translation)."""
    with atomic_write(path, encoding=encoding) as fh:
        fh.write(text)


def finite_or_none(obj: Any) -> Any:
    """``obj`` with every NaN or ±inf float (also inside dicts, lists, tuples) replaced
    by None."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite_or_none(v) for v in obj]
    return obj


def json_text(obj: Any, *, indent: int | None = 2, default: Any = None) -> str:
    """Strict JSON text of ``obj`` and a newline: NaN and ±inf become ``null``."""
    return json.dumps(finite_or_none(obj), indent=indent, allow_nan=False,
                      default=default) + "\n"


def write_json(path: str | PathLike[str], obj: Any, *, default: Any = None) -> None:
    """Write :func:`json_text` of ``obj`` to ``path`` atomically."""
    write_text(path, json_text(obj, default=default))

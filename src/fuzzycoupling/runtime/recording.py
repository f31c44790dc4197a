"""Recording a servo run: every tick goes to a CSV file through a background writer.

The loop only appends a tuple to a bounded in-memory queue (``push`` never blocks:
when the queue is full, because the disk stalls, the record is dropped and counted).
``close()`` drains the queue before returning, so nothing pushed is lost on a normal
exit, an E-stop, or a lost device.

Formatting rows is Python work that holds the GIL (microseconds a row); done by the writer
thread it would take the GIL from the servo loop at random moments.  So the servo
loop formats rows itself in its slack, between the end of a tick's work and the
next deadline (:meth:`Recorder.service`), and hands the text over in chunks; the
writer thread then only writes (the write system call releases the GIL).  A
recorder whose owner never calls :meth:`~Recorder.service` formats in its thread.

File layout: ``#``-prefixed header lines ``# key: value`` (scenario name, package
version, start time, rate, device, safety limits, the scenario TOML as a JSON
string), one CSV header row, one row per tick, then ``#`` footer lines (end time,
records written, records dropped, the run summary as JSON).
"""

from __future__ import annotations

import csv
import datetime as _dt
import json
import math
import os
import threading
import time
from array import array
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, TextIO

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling import __version__
from fuzzycoupling.files import open_input
from fuzzycoupling.validate import invalid

__all__ = ["COLUMNS", "RECORDING_MAX_BYTES", "Recorder", "Recording", "RecordingError",
           "read_recording"]

#: Columns of a recording, one row per tick.
COLUMNS = (
    "tick",        # tick index k (t = k T)
    "t",           # scheduled time k T (s)
    "wall_t",      # tick start, s after the run's start
    "seq",         # sequence number of the sample used (-1: none yet)
    "sample_age",  # command sent − sample timestamp (s; one monotonic clock): the
                   # sample's age when the torque computed from it went out
    "fresh",       # 1 if the sample is new this tick
    "x_r",         # VE reference (rad)
    "x_i",         # device position from the sample (rad)
    "f_h",         # interaction force from the sample (N·m)
    "f_i",         # coupling output before the safety layer (N·m)
    "torque",      # command sent (N·m)
    "p", "i", "d", "delta",  # coupling components (N·m; δ dimensionless)
    "velocity",    # safety layer's velocity estimate (rad/s)
    "fault",       # latched fault bits (Fault)
)

Row = tuple[float | int, ...]


class Recorder:
    """Background CSV writer of one run.

    Parameters
    ----------
    path
        File to write (or None with ``sink``).
    header
        ``key -> value`` lines at the top (values JSON-encoded unless str).
    max_queue
        Records held in memory before ``push`` starts dropping.
    sink
        A text stream to write instead of ``path`` (tests use a stalling one).
    """

    def __init__(self, path: str | Path | None, header: Mapping[str, Any], *,
                 max_queue: int = 100_000, sink: TextIO | None = None,
                 flush_interval: float = 0.25) -> None:
        if max_queue < 1:
            raise ValueError(f"max_queue = {max_queue!r}: must be >= 1")
        if sink is None:
            if path is None:
                raise invalid("Recorder path", path, "a path when no sink is given")
            sink = Path(path).open("w", newline="", encoding="utf-8")
            self._owns = True
        else:
            self._owns = False
        self.path = None if path is None else Path(path)
        self._fh = sink
        self._queue: deque[Row] = deque()
        self._chunks: deque[tuple[str, int]] = deque()
        self._parts: list[str] = []
        self._parts_since = 0
        self._cooperative = False
        self._wake = threading.Event()
        self._max = max_queue
        self._flush_interval = flush_interval
        self._accepted = 0   # pushed and queued (the pushing thread's counter)
        self.dropped = 0
        self.written = 0     # the writer thread's counter
        self.error: str | None = None
        self._closing = threading.Event()
        self._footer: dict[str, Any] = {}
        head = {"fuzzycoupling": "servo recording", "version": __version__,
                "start_time": _dt.datetime.now(_dt.UTC).isoformat(), **header}
        self._head = "".join(f"# {k}: {_enc(v)}\n" for k, v in head.items())
        self._head += ",".join(COLUMNS) + "\n"
        self._thread = threading.Thread(target=self._run, name="fuzzycoupling-recorder",
                                        daemon=True)
        self._thread.start()

    def push(self, row: Row) -> None:
        """Queue one record; never blocks (drops and counts when ``max_queue`` records
        are waiting to be written)."""
        if self._accepted - self.written >= self._max:
            self.dropped += 1
        else:
            self._queue.append(row)
            self._accepted += 1

    def service(self, until_ns: int, *, chunk_rows: int = 256,
                chunk_age_ns: int = 100_000_000) -> int:
        """Format queued records in the calling thread until ``time.perf_counter_ns()``
        reaches ``until_ns`` (at least one row's worth may pass it), handing them to
        the writer in chunks of ``chunk_rows`` (or ``chunk_age_ns`` old).  From the
        first call on, the writer thread leaves formatting to the caller until
        :meth:`end_service`.  Returns the rows formatted."""
        self._cooperative = True
        q = self._queue
        parts = self._parts
        clock = time.perf_counter_ns
        n = 0
        now = clock()
        while q and now < until_ns:
            parts.append(",".join(map(repr, q.popleft())))
            n += 1
            now = clock()
        if parts:
            if not self._parts_since:
                self._parts_since = now
            if len(parts) >= chunk_rows or now - self._parts_since > chunk_age_ns:
                self._handoff()
        return n

    def _handoff(self) -> None:
        if self._parts:
            parts = self._parts
            self._parts = []
            self._parts_since = 0
            self._chunks.append(("\n".join(parts) + "\n", len(parts)))
            self._wake.set()

    def end_service(self) -> None:
        """Hand over what :meth:`service` formatted; the writer formats from now on."""
        self._handoff()
        self._cooperative = False
        self._wake.set()

    def close(self, footer: Mapping[str, Any] | None = None, *,
              timeout: float | None = None) -> None:
        """Write everything queued and the footer, then close the file."""
        if footer:
            self._footer.update(footer)
        self.end_service()
        self._closing.set()
        self._wake.set()
        self._thread.join(timeout)

    def _run(self) -> None:
        fh = self._fh
        q = self._queue
        chunks = self._chunks
        try:
            fh.write(self._head)
            last_flush = time.monotonic()
            while True:
                closing = self._closing.is_set()
                # read before looking at the chunks: end_service queues its last chunk
                # before it clears the flag, so rows are never written out of order
                cooperative = self._cooperative
                if chunks:
                    text, n = chunks.popleft()
                    fh.write(text)
                    self.written += n
                    continue
                if q and not cooperative:
                    n = 0
                    lines = []
                    while q and n < 512:
                        lines.append(",".join(map(repr, q.popleft())))
                        n += 1
                    fh.write("\n".join(lines) + "\n")
                    self.written += n
                    continue
                if closing:
                    break
                now = time.monotonic()
                if now - last_flush > self._flush_interval:
                    fh.flush()
                    last_flush = now
                self._wake.wait(self._flush_interval)
                self._wake.clear()
            foot = {"end_time": _dt.datetime.now(_dt.UTC).isoformat(),
                    "records": self.written, "dropped": self.dropped, **self._footer}
            fh.write("".join(f"# {k}: {_enc(v)}\n" for k, v in foot.items()))
            fh.flush()
        except Exception as exc:  # the loop must never see this; reported in the summary
            self.error = f"{type(exc).__name__}: {exc}"
        finally:
            if self._owns:
                try:
                    fh.close()
                except OSError as exc:
                    self.error = self.error or f"{type(exc).__name__}: {exc}"


def _enc(v: Any) -> str:
    return v if isinstance(v, str) and "\n" not in v else json.dumps(v, default=str)


def _dec(text: str) -> Any:
    try:
        return json.loads(text)
    except (json.JSONDecodeError, RecursionError):
        return text


@dataclass(frozen=True, eq=False)
class Recording:
    """A recording read back: header and footer ``key -> value``, one array per column."""

    header: dict[str, Any]
    footer: dict[str, Any]
    columns: dict[str, NDArray[np.float64]]

    @property
    def complete(self) -> bool:
        """The footer was written (the run ended through ``close``)."""
        return "records" in self.footer

    def __len__(self) -> int:
        return int(self.columns["tick"].shape[0])

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.columns[name]


class RecordingError(ValueError):
    """A file that is not a servo recording, or a damaged one (names the file and line)."""


#: Default size cap of a recording (bytes): an hour at 1 kHz is about 0.6 GB.
RECORDING_MAX_BYTES = 2 * 1024**3


def read_recording(path: str | Path, *, max_bytes: int = RECORDING_MAX_BYTES) -> Recording:
    """Parse a recording of at most ``max_bytes`` bytes, line by line; raises
    :class:`RecordingError` naming the file and line if it is not UTF-8, malformed, or
    its ticks are not whole numbers >= 0 in increasing order."""
    p = Path(path)
    with open_input(p, RecordingError) as fh:
        size = os.fstat(fh.fileno()).st_size
        if size > max_bytes:
            raise RecordingError(f"recording {str(p)!r} has {size} bytes, more than the "
                                 f"{max_bytes}-byte limit (max_bytes)")
        return _parse_recording(fh, str(p))


def _parse_recording(fh: BinaryIO, name: str) -> Recording:
    header: dict[str, Any] = {}
    footer: dict[str, Any] = {}
    values = array("d")
    names: list[str] | None = None
    for line_no, raw in enumerate(fh, start=1):
        if line_no == 1 and raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
            raise RecordingError(f"{name}, line 1: UTF-16 text; not a servo recording")
        try:
            line = raw.decode("utf-8").rstrip("\r\n")
        except UnicodeDecodeError:
            raise RecordingError(f"{name}, line {line_no}: not UTF-8 text") from None
        if line.startswith("#"):
            key, sep, value = line[1:].strip().partition(": ")
            if sep:
                (header if names is None else footer)[key] = _dec(value)
            continue
        if not line:
            continue
        try:
            cells = next(csv.reader([line]))
        except csv.Error as exc:
            raise RecordingError(f"{name}, line {line_no}: not CSV: {exc}") from None
        if names is None:
            names = cells
            if tuple(names) != COLUMNS:
                raise RecordingError(f"{name}, line {line_no}: columns {names[:20]} are "
                                     f"not a servo recording's {list(COLUMNS)}")
            continue
        if len(cells) != len(names):
            raise RecordingError(f"{name}, line {line_no}: {len(cells)} cells, expected "
                                 f"{len(names)}")
        try:
            row = [float(c) for c in cells]
        except ValueError:
            raise RecordingError(f"{name}, line {line_no}: not numbers: "
                                 f"{line[:200]!r}") from None
        tick = row[0]
        last = values[-len(COLUMNS)] if values else -1.0
        if not (math.isfinite(tick) and tick >= 0 and tick == math.floor(tick)
                and tick > last):
            raise RecordingError(f"{name}, line {line_no}: tick = {cells[0]!r}: ticks are "
                                 f"whole numbers >= 0 in increasing order (previous "
                                 f"{last:g})")
        values.extend(row)
    if names is None:
        raise RecordingError(f"{name}: no column header; not a servo recording")
    data = np.frombuffer(values, dtype=np.float64).reshape(-1, len(COLUMNS))
    return Recording(header, footer, {n: data[:, i].copy() for i, n in enumerate(COLUMNS)})

"""The wire format between the servo loop and a device (UDP datagrams or a serial byte
stream): fixed-size little-endian packets, a sample (device -> host, position and force
as f32) or a command (host -> device, torque as f32), each with a header, a sequence
number, a timestamp and a CRC-32.

``docs/packet-format.md`` is the specification: the byte layout, the flags, the
receiving rules and the resynchronization of sequence numbers.  This module
implements it; the layout constants below (:data:`MAGIC`, the structs, the sizes)
are the code's side of the same table.

Decoding never raises: a malformed or stale packet, or one with a reserved flag bit
set, is dropped and counted in :class:`DropCounts` under the reason it failed.
Encoding a reserved flag bit raises ``ValueError``.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, fields

from fuzzycoupling.validate import invalid

__all__ = [
    "COMMAND_FLAGS",
    "COMMAND_SIZE",
    "FLAG_ESTOP",
    "KIND_COMMAND",
    "KIND_SAMPLE",
    "MAGIC",
    "RESYNC_AFTER",
    "RESYNC_MAX_GAP",
    "SAMPLE_FLAGS",
    "SAMPLE_SIZE",
    "VERSION",
    "Command",
    "DropCounts",
    "PacketDecoder",
    "Sample",
    "StreamDecoder",
    "encode_command",
    "encode_sample",
]

MAGIC = b"FZCP"
VERSION = 1
KIND_SAMPLE = 1
KIND_COMMAND = 2
#: Command flag: the host is stopping; the device should hold zero torque.
FLAG_ESTOP = 0x0001
#: Flag bits a sample may carry (none is defined: all 16 are reserved, must be 0).
SAMPLE_FLAGS = 0x0000
#: Flag bits a command may carry (bit 0, E-stop; bits 1-15 reserved, must be 0).
COMMAND_FLAGS = FLAG_ESTOP
#: Consecutive stale packets of a new increasing numbering that resynchronize.
RESYNC_AFTER = 8
#: Largest step between two of those packets (packets lost in between).
RESYNC_MAX_GAP = 1024

_HEADER = struct.Struct("<4sBBHIQ")
_SAMPLE_BODY = struct.Struct("<4sBBHIQff")
_COMMAND_BODY = struct.Struct("<4sBBHIQf")
_CRC = struct.Struct("<I")
SAMPLE_SIZE = _SAMPLE_BODY.size + _CRC.size
COMMAND_SIZE = _COMMAND_BODY.size + _CRC.size
_SIZES = {KIND_SAMPLE: SAMPLE_SIZE, KIND_COMMAND: COMMAND_SIZE}
_ALLOWED_FLAGS = {KIND_SAMPLE: SAMPLE_FLAGS, KIND_COMMAND: COMMAND_FLAGS}
_U32 = 1 << 32


@dataclass(frozen=True, slots=True)
class Sample:
    """One device reading: joint position (rad), interaction force (joint torque, N·m)."""

    seq: int
    timestamp_ns: int
    position: float
    force: float
    flags: int = 0


@dataclass(frozen=True, slots=True)
class Command:
    """One torque command (N·m) to the device."""

    seq: int
    timestamp_ns: int
    torque: float
    flags: int = 0


def _finish(body: bytes) -> bytes:
    return body + _CRC.pack(zlib.crc32(body))


def _check_flags(what: str, flags: int, allowed: int) -> int:
    if flags & ~allowed:
        # the value in hex, not repr: the format of validate.invalid otherwise
        raise ValueError(f"{what}.flags = {flags:#06x}: must be within the allowed bits "
                         f"{allowed:#06x} (reserved bits set)")
    return flags


def encode_sample(s: Sample) -> bytes:
    """The 32-byte packet of a sample; ``ValueError`` if a reserved flag bit is set."""
    flags = _check_flags("Sample", s.flags, SAMPLE_FLAGS)
    return _finish(_SAMPLE_BODY.pack(MAGIC, VERSION, KIND_SAMPLE, flags,
                                     s.seq % _U32, s.timestamp_ns & 0xFFFFFFFFFFFFFFFF,
                                     s.position, s.force))


def encode_command(c: Command) -> bytes:
    """The 28-byte packet of a command; ``ValueError`` if a reserved flag bit is set."""
    flags = _check_flags("Command", c.flags, COMMAND_FLAGS)
    return _finish(_COMMAND_BODY.pack(MAGIC, VERSION, KIND_COMMAND, flags,
                                      c.seq % _U32, c.timestamp_ns & 0xFFFFFFFFFFFFFFFF,
                                      c.torque))


@dataclass
class DropCounts:
    """Packets dropped, by reason (mutable counters)."""

    short: int = 0          # fewer bytes than the header or the kind's size
    long: int = 0           # a datagram with bytes after the CRC
    magic: int = 0          # not starting with MAGIC (stream: one per resync)
    version: int = 0        # unknown version
    kind: int = 0           # unknown kind, or not the kind this receiver expects
    crc: int = 0            # CRC mismatch
    flags: int = 0          # a reserved flag bit set
    duplicate: int = 0      # sequence number already accepted
    out_of_order: int = 0   # older than the newest accepted

    @property
    def total(self) -> int:
        """All drops."""
        return sum(self.as_dict().values())

    def as_dict(self) -> dict[str, int]:
        """Reason -> count."""
        return {f.name: int(getattr(self, f.name)) for f in fields(self)}


def _parse(data: bytes | bytearray | memoryview) -> Sample | Command:
    """A packet whose size, magic, version and CRC have been checked."""
    if len(data) == SAMPLE_SIZE:
        _, _, _, flags, seq, ts, pos, force = _SAMPLE_BODY.unpack_from(data)
        return Sample(seq, ts, pos, force, flags)
    _, _, _, flags, seq, ts, torque = _COMMAND_BODY.unpack_from(data)
    return Command(seq, ts, torque, flags)


class _Sequencer:
    """Accepts strictly increasing sequence numbers in serial-number arithmetic
    (RFC 1982): ``seq`` is newer than ``last`` when ``(seq - last) mod 2**32`` lies in
    [1, 2**31).  Resynchronizes after :data:`RESYNC_AFTER` stale packets far behind
    (more than :data:`RESYNC_MAX_GAP`) that form an increasing run (steps 1 to
    :data:`RESYNC_MAX_GAP`)."""

    def __init__(self) -> None:
        self.last: int | None = None
        self.resyncs = 0
        self._run_last: int | None = None
        self._run_len = 0

    def check(self, seq: int, counts: DropCounts) -> bool:
        if self.last is not None:
            d = (seq - self.last) % _U32
            if d == 0:
                counts.duplicate += 1
                return False
            if d >= _U32 // 2:
                return self._stale(seq, counts)
        self.last = seq
        self._run_last = None
        self._run_len = 0
        return True

    def _stale(self, seq: int, counts: DropCounts) -> bool:
        behind = (self.last - seq) % _U32 if self.last is not None else 0
        if behind <= RESYNC_MAX_GAP:  # merely reordered: never a reason to resync
            self._run_last = None
            self._run_len = 0
            counts.out_of_order += 1
            return False
        step = None if self._run_last is None else (seq - self._run_last) % _U32
        self._run_len = self._run_len + 1 if step and step <= RESYNC_MAX_GAP else 1
        self._run_last = seq
        if self._run_len < RESYNC_AFTER:
            counts.out_of_order += 1
            return False
        self.resyncs += 1
        self.last = seq
        self._run_last = None
        self._run_len = 0
        return True


class PacketDecoder:
    """Decoder for whole datagrams of one expected kind.

    Parameters
    ----------
    expect
        ``KIND_SAMPLE`` (a host reading a device) or ``KIND_COMMAND`` (a device).
    """

    def __init__(self, expect: int) -> None:
        if expect not in _SIZES:
            raise invalid("expect", expect, f"KIND_SAMPLE ({KIND_SAMPLE}) or "
                          f"KIND_COMMAND ({KIND_COMMAND})")
        self.expect = expect
        self.counts = DropCounts()
        self._seq = _Sequencer()

    def reset(self) -> None:
        """Forget the sequence history (a device reconnected); counts are kept."""
        self._seq = _Sequencer()

    def decode(self, data: bytes | bytearray | memoryview) -> Sample | Command | None:
        """The packet in ``data``, or None (dropped and counted)."""
        c = self.counts
        n = len(data)
        if n < _HEADER.size:
            c.short += 1
            return None
        if bytes(data[:4]) != MAGIC:
            c.magic += 1
            return None
        if data[4] != VERSION:
            c.version += 1
            return None
        if data[5] != self.expect:
            c.kind += 1
            return None
        size = _SIZES[self.expect]
        if n < size:
            c.short += 1
            return None
        if n > size:
            c.long += 1
            return None
        if zlib.crc32(data[:size - 4]) != _CRC.unpack_from(data, size - 4)[0]:
            c.crc += 1
            return None
        pkt = _parse(data)
        if pkt.flags & ~_ALLOWED_FLAGS[self.expect]:
            c.flags += 1
            return None
        if not self._seq.check(pkt.seq, c):
            return None
        return pkt

    @property
    def resyncs(self) -> int:
        """Times the sequence numbering was resynchronized (``docs/packet-format.md``)."""
        return self._seq.resyncs


class StreamDecoder:
    """Decoder for a byte stream (serial line): finds packets by their magic, checks
    them as :class:`PacketDecoder` does, and resynchronizes after garbage.

    A packet cut short in the stream is followed by other bytes, so it shows up as a
    CRC mismatch (counted under ``crc``); bytes skipped while looking for the magic
    count once per run under ``magic``.
    """

    def __init__(self, expect: int, *, max_buffer: int = 1 << 16) -> None:
        self._datagram = PacketDecoder(expect)
        self.counts = self._datagram.counts
        self._buf = bytearray()
        self._max = max_buffer

    def reset(self) -> None:
        """Forget the sequence history and any partial packet."""
        self._datagram.reset()
        self._buf.clear()

    @property
    def resyncs(self) -> int:
        """Times the sequence numbering was resynchronized."""
        return self._datagram.resyncs

    def feed(self, data: bytes | bytearray) -> list[Sample | Command]:
        """Append ``data``; return the packets completed and accepted, oldest first."""
        buf = self._buf
        buf += data
        c = self.counts
        expect = self._datagram.expect
        size = _SIZES[expect]
        out: list[Sample | Command] = []
        while True:
            i = buf.find(MAGIC)
            if i < 0:
                # keep a tail that may be the start of a magic
                keep = 3 if len(buf) >= 3 else len(buf)
                if len(buf) > keep:
                    c.magic += 1
                    del buf[:len(buf) - keep]
                break
            if i > 0:
                c.magic += 1
                del buf[:i]
            if len(buf) < 6:
                break
            if buf[4] != VERSION:
                c.version += 1
                del buf[:1]
                continue
            if buf[5] != expect:
                c.kind += 1
                del buf[:1]
                continue
            if len(buf) < size:
                break
            pkt_bytes = bytes(buf[:size])
            if zlib.crc32(pkt_bytes[:size - 4]) != _CRC.unpack_from(pkt_bytes, size - 4)[0]:
                c.crc += 1
                del buf[:1]
                continue
            del buf[:size]
            pkt = _parse(pkt_bytes)
            if pkt.flags & ~_ALLOWED_FLAGS[expect]:
                c.flags += 1
            elif self._datagram._seq.check(pkt.seq, c):
                out.append(pkt)
        if len(buf) > self._max:  # cannot happen with a bounded packet size; belt and braces
            c.magic += 1
            buf.clear()
        return out

"""Packet codec: round trips, and every malformed kind dropped and counted (never raised)."""

from __future__ import annotations

import math
import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzycoupling.runtime import (
    Command,
    PacketDecoder,
    Sample,
    StreamDecoder,
    encode_command,
    encode_sample,
)
from fuzzycoupling.runtime.packet import COMMAND_SIZE, KIND_COMMAND, KIND_SAMPLE, SAMPLE_SIZE
from strategies import packet_commands, packet_samples


@given(packet_samples())
def test_sample_round_trip(s: Sample) -> None:
    data = encode_sample(s)
    assert len(data) == SAMPLE_SIZE == 32
    assert PacketDecoder(KIND_SAMPLE).decode(data) == s


@given(packet_commands())
def test_command_round_trip(c: Command) -> None:
    data = encode_command(c)
    assert len(data) == COMMAND_SIZE == 28
    assert PacketDecoder(KIND_COMMAND).decode(data) == c


@given(st.lists(packet_samples(), max_size=20), st.lists(st.integers(1, 40), max_size=20))
def test_stream_round_trip_any_chunking(ss: list[Sample], cuts: list[int]) -> None:
    # strictly increasing sequence numbers, so none is dropped as stale
    ss = [Sample(i + 1, s.timestamp_ns, s.position, s.force, s.flags) for i, s in enumerate(ss)]
    blob = b"".join(encode_sample(s) for s in ss)
    dec = StreamDecoder(KIND_SAMPLE)
    out = []
    pos = 0
    for c in [*cuts, len(blob)]:
        out += dec.feed(blob[pos:pos + c])
        pos += c
    out += dec.feed(blob[pos:])
    assert out == ss
    assert dec.counts.total == 0


def test_layout_is_documented_struct() -> None:
    s = Sample(7, 123456789, 1.5, -0.25, 0)
    data = encode_sample(s)
    magic, ver, kind, flags, seq, ts, x, f, crc = struct.unpack("<4sBBHIQffI", data)
    assert (magic, ver, kind, flags, seq, ts, x, f) == (b"FZCP", 1, 1, 0, 7, 123456789, 1.5,
                                                         -0.25)
    import zlib
    assert crc == zlib.crc32(data[:-4])


def _bad(good: bytes) -> dict[str, bytes]:
    b = bytearray(good)
    crc = bytearray(good)
    crc[21] ^= 0x01
    ver = bytearray(good)
    ver[4] = 2
    kind = bytearray(good)
    kind[5] = 9
    magic = bytearray(good)
    magic[0] = ord("X")
    return {"short": bytes(b[:10]), "short_payload": bytes(b[:-1]), "long": bytes(b) + b"\0",
            "crc": bytes(crc), "version": bytes(ver), "kind": bytes(kind),
            "magic": bytes(magic)}


@pytest.mark.parametrize("what", ["short", "short_payload", "long", "crc", "version", "kind",
                                  "magic"])
def test_malformed_datagram_dropped_and_counted(what: str) -> None:
    dec = PacketDecoder(KIND_SAMPLE)
    bad = _bad(encode_sample(Sample(1, 0, 0.0, 0.0)))[what]
    assert dec.decode(bad) is None
    reason = "short" if what == "short_payload" else what
    assert dec.counts.as_dict()[reason] == 1
    assert dec.counts.total == 1


def test_duplicate_and_out_of_order_dropped_and_counted() -> None:
    dec = PacketDecoder(KIND_SAMPLE)
    p = [encode_sample(Sample(n, n, 0.0, 0.0)) for n in (5, 5, 4, 6)]
    got = [dec.decode(x) for x in p]
    assert [g.seq if g else None for g in got] == [5, None, None, 6]
    assert (dec.counts.duplicate, dec.counts.out_of_order) == (1, 1)


def test_sequence_wraps_around() -> None:
    dec = PacketDecoder(KIND_SAMPLE)
    for seq in (2**32 - 2, 2**32 - 1, 0, 1):
        assert dec.decode(encode_sample(Sample(seq, 0, 0.0, 0.0))) is not None


def test_non_finite_payload_is_carried_not_raised() -> None:
    s = PacketDecoder(KIND_SAMPLE).decode(encode_sample(Sample(1, 0, math.nan, math.inf)))
    assert isinstance(s, Sample) and math.isnan(s.position) and s.force == math.inf


@given(st.binary(max_size=200))
def test_random_bytes_never_raise(data: bytes) -> None:
    PacketDecoder(KIND_SAMPLE).decode(data)
    StreamDecoder(KIND_SAMPLE).feed(data)


def test_stream_resyncs_after_garbage() -> None:
    dec = StreamDecoder(KIND_SAMPLE)
    good = [encode_sample(Sample(n, 0, float(n), 0.0)) for n in (1, 2, 3)]
    bad = _bad(good[1])
    blob = (b"noise" + good[0] + bad["crc"] + b"FZ" + bad["version"] + good[1][:7]
            + good[2])
    out = dec.feed(blob)
    assert [s.seq for s in out] == [1, 3]
    assert dec.counts.crc >= 1 and dec.counts.version >= 1 and dec.counts.magic >= 1

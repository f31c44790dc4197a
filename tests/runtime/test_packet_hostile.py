"""Hostile packets: reserved flag bits, sequence jumps and sender restarts, random
datagrams and streams.  Decoding never raises; resynchronization is bounded."""

from __future__ import annotations

import itertools
import random
import struct
import zlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzycoupling.runtime import (
    Command,
    PacketDecoder,
    Sample,
    StreamDecoder,
    encode_command,
    encode_sample,
)
from fuzzycoupling.runtime.packet import (
    FLAG_ESTOP,
    KIND_COMMAND,
    KIND_SAMPLE,
    RESYNC_AFTER,
    RESYNC_MAX_GAP,
)


def _forged(kind: int, seq: int, flags: int = 0) -> bytes:
    """A CRC-valid packet with any flags (the encoders refuse reserved bits)."""
    if kind == KIND_SAMPLE:
        body = struct.pack("<4sBBHIQff", b"FZCP", 1, kind, flags, seq % 2**32, 0, 0.5, 0.0)
    else:
        body = struct.pack("<4sBBHIQf", b"FZCP", 1, kind, flags, seq % 2**32, 0, 0.5)
    return body + struct.pack("<I", zlib.crc32(body))


def _sample(seq: int) -> bytes:
    return encode_sample(Sample(seq % 2**32, seq, float(seq), 0.0))


@pytest.mark.parametrize(("kind", "flags"), [(KIND_SAMPLE, 0x0001), (KIND_SAMPLE, 0x8000),
                                             (KIND_COMMAND, 0x0002), (KIND_COMMAND, 0xFFFF)])
@pytest.mark.parametrize("stream", [False, True])
def test_reserved_flags_rejected(kind: int, flags: int, stream: bool) -> None:
    data = _forged(kind, 1, flags) + _forged(kind, 2)
    if stream:
        dec = StreamDecoder(kind)
        got = dec.feed(data)
    else:
        dec0 = PacketDecoder(kind)
        got = [p for p in (dec0.decode(data[:len(data) // 2]),
                           dec0.decode(data[len(data) // 2:])) if p is not None]
        dec = dec0  # type: ignore[assignment]
    assert [p.seq for p in got] == [2]
    assert dec.counts.flags == 1 and dec.counts.total == 1


def test_defined_flags_accepted_and_encoders_refuse_reserved() -> None:
    c = PacketDecoder(KIND_COMMAND).decode(encode_command(Command(1, 0, 0.0, FLAG_ESTOP)))
    assert c is not None and c.flags == FLAG_ESTOP
    with pytest.raises(ValueError, match=r"^Command\.flags = 0x0002: must be within the "
                                         r"allowed bits 0x0001 \(reserved bits set\)$"):
        encode_command(Command(1, 0, 0.0, 0x0002))
    with pytest.raises(ValueError, match=r"^Sample\.flags = 0x0001: must be within the allowed "
                                         r"bits "
                                         r"0x0000 \(reserved bits set\)$"):
        encode_sample(Sample(1, 0, 0.0, 0.0, 1))


@pytest.mark.parametrize("stream", [False, True])
def test_one_forged_jump_costs_a_bounded_number_of_packets(stream: bool) -> None:
    """A single CRC-valid packet at last + 2^31 - 1 no longer blocks the genuine
    stream for 2^31 packets: it resynchronizes after RESYNC_AFTER of them."""
    dec = StreamDecoder(KIND_SAMPLE) if stream else PacketDecoder(KIND_SAMPLE)

    def feed(b: bytes) -> list[int]:
        if isinstance(dec, StreamDecoder):
            return [p.seq for p in dec.feed(b)]
        p = dec.decode(b)
        return [] if p is None else [p.seq]

    accepted: list[int] = []
    for n in range(1, 11):
        accepted += feed(_sample(n))
    accepted += feed(_sample(10 + 2**31 - 1))  # the forged jump is accepted once
    genuine = list(range(11, 100_011))
    for n in genuine:
        accepted += feed(_sample(n))
    got = set(accepted)
    dropped = [n for n in genuine if n not in got]
    assert dropped == genuine[:RESYNC_AFTER - 1]
    assert dec.resyncs == 1
    assert dec.counts.out_of_order == RESYNC_AFTER - 1


@pytest.mark.parametrize("lost", [0, 1, RESYNC_MAX_GAP - 1])
def test_sender_restarting_at_zero_is_followed(lost: int) -> None:
    dec = PacketDecoder(KIND_SAMPLE)
    for n in range(1, 50_001):
        assert dec.decode(_sample(n)) is not None
    restart = [k * (lost + 1) for k in range(100)]  # a device rebooted, some lost
    got = [dec.decode(_sample(n)) for n in restart]
    assert all(g is None for g in got[:RESYNC_AFTER - 1])
    assert all(g is not None for g in got[RESYNC_AFTER - 1:])
    assert dec.resyncs == 1


def test_isolated_stale_packets_do_not_resync() -> None:
    """Reordered or replayed old packets between genuine ones never resynchronize,
    nor do repeats of one old number or old numbers far apart."""
    dec = PacketDecoder(KIND_SAMPLE)
    for n in range(1000, 1100):
        dec.decode(_sample(n))
        dec.decode(_sample(n - 50))  # a late duplicate of an older packet
    for _ in range(3 * RESYNC_AFTER):
        dec.decode(_sample(5))  # the same old packet replayed
    for k in range(3 * RESYNC_AFTER):
        dec.decode(_sample(1000 - 2**30 + k * (RESYNC_MAX_GAP + 1)))  # old, far apart
    assert dec.resyncs == 0
    assert dec.decode(_sample(1100)) is not None


@given(st.lists(st.integers(0, 2**32 - 1), max_size=60))
def test_any_sequence_never_raises_and_accepts_increasing(seqs: list[int]) -> None:
    dec = PacketDecoder(KIND_SAMPLE)
    accepted: list[int] = []
    for s in seqs:
        p = dec.decode(_sample(s))
        if p is not None:
            accepted.append(p.seq)
    assert len(accepted) + dec.counts.total == len(seqs)
    steps = [(b - a) % 2**32 for a, b in itertools.pairwise(accepted)]
    assert sum(1 for d in steps if not 1 <= d < 2**31) <= dec.resyncs


@given(st.binary(max_size=64), st.integers(0, 31), st.integers(1, 255))
@settings(max_examples=200)
def test_flipped_byte_in_a_good_packet_is_dropped(prefix: bytes, pos: int, x: int) -> None:
    good = _sample(7)
    bad = bytearray(good)
    bad[pos] ^= x
    dec = StreamDecoder(KIND_SAMPLE)
    got = dec.feed(prefix + bytes(bad) + _sample(8))
    assert [p.seq for p in got][-1:] == [8]
    assert all(p.seq in (7, 8) or prefix for p in got)


def test_random_datagrams_and_stream_fuzz() -> None:
    """20k random and mutated datagrams, and a 256 kB random stream: nothing raises,
    every accepted packet is CRC-valid with allowed flags."""
    rng = random.Random(7)
    good = [_sample(n) for n in range(1, 200)]
    dec = PacketDecoder(KIND_SAMPLE)
    accepted = 0
    for _ in range(20_000):
        b = bytearray(rng.choice(good))
        for _ in range(rng.randrange(0, 3)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        if rng.random() < 0.3:
            b = bytearray(rng.randbytes(rng.randrange(0, 64)))
        p = dec.decode(bytes(b))
        if p is not None:
            accepted += 1
            assert p.flags == 0
    stream = StreamDecoder(KIND_SAMPLE)
    blob = bytearray(rng.randbytes(256 * 1024))
    for i in range(0, len(blob) - 32, 997):
        blob[i:i + 32] = good[i % len(good)]
    for i in range(0, len(blob), 4096):
        for p in stream.feed(bytes(blob[i:i + 4096])):
            assert p.flags == 0
    assert accepted > 0 and stream.counts.total > 0


@pytest.mark.parametrize("spread", [3, 50, RESYNC_MAX_GAP])
def test_jitter_reordering_never_resyncs(spread: int) -> None:
    """Packets sent in order and delivered with random delays up to ``spread`` sample
    periods: the accepted ones strictly increase and no resynchronization happens."""
    rng = random.Random(spread)
    arrival = sorted((n + rng.uniform(0, spread), n) for n in range(1, 20_001))
    dec = PacketDecoder(KIND_SAMPLE)
    got = [p.seq for _, n in arrival if (p := dec.decode(_sample(n))) is not None]
    assert dec.resyncs == 0
    assert all(b > a for a, b in itertools.pairwise(got))

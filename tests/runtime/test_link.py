"""The impaired link, driven by counts and given instants (no clock, no sockets)."""

from __future__ import annotations

import math

import pytest

from fuzzycoupling.runtime import (
    ImpairedLink,
    Impairments,
    PacketDecoder,
    Sample,
    encode_sample,
)
from fuzzycoupling.runtime.packet import KIND_SAMPLE

MS = 1_000_000  # ns


def _sample(seq: int, t_ns: int = 0) -> Sample:
    return Sample(seq, t_ns, 0.5, 0.25, 0)


def test_nothing_happens_before_the_first_command() -> None:
    link = ImpairedLink(Impairments(nan_at=0.0))
    assert not link.started
    assert link.carry(_sample(1), 5 * MS).force == 0.25
    link.command_received(7 * MS)
    assert link.started and link.origin_ns == 7 * MS and link.commands == 1
    assert math.isnan(link.carry(_sample(2), 7 * MS).force)


def test_nan_at_command_is_the_next_sample_once_the_count_is_reached() -> None:
    link = ImpairedLink(Impairments(nan_at_command=3))
    forces = []
    for k in range(6):
        link.command_received(k * MS)
        forces.append(link.carry(_sample(k), k * MS).force)
    assert [math.isnan(f) for f in forces] == [False, False, True, False, False, False]
    assert link.nan_sent


def test_nan_at_time_counts_from_the_first_command() -> None:
    link = ImpairedLink(Impairments(nan_at=0.010))
    link.command_received(100 * MS)
    assert link.carry(_sample(1), 109 * MS).force == 0.25
    assert math.isnan(link.carry(_sample(2), 110 * MS).force)
    assert link.carry(_sample(3), 111 * MS).force == 0.25


def test_spike_at_command_holds_samples_to_its_end() -> None:
    link = ImpairedLink(Impairments(delay=0.002, spike_at_command=2, spike_duration=0.05))
    link.command_received(0)
    assert link.release_ns(_sample(1, 10 * MS), 10 * MS) == 12 * MS  # delay only
    link.command_received(20 * MS)  # the second command starts the spike
    assert link.spike_start_ns == 20 * MS
    assert link.release_ns(_sample(2, 30 * MS), 30 * MS) == 70 * MS  # held to 20 + 50
    assert link.release_ns(_sample(3, 69 * MS), 69 * MS) == 71 * MS  # delay beyond it
    assert link.release_ns(_sample(4, 70 * MS), 70 * MS) == 72 * MS  # spike over


def test_jitter_stays_in_its_window_and_loss_has_its_rate() -> None:
    link = ImpairedLink(Impairments(delay=0.001, jitter=0.0005, loss=0.2, seed=3))
    rel = [link.release_ns(_sample(k, 0), 0) for k in range(20_000)]
    assert min(rel) >= MS and max(rel) <= MS + MS // 2
    assert len(set(rel)) > 1000  # it does jitter
    n = 20_000
    lost = sum(link.loses() for _ in range(n))
    # binomial: 5 standard deviations of n·p(1−p)
    assert abs(lost - 0.2 * n) <= 5 * math.sqrt(n * 0.2 * 0.8)
    assert not any(ImpairedLink(Impairments()).loses() for _ in range(1000))


def test_same_seed_same_choices() -> None:
    def run(seed: int) -> list[object]:
        link = ImpairedLink(Impairments(jitter=0.001, loss=0.5, seed=seed))
        link.last_packet = encode_sample(_sample(1))
        return [(link.loses(), link.release_ns(_sample(k), 0), link.garbage())
                for k in range(200)]

    assert run(1) == run(1) != run(2)


def test_no_garbage_packet_decodes_as_a_new_sample() -> None:
    link = ImpairedLink(Impairments(garbage_rate=1000.0, seed=5))
    assert link.garbage_period_ns == MS
    dec = PacketDecoder(KIND_SAMPLE)
    last = encode_sample(_sample(7))
    assert dec.decode(last) is not None
    link.last_packet = last
    accepted = [p for _ in range(3000) if (p := dec.decode(link.garbage())) is not None]
    assert accepted == []
    assert sum(dec.counts.as_dict().values()) == 3000


@pytest.mark.parametrize("bad", [{"loss": 1.0}, {"delay": -1.0}, {"nan_at_command": 0},
                                 {"spike_at": math.inf}])
def test_impairments_refuse_bad_values(bad: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        Impairments(**bad)  # type: ignore[arg-type]

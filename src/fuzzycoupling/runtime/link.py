"""The impaired link between the simulated device and its client: feedback delay,
jitter, packet loss, a delay spike, a NaN force sample, and garbage packets.

:class:`Impairments` says what the link does; :class:`ImpairedLink` does it, one
packet at a time, for the device server.  The link reads no clock: every instant
(``perf_counter_ns``) is given to it, and the count-keyed impairments follow the
commands it has been told of, so a test drives it by counts alone.  One random
stream (seeded) makes every choice, in the order the server asks for them.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from fuzzycoupling.runtime.packet import MAGIC, Sample
from fuzzycoupling.validate import invalid

__all__ = ["ImpairedLink", "Impairments"]


@dataclass(frozen=True)
class Impairments:
    """What the link does to the samples (and commands).

    Parameters
    ----------
    delay
        Feedback delay added to every sample (s), >= 0 (the paper's 0.1 s).
    jitter
        Extra delay drawn uniformly from [0, jitter] per sample (s); reorders.
    loss
        Probability that a packet (either direction) is lost, in [0, 1).
    spike_at, spike_duration
        Samples sent in [spike_at, spike_at + spike_duration) (s after the first
        command) are held until its end: a delay spike.  None = no spike.
    nan_at
        The first sample at or after this time (s after the first command) carries a
        NaN force.  None = never.
    spike_at_command, nan_at_command
        The same, keyed to a count instead of a time: the spike starts, or the NaN
        sample is the next one sent, once the n-th command (n >= 1) has been
        received.  The client's hello on connect is command 1, and the servo's tick k
        sends command k + 2 while no tick is skipped.  Tests use these: what the
        servo controls, not the wall clock.

    The origin of the time-keyed impairments is the arrival of the first command
    (the hello); no sample is sent before it.
    garbage_rate
        Garbage packets per second sent to the client (random bytes, bad CRC, wrong
        version, truncated, replayed and stale sequence numbers).
    seed
        Seed of the random choices.
    """

    delay: float = 0.0
    jitter: float = 0.0
    loss: float = 0.0
    spike_at: float | None = None
    spike_duration: float = 0.05
    nan_at: float | None = None
    garbage_rate: float = 0.0
    seed: int = 0
    spike_at_command: int | None = None
    nan_at_command: int | None = None

    def __post_init__(self) -> None:
        for name in ("delay", "jitter", "spike_duration", "garbage_rate"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise invalid(name, v, "a finite number >= 0")
        if not (isinstance(self.loss, int | float) and 0.0 <= self.loss < 1.0):
            raise invalid("loss", self.loss, "in [0, 1)")
        for name in ("spike_at", "nan_at"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, int | float) and math.isfinite(v)
                                      and v >= 0):
                raise invalid(name, v, "None or a number >= 0 (s)")
        for name in ("spike_at_command", "nan_at_command"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
                raise invalid(name, v, "None or a whole number >= 1")


class ImpairedLink:
    """One serving run of :class:`Impairments`: what happens to each packet.

    ``rng`` is the random stream (default: seeded with ``impairments.seed``); the
    server passes its own so that successive runs continue one stream.
    """

    def __init__(self, impairments: Impairments, rng: random.Random | None = None) -> None:
        imp = impairments
        self.impairments = imp
        self._rng = random.Random(imp.seed) if rng is None else rng
        self._delay_ns = round(imp.delay * 1e9)
        self._jitter_ns = round(imp.jitter * 1e9)
        self._spike_ns = round(imp.spike_duration * 1e9)
        #: ns between garbage packets (0: none)
        self.garbage_period_ns = round(1e9 / imp.garbage_rate) if imp.garbage_rate > 0 else 0
        #: commands that got through so far
        self.commands = 0
        #: arrival of the first command: the origin of the time-keyed impairments
        self.origin_ns: int | None = None
        #: start of the delay spike (None: not (yet) scheduled)
        self.spike_start_ns: int | None = None
        self._nan_pending = imp.nan_at is not None or imp.nan_at_command is not None
        #: whether the NaN sample has gone out
        self.nan_sent = False
        #: the last sample packet encoded (the stuff of replayed and damaged garbage)
        self.last_packet: bytes | None = None

    @property
    def started(self) -> bool:
        """Whether a command has arrived (samples flow only from then)."""
        return self.origin_ns is not None

    def loses(self) -> bool:
        """Whether the link loses the next packet (either direction)."""
        loss = self.impairments.loss
        return bool(loss) and self._rng.random() < loss

    def command_received(self, now_ns: int) -> None:
        """A command got through at ``now_ns``: count it, and start what it triggers."""
        imp = self.impairments
        self.commands += 1
        if self.origin_ns is None:
            self.origin_ns = now_ns
            if imp.spike_at is not None:
                self.spike_start_ns = now_ns + round(imp.spike_at * 1e9)
        if (self.spike_start_ns is None and imp.spike_at_command is not None
                and self.commands >= imp.spike_at_command):
            self.spike_start_ns = now_ns

    def carry(self, sample: Sample, now_ns: int) -> Sample:
        """``sample`` as the link delivers it: with a NaN force once that is due."""
        if not self._nan_pending or self.origin_ns is None:
            return sample
        imp = self.impairments
        since = (now_ns - self.origin_ns) * 1e-9
        due = ((imp.nan_at is not None and since >= imp.nan_at)
               or (imp.nan_at_command is not None and self.commands >= imp.nan_at_command))
        if not due:
            return sample
        self._nan_pending = False
        self.nan_sent = True
        return Sample(sample.seq, sample.timestamp_ns, sample.position, math.nan,
                      sample.flags)

    def release_ns(self, sample: Sample, now_ns: int) -> int:
        """When a sample sent at ``now_ns`` reaches the client: the feedback delay from
        the instant sampled, plus jitter, held to the end of a delay spike."""
        rel = sample.timestamp_ns + self._delay_ns
        if self._jitter_ns:
            rel += self._rng.randrange(self._jitter_ns + 1)
        s0 = self.spike_start_ns
        if s0 is not None:
            s1 = s0 + self._spike_ns
            if s0 <= now_ns < s1:
                rel = max(rel, s1)
        return rel

    def garbage(self) -> bytes:
        """One garbage packet: random bytes, or the last sample with a bad CRC, an
        unknown version, truncated, replayed, or a magic number and random rest."""
        r = self._rng
        last = self.last_packet
        kind = r.randrange(6)
        if kind == 0 or last is None:
            return bytes(r.randrange(256) for _ in range(r.randrange(1, 64)))
        if kind == 1:  # bad CRC
            b = bytearray(last)
            b[-1] ^= 0xFF
            return bytes(b)
        if kind == 2:  # unknown version
            b = bytearray(last)
            b[4] = 99
            return bytes(b)
        if kind == 3:  # truncated
            return last[:r.randrange(1, len(last))]
        if kind == 4:  # replayed (duplicate sequence number)
            return last
        return MAGIC + bytes(r.randrange(256) for _ in range(28))

"""The simulated device as a server: a scenario's test bed stepped in real time, speaking
the packet format over UDP or a serial line (a real port, or a pseudo-terminal it
creates), through an :class:`~fuzzycoupling.runtime.link.ImpairedLink` (feedback delay,
jitter, packet loss, a delay spike, a NaN force sample, a flood of garbage packets).

Samples stream to the last address a valid command came from, every
``1 / sample_rate`` s; physics runs in sub-steps of ``1 / physics_rate`` (10 kHz by
default) locked to the wall clock, and a command takes effect at the first sub-step
after it arrives: its arrival as the kernel stamped it, so a command that arrived
while the server was descheduled still takes effect when it arrived (the physics is
behind the wall clock then, and steps up to that instant with the old torque
first).  A sample is stamped with the physics time of the state it reports, and the
feedback delay counts from that instant.  The server waits in ``select`` between
events instead of busy-waiting (the physics catches up by itself), so it costs a
fraction of a core.
Without a command for ``command_timeout`` s the device holds zero torque (a
device-side watchdog, like an amplifier's enable line).

On a machine with few cores, pin the server and the servo loop to different CPUs
(``serve(cpu=0)`` / ``device serve --cpu 0``, ``servo --cpu 1``); ``realtime=True``
runs the server ``SCHED_FIFO`` where permitted (it sleeps in ``select`` between
events, so it never monopolises its CPU).
"""

from __future__ import annotations

import heapq
import ipaddress
import math
import os
import random
import select
import socket
import struct
import sys
import time
import tty
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from fuzzycoupling.files import write_json
from fuzzycoupling.runtime.link import ImpairedLink, Impairments
from fuzzycoupling.runtime.packet import (
    FLAG_ESTOP,
    KIND_COMMAND,
    Command,
    PacketDecoder,
    StreamDecoder,
    encode_sample,
)
from fuzzycoupling.runtime.physics import DevicePhysics, RealTimePhysics, check_physics_rate
from fuzzycoupling.runtime.scheduler import enter_realtime, leave_realtime
from fuzzycoupling.sim import Scenario
from fuzzycoupling.validate import invalid

__all__ = ["DeviceServer", "Impairments", "ServerStats", "check_bind_address",
           "check_server_settings"]

# Linux: the kernel stamps each datagram with its arrival time (CLOCK_REALTIME, ns);
# the socket module does not name the option (SO_TIMESTAMPNS_OLD = SCM_TIMESTAMPNS = 35)
_SO_TIMESTAMPNS = 35 if sys.platform.startswith("linux") else None
_TS_SPACE = socket.CMSG_SPACE(16) if _SO_TIMESTAMPNS is not None else 0
#: per-command latencies kept in :attr:`ServerStats.command_latency` (the first ones)
LATENCY_LOG = 100_000


def _realtime_offset() -> int:
    """``time.time_ns() − time.perf_counter_ns()`` now (ns), read between two
    monotonic readings; the tightest pair of three, so that a preemption between the
    readings does not shift the converted instants."""
    best = (1 << 62, 0)
    for _ in range(3):
        a = time.perf_counter_ns()
        r = time.time_ns()
        b = time.perf_counter_ns()
        if b - a < best[0]:
            best = (b - a, r - (a + b) // 2)
    return best[1]


@dataclass
class ServerStats:
    """Counters of a server run (written as JSON on exit)."""

    transport: str = ""
    address: str = ""
    physics_rate: float = 0.0
    physics_steps: int = 0
    physics_time: float = 0.0
    wall_time: float = 0.0
    samples_sent: int = 0
    samples_lost: int = 0
    commands_received: int = 0
    commands_lost: int = 0
    garbage_sent: int = 0
    send_errors: int = 0
    last_torque: float = 0.0
    last_flags: int = 0
    # send timestamp of a command -> physics time its torque takes effect (s); the
    # client's clock, so meaningful for a client on this machine only
    command_latency_max: float = 0.0
    command_latency_mean: float = 0.0
    # [command seq, latency (ns)] of the first LATENCY_LOG commands received
    command_latency: list[list[int]] = field(default_factory=list)
    kernel_timestamps: bool = False
    estop_received: bool = False
    command_timeouts: int = 0
    nan_sent: bool = False
    loop_iterations: int = 0
    longest_iteration: float = 0.0   # s
    command_drops: dict[str, int] = field(default_factory=dict)
    realtime: dict[str, object] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """A plain dict (for JSON)."""
        return asdict(self)


def check_bind_address(host: str, allow_remote: bool) -> str:
    """``host`` if it is a loopback address (or ``allow_remote``), else ValueError."""
    if host == "localhost":
        return "127.0.0.1"
    try:
        ip = ipaddress.ip_address(host)
    except ValueError:
        raise invalid("bind address", host, "an IP address such as 127.0.0.1") from None
    if not ip.is_loopback and not allow_remote:
        raise invalid("bind address", host, "a loopback address: the simulated device "
                      "only listens on 127.0.0.1 unless --allow-remote is given")
    return host


class _Udp:
    def __init__(self, host: str, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
        self.sock.bind((host, port))
        self.sock.setblocking(False)
        self.decoder = PacketDecoder(KIND_COMMAND)
        self.peer: tuple[str, int] | None = None
        # arrival instants from the kernel, so that a command that arrived while this
        # process was not running still takes effect when it arrived
        self.kernel_timestamps = False
        if _SO_TIMESTAMPNS is not None:
            try:
                self.sock.setsockopt(socket.SOL_SOCKET, _SO_TIMESTAMPNS, 1)
                self.kernel_timestamps = True
            except OSError:
                pass
        h, p = self.sock.getsockname()[:2]
        self.address = f"{h}:{p}"

    def fileno(self) -> int:
        return self.sock.fileno()

    def receive(self) -> list[tuple[Command, int]]:
        """The valid commands waiting, each with its arrival instant
        (``perf_counter_ns``; the kernel's receive stamp where available)."""
        out: list[tuple[Command, int]] = []
        # CLOCK_REALTIME -> perf_counter_ns (CLOCK_MONOTONIC on Linux)
        offset = _realtime_offset() if self.kernel_timestamps else 0
        now = time.perf_counter_ns()
        while True:
            try:
                data, anc, _, addr = self.sock.recvmsg(2048, _TS_SPACE)
            except (BlockingIOError, InterruptedError):
                return out
            except OSError:  # ICMP unreachable from a client that went away
                continue
            arrival = now
            for level, kind, raw in anc:
                if level == socket.SOL_SOCKET and kind == _SO_TIMESTAMPNS and len(raw) >= 16:
                    sec, nsec = struct.unpack("qq", raw[:16])
                    arrival = min(sec * 1_000_000_000 + nsec - offset, now)
            if addr != self.peer:
                # a new client numbers its commands afresh: it takes over only with a
                # valid command (garbage from elsewhere does not)
                fresh = PacketDecoder(KIND_COMMAND)
                fresh.counts = self.decoder.counts
                pkt = fresh.decode(data)
                if isinstance(pkt, Command):
                    self.peer = addr
                    self.decoder = fresh
                    out.append((pkt, arrival))
                continue
            pkt = self.decoder.decode(data)
            if isinstance(pkt, Command):
                out.append((pkt, arrival))

    def ready(self) -> bool:
        return self.peer is not None

    def send(self, data: bytes) -> bool:
        if self.peer is None:
            return False
        try:
            self.sock.sendto(data, self.peer)
            return True
        except OSError:
            return False

    def close(self) -> None:
        self.sock.close()


class _Stream:
    """A serial line: a pseudo-terminal created here (``path="pty"``) or a real port."""

    def __init__(self, path: str, baudrate: int) -> None:
        self._serial: Any = None
        self._slave: int | None = None
        if path == "pty":
            master, slave = os.openpty()
            tty.setraw(slave)
            os.set_blocking(master, False)
            self.fd = master
            self._slave = slave  # kept open so the line stays up between clients
            self.address = os.ttyname(slave)
        else:
            import serial

            self._serial = serial.Serial(path, baudrate=baudrate, timeout=0, write_timeout=0)
            self.fd = self._serial.fileno()
            self.address = path
        self.decoder = StreamDecoder(KIND_COMMAND)
        self._peer = False

    def fileno(self) -> int:
        return self.fd

    def receive(self) -> list[tuple[Command, int]]:
        """The valid commands waiting, each with its arrival instant (the read's)."""
        arrival = time.perf_counter_ns()
        try:
            data = os.read(self.fd, 65536)
        except (BlockingIOError, InterruptedError):
            return []
        except OSError:
            return []
        cmds = [(p, arrival) for p in self.decoder.feed(data) if isinstance(p, Command)]
        if cmds:
            self._peer = True
        return cmds

    def ready(self) -> bool:
        return self._peer

    def send(self, data: bytes) -> bool:
        try:
            return os.write(self.fd, data) == len(data)
        except OSError:  # buffer full (nobody reading) or line closed
            return False

    def close(self) -> None:
        if self._serial is not None:
            self._serial.close()
        else:
            os.close(self.fd)
            if self._slave is not None:
                os.close(self._slave)


@dataclass
class _Run:
    """The event times and sums of one :meth:`DeviceServer.serve` (ns, s)."""

    next_sample: int
    next_garbage: int
    last_command: int
    latency_sum: float = 0.0


def check_server_settings(*, physics_rate: float = 10_000.0,
                          sample_rate: float = 10_000.0, command_timeout: float = 0.1,
                          duration: float | None = None) -> None:
    """``ValueError`` naming the first bad setting of a :class:`DeviceServer` (and of
    its :meth:`~DeviceServer.serve`'s ``duration``), before any transport is opened:
    ``physics_rate`` finite and >= 1000 Hz, ``sample_rate`` in (0, physics_rate],
    ``command_timeout`` finite and >= 0 s, ``duration`` None or finite and > 0 s."""
    check_physics_rate(physics_rate)
    if not (isinstance(sample_rate, int | float) and 0 < sample_rate <= physics_rate):
        raise invalid("sample_rate", sample_rate, "in (0, physics_rate] (Hz)")
    if not (isinstance(command_timeout, int | float) and math.isfinite(command_timeout)
            and command_timeout >= 0):
        raise invalid("command_timeout", command_timeout, "a finite number >= 0 (s; 0: never)")
    if duration is not None and not (isinstance(duration, int | float)
                                     and math.isfinite(duration) and duration > 0):
        raise invalid("duration", duration, "None or a finite number > 0 (s)")


def _check_kw(kw: dict[str, Any]) -> None:
    check_server_settings(**{k: kw[k] for k in ("physics_rate", "sample_rate",
                                                "command_timeout") if k in kw})


class DeviceServer:
    """The simulated device of ``scenario`` served on one transport.

    Use :meth:`udp` or :meth:`serial` to build one, then :meth:`serve`.
    """

    def __init__(self, transport: _Udp | _Stream, scenario: Scenario, *,
                 physics_rate: float = 10_000.0, sample_rate: float = 10_000.0,
                 impairments: Impairments | None = None,
                 command_timeout: float = 0.1) -> None:
        check_server_settings(physics_rate=physics_rate, sample_rate=sample_rate,
                              command_timeout=command_timeout)
        self.transport = transport
        self.physics = DevicePhysics(scenario, physics_rate, seed=scenario.sim.seed)
        self.imp = Impairments() if impairments is None else impairments
        self._rng = random.Random(self.imp.seed)
        self._sample_ns = round(1e9 / sample_rate)
        self._timeout_ns = round(command_timeout * 1e9)
        self.stats = ServerStats(transport=type(transport).__name__.strip("_").lower(),
                                 address=transport.address, physics_rate=physics_rate)
        self._out: list[tuple[int, int, bytes]] = []
        self._n_out = 0

    @classmethod
    def udp(cls, scenario: Scenario, port: int, host: str = "127.0.0.1", *,
            allow_remote: bool = False, **kw: Any) -> DeviceServer:
        """Serve on UDP ``host:port`` (port 0: any free port; see ``address``); the
        settings are checked before the socket is opened."""
        _check_kw(kw)
        return cls(_Udp(check_bind_address(host, allow_remote), port), scenario, **kw)

    @classmethod
    def serial(cls, scenario: Scenario, path: str, baudrate: int = 115200,
               **kw: Any) -> DeviceServer:
        """Serve on a serial port, or on a new pseudo-terminal when ``path == "pty"``;
        the settings are checked before the port is opened."""
        _check_kw(kw)
        return cls(_Stream(path, baudrate), scenario, **kw)

    @property
    def address(self) -> str:
        """``host:port``, or the serial device path (the pty's slave end)."""
        return self.transport.address

    def _queue(self, release_ns: int, data: bytes) -> None:
        self._n_out += 1
        heapq.heappush(self._out, (release_ns, self._n_out, data))

    def serve(self, *, duration: float | None = None, should_stop: Any = None,
              ready: Any = None, realtime: bool = False,
              cpu: int | None = None) -> ServerStats:
        """Run until ``should_stop()`` is true or ``duration`` s pass; ``realtime`` and
        ``cpu`` as in :func:`~fuzzycoupling.runtime.scheduler.enter_realtime`."""
        check_server_settings(duration=duration)
        settings = enter_realtime(realtime=realtime, cpu=cpu)
        self.stats.realtime = settings.as_dict()
        try:
            return self._serve(duration, should_stop, ready)
        finally:
            leave_realtime(settings)

    def _serve(self, duration: float | None, should_stop: Any,
               ready: Any) -> ServerStats:
        """The event loop: receive, step the physics, stream, release, wait."""
        tr, st = self.transport, self.stats
        rt = RealTimePhysics(self.physics)
        link = ImpairedLink(self.imp, rng=self._rng)
        start = rt.start_ns
        end = None if duration is None else start + round(duration * 1e9)
        run = _Run(next_sample=start, next_garbage=start, last_command=start)
        st.kernel_timestamps = bool(getattr(tr, "kernel_timestamps", False))
        if ready is not None:
            ready(self)
        try:
            prev = time.perf_counter_ns()
            while True:
                now = time.perf_counter_ns()
                st.loop_iterations += 1
                if now - prev > st.longest_iteration * 1e9:
                    st.longest_iteration = (now - prev) * 1e-9
                prev = now
                if (end is not None and now >= end) or (should_stop and should_stop()):
                    break
                self._receive(rt, link, run, now)
                rt.advance(now)
                if (self._timeout_ns and now - run.last_command > self._timeout_ns
                        and self.physics.torque != 0.0):  # the device-side watchdog
                    self.physics.set_torque(0.0)
                    st.command_timeouts += 1
                self._stream_sample(rt, link, run, now)
                self._send_garbage(link, run, now)
                self._release(now)
                self._wait(link, run, end)
        finally:
            st.physics_steps = self.physics.steps
            if st.commands_received:
                st.command_latency_mean = run.latency_sum / st.commands_received
            st.physics_time = self.physics.time
            st.wall_time = (time.perf_counter_ns() - start) * 1e-9
            st.command_drops = tr.decoder.counts.as_dict()
        return st

    def _receive(self, rt: RealTimePhysics, link: ImpairedLink, run: _Run,
                 now: int) -> None:
        """Apply every command that arrived (and that the link did not lose)."""
        st = self.stats
        for c, arrival in self.transport.receive():
            if link.loses():
                st.commands_lost += 1
                continue
            # the old torque up to the command's arrival (which may lie before this
            # wake-up: the server was descheduled), the new one from the first
            # sub-step after it
            rt.advance_past(arrival)
            st.commands_received += 1
            self.physics.set_torque(0.0 if c.flags & FLAG_ESTOP else c.torque)
            lat_ns = rt.timestamp_ns - c.timestamp_ns
            if len(st.command_latency) < LATENCY_LOG:
                st.command_latency.append([c.seq, lat_ns])
            lat = lat_ns * 1e-9
            run.latency_sum += lat
            if lat > st.command_latency_max:
                st.command_latency_max = lat
            st.last_torque = c.torque
            st.last_flags = c.flags
            st.estop_received |= bool(c.flags & FLAG_ESTOP)
            run.last_command = now
            link.command_received(now)

    def _stream_sample(self, rt: RealTimePhysics, link: ImpairedLink, run: _Run,
                       now: int) -> None:
        """Every ``1 / sample_rate``: a sample into the link (once a client is there)."""
        if now < run.next_sample:
            return
        run.next_sample += self._sample_ns
        if run.next_sample <= now:
            run.next_sample = now + self._sample_ns
        if not (self.transport.ready() and link.started):
            return
        s = link.carry(rt.sample(), now)  # stamped with the physics time it describes
        if link.nan_sent:
            self.stats.nan_sent = True
        pkt = encode_sample(s)
        link.last_packet = pkt
        if link.loses():
            self.stats.samples_lost += 1
        else:
            self._queue(link.release_ns(s, now), pkt)

    def _send_garbage(self, link: ImpairedLink, run: _Run, now: int) -> None:
        period = link.garbage_period_ns
        if period and self.transport.ready() and now >= run.next_garbage:
            run.next_garbage = max(run.next_garbage + period, now)
            if self.transport.send(link.garbage()):
                self.stats.garbage_sent += 1

    def _release(self, now: int) -> None:
        """Send the queued samples whose time has come."""
        out = self._out
        while out and out[0][0] <= now:
            _, _, data = heapq.heappop(out)
            if self.transport.send(data):
                self.stats.samples_sent += 1
            else:
                self.stats.send_errors += 1

    def _wait(self, link: ImpairedLink, run: _Run, end: int | None) -> None:
        """Sleep in ``select`` until the next event (at most 50 ms) or a command."""
        wake = run.next_sample
        if self._out:
            wake = min(wake, self._out[0][0])
        if link.garbage_period_ns and self.transport.ready():
            wake = min(wake, run.next_garbage)
        if end is not None:
            wake = min(wake, end)
        timeout = max(0.0, (wake - time.perf_counter_ns()) * 1e-9)
        try:
            select.select([self.transport], [], [], min(timeout, 0.05))
        except InterruptedError:
            pass

    def close(self) -> None:
        """Close the transport."""
        self.transport.close()

    def write_stats(self, path: str | Path) -> None:
        """The counters as JSON."""
        write_json(path, self.stats.as_dict())

"""Haptic devices the servo loop drives: the :class:`DeviceIO` protocol, the in-process
:class:`SimulatedDevice`, and the :class:`UdpDevice` and :class:`SerialDevice`
clients of a device bridge speaking :mod:`fuzzycoupling.runtime.packet`.

No method raises into the servo loop once the device is open: transport errors are
counted in ``errors`` and malformed packets in ``drops``; a device that went away
simply stops producing fresh samples (the safety layer's watchdog catches that).
"""

from __future__ import annotations

import math
import socket
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from typing import Protocol, runtime_checkable
from urllib.parse import parse_qs, urlsplit

from fuzzycoupling.runtime import packet as pk
from fuzzycoupling.runtime.packet import Command, Sample
from fuzzycoupling.runtime.physics import DevicePhysics, RealTimePhysics
from fuzzycoupling.sim import Scenario
from fuzzycoupling.validate import invalid

__all__ = ["DeviceIO", "LockstepDevice", "SerialDevice", "SimulatedDevice", "UdpDevice",
           "device_opener", "open_device"]


@runtime_checkable
class DeviceIO(Protocol):
    """The servo loop's I/O with a 1-DOF haptic device (its physical model is
    :class:`fuzzycoupling.models.Device`).

    ``read()`` returns the latest sample received (None before the first); a sample
    is fresh when its ``seq`` differs from the previous read's.  ``write(torque)``
    sends a joint torque command (N·m); ``flags`` carries e.g. ``FLAG_ESTOP``.
    ``close()`` releases the transport (it does not command anything).
    """

    def read(self) -> Sample | None: ...

    def write(self, torque: float, flags: int = 0) -> None: ...

    def close(self) -> None: ...


class _InProcessDevice:
    """What the in-process devices share: the model, counters, a safe close."""

    lockstep = False
    _physics: DevicePhysics

    def __init__(self) -> None:
        self._last: Sample | None = None
        self._last_step = -1
        self.drops = pk.DropCounts()
        self.errors = 0

    @property
    def physics(self) -> DevicePhysics:
        """The model being stepped."""
        return self._physics

    def close(self) -> None:
        self._physics.set_torque(0.0)


class SimulatedDevice(_InProcessDevice):
    """The scenario's test bed, stepped in real time in this process.

    Physics advances lazily to the wall clock on every ``read``/``write`` (sub-steps
    of ``1 / physics_rate``), so it is real time without a thread of its own.  The
    scenario's ``[delay]`` is not simulated (a real link brings its own).
    ``lockstep`` is False: the servo loop keeps the pace.
    """

    def __init__(self, scenario: Scenario, physics_rate: float = 10_000.0) -> None:
        super().__init__()
        self._physics = DevicePhysics(scenario, physics_rate, seed=scenario.sim.seed)
        self._rt = RealTimePhysics(self._physics)

    def read(self) -> Sample | None:
        self._rt.advance()
        if self._physics.steps != self._last_step:
            self._last_step = self._physics.steps
            self._last = self._rt.sample()
        return self._last

    def write(self, torque: float, flags: int = 0) -> None:
        self._rt.advance()
        self._physics.set_torque(torque)


class LockstepDevice(_InProcessDevice):
    """The scenario's test bed advanced exactly one period per command, whatever the
    wall clock does (``sim://?lockstep=1``): a servo run against it is the
    simulation of :func:`fuzzycoupling.sim.simulate` of the same file.

    It reproduces the simulator's link: a sample read at tick k carries the encoder
    angle of tick k − n_fb (0 before the run, as the simulator's zeroed ring) and the
    force sensor of tick k (the simulator's VE reads the force undelayed); a command
    takes effect n_comp ticks after it is written (zero before).  The device steps at
    the servo period ``period`` (default the scenario's), in one exact step.
    """

    lockstep = True

    def __init__(self, scenario: Scenario, period: float | None = None) -> None:
        super().__init__()
        T = scenario.sim.period if period is None else float(period)
        self.period = T
        self._physics = DevicePhysics(scenario, seed=scenario.sim.seed, period=T)
        fb, comp = scenario.delay.samples(T)
        self._fb: deque[float] = deque([0.0] * fb)
        self._comp: deque[float] = deque([0.0] * comp)
        self._period_ns = T * 1e9

    def read(self) -> Sample | None:
        ph = self._physics
        if ph.steps != self._last_step:
            self._last_step = ph.steps
            x, f = ph.measure()
            if self._fb:
                self._fb.append(x)
                x = self._fb.popleft()
            k = ph.steps
            self._last = Sample(k + 1, round(k * self._period_ns), x, f)
        return self._last

    def write(self, torque: float, flags: int = 0) -> None:
        ph = self._physics
        if ph.steps != self._last_step:
            self.read()  # a sample not read is still sensed (the delay line moves on)
        tau = float(torque)
        if self._comp:
            self._comp.append(tau)
            tau = self._comp.popleft()
        ph.set_torque(tau)
        ph.step(1)


def _keep(last: Sample | None, new: Sample, first_in_read: bool) -> Sample:
    """The sample a read returns: the newest, except that a non-finite one received in
    the same read wins (a NaN must reach the safety layer even when a later sample
    supersedes it within one tick)."""
    if (not first_in_read and last is not None
            and not (math.isfinite(last.position) and math.isfinite(last.force))):
        return last
    return new


class _PacketClient:
    """What the packet clients share: command numbering, and what a read keeps of the
    packets it decoded."""

    def __init__(self) -> None:
        self._cmd_seq = 0
        self._last: Sample | None = None
        self.errors = 0
        self.received = 0

    def _command(self, torque: float, flags: int) -> bytes:
        self._cmd_seq += 1
        return pk.encode_command(Command(self._cmd_seq, time.perf_counter_ns(), float(torque),
                                      flags))

    def _take(self, packets: Iterable[Sample | Command | None]) -> Sample | None:
        """Count the samples among one read's ``packets`` and keep the one
        :func:`_keep` chooses; returns the sample the read gives."""
        first = True
        for pkt in packets:
            if isinstance(pkt, Sample):
                self._last = _keep(self._last, pkt, first)
                first = False
                self.received += 1
        return self._last


class UdpDevice(_PacketClient):
    """Client of a UDP device bridge (``fuzzycoupling device serve --udp PORT``).

    The socket is connected to ``(host, port)``, so datagrams from anyone else are
    discarded by the kernel.  A zero-torque command is sent on open: it tells the
    bridge where to stream samples.
    """

    def __init__(self, host: str, port: int, *, receive_buffer: int = 1 << 20) -> None:
        super().__init__()
        if not (isinstance(port, int) and 0 < port < 65536):
            raise invalid("port", port, "an integer in 1..65535")
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            # above net.core.rmem_max where permitted (root), so that a host stall of
            # a few hundred ms at a 10 kHz sample stream loses no sample (a NaN one
            # among them must reach the safety layer)
            force = getattr(socket, "SO_RCVBUFFORCE", None)
            try:
                if force is None:
                    raise PermissionError
                self._sock.setsockopt(socket.SOL_SOCKET, force, receive_buffer)
            except PermissionError:
                self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
            self._sock.connect((host, port))
        except OSError:
            self._sock.close()
            raise
        self._sock.setblocking(False)
        self._decoder = pk.PacketDecoder(pk.KIND_SAMPLE)
        self.drops = self._decoder.counts
        self._rx = bytearray(2048)
        self.write(0.0)

    def read(self) -> Sample | None:
        return self._take(self._datagrams())

    def _datagrams(self) -> Iterator[Sample | Command | None]:
        """Each datagram waiting, decoded (None: dropped), until the socket is empty."""
        view = memoryview(self._rx)
        while True:
            try:
                n = self._sock.recv_into(self._rx)
            except BlockingIOError:
                return
            except OSError:  # e.g. ECONNREFUSED after the bridge went away
                self.errors += 1
                return
            yield self._decoder.decode(view[:n])

    def write(self, torque: float, flags: int = 0) -> None:
        try:
            self._sock.send(self._command(torque, flags))
        except OSError:
            self.errors += 1

    def close(self) -> None:
        self._sock.close()


class SerialDevice(_PacketClient):
    """Client of a device on a serial line (pyserial), same packets as a byte stream."""

    def __init__(self, path: str, baudrate: int = 115200) -> None:
        super().__init__()
        import serial

        self._serial = serial.Serial(path, baudrate=baudrate, timeout=0, write_timeout=0)
        self._decoder = pk.StreamDecoder(pk.KIND_SAMPLE)
        self.drops = self._decoder.counts
        self.write(0.0)

    def read(self) -> Sample | None:
        try:
            n = self._serial.in_waiting
            data = self._serial.read(n) if n else b""
        except OSError:
            self.errors += 1
            return self._last
        return self._take(self._decoder.feed(data)) if data else self._last

    def write(self, torque: float, flags: int = 0) -> None:
        try:
            self._serial.write(self._command(torque, flags))
        except OSError:  # serial.SerialException and SerialTimeoutException included
            self.errors += 1

    def close(self) -> None:
        try:
            self._serial.close()
        except OSError:
            self.errors += 1


def device_opener(url: str, scenario: Scenario | None = None, *,
                  period: float | None = None) -> Callable[[], DeviceIO]:
    """A callable that opens the device of ``url`` (see :func:`open_device`); the URL
    and its options are checked now, so that a bad one fails before any set-up, and
    the connection is made only when the callable is called."""
    parts = urlsplit(url)
    query = parse_qs(parts.query)
    if parts.scheme == "udp":
        try:
            host, port = parts.hostname, parts.port
        except ValueError:
            host = port = None
        if host is None or port is None:
            raise invalid("device", url, "udp://HOST:PORT (port 1..65535)")
        return lambda: UdpDevice(host, port)
    if parts.scheme == "serial":
        path = parts.path or parts.netloc
        if not path:
            raise invalid("device", url, "serial:///dev/ttyX")
        baud_text = query.get("baud", ["115200"])[0]
        if not baud_text.isdigit() or int(baud_text) <= 0:
            raise invalid(f"device {url!r} baud", baud_text, "a whole number > 0")
        return lambda: SerialDevice(path, int(baud_text))
    if parts.scheme == "sim":
        return _sim_opener(url, query, scenario, period)
    raise invalid("device", url, "a udp://, serial:// or sim:// address")


def _sim_opener(url: str, query: dict[str, list[str]], scenario: Scenario | None,
                period: float | None) -> Callable[[], DeviceIO]:
    if scenario is None:
        raise invalid("device sim:// scenario", None, "a scenario")
    sc = scenario
    unknown = sorted(set(query) - {"rate", "lockstep"})
    if unknown:
        raise invalid(f"device {url!r} option", unknown[0], "one of ['lockstep', 'rate']")
    lock = query.get("lockstep", ["0"])[0]
    if lock not in ("0", "1"):
        raise invalid(f"device {url!r} lockstep", lock, "0 or 1")
    if lock == "1":
        if "rate" in query:
            raise invalid(f"device {url!r} rate", query["rate"][0], "left out (a lockstep "
                          "device steps at the servo period)")
        return lambda: LockstepDevice(sc, period)
    rate_text = query.get("rate", ["10000"])[0]
    try:
        rate = float(rate_text)
    except ValueError:
        rate = math.nan
    if not (math.isfinite(rate) and rate >= 1000.0):
        raise invalid(f"device {url!r} rate", rate_text, "a number >= 1000 (Hz)")
    return lambda: SimulatedDevice(sc, rate)


def open_device(url: str, scenario: Scenario | None = None, *,
                period: float | None = None) -> DeviceIO:
    """A device from a URL: ``udp://HOST:PORT``, ``serial:///dev/ttyX?baud=115200``
    (or ``serial:/dev/ttyX``), or ``sim://`` (the scenario's :class:`SimulatedDevice`,
    ``sim://?rate=20000`` for its physics rate; ``sim://?lockstep=1`` for the
    :class:`LockstepDevice` stepped at ``period``, the servo's, default the
    scenario's)."""
    return device_opener(url, scenario, period=period)()

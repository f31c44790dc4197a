"""Running a coupling against a haptic device in real time: devices (simulated,
UDP, serial), the packet format, the device server, the fixed-rate servo loop, the
safety layer, recording and replay.

The safety limits and fault bits are :mod:`fuzzycoupling.coupling`'s
(:class:`~fuzzycoupling.coupling.SafetyLimits`, :class:`~fuzzycoupling.coupling.Fault`),
the virtual environment :mod:`fuzzycoupling.models`' (``VirtualEnvironment``)."""

from fuzzycoupling.runtime.config import (
    SERVO_DEFAULT_SAFETY,
    ServoScenario,
    load_servo_scenario,
    parse_servo_scenario,
)
from fuzzycoupling.runtime.device import (
    DeviceIO,
    LockstepDevice,
    SerialDevice,
    SimulatedDevice,
    UdpDevice,
    device_opener,
    open_device,
)
from fuzzycoupling.runtime.headroom import TickCost, fault_hints, rate_warning
from fuzzycoupling.runtime.link import ImpairedLink, Impairments
from fuzzycoupling.runtime.packet import (
    Command,
    DropCounts,
    PacketDecoder,
    Sample,
    StreamDecoder,
    encode_command,
    encode_sample,
)
from fuzzycoupling.runtime.physics import DevicePhysics, RealTimePhysics
from fuzzycoupling.runtime.recording import (
    COLUMNS,
    RECORDING_MAX_BYTES,
    Recorder,
    Recording,
    RecordingError,
    read_recording,
)
from fuzzycoupling.runtime.replay import plot_recording, recording_to_trace
from fuzzycoupling.runtime.safety import SafetyLayer
from fuzzycoupling.runtime.scheduler import FixedRateScheduler, TimingStats
from fuzzycoupling.runtime.server import DeviceServer, ServerStats, check_server_settings
from fuzzycoupling.runtime.servo import (
    ServoResult,
    ServoStatus,
    check_timing,
    measure_tick,
    run_servo,
)

__all__ = [
    "COLUMNS",
    "RECORDING_MAX_BYTES",
    "SERVO_DEFAULT_SAFETY",
    "Command",
    "DeviceIO",
    "DevicePhysics",
    "DeviceServer",
    "DropCounts",
    "FixedRateScheduler",
    "ImpairedLink",
    "Impairments",
    "LockstepDevice",
    "PacketDecoder",
    "RealTimePhysics",
    "Recorder",
    "Recording",
    "RecordingError",
    "SafetyLayer",
    "Sample",
    "SerialDevice",
    "ServerStats",
    "ServoResult",
    "ServoScenario",
    "ServoStatus",
    "SimulatedDevice",
    "StreamDecoder",
    "TickCost",
    "TimingStats",
    "UdpDevice",
    "check_server_settings",
    "check_timing",
    "device_opener",
    "encode_command",
    "encode_sample",
    "fault_hints",
    "load_servo_scenario",
    "measure_tick",
    "open_device",
    "parse_servo_scenario",
    "plot_recording",
    "rate_warning",
    "read_recording",
    "recording_to_trace",
    "run_servo",
]

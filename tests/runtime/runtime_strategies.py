"""Hypothesis strategies of the runtime tests (packets)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from fuzzycoupling.runtime import Command, Sample
from fuzzycoupling.runtime.packet import FLAG_ESTOP

_f32 = st.floats(width=32, allow_nan=False)


def samples() -> st.SearchStrategy[Sample]:
    return st.builds(Sample, seq=st.integers(0, 2**32 - 1),
                     timestamp_ns=st.integers(0, 2**64 - 1), position=_f32, force=_f32,
                     flags=st.just(0))  # every sample flag bit is reserved


def commands() -> st.SearchStrategy[Command]:
    return st.builds(Command, seq=st.integers(0, 2**32 - 1),
                     timestamp_ns=st.integers(0, 2**64 - 1), torque=_f32,
                     flags=st.sampled_from([0, FLAG_ESTOP]))


def f32(x: float) -> float:
    return float(np.float32(x))

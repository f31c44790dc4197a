"""Compiled per-sample pieces of the models (numba), called by the simulator loop and,
through thin wrappers, by the model classes, so each exists once."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar

import numba as nb
import numpy as np
from numba.core import types
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from fuzzycoupling.models.operator import ForceShape

__all__ = [
    "borrowed",
    "force_profile",
    "gaussian",
    "quantize",
    "ring_push",
    "rng_reseed",
    "rng_seed",
]


_MASK = (1 << 64) - 1
_A = TypeVar("_A")


@intrinsic
def _borrowed(typingctx: object, array: types.Type) -> object:
    """``borrowed(a)`` in compiled code: a view of array ``a`` that does not own its
    memory (no reference count), for a hot loop over arrays its caller keeps alive.

    Why: numba counts references to every array a compiled function passes to another
    (an atomic add and subtract per array and call); in the simulator's step loop
    those atomics cost more than the physics.  A borrowed view skips them.  Only take
    it of an array that outlives the view (an argument of the outermost compiled
    call, or a slice of one), never of a temporary.
    """
    if not isinstance(array, types.Array):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        aryty = signature.args[0]
        # numba's array helpers carry no annotations: a stub gap, so the calls are untyped
        src = make_array(aryty)(context, builder, value=args[0])  # type: ignore[no-untyped-call]
        dst = make_array(aryty)(context, builder)  # type: ignore[no-untyped-call]
        populate_array(dst, data=src.data, shape=src.shape,  # type: ignore[no-untyped-call]
                       strides=src.strides, itemsize=src.itemsize, meminfo=None)
        return dst._getvalue()

    return array(array), codegen


#: ``borrowed(a)``: see :func:`_borrowed`.  Typed for the checker as the identity:
#: numba types an ``@intrinsic`` as its typing function (typingctx, argument types),
#: not as the call compiled code makes, a gap no annotation of ours can close
borrowed: Callable[[_A], _A] = _borrowed  # type: ignore[assignment]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def quantize(x: float, q: float) -> float:
    """Round ``x`` to the nearest multiple of ``q`` (``q <= 0``: ideal, no rounding).

    Round-half-away: the error satisfies ``|quantize(x, q) - x| <= q / 2``.
    """
    if q <= 0.0:
        return x
    n = math.floor(x / q + 0.5)
    return n * q


@nb.njit(cache=True, nogil=True, error_model="numpy")
def ring_push(buf: np.ndarray, pos: np.ndarray, value: float) -> float:
    """Push ``value`` into the ring ``buf`` and return the value pushed ``len(buf)``
    calls ago (the buffer's initial contents before that): a delay of ``len(buf)``
    samples.  ``pos[0]`` is the write index.  An empty ``buf`` is no delay."""
    n = buf.shape[0]
    if n == 0:
        return value
    i = pos[0]
    out = buf[i]
    buf[i] = value
    i += 1
    if i == n:
        i = 0
    pos[0] = i
    return float(out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def rng_reseed(state: np.ndarray, seed: int) -> None:
    """Reset a splitmix64 state (uint64 array of 1) to ``seed``."""
    state[0] = np.uint64(seed & 0xFFFFFFFFFFFFFFFF)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def rng_seed(seed: int) -> np.ndarray:
    """State of a splitmix64 generator (uint64 array of 1) for ``seed``."""
    s = np.empty(1, dtype=np.uint64)
    rng_reseed(s, seed)
    return s


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _next_u64(state: np.ndarray) -> np.uint64:
    z = state[0] + np.uint64(0x9E3779B97F4A7C15)
    state[0] = z
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return np.uint64(z ^ (z >> np.uint64(31)))


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _uniform(state: np.ndarray) -> float:
    # 53 random bits in (0, 1]
    return (float(_next_u64(state) >> np.uint64(11)) + 1.0) * (1.0 / 9007199254740992.0)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def gaussian(state: np.ndarray) -> float:
    """A standard normal draw (Box-Muller) from a splitmix64 state."""
    u1 = _uniform(state)
    u2 = _uniform(state)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def force_profile(shape: int, amplitude: float, start: float, duration: float,
                  frequency: float, t: float) -> float:
    """The operator's force F(t) (N) of a :class:`~fuzzycoupling.models.ForceProfile`
    given by its :class:`~fuzzycoupling.models.operator.ForceShape` code and fields."""
    if shape == ForceShape.NONE:
        return 0.0
    if shape == ForceShape.CONSTANT:
        return amplitude
    if t < start:
        return 0.0
    if shape == ForceShape.STEP:
        return amplitude
    if shape == ForceShape.RAMP:
        return amplitude * (t - start)
    if shape == ForceShape.SINE:
        return amplitude * math.sin(2.0 * math.pi * frequency * (t - start))
    return amplitude if t < start + duration else 0.0

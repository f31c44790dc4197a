"""The numba decorators of every compiled stage.

The kernel runs without numba's reference counting (``_nrt=False``), so that the calls
between its stages take and drop no counts of the work arrays.  It allocates nothing;
the few functions that allocate (the work arrays, the quadrature's stack, the tables
built at compile time) use :data:`jit_alloc`, which keeps it.  Both cache their machine code on disk
(``cache=True``), per defining module.
"""

from __future__ import annotations

import types
from typing import TYPE_CHECKING, Any

import numba as nb
from numba.core.dispatcher import Dispatcher

_NO_REFCOUNT: dict[str, Any] = {"_nrt": False}  # numba's option, absent from its stubs
_REFCOUNT: dict[str, Any] = {"_nrt": True}
if TYPE_CHECKING:
    jit = nb.njit(cache=True, nogil=True, error_model="numpy")
    jit_alloc = jit
else:
    jit = nb.njit(cache=True, nogil=True, error_model="numpy", **_NO_REFCOUNT)
    jit_alloc = nb.njit(cache=True, nogil=True, error_model="numpy", **_REFCOUNT)


def interpreted(dispatcher: Any) -> Any:
    """``dispatcher``'s Python function run by the interpreter, and every compiled
    function it calls too (each a copy of its function with its module's dispatchers
    swapped for their interpreted copies): the same statements, compiled nothing.

    For a few calls at ``pack`` time whose compilation costs far more than they run.
    The doubles equal the compiled code's where the statements do only IEEE
    arithmetic and comparisons (no fastmath is used); run it under
    ``np.errstate(all="ignore")``, numba's ``error_model="numpy"``.
    """
    memo: dict[int, Any] = {}

    def copy(d: Any) -> Any:
        if id(d) in memo:
            return memo[id(d)]
        f = d.py_func
        scope = dict(f.__globals__)
        fn = types.FunctionType(f.__code__, scope, f.__name__, f.__defaults__, f.__closure__)
        memo[id(d)] = fn
        for name, value in f.__globals__.items():
            if isinstance(value, Dispatcher):
                scope[name] = copy(value)
        return fn

    return copy(dispatcher)

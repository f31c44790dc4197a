"""The numba decorators of every compiled stage.

The kernel runs without numba's reference counting (``_nrt=False``), so that the calls
between its stages take and drop no counts of the work arrays.  It allocates nothing;
the few functions that allocate (the work arrays, the quadrature's stack, the tables
built at compile time) use :data:`jit_alloc`, which keeps it.  Both cache their machine code on disk
(``cache=True``), per defining module.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numba as nb

_NO_REFCOUNT: dict[str, Any] = {"_nrt": False}  # numba's option, absent from its stubs
_REFCOUNT: dict[str, Any] = {"_nrt": True}
if TYPE_CHECKING:
    jit = nb.njit(cache=True, nogil=True, error_model="numpy")
    jit_alloc = jit
else:
    jit = nb.njit(cache=True, nogil=True, error_model="numpy", **_NO_REFCOUNT)
    jit_alloc = nb.njit(cache=True, nogil=True, error_model="numpy", **_REFCOUNT)

"""Compiling exported C with the system compiler and loading it with ctypes."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

import pytest

from fuzzycoupling.export import CExport
from fuzzycoupling.export.c import CFLAGS

CC = shutil.which("cc")


def need_cc() -> str:
    """The C compiler, or skip."""
    if CC is None:
        pytest.skip("no C compiler (cc) on PATH")
    return CC


def compile_lib(exports: Sequence[CExport], tmp: Path, name: str = "lib",
                extra: str = "") -> ctypes.CDLL:
    """Write ``exports`` into ``tmp``, compile them with the exporter's flags into one
    shared library (plus ``extra`` C text), load it."""
    cc = need_cc()
    sources = []
    for e in exports:
        paths = e.write(tmp / e.prefix)
        sources.append(str(paths[1]))
        sizer = tmp / e.prefix / "sizeof.c"
        if e.header.find("_state;") >= 0:
            sizer.write_text(f'#include <stddef.h>\n#include "{e.prefix}.h"\n'
                             f"size_t {e.prefix}_state_size(void) "
                             f"{{ return sizeof({e.prefix}_state); }}\n", encoding="utf-8")
            sources.append(str(sizer))
    if extra:
        (tmp / "extra.c").write_text(extra, encoding="utf-8")
        sources.append(str(tmp / "extra.c"))
    lib = tmp / f"{name}.so"
    incs = [f"-I{tmp / e.prefix}" for e in exports]
    cmd = [cc, *CFLAGS.split(), "-shared", "-fPIC", *incs, "-o", str(lib), *sources, "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    return ctypes.CDLL(str(lib))


class CCoupling:
    """An exported coupling loaded from a library: ``step``, ``guarded``, ``reset``."""

    def __init__(self, lib: ctypes.CDLL, prefix: str) -> None:
        size = getattr(lib, f"{prefix}_state_size")
        size.restype = ctypes.c_size_t
        self.buf = ctypes.create_string_buffer(int(size()))
        d, v, i = ctypes.c_double, ctypes.c_void_p, ctypes.c_int
        self._step = getattr(lib, f"{prefix}_step")
        self._step.restype = d
        self._step.argtypes = [v, d, d]
        self._guarded = getattr(lib, f"{prefix}_guarded_step")
        self._guarded.restype = d
        self._guarded.argtypes = [v, d, d, i]
        self._fault = getattr(lib, f"{prefix}_fault")
        self._fault.argtypes = [v]
        self._sfault = getattr(lib, f"{prefix}_safety_fault")
        self._sfault.restype = ctypes.c_uint
        self._sfault.argtypes = [v]
        self._latch = getattr(lib, f"{prefix}_latch")
        self._latch.argtypes = [v, ctypes.c_uint]
        self._reset = getattr(lib, f"{prefix}_reset")
        self._reset.argtypes = [v]
        init = getattr(lib, f"{prefix}_init")
        init.argtypes = [v]
        init(self.buf)

    def step(self, x_r: float, x_i: float) -> float:
        return float(self._step(self.buf, x_r, x_i))

    def guarded(self, x_r: float, x_i: float, fresh: bool) -> float:
        return float(self._guarded(self.buf, x_r, x_i, int(fresh)))

    @property
    def fault(self) -> bool:
        return bool(self._fault(self.buf))

    @property
    def safety_fault(self) -> int:
        return int(self._sfault(self.buf))

    def latch(self, bits: int) -> None:
        self._latch(self.buf, bits)

    def reset(self) -> None:
        self._reset(self.buf)


class CEvaluator:
    """An exported ``.fis`` evaluator: ``__call__(inputs) -> (outputs, status)``."""

    def __init__(self, lib: ctypes.CDLL, prefix: str, n_in: int, n_out: int) -> None:
        self._eval = getattr(lib, f"{prefix}_eval_status")
        self._eval.argtypes = [ctypes.POINTER(ctypes.c_double),
                               ctypes.POINTER(ctypes.c_double)]
        self._in = (ctypes.c_double * n_in)()
        self._out = (ctypes.c_double * n_out)()
        self.n_out = n_out

    def __call__(self, x: Sequence[float]) -> tuple[list[float], int]:
        for i, v in enumerate(x):
            self._in[i] = float(v)
        status = int(self._eval(self._in, self._out))
        return [float(self._out[o]) for o in range(self.n_out)], status

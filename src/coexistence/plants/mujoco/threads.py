"""Single-threaded BLAS for the full-body loop.

The loop's linear algebra is small (IS-MPC matrices of a few hundred rows, the IK's 30-40
joints): OpenBLAS threads cannot speed it up, and on a machine shared with other jobs their
spin-waiting made the IS-MPC 5-15x slower (NAO: 3-10 ms per cycle instead of 0.6 ms; the closed
loop at 0.7-1.5x real time instead of 5.5x). :func:`single_threaded_blas` sets the OpenBLAS
libraries loaded in the process (NumPy's and SciPy's bundled ``scipy_openblas``, or a system
OpenBLAS) to one thread for the duration of a block and restores them afterwards. Setting
``OPENBLAS_NUM_THREADS=1`` before NumPy is imported has the same effect.
"""

from __future__ import annotations

import contextlib
import ctypes
from collections.abc import Iterator
from typing import Any

_SETTERS = (
    ("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
    ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
    ("openblas_set_num_threads64_", "openblas_get_num_threads64_"),
    ("openblas_set_num_threads", "openblas_get_num_threads"),
)


def _openblas_controls() -> list[tuple[Any, Any]]:
    """(set, get) thread-count functions of every OpenBLAS mapped into the process (Linux;
    empty elsewhere or when none is found)."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as maps:
            paths = sorted({line.split()[-1] for line in maps if "openblas" in line.lower()})
    except OSError:
        return []
    out = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for set_name, get_name in _SETTERS:
            if hasattr(lib, set_name) and hasattr(lib, get_name):
                setter, getter = getattr(lib, set_name), getattr(lib, get_name)
                getter.restype = ctypes.c_int
                out.append((setter, getter))
                break
    return out


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run the block with every loaded OpenBLAS on one thread (a no-op if none is found)."""
    controls = _openblas_controls()
    before = [int(get()) for _, get in controls]
    for setter, _ in controls:
        setter(ctypes.c_int(1))
    try:
        yield
    finally:
        for (setter, _), n in zip(controls, before, strict=True):
            setter(ctypes.c_int(n))

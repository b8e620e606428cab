"""Worker processes and their BLAS threads: limits set where processes are started, never on import.

The damping identification does many small SVDs; BLAS threads only fight
over the cores there (measured: 7x slower with OpenBLAS threads on 2 cores).
:func:`limit_blas_threads` asks for one thread per process through the
environment (a user's own setting wins); it takes effect in the calling
process only if numpy is not loaded yet (the CLI calls it first thing), and
in every worker started afterwards by spawn (:func:`single_threaded_blas`).
"""
from __future__ import annotations

import contextlib
import os
import sys

BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


WORKERS_PER_CPU = 4


def max_workers() -> int:
    """The most worker processes a sweep may start: :data:`WORKERS_PER_CPU` per CPU, at least 8."""
    return max(8, WORKERS_PER_CPU * (os.cpu_count() or 1))


def check_workers(n, name: str = "workers") -> int:
    """A worker count from 1 to :func:`max_workers`, else :class:`~pyjsb_whirl.core.errors.UserError`."""
    from ..core.errors import UserError
    top = max_workers()
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= top:
        raise UserError(f"{name} must be a whole number from 1 to {top} ({WORKERS_PER_CPU} per CPU here), got {n!r}")
    return n


def _env_limited() -> bool:
    return all(os.environ.get(v) == "1" for v in BLAS_THREAD_VARS)


# numpy loaded after this module with the variables at 1 runs one BLAS thread
_state = {"limited": _env_limited()}


def limit_blas_threads() -> bool:
    """Ask for one BLAS thread in this process; True if numpy's BLAS honours it here."""
    if "numpy" not in sys.modules or _env_limited():
        _state["limited"] = True
    for var in BLAS_THREAD_VARS:
        os.environ.setdefault(var, "1")
    _state["limited"] = _state["limited"] and _env_limited()
    return _state["limited"]


def blas_limited() -> bool:
    """True when this process's BLAS runs one thread, so that a forked worker inherits no thread pool."""
    return _state["limited"]


@contextlib.contextmanager
def single_threaded_blas():
    """Worker processes started meanwhile get one BLAS/OpenMP thread each (unless the user set it)."""
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARS}
    for k in BLAS_THREAD_VARS:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v

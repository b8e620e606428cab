"""pyjsb_whirl: whirl flutter of a twin prop-rotor aircraft in JSBSim.

Physics core (no JSBSim): :mod:`params`, :mod:`aero`, :mod:`nacelle`, :mod:`flutter`.
"""
import os as _os
import sys as _sys

# The damping identification does many small SVDs; BLAS threads only fight over
# the cores there (measured: 7x slower with OpenBLAS threads on 2 cores). Set
# before numpy loads; a user's own setting wins.
BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
# True when numpy's BLAS started under these settings: numpy loaded before this
# package ignores them (unless they were in the environment already), and
# forked sweep workers would inherit its threads (see sweep.resolve_start_method)
BLAS_LIMIT_APPLIED = "numpy" not in _sys.modules or all(_os.environ.get(v) == "1" for v in BLAS_THREAD_VARS)
for _var in BLAS_THREAD_VARS:
    _os.environ.setdefault(_var, "1")

from .params import NacelleParams  # noqa: E402

__all__ = ["NacelleParams"]
__version__ = "0.1.0"

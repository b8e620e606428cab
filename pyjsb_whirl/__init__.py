"""pyjsb_whirl: whirl flutter of a twin prop-rotor aircraft in JSBSim.

Physics core (no JSBSim): :mod:`params`, :mod:`aero`, :mod:`nacelle`, :mod:`flutter`.
"""
import os as _os

# The damping identification does many small SVDs; BLAS threads only fight over
# the cores there (measured: 7x slower with OpenBLAS threads on 2 cores). Set
# before numpy loads; a user's own setting wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

from .params import NacelleParams  # noqa: E402

__all__ = ["NacelleParams"]
__version__ = "0.1.0"

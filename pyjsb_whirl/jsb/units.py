"""Units and frames between JSBSim (English units) and the SI physics core.

Frames, written down once (see also :mod:`pyjsb_whirl.jsb.coupling`):

* JSBSim body axes: x forward, y right, z down.
* JSBSim structural frame: inches, x aft, y right, z up.
"""
from __future__ import annotations

N_PER_LBF = 4.4482216152605                # newtons per lbf
LBF_PER_N = 1.0 / N_PER_LBF                # lbf per newton
NM_PER_LBFFT = 1.3558179483314004          # newton metres per lbf*ft
LBFFT_PER_NM = 1.0 / NM_PER_LBFFT          # lbf*ft per newton metre
M_PER_FT = 0.3048
M_PER_IN = 0.0254
KGM3_PER_SLUGFT3 = 515.378818


def structural_to_body_m(point_in, cg_in) -> tuple[float, float, float]:
    """A structural-frame point (in) as a body-axes offset from the CG (m): x fwd, y right, z down."""
    return ((cg_in[0] - point_in[0]) * M_PER_IN, (point_in[1] - cg_in[1]) * M_PER_IN,
            (cg_in[2] - point_in[2]) * M_PER_IN)

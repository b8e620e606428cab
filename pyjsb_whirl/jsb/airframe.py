"""The bare airframe (no whirl loads): trim and rigid-body modes from JSBSim's linearisation.

Used to check that the aircraft of ``aircraft/whirl12`` trims in level flight
and is stable in all its rigid-body modes (``pyjsb-whirl airframe``).
"""
from __future__ import annotations

import math

import jsbsim
import numpy as np

from .fdm import full_trim, level_flight
from .messages import jsbsim_calls
from .paths import ROOT
from .units import N_PER_LBF

LONGITUDINAL = ("Vt", "Alpha", "Theta", "Q")
LATERAL = ("Beta", "Phi", "P", "R")


def _mode_names(lon: np.ndarray, lat: np.ndarray) -> dict:
    """Name the eigenvalues of the longitudinal and lateral 4x4 blocks."""
    out = {}
    osc = sorted([e for e in lon if e.imag > 0], key=abs)
    if len(osc) == 2:
        out["phugoid"], out["short_period"] = osc
    real = sorted([e for e in lat if abs(e.imag) < 1e-9], key=lambda e: e.real)
    dutch = [e for e in lat if e.imag > 1e-9]
    if len(real) == 2:
        out["roll"], out["spiral"] = real
    if dutch:
        out["dutch_roll"] = dutch[0]
    return out


@jsbsim_calls
def airframe_modes(speed_mps: float, altitude_m: float = 300.0, dt: float = 0.0025, root=ROOT) -> dict:
    """Trim the bare airframe at ``speed_mps`` and linearise it.

    Returns the trim (alpha, elevator, throttle, thrust) and the named modes,
    each with eigenvalue, damping ratio and natural frequency; ``stable`` is
    True when every eigenvalue of the full matrix has a real part < 1e-4
    (the heading, position and altitude states are neutral).
    """
    fdm = level_flight(speed_mps, altitude_m, dt, root)
    full_trim(fdm)
    lin = jsbsim.FGLinearization(fdm)
    names = list(lin.x_names)
    a = np.asarray(lin.system_matrix)
    blk = lambda keys: np.linalg.eigvals(a[np.ix_([names.index(k) for k in keys], [names.index(k) for k in keys])])
    full = np.linalg.eigvals(a)
    modes = {}
    for name, e in _mode_names(blk(LONGITUDINAL), blk(LATERAL)).items():
        modes[name] = {"eigenvalue": [e.real, e.imag], "zeta": -e.real / abs(e), "omega_n_rad_s": abs(e)}
    return {
        "speed_mps": speed_mps,
        "alpha_deg": math.degrees(fdm["aero/alpha-rad"]),
        "elevator_deg": fdm["fcs/elevator-pos-deg"],
        "throttle": fdm["fcs/throttle-pos-norm[0]"],
        "thrust_per_engine_n": fdm["propulsion/engine[0]/thrust-lbs"] * N_PER_LBF,
        "modes": modes,
        "max_real_part": float(np.max(full.real)),
        "stable": bool(np.all(full.real < 1e-4)),
    }

"""The isolated nacelle's whirl modes against rotor speed (a Campbell diagram) and their n/rev crossings.

At a fixed airspeed V, the aircraft held fixed as in :mod:`pyjsb_whirl.core.flutter`,
the rotor speed Omega enters the nacelle's equations in two places:

* the gyroscopic coupling I_x Omega of eqs 5-6 splits the mount's natural
  frequency sqrt(k/I_n) into a backward whirl, which falls with Omega, and a
  forward whirl, which rises towards (I_x/I_n) Omega (in vacuum:
  :func:`~pyjsb_whirl.core.flutter.gyroscopic_frequencies`);
* the aerodynamics: K_a grows as Omega^2 (eq 15) and the inflow ratio
  mu = V/(Omega R) falls (eqs 16-18), so the backward whirl's damping changes
  sign at some Omega. That Omega is the critical rotor speed at V, and the
  same boundary as the critical speed at the nominal Omega
  (:func:`critical_rotor_speed`).

An n/rev line w = n Omega is where a rotor excitation at n times the rotor
speed resonates with a mode. n = 1 is a mass or aerodynamic imbalance; n = N_b
is the blade passage as the fixed frame sees it. Where those lines cross the
whirl frequencies (:func:`order_crossings`), the diagram shows its resonances.

References
----------
Campbell, W. (1924). The protection of steam-turbine disk wheels from axial
vibration. Transactions of the ASME 46, 31-160.
Reed, W. H. (1967). Review of propeller-rotor whirl flutter. NASA TR R-264.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .errors import UserError
from .flutter import max_real_part, modes
from .params import NacelleParams

DIRECTIONS = ("backward", "forward")


def at_rotor_speed(p: NacelleParams, omega: float) -> NacelleParams:
    """``p`` with the rotor speed ``omega`` (rad/s), validated as any parameter set."""
    return p.replace(omega=float(omega))


def whirl_eigenvalues(p: NacelleParams, speed: float) -> dict[str, complex]:
    """The backward and forward whirl eigenvalues (positive imaginary part) at ``speed`` (m/s).

    A direction that the eigenvectors do not show is left out (an overdamped
    corner: :func:`pyjsb_whirl.core.flutter.modes` then reports the real roots
    as "none").
    """
    return {m.direction: m.eigenvalue for m in modes(p, speed) if m.direction in DIRECTIONS}


def campbell_modes(p: NacelleParams, omegas, speed: float) -> dict[str, np.ndarray]:
    """Each whirl direction's eigenvalue at every rotor speed of ``omegas`` (rad/s), at ``speed`` (m/s).

    Returns ``{"backward": array, "forward": array}`` of complex eigenvalues,
    sigma + i omega_d (1/s), NaN where that direction has no oscillatory root.
    """
    out = {d: np.full(len(omegas), complex("nan")) for d in DIRECTIONS}
    for k, w in enumerate(omegas):
        for d, lam in whirl_eigenvalues(at_rotor_speed(p, w), speed).items():
            out[d][k] = lam
    return out


def critical_rotor_speed(p: NacelleParams, speed: float, omegas, xtol: float = 1e-6):
    """Where the nacelle loses stability as the rotor speeds up, at ``speed`` (m/s).

    The first rotor speed of the sorted grid ``omegas`` (rad/s) at which the
    largest real part of the eigenvalues is positive, and the one before it,
    bracket the root. Brent's method then refines it to ``xtol`` rad/s, as
    :func:`pyjsb_whirl.core.flutter.critical_speed` does for the airspeed.
    Returns ``(omega_rad_s, frequency_rad_s, direction)``, or None when the
    nacelle stays stable over the grid. :class:`UserError` when it is
    unstable at the grid's first rotor speed already (no crossing to find).
    """
    f = lambda w: max_real_part(at_rotor_speed(p, w), speed)
    values = [f(w) for w in omegas]
    if values[0] > 0:
        raise UserError(f"the nacelle is unstable at {speed:g} m/s already at the lowest rotor speed "
                        f"{omegas[0]:g} rad/s; start the rotor-speed range lower")
    for k in range(1, len(omegas)):
        if values[k] > 0:
            w = brentq(f, omegas[k - 1], omegas[k], xtol=xtol)
            least = max(modes(at_rotor_speed(p, w), speed), key=lambda m: m.eigenvalue.real)
            return w, least.frequency_rad_s, least.direction
    return None


def order_crossings(p: NacelleParams, speed: float, omegas, orders, xtol: float = 1e-6) -> list[dict]:
    """Where the n/rev lines w = n Omega cross each whirl frequency, for every n of ``orders``.

    Each sign change of omega_d(Omega) - n Omega between two neighbouring
    rotor speeds of ``omegas`` (rad/s) is refined by Brent's method to
    ``xtol`` rad/s. Returns one dict per crossing: ``order``, ``mode`` (the
    whirl direction), ``omega_rad_s`` and ``frequency_rad_s`` (= n Omega).
    """
    def gap(w, d, n):
        lam = whirl_eigenvalues(at_rotor_speed(p, w), speed).get(d)
        return math.nan if lam is None else lam.imag - n * w

    out = []
    for n in orders:
        for d in DIRECTIONS:
            g = [gap(w, d, n) for w in omegas]
            for k in range(1, len(omegas)):
                if np.isfinite(g[k - 1]) and np.isfinite(g[k]) and g[k - 1] * g[k] < 0:
                    w = brentq(gap, omegas[k - 1], omegas[k], args=(d, n), xtol=xtol)
                    out.append({"order": int(n), "mode": d, "omega_rad_s": w, "frequency_rad_s": n * w})
    return sorted(out, key=lambda c: (c["order"], c["omega_rad_s"]))

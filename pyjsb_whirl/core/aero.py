"""Quasi-steady propeller aerodynamics of Reed's whirl model (paper eqs 11-18).

Conventions (paper frame of the nacelle, used by the whole physics core):
theta nose-up, psi nose-right; F_y positive to the right, F_z positive UP;
effective angles theta* = theta + alpha, psi* = psi + beta_p, where beta_p is
the flow angle in the paper's sense (beta_p = -beta_JSBSim; see
:mod:`pyjsb_whirl.jsb.coupling`).

Inflow parameter. Eqs 16-18 integrate over eta = r/R with the parameter mu/pi.
The blade-element inflow angle at station eta is atan(V / (Omega r)), so the
parameter that appears next to eta in the integrands is V/(Omega R); hence the
paper's mu is the advance ratio J = V/(n D) = pi V/(Omega R), and

    lam = mu / pi = V / (Omega R).

With Table 1 this reading gives the isolated flutter speed 38.12 m/s; reading
mu/pi as V/(pi Omega R) would give 119.8 m/s.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from scipy import integrate

from .params import NacelleParams


def inflow_ratio(speed: float, omega: float, radius: float) -> float:
    """lam = mu/pi = V/(Omega R) (eqs 16-18, see module docstring). Dimensionless."""
    return speed / (omega * radius)


def a_integrals(lam: float, chord_ratio: float) -> tuple[float, float, float]:
    """A1, A2, A3 of eqs 16-18 in closed form for a constant chord.

    Parameters
    ----------
    lam : float
        Inflow ratio mu/pi = V/(Omega R), >= 0.
    chord_ratio : float
        c_b / R.

    Returns
    -------
    (A1, A2, A3) : tuple of float
        With s = sqrt(1 + lam^2) and h = asinh(1/lam):
        A1 = c/R lam^2 h,
        A2 = c/R lam (s - lam^2 h) / 2,
        A3 = c/R [s (1/4 - 3 lam^2/8) + 3 lam^4 h / 8]
        (standard antiderivatives of eta^k / sqrt(lam^2 + eta^2), k = 0, 2, 4).
        lam = 0 gives the limits (0, 0, c/(4R)). For lam > 4 the closed forms
        of A2, A3 lose digits to cancellation, and the binomial series of
        :func:`_moment_series` is used instead.
    """
    if lam < 0:
        raise ValueError("inflow ratio must be >= 0")
    if lam == 0.0:
        return 0.0, 0.0, chord_ratio / 4.0
    if lam > 4.0:
        return (chord_ratio * lam * lam * _moment_series(0, lam),
                chord_ratio * lam * _moment_series(2, lam),
                chord_ratio * _moment_series(4, lam))
    s = math.sqrt(1.0 + lam * lam)
    h = math.asinh(1.0 / lam)
    l2 = lam * lam
    a1 = chord_ratio * l2 * h
    a2 = chord_ratio * lam * (s - l2 * h) / 2.0
    a3 = chord_ratio * (s * (0.25 - 3.0 * l2 / 8.0) + 3.0 * l2 * l2 * h / 8.0)
    return a1, a2, a3


def _moment_series(m: int, lam: float, terms: int = 24) -> float:
    """int_0^1 eta^m / sqrt(lam^2 + eta^2) d eta for lam > 1, by the binomial series.

    1/sqrt(lam^2 + eta^2) = (1/lam) sum_k binom(-1/2, k) (eta/lam)^(2k), so the
    integral is (1/lam) sum_k binom(-1/2, k) lam^(-2k) / (m + 1 + 2k).
    """
    total, coef, x = 0.0, 1.0, 1.0 / (lam * lam)
    for k in range(terms):
        total += coef / (m + 1 + 2 * k)
        coef *= -(2 * k + 1) / (2 * k + 2) * x
    return total / lam


def a_integrals_quadrature(lam: float, chord_ratio: float) -> tuple[float, float, float]:
    """A1, A2, A3 of eqs 16-18 by adaptive quadrature (independent check)."""
    def q(fun):
        return integrate.quad(fun, 0.0, 1.0, epsabs=1e-13, epsrel=1e-12)[0]
    r = lambda eta: math.sqrt(lam * lam + eta * eta)
    a1 = chord_ratio * q(lambda eta: lam * lam / r(eta))
    a2 = chord_ratio * q(lambda eta: lam * eta * eta / r(eta))
    a3 = chord_ratio * q(lambda eta: eta ** 4 / r(eta))
    return a1, a2, a3


class HubCoefficients(NamedTuple):
    """Hub-load derivatives at one flight condition (eqs 11-15).

    All loads are ``N_b/2 * K_a`` (force, N) or ``N_b/2 * K_a * R`` (moment, N m)
    times the bracketed terms of eqs 11-14.
    """

    f0: float       # N_b/2 K_a, N
    m0: float       # N_b/2 K_a R, N m
    a1: float
    a2: float
    a3: float
    a1p: float      # A1' = lam A1
    a2p: float      # A2' = lam A2
    a: float        # pivot ratio
    omega: float
    radius: float


def hub_coefficients(p: NacelleParams, speed: float, rho: float | None = None) -> HubCoefficients:
    """Evaluate eqs 15-18 for true airspeed ``speed`` (m/s) and density ``rho`` (kg/m^3).

    ``rho`` defaults to ``p.rho``; the coupled run passes JSBSim's density.
    """
    rho = p.rho if rho is None else rho
    lam = inflow_ratio(max(speed, 0.0), p.omega, p.radius)
    a1, a2, a3 = a_integrals(lam, p.blade_chord / p.radius)
    ka = 0.5 * rho * p.cl_alpha * p.radius ** 4 * p.omega ** 2          # eq 15
    f0 = 0.5 * p.n_blades * ka
    return HubCoefficients(f0, f0 * p.radius, a1, a2, a3, lam * a1, lam * a2,
                           p.pivot_ratio, p.omega, p.radius)


def hub_loads(c: HubCoefficients, th_e: float, ps_e: float, thd_e: float, psd_e: float,
              thd_disk: float | None = None, psd_disk: float | None = None) -> tuple[float, float, float, float]:
    """Hub forces and moments, eqs 11-14, for a nacelle of sense +1.

    Parameters
    ----------
    c : HubCoefficients
    th_e, ps_e : float
        Effective pitch and yaw theta*, psi* of the angle terms (A1', A2'), rad (eqs 7-8).
    thd_e, psd_e : float
        The rates of the hub-translation terms (a A1, a A2), rad/s (eqs 9-10).
    thd_disk, psd_disk : float, optional
        The rates of the disk-rotation terms (A2, A3), rad/s; default the
        same as ``thd_e``, ``psd_e``, as eqs 11-14 print them. The two differ
        in the kinematic base motion (:mod:`pyjsb_whirl.core.nacelle`).

    Returns
    -------
    (F_y, F_z, M_y, M_z) : N, N, N m, N m, paper frame (F_z up).
    """
    w = c.omega
    thd_d = thd_e if thd_disk is None else thd_disk
    psd_d = psd_e if psd_disk is None else psd_disk
    fy = c.f0 * (c.a1p * ps_e - c.a * c.a1 * psd_e / w + c.a2 * thd_d / w)   # eq 11
    fz = c.f0 * (c.a1p * th_e - c.a * c.a1 * thd_e / w - c.a2 * psd_d / w)   # eq 12
    my = c.m0 * (c.a2p * ps_e - c.a * c.a2 * psd_e / w + c.a3 * thd_d / w)   # eq 13
    mz = c.m0 * (c.a2p * th_e - c.a * c.a2 * thd_e / w - c.a3 * psd_d / w)   # eq 14
    return fy, fz, my, mz


def pivot_moments(c: HubCoefficients, fy: float, fz: float, my: float, mz: float) -> tuple[float, float]:
    """Aerodynamic moments about the pivot, right-hand sides of eqs 5-6 (= eq 20).

    Returns
    -------
    (M_theta, M_psi) : N m; M_theta nose-up, M_psi nose-right.
    """
    ar = c.a * c.radius
    return -my + ar * fz, mz + ar * fy


"""Equations of motion of one nacelle on its flexible mount (paper eqs 5-10).

State ``x = (theta, psi, theta_dot, psi_dot)`` in rad and rad/s, paper frame
(theta nose-up, psi nose-right). Base motion ``b = (alpha, alpha_dot,
alpha_ddot, beta, beta_dot, beta_ddot)``: the flow angles of eqs 7-10 in the
paper's sense (psi* = psi + beta) and their first two time derivatives, so the
same function serves the isolated nacelle (b = 0) and the coupled run.

Rotation sense -1 is the mirror image in y of sense +1 (psi -> -psi,
beta -> -beta, F_y -> -F_y, M_z -> -M_z); it is implemented by that reflection,
so eqs 5-14 are coded once, as printed.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .aero import HubCoefficients, hub_loads, pivot_moments
from .params import NacelleParams

ZERO_BASE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def effective_angles(p: NacelleParams, x: Sequence[float], base: Sequence[float]):
    """theta*, psi*, theta*_dot, psi*_dot of eqs 7-10, in the mirrored frame of sense +1."""
    s = p.sense
    th, ps, thd, psd = x
    al, ald, _, be, bed, _ = base
    return th + al, s * (ps + be), thd + ald, s * (psd + bed)


def loads(p: NacelleParams, c: HubCoefficients, x: Sequence[float], base: Sequence[float] = ZERO_BASE):
    """Hub loads and pivot moments for state ``x`` and base motion ``base``.

    Returns
    -------
    (F_y, F_z, M_y, M_z, M_theta, M_psi) : N, N, N m, N m, N m, N m
        Paper frame of the nacelle (F_z up, M_theta nose-up, M_psi nose-right),
        already reflected back for sense -1.
    """
    the, pse, thde, psde = effective_angles(p, x, base)
    fy, fz, my, mz = hub_loads(c, the, pse, thde, psde)
    mth, mps = pivot_moments(c, fy, fz, my, mz)
    s = p.sense
    return s * fy, fz, my, s * mz, mth, s * mps


def derivative(p: NacelleParams, c: HubCoefficients, x: Sequence[float],
               base: Sequence[float] = ZERO_BASE) -> tuple[float, float, float, float]:
    """Time derivative of the nacelle state, eqs 5-10.

    Eq 5:  I_n theta*'' - I_x Omega psi*'  + C_theta theta' + K_theta theta = M_theta
    Eq 6:  I_n psi*''   + I_x Omega theta*' + C_psi psi'    + K_psi psi     = M_psi
    with theta*'' = theta'' + alpha'', psi*'' = psi'' + beta'' (eqs 7-10) and
    M_theta, M_psi the pivot moments (-M_y + aR F_z, M_z + aR F_y).
    """
    s = p.sense
    th, ps, thd, psd = x
    ps_m, psd_m = s * ps, s * psd                      # mirrored to sense +1
    the, pse, thde, psde = effective_angles(p, x, base)
    fy, fz, my, mz = hub_loads(c, the, pse, thde, psde)
    mth, mps = pivot_moments(c, fy, fz, my, mz)
    h = p.i_x * p.omega
    thdd_e = (h * psde - p.c_theta * thd - p.k_theta * th + mth) / p.i_n      # eq 5
    psdd_e = (-h * thde - p.c_psi * psd_m - p.k_psi * ps_m + mps) / p.i_n     # eq 6
    thdd = thdd_e - base[2]                                                   # eq 7
    psdd = s * (psdd_e - s * base[5])                                         # eq 8
    return thd, psd, thdd, psdd


def rk4_step(fun: Callable[[float, Sequence[float]], Sequence[float]],
             x: Sequence[float], dt: float) -> tuple[float, ...]:
    """One classical 4th-order Runge-Kutta step of ``x' = fun(tau, x)``, tau in [0, dt]."""
    n = len(x)
    k1 = fun(0.0, x)
    x2 = [x[i] + 0.5 * dt * k1[i] for i in range(n)]
    k2 = fun(0.5 * dt, x2)
    x3 = [x[i] + 0.5 * dt * k2[i] for i in range(n)]
    k3 = fun(0.5 * dt, x3)
    x4 = [x[i] + dt * k3[i] for i in range(n)]
    k4 = fun(dt, x4)
    return tuple(x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(n))


def _rk4_4(fun, x, dt: float) -> tuple[float, float, float, float]:
    """:func:`rk4_step` unrolled for the 4 nacelle states (same arithmetic, less overhead)."""
    x0, x1, x2, x3 = x
    h = 0.5 * dt
    a0, a1, a2, a3 = fun(0.0, x)
    b0, b1, b2, b3 = fun(h, (x0 + h * a0, x1 + h * a1, x2 + h * a2, x3 + h * a3))
    c0, c1, c2, c3 = fun(h, (x0 + h * b0, x1 + h * b1, x2 + h * b2, x3 + h * b3))
    d0, d1, d2, d3 = fun(dt, (x0 + dt * c0, x1 + dt * c1, x2 + dt * c2, x3 + dt * c3))
    k = dt / 6.0
    return (x0 + k * (a0 + 2.0 * b0 + 2.0 * c0 + d0), x1 + k * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
            x2 + k * (a2 + 2.0 * b2 + 2.0 * c2 + d2), x3 + k * (a3 + 2.0 * b3 + 2.0 * c3 + d3))


def step(p: NacelleParams, c: HubCoefficients, x: Sequence[float], dt: float,
         base: Sequence[float] = ZERO_BASE) -> tuple[float, float, float, float]:
    """Advance the nacelle state by ``dt`` seconds with RK4.

    Over the step the base motion is a quadratic with the constant second
    derivatives of ``base``: alpha(tau) = alpha + alpha' tau + alpha'' tau^2/2,
    same for beta (the coupling fits it to both ends of the airframe's step).
    The hub coefficients ``c`` (airspeed, density) are held over the step.
    """
    al, ald, aldd, be, bed, bedd = base
    if ald == 0.0 and aldd == 0.0 and bed == 0.0 and bedd == 0.0:
        fun = lambda tau, y: derivative(p, c, y, base)
    else:
        # RK4 samples the base motion at tau = 0, dt/2, dt only: evaluate it once per node
        nodes = {tau: (al + tau * (ald + 0.5 * tau * aldd), ald + tau * aldd, aldd,
                       be + tau * (bed + 0.5 * tau * bedd), bed + tau * bedd, bedd)
                 for tau in (0.0, 0.5 * dt, dt)}
        fun = lambda tau, y: derivative(p, c, y, nodes[tau])
    return _rk4_4(fun, x, dt)


def structural_matrices(p: NacelleParams, c: HubCoefficients):
    """Mass, damping and stiffness matrices of the isolated nacelle (aircraft fixed).

    Substituting eqs 11-14 into eqs 5-6 with alpha = beta = 0 (the a*A_2 rate
    terms cancel) gives, for sense +1,

        M = I_n 1
        D = [[C_theta + m0 (A3 + a^2 A1)/Omega, -I_x Omega],
             [I_x Omega, C_psi + m0 (A3 + a^2 A1)/Omega]]
        K = [[K_theta - m0 a A1', m0 A2'], [-m0 A2', K_psi - m0 a A1']]

    with m0 = N_b/2 K_a R. Sense -1 is the similarity T(.)T, T = diag(1, -1).
    Assembled independently of :func:`derivative`, which the tests compare.
    """
    m0, w, a = c.m0, c.omega, c.a
    aero_d = m0 * (c.a3 + a * a * c.a1) / w
    h = p.i_x * p.omega
    mass = p.i_n * np.eye(2)
    damp = np.array([[p.c_theta + aero_d, -h], [h, p.c_psi + aero_d]])
    stiff = np.array([[p.k_theta - m0 * a * c.a1p, m0 * c.a2p],
                      [-m0 * c.a2p, p.k_psi - m0 * a * c.a1p]])
    if p.sense == -1:
        t = np.diag([1.0, -1.0])
        damp, stiff = t @ damp @ t, t @ stiff @ t
    return mass, damp, stiff


def state_matrix(p: NacelleParams, c: HubCoefficients) -> np.ndarray:
    """4x4 state matrix A of the isolated nacelle, x' = A x, x = (theta, psi, theta', psi')."""
    mass, damp, stiff = structural_matrices(p, c)
    minv = np.linalg.inv(mass)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ stiff, -minv @ damp]])

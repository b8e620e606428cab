"""Equations of motion of one nacelle on its flexible mount (paper eqs 5-10), in two base-motion forms.

State ``x = (theta, psi, theta_dot, psi_dot)`` in rad and rad/s, paper frame
(theta nose-up, psi nose-right), relative to the airframe. Base motion
``b = (alpha, w_theta, a_theta, beta, w_psi, a_psi)``, paper sense
(psi* = psi + beta, beta = -beta_JSBSim):

* ``alpha``, ``beta``: the flow angles the angle terms of eqs 11-14 see
  (A1', A2'): the aircraft's (``flow=aircraft``) or those at the hub
  (``flow=local``, with omega x r);
* ``w_theta``, ``w_psi``: the base's pitch and yaw rate, rad/s;
* ``a_theta``, ``a_psi``: their time derivatives, rad/s^2.

What the rate terms see depends on the form (option ``base_motion``):

* ``"paper"`` (eqs 5-10 as printed): theta* = theta + alpha in every term, so
  w = alpha', a = alpha'' (the aircraft's), and the hub-translation terms
  (a A1, a A2), the disk-rotation terms (A2, A3), the inertia and the
  gyroscopic terms all see theta' + alpha'.
* ``"kinematic"`` (the default of a coupled run): the airframe's motion
  reaches the rotor through the flow at the hub (the angle terms) and through
  the body's rotation, w = q (r), a = q' (r'): the disk-rotation, inertia and
  gyroscopic terms see the inertial rates theta' + q, psi' + r; the
  hub-translation terms see the nacelle's rotation about its pivot only,
  theta' (psi'), since the body's share of the hub's velocity is already in
  the hub's flow angle. Heave and sideslip rates enter only as flow angles
  (quasi-steady), never as inertia: no alpha'' or beta'' in eqs 5-6.

With b = 0 both forms are the isolated nacelle (aircraft fixed).

Rotation sense -1 is the mirror image in y of sense +1 (psi -> -psi,
beta -> -beta, r -> -r, F_y -> -F_y, M_z -> -M_z); it is implemented by that
reflection, so eqs 5-14 are coded once, as printed.

This module is the reference, written equation by equation;
:mod:`pyjsb_whirl.core.kernel` is the hand-reduced copy the coupled run uses,
tested against it.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .aero import HubCoefficients, hub_loads, pivot_moments
from .params import NacelleParams

ZERO_BASE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
FORMS = ("kinematic", "paper")


def _translation_share(form: str) -> float:
    if form not in FORMS:
        raise ValueError(f"base-motion form must be one of {FORMS}, got {form!r}")
    return 1.0 if form == "paper" else 0.0


def effective_angles(p: NacelleParams, x: Sequence[float], base: Sequence[float], form: str = "kinematic"):
    """The angles and rates of eqs 7-10 each group of terms sees, in the mirrored frame of sense +1.

    Returns (theta_a, psi_a, theta_t', psi_t', theta_r', psi_r'): angle terms,
    hub-translation rates, disk-rotation (and gyroscopic) rates.
    """
    s = p.sense
    th, ps, thd, psd = x
    al, wa, _, be, wb, _ = base
    tr = _translation_share(form)
    return th + al, s * (ps + be), thd + tr * wa, s * (psd + tr * wb), thd + wa, s * (psd + wb)


def loads(p: NacelleParams, c: HubCoefficients, x: Sequence[float], base: Sequence[float] = ZERO_BASE,
          form: str = "kinematic"):
    """Hub loads and pivot moments for state ``x`` and base motion ``base``.

    Returns
    -------
    (F_y, F_z, M_y, M_z, M_theta, M_psi) : N, N, N m, N m, N m, N m
        Paper frame of the nacelle (F_z up, M_theta nose-up, M_psi nose-right),
        already reflected back for sense -1.
    """
    the, pse, thdt, psdt, thdr, psdr = effective_angles(p, x, base, form)
    fy, fz, my, mz = hub_loads(c, the, pse, thdt, psdt, thdr, psdr)     # eqs 11-14
    mth, mps = pivot_moments(c, fy, fz, my, mz)                         # eq 20
    s = p.sense
    return s * fy, fz, my, s * mz, mth, s * mps


def derivative(p: NacelleParams, c: HubCoefficients, x: Sequence[float],
               base: Sequence[float] = ZERO_BASE, form: str = "kinematic") -> tuple[float, float, float, float]:
    """Time derivative of the nacelle state, eqs 5-10.

    Eq 5:  I_n (theta'' + a_theta) - I_x Omega (psi' + w_psi) + C_theta theta' + K_theta theta = M_theta
    Eq 6:  I_n (psi'' + a_psi)   + I_x Omega (theta' + w_theta) + C_psi psi'  + K_psi psi     = M_psi
    (in the paper form w = alpha', a = alpha'': theta*'' and psi*' of eqs 7-10),
    M_theta, M_psi the pivot moments (-M_y + aR F_z, M_z + aR F_y).
    """
    s = p.sense
    th, ps, thd, psd = x
    ps_m, psd_m = s * ps, s * psd                      # mirrored to sense +1
    the, pse, thdt, psdt, thdr, psdr = effective_angles(p, x, base, form)
    fy, fz, my, mz = hub_loads(c, the, pse, thdt, psdt, thdr, psdr)
    mth, mps = pivot_moments(c, fy, fz, my, mz)
    h = p.i_x * p.omega
    thdd = (h * psdr - p.c_theta * thd - p.k_theta * th + mth) / p.i_n - base[2]      # eqs 5, 7
    psdd_m = (-h * thdr - p.c_psi * psd_m - p.k_psi * ps_m + mps) / p.i_n             # eq 6
    return thd, psd, thdd, s * psdd_m - base[5]                                       # eq 8


def pivot_reaction(p: NacelleParams, c: HubCoefficients, x: Sequence[float], base: Sequence[float] = ZERO_BASE,
                   form: str = "kinematic", gyro: bool = True) -> tuple[float, float]:
    """The moment the nacelle puts on the airframe at its pivot, eqs 20 + 22 (+ gyroscopic), term by term.

    (M_theta, M_psi), N m, nacelle axes: the aerodynamic pivot moment (eq 20),
    the nacelle's inertial reaction -I_n (theta'' + a_theta) of eq 22 (its
    relative acceleration q_p' = theta'' plus the base's; the rigid part of
    the point mass is JSBSim's), and, with ``gyro``, the rotor's gyroscopic
    moment -omega x h with omega the nacelle's inertial rate and
    h = -sense I_x Omega along the nacelle's x axis. By eqs 5-6 the sum with
    ``gyro`` equals the spring-and-damper moment K theta + C theta'
    (:func:`mount_moment`); without it, it is eqs 20-22 as printed.
    """
    s = p.sense
    _, _, _, _, mth, mps = loads(p, c, x, base, form)
    _, _, thdd, psdd = derivative(p, c, x, base, form)
    m_th = mth - p.i_n * (thdd + base[2])                                   # eqs 20, 22
    m_ps = mps - p.i_n * (psdd + base[5])
    if gyro:
        h = p.i_x * p.omega
        m_th += s * h * (x[3] + base[4])                                    # -omega x h, pitch
        m_ps -= s * h * (x[2] + base[1])                                    # yaw
    return m_th, m_ps


def mount_moment(p: NacelleParams, x: Sequence[float]) -> tuple[float, float]:
    """The spring-and-damper moment the mount transmits, (K_theta theta + C_theta theta', K_psi psi + C_psi psi')."""
    return p.k_theta * x[0] + p.c_theta * x[2], p.k_psi * x[1] + p.c_psi * x[3]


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
         base: Sequence[float] = ZERO_BASE, form: str = "kinematic",
         base_at: Callable[[float], Sequence[float]] | None = None) -> tuple[float, float, float, float]:
    """Advance the nacelle state by ``dt`` seconds with RK4.

    ``base_at(tau)``, if given, is the base motion at time tau into the step.
    Otherwise the base motion is the paper form's quadratic with the constant
    second derivatives of ``base``: alpha(tau) = alpha + alpha' tau +
    alpha'' tau^2/2, w = alpha'(tau), a = alpha'', same for beta. The hub
    coefficients ``c`` (airspeed, density) are held over the step.
    """
    if base_at is not None:
        return _rk4_4(lambda tau, y: derivative(p, c, y, base_at(tau), form), x, dt)
    al, ald, aldd, be, bed, bedd = base
    if ald == 0.0 and aldd == 0.0 and bed == 0.0 and bedd == 0.0:
        fun = lambda tau, y: derivative(p, c, y, base, form)
    else:
        # RK4 samples the base motion at tau = 0, dt/2, dt only: evaluate it once per node
        nodes = {tau: (al + tau * (ald + 0.5 * tau * aldd), ald + tau * aldd, aldd,
                       be + tau * (bed + 0.5 * tau * bedd), bed + tau * bedd, bedd)
                 for tau in (0.0, 0.5 * dt, dt)}
        fun = lambda tau, y: derivative(p, c, y, nodes[tau], form)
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
    a = np.zeros((4, 4))             # filled in place: np.block took 3/4 of an eigenvalue scan's time
    a[0, 2] = a[1, 3] = 1.0
    a[2:, :2] = -minv @ stiff
    a[2:, 2:] = -minv @ damp
    return a

"""One nacelle's per-step arithmetic, reduced by hand for the coupled run's inner loop.

The coupled run evaluates eqs 5-14 several times per JSBSim step for each
nacelle (loads, a mid-step rate for the FCS, four RK4 stages), then rotates
the loads into body axes (eq 23). ``nacelle.py`` codes eqs 5-14 as printed,
through named tuples and helper calls; here the same equations are written
out once in scalars, as plain functions of floats and tuples of floats.
``nacelle.py`` stays the reference: ``tests/test_kernel.py`` checks every
function here against it (to rounding).

One coupled step is one call of :func:`coefficients` per distinct rotor and
one of :func:`advance_and_outputs` per distinct nacelle. (Compiled by numba, the same functions made the coupled step 1.8
times the bare JSBSim step instead of about 2.6, but an 82-case sweep only
4 % faster, and every process paid about 0.5 s to import numba: not adopted;
see README, Benchmarks.)

The reduction (sense +1, m0 = N_b/2 K_a R, w = Omega, a = pivot ratio):
substituting eqs 11-14 into the pivot moments M_theta = -M_y + aR F_z,
M_psi = M_z + aR F_y (eq 20) makes the a*A2 rate terms cancel:

    M_theta = K1 theta* - K2 psi* - D theta*'
    M_psi   = K2 theta* + K1 psi* - D psi*'
    K1 = m0 a A1',  K2 = m0 A2',  D = m0 (A3 + a^2 A1) / w

(the same terms as :func:`pyjsb_whirl.nacelle.structural_matrices`). Rotation
sense -1 is the mirror image in y, as in ``nacelle.py``.

Tuples used throughout:

* ``k``: the nacelle's constants, :func:`constants`;
* ``c``: the load derivatives of one flight condition, :func:`coefficients`
  (fy_ps, fy_psd, fy_thd, my_ps, my_psd, my_thd, K1, K2, D): F_y = fy_ps psi*
  - fy_psd psi*' + fy_thd theta*' (eq 11), F_z = fy_ps theta* - fy_psd theta*'
  - fy_thd psi*' (eq 12), M_y and M_z alike with the my_ terms (eqs 13-14);
* ``x = (theta, psi, theta', psi')`` and ``b = (alpha, alpha', alpha'', beta,
  beta', beta'')`` as in ``nacelle.py``.
"""
from __future__ import annotations

import math

from .aero import a_integrals
from .params import NacelleParams


# ---- the named contract: what the kernel takes and returns, in order ----
#: one nacelle's state x
STATE_NAMES = ("theta_rad", "psi_rad", "theta_dot_rad_s", "psi_dot_rad_s")
#: its base motion b (paper sense, eqs 7-10)
BASE_NAMES = ("alpha_rad", "alpha_dot_rad_s", "alpha_ddot_rad_s2", "beta_rad", "beta_dot_rad_s", "beta_ddot_rad_s2")
#: the loads of one instant (paper frame of the nacelle; eqs 11-14, 20; T0)
LOAD_NAMES = ("hub_fy_n", "hub_fz_n", "hub_my_nm", "hub_mz_nm", "pivot_m_theta_nm", "pivot_m_psi_nm", "thrust_n")
#: the signals written to JSBSim for a step: the mid-step state (for the FCS), the
#: hub loads, the force on the airframe at the pivot (magnitude lbf, unit direction,
#: body axes) and the moment (magnitude lbf ft, unit direction)
SIGNAL_NAMES = ("theta_mid_rad", "psi_mid_rad", "theta_dot_mid_rad_s", "psi_dot_mid_rad_s",
                "hub_fy_n", "hub_fz_n", "hub_my_nm", "hub_mz_nm",
                "force_lbf", "force_x", "force_y", "force_z",
                "moment_lbf_ft", "moment_l", "moment_m", "moment_n")
#: what :func:`outputs` returns
OUTPUT_NAMES = LOAD_NAMES + SIGNAL_NAMES
#: what :func:`advance_and_outputs` returns: state and base motion at t + dt, then the outputs
STEP_NAMES = STATE_NAMES + BASE_NAMES + OUTPUT_NAMES


def span(names, part) -> slice:
    """The slice of ``names`` (e.g. :data:`STEP_NAMES`) that holds the names of ``part``, in order (unique)."""
    names, part = tuple(names), tuple(part)
    hits = [i for i in range(len(names) - len(part) + 1) if names[i:i + len(part)] == part]
    if len(hits) != 1:
        raise ValueError(f"{len(hits)} places hold the names {part}")
    return slice(hits[0], hits[0] + len(part))


# indices into the constants tuple
_S, _INV_IN, _H, _K_TH, _K_PS, _C_TH, _C_PS, _AR, _F0_PER_RHO, _RADIUS, _OMEGA, _OMEGA_R, _A, _CHORD, _HX = range(15)


def constants(p: NacelleParams) -> tuple:
    """The constants of one nacelle, in the order of the ``_S`` ... ``_HX`` indices."""
    return (float(p.sense), 1.0 / p.i_n, p.i_x * p.omega, p.k_theta, p.k_psi, p.c_theta, p.c_psi,
            p.pivot_ratio * p.radius,
            0.25 * p.n_blades * p.cl_alpha * p.radius ** 4 * p.omega ** 2,   # N_b/2 K_a / rho (eq 15)
            p.radius, p.omega, p.omega * p.radius, p.pivot_ratio, p.blade_chord / p.radius,
            -p.sense * p.i_x * p.omega)                 # rotor angular momentum along body x


def coefficients(k, speed, rho):
    """Eqs 15-18 at true airspeed ``speed`` (m/s) and density ``rho`` (kg/m^3): the tuple ``c``."""
    lam = max(speed, 0.0) / k[_OMEGA_R]
    a1, a2, a3 = a_integrals(lam, k[_CHORD])
    f0 = k[_F0_PER_RHO] * rho
    m0 = f0 * k[_RADIUS]
    a, w = k[_A], k[_OMEGA]
    return (f0 * lam * a1, f0 * a * a1 / w, f0 * a2 / w,
            m0 * lam * a2, m0 * a * a2 / w, m0 * a3 / w,
            m0 * a * lam * a1, m0 * lam * a2, m0 * (a3 + a * a * a1) / w)


def loads(k, c, x, b):
    """(F_y, F_z, M_y, M_z, M_theta, M_psi) as :func:`pyjsb_whirl.nacelle.loads`."""
    s = k[_S]
    the, pse = x[0] + b[0], s * (x[1] + b[3])                       # eqs 7-8
    thde, psde = x[2] + b[1], s * (x[3] + b[4])                     # eqs 9-10
    fy = c[0] * pse - c[1] * psde + c[2] * thde                     # eq 11
    fz = c[0] * the - c[1] * thde - c[2] * psde                     # eq 12
    my = c[3] * pse - c[4] * psde + c[5] * thde                     # eq 13
    mz = c[3] * the - c[4] * thde - c[5] * psde                     # eq 14
    ar = k[_AR]
    return s * fy, fz, my, s * mz, -my + ar * fz, s * (mz + ar * fy)    # eq 20


def _accel(k, k1, k2, d, th, ps, thd, psd, al, ald, aldd, be, bed, bedd):
    s, inv_in, hh, k_th, k_ps, c_th, c_ps = k[:7]
    the, pse, thde, psde = th + al, s * (ps + be), thd + ald, s * (psd + bed)    # eqs 7-10
    thdd = (hh * psde - c_th * thd - k_th * th
            + k1 * the - k2 * pse - d * thde) * inv_in - aldd                      # eqs 5, 7
    psdd = (s * (-hh * thde + k2 * the + k1 * pse - d * psde)
            - c_ps * psd - k_ps * ps) * inv_in - bedd                               # eqs 6, 8
    return thdd, psdd


def acceleration(k, c, x, b):
    """(theta'', psi'') of eqs 5-10, as the last two entries of :func:`pyjsb_whirl.nacelle.derivative`."""
    return _accel(k, c[6], c[7], c[8], x[0], x[1], x[2], x[3], b[0], b[1], b[2], b[3], b[4], b[5])


def equilibrium(k, c, b):
    """Static equilibrium (theta, psi) for the flow angles of ``b`` (rates and accelerations taken 0).

    With the rates zero, eqs 5-6 are affine in (theta, psi): the accelerations
    at (0, 0), (1, 0) and (0, 1) of :func:`acceleration` give the 2x2 system,
    solved by Cramer's rule. Returns the state (theta, psi, 0, 0).
    """
    static = (b[0], 0.0, 0.0, b[3], 0.0, 0.0)
    g0 = acceleration(k, c, (0.0, 0.0, 0.0, 0.0), static)
    g1 = acceleration(k, c, (1.0, 0.0, 0.0, 0.0), static)
    g2 = acceleration(k, c, (0.0, 1.0, 0.0, 0.0), static)
    a11, a21 = g1[0] - g0[0], g1[1] - g0[1]
    a12, a22 = g2[0] - g0[0], g2[1] - g0[1]
    det = a11 * a22 - a12 * a21
    if det == 0.0 or not math.isfinite(det):
        raise ZeroDivisionError("no static equilibrium: the mount has no net stiffness")
    th = (-g0[0] * a22 + g0[1] * a12) / det
    ps = (-g0[1] * a11 + g0[0] * a21) / det
    return (th, ps, 0.0, 0.0)


def step(k, c, x, dt, b):
    """RK4 over ``dt`` with the quadratic base motion of ``b``, as :func:`pyjsb_whirl.nacelle.step`."""
    k1, k2, d = c[6], c[7], c[8]
    th, ps, thd, psd = x
    al, ald, aldd, be, bed, bedd = b
    h = 0.5 * dt
    # base motion at the RK4 nodes tau = 0, dt/2, dt
    alh, aldh = al + h * (ald + 0.5 * h * aldd), ald + h * aldd
    beh, bedh = be + h * (bed + 0.5 * h * bedd), bed + h * bedd
    al1, ald1 = al + dt * (ald + 0.5 * dt * aldd), ald + dt * aldd
    be1, bed1 = be + dt * (bed + 0.5 * dt * bedd), bed + dt * bedd
    a2, a3 = _accel(k, k1, k2, d, th, ps, thd, psd, al, ald, aldd, be, bed, bedd)
    b0, b1 = thd + h * a2, psd + h * a3
    b2, b3 = _accel(k, k1, k2, d, th + h * thd, ps + h * psd, b0, b1, alh, aldh, aldd, beh, bedh, bedd)
    c0, c1 = thd + h * b2, psd + h * b3
    c2, c3 = _accel(k, k1, k2, d, th + h * b0, ps + h * b1, c0, c1, alh, aldh, aldd, beh, bedh, bedd)
    d0, d1 = thd + dt * c2, psd + dt * c3
    d2, d3 = _accel(k, k1, k2, d, th + dt * c0, ps + dt * c1, d0, d1, al1, ald1, aldd, be1, bed1, bedd)
    q = dt / 6.0
    return (th + q * (thd + 2.0 * b0 + 2.0 * c0 + d0), ps + q * (psd + 2.0 * b1 + 2.0 * c1 + d1),
            thd + q * (a2 + 2.0 * b2 + 2.0 * c2 + d2), psd + q * (a3 + 2.0 * b3 + 2.0 * c3 + d3))


def airframe_loads(theta, psi, fy, fz_up, m_theta, m_psi, t0):
    """Force (N) and moment (N m) on the airframe at the pivot, body axes (eqs 19-24).

    The hub force [T0, F_y, F_z] (eq 19) and the pivot moment [0, M_theta,
    M_psi] (eq 20) rotated by R = Rz(psi) Ry(theta) (eq 23, written out), T0
    along body x taken off (the engine's thruster applies it). Returns
    (F_x, F_y, F_z, M_x, M_y, M_z).
    """
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    fz = -fz_up
    return (cp * ct * t0 - sp * fy + cp * st * fz - t0,
            sp * ct * t0 + cp * fy + sp * st * fz,
            -st * t0 + ct * fz,
            -sp * m_theta + cp * st * m_psi,
            cp * m_theta + sp * st * m_psi,
            ct * m_psi)


def _magnitude_direction(vx, vy, vz, unit):
    """An external reaction as magnitude (``|v|`` times ``unit``) and unit direction.

    JSBSim does not normalise directions set at run time; a unit vector keeps
    the magnitude property meaningful. A zero vector gets direction x.
    """
    norm = math.sqrt(vx * vx + vy * vy + vz * vz)
    if norm == 0.0:
        return 0.0, 1.0, 0.0, 0.0
    return norm * unit, vx / norm, vy / norm, vz / norm


def outputs(k, c, x, b, dt, p, q, r, thrust, mount, tilt, gyro, force_unit, moment_unit):
    """What one nacelle writes for a step: :data:`OUTPUT_NAMES` (7 loads, then the 16 signals).

    Loads: F_y, F_z, M_y, M_z, M_theta, M_psi (``mount``: the spring and
    damper moments instead of the aerodynamic ones), T0. Signals
    (:data:`SIGNAL_NAMES`): theta, psi and their rates at
    mid-step (the FCS holds its output over the step), the four hub loads,
    the hub force as magnitude (times ``force_unit``) and unit direction, the
    pivot moment (plus, with ``gyro``, the rotor's gyroscopic moment from the
    body rates p, q, r: -omega x h) likewise (times ``moment_unit``).
    """
    th, ps, thd, psd = x
    fy, fz, my, mz, mth, mps = loads(k, c, x, b)
    thdd, psdd = acceleration(k, c, x, b)
    if mount:
        mth = k[_K_TH] * th + k[_C_TH] * thd
        mps = k[_K_PS] * ps + k[_C_PS] * psd
    fbx, fby, fbz, mbx, mby, mbz = airframe_loads(th, ps, fy, fz, mth, mps, thrust if tilt else 0.0)
    if gyro:
        mby -= r * k[_HX]
        mbz += q * k[_HX]
    h = 0.5 * dt
    return ((fy, fz, my, mz, mth, mps, thrust,
             th + h * thd, ps + h * psd, thd + h * thdd, psd + h * psdd, fy, fz, my, mz)
            + _magnitude_direction(fbx, fby, fbz, force_unit)
            + _magnitude_direction(mbx, mby, mbz, moment_unit))


def advance(k, c, x, b, dt, a1, ad0, b1, bd0):
    """RK4 from t to t + dt; returns the state at t + dt and the base motion there (4 + 6 values).

    ``b`` is the base motion at t; ``a1``, ``b1`` the flow angles at t + dt
    and ``ad0``, ``bd0`` their rates at t (JSBSim's rates lag one step). Over
    the step the base motion is the quadratic through both angles with the
    slope at t; its curvature is the alpha'' (beta'') of eqs 5-10, its end
    slope the rate at t + dt.
    """
    a0, b0 = b[0], b[3]
    add = 2.0 * (a1 - a0 - ad0 * dt) / (dt * dt)
    bdd = 2.0 * (b1 - b0 - bd0 * dt) / (dt * dt)
    return step(k, c, x, dt, (a0, ad0, add, b0, bd0, bdd)) + (a1, ad0 + add * dt, add, b1, bd0 + bdd * dt, bdd)


def advance_and_outputs(k, c, x, b, dt, c_end, a1, ad0, b1, bd0, p, q, r, thrust,
                        mount, tilt, gyro, force_unit, moment_unit):
    """One whole nacelle step after ``fdm.run()``, in one call (the coupled run's inner loop).

    :func:`advance` from t to t + dt, then :func:`outputs` there with
    ``c_end``, the :func:`coefficients` at t + dt (they depend on the rotor,
    not on its sense: one set serves both nacelles). Returns the 33 values of
    :data:`STEP_NAMES`: the state and base motion at t + dt, then :func:`outputs`.
    """
    xb = advance(k, c, x, b, dt, a1, ad0, b1, bd0)
    return xb + outputs(k, c_end, xb[:4], xb[4:], dt, p, q, r, thrust, mount, tilt, gyro,
                        force_unit, moment_unit)

"""One nacelle's per-step arithmetic, reduced by hand for the coupled run's inner loop.

The coupled run evaluates eqs 5-14 several times per JSBSim step for each
nacelle (loads, the rates the FCS reads, four RK4 stages), then rotates
the loads into body axes (eq 23). :mod:`pyjsb_whirl.core.nacelle` codes eqs
5-14 as printed, through named tuples and helper calls, in both base-motion
forms; here the same equations are written out once in scalars, as plain
functions of floats and tuples of floats. ``nacelle.py`` stays the reference:
``tests/test_kernel.py`` checks every function here against it (to rounding).

One coupled step is one call of :func:`coefficients` per distinct rotor and
one of :func:`advance_and_outputs` per nacelle: the pure-Python run loop
(without numba, or with ``PYJSB_WHIRL_JIT=0``). With numba the run takes
:mod:`pyjsb_whirl.core.fastkernel`, which restates these functions operation
for operation and does a whole coupled step, every nacelle and the log row,
in one compiled call; ``tests/test_fast_loop.py`` checks that its floats and
the runs' flight logs are bit for bit this module's (a change here must be
made there too).

The reduction (sense +1, m0 = N_b/2 K_a R, w = Omega, a = pivot ratio):
substituting eqs 11-14 into the pivot moments M_theta = -M_y + aR F_z,
M_psi = M_z + aR F_y (eq 20) gives

    M_theta = K1 theta_a - K2 psi_a - Dt theta_t' - Dd theta_r' + E (psi_t' - psi_r')
    M_psi   = K2 theta_a + K1 psi_a - Dt psi_t'   - Dd psi_r'   - E (theta_t' - theta_r')
    K1 = m0 a A1',  K2 = m0 A2',  Dt = m0 a^2 A1 / w,  Dd = m0 A3 / w,  E = m0 a A2 / w

with _a the angle terms' angles, _t' the hub-translation rates and _r' the
disk-rotation rates (:func:`pyjsb_whirl.core.nacelle.effective_angles`). In
the paper form _t' = _r' and the E terms cancel (D = Dt + Dd as in
:func:`pyjsb_whirl.core.nacelle.structural_matrices`). Rotation sense -1 is
the mirror image in y, as in ``nacelle.py``.

Tuples used throughout (their names are the contract the coupling builds on):

* ``k``: the nacelle's constants and its base-motion form, :func:`constants`;
* ``c``: the load derivatives of one flight condition, :func:`coefficients`;
* ``x``: :data:`STATE_NAMES`;
* ``ch``: the airframe channels one nacelle sees at an instant,
  :data:`CHANNEL_NAMES`: the aircraft's flow angles with their first two
  derivatives, the body pitch and yaw rates with their derivatives, and the
  local-flow corrections of the hub (zero with ``flow=aircraft``);
* ``b``: the base motion of eqs 5-10 made from them (:func:`base_of`),
  ``nacelle.py``'s (angle, rate, acceleration) per axis.
"""
from __future__ import annotations

import math

from .aero import a_integrals
from .params import NacelleParams


# ---- the named contract: what the kernel takes and returns, in order ----
#: one nacelle's state x
STATE_NAMES = ("theta_rad", "psi_rad", "theta_dot_rad_s", "psi_dot_rad_s")
#: the airframe channels a nacelle sees at an instant (paper sense: beta = -beta_JSBSim, r nose-right)
CHANNEL_NAMES = ("alpha_rad", "alpha_dot_rad_s", "alpha_ddot_rad_s2", "q_rad_s", "q_dot_rad_s2", "alpha_local_rad",
                 "beta_rad", "beta_dot_rad_s", "beta_ddot_rad_s2", "r_rad_s", "r_dot_rad_s2", "beta_local_rad")
#: what the coupling reads after a JSBSim step (t + dt): the angles and rates there, the
#: derivatives JSBSim reports (those of t: they lag one step), the local-flow corrections
READ_NAMES = ("alpha_rad", "alpha_dot_rad_s", "q_rad_s", "q_dot_rad_s2", "alpha_local_rad",
              "beta_rad", "beta_dot_rad_s", "r_rad_s", "r_dot_rad_s2", "beta_local_rad")
#: the base motion of eqs 5-10 (nacelle.py): per axis the flow angle, the base rate, its derivative
BASE_NAMES = ("alpha_flow_rad", "w_theta_rad_s", "a_theta_rad_s2", "beta_flow_rad", "w_psi_rad_s", "a_psi_rad_s2")
#: what :func:`acceleration` returns
ACCELERATION_NAMES = ("theta_ddot_rad_s2", "psi_ddot_rad_s2")
#: the loads of one instant (paper frame of the nacelle; eqs 11-14, 20; T0)
LOAD_NAMES = ("hub_fy_n", "hub_fz_n", "hub_my_nm", "hub_mz_nm", "pivot_m_theta_nm", "pivot_m_psi_nm", "thrust_n")
#: the signals written to JSBSim for a step: the angles and rates the FCS reads (:func:`outputs`), the
#: hub loads, the force on the airframe at the pivot (magnitude lbf, unit direction,
#: body axes) and the moment (magnitude lbf ft, unit direction)
SIGNAL_NAMES = ("theta_fcs_rad", "psi_fcs_rad", "theta_dot_fcs_rad_s", "psi_dot_fcs_rad_s",
                "hub_fy_n", "hub_fz_n", "hub_my_nm", "hub_mz_nm",
                "force_lbf", "force_x", "force_y", "force_z",
                "moment_lbf_ft", "moment_l", "moment_m", "moment_n")
#: one nacelle's memory of the step before, for the predicted coupling (:func:`outputs`): the
#: force and moment on the airframe (body axes, N and N m) of the last outputs; ``held`` 1.0 once
#: it holds them (0.0: nothing to predict from, :data:`NO_MEMORY`)
MEMORY_NAMES = ("force_x_n", "force_y_n", "force_z_n", "moment_x_nm", "moment_y_nm", "moment_z_nm", "held")
NO_MEMORY = (0.0,) * len(MEMORY_NAMES)
#: what :func:`outputs` returns
OUTPUT_NAMES = LOAD_NAMES + SIGNAL_NAMES + MEMORY_NAMES
#: what :func:`advance_and_outputs` returns: state and channels at t + dt, then the outputs
STEP_NAMES = STATE_NAMES + CHANNEL_NAMES + OUTPUT_NAMES


def span(names, part) -> slice:
    """The slice of ``names`` (e.g. :data:`STEP_NAMES`) that holds the names of ``part``, in order (unique)."""
    names, part = tuple(names), tuple(part)
    hits = [i for i in range(len(names) - len(part) + 1) if names[i:i + len(part)] == part]
    if len(hits) != 1:
        raise ValueError(f"{len(hits)} places hold the names {part}")
    return slice(hits[0], hits[0] + len(part))


# indices into the constants tuple
(_S, _INV_IN, _H, _K_TH, _K_PS, _C_TH, _C_PS, _AR, _F0_PER_RHO, _RADIUS, _OMEGA, _OMEGA_R, _A, _CHORD,
 _I_N, _TR) = range(16)
FORMS = ("kinematic", "paper")


def constants(p: NacelleParams, form: str = "kinematic") -> tuple:
    """The constants of one nacelle and its base-motion form ("kinematic" or "paper"), by the ``_S`` ... indices."""
    if form not in FORMS:
        raise ValueError(f"base-motion form must be one of {FORMS}, got {form!r}")
    return (float(p.sense), 1.0 / p.i_n, p.i_x * p.omega, p.k_theta, p.k_psi, p.c_theta, p.c_psi,
            p.pivot_ratio * p.radius,
            0.25 * p.n_blades * p.cl_alpha * p.radius ** 4 * p.omega ** 2,   # N_b/2 K_a / rho (eq 15)
            p.radius, p.omega, p.omega * p.radius, p.pivot_ratio, p.blade_chord / p.radius,
            p.i_n, 1.0 if form == "paper" else 0.0)


def coefficients(k, speed, rho):
    """Eqs 15-18 at true airspeed ``speed`` (m/s) and density ``rho`` (kg/m^3): the tuple ``c``.

    (fy_ps, fy_psd, fy_thd, my_ps, my_psd, my_thd, K1, K2, Dt, Dd, E): F_y =
    fy_ps psi_a - fy_psd psi_t' + fy_thd theta_r' (eq 11), F_z = fy_ps theta_a
    - fy_psd theta_t' - fy_thd psi_r' (eq 12), M_y and M_z alike with the my_
    terms (eqs 13-14); K1 ... E of the module docstring.
    """
    lam = max(speed, 0.0) / k[_OMEGA_R]
    a1, a2, a3 = a_integrals(lam, k[_CHORD])
    f0 = k[_F0_PER_RHO] * rho
    m0 = f0 * k[_RADIUS]
    a, w = k[_A], k[_OMEGA]
    return (f0 * lam * a1, f0 * a * a1 / w, f0 * a2 / w,
            m0 * lam * a2, m0 * a * a2 / w, m0 * a3 / w,
            m0 * a * lam * a1, m0 * lam * a2, m0 * a * a * a1 / w, m0 * a3 / w, m0 * a * a2 / w)


def base_of(k, ch):
    """The base motion ``b`` of eqs 5-10 from the channels ``ch``, in the nacelle's form.

    Angle terms: the flow angle plus the local-flow correction. Paper form:
    w = alpha', a = alpha''; kinematic form: w = q, a = q' (r, r' for yaw).
    """
    if k[_TR]:
        return (ch[0] + ch[5], ch[1], ch[2], ch[6] + ch[11], ch[7], ch[8])
    return (ch[0] + ch[5], ch[3], ch[4], ch[6] + ch[11], ch[9], ch[10])


def loads(k, c, x, b):
    """(F_y, F_z, M_y, M_z, M_theta, M_psi) as :func:`pyjsb_whirl.core.nacelle.loads`."""
    s, tr = k[_S], k[_TR]
    the, pse = x[0] + b[0], s * (x[1] + b[3])                       # eqs 7-8: angle terms
    thdt, psdt = x[2] + tr * b[1], s * (x[3] + tr * b[4])           # eqs 9-10: hub translation
    thdr, psdr = x[2] + b[1], s * (x[3] + b[4])                     # disk rotation
    fy = c[0] * pse - c[1] * psdt + c[2] * thdr                     # eq 11
    fz = c[0] * the - c[1] * thdt - c[2] * psdr                     # eq 12
    my = c[3] * pse - c[4] * psdt + c[5] * thdr                     # eq 13
    mz = c[3] * the - c[4] * thdt - c[5] * psdr                     # eq 14
    ar = k[_AR]
    return s * fy, fz, my, s * mz, -my + ar * fz, s * (mz + ar * fy)    # eq 20


def _accel(k, c, th, ps, thd, psd, b):
    s, inv_in, hh, k_th, k_ps, c_th, c_ps = k[:7]
    tr = k[_TR]
    al, wa, aa, be, wb, ab = b
    the, pse = th + al, s * (ps + be)                                        # eqs 7-8
    thdt, psdt = thd + tr * wa, s * (psd + tr * wb)                          # eqs 9-10
    thdr, psdr = thd + wa, s * (psd + wb)
    k1, k2, dt_, dd, e = c[6], c[7], c[8], c[9], c[10]
    mth = k1 * the - k2 * pse - dt_ * thdt - dd * thdr + e * (psdt - psdr)   # eqs 11-14, 20
    mps = k2 * the + k1 * pse - dt_ * psdt - dd * psdr - e * (thdt - thdr)
    thdd = (hh * psdr - c_th * thd - k_th * th + mth) * inv_in - aa          # eq 5
    psdd = (s * (mps - hh * thdr) - c_ps * psd - k_ps * ps) * inv_in - ab    # eq 6
    return thdd, psdd


def acceleration(k, c, x, b):
    """(theta'', psi'') of eqs 5-10, as the last two entries of :func:`pyjsb_whirl.core.nacelle.derivative`."""
    return _accel(k, c, x[0], x[1], x[2], x[3], b)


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


def step(k, c, x, dt, b0, bh, b1):
    """RK4 over ``dt`` with the base motion ``b0``, ``bh``, ``b1`` at tau = 0, dt/2, dt."""
    th, ps, thd, psd = x
    h = 0.5 * dt
    a2, a3 = _accel(k, c, th, ps, thd, psd, b0)
    b0_, b1_ = thd + h * a2, psd + h * a3
    b2, b3 = _accel(k, c, th + h * thd, ps + h * psd, b0_, b1_, bh)
    c0, c1 = thd + h * b2, psd + h * b3
    c2, c3 = _accel(k, c, th + h * b0_, ps + h * b1_, c0, c1, bh)
    d0, d1 = thd + dt * c2, psd + dt * c3
    d2, d3 = _accel(k, c, th + dt * c0, ps + dt * c1, d0, d1, b1)
    q = dt / 6.0
    return (th + q * (thd + 2.0 * b0_ + 2.0 * c0 + d0), ps + q * (psd + 2.0 * b1_ + 2.0 * c1 + d1),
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


def magnitude_direction(vx, vy, vz, unit):
    """An external reaction as magnitude (``|v|`` times ``unit``) and unit direction.

    JSBSim does not normalise directions set at run time; a unit vector keeps
    the magnitude property meaningful. A zero vector gets direction x.
    """
    norm = math.sqrt(vx * vx + vy * vy + vz * vz)
    if norm == 0.0:
        return 0.0, 1.0, 0.0, 0.0
    return norm * unit, vx / norm, vy / norm, vz / norm


def pivot_loads(k, c, x, b, mount, gyro):
    """Hub loads, the moment on the airframe at the pivot and the nacelle's acceleration.

    Returns (F_y, F_z, M_y, M_z, M_theta, M_psi, theta'', psi''). The pivot
    moment (nacelle axes) is, with ``mount``, the spring and damper's
    (K theta + C theta'); otherwise eqs 20 + 22 term by term: the
    aerodynamic pivot moment, the nacelle's inertial reaction
    -I_n (theta'' + a_theta) and, with ``gyro``, the rotor's gyroscopic moment
    -omega x h at the nacelle's inertial rate (equal to the mount's by
    eqs 5-6; without ``gyro``, eqs 20-22 as printed, which omit it).
    """
    th, ps, thd, psd = x
    fy, fz, my, mz, mth, mps = loads(k, c, x, b)
    thdd, psdd = acceleration(k, c, x, b)
    if mount:
        mth = k[_K_TH] * th + k[_C_TH] * thd
        mps = k[_K_PS] * ps + k[_C_PS] * psd
    else:
        i_n = k[_I_N]
        mth -= i_n * (thdd + b[2])                                   # eq 22: the nacelle's inertia
        mps -= i_n * (psdd + b[5])
        if gyro:                                                     # -omega x h, h = -s I_x Omega x
            sh = k[_S] * k[_H]
            mth += sh * (psd + b[4])
            mps -= sh * (thd + b[1])
    return fy, fz, my, mz, mth, mps, thdd, psdd


def body_loads(k, c, x, b, thrust, mount, tilt, gyro):
    """The force (N) and moment (N m) the nacelle puts on the airframe at its pivot, body axes.

    (F_x, F_y, F_z, M_x, M_y, M_z): :func:`pivot_loads` rotated by eq 23
    (:func:`airframe_loads`), T0 along body x taken off. The linear model
    differentiates this function.
    """
    fy, fz, _, _, mth, mps, _, _ = pivot_loads(k, c, x, b, mount, gyro)
    return airframe_loads(x[0], x[1], fy, fz, mth, mps, thrust if tilt else 0.0)


def outputs(k, c, x, ch, dt, thrust, mount, tilt, gyro, force_unit, moment_unit, predict, mem):
    """What one nacelle writes for a step: :data:`OUTPUT_NAMES` (7 loads, 16 signals, the memory).

    Loads: F_y, F_z, M_y, M_z and the moment on the airframe at the pivot,
    M_theta, M_psi (nacelle axes, :func:`pivot_loads`), T0, all at the
    instant t of ``x``. Signals (:data:`SIGNAL_NAMES`): theta, psi and their
    rates for the FCS, the four hub loads, the force on the airframe as
    magnitude (times ``force_unit``) and unit direction, the pivot moment
    likewise (times ``moment_unit``).

    When they act (the ``coupling`` option, :class:`pyjsb_whirl.core.options.RunOptions`):
    JSBSim's frame propagates the airframe first (FGPropagate, with the
    accelerations of the frame before) and then computes the FCS and the
    forces at the new instant t + dt, so what is written now acts at t + dt.
    With ``predict`` (coupling "predicted") the signals are those of t + dt:
    the force and moment extrapolated from t - dt and t, 2 F(t) - F(t - dt)
    (``mem``: the step before, :data:`MEMORY_NAMES`; with none held, F(t)),
    the angles and rates by Taylor's series from the state and its derivative
    (theta + dt theta' + dt^2/2 theta'', theta' + dt theta''; a third term for
    the rates, the third derivative by a backward difference of theta'',
    amplified the broadband part of turbulence: the surface rates' RMS 18 %
    above the linear model's, tests/test_gust_linear.py): the coupling's error
    is second order in dt. Without (coupling "held", 0.2's),
    the loads of t and the angles and rates of mid-step, t + dt/2: the loads
    lag the airframe by one step, an error first order in dt. The memory
    returned is that of t (``mem`` unchanged without ``predict``).
    """
    th, ps, thd, psd = x
    b = base_of(k, ch)
    fy, fz, my, mz, mth, mps, thdd, psdd = pivot_loads(k, c, x, b, mount, gyro)
    fbx, fby, fbz, mbx, mby, mbz = airframe_loads(th, ps, fy, fz, mth, mps, thrust if tilt else 0.0)
    if predict:
        memory = (fbx, fby, fbz, mbx, mby, mbz, 1.0)
        if mem[6] != 0.0:                                  # eqs 19-24's loads at t + dt, linearly
            fbx, fby, fbz = 2.0 * fbx - mem[0], 2.0 * fby - mem[1], 2.0 * fbz - mem[2]
            mbx, mby, mbz = 2.0 * mbx - mem[3], 2.0 * mby - mem[4], 2.0 * mbz - mem[5]
        h2 = 0.5 * dt * dt
        fcs = (th + dt * thd + h2 * thdd, ps + dt * psd + h2 * psdd, thd + dt * thdd, psd + dt * psdd)
    else:
        memory = tuple(mem)
        h = 0.5 * dt
        fcs = (th + h * thd, ps + h * psd, thd + h * thdd, psd + h * psdd)
    return ((fy, fz, my, mz, mth, mps, thrust) + fcs + (fy, fz, my, mz)
            + magnitude_direction(fbx, fby, fbz, force_unit)
            + magnitude_direction(mbx, mby, mbz, moment_unit) + memory)


def advance(k, c, x, ch, dt, rd):
    """RK4 from t to t + dt; returns the state and the channels at t + dt (4 + 12 values).

    ``ch`` holds the channels at t, ``rd`` what the coupling read at t + dt
    (:data:`READ_NAMES`): the angles and body rates there, and the rates
    JSBSim reports, which are those of t (they lag one step). Over the step
    each angle (alpha, beta) and each body rate (q, r) is the quadratic
    through both ends with the reported slope at t; its curvature is the
    alpha'' (beta'') of the paper form, its slope the q' (r') of the
    kinematic form; the local-flow corrections are linear between the ends.
    """
    a1, ad0, q1, qd0, da1, b1, bd0, r1, rd0, db1 = rd
    a0, q0, da0, b0, r0, db0 = ch[0], ch[3], ch[5], ch[6], ch[9], ch[11]
    w = 2.0 / (dt * dt)
    add = w * (a1 - a0 - ad0 * dt)
    bdd = w * (b1 - b0 - bd0 * dt)
    qdd = w * (q1 - q0 - qd0 * dt)
    rdd = w * (r1 - r0 - rd0 * dt)
    h = 0.5 * dt
    mid = (a0 + h * (ad0 + 0.5 * h * add), ad0 + h * add, add, q0 + h * (qd0 + 0.5 * h * qdd), qd0 + h * qdd,
           0.5 * (da0 + da1),
           b0 + h * (bd0 + 0.5 * h * bdd), bd0 + h * bdd, bdd, r0 + h * (rd0 + 0.5 * h * rdd), rd0 + h * rdd,
           0.5 * (db0 + db1))
    start = (a0, ad0, add, q0, qd0, da0, b0, bd0, bdd, r0, rd0, db0)
    end = (a1, ad0 + dt * add, add, q1, qd0 + dt * qdd, da1, b1, bd0 + dt * bdd, bdd, r1, rd0 + dt * rdd, db1)
    return step(k, c, x, dt, base_of(k, start), base_of(k, mid), base_of(k, end)) + end


def advance_and_outputs(k, c, x, ch, dt, c_end, rd, thrust, mount, tilt, gyro, force_unit, moment_unit,
                        predict, mem):
    """One whole nacelle step after ``fdm.run()``, in one call (the coupled run's inner loop).

    :func:`advance` from t to t + dt, then :func:`outputs` there with
    ``c_end``, the :func:`coefficients` at t + dt (they depend on the rotor,
    not on its sense: one set serves both nacelles), ``predict`` and the
    memory ``mem`` of the step before. Returns the values of
    :data:`STEP_NAMES`: the state and channels at t + dt, then :func:`outputs`.
    """
    xc = advance(k, c, x, ch, dt, rd)
    return xc + outputs(k, c_end, xc[:4], xc[4:], dt, thrust, mount, tilt, gyro, force_unit, moment_unit,
                        predict, mem)

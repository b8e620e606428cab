"""The coupled run's per-step arithmetic for every nacelle in one compiled call (numba, optional).

One coupled step of :meth:`pyjsb_whirl.jsb.simulation.Simulation.run` calls
:func:`step_and_log` once: from the JSBSim properties read after
``fdm.run()`` it makes what each hub sees (:meth:`WhirlCoupling._read
<pyjsb_whirl.jsb.coupling.WhirlCoupling._read>`, the gust's offsets
included), the hub coefficients once per distinct rotor
(:func:`pyjsb_whirl.core.kernel.coefficients`), advances every nacelle and
makes its outputs (:func:`pyjsb_whirl.core.kernel.advance_and_outputs`),
then assembles the flight log's row of the new instant
(:meth:`WhirlCoupling.log_row <pyjsb_whirl.jsb.coupling.WhirlCoupling.log_row>`)
and does the run's checks on it. The property traffic stays in Python (the
coupling reads each property once a step and writes the signals this
returns).

:mod:`pyjsb_whirl.core.kernel` stays the readable reference. The functions
here restate it operation for operation, in the same order, so that the
compiled run's flight logs are bit for bit those of the pure-Python run
(``tests/test_fast_loop.py`` checks both: these functions against the
kernel's, and the logs of whole runs); numba compiles without fast-math,
so IEEE arithmetic and libm's cos, sin and asinh are the same as
CPython's. A change to the kernel must be made here too (the tests fail
until it is). Everything compiled lives in this one file: numba's cache
is invalidated by a change of the file that holds a cached function, not
by one of a file it calls.

numba is optional. :func:`load` returns the compiled functions, or None
when numba cannot be imported or the environment sets
``PYJSB_WHIRL_JIT=0``: the run then takes the pure-Python path of
:mod:`pyjsb_whirl.jsb.coupling`. Nothing is imported or compiled before
the first coupled run of a process (a command that runs no simulation pays
nothing); the first run compiles (about 11 s on the 2-core development
machine) or loads numba's cache (under a second)
(``cache=True``, beside this file in ``__pycache__`` or where
``NUMBA_CACHE_DIR`` says), and a process forked after that inherits the
compiled code. When no cache location is writable the functions are
compiled for the process alone, with a warning. numba compiles for the
architecture's baseline CPU unless told otherwise (:func:`_baseline_cpu`:
code for the host's AVX-512 slowed the JSBSim step after it).

The arrays :func:`step_and_log` works on (float64 unless said; ``n`` sites):

* ``K`` (n, 16): :func:`pyjsb_whirl.core.kernel.constants` per site;
  ``rotor`` (n,) int64: the first site with the same rotor (the coefficients
  do not depend on the sense: one set per distinct rotor);
* ``X`` (n, 4), ``CH`` (n, 12), ``C`` (n, 11): each site's state, channels
  and coefficients at the current instant (updated in place);
* ``LOADS`` (n, 7), ``OUT`` (n, 16): the loads (for the log) and the
  signals to write (:data:`pyjsb_whirl.core.kernel.SIGNAL_NAMES`);
* ``ARMS`` (n, 3): the hubs' lever arms (``flow=local``); ``GOFF`` (n,):
  the gust's offsets at the hubs (:meth:`pyjsb_whirl.jsb.coupling.WhirlCoupling.set_flow_offsets`);
* ``THR`` (n,): the engines' thrust, lbf, as read;
* ``rows`` (steps + 1, columns), column-major (Fortran order): the flight log, a row written a
  step, each column contiguous for the analyses that read it (:class:`pyjsb_whirl.jsb.simulation.RunResult`).
"""
from __future__ import annotations

import math
import os
import warnings

#: the environment switch: "0" forces the pure-Python path
JIT_ENV = "PYJSB_WHIRL_JIT"

#: :func:`step_and_log`'s return code, bits: the row holds a value that is not finite or
#: is large enough (>= :data:`BIG`) for the row's sum to overflow, so that the caller repeats
#: the reference check (``math.isfinite(math.fsum(row))``) in Python
CHECK_ROW = 1
#: a nacelle angle is beyond the amplitude bound
BEYOND_BOUND = 2
#: a nacelle angle is infinite where eq 23 takes its cosine: CPython's ``math.cos`` raises
#: ValueError("math domain error") there (numba's returns nan); the caller raises it
DOMAIN_ERROR = 4
BIG = 1e300

M_PER_FT = 0.3048           # the same constants as pyjsb_whirl.jsb.units (core imports no jsb)
KGM3_PER_SLUGFT3 = 515.3788183931961
N_PER_LBF = 4.4482216152605

# indices into the constants tuple (kernel.py's)
(_S, _INV_IN, _H, _K_TH, _K_PS, _C_TH, _C_PS, _AR, _F0_PER_RHO, _RADIUS, _OMEGA, _OMEGA_R, _A, _CHORD,
 _I_N, _TR) = range(16)


# ---- kernel.py and aero.py restated (same operations, same order) ----------------------------

def moment_series(lam):
    """:func:`pyjsb_whirl.core.aero._moment_series` (24 terms) for m = 0, 2 and 4 at once.

    The three sums take the same terms in the same order as three calls
    would (the coefficients do not depend on m): the same floats.
    """
    t0, t2, t4, coef, x = 0.0, 0.0, 0.0, 1.0, 1.0 / (lam * lam)
    for k in range(24):
        t0 += coef / (1 + 2 * k)
        t2 += coef / (3 + 2 * k)
        t4 += coef / (5 + 2 * k)
        coef *= -(2 * k + 1) / (2 * k + 2) * x
    return t0 / lam, t2 / lam, t4 / lam


def a_integrals(lam, chord_ratio):
    """:func:`pyjsb_whirl.core.aero.a_integrals`: A1, A2, A3 of eqs 16-18 (lam >= 0 or nan)."""
    if lam == 0.0:
        return 0.0, 0.0, chord_ratio / 4.0
    if lam > 4.0:
        s0, s2, s4 = moment_series(lam)
        return chord_ratio * lam * lam * s0, chord_ratio * lam * s2, chord_ratio * s4
    s = math.sqrt(1.0 + lam * lam)
    h = math.asinh(1.0 / lam)
    l2 = lam * lam
    a1 = chord_ratio * l2 * h
    a2 = chord_ratio * lam * (s - l2 * h) / 2.0
    a3 = chord_ratio * (s * (0.25 - 3.0 * l2 / 8.0) + 3.0 * l2 * l2 * h / 8.0)
    return a1, a2, a3


def coefficients(k, speed, rho):
    """:func:`pyjsb_whirl.core.kernel.coefficients`: eqs 15-18, the tuple ``c``."""
    v = 0.0 if 0.0 > speed else speed                     # max(speed, 0.0), nan kept as Python's max does
    lam = v / k[_OMEGA_R]
    a1, a2, a3 = a_integrals(lam, k[_CHORD])
    f0 = k[_F0_PER_RHO] * rho                             # eq 15
    m0 = f0 * k[_RADIUS]
    a, w = k[_A], k[_OMEGA]
    return (f0 * lam * a1, f0 * a * a1 / w, f0 * a2 / w,
            m0 * lam * a2, m0 * a * a2 / w, m0 * a3 / w,
            m0 * a * lam * a1, m0 * lam * a2, m0 * a * a * a1 / w, m0 * a3 / w, m0 * a * a2 / w)


def base_of(k, ch):
    """:func:`pyjsb_whirl.core.kernel.base_of`: the base motion of eqs 5-10 from the channels."""
    if k[_TR]:
        return (ch[0] + ch[5], ch[1], ch[2], ch[6] + ch[11], ch[7], ch[8])
    return (ch[0] + ch[5], ch[3], ch[4], ch[6] + ch[11], ch[9], ch[10])


def loads(k, c, x, b):
    """:func:`pyjsb_whirl.core.kernel.loads`."""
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


def accel(k, c, th, ps, thd, psd, b):
    """:func:`pyjsb_whirl.core.kernel._accel`: (theta'', psi'') of eqs 5-10."""
    s, inv_in, hh, k_th, k_ps, c_th, c_ps = k[0], k[1], k[2], k[3], k[4], k[5], k[6]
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


def rk4(k, c, x, dt, b0, bh, b1):
    """:func:`pyjsb_whirl.core.kernel.step`: RK4 over ``dt``, base motion at tau = 0, dt/2, dt."""
    th, ps, thd, psd = x
    h = 0.5 * dt
    a2, a3 = accel(k, c, th, ps, thd, psd, b0)
    b0_, b1_ = thd + h * a2, psd + h * a3
    b2, b3 = accel(k, c, th + h * thd, ps + h * psd, b0_, b1_, bh)
    c0, c1 = thd + h * b2, psd + h * b3
    c2, c3 = accel(k, c, th + h * b0_, ps + h * b1_, c0, c1, bh)
    d0, d1 = thd + dt * c2, psd + dt * c3
    d2, d3 = accel(k, c, th + dt * c0, ps + dt * c1, d0, d1, b1)
    q = dt / 6.0
    return (th + q * (thd + 2.0 * b0_ + 2.0 * c0 + d0), ps + q * (psd + 2.0 * b1_ + 2.0 * c1 + d1),
            thd + q * (a2 + 2.0 * b2 + 2.0 * c2 + d2), psd + q * (a3 + 2.0 * b3 + 2.0 * c3 + d3))


def airframe_loads(theta, psi, fy, fz_up, m_theta, m_psi, t0):
    """:func:`pyjsb_whirl.core.kernel.airframe_loads`: eqs 19-24, R = Rz(psi) Ry(theta) (eq 23)."""
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    fz = -fz_up
    return (cp * ct * t0 - sp * fy + cp * st * fz - t0,
            sp * ct * t0 + cp * fy + sp * st * fz,
            -st * t0 + ct * fz,
            -sp * m_theta + cp * st * m_psi,
            cp * m_theta + sp * st * m_psi,
            ct * m_psi)


def magnitude_direction(vx, vy, vz, unit):
    """:func:`pyjsb_whirl.core.kernel.magnitude_direction`."""
    norm = math.sqrt(vx * vx + vy * vy + vz * vz)
    if norm == 0.0:
        return 0.0, 1.0, 0.0, 0.0
    return norm * unit, vx / norm, vy / norm, vz / norm


def pivot_loads(k, c, x, b, mount, gyro):
    """:func:`pyjsb_whirl.core.kernel.pivot_loads`."""
    th, ps, thd, psd = x
    fy, fz, my, mz, mth, mps = loads(k, c, x, b)
    thdd, psdd = accel(k, c, x[0], x[1], x[2], x[3], b)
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


def outputs(k, c, x, ch, dt, thrust, mount, tilt, gyro, force_unit, moment_unit, predict, mem):
    """:func:`pyjsb_whirl.core.kernel.outputs`: the 7 loads, the 16 signals, the memory of t."""
    th, ps, thd, psd = x
    b = base_of(k, ch)
    fy, fz, my, mz, mth, mps, thdd, psdd = pivot_loads(k, c, x, b, mount, gyro)
    fbx, fby, fbz, mbx, mby, mbz = airframe_loads(th, ps, fy, fz, mth, mps, thrust if tilt else 0.0)
    if predict:
        memory = (fbx, fby, fbz, mbx, mby, mbz, 1.0)
        if mem[6] != 0.0:
            fbx, fby, fbz = 2.0 * fbx - mem[0], 2.0 * fby - mem[1], 2.0 * fbz - mem[2]
            mbx, mby, mbz = 2.0 * mbx - mem[3], 2.0 * mby - mem[4], 2.0 * mbz - mem[5]
        h2 = 0.5 * dt * dt
        fcs = (th + dt * thd + h2 * thdd, ps + dt * psd + h2 * psdd, thd + dt * thdd, psd + dt * psdd)
    else:
        memory = (mem[0], mem[1], mem[2], mem[3], mem[4], mem[5], mem[6])
        h = 0.5 * dt
        fcs = (th + h * thd, ps + h * psd, thd + h * thdd, psd + h * psdd)
    f = magnitude_direction(fbx, fby, fbz, force_unit)
    m = magnitude_direction(mbx, mby, mbz, moment_unit)
    return ((fy, fz, my, mz, mth, mps, thrust),
            (fcs[0], fcs[1], fcs[2], fcs[3], fy, fz, my, mz, f[0], f[1], f[2], f[3], m[0], m[1], m[2], m[3]),
            memory)


def advance(k, c, x, ch, dt, rd):
    """:func:`pyjsb_whirl.core.kernel.advance`: (state, channels) at t + dt."""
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
    return rk4(k, c, x, dt, base_of(k, start), base_of(k, mid), base_of(k, end)), end


# ---- the coupled step: arrays in, arrays out --------------------------------------------------

#: the columns of the per-site array ``S`` (one row per site), by where each part starts: the
#: kernel's constants ``k`` (16), state ``x`` (4), channels ``ch`` (12) and coefficients ``c`` (11)
#: of the current instant, room for the next coefficients (11), the loads (7), the hub's lever arm
#: (3, ``flow=local``), the gust's offset at the hub, the engine's thrust as read (lbf), the first
#: site with the same rotor (the coefficients do not depend on the sense: one set per rotor), the
#: predicted coupling's memory of the step before (7, :data:`pyjsb_whirl.core.kernel.MEMORY_NAMES`)
S_PARTS = {"k": 16, "x": 4, "ch": 12, "c": 11, "c_next": 11, "loads": 7, "arm": 3, "gust_offset": 1,
           "thrust_lbf": 1, "rotor": 1, "memory": 7}
_STARTS = [sum(list(S_PARTS.values())[:i]) for i in range(len(S_PARTS) + 1)]
(SK, SX, SCH, SC, SCN, SLOADS, SARM, SGOFF, STHR, SROTOR, SMEM, S_COLUMNS) = _STARTS
#: the run's constants and switches ``P`` (switches 0.0 or 1.0), by index
P_NAMES = ("dt", "force_unit", "moment_unit", "m_per_ft", "kgm3_per_slugft3", "n_per_lbf", "bound_rad",
           "mount", "tilt", "gyro", "local", "pilot_at", "gust_at", "predict")
#: the properties :func:`step_and_log` takes, in order, after ``S``, ``P``, ``OUT``, ``rows`` and
#: the step's switches (the names of :data:`pyjsb_whirl.jsb.coupling.AIRFRAME_INPUTS`)
READ_ORDER = ("vt", "rho", "alpha", "beta", "alphadot", "betadot", "qi", "qdot", "ri", "rdot", "p", "q", "r",
              "t", "phi", "theta", "h", "elev", "ail_cmd", "ail", "rud_cmd", "rud", "pi")
#: the test pilot's array ``PIL`` (:class:`pyjsb_whirl.jsb.pilot.Pilot`), by index, then each engine's
#: trimmed throttle; ``on`` 0.0: no pilot
PIL_NAMES = ("on", "k", "dt", "theta0", "v0", "elev0", "ail0", "integral", "elev_lag0", "elev_lag1",
             "ail_lag0", "ail_lag1", "k_theta", "k_q", "k_v", "k_int", "k_phi", "k_p")
PIL_THR0 = len(PIL_NAMES)


def pilot_commands(PIL, OUT, at, engines, m_per_ft, theta, q, vt, phi, p, aileron_extra):
    """:meth:`pyjsb_whirl.jsb.pilot.Pilot.before_step` (its state in ``PIL``, updated): the elevator's,
    the engines' throttle and the aileron's commands into ``OUT[at:]``, in the order the pilot writes them."""
    k = PIL[1]
    PIL[8] = PIL[8] + k * (PIL[12] * (theta - PIL[3]) + PIL[13] * q - PIL[8])   # pitch attitude, lagged
    PIL[9] = PIL[9] + k * (PIL[8] - PIL[9])
    OUT[at] = PIL[5] + PIL[9]
    err = PIL[4] - vt * m_per_ft                                                # airspeed, PI
    PIL[7] = PIL[7] + err * PIL[2]
    d = PIL[14] * err + PIL[15] * PIL[7]
    for j in range(engines):
        u = PIL[PIL_THR0 + j] + d
        u = 0.0 if 0.0 > u else u                                               # max(u, 0.0), Python's
        OUT[at + 1 + j] = 1.0 if 1.0 < u else u                                 # min(u, 1.0)
    PIL[10] = PIL[10] + k * (PIL[16] * phi + PIL[17] * p - PIL[10])             # bank, lagged
    PIL[11] = PIL[11] + k * (PIL[10] - PIL[11])
    OUT[at + 1 + engines] = PIL[6] + aileron_extra + PIL[11]


#: the discrete gust's array ``G`` (:class:`pyjsb_whirl.core.disturbance.Gust` as
#: :class:`pyjsb_whirl.jsb.disturbance.Disturbances` flies it), by index: ``on`` 0.0: none (or left
#: to Python); ``sharp`` 1.0 for the sharp shape; (north, east, down): the unit direction the gust's
#: velocity is written along; ``t0``: JSBSim's clock at the run's start; ``rate_prev``: the gust's rate
#: at the last step's end; ``rate_in``: what the nacelles read of it in the next step (lagged one step)
G_NAMES = ("on", "vertical", "sharp", "peak_mps", "length_m", "start_s", "speed_mps", "north", "east", "down",
           "t0", "rate_prev", "rate_in")


def gust_at_distance(G, s):
    """:meth:`pyjsb_whirl.core.disturbance.Gust.at_distance`: (u, du/ds) at penetration ``s``."""
    h = G[4]
    if G[2] != 0.0:
        return (G[3] if 0.0 <= s < h else 0.0), 0.0
    if not 0.0 <= s <= 2.0 * h:
        return 0.0, 0.0
    k = math.pi / h
    return 0.5 * G[3] * (1.0 - math.cos(k * s)), 0.5 * G[3] * k * math.sin(k * s)


def gust_step(G, S, OUT, at, ns, m_per_ft, t):
    """The gust's part of :meth:`pyjsb_whirl.jsb.disturbance.Disturbances.before_step` at run time ``t``
    (:meth:`~pyjsb_whirl.jsb.disturbance.Disturbances._gust_step` computed every step): the gust's
    velocity, NED in ft/s, into ``OUT[at:at + 3]``, each hub's offset into ``S``, the rates into ``G``."""
    speed = G[6]
    base = speed * (t - G[5])                       # Gust.at: speed (t - start) + ahead_m
    u, grad = gust_at_distance(G, base + 0.0)       # at the CG (ahead_m 0.0, added as Gust.at adds it)
    fps = u / m_per_ft
    OUT[at] = fps * G[7]
    OUT[at + 1] = fps * G[8]
    OUT[at + 2] = fps * G[9]
    for i in range(ns):
        uh, _ = gust_at_distance(G, base + S[i, SARM])
        S[i, SGOFF] = (uh - u) / speed
    G[12] = G[11] / speed                           # the rates the nacelles read lag one step
    G[11] = grad * speed


def _k(S, i):
    """Site ``i``'s constants as the kernel's tuple ``k``."""
    return (S[i, SK], S[i, SK + 1], S[i, SK + 2], S[i, SK + 3], S[i, SK + 4], S[i, SK + 5], S[i, SK + 6],
            S[i, SK + 7], S[i, SK + 8], S[i, SK + 9], S[i, SK + 10], S[i, SK + 11], S[i, SK + 12],
            S[i, SK + 13], S[i, SK + 14], S[i, SK + 15])


def _c(S, i):
    """Site ``i``'s coefficients now and next (:data:`SC`, :data:`SCN`) as the kernel's tuples ``c``."""
    a, b = SC, SCN
    return ((S[i, a], S[i, a + 1], S[i, a + 2], S[i, a + 3], S[i, a + 4], S[i, a + 5], S[i, a + 6],
             S[i, a + 7], S[i, a + 8], S[i, a + 9], S[i, a + 10]),
            (S[i, b], S[i, b + 1], S[i, b + 2], S[i, b + 3], S[i, b + 4], S[i, b + 5], S[i, b + 6],
             S[i, b + 7], S[i, b + 8], S[i, b + 9], S[i, b + 10]))


def _ch(S, i):
    """Site ``i``'s channels as the kernel's tuple ``ch``."""
    return (S[i, SCH], S[i, SCH + 1], S[i, SCH + 2], S[i, SCH + 3], S[i, SCH + 4], S[i, SCH + 5],
            S[i, SCH + 6], S[i, SCH + 7], S[i, SCH + 8], S[i, SCH + 9], S[i, SCH + 10], S[i, SCH + 11])


def step_and_log(S, P, PIL, G, OUT, rows, n, advance_nacelles, gust, grate, aileron_extra,
                 vt, rho, alpha, beta, alphadot, betadot, qi, qdot, ri, rdot, p, q, r,
                 t, phi, theta, h, elev, ail_cmd, ail, rud_cmd, rud, pi):
    """One coupled step after ``fdm.run()`` and the flight log's row of its end; returns the code's bits.

    ``S``: the sites (:data:`S_PARTS`), updated in place; ``P``: the run's
    constants (:data:`P_NAMES`); ``PIL``: the test pilot (:data:`PIL_NAMES`);
    ``G``: the discrete gust (:data:`G_NAMES`); ``OUT``: the signals to
    write, site by site (:data:`pyjsb_whirl.core.kernel.SIGNAL_NAMES`), then
    the pilot's commands from ``P``'s ``pilot_at``, the gust's velocity from
    its ``gust_at``; ``rows``: the flight log; ``gust``: without ``G``, the
    flow offsets the coupling was given (0 none, 1 vertical, 2 lateral) with
    ``grate`` the gust's rate over V (and each site's offset in ``S``);
    ``aileron_extra``: what a surface pulse adds to the pilot's aileron
    command; then the properties as read (:data:`READ_ORDER`).

    With ``advance_nacelles``: what each hub sees now (``WhirlCoupling._read``,
    paper sense), the coefficients now, each nacelle advanced from the
    arrays' instant to now with the start's coefficients and its outputs
    now with the end's (``kernel.advance_and_outputs``). Without, the
    sites are as they were (the run's first row). Then row ``n`` of
    ``rows`` (``WhirlCoupling.log_row``) and its checks: :data:`CHECK_ROW`,
    :data:`BEYOND_BOUND`; with the pilot on, its commands for the step after
    this instant (:func:`pilot_commands`), with ``G`` on, the gust for it
    (:func:`gust_step`; the pure loop gives both only when it goes on, but
    what is written after the last row changes no log).
    With :data:`DOMAIN_ERROR` the step stopped at the nacelle that raised it.
    """
    ns = S.shape[0]
    dt = P[0]
    speed = vt * P[3]
    if G[0] != 0.0:                                             # the gust's offsets of the last gust_step
        gust, grate = (1 if G[1] != 0.0 else 2), G[12]
    if advance_nacelles:
        mount, tilt, gyro, local = P[7] != 0.0, P[8] != 0.0, P[9] != 0.0, P[10] != 0.0
        predict = P[13] != 0.0
        rho_si = rho * P[4]
        al, be = alpha, -beta                                   # the paper's beta = -beta_JSBSim
        ald, bed = alphadot, -betadot
        for i in range(ns):                                     # the coefficients now, per distinct rotor
            j = int(S[i, SROTOR])
            if j == i:
                cn = coefficients(_k(S, i), speed, rho_si)
                for m in range(11):
                    S[i, SCN + m] = cn[m]
            else:
                for m in range(11):
                    S[i, SCN + m] = S[j, SCN + m]
        for i in range(ns):
            k = _k(S, i)
            if local and speed > 1.0:                           # the hub's velocity omega x r, linearised
                rx, ry, rz = S[i, SARM], S[i, SARM + 1], S[i, SARM + 2]
                da, db = (p * ry - q * rx) / speed, -(r * rx - p * rz) / speed
            else:
                da, db = 0.0, 0.0
            a_d, b_d = ald, bed
            if gust == 1:                                       # WhirlCoupling._with_gust
                a_d, da = ald + grate, da + (S[i, SGOFF] if local else 0.0)
            elif gust == 2:
                b_d, db = bed - grate, db - (S[i, SGOFF] if local else 0.0)
            rd = (al, a_d, qi, qdot, da, be, b_d, ri, rdot, db)
            x0 = (S[i, SX], S[i, SX + 1], S[i, SX + 2], S[i, SX + 3])
            c_start, c_end = _c(S, i)
            x1, ch1 = advance(k, c_start, x0, _ch(S, i), dt, rd)
            if math.isinf(x1[0]) or math.isinf(x1[1]):
                return DOMAIN_ERROR
            thrust = S[i, STHR] * P[5]
            mem = (S[i, SMEM], S[i, SMEM + 1], S[i, SMEM + 2], S[i, SMEM + 3], S[i, SMEM + 4], S[i, SMEM + 5],
                   S[i, SMEM + 6])
            ld, sg, mem = outputs(k, c_end, x1, ch1, dt, thrust, mount, tilt, gyro, P[1], P[2], predict, mem)
            for m in range(4):
                S[i, SX + m] = x1[m]
            for m in range(12):
                S[i, SCH + m] = ch1[m]
            for m in range(7):
                S[i, SLOADS + m] = ld[m]
            for m in range(16):
                OUT[16 * i + m] = sg[m]
            for m in range(7):
                S[i, SMEM + m] = mem[m]
        for i in range(ns):
            for m in range(11):
                S[i, SC + m] = S[i, SCN + m]
    # the log row (WhirlCoupling.log_row) and the checks of Simulation.run
    row = rows[n]
    row[0], row[1], row[2], row[3], row[4], row[5] = t, speed, alpha, beta, alphadot, betadot
    row[6], row[7], row[8], row[9], row[10], row[11] = p, q, r, phi, theta, h * P[3]
    col = 12
    for i in range(ns):
        for m in range(4):
            row[col + m] = S[i, SX + m]
        for m in range(7):
            row[col + 4 + m] = S[i, SLOADS + m]
        col += 11
    row[col] = elev
    row[col + 1] = math.degrees(ail_cmd)
    row[col + 2] = math.degrees(ail)
    row[col + 3] = math.degrees(rud_cmd)
    row[col + 4] = math.degrees(rud)
    code = 0
    for m in range(col + 5):
        if not abs(row[m]) < BIG:                               # nan, inf or near overflow
            code |= CHECK_ROW
    angle = 0.0
    for i in range(ns):
        a = max(abs(S[i, SX]), abs(S[i, SX + 1]))
        if a > angle:
            angle = a
    if angle > P[6]:
        code |= BEYOND_BOUND
    if PIL[0] != 0.0:                                           # the pilot's commands for the next step
        pilot_commands(PIL, OUT, int(P[11]), ns, P[3], theta, qi, vt, phi, pi, aileron_extra)
    if G[0] != 0.0:                                             # the gust of the next step, at its end
        gust_step(G, S, OUT, int(P[12]), ns, P[3], t - G[10] + dt)
    return code


# ---- compiling ---------------------------------------------------------------------------------

#: what is compiled: step_and_log and every function it calls (all of them in this file)
_COMPILED = ("moment_series", "a_integrals", "coefficients", "base_of", "loads", "accel", "rk4", "airframe_loads",
             "magnitude_direction", "pivot_loads", "outputs", "advance", "_k", "_c", "_ch", "pilot_commands",
             "gust_at_distance", "gust_step", "step_and_log")
_UNSET = object()
_loaded = _UNSET


def enabled() -> bool:
    """Whether runs take the compiled path: numba importable and ``PYJSB_WHIRL_JIT`` not "0"."""
    return load() is not None


def load():
    """The compiled :func:`step_and_log` (numba), or None: ``PYJSB_WHIRL_JIT=0`` or no numba.

    Compiles (or loads numba's cache) on the process's first call; later
    calls return the same function. The switch is read at every call. The
    function is the entry point of the one compiled signature: it skips
    numba's dispatch on the arguments' types (a few percent of a step), and
    so does not check the arrays' dimensions or layout either; give it
    arrays that :func:`check_arrays` accepts.
    """
    global _loaded
    if os.environ.get(JIT_ENV, "").strip() == "0":
        return None
    if _loaded is _UNSET:
        _loaded = _compile()
    return _loaded


def _compile():
    try:
        import numba
    except ImportError:
        return None
    if not _codegen_made():
        _baseline_cpu(numba.config)
    try:
        try:
            return _build(numba, cache=True)
        except (RuntimeError, OSError) as exc:   # no writable cache location, or saving there failed
            warnings.warn(f"pyjsb_whirl: numba cannot cache the compiled kernel ({exc}); it is compiled in every "
                          f"process", RuntimeWarning, stacklevel=3)
            return _build(numba, cache=False)
    except Exception as exc:                     # numba there but unable: the pure-Python path
        warnings.warn(f"pyjsb_whirl: numba could not compile the kernel ({type(exc).__name__}: {exc}); runs take "
                      f"the pure-Python path", RuntimeWarning, stacklevel=3)
        return None


def _baseline_cpu(config) -> None:
    """Have numba compile for the architecture's baseline CPU (x86-64: SSE2), unless
    ``NUMBA_CPU_NAME`` or ``NUMBA_CPU_FEATURES`` chose a CPU.

    Measured on a Xeon with AVX-512: code compiled for the host made each
    JSBSim step that follows a call of :func:`step_and_log` slower (the
    coupled step 1.87 times the bare one against 1.67, mean of four runs
    each), more than the kernel itself costs, as the wider vector units'
    frequency licence or register state would; the kernel is scalar and
    loses nothing. The numba cache is then the same for every machine of
    the architecture. Done only before numba's code generator is made (it fixes the
    CPU then: :func:`_codegen_made`), and for the whole process's numba.
    """
    if config.CPU_NAME is None and config.CPU_FEATURES is None:
        config.CPU_NAME, config.CPU_FEATURES = "generic", ""


def _codegen_made() -> bool:
    """Whether numba's CPU code generator exists in this process (True when that cannot be told)."""
    try:
        from numba.core import registry
    except ImportError:
        return True
    if not hasattr(type(registry.cpu_target), "_toplevel_target_context"):
        return True
    return "_toplevel_target_context" in vars(registry.cpu_target)


#: the compiled functions by name, after :func:`load` (for the tests)
compiled = {}


def _build(numba, cache: bool):
    """Every function of :data:`_COMPILED` compiled, calling each other's compiled forms; returns
    :func:`step_and_log`'s, compiled for its one signature. Only it is cached: its cache holds the
    code of everything it calls."""
    import types
    ns = dict(globals())
    for name in _COMPILED:
        f = globals()[name]
        g = types.FunctionType(f.__code__, ns, f.__name__, f.__defaults__, f.__closure__)
        ns[name] = numba.njit(cache=cache and name == "step_and_log")(g)
    step = ns["step_and_log"]
    f2, f1, log = numba.float64[:, ::1], numba.float64[::1], numba.float64[::1, :]
    sig = numba.int64(f2, f1, f1, f1, f1, log, numba.int64, numba.boolean, numba.int64, numba.float64, numba.float64,
                      *([numba.float64] * len(READ_ORDER)))
    step.compile(sig.args)
    compiled.clear()
    compiled.update((name, ns[name]) for name in _COMPILED)
    try:
        return step.overloads[step.signatures[0]].entry_point
    except (AttributeError, IndexError, KeyError):      # numba without it: the dispatcher, which checks types
        return step


def check_arrays(S, P, PIL, G, OUT, rows) -> None:
    """ValueError unless the arrays are what :func:`step_and_log`'s compiled signature takes (float64;
    ``S`` 2-D and the others 1-D, C-contiguous; ``rows`` 2-D, Fortran-contiguous) and of their sizes."""
    for name, a, ndim in (("S", S, 2), ("P", P, 1), ("PIL", PIL, 1), ("G", G, 1), ("OUT", OUT, 1), ("rows", rows, 2)):
        order, ok = ("Fortran", a.flags.f_contiguous) if name == "rows" else ("C", a.flags.c_contiguous)
        if a.dtype.str != "<f8" or a.ndim != ndim or not ok or not a.flags.writeable:
            layout = "C" if a.flags.c_contiguous else ("Fortran" if a.flags.f_contiguous else "strided")
            raise ValueError(f"{name}: a writeable {order}-contiguous {ndim}-D float64 array is needed, not "
                             f"{a.dtype} {a.ndim}-D {layout}")
    ns = S.shape[0]
    if (S.shape[1] != S_COLUMNS or len(P) != len(P_NAMES) or len(PIL) != PIL_THR0 + ns or len(G) != len(G_NAMES)
            or rows.shape[1] < 12 + 11 * ns + 5 or len(OUT) < 16 * ns):
        raise ValueError("the arrays' sizes do not fit step_and_log")

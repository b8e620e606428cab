"""The one module that touches both JSBSim and the physics core.

One coupled step (explicit; JSBSim's frame propagates the airframe first, with the accelerations
of the frame before, then computes its FCS and forces at the new instant, so a load written
before ``fdm.run()`` acts at the end of that step):

1. the airframe state at time t (alpha, beta, their rates, p q r, V, rho) is
   at hand (read at the end of the previous step);
2. from each nacelle's state at t, compute hub loads (eqs 11-14), write
   ``whirl/<site>/*`` and the external reactions (eqs 19-24, in lbf and lbf*ft).
   With ``coupling=predicted`` (default) the reactions written are those
   predicted for t + dt, where JSBSim uses them (2 F(t) - F(t - dt)), and
   the angles and rates the FCS reads those of t + dt (Taylor's series from
   the state and its derivative): the step is second order in dt. With ``coupling=held`` (0.2's) the
   loads of t, one step late, and the FCS's signals of mid-step: first order
   (:func:`pyjsb_whirl.core.kernel.outputs`; measured in docs/validation.md);
3. ``fdm.run()`` takes the airframe (and the FCS, which reads the nacelle
   rates) from t to t + dt;
4. the airframe state at t + dt is read, and each nacelle is advanced from t
   to t + dt by RK4 with the base motion over the step a quadratic through
   alpha(t), alpha(t + dt) with slope alpha'(t), same for beta (eqs 5-10 need
   alpha'' and beta'' too: the quadratic's). JSBSim reports alpha' and beta'
   (and p', q', r') one step late: they come from the accelerations of the
   step just taken, so the rate read at t + dt is the rate at t (measured:
   the reported alpha' matches the derivative of alpha one sample earlier).
   The quadratic's end slope is the rate used for the loads at t + dt.

Sign conventions (written down once, here):

* JSBSim body axes: x forward, y right, z down; structural frame: inches,
  x aft, y right, z up.
* The core's paper frame: theta nose-up (= JSBSim pitch sense), psi nose-right
  (= JSBSim yaw sense), hub F_z positive UP (so F_z,body = -F_z), F_y right.
* JSBSim beta > 0 is wind from the right: the nacelle then sees the flow of a
  nacelle yawed nose-LEFT by beta in still air, so the paper's beta of
  eq 8 is ``beta_p = -beta_JSBSim`` (tested in tests/test_coupling_frames.py).
"""
from __future__ import annotations

import collections
import math
import operator

import numpy as np

from ..core import fastkernel, kernel
from ..core.options import RunOptions
from ..core.params import NacelleParams
from .sites import NacelleSite
from .units import KGM3_PER_SLUGFT3, LBF_PER_N, LBFFT_PER_NM, M_PER_FT, N_PER_LBF

#: the airframe signals the coupling reads, by name (JSBSim properties)
AIRFRAME_INPUTS = {
    "vt": "velocities/vt-fps", "rho": "atmosphere/rho-slugs_ft3",
    "alpha": "aero/alpha-rad", "beta": "aero/beta-rad",
    "alphadot": "aero/alphadot-rad_sec", "betadot": "aero/betadot-rad_sec",
    "pi": "velocities/p-rad_sec", "qi": "velocities/q-rad_sec", "ri": "velocities/r-rad_sec",
    "p": "velocities/p-aero-rad_sec", "q": "velocities/q-aero-rad_sec", "r": "velocities/r-aero-rad_sec",
    "pdot": "accelerations/pdot-rad_sec2", "qdot": "accelerations/qdot-rad_sec2",
    "rdot": "accelerations/rdot-rad_sec2",
    "phi": "attitude/phi-rad", "theta": "attitude/theta-rad", "h": "position/h-sl-ft",
    "t": "simulation/sim-time-sec",
    "elev": "fcs/elevator-pos-deg", "ail_cmd": "fcs/aileron-cmd-total-rad",
    "ail": "fcs/aileron-pos-rad", "rud_cmd": "fcs/rudder-cmd-total-rad", "rud": "fcs/rudder-pos-rad",
}
#: where each of the kernel's signals (:data:`pyjsb_whirl.core.kernel.SIGNAL_NAMES`) goes
SIGNAL_PROPERTIES = {
    "theta_fcs_rad": "whirl/{site}/theta-rad", "psi_fcs_rad": "whirl/{site}/psi-rad",
    "theta_dot_fcs_rad_s": "whirl/{site}/theta-dot-rad_sec", "psi_dot_fcs_rad_s": "whirl/{site}/psi-dot-rad_sec",
    "hub_fy_n": "whirl/{site}/hub-fy-n", "hub_fz_n": "whirl/{site}/hub-fz-n",
    "hub_my_nm": "whirl/{site}/hub-my-nm", "hub_mz_nm": "whirl/{site}/hub-mz-nm",
    "force_lbf": "external_reactions/{force}/magnitude", "force_x": "external_reactions/{force}/x",
    "force_y": "external_reactions/{force}/y", "force_z": "external_reactions/{force}/z",
    "moment_lbf_ft": "external_reactions/{moment}/magnitude-lbsft", "moment_l": "external_reactions/{moment}/l",
    "moment_m": "external_reactions/{moment}/m", "moment_n": "external_reactions/{moment}/n",
}
AIRFRAME_LOG = ("time_s", "speed_mps", "alpha_rad", "beta_rad", "alpha_dot_rad_s", "beta_dot_rad_s",
                "p_rad_s", "q_rad_s", "r_rad_s", "phi_rad", "theta_body_rad", "altitude_m")
NACELLE_LOG = kernel.STATE_NAMES + kernel.LOAD_NAMES
FCS_LOG = ("elevator_pos_deg", "aileron_cmd_deg", "aileron_pos_deg", "rudder_cmd_deg", "rudder_pos_deg")

_STATE = kernel.span(kernel.STEP_NAMES, kernel.STATE_NAMES)
_CHANNELS = kernel.span(kernel.STEP_NAMES, kernel.CHANNEL_NAMES)
_LOADS = kernel.span(kernel.STEP_NAMES, kernel.LOAD_NAMES)
_SIGNALS = kernel.span(kernel.STEP_NAMES, kernel.SIGNAL_NAMES)
_MEMORY = kernel.span(kernel.STEP_NAMES, kernel.MEMORY_NAMES)
_OUT_LOADS = kernel.span(kernel.OUTPUT_NAMES, kernel.LOAD_NAMES)
_OUT_SIGNALS = kernel.span(kernel.OUTPUT_NAMES, kernel.SIGNAL_NAMES)
_OUT_MEMORY = kernel.span(kernel.OUTPUT_NAMES, kernel.MEMORY_NAMES)


def log_columns(site_names) -> list[str]:
    """Columns of a flight log: the airframe, then each site's state and loads, then the FCS."""
    return [*AIRFRAME_LOG, *(f"{s}_{q}" for s in site_names for q in NACELLE_LOG), *FCS_LOG]


def rotation_matrix(theta: float, psi: float) -> np.ndarray:
    """Nacelle-to-body rotation of eq 23: R = Rz(psi) Ry(theta), body axes x fwd, z down."""
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return np.array([[cp * ct, -sp, cp * st], [sp * ct, cp, sp * st], [-st, 0.0, ct]])


def airframe_loads(theta: float, psi: float, fy: float, fz_up: float, m_theta: float, m_psi: float,
                   thrust: float, thrust_tilt: bool = True) -> tuple[list, list]:
    """Force (N) and moment (N m) on the airframe at the pivot, body axes (eqs 19-24).

    The hub force [T0, F_y, F_z] (eq 19) and the pivot moment [0, M_theta, M_psi]
    (eq 20) are rotated by the nacelle angles (eq 23, :func:`rotation_matrix`,
    written out in :func:`pyjsb_whirl.core.kernel.airframe_loads`, which the run
    uses). The engine's thruster already applies T0 along body x, so T0 x is
    subtracted; with ``thrust_tilt`` False the thrust is left out altogether.
    The moment of the force about the CG (r x F, eq 24) is added by JSBSim
    from the force's location. The pivot moment here is whatever the load
    path gives (:func:`pyjsb_whirl.core.kernel.outputs`: eqs 20 + 22 and the
    rotor's gyroscopic moment, or the mount's spring and damper).
    """
    f = kernel.airframe_loads(theta, psi, fy, fz_up, m_theta, m_psi, thrust if thrust_tilt else 0.0)
    return list(f[:3]), list(f[3:])


def flow_angles_paper(alpha: float, beta_jsbsim: float) -> tuple[float, float]:
    """JSBSim (alpha, beta) -> the paper's (alpha, beta) of eqs 7-8."""
    return alpha, -beta_jsbsim


def site_params(sites, params: NacelleParams, options: RunOptions) -> tuple[NacelleParams, ...]:
    """Each site's nacelle: ``params``, mirrored (sense -1 relative) right of the plane of symmetry
    when ``options.rotation`` is "counter"."""
    mirrored = params.replace(sense=-params.sense)
    return tuple(mirrored if options.rotation == "counter" and s.location_in[1] > 0 else params for s in sites)


MODES = ("symmetric", "antisymmetric")


def mode_weights(sites, params) -> dict:
    """Weights (w_theta, w_psi) per site that make each whirl mode's coordinate from the sites' angles.

    A mirror pair of nacelles moves in two whirl modes: "symmetric", both as
    their rotors' symmetry maps one side onto the other (co-rotating: both
    alike; counter-rotating: the mirror image, psi opposite), and
    "antisymmetric", the opposite. With sign = +1 left of the plane of
    symmetry and -1 right, and rel = sense_i / sense_first, the symmetric
    coordinate is mean(theta_i), mean(rel psi_i) and the antisymmetric one
    mean(sign theta_i), mean(sign rel psi_i): for two sites (L + R)/2 and
    (L - R)/2. The same weights, unscaled, give the antisymmetric offset of
    the excitation.
    """
    n = len(sites)
    ref = params[0].sense
    sym, anti = [], []
    for s, p in zip(sites, params):
        sign = -1.0 if s.location_in[1] > 0 else 1.0
        rel = float(p.sense * ref)
        sym.append((1.0 / n, rel / n))
        anti.append((sign / n, sign * rel / n))
    return {"symmetric": sym, "antisymmetric": anti}


class StepState:
    """The airframe seen by the nacelles at one instant.

    ``channels[i]`` is what site i sees (:data:`pyjsb_whirl.core.kernel.CHANNEL_NAMES`,
    paper sense); ``coef[i]`` its load derivatives
    (:func:`pyjsb_whirl.core.kernel.coefficients`).
    """

    __slots__ = ("speed", "rho", "channels", "coef")

    def __init__(self, speed, rho, channels, coef):
        self.speed, self.rho, self.channels, self.coef = speed, rho, channels, coef


class WhirlCoupling:
    """The nacelles of every site coupled to a loaded JSBSim aircraft.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        With the aircraft loaded.
    sites : tuple of NacelleSite
        The aircraft's nacelle sites (:func:`pyjsb_whirl.jsb.sites.read_sites`).
    params : NacelleParams
        The nacelle (mirrored on the right for counter-rotation, :func:`site_params`).
    options : RunOptions

    Every site is integrated as its own system at every step, in the
    base-motion form of ``options.base_motion``. The per-step arithmetic is
    :mod:`pyjsb_whirl.core.kernel`; the property setters are built from its
    signal names (:data:`SIGNAL_PROPERTIES`). Use: :meth:`base_motion`,
    :meth:`apply_loads` before the first ``fdm.run()``, then :meth:`step`
    after each.
    """

    def __init__(self, fdm, sites: tuple[NacelleSite, ...], params: NacelleParams, options: RunOptions):
        self.options = options
        self.sites = tuple(sites)
        self.names = tuple(s.name for s in self.sites)
        self.params = site_params(self.sites, params, options)
        self.consts = tuple(kernel.constants(p, options.base_motion) for p in self.params)
        n = len(self.sites)
        self.x = [(0.0, 0.0, 0.0, 0.0)] * n
        # the hub coefficients do not depend on the rotation sense: one set per distinct rotor
        rotors = [p.replace(sense=1) for p in self.params]
        self._rotor_of = [rotors.index(r) for r in rotors]
        self._flags = (options.load_path == "mount", bool(options.thrust_tilt), bool(options.rotor_gyro),
                       LBF_PER_N, LBFFT_PER_NM)
        pm = fdm.get_property_manager()
        get = lambda name: pm.get_node(name, True).get_double_value
        getters = self._getters = {k: get(n) for k, n in AIRFRAME_INPUTS.items()}
        pick = lambda *keys: tuple(getters[k] for k in keys)
        self._flow_in = pick("vt", "rho", "alpha", "beta", "alphadot", "betadot", "qi", "qdot", "ri", "rdot")
        self._local_in = pick("p", "q", "r")
        self._log_in = pick("t", "alpha", "beta", "alphadot", "betadot", "p", "q", "r", "phi", "theta", "h")
        self._fcs_in = pick("elev", "ail_cmd", "ail", "rud_cmd", "rud")
        self._thrust = tuple(get(f"propulsion/engine[{s.engine}]/thrust-lbs") for s in self.sites)
        cg = tuple(fdm[f"inertia/cg-{a}-in"] for a in "xyz")
        # hub = pivot + aR forward, body axes: the lever arms of the local flow (flow="local")
        self.hub_arms = []
        for s, p in zip(self.sites, self.params):
            x, y, z = s.pivot_from_cg_m(cg)
            self.hub_arms.append((x + p.pivot_ratio * p.radius, y, z))
        self._gust = None           # set_flow_offsets: what a gust adds to each hub's flow
        self._out = [tuple(pm.get_node(SIGNAL_PROPERTIES[q].format(site=s.name, force=s.force, moment=s.moment),
                                       True).set_double_value for q in kernel.SIGNAL_NAMES)
                     for s in self.sites]
        self.loads = [(0.0,) * len(kernel.LOAD_NAMES)] * n
        #: the predicted coupling's memory of the step before, per site (:data:`pyjsb_whirl.core.kernel.MEMORY_NAMES`)
        self.memory = [kernel.NO_MEMORY] * n
        self._predict = options.coupling == "predicted"
        self.mode_weights = mode_weights(self.sites, self.params)

    # ---- airframe state -------------------------------------------------
    def _read(self):
        """Airspeed (m/s), density (kg/m^3) and what each site reads (:data:`~pyjsb_whirl.core.kernel.READ_NAMES`).

        Paper sense (beta = -beta_JSBSim; r nose-right as psi). The
        derivatives are JSBSim's, one step late. With ``flow=local`` the
        hub's velocity omega x r, linearised, corrects the angles:
        d(alpha) = (p y - q x)/V, d(beta_JSBSim) = (r x - p z)/V (body axes,
        z down); the correction reaches the angle terms only.
        """
        vt, rho, alpha, beta, aldot, bedot, qi, qdot, ri, rdot = self._flow_in
        speed = vt() * M_PER_FT
        al, be = flow_angles_paper(alpha(), beta())
        ald, bed = aldot(), -bedot()
        q, qd, r, rd = qi(), qdot(), ri(), rdot()
        if self.options.flow == "local" and speed > 1.0:
            p_, q_, r_ = (g() for g in self._local_in)
            read = [(al, ald, q, qd, (p_ * ry - q_ * rx) / speed, be, bed, r, rd, -(r_ * rx - p_ * rz) / speed)
                    for rx, ry, rz in self.hub_arms]
        else:
            read = [(al, ald, q, qd, 0.0, be, bed, r, rd, 0.0)] * len(self.sites)
        if self._gust is not None:
            read = self._with_gust(read)
        return speed, rho() * KGM3_PER_SLUGFT3, read

    def set_flow_offsets(self, direction: str, offsets, rate) -> None:
        """What a gust adds to the flow the nacelles read, from the next :meth:`step` on.

        ``direction`` "vertical" or "lateral"; ``offsets[i]``: the gust at hub i
        less the gust at the CG, over V (rad, in JSBSim's sense: alpha up,
        beta wind from the right), added to the hub's local-flow correction
        with ``flow=local`` (the CG's share is in JSBSim's alpha and beta);
        ``rate``: the gust's rate at the CG over V (rad/s), added to the flow
        angle's rate, which JSBSim reports without the wind's.
        """
        self._gust = (direction == "vertical", tuple(offsets), rate)

    def _with_gust(self, read):
        vertical, offsets, rate = self._gust
        local = self.options.flow == "local"
        out = []
        for (al, ald, q, qd, da, be, bed, r, rd, db), off in zip(read, offsets):
            off = off if local else 0.0
            if vertical:
                out.append((al, ald + rate, q, qd, da + off, be, bed, r, rd, db))
            else:                                   # paper sense: beta = -beta_JSBSim
                out.append((al, ald, q, qd, da, be, bed - rate, r, rd, db - off))
        return out

    def _coefficients(self, speed, rho):
        per_rotor = {}
        out = []
        for j in self._rotor_of:
            if j not in per_rotor:
                per_rotor[j] = kernel.coefficients(self.consts[j], speed, rho)
            out.append(per_rotor[j])
        return out

    def base_motion(self) -> StepState:
        """The airframe state at the current instant, with alpha'' = beta'' = 0 (for the start)."""
        speed, rho, read = self._read()
        channels = [(a, ad, 0.0, q, qd, da, b, bd, 0.0, r, rd, db) for a, ad, q, qd, da, b, bd, r, rd, db in read]
        return StepState(speed, rho, channels, self._coefficients(speed, rho))

    # ---- loads ----------------------------------------------------------
    def apply_loads(self, state: StepState) -> None:
        """Compute hub loads at the current nacelle states, write properties and reactions."""
        dt = self.options.dt
        for i in range(len(self.sites)):
            thrust = self._thrust[i]() * N_PER_LBF
            o = kernel.outputs(self.consts[i], state.coef[i], self.x[i], state.channels[i], dt, thrust,
                               *self._flags, self._predict, self.memory[i])
            self.loads[i], self.memory[i] = o[_OUT_LOADS], o[_OUT_MEMORY]
            for setter, v in zip(self._out[i], o[_OUT_SIGNALS]):
                setter(v)

    def step(self, state: StepState) -> StepState:
        """After ``fdm.run()``: advance every nacelle from ``state`` (time t) to t + dt, write the loads there.

        Over the step each angle and body rate is the quadratic through both
        ends with the slope JSBSim reports at t + dt, which is the rate at t
        (its rates lag one step) (:func:`pyjsb_whirl.core.kernel.advance`).
        The hub coefficients over the step are those of time t. Returns the
        state at t + dt.
        """
        speed, rho, read = self._read()
        dt = self.options.dt
        coef = self._coefficients(speed, rho)
        channels = []
        for i in range(len(self.sites)):
            thrust = self._thrust[i]() * N_PER_LBF
            res = kernel.advance_and_outputs(self.consts[i], state.coef[i], self.x[i], state.channels[i], dt,
                                             coef[i], read[i], thrust, *self._flags, self._predict, self.memory[i])
            self.x[i], self.loads[i], self.memory[i] = res[_STATE], res[_LOADS], res[_MEMORY]
            channels.append(res[_CHANNELS])
            for setter, v in zip(self._out[i], res[_SIGNALS]):
                setter(v)
        return StepState(speed, rho, channels, coef)

    def equilibrate(self, state: StepState) -> None:
        """Put each nacelle at its static equilibrium for the current flow angles (the step's kernel);
        the predicted coupling's memory is cleared (the loads jump: nothing to extrapolate from)."""
        self.memory = [kernel.NO_MEMORY] * len(self.sites)
        for i in range(len(self.sites)):
            self.x[i] = kernel.equilibrium(self.consts[i], state.coef[i],
                                           kernel.base_of(self.consts[i], state.channels[i]))

    def displace(self, deltas) -> None:
        """Add ``deltas[i]`` (theta, psi in rad) to site i's angles: an initial-condition excitation
        (the predicted coupling's memory is cleared: the loads jump)."""
        self.memory = [kernel.NO_MEMORY] * len(self.sites)
        for i, (dth, dps) in enumerate(deltas):
            th, ps, thd, psd = self.x[i]
            self.x[i] = (th + dth, ps + dps, thd, psd)

    def max_angle(self) -> float:
        return max(max(abs(x[0]), abs(x[1])) for x in self.x)

    def compiled(self, state: StepState, rows: np.ndarray, bound_rad: float, pilot=None, aileron_at=None,
                 t0: float = 0.0, disturbances=None) -> "CompiledStep | None":
        """The compiled form of :meth:`step` and :meth:`log_row` (and of the ``pilot``'s commands and the
        gust of ``disturbances``) for a run from ``state``, logging into ``rows``: :class:`CompiledStep`.
        None without numba or with ``PYJSB_WHIRL_JIT=0`` (:func:`pyjsb_whirl.core.fastkernel.load`)."""
        fn = fastkernel.load()
        if fn is None:
            return None
        gust = disturbances.hand_over_gust() if disturbances is not None else None
        return CompiledStep(self, fn, state, rows, bound_rad, pilot, aileron_at, t0, gust)

    def log_row(self, state: StepState) -> list:
        """One row of :func:`log_columns` at the current instant (call before ``fdm.run()``)."""
        t, alpha, beta, ald, bed, p, q, r, phi, theta, h = (g() for g in self._log_in)
        row = [t, state.speed, alpha, beta, ald, bed, p, q, r, phi, theta, h * M_PER_FT]
        for i in range(len(self.sites)):
            row += [*self.x[i], *self.loads[i]]
        elev, ail_cmd, ail, rud_cmd, rud = (g() for g in self._fcs_in)
        row += [elev, math.degrees(ail_cmd), math.degrees(ail), math.degrees(rud_cmd), math.degrees(rud)]
        return row


class CompiledStep:
    """:meth:`WhirlCoupling.step`, :meth:`WhirlCoupling.log_row`, the test pilot's commands
    (:meth:`pyjsb_whirl.jsb.pilot.Pilot.before_step`) and the discrete gust in one compiled call a step.

    The coupling's state at a run's start (``state``, the nacelles' ``x``
    and loads) goes into the per-site array of
    :func:`pyjsb_whirl.core.fastkernel.step_and_log`, which updates it in
    place (the pilot's state likewise); each JSBSim property is read once a
    step (the airframe's, for the nacelles, the log and the pilot alike, the
    thrusts, the FCS's) and the signals and commands are written as the
    pure-Python loop writes them. The flight log is bit for bit the
    pure-Python one (``tests/test_fast_loop.py``). ``aileron_at(t)``: what a
    surface pulse adds to the pilot's aileron command for the step that ends
    at run time ``t`` (JSBSim's clock less ``t0``, plus dt). ``gust``: a
    discrete gust handed over by :meth:`pyjsb_whirl.jsb.disturbance.Disturbances.hand_over_gust`,
    computed in the same call for the next step (its velocity written with
    the signals, the hubs' offsets kept for the coupling); without one, the
    flow offsets given to :meth:`WhirlCoupling.set_flow_offsets` are used.
    :meth:`state` puts the arrays' instant back into the coupling (and the
    pilot).
    """

    def __init__(self, coupling: WhirlCoupling, fn, state: StepState, rows: np.ndarray, bound_rad: float,
                 pilot=None, aileron_at=None, t0: float = 0.0, gust=None):
        c = self.coupling = coupling
        o = c.options
        ns = len(c.sites)
        mount, tilt, gyro, force_unit, moment_unit = c._flags
        fk = fastkernel
        S = self.S = np.zeros((ns, fk.S_COLUMNS))
        for i in range(ns):
            S[i, fk.SK:fk.SX] = c.consts[i]
            S[i, fk.SX:fk.SCH] = c.x[i]
            S[i, fk.SCH:fk.SC] = state.channels[i]
            S[i, fk.SC:fk.SCN] = state.coef[i]
            S[i, fk.SLOADS:fk.SARM] = c.loads[i]
            S[i, fk.SARM:fk.SGOFF] = c.hub_arms[i]
            S[i, fk.SROTOR] = c._rotor_of[i]
            S[i, fk.SMEM:fk.S_COLUMNS] = c.memory[i]
        setters = tuple(s for out in c._out for s in out)
        extra_setters = ()                  # the pilot's and the gust's, after the coupling's signals
        self.pilot = pilot
        PIL = self.PIL = np.zeros(fk.PIL_THR0 + ns)
        if pilot is not None:
            if len(pilot.thr) != ns:
                raise ValueError(f"the pilot flies {len(pilot.thr)} engines, the coupling has {ns} sites")
            gains = pilot._gains
            PIL[:fk.PIL_THR0] = (1.0, pilot._k, pilot.dt, pilot.theta0, pilot.v0, pilot.elev0, pilot.ail0,
                                 pilot.integral, *pilot._lag[0], *pilot._lag[1], *gains)
            PIL[fk.PIL_THR0:] = pilot.thr0
            extra_setters += (pilot._set_elev, *(st for st, _ in pilot._set_thr), pilot._set_ail)
        pilot_at = ns * len(kernel.SIGNAL_NAMES)
        gust_at = pilot_at + len(extra_setters)
        G = self.G = np.zeros(len(fk.G_NAMES))
        if gust is not None:
            g, speed, ned, gust_setters = gust
            G[:] = (1.0, g.direction == "vertical", g.shape == "sharp", g.peak_mps, g.length_m, g.start_s, speed,
                    *ned, t0, 0.0, 0.0)
            extra_setters += tuple(gust_setters)
        P = self.P = np.array([o.dt, force_unit, moment_unit, M_PER_FT, KGM3_PER_SLUGFT3, N_PER_LBF, bound_rad,
                               mount, tilt, gyro, o.flow == "local", pilot_at, gust_at, c._predict],
                              dtype=np.float64)
        setters += extra_setters
        OUT = self.OUT = np.zeros(pilot_at + len(extra_setters))
        extra_out = slice(pilot_at, None)
        self.rows = rows
        fk.check_arrays(S, P, PIL, G, OUT, rows)       # fn does not check them
        getters = tuple(c._getters[name] for name in fk.READ_ORDER)
        thrusts = tuple(enumerate(c._thrust))
        goff, thr, call, consume = fk.SGOFF, fk.STHR, operator.call, collections.deque
        t_index, dt = fk.READ_ORDER.index("t"), o.dt
        gust_in = [None, 0, 0.0]            # the coupling's _gust as last put into S, its kind, its rate

        vals = [g() for g in getters]       # the properties as last read

        def step_and_log(n: int, advance: bool = True) -> int:
            for i, g in thrusts:
                S[i, thr] = g()
            gust = c._gust
            if gust is not gust_in[0]:      # set_flow_offsets was called
                if gust is None:
                    gust_in[:] = None, 0, 0.0
                else:
                    vertical, offsets, rate = gust
                    for i, off in enumerate(offsets):
                        S[i, goff] = off
                    gust_in[:] = gust, 1 if vertical else 2, rate
            vals[:] = map(call, getters)
            extra = 0.0 if aileron_at is None else aileron_at(vals[t_index] - t0 + dt)
            code = fn(S, P, PIL, G, OUT, rows, n, advance, gust_in[1], gust_in[2], extra, *vals)
            if advance:
                if code & fk.DOMAIN_ERROR:
                    raise ValueError("math domain error")      # what math.cos(inf) raises in the pure path
                consume(map(call, setters, OUT.tolist()), 0)
            elif extra_setters:
                consume(map(call, extra_setters, OUT[extra_out].tolist()), 0)
            return code

        #: ``log_row(n)``: row ``n`` of the log at the current instant, the nacelles unchanged (and the
        #: pilot's commands written); returns the code's bits (:data:`pyjsb_whirl.core.fastkernel.CHECK_ROW`, ...)
        self.log_row = lambda n: step_and_log(n, False)
        #: ``step(n)``: after ``fdm.run()``, :meth:`WhirlCoupling.step` with its signals written, then row
        #: ``n`` of the log (as ``log_row``)
        self.step = step_and_log
        self._vals, self._t_index = vals, t_index

    @property
    def t(self) -> float:
        """JSBSim's clock as last read, s."""
        return self._vals[self._t_index]

    def state(self) -> StepState:
        """The :class:`StepState` of the arrays' instant; the coupling's ``x`` and ``loads`` (and the
        pilot's integrator and lags) set to it."""
        fk, c, S = fastkernel, self.coupling, self.S
        c.x = [tuple(r) for r in S[:, fk.SX:fk.SCH].tolist()]
        c.loads = [tuple(r) for r in S[:, fk.SLOADS:fk.SARM].tolist()]
        c.memory = [tuple(r) for r in S[:, fk.SMEM:fk.S_COLUMNS].tolist()]
        if self.pilot is not None:
            pil = self.PIL.tolist()
            self.pilot.integral = pil[fk.PIL_NAMES.index("integral")]
            i = fk.PIL_NAMES.index("elev_lag0")
            self.pilot._lag = [pil[i:i + 2], pil[i + 2:i + 4]]
        v = dict(zip(fk.READ_ORDER, self._vals))
        return StepState(v["vt"] * M_PER_FT, v["rho"] * KGM3_PER_SLUGFT3,
                         [tuple(r) for r in S[:, fk.SCH:fk.SC].tolist()], [tuple(r) for r in S[:, fk.SC:fk.SCN].tolist()])

    def displace(self, deltas) -> None:
        """:meth:`WhirlCoupling.displace` and :meth:`WhirlCoupling.apply_loads` at the arrays' instant."""
        fk, c, S = fastkernel, self.coupling, self.S
        state = self.state()
        c.displace(deltas)
        c.apply_loads(state)
        S[:, fk.SX:fk.SCH] = c.x
        S[:, fk.SLOADS:fk.SARM] = c.loads
        S[:, fk.SMEM:fk.S_COLUMNS] = c.memory

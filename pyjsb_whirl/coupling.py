"""The one module that touches both JSBSim and the physics core.

One coupled step (explicit, one-step lag, see ``DESIGN.md``):

1. the airframe state at time t (alpha, beta, their rates, p q r, V, rho) is
   at hand (read at the end of the previous step);
2. from each nacelle's state at t, compute hub loads (eqs 11-14), write
   ``whirl/<side>/*`` and the external reactions (eqs 19-24, in lbf and lbf*ft).
   The angles and rates written are those of mid-step, t + dt/2 (one Taylor
   term from the state derivative): the FCS holds its output over the step,
   so a value of t would delay the loop by dt/2 (this, and the FCS system's
   half-frame lead on the derivative, removed the closed-loop boundary's
   first-order dependence on dt; see README);
3. ``fdm.run()`` takes the airframe (and the FCS, which reads the nacelle
   rates) from t to t + dt, the loads held over the step;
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
  eq 8 is ``beta_p = -beta_JSBSim`` (tested in tests/test_coupling.py).
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim
import numpy as np

from . import kernel, nacelle
from .aero import hub_coefficients
from .errors import UserError
from .options import RunOptions
from .params import NacelleParams
from .paths import ROOT

N_PER_LBF = 4.4482216152605                # newtons per lbf
LBF_PER_N = 1.0 / N_PER_LBF                # lbf per newton
LBFFT_PER_NM = 1.0 / 1.3558179483314004    # lbf*ft per newton metre
M_PER_FT = 0.3048
KGM3_PER_SLUGFT3 = 515.378818
AIRCRAFT = "whirl12"
SIDES = ("left", "right")

# Nacelle pivots from the CG, body axes (x fwd, y right, z down), m (Table 1)
PIVOT_FROM_CG_M = {"left": (0.19, -0.36, 0.0), "right": (0.19, 0.36, 0.0)}

LOG_COLUMNS = [
    "time_s", "speed_mps", "alpha_rad", "beta_rad", "alpha_dot_rad_s", "beta_dot_rad_s",
    "p_rad_s", "q_rad_s", "r_rad_s", "phi_rad", "theta_body_rad", "altitude_m",
    *[f"{s}_{q}" for s in SIDES for q in (
        "theta_rad", "psi_rad", "theta_dot_rad_s", "psi_dot_rad_s",
        "hub_fy_n", "hub_fz_n", "hub_my_nm", "hub_mz_nm", "pivot_m_theta_nm", "pivot_m_psi_nm",
        "thrust_n")],
    "elevator_pos_deg", "aileron_cmd_deg", "aileron_pos_deg", "rudder_cmd_deg", "rudder_pos_deg",
]


def rotation_matrix(theta: float, psi: float) -> np.ndarray:
    """Nacelle-to-body rotation of eq 23: R = Rz(psi) Ry(theta), body axes x fwd, z down."""
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return np.array([[cp * ct, -sp, cp * st], [sp * ct, cp, sp * st], [-st, 0.0, ct]])


def airframe_loads(theta: float, psi: float, fy: float, fz_up: float, m_theta: float, m_psi: float,
                   thrust: float, thrust_tilt: bool = True) -> tuple[list, list]:
    """Force (N) and moment (N m) on the airframe at the pivot, body axes (eqs 19-24).

    The hub force [T0, F_y, F_z] (eq 19) and the pivot moment [0, M_theta, M_psi]
    (eq 20) are rotated by the nacelle angles (eq 23, :func:`rotation_matrix`,
    written out in :func:`pyjsb_whirl.kernel.airframe_loads`, which the run
    uses). The engine's thruster already applies T0 along body x, so T0 x is
    subtracted; with ``thrust_tilt`` False the thrust is left out altogether.
    The moment of the force about the CG (r x F, eq 24) is added by JSBSim
    from the force's location. The rotor's gyroscopic moment from the
    airframe's rotation, -omega x h with h = -sense I_x Omega x_body (sense +1,
    the paper's, has the angular momentum aft), is added by
    :func:`pyjsb_whirl.kernel.outputs`.
    """
    f = kernel.airframe_loads(theta, psi, fy, fz_up, m_theta, m_psi, thrust if thrust_tilt else 0.0)
    return list(f[:3]), list(f[3:])


def flow_angles_paper(alpha: float, beta_jsbsim: float) -> tuple[float, float]:
    """JSBSim (alpha, beta) -> the paper's (alpha, beta) of eqs 7-8."""
    return alpha, -beta_jsbsim


def make_fdm(dt: float, root: Path = ROOT) -> jsbsim.FGFDMExec:
    """A silent FGFDMExec on the repository root with ``dt`` set before any model load."""
    jsbsim.FGJSBBase().debug_lvl = 0     # no start-up banner
    fdm = jsbsim.FGFDMExec(str(root), None)
    fdm.set_debug_level(0)
    fdm.set_output_path(os.devnull if os.name != "nt" else "NUL")
    fdm.set_dt(dt)        # BEFORE load_model: FCS components capture dt at load
    return fdm


def check_aircraft(root: Path, aircraft: str) -> None:
    """An aircraft definition exists under ``root`` and parses as XML, else :class:`UserError`."""
    path = Path(root) / "aircraft" / aircraft / f"{aircraft}.xml"
    if not path.is_file():
        raise UserError(f"unknown aircraft '{aircraft}' (no {path})")
    _check_xml(path)


def load_aircraft(fdm: jsbsim.FGFDMExec, aircraft: str = AIRCRAFT) -> None:
    check_aircraft(Path(fdm.get_root_dir()), aircraft)
    if not fdm.load_model(aircraft):
        raise UserError(f"JSBSim could not load aircraft '{aircraft}'")
    set_integrators(fdm)


def full_trim(fdm) -> None:
    """JSBSim's full trim in level flight; a failure is a :class:`UserError` (an untrimmed start is an error)."""
    try:
        fdm.do_trim(1)
    except (jsbsim.TrimFailureError, RuntimeError) as exc:
        raise UserError(f"cannot trim at {fdm['velocities/vt-fps'] * M_PER_FT:.2f} m/s: {exc}".strip()) from None


# JSBSim's FGPropagate enum: 1 rectangular Euler, 2 trapezoidal, 3 Adams-Bashforth 2, 4 AB3
AB2 = 3.0


def set_integrators(fdm) -> None:
    """Second-order integration of the body rates and attitude (JSBSim default: Euler).

    JSBSim 1.3.3 integrates p, q, r and the attitude quaternion with rectangular
    Euler by default (translational rates already use AB2). With the whirl
    suppression on, the surfaces move the airframe at the whirl frequency and
    that first-order error moved the closed-loop boundary by 2 % per halving
    of dt; Adams-Bashforth 2 makes the whole coupled step second order.
    """
    fdm["simulation/integrator/rate/rotational"] = AB2
    fdm["simulation/integrator/position/rotational"] = AB2


def _check_xml(path: Path) -> ET.Element:
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise UserError(f"malformed XML in {path}: {exc}") from None
    except OSError as exc:
        raise UserError(f"cannot read {path}: {exc.strerror}") from None


class StepState:
    """The airframe seen by the nacelles at one instant.

    ``base[i]`` is nacelle i's base motion (alpha, alpha', alpha'', beta,
    beta', beta''), paper sense; ``coef[i]`` its load derivatives
    (:func:`pyjsb_whirl.kernel.coefficients`); ``rates`` the body rates
    p, q, r (rad/s) for the rotor gyroscopic moment (zeros without it).
    """

    __slots__ = ("speed", "rho", "base", "coef", "rates")

    def __init__(self, speed, rho, base, coef, rates):
        self.speed, self.rho, self.base, self.coef, self.rates = speed, rho, base, coef, rates


class WhirlCoupling:
    """Both nacelles coupled to a loaded JSBSim aircraft.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        With the aircraft loaded (it must have external reactions ``hub-left``,
        ``hub-right`` (forces) and ``pivot-left``, ``pivot-right`` (moments)).
    params : NacelleParams
        Left nacelle (and right, mirrored for counter-rotation).
    options : RunOptions

    The per-step arithmetic is :mod:`pyjsb_whirl.kernel` (eqs 5-14 and 23 in
    scalars, checked against ``nacelle.py``); index 0 is the left nacelle,
    1 the right, as in :data:`SIDES`. Use: :meth:`base_motion`,
    :meth:`apply_loads` before the first ``fdm.run()``, then :meth:`step`
    after each.
    """

    def __init__(self, fdm, params: NacelleParams, options: RunOptions):
        self.options = options
        right = params.replace(sense=-params.sense) if options.rotation == "counter" else params
        self.params = (params, right)
        self.consts = (kernel.constants(params), kernel.constants(right))
        self.x = [(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)]
        # the hub coefficients do not depend on the rotation sense: one set per distinct rotor
        self._same_rotor = right.replace(sense=params.sense) == params
        # both nacelles see the same flow and turn the same way: their states stay identical
        self._twins = right == params and options.flow == "aircraft"
        self._flags = (options.load_path == "mount", bool(options.thrust_tilt), bool(options.rotor_gyro),
                       LBF_PER_N, LBFFT_PER_NM)
        pm = fdm.get_property_manager()
        get = lambda name: pm.get_node(name, True).get_double_value
        names = {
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
        getters = {k: get(n) for k, n in names.items()}
        pick = lambda *keys: tuple(getters[k] for k in keys)
        self._flow_in = pick("vt", "rho", "alpha", "beta", "alphadot", "betadot")
        self._local_in = pick("p", "q", "r", "pdot", "qdot", "rdot")
        self._gyro_in = pick("pi", "qi", "ri")
        self._log_in = pick("t", "alpha", "beta", "alphadot", "betadot", "p", "q", "r", "phi", "theta", "h")
        self._fcs_in = pick("elev", "ail_cmd", "ail", "rud_cmd", "rud")
        self._thrust = tuple(get(f"propulsion/engine[{i}]/thrust-lbs") for i in range(len(SIDES)))
        # hub = pivot + aR forward, body axes: the lever arms of the local flow (flow="local")
        self._hub_arm = tuple((PIVOT_FROM_CG_M[s][0] + p.pivot_ratio * p.radius, PIVOT_FROM_CG_M[s][1],
                               PIVOT_FROM_CG_M[s][2]) for s, p in zip(SIDES, self.params))
        # setters, in the order of kernel.outputs: whirl/<side>/ theta, psi, their rates, hub
        # loads (SI); then the hub force (magnitude lbf, x, y, z) and pivot moment (lbf ft, l, m, n)
        self._out = []
        for s in SIDES:
            names = [f"whirl/{s}/{q}" for q in ("theta-rad", "psi-rad", "theta-dot-rad_sec", "psi-dot-rad_sec",
                                                  "hub-fy-n", "hub-fz-n", "hub-my-nm", "hub-mz-nm")]
            names += [f"external_reactions/hub-{s}/{a}" for a in ("magnitude", "x", "y", "z")]
            names += [f"external_reactions/pivot-{s}/{a}" for a in ("magnitude-lbsft", "l", "m", "n")]
            self._out.append(tuple(pm.get_node(n, True).set_double_value for n in names))
        self._out_both = self._out[0] + self._out[1]
        self.loads = [(0.0,) * 7, (0.0,) * 7]   # F_y, F_z, M_y, M_z, M_theta, M_psi, T0 per nacelle

    # ---- airframe state -------------------------------------------------
    def _read(self):
        """Airspeed (m/s), density (kg/m^3), each nacelle's (alpha, alpha', beta, beta') and p, q, r.

        Paper sense (beta = -beta_JSBSim); the rates are JSBSim's, one step late.
        """
        vt, rho, alpha, beta, aldot, bedot = self._flow_in
        speed = vt() * M_PER_FT
        al, be = flow_angles_paper(alpha(), beta())
        ald, bed = aldot(), -bedot()
        if self.options.flow == "local" and speed > 1.0:
            # omega x r at the hub, linearised: d(alpha) = (p y - q x)/V,
            # d(beta_JSBSim) = (r x - p z)/V  (body axes, z down)
            p, q, r, pd, qd, rd = (g() for g in self._local_in)
            flow = [(al + (p * ry - q * rx) / speed, ald + (pd * ry - qd * rx) / speed,
                     be - (r * rx - p * rz) / speed, bed - (rd * rx - pd * rz) / speed)
                    for rx, ry, rz in self._hub_arm]
        else:
            flow = [(al, ald, be, bed)] * 2
        if self.options.rotor_gyro:
            p, q, r = self._gyro_in
            rates = (p(), q(), r())
        else:
            rates = (0.0, 0.0, 0.0)
        return speed, rho() * KGM3_PER_SLUGFT3, flow, rates

    def base_motion(self) -> StepState:
        """The airframe state at the current instant, with alpha'' = beta'' = 0 (for the start)."""
        speed, rho, flow, rates = self._read()
        base = [(a, ad, 0.0, b, bd, 0.0) for a, ad, b, bd in flow]
        c0 = kernel.coefficients(self.consts[0], speed, rho)
        coef = [c0, c0 if self._same_rotor else kernel.coefficients(self.consts[1], speed, rho)]
        return StepState(speed, rho, base, coef, rates)

    # ---- loads ----------------------------------------------------------
    def apply_loads(self, state: StepState) -> None:
        """Compute hub loads at the current nacelle states, write properties and reactions."""
        dt = self.options.dt
        p, q, r = state.rates
        for i in range(len(SIDES)):
            thrust = self._thrust[i]() * N_PER_LBF
            o = kernel.outputs(self.consts[i], state.coef[i], self.x[i], state.base[i], dt, p, q, r,
                               thrust, *self._flags)
            self.loads[i] = o[:7]
            for setter, v in zip(self._out[i], o[7:]):
                setter(v)

    def step(self, state: StepState) -> StepState:
        """After ``fdm.run()``: advance both nacelles from ``state`` (time t) to t + dt, write the loads there.

        The base motion over the step is the quadratic through the flow angle
        at both ends with the slope at t, which is the rate JSBSim reports at
        t + dt (its rates lag one step); its second derivative is the alpha''
        (beta'') of eqs 5-10, its end slope the rate at t + dt
        (:func:`pyjsb_whirl.kernel.advance`). The hub coefficients over the
        step are those of time t. Returns the state at t + dt.
        """
        speed, rho, flow, (p, q, r) = self._read()
        dt = self.options.dt
        t0, t1 = self._thrust[0]() * N_PER_LBF, self._thrust[1]() * N_PER_LBF
        twins = self._twins and t0 == t1 and self.x[1] == self.x[0] and state.base[1] == state.base[0]
        c0 = kernel.coefficients(self.consts[0], speed, rho)
        res = kernel.advance_and_outputs(self.consts[0], state.coef[0], self.x[0], state.base[0], dt, c0,
                                         *flow[0], p, q, r, t0, *self._flags)
        self.x[0], self.loads[0] = res[0:4], res[10:17]
        if twins:        # identical input, identical result: the left's values on both sides
            self.x[1], self.loads[1] = self.x[0], self.loads[0]
            for setter, v in zip(self._out_both, res[17:33] * 2):
                setter(v)
            base = [res[4:10]] * 2
            coef = [c0, c0]
        else:
            c1 = c0 if self._same_rotor else kernel.coefficients(self.consts[1], speed, rho)
            res1 = kernel.advance_and_outputs(self.consts[1], state.coef[1], self.x[1], state.base[1], dt, c1,
                                              *flow[1], p, q, r, t1, *self._flags)
            self.x[1], self.loads[1] = res1[0:4], res1[10:17]
            for setter, v in zip(self._out_both, res[17:33] + res1[17:33]):
                setter(v)
            base = [res[4:10], res1[4:10]]
            coef = [c0, c1]
        return StepState(speed, rho, base, coef, (p, q, r))

    def equilibrate(self, state: StepState) -> None:
        """Put each nacelle at its static equilibrium for the current flow angles."""
        for i, p in enumerate(self.params):
            c = hub_coefficients(p, state.speed, state.rho)
            b = state.base[i]
            static = (b[0], 0.0, 0.0, b[3], 0.0, 0.0)
            a = nacelle.state_matrix(p, c)
            g0 = np.array(nacelle.derivative(p, c, (0.0,) * 4, static))[2:]
            ang = np.linalg.solve(a[2:, :2], -g0)
            self.x[i] = (float(ang[0]), float(ang[1]), 0.0, 0.0)

    def max_angle(self) -> float:
        return max(max(abs(x[0]), abs(x[1])) for x in self.x)

    def log_row(self, state: StepState) -> list:
        """One row of :data:`LOG_COLUMNS` at the current instant (call before ``fdm.run()``)."""
        t, alpha, beta, ald, bed, p, q, r, phi, theta, h = (g() for g in self._log_in)
        row = [t, state.speed, alpha, beta, ald, bed, p, q, r, phi, theta, h * M_PER_FT]
        for i in range(len(SIDES)):
            row += [*self.x[i], *self.loads[i]]
        elev, ail_cmd, ail, rud_cmd, rud = (g() for g in self._fcs_in)
        row += [elev, math.degrees(ail_cmd), math.degrees(ail), math.degrees(rud_cmd), math.degrees(rud)]
        return row

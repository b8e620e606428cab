"""The paper's controller structure (code 0): the two PIDs of eqs 25-26 of *Active whirl flutter
suppression using control surfaces* on the mean nacelle rates, pitch rate -> aileron and yaw rate ->
rudder, as the FCS system runs them, and their design variables.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...core.errors import UserError
from ...jsb.fcs import PAPER_GAINS
from ..filters import lags, servo_tau
from . import Design, Structure, design_case

if TYPE_CHECKING:
    from ...core.descriptor import Descriptor


def pid_matrices(kp: float, ki: float, kd: float, nf: float):
    """The paper's PID (eqs 25-26) with the derivative filter, kp + ki/s + kd nf s/(s + nf), as
    (A, B, C, D) on its input e; states the integral xi' = e and the filter xf' = -nf xf + nf e,
    u = ki xi - kd nf xf + (kp + kd nf) e. ``nf`` in rad/s."""
    return (np.array([[0.0, 0.0], [0.0, -nf]]), np.array([[1.0], [nf]]),
            np.array([[ki, -kd * nf]]), np.array([[kp + kd * nf]]))


def paper_controller(sites, settings: dict, dt: float, speed_mps: float | None = None) -> Descriptor:
    """The paper's controller (eqs 25-26) as the FCS system runs it, joined by signal names (the same at
    every airspeed: ``speed_mps`` is not read).

    Sensors: the nacelle pitch and yaw rates of the ``source`` (0 left, 1
    right, 2 mean of the sites), a first-order lag ``sensor.lag-s`` and a
    transport delay ``sensor.delay-frames`` x dt (2nd-order Pade); PID per
    surface with the derivative filter kd N s / (s + N); the servo 1/(s/w + 1),
    w = 2 pi ``servo.bandwidth-hz`` (none at 0); the rate limit is not linear
    and the deflection limits are not reached in a linear analysis. Noise and
    quantisation are left out (not linear).
    """
    import control

    from ...core.descriptor import standard
    src = settings.get("source", 2.0)
    n = len(sites)
    w = [1.0 / n] * n if src >= 1.5 else [1.0 if i == int(round(src)) else 0.0 for i in range(n)]
    blocks = []
    for axis, surf in (("theta", "aileron"), ("psi", "rudder")):
        sel = control.ss([], [], [], [w], inputs=[f"{s}_{axis}_dot_rad_s" for s in sites],
                         outputs=[f"{axis}_rate_raw"], name=f"{axis}_source")
        tau = settings.get("sensor.lag-s", 0.0)
        lag = control.tf2ss(control.tf([1.0], [tau, 1.0])) if tau > 0 else control.ss([], [], [], [[1.0]])
        lag = control.ss(lag.A, lag.B, lag.C, lag.D, inputs=[f"{axis}_rate_raw"], outputs=[f"{axis}_rate_lag"],
                         name=f"{axis}_lag")
        frames = min(max(round(settings.get("sensor.delay-frames", 0.0)), 0), 20)
        if frames > 0:
            num, den = control.pade(frames * dt, 2)
            d = control.tf2ss(control.tf(num, den))
        else:
            d = control.ss([], [], [], [[1.0]])
        delay = control.ss(d.A, d.B, d.C, d.D, inputs=[f"{axis}_rate_lag"], outputs=[f"{axis}_rate"],
                           name=f"{axis}_delay")
        kp, ki, kd = (settings.get(f"{surf}.{g}", 0.0) for g in ("kp", "ki", "kd"))
        nf = settings.get("derivative-filter-rad_s", 100.0)
        if nf <= 0:
            raise UserError("the linear model needs a derivative filter (derivative-filter-rad_s > 0)")
        pid = control.ss(*pid_matrices(kp, ki, kd, nf), inputs=[f"{axis}_rate"], outputs=[f"{surf}_cmd_rad"],
                         name=f"{surf}_pid")
        sv = lags(servo_tau(settings))
        servo = control.ss(sv.A, sv.B, sv.C, sv.D, inputs=[f"{surf}_cmd_rad"], outputs=[f"{surf}_rad"],
                           name=f"{surf}_servo")
        blocks += [sel, lag, delay, pid, servo]
    inputs = [f"{s}_{a}_dot_rad_s" for s in sites for a in ("theta", "psi")]
    sys = control.interconnect(blocks, inplist=inputs, outlist=["aileron_rad", "rudder_rad"],
                               inputs=inputs, outputs=["aileron_rad", "rudder_rad"], name="controller")
    states = [f"ctrl_{i}" for i in range(sys.nstates)]
    return standard(sys.A, sys.B, sys.C, sys.D, states, inputs, ["aileron_rad", "rudder_rad"])


# ---------------------------------------------------------------- the design's variables

#: the search variables are (kp, ki, kd) over this
SCALE = np.array([1.0, 10.0, 0.01])


def paper_matrices(x, case, nf: float = 100.0, n_sites: int = 2):
    """The paper's structure (eqs 25-26) as (Ac, Bc, Cc, Dc) on the design plant's eight measurements
    (the first four, the rates, used): mean pitch rate -> PID -> aileron, mean yaw rate -> PID -> rudder,
    each PID that of :func:`pid_matrices`, an optional first-order sensor lag tau (a design case's lag);
    ``x`` = (kp, ki, kd) of the aileron then the rudder, over SCALE.
    The same law as :func:`paper_controller` (tested against it)."""
    g = np.asarray(x, float).reshape(2, 3) * SCALE
    tau = design_case(case)[0]            # (the frame-delay case is checked on the per-side structure only)
    blocks = []
    for axis in range(2):
        kp, ki, kd = g[axis]
        w = np.zeros((1, 8))                 # the rates (the first 4 measurements)
        w[0, axis:4:2] = 1.0 / n_sites
        Ap, Bp, Cp, Dp = pid_matrices(kp, ki, kd, nf)
        if tau > 0:      # lag state xl' = (w y - xl) / tau, e = xl
            A = np.block([[np.array([[-1.0 / tau]]), np.zeros((1, 2))], [Bp, Ap]])
            B = np.vstack([w / tau, np.zeros((2, 8))])
            C = np.hstack([Dp, Cp])
            D = np.zeros((1, 8))
        else:
            A, B, C, D = Ap, Bp @ w, Cp, Dp @ w
        blocks.append((A, B, C, D))
    from scipy.linalg import block_diag
    return (block_diag(*[b[0] for b in blocks]), np.vstack([b[1] for b in blocks]),
            block_diag(*[b[2] for b in blocks]), np.vstack([b[3] for b in blocks]))


def design(n_surfaces: int) -> Design:
    """The variables: (kp, ki, kd) of the aileron then the rudder over SCALE (the two surfaces only)."""
    if n_surfaces != 2:
        raise UserError("the paper's structure drives the aileron and the rudder only (surfaces=aileron,rudder)")

    def settings(x):
        g = (np.asarray(x, float).reshape(2, 3) * SCALE).ravel()
        return {"structure": STRUCTURE.code, "source": 2.0, **dict(zip(PAPER_GAINS, map(float, g)))}
    return Design(paper_matrices, 6, settings)


def shipped(settings: dict, surfaces=None) -> np.ndarray:
    """The design variables of the PID gains ``settings`` hold (every one of PAPER_GAINS)."""
    g = np.array([settings[n] for n in PAPER_GAINS]).reshape(2, 3)
    return (g / SCALE).ravel()


STRUCTURE = Structure(
    "paper", 0.0, title="paper's controller structure", law="the paper's PID",
    hint="the paper's PID reads aileron.k*, rudder.k*; add --set structure=per-side for the gain matrix",
    controller=paper_controller, gain_names=lambda settings: PAPER_GAINS, design=design, shipped=shipped,
    settings=(*PAPER_GAINS, "derivative-filter-rad_s", "source"),
    no_elevator="its two PIDs drive the aileron and the rudder only; add --set structure=per-side")

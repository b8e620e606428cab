"""Controller design on the linear model, verified in JSBSim (issue 15).

``design(cfg, structure)`` finds the gains of a controller structure that
maximise the whole aircraft's critical speed (the least stable mode on a
speed grid) on the linear coupled model (:mod:`pyjsb_whirl.linear.analysis`),
under three rules, then checks the result in the time domain:

1. *Robust to sensor lag*: every design point is evaluated with the sensor
   lag 0 and ``design_lag_s`` (default 5 ms, a first-order lag on every
   sensor) and must be stable with both; the score is the lower of the two
   critical speeds.
2. *Loop margins* at the open-loop critical speed, one loop at a time (the
   others closed): gain margin >= 6 dB both ways (the loop stays stable with
   its gain times 0.5 and 2) and phase margin >= 45 deg (python-control's
   ``stability_margins`` of the loop transfer function -L, the loop broken at
   the surface command; Skogestad & Postlethwaite 2005, sec 2.4).
3. *Rate limit*: verified in JSBSim, the peak surface rates of the doublet
   response <= 460 deg/s.

The critical speed of a design is where the first eigenvalue of the
closed loop with |lambda| > ``SLOW_1_S`` crosses into the right half plane
(flight-dynamics modes slower than that, a time constant above 2 s: phugoid,
spiral and heading, are left to the pilot, as in
:func:`pyjsb_whirl.linear.analysis.analyse`); it is searched on a
1 m/s grid of exact linearisations and refined by linear interpolation of the
closed-loop matrices between grid speeds (0.05 m/s), then checked on the
exact model at the crossing.

Search, on the margin of a rising target: minimise the largest real part
over speeds up to a target speed, raise the target while that is negative.
By default (``method="gradient"``) BFGS on the objective's analytic gradient
(:class:`Spectral`: every matrix is affine in the gains, an eigenvalue's
derivative is w^H dM v / w^H v), from the last target's gains; or
Nelder-Mead (scipy) from the zero gain and a few seeded random starts, the
method of 0.2's shipped gains and of the real-air objective.

The JSBSim check (:func:`verify`) runs the coupled simulation at 0.99 and
1.01 times the linear critical speed with every mode excited (option
``excitation=all``) at dt, dt/2 and dt/4, and reports each mode's identified
damping there (a boundary inside the bracket: stable at 0.99, unstable at
1.01), with the peak actuator rates.

References
----------
Skogestad, S., Postlethwaite, I. (2005). Multivariable Feedback Control, 2nd ed. Wiley.
Lancaster, P. (1964). On eigenvalues of matrices dependent on a parameter. Numer. Math. 6, 377-387.
Lewis, A. S., Overton, M. L. (2013). Nonsmooth optimization via quasi-Newton methods. Math. Program.
141, 135-163. doi:10.1007/s10107-012-0514-2
Lagarias, J. C. et al. (1998). Convergence properties of the Nelder-Mead simplex method.
SIAM J. Optim. 9(1), 112-147. doi:10.1137/S1052623496303470
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy import linalg
from scipy.optimize import minimize

from ..core import outputs
from ..core.errors import UserError
from ..core.jsonout import jsonable
from ..jsb import fcs, gain_sets
from ..jsb.coupling import MODES
from ..jsb.simulation import simulate_speed
from ..ident.analysis import actuator_rate_deg_s, summarize
from ..core import processes
from ..linear import analysis, assembly, structures
from ..linear.structures import per_side
from ..jsb.config import Config
from .experiment import whirl_hint
from .results import DESIGN_FORMAT, Design, JSBSimCheck, qualification_document

#: eigenvalues slower than this (1/s) are the pilot's (phugoid, spiral, heading): the analysis's rule
SLOW_1_S = analysis.PILOT_1_S
#: modes faster than this (1/s; the forward whirl, ~600 1/s) must keep a damping ratio of FAST_ZETA:
#: the run's explicit coupling (one step of lag) and RK4 at dt = 1/400 s resolve them only while
#: they stay well damped (open loop zeta ~0.46); a design that pulls them toward the axis is
#: stable in the linear model and not in JSBSim at dt (measured: docs/control.md)
FAST_1_S = 200.0
FAST_ZETA = 0.25
GRID_STEP_MPS = 1.0
FINE_STEP_MPS = 0.05
DESIGN_LAG_S = 0.005
GM_FACTOR = 2.0            # 6 dB
PM_DEG = 45.0
RATE_LIMIT_DEG_S = 460.0
RATE_FRACTION = 0.7        # linear peak doublet rates kept below 70 % of the limit


@dataclass
class Plant:
    """Standard-form plant models on a speed grid: x' = A x + B u, measured y = Cy x (the four rates, then
    the four angles through the per-side law's washout, whose states are appended to the plant's)."""
    speeds: np.ndarray
    A: list
    B: list
    Cy: np.ndarray
    surfaces: tuple
    states: list
    B_elevator: list = None         # the doublet's input column
    x_offset: np.ndarray = None     # the antisymmetric nacelle offset (option offset_deg) as a state


def plant_grid(cfg: Config, speeds, surfaces) -> Plant:
    """Exact linearisations at ``speeds`` (the kinematic form has E invertible: standard form)."""
    cfg_open = cfg.open_loop()
    As, Bs, Bel = [], [], []
    states = None
    for v in speeds:
        m = assembly.linearize(cfg_open, float(v))
        try:
            A, B, _, _ = m.plant.standard()
        except ValueError:
            raise UserError("the design needs the kinematic base motion (E invertible); "
                            "with base_motion=paper use 'analyse' on a given controller") from None
        cols = [m.plant.inputs.index(f"{u}_rad") for u in surfaces]
        As.append(A)
        Bs.append(B[:, cols])
        Bel.append(B[:, m.plant.inputs.index("elevator_rad")])
        states = m.plant.states
        weights = m.mode_weights["antisymmetric"]
        sites = m.sites
    # the per-side law's angle washouts as plant states (z' = w (angle - z); measured angle - z)
    na = 4
    Cr = np.zeros((4, len(states)))
    Ca = np.zeros((na, len(states)))
    for i, name in enumerate(per_side.rate_inputs()):
        (Cr if i < 4 else Ca)[i % 4, states.index(name)] = 1.0
    w = per_side.WASHOUT_RAD_S
    As = [np.block([[A, np.zeros((A.shape[0], na))], [w * Ca, -w * np.eye(na)]]) for A in As]
    Bs = [np.vstack([B, np.zeros((na, B.shape[1]))]) for B in Bs]
    Bel = [np.concatenate([b, np.zeros(na)]) for b in Bel]
    Cy = np.block([[Cr, np.zeros((4, na))], [Ca, -np.eye(na)]])
    states = list(states) + [f"washout_{i}" for i in range(na)]
    x_off = np.zeros(len(states))
    delta = math.radians(cfg.options.offset_deg) * len(sites)
    for site, (w_th, w_ps) in zip(sites, weights):
        x_off[states.index(f"{site}_theta_rad")] = w_th * delta
        x_off[states.index(f"{site}_psi_rad")] = w_ps * delta
    return Plant(np.asarray(speeds, float), As, Bs, Cy, tuple(surfaces), states, Bel, x_off)


def doublet_rates(plant: Plant, k: int, ctrl, options) -> np.ndarray:
    """Peak surface rates (deg/s) of the linear closed loop's response to the run's excitation
    (the elevator doublet and the antisymmetric offset, option ``excitation=all``) at grid speed k:
    exact discretisation at dt with the elevator held over each step (scipy expm), the rates
    by backward differences of the commands as the log gives them (:func:`actuator_rate_deg_s`)."""
    from scipy.linalg import expm
    dt = options.dt
    M = closed_matrix(plant.A[k], plant.B[k], plant.Cy, ctrl)
    n, nx = M.shape[0], plant.A[k].shape[0]
    be = np.concatenate([plant.B_elevator[k], np.zeros(n - nx)])
    big = np.zeros((n + 1, n + 1))
    big[:n, :n], big[:n, n] = M * dt, be * dt
    Phi = expm(big)
    F, G = Phi[:n, :n], Phi[:n, n]
    Ac, Bc, Cc, Dc = ctrl
    Cu = np.hstack([Dc @ plant.Cy, Cc])
    steps = int(round((options.doublet_start_s + 2 * options.doublet_step_s + 0.5) / dt))
    x = np.zeros(n)
    u_prev = np.zeros(Cu.shape[0])
    peak = np.zeros(Cu.shape[0])
    amp = math.radians(options.doublet_deg)
    d0, d1, d2 = options.doublet_start_s, options.doublet_start_s + options.doublet_step_s, \
        options.doublet_start_s + 2 * options.doublet_step_s
    for i in range(steps):
        t = (i + 1) * dt
        if abs(t - d0) < 0.5 * dt:
            x[:nx] += plant.x_offset
        e = amp if d0 <= t < d1 else (-amp if d1 <= t < d2 else 0.0)
        x = F @ x + G * e
        u = Cu @ x
        peak = np.maximum(peak, np.abs(u - u_prev) / dt)
        u_prev = u
    return np.degrees(peak)


def closed_matrix(A, B, Cy, ctrl, scale=None):
    """Closed-loop state matrix of x' = A x + B u, u = S (Cc xc + Dc Cy x), xc' = Ac xc + Bc Cy x."""
    Ac, Bc, Cc, Dc = ctrl
    S = np.diag(scale) if scale is not None else np.eye(B.shape[1])
    top = np.hstack([A + B @ S @ Dc @ Cy, B @ S @ Cc])
    bot = np.hstack([Bc @ Cy, Ac])
    return np.vstack([top, bot])


def fast_max_real(M) -> float:
    """Largest real part of the eigenvalues faster than SLOW_1_S, the modes beyond FAST_1_S counted
    with FAST_ZETA of damping taken off (Re + FAST_ZETA |lambda|): they must keep that much."""
    lam = np.linalg.eigvals(M)
    lam = lam[np.abs(lam) > SLOW_1_S]
    mag = np.abs(lam)
    return float(np.max(lam.real + np.where(mag > FAST_1_S, FAST_ZETA * mag, 0.0)))


def critical_speed(plant: Plant, ctrl, upto: float | None = None, fine: bool = False) -> float:
    """First speed where a fast eigenvalue crosses zero (inf if none on the grid)."""
    prev = None
    for k, v in enumerate(plant.speeds):
        if upto is not None and v > upto:
            break
        r = fast_max_real(closed_matrix(plant.A[k], plant.B[k], plant.Cy, ctrl))
        if r >= 0:
            if prev is None:
                return float(v)
            if not fine:
                return float(prev[0] + (v - prev[0]) * (-prev[1]) / (r - prev[1]))
            # matrices linear between grid speeds: scan finely
            A0, B0, A1, B1 = plant.A[k - 1], plant.B[k - 1], plant.A[k], plant.B[k]
            last = (prev[0], prev[1])
            for s in np.arange(prev[0] + FINE_STEP_MPS, v + 1e-9, FINE_STEP_MPS):
                f = (s - prev[0]) / (v - prev[0])
                rs = fast_max_real(closed_matrix((1 - f) * A0 + f * A1, (1 - f) * B0 + f * B1, plant.Cy, ctrl))
                if rs >= 0:
                    return float(last[0] + (s - last[0]) * (-last[1]) / (rs - last[1]))
                last = (s, rs)
            return float(v)
        prev = (v, r)
    return math.inf


#: the loop perturbations of the margin test: gains g (6 dB both ways) and phases phi (45 deg both ways)
GAINS = (0.5, 0.71, 1.41, 2.0)
PHASES_DEG = (-45.0, -30.0, -15.0, 15.0, 30.0, 45.0)


def _at(plant: Plant, speed: float):
    k = int(np.clip(np.searchsorted(plant.speeds, speed) - 1, 0, len(plant.speeds) - 2))
    f = (speed - plant.speeds[k]) / (plant.speeds[k + 1] - plant.speeds[k])
    return (1 - f) * plant.A[k] + f * plant.A[k + 1], (1 - f) * plant.B[k] + f * plant.B[k + 1]


def perturbed_max_real(A, B, Cy, ctrl, loop: int, factor: complex) -> float:
    """Largest fast real part with loop ``loop`` (a surface command) multiplied by ``factor``.

    A complex factor e^{j phi} rotates that loop's Nyquist plot by phi; the argument principle
    holds for complex coefficients too, so the loop keeps a phase margin phi exactly when the
    closed loop with the rotated loop stays stable (loop-at-a-time margins, the others closed;
    Skogestad & Postlethwaite 2005, sec 2.4 and 9.2)."""
    lam = np.linalg.eigvals(_perturbed_matrix(A, B, Cy, ctrl, loop, factor))
    lam = lam[np.abs(lam) > SLOW_1_S]
    return float(lam.real.max())


def margin_real(plant: Plant, ctrl, speed: float) -> float:
    """Largest fast real part over the margin test's perturbations (< 0: margins held)."""
    A, B = _at(plant, speed)
    out = -math.inf
    for i in range(B.shape[1]):
        for g in GAINS:
            out = max(out, perturbed_max_real(A, B, plant.Cy, ctrl, i, g))
        for ph in PHASES_DEG:
            out = max(out, perturbed_max_real(A, B, plant.Cy, ctrl, i, np.exp(1j * math.radians(ph))))
    return out


def loop_margins(plant: Plant, ctrl, speed: float) -> list[dict]:
    """Loop-at-a-time margins at ``speed``, each surface's loop broken at its command, the others
    closed: the gain factors down and up and the phase (both signs) the loop tolerates, by
    bisection on the eigenvalue test of :func:`perturbed_max_real` (to 0.01 dB / 0.1 deg; capped
    at 40 dB and 180 deg)."""
    A, B = _at(plant, speed)
    out = []

    def edge(stable_at, lo, hi, tol):
        if stable_at(hi):
            return hi
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if stable_at(mid) else (lo, mid)
        return lo

    for i, surf in enumerate(plant.surfaces):
        def gain_ok(db, sign):
            return perturbed_max_real(A, B, plant.Cy, ctrl, i, 10 ** (sign * db / 20)) < 0

        def phase_ok(deg, sign):
            return perturbed_max_real(A, B, plant.Cy, ctrl, i, np.exp(1j * math.radians(sign * deg))) < 0
        nominal = perturbed_max_real(A, B, plant.Cy, ctrl, i, 1.0) < 0
        entry = {"surface": surf, "stable": nominal}
        if nominal:
            entry.update(gain_margin_up_db=edge(lambda d: gain_ok(d, 1), 0.0, 40.0, 0.01),
                         gain_margin_down_db=edge(lambda d: gain_ok(d, -1), 0.0, 40.0, 0.01),
                         phase_margin_lag_deg=edge(lambda d: phase_ok(d, -1), 0.0, 180.0, 0.1),
                         phase_margin_lead_deg=edge(lambda d: phase_ok(d, 1), 0.0, 180.0, 0.1))
        out.append(entry)
    return out


def margins_ok(margins) -> bool:
    return all(m["stable"] and min(m["gain_margin_up_db"], m["gain_margin_down_db"]) >= 6.0 - 1e-6 and
               min(m["phase_margin_lag_deg"], m["phase_margin_lead_deg"]) >= PM_DEG - 1e-6 for m in margins)


def structure_fn(structure: str, n_surfaces: int):
    """(ctrl(x, case), number of variables, x -> settings) of a structure
    (:attr:`pyjsb_whirl.linear.structures.Structure.design`)."""
    d = structures.named(structure).design(n_surfaces)
    return d.ctrl, d.n, d.settings


def worst_real_ctrl(plant, ctrl_fn, x, target, lags):
    """Largest fast real part over grid speeds <= target and the lags, the controller ``ctrl_fn(x, lag)``."""
    out = -math.inf
    for tau in lags:
        ctrl = ctrl_fn(x, tau)
        for k, v in enumerate(plant.speeds):
            if v > target:
                break
            out = max(out, fast_max_real(closed_matrix(plant.A[k], plant.B[k], plant.Cy, ctrl)))
    return out


#: the small-signal search's methods: "gradient" (BFGS on the objective's analytic gradient, :class:`Spectral`)
#: and "nelder-mead" (derivative-free, the method of 0.2's designs and of the real-air rule)
METHODS = ("gradient", "nelder-mead")


#: evaluations per design variable the Nelder-Mead fallback of a stalled BFGS run may spend on one target
#: (measured: 45 of them met the first target of a coarse grid where BFGS had stalled; without the cap the
#: default design spent 2,280 more evaluations on its last target, which no method met)
FALLBACK_EVALUATIONS = 20


class _Spent(Exception):
    """The evaluation budget ran out inside a BFGS run."""


class Spectral:
    """The small-signal objective, max(:func:`worst_real_ctrl`, :func:`margin_real`), with its gradient.

    Every matrix of the objective, the closed loop at a grid speed and design lag and the margin test's
    perturbed loops at ``v_open``, is affine in the design variables (the structures' gains enter the
    controller's matrices linearly): M(x) = M0 + sum_i x_i D_i, the D_i taken once from unit vectors
    (checked at a random x, else ValueError). The objective is the largest of the matrices' scores, the
    real part of the least stable fast eigenvalue (plus FAST_ZETA |lambda| beyond FAST_1_S, as
    :func:`fast_max_real`); its gradient is that eigenvalue's, d lambda / d x_i = w^H D_i v / (w^H v)
    with v, w its right and left eigenvectors (a simple eigenvalue's derivative; Lancaster 1964), and
    the score's through d |lambda| = Re(conj(lambda) d lambda) / |lambda|. The maximum is not smooth
    where two scores tie; BFGS with the active piece's gradient is the method Lewis & Overton (2013)
    measured on such spectral functions."""

    def __init__(self, plant: Plant, ctrl_fn, n: int, lags, v_open: float):
        self.n = n
        self.groups = []                     # (speed or None: a margin case, fast rule?, M0, D)
        for tau in lags:
            for k, v in enumerate(plant.speeds):
                self._add(float(v), True,
                          lambda x, k=k, tau=tau: closed_matrix(plant.A[k], plant.B[k], plant.Cy, ctrl_fn(x, tau)))
        A, B = _at(plant, v_open)
        for i in range(B.shape[1]):
            for factor in list(GAINS) + [np.exp(1j * math.radians(ph)) for ph in PHASES_DEG]:
                self._add(None, False, lambda x, i=i, f=factor: _perturbed_matrix(A, B, plant.Cy, ctrl_fn(x, 0.0), i, f))

    def _add(self, speed, fast, build):
        eye = np.eye(self.n)
        M0 = build(np.zeros(self.n))
        D = np.stack([build(eye[i]) - M0 for i in range(self.n)])
        x = np.random.default_rng(0).normal(size=self.n)
        if not np.allclose(build(x), M0 + np.tensordot(x, D, 1), rtol=1e-9, atol=1e-9 * np.max(np.abs(M0))):
            raise ValueError("the controller's matrices are not affine in its variables")
        self.groups.append((speed, fast, M0, D))

    @staticmethod
    def _score(lam, fast):
        lam = lam[np.abs(lam) > SLOW_1_S]
        mag = np.abs(lam)
        r = lam.real + (np.where(mag > FAST_1_S, FAST_ZETA * mag, 0.0) if fast else 0.0)
        j = int(np.argmax(r))
        return float(r[j]), lam[j]

    def value(self, x, target: float):
        """(objective, the active matrix, its group's D, the active eigenvalue, fast rule?)."""
        best = None
        for speed, fast, M0, D in self.groups:
            if speed is not None and speed > target:
                continue
            M = M0 + np.tensordot(x, D, 1)
            r, lam = self._score(np.linalg.eigvals(M), fast)
            if best is None or r > best[0]:
                best = (r, M, D, lam, fast)
        return best

    def value_grad(self, x, target: float):
        r, M, D, lam, fast = self.value(x, target)
        w, vl, vr = linalg.eig(M, left=True, right=True)
        j = int(np.argmin(np.abs(w - lam)))
        v, u = vr[:, j], vl[:, j]
        dlam = np.einsum("i,kij,j->k", u.conj(), D, v) / (u.conj() @ v)
        g = dlam.real
        if fast and abs(lam) > FAST_1_S:
            g = g + FAST_ZETA * (np.conj(lam) * dlam).real / abs(lam)
        return r, g


def _perturbed_matrix(A, B, Cy, ctrl, loop: int, factor: complex):
    """The closed loop with loop ``loop`` multiplied by ``factor`` (:func:`perturbed_max_real`'s matrix)."""
    scale = np.ones(B.shape[1], complex)
    scale[loop] = factor
    Ac, Bc, Cc, Dc = ctrl
    return np.vstack([np.hstack([A + (B * scale) @ Dc @ Cy, (B * scale) @ Cc]), np.hstack([Bc @ Cy, Ac])])


UNSTABLE_EXCESS = 1e3


@dataclass(frozen=True)
class RealAir:
    """The design's real-air rule (issue 18): in the spec's turbulence (the linear model's RMS response,
    :mod:`pyjsb_whirl.linear.gust_linear`) every surface's RMS rate stays below ``rate_limit / rate_factor``
    and every nacelle angle's RMS below ``angle_deg / angle_factor``, at every grid speed up to the target.

    Both factors are measured in the qualification's JSBSim runs (docs/control.md): ``rate_factor`` 2.0, the
    shipped loop diverging in turbulence from 40.2 m/s where its linear RMS rudder rate is 232 deg/s (the
    rate limit at 2.0 sigma); ``angle_factor`` 4.7, the peak over RMS of the nacelle angle where a loop
    first leaves the 3 deg range in 60 s of turbulence (3.01 deg at 39.0 m/s, linear RMS 0.639 deg)."""

    turbulence: object
    rate_limit_deg_s: float = RATE_LIMIT_DEG_S
    rate_factor: float = 2.0
    angle_deg: float = 3.0
    angle_factor: float = 4.7

    def excess(self, plant: "Plant", k: int, ctrl) -> float:
        """max over surfaces and nacelle angles of (RMS / allowed RMS - 1); UNSTABLE_EXCESS where the loop is
        unstable (finite: Nelder-Mead's simplex cannot rank infinities)."""
        rates, angles = turbulence_rms(plant, k, ctrl, self.turbulence)
        if rates is None:
            return UNSTABLE_EXCESS
        return max(float(np.max(rates)) * self.rate_factor / self.rate_limit_deg_s,
                   float(np.max(angles)) * self.angle_factor / self.angle_deg) - 1.0


def turbulence_rms(plant: "Plant", k: int, ctrl, turbulence):
    """(RMS surface rates deg/s, RMS nacelle angles deg) of the closed loop at grid speed k in ``turbulence``
    (:func:`pyjsb_whirl.linear.gust_linear.response_rms`'s model on the design's plant); (None, None) if
    unstable once the pilot's slow modes are held."""
    from scipy.linalg import solve_continuous_lyapunov
    from ..linear.gust_linear import gust_columns, pilot_held
    v = float(plant.speeds[k])
    M = pilot_held(closed_matrix(plant.A[k], plant.B[k], plant.Cy, ctrl))
    if np.max(np.linalg.eigvals(M).real) >= 0.0:
        return None, None
    n, nx = M.shape[0], plant.A[k].shape[0]
    Bg = np.zeros((n, 3))
    Bg[:nx] = gust_columns(plant.A[k], plant.states, v)
    Af, Bf, Cf = turbulence.filters(v)
    Ma = np.block([[M, Bg @ Cf], [np.zeros((3, n)), Af]])
    Ba = np.vstack([np.zeros((n, 3)), Bf])
    P = solve_continuous_lyapunov(Ma, -Ba @ Ba.T)
    Ac, Bc, Cc, Dc = ctrl
    Cu = np.hstack([Dc @ plant.Cy, Cc, np.zeros((Cc.shape[0], 3))]) @ Ma
    rates = np.degrees(np.sqrt(np.maximum(np.diag(Cu @ P @ Cu.T), 0.0)))
    idx = [plant.states.index(f"{site}_{a}_rad") for site in ("left", "right") for a in ("theta", "psi")
           if f"{site}_{a}_rad" in plant.states]
    angles = np.degrees(np.sqrt(np.maximum(np.diag(P)[idx], 0.0)))
    return rates, angles


def real_air_speed(plant: "Plant", ctrl, rule: RealAir) -> float:
    """The linear model's estimate of the qualified speed: where :meth:`RealAir.excess` first reaches 0
    on the grid (linear between grid speeds; the first grid speed if it is exceeded there)."""
    prev = None
    for k, v in enumerate(plant.speeds):
        e = rule.excess(plant, k, ctrl)
        if e >= 0:
            if prev is None or e >= UNSTABLE_EXCESS:
                return float(v) if prev is None else float(prev[0])
            return float(prev[0] + (v - prev[0]) * (-prev[1]) / (e - prev[1]))
        prev = (float(v), e)
    return math.inf


def rates_ok(plant: Plant, ctrl, speed: float, options, rate_limit_deg_s: float = RATE_LIMIT_DEG_S) -> bool:
    """The linear doublet response's peak surface rates at the highest grid speed below ``speed``
    (where the loop is stable: above, the response grows and its peak says nothing) within
    RATE_FRACTION of the rate limit (the JSBSim check has the last word)."""
    below = np.nonzero(plant.speeds < speed)[0]
    k = int(below[-1]) if len(below) else 0
    return bool(np.all(doublet_rates(plant, k, ctrl, options) <= RATE_FRACTION * rate_limit_deg_s))


def optimise(plant: Plant, structure: str, v_open: float, lags=(0.0, DESIGN_LAG_S), reg: float = 1e-3,
             starts: int = 3, seed: int = 0, x0=None, log=None, options=None, step: float = 0.01,
             maxiter: int = 150, max_evaluations: int | None = None, rate_limit_deg_s: float = RATE_LIMIT_DEG_S,
             real_air: "RealAir | None" = None, stable_to: float | None = None, method: str = "gradient",
             path: list | None = None):
    """Variables of ``structure`` that keep every fast mode stable up to the highest target speed.

    For a target speed V*, minimise the largest real part over the grid speeds <= V* and the
    design lags (plus ``reg`` |x|^2, which keeps the surface activity down where it buys
    nothing); V* starts 10 % above the open loop and rises by 2 % of it while the minimum is
    negative and the loop margins hold (:func:`loop_margins`). Returns (x, critical speed,
    evaluations used).

    ``max_evaluations`` bounds the objective's evaluations over the whole search (None: until a
    target fails): no target starts once it is spent, and each Nelder-Mead run gets at most what
    is left. A count, not a time, so that the same call gives the same gains on any machine.

    With ``real_air`` (:class:`RealAir`) the target is the real-air speed: the rule's RMS limits hold at
    every grid speed <= V*, the loop stable (with the lags and margins) up to max(V*, ``stable_to``); the
    returned speed is then :func:`real_air_speed`'s.

    ``method`` (:data:`METHODS`): "gradient", BFGS on the analytic gradient of :class:`Spectral` from the
    last target's variables (one start; the small-signal objective only: with ``real_air``, or a structure
    whose matrices are not affine in its variables, Nelder-Mead), then, where BFGS stalls short of the
    target at a kink of the maximum, Nelder-Mead from where it stopped; or "nelder-mead" from ``starts``
    points on the first target (``x0`` and seeded random ones). Each evaluation of the objective (with
    its gradient, for BFGS) counts one against ``max_evaluations``.

    ``path``: a list the search appends each met target's (variables, speed) to, in order (the
    candidates :func:`design` qualifies in JSBSim).
    """
    if method not in METHODS:
        raise ValueError(f"unknown search method {method!r}; valid: {', '.join(METHODS)}")
    ctrl_fn, n, _ = structure_fn(structure, len(plant.surfaces))
    spectral = None
    if method == "gradient" and real_air is None:
        try:
            spectral = Spectral(plant, ctrl_fn, n, lags, v_open)
        except ValueError:
            spectral = None
    upto = (lambda t: max(t, stable_to or 0.0)) if real_air is not None else (lambda t: t)

    def air_excess(x, t):
        if real_air is None:
            return -math.inf
        ks = [k for k, v in enumerate(plant.speeds) if v <= t] or [0]
        return real_air.excess(plant, ks[-1], ctrl_fn(x, 0.0))      # the RMS grows with speed: the top one binds

    def speed_of(x):
        v = min(critical_speed(plant, ctrl_fn(x, tau)) for tau in lags)
        return v if real_air is None else min(v, real_air_speed(plant, ctrl_fn(x, 0.0), real_air))
    rng = np.random.default_rng(seed)
    best_x, best_v = np.zeros(n), v_open
    x0 = np.zeros(n) if x0 is None else np.asarray(x0, float)
    target = 1.10 * v_open if real_air is None else v_open
    first = True
    used = 0
    while target <= plant.speeds[-1]:
        left = None if max_evaluations is None else max_evaluations - used
        if left is not None and left <= n:
            if log:
                log(f"  budget of {max_evaluations} evaluations spent: stop at {best_v:.2f} m/s")
            break

        def f(x):
            return max(worst_real_ctrl(plant, ctrl_fn, x, upto(target), lags),
                       margin_real(plant, ctrl_fn(x, 0.0), v_open), air_excess(x, target)) + reg * float(x @ x)
        found = None
        tries = [x0] if spectral is not None else \
            [x0] + [x0 + rng.normal(0, 0.15, n) for _ in range(starts - 1 if first else 0)]
        for c in tries:
            left = None if max_evaluations is None else max_evaluations - used
            if left is not None and left <= n:
                break
            if spectral is not None:
                r = _bfgs(spectral, c, target, reg, maxiter, left)
                used += r.nfev
                c = r.x
                left = None if left is None else left - r.nfev
            if spectral is None or (r.fun >= reg * float(r.x @ r.x) and (left is None or left > n)):
                # no gradient, or BFGS stalled short of the target at a kink of the max (two pieces tied):
                # Nelder-Mead from where it stopped, on what is left of the budget
                simplex = np.vstack([c, c + 0.1 * np.eye(n)])      # 0.1 rad/(rad/s) steps (scipy's are 5 %)
                if spectral is not None:
                    left = FALLBACK_EVALUATIONS * n if left is None else min(left, FALLBACK_EVALUATIONS * n)
                r = minimize(f, c, method="Nelder-Mead", options=dict(maxiter=maxiter * n, xatol=1e-4, fatol=1e-4,
                                                                      initial_simplex=simplex, maxfev=left))
                used += int(r.nfev)
            if worst_real_ctrl(plant, ctrl_fn, r.x, upto(target), lags) < 0 and air_excess(r.x, target) < 0 and \
                    margins_ok(loop_margins(plant, ctrl_fn(r.x, 0.0), v_open)) and \
                    (options is None or rates_ok(plant, ctrl_fn(r.x, 0.0), target, options, rate_limit_deg_s)):
                if found is None or r.fun < found[1]:
                    found = (r.x, r.fun)
        if found is None:
            break
        first = False
        x = found[0]
        v = speed_of(x)
        if log:
            log(f"  target {target:.2f} m/s met: {'real-air' if real_air else 'critical'} speed {v:.2f} m/s")
        if path is not None:
            path.append((np.array(x, float), float(v)))
        if v > best_v:
            best_x, best_v = x, v
        x0 = x
        target = max(target, v) + step * v_open
    return best_x, best_v, used


@dataclass
class _Result:
    x: np.ndarray
    fun: float
    nfev: int


def _bfgs(spectral: Spectral, x0, target: float, reg: float, maxiter: int, budget: int | None) -> _Result:
    """BFGS (scipy) on ``spectral``'s objective + ``reg`` |x|^2 at ``target``, with at most ``budget``
    evaluations (the best point met is kept when it runs out: a count, so the same on any machine)."""
    best = [None, math.inf]
    count = [0]

    def fg(x):
        if budget is not None and count[0] >= budget:
            raise _Spent
        count[0] += 1
        r, g = spectral.value_grad(x, target)
        val = r + reg * float(x @ x)
        if val < best[1]:
            best[0], best[1] = np.array(x, float), val
        return val, g + 2.0 * reg * x

    try:
        minimize(fg, np.asarray(x0, float), jac=True, method="BFGS", options={"maxiter": maxiter, "gtol": 1e-6})
    except _Spent:
        pass
    return _Result(best[0] if best[0] is not None else np.asarray(x0, float), best[1], count[0])


# ---------------------------------------------------------------- JSBSim check

def _run(cfg: Config, speed: float, settings: dict) -> dict:
    """One coupled run (a worker's job): identified damping per mode and the peak surface rates."""
    res = simulate_speed(speed, cfg.nacelle, cfg.options, settings, root=cfg.root)
    s = summarize(res, omega_hint=whirl_hint(cfg.nacelle))
    t = res.column("time_s")
    after = t >= cfg.options.doublet_start_s
    rates = dict(s["peak_actuator_rate_deg_s"])
    cmd = dict(s["peak_command_rate_deg_s"])
    el = actuator_rate_deg_s(t, res.column("elevator_pos_deg"))
    rates["elevator"] = float(np.max(np.abs(el[after]))) if after.any() else 0.0
    return {"speed_mps": speed, "dt_s": cfg.options.dt, "diverged": res.diverged,
            "zeta": {m: s["modes"][m]["zeta"] for m in MODES},
            "frequency_rad_s": {m: s["modes"][m]["frequency_rad_s"] for m in MODES},
            "peak_actuator_rate_deg_s": rates, "peak_command_rate_deg_s": cmd,
            "rate_saturated_s": s["rate_saturated_s"]}


def verify(cfg: Config, settings: dict, v_crit: float, bracket: float = 0.01, dt_factors=(1, 2, 4),
           workers: int = 2) -> list[dict]:
    """JSBSim runs at (1 -+ bracket) v_crit at dt / f for f in ``dt_factors``, every mode excited
    (in the package's worker pool, :func:`pyjsb_whirl.core.processes.worker_pool`)."""
    jobs = []
    for f in dt_factors:
        c = Config(cfg.nacelle, cfg.options.replace(control="on", excitation="all", dt=cfg.options.dt / f),
                   cfg.gains, cfg.root)
        for v in ((1 - bracket) * v_crit, (1 + bracket) * v_crit):
            jobs.append((c, v, {**cfg.gains, **settings}))
    with processes.worker_pool(min(workers, len(jobs))) as pool:
        return processes.ordered_map(pool, _run, jobs)


#: the search's default budget of objective evaluations (``design --budget``); measured on 2 shared cores
#: (benchmarks/bench_design.py): about 17 evaluations a second, 2000 in 84-119 s (docs/control.md)
DEFAULT_EVALUATIONS = 20_000
#: where the search may start (:func:`design`'s ``start``)
STARTS = ("zeros", "shipped")
MAX_EVALUATIONS = 10_000_000
GAINS_FILE, DESIGN_FILE, PARAMS_FILE = "gains.json", "design.json", "gains.toml"
PARAMS_HEADER = "# pyjsb_whirl design gains: load with --params FILE"
#: what an earlier design wrote: gains.json a settings object with the structure first, design.json tagged
GAINS_KIND = outputs.Kind("design gains file", lambda head: head.lstrip().startswith(b'{') and
                          b'"structure"' in head[:64])
DESIGN_KIND = outputs.Kind("design file", lambda head: f'"{DESIGN_FORMAT}"'.encode() in head)
PARAMS_KIND = outputs.starts_with("design parameter file", PARAMS_HEADER.encode())


def params_toml(settings: dict) -> str:
    """The gains as a ``--params`` file (its ``[control]`` table), so that a design runs as it was made."""
    lines = [PARAMS_HEADER, "[control]"]
    lines += [f'"{name}" = {float(value)!r}' for name, value in settings.items()]
    return "\n".join(lines) + "\n"


OBJECTIVES = ("small-signal", "real-air")
#: the real-air objective's grid (1 m/s: the RMS rule binds between the small-signal grid's 2 m/s points),
#: its turbulence level, and how far up (times the open loop's speed) the loop must stay stable meanwhile
REAL_AIR_SPEEDS = np.arange(34.0, 56.01, 1.0)
REAL_AIR_LEVEL = "moderate"
REAL_AIR_STABLE_TO = 1.25


def real_air_rule(rate_limit_deg_s: float = RATE_LIMIT_DEG_S) -> RealAir:
    """The real-air rule of the design (and of the bound under it): :class:`RealAir` in REAL_AIR_LEVEL
    turbulence at the qualification's altitude, for the actuators' ``rate_limit_deg_s``."""
    from ..linear.gust_linear import Turbulence
    from .qualify import TEST_ALTITUDE_M
    return RealAir(Turbulence.of(REAL_AIR_LEVEL, TEST_ALTITUDE_M), rate_limit_deg_s=rate_limit_deg_s)


def shipped_variables(settings: dict, structure: str, surfaces) -> np.ndarray:
    """The search variables of the gains ``settings`` hold for ``structure`` (the real-air search's start)."""
    return structures.named(structure).shipped(settings, surfaces)


def check_evaluations(n) -> int | None:
    """A design budget: a whole number of evaluations from 1 to MAX_EVALUATIONS, or 0 (None: no limit)."""
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= MAX_EVALUATIONS:
        raise UserError(f"the design budget must be a whole number of evaluations from 1 to {MAX_EVALUATIONS} "
                        f"(0: until a target fails), got {n!r}")
    return n or None


#: the most candidates ``design --candidates`` qualifies in JSBSim (each a qualification: 1-2 min on 2 cores)
MAX_CANDIDATES = 10


def check_candidates(n, qualify: str | None) -> int:
    """The number of the search's candidates to qualify: a whole number from 0 to MAX_CANDIDATES, and more
    than 0 only with a qualification spec."""
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= MAX_CANDIDATES:
        raise UserError(f"--candidates must be a whole number from 0 to {MAX_CANDIDATES}, got {n!r}")
    if n and qualify is None:
        raise UserError("--candidates qualifies the search's candidates in JSBSim: give --qualify SPEC with it")
    return n


def check_design(cfg: Config, structure: str, speeds, out, inputs=(), workers: int = 2,
                 max_evaluations=DEFAULT_EVALUATIONS, check: bool = True, write: bool = False) -> tuple:
    """Everything :func:`design` could refuse, refused before the search (UserError, one line):
    the structure and the surfaces, the base motion, the budget, the workers, a step RK4 cannot take
    at the grid's top speed, settings the design does not use, the output folder's files, and
    ``write`` for a configuration whose gains are not the system file's (:mod:`pyjsb_whirl.jsb.gain_sets`).
    Returns (surfaces, speeds, budget or None, output targets or None)."""
    from . import settings as policy
    from ..core.validation import check_rk4_step
    if cfg.options.base_motion != "kinematic":
        raise UserError("design needs base_motion=kinematic (the paper's base motion is a descriptor "
                        "system with algebraic alpha', beta'; analyse a given controller instead)")
    surfaces = per_side.surfaces_of(cfg.gains)
    structure_fn(structure, len(surfaces))
    budget = check_evaluations(max_evaluations)
    processes.check_workers(workers, "--workers")
    speeds = np.arange(34.0, 62.01, 2.0) if speeds is None else np.asarray(speeds, float)
    if speeds.ndim != 1 or len(speeds) < 2 or not np.all(np.isfinite(speeds)) or np.any(np.diff(speeds) <= 0):
        raise UserError("the design's speeds must be two or more increasing finite values, m/s")
    check_rk4_step(cfg.nacelle, float(speeds[-1]), cfg.options.dt)
    policy.for_design(cfg, check)
    key = gain_sets.configuration(cfg.options.rotation, 1.0 if "elevator" in surfaces else 0.0)
    if write and structures.named(structure).gain_sets and key != gain_sets.DEFAULT:
        raise UserError(f"--write sets the system file's defaults, the gains of {gain_sets.name(*gain_sets.DEFAULT)}; "
                        f"the gains of {gain_sets.name(*key)} are a set of pyjsb_whirl/jsb/gain_sets.py: "
                        f"write them with --out DIR and load them with --params DIR/gains.toml")
    targets = None
    if out is not None:
        folder = Path(out)
        if folder.is_symlink() or (folder.exists() and not folder.is_dir()):
            raise UserError(f"--out {folder} is {'a symbolic link' if folder.is_symlink() else 'a file'}; "
                            f"give a folder (it is created if missing)")
        targets = (folder / GAINS_FILE, folder / DESIGN_FILE, folder / PARAMS_FILE)
        if folder.is_dir():
            for path, kind in zip(targets, (GAINS_KIND, DESIGN_KIND, PARAMS_KIND)):
                outputs.check_target(path, kind, inputs)
        elif not folder.parent.is_dir() and str(folder.parent):
            # created with its parents at the end; refuse now what mkdir would refuse then
            for up in folder.parents:
                if up.exists():
                    if not up.is_dir():
                        raise UserError(f"cannot create --out {folder}: {up} is not a folder")
                    break
    return surfaces, speeds, budget, targets


def qualification_of(cfg: Config, settings: dict, spec: str, upper: float | None, workers: int) -> dict:
    """The qualification document of ``cfg`` with the loop closed and ``settings`` (designed gains) over its
    own (:func:`pyjsb_whirl.study.qualify.qualified_speed` against ``spec``, its scan from ``upper``)."""
    from .qualify import qualified_speed
    qcfg = Config(cfg.nacelle, cfg.options.replace(control="on"), {**cfg.gains, **settings}, cfg.root)
    return qualification_document(qualified_speed(qcfg, spec, upper=upper, workers=workers))


def qualify_candidates(cfg: Config, plant: Plant, ctrl_fn, to_settings, path, start_x, result_x, n: int,
                       spec: str, workers: int, rule: "RealAir | None" = None, log=None) -> dict:
    """JSBSim's choice among the search's candidates: the last ``n`` of ``path`` ((variables, speed) per met
    target, :func:`optimise`), and ``start_x`` (the shipped gains the search started from; None: none),
    each qualified against ``spec`` (:func:`qualification_of`, from its linear critical speed); where the
    search met no target and has no shipped start, its result ``result_x`` alone. Returns ``x`` (the
    highest qualified; on a tie the later candidate), its ``qualification`` document and every
    candidate's ``records``: its origin, linear critical speed (lag 0), real-air speed (with ``rule``),
    qualified speed (None: no speed survived), what set it and its settings."""
    pool = ([("start (shipped)", np.asarray(start_x, float))] if start_x is not None else []) + \
        [(f"target {len(path) - len(path[-n:]) + i + 1} of {len(path)}", x) for i, (x, _) in enumerate(path[-n:])]
    pool = pool or [("the search's result", np.asarray(result_x, float))]
    best, records = None, []
    for origin, x in pool:
        v_lin = critical_speed(plant, ctrl_fn(x, 0.0), fine=True)
        settings = to_settings(x)
        doc = qualification_of(cfg, settings, spec, v_lin if math.isfinite(v_lin) else None, workers)
        q = doc["qualified_critical_speed_mps"]
        rec = {"origin": origin, "linear_critical_speed_mps": v_lin, "qualified_critical_speed_mps": q,
               "set_by": doc.get("set_by"), "why": doc.get("why"), "settings": settings}
        if rule is not None:
            rec["linear_real_air_speed_mps"] = real_air_speed(plant, ctrl_fn(x, 0.0), rule)
        records.append(rec)
        if log:
            log(f"  candidate {origin}: linear {v_lin:.2f} m/s, qualified "
                + (f"{q:.2f} m/s" if q is not None else f"nowhere ({doc.get('why')})"))
        if q is not None and (best is None or q >= best[0]):
            best = (q, x, doc)
    if best is None:          # no candidate survived anywhere: the last one, its record saying so
        best = (None, pool[-1][1], doc)
    return {"x": best[1], "qualification": best[2], "records": records}


def design(cfg: Config, structure: str = "per-side", speeds=None, out: str | Path | None = None,
           write: bool = False, check: bool = True, workers: int = 2, starts: int = 2, log=None,
           max_evaluations: int = DEFAULT_EVALUATIONS, inputs=(), objective: str = "small-signal",
           qualify: str | None = None, start: str | None = None, method: str = "gradient",
           candidates: int = 0) -> Design:
    """Design ``structure`` on the linear model, check it in JSBSim; gains to ``out``/gains.json.

    ``objective``: "small-signal" raises the critical speed (every mode stable, margins, lags);
    "real-air" raises the speed up to which the loop also keeps its RMS surface rates and nacelle
    angles in the spec's turbulence within :class:`RealAir`'s limits, stable up to
    REAL_AIR_STABLE_TO x the open loop's critical speed, from the shipped gains of the structure.
    ``qualify``: a disturbance spec (:data:`pyjsb_whirl.study.qualify.SPECS`) the designed loop is
    then qualified against in JSBSim (:func:`pyjsb_whirl.study.qualify.qualified_speed`).
    ``start``: where the search starts, "zeros" or "shipped" (the gains of the run's configuration,
    :mod:`pyjsb_whirl.jsb.gain_sets`, under ``cfg.gains``; a configuration with the elevator and no set
    of its own starts from the file's aileron and rudder rows); default: zeros for the small-signal
    objective, shipped for real air. ``method``: the small-signal search's (:data:`METHODS`, :func:`optimise`).
    ``candidates`` (with ``qualify``): JSBSim picks the gains. The last ``candidates`` targets the search
    met (:func:`optimise`'s ``path``), and its start when that is the shipped gains, are each qualified
    against ``qualify``; the one with the highest qualified speed is the design (on a tie, the later: the
    higher linear target), and every candidate's record is in the document (``candidates``).

    ``cfg.gains`` carries the fixed settings (``use-elevator`` from ``surfaces``, the rate limit the
    linear doublet rates are held under); a sensor model is refused (:func:`check_design`): the
    design's own cases are lag 0, DESIGN_LAG_S and one frame of delay. With ``write`` the gains
    become the defaults of the system file. ``max_evaluations`` bounds the search (0: until a
    target fails; :func:`optimise`); ``inputs`` are files the outputs must not replace.
    Returns a :class:`~pyjsb_whirl.study.results.Design` (``to_dict()``: the document of ``--json``).
    """
    t0 = time.perf_counter()
    if objective not in OBJECTIVES:
        raise UserError(f"unknown design objective '{objective}'; valid objectives: {', '.join(OBJECTIVES)}")
    start = start or ("shipped" if objective == "real-air" else "zeros")
    if start not in STARTS:
        raise UserError(f"unknown design start '{start}'; valid starts: {', '.join(STARTS)}")
    if method not in METHODS:
        raise UserError(f"unknown design method '{method}'; valid methods: {', '.join(METHODS)}")
    use_elevator = {**fcs.declared_defaults(cfg.root), **cfg.gains}.get("use-elevator", 0.0)
    if start == "shipped" and structure in structures.REGISTRY and structures.REGISTRY[structure].gain_sets and \
            gain_sets.configuration(cfg.options.rotation, use_elevator) in gain_sets.BLOCKED:
        raise UserError(f"--start shipped: no {structure} gains are shipped for this configuration "
                        "(jsb.gain_sets.BLOCKED); start from zeros")
    if qualify is not None:
        from .qualify import spec_cases
        spec_cases(qualify)
    candidates = check_candidates(candidates, qualify)
    if speeds is None and objective == "real-air":
        speeds = REAL_AIR_SPEEDS
    surfaces, speeds, budget, targets = check_design(cfg, structure, speeds, out, inputs, workers,
                                                     max_evaluations, check, write)
    plant = plant_grid(cfg, speeds, surfaces)
    ctrl_fn, n, to_settings = structure_fn(structure, len(surfaces))
    v_open = critical_speed(plant, ctrl_fn(np.zeros(n), 0.0), fine=True)
    cases = (0.0, DESIGN_LAG_S, (0.0, cfg.options.dt))
    merged = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    rate_limit = merged.get("rate-limit-deg_s", RATE_LIMIT_DEG_S)
    rule, x0 = None, None
    if objective == "real-air":
        rule = real_air_rule(rate_limit)
    if start == "shipped":
        x0 = shipped_variables(merged, structure, surfaces)
    path = []
    x, _, used = optimise(plant, structure, v_open, lags=cases, options=cfg.options, starts=starts, log=log,
                          max_evaluations=budget, rate_limit_deg_s=rate_limit, real_air=rule, x0=x0,
                          stable_to=REAL_AIR_STABLE_TO * v_open, maxiter=60 if rule else 150, method=method,
                          path=path)
    searched = time.perf_counter() - t0
    picked = None
    if candidates:
        picked = qualify_candidates(cfg, plant, ctrl_fn, to_settings, path, x0 if start == "shipped" else None,
                                    x, candidates, qualify, workers, rule, log)
        x = picked["x"]
    crit = {"lag 0": critical_speed(plant, ctrl_fn(x, 0.0), fine=True),
            f"lag {DESIGN_LAG_S * 1e3:g} ms": critical_speed(plant, ctrl_fn(x, DESIGN_LAG_S), fine=True),
            "delay 1 frame": critical_speed(plant, ctrl_fn(x, (0.0, cfg.options.dt)), fine=True)}
    v_crit = crit["lag 0"]
    settings = to_settings(x)
    below = np.nonzero(plant.speeds < v_crit)[0]
    k = int(below[-1]) if len(below) else 0
    found = dict(structure=structure, surfaces=list(surfaces), settings=settings,
                 open_loop_critical_speed_mps=v_open, critical_speed_mps=crit,
                 increase_percent={k_: 100 * (v / v_open - 1) for k_, v in crit.items()},
                 margins_at_open_loop_critical_speed=loop_margins(plant, ctrl_fn(x, 0.0), v_open),
                 linear_doublet_rates_at_mps=float(plant.speeds[k]),
                 linear_doublet_peak_rate_deg_s=dict(zip(surfaces, map(float, doublet_rates(
                     plant, k, ctrl_fn(x, 0.0), cfg.options)))),
                 objective=objective, start=start, method=method if rule is None else "nelder-mead",
                 evaluations=used, budget_evaluations=budget or 0,
                 design_seconds=searched)
    if check and math.isfinite(v_crit):
        found["check"] = JSBSimCheck.of(verify(cfg, settings, v_crit, workers=workers), v_crit)
    if rule is not None:
        found.update(real_air_rule={"level": REAL_AIR_LEVEL, "rate_limit_deg_s": rule.rate_limit_deg_s,
                                    "rate_factor": rule.rate_factor, "angle_deg": rule.angle_deg,
                                    "angle_factor": rule.angle_factor},
                     linear_real_air_speed_mps=real_air_speed(plant, ctrl_fn(x, 0.0), rule),
                     linear_real_air_speed_shipped_mps=real_air_speed(plant, ctrl_fn(x0, 0.0), rule))
    if picked is not None:
        found["candidates"] = picked["records"]
        found["qualification"] = picked["qualification"]
    elif qualify is not None and math.isfinite(v_crit):
        found["qualification"] = qualification_of(cfg, settings, qualify, v_crit, workers)
    result = Design(**found, seconds=time.perf_counter() - t0)
    if targets is not None:
        targets[0].parent.mkdir(parents=True, exist_ok=True)
        outputs.write_text(targets[0], json.dumps(settings, indent=1) + "\n", GAINS_KIND, inputs)
        outputs.write_text(targets[2], params_toml(settings), PARAMS_KIND, inputs)
        outputs.write_text(targets[1], json.dumps(jsonable(result.to_dict()), indent=1, allow_nan=True) + "\n",
                           DESIGN_KIND, inputs)
        result = replace(result, out=str(targets[0].parent))
    if write:
        fcs.write_defaults(settings, cfg.root)
        result = replace(result, written=str(fcs.system_file(cfg.root)))
    return result

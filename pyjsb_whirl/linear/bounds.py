"""What the surfaces can do at all: modal controllability and the full-state LQR bound (issue 15).

Modal controllability (Hamdan & Nayfeh 1989): for an eigenvalue lambda of the
open-loop pencil (A, E) with right eigenvector v (E^-1 A v = lambda v) and
left eigenvector w (w^H A = lambda w^H E), scaled so that the largest nacelle
angle of v is 1 rad and w^H E v = 1, the modal coordinate eta obeys
eta' = lambda eta + w^H B u: |w^H B_j| is how fast (1/s per rad of surface j)
the surface drives the mode at 1 rad of nacelle. Zero means no controller of
any kind can move that eigenvalue through that surface.

The bound under the real-air rule (:func:`real_air_bound`): the least worst RMS ratio any
full-information controller reaches in turbulence, by Lagrange duality over stochastic LQRs
(:func:`minimax_variance`).

LQR bound: the full-state regulator u = -K x (python-control ``lqr`` on the
standard form E^-1 A, E^-1 B of the kinematic model) with state weight Q on
the nacelle angles and rates and control weight R = r I. With every state
measured and no lag, an LQR at speed V stabilises whatever is stabilisable;
its price is surface activity, measured as in the per-side design: in the
least damped closed-loop whirl mode, degrees of surface per degree of
nacelle (max over surfaces of |K v_u| / max nacelle angle). The bound reports,
against r, the activity and the fastest speed at which the LQR designed there
is still stable — the upper bound of what the surfaces can do at that
activity. The position states (latitude, longitude, heading, altitude) are
left out: they are integrators of the others (no surface can stabilise them,
and they feed back only through 1e-4-size terms), see :func:`reduced`.

References
----------
Hamdan, A. M. A., Nayfeh, A. H. (1989). Measures of modal controllability and observability
for first- and second-order linear systems. J. Guidance 12(3), 421-428. doi:10.2514/3.20424
Anderson, B. D. O., Moore, J. B. (1990). Optimal Control: Linear Quadratic Methods. Prentice Hall.
Boyd, S., Vandenberghe, L. (2004). Convex Optimization. Cambridge University Press.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from scipy import linalg

from ..jsb.coupling import MODES
from . import assembly, modes
from ..jsb.config import Config

POSITION_STATES = ("latitude_rad", "longitude_rad", "psi_body_rad", "altitude_m")
SURFACES = ("aileron_rad", "rudder_rad", "elevator_rad")


def modal_controllability(model: assembly.LinearModel, system=None) -> list[dict]:
    """|w^H B| per surface for each backward-whirl mode of the open loop (1/s per rad of surface,
    mode scaled to 1 rad of nacelle)."""
    system = system or model.plant
    table = modes.mode_table(model, system)
    A, E, B = system.A, system.E, system.B
    lam_all, wl, vr = linalg.eig(A, E, left=True, right=True)
    nac = [system.states.index(f"{s}_{q}") for s in model.sites for q in ("theta_rad", "psi_rad")]
    out = []
    for e in table:
        if e["kind"] != "whirl" or e.get("direction") != "backward":
            continue
        j = int(np.argmin(np.abs(lam_all - e["eigenvalue"])))
        v, w = vr[:, j], wl[:, j]
        v = v / np.max(np.abs(v[nac]))
        w = w / np.conj(np.vdot(w, E @ v))              # w^H E v = 1
        row = {"mode": e["name"], "symmetry": e["symmetry"], "eigenvalue": complex(lam_all[j])}
        for u in SURFACES:
            row[u.replace("_rad", "")] = float(abs(np.vdot(w, B[:, system.inputs.index(u)])))
        out.append(row)
    return out


def reduced(model: assembly.LinearModel):
    """Standard form without the position states: (A, B, states)."""
    A, B, _, _ = model.plant.standard()
    keep = [i for i, s in enumerate(model.plant.states) if s not in POSITION_STATES]
    return A[np.ix_(keep, keep)], B[keep], [model.plant.states[i] for i in keep]


def lqr_gain(model: assembly.LinearModel, surfaces, r: float):
    A, B, states = reduced(model)
    cols = [model.plant.inputs.index(u) for u in surfaces]
    Q = np.zeros((len(states), len(states)))
    for i, s in enumerate(states):
        if any(s.startswith(f"{site}_") for site in model.sites):
            Q[i, i] = 1.0
    K, _, _ = control.lqr(A, B[:, cols], Q, r * np.eye(len(cols)))
    return np.asarray(K), A, B[:, cols], states


def whirl_shape(A, states):
    """Right eigenvector of the least damped open-loop backward whirl (40-70 rad/s), scaled to
    1 rad of the largest nacelle angle."""
    lam, V = np.linalg.eig(A)
    band = [j for j in range(len(lam)) if 40 < lam[j].imag < 70]
    j = max(band, key=lambda j: lam[j].real)
    nac = [i for i, s in enumerate(states) if s.endswith(("_theta_rad", "_psi_rad")) and s != "theta_body_rad"]
    return V[:, j] / np.max(np.abs(V[nac, j])), complex(lam[j])


def activity(K, A, states) -> float:
    """Surface activity of a full-state gain u = -K x: deg of surface per deg of nacelle in the
    open-loop whirl mode's shape (max over surfaces of |K v|, v at 1 rad of nacelle)."""
    v, _ = whirl_shape(A, states)
    return float(np.max(np.abs(K @ v)))


def lqr_bound(cfg: Config, surfaces=("aileron_rad", "rudder_rad"), weights=(0.1, 10.0, 1e3, 1e5),
              speeds=None) -> list[dict]:
    """Per control weight r: at each speed the LQR designed there; its activity and stability."""
    cfg_open = cfg.open_loop()
    speeds = np.arange(38.0, 70.01, 4.0) if speeds is None else speeds
    models = [assembly.linearize(cfg_open, float(v)) for v in speeds]
    rows = []
    for r in weights:
        per = []
        for v, m in zip(speeds, models):
            try:
                K, A, B, states = lqr_gain(m, surfaces, r)
            except Exception as exc:              # not stabilisable through these surfaces
                per.append({"speed_mps": float(v), "stabilised": False, "note": type(exc).__name__})
                continue
            lam = np.linalg.eigvals(A - B @ K)
            fast = lam[np.abs(lam) > 3.0]
            per.append({"speed_mps": float(v), "stabilised": bool(np.max(fast.real) < 0),
                        "activity_deg_per_deg": activity(K, A, states),
                        "least_damped_whirl": complex(fast[np.argmax(fast.real)])})
        rows.append({"r": r, "speeds": per})
    return rows


# --- the bound under the real-air rule (issue 18) -------------------------------------------------------

#: regularisation of the minimax problem's weights: every state and input is weighted by EPS besides the
#: channels, so that the Riccati equation has its stabilising solution whatever the multipliers (a mode no
#: channel sees is still stabilised); its share of the cost is returned (``regularisation``)
EPS = 1e-9
RESTARTS = 5
PRIMAL_STEPS = 100
#: the least multiplier of a channel: a channel of multiplier 0 is free in the LQR (R singular for an input),
#: which then spends it without bound; a multiplier of FLOOR keeps the primal gain a proper one, and any
#: multipliers on the simplex still give a lower bound
FLOOR = 1e-4


@dataclass(frozen=True)
class Minimax:
    """The smallest worst-channel variance a full-information controller can reach (:func:`minimax_variance`).

    ``lower`` <= min over controllers of max over channels of the variance <= ``upper``: ``lower`` is the
    dual value g(lambda) at the multipliers ``weights`` (to within the regularisation's share of the cost,
    ``regularisation``, reported: 1e-8 of it in the real-air bound), ``upper`` the worst channel of the LQR
    gain ``gain`` (designed with multipliers near them, :func:`minimax_variance`), whose channel variances
    are ``variances``."""

    lower: float
    upper: float
    weights: np.ndarray
    variances: np.ndarray
    gain: np.ndarray
    iterations: int
    regularisation: float

    @property
    def gap(self) -> float:
        return self.upper - self.lower


def _weighted_lqr(A, B, G, Cz, lam, eps):
    """The LQR of the weights ``lam`` (channels: the rows of Cz, then the inputs): (g, variances, K, eps share)."""
    nz = Cz.shape[0]
    Q = Cz.T @ np.diag(lam[:nz]) @ Cz + eps * np.eye(A.shape[0])
    R = np.diag(lam[nz:]) + eps * np.eye(B.shape[1])
    X = linalg.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ X)
    P = linalg.solve_continuous_lyapunov(A - B @ K, -G @ G.T)
    P = 0.5 * (P + P.T)
    var = np.concatenate([np.einsum("ij,jk,ik->i", Cz, P, Cz), np.einsum("ij,jk,ik->i", K, P, K)])
    share = eps * float(np.trace(P) + np.trace(K @ P @ K.T))
    g = float(np.trace(G.T @ X @ G)) - share          # the cost of the channels alone: sum lambda_i var_i
    return g, np.maximum(var, 0.0), K, share


def minimax_variance(A, B, G, Cz, tol: float = 1e-3, max_iter: int = 200) -> Minimax:
    """min over controllers of max over channels of the stationary variance, for x' = A x + B u + G w (w unit
    white noise, every state known to the controller), the channels being the rows of ``Cz`` (z = Cz x)
    and the inputs u, each scaled so that its allowance is 1.

    Lagrange duality (Boyd & Vandenberghe 2004, sec. 5.2): for multipliers lambda >= 0 summing to 1,
    g(lambda) = min over causal controllers of sum_i lambda_i var_i is the stochastic LQR's cost
    trace(G' X G), X the stabilising solution of the Riccati equation with Q = Cz' diag(lambda_z) Cz and
    R = diag(lambda_u), reached by the static gain K = R^-1 B' X among all non-anticipating controllers,
    linear or not (Anderson & Moore 1990, sec. 8.2); max_i var_i(K) >= sum_i lambda_i var_i(K) >= g(lambda)
    for every controller, so g(lambda) is a lower bound. g is concave with gradient dg/dlambda_i =
    var_i(K(lambda)) (the envelope theorem), and is maximised over the simplex; the LQR at the
    maximiser is a controller that reaches the upper value, and the gap between the two certifies the
    result (zero at the optimum: the channels with lambda_i > 0 have the same variance). The multipliers
    are lambda = FLOOR + (1 - n FLOOR) softmax(w), w searched by BFGS (restarted up to RESTARTS times);
    the primal is then improved by multiplicative updates of lambda until it is within ``tol`` of the
    dual value or PRIMAL_STEPS have been taken. The gap is returned, not hidden: the lower value is the
    bound, the upper one what an LQR was seen to reach. ``iterations`` counts the Riccati solves."""
    from scipy.optimize import minimize

    A, B, G, Cz = (np.asarray(m, float) for m in (A, B, G, Cz))
    n = Cz.shape[0] + B.shape[1]
    memo = {}

    def evaluate(lam):
        key = lam.tobytes()
        if key not in memo:
            memo[key] = _weighted_lqr(A, B, G, Cz, lam, EPS)
        return memo[key]

    def weights(w):                                   # lambda = FLOOR + (1 - n FLOOR) softmax(w)
        soft = np.exp(w - np.max(w))
        soft /= np.sum(soft)
        return FLOOR + (1.0 - n * FLOOR) * soft, soft

    def negative(w):
        lam, soft = weights(w)
        g, var, _, _ = evaluate(lam)
        return -g, -(1.0 - n * FLOOR) * soft * (var - np.dot(soft, var))

    w = np.zeros(n)
    for _ in range(RESTARTS):                         # BFGS restarted where it stopped short
        res = minimize(negative, w, jac=True, method="BFGS", options={"gtol": 1e-12, "maxiter": max_iter})
        if np.allclose(res.x, w):
            break
        w = res.x
    lam, _ = weights(w)
    g = evaluate(lam)[0]                              # the dual value: the bound
    # the primal: at the dual's maximiser a channel whose constraint is inactive has lambda ~ 0 and the
    # LQR spends it freely; multiplicative updates lambda_i *= var_i / g (renormalised) lift such channels
    # back under g while the others move little; the best worst channel met is kept
    best_lam, best_worst = lam, float(np.max(evaluate(lam)[1]))
    for _ in range(PRIMAL_STEPS):
        if best_worst <= (1.0 + tol) * g:
            break
        var = evaluate(lam)[1]
        lam = lam * np.maximum(var / g, 0.5)
        lam /= np.sum(lam)
        worst = float(np.max(evaluate(lam)[1]))
        if worst < best_worst:
            best_lam, best_worst = lam, worst
    _, var, K, share = evaluate(best_lam)
    return Minimax(g, best_worst, weights(w)[0], var, K, len(memo), share)


def real_air_bound(cfg: Config, speeds, turbulence, allowances, surfaces=("aileron_rad", "rudder_rad")) -> list[dict]:
    """The LQR bound under the real-air rule: at each speed and for each ``(angle_rms_deg, rate_rms_deg_s)``
    of ``allowances``, the smallest value of the rule's worst ratio (RMS over allowance of every nacelle
    angle and every surface rate in ``turbulence``) that any controller of ``surfaces`` can reach, knowing
    every state of the aircraft, the nacelles and the turbulence, with no lag, no servo and no rate limit
    (:func:`minimax_variance`).

    The plant is the open loop's standard form without the position states (:func:`reduced`), each
    surface an integrator of its rate (the controller commands the rate, which the rule limits), with
    the turbulence's three Markov processes (:mod:`pyjsb_whirl.linear.gust_linear`) as states: z = [x,
    delta, g], z' = [A x + B delta + B_g g, u, A_f g + B_f w]. A ratio above 1 at a speed says no
    controller meets the rule there: the rule's speed of any controller is below the first such speed
    (:func:`bound_speed`). One row per allowance and speed, the allowances in the outer order."""
    from .gust_linear import gust_columns

    cfg_open = cfg.open_loop()
    plants = []
    for v in speeds:
        m = assembly.linearize(cfg_open, float(v))
        A, B, states = reduced(m)
        B = B[:, [m.plant.inputs.index(u) for u in surfaces]]
        n, nu = A.shape[0], B.shape[1]
        Af, Bf, Cf = turbulence.filters(float(v))
        Aa = np.block([[A, B, gust_columns(A, states, float(v)) @ Cf],
                       [np.zeros((nu, n + nu + 3))],
                       [np.zeros((3, n + nu)), Af]])
        Ga = np.vstack([np.zeros((n + nu, 3)), Bf])
        angles = [f"{s}_{a}_rad" for s in m.sites for a in ("theta", "psi")]
        pick = np.zeros((len(angles), n + nu + 3))
        for i, name in enumerate(angles):
            pick[i, states.index(name)] = 1.0
        Bu = np.vstack([np.zeros((n, nu)), np.eye(nu), np.zeros((3, nu))])
        plants.append((float(v), Aa, Bu, Ga, pick, angles))
    rows = []
    for angle_rms_deg, rate_rms_deg_s in allowances:
        a_rms, r_rms = math.radians(angle_rms_deg), math.radians(rate_rms_deg_s)
        for v, Aa, Bu, Ga, pick, angles in plants:
            mm = minimax_variance(Aa, Bu * r_rms, Ga, pick / a_rms)   # u and z in units of their allowance
            ratios = np.sqrt(mm.variances)
            rows.append({"angle_allowance_deg": angle_rms_deg, "rate_allowance_deg_s": rate_rms_deg_s,
                         "speed_mps": v, "worst_ratio": math.sqrt(mm.upper),
                         "worst_ratio_lower": math.sqrt(max(mm.lower, 0.0)),
                         "angle_rms_deg": dict(zip(angles, (ratios[:len(angles)] * angle_rms_deg).tolist())),
                         "rate_rms_deg_s": dict(zip(surfaces, (ratios[len(angles):] * rate_rms_deg_s).tolist())),
                         "multipliers": dict(zip(angles + list(surfaces), mm.weights.tolist())),
                         "iterations": mm.iterations,
                         "regularisation_share": mm.regularisation / max(mm.lower, 1e-300)})
    return rows


def bound_speed(rows) -> float | None:
    """The first speed at which the bound's certified worst ratio (``worst_ratio_lower``, the dual value) reaches 1,
    linear between rows; None if it never does."""
    key = "worst_ratio_lower"
    for a, b in zip(rows, rows[1:]):
        if a[key] < 1.0 <= b[key]:
            f = (1.0 - a[key]) / (b[key] - a[key])
            return a["speed_mps"] + f * (b["speed_mps"] - a["speed_mps"])
    if rows and rows[0][key] >= 1.0:
        return rows[0]["speed_mps"]
    return None

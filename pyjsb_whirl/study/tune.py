"""Gain search: largest closed-loop critical speed under the actuator limits.

Objective: the coupled closed-loop critical speed (boundary search to
``tol``), penalised when the peak actuator rate at that speed exceeds the
rate limit (460 deg/s) or a deflection exceeds its stop (aileron 20 deg,
rudder 25 deg). Optimiser: Nelder-Mead over the six PID gains of eqs 25-26,
in scaled coordinates, from a start that is stable on both axes, restarted
from the best point with a smaller simplex (Nelder-Mead's simplex collapses
early on this kinked objective; a restart is the usual remedy).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import minimize

from ..core.errors import UserError
from ..jsb import fcs
from ..jsb.config import Config
from ..linear.structures import paper
from .experiment import coupled_boundary, require_whirl

GAIN_NAMES = fcs.PAPER_GAINS      # the gains tune searches (the CLI refuses them as --set)

DEFLECTION_LIMIT_DEG = {"aileron": 20.0, "rudder": 25.0}
# scale of each gain (rad per rad/s, rad per rad, rad per rad/s^2): kp, ki, kd
SCALE = np.array([0.3, 3.0, 0.003, 0.3, 3.0, 0.003])
# Start: the gains of an earlier 120-evaluation run of this search from
# (-0.3, 0, 0, -0.3, 0, 0) (aileron kp, ki, kd, rudder kp, ki, kd), whose
# boundary proved converged in dt; a warm start keeps the search short.
START = np.array([-0.216013, 1.44727, 0.000840055, -0.0540415, -3.15105, 0.00187313])


MIN_EVALUATIONS = 8          # one Nelder-Mead simplex over the six gains, and one step
MAX_EVALUATIONS = 100_000


def check_evaluations(n) -> int:
    """An evaluation budget the search can use, else :class:`UserError` (fewer ended in "found no gains")."""
    if isinstance(n, bool) or not isinstance(n, int) or not MIN_EVALUATIONS <= n <= MAX_EVALUATIONS:
        raise UserError(f"--evaluations must be a whole number from {MIN_EVALUATIONS} (one simplex over the six "
                        f"gains and a step) to {MAX_EVALUATIONS}, got {n!r}")
    return n


def penalised_speed(doc: dict) -> float:
    """Critical speed minus 1 m/s per 10 % over a deflection limit at that speed.

    Rate saturation needs no penalty here: the boundary search already counts
    a loop that sustains the rate limit as unstable
    (:func:`pyjsb_whirl.study.experiment.effective_zeta`).
    """
    v = doc["critical_speed_mps"]
    over = 0.0
    for surf, lim in DEFLECTION_LIMIT_DEG.items():
        over = max(over, doc["peak_deflection_deg"][surf] / lim - 1.0)
    return v - 10.0 * over


def tune(cfg: Config, max_evaluations: int = 120, tol: float = 0.1, start=None, progress=None,
         restarts: int = 2) -> dict:
    """Search the gains; returns the best gains, its boundary report and the trace.

    ``max_evaluations`` (gain sets tried) is shared by the first pass and
    ``restarts`` restarts, each from the best point so far with a simplex half
    the size of the previous one.

    Each gain set is scored at the run's ``dt``, ``dt/2`` and ``dt/4``, and
    the lowest counts. A loop closed around the nacelle rates at 40-60 rad/s
    is sensitive to phase, and an optimiser drives the damping curve flat
    along zero, where the crossing is ill-conditioned: designs scored at one
    or two step sizes exploited the step's own small delays and moved by
    1-5 % at a finer step. Scoring three is meant to keep only designs whose
    boundary does not hinge on the integration step. It is costly: one
    evaluation is three boundary searches, the finest at 4x the steps, about
    20 s on this machine.
    """
    cfg = replace(cfg, options=cfg.options.replace(control="on"))
    require_whirl(cfg)                  # before the search, not after every evaluation failed
    finer = [replace(cfg, options=cfg.options.replace(dt=cfg.options.dt / k)) for k in (2, 4)]
    x0 = (np.asarray(start, float) if start is not None else START) / SCALE
    trace = []
    best = {"score": -math.inf}
    guess = [None]

    def objective(x):
        gains = dict(zip(GAIN_NAMES, (x * SCALE).tolist()))
        # the user's other settings stay in force; the PID gains act in the paper's structure
        settings = {**cfg.gains, **gains, "structure": paper.STRUCTURE.code}
        try:
            b = coupled_boundary(cfg, guess=guess[0], tol=tol, gains=settings)
            doc = b.to_dict()
            docs = [doc] + [coupled_boundary(f, guess=b.critical_speed_mps, tol=tol, gains=settings,
                                             report_run=False).to_dict() | {"peak_deflection_deg": doc["peak_deflection_deg"]}
                            for f in finer]
        except UserError:
            return 100.0          # no crossing in range or unidentifiable: reject
        score = min(penalised_speed(d) for d in docs)
        trace.append({"gains": gains, "critical_speed_mps": doc["critical_speed_mps"], "score": score,
                      "peak_actuator_rate_deg_s": doc["peak_actuator_rate_deg_s"]})
        if score > best["score"]:
            best.update(score=score, gains=gains, report=doc)
            guess[0] = doc["critical_speed_mps"]
        if progress:
            progress(len(trace), score, best["score"])
        return -score

    size, x = 0.5, x0
    for k in range(restarts + 1):
        left = max_evaluations - len(trace)
        if left <= 7:
            break
        budget = left if k == restarts else max(left // (restarts + 1 - k), 8)
        simplex = [x] + [x + np.eye(6)[i] * size for i in range(6)]
        minimize(objective, x, method="Nelder-Mead",
                 options={"maxfev": budget, "initial_simplex": np.array(simplex), "xatol": 0.02, "fatol": 0.05})
        if "gains" in best:
            x = np.array([best["gains"][n] for n in GAIN_NAMES]) / SCALE
        size *= 0.5
    if "gains" not in best:
        raise UserError("tuning found no gains with a closed-loop boundary in the trim range")
    return {"gains": best["gains"], "report": best["report"], "evaluations": len(trace), "trace": trace}

"""Experiments built from coupled runs: the critical-speed search and its report.

Sits above :mod:`pyjsb_whirl.jsb.simulation` (JSBSim runs),
:mod:`pyjsb_whirl.ident.analysis` (log summaries) and
:mod:`pyjsb_whirl.ident.boundary` (the root search).
"""
from __future__ import annotations

import math

from ..core.errors import UserError
from ..core.onset import DIVERGENCE, onset, whirl_hint
from ..ident.analysis import summarize
from ..ident.boundary import find_boundary
from ..jsb.simulation import TRIM_SPEED_RANGE_MPS, simulate_speed
from .config import Config

SATURATION_ALLOWANCE_S = 0.05   # rate-limited time a stable loop may spend (doublet-edge kicks)


def run_summary(cfg: Config, speed: float, gains: dict | None = None, omega_hint: float | None = None) -> dict:
    """Simulate at ``speed`` and summarise (damping, peaks, actuator rates, settling)."""
    hint = omega_hint or whirl_hint(cfg.nacelle, speed)
    res = simulate_speed(speed, cfg.nacelle, cfg.options, cfg.gains if gains is None else gains, root=cfg.root)
    return summarize(res, omega_hint=hint)


def coupled_boundary(cfg: Config, guess: float | None = None, tol: float = 0.05,
                     gains: dict | None = None, report_run: bool = True) -> dict:
    """Coupled critical speed of ``cfg`` (open or closed loop per ``cfg.options.control``).

    With ``report_run`` one more simulation at the critical speed gives the
    peak actuator rates, deflections and settling time there.
    """
    iso = require_whirl(cfg)
    gains = cfg.gains if gains is None else gains

    def evaluate(v: float):
        s = run_summary(cfg, v, gains, iso.frequency_rad_s)
        return effective_zeta(s), s["frequency_rad_s"]

    lo, hi = TRIM_SPEED_RANGE_MPS
    if guess is None:
        guess = iso.critical_speed_mps * (1.0 if cfg.options.control == "off" else 1.15)
    b = find_boundary(evaluate, guess, lo, hi, tol=tol)
    doc = {
        "model": "coupled",
        "control": cfg.options.control,
        "critical_speed_mps": b.critical_speed_mps,
        "frequency_rad_s": b.frequency_rad_s,
        "bracket_mps": list(b.bracket),
        "simulations": b.simulations,
        "isolated_critical_speed_mps": iso.critical_speed_mps,
        "history": [{"speed_mps": v, "zeta": z, "frequency_rad_s": w} for v, z, w in sorted(b.history)],
    }
    if report_run:
        at = run_summary(cfg, b.critical_speed_mps, gains, iso.frequency_rad_s)
        doc["simulations"] += 1
        doc["peak_actuator_rate_deg_s"] = at["peak_actuator_rate_deg_s"]
        doc["peak_command_rate_deg_s"] = at["peak_command_rate_deg_s"]
        doc["rate_saturated_s"] = at["rate_saturated_s"]
        doc["peak_deflection_deg"] = {"aileron": at["peak_aileron_deg"], "rudder": at["peak_rudder_deg"]}
        doc["settling_time_s"] = at["settling_time_s"]
    return doc


def require_whirl(cfg: Config):
    """The isolated onset of ``cfg``'s nacelle; :class:`UserError` when it is a static divergence
    (the boundary search follows the damping of a whirl mode: there is none to follow)."""
    iso = onset(cfg.nacelle)
    if iso.mode == DIVERGENCE:
        raise UserError(f"the isolated nacelle diverges statically at {iso.critical_speed_mps:.2f} m/s, with no "
                        f"whirl flutter below it: the coupled boundary search has no whirl mode to follow")
    return iso


def effective_zeta(summary: dict, allowance_s: float = SATURATION_ALLOWANCE_S) -> float:
    """Whirl damping, counted negative once the controller saturates its actuators.

    A loop whose surfaces move at the rate limit for longer than
    ``allowance_s`` after the doublet (``rate_saturated_s`` of the summary)
    is in a rate-limited limit cycle, whose identified damping is about zero
    whatever the linear damping; such a run is past the usable boundary. Its
    damping is taken as ``min(zeta, -saturated time / allowance)``, so the
    boundary search finds the speed where the loop first saturates when that
    comes before the linear zero crossing. A run that diverged or saturated
    and whose damping could not be identified counts as unstable too.
    """
    z = summary["zeta"]
    sat = max(summary.get("rate_saturated_s", {}).values(), default=0.0)
    over = sat / allowance_s if sat > allowance_s else 0.0
    if math.isnan(z) and (summary.get("diverged") or over > 0):
        return -max(over, 1.0)       # grew to the amplitude bound, or saturated: unstable
    return min(z, -over) if over > 0 else z


def increase_percent(open_loop: float, closed_loop: float) -> float:
    return 100.0 * (closed_loop / open_loop - 1.0) if open_loop and math.isfinite(closed_loop) else math.nan

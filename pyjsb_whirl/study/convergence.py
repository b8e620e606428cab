"""The coupled boundary's discretisation error: the same crossing at dt/2, dt/4, Richardson's extrapolation.

The coupled step is second order in dt with ``coupling=predicted`` (the default: the loads and the
FCS's signals written for the instant JSBSim uses them, :func:`pyjsb_whirl.core.kernel.outputs`;
JSBSim's AB2 integrators and the FCS's Tustin filters are second order too) and first order with
``coupling=held`` (0.2's: the loads one step late). A boundary found at dt is therefore off its
dt -> 0 limit by about c dt^p (:data:`ORDER`), and the error of the number reported is estimated
here from the same crossing at smaller steps, without a second search:

1. each mode's bracket [a, b] at dt gives the damping slope s = (zeta_b - zeta_a) / (b - a)
   and the interpolated crossing V_0 (zeta = 0);
2. at level k (step dt / 2^k) one run at V_0 gives zeta_k; the crossing at that step is
   V_k = V_0 - zeta_k / s (the slope taken as the dt one: it changes with dt by the same
   small fraction as the speed);
3. Richardson's extrapolation of the last two levels, of the coupling's order p (:data:`ORDER`):
   V_ext = (2^p V_k - V_{k-1}) / (2^p - 1); ``dt_error_estimate_pct`` is
   100 |V_0 - V_ext| / V_ext, the error of the reported boundary. Levels are added while the
   last two differ by more than ``max_pct`` (their own error estimate), up to ``levels``.

A bracket whose edge was set by a run that diverged or saturated its actuators (the damping
jumps there: |s| above :data:`MAX_SLOPE_PER_MPS`) has no damping slope, and a smaller step
whose run at the crossing saturates or diverges (the crossing would move by more than
:data:`MAX_SHIFT`) has no crossing near it: the estimate is None with the reason (measured:
the default closed loop at 49.09 m/s, whose JSBSim boundary is the onset of rate saturation).
So has a run with a sensor delay (``sensor.delay-frames``: a whole number of frames, so a
smaller step would shorten the delay itself).
"""
from __future__ import annotations

import math
from dataclasses import replace

from ..core.errors import UserError
from ..jsb import fcs
from ..jsb.config import Config

#: the order of the coupled step's error in dt, by the ``coupling`` option (measured: the closed
#: loop's damping at 47 m/s, docs/validation.md; held: the injected loads' one-step lag)
ORDER = {"predicted": 2, "held": 1}
#: the default number of step halvings (``flutter --dt-levels``), and the most allowed (dt/16)
DEFAULT_LEVELS = 2
MAX_LEVELS = 4
#: the error, %, above which another halving is run
MAX_ERROR_PCT = 0.1
#: a damping slope steeper than this (1/(m/s)) is a bracket edge set by divergence, not a crossing
MAX_SLOPE_PER_MPS = 2.0
#: a crossing moved by more than this fraction by a halving of dt is not a damping crossing's shift
MAX_SHIFT = 0.02


def check_levels(levels) -> int:
    """``levels`` as a whole number 0..MAX_LEVELS (0: no estimate), else :class:`UserError`."""
    if isinstance(levels, bool) or not isinstance(levels, int) or not 0 <= levels <= MAX_LEVELS:
        raise UserError(f"--dt-levels must be a whole number from 0 (no estimate) to {MAX_LEVELS}, got {levels!r}")
    return levels


def richardson(coarse: float, fine: float, order: int) -> float:
    """The dt -> 0 limit from values at h and h/2 of an error of ``order`` in h."""
    f = 2.0 ** order
    return (f * fine - coarse) / (f - 1.0)


def mode_estimate(cfg: Config, entry: dict, zeta_at, levels: int = DEFAULT_LEVELS,
                  max_pct: float = MAX_ERROR_PCT) -> dict:
    """One mode's estimate; ``zeta_at(cfg_k, speed)`` runs ``cfg_k`` at ``speed`` and returns the mode's damping."""
    hist = {h["speed_mps"]: h["zeta"] for h in entry["history"]}
    a, b = entry["bracket_mps"]
    za, zb = hist.get(a), hist.get(b)
    out = {"dt_error_estimate_pct": None, "critical_speed_extrapolated_mps": None, "dt_levels": []}
    if za is None or zb is None or not (math.isfinite(za) and math.isfinite(zb)) or b <= a:
        return {**out, "dt_note": "the bracket's dampings are not both identified"}
    slope = (zb - za) / (b - a)
    if slope >= 0 or abs(slope) > MAX_SLOPE_PER_MPS:
        return {**out, "dt_note": f"the bracket's edge is a diverged or saturated run (damping slope "
                                  f"{slope:.3g} per m/s): no crossing to follow at smaller steps"}
    v0 = a + za / (za - zb) * (b - a)
    dt, order = cfg.options.dt, ORDER[cfg.options.coupling]
    speeds = [v0]
    rows = [{"dt_s": dt, "critical_speed_mps": v0, "zeta_at_crossing": 0.0}]
    ext = None
    for k in range(1, levels + 1):
        ck = replace(cfg, options=cfg.options.replace(dt=dt / 2 ** k))
        z = zeta_at(ck, v0)
        if not math.isfinite(z):
            return {**out, "dt_levels": rows, "dt_note": f"the damping at dt/{2 ** k} was not identified"}
        if abs(z / slope) > MAX_SHIFT * v0:
            rows.append({"dt_s": dt / 2 ** k, "critical_speed_mps": None, "zeta_at_crossing": z})
            return {**out, "dt_levels": rows,
                    "dt_note": f"at dt/{2 ** k} the run at the crossing saturated or diverged (zeta {z:.3g}): the "
                               f"boundary there is the actuators' saturation, not a damping crossing to follow"}
        speeds.append(v0 - z / slope)
        rows.append({"dt_s": dt / 2 ** k, "critical_speed_mps": speeds[-1], "zeta_at_crossing": z})
        ext = richardson(speeds[-2], speeds[-1], order)
        if 100.0 * abs(speeds[-1] - ext) / ext <= max_pct:
            break
    return {"dt_error_estimate_pct": 100.0 * abs(v0 - ext) / ext, "critical_speed_extrapolated_mps": ext,
            "dt_levels": rows, "dt_order": order,
            "dt_converged": 100.0 * abs(speeds[-1] - ext) / ext <= max_pct}


def estimate(cfg: Config, modes: list, critical_mode: str, zeta_at, levels: int = DEFAULT_LEVELS,
             max_pct: float = MAX_ERROR_PCT) -> dict:
    """Every found mode's estimate into its entry of ``modes`` (the per-mode entries of a
    :class:`pyjsb_whirl.study.results.CoupledBoundary`); returns the aircraft's, its critical mode's
    (``critical_mode``, a symmetry): ``dt_error_estimate_pct`` and ``critical_speed_extrapolated_mps``."""
    merged = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    delayed = cfg.options.control == "on" and merged.get("sensor-model", 0.0) >= 0.5 and \
        merged.get("sensor.delay-frames", 0.0) > 0
    for m in modes:
        if m.get("critical_speed_mps") is None:
            continue
        if delayed:
            m.update(dt_error_estimate_pct=None, critical_speed_extrapolated_mps=None, dt_levels=[],
                     dt_note="a sensor delay of whole frames would shrink with the step")
            continue
        m.update(mode_estimate(cfg, m, lambda c, v, mode=m["symmetry"]: zeta_at(c, v, mode), levels, max_pct))
    crit = next(m for m in modes if m["symmetry"] == critical_mode)
    return {"dt_error_estimate_pct": crit.get("dt_error_estimate_pct"),
            "critical_speed_extrapolated_mps": crit.get("critical_speed_extrapolated_mps")}

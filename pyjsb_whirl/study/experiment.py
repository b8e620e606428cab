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
from ..jsb.coupling import MODES
from ..ident.boundary import NoBoundary, find_boundary
from ..jsb.simulation import TRIM_SPEED_RANGE_MPS, simulate_speed
from ..jsb.config import Config
from .results import CoupledBoundary, CriticalRun

SATURATION_ALLOWANCE_S = 0.05   # rate-limited time a stable loop may spend (doublet-edge kicks)


#: how a run's damping is identified: the modes' coordinates (the multi-channel pencil of (L +- R)/2,
#: :func:`pyjsb_whirl.ident.analysis.mode_summaries`), or the modal filter on the linear model's shapes
#: with the record lengthened until its interval excludes zero (:func:`run_summary`)
IDENTIFICATIONS = ("coordinates", "modal-filter")
#: the longest record a modal-filter run is lengthened to, s (issue 23: "cap it, e.g. 60 s")
MAX_RECORD_S = 60.0


def check_identification(name: str) -> str:
    if name not in IDENTIFICATIONS:
        raise UserError(f"unknown identification {name!r}; valid: {', '.join(IDENTIFICATIONS)}")
    return name


def run_summary(cfg: Config, speed: float, gains: dict | None = None, omega_hint: float | None = None,
                excitation: str | None = None, modal_filter: bool = False, until_decided=(),
                record_s: float | None = None) -> dict:
    """Simulate at ``speed`` and summarise (damping per mode, peaks, actuator rates, settling).

    With ``modal_filter`` each mode's damping is also identified by the modal filter on the linear
    model's mode shapes at ``speed`` (:func:`modal_basis`; ``modes[<mode>]["filtered"]``; where
    the linear model cannot be built, ``modal_filter_note`` says why: :func:`optional_basis`). With
    ``until_decided`` (mode names; the filter is then on) a run in which one of these modes has a
    95 % interval that includes zero is run again with its record doubled, up to
    :data:`MAX_RECORD_S`; ``record_s`` (default ``t_end``) is the first record's length, and the
    summary's ``record_s`` and ``runs`` say what it took.
    """
    hint = omega_hint or whirl_hint(cfg.nacelle, speed)
    options = cfg.options if excitation is None else cfg.options.replace(excitation=excitation)
    if record_s is not None:
        options = options.replace(t_end=record_s)
    gains = cfg.gains if gains is None else gains
    basis, note = None, ""
    if until_decided:
        basis = modal_basis(cfg, speed, gains)           # asked for: a model that cannot be built is an error
    elif modal_filter:
        basis, note = optional_basis(cfg, speed, gains)
    runs = 0
    while True:
        res = simulate_speed(speed, cfg.nacelle, options, gains, root=cfg.root)
        runs += 1
        s = summarize(res, omega_hint=hint, basis=basis)
        if not until_decided or res.diverged or options.t_end >= MAX_RECORD_S or decided(s, until_decided):
            break
        options = options.replace(t_end=min(2.0 * options.t_end, MAX_RECORD_S))
    if basis is not None:
        s["record_s"], s["runs"] = options.t_end, runs
    if note:
        s["modal_filter_note"] = note
    return s


def decided(summary: dict, modes) -> bool:
    """Whether each of ``modes`` that the modal filter identified has an interval that excludes zero
    (a mode it could not identify, or a run without the filter, has nothing a longer record decides)."""
    for m in modes:
        f = summary["modes"][m].get("filtered", {})
        if f.get("ok") and not f["decided"]:
            return False
    return True


def optional_basis(cfg: Config, speed: float, gains: dict | None = None):
    """(:func:`modal_basis`, "") or, where the linear model cannot be built for ``cfg`` (a setting it
    refuses, e.g. the paper's PID without its derivative filter), (None, why): the run is summarised
    without the modal filter, and says so, rather than failing for a check beside its result."""
    try:
        return modal_basis(cfg, speed, gains), ""
    except UserError as exc:
        return None, f"no modal filter: {exc}"


#: the airframe linearisation of the modal filter's basis: "direct" (converged central differences,
#: :data:`pyjsb_whirl.linear.assembly.AIRFRAME_METHODS`) gives the same whirl modes as the default
#: FGLinearization (damping ratios equal to 1e-5 at 44 m/s, open and closed loop) in 0.22 s instead
#: of 0.8-1.0 s, paid by every run of a sweep
BASIS_AIRFRAME = "direct"


def modal_basis(cfg: Config, speed: float, gains: dict | None = None):
    """The linear model's whirl modes at ``speed``, the loop closed as ``cfg`` runs it with ``gains``
    (:func:`pyjsb_whirl.linear.modes.whirl_basis`): the modal filter's basis."""
    from ..linear.analysis import table_at
    from ..linear.modes import whirl_basis
    given = None if gains is None or gains is cfg.gains else gains
    return whirl_basis(*table_at(cfg, speed, given, airframe=BASIS_AIRFRAME))


#: the excitation that reaches each whirl mode alone (a fallback when another mode diverged first)
MODE_EXCITATION = {"symmetric": "elevator", "antisymmetric": "antisymmetric"}


def coupled_boundary(cfg: Config, guess: float | None = None, tol: float = 0.05,
                     gains: dict | None = None, report_run: bool = True, predictions: dict | None = None,
                     prediction_step: float = 0.15, dt_levels: int = 0,
                     identification: str = "coordinates") -> CoupledBoundary:
    """Coupled critical speed of every whirl mode of ``cfg`` and of the aircraft (the lowest).

    Open or closed loop per ``cfg.options.control``. Each mode's boundary is
    searched on that mode's identified damping (:func:`effective_zeta`); the
    runs are shared between the modes (every run excites every mode, option
    ``excitation``). Where a run diverged in another mode before this
    mode's damping could be identified, the speed is run again with this
    mode's excitation alone (:data:`MODE_EXCITATION`). A mode that stays stable (or is not excited)
    over the trim range has ``critical_speed_mps`` None and a ``note``.
    With ``report_run`` one more simulation at the critical speed gives the
    peak actuator rates, deflections and settling time there. With ``dt_levels`` > 0 each mode's
    crossing is run again at up to ``dt_levels`` halvings of dt and its discretisation error
    estimated (:mod:`pyjsb_whirl.study.convergence`: ``dt_error_estimate_pct``,
    ``critical_speed_extrapolated_mps``).
    ``identification`` (:data:`IDENTIFICATIONS`): "modal-filter" searches on each mode's damping by
    the modal filter, every run's record lengthened until the interval excludes zero (at most
    :data:`MAX_RECORD_S`); its history then holds each run's interval and record.
    ``predictions`` (mode -> speed) start each mode's bracket at its
    predicted speed with a step of ``prediction_step`` m/s; by default (no
    ``guess`` either) they are the linear model's
    (:func:`pyjsb_whirl.linear.analysis.predictions_for`); ``{}`` starts every
    mode from ``guess`` (by default the isolated speed). Returns a
    :class:`~pyjsb_whirl.study.results.CoupledBoundary` (``to_dict()``: the document of
    ``pyjsb-whirl flutter --model coupled --json``).
    """
    iso = require_whirl(cfg)
    hint = iso.frequency_rad_s
    iso_speed = iso.critical_speed_mps
    if predictions is None and guess is None:
        # start at the linear model's prediction of each mode: a search from the isolated speed can miss a
        # mode that a loop leaves at the isolated speed while it moves the other (measured: the paper
        # formulation under the per-side loop)
        from ..linear.analysis import predictions_for
        predictions = predictions_for(cfg)
    gains = cfg.gains if gains is None else gains
    filtered = check_identification(identification) == "modal-filter"
    cache: dict = {}
    n_runs = [0]

    def summary_at(v: float, excitation: str | None = None, mode: str | None = None) -> dict:
        # with the modal filter a cached run whose record did not decide this mode is run longer
        # (the longer record then serves every mode at this speed)
        s = cache.get((v, excitation))
        longer = (filtered and mode is not None and s is not None and not s["diverged"]
                  and s["record_s"] < MAX_RECORD_S and not decided(s, (mode,)))
        if s is None or longer:
            s = run_summary(cfg, v, gains, hint, excitation, modal_filter=filtered,
                            until_decided=(mode,) if filtered and mode else (),
                            record_s=min(2.0 * s["record_s"], MAX_RECORD_S) if longer else None)
            n_runs[0] += s.get("runs", 1)
            cache[(v, excitation)] = s
        return s

    lo, hi = TRIM_SPEED_RANGE_MPS
    if guess is None:
        base = iso_speed if math.isfinite(iso_speed) else 0.5 * (lo + hi)
        guess = min(max(base * (1.0 if cfg.options.control == "off" else 1.15), lo), hi)
    modes, searched = [], {}
    used: dict = {}                     # (mode, speed) -> the summary its damping was taken from
    for mode in MODES:
        def evaluate(v: float, mode=mode):
            s = summary_at(v, mode=mode)
            if s.get("diverged") and not s["modes"][mode].get("dominant") and cfg.options.excitation == "all":
                # another mode grew to the amplitude bound: its large motion leaks into this mode's
                # coordinate (eq 23 is not linear) and shortens the record; excite this mode alone
                s = summary_at(v, MODE_EXCITATION[mode], mode)
            used[(mode, v)] = s
            return effective_zeta(s, mode, identification=identification), s["modes"][mode]["frequency_rad_s"]

        entry = {"name": f"whirl {mode}", "symmetry": mode,
                 "predicted_speed_mps": (predictions or {}).get(mode)}
        try:
            if predictions and predictions.get(mode) is not None and lo < predictions[mode] < hi:
                b = find_boundary(evaluate, predictions[mode], lo, hi, tol=tol, step=prediction_step)
            else:
                b = find_boundary(evaluate, guess, lo, hi, tol=tol)
            history = [{"speed_mps": v, "zeta": z, "frequency_rad_s": w} for v, z, w in sorted(b.history)]
            if filtered:
                for h in history:
                    run = used[(mode, h["speed_mps"])]
                    f = run["modes"][mode].get("filtered", {})
                    h.update(zeta_ci=f.get("zeta_ci"), record_s=run.get("record_s"))
            entry.update(critical_speed_mps=b.critical_speed_mps, frequency_rad_s=b.frequency_rad_s,
                         bracket_mps=list(b.bracket), history=history)
            searched[mode] = b
            entry["simulations"] = b.simulations
        except NoBoundary as exc:
            entry.update(critical_speed_mps=None, frequency_rad_s=None, note=str(exc))
        modes.append(entry)
    found = [m for m in modes if m["critical_speed_mps"] is not None]
    if not found:
        raise UserError("no whirl mode has a stability boundary in the trim range: "
                        + "; ".join(f"{m['symmetry']}: {m['note']}" for m in modes))
    crit = min(found, key=lambda m: m["critical_speed_mps"])
    # every run below the aircraft's boundary must be stable in every mode; a run that is not means a
    # mode's search missed its crossing (the reported boundary would be too high): say so
    warnings = []
    for (v, exc), s in sorted(cache.items(), key=lambda kv: kv[0][0]):
        if v < crit["critical_speed_mps"] - tol:
            for mode in MODES:
                z = effective_zeta(s, mode, identification=identification)
                if s["modes"][mode].get("excited") and z < 0:
                    warnings.append(f"the {mode} mode is unstable (zeta {z:.4f}) at {v:g} m/s, below the "
                                    f"boundary found ({crit['critical_speed_mps']:.3f} m/s)")
    simulations, dt_estimate, at_critical = n_runs[0], {}, None
    if dt_levels:
        from .convergence import estimate
        runs = []

        def zeta_at(c, v, mode):
            runs.append(v)
            return effective_zeta(run_summary(c, v, gains, hint, until_decided=(mode,) if filtered else ()), mode,
                                  identification=identification)
        dt_estimate = estimate(cfg, modes, crit["symmetry"], zeta_at, dt_levels)
        simulations += len(runs)
    if report_run:
        at = run_summary(cfg, crit["critical_speed_mps"], gains, hint)
        simulations += 1
        at_critical = CriticalRun(at["peak_actuator_rate_deg_s"], at["peak_command_rate_deg_s"],
                                  at["rate_saturated_s"], {"aileron": at["peak_aileron_deg"],
                                                           "rudder": at["peak_rudder_deg"]}, at["settling_time_s"])
    return CoupledBoundary(control=cfg.options.control, critical_speed_mps=crit["critical_speed_mps"],
                           critical_mode=crit["symmetry"], frequency_rad_s=crit["frequency_rad_s"],
                           bracket_mps=crit["bracket_mps"], modes=modes, simulations=simulations,
                           isolated_critical_speed_mps=iso_speed, history=crit["history"], warnings=warnings,
                           dt_estimated=bool(dt_levels), **dt_estimate, at_critical=at_critical,
                           identification=identification,
                           records_s=sorted({s["record_s"] for s in cache.values()}) if filtered else None)


def require_whirl(cfg: Config):
    """The isolated onset of ``cfg``'s nacelle; :class:`UserError` when it is a static divergence
    (the boundary search follows the damping of a whirl mode: there is none to follow)."""
    iso = onset(cfg.nacelle)
    if iso.mode == DIVERGENCE:
        raise UserError(f"the isolated nacelle diverges statically at {iso.critical_speed_mps:.2f} m/s, with no "
                        f"whirl flutter below it: the coupled boundary search has no whirl mode to follow")
    return iso


def effective_zeta(summary: dict, mode: str | None = None, allowance_s: float = SATURATION_ALLOWANCE_S,
                   identification: str = "coordinates") -> float:
    """A whirl mode's damping (default: the least damped mode's), counted negative once the
    controller saturates its actuators.

    A loop whose surfaces move at the rate limit for longer than
    ``allowance_s`` after the doublet (``rate_saturated_s`` of the summary)
    is in a rate-limited limit cycle, whose identified damping is about zero
    whatever the linear damping; such a run is past the usable boundary (of
    every mode: the surfaces serve them all). Its damping is taken as
    ``min(zeta, -saturated time / allowance)``, so the boundary search finds
    the speed where the loop first saturates when that comes before the
    linear zero crossing. A run that diverged in this mode (its dominant
    mode) or saturated, and whose damping could not be identified, counts as
    unstable; one that diverged in another mode gives NaN (unknown). With ``identification``
    "modal-filter" a mode's damping is the modal filter's where it identified one.
    """
    if mode is None:
        z, dominant = summary["zeta"], True
    else:
        m = summary["modes"][mode]
        z, dominant = m["zeta"], m.get("dominant", False)
        f = m.get("filtered", {})
        if identification == "modal-filter" and f.get("ok"):
            z = f["zeta"]
    sat = max(summary.get("rate_saturated_s", {}).values(), default=0.0)
    over = sat / allowance_s if sat > allowance_s else 0.0
    if math.isnan(z) and ((summary.get("diverged") and dominant) or over > 0):
        return -max(over, 1.0)       # grew to the amplitude bound, or saturated: unstable
    return min(z, -over) if over > 0 else z


def increase_percent(open_loop: float, closed_loop: float) -> float:
    return 100.0 * (closed_loop / open_loop - 1.0) if open_loop and math.isfinite(closed_loop) else math.nan

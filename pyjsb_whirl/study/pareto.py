"""The authority trade-off: small-signal boundary against the largest survivable disturbance (issue 18).

A per-side gain matrix K (16 gains on aileron + rudder, ``k.*``) bought with
authority a high small-signal boundary (49.08 m/s JSBSim, 48.83 linear,
against 38.15 open loop) that the 460 deg/s rate limit takes away in moderate
turbulence (qualified 40.14 m/s): the more authority, the more surface rate
the turbulence asks for. This module measures that trade-off along one named
family of controllers:

**Uniform authority** (:data:`FAMILY`): every gain of the per-side matrix in
force times one factor ``a`` (:func:`scaled_gains`): ``a K``. ``a = 1`` is the
matrix in force (the shipped gains unless the user gave ``k.*``), ``a = 0``
the open loop (no command at all, its eigenvalues exactly the plant's and the
controller's own filter poles). It is the simplest family of decreasing
authority: one number, no new design, the loop's shape kept (the ratios of the
16 gains, hence which mode each surface acts on and the phase of every loop
gain), and the command's amplitude, hence its rate, scales exactly by ``a``
while the loop stays below the rate limit; it is also the root locus of the
whole matrix (:func:`pyjsb_whirl.linear.analysis.root_locus` uses the same scaling).
Its small-signal boundary rises with ``a`` from the open loop's; its demand
on the rate limit in turbulence rises too.

For each ``a`` (:func:`authority_point`):

* the **small-signal boundary**, linear model (:func:`small_signal_boundary`):
  the lowest speed at which any mode but the pilot's is unstable: the whirl's
  (:func:`pyjsb_whirl.linear.analysis.aircraft_critical_speed`) or a rigid-body
  mode's found below it (:func:`pyjsb_whirl.linear.analysis.analyse`,
  ``other_instabilities`` not left to the pilot);
* the **qualified critical speed** in JSBSim for a disturbance spec
  (:func:`pyjsb_whirl.study.qualify.qualified_speed`, the downward scan started
  at that small-signal boundary), with the case and the reason that set it, and
  the failed case's share of time on the rate limit;
* the linear model's RMS surface rates in that spec's turbulence at
  :data:`RMS_SPEED_MPS` (:func:`pyjsb_whirl.linear.gust_linear.response_rms`, one
  Lyapunov solve), the cheap measure of how much rate the authority asks for.

The open loop is the reference point, and the targets of issue 18 are drawn
from it: small-signal >= :data:`SMALL_SIGNAL_TARGET` x its boundary, qualified
>= :data:`QUALIFIED_TARGET` x its qualified speed. Optionally
(``survival_speeds``) every ``a`` is checked against the spec at the same
fixed speeds (:func:`pyjsb_whirl.study.qualify.speed_verdict`): a survival map
that says which authority survives where, the question a gain schedule asks.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

from ..core.errors import UserError
from ..core.options import DISTURBANCE_OPTIONS
from ..jsb import fcs
from ..jsb.config import Config
from ..linear import analysis, assembly, controllers, structures
from ..linear.structures import per_side
from . import qualify, settings

#: the family of controllers of this study, by name (module docstring)
FAMILY = "uniform authority: every per-side gain k.* of the matrix in force times a"
#: issue 18's targets, as factors of the open loop's small-signal boundary and of its qualified speed
SMALL_SIGNAL_TARGET = 1.25
QUALIFIED_TARGET = 1.20
#: where the linear RMS surface rates are reported, m/s: where the shipped loop fails in moderate turbulence
RMS_SPEED_MPS = 40.0


def check_scales(scales) -> list[float]:
    """Authority factors: finite and > 0, deduplicated, largest first; else :class:`UserError`."""
    out = []
    for a in scales:
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not math.isfinite(a) or a <= 0:
            raise UserError(f"an authority factor must be a finite number > 0 (0 is the open loop, always "
                            f"drawn), got {a!r}")
        out.append(float(a))
    if not out:
        raise UserError("no authority factor given; e.g. --scales 1,0.7,0.5")
    return sorted(set(out), reverse=True)


def parse_scales(text: str) -> list[float]:
    """``--scales 1,0.7,0.5``: a comma list of authority factors (:func:`check_scales`)."""
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UserError(f"--scales must be a comma list of numbers > 0, got {text!r}") from None
    try:
        return check_scales(values)
    except UserError as exc:
        raise UserError(f"--scales {text}: {exc}") from None


def gains_in_force(cfg: Config) -> dict:
    """The per-side gains of ``cfg``'s controller, by name (``k.*`` of the surfaces it drives)."""
    base = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    return {n: float(base.get(n, 0.0)) for n in controllers.gain_names_in_force(base)}


def scaled_gains(cfg: Config, a: float) -> dict:
    """Every per-side gain in force times ``a`` (:data:`FAMILY`)."""
    return {n: a * v for n, v in gains_in_force(cfg).items()}


def scaled_config(cfg: Config, a: float) -> Config:
    """``cfg`` with its per-side gains times ``a``: the controller of authority ``a``."""
    return replace(cfg, gains={**cfg.gains, **scaled_gains(cfg, a)})


def check_config(cfg: Config) -> None:
    """Refuse what the study sets itself: the loop (each point closes it, the open loop is the reference),
    a structure other than the per-side matrix, and the disturbances (the spec's)."""
    settings.refuse(cfg.given, ["control"], "pareto", "every point closes the loop; the open loop is drawn beside")
    in_force = structures.in_force({**fcs.declared_defaults(cfg.root), **cfg.gains})
    if in_force is not per_side.STRUCTURE:
        raise UserError(f"pareto scales the per-side gain matrix; --set structure={in_force.name} is not used by it")
    settings.refuse(cfg.given, DISTURBANCE_OPTIONS, "pareto", "the disturbance spec (--qualify) sets the "
                    "disturbances, flown by its test pilot")


def small_signal_boundary(cfg: Config, tol: float = 0.01) -> dict:
    """The linear model's small-signal boundary: the lowest speed at which a mode other than the pilot's
    (phugoid, spiral, heading) is unstable.

    The whirl's boundary by :func:`pyjsb_whirl.linear.analysis.aircraft_critical_speed`; below it the
    modes tracked over a 2 m/s grid from the bottom of the trim range (:func:`pyjsb_whirl.linear.analysis.analyse`)
    for a rigid-body mode that goes unstable first. Returns ``critical_speed_mps``, ``critical_mode``,
    ``whirl_critical_speed_mps``, ``other_instabilities`` and the whirl search's ``status``.
    """
    from ..jsb.simulation import TRIM_SPEED_RANGE_MPS
    lo, hi = TRIM_SPEED_RANGE_MPS
    w = analysis.aircraft_critical_speed(cfg, tol=tol)
    vw = w["critical_speed_mps"]
    top = vw if vw is not None else (lo if w["status"].startswith("unstable") else hi)
    others = []
    if top > lo:
        grid = sorted({*[lo + 2.0 * k for k in range(int((top - lo) / 2.0) + 1)], min(hi, top + 2.0)})
        doc = analysis.analyse(cfg, grid, refine=False, workers=1)
        others = [o for o in doc.other_instabilities if not o["left_to_pilot"]
                  and o["critical_speed_mps"] is not None and o["critical_speed_mps"] < top]
    first = min(others, key=lambda o: o["critical_speed_mps"], default=None)
    v, mode = (first["critical_speed_mps"], first["name"]) if first else (vw, w["critical_mode"])
    return {"critical_speed_mps": v, "critical_mode": mode, "whirl_critical_speed_mps": vw,
            "whirl_critical_mode": w["critical_mode"], "other_instabilities": others, "status": w["status"]}


def turbulence_rates(cfg: Config, level: str = "moderate", speed: float = RMS_SPEED_MPS) -> dict | None:
    """RMS surface rates (deg/s) of ``cfg``'s closed loop in ``level`` turbulence at ``speed``, linear model
    (:func:`pyjsb_whirl.linear.gust_linear.response_rms`); None where the loop is unstable there."""
    from ..linear.gust_linear import Turbulence, response_rms
    model = assembly.linearize(cfg, speed)
    ctrl = controllers.controller(model.sites, {**fcs.declared_defaults(cfg.root), **cfg.gains}, cfg.options.dt,
                                  model.speed_mps)
    rms = response_rms(controllers.closed_loop(model, ctrl), speed,
                       Turbulence.of(level, qualify.TEST_ALTITUDE_M))
    if rms is None:
        return None
    return {o[:-len("_rad")]: math.degrees(rms[f"{o}_rate"]) for o in ctrl.outputs}


def _qualification(cfg: Config, spec: str, upper: float | None, workers: int) -> dict:
    """:func:`pyjsb_whirl.study.qualify.qualified_speed` from ``upper``, with the failed case's record."""
    q = qualify.qualified_speed(cfg, spec, upper=upper, workers=workers)
    verdicts = q.pop("_verdicts")
    failed = next((v for v in verdicts if q["failed_speed_mps"] is not None
                   and round(v["speed_mps"], 6) == round(q["failed_speed_mps"], 6)), None)
    case = next((c for c in failed["cases"] if c["case"] == failed["failed_case"]), None) if failed else None
    if case is not None:
        q["failed_case_record"] = {k: case.get(k) for k in ("peak_angle_deg", "rate_limited_fraction",
                                                              "duration_s", "why")}
    q["_verdicts"] = verdicts
    return q


def authority_point(cfg: Config, a: float, spec: str | None = None, workers: int = 1) -> dict:
    """One point of the front (module docstring): authority ``a`` (0: the open loop)."""
    t0 = time.monotonic()
    c = scaled_config(cfg, a) if a > 0 else replace(cfg, options=cfg.options.replace(control="off"))
    ss = small_signal_boundary(c)
    level = spec if spec in ("light", "moderate", "severe") else "moderate"
    point = {"authority": a, "small_signal_mps": ss["critical_speed_mps"], "small_signal_mode": ss["critical_mode"],
             "small_signal": ss,
             "linear_rms_rate_deg_s": turbulence_rates(c, level) if a > 0 else None,
             "rms_speed_mps": RMS_SPEED_MPS, "rms_turbulence": level}
    if spec is not None:
        q = _qualification(c, spec, ss["critical_speed_mps"], workers)
        point["_verdicts"] = q.pop("_verdicts")
        point.update(qualified_mps=q["qualified_critical_speed_mps"], failed_speed_mps=q["failed_speed_mps"],
                     set_by=q["set_by"], why=q["why"], qualification=q)
    point["wall_s"] = time.monotonic() - t0
    return point


def survival_map(cfg: Config, points: list[dict], speeds, spec: str, workers: int = 1) -> list[dict]:
    """Each point's verdict on ``spec`` at every one of ``speeds`` (the qualification's own verdict where it
    checked that speed)."""
    from ..core.processes import task_pool
    cases = qualify.spec_cases(spec)
    rows = []
    with task_pool(workers) as pool:
        for p in points:
            a = p["authority"]
            c = scaled_config(cfg, a) if a > 0 else replace(cfg, options=cfg.options.replace(control="off"))
            known = {round(v["speed_mps"], 6): v for v in p.get("_verdicts", [])}
            for v in speeds:
                r = known.get(round(v, 6)) or qualify.speed_verdict(c, float(v), cases, pool)
                rows.append({"authority": a, "speed_mps": float(v), "survived": r["survived"],
                             "failed_case": r["failed_case"], "why": r["why"]})
    return rows


def front(cfg: Config, scales, spec: str | None = "moderate", workers: int = 1, survival_speeds=(),
          progress=None) -> dict:
    """The front of :data:`FAMILY` at each authority of ``scales`` and the open loop (module docstring).

    ``spec``: the disturbance spec of the qualification (None: the small-signal side alone).
    ``survival_speeds``: speeds at which every point is checked against ``spec`` as well.
    ``progress``: called with each point as it is finished (the largest authority first, the open loop
    last), so that a long measurement tells what it has.
    """
    scales = check_scales(scales)
    if spec is not None:
        qualify.spec_cases(spec)
    if survival_speeds and spec is None:
        raise UserError("a survival map needs a disturbance spec (--qualify)")
    points = []
    for a in [*scales, 0.0]:
        points.append(authority_point(cfg, a, spec, workers))
        if progress is not None:
            progress(points[-1])
    open_loop = points.pop()
    survival = survival_map(cfg, [*points, open_loop], list(survival_speeds), spec, workers) \
        if survival_speeds else []
    v_ss, v_q = open_loop["small_signal_mps"], open_loop.get("qualified_mps")
    targets = {"small_signal_mps": SMALL_SIGNAL_TARGET * v_ss if v_ss else None,
               "qualified_mps": QUALIFIED_TARGET * v_q if v_q else None,
               "small_signal_factor": SMALL_SIGNAL_TARGET, "qualified_factor": QUALIFIED_TARGET}
    for p in [*points, open_loop]:
        p.pop("_verdicts", None)
        p["meets"] = {k: (p.get(k) is not None and targets[k] is not None and p[k] >= targets[k])
                      for k in ("small_signal_mps", "qualified_mps")}
    return {"family": FAMILY, "spec": spec, "gains": gains_in_force(cfg), "gain_set": cfg.gain_set,
            "targets": targets, "open_loop": open_loop, "points": points,
            "survival_speeds_mps": [float(v) for v in survival_speeds], "survival": survival}


def pareto_figure(doc: dict, path):
    """The front: small-signal boundary across, qualified speed up, each point labelled with its authority;
    the open loop as the reference point, the targets as lines (their corner shaded). With a survival map,
    a second panel: authority against speed, survived or failed (without one, every speed the qualifications
    checked)."""
    from .plots import _new_figure, _save
    maps = doc.get("survival") or [{"authority": p["authority"], "speed_mps": v["speed_mps"], "survived": v["survived"]}
                                   for p in [*doc["points"], doc["open_loop"]]
                                   for v in (p.get("qualification") or {}).get("speeds", [])]
    fig = _new_figure(12.0 if maps else 7.5, 6.0)
    axes = fig.subplots(1, 2 if maps else 1, squeeze=False)[0]
    ax = axes[0]
    pts = [p for p in doc["points"] if p.get("qualified_mps") is not None and p["small_signal_mps"] is not None]
    xs, ys = [p["small_signal_mps"] for p in pts], [p["qualified_mps"] for p in pts]
    ax.plot(xs, ys, "o-", color="tab:blue", label=f"authority a x K ({doc['gain_set'] or 'gains in force'})")
    for p in pts:
        ax.annotate(f"a = {p['authority']:g}", (p["small_signal_mps"], p["qualified_mps"]), fontsize=8,
                    xytext=(5, 5), textcoords="offset points")
    o = doc["open_loop"]
    if o.get("qualified_mps") is not None:
        ax.plot([o["small_signal_mps"]], [o["qualified_mps"]], "s", color="tab:red", ms=8, label="open loop (a = 0)")
    t = doc["targets"]
    if t["small_signal_mps"] is not None:
        ax.axvline(t["small_signal_mps"], color="0.3", ls="--", lw=1.1,
                   label=f"small-signal target {t['small_signal_factor']:g} x open loop = {t['small_signal_mps']:.2f} m/s")
    if t["qualified_mps"] is not None:
        ax.axhline(t["qualified_mps"], color="0.3", ls=":", lw=1.3,
                   label=f"qualified target {t['qualified_factor']:g} x open loop = {t['qualified_mps']:.2f} m/s")
    ax.set_xlabel("small-signal boundary (linear model), m/s")
    ax.set_ylabel(f"qualified critical speed ({doc['spec']} spec, JSBSim), m/s")
    xlo, xhi = ax.get_xlim()
    ylo, yhi = ax.get_ylim()
    xhi = max([xhi, *[x + 1.2 for x in xs]])          # room for the labels of the rightmost points
    if t["small_signal_mps"] is not None and t["qualified_mps"] is not None:
        xhi, yhi = max(xhi, t["small_signal_mps"] + 1.0), max(yhi, t["qualified_mps"] + 1.0)
        ax.fill_between([t["small_signal_mps"], xhi], t["qualified_mps"], yhi, color="tab:green", alpha=0.12,
                        label="both targets met")
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Authority trade-off: the per-side matrix K times a", fontsize=10)
    if maps:
        ax2 = axes[1]
        ok = [(r["speed_mps"], r["authority"]) for r in maps if r["survived"]]
        bad = [(r["speed_mps"], r["authority"]) for r in maps if not r["survived"]]
        if ok:
            ax2.plot(*zip(*ok), "o", color="tab:green", ms=8, label="every case of the spec survived")
        if bad:
            ax2.plot(*zip(*bad), "x", color="tab:red", ms=9, label="failed (a case of the spec)")
        ax2.set_xlabel("true airspeed, m/s")
        ax2.set_ylabel("authority a (0: open loop)")
        ax2.set_title(f"Every speed checked ({doc['spec']} spec)" if not doc.get("survival") else
                      f"Survival at fixed speeds ({doc['spec']} spec)", fontsize=10)
        ax2.grid(True, alpha=0.4)
        ax2.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    _save(fig, path)
    return fig

"""``flutter``: the critical whirl-flutter speed, of the isolated nacelle (eigenvalues) or the coupled
aircraft (JSBSim runs), and ``--match-speed``."""
from __future__ import annotations

import math
from dataclasses import replace

from ..core.errors import UserError
from ..study import settings as honoured
from .settings import for_coupled
from .common import TOL_DEFAULT, config, print_json


def cmd_flutter(args) -> int:
    from ..core import flutter
    from ..core.onset import DIVERGENCE, onset
    from ..core.processes import check_workers

    if args.model not in ("isolated", "coupled"):
        raise UserError(f"unknown model '{args.model}'; valid models: isolated, coupled")
    # isolated: every controller setting is refused below, whatever the structure
    cfg = config(args, control=args.control, controller="in force" if args.model == "coupled" else "any")
    if args.model == "coupled":
        for_coupled(args.match_speed)
        honoured.for_control_off(cfg)
        check_workers(args.workers, "--workers")
    else:
        honoured.for_isolated(cfg, args.control, args.tol)
        for flag, value, unset in (("--qualify", args.qualify, None), ("--workers", args.workers, 1),
                                   ("--dask", args.dask, None)):
            if value != unset:
                raise UserError(f"{flag} is not used by flutter --model isolated: it qualifies the coupled "
                                f"aircraft with JSBSim runs; use --model coupled")
        if args.dt_levels is not None:
            raise UserError("--dt-levels is not used by flutter --model isolated: it halves the coupled "
                            "runs' step (the isolated model is eigenvalues, no step); use --model coupled")
        if args.identification is not None:
            raise UserError("--identification is not used by flutter --model isolated: it identifies the "
                            "coupled runs' damping (the isolated model is eigenvalues); use --model coupled")
    iso = onset(cfg.nacelle)                     # whirl flutter, or static divergence
    if args.model == "coupled":
        return _flutter_coupled(args, cfg)
    if args.match_speed is not None:
        return _match_speed(cfg.nacelle, iso, args.match_speed, args.json)
    res = iso
    if args.json:
        print_json({
            "model": "isolated",
            "critical_speed_mps": round(res.critical_speed_mps, 6),
            "frequency_rad_s": round(res.frequency_rad_s, 6),
            "frequency_hz": round(res.frequency_rad_s / (2 * math.pi), 6),
            "mode": res.mode,
            "kind": "divergence" if res.mode == DIVERGENCE else "flutter",
            "params": cfg.nacelle.as_dict(),
        })
        return 0
    p = cfg.nacelle
    print(f"isolated nacelle (aircraft held fixed): whirl flutter at "
          f"{res.critical_speed_mps:.4f} m/s, {res.frequency_rad_s:.3f} rad/s, {res.mode} whirl"
          if res.mode != DIVERGENCE else _divergence_line(res))
    print(f"{'V m/s':>8} {'backward zeta':>14} {'w rad/s':>9} {'forward zeta':>13} {'w rad/s':>9}")
    vc = res.critical_speed_mps
    for v in sorted({0.0, 0.25 * vc, 0.5 * vc, 0.75 * vc, vc, 1.25 * vc}):
        ms = {m.direction: m for m in flutter.modes(p, v)}
        b, f = ms.get("backward"), ms.get("forward")
        cells = [f"{m.damping_ratio:14.4f} {m.frequency_rad_s:9.2f}" if m else f"{'-':>14} {'-':>9}" for m in (b, f)]
        print(f"{v:8.2f} {cells[0]} {cells[1]}")
    return 0


def _divergence_line(res) -> str:
    return (f"isolated nacelle (aircraft held fixed): static divergence at {res.critical_speed_mps:.4f} m/s "
            f"(a real eigenvalue crosses zero; no whirl flutter below it)")


def _match_speed(p, iso, target: float, as_json: bool) -> int:
    """Which single parameter change would move the isolated flutter speed to ``target``."""
    from ..core.flutter import single_changes

    if not (math.isfinite(target) and target > 0):
        raise UserError(f"--match-speed must be a positive speed in m/s, got {target}")
    rows = single_changes(p, target)
    if as_json:
        print_json({"model": "isolated", "critical_speed_mps": iso.critical_speed_mps,
                     "target_speed_mps": target, "single_changes": rows})
        return 0
    print(f"isolated flutter at {iso.critical_speed_mps:.3f} m/s; to move it to {target:g} m/s, change ONE of:")
    print(f"{'parameter':>18} {'now':>11} {'needed':>11} {'factor':>8}")
    for r in rows:
        need = "no value" if math.isnan(r["value_for_target"]) else f"{r['value_for_target']:11.4g}"
        print(f"{r['parameter']:>18} {r['value']:11.4g} {need:>11} {r['factor']:8.3f}")
    return 0


def _flutter_coupled(args, cfg) -> int:
    from ..ident.boundary import check_tol
    from ..study.experiment import coupled_boundary

    from ..study.convergence import DEFAULT_LEVELS, check_levels
    tol = check_tol(TOL_DEFAULT if args.tol is None else args.tol, "--tol")
    levels = check_levels(DEFAULT_LEVELS if args.dt_levels is None else args.dt_levels)
    if args.qualify is not None:
        from ..study.qualify import spec_cases
        spec_cases(args.qualify)                        # a bad spec before any run (and any linearisation)
    predictions = {}                                    # --guess isolated: every bracket from the isolated speed
    if args.guess == "linear":
        from ..linear.analysis import predictions_for
        predictions = predictions_for(cfg)
    b = coupled_boundary(cfg, tol=tol, predictions=predictions, dt_levels=levels,
                         identification=args.identification or "coordinates")
    if cfg.options.control == "on" and cfg.gain_set:
        b = replace(b, gain_set=cfg.gain_set)           # jsb.gain_sets: the per-side gains of this configuration
    if args.qualify is not None:
        from ..study.qualify import qualified_speed
        b = b.qualified(qualified_speed(cfg, args.qualify, upper=b.critical_speed_mps, workers=args.workers,
                                        dask_address=args.dask))
    doc = b.to_dict()
    if args.json:
        print_json(doc)
        return 0
    if args.qualify is not None:
        q = doc["qualification"]
        v = q["qualified_critical_speed_mps"]
        print(f"qualified critical speed ({q['spec']} spec: {len(q['cases'])} disturbances, {q['runs']} runs): "
              + (f"{v:.2f} m/s" if v is not None else "none: fails at the bottom of the trim range")
              + (f"; set by the {q['set_by']} at {q['failed_speed_mps']:.2f} m/s ({q['why']})" if q["set_by"] else ""))
    print(f"coupled aircraft, control {cfg.options.control}: whirl flutter at {doc['critical_speed_mps']:.3f} m/s "
          f"in the {doc['critical_mode']} mode, {doc['frequency_rad_s']:.2f} rad/s ({doc['simulations']} "
          f"simulations; isolated nacelle {doc['isolated_critical_speed_mps']:.3f} m/s)")
    if levels:
        crit = next(m for m in doc["modes"] if m["symmetry"] == doc["critical_mode"])
        e = doc.get("dt_error_estimate_pct")
        print(f"  discretisation error of dt = {cfg.options.dt:g} s: " +
              (f"{e:.3f} %, dt -> 0 limit {doc['critical_speed_extrapolated_mps']:.3f} m/s" if e is not None
               else f"not estimated ({crit.get('dt_note', '')})"))
    for w in doc.get("warnings", []):
        print(f"  WARNING: {w}")
    for m in doc["modes"]:
        v = "stable or not found in range (" + m.get("note", "") + ")" if m["critical_speed_mps"] is None else \
            f"{m['critical_speed_mps']:.3f} m/s, {m['frequency_rad_s']:.2f} rad/s"
        print(f"  {m['name']:24s} {v}")
    r, c = doc["peak_actuator_rate_deg_s"], doc["peak_command_rate_deg_s"]
    print(f"at that speed: peak actuator rate aileron {r['aileron']:.1f}, rudder {r['rudder']:.1f} deg/s "
          f"(commanded {c['aileron']:.1f}, {c['rudder']:.1f})")
    print(f"{doc['critical_mode']} mode's search:")
    print(f"{'V m/s':>8} {'zeta':>9} {'w rad/s':>9}")
    for h in doc["history"]:
        print(f"{h['speed_mps']:8.3f} {h['zeta']:9.4f} {h['frequency_rad_s']:9.2f}")
    return 0

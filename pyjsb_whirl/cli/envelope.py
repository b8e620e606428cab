"""``envelope`` and ``limit-cycles``: what the closed loop survives beyond the small signal."""
from __future__ import annotations

from ..core.errors import UserError
from ..study import settings as honoured
from .common import config, number_list, plot_folder, print_json


def cmd_envelope(args) -> int:
    from ..study import envelope as env
    from ..study.config import build_config
    from ..core.processes import check_workers
    from ..study.sweep import parse_speeds

    speeds = parse_speeds(args.speeds)
    check_workers(args.workers, "--workers")
    if args.controllers is None:
        configs = {f"control {args.control or 'off'}": config(args, control=args.control)}
    else:
        if args.control is not None:
            raise UserError("--control is not used with --controllers: each controller of the list sets it")
        if any(item.split("=", 1)[0].strip() == "structure" for item in args.set or []):
            raise UserError("--set structure is not used with --controllers: each controller of the list sets it")
        names = [c.strip() for c in args.controllers.split(",") if c.strip()]
        choices = env.controllers()
        bad = [c for c in names if c not in choices] or ([] if names else [args.controllers])
        if bad:
            raise UserError(f"unknown controller '{bad[0]}' in --controllers; valid: {', '.join(choices)}")
        configs = {}
        for c in dict.fromkeys(names):
            control, extra = choices[c]
            configs[c] = build_config(args.params, (args.set or []) + extra, root=args.root, control=control,
                                      controller="any" if control == "off" else "in force")
    fam = env.family(args.disturbance)
    if all(cfg.options.control == "off" for cfg in configs.values()):
        honoured.for_control_off(next(iter(configs.values())))
    for cfg in configs.values():
        env.family_overrides(cfg, args.disturbance)        # every refusal before any run
    name = f"envelope_{args.disturbance}.png"
    target = plot_folder(args.plot, [name]) / name if args.plot else None
    docs = {label: env.envelope_for(cfg, speeds, args.disturbance, args.workers, args.dask)
            for label, cfg in configs.items()}
    if target is not None:
        from ..study import plots
        plots.envelope_figure(docs, target)
    if args.json:
        print_json(next(iter(docs.values())) if args.controllers is None else {"envelopes": docs})
        return 0
    for label, doc in docs.items():
        small = doc["small_signal_boundary_mps"]
        print(f"envelope, {args.disturbance} ({fam.option}, {fam.unit}), {label}"
              + (f"; small-signal boundary (linear model) {small:.2f} m/s" if small else ""))
        print(f"{'V m/s':>8} {'survived':>10} {'failed':>10} {'runs':>5}  limit cycles / why the failed run failed")
        for r in doc["speeds"]:
            ok = "-" if r["largest_survived"] is None else f"{r['largest_survived']:.4g}"
            bad = "-" if r["smallest_failed"] is None else f"{r['smallest_failed']:.4g}"
            lco = ", ".join(f"{c['lco_amplitude_deg']:.3f} deg at {c['amplitude']:.3g}" for c in r["limit_cycles"])
            print(f"{r['speed_mps']:8.2f} {ok:>10} {bad:>10} {r['runs']:5d}  {lco or r['failed_why']}")
    if target is not None:
        print(f"figure: {target}")
    return 0


def cmd_limit_cycles(args) -> int:
    from ..study.envelope import limit_cycles
    from ..core.processes import check_workers
    from ..study.sweep import parse_speeds

    speeds = parse_speeds(args.speeds)
    check_workers(args.workers, "--workers")
    backlash = number_list(args.backlash, "--backlash")
    rates = number_list(args.rate_limit, "--rate-limit")
    if 0.0 in rates:
        raise UserError("--rate-limit must be positive rates, deg/s")
    cfg = config(args, control="on")
    for name in ("actuator.backlash_deg", "actuator.rate_limit_deg_s", "rate-limit-deg_s", "aileron.backlash-deg",
                 "rudder.backlash-deg", "pilot"):
        if name in cfg.given:
            raise UserError(f"--set {name} is not used by limit-cycles: --backlash and --rate-limit give the grid, "
                            f"and the test pilot flies every run")
    target = plot_folder(args.plot, ["limit_cycles.png"]) / "limit_cycles.png" if args.plot else None
    doc = limit_cycles(cfg, speeds, backlash, rates, workers=args.workers, dask_address=args.dask)
    if target is not None:
        from ..study import plots
        plots.limit_cycle_figure(doc, target)
    if args.json:
        print_json(doc)
        return 0
    for c in doc["curves"]:
        print(f"backlash {c['backlash_deg']:g} deg, rate limit {c['rate_limit_deg_s']:g} deg/s")
        print(f"{'V m/s':>8} {'outcome':>12} {'amplitude deg':>14} {'w rad/s':>8} {'growth 1/s':>11}")
        for r in c["speeds"]:
            name = r["outcome"] + ("" if r["decided"] else "?")
            print(f"{r['speed_mps']:8.2f} {name:>12} {r['amplitude_deg']:14.5f} {r['frequency_rad_s']:8.2f} "
                  f"{r['growth_rate_1_s']:11.4f}")
    if target is not None:
        print(f"figure: {target}")
    return 0


def cmd_pareto(args) -> int:
    import sys

    from ..study import pareto
    from ..core.processes import check_workers
    from ..study.sweep import parse_speeds

    scales = pareto.parse_scales(args.scales)
    check_workers(args.workers, "--workers")
    if args.qualify is not None:
        from ..study.qualify import spec_cases
        spec_cases(args.qualify)
    survival = parse_speeds(args.survival) if args.survival else []
    if (survival or args.plot) and args.qualify is None:
        raise UserError(f"{'--survival' if survival else '--plot'} needs the qualification: add --qualify SPEC "
                        f"(e.g. moderate)")
    cfg = config(args, control="on", controller="per-side")
    pareto.check_config(cfg)
    name = "pareto_authority.png"
    target = plot_folder(args.plot, [name]) / name if args.plot else None

    def progress(p):
        q = p.get("qualified_mps")
        print(f"  a = {p['authority']:g}: small-signal {p['small_signal_mps']:.2f} m/s"
              + ("" if args.qualify is None else ", qualified " + ("none" if q is None else f"{q:.2f} m/s")
                 + (f" ({p['set_by']} at {p['failed_speed_mps']:.2f}: {p['why']})" if p.get("set_by") else ""))
              + f", {p['wall_s']:.0f} s", file=sys.stderr, flush=True)

    doc = pareto.front(cfg, scales, args.qualify, workers=args.workers, survival_speeds=survival, progress=progress)
    if target is not None:
        pareto.pareto_figure(doc, target)
    if args.json:
        print_json(doc)
        return 0
    t = doc["targets"]
    print(f"authority front ({doc['family']}; spec {doc['spec'] or 'none'})")
    print(f"targets: small-signal >= {t['small_signal_mps']:.2f} m/s"
          + (f", qualified >= {t['qualified_mps']:.2f} m/s" if t["qualified_mps"] else ""))
    print(f"{'a':>6} {'small-signal':>12} {'mode':>14} {'qualified':>10}  set by")
    for p in [*doc["points"], doc["open_loop"]]:
        q = p.get("qualified_mps")
        qs = "-" if q is None else f"{q:10.2f}"
        by = f"{p['set_by']} at {p['failed_speed_mps']:.2f} m/s: {p['why']}" if p.get("set_by") else ""
        print(f"{p['authority']:6g} {p['small_signal_mps']:12.2f} {p['small_signal_mode'] or '-':>14} {qs:>10}  {by}")
    for r in doc["survival"]:
        print(f"  a = {r['authority']:g} at {r['speed_mps']:.2f} m/s: "
              + ("survived" if r["survived"] else f"failed ({r['failed_case']}: {r['why']})"))
    if target is not None:
        print(f"figure: {target}")
    return 0

"""``linear`` and ``airframe``: the linear model of the whole aircraft, the bare airframe's modes."""
from __future__ import annotations

from ..core.errors import UserError
from ..study import settings as honoured
from .settings import for_airframe
from .common import config, plot_folder, print_json


def cmd_linear(args) -> int:
    from ..linear import analysis
    from ..study import linear_figures
    from ..study.sweep import parse_speeds

    cfg = config(args, control=args.control)
    speeds = parse_speeds(args.speeds)
    if len(speeds) < 2:
        raise UserError("--speeds needs at least two speeds to follow the modes")
    honoured.for_linear(cfg, plot=bool(args.plot))
    if args.export:
        from ..linear.linear_export import check_export, write_export
        check_export(args.export, [args.params])         # before any linearisation
    if args.plot:
        folder = plot_folder(args.plot, linear_figures.FILES)       # every target before any figure, or any analysis
    doc = analysis.analyse(cfg, speeds, airframe=args.airframe)
    out = doc.to_dict()
    if args.export:
        write_export(args.export, doc.grid_speeds, analysis.analysed_systems(cfg, doc),
                     cfg.options.control, [args.params])
        out["export"] = str(args.export)
    if args.plot:
        out.update(linear_figures.write(cfg, doc, speeds, folder, lambda: config(args, control="off"),
                                        airframe=args.airframe, frequency_axis=args.frequency_axis))
    if args.json:
        print_json(out)
        return 0
    print(f"linear model, control {cfg.options.control}, {len(speeds)} speeds {speeds[0]:g}-{speeds[-1]:g} m/s: "
          + _critical_line(out))
    for mo in out["modes"]:
        if mo["name"].startswith("whirl") or mo["critical_speed_mps"] is not None:
            crit = "stable over the range" if mo["critical_speed_mps"] is None else \
                f"critical {mo['critical_speed_mps']:.3f} m/s at {mo['frequency_rad_s']:.2f} rad/s"
            print(f"  {mo['name']:30s} {crit}")
    for o in out["other_instabilities"]:
        print(f"  ({'left to the pilot' if o['left_to_pilot'] else 'not whirl'}) {o['name']} crosses zero at "
              f"{o['critical_speed_mps']:.2f} m/s, |lambda| {o['magnitude_1_s']:.2f} 1/s")
    if args.plot:
        for f in out["figures"]:
            print(f"  figure: {f}")
    if args.export:
        print(f"  model: {args.export} (E, A, B, C, D and the state space ss_A ... ss_D at {len(speeds)} speeds)")
    return 0


def _critical_line(out: dict) -> str:
    """The linear analysis's headline: the lowest instability the controller answers for, and the whirl's."""
    v, mode, vw = out["critical_speed_mps"], out["critical_mode"], out["whirl_critical_speed_mps"]
    if v is None:
        return "no mode but the pilot's crosses zero in this range"
    if v == vw:
        return f"whirl flutter at {v:.3f} m/s in the {mode} mode"
    whirl = f"whirl flutter at {vw:.3f} m/s" if vw is not None else "no whirl mode crosses zero"
    return f"critical at {v:.3f} m/s: the {mode} becomes unstable ({whirl})"


def cmd_airframe(args) -> int:
    from ..jsb.airframe import airframe_modes
    from ..study.sweep import parse_speeds

    cfg = config(args)
    for_airframe(cfg)
    rows = [airframe_modes(v, cfg.options.altitude_m, cfg.options.dt, cfg.root) for v in parse_speeds(args.speeds)]
    if args.json:
        print_json(rows)
        return 0
    names = ("short_period", "phugoid", "dutch_roll", "roll", "spiral")
    print(f"{'V m/s':>6} {'alpha':>7} {'elev':>6} {'thr':>5} {'T N':>6}  " + "  ".join(f"{n:>19}" for n in names)
          + "  stable")
    for r in rows:
        cells = []
        for n in names:
            m = r["modes"].get(n)
            cells.append(f"{m['eigenvalue'][0]:8.3f}{m['eigenvalue'][1]:+8.3f}j " if m else f"{'-':>19}")
        print(f"{r['speed_mps']:6.1f} {r['alpha_deg']:7.3f} {r['elevator_deg']:6.3f} {r['throttle']:5.3f} "
              f"{r['thrust_per_engine_n']:6.2f}  " + "  ".join(cells) + f"  {'yes' if r['stable'] else 'NO'}")
    return 0

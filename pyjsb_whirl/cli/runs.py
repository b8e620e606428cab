"""``run``, ``init``, ``sweep``, ``reproduce``: JSBSim runs, one script, a batch, the paper's experiment."""
from __future__ import annotations

import sys
from pathlib import Path

from ..core.errors import UserError
from ..study import settings as honoured
from .settings import for_reproduce, sweep_controls
from .common import PROG, config, print_json


def cmd_run(args) -> int:
    from ..ident.analysis import summarize
    from ..core.onset import whirl_hint
    from ..core.outputs import check_target
    from ..jsb.fdm import check_aircraft, find_script, script_dt_and_end
    from ..jsb.flight_log import FLIGHT_LOG
    from ..jsb.simulation import simulate_script
    from ..study.experiment import optional_basis

    cfg = config(args, control=args.control, script=args.script)     # the FCS runs at the script's step
    honoured.for_control_off(cfg)
    script = find_script(args.script, cfg.root)        # in the working folder, else in the JSBSim root
    inputs = [script, getattr(args, "params", None)]
    if args.csv:
        check_aircraft(cfg.root, script_dt_and_end(script)[2])   # inputs' errors first,
        check_target(args.csv, FLIGHT_LOG, inputs)        # then the output's, before the run
    res = simulate_script(script, cfg.nacelle, cfg.options, cfg.gains, root=cfg.root)
    hint = whirl_hint(cfg.nacelle, res.speed_mps)
    if args.csv:
        res.write_csv(args.csv, inputs)
    basis, note = optional_basis(cfg, res.speed_mps)
    if note:
        print(f"{PROG}: note: {note}", file=sys.stderr)
    s = summarize(res, omega_hint=hint, basis=basis)
    if args.json:
        print_json(s)
        return 0
    state = "DIVERGED (" + res.reason + ")" if res.diverged else "completed"
    print(f"{Path(args.script).name}: {res.speed_mps:.2f} m/s, control {cfg.options.control}, {state}, "
          f"{s['duration_s']:.2f} s")
    for name, e in s["modes"].items():
        print(f"  whirl {name:14s} zeta {e['zeta']:.4f}  w {e['frequency_rad_s']:.2f} rad/s  "
              f"(peak theta {e['peak_theta_deg']:.4f} deg{'' if e['excited'] else ', not excited'})")
        f = e.get("filtered")
        if f and f["ok"]:
            mac = "" if f["mac"] != f["mac"] else f", MAC {f['mac']:.3f}"
            print(f"    modal filter: zeta {f['zeta']:.4f} [{f['zeta_ci'][0]:.4f}, {f['zeta_ci'][1]:.4f}] "
                  f"(linear model {f['linear_zeta']:.4f}{mac})")
    for site in res.sites:
        th, ps = s[f"{site}_theta"], s[f"{site}_psi"]
        print(f"  {site + ' nacelle':20s} peak theta {th['peak_deg']:.4f} deg, psi {ps['peak_deg']:.4f} deg")
    r = s["peak_actuator_rate_deg_s"]
    print(f"  peak actuator rate: aileron {r['aileron']:.1f} deg/s, rudder {r['rudder']:.1f} deg/s")
    if args.csv:
        print(f"  log: {args.csv}")
    return 0


def cmd_init(args) -> int:
    from ..jsb.paths import JSBSIM_DIRS, ROOT, copy_root

    source = Path(args.root).resolve() if args.root else ROOT
    files = copy_root(args.dir, source)
    dest = Path(args.dir)
    if args.json:
        print_json({"root": str(dest.resolve()), "source": str(source), "files": [f.as_posix() for f in files]})
        return 0
    folders = [d for d in JSBSIM_DIRS if any(f.parts[0] == d for f in files)]
    print(f"{dest}: a copy of the JSBSim root {source} ({len(files)} files in {', '.join(d + '/' for d in folders)})")
    print(f"run it: {PROG} run {dest / 'scripts' / 'whirl12_v38.xml'} --root {dest}")
    return 0


def cmd_reproduce(args) -> int:
    from ..core.processes import check_workers
    from ..study.reproduce import reproduce

    check_workers(args.workers, "--workers")        # before the boundary searches, not after them
    cfg = config(args, controller="any")          # the experiment runs the paper's PID and the per-side law
    for_reproduce(cfg)
    say = (lambda msg: print(msg, file=sys.stderr)) if args.json else print
    summary = reproduce(cfg, args.out, workers=args.workers, log=say)
    if args.json:
        print_json({k: summary[k] for k in ("open_loop_critical_speed_mps", "closed_loop_critical_speed_mps",
                                             "increase_percent", "peak_actuator_rate_deg_s", "settling_time_s")})
    return 0


#: the sweep's terminal table: sweep.csv's own columns, by their names there: the headline damping
#: ``zeta`` (the least damped whirl mode's, ``critical_mode``) and each mode's (``zeta_<mode>``, the
#: same estimate), the peaks, the status; every other column is in the file (docs/usage.md)
SWEEP_TABLE = (("speed_mps", ".3f"), ("control", ""), ("zeta", ".4f"), ("critical_mode", ""),
               ("zeta_symmetric", ".4f"), ("zeta_antisymmetric", ".4f"), ("peak_theta_deg", ".4f"),
               ("peak_psi_deg", ".4f"), ("status", ""))


def sweep_table(df) -> str:
    """The rows of a sweep as the terminal shows them: :data:`SWEEP_TABLE`'s columns of ``sweep.csv``,
    headed by their names in the file."""
    cells = [[c for c, _ in SWEEP_TABLE]]
    for r in df.to_dict("records"):
        cells.append([format(r[c], f) for c, f in SWEEP_TABLE])
    widths = [max(len(row[k]) for row in cells) for k in range(len(SWEEP_TABLE))]
    return "\n".join(" ".join(v.rjust(w) if k < len(widths) - 1 else v for k, (v, w) in enumerate(zip(row, widths)))
                     for row in cells)


def cmd_sweep(args) -> int:
    from ..core.processes import check_workers
    from ..study.sweep import parse_controls, parse_speeds, sweep

    speeds = parse_speeds(args.speeds)
    cfg = config(args)
    controls = parse_controls(sweep_controls(cfg, args.control))
    if controls == ["off"]:
        honoured.for_control_off(cfg)
    check_workers(args.workers, "--workers")
    df = sweep(cfg, speeds, controls, args.out, workers=args.workers, dask_address=args.dask, progress=True,
               start_method=args.start_method)
    info = df.attrs["sweep"]
    if info["n_cases"] and info["n_error"] == info["n_cases"]:     # nothing to show: bad input, not results
        first = df["status"].iloc[0]
        raise UserError(f"all {info['n_cases']} cases failed, the first with \"{first}\"; "
                        f"rows in {info['path']}, retried by the next run")
    if args.json:
        print_json(info)
        return 0
    print(sweep_table(df))
    print(f"{info['n_cases']} cases: {info['n_done']} run, {info['n_skipped']} reused, "
          f"{info['n_error']} failed; written {info['path']}")
    return 0

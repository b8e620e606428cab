"""``robustness``: the robustness and controllability tables of docs/control.md, as markdown, each headed by
the command that made it (:mod:`pyjsb_whirl.study.robustness` makes the rows)."""
from __future__ import annotations

from ..core.errors import UserError
from .common import PROG

TABLES = ("linear", "jsbsim", "controllability", "lqr", "real-air-bound", "modes", "check")
#: the JSBSim table's parameters (:data:`pyjsb_whirl.study.robustness.JSBSIM_CASES`, not imported to build
#: the parser: tests/test_cli_help.py checks they agree)
ONLY = ("rate", "backlash", "servo")


def command_line(args) -> str:
    """The command that made a table, its options in one order (``--table`` first, the settings last)."""
    words = [PROG, "robustness", "--table", args.table]
    for flag, value in (("--speed", None if args.speed is None else f"{args.speed:g}"), ("--only", args.only),
                        ("--figure", args.figure), ("--gains", args.gains)):
        if value is not None:
            words += [flag, value]
    for s in args.set or []:
        words += ["--set", s]
    return " ".join(words)


def cmd_robustness(args) -> int:
    from ..study import robustness as rb

    sets_given = list(args.set or [])
    if args.table == "check" and args.speed is None:
        raise UserError("--table check needs --speed: the boundary to bracket (JSBSim at 0.99 and 1.01 of it)")
    for flag, value, table in (("--speed", args.speed, "check"), ("--only", args.only, "jsbsim"),
                               ("--figure", args.figure, "linear")):
        if value is not None and args.table != table:
            raise UserError(f"{flag} is not used by robustness --table {args.table}: it belongs to --table {table}")
    if args.figure:
        from ..core.outputs import PNG, check_target
        check_target(args.figure, PNG)                  # before the analysis, not after it
    gains, sets = rb.inputs(args.gains, sets_given)
    print(f"`{command_line(args)}`\n")
    if args.table == "linear":
        print("| case | sensor lag ms | open loop m/s | paper PID m/s | per-side m/s |\n|---|---|---|---|---|")
        rows = rb.linear_rows(gains, sets)
        if args.figure:
            from ..study.plots import robustness_figure
            robustness_figure(rows, args.figure)
        for r in rows:
            print(f"| {r['case']} | {r['lag_ms']:g} | {r['open_mps']:.2f} | {r['paper_mps']:.2f} | {r['per_side_mps']:.2f} |")
    elif args.table == "jsbsim":
        print("| parameter | value | critical speed m/s | mode | symmetric | antisymmetric |\n|---|---|---|---|---|---|")
        for r in rb.jsbsim_rows(gains, sets, which=(args.only,) if args.only else tuple(rb.JSBSIM_CASES)):
            m = r["modes"]
            f = lambda v: "none in range" if v is None else f"{v:.2f}"      # noqa: E731
            print(f"| {r['parameter']} | {r['value']:g} | {r['critical_speed_mps']:.2f} | {r['critical_mode']} | "
                  f"{f(m.get('symmetric'))} | {f(m.get('antisymmetric'))} |")
    elif args.table == "check":
        print("| speed m/s | dt s | zeta symmetric | zeta antisymmetric | peak rates deg/s |\n|---|---|---|---|---|")
        for r in rb.check_rows(gains, sets_given, args.speed):
            rates = ", ".join(f"{k} {v:.0f}" for k, v in r["peak_actuator_rate_deg_s"].items())
            print(f"| {r['speed_mps']:.2f} | {r['dt_s']:g} | {r['zeta']['symmetric']:.4f} | "
                  f"{r['zeta']['antisymmetric']:.4f} | {rates} |")
    elif args.table == "modes":
        print("| formulation | controller | symmetric m/s | antisymmetric m/s | aircraft m/s | "
              "activity deg/deg (sym, anti) |\n|---|---|---|---|---|---|")
        f = lambda v: "none in 36-56" if v is None else f"{v:.2f}"          # noqa: E731
        for r in rb.mode_rows():
            act = "-" if r["activity"] is None else ", ".join(f"{a:.1f}" for a in r["activity"])
            print(f"| {r['formulation']} | {r['controller']} | {f(r.get('symmetric'))} | {f(r.get('antisymmetric'))} | "
                  f"{f(r['aircraft'])} | {act} |")
    elif args.table == "controllability":
        print("| formulation | rotation | mode | eigenvalue 1/s | aileron | rudder | elevator |\n|---|---|---|---|---|---|---|")
        for r in rb.controllability_rows():
            lam = r["eigenvalue"]
            print(f"| {r['formulation']} | {r['rotation']} | {r['mode']} | {lam.real:.3f}{lam.imag:+.2f}j | "
                  f"{r['aileron']:.3f} | {r['rudder']:.3f} | {r['elevator']:.3f} |")
    elif args.table == "real-air-bound":
        rows, speeds = rb.real_air_bound_rows(gains, sets)
        print("| allowed RMS: angle deg, rate deg/s | speed m/s | least worst ratio (certified) | reached by an LQR | "
              "its largest angle RMS deg | its rate RMS deg/s |\n|---|---|---|---|---|---|")
        for r in rows:
            rates = ", ".join(f"{k[:-len('_rad')]} {v:.0f}" for k, v in r["rate_rms_deg_s"].items())
            print(f"| {r['angle_allowance_deg']:.3f}, {r['rate_allowance_deg_s']:.0f} | {r['speed_mps']:g} | "
                  f"{r['worst_ratio_lower']:.3f} | {r['worst_ratio']:.3f} | {max(r['angle_rms_deg'].values()):.3f} | {rates} |")
        print()
        for factor, speed in speeds.items():
            where = "not reached on the grid" if speed is None else f"{speed:.2f} m/s"
            print(f"* rate factor {factor:g}: no controller meets the rule above {where}")
    else:
        print("| r (control weight) | speed m/s | stabilised | activity deg/deg | least damped fast mode 1/s |\n"
              "|---|---|---|---|---|")
        for row in rb.lqr_rows(gains, sets):
            for p in row["speeds"]:
                if p["stabilised"]:
                    lam = p["least_damped_whirl"]
                    print(f"| {row['r']:g} | {p['speed_mps']:g} | yes | {p['activity_deg_per_deg']:.1f} | "
                          f"{lam.real:.2f}{lam.imag:+.1f}j |")
                else:
                    print(f"| {row['r']:g} | {p['speed_mps']:g} | no ({p.get('note', 'unstable')}) | - | - |")
    return 0

"""``tune`` and ``design``: the controller's gains, searched in JSBSim or on the linear model."""
from __future__ import annotations

import sys

from .settings import for_tune
from .common import config, print_json


def cmd_tune(args) -> int:
    from ..jsb.fcs import check_writable_defaults, write_defaults
    from ..study.tune import GAIN_NAMES, check_evaluations, tune

    cfg = config(args, controller="paper")        # tune searches the paper's PID
    for_tune(cfg, GAIN_NAMES)
    check_evaluations(args.evaluations)
    if args.write:
        check_writable_defaults(cfg.root)      # before hours of search, not after

    def progress(n, score, best):
        if not args.json:
            print(f"  evaluation {n:3d}: {score:8.3f} m/s (best {best:.3f})", file=sys.stderr, flush=True)

    res = tune(cfg, max_evaluations=args.evaluations, progress=progress)
    if args.write:
        write_defaults(res["gains"], cfg.root)
    doc = {"gains": res["gains"], "evaluations": res["evaluations"], "written": bool(args.write),
           "critical_speed_mps": res["report"]["critical_speed_mps"],
           "peak_actuator_rate_deg_s": res["report"]["peak_actuator_rate_deg_s"],
           "peak_command_rate_deg_s": res["report"]["peak_command_rate_deg_s"]}
    if args.json:
        print_json(doc)
        return 0
    print(f"best closed-loop critical speed {doc['critical_speed_mps']:.3f} m/s after {doc['evaluations']} evaluations")
    for name, v in res["gains"].items():
        print(f"  {name:12s} {v: .6g}")
    if args.write:
        print("written as the defaults of systems/whirl-suppression.xml")
    return 0


def cmd_design(args) -> int:
    from ..study.design import design

    cfg = config(args, controller="any")          # the design sets the structure's gains itself
    say = (lambda msg: print(msg, file=sys.stderr, flush=True))
    budget = {} if args.budget is None else {"max_evaluations": args.budget}
    doc = design(cfg, args.structure, out=args.out, write=args.write, check=not args.no_check,
                 workers=args.workers, log=None if args.json else say, inputs=[getattr(args, "params", None)],
                 objective=args.objective, qualify=args.qualify, start=args.start, method=args.method,
                 candidates=args.candidates, **budget).to_dict()
    if args.json:
        print_json(doc)
        return 0
    print(f"{args.structure} on {', '.join(doc['surfaces'])}: open loop {doc['open_loop_critical_speed_mps']:.3f} m/s")
    for case, v in doc["critical_speed_mps"].items():
        print(f"  closed loop ({case}): {v:.3f} m/s ({doc['increase_percent'][case]:+.1f} %)")
    for m in doc["margins_at_open_loop_critical_speed"]:
        if not m["stable"]:
            print(f"  {m['surface']:8s} loop: closed loop not stable at the open-loop critical speed (no margins)")
            continue
        print(f"  {m['surface']:8s} loop: gain margin +{m['gain_margin_up_db']:.1f}/-{m['gain_margin_down_db']:.1f} dB, "
              f"phase margin {m['phase_margin_lag_deg']:.1f} deg")
    for r in doc.get("jsbsim", []):
        z = ", ".join(f"{k} {v:.4f}" for k, v in r["zeta"].items())
        rt = ", ".join(f"{k} {v:.0f}" for k, v in r["peak_actuator_rate_deg_s"].items())
        print(f"  JSBSim {r['speed_mps']:.2f} m/s dt {r['dt_s']:.6f}: zeta {z}; peak rates {rt} deg/s")
    if "jsbsim" in doc:
        print(f"  JSBSim brackets the linear boundary: {'yes' if doc['jsbsim_brackets_boundary'] else 'NO'}")
    if "linear_real_air_speed_mps" in doc:
        print(f"  linear real-air speed {doc['linear_real_air_speed_mps']:.2f} m/s (the shipped gains "
              f"{doc['linear_real_air_speed_shipped_mps']:.2f})")
    if "qualification" in doc:
        q = doc["qualification"]
        v = q["qualified_critical_speed_mps"]
        print(f"  qualified ({q['spec']}): " + (f"{v:.2f} m/s, set by {q['set_by']}: {q['why']}" if v is not None
                                                 else f"no speed survived: {q['why']}"))
    for c in doc.get("candidates", []):
        q = c["qualified_critical_speed_mps"]
        print(f"  candidate {c['origin']}: linear {c['linear_critical_speed_mps']:.2f} m/s, qualified "
              + (f"{q:.2f} m/s" if q is not None else "none"))
    for name, v in doc["settings"].items():
        print(f"  {name:28s} {v: .6g}")
    print(f"{doc['seconds']:.1f} s, {doc['evaluations']} evaluations"
          + (f"; written {doc['out']}/gains.json" if args.out else "")
          + (f"; defaults written into {doc['written']}" if args.write else ""))
    return 0

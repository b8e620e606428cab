"""The main job: the paper's experiment on this model, beside the paper's numbers.

``pyjsb-whirl reproduce --out DIR`` writes

* ``DIR/sweep.csv`` (``sweep.csv.json``: its units and configuration) and
  ``DIR/figure11.png``: speed sweep, open and closed loop;
* ``DIR/vg_vf_off.png``, ``DIR/vg_vf_on.png``: V-g and V-f of the linear model;
* ``DIR/response_<speed>.png``: the paper's four-panel time responses at the
  paper's speeds and at this model's own open- and closed-loop boundaries;
* ``DIR/summary.json`` and ``DIR/summary.md``: critical speeds (coupled
  boundary search, every whirl mode) in the consistent formulation (the
  defaults) and in the paper's (``formulation=paper``) side by side, the
  increase, actuator rates and settling times, beside the paper's values.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path

from ..core import outputs
from ..core.flutter import check_step, critical_speed
from ..jsb.simulation import simulate_speed
from ..core.options import PAPER_FORMULATION
from . import store
from ..jsb.config import Config
from .config import check_closable
from .experiment import coupled_boundary, increase_percent
from ..core.jsonout import jsonable

PAPER = {
    "open_loop_critical_speed_mps": 58.3,
    "closed_loop_critical_speed_mps": 66.8,
    "increase_percent": 14.6,
    "responses": {  # paper text, Results and Discussion
        59.0: "settling 1.3 s; aileron within +-2 deg, rudder within +-0.5 deg; rates below 100 deg/s",
        64.0: "settling 1.5 s; rates peak at 150 deg/s",
        66.0: "aileron up to 7.5 deg, rudder up to 1.5 deg; rates peak at 210 deg/s",
        66.8: "marginal stability with control; rates up to 310 deg/s",
    },
}
PAPER_SPEEDS = (50.0, 58.3, 59.0, 64.0, 66.0, 66.8)
SUMMARY_JSON = outputs.Kind("reproduce summary", lambda head: head.lstrip().startswith(b"{")
                            and b'"open_loop_critical_speed_mps"' in head)
SUMMARY_MD = outputs.starts_with("reproduce summary", b"# pyjsb_whirl: this model beside the paper")


def check_outputs(out: Path) -> None:
    """Before hours of runs: every file the experiment will write in ``out`` may be written there."""
    from .sweep import COLUMNS
    store.check_sweep_file(out / "sweep.csv", COLUMNS)
    store.check_metadata(store.metadata_path(out / "sweep.csv"))
    for name in ("summary.json", "summary.md"):
        outputs.check_target(out / name, SUMMARY_JSON if name.endswith("json") else SUMMARY_MD)
    for png in sorted(out.glob("*.png")) + [out / "figure11.png"]:
        if png.name == "figure11.png" or png.name.startswith("response_"):
            outputs.check_target(png, outputs.PNG)


def _with_control(cfg: Config, control: str) -> Config:
    return replace(cfg, options=cfg.options.replace(control=control))


def response_cases(open_loop_mps: float, closed_loop_mps: float) -> list[tuple[str, float, str]]:
    """The time responses ``reproduce`` draws: (label in summary.json, speed rounded to 0.01 m/s, figure
    title) at the paper's speeds and at this model's open- and closed-loop boundaries; each title names
    its speed once."""
    cases = [(f"{v:g} m/s (paper)", round(v, 2), f"{round(v, 2):g} m/s, a speed of the paper's time responses")
             for v in PAPER_SPEEDS]
    for label, v in (("open-loop boundary", open_loop_mps), ("closed-loop boundary", closed_loop_mps)):
        cases.append((label, round(v, 2), f"{label}: {round(v, 2):g} m/s"))
    return cases


def _response_entry(res, omega_hint: float) -> dict:
    from ..ident.analysis import summarize
    s = summarize(res, omega_hint)
    return {"speed_mps": res.speed_mps, "control": res.options.control, "diverged": res.diverged,
            "zeta": s["zeta"], "settling_time_s": s["settling_time_s"],
            "peak_theta_deg": s["left_theta"]["peak_deg"], "peak_psi_deg": s["left_psi"]["peak_deg"],
            "peak_aileron_deg": s["peak_aileron_deg"], "peak_rudder_deg": s["peak_rudder_deg"],
            "peak_actuator_rate_deg_s": s["peak_actuator_rate_deg_s"]}


SWEEP_SPEEDS = tuple(30.0 + i for i in range(41))


def check_steps(cfg: Config, speeds) -> None:
    """Before anything is written or printed: the step ``dt`` is stable (RK4) at every speed the experiment
    runs for sure, the sweep's and the paper's (``reproduce --set dt=0.1`` printed a boundary first)."""
    for v in sorted({*speeds, *PAPER_SPEEDS}):
        check_step(cfg.nacelle, v, cfg.options.dt)


def reproduce(cfg: Config, out_dir: str | Path, speeds=None, workers: int = 2, log=print) -> dict:
    """Run the whole experiment; returns the summary (also written to ``out_dir``)."""
    speeds = list(speeds) if speeds is not None else list(SWEEP_SPEEDS)
    check_closable(cfg)
    check_steps(cfg, speeds)
    out = outputs.make_folder(out_dir, "output folder")
    with store.FolderLock(out):           # one writer per folder, for the whole experiment
        return _reproduce(cfg, out, speeds, workers, log)


def _reproduce(cfg: Config, out: Path, speeds, workers: int, log) -> dict:
    from . import plots
    from .sweep import sweep

    check_outputs(out)
    t0 = time.time()
    iso = critical_speed(cfg.nacelle)
    log(f"isolated nacelle: {iso.critical_speed_mps:.3f} m/s")
    formulations = {}
    for form, opts in (("consistent", {}), ("paper", PAPER_FORMULATION)):
        fcfg = replace(cfg, options=cfg.options.replace(**opts))
        entry = {}
        for control in ("off", "on"):
            doc = coupled_boundary(_with_control(fcfg, control)).to_dict()
            entry[control] = doc
            per = ", ".join(f"{m['symmetry']} {_fmt(m['critical_speed_mps'], 3)}" for m in doc["modes"])
            log(f"{form} formulation, control {control}: {doc['critical_speed_mps']:.3f} m/s in the "
                f"{doc['critical_mode']} mode ({per}; {doc['simulations']} runs)")
        formulations[form] = entry
    ol, cl = formulations["consistent"]["off"], formulations["consistent"]["on"]

    from ..linear import analysis
    vg = {}
    for control in ("off", "on"):
        doc = analysis.analyse(_with_control(cfg, control), [30.0 + 0.5 * i for i in range(41)])
        plots.vg_vf_figure(doc, out / f"vg_vf_{control}.png",
                           title=f"V-g and V-f, linear model, control {control} (consistent formulation)")
        vg[control] = {m["name"]: m["critical_speed_mps"] for m in doc.modes if m["name"].startswith("whirl")}
        log(f"linear model, control {control}: " + ", ".join(f"{k} {_fmt(v, 2)}" for k, v in vg[control].items()))
    df = sweep(cfg, speeds, ("off", "on"), out, workers=workers, progress=False)
    log(f"sweep: {len(df)} cases -> {out / 'sweep.csv'}")
    plots.figure11(df, out / "figure11.png", ol["critical_speed_mps"], cl["critical_speed_mps"])

    figures, responses = [], []
    for label, v, title in response_cases(ol["critical_speed_mps"], cl["critical_speed_mps"]):
        runs = {c: simulate_speed(v, cfg.nacelle, cfg.options.replace(control=c), cfg.gains, root=cfg.root)
                for c in ("off", "on")}
        name = f"response_{v:g}".replace(".", "_") + ".png"
        plots.time_response_figure({"open loop": runs["off"], "closed loop": runs["on"]}, out / name, title=title)
        figures.append(name)
        responses += [dict(_response_entry(r, iso.frequency_rad_s), label=label) for r in runs.values()]

    summary = {
        "open_loop_critical_speed_mps": ol["critical_speed_mps"],
        "closed_loop_critical_speed_mps": cl["critical_speed_mps"],
        "increase_percent": increase_percent(ol["critical_speed_mps"], cl["critical_speed_mps"]),
        "isolated_critical_speed_mps": iso.critical_speed_mps,
        "frequency_rad_s": {"open_loop": ol["frequency_rad_s"], "closed_loop": cl["frequency_rad_s"]},
        "peak_actuator_rate_deg_s": cl["peak_actuator_rate_deg_s"],
        "peak_command_rate_deg_s": cl["peak_command_rate_deg_s"],
        "settling_time_s": cl["settling_time_s"],
        "critical_mode": {"open_loop": ol["critical_mode"], "closed_loop": cl["critical_mode"]},
        "formulations": {form: {c: {"critical_speed_mps": d["critical_speed_mps"], "critical_mode": d["critical_mode"],
                                    "modes": [{k: m.get(k) for k in ("symmetry", "critical_speed_mps",
                                                                      "frequency_rad_s", "note")}
                                              for m in d["modes"]]}
                                for c, d in entry.items()}
                         for form, entry in formulations.items()},
        "simulations": {"open_loop_search": ol["simulations"], "closed_loop_search": cl["simulations"],
                        "sweep": len(df)},
        "gains": cfg.gains or "defaults of systems/whirl-suppression.xml",
        "responses": responses,
        "paper": {k: v for k, v in PAPER.items() if k != "responses"},
        "linear_critical_speed_mps": vg,
        "figures": ["figure11.png", "vg_vf_off.png", "vg_vf_on.png", *figures],
        "wall_time_s": time.time() - t0,
    }
    outputs.write_text(out / "summary.json", json.dumps(jsonable(summary), indent=2, allow_nan=False) + "\n",
                       SUMMARY_JSON)
    outputs.write_text(out / "summary.md", summary_markdown(summary), SUMMARY_MD)
    log(f"summary: {out / 'summary.json'}, {out / 'summary.md'} ({summary['wall_time_s']:.0f} s)")
    return summary


def summary_markdown(s: dict) -> str:
    p = s["paper"]
    r = s["peak_actuator_rate_deg_s"]
    lines = [
        "# pyjsb_whirl: this model beside the paper", "",
        "## Critical speeds per formulation and whirl mode (today's gains)", "",
        "| formulation | control | symmetric m/s | antisymmetric m/s | aircraft m/s (mode) |", "|---|---|---|---|---|",
        *(f"| {form} | {c} | " + " | ".join(_fmt(next(m["critical_speed_mps"] for m in d["modes"]
                                                       if m["symmetry"] == sym), 2)
                                            for sym in ("symmetric", "antisymmetric"))
          + f" | {_fmt(d['critical_speed_mps'], 2)} ({d['critical_mode']}) |"
          for form, entry in s["formulations"].items() for c, d in entry.items()),
        "",
        "| quantity | this model | paper |", "|---|---|---|",
        f"| isolated nacelle critical speed (aircraft fixed) | {s['isolated_critical_speed_mps']:.2f} m/s | - |",
        f"| open-loop critical speed | {s['open_loop_critical_speed_mps']:.2f} m/s | {p['open_loop_critical_speed_mps']} m/s |",
        f"| closed-loop critical speed | {s['closed_loop_critical_speed_mps']:.2f} m/s | {p['closed_loop_critical_speed_mps']} m/s |",
        f"| increase | {s['increase_percent']:.1f} % | {p['increase_percent']} % |",
        f"| peak actuator rate at the closed-loop critical speed | aileron {r['aileron']:.0f}, rudder {r['rudder']:.0f} deg/s | 310 deg/s |",
        "", "## Time responses (0.25 deg elevator doublet)", "",
        "| case | speed m/s | control | diverged | zeta | settling s | peak theta deg | peak aileron deg | peak rudder deg | peak rates deg/s (ail, rud) | paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e in s["responses"]:
        note = PAPER["responses"].get(round(e["speed_mps"], 1), "") if e["control"] == "on" else ""
        rr = e["peak_actuator_rate_deg_s"]
        lines.append(f"| {e['label']} | {e['speed_mps']:.2f} | {e['control']} | {'yes' if e['diverged'] else 'no'} | "
                     f"{_fmt(e['zeta'], 4)} | {_fmt(e['settling_time_s'], 2)} | {_fmt(e['peak_theta_deg'], 3)} | "
                     f"{_fmt(e['peak_aileron_deg'], 2)} | {_fmt(e['peak_rudder_deg'], 2)} | "
                     f"{rr['aileron']:.0f}, {rr['rudder']:.0f} | {note} |")
    lines += ["", "Figures: " + ", ".join(s["figures"]), ""]
    return "\n".join(lines)


def _fmt(v, nd):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{nd}f}"

"""The documents' result tables, generated from the result files they cite (docs cannot drift from them).

The README's table of results (and the headline table of docs/control.md)
is written between the markers ``<!-- results:NAME -->`` and
``<!-- /results:NAME -->`` from the JSON documents in ``docs/results``,
each the output of the command recorded beside it in :data:`SOURCES`
(``pyjsb-whirl flutter --model coupled ... --json``, ``reproduce``'s
``summary.json``). ``python -m pyjsb_whirl.study.doc_tables --write``
rewrites the blocks; ``--check`` (and ``tests/test_doc_tables.py``) fails
when a block differs from what its sources give.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "docs" / "results"

#: the small-signal excitation of the tables' searches: a tenth of the paper's doublet and of the default
#: offset, so that no surface reaches its rate limit near a closed-loop boundary (with the paper's 0.25 deg
#: the per-side loop's JSBSim boundary is the onset of rate saturation: docs/validation.md)
SMALL = "--set doublet_deg=0.025 --set offset_deg=0.002"
#: result file -> the command that wrote it (run in the repository, defaults otherwise)
SOURCES = {
    "q_off.json": f"pyjsb-whirl flutter --model coupled --control off {SMALL} --qualify moderate --workers 2 --json",
    "q_on.json": f"pyjsb-whirl flutter --model coupled --control on {SMALL} --qualify moderate --workers 2 --json",
    "q_pid.json": f"pyjsb-whirl flutter --model coupled --control on --set structure=paper {SMALL} "
                  "--qualify moderate --workers 2 --json",
    "paper_off.json": f"pyjsb-whirl flutter --model coupled --control off --set formulation=paper {SMALL} --json",
    "paper_pid.json": "pyjsb-whirl flutter --model coupled --control on --set structure=paper "
                      f"--set formulation=paper {SMALL} --json",
    "paper_on.json": f"pyjsb-whirl flutter --model coupled --control on --set formulation=paper {SMALL} --json",
    "q_counter_off.json": "pyjsb-whirl flutter --model coupled --control off --set rotation=counter "
                          f"{SMALL} --qualify moderate --workers 2 --json",
    "q_counter_elev.json": "pyjsb-whirl flutter --model coupled --control on --set rotation=counter "
                           f"--set surfaces=aileron,rudder,elevator {SMALL} --qualify moderate --workers 2 --json",
    "q_on_lag5.json": f"pyjsb-whirl flutter --model coupled --control on {SMALL} --set sensor.lag_s=0.005 "
                      "--qualify moderate --workers 2 --json",
    "reproduce_summary.json": "pyjsb-whirl reproduce --out OUT (its summary.json)",
}

#: the README's rows: (formulation, controller, result file, the open-loop file its percentages are over)
ROWS = (
    ("consistent (default)", "off", "q_off.json", None),
    ("consistent (default)", "per-side design (default)", "q_on.json", "q_off.json"),
    ("consistent (default)", "paper's PID (`structure=paper`)", "q_pid.json", "q_off.json"),
    ("paper (`formulation=paper`)", "off", "paper_off.json", None),
    ("paper", "paper's PID", "paper_pid.json", "paper_off.json"),
    ("paper", "per-side design", "paper_on.json", "paper_off.json"),
    ("consistent, counter-rotating (`rotation=counter`)", "off", "q_counter_off.json", None),
    ("consistent, counter-rotating", "per-side + elevator (its gain set)", "q_counter_elev.json",
     "q_counter_off.json"),
)


def load(name: str, folder: Path = RESULTS) -> dict:
    return json.loads((folder / name).read_text())


def _pct(v: float, ref: float) -> str:
    text = f"{100.0 * (v / ref - 1.0):+.1f} %"
    return "0.0 %" if text in ("+0.0 %", "-0.0 %") else text


def converged(entry: dict) -> tuple[float, str]:
    """A boundary converged in dt and its mark: Richardson's extrapolation where the search estimated
    it (``critical_speed_extrapolated_mps``), else the value at dt marked with a dagger."""
    ext = entry.get("critical_speed_extrapolated_mps")
    return (ext, "") if ext is not None else (entry["critical_speed_mps"], "\u2020")


def _mode(doc: dict, symmetry: str) -> dict:
    return next(m for m in doc["modes"] if m["symmetry"] == symmetry)


def _aircraft(doc: dict) -> tuple[float, str]:
    """The aircraft's boundary converged in dt and its mark: its critical mode's (:func:`converged`)."""
    return converged(_mode(doc, doc["critical_mode"]))


def _mode_cell(doc: dict, symmetry: str) -> str:
    m = _mode(doc, symmetry)
    p = m.get("predicted_speed_mps")
    linear = f" ({p:.2f})" if p is not None else ""
    if m["critical_speed_mps"] is None:          # not identified: above another mode's boundary
        return "-" + linear
    v, mark = converged(m)
    return f"{v:.2f}{mark}{linear}"


def results_table(folder: Path = RESULTS) -> str:
    """The README's table: each whirl mode's JSBSim boundary converged in dt (:func:`converged`; the linear
    model's prediction in brackets), the aircraft's, and the qualified critical speed (spec moderate) where
    it was qualified."""
    lines = ["| formulation | controller | symmetric mode | antisymmetric mode | aircraft (small signal) "
             "| **qualified, moderate** |", "|---|---|---|---|---|---|"]
    for form, ctrl, name, ref_name in ROWS:
        d = load(name, folder)
        v, mark = _aircraft(d)
        preds = [m.get("predicted_speed_mps") for m in d["modes"] if m.get("predicted_speed_mps") is not None]
        aircraft = f"{v:.2f}{mark}" + (f" ({min(preds):.2f})" if preds else "")
        q = d.get("qualified_critical_speed_mps")
        qual = f"**{q:.2f}**" if q is not None else "-"
        if ref_name is not None:
            ref = load(ref_name, folder)
            aircraft += f", {_pct(v, _aircraft(ref)[0])}"
            rq = ref.get("qualified_critical_speed_mps")
            if q is not None and rq is not None:
                qual = f"**{q:.2f}, {_pct(q, rq)}**"
        lines.append(f"| {form} | {ctrl} | {_mode_cell(d, 'symmetric')} | {_mode_cell(d, 'antisymmetric')} "
                     f"| {aircraft} | {qual} |")
    lines.append("| the paper | off / on | | | 58.3 / 66.8 (+14.6 %) | |")
    return "\n".join(lines)


def control_table(folder: Path = RESULTS) -> str:
    """docs/control.md's headline: the default loop's JSBSim boundary and rates, from reproduce's summary."""
    s = load("reproduce_summary.json", folder)
    cl = s["formulations"]["consistent"]["on"]
    modes = {m["symmetry"]: m["critical_speed_mps"] for m in cl["modes"]}
    r, c = s["peak_actuator_rate_deg_s"], s["peak_command_rate_deg_s"]
    lin = s["linear_critical_speed_mps"]
    lin_on = min(v for v in lin["on"].values() if v is not None)
    lin_off = min(v for v in lin["off"].values() if v is not None)
    return "\n".join([
        "| quantity | value |", "|---|---|",
        f"| open loop, JSBSim (dt = 2.5 ms) | {s['open_loop_critical_speed_mps']:.3f} m/s, "
        f"{s['critical_mode']['open_loop']} |",
        f"| open loop, linear | {lin_off:.3f} m/s |",
        f"| closed loop, JSBSim (dt = 2.5 ms) | **{s['closed_loop_critical_speed_mps']:.3f} m/s**, "
        f"{s['critical_mode']['closed_loop']} (symmetric {modes['symmetric']:.3f}), "
        f"{s['increase_percent']:+.1f} % |",
        f"| closed loop, linear | {lin_on:.3f} m/s |",
        f"| peak actuator rates at the closed-loop critical speed | aileron {r['aileron']:.0f}, rudder "
        f"{r['rudder']:.0f} deg/s (commands {c['aileron']:.0f}, {c['rudder']:.0f}) |",
    ])


BLOCKS = {"README.md": {"table": results_table}, "docs/control.md": {"headline": control_table}}


def render(text: str, name: str, body: str) -> str:
    """``text`` with the block ``name`` replaced by ``body`` (ValueError when its markers are missing)."""
    begin, end = f"<!-- results:{name} -->", f"<!-- /results:{name} -->"
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        raise ValueError(f"markers {begin} ... {end} not found")
    return text[:i + len(begin)] + "\n" + body + "\n" + text[j:]


def stale(repo: Path = REPO) -> list[str]:
    """The documents whose blocks differ from their sources."""
    out = []
    for doc, blocks in BLOCKS.items():
        text = (repo / doc).read_text()
        new = text
        for name, fn in blocks.items():
            new = render(new, name, fn(repo / "docs" / "results"))
        if new != text:
            out.append(doc)
    return out


def write(repo: Path = REPO) -> list[str]:
    changed = []
    for doc, blocks in BLOCKS.items():
        path = repo / doc
        text = path.read_text()
        new = text
        for name, fn in blocks.items():
            new = render(new, name, fn(repo / "docs" / "results"))
        if new != text:
            path.write_text(new)
            changed.append(doc)
    return changed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pyjsb_whirl.study.doc_tables",
                                 description="regenerate the result tables of README.md and docs/ from docs/results")
    ap.add_argument("--write", action="store_true", help="rewrite the blocks (default: check them)")
    args = ap.parse_args(argv)
    if args.write:
        print("\n".join(write()) or "up to date")
        return 0
    bad = stale()
    if bad:
        print("stale: " + ", ".join(bad) + " (python -m pyjsb_whirl.study.doc_tables --write)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

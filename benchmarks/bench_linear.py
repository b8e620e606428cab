"""The linear model's cost against the time-domain boundary search it replaces, in one run.

Run: ``python benchmarks/bench_linear.py [--json]``. Measures the wall time
of a 30-70 m/s sweep at 0.5 m/s (81 linearisations of the whole coupled
aircraft, open loop, modes named and tracked), with the airframe block by
JSBSim's FGLinearization (in the worker processes ``analyse`` starts by
default, :func:`pyjsb_whirl.linear.analysis.analysis_workers`, and in this
process alone) and by direct differences; the time-domain search
of both whirl modes' boundaries (JSBSim runs, from the isolated speed) and
the same search started at the linear prediction; and their ratios.
"""
from __future__ import annotations

from pyjsb_whirl.core.processes import limit_blas_threads

limit_blas_threads()        # this is where the process starts: one BLAS thread, before numpy loads

import argparse
import time

import numpy as np

from pyjsb_whirl.linear import analysis
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import coupled_boundary
from report import emit                        # same folder

SPEEDS = list(np.arange(30.0, 70.0 + 1e-9, 0.5))


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cfg = build_config()
    res = {"linearisations": len(SPEEDS), "linear_sweep_workers": analysis.analysis_workers(len(SPEEDS))}
    for method in ("fglinearization", "direct"):
        t, doc = timed(lambda: analysis.analyse(cfg, SPEEDS, refine=False, airframe=method))
        res[f"linear_sweep_{method}_s"] = t
    res["linear_sweep_fglinearization_1_process_s"] = timed(
        lambda: analysis.analyse(cfg, SPEEDS, refine=False, workers=1))[0]
    t_td, td = timed(lambda: coupled_boundary(cfg, report_run=False))
    t_pred, pred = timed(lambda: analysis.predict(cfg, 38.1))
    t_lin_td, ltd = timed(lambda: coupled_boundary(cfg, predictions=pred, report_run=False))
    res.update({
        "time_domain_search_s": t_td, "time_domain_search_runs": td.simulations,
        "linear_prediction_s": t_pred, "search_from_prediction_s": t_lin_td,
        "search_from_prediction_runs": ltd.simulations,
        "sweep_81_over_time_domain_search": res["linear_sweep_fglinearization_s"] / t_td,
    })
    emit(res, args.json)


if __name__ == "__main__":
    main()

"""The design's cost and its reproducibility, in one run.

Run: ``python benchmarks/bench_design.py [--json] [--budget N] [--method M]``. Designs the
default configuration's per-side controller twice (``design --no-check``,
small-signal objective, the design's default budget and method unless given:
BFGS on the analytic gradient, which ends by itself within about 1,000
evaluations), and reports the wall time of each (the plant grid's
linearisations included), the evaluations spent, evaluations per second, the
critical speed reached, and whether the two gain sets are bit for bit the same
(the budget counts evaluations, not seconds, so they must be on any machine at
any load). Issue 18's bar: one configuration's design <= 120 s on 2 cores.
"""
from __future__ import annotations

from pyjsb_whirl.core.processes import limit_blas_threads

limit_blas_threads()        # one BLAS thread, before numpy loads

import argparse
import time

from pyjsb_whirl.study import design
from pyjsb_whirl.study.config import build_config
from report import emit                        # same folder


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--budget", type=int, default=design.DEFAULT_EVALUATIONS, help="evaluations")
    ap.add_argument("--method", choices=design.METHODS, default="gradient", help="the search's method")
    args = ap.parse_args()
    cfg = build_config(controller="any")
    runs = []
    for _ in range(2):
        t = time.perf_counter()
        doc = design.design(cfg, check=False, max_evaluations=args.budget, method=args.method)
        runs.append((time.perf_counter() - t, doc))
    (t1, d1), (t2, d2) = runs
    emit({"method": args.method, "budget_evaluations": args.budget, "evaluations": d1.evaluations,
          "design_s": t1, "design_again_s": t2,
          "evaluations_per_s": d1.evaluations / t1,
          "critical_speed_mps": d1.critical_speed_mps["lag 0"],
          "same_gains_bit_for_bit": d1.settings == d2.settings}, args.json)


if __name__ == "__main__":
    main()

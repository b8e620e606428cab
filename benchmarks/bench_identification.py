"""Identification against stepping, for records up to 60 s, in one run.

Run: ``python benchmarks/bench_identification.py [--json]``. A coupled open-loop run at 38 m/s
(every mode excited) of 6, 20 and 60 s: the wall time of its stepping (``simulate_speed``) and of
its identification (``summarize``: every mode's damping by the pencils and the peak fit), and their
ratio. Issue 23's bar: ``identification_over_stepping_60s`` <= 0.10. The pencil's SVD grew like
the cube of the record before its pencil parameter was capped (ident/damping.py, MAX_PENCIL), and
like the record itself, 8,000 samples for 60 s, while the decimation stopped at a factor 3. The
pencils now decimate to 2.5 samples a period at the top of their band, 2 omega_hint
(damping.decimation_factor: by 9, 2,667 samples for 60 s), with L <= 100: 0.17-0.25 measured on
2 shared cores (load 4-5; 3.83 before; 0.62-0.67 for 6 s, 0.28-0.33 for 20 s). The bar is not
met; what remains is spread: 9 Hankel QR factorisations (2,667 x 101; the modal pencil's
5,334 x 101) ~40 %, 8 peak fits ~20 %, the whirl-band filters and the run's outcome ~20 %.
Each band filtered once a summary and Brent's method in the peak fit (issue 23): 0.13-0.20,
the pencils 55 % of it; LAPACK's blocked dgeqrt for the Hankel blocks' R and the shift operator
by Sherman-Morrison: 0.15-0.19 on the shared machine, the identification 16 % faster in an A/B
of one record (docs/benchmarks.md). One joint pencil per nacelle angle (analysis.ModePencils: two
pencils where nine ran), the amplitudes by closed-form normal equations, the filters without
scipy's per-call steady state: 0.10-0.13 (0.19 before, the same machine and hour). A column-major
flight log, the filters of several channels in one pass, two envelopes per complex FFT:
0.056-0.097 in sixteen runs (median 0.072 over ten in a row), the bar met.
"""
from __future__ import annotations

from pyjsb_whirl.core.processes import limit_blas_threads

limit_blas_threads()        # one BLAS thread, before numpy loads

import argparse
import time

from pyjsb_whirl.core.onset import whirl_hint
from pyjsb_whirl.ident.analysis import summarize
from pyjsb_whirl.jsb.simulation import simulate_speed
from pyjsb_whirl.study.config import build_config
from report import emit                        # same folder

SPEED = 38.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--records", default="6,20,60", help="record lengths, s (comma-separated)")
    args = ap.parse_args()
    cfg = build_config()
    res = {}
    # compile and load the stepping, and warm the identification alike (its filter designs are cached per
    # process, as a sweep's worker holds them from its first run)
    warm = simulate_speed(SPEED, cfg.nacelle, cfg.options.replace(t_end=1.0), cfg.gains, root=cfg.root)
    summarize(warm, omega_hint=whirl_hint(cfg.nacelle, SPEED))
    for t_end in (float(v) for v in args.records.split(",")):
        t0 = time.perf_counter()
        run = simulate_speed(SPEED, cfg.nacelle, cfg.options.replace(t_end=t_end), cfg.gains, root=cfg.root)
        t1 = time.perf_counter()
        summarize(run, omega_hint=whirl_hint(cfg.nacelle, SPEED))
        t2 = time.perf_counter()
        key = f"{t_end:g}s"
        res[f"stepping_{key}_s"] = t1 - t0
        res[f"identification_{key}_s"] = t2 - t1
        res[f"identification_over_stepping_{key}"] = (t2 - t1) / (t1 - t0)
    emit(res, args.json)


if __name__ == "__main__":
    main()

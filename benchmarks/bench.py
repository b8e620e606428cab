"""The speed table of pyjsb_whirl, in one process run (ratios, not absolute times).

Run: ``python benchmarks/bench.py [--json]``. Measures

* the coupled step (both nacelles + FCS system) against the bare JSBSim step
  of the same aircraft, co- and counter-rotating, and the least a coupled
  step can cost in CPython (see ``bench_coupling.py``);
* the wall time of a 41-speed open-loop sweep with 1 worker (in this process)
  and 2 worker processes (started as "auto" picks, and spawned);
* the runs the boundary search needs to reach 0.05 m/s, open and closed loop;
* the peak memory of the process running a 41-speed sweep case after case,
  after 5 cases and after 41 (flat: no log is kept once its case is written).
"""
from __future__ import annotations

from pyjsb_whirl.core.processes import limit_blas_threads

limit_blas_threads()        # this is where the process starts: one BLAS thread, before numpy loads

import argparse
import resource
import tempfile
import time

from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import coupled_boundary, run_summary
from pyjsb_whirl.core.options import RunOptions
from pyjsb_whirl.study.sweep import resolve_start_method, sweep
from report import emit                        # same folder

SPEEDS = [30.0 + 0.5 * i for i in range(41)]      # 30 ... 50 m/s
_RSS: list[float] = []


def rss_recording_runner(cfg, speed):
    """run_summary, then the process's peak resident memory (MiB) so far."""
    out = run_summary(cfg, speed)
    _RSS.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
    return out


def timed_sweep(workers: int, runner=None, start_method: str = "auto") -> float:
    cfg = build_config()
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        sweep(cfg, SPEEDS, ("off",), d, workers=workers, progress=False, case_runner=runner,
              start_method=start_method)
        return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    import bench_coupling                         # same folder

    step = bench_coupling.measure()
    counter = bench_coupling.measure(options=RunOptions(rotation="counter"))
    t1 = timed_sweep(1, rss_recording_runner)
    t2 = timed_sweep(2)
    t2_spawn = timed_sweep(2, start_method="spawn")
    runs = {c: coupled_boundary(build_config(control=c), tol=0.05, report_run=False).simulations
            for c in ("off", "on")}
    res = {
        "bare_step_us": step["bare_step_us"],
        "coupled_step_us": step["coupled_step_us"],
        "coupled_over_bare_step_ratio": step["coupled_over_bare_step_ratio"],
        "counter_rotating_step_ratio": counter["coupled_over_bare_step_ratio"],
        "nacelle_arithmetic_us": step["nacelle_arithmetic_us"],
        "property_io_us": step["property_io_us"],
        "floor_ratio": step["floor_ratio"],
        "sweep_41_speeds_1_worker_s": t1,
        "sweep_41_speeds_2_workers_s": t2,
        "sweep_speedup_2_workers": t1 / t2,
        "sweep_start_method": resolve_start_method(),
        "sweep_speedup_2_spawned_workers": t1 / t2_spawn,
        "boundary_search_runs": runs["off"],
        "boundary_search_runs_closed_loop": runs["on"],
        "peak_rss_after_5_cases_mib": _RSS[4],
        "peak_rss_after_41_cases_mib": _RSS[-1],
    }
    emit(res, args.json)


if __name__ == "__main__":
    main()

"""Real-air runs: the whole run loop against the bare JSBSim step, disturbed against undisturbed, and
the wall time of one configuration's qualification, in one process run.

Run: ``python benchmarks/bench_realair.py [--seconds S] [--repeat N] [--qualification] [--json]``.

* ``run_loop_over_bare_step_ratio``: :meth:`pyjsb_whirl.jsb.simulation.Simulation.run`
  (the coupling, the log row and its checks, the FCS, the doublet) per step,
  over the bare ``fdm.run()`` of the same trimmed aircraft, 45 m/s closed
  loop (default controller);
* ``disturbed_over_undisturbed_step_ratio``: the same run with moderate
  turbulence and a 3 m/s vertical gust, and the pilot, over the run without
  them;
* ``qualification_wall_s`` (with ``--qualification``): the default spec's
  qualification of the open loop with 2 workers, from the small-signal
  boundary (``flutter --model coupled --qualify moderate`` less its
  small-signal search).

Ratios are formed within a round, the loops taking turns, and the median taken.
The run loop is the compiled one when numba is there (``path``; ``PYJSB_WHIRL_JIT=0``
for the pure-Python loop); its compilation, or the load of numba's cache, is
done once before the rounds and timed on its own (``jit_load_s``: the first
coupled run of a process pays it).
"""
from __future__ import annotations

from pyjsb_whirl.core.processes import limit_blas_threads

limit_blas_threads()        # this is where the process starts: one BLAS thread, before numpy loads

import argparse
import statistics
import time

from pyjsb_whirl.core import fastkernel
from pyjsb_whirl.core.options import RunOptions
from pyjsb_whirl.study.api import config
from pyjsb_whirl.jsb.simulation import Simulation
from report import emit                        # same folder

SPEED = 45.0


def _trimmed(cfg, options):
    sim = Simulation.from_speed(SPEED, cfg.nacelle, options, cfg.gains)
    sim.trim()
    sim.close_loop()
    return sim


def _bare_us(cfg, options, steps: int) -> float:
    fdm = _trimmed(cfg, options).fdm
    t = time.perf_counter()
    for _ in range(steps):
        fdm.run()
    return (time.perf_counter() - t) / steps * 1e6


def _run_us(cfg, options) -> float:
    sim = _trimmed(cfg, options)
    t = time.perf_counter()
    res = sim.run()
    return (time.perf_counter() - t) / max(len(res.log) - 1, 1) * 1e6


def measure(seconds: float = 10.0, repeat: int = 5) -> dict:
    t = time.perf_counter()
    compiled = fastkernel.load() is not None        # numba's compilation or cache, once per process
    jit = {"path": "compiled" if compiled else "pure-python", "jit_load_s": time.perf_counter() - t}
    cfg = config(control="on")
    quiet = cfg.options.replace(t_end=seconds)
    loud = quiet.replace(turbulence="moderate", turbulence_s=seconds, gust_mps=3.0, pilot="hold")
    steps = int(round(seconds / quiet.dt))
    rounds = []
    for _ in range(repeat):
        b = _bare_us(cfg, quiet, steps)
        q = _run_us(cfg, quiet)
        d = _run_us(cfg, loud)
        rounds.append((b, q, d, q / b, d / q))
    b, q, d, loop_ratio, disturbed_ratio = (statistics.median(c) for c in zip(*rounds))
    return {**jit, "bare_step_us": b, "run_loop_step_us": q, "disturbed_run_step_us": d,
            "run_loop_over_bare_step_ratio": loop_ratio, "disturbed_over_undisturbed_step_ratio": disturbed_ratio}


def qualification_wall_s(workers: int = 2) -> dict:
    from pyjsb_whirl.study.experiment import coupled_boundary
    from pyjsb_whirl.study.qualify import qualified_speed
    cfg = config()
    upper = coupled_boundary(cfg, report_run=False).critical_speed_mps
    t = time.perf_counter()
    q = qualified_speed(cfg, "moderate", upper=upper, workers=workers)
    return {"qualification_wall_s": time.perf_counter() - t, "qualification_runs": q["runs"],
            "qualified_critical_speed_mps": q["qualified_critical_speed_mps"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--qualification", action="store_true", help="also time one qualification (minutes)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res = measure(args.seconds, args.repeat)
    if args.qualification:
        res.update(qualification_wall_s())
    emit(res, args.json)


if __name__ == "__main__":
    main()

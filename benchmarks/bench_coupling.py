"""Coupled step vs bare JSBSim step on the same aircraft, in one process run.

Run: ``python benchmarks/bench_coupling.py [--steps N] [--json]``. Both loops
fly the trimmed whirl12 at 35 m/s (below flutter) with the FCS system loaded;
"bare" calls ``fdm.run()`` only, "coupled" adds both nacelles (properties,
hub loads, external reactions, RK4). Prints microseconds per step and the ratio.
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from pyjsb_whirl.coupling import WhirlCoupling
from pyjsb_whirl.options import RunOptions
from pyjsb_whirl.params import NacelleParams
from pyjsb_whirl.run import level_flight, match_density, trim


def trimmed(options: RunOptions):
    fdm = level_flight(35.0, options.altitude_m, options.dt)
    match_density(fdm, NacelleParams().rho)
    coupling = WhirlCoupling(fdm, NacelleParams(), options)
    trim(fdm, coupling)
    return fdm, coupling


def per_step_us(loop, steps: int, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        loop(steps)
        times.append((time.perf_counter() - t) / steps * 1e6)
    return statistics.median(times)


def measure(steps: int = 2000, repeat: int = 5) -> dict:
    """Median microseconds per step, bare and coupled, and their ratio."""
    options = RunOptions()
    fdm_b, _ = trimmed(options)
    fdm_c, coupling = trimmed(options)

    def bare(n):
        for _ in range(n):
            fdm_b.run()

    def coupled(n):
        state = coupling.base_motion()
        for _ in range(n):
            coupling.apply_loads(state)
            fdm_c.run()
            state_end = coupling.base_motion()
            coupling.advance(state, state_end)
            state = state_end

    b = per_step_us(bare, steps, repeat)
    c = per_step_us(coupled, steps, repeat)
    return {"bare_step_us": b, "coupled_step_us": c, "coupled_over_bare_step_ratio": c / b,
            "bare_steps_per_s": 1e6 / b, "coupled_steps_per_s": 1e6 / c}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res = measure(args.steps, args.repeat)
    if args.json:
        print(json.dumps(res))
    else:
        for k, v in res.items():
            print(f"{k:32s} {v:10.2f}")


if __name__ == "__main__":
    main()

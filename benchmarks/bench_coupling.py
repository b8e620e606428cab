"""Coupled step vs bare JSBSim step on the same aircraft, in one process run.

Run: ``python benchmarks/bench_coupling.py [--steps N] [--json]``. Both loops
fly the trimmed whirl12 at 35 m/s (below flutter) with the FCS system loaded;
"bare" calls ``fdm.run()`` only, "coupled" adds both nacelles (properties,
hub loads, external reactions, RK4). Prints microseconds per step and the ratio,
and the floor of a coupled step (:func:`floor_parts`).
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from pyjsb_whirl.coupling import WhirlCoupling
from pyjsb_whirl.kernel import advance_and_outputs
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


def measure(steps: int = 2000, repeat: int = 5, options: RunOptions | None = None) -> dict:
    """Median microseconds per step, bare and coupled, and their ratio."""
    options = options or RunOptions()
    fdm_b, _ = trimmed(options)
    fdm_c, coupling = trimmed(options)

    def bare(n):
        for _ in range(n):
            fdm_b.run()

    def coupled(n):
        state = coupling.base_motion()
        coupling.apply_loads(state)
        for _ in range(n):
            fdm_c.run()
            state = coupling.step(state)

    b = per_step_us(bare, steps, repeat)
    c = per_step_us(coupled, steps, repeat)
    kernel, io = floor_parts(coupling, steps * repeat)
    return {"bare_step_us": b, "coupled_step_us": c, "coupled_over_bare_step_ratio": c / b,
            "bare_steps_per_s": 1e6 / b, "coupled_steps_per_s": 1e6 / c,
            "nacelle_arithmetic_us": kernel, "property_io_us": io,
            "floor_ratio": (b + kernel + io) / b}


def floor_parts(coupling, n: int) -> tuple[float, float]:
    """What a step cannot do without, in microseconds: the arithmetic and the property traffic.

    Arithmetic: the kernel call of one coupled step per distinct nacelle
    (:func:`pyjsb_whirl.kernel.advance_and_outputs`: RK4, hub coefficients,
    loads, mid-step rates, eq 23, gyroscopic moment; twin nacelles are
    computed once). Property traffic: one call of every getter and setter a
    coupled step uses. The bare step plus these two is the least a coupled
    step can cost with this kernel, whatever the glue around them.
    """
    state = coupling.base_motion()
    dt = coupling.options.dt
    flags = coupling._flags
    calls = [(coupling.consts[i], state.coef[i], coupling.x[i], state.base[i])
             for i in ((0,) if coupling._twins else (0, 1))]

    def arithmetic():
        for k, c, x, b in calls:
            advance_and_outputs(k, c, x, b, dt, 35.0, 1.2, b[0], b[1], b[3], b[4], 0.0, 0.0, 0.0, 5.0, *flags)

    getters = [*coupling._flow_in, *coupling._thrust]
    if coupling.options.rotor_gyro:
        getters += list(coupling._gyro_in)
    setters = coupling._out_both

    def traffic():
        for g in getters:
            g()
        for s in setters:
            s(0.0)

    t = time.perf_counter()
    for _ in range(n):
        arithmetic()
    t_kernel = (time.perf_counter() - t) / n * 1e6
    t = time.perf_counter()
    for _ in range(n):
        traffic()
    t_io = (time.perf_counter() - t) / n * 1e6
    coupling.apply_loads(state)          # the zeros written above are not the loads
    return t_kernel, t_io


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rotation", choices=("co", "counter"), default="co",
                    help="counter: the two nacelles differ and are integrated separately")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res = measure(args.steps, args.repeat, RunOptions(rotation=args.rotation))
    if args.json:
        print(json.dumps(res))
    else:
        for k, v in res.items():
            print(f"{k:32s} {v:10.2f}" if isinstance(v, float) else f"{k:32s} {v:>10}")


if __name__ == "__main__":
    main()

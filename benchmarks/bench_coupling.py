"""Coupled step vs bare JSBSim step on the same aircraft, in one process run.

Run: ``python benchmarks/bench_coupling.py [--steps N] [--json]``. Both loops
fly the trimmed whirl12 at 35 m/s (below flutter) with the FCS system loaded;
"bare" calls ``fdm.run()`` only, "coupled" adds both nacelles (properties,
hub loads, external reactions, RK4). Prints microseconds per step and the ratio,
and the floor of a coupled step in CPython (:func:`floor_parts`).
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from pyjsb_whirl.coupling import (LBF_PER_N, LBFFT_PER_NM, WhirlCoupling, _magnitude_direction,
                                  airframe_loads, rotor_gyro_moment)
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
        for _ in range(n):
            coupling.apply_loads(state)
            fdm_c.run()
            state_end = coupling.base_motion()
            coupling.advance(state, state_end)
            state = state_end

    b = per_step_us(bare, steps, repeat)
    c = per_step_us(coupled, steps, repeat)
    kernel, io = floor_parts(coupling, steps * repeat)
    return {"bare_step_us": b, "coupled_step_us": c, "coupled_over_bare_step_ratio": c / b,
            "bare_steps_per_s": 1e6 / b, "coupled_steps_per_s": 1e6 / c,
            "nacelle_arithmetic_us": kernel, "property_io_us": io,
            "python_floor_ratio": (b + kernel + io) / b}


def floor_parts(coupling, n: int) -> tuple[float, float]:
    """What a step cannot do without, in microseconds: the arithmetic and the property traffic.

    Arithmetic: the physics calls of one coupled step: hub coefficients once
    per distinct rotor; loads, acceleration, eq 23's rotation to body axes,
    the rotor's gyroscopic moment and RK4 step once per distinct nacelle
    (twin nacelles are computed once). Property traffic: one call of
    every getter and setter a coupled step uses. The bare step plus these two
    is the least a coupled step can cost in CPython, whatever the glue around them.
    """
    state = coupling.base_motion()
    dt = coupling.options.dt
    nacelles = [(coupling.kernels[i], coupling.x[i], state.coef[i], state.base[i])
                for i in ((0,) if coupling._twins else (0, 1))]
    rotors = [coupling.kernels[0]] if coupling._same_rotor else list(coupling.kernels)

    def arithmetic():
        for kern in rotors:
            kern.coefficients(state.speed, state.rho)
        for kern, x, c, base in nacelles:
            fy, fz, _, _, mth, mps = kern.loads(c, x, base)
            kern.acceleration(c, x, base)
            force, moment = airframe_loads(x[0], x[1], fy, fz, mth, mps, 5.0)      # eq 23
            rotor_gyro_moment(kern.params, 0.01, 0.02, 0.03)
            _magnitude_direction(force, LBF_PER_N)
            _magnitude_direction(moment, LBFFT_PER_NM)
            kern.step(c, x, dt, base)

    getters = [*coupling._flow_in, *coupling._thrust]
    if coupling.options.rotor_gyro:
        getters += list(coupling._gyro_in)
    setters = [s for side in coupling._out for s in side]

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
            print(f"{k:32s} {v:10.2f}")


if __name__ == "__main__":
    main()

"""Coupled step vs bare JSBSim step on the same aircraft, in one process run.

Run: ``python benchmarks/bench_coupling.py [--steps N] [--json]``. Both loops
fly the trimmed whirl12 at 35 m/s (below flutter) with the FCS system loaded;
"bare" calls ``fdm.run()`` only, "coupled" adds both nacelles (properties,
hub loads, external reactions, RK4) by the pure-Python kernel
(:meth:`WhirlCoupling.step <pyjsb_whirl.jsb.coupling.WhirlCoupling.step>`),
"compiled" (with numba) the same step and the log row in one compiled call
(:class:`pyjsb_whirl.jsb.coupling.CompiledStep`, the run loop's). Prints
microseconds per step and the ratios, and the floor of a pure-Python coupled
step (:func:`floor_loops`).
"""
from __future__ import annotations

from pyjsb_whirl.core.processes import limit_blas_threads

limit_blas_threads()        # this is where the process starts: one BLAS thread, before numpy loads

import argparse
import math
import statistics
import time

import numpy as np

from pyjsb_whirl.core import fastkernel
from pyjsb_whirl.core.kernel import NO_MEMORY, advance_and_outputs, coefficients
from pyjsb_whirl.core.options import RunOptions
from pyjsb_whirl.core.params import NacelleParams
from pyjsb_whirl.jsb.coupling import log_columns
from pyjsb_whirl.jsb.simulation import Simulation
from report import emit                        # same folder


def trimmed(options: RunOptions):
    sim = Simulation.from_speed(35.0, NacelleParams(), options)
    sim.trim()
    return sim.fdm, sim.coupling


def _us_per_call(loop, n: int) -> float:
    t = time.perf_counter()
    loop(n)
    return (time.perf_counter() - t) / n * 1e6


def measure(steps: int = 2000, repeat: int = 9, options: RunOptions | None = None) -> dict:
    """Microseconds per step, bare, coupled and compiled, the ratios, and the floor of a coupled step.

    The four loops take turns, ``repeat`` rounds of ``steps`` each, and every
    ratio is formed within a round before the median is taken, so that a
    slow spell of the machine does not fall on one loop only.
    """
    options = options or RunOptions()
    fdm_b, _ = trimmed(options)
    fdm_c, coupling = trimmed(options)
    state = coupling.base_motion()
    coupling.apply_loads(state)

    def bare(n):
        for _ in range(n):
            fdm_b.run()

    def coupled(n):
        nonlocal state
        for _ in range(n):
            fdm_c.run()
            state = coupling.step(state)

    fast = None
    if fastkernel.load() is not None:
        fdm_f, coupling_f = trimmed(options)
        state_f = coupling_f.base_motion()
        coupling_f.apply_loads(state_f)
        rows = np.empty((2, len(log_columns(coupling_f.names))), order="F")     # the log is column-major
        fast = coupling_f.compiled(state_f, rows, math.inf)

        def compiled(n):
            for _ in range(n):
                fdm_f.run()
                fast.step(1)

    arithmetic, traffic = floor_loops(coupling, state)
    rounds = []
    for _ in range(repeat):
        b, c = _us_per_call(bare, steps), _us_per_call(coupled, steps)
        f = _us_per_call(compiled, steps) if fast is not None else math.nan
        k, io = _us_per_call(arithmetic, steps), _us_per_call(traffic, steps)
        coupling.apply_loads(state)          # the zeros the traffic loop wrote are not the loads
        rounds.append((b, c, c / b, f, f / b, k, io, (b + k + io) / b))
    b, c, ratio, f, f_ratio, k, io, floor = (statistics.median(col) for col in zip(*rounds))
    return {"bare_step_us": b, "coupled_step_us": c, "coupled_over_bare_step_ratio": ratio,
            "compiled_step_us": f, "compiled_over_bare_step_ratio": f_ratio,
            "bare_steps_per_s": 1e6 / b, "coupled_steps_per_s": 1e6 / c,
            "nacelle_arithmetic_us": k, "property_io_us": io, "floor_ratio": floor}


def floor_loops(coupling, state):
    """What a step cannot do without: loops of the arithmetic and of the property traffic.

    Arithmetic: the kernel calls of one coupled step: hub coefficients per
    distinct rotor, :func:`pyjsb_whirl.core.kernel.advance_and_outputs` (RK4,
    loads, mid-step rates, eq 23, gyroscopic moment) per nacelle. Property traffic: one call of every getter and setter a
    coupled step uses. The bare step plus these two is the least a coupled
    step can cost with this kernel, whatever the glue around them.
    """
    dt = coupling.options.dt
    flags = (*coupling._flags, coupling._predict)
    calls = [(coupling.consts[i], state.coef[i], coupling.x[i], state.channels[i])
             for i in range(len(coupling.sites))]
    rotors = [coupling.consts[j] for j in sorted(set(coupling._rotor_of))]
    getters = [*coupling._flow_in, *coupling._thrust]
    if coupling.options.flow == "local":
        getters += list(coupling._local_in)
    setters = [s for out in coupling._out for s in out]

    def arithmetic(n):
        for _ in range(n):
            for k in rotors:
                coefficients(k, 35.0, 1.2)
            for k, c, x, ch in calls:
                rd = (ch[0], ch[1], ch[3], ch[4], ch[5], ch[6], ch[7], ch[9], ch[10], ch[11])
                advance_and_outputs(k, c, x, ch, dt, c, rd, 5.0, *flags, NO_MEMORY)

    def traffic(n):
        for _ in range(n):
            for g in getters:
                g()
            for s in setters:
                s(0.0)

    return arithmetic, traffic


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--rotation", choices=("co", "counter"), default="co",
                    help="counter: the two nacelles differ and are integrated separately")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res = measure(args.steps, args.repeat, RunOptions(rotation=args.rotation))
    emit(res, args.json)


if __name__ == "__main__":
    main()

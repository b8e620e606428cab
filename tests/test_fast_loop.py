"""The compiled run loop (core/fastkernel.py, numba) against the pure-Python reference path, bit for bit.

The reference is kernel.py (``tests/test_kernel.py`` checks it against
nacelle.py) and the run loop of :meth:`pyjsb_whirl.jsb.simulation.Simulation.run`
with ``PYJSB_WHIRL_JIT=0``. fastkernel.py restates the kernel operation for
operation: its functions, run as Python and compiled, must return exactly
the kernel's floats, and whole runs exactly the same flight logs.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

from pyjsb_whirl.core import fastkernel, kernel
from pyjsb_whirl.core.params import NacelleParams
from pyjsb_whirl.jsb.simulation import simulate_speed
from pyjsb_whirl.study.api import config

numba = pytest.importorskip("numba")          # a dependency; without it only the pure path exists

FORMS = ("kinematic", "paper")
DT = 0.0025


@pytest.fixture(scope="module")
def jit():
    """The compiled functions by name (compiled, or loaded from numba's cache, once per process)."""
    assert fastkernel.load() is not None, "numba is installed: the compiled path must be taken"
    return fastkernel.compiled


def _cases():
    rng = np.random.default_rng(11)
    params = [NacelleParams(), NacelleParams(sense=-1),
              NacelleParams().replace(k_psi=9.0, c_psi=0.03, pivot_ratio=0.4, i_x=2e-4, omega=250.0)]
    for p in params:
        for form in FORMS:
            for speed in (0.0, 37.3, 52.0, 1000.0):          # hover, the flutter range, lambda > 4 (series)
                k = kernel.constants(p, form)
                for _ in range(3):
                    x = tuple(map(float, rng.normal(size=4) * [0.02, 0.02, 0.8, 0.8]))
                    ch = tuple(map(float, rng.normal(size=12) * ([0.05, 0.5, 20.0, 0.3, 5.0, 0.01] * 2)))
                    rd = tuple(c + float(rng.normal()) * 1e-3 for c in (ch[0], ch[1], ch[3], ch[4], ch[5],
                                                                 ch[6], ch[7], ch[9], ch[10], ch[11]))
                    yield k, speed, float(rng.uniform(0.9, 1.3)), x, ch, rd


def _same(a, b):
    """Bit for bit (floats by their bytes: -0.0 is not 0.0)."""
    return np.array(a, dtype=np.float64).tobytes() == np.array(b, dtype=np.float64).tobytes()


#: a predicted coupling's memory of a step before (kernel.MEMORY_NAMES), held
MEMORY = (1.5, -2.5, 0.25, 0.125, -0.75, 0.5, 1.0)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "numba"])
def test_restated_functions_return_the_kernels_floats(compiled, jit):
    f = jit if compiled else vars(fastkernel)
    for k, speed, rho, x, ch, rd in _cases():
        c = kernel.coefficients(k, speed, rho)
        assert _same(f["coefficients"](k, speed, rho), c)
        c_end = kernel.coefficients(k, speed * 1.01, rho)
        x1, ch1 = f["advance"](k, c, x, ch, DT, rd)
        assert _same(x1 + ch1, kernel.advance(k, c, x, ch, DT, rd))
        for mount in (False, True):
            for tilt in (False, True):
                for gyro in (False, True):
                    for predict, mem in ((False, MEMORY), (True, kernel.NO_MEMORY), (True, MEMORY)):
                        args = (k, c_end, x1, ch1, DT, 21.5, mount, tilt, gyro, 0.2248, 0.7376, predict, mem)
                        loads, signals, memory = f["outputs"](*args)
                        assert _same(loads + signals + memory, kernel.outputs(*args))
        assert _same(f["magnitude_direction"](0.0, 0.0, 0.0, 2.0), kernel.magnitude_direction(0.0, 0.0, 0.0, 2.0))


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "numba"])
def test_the_three_series_at_once_are_the_three_calls(compiled, jit):
    from pyjsb_whirl.core.aero import _moment_series
    f = (jit if compiled else vars(fastkernel))["moment_series"]
    for lam in (4.0001, 5.3, 17.0, 1e3):
        assert _same(f(lam), [_moment_series(m, lam) for m in (0, 2, 4)])


def test_nan_speed_gives_the_kernels_nan_coefficients(jit):
    """JSBSim's airspeed gone NaN: Python's max(nan, 0.0) keeps the NaN, and so must the compiled path."""
    k = kernel.constants(NacelleParams())
    assert np.isnan(kernel.coefficients(k, math.nan, 1.2)).all()
    assert np.isnan(jit["coefficients"](k, math.nan, 1.2)).all()


# ---- whole runs: the compiled loop and the pure-Python loop, the same logs -------------------------------

RUNS = {
    "open loop": {},
    "control on": {"control": "on"},
    "counter-rotating": {"rotation": "counter"},
    "paper form, aircraft flow": {"base_motion": "paper", "flow": "aircraft"},
    "mount load path": {"load_path": "mount"},
    "gust": {"excitation": "none", "gust_mps": 2.0},
    "turbulence, pilot": {"turbulence": "light", "pilot": "hold"},
    "lateral gust, control on, one side": {"control": "on", "excitation": "left", "gust_mps": 2.0,
                                           "gust_direction": "lateral", "t_end": 3.0},
    "aileron pulse through the pilot": {"control": "on", "excitation": "none", "pulse_surface": "aileron",
                                        "pulse_deg": 1.0, "pilot": "hold", "t_end": 3.0},
    "sharp gust down, aircraft flow, pilot": {"control": "on", "excitation": "none", "gust_mps": -2.0,
                                              "gust_shape": "sharp", "flow": "aircraft", "pilot": "hold",
                                              "t_end": 3.0},
}


def _run(settings):
    cfg = config(**settings)
    return simulate_speed(45.0, cfg.nacelle, cfg.options, cfg.gains)


@pytest.mark.parametrize("name", list(RUNS))
def test_compiled_run_logs_equal_the_pure_python_runs(name, jit, monkeypatch):
    fast = _run(RUNS[name])
    monkeypatch.setenv(fastkernel.JIT_ENV, "0")
    assert fastkernel.load() is None
    pure = _run(RUNS[name])
    assert fast.log.shape == pure.log.shape and len(pure.log) > 400
    assert np.array_equal(fast.log, pure.log)
    assert _same(fast.log, pure.log)
    assert (fast.diverged, fast.reason) == (pure.diverged, pure.reason)


def test_both_paths_stop_at_a_non_finite_state_alike(jit, monkeypatch):
    """JSBSim's airspeed gone NaN at 0.5 s: the same log, the same reason."""
    from pyjsb_whirl.jsb import coupling
    real = coupling.WhirlCoupling.__init__

    def init(self, *args, **kwargs):
        real(self, *args, **kwargs)
        vt, clock = self._getters["vt"], self._getters["t"]
        self._getters["vt"] = nan_vt = lambda: math.nan if clock() >= 0.5 else vt()
        self._flow_in = (nan_vt, *self._flow_in[1:])           # the pure path's getter of it

    monkeypatch.setattr(coupling.WhirlCoupling, "__init__", init)
    fast = _run({"control": "on", "t_end": 1.0, "doublet_start_s": 0.2})
    monkeypatch.setenv(fastkernel.JIT_ENV, "0")
    pure = _run({"control": "on", "t_end": 1.0, "doublet_start_s": 0.2})
    assert fast.reason == pure.reason == "non-finite state" and len(pure.log) == 200
    assert _same(fast.log, pure.log)


# ---- the switches, the fallback, the cache, the workers ------------------------------------------------

def _python(code: str, env=None) -> subprocess.CompletedProcess:
    import os
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                          env={**os.environ, **(env or {})})


DIGEST = ("import hashlib, sys\n"
          "from pyjsb_whirl.study.api import config\n"
          "from pyjsb_whirl.jsb.simulation import simulate_speed\n"
          "from pyjsb_whirl.core import fastkernel\n"
          "cfg = config(control='on', t_end=1.5)\n"
          "r = simulate_speed(45.0, cfg.nacelle, cfg.options, cfg.gains)\n"
          "nb = sys.modules.get('numba')\n"
          "print(fastkernel.load() is not None, nb is not None, hashlib.sha256(r.log.tobytes()).hexdigest(),\n"
          "      nb and nb.core.registry.cpu_target.target_context.codegen().magic_tuple()[1])\n")


def test_without_numba_the_pure_path_is_taken_and_logs_the_same(jit):
    """numba missing (its import fails): no error, the pure path, the compiled path's log."""
    fast = _python(DIGEST)
    pure = _python("import sys; sys.modules['numba'] = None\n" + DIGEST)
    assert fast.returncode == 0 and pure.returncode == 0, fast.stderr + pure.stderr
    f, p = fast.stdout.split(), pure.stdout.split()
    assert f[:2] == ["True", "True"] and p[:2] == ["False", "False"]
    assert f[2] == p[2]
    assert f[3] == "generic"            # compiled for the baseline CPU (fastkernel._baseline_cpu)


def test_commands_that_run_no_simulation_import_no_numba():
    code = ("import sys, io, contextlib\n"
            "from pyjsb_whirl.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    for args in (['--help'], ['flutter', '--model', 'isolated', '--json']):\n"
            "        try:\n"
            "            main(args)\n"
            "        except SystemExit:\n"
            "            pass\n"
            "print('numba' in sys.modules)\n")
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["False"]


def test_no_writable_cache_location_warns_and_compiles_for_the_process(monkeypatch):
    """numba refuses cache=True when no cache location is writable; the kernel is then compiled uncached."""
    from numba.core import caching
    monkeypatch.setattr(caching.config, "CACHE_DIR", "/dev/null/not-a-directory")
    monkeypatch.setattr(caching.CacheImpl, "_locator_classes", [caching.UserProvidedCacheLocator])
    calls = []

    def build(nb, cache):
        calls.append(cache)
        if cache:               # what numba raises at cache=True there (compiling the kernel would take seconds)
            nb.njit(cache=True)(lambda v: v)
        return "uncached"
    monkeypatch.setattr(fastkernel, "_build", build)
    with pytest.warns(RuntimeWarning, match="cannot cache"):
        assert fastkernel._compile() == "uncached"
    assert calls == [True, False]


def test_jit_switch_is_read_at_every_run(jit, monkeypatch):
    monkeypatch.setenv(fastkernel.JIT_ENV, "0")
    assert fastkernel.load() is None and not fastkernel.enabled()
    monkeypatch.setenv(fastkernel.JIT_ENV, "1")
    assert fastkernel.load() is not None and fastkernel.enabled()


def test_forked_workers_run_the_compiled_loop(jit):
    from pyjsb_whirl.core.processes import ordered_map, worker_pool
    here = _digest_run(40.0)
    with worker_pool(2, "fork") as pool:
        there = ordered_map(pool, _digest_run, [(40.0,), (40.0,)])
    assert there == [here, here]


def _digest_run(speed):
    import hashlib
    cfg = config(control="on", t_end=1.5)
    r = simulate_speed(speed, cfg.nacelle, cfg.options, cfg.gains)
    return fastkernel.load() is not None, hashlib.sha256(r.log.tobytes()).hexdigest()


def test_workers_forked_before_any_run_load_the_kernel_themselves(jit):
    code = ("import hashlib, sys\n"
            "from pyjsb_whirl.study.api import config\n"
            "from pyjsb_whirl.jsb.simulation import simulate_speed\n"
            "from pyjsb_whirl.core import fastkernel\n"
            "from pyjsb_whirl.core.processes import ordered_map, worker_pool\n"
            "def run(speed):\n"
            "    cfg = config(control='on', t_end=1.5)\n"
            "    r = simulate_speed(speed, cfg.nacelle, cfg.options, cfg.gains)\n"
            "    return fastkernel.load() is not None, hashlib.sha256(r.log.tobytes()).hexdigest()\n"
            "if __name__ == '__main__':\n"
            "    with worker_pool(2, 'fork') as pool:\n"
            "        out = ordered_map(pool, run, [(40.0,), (40.0,)])\n"
            "    print(sys.modules.get('numba') is not None, *(f'{a} {b}' for a, b in out))\n")
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr
    here = _digest_run(40.0)
    assert proc.stdout.split() == ["False", *map(str, here), *map(str, here)]


def test_arrays_the_entry_point_cannot_check_are_refused():
    """load() returns the compiled signature's entry point, which reads arrays as they come: check_arrays
    refuses what it could misread."""
    ns = 2
    good = dict(S=np.zeros((ns, fastkernel.S_COLUMNS)), P=np.zeros(len(fastkernel.P_NAMES)),
                PIL=np.zeros(fastkernel.PIL_THR0 + ns), G=np.zeros(len(fastkernel.G_NAMES)), OUT=np.zeros(16 * ns),
                rows=np.zeros((3, 39), order="F"))
    fastkernel.check_arrays(**good)
    for name, bad in (("rows", np.zeros((3, 78), order="F")[:, ::2]), ("rows", np.zeros((3, 39))),
                      ("S", np.zeros((ns, fastkernel.S_COLUMNS), np.float32)),
                      ("OUT", np.zeros((2, 16))), ("P", np.zeros(3))):
        with pytest.raises(ValueError):
            fastkernel.check_arrays(**{**good, name: bad})

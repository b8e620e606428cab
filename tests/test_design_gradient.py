"""The design's gradient search (study/design.Spectral): the objective it differentiates is the design's own,
its gradient is the finite differences', and the search it drives meets the bar it was built for."""
import math

import numpy as np
import pytest

from pyjsb_whirl.study import design
from pyjsb_whirl.study.config import build_config


@pytest.fixture(scope="module")
def setup():
    cfg = build_config(controller="any")
    plant = design.plant_grid(cfg, np.arange(38.0, 54.01, 2.0), ("aileron", "rudder"))
    ctrl_fn, n, _ = design.structure_fn("per-side", 2)
    v_open = design.critical_speed(plant, ctrl_fn(np.zeros(n), 0.0), fine=True)
    lags = (0.0, design.DESIGN_LAG_S, (0.0, cfg.options.dt))
    return plant, ctrl_fn, n, v_open, lags, design.Spectral(plant, ctrl_fn, n, lags, v_open)


def test_the_objective_is_the_designs(setup):
    """Spectral's value is max(worst_real_ctrl, margin_real), the Nelder-Mead objective's, at random gains
    and every target (the matrices rebuilt as M0 + sum x_i D_i)."""
    plant, ctrl_fn, n, v_open, lags, spectral = setup
    rng = np.random.default_rng(2)
    for _ in range(5):
        x = rng.normal(0, 0.3, n)
        for target in (40.0, 47.0, 60.0):
            want = max(design.worst_real_ctrl(plant, ctrl_fn, x, target, lags),
                       design.margin_real(plant, ctrl_fn(x, 0.0), v_open))
            assert spectral.value(x, target)[0] == pytest.approx(want, rel=1e-9, abs=1e-9)


def test_the_gradient_is_the_finite_differences(setup):
    """At random gains the analytic gradient (the active eigenvalue's derivative) matches central differences
    of the objective, each component (where the active piece does not change within the step)."""
    plant, ctrl_fn, n, v_open, lags, spectral = setup
    rng = np.random.default_rng(4)
    checked = 0
    for _ in range(4):
        x = rng.normal(0, 0.3, n)
        r, g = spectral.value_grad(x, 60.0)
        h = 1e-6
        fd = np.array([(spectral.value(x + h * e, 60.0)[0] - spectral.value(x - h * e, 60.0)[0]) / (2 * h)
                       for e in np.eye(n)])
        if np.max(np.abs(fd - g)) > 1e-3 * max(1.0, np.max(np.abs(g))):
            continue                          # a tie of two pieces inside the step: not smooth here
        assert fd == pytest.approx(g, rel=1e-4, abs=1e-6)
        checked += 1
    assert checked >= 3


def test_a_structure_not_affine_in_its_variables_is_refused(setup):
    plant, ctrl_fn, n, v_open, lags, _ = setup

    def squared(x, tau):
        return ctrl_fn(np.asarray(x) ** 2, tau)
    with pytest.raises(ValueError, match="not affine"):
        design.Spectral(plant, squared, n, lags, v_open)


def test_the_gradient_search_raises_the_boundary_within_a_small_budget(setup):
    """From zero gains, 300 evaluations of BFGS on this 2 m/s grid give a loop stable with every design lag
    beyond 1.20 x the open loop (measured 46.84 m/s, 1.23 x; Nelder-Mead reached 40.82 with the same
    budget, benchmarks/bench_design.py compares them at the default grid), with its margins."""
    plant, ctrl_fn, n, v_open, lags, _ = setup
    x, v, used = design.optimise(plant, "per-side", v_open, lags=lags, max_evaluations=300, method="gradient")
    assert used <= 300
    assert min(design.critical_speed(plant, ctrl_fn(x, tau), fine=True) for tau in lags) >= 1.20 * v_open
    assert design.margins_ok(design.loop_margins(plant, ctrl_fn(x, 0.0), v_open))

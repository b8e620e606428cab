"""The bound under the real-air rule (linear/bounds.py): the minimax variance of full-information control
against closed forms and brute force, and against a controller it must not be beaten by."""
import math

import numpy as np
import pytest

from pyjsb_whirl.linear import bounds


def scalar_variances(a, b, k):
    """x' = a x + b u + w, u = -k x, w unit white noise: (var x, var u), inf where unstable."""
    s = b * k - a
    if s <= 0:
        return math.inf, math.inf
    vx = 1.0 / (2.0 * s)
    return vx, k * k * vx


def brute_minimax(a, b, x_allow, u_allow):
    """min over static gains k of max(var x / X^2, var u / U^2), by a fine grid and a local refinement
    (for one state, full information, the optimal controllers are static gains)."""
    ks = np.linspace(a / b + 1e-6, a / b + 50.0, 200001)
    worst = [max(vx / x_allow ** 2, vu / u_allow ** 2) for vx, vu in (scalar_variances(a, b, k) for k in ks)]
    return float(np.min(worst))


@pytest.mark.parametrize("a, b, x_allow, u_allow", [(1.0, 1.0, 0.5, 2.0), (1.0, 2.0, 0.3, 1.0), (-0.5, 1.0, 0.4, 0.3)])
def test_scalar_minimax_is_the_brute_force_one(a, b, x_allow, u_allow):
    """One unstable (or stable) state: the dual's lower value and the LQR's worst channel both equal the
    brute-force minimax over every stabilising gain (the channels equalise: both constraints bind)."""
    mm = bounds.minimax_variance([[a]], [[b * u_allow]], [[1.0]], [[1.0 / x_allow]])
    want = brute_minimax(a, b, x_allow, u_allow)
    assert mm.lower == pytest.approx(want, rel=2e-4)
    assert mm.upper == pytest.approx(want, rel=2e-3)
    assert mm.lower <= mm.upper * (1 + 1e-9)
    # the controller found is a real one: its channel variances are the closed form's at its gain
    k = float(mm.gain[0, 0]) * u_allow
    vx, vu = scalar_variances(a, b, k)
    assert mm.variances == pytest.approx([vx / x_allow ** 2, vu / u_allow ** 2], rel=1e-6)


def test_two_independent_problems_take_the_worse_and_leave_the_other_inactive():
    """Two decoupled plants: the minimax is the larger of the two scalar minimaxes; the easier plant's
    channels are inactive (multipliers at the floor) and the primal still keeps them under the worst."""
    a1, a2 = 2.0, 0.2
    A = np.diag([a1, a2])
    B = np.diag([1.0, 1.0])                      # each input its own allowance 1
    Cz = np.diag([1.0 / 0.4, 1.0 / 0.4])
    mm = bounds.minimax_variance(A, B, np.eye(2), Cz)
    want = max(brute_minimax(a1, 1.0, 0.4, 1.0), brute_minimax(a2, 1.0, 0.4, 1.0))
    assert mm.lower == pytest.approx(want, rel=2e-4)
    assert mm.upper == pytest.approx(want, rel=2e-3)
    assert np.max(mm.variances) <= mm.upper * (1 + 1e-12)


def test_weak_duality_holds_for_every_gain_tried():
    """No stabilising gain of a random two-state plant does better than the lower value."""
    rng = np.random.default_rng(5)
    A = np.array([[0.3, 1.0], [-2.0, 0.1]])
    B = np.array([[0.0], [1.0]])
    G = np.eye(2)
    Cz = np.array([[1.0, 0.0], [0.0, 0.5]])
    mm = bounds.minimax_variance(A, B, G, Cz)
    from scipy.linalg import solve_continuous_lyapunov
    tried = 0
    for _ in range(400):
        K = rng.normal(scale=4.0, size=(1, 2))
        M = A - B @ K
        if np.max(np.linalg.eigvals(M).real) >= 0:
            continue
        P = solve_continuous_lyapunov(M, -G @ G.T)
        worst = max(np.max(np.diag(Cz @ P @ Cz.T)), float((K @ P @ K.T)[0, 0]))
        assert worst >= mm.lower * (1 - 1e-9)
        tried += 1
    assert tried > 50
    assert mm.gap <= 1e-3 * mm.upper


def test_bound_speed_interpolates_the_certified_ratio():
    rows = [{"speed_mps": 40.0, "worst_ratio_lower": 0.8, "worst_ratio": 0.9},
            {"speed_mps": 41.0, "worst_ratio_lower": 1.2, "worst_ratio": 1.3}]
    assert bounds.bound_speed(rows) == pytest.approx(40.5)
    assert bounds.bound_speed(rows[:1]) is None
    assert bounds.bound_speed([dict(rows[1])]) == 41.0


def test_the_shipped_loop_does_not_beat_the_bound():
    """The shipped per-side loop at 41 m/s in the qualification's turbulence (the Lyapunov RMS of its own
    closed loop, response_rms): its worst rule ratio is at or above the bound's certified least one, as
    every controller's must be; and the bound rises with speed."""
    from pyjsb_whirl.jsb import fcs
    from pyjsb_whirl.linear import assembly, controllers, gust_linear
    from pyjsb_whirl.study import design, qualify
    from pyjsb_whirl.study.config import build_config
    turb = gust_linear.Turbulence.of(design.REAL_AIR_LEVEL, qualify.TEST_ALTITUDE_M)
    rule = design.RealAir(turb)
    allow = (rule.angle_deg / rule.angle_factor, rule.rate_limit_deg_s / rule.rate_factor)
    cfg = build_config(control="on")
    model = assembly.linearize(cfg, 41.0)
    ctrl = controllers.controller(model.sites, {**fcs.declared_defaults(cfg.root), **cfg.gains}, cfg.options.dt)
    rms = gust_linear.response_rms(controllers.closed_loop(model, ctrl), 41.0, turb)
    shipped = max(max(math.degrees(rms[f"{s}_rad_rate"]) for s in ("aileron", "rudder")) / allow[1],
                  max(math.degrees(rms[f"{s}_{a}_rad"]) for s in ("left", "right") for a in ("theta", "psi")) / allow[0])
    rows = bounds.real_air_bound(cfg, [39.0, 41.0], turb, [allow])
    assert rows[1]["worst_ratio_lower"] <= shipped
    assert rows[0]["worst_ratio_lower"] < rows[1]["worst_ratio_lower"]
    for r in rows:
        assert r["worst_ratio_lower"] <= r["worst_ratio"] * (1 + 1e-9)
        assert r["regularisation_share"] < 1e-4

"""Outcome classification (decays / limit-cycle / diverges) on synthetic nacelle-angle records."""
import json
import math
import time

import numpy as np
import pytest

from pyjsb_whirl.ident.outcome import (FLOOR_DEG, LCO_RATE_1_S, OUTCOMES, Outcome, classify, envelope,
                                       needs_more)

DT = 0.0025                 # 400 Hz, as logged
WN = 55.0                   # whirl frequency, rad/s
T_FROM = 0.5                # the disturbance ended here, s


def record(duration, amp_deg, omega=WN, slow_deg=0.5, offset_deg=2.0, noise_deg=0.0, seed=0, phi=0.3):
    """Nacelle angle, rad: whirl ``amp_deg(t) cos(omega t + phi)`` + 3 rad/s airframe motion + trim + noise.

    ``amp_deg`` is a function of t (deg) or a number (steady amplitude).
    """
    t = np.arange(0.0, duration, DT)
    rng = np.random.default_rng(seed)
    a = amp_deg(t) if callable(amp_deg) else np.full_like(t, amp_deg)
    y = (a * np.cos(omega * t + phi) + slow_deg * np.sin(3.0 * t + 0.2) + offset_deg
         + noise_deg * rng.standard_normal(len(t)))
    return t, np.radians(y)


def mode(zeta, amp0_deg, wn=WN):
    """Envelope function and damped frequency of a linear mode."""
    return (lambda t: amp0_deg * np.exp(-zeta * wn * t)), wn * math.sqrt(1.0 - zeta * zeta)


def test_damped_mode_decays_at_its_rate():
    zeta = 0.02
    amp, wd = mode(zeta, 2.0)
    t, y = record(5.0, amp, omega=wd, noise_deg=1e-5)
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert o.outcome == "decays" and o.decided and not needs_more(o)
    assert o.growth_rate_1_s == pytest.approx(-zeta * WN, rel=0.10)
    lo, hi = o.growth_rate_ci_1_s
    assert lo < o.growth_rate_1_s < hi < -LCO_RATE_1_S
    assert o.amplitude_deg["left_theta"] > FLOOR_DEG        # decided by the slope, not by the floor
    assert o.frequency_rad_s == pytest.approx(wd, rel=0.02)
    assert math.isnan(o.t_diverged_s)
    assert o.window_s[0] >= T_FROM and o.window_s[1] <= t[-1]


def test_growing_mode_diverges_at_its_rate():
    zeta = -0.02
    amp, wd = mode(zeta, 0.01)
    t, y = record(5.0, amp, omega=wd, noise_deg=1e-4)
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert o.outcome == "diverges" and o.decided
    assert o.growth_rate_1_s == pytest.approx(-zeta * WN, rel=0.10)
    assert o.growth_rate_ci_1_s[0] > LCO_RATE_1_S
    assert math.isnan(o.t_diverged_s)                       # never reached the 10 deg bound


def test_steady_amplitude_is_a_limit_cycle():
    t, y = record(10.0, 0.3, omega=52.0, noise_deg=0.003, seed=1)        # 1 % noise
    o = classify(t, {"right_psi": y}, T_FROM, WN)
    assert o.outcome == "limit-cycle" and o.decided
    assert o.amplitude_deg["right_psi"] == pytest.approx(0.3, rel=0.05)
    assert o.frequency_rad_s == pytest.approx(52.0, rel=0.02)
    lo, hi = o.growth_rate_ci_1_s
    assert -LCO_RATE_1_S < lo <= hi < LCO_RATE_1_S


def test_grow_then_saturate_is_a_limit_cycle():
    """Van der Pol-like: growth at 1/s from 0.01 deg, saturating at 0.5 deg (the weakly nonlinear envelope)."""
    a_lc, a0, mu = 0.5, 0.01, 2.0         # VdP envelope: A = A_lc / sqrt(1 + (A_lc^2/A0^2 - 1) exp(-mu t))
    amp = lambda t: a_lc / np.sqrt(1.0 + (a_lc ** 2 / a0 ** 2 - 1.0) * np.exp(-mu * t))
    t, y = record(20.0, amp, noise_deg=0.002, seed=2)
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert o.outcome == "limit-cycle" and o.decided
    assert o.amplitude_deg["left_theta"] == pytest.approx(a_lc, rel=0.05)
    # its early growth would have been called a divergence (the fit must not straddle the knee)
    early = classify(t[t < 5.0], {"left_theta": y[t < 5.0]}, T_FROM, WN)
    assert early.outcome == "diverges"


def test_stopped_run_diverges_at_the_stop():
    amp, wd = mode(-0.05, 0.5)
    t, y = record(2.5, amp, omega=wd)
    t_stop = float(t[-1])
    o = classify(t, {"left_theta": y, "left_psi": 0.5 * y}, T_FROM, WN, diverged=True, t_stop=t_stop)
    assert o.outcome == "diverges" and o.decided
    assert o.t_diverged_s == t_stop
    assert o.growth_rate_1_s == pytest.approx(0.05 * WN, rel=0.10)


def test_envelope_crossing_the_bound_dates_the_divergence():
    amp, wd = mode(-0.05, 0.5)                       # 0.5 deg * exp(2.75 t): 10 deg at t = 1.09 s
    t, y = record(2.5, amp, omega=wd)
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert o.outcome == "diverges"
    assert o.t_diverged_s == pytest.approx(math.log(20.0) / (0.05 * WN), abs=0.05)


def slow_growth(duration, sigma=0.08):
    """A whirl mode growing at 0.08 1/s beating with a second, steady one at 45 rad/s."""
    t, y = record(duration, lambda t: 0.2 * np.exp(sigma * t), noise_deg=0.002, seed=3, slow_deg=0.5,
                  offset_deg=1.0, phi=0.0)
    return t, y + np.radians(0.1 * np.cos(45.0 * t + 1.0))


def test_short_record_of_slow_growth_needs_more():
    t, y = slow_growth(5.0)
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert not o.decided and needs_more(o)
    lo, hi = o.growth_rate_ci_1_s
    assert lo < LCO_RATE_1_S < hi                    # the interval straddles the threshold
    assert o.outcome in OUTCOMES


def test_long_record_of_slow_growth_decides():
    t, y = slow_growth(40.0)
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert o.decided and not needs_more(o)
    assert o.outcome == "diverges"
    assert o.growth_rate_1_s == pytest.approx(0.08, rel=0.10)


def test_decay_below_the_floor():
    amp, wd = mode(0.05, 0.5)                        # 0.5 deg * exp(-2.75 t): 1e-6 deg by 4.8 s
    t, y = record(6.0, amp, omega=wd)
    o = classify(t, {"left_theta": y, "left_psi": 0.3 * y}, T_FROM, WN)
    assert o.outcome == "decays" and o.decided
    assert max(o.amplitude_deg.values()) < FLOOR_DEG


def test_airframe_motion_in_the_band_is_no_limit_cycle():
    """A decayed whirl under a 2 deg, 10 rad/s airframe oscillation: 12 % of it passes the high-pass.

    The steady envelope is the airframe's (0.24 deg); a limit cycle would be the wrong verdict.
    """
    amp, wd = mode(0.05, 0.5)
    t, y = record(10.0, amp, omega=wd, slow_deg=0.0)
    y = y + np.radians(2.0 * np.sin(10.0 * t))
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert o.amplitude_deg["left_theta"] > 0.1                       # what the envelope sees
    assert not o.decided and needs_more(o)


def test_amplitudes_per_channel():
    t, y = record(10.0, 0.3, noise_deg=0.003, seed=4)
    quiet = np.full_like(t, 0.03)                    # trimmed, not moving
    o = classify(t, {"left_theta": quiet, "right_theta": y}, T_FROM, WN)
    assert o.outcome == "limit-cycle"
    assert o.amplitude_deg["left_theta"] < 1e-6
    assert o.amplitude_deg["right_theta"] == pytest.approx(0.3, rel=0.05)
    assert o.peak_deg["left_theta"] == 0.0
    assert o.peak_deg["right_theta"] == pytest.approx(float(np.degrees(np.max(np.abs(y - y[0])))))


def test_invariant_to_a_constant_offset():
    amp, wd = mode(0.01, 1.0)
    t, y = record(8.0, amp, omega=wd, noise_deg=1e-3, seed=5)
    a = classify(t, {"l": y, "r": 0.5 * y}, T_FROM, WN)
    b = classify(t, {"l": y + 0.2, "r": 0.5 * y - 0.1}, T_FROM, WN)
    assert a.outcome == b.outcome and a.decided == b.decided
    assert b.growth_rate_1_s == pytest.approx(a.growth_rate_1_s, rel=1e-6, abs=1e-9)
    assert b.growth_rate_ci_1_s == pytest.approx(a.growth_rate_ci_1_s, rel=1e-6, abs=1e-9)
    assert b.frequency_rad_s == pytest.approx(a.frequency_rad_s, rel=1e-9)
    for k in ("l", "r"):
        assert b.amplitude_deg[k] == pytest.approx(a.amplitude_deg[k], rel=1e-6)
        assert b.peak_deg[k] == pytest.approx(a.peak_deg[k], rel=1e-9)


def test_to_dict_is_json():
    t, y = record(1.0, 0.3)                          # too short to fit: NaNs in the result
    o = classify(t, {"left_theta": y}, T_FROM, WN)
    assert isinstance(o, Outcome) and math.isnan(o.growth_rate_1_s)
    d = json.loads(json.dumps(o.to_dict(), allow_nan=True))
    assert set(d) == {"outcome", "growth_rate_1_s", "growth_rate_ci_1_s", "amplitude_deg", "frequency_rad_s",
                      "peak_deg", "t_diverged_s", "decided", "window_s"}
    assert d["outcome"] in OUTCOMES and isinstance(d["growth_rate_ci_1_s"], list)
    t, y = record(10.0, 0.3)
    d = json.loads(json.dumps(classify(t, {"left_theta": y}, T_FROM, WN).to_dict(), allow_nan=True))
    assert d["outcome"] == "limit-cycle" and d["decided"] is True
    assert all(isinstance(v, float) for v in d["amplitude_deg"].values())


def test_envelope_is_the_zero_to_peak_amplitude():
    t, y = record(4.0, 0.3)
    e = np.degrees(envelope(t, y, WN))
    mid = (t > 0.5) & (t < 3.5)
    assert np.allclose(e[mid], 0.3, rtol=0.02)       # 0.99 the high-pass gain at 55 rad/s, 1 % edge error


def test_fast_on_a_long_record():
    t = np.arange(0.0, 80.0, DT)
    rng = np.random.default_rng(6)
    ch = {f"c{i}": np.radians(0.3 * np.sin(WN * t + i) + 0.5 * np.sin(3 * t) + 0.01 * rng.standard_normal(len(t)))
          for i in range(4)}
    classify(t, ch, T_FROM, WN)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        classify(t, ch, T_FROM, WN)
        best = min(best, time.perf_counter() - t0)
    assert best < 0.5

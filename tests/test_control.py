"""Active suppression in the coupled aircraft: switch, rate limit, effect on damping."""
import numpy as np
import pytest

from pyjsb_whirl.ident.analysis import actuator_rate_deg_s, summarize
from pyjsb_whirl.core.options import RunOptions
from pyjsb_whirl.jsb.simulation import simulate_speed

GAINS = {"aileron/kp": -0.3, "aileron/ki": -1.0, "aileron/kd": 1e-3,
         "rudder/kp": -0.1, "rudder/ki": -1.0, "rudder/kd": 2e-3}
PAPER = {"structure": 0.0}        # these tests check the paper's PID structure


def test_switch_off_gives_exactly_the_open_loop_run():
    plain = simulate_speed(37.0, options=RunOptions(t_end=3.0, control="off"),
                           gains={k: 0.0 for k in GAINS})
    off = simulate_speed(37.0, options=RunOptions(t_end=3.0, control="off"), gains=GAINS)
    assert np.array_equal(plain.log, off.log)
    on = simulate_speed(37.0, options=RunOptions(t_end=3.0, control="on"), gains=GAINS)
    assert not np.array_equal(plain.log, on.log)


def test_rate_limit_holds_in_the_coupled_run():
    """Gains far too high at a speed above the open-loop boundary: the surfaces slew at 460 deg/s."""
    big = {"aileron/kp": -5.0, "rudder/kp": -5.0, **PAPER}
    res = simulate_speed(45.0, options=RunOptions(t_end=3.0, control="on"), gains=big)
    t = res.column("time_s")
    for surf in ("aileron", "rudder"):
        rate = actuator_rate_deg_s(t, res.column(f"{surf}_pos_deg"))
        assert np.max(np.abs(rate)) <= 460.0 * (1 + 1e-9)
        assert np.max(np.abs(rate)) > 400.0          # it did saturate
        cmd_rate = actuator_rate_deg_s(t, res.column(f"{surf}_cmd_deg"))
        assert np.max(np.abs(cmd_rate)) > 460.0


@pytest.mark.parametrize("surface, kp", [("aileron", -0.3), ("rudder", -0.2)])
def test_each_surface_adds_damping_at_the_open_loop_boundary(surface, kp):
    """At 40 m/s (open loop growing), rate feedback of the right sign on either surface damps the
    symmetric whirl mode (the paper's formulation, its symmetric excitation)."""
    opt = RunOptions(t_end=4.0, control="on", flow="aircraft", base_motion="paper", excitation="elevator")
    zero = {**{k: 0.0 for k in GAINS}, **PAPER}          # the XML defaults are the tuned gains
    base = summarize(simulate_speed(40.0, options=opt, gains=zero), 55.0)["modes"]["symmetric"]["zeta"]
    fed = summarize(simulate_speed(40.0, options=opt, gains={**zero, f"{surface}/kp": kp}), 55.0)["modes"]["symmetric"]["zeta"]
    assert base < 0 < fed


def test_a_diverged_run_reports_no_settling_time():
    res = simulate_speed(45.0, options=RunOptions(t_end=4.0))
    s = summarize(res, 55.0)
    assert res.diverged and s["settling_time_s"] != s["settling_time_s"]          # NaN

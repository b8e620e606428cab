"""The coupled open-loop critical speed: near the isolated one, independent of dt."""
import pytest

from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import coupled_boundary, effective_zeta


@pytest.fixture(scope="module")
def open_loop():
    return coupled_boundary(build_config(), tol=0.05, report_run=False)


def test_open_loop_boundary_close_to_isolated_and_bracketed(open_loop):
    d = open_loop
    lo, hi = d["bracket_mps"]
    assert hi - lo <= 0.05 + 1e-9 and lo <= d["critical_speed_mps"] <= hi
    # the 12 kg airframe barely loads the 0.45 kg nacelles: within 1 % of the isolated 38.12 m/s
    assert d["critical_speed_mps"] == pytest.approx(d["isolated_critical_speed_mps"], rel=0.01)
    assert d["frequency_rad_s"] == pytest.approx(54.7, rel=0.01)
    assert d["simulations"] <= 8
    zs = {h["speed_mps"]: h["zeta"] for h in d["history"]}
    assert zs[lo] > 0 > zs[hi]


def test_halving_dt_moves_boundary_less_than_half_percent(open_loop):
    half = coupled_boundary(build_config(sets=["dt=0.00125"]), tol=0.05, report_run=False)
    assert half["critical_speed_mps"] == pytest.approx(open_loop["critical_speed_mps"], rel=0.005)


def test_halving_dt_moves_closed_loop_boundary_less_than_half_percent():
    """With the tuned default gains: the coupled step is second order in the control loop too."""
    cfg = build_config(control="on")
    a = coupled_boundary(cfg, tol=0.05, report_run=False)["critical_speed_mps"]
    b = coupled_boundary(build_config(sets=["dt=0.00125"], control="on"), tol=0.05,
                         guess=a, report_run=False)["critical_speed_mps"]
    assert b == pytest.approx(a, rel=0.005)
    assert a > 1.146 * 38.1          # at least the paper's +14.6 % over the open loop


def test_saturated_loop_counts_as_unstable():
    s = {"zeta": 0.01, "rate_saturated_s": {"aileron": 0.1, "rudder": 0.0}}
    assert effective_zeta(s) == pytest.approx(-2.0)
    s = {"zeta": 0.01, "rate_saturated_s": {"aileron": 0.01, "rudder": 0.0}}     # a kick, not a cycle
    assert effective_zeta(s) == 0.01
    s = {"zeta": float("nan"), "diverged": True, "rate_saturated_s": {"aileron": 0.0, "rudder": 0.0}}
    assert effective_zeta(s) < 0


def test_rate_saturated_time():
    import numpy as np
    from pyjsb_whirl.ident.analysis import actuator_rate_deg_s, rate_saturated_time
    t = np.arange(0, 1, 0.001)
    pos = np.where(t < 0.5, 460.0 * t, 230.0)          # slews at the limit for 0.5 s, then holds
    rate = actuator_rate_deg_s(t, pos)
    assert rate_saturated_time(t, rate, 0.0, 460.0) == pytest.approx(0.5, abs=0.002)
    assert rate_saturated_time(t, rate, 0.3, 460.0) == pytest.approx(0.2, abs=0.002)


@pytest.mark.parametrize("speed, control", [(34.0, "off"), (37.0, "off"), (38.0, "off"), (44.0, "on"), (46.0, "on")])
def test_both_damping_methods_agree_on_coupled_runs(speed, control):
    """The paper's peak fit and the matrix pencil on the same coupled response."""
    from pyjsb_whirl.study.experiment import run_summary
    s = run_summary(build_config(control=control), speed)
    assert not s["diverged"]
    for key in ("left_theta", "left_psi"):
        e = s[key]
        assert e["zeta_peak"] == pytest.approx(e["zeta_pencil"], abs=0.01), key
        assert e["omega_peak_rad_s"] == pytest.approx(e["omega_pencil_rad_s"], rel=0.02), key

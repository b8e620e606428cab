"""The coupled open-loop critical speed: near the isolated one, independent of dt."""
import pytest

from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import coupled_boundary, effective_zeta


@pytest.fixture(scope="module")
def open_loop():
    return coupled_boundary(build_config(), tol=0.05, report_run=False)


def test_open_loop_boundary_close_to_isolated_and_bracketed(open_loop):
    """Default (consistent) formulation: both whirl modes found, each near the isolated nacelle;
    the aircraft's boundary is the lower of them."""
    d = open_loop
    modes = {m["symmetry"]: m for m in d.modes}
    assert set(modes) == {"symmetric", "antisymmetric"}
    for m in modes.values():
        lo, hi = m["bracket_mps"]
        assert hi - lo <= 0.05 + 1e-9 and lo <= m["critical_speed_mps"] <= hi
        # the 12 kg airframe barely loads the 0.45 kg nacelles: within 2 % of the isolated 38.12 m/s
        assert m["critical_speed_mps"] == pytest.approx(d.isolated_critical_speed_mps, rel=0.02)
        assert m["frequency_rad_s"] == pytest.approx(54.7, rel=0.01)
        zs = {h["speed_mps"]: h["zeta"] for h in m["history"]}
        assert zs[lo] > 0 > zs[hi]
    low = min(modes.values(), key=lambda m: m["critical_speed_mps"])
    assert d.critical_speed_mps == low["critical_speed_mps"] and d.critical_mode == low["symmetry"]


def test_halving_dt_moves_boundary_less_than_half_percent(open_loop):
    half = coupled_boundary(build_config(sets=["dt=0.00125"]), tol=0.05, report_run=False)
    for a, b in zip(open_loop.modes, half.modes):
        assert b["critical_speed_mps"] == pytest.approx(a["critical_speed_mps"], rel=0.005), a["symmetry"]


def symmetric(doc):
    return next(m for m in doc.modes if m["symmetry"] == "symmetric")["critical_speed_mps"]


def test_halving_dt_moves_closed_loop_boundary_toward_the_linear_model():
    """The paper's formulation, for which the default gains were tuned: the symmetric mode's
    closed-loop boundary is second order in dt (coupling=predicted): a halving takes its distance to
    the linear model to about a quarter (measured 0.96 % at dt, 0.19 % at dt/2: the PID's D term makes
    the constant large; the search's dt estimate names it); the antisymmetric mode stays at the
    isolated nacelle's (no surface reaches it in that formulation), and so does the aircraft's."""
    sets = ["formulation=paper", "excitation=elevator", "structure=paper"]
    a = coupled_boundary(build_config(sets=sets, control="on"), tol=0.05, report_run=False)
    b = coupled_boundary(build_config(sets=sets + ["dt=0.00125"], control="on"), tol=0.05,
                         guess=symmetric(a), report_run=False)
    linear = next(m for m in a.modes if m["symmetry"] == "symmetric")["predicted_speed_mps"]
    ea, eb = symmetric(a) / linear - 1.0, symmetric(b) / linear - 1.0
    assert abs(eb) < 0.35 * abs(ea) and abs(eb) < 0.003
    assert symmetric(a) > 1.146 * 38.1          # at least the paper's +14.6 % over the open loop


def test_saturated_loop_counts_as_unstable():
    s = {"zeta": 0.01, "rate_saturated_s": {"aileron": 0.1, "rudder": 0.0}}
    assert effective_zeta(s) == pytest.approx(-2.0)
    s = {"zeta": 0.01, "rate_saturated_s": {"aileron": 0.01, "rudder": 0.0}}     # a kick, not a cycle
    assert effective_zeta(s) == 0.01
    s = {"zeta": float("nan"), "diverged": True, "rate_saturated_s": {"aileron": 0.0, "rudder": 0.0}}
    assert effective_zeta(s) < 0


def test_divergence_is_blamed_on_the_mode_that_grew():
    """A run that diverged counts as unstable for its dominant mode, unknown (NaN) for the other."""
    nan = float("nan")
    s = {"zeta": nan, "diverged": True, "rate_saturated_s": {},
         "modes": {"symmetric": {"zeta": nan, "dominant": False}, "antisymmetric": {"zeta": nan, "dominant": True}}}
    assert effective_zeta(s, "antisymmetric") < 0
    assert effective_zeta(s, "symmetric") != effective_zeta(s, "symmetric")        # NaN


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
    """The paper's peak fit and the matrix pencil on the same coupled response, every mode excited.

    Closed loop in the paper's formulation (the gains' own), symmetric excitation: its
    antisymmetric mode is not excited there and grows past 38.1 m/s."""
    from pyjsb_whirl.study.experiment import run_summary
    sets = [] if control == "off" else ["formulation=paper", "excitation=elevator", "structure=paper"]
    s = run_summary(build_config(sets=sets, control=control), speed)
    assert not s["diverged"]
    for name, m in s["modes"].items():
        if not m["excited"]:
            assert control == "on" and name == "antisymmetric"
            continue
        for pre in ("", "psi_"):
            assert m[f"{pre}zeta_peak"] == pytest.approx(m[f"{pre}zeta_pencil"], abs=0.01), (name, pre)
            assert m[f"{pre}omega_peak_rad_s"] == pytest.approx(m[f"{pre}omega_pencil_rad_s"], rel=0.02), (name, pre)

"""The boundary's discretisation error (study/convergence.py): closed forms, then JSBSim against the linear model."""
import math

import pytest

from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.study import convergence
from pyjsb_whirl.study.config import build_config

V_LIMIT, SLOPE, DT = 40.0, -0.05, 0.0025
#: the crossing's error c dt^p, 0.3 m/s (0.75 %) at dt, by the coupling's order p
ORDERS = {"held": (1, 0.3 / DT), "predicted": (2, 0.3 / DT ** 2)}


def _crossing(dt, coupling="held"):
    p, c = ORDERS[coupling]
    return V_LIMIT + c * dt ** p


def _entry(coupling="held", dt=DT, half_width=0.02):
    """A mode's search document whose bracket holds the crossing of ``coupling``'s order at ``dt``."""
    v = _crossing(dt, coupling)
    a, b = v - half_width, v + half_width * 1.5
    return {"symmetry": "antisymmetric", "bracket_mps": [a, b],
            "history": [{"speed_mps": a, "zeta": SLOPE * (a - v)}, {"speed_mps": b, "zeta": SLOPE * (b - v)}]}


def _zeta_at(cfg, speed):
    """Damping of the model: linear in speed, zero at the crossing of the run's step and coupling."""
    return SLOPE * (speed - _crossing(cfg.options.dt, cfg.options.coupling))


def test_richardson_is_exact_for_an_error_of_its_order():
    assert convergence.richardson(_crossing(0.01), _crossing(0.005), 1) == pytest.approx(V_LIMIT, abs=1e-12)
    assert convergence.richardson(3.0 + 2 * 0.1 ** 2, 3.0 + 2 * 0.05 ** 2, order=2) == pytest.approx(3.0, abs=1e-12)
    assert convergence.richardson(3.0 + 2 * 0.1 ** 2, 3.0 + 2 * 0.05 ** 2, order=1) != pytest.approx(3.0, abs=1e-3)


@pytest.mark.parametrize("coupling, levels", [("held", [1, 2, 4, 8]), ("predicted", [1, 2, 4])])
def test_a_crossing_extrapolates_to_its_limit_by_the_couplings_order(coupling, levels):
    """The estimate takes the order of the run's coupling (first held, second predicted)."""
    cfg = build_config(None, [f"coupling={coupling}"])
    out = convergence.mode_estimate(cfg, _entry(coupling), _zeta_at, levels=3, max_pct=0.1)
    assert out["dt_order"] == ORDERS[coupling][0]
    assert out["critical_speed_extrapolated_mps"] == pytest.approx(V_LIMIT, rel=1e-12)
    assert out["dt_error_estimate_pct"] == pytest.approx(100 * 0.3 / V_LIMIT, rel=1e-9)   # 0.75 %
    # the halving goes on while its last level is more than 0.1 % off the extrapolation: first order
    # dt/2 (0.375 %), dt/4 (0.19 %), dt/8 (0.094 %); second order dt/2 (0.19 %), dt/4 (0.047 %)
    assert [DT / r["dt_s"] for r in out["dt_levels"]] == pytest.approx(levels)
    for r in out["dt_levels"]:
        assert r["critical_speed_mps"] == pytest.approx(_crossing(r["dt_s"], coupling), rel=1e-12)
    assert out["dt_converged"]
    short = convergence.mode_estimate(cfg, _entry(coupling), _zeta_at, levels=1, max_pct=0.1)
    assert len(short["dt_levels"]) == 2 and not short["dt_converged"]      # dt/2: still 0.19 % off or more
    assert short["critical_speed_extrapolated_mps"] == pytest.approx(V_LIMIT, rel=1e-12)
    few = convergence.mode_estimate(cfg, _entry(coupling), _zeta_at, levels=3, max_pct=1.0)
    assert [r["dt_s"] for r in few["dt_levels"]] == [DT, DT / 2] and few["dt_converged"]


def test_a_bracket_edge_set_by_divergence_has_no_estimate():
    entry = _entry()
    entry["history"][1]["zeta"] = -1.55                   # the damping jumps: a run that blew up
    out = convergence.mode_estimate(build_config(), entry, _zeta_at)
    assert out["dt_error_estimate_pct"] is None and "diverged or saturated" in out["dt_note"]


def test_levels_are_checked():
    assert convergence.check_levels(0) == 0 and convergence.check_levels(convergence.MAX_LEVELS)
    for bad in (-1, convergence.MAX_LEVELS + 1, 1.5, True, math.nan):
        with pytest.raises(UserError, match="--dt-levels must be a whole number"):
            convergence.check_levels(bad)


def test_the_converged_open_loop_boundary_meets_the_linear_model():
    """Issue 23: the time domain in the dt -> 0 limit against the linear model, open loop: within 0.3 %
    (at dt alone the gap is the discretisation error the estimate names)."""
    from pyjsb_whirl.linear.analysis import predictions_for
    from pyjsb_whirl.study.experiment import coupled_boundary
    cfg = build_config()
    pred = predictions_for(cfg)
    doc = coupled_boundary(cfg, predictions=pred, report_run=False, dt_levels=1)
    for m in doc.modes:
        assert m["dt_error_estimate_pct"] is not None, m.get("dt_note")
        assert 0 < m["dt_error_estimate_pct"] < 0.3
        assert m["critical_speed_extrapolated_mps"] == pytest.approx(pred[m["symmetry"]], rel=0.003)
    assert doc.dt_error_estimate_pct == next(m["dt_error_estimate_pct"] for m in doc.modes
                                             if m["symmetry"] == doc.critical_mode)


def test_the_api_refuses_bad_levels_before_any_run():
    import pyjsb_whirl as pw
    with pytest.raises(UserError, match="--dt-levels must be a whole number"):
        pw.boundary(dt_levels=9)
    with pytest.raises(UserError, match="dt_levels and identification are not used by the isolated model"):
        pw.boundary(model="isolated", dt_levels=1)


def test_a_smaller_step_that_saturates_at_the_crossing_has_no_estimate():
    """The default closed loop at dt/2: the run at the dt crossing saturates (zeta counted -17.8)."""
    out = convergence.mode_estimate(build_config(), _entry(),
                                    lambda cfg, v: -17.8 if cfg.options.dt < DT else _zeta_at(cfg, v))
    assert out["dt_error_estimate_pct"] is None and "saturated or diverged" in out["dt_note"]
    assert out["dt_levels"][1]["zeta_at_crossing"] == -17.8


@pytest.mark.jsbsim
def test_the_predicted_coupling_converges_on_the_linear_model_like_dt_squared():
    """Issue 23's cause, mode by mode: the per-side loop's symmetric whirl mode at 47 m/s (the modal
    filter's damping against the linear model's at the same speed). With 0.2's held coupling (loads one
    step late, the FCS's signals half a step) the error halves with dt: first order (measured 0.0250,
    0.0122); with the predicted coupling it falls like dt^2 (0.0155, 0.0037) toward the linear model."""
    from pyjsb_whirl.study.experiment import run_summary
    err = {}
    for coupling in ("predicted", "held"):
        for f in (1, 2):
            cfg = build_config(None, [f"dt={0.0025 / f}", f"coupling={coupling}"], control="on")
            m = run_summary(cfg, 47.0, modal_filter=True)["modes"]["symmetric"]["filtered"]
            assert m["ok"] and m["mac"] > 0.9, m
            err[coupling, f] = m["zeta"] - m["linear_zeta"]
    assert 0.35 < err["held", 2] / err["held", 1] < 0.65            # first order: 1/2
    assert 0 < err["predicted", 2] / err["predicted", 1] < 0.3      # second order: 1/4
    assert abs(err["predicted", 2]) < 0.4 * abs(err["held", 2])

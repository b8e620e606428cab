"""The per-side controller: settings by name, the FCS system's law against the linear block, the
elevator path, and the design's pieces (issue 15)."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.study import design, linear, per_side
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import run_summary
from pyjsb_whirl.jsb.simulation import simulate_speed

#: a per-side design (aileron, rudder; 8 ms roll-off) of study/design.py, linear boundary ~46.3 m/s
GAINS = {"structure": 1.0, "per-side.rolloff-s": 0.008,
         "k.aileron.left-theta-dot": 0.0770665, "k.aileron.left-psi-dot": 0.694807,
         "k.aileron.right-theta-dot": -0.340080, "k.aileron.right-psi-dot": -0.0253036,
         "k.rudder.left-theta-dot": 0.0155522, "k.rudder.left-psi-dot": 0.0447919,
         "k.rudder.right-theta-dot": -0.0822883, "k.rudder.right-psi-dot": -0.131746}


#: angle gains (rad/rad) to test the angle path and its washout
ANGLES = {"k.aileron.left-psi": 0.5, "k.rudder.right-theta": -0.3}


def _same_spectrum(a, b, tol=1e-6):
    a, b = np.asarray(a), np.asarray(b)
    return len(a) == len(b) and all(np.min(np.abs(b - x)) < tol * max(1.0, abs(x)) for x in a) and \
        all(np.min(np.abs(a - x)) < tol * max(1.0, abs(x)) for x in b)


def _sets(d):
    return [f"{k}={v}" for k, v in d.items()]


def test_settings_by_physical_name():
    cfg = build_config(None, ["sensor.lag_s=0.005", "sensor.delay_s=0.005", "surfaces=aileron,rudder,elevator",
                              "structure=per-side", "actuator.backlash_deg=0.25", "actuator.rate_limit_deg_s=200"])
    g = cfg.gains
    assert g["sensor.lag-s"] == 0.005 and g["sensor-model"] == 1.0
    assert g["sensor.delay-frames"] == 2.0                      # 5 ms at dt = 2.5 ms
    assert g["use-elevator"] == 1.0 and g["structure"] == 1.0
    assert g["aileron.backlash-deg"] == g["rudder.backlash-deg"] == 0.25
    assert g["rate-limit-deg_s"] == 200.0
    for bad in ("surfaces=elevator", "structure=pid", "sensor.lag_s=-1", "actuator.rate_limit_deg_s=0"):
        with pytest.raises(UserError):
            build_config(None, [bad])


def test_linear_block_is_the_design_law():
    """per_side_controller (settings -> Descriptor) and design's matrices give the same closed loop."""
    cfg = build_config(None, _sets(GAINS | ANGLES) + ["sensor.lag_s=0.005"], control="on")
    model, system, _ = linear.system_at(cfg, 44.0)
    plant = design.plant_grid(cfg, [44.0], ("aileron", "rudder"))
    K = per_side.gain_matrix(GAINS | ANGLES, ("aileron", "rudder"))
    M = design.closed_matrix(plant.A[0], plant.B[0], plant.Cy, design._lag_matrices(K, 0.005, 0.008))
    assert _same_spectrum(np.linalg.eigvals(M), system.eigenvalues())


def test_paper_matrices_match_the_paper_controller():
    cfg = build_config(None, ["sensor.lag_s=0.005"], control="on")
    model, system, _ = linear.system_at(cfg, 40.0)
    from pyjsb_whirl.jsb import fcs
    d = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    x = [d[f"{s}.{k}"] / sc for s in ("aileron", "rudder") for k, sc in zip(("kp", "ki", "kd"), design.PAPER_SCALE)]
    plant = design.plant_grid(cfg, [40.0], ("aileron", "rudder"))
    M = design.closed_matrix(plant.A[0], plant.B[0], plant.Cy, design.paper_matrices(x, 0.005))
    washouts = -design.WASHOUT_RAD_S * np.ones(4)      # the design plant's angle washouts (unused by the PID)
    assert _same_spectrum(np.linalg.eigvals(M), np.r_[system.eigenvalues(), washouts])


def test_jsbsim_closed_loop_agrees_with_linear():
    """The FCS system's per-side law in JSBSim and the linear closed loop: each whirl mode's damping
    at 42 m/s (JSBSim: identified from the doublet + offset response, every mode excited)."""
    cfg = build_config(None, _sets(GAINS), control="on")
    _, system, _ = linear.system_at(cfg, 42.0)
    lam = [l for l in system.eigenvalues() if 20 < l.imag < 150]
    s = run_summary(cfg, 42.0)
    for mode in ("symmetric", "antisymmetric"):
        w, z = s["modes"][mode]["frequency_rad_s"], s["modes"][mode]["zeta"]
        near = min(lam, key=lambda l: abs(l.imag - w))
        assert abs(near.imag - w) < 0.05 * w, (mode, w, near)
        assert abs(-near.real / abs(near) - z) < 0.02, (mode, z, near)
    assert max(s["peak_actuator_rate_deg_s"].values()) < 460.0


def test_elevator_path_untouched_without_whirl_command():
    """The pilot/trim elevator path is bit for bit the same when the whirl command is 0 (per-side
    structure with its elevator row set but the elevator not selected), and the elevator moves
    with the whirl command once selected."""
    base = GAINS | {"k.elevator.left-theta-dot": 0.2, "k.elevator.right-theta-dot": 0.2}
    short = dict(t_end=1.5, control="on")
    off = simulate_speed(40.0, None, build_config(None, _sets(base), **short).options,
                         build_config(None, _sets(base)).gains)
    paper = simulate_speed(40.0, None, build_config(None, [], **short).options, {})
    assert np.array_equal(off.column("elevator_pos_deg")[:20], paper.column("elevator_pos_deg")[:20])
    on = simulate_speed(40.0, None, build_config(None, _sets(base), **short).options,
                        build_config(None, _sets(base) + ["surfaces=aileron,rudder,elevator"]).gains)
    d = on.column("elevator_pos_deg") - off.column("elevator_pos_deg")[:len(on.column("elevator_pos_deg"))]
    assert np.max(np.abs(d)) > 1e-4


def test_margin_test_sees_a_destabilising_gain():
    """The loop-margin test must fail for a design scaled far beyond its gain margin."""
    cfg = build_config()
    plant = design.plant_grid(cfg, [38.0, 40.0], ("aileron", "rudder"))
    K = per_side.gain_matrix(GAINS, ("aileron", "rudder"))
    good = design.loop_margins(plant, design._lag_matrices(K, 0.0, 0.008), 39.0)
    bad = design.loop_margins(plant, design._lag_matrices(-K, 0.0, 0.008), 39.0)
    assert design.margins_ok(good)
    assert not design.margins_ok(bad)

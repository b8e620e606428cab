"""The per-side controller: settings by name, the FCS system's law against the linear block, the
elevator path, and the design's pieces (issue 15)."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.linear import analysis
from pyjsb_whirl.linear.structures import paper, per_side
from pyjsb_whirl.study import design
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import run_summary
from pyjsb_whirl.jsb.simulation import simulate_speed

#: a per-side design (aileron, rudder; 8 ms roll-off) of study/design.py, linear boundary ~46.3 m/s
GAINS = {"structure": 1.0, "per-side.rolloff-s": 0.008,
         "k.aileron.left-theta-dot": 0.0770665, "k.aileron.left-psi-dot": 0.694807,
         "k.aileron.right-theta-dot": -0.340080, "k.aileron.right-psi-dot": -0.0253036,
         "k.rudder.left-theta-dot": 0.0155522, "k.rudder.left-psi-dot": 0.0447919,
         "k.rudder.right-theta-dot": -0.0822883, "k.rudder.right-psi-dot": -0.131746,
         **{f"k.{u}.{s}-{a}": 0.0 for u in ("aileron", "rudder") for s in ("left", "right") for a in ("theta", "psi")}}


#: the default design (pyjsb-whirl design, rates and washed-out angles), linear boundary 48.8 m/s
DESIGN = {
         "structure": 1,
         "per-side.rolloff-s": 0.008,
         "per-side.washout-rad_s": 1,
         "k.aileron.left-theta-dot": 0.151586,
         "k.aileron.left-psi-dot": 0.0528504,
         "k.aileron.right-theta-dot": -0.116268,
         "k.aileron.right-psi-dot": -0.259925,
         "k.aileron.left-theta": 0.547437,
         "k.aileron.left-psi": -0.299427,
         "k.aileron.right-theta": 0.270516,
         "k.aileron.right-psi": 3.86308,
         "k.rudder.left-theta-dot": 0.0692117,
         "k.rudder.left-psi-dot": -0.180029,
         "k.rudder.right-theta-dot": -0.0778935,
         "k.rudder.right-psi-dot": -0.1259,
         "k.rudder.left-theta": 0.369351,
         "k.rudder.left-psi": 0.765332,
         "k.rudder.right-theta": 0.490953,
         "k.rudder.right-psi": -1.32538}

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
    assert build_config(None, ["actuator.bandwidth_hz=20"]).gains["servo.bandwidth-hz"] == 20.0
    for bad in ("surfaces=elevator", "structure=pid", "sensor.lag_s=-1", "actuator.rate_limit_deg_s=0",
                "actuator.bandwidth_hz=-1", "actuator.bandwidth_hz=128"):     # above 1/(pi dt) = 127 Hz
        with pytest.raises(UserError):
            build_config(None, [bad])


def test_linear_block_is_the_design_law():
    """per_side_controller (settings -> Descriptor) and design's matrices give the same closed loop."""
    cfg = build_config(None, _sets(GAINS | ANGLES) + ["sensor.lag_s=0.005"], control="on")
    model, system, _ = analysis.system_at(cfg, 44.0)
    plant = design.plant_grid(cfg, [44.0], ("aileron", "rudder"))
    K = per_side.gain_matrix(GAINS | ANGLES, ("aileron", "rudder"))
    M = design.closed_matrix(plant.A[0], plant.B[0], plant.Cy, per_side.lag_matrices(K, 0.005, 0.008))
    assert _same_spectrum(np.linalg.eigvals(M), system.eigenvalues())


def test_paper_matrices_match_the_paper_controller():
    cfg = build_config(None, ["sensor.lag_s=0.005", "structure=paper"], control="on")
    model, system, _ = analysis.system_at(cfg, 40.0)
    from pyjsb_whirl.jsb import fcs
    d = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    x = [d[f"{s}.{k}"] / sc for s in ("aileron", "rudder") for k, sc in zip(("kp", "ki", "kd"), paper.SCALE)]
    plant = design.plant_grid(cfg, [40.0], ("aileron", "rudder"))
    M = design.closed_matrix(plant.A[0], plant.B[0], plant.Cy, paper.paper_matrices(x, 0.005))
    washouts = -per_side.WASHOUT_RAD_S * np.ones(4)      # the design plant's angle washouts (unused by the PID)
    assert _same_spectrum(np.linalg.eigvals(M), np.r_[system.eigenvalues(), washouts])


@pytest.mark.parametrize("structure", ["per-side", "paper"])
def test_servo_is_the_first_order_lag_of_its_bandwidth_in_the_loop(structure):
    """A servo w/(s + w) on each surface command is, for either structure (a static gain matrix, or a
    SISO PID per surface), the same loop as a sensor lag 1/(w): the two linear closed loops' spectra
    agree; and the servo moves the spectrum (it is in the loop)."""
    f = 20.0
    base = ["structure=" + structure]
    spectra = [analysis.system_at(build_config(None, base + extra, control="on"), 44.0)[1].eigenvalues()
               for extra in ([f"actuator.bandwidth_hz={f}"], [f"sensor.lag_s={1 / (2 * math.pi * f)}"], [])]
    assert _same_spectrum(spectra[0], spectra[1])
    assert not _same_spectrum(spectra[0], spectra[2])


@pytest.mark.parametrize("gains,speed", [(GAINS, 42.0), (DESIGN, 44.0)])
def test_jsbsim_closed_loop_agrees_with_linear(gains, speed):
    """The FCS system's per-side law in JSBSim and the linear closed loop: each whirl mode's damping
    (JSBSim: identified from the doublet + offset response, every mode excited)."""
    cfg = build_config(None, _sets(gains), control="on")
    _, system, _ = analysis.system_at(cfg, speed)
    lam = [l for l in system.eigenvalues() if 20 < l.imag < 150]
    s = run_summary(cfg, speed)
    # the lightly damped modes (a mode damped beyond 0.2 is gone in a few cycles: its identified
    # frequency and damping are loose) and, above all, the least damped one
    checked = 0
    for mode in ("symmetric", "antisymmetric"):
        w, z = s["modes"][mode]["frequency_rad_s"], s["modes"][mode]["zeta"]
        if z > 0.2:
            continue
        near = min(lam, key=lambda l: abs(l.imag - w))
        assert abs(near.imag - w) < 0.05 * w, (mode, w, near)
        assert abs(-near.real / abs(near) - z) < 0.02, (mode, z, near)
        checked += 1
    assert checked >= 1
    least = min(-l.real / abs(l) for l in lam)
    assert abs(least - min(s["modes"][m]["zeta"] for m in ("symmetric", "antisymmetric"))) < 0.02
    assert max(s["peak_actuator_rate_deg_s"].values()) < 460.0


def test_jsbsim_servo_is_the_lag_of_its_bandwidth_and_agrees_with_linear():
    """In JSBSim the servo (on the command, after the controller) and a sensor lag of the same time
    constant (in the per-side law, also on the command) are the same discrete filter in the same loop:
    the same response to the last digit. The least damped whirl mode agrees with the linear model."""
    f, speed = 20.0, 46.0
    servo = build_config(None, _sets(DESIGN) + [f"actuator.bandwidth_hz={f}"], control="on")
    lag = build_config(None, _sets(DESIGN) + [f"sensor.lag_s={1 / (2 * math.pi * f)}"], control="on")
    a = simulate_speed(speed, servo.nacelle, servo.options, servo.gains).to_frame(index=True)
    b = simulate_speed(speed, lag.nacelle, lag.options, lag.gains).to_frame(index=True)
    nacelle = [c for c in a.columns if c.startswith(("left_", "right_"))]
    np.testing.assert_allclose(a[nacelle].to_numpy(), b[nacelle].to_numpy(), rtol=0, atol=1e-12)
    ideal = build_config(None, _sets(DESIGN), control="on")
    c = simulate_speed(speed, ideal.nacelle, ideal.options, ideal.gains).to_frame(index=True)
    assert np.max(np.abs(a[nacelle].to_numpy() - c[nacelle].to_numpy())) > 1e-4      # the servo acts
    lam = [l for l in analysis.system_at(servo, speed)[1].eigenvalues() if 20 < l.imag < 150]
    s = run_summary(servo, speed, modal_filter=True)
    least = min(lam, key=lambda l: -l.real / abs(l))
    # the mode as the linear model names it (the modal filter on its eigenvectors): the servo loop's
    # 27 and 97 rad/s poles share the modes' coordinates with the 59 rad/s whirl, and the coordinates'
    # pole assignment may take either (measured: 59.3 rad/s, 0.056 against 59.2, 0.048)
    found = [m["filtered"] for m in s["modes"].values() if m.get("filtered", {}).get("ok")]
    f_near = min(found, key=lambda e: abs(e["frequency_rad_s"] - least.imag))
    assert abs(f_near["frequency_rad_s"] - least.imag) < 0.05 * least.imag
    assert abs(f_near["zeta"] - (-least.real / abs(least))) < 0.02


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
    good = design.loop_margins(plant, per_side.lag_matrices(K, 0.0, 0.008), 39.0)
    bad = design.loop_margins(plant, per_side.lag_matrices(-K, 0.0, 0.008), 39.0)
    assert design.margins_ok(good)
    assert not design.margins_ok(bad)


def test_jsbsim_boundary_brackets_the_linear_one():
    """The default design's linear critical speed (48.82 m/s) against JSBSim: stable 3 % below,
    unstable 3 % above (the design's own check runs 1 % either side at dt, dt/2, dt/4)."""
    from pyjsb_whirl.study.experiment import effective_zeta
    cfg = build_config(None, _sets(DESIGN), control="on")
    v = design.critical_speed(design.plant_grid(cfg, np.arange(46.0, 52.1, 2.0), ("aileron", "rudder")),
                              design.structure_fn("per-side", 2)[0](
                                  (per_side.gain_matrix(DESIGN, ("aileron", "rudder")) / per_side.SCALE).ravel(),
                                  0.0), fine=True)
    assert 48.0 < v < 49.5
    below, above = run_summary(cfg, 0.97 * v), run_summary(cfg, 1.03 * v)
    assert min(effective_zeta(below, m) for m in ("symmetric", "antisymmetric")) > 0.0
    assert min(effective_zeta(above, m) for m in ("symmetric", "antisymmetric")) < 0.0
    assert max(below["peak_actuator_rate_deg_s"].values()) < 460.0


def test_design_cli_bad_input_is_one_line_and_exit_2(capsys):
    from pyjsb_whirl.cli import main
    assert main(["design", "--set", "surfaces=foo"]) == 2
    assert main(["design", "--set", "formulation=paper", "--no-check"]) == 2
    assert main(["design", "--structure", "paper", "--set", "surfaces=aileron,rudder,elevator", "--no-check"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("pyjsb-whirl: error:") for line in err)

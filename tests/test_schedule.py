"""The per-side gains scheduled with airspeed (settings ``per-side.schedule.*``, issue 18): the authority
a(V) of the FCS (``whirl/control/per-side/authority``) against the linear model's (:func:`per_side.authority`),
the linear block at a speed against the gains times a(V), a constant schedule in JSBSim against the scaled
gains, the defaults exactly 1, and the commands that do not model a schedule refusing it."""
import numpy as np
import pytest

from pyjsb_whirl.cli import main
from pyjsb_whirl.jsb import fcs
from pyjsb_whirl.linear import analysis, controllers
from pyjsb_whirl.linear.structures import per_side
from pyjsb_whirl.study.config import build_config

SITES = ("left", "right")
RAMP = {"per-side.schedule.speed1-mps": 40.0, "per-side.schedule.authority1": 0.5,
        "per-side.schedule.speed2-mps": 50.0, "per-side.schedule.authority2": 1.5}


def _sets(d):
    return [f"{k}={v}" for k, v in d.items()]


def test_authority_is_a_two_row_tables_interpolation():
    a = per_side.authority
    assert [a(RAMP, v) for v in (0.0, 40.0, 42.5, 45.0, 50.0, 70.0)] == pytest.approx([0.5, 0.5, 0.75, 1.0, 1.5, 1.5])
    step = {**RAMP, "per-side.schedule.speed2-mps": 40.0}
    assert (a(step, 39.999), a(step, 40.001)) == (0.5, 1.5)
    defaults = fcs.declared_defaults()
    assert not per_side.scheduled(defaults) and all(a(defaults, v) == 1.0 for v in (0.0, 44.0, 1e6))
    assert per_side.scheduled({**defaults, "per-side.schedule.authority2": 1.2})


def test_the_linear_block_at_a_speed_is_the_gains_times_the_authority():
    base = {**fcs.declared_defaults(), "structure": 1.0}
    for v in (38.0, 44.0, 52.0):
        block = controllers.controller(SITES, {**base, **RAMP}, 0.0025, v)
        scaled = per_side.per_side_controller(SITES, base, 0.0025, K=per_side.authority(RAMP, v)
                                              * per_side.gain_matrix(base, per_side.surfaces_of(base), SITES))
        for m in ("A", "B", "C", "D"):
            np.testing.assert_array_equal(getattr(block, m), getattr(scaled, m))
    assert not np.array_equal(controllers.controller(SITES, {**base, **RAMP}, 0.0025, 44.0).B,
                              controllers.controller(SITES, base, 0.0025).B)
    with pytest.raises(ValueError, match="needs the speed"):
        controllers.controller(SITES, {**base, **RAMP}, 0.0025)


def test_the_linear_model_at_44_mps_takes_the_schedule_there():
    """A ramp through 1.0 at 44 m/s leaves the closed loop there as it is; at 40 m/s (a = 0.5) it is the
    loop with half the gains."""
    ramp = {**RAMP, "per-side.schedule.speed2-mps": 48.0}
    assert per_side.authority(ramp, 44.0) == pytest.approx(1.0)
    lam = {}
    for name, sets in (("plain", []), ("ramp", _sets(ramp)),
                       ("half", _sets({k: 0.5 * v for k, v in fcs.declared_defaults().items() if k.startswith("k.")}))):
        cfg = build_config(None, sets, control="on")
        lam[name] = {v: np.sort_complex(analysis.system_at(cfg, v)[1].eigenvalues()) for v in (40.0, 44.0)}
    np.testing.assert_allclose(lam["ramp"][44.0], lam["plain"][44.0], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(lam["ramp"][40.0], lam["half"][40.0], rtol=1e-7, atol=1e-9)


@pytest.mark.jsbsim
def test_the_fcs_authority_is_the_linear_ones_and_a_constant_schedule_the_scaled_gains():
    """In JSBSim: the authority the FCS computes at the trimmed airspeed is :func:`per_side.authority` there
    (exactly 1.0 with the defaults), and a constant schedule of 0.6 flies the loop of the gains times 0.6
    (the same log to rounding: the product is taken in another order)."""
    pytest.importorskip("jsbsim")
    from pyjsb_whirl.jsb.simulation import Simulation, simulate_speed
    for sets, speed in (([], 44.0), (_sets(RAMP), 44.0), (_sets(RAMP), 47.0)):
        cfg = build_config(None, sets, control="on")
        sim = Simulation.from_speed(speed, cfg.nacelle, cfg.options.replace(t_end=0.05), cfg.gains, root=cfg.root)
        sim.trim()
        sim.close_loop()
        sim.run()
        v = sim.fdm["velocities/vt-fps"] * 0.3048
        got = sim.fdm["whirl/control/per-side/authority"]
        if not sets:
            assert got == 1.0
        else:
            assert got == pytest.approx(per_side.authority(cfg.gains, v), rel=1e-7)     # v: one frame later
            assert got == pytest.approx(per_side.authority(RAMP, speed), abs=2e-3)
    const = {"per-side.schedule.authority1": 0.6, "per-side.schedule.authority2": 0.6}
    scaled = {k: 0.6 * v for k, v in fcs.declared_defaults().items() if k.startswith("k.")}
    logs = []
    for sets in (_sets(const), _sets(scaled)):
        cfg = build_config(None, sets + ["t_end=1.5"], control="on")
        logs.append(simulate_speed(44.0, cfg.nacelle, cfg.options, cfg.gains, root=cfg.root))
    a, b = (r.column("left_theta_rad") for r in logs)
    assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a))
    assert np.max(np.abs(logs[0].column("aileron_pos_deg"))) > 0


def test_the_commands_that_do_not_model_a_schedule_refuse_it(capsys):
    assert main(["design", "--no-check", "--set", "per-side.schedule.authority2=1.2"]) == 2
    assert main(["robustness", "--table", "linear", "--set", "per-side.schedule.authority2=1.2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("pyjsb-whirl: error:") for line in err)
    assert "authority 1" in err[0] and "authority 1" in err[1]

"""The per-side gain sets: each configuration runs its own designed gains, a blocked one is refused by name.

Independent checks: the default set is the system file's declared defaults (two sources, one set);
every shipped set's closed loop, in the linear model, leaves nothing but the pilot's slow modes
unstable below its boundary and raises that boundary by issue 18's 10 % at least; in JSBSim, just
below that boundary, every identified mode decays.
"""
import functools
import math

import numpy as np
import pytest

from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.jsb import fcs, gain_sets
from pyjsb_whirl.jsb.fcs_source import DEFAULTS, per_side_inputs
from pyjsb_whirl.linear import analysis
from pyjsb_whirl.study.config import build_config

ELEVATOR = "surfaces=aileron,rudder,elevator"
SHIPPED = [gain_sets.DEFAULT, *gain_sets.SETS]
SPEEDS = [float(v) for v in range(32, 57, 3)]     # the boundaries lie in 44-49 m/s
IDS = [gain_sets.name(*k) for k in SHIPPED]


@functools.lru_cache(maxsize=None)
def _analysed(key, control):
    """The linear analysis of a configuration (each once per session: the two claims below share it); the
    open loop's crossing is not refined (it is only the 10 % claim's reference)."""
    return analysis.analyse(build_config(sets=_sets(key), control=control), SPEEDS, refine=control == "on")


def _sets(key):
    rotation, surfaces = key
    return [f"rotation={rotation}", f"surfaces={surfaces}"]


def test_the_default_set_is_the_system_files_declared_gains():
    declared = fcs.declared_defaults()
    default = gain_sets.default_set().gains
    assert set(default) == {f"k.{x}.{j}" for x in ("aileron", "rudder", "elevator") for j in per_side_inputs()}
    for name, value in default.items():
        assert declared[name] == value == DEFAULTS[name], name


@pytest.mark.parametrize("key", list(gain_sets.SETS), ids=IDS[1:])
def test_a_shipped_set_fills_every_gain_and_the_users_own_go_on_top(key):
    s = gain_sets.SETS[key]
    assert set(s.gains) == set(gain_sets.default_set().gains)
    elevator = [v for n, v in s.gains.items() if n.startswith("k.elevator.")]
    if key == ("co", "aileron,rudder,elevator"):
        # the elevator's design fell short of the aileron + rudder rows: they are the set, the elevator 0
        assert not any(elevator)
        assert {n: v for n, v in s.gains.items() if not n.startswith("k.elevator.")} == \
            {n: v for n, v in gain_sets.default_set().gains.items() if not n.startswith("k.elevator.")}
    else:
        assert any(elevator) == ("elevator" in key[1])      # the elevator row is designed where it is used
    cfg = build_config(sets=_sets(key), control="on")
    assert cfg.gain_set == s.name
    assert {n: cfg.gains[n] for n in s.gains} == s.gains
    own = build_config(sets=_sets(key) + ["k.rudder.left-psi=0.25"], control="on")
    assert own.gains["k.rudder.left-psi"] == 0.25
    assert own.gains["k.aileron.left-psi"] == s.gains["k.aileron.left-psi"]
    assert "user" in own.gain_set


def test_the_default_configuration_adds_nothing_to_the_files_gains():
    cfg = build_config(control="on")
    assert cfg.gain_set == gain_sets.name(*gain_sets.DEFAULT)
    assert not any(n.startswith("k.") for n in cfg.gains)


def test_a_blocked_configuration_is_refused_by_name_when_its_loop_closes():
    with pytest.raises(UserError, match="counter-rotating rotors, aileron\\+rudder: .*controllability"):
        build_config(sets=["rotation=counter"], control="on")
    # open loop it runs (nothing reads the gains), and gains of the user's own run
    assert build_config(sets=["rotation=counter"]).gain_set == "none"
    assert build_config(sets=["rotation=counter", "k.aileron.left-psi=1"], control="on").gain_set == "user"
    # the paper's PID is not a per-side set
    assert build_config(sets=["rotation=counter", "structure=paper"], control="on").gain_set == ""


def test_commands_that_close_the_loop_later_refuse_it_too(tmp_path):
    from pyjsb_whirl.study.reproduce import reproduce
    from pyjsb_whirl.study.sweep import sweep
    cfg = build_config(sets=["rotation=counter"])
    with pytest.raises(UserError, match="no per-side gains are designed for counter-rotating"):
        sweep(cfg, [40.0], ["off", "on"], tmp_path / "sw", progress=False)
    with pytest.raises(UserError, match="no per-side gains are designed for counter-rotating"):
        reproduce(cfg, tmp_path / "rep", speeds=[40.0], log=lambda m: None)
    assert not (tmp_path / "sw").exists() and not (tmp_path / "rep").exists()


def test_design_write_is_refused_for_a_set_that_is_not_the_files(tmp_path):
    from pyjsb_whirl.study.design import design
    cfg = build_config(sets=[ELEVATOR])
    with pytest.raises(UserError, match="--write sets the system file's defaults"):
        design(cfg, write=True, check=False, max_evaluations=10)


@pytest.mark.parametrize("key", SHIPPED, ids=IDS)
def test_every_shipped_set_raises_the_boundary_and_destabilises_nothing_below_it(key):
    """Issue 18: >= 1.10 x the open loop's boundary, and below it every mode but the pilot's is stable."""
    open_, closed = _analysed(key, "off"), _analysed(key, "on")
    v_open, v = open_.critical_speed_mps, closed.critical_speed_mps
    assert v is not None and v >= 1.10 * v_open, (v, v_open)
    for other in closed.other_instabilities:
        # an instability below the boundary is the pilot's alone: slower than PILOT_1_S
        if other["critical_speed_mps"] < v:
            assert other["left_to_pilot"], other


@pytest.mark.parametrize("key", SHIPPED, ids=IDS)
def test_in_jsbsim_every_mode_decays_just_below_a_sets_boundary(key):
    """The time domain's side of the same claim: at 0.98 x the set's linear boundary (any mode but the
    pilot's) every whirl mode of a coupled closed-loop run (every mode excited) decays, and so do the
    airframe's short period, roll and Dutch roll: the RMS of p, q, r and beta falls from 2-4 s to 6-8 s."""
    from pyjsb_whirl.ident.analysis import summarize
    from pyjsb_whirl.jsb.coupling import MODES
    from pyjsb_whirl.jsb.simulation import simulate_speed
    from pyjsb_whirl.study.experiment import whirl_hint
    cfg = build_config(sets=_sets(key) + ["excitation=all", "t_end=8"], control="on")
    v = 0.98 * _analysed(key, "on").critical_speed_mps
    res = simulate_speed(v, cfg.nacelle, cfg.options, cfg.gains, root=cfg.root)
    assert not res.diverged
    modes = summarize(res, omega_hint=whirl_hint(cfg.nacelle))["modes"]
    zetas = {m: modes[m]["zeta"] for m in MODES}
    assert all(math.isfinite(z) and z > 0 for z in zetas.values()), zetas
    t = res.column("time_s")
    for name in ("p_rad_s", "q_rad_s", "r_rad_s", "beta_rad"):
        y = res.column(name)
        early, late = (np.std(y[(t >= a) & (t < a + 2.0)]) for a in (2.0, 6.0))
        assert late < early, (name, early, late)

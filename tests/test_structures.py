"""The registry of controller structures (pyjsb_whirl/linear/structures/): every structure provides every
hook, the system file lists every code, and a structure registered from outside the package (a toy third
one, here) is taken up by every place that tells structures apart: the aliases, the settings policy, the
command line's choices, the envelope's controllers, the linear controller and the design."""
import dataclasses
import pkgutil

import numpy as np
import pytest

from pyjsb_whirl.core.descriptor import Descriptor
from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.jsb import fcs
from pyjsb_whirl.linear import controllers, structures
from pyjsb_whirl.linear.structures import per_side
from pyjsb_whirl.study import aliases, design, envelope, settings
from pyjsb_whirl.study.config import build_config

SITES = ("left", "right")
DT = 0.0025


@pytest.mark.parametrize("name", list(structures.REGISTRY))
def test_every_structure_provides_every_hook(name):
    s = structures.REGISTRY[name]
    declared = fcs.declared_defaults()
    names = set(fcs.setting_names())
    gains = {**declared, "structure": s.code}
    # its settings are the FCS system's, and its gains in force are settings it alone reads
    assert set(s.settings) <= names and all(any(n.startswith(p) for n in names) for p in s.prefixes)
    in_force = s.gain_names(gains)
    assert in_force and set(in_force) <= names and all(s.reads(n) and structures.owner(n) is s for n in in_force)
    assert s.title and s.law and s.hint
    # the linear block: the nacelle measurements in, a command per surface out; the dispatch finds it
    block = s.controller(SITES, gains, DT)
    assert isinstance(block, Descriptor) and {"aileron_rad", "rudder_rad"} <= set(block.outputs)
    assert set(block.inputs) <= set(per_side.rate_inputs(SITES))
    assert controllers.controller(SITES, gains, DT).outputs == block.outputs
    assert controllers.gain_names_in_force(gains) == tuple(in_force)
    # the design's variables: matrices on the eight measurements in every design case, settings that run them
    d = s.design(2)
    for case in (0.0, 0.005, (0.0, DT)):
        Ac, Bc, Cc, Dc = d.ctrl(np.zeros(d.n), case)
        assert Dc.shape == (2, 8) and Bc.shape == (Ac.shape[0], 8) and Cc.shape == (2, Ac.shape[0])
    x = s.shipped(gains, ("aileron", "rudder"))
    assert x.shape == (d.n,)
    back = d.settings(x)
    assert next(iter(back)) == "structure" and back["structure"] == s.code and set(back) <= names
    assert all(back[n] == pytest.approx(gains[n], rel=1e-12, abs=1e-15) for n in in_force if n in back)


def test_every_module_of_the_package_is_a_registered_structure():
    found = {info.name for info in pkgutil.iter_modules(structures.__path__)}
    assert found == {"paper", "per_side"}
    assert [s.name for s in structures.REGISTRY.values()] == ["paper", "per-side"]      # in the order of codes


def test_the_registry_loads_without_python_control():
    """The command line reads the registry (its choices, the settings policy) before it builds any model."""
    import subprocess
    import sys
    code = ("import sys, pyjsb_whirl.linear.structures, pyjsb_whirl.study.config, pyjsb_whirl.cli; "
            "pyjsb_whirl.cli.build_parser(); print('control' in sys.modules, 'scipy.linalg' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_the_system_file_lists_every_code():
    text = fcs.system_file().read_text()
    for s in structures.REGISTRY.values():
        assert f"{s.code:g} = {s.name}:" in text


def test_a_code_selects_what_the_fcs_runs():
    """``structure GE 0.5`` runs the per-side law, ``LT 0.5`` the paper's PID (systems/whirl-suppression.xml)."""
    assert [structures.by_code(c).name for c in (-1.0, 0.0, 0.49, 0.5, 1.0, 7.0)] == \
        ["paper", "paper", "paper", "per-side", "per-side", "per-side"]
    assert structures.in_force({}).name == "paper"


# ---------------------------------------------------------------- a toy third structure

#: the toy borrows two declared settings as its gains (a structure of its own declares its own in the XML)
TOY_GAINS = ("rate-limiter.k-rad_s", "rate-limiter.hold-s")


def _toy_matrices(x, case=0.0):
    """aileron = ka x mean pitch rate, rudder = kr x mean yaw rate: a static gain on the eight measurements."""
    D = np.zeros((2, 8))
    D[0, 0:4:2] = x[0] / 2          # left, right theta-dot
    D[1, 1:4:2] = x[1] / 2          # left, right psi-dot
    return np.zeros((0, 0)), np.zeros((0, 8)), np.zeros((2, 0)), D


def _toy_controller(sites, gains, dt, speed_mps=None):
    D = _toy_matrices([gains.get(n, 0.0) for n in TOY_GAINS])[3][:, :4]
    return Descriptor(np.eye(0), np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), D, [],
                      per_side.rate_inputs(sites)[:4], ["aileron_rad", "rudder_rad"])


def _toy_design(n_surfaces):
    if n_surfaces != 2:
        raise UserError("the toy drives the aileron and the rudder only")
    return structures.Design(_toy_matrices, 2, lambda x: {"structure": 2.0, **dict(zip(TOY_GAINS, map(float, x)))})


TOY = structures.Structure(
    "toy", 2.0, title="toy controller structure", law="the toy law", hint="the toy reads rate-limiter.*",
    controller=_toy_controller, gain_names=lambda gains: TOY_GAINS, design=_toy_design,
    shipped=lambda gains, surfaces: np.array([gains[n] for n in TOY_GAINS]), settings=TOY_GAINS,
    no_elevator="the toy drives the aileron and the rudder only")


@pytest.fixture
def toy():
    with structures.registered(TOY):
        yield TOY
    assert "toy" not in structures.REGISTRY


def test_the_registry_refuses_a_second_name_or_code(toy):
    for clash in (dataclasses.replace(TOY, code=3.0), dataclasses.replace(TOY, name="toy2", code=1.0)):
        with pytest.raises(ValueError, match="clashes"):
            structures.register(clash)


def test_the_toy_is_a_value_of_structure(toy):
    assert aliases.expand("structure", "toy") == aliases.expand("structure", "2") == {"structure": 2.0}
    with pytest.raises(UserError, match="structure must be paper or per-side or toy, got 'x'"):
        aliases.expand("structure", "x")
    assert [structures.by_code(c).name for c in (1.49, 1.5, 2.0)] == ["per-side", "toy", "toy"]


def test_the_settings_policy_takes_the_toy(toy):
    cfg = build_config(sets=["structure=toy", "rate-limiter.hold-s=0.3"])
    assert cfg.gains["structure"] == 2.0 and cfg.gain_set == ""        # no per-side gain set applied
    with pytest.raises(UserError, match=r"--set aileron.kp is not used by the toy controller structure \(chosen\): "
                                        r"it is a setting of the paper's PID; the toy reads rate-limiter"):
        build_config(sets=["structure=toy", "aileron.kp=1"])
    with pytest.raises(UserError, match=r"--set k.rudder.left-psi is not used by the toy controller structure"):
        build_config(sets=["structure=toy", "k.rudder.left-psi=1"])
    with pytest.raises(UserError, match="is not used by the paper's controller structure .* a setting of the toy law"):
        build_config(sets=["structure=paper", "rate-limiter.hold-s=0.3"])
    with pytest.raises(UserError, match="not used by the toy controller structure .*: the toy drives the aileron"):
        build_config(sets=["structure=toy", "surfaces=aileron,rudder,elevator"])
    with pytest.raises(UserError, match="rate-limiter.hold-s is not used by design: it is one of the settings the "
                                        "design searches"):
        settings.for_design(build_config(sets=["rate-limiter.hold-s=0.3"], controller="any"))


def test_the_command_line_and_the_envelope_take_the_toy(toy):
    from pyjsb_whirl.cli import build_parser
    assert build_parser().parse_args(["design", "--structure", "toy"]).structure == "toy"
    assert envelope.controllers()["toy"] == ("on", ["structure=toy"])
    assert list(envelope.controllers()) == ["off", "paper", "per-side", "toy"]


def test_the_linear_controller_takes_the_toy(toy):
    gains = {"structure": 2.0, "rate-limiter.k-rad_s": 0.3, "rate-limiter.hold-s": -0.2}
    block = controllers.controller(SITES, gains, DT)
    np.testing.assert_array_equal(block.D, [[0.15, 0, 0.15, 0], [0, -0.1, 0, -0.1]])
    assert controllers.gain_names_in_force(gains) == TOY_GAINS


def _oscillator_plant(speeds):
    """A whirl mode of 10 rad/s whose damping falls with speed (Re = 0.1 (V - 40) 1/s), reached by the aileron
    (b = 1) and seen as the pitch rate of both nacelles: the toy's critical speed is 40 - 5 ka m/s."""
    A = [np.array([[0.0, 1.0], [-100.0, 0.2 * (v - 40.0)]]) for v in speeds]
    B = [np.array([[0.0, 0.0], [1.0, 0.0]]) for _ in speeds]
    Cy = np.zeros((8, 2))
    Cy[[0, 2], 1] = 1.0
    return design.Plant(np.asarray(speeds, float), A, B, Cy, ("aileron", "rudder"), ["theta", "theta_dot"])


def test_the_design_takes_the_toy(toy):
    ctrl, n, to_settings = design.structure_fn("toy", 2)
    assert n == 2 and to_settings([0.5, 0.0]) == {"structure": 2.0, "rate-limiter.k-rad_s": 0.5,
                                                 "rate-limiter.hold-s": 0.0}
    np.testing.assert_array_equal(design.shipped_variables({"rate-limiter.k-rad_s": -1.0, "rate-limiter.hold-s": 2.0},
                                                           "toy", ("aileron", "rudder")), [-1.0, 2.0])
    with pytest.raises(UserError, match="the toy drives the aileron and the rudder only"):
        design.structure_fn("toy", 3)
    with pytest.raises(UserError, match="structure must be paper or per-side or toy, got 'x'"):
        design.structure_fn("x", 2)
    plant = _oscillator_plant(np.arange(30.0, 60.01, 1.0))
    v_open = design.critical_speed(plant, ctrl(np.zeros(n), 0.0), fine=True)
    assert v_open == pytest.approx(40.0, abs=1e-9)
    assert design.critical_speed(plant, ctrl(np.array([-1.0, 0.0]), 0.0), fine=True) == pytest.approx(45.0, abs=1e-9)
    x, v, used = design.optimise(plant, "toy", v_open, lags=(0.0,), starts=1, max_evaluations=300, maxiter=20)
    assert x[0] < 0 and v > 45.0 and used <= 300          # (here the grid's top, 60 m/s, is stable: inf)
    cfg = build_config(controller="any")
    assert design.check_design(cfg, "toy", None, None)[0] == ("aileron", "rudder")

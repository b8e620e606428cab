"""The authority trade-off (study/pareto.py): the family's scaling, the front's bookkeeping on stubbed runs,
its figure, the CLI's refusals; the linear model at a = 0 is the open loop."""
import json
import math
import subprocess
import sys

import pytest

from pyjsb_whirl.jsb import fcs
from pyjsb_whirl.linear.structures import per_side
from pyjsb_whirl.study import pareto, qualify
from pyjsb_whirl.study.api import config


def test_a_equal_1_is_the_shipped_matrix_and_every_gain_scales_exactly():
    cfg = config(control="on")
    shipped = {n: v for n, v in fcs.declared_defaults(cfg.root).items() if n.startswith("k.")}
    names = per_side.gain_names(("aileron", "rudder"))
    assert pareto.gains_in_force(cfg) == {n: shipped[n] for n in names} and len(names) == 16
    assert pareto.scaled_gains(cfg, 1.0) == pareto.gains_in_force(cfg)
    half = pareto.scaled_config(cfg, 0.5)
    assert all(half.gains[n] == 0.5 * shipped[n] for n in names)
    assert {k: v for k, v in half.gains.items() if k not in names} == {k: v for k, v in cfg.gains.items()
                                                                        if k not in names}
    assert pareto.scaled_gains(cfg, 0.0) == {n: 0.0 for n in names}


def test_the_family_scales_the_users_gains_too():
    cfg = config({"k.rudder.right-psi": 2.0}, control="on")
    assert pareto.scaled_gains(cfg, 0.25)["k.rudder.right-psi"] == 0.5


@pytest.mark.parametrize("bad", [[0.0], [-1.0], [math.nan], [math.inf], [], [True], ["1"]])
def test_authority_factors_are_positive_finite_numbers(bad):
    with pytest.raises(ValueError, match="authority factor"):
        pareto.check_scales(bad)


def test_scales_sorted_largest_first_once():
    assert pareto.check_scales([0.5, 1, 0.5, 0.25]) == [1.0, 0.5, 0.25]


def _stub(monkeypatch, qualified_at, boundary_of):
    """The linear boundary of authority a is ``boundary_of(a)``, and every speed at or above
    ``qualified_at(a)`` fails its first case (the qualification's search itself is real)."""
    def small(cfg, tol=0.01):
        a = _authority(cfg)
        v = boundary_of(a)
        return {"critical_speed_mps": v, "critical_mode": "symmetric", "whirl_critical_speed_mps": v,
                "whirl_critical_mode": "symmetric", "other_instabilities": [], "status": "ok"}

    def verdict(cfg, speed, cases, pool=None):
        bad = speed >= qualified_at(_authority(cfg))
        rec = {"case": cases[-1].name, "survived": not bad, "why": "diverged" if bad else "",
               "peak_angle_deg": 10.0 if bad else 1.0, "rate_limited_fraction": {"rudder": 0.1}, "duration_s": 20.0}
        return {"speed_mps": speed, "survived": not bad, "failed_case": cases[-1].name if bad else None,
                "why": "diverged" if bad else "", "cases": [rec]}
    monkeypatch.setattr(pareto, "small_signal_boundary", small)
    monkeypatch.setattr(pareto, "turbulence_rates", lambda cfg, level="moderate", speed=40.0: {"rudder": 1.0})
    monkeypatch.setattr(qualify, "speed_verdict", verdict)


def _authority(cfg):
    if cfg.options.control == "off":
        return 0.0
    k = "k.aileron.right-psi"
    return cfg.gains[k] / fcs.declared_defaults(cfg.root)[k]


def test_front_on_stubbed_runs(monkeypatch, tmp_path):
    """A front where authority buys small-signal speed (38 + 10 a) and costs qualified speed above a = 0.5:
    the points, the open loop, the targets from the open loop, which target each point meets, the survival
    map, and the figure."""
    _stub(monkeypatch, qualified_at=lambda a: 36.3 + 8 * a if a <= 0.5 else 40.3 + 4 * (1 - a),
          boundary_of=lambda a: 38.0 + 10 * a)
    seen = []
    doc = pareto.front(config(control="on"), [1.0, 0.5], "moderate", survival_speeds=[40.0, 44.0],
                       progress=lambda p: seen.append(p["authority"]))
    assert seen == [1.0, 0.5, 0.0]
    assert [p["authority"] for p in doc["points"]] == [1.0, 0.5] and doc["open_loop"]["authority"] == 0.0
    for p, vq in zip([*doc["points"], doc["open_loop"]], (40.3, 40.3, 36.3)):
        assert p["qualified_mps"] < vq <= p["failed_speed_mps"] <= p["qualified_mps"] + 0.1
        assert p["set_by"] == qualify.SPECS["moderate"][-1].name
    assert doc["targets"]["small_signal_mps"] == pytest.approx(1.25 * 38.0)
    assert doc["targets"]["qualified_mps"] == pytest.approx(1.2 * doc["open_loop"]["qualified_mps"])
    assert doc["points"][0]["meets"] == {"small_signal_mps": True, "qualified_mps": False}
    assert doc["points"][0]["qualification"]["failed_case_record"]["rate_limited_fraction"] == {"rudder": 0.1}
    assert [(r["authority"], r["speed_mps"], r["survived"]) for r in doc["survival"]] == [
        (1.0, 40.0, True), (1.0, 44.0, False), (0.5, 40.0, True), (0.5, 44.0, False),
        (0.0, 40.0, False), (0.0, 44.0, False)]
    json.dumps(doc, allow_nan=False)
    fig = pareto.pareto_figure(doc, tmp_path / "pareto_authority.png")
    assert (tmp_path / "pareto_authority.png").read_bytes().startswith(b"\x89PNG")
    assert len(fig.axes) == 2
    doc["survival"] = []                  # the second panel: the speeds the qualifications checked
    assert len(pareto.pareto_figure(doc, tmp_path / "pareto_authority.png").axes) == 2
    with pytest.raises(ValueError, match="not a PNG figure"):
        (tmp_path / "notes.png").write_text("mine")
        pareto.pareto_figure(doc, tmp_path / "notes.png")


def test_linear_boundary_at_a_0_is_the_open_loops_and_rises_with_authority():
    """a = 0 (every gain 0, the loop closed) is the open loop in the linear model (the whirl's boundary: below
    it nothing but the whirl moves with the gains); half the shipped authority lies between the open loop
    and the shipped loop (48.83 m/s), the whole small-signal rule (every mode but the pilot's) applied."""
    from pyjsb_whirl.linear import analysis
    cfg = config(control="on")
    open_loop = analysis.aircraft_critical_speed(config(), tol=0.01)["critical_speed_mps"]
    zero = analysis.aircraft_critical_speed(pareto.scaled_config(cfg, 0.0), tol=0.01)["critical_speed_mps"]
    half = pareto.small_signal_boundary(pareto.scaled_config(cfg, 0.5))["critical_speed_mps"]
    assert zero == pytest.approx(open_loop, abs=0.02) and open_loop == pytest.approx(38.16, abs=0.05)
    assert open_loop + 1.0 < half < 48.83 - 1.0


def test_turbulence_rates_of_the_shipped_loop_and_of_a_0():
    """The linear RMS surface rates in turbulence at 40 m/s: a rate per surface the shipped loop drives; at a = 0
    none (the open loop flutters from 38.16 m/s), and 0 below the open loop's boundary (no command)."""
    cfg = config(control="on")
    rates = pareto.turbulence_rates(cfg)
    assert set(rates) == {"aileron", "rudder"} and all(0 < r < math.inf for r in rates.values())
    zero = pareto.scaled_config(cfg, 0.0)
    assert pareto.turbulence_rates(zero) is None
    assert pareto.turbulence_rates(zero, speed=36.0) == {"aileron": 0.0, "rudder": 0.0}


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pyjsb_whirl", *args], capture_output=True, text=True)


@pytest.mark.parametrize("args, words", [
    (["pareto", "--scales", "0"], "--scales 0: an authority factor must be a finite number > 0"),
    (["pareto", "--scales", "1,nan"], "--scales 1,nan: an authority factor must be a finite number > 0"),
    (["pareto", "--scales", "1,x"], "--scales must be a comma list of numbers > 0"),
    (["pareto", "--plot", "out"], "--plot needs the qualification: add --qualify SPEC"),
    (["pareto", "--qualify", "hard"], "unknown disturbance spec 'hard'"),
    (["pareto", "--set", "structure=paper"], "pareto scales the per-side gain matrix"),
    (["pareto", "--set", "turbulence=light", "--qualify", "moderate"], "--set turbulence is not used by pareto"),
])
def test_cli_refusals(args, words):
    p = _cli(*args)
    assert p.returncode == 2 and words in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and p.stdout == ""

"""`design` refuses every bad value before its search, writes its files safely, and counts its budget in
evaluations, so that the same command gives the same gains on any machine (issue 18, items 4 and 5)."""
import json
import math
import os

import numpy as np
import pytest

from pyjsb_whirl.jsb import fcs

from pyjsb_whirl.cli import main
from pyjsb_whirl.study import design
from pyjsb_whirl.study.config import build_config

from test_bad_input import tree


@pytest.fixture
def files(tmp_path):
    d = tmp_path
    (d / "a_file").write_text("x")
    (d / "real").mkdir()
    (d / "linked").symlink_to(d / "real")
    (d / "mine").mkdir()
    (d / "mine" / "gains.json").write_text('{"my": "own notes"}\n')       # not a design's gains file
    (d / "mine_design").mkdir()
    (d / "mine_design" / "design.json").write_text("notes\n")
    (d / "gains_link").mkdir()
    (d / "gains_link" / "gains.json").symlink_to(d / "a_file")
    return d


CASES = [
    ("budget nan", ["--budget", "nan"], "argument --budget: invalid int value"),
    ("budget negative", ["--budget", "-5"], "the design budget must be a whole number of evaluations"),
    ("budget fractional", ["--budget", "2.5"], "argument --budget: invalid int value"),
    ("workers 0", ["--workers", "0"], "--workers must be a whole number"),
    ("dt beyond RK4", ["--set", "dt=0.1"], "beyond the step RK4 can take"),
    ("control given", ["--set", "control=on"], "--set control is not used by design"),
    ("structure given", ["--set", "structure=paper"], "is not used by design: the structure designed is --structure"),
    ("a searched gain", ["--set", "k.aileron.left-theta=1"], "one of the settings the design searches"),
    ("a paper gain", ["--structure", "paper", "--set", "aileron.kp=1"], "one of the settings the design searches"),
    ("sensor lag", ["--set", "sensor.lag_s=0.01"], "its linear model holds its own cases"),
    ("servo", ["--set", "actuator.bandwidth_hz=20"], "its linear model holds its own cases"),
    ("gust", ["--set", "gust_mps=2"], "its JSBSim check excites every mode"),
    ("turbulence", ["--set", "turbulence=moderate"], "its JSBSim check excites every mode"),
    ("no-check with t_end", ["--no-check", "--set", "t_end=20"], "is not used by design --no-check"),
    ("out is a file", ["--out", "{d}/a_file"], "is a file; give a folder"),
    ("out is a link", ["--out", "{d}/linked"], "is a symbolic link"),
    ("out holds a user's gains.json", ["--out", "{d}/mine"], "exists and is not a design gains file"),
    ("out holds a user's design.json", ["--out", "{d}/mine_design"], "exists and is not a design file"),
    ("gains.json a link", ["--out", "{d}/gains_link"], "is a symbolic link"),
    ("out under a file", ["--out", "{d}/a_file/sub/out"], "is not a folder"),
    ("paper with the elevator", ["--structure", "paper", "--set", "surfaces=aileron,rudder,elevator"],
     "aileron and the rudder only"),
    ("paper base motion", ["--set", "base_motion=paper"], "design needs base_motion=kinematic"),
    ("start from a set not shipped", ["--set", "rotation=counter", "--start", "shipped"],
     "no per-side gains are shipped for this configuration"),
    ("write a set that is not the file's", ["--set", "surfaces=aileron,rudder,elevator", "--write"],
     "--write sets the system file's defaults"),
    ("candidates without a spec", ["--candidates", "2"], "give --qualify SPEC with it"),
    ("candidates negative", ["--candidates", "-1", "--qualify", "moderate"], "--candidates must be a whole number"),
    ("too many candidates", ["--candidates", "11", "--qualify", "moderate"], "--candidates must be a whole number"),
    ("a schedule", ["--set", "per-side.schedule.authority1=0.5"], "it designs the gains at authority 1"),
]


@pytest.mark.parametrize("argv, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_design_input_is_refused_before_the_search(files, capfd, monkeypatch, argv, message):
    searched = []
    monkeypatch.setattr(design, "plant_grid", lambda *a, **k: searched.append(1) or 1 / 0)
    before = tree(files)
    code = main(["design", *[a.format(d=files) for a in argv]])
    out, err = capfd.readouterr()
    assert code == 2, err
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pyjsb-whirl: error:") and message in lines[0], err
    assert not searched                     # refused before the linearisations, not after the search
    assert tree(files) == before


@pytest.fixture(scope="module")
def small_plant():
    cfg = build_config(controller="any")
    return cfg, design.plant_grid(cfg, [36.0, 38.0, 40.0, 42.0, 44.0], ("aileron", "rudder"))


@pytest.mark.parametrize("method, small, large, maxiter", [("nelder-mead", 60, 200, 20), ("gradient", 30, 100, 150)])
def test_the_budget_counts_evaluations_and_repeats_exactly(small_plant, method, small, large, maxiter):
    """The same budget gives bit-identical gains; the search spends no more than it, and a larger budget
    is spent further (the critical speed need not grow with it: each target's minimum is of the real
    parts, not of the speed). For the gradient search (BFGS stalls here at the first target, and its
    Nelder-Mead fallback takes over) the budgets are 30 and 100 (with 200 it is stable over the whole grid: no finite speed)."""
    cfg, plant = small_plant
    v_open = design.critical_speed(plant, design.structure_fn("per-side", 2)[0](np.zeros(16), 0.0), fine=True)
    runs = [design.optimise(plant, "per-side", v_open, lags=(0.0,), starts=1, max_evaluations=b, maxiter=maxiter,
                            method=method) for b in (small, small, large)]
    (x1, v1, n1), (x2, v2, n2), (x3, v3, n3) = runs
    assert np.array_equal(x1, x2) and v1 == v2 and n1 == n2
    assert 0 < n1 <= small and n3 <= large and n3 > n1
    assert math.isfinite(v1) and math.isfinite(v3) and not np.array_equal(x1, x3)


def test_a_search_started_from_the_shipped_gains_keeps_what_they_reach(small_plant):
    """``--start shipped``: with the same small budget the search from the shipped gains ends above the
    search from zero gains (the shipped loop is stable over the whole grid: the first target is met at once)."""
    cfg, plant = small_plant
    ctrl_fn = design.structure_fn("per-side", 2)[0]
    v_open = design.critical_speed(plant, ctrl_fn(np.zeros(16), 0.0), fine=True)
    x0 = design.shipped_variables(fcs.declared_defaults(), "per-side", ("aileron", "rudder"))
    assert design.critical_speed(plant, ctrl_fn(x0, 0.0)) > plant.speeds[-1] - 1e-9
    _, v_zero, _ = design.optimise(plant, "per-side", v_open, lags=(0.0,), starts=1, max_evaluations=60, maxiter=20)
    _, v_shipped, _ = design.optimise(plant, "per-side", v_open, lags=(0.0,), starts=1, max_evaluations=60,
                                      maxiter=20, x0=x0)
    assert v_shipped > v_zero


def test_check_evaluations():
    assert design.check_evaluations(0) is None
    assert design.check_evaluations(5) == 5
    for bad in (-1, 2.5, True, float("nan"), design.MAX_EVALUATIONS + 1):
        with pytest.raises(Exception, match="whole number of evaluations"):
            design.check_evaluations(bad)


def test_out_files_are_written_atomically_and_replace_their_own_kind(tmp_path):
    """A second design into the same folder replaces its own gains.json and design.json (they pass their
    kinds' tests), through a temporary file: nothing else is left in the folder."""
    cfg = build_config(controller="any")
    out = tmp_path / "o" / "deeper"
    docs = [design.design(cfg, out=out, check=False, speeds=[36.0, 38.0, 40.0], max_evaluations=40)
            for _ in range(2)]
    assert sorted(os.listdir(out)) == ["design.json", "gains.json", "gains.toml"]
    loaded = build_config(str(out / "gains.toml"), controller="any").gains
    assert {k: loaded[k] for k in docs[1].settings} == docs[1].settings     # --params OUT/gains.toml runs it
    assert design.GAINS_KIND.test((out / "gains.json").read_bytes())
    assert design.DESIGN_KIND.test((out / "design.json").read_bytes())
    assert json.loads((out / "gains.json").read_text()) == docs[1].settings == docs[0].settings
    saved = json.loads((out / "design.json").read_text())
    assert saved["evaluations"] == docs[1].evaluations <= 40 and saved["budget_evaluations"] == 40


def test_flutter_guess_isolated_starts_no_linear_prediction(monkeypatch):
    """`flutter --model coupled --guess isolated` was ignored: the search started at the linear prediction
    anyway. Now the CLI hands the search no predictions (every bracket from the isolated speed) and builds
    no linear model; `--guess linear` (the default) hands it the linear model's."""
    from pyjsb_whirl.core.errors import UserError as pw_error
    from pyjsb_whirl.linear import analysis
    from pyjsb_whirl.study import experiment
    seen = []

    def fake_boundary(cfg, tol, predictions, dt_levels, identification):
        assert dt_levels == 2                # the default halvings of the discretisation estimate
        seen.append(predictions)
        raise pw_error("stop here")     # only the hand-over is tested

    monkeypatch.setattr(experiment, "coupled_boundary", fake_boundary)
    monkeypatch.setattr(analysis, "predictions_for", lambda cfg: {"symmetric": 38.2, "antisymmetric": 38.1})
    for guess in ("isolated", "linear"):
        assert main(["flutter", "--model", "coupled", "--guess", guess]) == 2
    assert seen == [{}, {"symmetric": 38.2, "antisymmetric": 38.1}]


def test_the_highest_qualified_candidate_is_the_design(small_plant, monkeypatch):
    """``--candidates``: the search's last met targets and its start (the shipped gains) are each qualified,
    and the design is the highest qualified one, whichever of them it is: with a stand-in qualification
    that rates a loop up by its gains' norm, and one that rates it down, the choice follows it (the JSBSim
    qualification itself is tests/test_qualify.py's)."""
    from pyjsb_whirl.study import qualify
    cfg, plant = small_plant
    monkeypatch.setattr(design, "plant_grid", lambda *a, **k: plant)

    def rated(sign):
        def stand_in(qcfg, spec, upper=None, workers=1):
            norm = float(np.sqrt(sum(v * v for k, v in qcfg.gains.items() if k.startswith("k."))))
            return {"spec": spec, "qualified_critical_speed_mps": 40.0 + sign * norm, "set_by": "stand-in",
                    "why": "the gains' norm", "_verdicts": []}
        return stand_in
    chosen = []
    for sign in (1.0, -1.0):
        monkeypatch.setattr(qualify, "qualified_speed", rated(sign))
        doc = design.design(cfg, check=False, speeds=plant.speeds, max_evaluations=80, qualify="moderate",
                            candidates=2, start="shipped").to_dict()
        recs = doc["candidates"]
        assert recs[0]["origin"] == "start (shipped)" and 2 <= len(recs) <= 3
        speeds = [r["qualified_critical_speed_mps"] for r in recs]
        assert doc["settings"] == recs[int(np.argmax(speeds))]["settings"]
        assert doc["qualified_critical_speed_mps"] == max(speeds)
        assert all(math.isfinite(r["linear_critical_speed_mps"]) or r["linear_critical_speed_mps"] == math.inf
                   for r in recs)
        chosen.append(doc["settings"])
    assert chosen[0] != chosen[1]

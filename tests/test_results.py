"""Typed results: each ``to_dict()`` is the document the dict-returning code wrote before the types (the
files under ``fixtures/results/``, made by that code from the same inputs), and no private "_" key
reaches any JSON.

The coupled boundary's JSBSim runs are replaced by :func:`fake_summary` (a damping linear in the speed,
its crossing moved by the step) and the qualification by :func:`fake_qualification`, so its document,
the CLI's ``--json`` line and the API's dict are compared byte for byte at no JSBSim cost; the flight
log is a hand-made run. The linear analysis and the design run for real on cheap grids.
"""
import io
import json
import math
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from pyjsb_whirl.core.jsonout import jsonable
from pyjsb_whirl.core.options import RunOptions

FIXTURES = Path(__file__).resolve().parent / "fixtures" / "results"

#: the fake runs' crossing per whirl mode at dt -> 0, m/s, and how far the default step moves it (m/s per s),
#: by a law of the coupling's order (study.convergence.ORDER: the estimate's extrapolation is then exact)
CROSSING_MPS = {"symmetric": 38.3, "antisymmetric": 38.2}
SHIFT_PER_DT = 4.0
DT0 = RunOptions().dt


def fake_summary(cfg, speed, gains=None, omega_hint=None, excitation=None, **identification) -> dict:
    """A run summary (:func:`pyjsb_whirl.ident.analysis.summarize`'s keys) without a run: each whirl
    mode's damping 0.01 per m/s below its crossing, the crossing SHIFT_PER_DT x DT0 x (dt / DT0)^p above
    CROSSING_MPS, p the coupling's order."""
    from pyjsb_whirl.study.convergence import ORDER
    dt = cfg.options.dt
    shift = SHIFT_PER_DT * DT0 * (dt / DT0) ** ORDER[cfg.options.coupling]
    modes = {m: {"zeta": 0.01 * (v0 + shift - speed), "frequency_rad_s": 54.0 + 0.02 * speed,
                 "dominant": m == "antisymmetric", "excited": True} for m, v0 in CROSSING_MPS.items()}
    return {"zeta": min(e["zeta"] for e in modes.values()), "diverged": False, "modes": modes,
            "rate_saturated_s": {"aileron": 0.0, "rudder": 0.0},
            "peak_actuator_rate_deg_s": {"aileron": 1.5, "rudder": 0.5},
            "peak_command_rate_deg_s": {"aileron": 1.75, "rudder": 0.625},
            "peak_aileron_deg": 0.125, "peak_rudder_deg": 0.0625, "settling_time_s": 2.5}


def fake_qualification(cfg, spec="moderate", upper=None, workers=1, dask_address=None, **kwargs) -> dict:
    """A qualification (:func:`pyjsb_whirl.study.qualify.qualified_speed`'s keys) with its private record."""
    return {"spec": spec, "qualified_critical_speed_mps": upper - 1.0, "failed_speed_mps": upper - 0.9,
            "set_by": "gust", "why": "diverges", "bracket_mps": [upper - 1.0, upper - 0.9], "tol_mps": 0.1,
            "scan_step_mps": 1.0, "check_step_mps": 2.0, "cases": ["gust"], "runs": 3,
            "speeds": [{"speed_mps": upper, "survived": False, "failed_case": "gust", "why": "diverges"}],
            "_verdicts": [{"speed_mps": upper, "survived": False, "cases": []}]}


def fake_runs(monkeypatch):
    """The coupled search on :func:`fake_summary`, its predictions CROSSING_MPS, the qualification faked."""
    from pyjsb_whirl.linear import analysis
    from pyjsb_whirl.study import experiment, qualify
    monkeypatch.setattr(experiment, "run_summary", fake_summary)
    monkeypatch.setattr(analysis, "predictions_for", lambda cfg, **kw: dict(CROSSING_MPS))
    monkeypatch.setattr(qualify, "qualified_speed", fake_qualification)


def boundary_documents() -> dict:
    """What the API and the CLI give for the faked coupled search (run under :func:`fake_runs`)."""
    import pyjsb_whirl as pw
    from pyjsb_whirl.cli import main
    out = io.StringIO()
    with redirect_stdout(out):
        code = main(["flutter", "--model", "coupled", "--control", "on", "--dt-levels", "1", "--qualify",
                     "moderate", "--json"])
    assert code == 0
    return {"api": json.dumps(pw.boundary(model="coupled", qualify="moderate", dt_levels=1)),
            "api_plain": json.dumps(pw.boundary(model="coupled", dt_levels=0)), "cli": out.getvalue()}


def flight_log_run():
    """A hand-made run (no JSBSim): 5 rows of the flight log's time and surface columns."""
    from pyjsb_whirl.jsb.simulation import RunResult
    t = np.arange(5) * 0.0025
    columns = ["time_s", "left_theta_rad", "aileron_pos_deg", "rudder_pos_deg"]
    log = np.column_stack([t, 1e-4 * np.sin(50 * t), 0.1 * t / t[-1], -0.2 * t ** 2])
    return RunResult(log, False, "completed", 38.0, RunOptions(), {"alpha_deg": 1.5}, columns,
                     ("left", "right"), 460.0)


def design_document(design_result) -> dict:
    """A design's document without its wall times (``design_seconds``, ``seconds``)."""
    doc = design_result if isinstance(design_result, dict) else design_result.to_dict()
    return {k: v for k, v in jsonable(doc).items() if k not in ("design_seconds", "seconds")}


def design_run():
    from pyjsb_whirl.study import design
    from pyjsb_whirl.study.config import build_config
    return design.design(build_config(controller="any"), check=False, speeds=[36.0, 38.0, 40.0], max_evaluations=20,
                         method="nelder-mead")


def linear_run():
    from pyjsb_whirl.linear import analysis
    from pyjsb_whirl.study.config import build_config
    return analysis.analyse(build_config(), [36.0, 37.0, 38.0, 39.0, 40.0], workers=1, airframe="direct")


def private_keys(obj, where="") -> list[str]:
    """Every key starting with "_" in ``obj`` (dicts and lists followed), with its path."""
    if isinstance(obj, dict):
        return [f"{where}/{k}" for k in obj if str(k).startswith("_")] + \
            [p for k, v in obj.items() for p in private_keys(v, f"{where}/{k}")]
    if isinstance(obj, (list, tuple)):
        return [p for i, v in enumerate(obj) for p in private_keys(v, f"{where}[{i}]")]
    return []


def same_document(a, b, where=""):
    """``a`` equals ``b``: the same keys in the same order, the same strings, booleans and None; floats to
    1e-9 (the linearisation's last bits may differ between BLAS builds)."""
    if isinstance(b, dict):
        assert isinstance(a, dict) and list(a) == list(b), where
        for k in b:
            same_document(a[k], b[k], f"{where}/{k}")
    elif isinstance(b, list):
        assert isinstance(a, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same_document(x, y, f"{where}[{i}]")
    elif isinstance(b, float) and not isinstance(a, bool):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), where
    else:
        assert a == b and type(a) is type(b), where


# ---------------------------------------------------------------- the coupled boundary

def test_the_coupled_boundarys_documents_are_the_dicts_of_before(monkeypatch):
    """API (qualified and not) and CLI (--control on: the gain set; --qualify; --dt-levels 1): byte for byte."""
    fake_runs(monkeypatch)
    docs = boundary_documents()
    before = json.loads((FIXTURES / "boundary.json").read_text())
    assert docs == before
    for text in docs.values():
        assert private_keys(json.loads(text)) == []


def test_a_coupled_boundary_is_typed_and_its_document_holds_what_was_run(monkeypatch):
    from pyjsb_whirl.study.config import build_config
    from pyjsb_whirl.study.experiment import coupled_boundary
    from pyjsb_whirl.study.results import CoupledBoundary, CriticalRun
    fake_runs(monkeypatch)
    b = coupled_boundary(build_config(), report_run=False)
    assert isinstance(b, CoupledBoundary) and b.at_critical is None and not b.dt_estimated
    assert b.critical_mode == "antisymmetric" and b.critical_speed_mps == pytest.approx(38.21, abs=0.05)
    doc = b.to_dict()
    assert not {"peak_actuator_rate_deg_s", "dt_error_estimate_pct", "gain_set", "qualification"} & set(doc)
    full = coupled_boundary(build_config(), dt_levels=1)
    assert isinstance(full.at_critical, CriticalRun) and full.at_critical.peak_deflection_deg["aileron"] == 0.125
    # the estimate reaches the crossing at dt -> 0: the fake's crossing moves by a law of the coupling's order
    assert full.critical_speed_extrapolated_mps == pytest.approx(CROSSING_MPS["antisymmetric"], abs=2e-3)
    q = full.qualified(fake_qualification(None, upper=full.critical_speed_mps))
    assert "_verdicts" not in q.qualification and q.qualified_by == "gust"
    assert q.to_dict()["qualified_critical_speed_mps"] == pytest.approx(full.critical_speed_mps - 1.0)


# ---------------------------------------------------------------- the flight log

def test_the_flight_logs_files_are_the_files_of_before(tmp_path):
    """:func:`pyjsb_whirl.jsb.flight_log.write` (and ``RunResult.write_csv``, which is it) writes the CSV and
    metadata that ``RunResult.write_csv`` wrote, byte for byte."""
    from pyjsb_whirl.jsb import flight_log
    res = flight_log_run()
    flight_log.write(res, tmp_path / "log.csv")
    res.write_csv(tmp_path / "again.csv")
    before = (FIXTURES / "log.csv").read_bytes()
    assert (tmp_path / "log.csv").read_bytes() == before == (tmp_path / "again.csv").read_bytes()
    assert (tmp_path / "log.csv.json").read_bytes() == (FIXTURES / "log.csv.json").read_bytes()
    assert private_keys(json.loads((tmp_path / "log.csv.json").read_text())) == []


# ---------------------------------------------------------------- the linear analysis

@pytest.fixture(scope="module")
def linear():
    return linear_run()


def test_the_linear_analysis_document_is_the_cli_json_of_before(linear):
    """``to_dict()`` is what ``pyjsb-whirl linear --json --speeds 36:40:1 --airframe direct`` printed (the
    fixture), the tables, tracks and models out of it, and typed beside it."""
    from pyjsb_whirl.linear.analysis import LinearAnalysis
    assert isinstance(linear, LinearAnalysis)
    doc = jsonable(linear.to_dict())
    same_document(doc, json.loads((FIXTURES / "linear_36_40_direct.json").read_text()))
    assert private_keys(doc) == [] and not {"tables", "tracks", "models"} & set(doc)
    assert len(linear.tables) == len(linear.models) == 5 and len(linear.tracks) == len(linear.modes)
    assert linear.grid_speeds == [36.0, 37.0, 38.0, 39.0, 40.0]


def test_the_apis_linear_dict_is_the_document_and_the_models(linear, monkeypatch):
    import pyjsb_whirl as pw
    from pyjsb_whirl.linear import analysis
    monkeypatch.setattr(analysis, "analyse", lambda cfg, speeds, **kw: linear)
    doc = pw.linear([36.0, 40.0])
    assert list(doc) == [*linear.to_dict(), "models"]
    assert [m is l.plant for m, l in zip(doc["models"], linear.models)] == [True] * 5
    assert private_keys({k: v for k, v in doc.items() if k != "models"}) == []
    assert private_keys(pw.boundary(model="linear")) == []


# ---------------------------------------------------------------- the design

def test_the_design_document_is_the_dict_of_before(tmp_path):
    """The design's ``to_dict()`` and its ``design.json`` are what the dict-returning design gave (the
    fixture), but for the wall times."""
    from pyjsb_whirl.study.results import Design
    d = design_run()
    assert isinstance(d, Design) and d.check is None and d.real_air_rule is None and d.out is None
    same_document(design_document(d), json.loads((FIXTURES / "design.json").read_text()))
    assert private_keys(d.to_dict()) == []
    doc = d.to_dict()
    assert list(doc)[-1] == "seconds" and math.isfinite(doc["seconds"])

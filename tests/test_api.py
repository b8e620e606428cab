"""The Python API: settings by the --set names, results equal to what the CLI writes."""
import numpy as np
import pandas as pd
import pytest

import pyjsb_whirl as pw
from pyjsb_whirl.jsb.paths import ROOT


def test_package_import_is_light_and_lists_the_api():
    assert {"simulate", "boundary", "sweep", "linear", "UserError"} <= set(pw.__all__)
    assert issubclass(pw.UserError, ValueError)


def test_simulate_frame_equals_the_csv_log(tmp_path):
    from pyjsb_whirl.jsb.simulation import simulate_script
    df = pw.simulate(script=ROOT / "scripts" / "whirl12_v38.xml")
    res = simulate_script(ROOT / "scripts" / "whirl12_v38.xml")
    res.write_csv(tmp_path / "log.csv")
    csv = pd.read_csv(tmp_path / "log.csv").set_index("time_s")
    assert list(csv.columns) == list(df.columns)
    np.testing.assert_allclose(csv.to_numpy(), df.to_numpy(), rtol=1e-9, atol=1e-12)   # %.10g in the file
    assert df.index.name == "time_s" and df.attrs["diverged"] is False and df.attrs["sites"] == ["left", "right"]


def test_settings_by_cli_names_reach_the_run():
    """{"aileron.kp": 0} is honoured (0.1's API dropped CLI-style names silently)."""
    base = pw.simulate(38.5, control="on", t_end=2.0, structure="paper")
    zero = pw.simulate(38.5, control="on", t_end=2.0, structure="paper",
                       settings={"aileron.kp": 0.0, "aileron.ki": 0.0, "aileron.kd": 0.0})
    assert np.abs(zero["aileron_pos_deg"] - zero["aileron_pos_deg"].iloc[0]).max() < 1e-12
    assert np.abs(base["aileron_pos_deg"] - base["aileron_pos_deg"].iloc[0]).max() > 1e-3


@pytest.mark.parametrize("call", [lambda: pw.simulate(38.0, stiffness=3),
                                  lambda: pw.simulate(38.0, settings={"aileron.kq": 1}),
                                  lambda: pw.boundary(model="wing"),
                                  lambda: pw.simulate(),
                                  lambda: pw.simulate(38.0, settings={"aileron.kp": 0.1})])   # a PID gain
def test_unknown_names_are_refused(call):          # and settings the structure in force does not read
    with pytest.raises(pw.UserError):
        call()


def test_boundary_isolated_and_sweep_in_memory():
    assert pw.boundary(model="isolated")["critical_speed_mps"] == pytest.approx(38.1227, abs=1e-3)
    df = pw.sweep([36.0, 40.0], control=["off"])
    assert list(df.speed_mps) == [36.0, 40.0] and "path" not in df.attrs["sweep"]
    assert df.zeta[0] > 0 > df.zeta[1]


def test_linear_returns_models_and_the_mode_table():
    doc = pw.linear([37.0, 38.0, 39.0])
    assert len(doc["models"]) == 3 and doc["models"][0].A.shape[0] == doc["models"][0].E.shape[0]
    names = {m["name"] for m in doc["modes"]}
    assert {"whirl backward symmetric", "whirl backward antisymmetric", "short period", "Dutch roll"} <= names
    assert doc["critical_speed_mps"] == pytest.approx(38.16, abs=0.05)


SCRIPT = ROOT / "scripts" / "whirl12_v40.xml"


@pytest.mark.parametrize("call, message", [
    # a script run: its step, end and doublet are the script's (the API ran 6 s at 2.5 ms with these)
    (lambda: pw.simulate(script=SCRIPT, dt=0.001, t_end=1, doublet_deg=5), "--set dt is not used by a script run"),
    (lambda: pw.simulate(script=SCRIPT, t_end=1), "--set t_end is not used by a script run"),
    (lambda: pw.simulate(script=SCRIPT, doublet_deg=5), "--set doublet_deg is not used by a script run"),
    # speeds: a non-empty list of finite numbers, not a string
    (lambda: pw.linear([]), "speeds must be a non-empty list of numbers (finite, m/s)"),
    (lambda: pw.linear("38,39"), "speeds must be numbers (a list, or one number), got the string '38,39'"),
    (lambda: pw.sweep("38"), "got the string '38'"),
    (lambda: pw.sweep([38, float("nan")]), "speeds must be a non-empty list of numbers (finite, m/s)"),
    (lambda: pw.sweep([True]), "speeds must be a non-empty list of numbers (finite, m/s)"),
    (lambda: pw.linear([38]), "at least 2 different speeds"),
    (lambda: pw.linear([38, 90]), "speed 90 m/s is outside the trim range"),
    (lambda: pw.envelope(None), "speeds must be numbers"),
    # settings the run does not honour
    (lambda: pw.simulate(38.0, settings={"sensor.noise": 0.01}), "--set sensor.noise has no effect with control off"),
    (lambda: pw.boundary(settings={"actuator.backlash_deg": 2}), "has no effect with control off"),
    (lambda: pw.sweep([38], control=["off"], settings={"k.aileron.left-theta": 5}), "has no effect with control off"),
    (lambda: pw.linear([38, 39], dt=0.001), "--set dt is not used by linear"),
    (lambda: pw.boundary(model="linear", turbulence="light"), "--set turbulence is not used by linear"),
    (lambda: pw.boundary(model="isolated", dt=0.001), "--set dt is not used by flutter --model isolated"),
    (lambda: pw.simulate(38.0, doublet_start_s=10), "the doublet ends at doublet_start_s + 2 doublet_step_s"),
    (lambda: pw.simulate(38.0, control="on", settings={"sensor.delay_s": 0.001}), "is 0.4 frames of dt=0.0025 s"),
    (lambda: pw.simulate(38.0, control="on", settings={"sensor.delay_s": 1e306}), "more than the delay line holds"),
    (lambda: pw.config(n_blades=True), "'n_blades' must be a whole number, got 'true'"),
    (lambda: pw.config(n_blades=10 ** 23), "'n_blades' must be a whole number from 1 to 12"),
    # empty paths: the current folder, or the defaults, silently
    (lambda: pw.sweep([38], control=["off"], out=""), "out is an empty path"),
    (lambda: pw.simulate(38.0, params=""), "the parameter file is an empty path"),
    (lambda: pw.simulate(38.0, root=""), "the JSBSim root is an empty path"),
    (lambda: pw.simulate(script=""), "the script is an empty path"),
], ids=lambda v: None if callable(v) else v[:40])
def test_what_the_cli_refuses_the_api_refuses(call, message):
    with pytest.raises(pw.UserError) as exc:
        call()
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_simulate_docstring_names_every_attr():
    """The docstring's list of ``attrs`` is what a run's frame holds (0.2's left out outcome and meta)."""
    import re
    df = pw.simulate(38.0, t_end=0.6, doublet_start_s=0.1)
    documented = set(re.findall(r"^\s+\* (.+?) - ", pw.simulate.__doc__, flags=re.M))
    names = {n for item in documented for n in re.findall(r"``(\w+)``", item)}
    assert names == set(df.attrs)

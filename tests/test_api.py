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

"""Settings a command honours: run --set control=on closes the loop; tune keeps the user's other settings."""
import json

import pytest

from pyjsb_whirl.cli import main
from pyjsb_whirl.jsb.paths import ROOT
from pyjsb_whirl.study import tune as tune_mod
from pyjsb_whirl.study.config import build_config

SCRIPT = str(ROOT / "scripts" / "whirl12_v38.xml")


def run_json(argv, capsys):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_run_set_control_on_closes_the_loop(capsys):
    by_set = run_json(["run", SCRIPT, "--set", "control=on", "--json"], capsys)
    by_flag = run_json(["run", SCRIPT, "--control", "on", "--json"], capsys)
    open_loop = run_json(["run", SCRIPT, "--json"], capsys)
    assert by_set["control"] == "on" and by_set == by_flag
    assert by_set["peak_actuator_rate_deg_s"]["aileron"] > 1.0
    assert max(open_loop["peak_actuator_rate_deg_s"].values()) < 1e-6


def test_sweep_set_control_is_its_control_list(tmp_path, capsys, monkeypatch):
    from test_sweep import fake_summary
    from pyjsb_whirl.study import sweep as sw
    monkeypatch.setattr(sw, "_default_runner", fake_summary)
    assert main(["sweep", "--speeds", "40", "--set", "control=on", "--out", str(tmp_path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n_cases"] == 1
    assert (tmp_path / "sweep.csv").read_text().splitlines()[1].split(",")[1] == "on"


def test_tune_keeps_the_users_other_controller_settings(monkeypatch):
    seen = []

    def fake_boundary(cfg, guess=None, tol=0.05, gains=None, report_run=True):
        from pyjsb_whirl.study.results import CoupledBoundary, CriticalRun
        seen.append(dict(gains))
        one = {"aileron": 1.0, "rudder": 1.0}
        return CoupledBoundary("on", 45.0, "symmetric", 55.0, [44.95, 45.0], [], 1, 38.1, [],
                               at_critical=CriticalRun(one, one, {}, one, 0.5))

    monkeypatch.setattr(tune_mod, "coupled_boundary", fake_boundary)
    cfg = build_config(sets=["rate-limit-deg_s=300", "sensor.lag-s=0.01"])
    tune_mod.tune(cfg, max_evaluations=8, restarts=0)
    assert seen and all(g["rate-limit-deg_s"] == 300 and g["sensor.lag-s"] == 0.01 for g in seen)
    assert all(set(tune_mod.GAIN_NAMES) <= set(g) for g in seen)


@pytest.mark.parametrize("sets, where", [(["--set", "dt=0.002"], "--set dt"), ])
def test_refusal_names_where_the_setting_came_from(tmp_path, capsys, sets, where):
    toml = tmp_path / "p.toml"
    toml.write_text("[run]\nt_end = 3.0\n")
    assert main(["run", SCRIPT, *sets]) == 2
    assert capsys.readouterr().err.startswith(f"pyjsb-whirl: error: {where} is not used by a script run")
    assert main(["run", SCRIPT, "--params", str(toml)]) == 2
    assert capsys.readouterr().err.startswith(f"pyjsb-whirl: error: [run] t_end in {toml} is not used by a script")


def test_a_script_runs_the_fcs_at_its_own_step(tmp_path, capsys):
    """A delay in seconds and the servo's highest bandwidth follow the script's <run dt>, not the dt option."""
    assert build_config(sets=["sensor.delay_s=0.01"]).gains["sensor.delay-frames"] == 4.0          # dt 1/400 s
    script = tmp_path / "coarse.xml"
    script.write_text(open(SCRIPT).read().replace('dt="0.0025"', 'dt="0.005"'))
    assert build_config(sets=["sensor.delay_s=0.01"], script=script).gains["sensor.delay-frames"] == 2.0
    assert main(["run", str(script), "--set", "actuator.bandwidth_hz=100"]) == 2     # 1/(pi dt) = 64 Hz here
    assert "above 1/(pi dt) = 64 Hz" in capsys.readouterr().err

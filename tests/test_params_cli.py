"""Parameter validation, overrides and the CLI's bad-input behaviour."""
import json
import math
import subprocess
import sys

import pytest

from pyjsb_whirl.cli import main
from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.core.params import NacelleParams, field_names, nacelle_params

POSITIVE = ["omega", "n_blades", "radius", "i_x", "i_n", "blade_chord", "cl_alpha", "rho"]
NON_NEGATIVE = ["pivot_ratio", "c_theta", "c_psi", "k_theta", "k_psi"]


def test_table1_defaults():
    p = NacelleParams()
    assert (p.omega, p.n_blades, p.radius, p.pivot_ratio) == (840.0, 2, 0.2032, 0.25)
    assert (p.i_x, p.i_n, p.c_theta, p.c_psi, p.k_theta, p.k_psi) == (1.03e-4, 1.78e-4, 0.015, 0.015, 6.0, 6.0)
    assert (p.blade_chord, p.cl_alpha, p.rho) == (0.026, 2 * math.pi, 1.225)


@pytest.mark.parametrize("name", POSITIVE)
@pytest.mark.parametrize("value", [0, -1])
def test_non_positive_rejected_naming_field(name, value):
    with pytest.raises(UserError, match=f"'{name}' must be positive"):
        nacelle_params({name: value})


@pytest.mark.parametrize("name", NON_NEGATIVE)
def test_negative_rejected_naming_field(name):
    with pytest.raises(UserError, match=f"'{name}' must not be negative"):
        nacelle_params({name: -0.1})


@pytest.mark.parametrize("name", field_names())
@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_nan_inf_rejected(name, value):
    with pytest.raises(UserError, match=f"'{name}'"):
        nacelle_params({name: value})


def test_non_numeric_and_fractional_blades():
    with pytest.raises(UserError, match="'radius' must be a number"):
        nacelle_params({"radius": "big"})
    with pytest.raises(UserError, match="'n_blades' must be a whole number"):
        nacelle_params({"n_blades": "2.5"})
    with pytest.raises(UserError, match="'sense' must be 1 or -1"):
        nacelle_params({"sense": "2"})


def test_unknown_name_lists_valid_names():
    with pytest.raises(UserError) as exc:
        nacelle_params({"stiffness": 3})
    for name in field_names():
        assert name in str(exc.value)


def run_cli(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("args, message", [
    (["flutter", "--set", "k_theta=-1"], "'k_theta' must not be negative"),
    (["flutter", "--set", "nope=1"], "unknown parameter 'nope'"),
    (["flutter", "--set", "k_theta"], "malformed --set"),
    (["flutter", "--set", "=3"], "malformed --set"),
    (["flutter", "--set", "rho=nan"], "'rho' must be finite"),
    (["flutter", "--params", "/nonexistent/x.toml"], "parameter file not found"),
    (["flutter", "--model", "banana"], "unknown model"),
    (["flutter", "--frobnicate"], "unrecognized arguments"),
    ([], "missing command"),
])
def test_cli_bad_input_one_line_exit_2(args, message, capsys):
    code, out, err = run_cli(args, capsys)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and message in err
    assert "Traceback" not in err


def test_cli_toml_overrides_and_errors(tmp_path, capsys):
    good = tmp_path / "p.toml"
    good.write_text("[nacelle]\nk_theta = 12.0\nk_psi = 12.0\n")
    code, out, _ = run_cli(["flutter", "--params", str(good), "--json"], capsys)
    assert code == 0
    stiff = json.loads(out)
    assert stiff["params"]["k_theta"] == 12.0 and stiff["critical_speed_mps"] > 38.2
    # --set wins over the file
    code, out, _ = run_cli(["flutter", "--params", str(good), "--set", "k_theta=6", "--set", "k_psi=6", "--json"], capsys)
    assert json.loads(out)["critical_speed_mps"] == pytest.approx(38.1227, abs=1e-3)
    bad = tmp_path / "bad.toml"
    bad.write_text("[nacelle\nk_theta = 1\n")
    code, _, err = run_cli(["flutter", "--params", str(bad)], capsys)
    assert code == 2 and "malformed TOML" in err and err.count("\n") == 1
    unknown = tmp_path / "u.toml"
    unknown.write_text("[engine]\nx = 1\n")
    code, _, err = run_cli(["flutter", "--params", str(unknown)], capsys)
    assert code == 2 and "unknown table 'engine'" in err


def test_console_json_contract():
    out = subprocess.run([sys.executable, "-m", "pyjsb_whirl", "flutter", "--model", "isolated", "--json"],
                         capture_output=True, text=True, check=True).stdout
    doc = json.loads(out)
    assert doc["model"] == "isolated"
    assert doc["critical_speed_mps"] == pytest.approx(38.12, abs=0.02)
    assert doc["frequency_rad_s"] == pytest.approx(54.66, abs=0.05)
    assert doc["mode"] == "backward"


def test_cli_human_table(capsys):
    code, out, _ = run_cli(["flutter"], capsys)
    assert code == 0 and "38.12" in out and "backward" in out

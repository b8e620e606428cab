"""Stability maps and Campbell diagrams against independent results: the isolated flutter solver called
point by point, the closed form of the isotropic mount, the symmetry of the mount, the eigenvalues."""
import json

import numpy as np
import pandas as pd
import pytest

import pyjsb_whirl as pw
from pyjsb_whirl.cli import main
from pyjsb_whirl.core import flutter
from pyjsb_whirl.core.params import NacelleParams
from pyjsb_whirl.linear import analysis
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.stability_map import stability_map


def iso_map(x, y, sets=(), **kw):
    return stability_map(build_config(sets=list(sets)), x, y, sets=sets, **kw)


def test_isolated_map_is_the_flutter_solver_at_every_point():
    """Each point equals flutter --model isolated's solver called on its own parameter set."""
    m = iso_map("k_theta=3:12:3", "omega=500:1100:300", sets=["c_psi=0.02"])
    assert m.critical_speed_mps.shape == (3, 4)
    for i, w in enumerate(m.y.values):
        for j, k in enumerate(m.x.values):
            ref = flutter.critical_speed(NacelleParams(k_theta=k, omega=w, c_psi=0.02))
            assert m.critical_speed_mps[i, j] == pytest.approx(ref.critical_speed_mps, rel=1e-12)
            assert m.frequency_rad_s[i, j] == pytest.approx(ref.frequency_rad_s, rel=1e-12)
            assert m.mode[i][j] == ref.mode
    assert m.nominal["x"] == 6.0 and m.nominal["y"] == 840.0       # between grid points: evaluated apart
    assert m.nominal["critical_speed_mps"] == pytest.approx(
        flutter.critical_speed(NacelleParams(c_psi=0.02)).critical_speed_mps, rel=1e-12)


def test_isotropic_points_have_the_closed_form_speed():
    """k_theta = k_psi and c_theta = c_psi: one complex equation in z = theta + i psi, whose flutter
    condition K - I_n w^2 - I_x Omega w = 0 with w = m0 A2'/D (docs/validation.md) gives the speed."""
    m = iso_map("k_theta=4:10:2", "k_psi=4:10:2")
    for k, v in enumerate(m.x.values):                        # the diagonal of k_theta x k_psi
        closed = flutter.closed_form_critical_speed(NacelleParams(k_theta=v, k_psi=v))
        assert m.critical_speed_mps[k, k] == pytest.approx(closed.critical_speed_mps, rel=1e-6)
        assert m.frequency_rad_s[k, k] == pytest.approx(closed.frequency_rad_s, rel=1e-6)
    both = iso_map("k_theta+k_psi=3:9:3", "c_theta+c_psi=0.01:0.03:0.01")   # every point isotropic
    for i, c in enumerate(both.y.values):
        for j, k in enumerate(both.x.values):
            closed = flutter.closed_form_critical_speed(NacelleParams(k_theta=k, k_psi=k, c_theta=c, c_psi=c))
            assert both.critical_speed_mps[i, j] == pytest.approx(closed.critical_speed_mps, rel=1e-6)


def test_the_map_of_pitch_and_yaw_stiffness_is_symmetric_with_equal_damping():
    """Turning the hub frame by 90 deg, (theta, psi) -> (psi, -theta), keeps eqs 5-18 (the rotor is
    axisymmetric) but swaps the mount: K = [[k_theta - X, Y], [-Y, k_psi - X]] becomes
    [[k_psi - X, Y], [-Y, k_theta - X]], and D alike when c_theta = c_psi. So V(k_theta=a, k_psi=b) =
    V(b, a): the map is its own transpose. With c_theta != c_psi the turn swaps the dampers too: not."""
    m = iso_map("k_theta=3:11:2", "k_psi=3:11:2")
    np.testing.assert_allclose(m.critical_speed_mps, m.critical_speed_mps.T, rtol=1e-9)
    swapped = iso_map("k_psi=3:11:2", "k_theta=3:11:2")
    np.testing.assert_array_equal(swapped.critical_speed_mps, m.critical_speed_mps.T)
    uneven = iso_map("k_theta=3:11:2", "k_psi=3:11:2", sets=["c_theta=0.005", "c_psi=0.03"])
    assert np.max(np.abs(uneven.critical_speed_mps - uneven.critical_speed_mps.T)) > 0.5
    turned = iso_map("k_theta=3:11:2", "k_psi=3:11:2", sets=["c_theta=0.03", "c_psi=0.005"])
    np.testing.assert_allclose(turned.critical_speed_mps, uneven.critical_speed_mps.T, rtol=1e-9)


def test_workers_and_the_api_give_the_same_map(tmp_path):
    one = pw.stability_map("k_theta=4:8:1", "c_theta=0.01:0.03:0.01")
    two = pw.stability_map(("k_theta", 4, 8, 1), ("c_theta", 0.01, 0.03, 0.01), workers=2)
    np.testing.assert_array_equal(one.critical_speed_mps, two.critical_speed_mps)
    frame = one.to_frame()
    assert list(frame.columns[:2]) == ["k_theta", "c_theta"] and len(frame) == 15
    doc = one.to_dict()
    assert doc["units"]["k_theta"] == "N m/rad" and doc["nominal"]["critical_speed_mps"] == pytest.approx(38.1227,
                                                                                                         abs=1e-4)
    assert {"stability_map", "campbell"} <= set(dir(pw)) and {"stability_map", "campbell"} <= set(pw.__all__)


def test_map_command_writes_the_figure_table_and_document(tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["map", "--x", "k_theta=4:8:2", "--y", "k_psi=4:8:2", "--out", str(out), "--workers", "2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("stability map, isolated nacelle") and "38.12 m/s" in lines[0]
    assert (out / "stability_map.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    table = pd.read_csv(out / "stability_map.csv")
    doc = json.loads((out / "stability_map.json").read_text())
    assert doc["format"] == "pyjsb_whirl stability map" and doc["x"]["values"] == [4.0, 6.0, 8.0]
    grid = np.array(doc["critical_speed_mps"])
    np.testing.assert_allclose(table["critical_speed_mps"].to_numpy().reshape(3, 3), grid, rtol=1e-9)
    assert grid[1, 1] == pytest.approx(flutter.critical_speed(NacelleParams()).critical_speed_mps, rel=1e-9)
    # a rerun may write over its own files; --json prints the document
    assert main(["map", "--x", "k_theta=4:8:2", "--y", "k_psi=4:8:2", "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["points"] == 9


def test_coupled_map_open_loop_is_the_isolated_nacelle(tmp_path):
    """Open loop the 12 kg airframe hardly moves at the whirl (docs/validation.md): every point of the
    coupled linear model's map lies within 0.5 % of the isolated nacelle's speed, and its nominal point is
    the linear boundary search's own."""
    m = pw.stability_map("k_theta=5.5:6.5:1", "k_psi=5.5:6.5:1", model="coupled", airframe="direct", workers=2)
    iso = pw.stability_map("k_theta=5.5:6.5:1", "k_psi=5.5:6.5:1")
    np.testing.assert_allclose(m.critical_speed_mps, iso.critical_speed_mps, rtol=5e-3)
    assert set(m.mode_speeds) == {"symmetric", "antisymmetric"}
    assert np.all(m.critical_speed_mps == np.fmin(m.mode_speeds["symmetric"], m.mode_speeds["antisymmetric"]))
    ref = analysis.aircraft_critical_speed(build_config(), tol=0.01, airframe="direct")
    assert m.nominal["critical_speed_mps"] == pytest.approx(ref["critical_speed_mps"], abs=1e-9)
    assert m.nominal["mode"] == ref["critical_mode"]


# ---------------------------------------------------------------- Campbell diagrams

def test_campbell_at_the_nominal_rotor_speed_has_the_flutter_solvers_eigenvalues():
    c = pw.campbell("600:1100:20", speed=30.0)
    k = int(np.flatnonzero(c.omega_rad_s == 840.0)[0])
    p = NacelleParams()
    eig = np.linalg.eigvals(flutter.state_matrix(p, flutter.hub_coefficients(p, 30.0)))
    ours = np.sort_complex([c.modes["whirl backward"][k], c.modes["whirl forward"][k]])
    np.testing.assert_allclose(ours, np.sort_complex(eig[eig.imag > 0]), rtol=1e-12)
    closed = flutter.complex_roots(p, 30.0)                     # the isotropic mount's complex equation
    np.testing.assert_allclose(ours, np.sort_complex(closed[closed.imag > 0]), rtol=1e-9)
    assert c.modes["whirl backward"][k] == flutter.modes(p, 30.0)[0].eigenvalue       # the slower: backward


def test_campbell_default_speed_puts_zero_damping_at_the_nominal_rotor_speed():
    """At the isolated critical speed the backward whirl's damping crosses zero at Omega = 840 rad/s: the
    boundary seen from the rotor speed is the one seen from the airspeed."""
    c = pw.campbell("400:1400:50")
    ref = flutter.critical_speed(NacelleParams())
    assert c.speed_mps == ref.critical_speed_mps and c.speed_source == "the isolated critical speed"
    assert c.critical["omega_rad_s"] == pytest.approx(840.0, rel=1e-6)
    assert c.critical["mode"] == "whirl backward"
    assert c.critical["frequency_rad_s"] == pytest.approx(ref.frequency_rad_s, rel=1e-5)


def test_campbell_in_vacuum_is_the_gyroscopic_split_and_meets_n_per_rev_where_the_algebra_says():
    """Without air and damping, I_n w^2 -/+ I_x Omega w = k at every Omega; w = n Omega then gives the
    n/rev crossings Omega = sqrt(k / (n^2 I_n +/- n I_x)) (backward +, forward -)."""
    sets = {"rho": 1e-12, "c_theta": 0.0, "c_psi": 0.0}
    c = pw.campbell("50:1500:10", speed=0.0, **sets)
    p = NacelleParams(**sets)
    for k, w in enumerate(c.omega_rad_s):
        wb, wf = flutter.gyroscopic_frequencies(p.replace(omega=float(w)))
        assert c.frequency_rad_s("whirl backward")[k] == pytest.approx(wb, rel=1e-8)
        assert c.frequency_rad_s("whirl forward")[k] == pytest.approx(wf, rel=1e-8)
    assert c.orders == (1, 2)
    got = {(x["order"], x["mode"]): x["omega_rad_s"] for x in c.crossings}
    for n in (1, 2):
        assert got[(n, "whirl backward")] == pytest.approx(np.sqrt(p.k_theta / (n * n * p.i_n + n * p.i_x)), rel=1e-6)
        assert got[(n, "whirl forward")] == pytest.approx(np.sqrt(p.k_theta / (n * n * p.i_n - n * p.i_x)), rel=1e-6)


def test_coupled_campbell_at_the_nominal_rotor_speed_is_the_linear_models(tmp_path):
    """The coupled diagram's whirl eigenvalues at Omega = 840 are those of pyjsb-whirl linear's table at that
    speed; and the 12 kg airframe hardly moves them from the isolated nacelle's (within 1 %)."""
    c = pw.campbell("790:890:50", 36.0, model="coupled", airframe="direct", out=tmp_path / "cb")
    assert sorted(c.modes) == ["whirl backward antisymmetric", "whirl backward symmetric",
                               "whirl forward antisymmetric", "whirl forward symmetric"]
    table = analysis.table_at(build_config(), 36.0, airframe="direct")[2]
    ref = {e["name"]: e["eigenvalue"] for e in table if e["kind"] == "whirl"}
    for name, lam in c.modes.items():
        assert lam[1] == pytest.approx(ref[name], rel=1e-9), name
    iso = pw.campbell("790:890:50", 36.0)
    for name, lam in c.modes.items():
        direction = "whirl " + name.split()[1]
        np.testing.assert_allclose(np.abs(lam.imag), iso.frequency_rad_s(direction), rtol=1e-2)
    assert c.refined is False and (tmp_path / "cb" / "campbell.png").is_file()


def test_campbell_command_writes_the_figure_table_and_document(tmp_path, capsys):
    out = tmp_path / "cb"
    assert main(["campbell", "--omega", "100:1500:20", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Campbell diagram, isolated nacelle") and "840.0 rad/s" in lines[0]
    assert (out / "campbell.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    table = pd.read_csv(out / "campbell.csv")
    doc = json.loads((out / "campbell.json").read_text())
    assert doc["format"] == "pyjsb_whirl campbell diagram" and len(doc["omega_rad_s"]) == 71
    back = table[table["mode"] == "whirl backward"]
    np.testing.assert_allclose(back["frequency_rad_s"], doc["modes"]["whirl backward"]["frequency_rad_s"], rtol=1e-9)
    assert main(["campbell", "--omega", "100:1500:20", "--speed", "30", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["critical"]["status"] == "stable over the range"


@pytest.mark.parametrize("call, message", [
    (lambda: pw.stability_map("k_theta=5:3:1", "k_psi=3:4:1"), "--x k_theta=5:3:1: START 5 must be below STOP 3"),
    (lambda: pw.stability_map(("k_theta", 3, 5, 1), ("k_psi", 3, 4)), "--y must be 'NAME=START:STOP:STEP' or"),
    (lambda: pw.stability_map("k_theta=3:5:1", "k_psi=3:4:1", control="on"), "--control is not used by map"),
    (lambda: pw.stability_map("k_theta=3:5:1", "k_psi=3:4:1", model="banana"), "unknown model 'banana'"),
    (lambda: pw.stability_map("k_theta=3:5:1", "k_psi=3:4:1", max_points=True), "--max-points must be a whole"),
    (lambda: pw.stability_map("k_theta=3:5:1", "k_psi=3:4:1", out=""), "out is an empty path"),
    (lambda: pw.campbell("100:200:10", model="coupled", speed=25.0), "outside the trim range"),
    (lambda: pw.campbell((100, 200)), "omega must be 'START:STOP:STEP' or (START, STOP, STEP)"),
    (lambda: pw.campbell("100:200:10", speed="fast"), "--speed must be a finite airspeed"),
], ids=lambda v: None if callable(v) else v[:40])
def test_the_api_refuses_what_the_cli_refuses(call, message):
    with pytest.raises(pw.UserError) as exc:
        call()
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_the_isolated_model_loads_no_linear_model():
    """The isolated map and diagram take milliseconds a point: they must not pay python-control's import
    (seconds), which only the coupled model needs. Of the linear layer only the registry of controller
    structures loads, with the filters its blocks share (the settings policy reads it; neither imports
    python-control until a block is built)."""
    import subprocess
    import sys
    code = ("import sys, pyjsb_whirl as pw; pw.stability_map('k_theta=5:7:1', 'k_psi=5:7:1'); "
            "pw.campbell('700:900:100'); print('control' in sys.modules, any(m.startswith('pyjsb_whirl.linear.') "
            "and not m.startswith(('pyjsb_whirl.linear.structures', 'pyjsb_whirl.linear.filters')) for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_the_aircraft_boundary_search_finds_the_first_root_where_tracking_loses_the_mode():
    """Closed loop with k_theta = 7, k_psi = 5 the tracks over a 2 m/s grid miss the crossing (the whirls
    veer); the first grid step where a nacelle mode's real part is >= 0 still brackets it, and the speed
    found is the first root: every nacelle mode decays 0.05 m/s below it, one grows 0.05 m/s above."""
    cfg = build_config(sets=["k_theta=7", "k_psi=5"], control="on")
    r = analysis.aircraft_critical_speed(cfg, tol=1e-3, airframe="direct")
    assert r["status"] == "ok" and 40.0 < r["critical_speed_mps"] < 60.0

    def largest(v):
        return max(e["eigenvalue"].real for e in analysis.table_at(cfg, v, airframe="direct")[2] if e["kind"] == "whirl")

    assert largest(r["critical_speed_mps"] - 0.05) < 0 < largest(r["critical_speed_mps"] + 0.05)
    assert r["modes"][r["critical_mode"]] == r["critical_speed_mps"]

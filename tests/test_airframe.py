"""Airframe checks for aircraft/whirl12 (JSBSim only, no pyjsb_whirl import).

(a) level-flight trim 30..80 m/s, (b) rigid-body modes stable (JSBSim
FGLinearization eigenvalues), (c) mass and CG of Table 1, (d) external
reactions: lbf / lbf*ft units, directions and r x F about the CG.
"""
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

ROOT = Path(__file__).resolve().parents[1]
DT = 0.0025
FT = 0.3048
LBF = 4.4482216152605          # N per lbf
NM_PER_LBSFT = LBF * FT        # N m per lbf ft
SLUGFT2 = 1.3558179483314      # kg m^2 per slug ft^2
ALT_FT = 300.0 / FT


def make_fdm():
    fdm = jsbsim.FGFDMExec(str(ROOT))
    fdm.set_debug_level(0)
    fdm.set_dt(DT)             # before load_model: FCS components capture dt
    assert fdm.load_model("whirl12")
    return fdm


def trim(fdm, speed_mps, alt_ft=ALT_FT):
    fdm["ic/h-sl-ft"] = alt_ft
    fdm["ic/vt-fps"] = speed_mps / FT
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/phi-deg"] = 0.0
    fdm["ic/beta-deg"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["simulation/do_simple_trim"] = 1   # raises TrimFailureError on failure


@pytest.fixture(scope="module")
def fdm():
    return make_fdm()


@pytest.mark.parametrize("speed", [30, 40, 50, 60, 70, 80])
def test_level_trim(fdm, speed):
    trim(fdm, speed)
    assert abs(fdm["aero/alpha-deg"]) < 10.0
    assert abs(fdm["fcs/elevator-pos-deg"]) < 20.0
    assert abs(fdm["fcs/aileron-pos-rad"]) < np.radians(20.0)
    assert abs(fdm["fcs/rudder-pos-rad"]) < np.radians(25.0)
    for i in (0, 1):
        assert 0.0 < fdm[f"fcs/throttle-pos-norm[{i}]"] < 1.0
        assert fdm[f"propulsion/engine[{i}]/thrust-lbs"] > 0.0
    # level flight: thrust balances drag (alpha small), lift balances weight
    thrust = (fdm["propulsion/engine[0]/thrust-lbs"]
              + fdm["propulsion/engine[1]/thrust-lbs"])
    drag = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * (
        0.025 + 0.0777 * fdm["aero/function/CL-total"] ** 2)
    assert thrust == pytest.approx(drag, rel=0.02)
    assert abs(fdm["accelerations/udot-ft_sec2"]) < 1e-2
    assert abs(fdm["accelerations/wdot-ft_sec2"]) < 1e-2
    assert abs(fdm["accelerations/qdot-rad_sec2"]) < 1e-3
    # the trim state holds: 2 s later speed and altitude barely moved
    v0, h0 = fdm["velocities/vt-fps"], fdm["position/h-sl-ft"]
    for _ in range(int(2.0 / DT)):
        fdm.run()
    assert fdm["velocities/vt-fps"] == pytest.approx(v0, rel=2e-3)
    assert fdm["position/h-sl-ft"] == pytest.approx(h0, abs=1.0)


def _modes(fdm, speed):
    trim(fdm, speed)
    lin = jsbsim.FGLinearization(fdm)
    names = list(lin.x_names)
    A = np.asarray(lin.system_matrix)
    lon = [names.index(n) for n in ("Vt", "Alpha", "Theta", "Q")]
    lat = [names.index(n) for n in ("Beta", "Phi", "P", "R")]
    return (np.linalg.eigvals(A[np.ix_(lon, lon)]),
            np.linalg.eigvals(A[np.ix_(lat, lat)]),
            np.linalg.eigvals(A))


@pytest.mark.parametrize("speed", [30, 50, 80])
def test_rigid_body_modes_stable(fdm, speed):
    lon, lat, full = _modes(fdm, speed)
    # every rigid-body mode decays; the 4 remaining zeros are
    # psi, latitude, longitude (neutral) and altitude (density, ~0)
    assert np.sum(full.real < -1e-3) == 8
    assert np.all(full.real < 1e-4)
    assert np.all(lon.real < 0) and np.all(lat.real < 0)
    # short period and phugoid: two oscillatory pairs, separated in frequency
    lon = sorted(lon, key=abs)
    assert abs(lon[0].imag) > 0 and abs(lon[3].imag) > 0
    assert abs(lon[3]) > 20 * abs(lon[0])
    # lateral: real roll mode (fast), real spiral (slow, stable),
    # oscillatory Dutch roll
    real = sorted([e.real for e in lat if abs(e.imag) < 1e-9])
    dutch = [e for e in lat if e.imag > 1e-9]
    assert len(real) == 2 and len(dutch) == 1
    assert real[0] < -10.0          # roll subsidence
    assert -1.0 < real[1] < 0.0     # spiral, stable
    zeta = -dutch[0].real / abs(dutch[0])
    assert zeta > 0.1


def test_mass_and_cg(fdm):
    assert fdm["inertia/weight-lbs"] * LBF / 9.80665 == pytest.approx(12.0, rel=1e-3)
    assert fdm["inertia/mass-slugs"] * 14.5939029 == pytest.approx(12.0, rel=1e-3)
    assert fdm["inertia/cg-x-in"] * 0.0254 == pytest.approx(1.06, abs=1e-4)
    assert fdm["inertia/cg-y-in"] == pytest.approx(0.0, abs=1e-6)
    assert fdm["inertia/cg-z-in"] == pytest.approx(0.0, abs=1e-6)
    # inertias of NOTES.md (totals with nacelles)
    assert fdm["inertia/ixx-slugs_ft2"] * SLUGFT2 == pytest.approx(0.4261, rel=2e-3)
    assert fdm["inertia/iyy-slugs_ft2"] * SLUGFT2 == pytest.approx(1.6896, rel=2e-3)
    assert fdm["inertia/izz-slugs_ft2"] * SLUGFT2 == pytest.approx(1.8993, rel=2e-3)
    # tensor element J13 = -integral(x z dm) = -0.1056 kg m^2
    assert fdm["inertia/ixz-slugs_ft2"] * SLUGFT2 == pytest.approx(-0.1056, rel=2e-3)


def _accels(fdm):
    return np.array([fdm["accelerations/udot-ft_sec2"],
                     fdm["accelerations/vdot-ft_sec2"],
                     fdm["accelerations/wdot-ft_sec2"],
                     fdm["accelerations/pdot-rad_sec2"],
                     fdm["accelerations/qdot-rad_sec2"],
                     fdm["accelerations/rdot-rad_sec2"]])


def _ext(fdm):
    return np.array([fdm["forces/fbx-external-lbs"], fdm["forces/fby-external-lbs"],
                     fdm["forces/fbz-external-lbs"], fdm["moments/l-external-lbsft"],
                     fdm["moments/m-external-lbsft"], fdm["moments/n-external-lbsft"]])


def _inertia_matrix(fdm):
    ixx, iyy, izz = (fdm["inertia/ixx-slugs_ft2"], fdm["inertia/iyy-slugs_ft2"],
                     fdm["inertia/izz-slugs_ft2"])
    # JSBSim 1.3.3: XML ixz = inertia/ixz-slugs_ft2 = tensor element J13
    # (= -integral(x z dm), body axes); verified by the moment test below
    ixz = fdm["inertia/ixz-slugs_ft2"]
    return np.array([[ixx, 0, ixz], [0, iyy, 0], [ixz, 0, izz]])


@pytest.mark.parametrize("side, y_in", [("left", -14.1732), ("right", 14.1732)])
def test_external_reactions_units_and_lever_arm(side, y_in):
    fdm = make_fdm()
    trim(fdm, 50)
    fdm.run()
    a0, e0 = _accels(fdm), _ext(fdm)
    assert np.allclose(e0, 0.0)
    F_N = np.array([0.0, 3.0, 10.0])      # body frame: y right, z down
    M_Nm = np.array([0.2, 1.0, -0.5])     # l, m, n
    F = F_N / LBF
    M = M_Nm / NM_PER_LBSFT
    fmag, mmag = np.linalg.norm(F), np.linalg.norm(M)
    for c, val in zip("xyz", F / fmag):
        fdm[f"external_reactions/hub-{side}/{c}"] = val
    fdm[f"external_reactions/hub-{side}/magnitude"] = fmag
    for c, val in zip("lmn", M / mmag):
        fdm[f"external_reactions/pivot-{side}/{c}"] = val
    fdm[f"external_reactions/pivot-{side}/magnitude-lbsft"] = mmag
    fdm.run()           # loads set before run n act on the accelerations of run n
    a1, e1 = _accels(fdm), _ext(fdm)
    # lever arm CG -> hub in body axes (structural x aft/z up -> body x fwd/z down)
    r_ft = np.array([-(34.2520 - fdm["inertia/cg-x-in"]), y_in - fdm["inertia/cg-y-in"],
                     -(0.0 - fdm["inertia/cg-z-in"])]) / 12.0
    assert r_ft[0] > 0        # hub ahead of the CG
    M_tot = M + np.cross(r_ft, F)
    assert e1[:3] == pytest.approx(F, rel=1e-6)
    assert e1[3:] == pytest.approx(M_tot, rel=1e-6)
    dv = (a1 - a0)[:3] * FT
    assert dv == pytest.approx(F_N / 12.0, rel=0.02, abs=2e-3)
    dw = (a1 - a0)[3:]
    expected = np.linalg.solve(_inertia_matrix(fdm), M_tot)
    assert dw == pytest.approx(expected, rel=0.02, abs=2e-3)
    # and in SI, against the Table 1 / NOTES inertias directly
    r_m = r_ft * FT
    M_si = M_Nm + np.cross(r_m, F_N)
    I_si = np.array([[0.4261, 0, -0.1056], [0, 1.6896, 0], [-0.1056, 0, 1.8993]])  # J13 = -int(xz dm)
    assert dw == pytest.approx(np.linalg.solve(I_si, M_si), rel=0.03, abs=2e-3)


def test_elevator_channel_and_doublet(fdm):
    trim(fdm, 50)
    de0 = fdm["fcs/elevator-pos-deg"]
    fdm["fcs/elevator-doublet-deg"] = 0.25
    for _ in range(20):
        fdm.run()
    assert fdm["fcs/elevator-pos-deg"] == pytest.approx(de0 + 0.25, abs=1e-6)
    assert fdm["fcs/elevator-pos-rad"] == pytest.approx(np.radians(de0 + 0.25), abs=1e-8)
    fdm["fcs/elevator-doublet-deg"] = 100.0
    fdm.run()      # rate limit 460 deg/s -> 1.15 deg per 2.5 ms step
    assert fdm["fcs/elevator-pos-deg"] == pytest.approx(de0 + 0.25 + 460 * DT, abs=1e-3)
    for _ in range(40):
        fdm.run()
    assert fdm["fcs/elevator-pos-deg"] == pytest.approx(20.0, abs=1e-6)
    fdm["fcs/elevator-doublet-deg"] = 0.0

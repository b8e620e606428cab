"""Coupled JSBSim runs: consistency with the isolated nacelle, dt independence, scripts."""
import math
import re
import shutil

import numpy as np
import pytest

from pyjsb_whirl.ident import damping

from pyjsb_whirl.core import flutter
from pyjsb_whirl.jsb.paths import ROOT
from pyjsb_whirl.core.options import RunOptions
from pyjsb_whirl.core.params import NacelleParams
from pyjsb_whirl.jsb.simulation import simulate_script, simulate_speed

HEAVY = 1000.0


def heavy_root(tmp_path, factor=HEAVY):
    """A copy of the JSBSim root with the airframe made ``factor`` times heavier.

    Mass, inertias, all reference areas and the engines' maximum thrust are
    scaled together, so the airframe trims and moves exactly as before while
    the nacelle loads become ``factor`` times less important.
    """
    for d in ("aircraft", "engine", "systems"):
        shutil.copytree(ROOT / d, tmp_path / d)
    ac = tmp_path / "aircraft" / "whirl12" / "whirl12.xml"
    text = ac.read_text()
    for tag in ("wingarea", "htailarea", "vtailarea", "ixx", "iyy", "izz", "ixz", "emptywt"):
        text, n = re.subn(rf"(<{tag}[^>]*>)\s*([-0-9.eE+]+)\s*(</{tag}>)",
                          lambda m: f"{m.group(1)} {float(m.group(2)) * factor!r} {m.group(3)}", text)
        assert n == 1, tag
    ac.write_text(text)
    motor = tmp_path / "engine" / "whirl12_motor.xml"
    mt, n = re.subn(r"(<power[^>]*>)\s*([-0-9.eE+]+)\s*(</power>)",
                    lambda m: f"{m.group(1)} {float(m.group(2)) * factor!r} {m.group(3)}", motor.read_text())
    assert n == 1
    motor.write_text(mt)
    return tmp_path


def growth_and_frequency(res, t_from=1.4):
    t = res.column("time_s")
    keep = t > t_from
    est = damping.matrix_pencil(t[keep], res.column("left_theta_rad")[keep], omega_hint=55.0)
    assert est.ok, est
    return est.sigma_1_s, est.omega_d_rad_s


@pytest.mark.parametrize("base_motion", ["kinematic", "paper"])
@pytest.mark.parametrize("speed", [33.0, 44.0])
def test_heavy_airframe_reproduces_isolated_eigenvalue(tmp_path, speed, base_motion):
    root = heavy_root(tmp_path)
    res = simulate_speed(speed, options=RunOptions(t_end=4.0, base_motion=base_motion), root=root)
    assert res.trim["rho_kg_m3"] == pytest.approx(1.225, rel=1e-6)
    sigma, omega = growth_and_frequency(res)
    lam = flutter.modes(NacelleParams(), speed)[0].eigenvalue
    assert omega == pytest.approx(lam.imag, rel=0.02)
    assert sigma == pytest.approx(lam.real, rel=0.02, abs=0.02 * abs(lam))


def test_real_airframe_starts_in_equilibrium():
    """Trimmed start: before the doublet nothing moves (no start-up transient)."""
    res = simulate_speed(35.0, options=RunOptions(t_end=0.9))   # below flutter: above it, round-off grows
    # JSBSim's trim stops at |qdot| < 1e-4 rad/s^2, so a drift of that order is allowed
    for col, tol in (("left_theta_rad", 1e-6), ("left_psi_rad", 1e-6), ("right_theta_rad", 1e-6),
                     ("q_rad_s", 1e-4 * 0.9), ("alpha_rad", 1e-6)):
        y = res.column(col)
        assert np.max(np.abs(y - y[0])) < tol, col
    assert not res.diverged


def test_open_loop_divergence_stops_cleanly():
    res = simulate_speed(60.0, options=RunOptions(t_end=6.0))
    assert res.diverged and "beyond" in res.reason
    assert np.all(np.isfinite(res.log))
    last = max(abs(res.column("left_theta_rad")[-1]), abs(res.column("left_psi_rad")[-1]))
    assert math.radians(10.0) < last < math.radians(20.0)
    assert res.column("time_s")[-1] < 6.0


def test_co_rotating_nacelles_respond_identically_counter_rotating_mirror():
    """Both nacelles integrated separately: in the same flow with a symmetric excitation they stay equal."""
    sym = dict(t_end=2.5, flow="aircraft", excitation="elevator")
    co = simulate_speed(36.0, options=RunOptions(**sym))
    assert np.array_equal(co.column("left_theta_rad"), co.column("right_theta_rad"))
    ctr = simulate_speed(36.0, options=RunOptions(rotation="counter", **sym))
    # the counter-rotating right nacelle is the mirror image: same pitch, opposite yaw
    # (up to the airframe's own small asymmetric response)
    th_l, th_r = ctr.column("left_theta_rad"), ctr.column("right_theta_rad")
    ps_l, ps_r = ctr.column("left_psi_rad"), ctr.column("right_psi_rad")
    scale = np.max(np.abs(th_l - th_l[0]))
    assert np.max(np.abs((th_l - th_l[0]) - (th_r - th_r[0]))) < 0.05 * scale
    assert np.max(np.abs((ps_l - ps_l[0]) + (ps_r - ps_r[0]))) < 0.05 * scale


def test_script_run_matches_speed_run():
    script = simulate_script(ROOT / "scripts" / "whirl12_v50.xml", options=RunOptions())
    speed = simulate_speed(50.0, options=RunOptions(t_end=6.0))
    assert script.log.shape == speed.log.shape
    for col in ("left_theta_rad", "elevator_pos_deg", "q_rad_s"):
        a, b = script.column(col), speed.column(col)
        assert np.max(np.abs(a - b)) <= 1e-3 * np.max(np.abs(b - b[0])) + 1e-9, col


@pytest.mark.parametrize("base_motion", ["kinematic", "paper"])
def test_difference_of_co_rotating_nacelles_is_the_isolated_nacelle(base_motion):
    """flow=aircraft, co-rotating: both nacelles see the same alpha, beta, q, r, so their
    difference (L - R)/2 obeys the isolated nacelle's equations exactly, whatever the airframe
    does. An antisymmetric start excites it; its growth rate and frequency are the isolated
    eigenvalue's. A symmetric excitation leaves it exactly zero."""
    from pyjsb_whirl.ident.analysis import mode_signals
    speed = 36.0
    opt = RunOptions(t_end=4.0, flow="aircraft", base_motion=base_motion)
    res = simulate_speed(speed, options=opt.replace(excitation="antisymmetric"))
    t = res.column("time_s")
    y = mode_signals(res, "antisymmetric")["theta_rad"]
    keep = t > 1.1
    est = damping.matrix_pencil(t[keep], y[keep], omega_hint=55.0)
    assert est.ok, est
    lam = flutter.modes(NacelleParams(), speed)[0].eigenvalue        # the backward whirl
    assert est.omega_d_rad_s == pytest.approx(lam.imag, rel=0.02)
    assert est.sigma_1_s == pytest.approx(lam.real, rel=0.02, abs=0.02 * abs(lam))
    sym = simulate_speed(speed, options=opt.replace(excitation="elevator"))
    assert np.array_equal(sym.column("left_theta_rad"), sym.column("right_theta_rad"))
    assert np.array_equal(sym.column("left_psi_rad"), sym.column("right_psi_rad"))


def test_local_flow_couples_roll_into_the_antisymmetric_mode():
    """flow=local: the roll rate gives the hubs opposite angles of attack (p y / V), so an
    aileron-driven roll reaches (L - R)/2 (the path the aileron controls that mode by)."""
    from pyjsb_whirl.ident.analysis import mode_signals
    res = {f: simulate_speed(36.0, options=RunOptions(t_end=2.0, flow=f, excitation="elevator", control="on"),
                             gains={"aileron.kp": -0.3})
           for f in ("aircraft", "local")}
    anti = {f: np.max(np.abs(mode_signals(r, "antisymmetric")["theta_rad"])) for f, r in res.items()}
    assert anti["aircraft"] == 0.0
    assert anti["local"] > 1e-6

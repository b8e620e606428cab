"""The linear model in turbulence (linear/gust_linear.py): the MIL-F-8785C numbers, the filters, the
pilot's slow modes, and the RMS response against JSBSim's own Milspec turbulence."""
import math

import numpy as np
import pytest

from pyjsb_whirl.linear import assembly, controllers, gust_linear
from pyjsb_whirl.study import qualify
from pyjsb_whirl.study.config import build_config


def test_low_altitude_intensities_and_scales():
    """MIL-F-8785C below 1000 ft, by hand at 200 m = 656.2 ft, W20 = 30 kt (moderate)."""
    t = gust_linear.Turbulence.of("moderate", 200.0)
    h = 200.0 / 0.3048
    w20 = 30.0 * 1852.0 / 3600.0                      # m/s
    assert t.sigma_w == pytest.approx(0.1 * w20, rel=1e-9)
    assert t.sigma_u == pytest.approx(0.1 * w20 / (0.177 + 0.000823 * h) ** 0.4, rel=1e-9)
    assert t.length_w == pytest.approx(200.0, rel=1e-12)
    assert t.length_u == pytest.approx(200.0 / (0.177 + 0.000823 * h) ** 1.2, rel=1e-9)
    with pytest.raises(ValueError):
        gust_linear.Turbulence.of("moderate", 400.0)


def test_each_filter_has_the_intensity_as_its_variance():
    from scipy.linalg import solve_continuous_lyapunov
    t = gust_linear.Turbulence.of("light", 150.0)
    A, B, C = t.filters(40.0)
    P = solve_continuous_lyapunov(A, -B @ B.T)
    assert np.sqrt(np.diag(P)) == pytest.approx([t.sigma_u, t.sigma_u, t.sigma_w], rel=1e-12)
    # JSBSim's time constants: L_u / V for u, half of it for v, L_w / (2 V) for w
    assert -1.0 / np.diag(A) == pytest.approx([t.length_u / 40, t.length_u / 80, t.length_w / 80], rel=1e-12)


def test_pilot_held_moves_only_the_slow_modes():
    rng = np.random.default_rng(3)
    lam = np.array([0.2 + 0.3j, 0.2 - 0.3j, -0.05, 0.0, -2.0 + 50j, -2.0 - 50j, -8.0])
    V = rng.normal(size=(7, 7)) + 0j
    for i in (0, 4):                     # conjugate pairs of eigenvectors: a real A
        V[:, i], V[:, i + 1] = V[:, i] + 1j * V[:, i + 1], V[:, i] - 1j * V[:, i + 1]
    A = np.real(V @ np.diag(lam) @ np.linalg.inv(V))
    held = np.linalg.eigvals(gust_linear.pilot_held(A))
    want = [-0.5 + 0.3j, -0.5 - 0.3j, -0.5, -0.5, -2.0 + 50j, -2.0 - 50j, -8.0]
    for w in want:                       # each wanted eigenvalue is there (and the count matches)
        assert np.min(np.abs(held - w)) < 1e-8, (w, held)
    assert len(held) == len(want)


def test_peak_factor():
    # Davenport: sqrt(2 ln n) + 0.5772 / sqrt(2 ln n); n = 1000 cycles
    r = math.sqrt(2 * math.log(1000.0))
    assert gust_linear.peak_factor(10.0, 100.0) == pytest.approx(r + 0.5772 / r)


@pytest.mark.parametrize("control, speed", [("off", 36.0), ("on", 40.0)])
def test_rms_response_agrees_with_jsbsim_turbulence(control, speed):
    """The nacelle angles' RMS in 60 s of JSBSim's moderate turbulence (the qualification's run, flown by
    its pilot) against the linear model's Lyapunov solution: within 15 % each (measured 1-2 % open
    loop, 4-13 % closed loop, where the rudder touches its rate limit); the surface rates within 15 %."""
    from pyjsb_whirl.core.disturbance import disturbance_end_s
    from pyjsb_whirl.ident.analysis import actuator_rate_deg_s
    from pyjsb_whirl.jsb import fcs
    from pyjsb_whirl.jsb.simulation import simulate_speed
    cfg = build_config(control=control)
    model = assembly.linearize(cfg, speed)
    system = model.plant
    if control == "on":
        system = controllers.closed_loop(model, controllers.controller(
            model.sites, {**fcs.declared_defaults(cfg.root), **cfg.gains}, cfg.options.dt))
    rms = gust_linear.response_rms(system, speed, gust_linear.Turbulence.of("moderate", qualify.TEST_ALTITUDE_M))
    o = cfg.options.replace(excitation="none", **qualify._turbulence("moderate", 1).settings())
    res = simulate_speed(speed, cfg.nacelle, o.replace(t_end=disturbance_end_s(o, speed)), cfg.gains, root=cfg.root)
    t = res.column("time_s")
    window = (t > 6.0) & (t < 60.0)
    for site in ("left", "right"):
        for a in ("theta", "psi"):
            got = float(np.std(res.column(f"{site}_{a}_rad")[window]))
            assert got == pytest.approx(rms[f"{site}_{a}_rad"], rel=0.15), (site, a)
    if control == "on":
        for surface in ("aileron", "rudder"):
            got = float(np.std(actuator_rate_deg_s(t, res.column(f"{surface}_pos_deg"))[window]))
            assert got == pytest.approx(math.degrees(rms[f"{surface}_rad_rate"]), rel=0.15), surface


def test_the_designs_turbulence_rms_is_the_descriptor_models():
    """design.turbulence_rms (the design's standard-form plant with its washout states, the controller as
    matrices) and response_rms (the Descriptor closed loop of controllers.controller) are two assemblies of the
    same loop: the same RMS surface rates (1e-6); the angles, which carry the quasi-static share of the
    pilot-held slow modes (shifted on each assembly's own eigenvectors), within 0.5 % (measured 0.27 %)."""
    from pyjsb_whirl.jsb import fcs
    from pyjsb_whirl.linear.structures import per_side
    from pyjsb_whirl.study import design
    cfg = build_config(controller="any")
    surfaces = ("aileron", "rudder")
    defaults = fcs.declared_defaults(cfg.root)
    plant = design.plant_grid(cfg, [40.0, 41.0], surfaces)
    ctrl = design.structure_fn("per-side", 2)[0]((per_side.gain_matrix(defaults, surfaces) /
                                                  per_side.SCALE).ravel(), 0.0)
    turb = gust_linear.Turbulence.of("moderate", qualify.TEST_ALTITUDE_M)
    rates, angles = design.turbulence_rms(plant, 0, ctrl, turb)
    model = assembly.linearize(build_config(control="on"), 40.0)
    rms = gust_linear.response_rms(controllers.closed_loop(model, controllers.controller(model.sites, defaults, cfg.options.dt)),
                                   40.0, turb)
    assert rates == pytest.approx([math.degrees(rms[f"{s}_rad_rate"]) for s in surfaces], rel=1e-6)
    assert angles == pytest.approx([math.degrees(rms[f"{s}_{a}_rad"]) for s in ("left", "right")
                                    for a in ("theta", "psi")], rel=5e-3)

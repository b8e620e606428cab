"""The airframe block of the linear model against independent results.

* JSBSim's own ``FGLinearization`` as the ``pyjsb-whirl airframe`` command
  uses it: the same eigenvalues when the trim is the same;
* the exact model (alpha' solved, exact state coordinates) against converged
  central differences through JSBSim and against JSBSim's time response to
  small surface steps (which also checks the surfaces' scaling to radians);
* the rate sensitivity against the aircraft's CL_alphadot and Cm_alphadot;
* the load columns by rigid-body mechanics against JSBSim with integration
  suspended, and against 1/m, 1/Iyy and the sign of r x F.
"""
import math

import numpy as np
import pytest
import scipy.linalg

jsbsim = pytest.importorskip("jsbsim")
pytest.importorskip("control")

from pyjsb_whirl.core.options import RunOptions  # noqa: E402
from pyjsb_whirl.jsb import linear_airframe as la  # noqa: E402
from pyjsb_whirl.jsb.airframe import airframe_modes  # noqa: E402
from pyjsb_whirl.jsb.simulation import Simulation  # noqa: E402
from pyjsb_whirl.jsb.units import LBF_PER_N, LBFFT_PER_NM, M_PER_FT  # noqa: E402

SPEED = 40.0
BARE = RunOptions(match_density=False)      # the airframe command's atmosphere: standard, no density matching


@pytest.fixture(scope="module")
def model():
    return la.linearize_airframe(SPEED)


@pytest.fixture(scope="module")
def direct():
    return la.linearize_airframe(SPEED, method="direct")


def trimmed(speed=SPEED, options=None, heading_deg=90.0):
    sim = Simulation.from_speed(speed, options=options)
    sim.fdm["ic/psi-true-deg"] = heading_deg
    sim.fdm.run_ic()
    sim.trim()
    return sim


def test_signals_are_named_with_units(model):
    sys = model.sys
    assert sys.name == "airframe"
    assert list(sys.state_labels) == list(la.STATE_NAMES)
    assert list(sys.input_labels) == list(la.SURFACE_INPUTS) + [
        f"{s}_{c}" for s in ("left", "right") for c in la.LOAD_COMPONENTS]
    assert list(sys.output_labels) == list(la.STATE_NAMES) + [n for n, _ in la.RATE_OUTPUTS]
    assert model.jsbsim.x_names == la.JSB_STATES and model.jsbsim.u_names == la.JSB_INPUTS
    # the rate outputs are the rows of the state equation
    for name, state in la.RATE_OUTPUTS:
        i, j = sys.output_labels.index(name), sys.state_labels.index(state)
        np.testing.assert_array_equal(sys.C[i], sys.A[j])
        np.testing.assert_array_equal(sys.D[i], sys.B[j])
    # the trim point, SI: speed, heading away from the wrap, surfaces in rad, loads in N
    assert model.x0["speed_mps"] == pytest.approx(SPEED, rel=1e-9)
    assert model.x0["psi_body_rad"] == pytest.approx(math.pi / 2, abs=1e-9)
    assert model.x0["altitude_m"] == pytest.approx(300.0, abs=1e-6)
    assert model.u0["elevator_rad"] == pytest.approx(math.radians(model.trim["elevator_deg"]), rel=1e-9)
    assert abs(model.u0["left_force_y_n"]) > 0.0 and model.trim["static_loads"]


def test_fglinearization_from_the_trimmed_ic_is_repeatable():
    """JSBSim's trim does not write the trimmed state into the IC, and FGLinearization starts from
    the IC: with the nacelles' static loads its first entry (V' against V) came out 3 % off.
    Started from the trimmed IC, a first and a repeated linearisation agree."""
    fdm = trimmed(options=BARE).fdm
    first = jsbsim.FGLinearization(fdm).system_matrix
    again = jsbsim.FGLinearization(fdm).system_matrix
    assert abs(first[0, 0] / again[0, 0] - 1.0) > 0.01           # the JSBSim 1.3.3 behaviour worked around
    fdm = trimmed(options=BARE).fdm
    first, again = la.fglinearization(fdm).A, la.fglinearization(fdm).A
    np.testing.assert_allclose(first, again, rtol=1e-5, atol=1e-7 * np.abs(again).max())


def test_rate_sensitivity_is_the_aircraft_alphadot_derivatives(model):
    """d(alpha')/d(alpha'_aero) = -rho S c CL_alphadot / (4 m), d(q')/d(alpha'_aero) =
    rho V S c^2 Cm_alphadot / (4 Iyy): whirl12.xml's CL_alphadot = 1.3, Cm_alphadot = -2.5."""
    fdm = trimmed().fdm
    rho, s, c = fdm["atmosphere/rho-slugs_ft3"], fdm["metrics/Sw-sqft"], fdm["metrics/cbarw-ft"]
    m, iyy, v = fdm["inertia/mass-slugs"], fdm["inertia/iyy-slugs_ft2"], fdm["velocities/vt-fps"]
    f_a = model.rate_sensitivity[:, 0]
    assert f_a[la.JSB_STATES.index("Alpha")] == pytest.approx(-rho * s * c * 1.3 / (4 * m), rel=1e-6)
    assert f_a[la.JSB_STATES.index("Q")] == pytest.approx(rho * v * s * c ** 2 * -2.5 / (4 * iyy), rel=1e-6)
    assert np.abs(model.rate_sensitivity[:, 1]).max() < 1e-12            # no beta' derivatives in whirl12


def test_exact_model_equals_converged_differences(model, direct):
    """FGLinearization with alpha' solved and the IC setters' coupling removed = central differences
    with alpha' converged at every point (a different path through JSBSim)."""
    for a, b in ((model.sys.A, direct.sys.A), (model.sys.B, direct.sys.B)):
        scale = np.abs(b[:9]).max(axis=1, keepdims=True)
        assert np.max(np.abs(a[:9] - b[:9]) / np.where(scale > 0, scale, 1.0)) < 2e-5
    ev, ev_d = np.linalg.eigvals(model.sys.A[:9, :9]), np.linalg.eigvals(direct.sys.A[:9, :9])
    assert max(np.min(np.abs(e - ev_d)) / max(abs(e), 1e-3) for e in ev) < 1e-5
    # what the corrections change: FGLinearization's Alpha row misses the CL_alphadot feedback
    raw = la.linearize_airframe(SPEED, exact=False)
    k = model.rate_sensitivity[la.JSB_STATES.index("Alpha"), 0]
    np.testing.assert_allclose(raw.sys.A[1, :4], model.sys.A[1, :4] * (1 - k), rtol=1e-4, atol=1e-6)
    assert abs(raw.sys.A[1, 1] / model.sys.A[1, 1] - 1) > 0.01


@pytest.mark.parametrize("speed", [30.0, 50.0, 80.0])
def test_eigenvalues_equal_the_airframe_command(speed):
    """Like for like: the bare airframe's trim (no nacelle loads), the standard atmosphere, heading 0
    and FGLinearization's matrices as they are, blocks as the command takes them."""
    ref = airframe_modes(speed)["modes"]
    m = la.linearize_airframe(speed, options=BARE, heading_deg=0.0, static_loads=False, exact=False)
    a = m.sys.A

    def block(names):
        idx = [la.STATE_NAMES.index(n) for n in names]
        return np.linalg.eigvals(a[np.ix_(idx, idx)])

    ev = np.concatenate([block(("speed_mps", "alpha_rad", "theta_body_rad", "q_rad_s")),
                         block(("beta_rad", "phi_rad", "p_rad_s", "r_rad_s"))])
    assert set(ref) == {"phugoid", "short_period", "roll", "spiral", "dutch_roll"}
    for name, mode in ref.items():
        e = complex(*mode["eigenvalue"])
        assert np.min(np.abs(ev - e)) / abs(e) < 2e-5, name
    # the exact model moves the short period (alpha' solved) and nothing else of note
    ex = la.linearize_airframe(speed, options=BARE, heading_deg=0.0, static_loads=False)
    ev_ex = np.linalg.eigvals(ex.sys.A)
    for name, mode in ref.items():
        e = complex(*mode["eigenvalue"])
        shift = np.min(np.abs(ev_ex - e)) / abs(e)
        if name == "short_period":
            assert 0.003 < shift < 0.015
        elif name != "phugoid":           # the full matrix couples the phugoid with altitude (density)
            assert shift < 1e-5, name


def test_surface_scales_are_measured():
    """whirl12's FCS: 20 deg of aileron and elevator, 25 deg of rudder per unit command."""
    scales = la.surface_scales(trimmed().fdm)
    assert scales == pytest.approx({"aileron_rad": math.radians(20.0), "elevator_rad": math.radians(20.0),
                                    "rudder_rad": math.radians(25.0)}, rel=1e-7)


_STATE_PROPS = ("velocities/vt-fps", "aero/alpha-rad", "attitude/theta-rad", "velocities/q-rad_sec",
                "aero/beta-rad", "attitude/phi-rad", "velocities/p-rad_sec", "attitude/psi-rad",
                "velocities/r-rad_sec")


def jsbsim_step(command, step, dt, t_end):
    """JSBSim's response of the first 9 states (SI) to a step, loop open, nacelle loads held.

    ``command``: an FCS property (``step`` in its units) or ``(site, component)`` of a load input
    (``step`` in N or N m). A command or load set before run n acts in run n and moves the state
    from run n + 1, so the state after run n + 1 is the response at n dt."""
    sim = trimmed(options=RunOptions(dt=dt))
    fdm = sim.fdm
    x0 = np.array([fdm[p] for p in _STATE_PROPS])
    if isinstance(command, str):
        fdm[command] = fdm[command] + step
    else:
        site = next(s for s in sim.coupling.sites if s.name == command[0])
        k = la.LOAD_COMPONENTS.index(command[1])
        moment = k >= 3
        name = site.moment if moment else site.force
        v = la._reaction_vector(fdm, name, moment)
        v[k % 3] += step * (LBFFT_PER_NM if moment else LBF_PER_N)
        la._write_reaction(fdm, name, moment, v)
    out = []
    for _ in range(int(round(t_end / dt)) + 1):
        fdm.run()
        out.append([fdm[p] for p in _STATE_PROPS])
    x = np.array(out) - x0
    x[:, 0] *= M_PER_FT
    return x


def linear_step(model, name, du, times):
    a, b = model.sys.A, model.sys.B[:, model.sys.input_labels.index(name)] * du
    n = len(a)
    m = np.zeros((n + 1, n + 1))
    m[:n, :n], m[:n, n] = a, b
    return np.array([scipy.linalg.expm(m * t)[:n, n] for t in times])[:, :9]


@pytest.mark.parametrize("surface, outputs", [
    ("elevator_rad", ("speed_mps", "alpha_rad", "theta_body_rad", "q_rad_s")),
    ("aileron_rad", ("beta_rad", "phi_rad", "p_rad_s", "r_rad_s")),
    ("rudder_rad", ("beta_rad", "phi_rad", "p_rad_s", "r_rad_s")),
])
def test_surface_columns_give_jsbsim_step_response(model, surface, outputs):
    """A +-0.02 deg surface step in JSBSim (central: no quadratic terms; two dt, Richardson: no
    first-order term of the integration) against the model's response to the same radians."""
    command = la.SURFACE_PROPERTIES[surface][0]
    step_norm, t_end, dt = 1e-3, 0.5, 1.0 / 1600
    truth = richardson_step(command, step_norm, dt, t_end)
    times = np.arange(0.0, t_end + 1e-9, dt)
    du = step_norm * model.surface_scale_rad[surface]
    lin = linear_step(model, surface, du, times)
    idx = [la.STATE_NAMES.index(n) for n in outputs]
    err = np.abs(lin[:, idx] - truth[:, idx]).max(axis=0) / np.abs(truth[:, idx]).max(axis=0)
    assert np.all(err < 2e-3), dict(zip(outputs, err))
    if surface == "elevator_rad":       # and FGLinearization as it is does not (the alpha' lag)
        raw = la.linearize_airframe(SPEED, exact=False)
        lin_raw = linear_step(raw, surface, du, times)
        err_raw = np.abs(lin_raw[:, idx] - truth[:, idx]).max(axis=0) / np.abs(truth[:, idx]).max(axis=0)
        assert err_raw.max() > 2 * err.max()


def richardson_step(command, step, dt, t_end):
    """The linear part (central in +-step) of JSBSim's step response, first-order dt error removed."""
    resp = {h: (jsbsim_step(command, step, h, t_end) - jsbsim_step(command, -step, h, t_end)) / 2
            for h in (dt, dt / 2)}
    return 2 * resp[dt / 2][::2] - resp[dt]


@pytest.mark.parametrize("site, component, outputs", [
    ("left", "force_z_n", ("alpha_rad", "q_rad_s", "beta_rad", "phi_rad", "p_rad_s", "r_rad_s")),
    ("right", "force_y_n", ("beta_rad", "phi_rad", "p_rad_s", "r_rad_s")),
    ("right", "moment_y_nm", ("speed_mps", "alpha_rad", "theta_body_rad", "q_rad_s")),
    ("left", "moment_z_nm", ("beta_rad", "phi_rad", "p_rad_s", "r_rad_s")),
])
def test_load_columns_give_jsbsim_step_response(model, site, component, outputs):
    """A +-0.1 N (N m) step of a nacelle's load on the airframe in JSBSim against the model."""
    t_end, dt, step = 0.5, 1.0 / 1600, 0.1
    truth = richardson_step((site, component), step, dt, t_end)
    times = np.arange(0.0, t_end + 1e-9, dt)
    lin = linear_step(model, f"{site}_{component}", step, times)
    idx = [la.STATE_NAMES.index(n) for n in outputs]
    err = np.abs(lin[:, idx] - truth[:, idx]).max(axis=0) / np.abs(truth[:, idx]).max(axis=0)
    assert np.all(err < 2e-3), dict(zip(outputs, err))


def test_load_columns_two_ways():
    """F/m and J^-1 (M + r x F) against the accelerations JSBSim computes for the same loads."""
    sim = trimmed()
    fdm, sites = sim.fdm, sim.coupling.sites
    analytic = la.load_columns_analytic(fdm, sites)
    measured = la.load_columns_jsbsim(fdm, sites)
    scale = np.abs(analytic).max(axis=1, keepdims=True)
    scale[scale == 0] = 1.0
    assert np.max(np.abs(analytic - measured) / scale) < 1e-10
    names = la.load_input_names(s.name for s in sites)
    col = dict(zip(names, analytic.T))
    mass, iyy = fdm["inertia/mass-slugs"], fdm["inertia/iyy-slugs_ft2"]
    q, vt, p, beta = (la.JSB_STATES.index(n) for n in ("Q", "Vt", "P", "Beta"))
    # q' per N m of pitching moment is 1/Iyy (SI); V' per N along x is cos(alpha) cos(beta)/m
    assert col["left_moment_y_nm"][q] == pytest.approx(1.0 / (iyy * 1.3558179483314004), rel=1e-9)
    alpha = fdm["aero/alpha-rad"]
    assert col["right_force_x_n"][vt] * M_PER_FT == pytest.approx(
        math.cos(alpha) * math.cos(fdm["aero/beta-rad"]) / (mass * 14.5939029372), rel=1e-6)
    # a downward force on the left nacelle rolls the aircraft left (r x F), on the right one right
    assert col["left_force_z_n"][p] < 0 < col["right_force_z_n"][p]
    # a side force to the right makes beta grow (wind from the right)
    assert col["left_force_y_n"][beta] > 0


def test_load_columns_jsbsim_option_gives_the_same_model(model):
    other = la.linearize_airframe(SPEED, loads="jsbsim")
    np.testing.assert_allclose(other.sys.B, model.sys.B, rtol=1e-8, atol=1e-12 * np.abs(model.sys.B).max())


def test_heading_enters_only_through_the_earth_rotation(model):
    north = la.linearize_airframe(SPEED, heading_deg=0.0)
    ev, ev_n = np.linalg.eigvals(model.sys.A[:9, :9]), np.linalg.eigvals(north.sys.A[:9, :9])
    assert max(np.min(np.abs(e - ev_n)) for e in ev) < 3e-4          # rad/s; Earth rate 7.3e-5 rad/s
    assert north.x0["psi_body_rad"] % (2 * math.pi) == pytest.approx(0.0, abs=1e-9) or \
        north.x0["psi_body_rad"] == pytest.approx(2 * math.pi, abs=1e-9)


def test_bad_arguments():
    fdm = trimmed().fdm
    sites = read_sites_of(fdm)
    with pytest.raises(ValueError, match="method"):
        la.airframe_model(fdm, sites, method="magic")
    with pytest.raises(ValueError, match="loads"):
        la.airframe_model(fdm, sites, loads="guess")
    with pytest.raises(ValueError, match="exact"):
        la.airframe_model(fdm, sites, method="direct", exact=False)


def read_sites_of(fdm):
    from pyjsb_whirl.jsb.fdm import aircraft_file, check_xml
    from pyjsb_whirl.jsb.paths import ROOT
    from pyjsb_whirl.jsb.sites import read_sites
    return read_sites(check_xml(aircraft_file(ROOT, "whirl12")))

"""Frames and units of the coupling (no JSBSim run): beta sign, eq 23 rotation, conversions."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core import nacelle
from pyjsb_whirl.core.aero import hub_coefficients
from pyjsb_whirl.jsb.coupling import airframe_loads, flow_angles_paper, rotation_matrix
from pyjsb_whirl.jsb.units import LBF_PER_N, LBFFT_PER_NM
from pyjsb_whirl.core.params import NacelleParams


def nacelle_sideslip(body_velocity, theta, psi):
    """Sideslip of the nacelle axis: asin(v_n/|V|), nacelle velocity through the air in nacelle axes."""
    v_n = rotation_matrix(theta, psi).T @ np.asarray(body_velocity, float)
    return math.asin(v_n[1] / np.linalg.norm(v_n)), math.atan2(v_n[2], v_n[0])


@pytest.mark.parametrize("beta_deg", [-3.0, 1.0, 2.5])
@pytest.mark.parametrize("sense", [1, -1])
def test_locked_nacelle_in_sideslip_equals_yawed_nacelle_in_still_air(beta_deg, sense):
    p = NacelleParams(sense=sense)
    c = hub_coefficients(p, 40.0)
    beta = math.radians(beta_deg)
    v = 40.0
    # JSBSim definition: v_body = V (cos a cos b, sin b, sin a cos b)
    slip_locked, _ = nacelle_sideslip([v * math.cos(beta), v * math.sin(beta), 0.0], 0.0, 0.0)
    # the yaw angle psi0 that gives the same nacelle sideslip in still air (flight along body x)
    psi0 = -slip_locked
    slip_yawed, _ = nacelle_sideslip([v, 0.0, 0.0], 0.0, psi0)
    assert slip_yawed == pytest.approx(slip_locked)
    al, be = flow_angles_paper(0.0, beta)
    locked = nacelle.loads(p, c, (0.0, 0.0, 0.0, 0.0), (al, 0.0, 0.0, be, 0.0, 0.0))
    yawed = nacelle.loads(p, c, (0.0, psi0, 0.0, 0.0))
    np.testing.assert_allclose(locked, yawed, rtol=1e-12, atol=1e-15)
    # wind from the right pushes a tractor rotor's in-plane force to the left (downwind)
    assert (locked[0] < 0) == (beta > 0)


@pytest.mark.parametrize("alpha_deg", [-2.0, 4.0])
def test_angle_of_attack_equals_nose_up_pitch(alpha_deg):
    p = NacelleParams()
    c = hub_coefficients(p, 40.0)
    a = math.radians(alpha_deg)
    v = 40.0
    _, aoa_locked = nacelle_sideslip([v * math.cos(a), 0.0, v * math.sin(a)], 0.0, 0.0)
    _, aoa_pitched = nacelle_sideslip([v, 0.0, 0.0], aoa_locked, 0.0)
    assert aoa_pitched == pytest.approx(aoa_locked)    # nose-up pitch theta0 sees alpha = theta0
    al, be = flow_angles_paper(a, 0.0)
    locked = nacelle.loads(p, c, (0.0,) * 4, (al, 0.0, 0.0, be, 0.0, 0.0))
    pitched = nacelle.loads(p, c, (a, 0.0, 0.0, 0.0))
    np.testing.assert_allclose(locked, pitched, rtol=1e-12)
    assert (locked[1] > 0) == (a > 0)                  # hub force up for positive alpha


def test_rotation_matrix_is_eq23_and_proper():
    th, ps = 0.3, -0.2
    r = rotation_matrix(th, ps)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)
    # nose-up pitch tilts the nacelle axis up (-z in body axes, z down); nose-right yaw to +y
    assert rotation_matrix(0.1, 0.0)[:, 0][2] < 0
    assert rotation_matrix(0.0, 0.1)[:, 0][1] > 0
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    np.testing.assert_allclose(r, [[cp * ct, -sp, cp * st], [sp * ct, cp, sp * st], [-st, 0, ct]])


def test_airframe_loads_components_and_thrust_tilt():
    f, m = airframe_loads(0.0, 0.0, fy=2.0, fz_up=3.0, m_theta=0.4, m_psi=-0.5, thrust=10.0)
    np.testing.assert_allclose(f, [0.0, 2.0, -3.0])      # F_z up -> body z down
    np.testing.assert_allclose(m, [0.0, 0.4, -0.5])
    th = 0.01
    f, _ = airframe_loads(th, 0.0, 0.0, 0.0, 0.0, 0.0, thrust=10.0)
    np.testing.assert_allclose(f, [10.0 * (math.cos(th) - 1), 0.0, -10.0 * math.sin(th)], atol=1e-14)
    f, _ = airframe_loads(th, 0.0, 0.0, 0.0, 0.0, 0.0, thrust=10.0, thrust_tilt=False)
    np.testing.assert_allclose(f, 0.0)


def test_unit_conversions():
    assert 1.0 / LBF_PER_N == pytest.approx(0.45359237 * 9.80665)            # 1 lbf in N
    assert 1.0 / LBFFT_PER_NM == pytest.approx(0.45359237 * 9.80665 * 0.3048)  # 1 lbf ft in N m


def test_written_out_loads_equal_the_eq23_matrix():
    rng = np.random.default_rng(3)
    for _ in range(5):
        th, ps, fy, fz, mth, mps, t0 = rng.normal(size=7) * [0.2, 0.2, 3, 3, 0.5, 0.5, 20]
        f, m = airframe_loads(th, ps, fy, fz, mth, mps, t0)
        r = rotation_matrix(th, ps)
        np.testing.assert_allclose(f, r @ [t0, fy, -fz] - [t0, 0, 0], atol=1e-12)
        np.testing.assert_allclose(m, r @ [0, mth, mps], atol=1e-12)

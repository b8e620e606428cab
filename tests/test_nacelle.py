"""Nacelle equations of motion (eqs 5-10): derivative, matrices, RK4 vs eigenvalues."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core import flutter
from pyjsb_whirl.core.aero import hub_coefficients
from pyjsb_whirl.core.nacelle import derivative, loads, rk4_step, state_matrix, step
from pyjsb_whirl.core.params import NacelleParams


@pytest.mark.parametrize("sense", [1, -1])
@pytest.mark.parametrize("changes", [{}, {"k_psi": 9.0, "c_psi": 0.03}])
def test_derivative_equals_independently_assembled_state_matrix(sense, changes):
    p = NacelleParams(sense=sense).replace(**changes)
    c = hub_coefficients(p, 33.0)
    a = state_matrix(p, c)
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = rng.normal(size=4) * [0.01, 0.01, 0.5, 0.5]
        np.testing.assert_allclose(derivative(p, c, x), a @ x, rtol=1e-12, atol=1e-12)


def test_rk4_is_fourth_order_on_exponential():
    # y' = -y: global error at t=1 scales as dt^4
    errs = []
    for n in (10, 20):
        y = (1.0,)
        for _ in range(n):
            y = rk4_step(lambda t, v: (-v[0],), y, 1.0 / n)
        errs.append(abs(y[0] - math.exp(-1)))
    assert errs[0] / errs[1] == pytest.approx(16, rel=0.1)


def _simulate(p, speed, t_end, dt=5e-4):
    c = hub_coefficients(p, speed)
    x = (0.01, 0.0, 0.0, 0.0)
    out = [x]
    for _ in range(int(round(t_end / dt))):
        x = step(p, c, x, dt)
        out.append(x)
    return np.arange(len(out)) * dt, np.array(out)


@pytest.mark.parametrize("speed", [25.0, 45.0])
def test_rk4_response_matches_eigenvalue(speed):
    """Isotropic mount: the backward mode is a circular whirl z = theta + i psi ~ exp(lambda t)."""
    p = NacelleParams()
    t, x = _simulate(p, speed, 1.5)
    keep = t > 0.2                          # forward mode (sigma ~ -250 1/s) long gone
    z = x[keep, 0] + 1j * x[keep, 1]
    sigma = np.polyfit(t[keep], np.log(np.abs(z)), 1)[0]
    omega = np.polyfit(t[keep], np.unwrap(np.angle(z)), 1)[0]
    back = flutter.modes(p, speed)[0]
    assert back.direction == "backward"
    assert sigma == pytest.approx(back.eigenvalue.real, rel=0.01)
    # z rotates with +omega (hub up, then right): the backward sense for a sense +1 rotor
    assert omega == pytest.approx(back.eigenvalue.imag, rel=0.01)


def test_constant_flow_angle_gives_static_deflection():
    """With a constant alpha the nacelle settles at K_total x = aerodynamic forcing."""
    p = NacelleParams()
    c = hub_coefficients(p, 30.0)
    alpha = 0.05
    base = (alpha, 0.0, 0.0, 0.0, 0.0, 0.0)
    x = (0.0, 0.0, 0.0, 0.0)
    for _ in range(8000):
        x = step(p, c, x, 5e-4, base)
    # equilibrium: derivative zero
    np.testing.assert_allclose(derivative(p, c, x, base), 0.0, atol=1e-9)
    # the aerodynamic pivot moments are carried by the springs alone
    fy, fz, my, mz, mth, mps = loads(p, c, x, base)
    assert mth == pytest.approx(p.k_theta * x[0], rel=1e-9)
    assert mps == pytest.approx(p.k_psi * x[1], rel=1e-9)


def test_base_rates_enter_like_nacelle_rates():
    """Paper form, eqs 9-10: alpha_dot adds to theta_dot in the aerodynamic and gyroscopic terms only."""
    p = NacelleParams()
    c = hub_coefficients(p, 30.0)
    x = (0.0, 0.0, 0.2, 0.0)
    d_state = derivative(p, c, x, form="paper")
    d_base = derivative(p, c, (0.0, 0.0, 0.0, 0.0), (0.0, 0.2, 0.0, 0.0, 0.0, 0.0), form="paper")
    # the structural damping C_theta*theta_dot is the only difference in theta''
    assert d_state[2] - d_base[2] == pytest.approx(-p.c_theta * 0.2 / p.i_n)
    assert d_state[3] == pytest.approx(d_base[3])
    # eq 7: alpha'' is an inertial base excitation, theta'' = theta*'' - alpha''
    d_acc = derivative(p, c, (0.0,) * 4, (0.0, 0.0, 3.0, 0.0, 0.0, 0.0), form="paper")
    assert d_acc[2] == pytest.approx(-3.0)


def test_unrolled_rk4_equals_generic_rk4():
    from pyjsb_whirl.core.nacelle import _rk4_4
    p = NacelleParams()
    c = hub_coefficients(p, 41.0)
    base = (0.02, 0.3, -2.0, -0.01, 0.1, 4.0)
    fun = lambda tau, y: derivative(p, c, y, base)
    x = (0.01, -0.02, 0.3, -0.1)
    np.testing.assert_allclose(_rk4_4(fun, x, 0.0025), rk4_step(fun, x, 0.0025), rtol=1e-14, atol=1e-16)

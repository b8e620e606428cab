"""The coupled run's scalar kernel against the equation-by-equation reference of nacelle.py."""
import numpy as np
import pytest

from pyjsb_whirl import nacelle
from pyjsb_whirl.aero import hub_coefficients
from pyjsb_whirl.kernel import NacelleKernel
from pyjsb_whirl.params import NacelleParams

CASES = [
    ({}, 37.3, 1.1),
    ({"sense": -1}, 37.3, 1.1),
    ({"k_psi": 9.0, "c_psi": 0.03, "pivot_ratio": 0.4}, 52.0, 1.225),
    ({"sense": -1, "i_x": 2e-4, "omega": 250.0}, 30.0, 0.9),
    ({}, 0.0, 1.225),                       # hover: lambda = 0 limits
    ({}, 1000.0, 1.225),                    # lambda > 4: the series branch of A1-A3
]


def _samples(seed=3, n=6):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        x = tuple(rng.normal(size=4) * [0.02, 0.02, 0.8, 0.8])
        b = tuple(rng.normal(size=6) * [0.05, 0.5, 20.0, 0.05, 0.5, 20.0])
        yield x, b


@pytest.mark.parametrize("changes,speed,rho", CASES)
def test_loads_and_acceleration_equal_reference(changes, speed, rho):
    p = NacelleParams().replace(**changes)
    k = NacelleKernel(p)
    c_ref, c = hub_coefficients(p, speed, rho), k.coefficients(speed, rho)
    for x, b in _samples():
        np.testing.assert_allclose(k.loads(c, x, b), nacelle.loads(p, c_ref, x, b), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(k.acceleration(c, x, b), nacelle.derivative(p, c_ref, x, b)[2:],
                                   rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("changes,speed,rho", CASES)
def test_step_equals_reference_rk4(changes, speed, rho):
    p = NacelleParams().replace(**changes)
    k = NacelleKernel(p)
    c_ref, c = hub_coefficients(p, speed, rho), k.coefficients(speed, rho)
    for x, b in _samples(seed=5):
        for dt in (0.0025, 0.0005):
            np.testing.assert_allclose(k.step(c, x, dt, b), nacelle.step(p, c_ref, x, dt, b),
                                       rtol=1e-12, atol=1e-13)


def test_long_run_stays_with_reference():
    """2000 steps near the flutter speed, where rounding differences would grow fastest."""
    p = NacelleParams()
    k = NacelleKernel(p)
    c_ref, c = hub_coefficients(p, 38.1, 1.225), k.coefficients(38.1, 1.225)
    x_ref = x = (0.01, -0.005, 0.0, 0.0)
    b = (0.02, 0.1, 0.0, 0.0, 0.0, 0.0)
    for _ in range(2000):
        x, x_ref = k.step(c, x, 0.0025, b), nacelle.step(p, c_ref, x_ref, 0.0025, b)
    np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-12)

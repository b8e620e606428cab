"""The coupled run's scalar kernel against the equation-by-equation reference of nacelle.py."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core import kernel

from pyjsb_whirl.core import nacelle
from pyjsb_whirl.core.aero import hub_coefficients
from pyjsb_whirl.jsb.coupling import rotation_matrix
from pyjsb_whirl.core.params import NacelleParams

CASES = [
    ({}, 37.3, 1.1),
    ({"sense": -1}, 37.3, 1.1),
    ({"k_psi": 9.0, "c_psi": 0.03, "pivot_ratio": 0.4}, 52.0, 1.225),
    ({"sense": -1, "i_x": 2e-4, "omega": 250.0}, 30.0, 0.9),
    ({}, 0.0, 1.225),                       # hover: lambda = 0 limits
    ({}, 1000.0, 1.225),                    # lambda > 4: the series branch of A1-A3
]
DT = 0.0025


def _samples(seed=3, n=6):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        x = tuple(rng.normal(size=4) * [0.02, 0.02, 0.8, 0.8])
        b = tuple(rng.normal(size=6) * [0.05, 0.5, 20.0, 0.05, 0.5, 20.0])
        yield x, b


def _setup(changes, speed, rho):
    p = NacelleParams().replace(**changes)
    k = kernel.constants(p)
    return p, k, hub_coefficients(p, speed, rho), kernel.coefficients(k, speed, rho)


@pytest.mark.parametrize("changes,speed,rho", CASES)
def test_loads_and_acceleration_equal_reference(changes, speed, rho):
    p, k, c_ref, c = _setup(changes, speed, rho)
    for x, b in _samples():
        np.testing.assert_allclose(kernel.loads(k, c, x, b), nacelle.loads(p, c_ref, x, b), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(kernel.acceleration(k, c, x, b), nacelle.derivative(p, c_ref, x, b)[2:],
                                   rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("changes,speed,rho", CASES)
def test_step_equals_reference_rk4(changes, speed, rho):
    p, k, c_ref, c = _setup(changes, speed, rho)
    for x, b in _samples(seed=5):
        for dt in (DT, DT / 5):
            np.testing.assert_allclose(kernel.step(k, c, x, dt, b), nacelle.step(p, c_ref, x, dt, b),
                                       rtol=1e-12, atol=1e-13)


def test_long_run_stays_with_reference():
    """2000 steps near the flutter speed, where rounding differences would grow fastest."""
    p, k, c_ref, c = _setup({}, 38.1, 1.225)
    x_ref = x = (0.01, -0.005, 0.0, 0.0)
    b = (0.02, 0.1, 0.0, 0.0, 0.0, 0.0)
    for _ in range(2000):
        x, x_ref = kernel.step(k, c, x, DT, b), nacelle.step(p, c_ref, x_ref, DT, b)
    np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-12)


def test_advance_fits_the_quadratic_base_motion():
    """The base motion over the step: alpha(t + dt) as given, slope at t kept, curvature from both."""
    p, k, c_ref, c = _setup({}, 36.0, 1.2)
    x, b = next(_samples(seed=7))
    a1, ad0, b1, bd0 = b[0] + 0.004, 0.9, b[3] - 0.002, -0.3
    out = kernel.advance(k, c, x, b, DT, a1, ad0, b1, bd0)
    add = 2 * (a1 - b[0] - ad0 * DT) / DT ** 2
    bdd = 2 * (b1 - b[3] - bd0 * DT) / DT ** 2
    np.testing.assert_allclose(out[:4], nacelle.step(p, c_ref, x, DT, (b[0], ad0, add, b[3], bd0, bdd)),
                               rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(out[4:], (a1, ad0 + add * DT, add, b1, bd0 + bdd * DT, bdd), rtol=1e-12)


@pytest.mark.parametrize("mount", [False, True])
@pytest.mark.parametrize("tilt", [False, True])
@pytest.mark.parametrize("sense", [1, -1])
def test_outputs_against_independent_assembly(mount, tilt, sense):
    """Mid-step rates, hub loads, and eq 23 by the rotation matrix, plus -omega x h."""
    p, k, c_ref, c = _setup({"sense": sense}, 37.0, 1.2)
    x, b = next(_samples(seed=11))
    rates, thrust, fu, mu = (0.3, -0.2, 0.5), 6.0, 0.2248, 0.7376
    o = kernel.outputs(k, c, x, b, DT, *rates, thrust, mount, tilt, True, fu, mu)
    fy, fz, my, mz, mth, mps = nacelle.loads(p, c_ref, x, b)
    if mount:
        mth, mps = p.k_theta * x[0] + p.c_theta * x[2], p.k_psi * x[1] + p.c_psi * x[3]
    np.testing.assert_allclose(o[:7], (fy, fz, my, mz, mth, mps, thrust), rtol=1e-12, atol=1e-13)
    acc = nacelle.derivative(p, c_ref, x, b)[2:]
    mid = (x[0] + DT / 2 * x[2], x[1] + DT / 2 * x[3], x[2] + DT / 2 * acc[0], x[3] + DT / 2 * acc[1])
    np.testing.assert_allclose(o[7:11], mid, rtol=1e-12)
    np.testing.assert_allclose(o[11:15], (fy, fz, my, mz), rtol=1e-12, atol=1e-13)
    r = rotation_matrix(x[0], x[1])
    t0 = thrust if tilt else 0.0
    force = r @ [t0, fy, -fz] - [t0, 0.0, 0.0]
    h = np.array([-sense * p.i_x * p.omega, 0.0, 0.0])
    moment = r @ [0.0, mth, mps] - np.cross(rates, h)
    for got, vec, unit in ((o[15:19], force, fu), (o[19:23], moment, mu)):
        norm = np.linalg.norm(vec)
        assert got[0] == pytest.approx(norm * unit, rel=1e-12)
        np.testing.assert_allclose(got[1:], vec / norm, rtol=1e-12, atol=1e-14)


def test_zero_vector_gets_direction_x():
    p, k, c_ref, c = _setup({}, 37.0, 1.2)
    o = kernel.outputs(k, c, (0.0,) * 4, (0.0,) * 6, DT, 0.0, 0.0, 0.0, 0.0, False, True, False, 1.0, 1.0)
    assert o[15:19] == (0.0, 1.0, 0.0, 0.0) and o[19:23] == (0.0, 1.0, 0.0, 0.0)


def test_advance_and_outputs_is_advance_then_outputs():
    p, k, c_ref, c = _setup({"sense": -1}, 40.0, 1.2)
    x, b = next(_samples(seed=13))
    flow = (b[0] + 0.001, 0.5, b[3], -0.2)
    rest = (0.1, 0.2, -0.1, 5.0, False, True, True, 0.2248, 0.7376)
    cn = kernel.coefficients(k, 41.0, 1.19)
    out = kernel.advance_and_outputs(k, c, x, b, DT, cn, *flow, *rest)
    xb = kernel.advance(k, c, x, b, DT, *flow)
    assert out == xb + kernel.outputs(k, cn, xb[:4], xb[4:], DT, *rest)
    assert len(out) == 33 and all(math.isfinite(v) for v in out)


def test_coefficients_do_not_depend_on_the_rotation_sense():
    """The coupling computes one set for counter-rotating nacelles."""
    k1, k2 = (kernel.constants(NacelleParams(sense=s)) for s in (1, -1))
    assert kernel.coefficients(k1, 44.0, 1.2) == kernel.coefficients(k2, 44.0, 1.2)

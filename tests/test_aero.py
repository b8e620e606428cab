"""Propeller aerodynamics (eqs 11-18): closed forms vs quadrature, hub-load structure."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core.aero import (a_integrals, a_integrals_quadrature, hub_coefficients,
                              hub_loads, inflow_ratio, pivot_moments)
from pyjsb_whirl.core.params import NacelleParams

CHORD_RATIO = 0.026 / 0.2032


@pytest.mark.parametrize("lam", list(np.geomspace(0.01 / math.pi, 3.0, 25)) + [3.9, 4.1, 10.0, 50.0])
def test_closed_form_matches_quadrature(lam):
    closed = a_integrals(lam, CHORD_RATIO)
    quad = a_integrals_quadrature(lam, CHORD_RATIO)
    np.testing.assert_allclose(closed, quad, rtol=1e-9, atol=1e-14)


def test_zero_inflow_limits():
    a1, a2, a3 = a_integrals(0.0, 1.0)
    assert (a1, a2) == (0.0, 0.0)
    assert a3 == pytest.approx(0.25)
    # continuity at small lam
    np.testing.assert_allclose(a_integrals(1e-7, 1.0), (0.0, 0.0, 0.25), atol=1e-6)


def test_large_inflow_asymptotes():
    # lam >> 1: 1/sqrt(lam^2+eta^2) ~ 1/lam, so A1 -> lam, A2 -> 1/3, A3 -> 1/(5 lam)
    lam = 1e3
    a1, a2, a3 = a_integrals(lam, 1.0)
    assert a1 == pytest.approx(lam, rel=1e-6)
    assert a2 == pytest.approx(1 / 3, rel=1e-6)
    assert a3 == pytest.approx(1 / (5 * lam), rel=1e-5)


def test_inflow_ratio_reading_of_mu_over_pi():
    # eqs 16-18 parameter mu/pi is V/(Omega R); mu is then the advance ratio J = V/(nD)
    v, omega, r = 40.0, 840.0, 0.2032
    n, d = omega / (2 * math.pi), 2 * r
    j = v / (n * d)
    assert inflow_ratio(v, omega, r) == pytest.approx(j / math.pi)


def test_hub_loads_scale_and_symmetry():
    p = NacelleParams()
    c = hub_coefficients(p, 40.0)
    # K_a = 1/2 rho cl_alpha R^4 Omega^2 (eq 15), times N_b/2
    assert c.f0 == pytest.approx(0.5 * p.n_blades * 0.5 * p.rho * p.cl_alpha * p.radius ** 4 * p.omega ** 2)
    assert c.m0 == pytest.approx(c.f0 * p.radius)
    # A pitched nacelle gives a vertical force and yaw moment, no side force (eqs 11-14)
    fy, fz, my, mz = hub_loads(c, 0.01, 0.0, 0.0, 0.0)
    assert fy == 0.0 and my == 0.0 and fz > 0 and mz > 0
    # the same angle in yaw gives the same magnitudes in the other axes
    fy2, fz2, my2, mz2 = hub_loads(c, 0.0, 0.01, 0.0, 0.0)
    assert fy2 == pytest.approx(fz) and my2 == pytest.approx(mz) and fz2 == 0.0 and mz2 == 0.0
    # linear in the inputs
    x = np.array([0.01, -0.02, 0.3, 0.1])
    np.testing.assert_allclose(np.array(hub_loads(c, *(2 * x))), 2 * np.array(hub_loads(c, *x)))


def test_pivot_moment_is_hub_force_lever_plus_hub_moment():
    p = NacelleParams()
    c = hub_coefficients(p, 30.0)
    fy, fz, my, mz = 1.0, 2.0, 0.3, 0.4
    mth, mps = pivot_moments(c, fy, fz, my, mz)
    ar = p.pivot_ratio * p.radius
    assert mth == pytest.approx(-my + ar * fz)
    assert mps == pytest.approx(mz + ar * fy)

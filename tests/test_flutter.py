"""Isolated flutter: eigen solver vs the closed-form complex-coordinate reduction."""
import itertools

import numpy as np
import pytest

from pyjsb_whirl.core import flutter
from pyjsb_whirl.core.params import NacelleParams


def test_table1_isolated_flutter():
    res = flutter.critical_speed(NacelleParams())
    assert res.critical_speed_mps == pytest.approx(38.12, abs=0.02)
    assert res.frequency_rad_s == pytest.approx(54.66, abs=0.05)
    assert res.mode == "backward"


@pytest.mark.parametrize("k, omega, c", list(itertools.product([3.0, 6.0, 12.0], [600.0, 840.0, 1100.0],
                                                                 [0.005, 0.015, 0.03])))
def test_eigen_critical_speed_matches_closed_form(k, omega, c):
    p = NacelleParams(k_theta=k, k_psi=k, omega=omega, c_theta=c, c_psi=c)
    eig = flutter.critical_speed(p)
    closed = flutter.closed_form_critical_speed(p)
    assert eig.critical_speed_mps == pytest.approx(closed.critical_speed_mps, rel=1e-6)
    assert eig.frequency_rad_s == pytest.approx(closed.frequency_rad_s, rel=1e-6)
    assert eig.mode == "backward"


@pytest.mark.parametrize("sense", [1, -1])
@pytest.mark.parametrize("speed", [0.0, 10.0, 38.0, 80.0])
def test_eigenvalues_match_complex_roots(speed, sense):
    p = NacelleParams(sense=sense)
    a = flutter.state_matrix(p, flutter.hub_coefficients(p, speed))
    eig = np.sort_complex(np.linalg.eigvals(a))
    closed = np.sort_complex(flutter.complex_roots(p, speed))
    np.testing.assert_allclose(eig, closed, rtol=1e-9)


def test_gyroscopic_frequencies_in_vacuum():
    """Aerodynamics removed (rho -> 0), no damping: I w^2 -/+ I_x Omega w = k."""
    p = NacelleParams(rho=1e-12, c_theta=0.0, c_psi=0.0)
    ms = flutter.modes(p, 0.0)
    wb, wf = flutter.gyroscopic_frequencies(p)
    assert [m.direction for m in ms] == ["backward", "forward"]
    assert ms[0].frequency_rad_s == pytest.approx(wb, rel=1e-9)
    assert ms[1].frequency_rad_s == pytest.approx(wf, rel=1e-9)
    assert abs(ms[0].eigenvalue.real) < 1e-6
    # and without spin both collapse to sqrt(k/I_n)
    p0 = NacelleParams(rho=1e-12, c_theta=0.0, c_psi=0.0, i_x=1e-12)
    assert flutter.modes(p0, 0.0)[1].frequency_rad_s == pytest.approx(np.sqrt(6.0 / 1.78e-4), rel=1e-6)


@pytest.mark.parametrize("changes", [{}, {"k_psi": 8.0}, {"c_theta": 0.03}, {"omega": 1000.0, "k_theta": 4.0}])
def test_mirror_symmetry_of_rotation_sense(changes):
    p = NacelleParams().replace(**changes)
    a = flutter.critical_speed(p)
    b = flutter.critical_speed(p.replace(sense=-1))
    assert b.critical_speed_mps == pytest.approx(a.critical_speed_mps, rel=1e-9)
    assert b.frequency_rad_s == pytest.approx(a.frequency_rad_s, rel=1e-9)
    assert b.mode == a.mode


def test_damping_ratio_crosses_zero_at_critical_speed():
    p = NacelleParams()
    vc = flutter.critical_speed(p).critical_speed_mps
    below = flutter.modes(p, vc - 0.5)[0].damping_ratio
    above = flutter.modes(p, vc + 0.5)[0].damping_ratio
    assert below > 0 > above


def test_stiffer_mount_flutters_later():
    v6 = flutter.critical_speed(NacelleParams()).critical_speed_mps
    v12 = flutter.critical_speed(NacelleParams(k_theta=12.0, k_psi=12.0)).critical_speed_mps
    assert v12 > v6


def test_anisotropic_mount_needs_eigen_solver():
    with pytest.raises(ValueError):
        flutter.closed_form_critical_speed(NacelleParams(k_psi=7.0))


def test_static_divergence_is_not_flutter():
    """A stiff pitch mount (k_theta = 100) loses its yaw stiffness to the aerodynamic a A1'
    term first: a real root crosses zero, reported as divergence at frequency 0."""
    from pyjsb_whirl.core.params import NacelleParams
    p = NacelleParams(k_theta=100.0)
    res = flutter.critical_speed(p)
    assert res.kind == "divergence" and res.frequency_rad_s == 0.0
    vals = np.linalg.eigvals(flutter.state_matrix(p, flutter.hub_coefficients(p, res.critical_speed_mps)))
    top = vals[np.argmax(vals.real)]
    assert abs(top.real) < 1e-6 and top.imag == 0.0
    assert flutter.critical_speed(NacelleParams()).kind == "flutter"


def test_rk4_limit_is_where_the_step_stops_decaying():
    """The accepted step follows RK4's stability region for the nacelle's fastest eigenvalue,
    checked against the spectral radius of RK4's own step matrix for the isolated nacelle."""
    from pyjsb_whirl.core.errors import UserError
    p = NacelleParams()
    limit, lam = flutter.rk4_stability_limit(p, 30.0)
    assert lam.real < -200 and abs(lam.imag) > 500                     # the forward whirl
    a = flutter.state_matrix(p, flutter.hub_coefficients(p, 30.0))

    def radius(dt):
        m, term = np.eye(4), np.eye(4)
        for n in range(1, 5):
            term = term @ (a * dt) / n
            m = m + term
        return np.max(np.abs(np.linalg.eigvals(m)))

    assert radius(0.99 * limit) < 1.0 < radius(1.01 * limit)
    flutter.check_step(p, 30.0, 0.0025)
    with pytest.raises(UserError, match="RK4 is stable up to 0.0043"):
        flutter.check_step(p, 30.0, 0.005)

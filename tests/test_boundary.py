"""The root search on zeta(V), against known functions."""
import pytest

from pyjsb_whirl.ident.boundary import find_boundary
from pyjsb_whirl.core.errors import UserError


@pytest.mark.parametrize("guess", [30.0, 38.0, 41.0, 55.0, 79.0])
def test_linear_zeta_found_to_tolerance_in_few_runs(guess):
    r = find_boundary(lambda v: (0.02 * (41.234 - v), 55.0), guess, 30.0, 80.0, tol=0.05)
    assert r.critical_speed_mps == pytest.approx(41.234, abs=1e-6)    # linear: the secant is exact
    assert r.bracket[1] - r.bracket[0] <= 0.05
    assert r.simulations <= 7


def test_smooth_nonlinear_zeta():
    r = find_boundary(lambda v: (0.3 - 0.002 * v * v / 10 - 0.001 * v, 50.0 + v / 10), 35.0, 30.0, 80.0, tol=0.05)
    lo, hi = r.bracket
    truth = (-0.001 + (0.001 ** 2 + 4 * 0.0002 * 0.3) ** 0.5) / (2 * 0.0002)   # root of the quadratic
    assert lo <= truth + 1e-3 and hi >= truth - 1e-3 and hi - lo <= 0.05
    assert r.frequency_rad_s == pytest.approx(50.0 + truth / 10, abs=0.01)


def test_step_in_zeta_is_bisected():
    r = find_boundary(lambda v: ((0.01 if v < 44.3 else -0.5), 50.0), 40.0, 30.0, 80.0, tol=0.05)
    lo, hi = r.bracket
    assert lo < 44.3 <= hi and hi - lo <= 0.05
    assert r.simulations <= 20


def test_no_crossing_in_range():
    with pytest.raises(UserError, match="no damping zero crossing"):
        find_boundary(lambda v: (0.1, 50.0), 40.0, 30.0, 80.0)

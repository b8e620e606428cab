"""Damping identification (peak fit, matrix pencil) on synthetic and simulated responses."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core.aero import hub_coefficients
from pyjsb_whirl.ident.damping import DampingEstimate, estimate, matrix_pencil, peak_fit, peak_fits
from pyjsb_whirl.core.flutter import modes
from pyjsb_whirl.core.nacelle import state_matrix, step
from pyjsb_whirl.core.params import NacelleParams

DT = 0.0025
T = np.arange(0.0, 4.0, DT)
WN = 55.0
METHODS = [peak_fit, matrix_pencil]


def mode(zeta, wn=WN, amp=1.0, phi=0.3, t=T):
    """amp exp(-zeta wn t) cos(wd t + phi) and its damped frequency wd."""
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    return amp * np.exp(-zeta * wn * t) * np.cos(wd * t + phi), wd


def slow(t=T):
    """Offset plus aircraft-like slow motion at 2 rad/s."""
    return 0.5 + 0.5 * np.sin(2.0 * t + 0.1)


def check(r, zeta, wd, tol_zeta=0.005, tol_w=0.005):
    assert isinstance(r, DampingEstimate)
    assert r.ok, r.reason
    assert r.zeta == pytest.approx(zeta, abs=tol_zeta)
    assert r.omega_d_rad_s == pytest.approx(wd, rel=tol_w)
    assert r.omega_n_rad_s == pytest.approx(math.hypot(r.sigma_1_s, r.omega_d_rad_s))
    assert r.zeta == pytest.approx(-r.sigma_1_s / r.omega_n_rad_s)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("zeta", [0.05, 0.02, 0.0, -0.02, -0.05, 0.1])
@pytest.mark.parametrize("hint", [55.0, None])
def test_single_mode_with_offset_and_slow_motion(method, zeta, hint):
    y, wd = mode(zeta)
    r = method(T, y + slow(), omega_hint=hint)
    check(r, zeta, wd)
    assert r.method == method.__name__


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("zeta", [0.05, 0.0, -0.05, 0.1])
def test_single_mode_with_noise_40db(method, zeta):
    y, wd = mode(zeta)
    noise = 0.01 * np.random.default_rng(7).standard_normal(T.size)   # 40 dB below amp 1
    check(method(T, y + slow() + noise, omega_hint=55.0), zeta, wd)


def test_pure_mode_is_recovered_very_accurately():
    # tighter than the spec: both are exact for one noise-free mode
    y, wd = mode(0.03)
    for method in METHODS:
        check(method(T, y, omega_hint=55.0), 0.03, wd, tol_zeta=2e-4, tol_w=1e-3)


def test_two_close_modes():
    y1, wd1 = mode(0.02, wn=55.0)
    y2, wd2 = mode(0.06, wn=60.0, amp=0.6, phi=1.0)
    y = y1 + y2 + slow()
    check(matrix_pencil(T, y, omega_hint=55.0), 0.02, wd1)
    check(matrix_pencil(T, y, omega_hint=60.0), 0.06, wd2)
    # the peak fit follows the beat envelope: it promises only a frequency
    # between the two modes, not either damping ratio
    r = peak_fit(T, y, omega_hint=57.0)
    assert r.ok, r.reason
    assert wd1 - 1.0 < r.omega_d_rad_s < wd2 + 1.0


@pytest.mark.parametrize("method", METHODS)
def test_growing_to_large_amplitude(method):
    # zeta -0.1: grows by exp(22) ~ 4e9 over 4 s from 1e-6
    y, wd = mode(-0.1, amp=1e-6)
    r = method(T, y + 1e-3 * slow(), omega_hint=55.0)
    check(r, -0.1, wd)
    assert r.sigma_1_s > 0


@pytest.mark.parametrize("noise", [1e-3, 1e-2])
def test_peak_fit_stops_at_noise_floor(noise):
    # zeta 0.1 sinks below the noise at t_n = ln(1/noise)/sigma (1.3 s, 0.8 s);
    # the rest of the 4 s (~140 extrema in all) is noise and must not be fitted
    y, wd = mode(0.1, phi=0.0)
    y = y + noise * np.random.default_rng(3).standard_normal(T.size)
    r = peak_fit(T, y, omega_hint=55.0)
    check(r, 0.1, wd)
    t_noise = math.log(1.0 / noise) / (0.1 * WN)
    assert 6 <= r.n_used <= t_noise * wd / math.pi   # extrema before t_noise at most


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", ["constant", "short", "slow_only", "noise_only", "decay_no_osc",
                                  "nan", "length"])
def test_degenerate_input_is_not_ok(method, case):
    t, y = T, np.full(T.size, 0.3)
    if case == "short":
        t, y = T[:10], mode(0.02)[0][:10]
    elif case == "slow_only":
        y = slow()
    elif case == "noise_only":
        y = 1e-3 * np.random.default_rng(5).standard_normal(T.size)
    elif case == "decay_no_osc":
        y = 1.0 + np.exp(-3.0 * T)
    elif case == "nan":
        y = mode(0.02)[0].copy()
        y[100] = np.nan
    elif case == "length":
        y = y[:-1]
    r = method(t, y, omega_hint=55.0)
    assert not r.ok
    assert r.reason
    assert math.isnan(r.zeta) and math.isnan(r.omega_d_rad_s) and math.isnan(r.sigma_1_s)


def test_estimate_returns_both():
    y, wd = mode(0.04)
    out = estimate(T, y + slow(), omega_hint=55.0)
    assert set(out) == {"peak_fit", "matrix_pencil"}
    for r in out.values():
        check(r, 0.04, wd)


def test_time_window():
    # 1 s of junk before the mode starts; t_start excludes it
    y, wd = mode(0.03, t=T - 1.0)
    y[T < 1.0] = 5.0 * np.sin(9.0 * T[T < 1.0])
    for method in METHODS:
        check(method(T, y, omega_hint=55.0, t_start=1.05), 0.03, wd)


def simulate_theta(p, speed, dt=DT, duration=3.0):
    c = hub_coefficients(p, speed)
    x = (0.01, 0.0, 0.0, 0.0)
    n = int(round(duration / dt))
    theta = np.empty(n + 1)
    theta[0] = x[0]
    for k in range(n):
        x = step(p, c, x, dt)
        theta[k + 1] = x[0]
    return np.arange(n + 1) * dt, theta


@pytest.mark.parametrize("speed", [30.0, 45.0])
def test_against_state_matrix_eigenvalue(speed):
    p = NacelleParams()
    backward = modes(p, speed)[0]
    assert backward.direction == "backward"
    # the simulated model is the one whose eigenvalues modes() reports
    lam = np.linalg.eigvals(state_matrix(p, hub_coefficients(p, speed)))
    assert np.min(np.abs(lam - backward.eigenvalue)) < 1e-9
    t, theta = simulate_theta(p, speed)
    for method in METHODS:
        r = method(t, theta, omega_hint=backward.frequency_rad_s, t_start=0.2)
        assert r.ok, r.reason
        assert r.zeta == pytest.approx(backward.damping_ratio, abs=0.005)
        assert r.omega_d_rad_s == pytest.approx(backward.frequency_rad_s, rel=0.005)


def test_least_damped_selection_in_band():
    """Two modes in the whirl band: 'least_damped' returns the less stable one."""
    t = np.arange(0, 4, 0.0025)
    y = (np.exp(-0.08 * 55 * t) * np.cos(55 * t) + 0.5 * np.exp(-0.01 * 42 * t) * np.cos(42 * t))
    near = matrix_pencil(t, y, omega_hint=55.0)
    least = matrix_pencil(t, y, omega_hint=55.0, select="least_damped")
    assert near.omega_d_rad_s == pytest.approx(55.0, rel=1e-3)
    assert least.omega_d_rad_s == pytest.approx(42.0, rel=1e-3)
    assert least.zeta == pytest.approx(0.01, abs=1e-4)
    with pytest.raises(ValueError):
        matrix_pencil(t, y, omega_hint=55.0, select="best")


@pytest.mark.parametrize("zeta", [0.004, -0.003, 0.0])
def test_long_record_slow_growth_or_decay_is_identified(zeta):
    """60 s at dt = 2.5 ms (24,000 samples, 2,667 after decimation): the capped pencil parameter
    (damping.MAX_PENCIL) keeps the SVD linear in the record length, and the slow growth or decay a
    short record cannot see is recovered, with a second mode and 40 dB of noise beside it."""
    from pyjsb_whirl.ident.damping import MAX_PENCIL, decimation_factor, modal_pencil
    t = np.arange(0.0, 60.0, DT)
    y1, wd = mode(zeta, t=t)
    y2, _ = mode(0.05, wn=62.0, amp=0.5, phi=1.0, t=t)
    noise = 0.01 * np.random.default_rng(11).standard_normal(t.size)
    y = y1 + y2 + noise
    check(matrix_pencil(t, y, omega_hint=55.0), zeta, wd, tol_zeta=5e-4, tol_w=1e-3)
    poles = modal_pencil(t, [y, 0.3 * y1 - y2], omega_hint=55.0)
    s = min((p for p, _ in poles), key=lambda p: abs(p.imag - wd))
    assert -s.real / abs(s) == pytest.approx(zeta, abs=5e-4)
    assert 3 * MAX_PENCIL < t.size / decimation_factor(t.size, DT, 2 * 55.0)   # the cap is in force here


def test_short_records_keep_hua_and_sarkars_pencil():
    """Up to 3 x MAX_PENCIL samples the pencil parameter is N/3, as before the cap."""
    from pyjsb_whirl.ident.damping import MAX_PENCIL, pencil_parameter
    assert [pencil_parameter(n) for n in (96, 3 * MAX_PENCIL - 3, 3 * MAX_PENCIL)] == [32, MAX_PENCIL - 1, MAX_PENCIL]
    assert pencil_parameter(3 * MAX_PENCIL + 300) == MAX_PENCIL


def test_long_record_slow_growth_beside_a_decaying_mode():
    """60 s with a mode growing at sigma = +0.05 1/s (x20 over the record) and one decaying at -0.6 1/s
    5 rad/s below it, 40 dB of noise: both poles by the single-channel and the modal pencil, to the
    accuracy of the pencil before the decimation to 2.5 samples a period (decimation by 3, L <= 400:
    errors 5e-6 and 2e-3 1/s at most over 10 noise seeds; now 7e-6 and 3e-3)."""
    from pyjsb_whirl.ident.damping import modal_pencil
    t = np.arange(0.0, 60.0, DT)
    s1, s2 = complex(0.05, 55.0), complex(-0.6, 50.0)
    y1 = np.real(np.exp(0.3j) * np.exp(s1 * t))
    y2 = np.real(0.8 * np.exp(1j) * np.exp(s2 * t))
    rng = np.random.default_rng(4)
    y = y1 + y2 + 0.01 * rng.standard_normal(t.size)
    grow = matrix_pencil(t, y, omega_hint=55.0)
    decay = matrix_pencil(t, y, omega_hint=50.0, min_energy=1e-6)
    check(grow, -s1.real / abs(s1), s1.imag, tol_zeta=2e-7, tol_w=1e-6)
    check(decay, -s2.real / abs(s2), s2.imag, tol_zeta=1e-4, tol_w=1e-4)
    assert grow.sigma_1_s == pytest.approx(s1.real, abs=2e-5)
    assert decay.sigma_1_s == pytest.approx(s2.real, abs=1e-2)
    poles = [p for p, _ in modal_pencil(t, [y, 0.5 * y1 - y2 + 0.01 * rng.standard_normal(t.size)],
                                        omega_hint=55.0, min_energy=1e-6)]
    assert min(poles, key=lambda p: abs(p - s1)) == pytest.approx(s1, abs=2e-5)
    assert min(poles, key=lambda p: abs(p - s2)) == pytest.approx(s2, abs=1e-2)


@pytest.mark.parametrize("q", [3, 5, 9])
def test_decimation_does_not_bias_the_pole(q):
    """The zero-phase FIR decimation turns a mode exp(s t) into H(s) exp(s t) at the kept samples: the
    decimated record is the closed form's damped cosine (complex amplitude fitted) to rounding, and the
    pencil on it returns s itself, for every factor up to the 9 of a 55 rad/s hint at dt = 2.5 ms."""
    from pyjsb_whirl.ident.damping import _decimate, decimation_factor, pencil_poles
    assert decimation_factor(24000, DT, 2 * 55.0) == 9
    t = np.arange(0.0, 20.0, DT)
    s = complex(-0.3, 54.0)
    y = np.real(0.7 * np.exp(0.4j) * np.exp(s * t))
    yd = _decimate(y, q)
    td = t[::q][10:10 + yd.size]                  # the first 10 decimated samples are dropped
    e = np.exp(s * td)
    basis = np.column_stack([e.real, e.imag])
    fit = basis @ np.linalg.lstsq(basis, yd, rcond=None)[0]
    assert np.max(np.abs(yd - fit)) < 1e-12 * np.max(np.abs(yd))
    poles, _, _ = pencil_poles(yd, q * DT, order=2)
    assert poles[np.argmax(poles.imag)] == pytest.approx(s, abs=1e-10)
    r = matrix_pencil(t, y, omega_hint=54.0, decimate=q)
    assert r.sigma_1_s == pytest.approx(s.real, abs=1e-10)
    assert r.omega_d_rad_s == pytest.approx(s.imag, abs=1e-10)


def test_a_numerical_pole_that_would_overflow_the_record_is_dropped(monkeypatch):
    """A pole growing by more than e^700 over the record cannot be in a finite record: it is left out
    before the amplitudes' least squares (its powers overflowed the Vandermonde matrix: LinAlgError in a
    closed-loop search, measured)."""
    import numpy as np
    from pyjsb_whirl.ident import damping
    dt, n = 0.0025, 4000
    t = np.arange(n) * dt
    y = np.exp(-0.3 * t) * np.cos(55.0 * t)
    true = np.exp(np.array([complex(-0.3, 55.0), complex(-0.3, -55.0)]) * dt)
    spurious = np.exp(complex(80.0, 3.0) * dt)             # e^800 over the 10 s record
    eigvals = np.linalg.eigvals
    monkeypatch.setattr(np.linalg, "eigvals", lambda m: np.append(eigvals(m), spurious))
    s, b, energy = damping.pencil_poles(y, dt, order=2)
    assert s.size == 2 and np.all(np.isfinite(b)) and np.all(np.isfinite(energy))
    assert np.allclose(np.sort_complex(np.exp(s * dt)), np.sort_complex(true), atol=1e-9)
    assert np.allclose(np.abs(b), 0.5, atol=1e-6)


def test_an_svd_that_does_not_converge_falls_back_and_never_raises(monkeypatch):
    """LAPACK's divide-and-conquer SVD can fail to converge on a record (seen once in a counter-rotating
    closed-loop search, which then died with a traceback): the pencil retries with the QR-iteration driver,
    and should that fail too the estimate is a failure with its reason, not an exception."""
    from pyjsb_whirl.ident import damping
    t = np.arange(0.0, 4.0, 0.0025)
    y = np.exp(-0.02 * 55 * t) * np.cos(55 * t)
    good = damping.matrix_pencil(t, y, omega_hint=55.0)
    real_svd = np.linalg.svd

    def failing(a, *args, **kw):                              # the Hankel's R factor (square, 101 x 101)
        if a.shape[0] == a.shape[1] and a.shape[0] > 50:
            raise np.linalg.LinAlgError("SVD did not converge")
        return real_svd(a, *args, **kw)

    monkeypatch.setattr(np.linalg, "svd", failing)
    again = damping.matrix_pencil(t, y, omega_hint=55.0)       # gesvd instead: the same estimate
    assert again.ok and again.zeta == pytest.approx(good.zeta, abs=1e-9)
    monkeypatch.setattr(damping.linalg, "svd", failing)
    failed = damping.matrix_pencil(t, y, omega_hint=55.0)
    assert not failed.ok and "linear algebra failed" in failed.reason


def test_peak_fits_of_several_signals_are_each_ones_peak_fit():
    """Signals low-passed together give each one's own peak fit bit for bit, failures included
    (a constant signal, one with a NaN, noise with no regular peaks)."""
    rng = np.random.default_rng(7)
    ys = [mode(z, phi=p)[0] + slow() + 1e-4 * rng.standard_normal(T.size)
          for z, p in ((0.02, 0.1), (-0.01, 1.0), (0.05, 2.0))]
    nan = mode(0.02)[0]
    nan[100] = np.nan
    ys += [np.full(T.size, 0.7), nan, rng.standard_normal(T.size)]
    got = peak_fits(T, ys, omega_hint=WN)
    assert [g.ok for g in got] == [True, True, True, False, False, False]
    for g, y in zip(got, ys):
        ref = peak_fit(T, y, omega_hint=WN)
        assert g.method == ref.method and g.ok == ref.ok and g.reason == ref.reason and g.n_used == ref.n_used
        assert (math.isnan(ref.zeta) and math.isnan(g.zeta)) or (g.zeta == ref.zeta and g.sigma_1_s == ref.sigma_1_s)
    assert peak_fits(T, [], omega_hint=WN) == []


def test_the_weighted_slope_is_polyfits():
    """The peak fit's closed-form weighted line against numpy.polyfit (whose weights multiply the residuals)."""
    from pyjsb_whirl.ident.damping import _weighted_slope
    rng = np.random.default_rng(3)
    for n in (2, 5, 50, 1200):
        x = np.sort(rng.uniform(0.0, 60.0, n)) + 30.0
        y = 0.057 * x + 3.0 + rng.standard_normal(n) * 1e-3
        w = rng.uniform(0.1, 2.0, n)
        assert _weighted_slope(x, y, w * w) == pytest.approx(np.polyfit(x, y, 1, w=w)[0], rel=1e-10)

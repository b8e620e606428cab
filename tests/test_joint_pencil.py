"""The joint matrix pencil of a run's channels (issue 23: one pencil per nacelle angle, not one per
signal): the amplitudes' closed-form normal equations against LAPACK's least squares, a combination
of channels against the channels themselves, accuracy against single-channel pencils on synthetic
two-site signals, and the run-level estimates (:class:`pyjsb_whirl.ident.analysis.ModePencils`)."""
import math

import numpy as np
import pytest
from scipy import fft, signal

from pyjsb_whirl.ident import damping
from pyjsb_whirl.ident.analysis import ModePencils
from pyjsb_whirl.ident.damping import joint_fit, matrix_pencil
from pyjsb_whirl.ident.outcome import _hilbert_envelope, _hilbert_envelopes

DT = 0.0025
S1 = complex(-0.004 * 55.0, 55.0 * math.sqrt(1 - 0.004 ** 2))     # the least damped mode
S2 = complex(-0.01 * 58.0, 58.0)


def zeta(s):
    return -s.real / abs(s)


def two_sites(t, rng, noise):
    """Left and right signals of two modes seen with opposite signs (a twin's symmetric and
    antisymmetric modes), each with its own white noise."""
    y1 = np.real(np.exp(1j * rng.uniform(0, 2 * np.pi)) * np.exp(S1 * t))
    y2 = np.real(0.8 * np.exp(1j * rng.uniform(0, 2 * np.pi)) * np.exp(S2 * t))
    return (y1 + y2 + noise * rng.standard_normal(t.size), y1 - y2 + noise * rng.standard_normal(t.size))


def test_amplitudes_match_least_squares_on_the_vandermonde_matrix():
    """The closed-form Gram matrix (a geometric series) with its normal equations gives LAPACK's
    least-squares amplitudes and the poles' powers; nearly coincident poles take LAPACK's path."""
    rng = np.random.default_rng(1)
    paths = set()
    for k in range(200):
        n, m = int(rng.integers(40, 3000)), int(rng.integers(2, 30))
        lz = rng.uniform(-0.01, 0.003, m) + 1j * rng.uniform(-3, 3, m)
        if k % 10 == 0:
            lz[1] = lz[0] + 1e-7j                   # two poles 1e-7 rad a sample apart
        vander = damping._vandermonde(np.exp(lz), n)
        ys = rng.standard_normal((2, n))
        b, log_power = damping._amplitudes(lz, vander, ys)
        ref = np.array([np.linalg.lstsq(vander, y.astype(complex), rcond=None)[0] for y in ys])
        assert np.max(np.abs(b - ref)) <= 1e-9 * np.max(np.abs(ref))
        power = np.sum(np.abs(vander) ** 2, axis=0)
        assert log_power == pytest.approx(np.log(power), rel=1e-12, abs=1e-12)
        assert damping._log_power(lz, n) == pytest.approx(np.log(power), rel=1e-12, abs=1e-12)
        d = 1 / np.sqrt(power)
        w = np.linalg.eigvalsh((vander.conj().T @ vander) * np.outer(d, d))
        paths.add(bool(w[0] > w[-1] / damping.GRAM_COND_MAX))
    assert paths == {True, False}                   # both the closed form and the fallback were used


def test_a_combination_is_the_fit_of_the_combined_signal():
    """Noise-free: the joint fit of the two mode coordinates returns each site's and each
    coordinate's least damped pole to 1e-7, and a combination's energy is that of its amplitudes."""
    t = np.arange(0.0, 6.0, DT)
    left, right = two_sites(t, np.random.default_rng(0), 0.0)
    fit = joint_fit(t, [(left + right) / 2, (left - right) / 2], omega_hint=55.0)
    for w, s in (([1, 1], S1), ([1, -1], S1), ([1, 0], S1), ([0, 1], S2)):
        est = fit.estimate(w, 55.0)
        assert est.ok
        assert est.zeta == pytest.approx(zeta(s), abs=1e-7)
        assert est.omega_d_rad_s == pytest.approx(s.imag, abs=1e-5)
    assert np.exp(fit.log_energy([1, 1])) == pytest.approx(np.abs(fit.amplitudes.sum(axis=0)) ** 2
                                                           * np.exp(fit.log_power))
    with pytest.raises(ValueError):
        fit.estimate([1, 1], 55.0, select="best")


@pytest.mark.parametrize("noise", [0.01, 0.05])
def test_the_joint_fit_is_no_less_accurate_than_each_sites_own_pencil(noise):
    """Each site's least damped whirl pole, 20 s records and 12 noise seeds: the joint fit's RMS
    damping error is at most the single-channel pencil's (measured 0.77 and 0.77 of it)."""
    t = np.arange(0.0, 20.0, DT)
    single, joint = [], []
    for seed in range(12):
        left, right = two_sites(t, np.random.default_rng(seed), noise)
        fit = joint_fit(t, [(left + right) / 2, (left - right) / 2], omega_hint=55.0)
        for y, w in ((left, [1, 1]), (right, [1, -1])):
            single.append(matrix_pencil(t, y, omega_hint=55.0, select="least_damped").zeta - zeta(S1))
            joint.append(fit.estimate(w, 55.0).zeta - zeta(S1))
    rms = lambda e: math.sqrt(np.mean(np.square(e)))     # noqa: E731
    assert rms(joint) <= rms(single)
    assert rms(joint) < 0.05 * noise


def test_a_too_short_record_has_no_fit():
    t = np.arange(0.0, 0.05, DT)
    assert joint_fit(t, [np.sin(55 * t)], omega_hint=55.0) is None
    assert damping.modal_candidates(None, 55.0) == []


class _Run:
    """What ModePencils reads of a RunResult: its sites, mode weights and logged columns."""

    sites = ("left", "right")
    mode_weights = {"symmetric": [(0.5, 0.5), (0.5, 0.5)], "antisymmetric": [(0.5, 0.5), (-0.5, -0.5)]}

    def __init__(self, t, cols):
        self._cols = {"time_s": t, **cols}

    def column(self, name):
        return self._cols[name]


def test_mode_pencils_give_each_site_and_mode_its_pole():
    """A twin's log with the two modes in pitch and yaw: every site's and mode's estimate from the two
    joint fits against that signal's own pencil (agreeing to 2e-5 in zeta), the modal assignment the
    modes' own poles, and a mode that did not move has none."""
    t = np.arange(0.0, 20.0, DT)
    rng = np.random.default_rng(3)
    cols = {}
    for ang in ("theta", "psi"):
        left, right = two_sites(t, rng, 1e-4)
        cols[f"left_{ang}_rad"], cols[f"right_{ang}_rad"] = left, right
    for name in list(cols):
        cols[name.replace("_rad", "_dot_rad_s")] = np.gradient(cols[name], DT)
    run = _Run(t, cols)
    raw = t >= 0.5
    pencils = ModePencils(run, t, raw, raw, 55.0)
    assert pencils.live == ["symmetric", "antisymmetric"]
    for ang in ("theta", "psi"):
        for site in run.sites:
            own = matrix_pencil(t[raw], cols[f"{site}_{ang}_rad"][raw], omega_hint=55.0, select="least_damped")
            assert pencils.site(site, ang).zeta == pytest.approx(own.zeta, abs=2e-5)
            assert pencils.site(site, ang).zeta == pytest.approx(zeta(S1), abs=2e-5)
        assert pencils.mode("antisymmetric", ang).zeta == pytest.approx(zeta(S2), abs=2e-5)
    poles = pencils.modal_poles()
    assert poles["symmetric"] == pytest.approx(S1, abs=1e-3)
    assert poles["antisymmetric"] == pytest.approx(S2, abs=1e-3)
    still = _Run(t, {**cols, "right_theta_rad": cols["left_theta_rad"], "right_psi_rad": cols["left_psi_rad"]})
    pencils = ModePencils(still, t, raw, raw, 55.0)
    assert pencils.live == ["symmetric"] and pencils.mode("antisymmetric", "theta") is None
    assert pencils.site("right", "theta").zeta == pytest.approx(zeta(S1), abs=2e-5)


@pytest.mark.parametrize("n", [5, 100, 101, 24001])
def test_the_envelopes_are_scipys_hilbert(n):
    """The envelopes, two rows per complex FFT, equal |scipy.signal.hilbert| of each tapered, zero-padded
    row, even and odd lengths and row counts; one row alone gives the same."""
    rng = np.random.default_rng(n)
    ramp = min(7, n // 2)
    for rows in (1, 2, 3):
        x = rng.standard_normal((rows, n))
        tapered = x.copy()
        r = 0.5 - 0.5 * np.cos(math.pi * (np.arange(ramp) + 0.5) / ramp)
        tapered[:, :ramp] *= r
        tapered[:, n - ramp:] *= r[::-1]
        nfft = fft.next_fast_len(2 * n)
        ref = np.abs(signal.hilbert(tapered, nfft, axis=-1))[:, :n]
        got = _hilbert_envelopes(x, ramp)
        assert got.shape == x.shape
        assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(x))
        assert np.max(np.abs(_hilbert_envelope(x[-1], ramp) - ref[-1])) <= 1e-12 * np.max(np.abs(x))


def test_a_pole_whose_power_overflows_keeps_its_energy_and_the_choice_is_never_empty():
    """A diverging record: a pole growing by e^400 over it has a power (e^800) past double range; energies
    are kept as logs, so such a pole with no amplitude in a channel has none there (-inf, where its power
    times 0 was NaN and emptied the choice: a JSBSim run at 40 m/s with the rate limiter), and the
    growing pole's energy still ranks against the others."""
    n = 1000
    lz = np.array([complex(-1e-4, 0.3), complex(0.4, 0.29), complex(-2e-3, 0.33)])
    log_power = damping._log_power(lz, n)
    assert np.all(np.isfinite(log_power)) and log_power[1] == pytest.approx(0.8 * (n - 1) - np.log(1 - np.exp(-0.8)))
    s = lz / 0.0225
    le = damping._log_energy(np.array([[1.0, 0.0, 1.0]]), log_power)
    assert np.isneginf(le[1])
    est = damping._pick(s, le, 13.0, "least_damped", 1e-2, 5.0, 3)
    assert est.ok and est.sigma_1_s == pytest.approx(s[0].real)         # the growing pole is not in this channel
    le = damping._log_energy(np.array([[1.0, 1e-100, 1.0]]), log_power)
    est = damping._pick(s, le, 13.0, "least_damped", 1e-2, 5.0, 3)
    assert est.ok and est.sigma_1_s == pytest.approx(s[1].real)         # 1e-200 x e^800 outweighs the others
    none = damping._pick(s, np.full(3, -np.inf), 13.0, "least_damped", 1e-2, 5.0, 3)
    assert none.ok and none.sigma_1_s == pytest.approx(s[1].real)       # no energy anywhere: all candidates
    fit = damping.JointFit(s, np.array([[1.0, 0.0, 1.0]]), log_power, 3, np.ones(1))
    assert [c[0] for c in damping.modal_candidates(fit, 13.0)] == [s[0], s[2]]


@pytest.mark.parametrize("block_rows", [64, 2048])
@pytest.mark.parametrize("channels, n", [(1, 150), (2, 700), (3, 9000)])
def test_the_hankel_svd_by_blocks_is_the_stacked_matrixs(monkeypatch, block_rows, channels, n):
    """The tall-skinny QR (one block a channel, or row blocks of a longer one) gives the stacked Hankel
    matrices' singular values and right singular vectors (up to their signs)."""
    monkeypatch.setattr(damping, "QR_BLOCK_ROWS", block_rows)
    rng = np.random.default_rng(n)
    ys = rng.standard_normal((channels, n))
    pencil = damping.pencil_parameter(n)
    sv, vt = damping._hankel_right_svd(ys, pencil)
    full = np.vstack([np.lib.stride_tricks.sliding_window_view(y, pencil + 1)[:n - pencil] for y in ys])
    _, sv_ref, vt_ref = np.linalg.svd(full, full_matrices=False)
    assert np.allclose(sv, sv_ref, rtol=1e-10, atol=0)
    k = 5                                        # well separated leading vectors: equal up to sign
    assert np.allclose(np.abs(np.sum(vt[:k] * vt_ref[:k], axis=1)), 1.0, atol=1e-8)

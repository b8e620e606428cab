"""Damping ratio and frequency of one oscillatory mode from a sampled time response.

Two independent estimators of the mode nearest a target frequency, e.g. the
whirl mode (50-60 rad/s) in the nacelle pitch angle theta(t) after an elevator
doublet:

* :func:`peak_fit` - the paper's method: an exponential ``A exp(sigma t)``
  fitted by least squares to the oscillation peaks (the paper's fminsearch minimum, found by
  Brent's method in the growth rate alone).
* :func:`matrix_pencil` - Hua & Sarkar's matrix pencil method (1990): the
  signal is modelled as a sum of complex exponentials and the poles are the
  eigenvalues of a pencil of shifted, SVD-truncated Hankel data matrices.

Conventions: a pole is ``s = sigma + i omega_d`` (1/s, rad/s) with
``omega_d > 0``; ``omega_n = |s|``, ``zeta = -sigma / omega_n``, so a decaying
mode has zeta > 0 and a growing one zeta < 0. Neither estimator raises for a
bad signal: it returns a :class:`DampingEstimate` with ``ok = False``, NaNs
and a ``reason``.

Both use only linear time-invariant pre-processing (zero-phase filters,
decimation). Such a filter multiplies a pure mode ``exp(s t)`` by the constant
complex gain ``H(s) H(-s)``, so it leaves sigma and omega_d unchanged; only the
start and end transients differ, and those are trimmed.
"""
from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from scipy import linalg, optimize, signal
from scipy.linalg import lapack

from .signals import zero_phase

#: Lowest frequency searched when no ``omega_hint`` is given, rad/s. The
#: aircraft motion lies below ~10 rad/s, the whirl modes well above.
MIN_OSCILLATION_RAD_S = 20.0


class DampingEstimate(NamedTuple):
    """Result of one damping identification.

    Attributes
    ----------
    zeta : float
        Damping ratio -sigma/omega_n (dimensionless); negative = growing.
    omega_d_rad_s : float
        Damped frequency Im(s), rad/s.
    omega_n_rad_s : float
        Natural (undamped) frequency |s| = sqrt(sigma^2 + omega_d^2), rad/s.
    sigma_1_s : float
        Real part of the pole, the growth rate, 1/s (negative = decaying).
    method : str
        "peak_fit" or "matrix_pencil".
    n_used : int
        Number of peaks fitted (peak_fit) or model order (matrix_pencil).
    ok : bool
        False when no estimate could be made; the numbers are then NaN.
    reason : str
        Why ``ok`` is False ("" when ok).
    """

    zeta: float
    omega_d_rad_s: float
    omega_n_rad_s: float
    sigma_1_s: float
    method: str
    n_used: int
    ok: bool
    reason: str = ""


def _from_pole(sigma: float, omega_d: float, method: str, n_used: int) -> DampingEstimate:
    wn = math.hypot(sigma, omega_d)
    return DampingEstimate(-sigma / wn, omega_d, wn, sigma, method, n_used, True, "")


def _fail(method: str, reason: str, n_used: int = 0) -> DampingEstimate:
    nan = float("nan")
    return DampingEstimate(nan, nan, nan, nan, method, n_used, False, reason)


def _prepare(t, y, t_start, t_end):
    """Validated, windowed (t, y, dt) or a reason string."""
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.size != y.size:
        return f"t and y differ in length ({t.size} vs {y.size})"
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        return "t or y contains NaN or inf"
    if t_start is not None or t_end is not None:
        keep = np.ones(t.size, dtype=bool)
        if t_start is not None:
            keep &= t >= t_start
        if t_end is not None:
            keep &= t <= t_end
        t, y = t[keep], y[keep]
    if t.size < 32:
        return f"too short: {t.size} samples in the window (need >= 32)"
    steps = np.diff(t)
    dt = float(t[-1] - t[0]) / (t.size - 1)              # the mean step: uniform within 1 % checked below
    if dt <= 0 or np.max(np.abs(steps - dt)) > 0.01 * dt:
        return "t is not uniformly increasing"
    # both methods are scale-invariant; unit scale keeps a diverging record's
    # squares (SVD, least squares) clear of overflow
    scale = float(np.max(np.abs(y)))
    if scale == 0.0:
        return "constant signal"
    y = y / scale
    if np.ptp(y) == 0.0:
        return "constant signal"
    return t, y, dt


def noise_std(y) -> float:
    """Standard deviation of white noise in ``y``, robust to smooth content.

    From the median absolute 4th difference (variance 70 sigma^2 for white
    noise); an oscillation of ``omega dt`` rad per sample leaks in only as
    ``(omega dt)^4`` of its amplitude (3.6e-4 for 55 rad/s at 0.0025 s).
    """
    d4 = np.diff(np.asarray(y, dtype=float), 4)
    return float(1.4826 * np.median(np.abs(d4)) / math.sqrt(70.0))


def dominant_frequency(t, y, min_rad_s: float = MIN_OSCILLATION_RAD_S) -> float:
    """Frequency of the largest spectral peak above ``min_rad_s``, rad/s (NaN if none).

    Hann-windowed FFT of the linearly detrended signal, refined by a parabola
    through the log magnitudes of the three bins around the peak.
    """
    t = np.asarray(t, dtype=float)
    y = signal.detrend(np.asarray(y, dtype=float))
    dt = (t[-1] - t[0]) / (t.size - 1)
    n = 4 * t.size
    mag = np.abs(np.fft.rfft(y * np.hanning(y.size), n))
    w = 2 * np.pi * np.fft.rfftfreq(n, dt)
    band = np.flatnonzero((w >= min_rad_s) & (w < 0.9 * np.pi / dt))
    if band.size < 3 or not np.any(mag[band] > 0):
        return float("nan")
    k = band[np.argmax(mag[band])]
    if k in (band[0], band[-1]):
        return float("nan")       # the spectrum just falls off towards min_rad_s
    a, b, c = np.log(mag[k - 1:k + 2] + 1e-300)
    den = a - 2 * b + c
    delta = 0.5 * (a - c) / den if den < 0 else 0.0
    return float(w[k] + delta * (w[1] - w[0]))


def _detrend(y: np.ndarray) -> np.ndarray:
    """``y`` less its least-squares straight line over the sample index (``scipy.signal.detrend``'s
    linear detrending, from the closed-form slope and mean; the same to rounding, ~10 times faster)."""
    k = np.arange(y.size) - 0.5 * (y.size - 1)
    yc = y - np.mean(y)
    return yc - (float(k @ yc) / float(k @ k)) * k


def _extrema(z, dt, period):
    """Alternating maxima and minima of ``z``: times (s, from z[0]) and values, parabolic refinement."""
    dist = max(1, int(0.7 * period / dt))
    imax, _ = signal.find_peaks(z, distance=dist)
    imin, _ = signal.find_peaks(-z, distance=dist)
    idx = np.concatenate([imax, imin])
    kind = np.concatenate([np.ones(imax.size), -np.ones(imin.size)])
    order = np.argsort(idx)
    idx, kind = idx[order], kind[order]
    if idx.size:                      # alternate: of consecutive extrema alike keep the (first) most extreme
        start = np.flatnonzero(np.r_[True, kind[1:] != kind[:-1]])
        group = np.repeat(np.arange(start.size), np.diff(np.r_[start, idx.size]))
        value = kind * z[idx]
        top = np.flatnonzero(value == np.maximum.reduceat(value, start)[group])
        idx = idx[top[np.r_[True, group[top][1:] != group[top][:-1]]]]
    idx = idx[(idx > 0) & (idx < z.size - 1)].astype(int)
    if idx.size == 0:
        return np.empty(0), np.empty(0)
    a, b, c = z[idx - 1], z[idx], z[idx + 1]
    den = a - 2 * b + c
    delta = np.where(den != 0, 0.5 * (a - c) / np.where(den != 0, den, 1.0), 0.0)
    delta = np.clip(delta, -0.5, 0.5)
    return (idx + delta) * dt, b - 0.25 * (a - c) * delta


def _weighted_slope(x: np.ndarray, y: np.ndarray, w2: np.ndarray) -> float:
    """Slope of the straight line through (x, y) that minimises ``sum w2 (y - a - b x)^2``:
    ``numpy.polyfit(x, y, 1, w=sqrt(w2))[0]`` (polyfit's weights multiply the residuals), in closed form
    about the weighted means (the same to rounding, without polyfit's scaled least-squares solve)."""
    sw = float(np.sum(w2))
    xc = x - float(w2 @ x) / sw
    yc = y - float(w2 @ y) / sw
    return float(w2 @ (xc * yc)) / float(w2 @ (xc * xc))


def _longest_run(mask):
    """Slice of the longest run of consecutive True in ``mask``."""
    edge = np.diff(np.r_[0, np.asarray(mask, dtype=np.int8), 0])
    start, end = np.flatnonzero(edge == 1), np.flatnonzero(edge == -1)
    if start.size == 0:
        return slice(0, 0)
    k = int(np.argmax(end - start))                 # the first of equally long runs
    return slice(int(start[k]), int(end[k]))


@functools.lru_cache(maxsize=32)
def _peak_lowpass(w0: float, dt: float):
    """The peak fit's low-pass at 3 ``w0`` (rad/s) for step ``dt`` (s): (sos, trim, noise gain).

    ``trim`` (samples) is 4 time constants of its slowest pole; the noise gain is the RMS of
    |H|^2 (filtfilt) over frequency. Kept per (w0, dt): a run's channels share one design.
    """
    sos = signal.butter(2, 3.0 * w0 / (2 * np.pi), output="sos", fs=1.0 / dt)
    _, poles, _ = signal.sos2zpk(sos)
    trim = int(math.ceil(-4.0 / math.log(float(np.max(np.abs(poles))))))
    _, h = signal.sosfreqz(sos, worN=4096)
    gain = math.sqrt(float(np.mean(np.abs(h) ** 4)))   # filtfilt: |H|^2 in amplitude
    return sos, trim, gain


def _fit_exponential(tau: np.ndarray, mag: np.ndarray, sigma0: float) -> float:
    """Growth rate sigma of the least-squares fit ``A exp(sigma tau)`` to ``mag``.

    The amplitude enters linearly: for a given sigma the best A is ``(m . e) / (e . e)`` with
    ``e = exp(sigma tau)``, and minimising the residual left over that A in sigma alone gives the
    same minimum as fitting (A, sigma) together (variable projection: Golub & Pereyra 1973,
    SIAM J. Numer. Anal. 10(2), Theorem 2.1). The one-dimensional minimum is searched by Brent's
    method (``scipy.optimize.minimize_scalar``) from a bracket grown downhill from ``sigma0``
    (the log-linear regression's slope), to a relative 1e-12: ~20 cost evaluations where
    Nelder-Mead (the paper's fminsearch, ``scipy.optimize.minimize``, 1e-10 1/s) took ~60 for the
    same minimum (within 6e-8 1/s over 300 random fits, where the cost is flat to its rounding);
    Nelder-Mead stays the fallback should the bracket not hold a finite minimum.
    """
    scale = float(np.sum(mag ** 2))

    def cost1(q):
        e = np.exp(q * tau)
        ee = float(e @ e)
        if not (ee > 0 and math.isfinite(ee)):
            return math.inf
        r = mag - (float(mag @ e) / ee) * e                    # the residual at the best A
        return float(r @ r) / scale

    step = max(abs(sigma0) * 0.05, 1e-3)
    try:
        res = optimize.minimize_scalar(cost1, bracket=(sigma0 - step, sigma0), method="brent",
                                       options={"xtol": 1e-12, "maxiter": 500})
        if res.success and math.isfinite(res.fun) and abs(res.x - sigma0) < 1e3:
            return float(res.x)
    except (RuntimeError, ValueError, OverflowError):       # no finite bracket: Nelder-Mead's search
        pass
    res = optimize.minimize(lambda q: cost1(q[0]), [sigma0], method="Nelder-Mead",
                            options={"xatol": 1e-10, "fatol": 1e-16, "maxiter": 4000})
    return float(res.x[0])


def peak_fit(t, y, *, omega_hint: float | None = None, t_start: float | None = None,
             t_end: float | None = None, min_rad_s: float = MIN_OSCILLATION_RAD_S,
             noise_factor: float = 5.0, min_peaks: int = 4) -> DampingEstimate:
    """Damping from an exponential fitted to the oscillation peaks (the paper's method).

    1. The linearly detrended signal is low-passed at 3 omega (2nd-order
       Butterworth, zero phase: ``scipy.signal.sosfiltfilt``) against noise,
       omega being ``omega_hint`` or else :func:`dominant_frequency`; 4 time
       constants of the filter (~35 ms at 55 rad/s) are cut from each end.
       No high-pass: its slow edge transients would swamp heavily damped or
       fast-growing responses.
    2. Positive and negative extrema, at least 0.7 period apart per sign,
       alternating, refined by a parabola through three samples.
    3. Offset and slow motion: the amplitude of extremum k is its distance
       from the mean of its two neighbours, ``|p_k - (p_(k-1) + p_(k+1))/2|``.
       For a pure mode ``exp(sigma t) cos(omega_d t)`` that is exactly the peak
       magnitude times ``1 + cosh(sigma pi / omega_d)``, a constant, so the
       exponential is unchanged; a constant or linearly varying baseline
       cancels (slow motion of frequency w leaks in as ~ (w pi / omega_d)^2 / 2
       of its amplitude).
    4. Noise floor: only amplitudes above ``noise_factor`` times their noise
       level (from :func:`noise_std` and the filter's noise gain), whose
       extremum is 0.6-1.6 half periods from both neighbours, are kept; of those
       the longest uninterrupted run. So the tail of a decaying response (or
       the start of a growing one) sunk in noise is not fitted.
    5. ``A exp(sigma t)`` fitted to these peak amplitudes, the minimum the paper's
       fminsearch (Nelder-Mead) finds, by Brent's method: least squares on the
       magnitudes, started from a log-linear regression, A eliminated
       (the best A for each sigma, :func:`_fit_exponential`: the same
       minimum, searched in sigma alone). Fitting magnitudes
       (not their logarithms) weights each peak by its size, the
       maximum-likelihood fit for additive white noise, and keeps the small
       peaks, most affected by noise and slow-motion residue, from dragging
       the fit.
    6. ``omega_d = pi / spacing``, the spacing of consecutive extrema from a
       least-squares line through peak time against peak number (weighted
       like the fit); ``zeta = -sigma / sqrt(sigma^2 + omega_d^2)``.

    Exact for one pure mode. With two modes of similar frequency (e.g. 55
    and 60 rad/s) the peaks follow the beat envelope and the result is a
    biased blend of the two; only a frequency between them is promised. Use
    :func:`matrix_pencil` then.

    Parameters
    ----------
    t, y : array_like
        Uniformly sampled time (s) and response (any unit).
    omega_hint : float, optional
        Expected frequency of the mode, rad/s (within a factor ~1.5).
    t_start, t_end : float, optional
        Window of ``t`` to analyse, s.
    min_rad_s : float
        Lowest frequency searched for the dominant peak without a hint, rad/s.
    noise_factor : float
        Peak amplitudes must exceed this many noise standard deviations.
    min_peaks : int
        Fewest extrema (positive and negative together) to fit.

    Returns
    -------
    DampingEstimate
        ``n_used`` is the number of extrema fitted.
    """
    inp = _peak_input(t, y, omega_hint, t_start, t_end, min_rad_s)
    if isinstance(inp, DampingEstimate):
        return inp
    return _peak_estimate(inp, zero_phase(_peak_lowpass(inp.w0, inp.dt)[0], _detrend(inp.y)), noise_factor,
                          min_peaks)


def peak_fits(t, ys, *, omega_hint: float, noise_factor: float = 5.0, min_peaks: int = 4) -> list:
    """:func:`peak_fit` of each signal of ``ys`` on the same ``t``, the same estimates bit for bit; the
    signals that share a low-pass design (the same hint and step) are low-passed together
    (:func:`~pyjsb_whirl.ident.signals.zero_phase` of channels x samples: a summary's four site rates
    and four mode coordinates in two passes where eight ran)."""
    inputs = [_peak_input(t, y, omega_hint, None, None, MIN_OSCILLATION_RAD_S) for y in ys]
    out = list(inputs)
    groups: dict = {}
    for i, inp in enumerate(inputs):
        if isinstance(inp, _PeakInput):
            groups.setdefault((inp.w0, inp.dt, inp.y.size), []).append(i)
    for (w0, dt, _), idx in groups.items():
        smooth = zero_phase(_peak_lowpass(w0, dt)[0], np.array([_detrend(inputs[i].y) for i in idx]))
        for i, z in zip(idx, smooth):
            out[i] = _peak_estimate(inputs[i], z, noise_factor, min_peaks)
    return out


class _PeakInput(NamedTuple):
    """A peak fit's validated signal (unit scale), its step (s) and the frequency it fits (rad/s)."""
    y: np.ndarray
    dt: float
    w0: float


def _peak_input(t, y, omega_hint, t_start, t_end, min_rad_s):
    """:func:`peak_fit`'s checks and step 1's frequency: a :class:`_PeakInput`, or the failed estimate."""
    method = "peak_fit"
    prep = _prepare(t, y, t_start, t_end)
    if isinstance(prep, str):
        return _fail(method, prep)
    t, y, dt = prep
    nyq = np.pi / dt
    w0 = float(omega_hint) if omega_hint else dominant_frequency(t, y, min_rad_s)
    if not np.isfinite(w0) or w0 <= 0:
        return _fail(method, "no spectral peak: no oscillation found")
    if w0 > 0.3 * nyq:
        return _fail(method, f"target frequency {w0:g} rad/s too close to Nyquist {nyq:g} rad/s")
    return _PeakInput(y, dt, w0)


def _peak_estimate(inp: _PeakInput, z: np.ndarray, noise_factor: float, min_peaks: int) -> DampingEstimate:
    """:func:`peak_fit`'s steps 1 (the trim) to 6 on ``z``, the low-passed, detrended signal of ``inp``."""
    method = "peak_fit"
    y, dt, w0 = inp
    _, trim, gain = _peak_lowpass(w0, dt)
    half = np.pi / w0
    if z.size - 2 * trim < 4.0 * half / dt:
        return _fail(method, "window too short for two periods")
    z = z[trim:z.size - trim]

    tk, pk = _extrema(z, dt, 2.0 * half)
    if tk.size < 3:
        return _fail(method, f"too few extrema ({tk.size})", int(tk.size))
    amp = np.abs(pk[1:-1] - 0.5 * (pk[:-2] + pk[2:]))
    gap = np.diff(tk) / half                        # spacing in half periods
    regular = (gap > 0.6) & (gap < 1.6)
    tk = tk[1:-1]
    floor = max(noise_factor * math.sqrt(1.5) * noise_std(y) * gain,
                1e-9 * float(np.max(np.abs(y))))
    run = _longest_run((amp > floor) & regular[:-1] & regular[1:])
    tk, mag = tk[run], amp[run]
    if tk.size < min_peaks:
        return _fail(method, f"too few peaks above the noise floor ({tk.size} < {min_peaks})",
                     int(tk.size))

    tc = float(np.mean(tk))
    w2 = mag * mag
    omega_d = np.pi / _weighted_slope(np.arange(tk.size, dtype=float), tk, w2)
    if not 0.5 * w0 <= omega_d <= 2.0 * w0:
        return _fail(method, f"peak spacing gives {omega_d:g} rad/s, far from {w0:g} rad/s",
                     int(tk.size))
    slope = _weighted_slope(tk - tc, np.log(mag), w2)
    sigma = _fit_exponential(tk - tc, mag, float(slope))
    if not np.isfinite(sigma):
        return _fail(method, "exponential fit failed", int(tk.size))
    return _from_pole(sigma, float(omega_d), method, int(tk.size))


#: Samples per period at the top of the band the pencils search (2 omega, omega the hint), the
#: least after decimation. 2.5 puts the decimated Nyquist frequency 1.25 times above the band:
#: :func:`scipy.signal.decimate`'s FIR (20 q + 1 taps, Hamming window, cut at the new Nyquist
#: frequency; computed: flat to 0.03 dB up to 0.8 of it, -53 dB at 1.2 of it and below -60 dB above
#: 1.25) passes the whole band, and what could alias into it (above 1.2 of the new Nyquist frequency)
#: is attenuated 53 dB or more. (Before, 10 samples a period at 1.5 omega, 7.5 at the band top,
#: limited the factor to 3 at 55 rad/s and dt = 2.5 ms, and a 60 s record kept 8,000 samples.)
SAMPLES_PER_PERIOD = 2.5

#: Length a record is decimated towards, samples: a shorter record is decimated no further than this
#: needs (records of up to this many samples are not decimated), a longer one by at most the factor
#: that :data:`SAMPLES_PER_PERIOD` allows.
PENCIL_SAMPLES = 500


def decimation_factor(n: int, dt: float, omega_top: float) -> int:
    """Decimation factor of an ``n``-sample record of step ``dt`` (s) for a band up to ``omega_top`` (rad/s).

    ``ceil(n / PENCIL_SAMPLES)``, at most ``2 pi / (SAMPLES_PER_PERIOD omega_top dt)``
    (:data:`SAMPLES_PER_PERIOD`), at least 1. A long record is thus decimated to a fixed number of
    samples per period whatever its length: 60 s at 2.5 ms and a 55 rad/s hint, by 9 to 2,667 samples.
    """
    if not (np.isfinite(omega_top) and omega_top > 0):
        return 1
    q_max = int(2 * np.pi / (SAMPLES_PER_PERIOD * omega_top * dt))
    return max(1, min(q_max, int(math.ceil(n / PENCIL_SAMPLES))))


def _decimate(y, q):
    """Zero-phase FIR decimation by ``q`` with the edge transients (10 samples) dropped.

    :func:`scipy.signal.decimate` with ``ftype="fir"``, ``zero_phase=True``: the filter is
    linear-phase with its delay removed (``resample_poly``), so a mode ``exp(s t)`` comes out as
    ``H(s) exp(s t)``, the same pole; its 20 q + 1 taps reach 10 decimated samples to each side, and
    the samples whose taps reach past the record's ends are dropped, so the rest is exact.
    """
    if q <= 1:
        return y
    yd = signal.resample_poly(y, 1, q, window=_decimation_fir(q))
    return yd[10:yd.size - 10]


@functools.lru_cache(maxsize=16)
def _decimation_fir(q: int) -> np.ndarray:
    """The FIR :func:`scipy.signal.decimate` uses for ``ftype="fir"`` (its lines: ``firwin(20 q + 1, 1 / q,
    window="hamming")``, then ``resample_poly`` with it), designed once per factor; the same output."""
    return signal.firwin(20 * q + 1, 1.0 / q, window="hamming")


#: the largest pencil parameter L (Hankel columns - 1). Hua & Sarkar's L = N/3 makes the SVD grow like N^3;
#: any L above the model order keeps the poles exact for noise-free modes, and a larger L mostly lowers
#: the noise gain (Hua & Sarkar 1990, sec. IV), so L is capped and the SVD (of the QR factor) grows like
#: N L^2, linearly in the record. 100 samples at the decimated rate (:func:`decimation_factor`: 9 x 2.5 ms
#: at a 55 rad/s hint) span 2.25 s, 20 whirl periods. Measured on coupled open-loop runs of 6, 20 and
#: 60 s at 38 m/s against the pencil before (decimation by 3, L = N/3 up to 400): the modal pencil's two
#: whirl poles, 0.2 rad/s apart, kept their damping ratios to 4e-5 (1.1e-5 for the critical one), the
#: single-channel pencils to 2e-5 (1.3e-4 where the least damped pole of a coordinate is the other
#: mode's, weak there); with L = 64 (1.4 s) the weaker modal pole moved by 3e-4 as the window's start
#: moved by a few samples, with 100 by 3e-5. Records of up to 3 MAX_PENCIL samples after decimation keep
#: L = N/3.
MAX_PENCIL = 100

#: the single-channel pencil's largest automatic model order (:func:`matrix_pencil`)
MAX_ORDER = 30
#: the joint pencil's largest automatic model order (:func:`joint_fit`, :func:`modal_pencil`:
#: several channels see the same poles, and each channel's weak ones are kept)
JOINT_MAX_ORDER = 40



def pencil_parameter(n: int) -> int:
    """The pencil parameter for ``n`` samples: N/3 (Hua & Sarkar), at most :data:`MAX_PENCIL`."""
    return min(n // 3, MAX_PENCIL)


def _hankel_right_svd(ys: np.ndarray, pencil: int):
    """Singular values and right singular vectors (rows of V^T) of the channels' Hankel matrices
    stacked, ``[Y_1; Y_2; ...]``, ``Y_c[i, j] = ys[c, i + j]``, (N - L) x (L + 1) each (L = ``pencil``).

    The pencil needs V, not U: for a matrix much taller than wide, the SVD of its QR factor R (the same
    singular values and right vectors, Golub & Van Loan 2013, sec. 5.4.5) skips the tall matrix U.
    R is taken block by block, a block being one channel's Hankel matrix (in blocks of
    :data:`QR_BLOCK_ROWS` rows where it has more than twice as many): the R factors of row blocks,
    stacked, have the matrix's R factor as theirs (up to the signs of its rows; tall-skinny QR, Demmel,
    Grigori, Hoemmen & Langou 2012, SIAM J. Sci. Comput. 34(1)). Measured on the joint pencil of a 60 s
    record (two channels of 2,567 x 101), one process, 40 interleaved repetitions: 10.3 ms a channel
    at a time, 11.8 ms in blocks of 1,024 rows, 17.4 ms for the stacked matrix at once. Each block is
    written column by column from the signal (a Hankel column is a slice of it) straight into the
    Fortran order LAPACK factors in place (:func:`_r_factor`)."""
    n = ys.shape[1]
    rows, cols = n - pencil, pencil + 1
    if rows * len(ys) <= 2 * cols:                  # short and wide: the matrix itself
        return _svd(np.vstack([np.lib.stride_tricks.sliding_window_view(yc, cols)[:rows] for yc in ys]))
    step = rows if rows <= 2 * QR_BLOCK_ROWS else QR_BLOCK_ROWS
    parts = [_r_factor(_hankel_block(yc, i, min(step, rows - i), cols))
             for yc in ys for i in range(0, rows, step)]
    return _svd(parts[0] if len(parts) == 1 else _r_factor(np.asfortranarray(np.vstack(parts))))


def _hankel_block(y: np.ndarray, start: int, nrows: int, cols: int) -> np.ndarray:
    """Rows ``start .. start + nrows - 1`` of the Hankel matrix of ``y`` with ``cols`` columns, a new
    Fortran-ordered array (its column j is ``y[start + j : start + j + nrows]``)."""
    view = np.lib.stride_tricks.sliding_window_view(y[start:start + nrows + cols - 1], nrows)
    return np.ascontiguousarray(view[:cols]).T


def _svd(a: np.ndarray):
    """Singular values and V^T of ``a`` (numpy's divide and conquer, gesdd; LAPACK's QR iteration, gesvd,
    where gesdd does not converge)."""
    try:
        _, sv, vt = np.linalg.svd(a, full_matrices=False)
    except np.linalg.LinAlgError:
        _, sv, vt = linalg.svd(a, full_matrices=False, lapack_driver="gesvd")
    return sv, vt


#: rows of a block of the tall-skinny QR in :func:`_hankel_right_svd`, for a channel's Hankel matrix of
#: more than twice as many rows (a 60 s record's 2,567 rows are one block)
QR_BLOCK_ROWS = 2048
#: LAPACK dgeqrt's block size (the compact-WY form's nb)
QR_NB = 32


def _r_factor(a: np.ndarray) -> np.ndarray:
    """The R factor of ``a`` (min(m, n) x n, upper triangular) by LAPACK's dgeqrt: Householder QR in
    blocks of QR_NB columns applied as compact-WY level-3 updates (Elmroth & Gustavson 2000), in place
    on ``a`` where it is a Fortran-ordered float array (the pencil's own blocks: ``a`` is overwritten),
    else on a Fortran-ordered copy; numpy's ``qr(mode="r")`` (dgeqrf, after a transposed copy) took 2-3 times as
    long on the pencil's 1024 x 101 blocks (benchmarks/bench_identification.py)."""
    m, n = a.shape
    out, _, info = lapack.dgeqrt(max(1, min(QR_NB, m, n)), np.asfortranarray(a, dtype=float), overwrite_a=True)
    if info != 0:
        raise np.linalg.LinAlgError(f"dgeqrt returned info={info}")
    return np.triu(out[:min(m, n)])


#: the largest growth, as a natural log over a record, of a pole the amplitudes are fitted to (e^700 ~ 1e304)
MAX_LOG_GROWTH = 700.0


def _vandermonde(z: np.ndarray, n: int) -> np.ndarray:
    """The n x M matrix of the poles' powers ``z_m^k``, k = 0 .. n-1, by running products.

    ``z^k = z^(k-1) z`` (relative rounding ~ k eps, as ``exp(k log z)``); numpy's complex
    power of an integer array gave the same numbers some 50 times slower."""
    v = np.empty((n, z.size), dtype=complex)
    v[0] = 1.0
    v[1:] = z
    return np.cumprod(v, axis=0, out=v)


def _shift_operator(v: np.ndarray) -> np.ndarray:
    """pinv(V1) V2 for V (L+1) x M with orthonormal columns, V1 / V2 = V without its last / first row.

    V1' V1 = I - r r' (r the last row of V), so pinv(V1) = (V1' V1)^-1 V1' = (I + r r' / (1 - r' r)) V1'
    (Sherman-Morrison): the product in O(L M^2), without the SVD that ``pinv`` takes (the TLS-ESPRIT
    form; Roy & Kailath 1989). Where r' r is near 1 (a pencil of one row's worth of signal) ``pinv``."""
    r = v[-1]
    rr = float(r @ r)
    if rr > 1.0 - 1e-6:
        return np.linalg.pinv(v[:-1]) @ v[1:]
    p = v[:-1].T @ v[1:]
    return p + np.outer(r, r @ p) / (1.0 - rr)


def pencil_poles(y, dt: float, order: int | None = None, *, sv_tol: float = 1e-9,
                 noise_level: float = 0.0, max_order: int = MAX_ORDER):
    """Continuous-time poles and complex amplitudes by the matrix pencil method.

    Hua & Sarkar (1990), SVD (total-least-squares) form: Hankel matrix
    ``Y`` of size (N-L) x (L+1) with pencil parameter L = N/3 (at most
    :data:`MAX_PENCIL`, :func:`pencil_parameter`); ``Y = U S V^T``;
    keep M right singular vectors; ``V1``/``V2`` = V without its last/first
    row; the discrete poles are the eigenvalues of ``pinv(V1) V2`` and
    ``s = log(z) / dt``. Several channels (the rows of a 2-D ``y``) share
    their poles: their Hankel matrices are stacked (multi-channel pencil, the
    modes of one system seen through several coordinates), and each channel's
    amplitudes are a least-squares fit on those poles.

    Parameters
    ----------
    y : array_like
        Uniformly sampled signal, or channels x samples.
    dt : float
        Sample interval, s.
    order : int, optional
        Model order M. By default the number of singular values above both
        ``sv_tol * s_max`` and twice the white-noise singular value
        ``noise_level * (sqrt(C (N-L)) + sqrt(L+1))`` (C channels), at most
        ``max_order``.
    noise_level : float
        Standard deviation of white noise in ``y`` (0 = unknown/none).

    Returns
    -------
    s : ndarray of complex
        Poles, 1/s.
    b : ndarray of complex
        Amplitudes at the first sample, least squares (channels x poles for a 2-D ``y``).
    energy : ndarray of float
        Sum of |b z^n|^2 over the samples (and channels): each pole's share of the signal.
    """
    y = np.asarray(y, dtype=float)
    s, b, log_power = _pencil_fit(np.atleast_2d(y), dt, order, sv_tol, noise_level, max_order)
    with np.errstate(over="ignore"):
        energy = np.exp(_log_energy(b, log_power))
    return s, (b if y.ndim > 1 else b[0]), energy


def _pencil_fit(ys: np.ndarray, dt: float, order, sv_tol: float, noise_level: float, max_order: int):
    """:func:`pencil_poles` of the channels ``ys`` (C x N): poles, amplitudes (C x M) and the log of each
    pole's power over the record (:func:`_amplitudes`)."""
    n = ys.shape[1]
    pencil = pencil_parameter(n)
    rows = n - pencil
    sv, vt = _hankel_right_svd(ys, pencil)
    if order is None:
        thresh = max(sv_tol * sv[0],
                     2.0 * noise_level * (math.sqrt(rows * len(ys)) + math.sqrt(pencil + 1)))
        order = int(np.count_nonzero(sv > thresh))
        order = min(order, max_order)
    order = max(1, min(int(order), pencil))
    v = vt[:order].T                                # (L+1) x M
    zs = np.linalg.eigvals(_shift_operator(v))
    # a pole that would grow by more than e^MAX_LOG_GROWTH over the record is not in it (no finite
    # record spans that range): a numerical one; its powers would overflow the Vandermonde matrix
    mag = np.abs(zs)
    zs = zs[(mag > 0) & (np.log(np.where(mag > 0, mag, 1.0)) * max(n - 1, 1) < MAX_LOG_GROWTH)]
    lz = np.log(zs.astype(complex))
    b, log_power = _amplitudes(lz, _vandermonde(zs, n), ys)
    return lz / dt, b, log_power


#: the Jacobi-scaled Gram matrix's condition number above which :func:`_amplitudes` fits on the
#: Vandermonde matrix itself (its normal equations lose cond^2 eps, here at most 1e-8 of the amplitudes)
GRAM_COND_MAX = 1e8


def _amplitudes(lz: np.ndarray, vander: np.ndarray, ys: np.ndarray):
    """Least-squares amplitudes of the channels ``ys`` (C x n) on the poles' powers, and the log of each
    pole's power over the record (:func:`_log_power`).

    ``vander`` is the n x M matrix of ``z_m^k`` (:func:`_vandermonde`), ``lz`` = log z. The normal
    equations' Gram matrix is a geometric series in closed form, ``(V^H V)_ij = sum_k (conj(z_i) z_j)^k
    = expm1(n mu) / expm1(mu)``, ``mu = conj(log z_i) + log z_j`` (n where mu = 0), so the fit costs one
    product V^H y and an M x M eigenproblem instead of LAPACK's least squares (gelsd, an SVD of the
    n x M matrix: ~10 times the time at n = 2,667, M = 20). Scaled by its diagonal (Jacobi), the Gram
    matrix of a pencil's poles has a condition number of ~2e4 on the coupled runs (cond(V) ~ 140),
    so the amplitudes are good to ~1e-12; where it exceeds :data:`GRAM_COND_MAX` (poles that nearly
    coincide) or overflows (a pole growing by e^350 over the record), ``numpy.linalg.lstsq`` on V.
    The power, ``sum_k |z_m^k|^2``, is the Gram matrix's diagonal (the pole's energy per unit
    amplitude); its log does not overflow where the power does (a pole growing by e^355 or more)."""
    n = vander.shape[0]
    mu = np.conj(lz)[:, None] + lz[None, :]
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        gram = np.where(mu == 0, float(n), np.expm1(n * mu) / np.where(mu == 0, 1.0, np.expm1(mu)))
        power = gram.diagonal().real.copy()
        if np.all(np.isfinite(gram)) and np.all(power > 0):
            d = 1.0 / np.sqrt(power)
            w, q = np.linalg.eigh(gram * np.outer(d, d))
            if w[0] > w[-1] / GRAM_COND_MAX:
                rhs = (vander.conj().T @ ys.T) * d[:, None]                    # M x C
                return ((q @ ((q.conj().T @ rhs) / w[:, None])) * d[:, None]).T, _log_power(lz, n)
    b = np.array([np.linalg.lstsq(vander, yc.astype(complex), rcond=None)[0] for yc in ys])
    return b, _log_power(lz, n)


def _log_power(lz: np.ndarray, n: int) -> np.ndarray:
    """log sum_{k < n} |z^k|^2 = log((e^(n a) - 1) / (e^a - 1)), a = 2 Re(log z) (n where a = 0), without
    overflow: for a growing pole n a + log(1 - e^(-n a)) - log(e^a - 1)."""
    a = 2.0 * np.real(lz)
    out = np.full(a.shape, math.log(n))
    grow, decay = a > 0, a < 0
    ag, ad = a[grow], a[decay]
    out[grow] = n * ag + np.log(-np.expm1(-n * ag)) - np.log(np.expm1(ag))
    out[decay] = np.log(-np.expm1(n * ad)) - np.log(-np.expm1(ad))
    return out


def _log_energy(b: np.ndarray, log_power: np.ndarray) -> np.ndarray:
    """log sum_c |b_c|^2 power (channels x poles amplitudes ``b``): each pole's energy in the channels, as
    a log (-inf for a pole with no amplitude)."""
    with np.errstate(divide="ignore"):
        return np.logaddexp.reduce(2.0 * np.log(np.abs(np.atleast_2d(b))), axis=0) + log_power


def matrix_pencil(t, y, *, order: int | None = None, omega_hint: float | None = None,
                  t_start: float | None = None, t_end: float | None = None,
                  decimate: int | None = None, min_rad_s: float = MIN_OSCILLATION_RAD_S,
                  sv_tol: float = 1e-9, max_order: int | None = None,
                  min_energy: float = 1e-2, select: str = "nearest") -> DampingEstimate:
    """Damping of the mode nearest ``omega_hint`` by the matrix pencil method.

    The mean is removed (an offset, a slow motion or a trend become poles of
    their own), the signal is decimated towards 500 samples but to no fewer
    than 2.5 samples per period at the top of the band, 2 ``omega_hint``
    (:func:`decimation_factor`; without a hint, twice the dominant
    frequency), and
    :func:`pencil_poles` gives the poles. Candidates are the oscillatory poles
    (Im s > 0) in ``[omega_hint/2, 2 omega_hint]`` whose energy is at least
    ``min_energy`` of the most energetic one there; the one nearest
    ``omega_hint`` is returned. Without a hint: the most energetic pole above
    ``min_rad_s``.

    Parameters
    ----------
    t, y : array_like
        Uniformly sampled time (s) and response (any unit).
    order : int, optional
        Model order; default by singular-value threshold (see :func:`pencil_poles`).
    omega_hint : float, optional
        Expected frequency of the mode, rad/s.
    t_start, t_end : float, optional
        Window of ``t`` to analyse, s.
    decimate : int, optional
        Decimation factor (default automatic; 1 = none).
    min_rad_s : float
        Lowest frequency considered without a hint, rad/s.
    sv_tol : float
        Relative singular-value threshold for the model order.
    max_order : int, optional
        Largest automatic model order (default :data:`MAX_ORDER`).
    min_energy : float
        Relative energy below which a pole is treated as noise.
    select : {"nearest", "least_damped"}
        With a hint: return the candidate nearest ``omega_hint`` (default), or
        the least damped candidate in the band (a stability margin: with
        feedback, the whirl band may hold two modes).

    Returns
    -------
    DampingEstimate
        ``n_used`` is the model order.
    """
    method = "matrix_pencil"
    if select not in ("nearest", "least_damped"):
        raise ValueError(f"select must be 'nearest' or 'least_damped', got {select!r}")
    prep = _prepare(t, y, t_start, t_end)
    if isinstance(prep, str):
        return _fail(method, prep)
    t, y, dt = prep
    w_ref = float(omega_hint) if omega_hint else dominant_frequency(t, y, min_rad_s)
    if decimate is None:
        decimate = decimation_factor(y.size, dt, 2.0 * w_ref)
    q = int(decimate)
    yd = _decimate(y - np.mean(y), q)
    if yd.size < 32:
        return _fail(method, f"too short after decimation by {q}: {yd.size} samples")
    noise = noise_std(y) / math.sqrt(q)
    try:
        s, b, log_power = _pencil_fit(yd[None, :], dt * q, order, sv_tol, noise,
                                      MAX_ORDER if max_order is None else max_order)
    except np.linalg.LinAlgError as e:        # LAPACK gave up on this record (both SVD drivers)
        return _fail(method, f"the pencil's linear algebra failed: {e}")
    return _pick(s, _log_energy(b, log_power), omega_hint, select, min_energy, min_rad_s, s.size)


def _strong(log_energy: np.ndarray, min_energy: float) -> np.ndarray:
    """The poles with at least ``min_energy`` of the largest energy (logs: never none, -inf for no energy)."""
    return log_energy >= math.log(min_energy) + np.max(log_energy)


def _pick(s, log_energy, omega_hint, select, min_energy, min_rad_s, m) -> DampingEstimate:
    """The pole :func:`matrix_pencil` reports: of the oscillatory poles (Im s > 0) in ``[omega_hint/2,
    2 omega_hint]`` (without a hint: above ``min_rad_s``) with at least ``min_energy`` of the most
    energetic one there, the one nearest the hint, or the least damped (``select``), or without a hint
    the most energetic. ``m``: the model order, reported as ``n_used``."""
    method = "matrix_pencil"
    good = np.isfinite(s) & (s.imag > 0)
    if omega_hint:
        good &= (s.imag >= 0.5 * omega_hint) & (s.imag <= 2.0 * omega_hint)
    else:
        good &= s.imag >= min_rad_s
    if not np.any(good):
        return _fail(method, "no oscillatory pole" + (" near the hint" if omega_hint else ""), m)
    idx = np.flatnonzero(good)
    idx = idx[_strong(log_energy[idx], min_energy)]
    if omega_hint and select == "least_damped":
        pick = idx[np.argmax(s.real[idx] / np.abs(s[idx]))]
    elif omega_hint:
        pick = idx[np.argmin(np.abs(s.imag[idx] - omega_hint))]
    else:
        pick = idx[np.argmax(log_energy[idx])]
    return _from_pole(float(s[pick].real), float(s[pick].imag), method, m)


def estimate(t, y, omega_hint: float | None = None, **kwargs) -> dict:
    """Both estimators: ``{"peak_fit": DampingEstimate, "matrix_pencil": DampingEstimate}``.

    ``kwargs`` (``t_start``, ``t_end``) go to both.
    """
    return {"peak_fit": peak_fit(t, y, omega_hint=omega_hint, **kwargs),
            "matrix_pencil": matrix_pencil(t, y, omega_hint=omega_hint, **kwargs)}


class JointFit(NamedTuple):
    """Poles common to several channels and each channel's amplitudes (:func:`joint_fit`)."""

    s: np.ndarray
    """the poles, 1/s"""
    amplitudes: np.ndarray
    """channels x poles: each pole's complex amplitude at the first sample, in the channel's own unit"""
    log_power: np.ndarray
    """the log of each pole's sum of ``|z^k|^2`` over the decimated record (its energy per unit amplitude)"""
    order: int
    """the model order"""
    scale: np.ndarray
    """each channel's largest value after decimation, the unit it was fitted in"""

    def log_energy(self, weights) -> np.ndarray:
        """The log of each pole's energy in the combination ``sum_c weights[c] y_c`` of the channels."""
        return _log_energy(np.asarray(weights, float) @ self.amplitudes, self.log_power)

    def estimate(self, weights, omega_hint: float, *, select: str = "least_damped",
                 min_energy: float = 1e-2) -> DampingEstimate:
        """:func:`matrix_pencil`'s estimate for the combination ``sum_c weights[c] y_c`` (one channel: a
        unit vector): of the oscillatory poles in ``[omega_hint/2, 2 omega_hint]`` with at least
        ``min_energy`` of the band's largest energy in the combination, the least damped or the
        nearest the hint (``select``). The mean removal, the decimation and the Hankel matrix are
        linear, so the combination's amplitudes are those of the same fit to the combined signal."""
        if select not in ("nearest", "least_damped"):
            raise ValueError(f"select must be 'nearest' or 'least_damped', got {select!r}")
        return _pick(self.s, self.log_energy(weights), omega_hint, select, min_energy, MIN_OSCILLATION_RAD_S,
                     self.order)


def joint_fit(t, ys, *, omega_hint: float, sv_tol: float = 1e-9, max_order: int = JOINT_MAX_ORDER):
    """Common poles of several channels (multi-channel matrix pencil) and each channel's amplitudes.

    The channels (e.g. the two whirl-mode coordinates of a twin's pitch angles) are motions of one
    linear system, so their poles are the same: :func:`pencil_poles` on the channels' Hankel matrices
    stacked, each channel's amplitudes a least-squares fit on those poles. Each channel has its mean
    removed, is decimated as in :func:`matrix_pencil` and scaled to a largest value of 1 (so that a
    weakly excited channel's poles count as much as a strong one's); the model order by the
    singular-value threshold with the white noise of the noisiest channel (from the raw channels:
    on the decimated ones the 4th difference no longer rejects the whirl, (omega q dt)^4 being ~1
    at q = 9), at most ``max_order``. Returns a :class:`JointFit` (amplitudes in the channels' own
    units), or None when the record is too short or not uniformly sampled.
    """
    ys = [np.asarray(y, float) for y in ys]
    prep = _prepare(t, ys[0], None, None)
    if isinstance(prep, str):
        return None
    _, _, dt = prep
    t = np.asarray(t, float)
    q = decimation_factor(t.size, dt, 2.0 * omega_hint)
    yd = [_decimate(y - np.mean(y), q) for y in ys]
    if yd[0].size < 32:
        return None
    scale = np.array([np.max(np.abs(y)) or 1.0 for y in yd])
    noise = max(noise_std(y) / sc for y, sc in zip(ys, scale)) / math.sqrt(q)
    s, b, log_power = _pencil_fit(np.array(yd) / scale[:, None], dt * q, None, sv_tol, noise, max_order)
    return JointFit(s, b * scale[:, None], log_power, int(s.size), scale)


def modal_pencil(t, ys, *, omega_hint: float, min_energy: float = 1e-2, sv_tol: float = 1e-9,
                 max_order: int = JOINT_MAX_ORDER):
    """Common poles of several channels and each pole's amplitude per channel (:func:`joint_fit`).

    Returns
    -------
    list of (s, amplitudes) for the oscillatory poles in ``[omega_hint/2,
    2 omega_hint]`` with at least ``min_energy`` of the band's largest energy (over the channels,
    each scaled to a largest value of 1); ``amplitudes[i]`` is the pole's |amplitude| in channel i
    at the first sample. An empty list when the record is too short.
    """
    fit = joint_fit(t, ys, omega_hint=omega_hint, sv_tol=sv_tol, max_order=max_order)
    return modal_candidates(fit, omega_hint, min_energy)


def modal_candidates(fit: JointFit | None, omega_hint: float, min_energy: float = 1e-2) -> list:
    """:func:`modal_pencil`'s candidates from a :func:`joint_fit`."""
    if fit is None:
        return []
    s = fit.s
    log_energy = _log_energy(fit.amplitudes / fit.scale[:, None], fit.log_power)
    good = np.isfinite(s) & (s.imag >= 0.5 * omega_hint) & (s.imag <= 2.0 * omega_hint)
    idx = np.flatnonzero(good)
    if idx.size == 0:
        return []
    idx = idx[_strong(log_energy[idx], min_energy)]
    amps = np.abs(fit.amplitudes)
    return [(complex(s[i]), [float(a[i]) for a in amps]) for i in idx]


def assign_poles(candidates, n_channels: int):
    """Give each channel the pole that lives most in it (one pole per channel, Hungarian).

    A pole's score in channel i is its share of its own amplitude there,
    |b_i| / sum_j |b_j|, times its amplitude there relative to the channel's
    largest, |b_i| / max_p |b_i,p| (so that a noise pole with a large share
    of a tiny amplitude does not win). Amplitudes are those at the start of
    the record, where a decaying mode is not yet buried under a growing one.
    Returns one pole (or None) per channel.
    """
    from scipy.optimize import linear_sum_assignment
    if not candidates:
        return [None] * n_channels
    amp = np.array([a for _, a in candidates], float)             # poles x channels
    share = amp / np.maximum(amp.sum(axis=1, keepdims=True), 1e-300)
    rel = amp / np.maximum(amp.max(axis=0, keepdims=True), 1e-300)
    rows, cols = linear_sum_assignment(-(share * rel))
    out = [None] * n_channels
    for r, c in zip(rows, cols):
        out[c] = candidates[r][0]
    return out

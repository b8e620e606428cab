"""Outcome of a disturbed whirl-flutter run: decays, limit cycle or divergence.

Pure numpy/scipy (no JSBSim). The input is the logged nacelle angles (theta,
psi of each nacelle, rad, typically 400 Hz) after a disturbance: a whirl
oscillation (40-70 rad/s) riding on the airframe's slow motion (1-20 rad/s)
and a trim offset. :func:`classify` tells what the whirl does once the
disturbance is over and reports the numbers an aeroelastic engineer quotes:
the growth rate sigma of the amplitude (1/s) with a 95 % confidence interval,
the amplitude per channel (deg, zero-to-peak), the whirl frequency (rad/s),
the peak deviation per channel and, for a divergence, its time.

Method
------
1. **Envelope** (:func:`envelope`). Each channel is high-passed by
   :func:`pyjsb_whirl.ident.signals.whirl_band` (removes trim and most of
   the airframe motion) and its envelope is the modulus of the analytic
   signal, ``|hilbert(band)|``: the instantaneous zero-to-peak amplitude of a
   narrow-band oscillation, unbiased, without the half-period lag of a
   peak-hold and without the peak-hold's upward bias from noise. Reported
   amplitudes are divided by the high-pass's gain at the measured frequency
   (0.99 at ``omega_hint``, 0.97 at 0.73 ``omega_hint``).
2. **Windows.** The response is judged from ``t_from`` + ``GAP_PERIODS``
   whirl periods (the disturbance's own transient and the filter's start
   edge) to the end of the record (or ``t_stop``) less ``edge`` =
   max(``BAND_EDGE_S``, ``EDGE_PERIODS`` periods) (:func:`edge_s`), where the
   zero-phase filter and the Hilbert transform are distorted by the
   record's end. Of that span the **judged window** is the later
   ``JUDGE_FRACTION`` (at least
   ``MIN_JUDGE_PERIODS`` periods, at most all of it): the outcome is where
   the response is heading, and the early part still holds other modes'
   transients and, for a nonlinear limit cycle, the growth toward it (a fit
   across the knee of a grow-then-saturate envelope would call it divergent).
   Extending the record (:func:`needs_more`) moves the window later.
3. **Slope fit.** The envelope of the channel with the largest amplitude is
   averaged over consecutive whirl periods (one sample per period: samples
   closer than a period are strongly correlated and would make the
   regression's standard error meaninglessly small), and ln(block mean) is
   fitted against time by least squares. The slope is ``growth_rate_1_s``.
   Its 95 % interval uses the residuals' lag-1 autocorrelation r (the
   envelope's own ripple, e.g. beating of two whirl modes, or curvature,
   leaves correlated residuals): effective sample size
   n_eff = n (1 - r) / (1 + r), residual variance SSR / (n_eff - 2) and a
   Student t with n_eff - 2 degrees of freedom (Santer et al. 2000, J.
   Geophys. Res. 105 D6). Fewer than ``MIN_BLOCKS`` periods: no fit (NaN).
   The slope of the last ``TAIL_FRACTION`` of the blocks (``tail``) checks
   that a trend still holds at the end of the window. For ``diverged`` runs
   the window ends at the stop (less the edge), so it is the last part
   before the stop.

Rules
-----
Checked in this order: the caller's ``diverged``, the floor, too short to
fit, the whirl share, the trend rules. ``lco`` is ``lco_rate_1_s``; an
amplitude is the mean envelope over the last ``LAST_PERIODS`` periods of the
judged window (the "start" amplitude: over its first ``LAST_PERIODS``).

* **diverges** (decided) - the caller says ``diverged=True`` (stopped at the
  amplitude bound); or the slope's interval lies entirely above +lco and the
  tail slope is above +lco; or the amplitude at the end of the window is more
  than ``GROWTH_FACTOR`` times that at its start and the tail slope is above
  +lco (growth that ripple keeps from being significant but that has doubled
  and goes on).
* **decays** (decided) - every channel's amplitude is below ``floor_deg``;
  or the interval lies entirely below -lco and the tail slope is below -lco.
* **limit-cycle** (decided) - amplitude above ``floor_deg`` and the interval
  lies inside (-lco, +lco): steady amplitude. Its amplitude per channel and
  frequency are reported.
* otherwise **undecided** (``decided=False``, e.g. the interval straddles
  +-lco, or the tail contradicts the trend of the window): the outcome is the
  best guess by the slope (above +lco: diverges, below -lco: decays, else
  limit-cycle); the caller should extend the record.
* Also undecided (before the trend rules): fewer than ``MIN_BLOCKS``
  periods to fit (the guess then compares the end and start amplitudes); or less
  than ``MIN_WHIRL_SHARE`` of the judged window's band power lies near the
  whirl frequency (``FREQ_BAND`` x ``omega_hint``). The envelope then shows
  airframe motion leaking through the high-pass (a 10 rad/s oscillation
  passes at 12 %, 20 rad/s at 70 % with ``omega_hint`` = 55 rad/s) or noise,
  not the whirl; a steady leak would otherwise pass for a limit cycle.

The envelope's dynamic range is limited by the record's start: when a
record starts abruptly mid-oscillation (synthetic data), the start leaves an
error of about 1e-4 of its amplitude seconds later. Records that start at
trim, as simulated runs do, are not affected.

Thresholds
----------
``FLOOR_DEG`` = 0.005 deg: three orders of magnitude below the degree scale
where the small-angle model starts to err (and the 10 deg bound), of no
structural consequence; yet above what degree-scale slow airframe motion
leaks through the high-pass (4 deg at 3 rad/s leaks 0.0044 deg with
``omega_hint`` = 55 rad/s), so such a leak reads as "decayed". ``LCO_RATE_1_S`` = 0.05 1/s: an amplitude changing less than 5 %
per second (a factor 1.6 over 10 s; zeta 0.001 at 50 rad/s) is steady for
engineering purposes. ``GROWTH_FACTOR`` = 2: a doubling in the window.
``BOUND_DEG`` = 10 deg: the simulation's default amplitude bound
(``amplitude_bound_deg``). ``JUDGE_FRACTION`` = 0.5 and ``TAIL_FRACTION`` =
1/3: the outcome is decided on the later half and confirmed on its last
third. ``MIN_BLOCKS`` = 8 periods: the fewest for a slope with a usable
interval. ``MIN_WHIRL_SHARE`` = 0.5: the whirl must carry most of the band.
Defaults judged on a 55 rad/s whirl: decays at zeta 0.02 and growth at
zeta -0.02 are measured within 1 % over a 5 s record; a growth of 0.08 1/s
beating with a second mode is undecided over 5 s and decided over 40 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import fft, special

from .signals import BAND_EDGE_S, actuator_rate_deg_s, rate_saturated_time, whirl_band

OUTCOMES = ("decays", "limit-cycle", "diverges")

#: below this envelope (deg, zero-to-peak) on every channel the whirl has decayed
FLOOR_DEG = 0.005
#: |growth rate| (1/s) below which the amplitude counts as steady (5 % per second)
LCO_RATE_1_S = 0.05
#: the judged span starts this many whirl periods after the disturbance ends
GAP_PERIODS = 3.0
#: at least this many whirl periods at the record's end are left out (filter edge), besides BAND_EDGE_S
EDGE_PERIODS = 2.0
#: the judged window is this later fraction of the span after the gap ...
JUDGE_FRACTION = 0.5
#: ... but at least this many whirl periods (or the whole span if shorter)
MIN_JUDGE_PERIODS = 16
#: fewest one-period blocks for a slope fit
MIN_BLOCKS = 8
#: amplitudes are the mean envelope over this many whirl periods at the window's end (and start)
LAST_PERIODS = 10
#: the tail slope is fitted over this last fraction of the blocks (at least 4 blocks)
TAIL_FRACTION = 1.0 / 3.0
#: end amplitude above this multiple of the start amplitude, still rising: diverges
GROWTH_FACTOR = 2.0
#: confidence level of the growth rate's interval
CONFIDENCE = 0.95
#: the residuals' lag-1 autocorrelation is clipped to this (n_eff >= n/39)
MAX_LAG1 = 0.95
#: below this share of the window's band power near the whirl frequency (FREQ_BAND) the envelope is not the whirl's
MIN_WHIRL_SHARE = 0.5
#: default amplitude bound, deg (the simulation's ``amplitude_bound_deg``)
BOUND_DEG = 10.0
#: the dominant whirl frequency is searched in this band, multiples of ``omega_hint``
FREQ_BAND = (0.5, 2.0)


@dataclass(frozen=True)
class Outcome:
    """What a disturbed run's whirl did after the disturbance (see the module docstring).

    Attributes
    ----------
    outcome : str
        One of :data:`OUTCOMES`: "decays", "limit-cycle" or "diverges" (a best
        guess when ``decided`` is False).
    growth_rate_1_s : float
        Slope sigma of ln(envelope) over the judged window, 1/s (negative:
        decaying). NaN when the window is too short to fit.
    growth_rate_ci_1_s : tuple of float
        (low, high) 95 % confidence interval of the slope, 1/s; (NaN, NaN) if not fit.
    amplitude_deg : dict
        Channel name -> mean envelope (zero-to-peak of the whirl-band signal),
        deg, over the last ``LAST_PERIODS`` whirl periods of the window: the
        limit-cycle amplitude when ``outcome`` is "limit-cycle".
    frequency_rad_s : float
        Dominant whirl frequency over the judged window (FFT peak of the
        largest channel's whirl band), rad/s; NaN if there is none.
    peak_deg : dict
        Channel name -> largest |deviation from the channel's first sample| over
        the whole record, deg.
    t_diverged_s : float
        Time of divergence, s: ``t_stop`` when the caller said ``diverged``,
        else the first time after ``t_from`` the envelope reached the bound
        (``bound_deg`` of :func:`classify`), else NaN.
    decided : bool
        True when the record established the outcome; False: extend the record.
    window_s : tuple of float
        (start, end) of the judged window, s.
    """

    outcome: str
    growth_rate_1_s: float
    growth_rate_ci_1_s: tuple
    amplitude_deg: dict = field(hash=False)
    frequency_rad_s: float
    peak_deg: dict = field(hash=False)
    t_diverged_s: float
    decided: bool
    window_s: tuple

    def to_dict(self) -> dict:
        """JSON-ready copy: floats, lists and dicts (NaN stays float NaN; use ``allow_nan``)."""
        return {
            "outcome": str(self.outcome),
            "growth_rate_1_s": float(self.growth_rate_1_s),
            "growth_rate_ci_1_s": [float(v) for v in self.growth_rate_ci_1_s],
            "amplitude_deg": {str(k): float(v) for k, v in self.amplitude_deg.items()},
            "frequency_rad_s": float(self.frequency_rad_s),
            "peak_deg": {str(k): float(v) for k, v in self.peak_deg.items()},
            "t_diverged_s": float(self.t_diverged_s),
            "decided": bool(self.decided),
            "window_s": [float(v) for v in self.window_s],
        }


def edge_s(omega_hint: float) -> float:
    """Length (s) at each end of a record where the envelope is not valid.

    max(``BAND_EDGE_S``, ``EDGE_PERIODS`` whirl periods): the zero-phase
    filter's edge transients and the taper of :func:`envelope` live there.
    """
    return max(BAND_EDGE_S, EDGE_PERIODS * 2.0 * math.pi / omega_hint)


def envelope(t: np.ndarray, y: np.ndarray, omega_hint: float) -> np.ndarray:
    """Envelope of the whirl-band part of ``y``: ``|hilbert(whirl_band(t, y, omega_hint))|``.

    The Hilbert envelope (modulus of the analytic signal) rather than a
    peak-hold: for a narrow-band oscillation it is the instantaneous
    zero-to-peak amplitude at every sample, with no lag (a peak-hold over one
    period lags half a period and moves in steps) and without bias from noise
    (a peak-hold picks the noise's maxima and reads high by a multiple of
    the noise's rms).

    The transform's weak point is the record's ends: cut abruptly, an
    oscillation of amplitude A leaves an error of about A / (pi omega d) at a
    distance d from the cut, and the FFT, treating the record as periodic,
    carries the start's error to the end. Measured on a whirl mode decaying
    from 2 deg over 5 s, that error exceeded the signal left at the end. So
    the band signal is tapered (half-Hann ramps over :func:`edge_s` at each
    end) and zero-padded to twice its length: the error falls to about 1 %
    of the local amplitude outside the ramps. Inside them (the first and
    last :func:`edge_s`) the envelope is not valid; :func:`classify` leaves
    them out. The high-pass's gain at the whirl frequency (0.99 at
    ``omega_hint``) is not divided out here; :func:`classify` does for the
    amplitudes it reports.

    Parameters
    ----------
    t : ndarray
        Sample times, s (uniform).
    y : ndarray
        Signal, any unit (trim offset and slow motion included).
    omega_hint : float
        Whirl frequency, rad/s; the high-pass sits at 0.3 ``omega_hint``.

    Returns
    -------
    ndarray
        Envelope, same unit and length as ``y`` (>= 0).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(y) < 2:
        return np.zeros(len(y))
    dt = float(np.median(np.diff(t)))
    return _hilbert_envelope(whirl_band(t, y, omega_hint), int(round(edge_s(omega_hint) / dt)))


def _hilbert_envelope(band: np.ndarray, ramp: int) -> np.ndarray:
    """|analytic signal| of ``band`` tapered over ``ramp`` samples at each end, zero-padded (no wrap-around)."""
    return _hilbert_envelopes(np.asarray(band, dtype=float)[None, :], ramp)[0]


def _hilbert_envelopes(bands: np.ndarray, ramp: int) -> np.ndarray:
    """:func:`_hilbert_envelope` of each row of ``bands`` (channels x samples), two rows per complex FFT.

    The envelope of a real ``x`` is ``hypot(x, H x)``, ``H`` the Hilbert transform: the multiplier
    ``-i sign(f)`` on the spectrum (0 at the mean and the Nyquist bin), which maps real signals to real
    ones and is linear over the complex numbers, so ``H(x1 + i x2) = H x1 + i H x2``: one forward and
    one inverse complex FFT of ``x1 + i x2`` give both rows' transforms (the two-for-one FFT; Press et
    al., Numerical Recipes, 3rd ed., sec. 12.3), where ``|scipy.signal.hilbert(x, nfft)|`` takes a
    complex FFT each way for each row (the same envelope to rounding, within 1e-12 of its largest
    value: tests/test_joint_pencil.py; 4 rows of a 60 s record: 12-14 against 22-34 ms)."""
    x = np.array(bands, dtype=float, ndmin=2)
    c, n = x.shape
    m = min(ramp, n // 2)
    if m > 0:
        r = 0.5 - 0.5 * np.cos(math.pi * (np.arange(m) + 0.5) / m)
        x[:, :m] *= r
        x[:, n - m:] *= r[::-1]
    if n < 2:
        return np.abs(x)
    nfft = fft.next_fast_len(2 * n)
    top = (nfft + 1) // 2                       # the positive frequencies are bins 1 .. top - 1
    out = np.empty_like(x)
    for i in range(0, c, 2):                    # a pair at a time: its spectrum stays in the cache
        two = i + 1 < c
        spec = fft.fft(x[i] + 1j * x[i + 1] if two else x[i].astype(complex), nfft)
        spec[0] = 0.0
        spec[1:top] *= -1j
        spec[top:] *= 1j
        if nfft % 2 == 0:
            spec[nfft // 2] = 0.0
        h = fft.ifft(spec, overwrite_x=True)[:n]
        out[i] = np.hypot(x[i], h.real)
        if two:
            out[i + 1] = np.hypot(x[i + 1], h.imag)
    return out


def _ols(x: np.ndarray, y: np.ndarray) -> tuple:
    """Least-squares slope of y(x), its residuals and Sxx."""
    xm = x - x.mean()
    sxx = float(np.dot(xm, xm))
    slope = float(np.dot(xm, y - y.mean()) / sxx)
    resid = y - y.mean() - slope * xm
    return slope, resid, sxx


def _slope_ci(x: np.ndarray, y: np.ndarray) -> tuple:
    """Slope of y(x) and its CONFIDENCE interval, corrected for lag-1 autocorrelated residuals."""
    slope, e, sxx = _ols(x, y)
    n = len(x)
    ee = float(np.dot(e, e))
    r = float(np.dot(e[:-1], e[1:]) / ee) if ee > 0 else 0.0
    r = min(max(r, 0.0), MAX_LAG1)
    n_eff = max(n * (1.0 - r) / (1.0 + r), 3.0)
    se = math.sqrt(ee / (n_eff - 2.0) / sxx)
    half = float(special.stdtrit(n_eff - 2.0, 0.5 + CONFIDENCE / 2.0)) * se
    return slope, (slope - half, slope + half)


def _dominant_frequency(band: np.ndarray, dt: float, omega_hint: float) -> tuple:
    """FFT peak within FREQ_BAND (rad/s) and the share of the signal's power in that band.

    Hann window, zero-padded 8 times, parabolic interpolation of the log
    magnitude around the peak. (NaN, 0) when there is no signal.
    """
    n = len(band)
    if n < 8 or not np.any(band):
        return math.nan, 0.0
    nfft = fft.next_fast_len(8 * n)
    spec = np.abs(fft.rfft((band - band.mean()) * np.hanning(n), nfft))
    w = 2.0 * math.pi * fft.rfftfreq(nfft, dt)
    lo, hi = np.searchsorted(w, [FREQ_BAND[0] * omega_hint, FREQ_BAND[1] * omega_hint])
    hi = min(hi, len(w) - 1)
    power = spec * spec
    total = float(power.sum())
    if hi - lo < 3 or total <= 0:
        return math.nan, 0.0
    share = float(power[lo:hi].sum()) / total
    k = lo + int(np.argmax(spec[lo:hi]))
    if spec[k] <= 0:
        return math.nan, share
    if 0 < k < len(spec) - 1 and spec[k - 1] > 0 and spec[k + 1] > 0:
        a, b, c = np.log(spec[k - 1:k + 2])
        den = a - 2 * b + c
        shift = 0.5 * (a - c) / den if den < 0 else 0.0
        return float(w[k] + shift * (w[1] - w[0])), share
    return float(w[k]), share


def _band_gain(dt: float, omega: float, omega_hint: float) -> float:
    """Amplitude gain of :func:`whirl_band` at ``omega`` (rad/s), measured on a unit cosine.

    Measured rather than written out, so it follows the filter if
    :func:`whirl_band` changes: a 4 s cosine is filtered and the amplitude of
    its middle 2 s fitted by least squares (exact for a pure tone).
    """
    tt = np.arange(0.0, 4.0, dt)
    band = whirl_band(tt, np.cos(omega * tt), omega_hint)
    mid = (tt >= 1.0) & (tt <= 3.0)
    basis = np.column_stack([np.cos(omega * tt[mid]), np.sin(omega * tt[mid])])
    coef = np.linalg.lstsq(basis, band[mid], rcond=None)[0]
    gain = float(np.hypot(*coef))
    return gain if gain > 0.1 else 1.0          # far below the band: report the raw envelope


def _guess(slope: float, lco: float) -> str:
    if math.isnan(slope) or abs(slope) <= lco:
        return "limit-cycle"
    return "diverges" if slope > 0 else "decays"


def classify(t, channels: dict, t_from: float, omega_hint: float, *, diverged: bool = False,
             t_stop: float = float("nan"), floor_deg: float = FLOOR_DEG, lco_rate_1_s: float = LCO_RATE_1_S,
             bound_deg: float = BOUND_DEG, bands: dict | None = None) -> Outcome:
    """Classify what the whirl does after a disturbance (rules in the module docstring).

    Parameters
    ----------
    t : array_like
        Sample times, s (uniform, e.g. dt = 0.0025 s).
    channels : dict
        Channel name -> signal, rad (raw: trim offset and airframe motion
        included), same length as ``t``.
    t_from : float
        Time the disturbance ended, s. The judgement starts ``GAP_PERIODS``
        whirl periods later.
    omega_hint : float
        Whirl frequency, rad/s, for the band filter, the block length and the
        frequency search.
    diverged : bool, optional
        The run was stopped at the amplitude bound (outcome "diverges").
    t_stop : float, optional
        Time of that stop, s (default: the record's end).
    floor_deg : float, optional
        Envelope (deg) below which the whirl counts as decayed (:data:`FLOOR_DEG`).
    lco_rate_1_s : float, optional
        Growth rate (1/s) within +- which the amplitude is steady (:data:`LCO_RATE_1_S`).
    bound_deg : float, optional
        Envelope (deg) whose crossing dates a divergence when ``diverged`` is
        False (:data:`BOUND_DEG`).
    bands : dict, optional
        The channels' :func:`whirl_band` where the caller has them (channel name -> array).

    Returns
    -------
    Outcome
    """
    t = np.asarray(t, dtype=float)
    names = list(channels)
    ys = {k: np.asarray(channels[k], dtype=float) for k in names}
    n = len(t)
    peak = {k: float(np.degrees(np.max(np.abs(y - y[0])))) if len(y) else math.nan for k, y in ys.items()}
    nan2 = (math.nan, math.nan)
    stop = float(t_stop) if diverged and math.isfinite(t_stop) else (float(t[-1]) if n else math.nan)
    t_div = stop if diverged else math.nan
    if n < 8 or not names:
        return Outcome("diverges" if diverged else "limit-cycle", math.nan, nan2, {k: math.nan for k in names},
                       math.nan, peak, t_div, bool(diverged), nan2)

    dt = float(np.median(np.diff(t)))
    period = 2.0 * math.pi / omega_hint
    nb = max(int(round(period / dt)), 1)                     # samples per whirl period (one block)
    edge = edge_s(omega_hint)
    t_end = min(stop, float(t[-1])) - edge
    t_start = max(t_from + GAP_PERIODS * period, float(t[0]) + edge)
    span = t_end - t_start
    length = min(span, max(JUDGE_FRACTION * span, MIN_JUDGE_PERIODS * period))
    w0 = t_end - length
    win = (t >= w0) & (t <= t_end)
    idx = np.nonzero(win)[0]
    window = (float(w0), float(t_end)) if len(idx) else nan2

    given = bands or {}
    bands = {k: given[k] if k in given else whirl_band(t, y, omega_hint) for k, y in ys.items()}
    envs = dict(zip(names, _hilbert_envelopes(np.array([bands[k] for k in names]), int(round(edge / dt)))))
    # the channel that carries the whirl: the largest envelope at the window's end
    key = max(names, key=lambda k: float(np.mean(envs[k][idx[-LAST_PERIODS * nb:]])) if len(idx) else 0.0)
    freq, share = _dominant_frequency(bands[key][idx], dt, omega_hint) if len(idx) else (math.nan, 0.0)
    gain = _band_gain(dt, freq if math.isfinite(freq) else omega_hint, omega_hint)
    n_last = min(LAST_PERIODS * nb, len(idx))
    if n_last == 0:
        amp = {k: math.nan for k in names}
    else:
        amp = {k: float(np.degrees(np.mean(e[idx[-n_last:]]))) / gain for k, e in envs.items()}
    first = {k: float(np.degrees(np.mean(e[idx[:n_last]]))) / gain if n_last else math.nan
             for k, e in envs.items()}

    if not diverged and len(idx):                             # the envelope reached the bound?
        after = (t >= t_from) & (t <= t_end)
        big = np.max([e[after] for e in envs.values()], axis=0) >= gain * math.radians(bound_deg)
        hit = np.nonzero(big)[0]
        if len(hit):
            t_div = float(t[after][hit[0]])

    def done(outcome, slope=math.nan, ci=nan2, freq=math.nan, decided=True):
        return Outcome(outcome, float(slope), tuple(map(float, ci)), amp, float(freq), peak, float(t_div),
                       bool(decided), window)

    if not len(idx):
        return done("diverges" if diverged else "limit-cycle", decided=bool(diverged))

    slope, ci, tail = math.nan, nan2, math.nan
    nblocks = len(idx) // nb
    if nblocks >= MIN_BLOCKS:
        sel = idx[len(idx) - nblocks * nb:]                   # whole periods, aligned to the window's end
        blocks = envs[key][sel].reshape(nblocks, nb).mean(axis=1)
        tb = t[sel].reshape(nblocks, nb).mean(axis=1)
        if np.all(blocks > 0):
            lnb = np.log(blocks)
            slope, ci = _slope_ci(tb, lnb)
            m = max(int(round(TAIL_FRACTION * nblocks)), 4)
            tail = _ols(tb[-m:], lnb[-m:])[0]

    lco = lco_rate_1_s
    if diverged:
        return done("diverges", slope, ci, freq)
    if max(amp.values()) < floor_deg:
        return done("decays", slope, ci, freq)
    if math.isnan(slope):
        ratio = amp[key] / first[key] if first[key] > 0 else math.nan
        guess = _guess(math.log(ratio) / length if ratio > 0 and length > 0 else math.nan, lco)
        return done(guess, freq=freq, decided=False)
    if share < MIN_WHIRL_SHARE:          # the envelope is the airframe's leakage or noise, not the whirl's
        return done(_guess(slope, lco), slope, ci, freq, decided=False)
    rising = tail > lco
    if (ci[0] > lco and rising) or (first[key] > 0 and amp[key] > GROWTH_FACTOR * first[key] and rising):
        return done("diverges", slope, ci, freq)
    if ci[1] < -lco and tail < -lco:
        return done("decays", slope, ci, freq)
    if -lco < ci[0] and ci[1] < lco:
        return done("limit-cycle", slope, ci, freq)
    return done(_guess(slope, lco), slope, ci, freq, decided=False)


def needs_more(outcome: Outcome) -> bool:
    """True when the record could not tell the outcome (``decided`` False): extend the record and classify again."""
    return not outcome.decided


def run_outcome(result, omega_hint: float, bands=None) -> dict:
    """The run's outcome after its last disturbance (:func:`pyjsb_whirl.ident.outcome.classify`) as a dict,
    with the fraction of the run each actuator spent on its rate limit (``rate_limited_fraction``).
    ``bands``: the run's :class:`pyjsb_whirl.ident.signals.Bands`, where the caller has them."""
    from ..core.disturbance import disturbance_end_s
    t = result.column("time_s")
    if len(t) < 2:
        return {"outcome": None, "decided": False}
    channels = {f"{s}_{a}": result.column(f"{s}_{a}_rad") for s in result.sites for a in ("theta", "psi")}
    end = disturbance_end_s(result.options, result.speed_mps)
    given = None if bands is None else {k: bands.column(f"{k}_rad") for k in channels}
    out = classify(t, channels, end, omega_hint, diverged=result.diverged, t_stop=float(t[-1]),
                   bound_deg=result.options.amplitude_bound_deg, bands=given).to_dict()
    span = float(t[-1] - t[0])
    out["rate_limited_fraction"] = {
        surf: rate_saturated_time(t, actuator_rate_deg_s(t, result.column(f"{surf}_pos_deg")), float(t[0]),
                                  result.rate_limit_deg_s) / span for surf in ("aileron", "rudder")}
    out["disturbance_end_s"] = end
    return out

"""Signals of a coupled run's log, shared by the identification and the outcome (numpy/scipy; no JSBSim).

Actuator rates from logged positions (JSBSim's ``<actuator>`` has no rate
output), the time spent on the rate limit, and the whirl band of a nacelle
signal.
"""
from __future__ import annotations

import functools
import math

import numpy as np
from scipy import signal

BAND_EDGE_S = 0.3      # end of a record left out of the identification (filter edge)


def actuator_rate_deg_s(t: np.ndarray, pos_deg: np.ndarray) -> np.ndarray:
    """Surface rate, deg/s, by backward differences of the logged position (first sample 0)."""
    rate = np.zeros_like(pos_deg)
    if len(t) > 1:
        rate[1:] = np.diff(pos_deg) / np.diff(t)
    return rate


def rate_saturated_time(t: np.ndarray, rate_deg_s: np.ndarray, t_from: float, limit: float) -> float:
    """Time (s) after ``t_from`` during which the surface moves at its rate limit (within 2 %).

    A brief touch of the limit (a kick at a doublet edge) lasts milliseconds; a
    loop that sustains it is in a rate-limited limit cycle. Unlike the peak
    commanded rate, this does not grow as dt shrinks.
    """
    if len(t) < 2:
        return 0.0
    hit = (np.abs(rate_deg_s) >= 0.98 * limit) & (t >= t_from)
    return float(np.sum(np.diff(t, prepend=t[0])[hit]))


@functools.lru_cache(maxsize=32)
def _highpass(cut_hz: float, fs: float) -> np.ndarray:
    """2nd-order Butterworth high-pass (sos) at ``cut_hz`` for sample rate ``fs``, designed once per pair.

    A run's channels share one design (``scipy.signal.butter`` costs more than filtering a 60 s record);
    the array is shared, not to be modified.
    """
    return signal.butter(2, cut_hz, btype="highpass", fs=fs, output="sos")


def whirl_band(t: np.ndarray, y: np.ndarray, omega_hint: float) -> np.ndarray:
    """Zero-phase high-pass of ``y`` at 0.3 ``omega_hint`` (2nd-order Butterworth, filtfilt).

    Removes the trim offset and most of the airframe's own motion (short
    period, Dutch roll: 7-20 rad/s) from the nacelle angles, keeping the whirl
    modes (40-60 rad/s open and closed loop). A low order on purpose: the
    filter's poles are well damped (zeta 0.71), so it adds no ringing of its
    own near the band edge, which sharper band-passes did (measured: an
    8th-order band-pass rang at its 33 rad/s edge and biased the peaks).
    A 2-D ``y`` is channels x samples, each row filtered as a 1-D ``y`` would be (the same numbers).
    """
    y = np.asarray(y, dtype=float)
    sos = _highpass(0.3 * omega_hint / (2 * math.pi), 1.0 / sample_step(t))
    if y.shape[-1] <= 3 * (2 * len(sos) + 1):
        return y - np.mean(y, axis=-1, keepdims=True)
    return zero_phase(sos, y - y[..., :1])


@functools.lru_cache(maxsize=64)
def _steady_state(sos_bytes: bytes, n_sections: int) -> np.ndarray:
    """``scipy.signal.sosfilt_zi`` of a design (as bytes, to be hashable), computed once per design."""
    return signal.sosfilt_zi(np.frombuffer(sos_bytes).reshape(n_sections, 6))


def zero_phase(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``scipy.signal.sosfiltfilt(sos, x)`` along the last axis of a 1-D or 2-D (channels x samples) ``x``
    with its default odd padding, bit for bit, without its per-call checks and steady-state solve
    (:func:`_steady_state`, cached per design): the 60 s record's filter passes are a tenth of a
    summary (issue 23), and the channels of a 2-D ``x`` go through each pass in one call (the same
    recursion per row: the same numbers as row by row, in half the time for a run's eight columns).
    The same steps as scipy's: ``3 x ntaps`` samples of odd extension at each end, the forward pass
    from the steady state of its first sample, the backward pass from that of the forward pass's
    last, the extension cut off. Records no longer than the padding go to scipy (its error)."""
    n_sections = len(sos)
    ntaps = 2 * n_sections + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    edge = 3 * ntaps
    x = np.asarray(x, dtype=float)
    if x.ndim not in (1, 2) or x.shape[-1] <= edge:
        return signal.sosfiltfilt(sos, x)
    zi = _steady_state(np.ascontiguousarray(sos, dtype=float).tobytes(), n_sections)
    x2 = np.atleast_2d(x)
    ext = np.concatenate((2 * x2[:, :1] - x2[:, edge:0:-1], x2, 2 * x2[:, -1:] - x2[:, -2:-(edge + 2):-1]), axis=1)
    zi2 = zi[:, None, :]                                  # sections x channels x 2, scipy's 2-D zi
    y, _ = signal.sosfilt(sos, ext, axis=-1, zi=zi2 * ext[None, :, :1])
    y = y[:, ::-1]
    y, _ = signal.sosfilt(sos, y, axis=-1, zi=zi2 * y[None, :, :1])
    out = y[:, ::-1][:, edge:-edge]
    return out[0] if x.ndim == 1 else out


def sample_step(t: np.ndarray) -> float:
    """The sample interval of a uniformly sampled ``t`` (its mean step; a log's steps are equal
    to rounding), in O(1)."""
    return float(t[-1] - t[0]) / (len(t) - 1) if len(t) > 1 else math.nan


class Bands:
    """:func:`whirl_band` of a run's logged columns, each filtered once, and of their weighted sums.

    A summary filters the same channels for the damping, the settling time, the modes'
    coordinates and the outcome; the filter is linear (a constant removed, then a linear
    filter), so a mode coordinate's band is the weighted sum of its sites' bands (equal to
    rounding), and no column is filtered twice.
    """

    def __init__(self, result, t: np.ndarray, omega_hint: float):
        self._result, self._t, self._hint = result, t, omega_hint
        self._done: dict[str, np.ndarray] = {}

    def column(self, name: str) -> np.ndarray:
        """The whirl band of the log's column ``name``."""
        band = self._done.get(name)
        if band is None:
            band = self._done[name] = whirl_band(self._t, self._result.column(name), self._hint)
        return band

    def prefetch(self, names) -> None:
        """Filter the columns ``names`` not yet filtered, together (:func:`zero_phase` of channels x
        samples: the same numbers as one by one, in fewer passes)."""
        todo = [n for n in dict.fromkeys(names) if n not in self._done]
        if todo:
            bands = whirl_band(self._t, np.array([self._result.column(n) for n in todo], dtype=float), self._hint)
            self._done.update(zip(todo, bands))

    def combination(self, terms) -> np.ndarray:
        """The whirl band of ``sum(w * column)`` over ``terms``, (column, w) pairs."""
        return sum(w * self.column(c) for c, w in terms)

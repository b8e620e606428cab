"""The summary's signal pieces against their reference definitions: the zero-phase filter against
scipy's sosfiltfilt (bit for bit, one channel or several), the whirl band of several columns at once,
the settling time against its mask-based definition."""
import math

import numpy as np
import pytest
from scipy import signal

from pyjsb_whirl.ident.analysis import settling_time
from pyjsb_whirl.ident.signals import BAND_EDGE_S, Bands, whirl_band, zero_phase

DT = 0.0025


@pytest.mark.parametrize("order, btype", [(2, "highpass"), (2, "lowpass"), (4, "bandpass")])
@pytest.mark.parametrize("n", [40, 1001, 24001])
def test_zero_phase_is_sosfiltfilt_bit_for_bit(order, btype, n):
    """One channel and channels x samples: the same numbers as scipy's sosfiltfilt, row by row."""
    wn = (5.0, 20.0) if btype == "bandpass" else 8.0
    sos = signal.butter(order, wn, btype=btype, fs=1.0 / DT, output="sos")
    x = np.random.default_rng(n).standard_normal((3, n)).cumsum(axis=1)
    ref = np.array([signal.sosfiltfilt(sos, row) for row in x])
    assert np.array_equal(zero_phase(sos, x[1]), ref[1])
    assert np.array_equal(zero_phase(sos, x), ref)


def test_the_whirl_band_of_several_columns_is_each_ones():
    t = np.arange(4001) * DT
    rng = np.random.default_rng(1)
    ys = np.sin(50.0 * t) * np.exp(-0.1 * t) + 0.3 + rng.standard_normal((4, t.size)) * 1e-3
    rows = whirl_band(t, ys, 55.0)
    assert rows.shape == ys.shape
    assert all(np.array_equal(rows[i], whirl_band(t, ys[i], 55.0)) for i in range(4))


class _Log:
    def __init__(self, t, cols):
        self.t, self.cols = t, cols

    def column(self, name):
        return self.cols[name]


def test_bands_prefetch_gives_the_columns_one_by_one():
    t = np.arange(2001) * DT
    rng = np.random.default_rng(2)
    cols = {f"c{i}": np.cos(40.0 * t + i) + rng.standard_normal(t.size) * 1e-2 for i in range(3)}
    one, many = Bands(_Log(t, cols), t, 50.0), Bands(_Log(t, cols), t, 50.0)
    many.prefetch(["c0", "c2", "c0"])
    for name in ("c0", "c1", "c2"):
        assert np.array_equal(many.column(name), one.column(name))


def _settling_by_mask(t, y_band, t_from, fraction=0.05):
    keep = (t >= t_from) & (t <= t[-1] - BAND_EDGE_S)
    if keep.sum() < 10:
        return math.nan
    tt, yy = t[keep], np.abs(y_band[keep])
    if yy.max() == 0:
        return 0.0
    above = np.nonzero(yy > fraction * yy.max())[0]
    if len(above) == 0 or above[-1] >= len(tt) - 1:
        return math.nan
    return float(tt[above[-1] + 1] - t_from)


@pytest.mark.parametrize("sigma", [-3.0, -0.5, 0.0, 0.4])
def test_settling_time_is_the_definition(sigma):
    """Decaying (settles), steady and growing (never: NaN) responses, several start times."""
    t = np.arange(3001) * DT
    y = np.exp(sigma * t) * np.sin(50.0 * t)
    for t_from in (0.0, 0.37, 2.0, 7.2, 7.5):
        got, ref = settling_time(t, y, t_from), _settling_by_mask(t, y, t_from)
        assert (math.isnan(got) and math.isnan(ref)) or got == ref
    assert settling_time(t, np.zeros_like(t), 1.0) == 0.0

"""Modal filtering (ident/modal_filter.py) on synthetic records of known modes: mixed modes come apart,
the 95 % interval covers the truth as often as it claims, and the MAC tells a right shape from a wrong one."""
import math

import numpy as np
import pytest

from pyjsb_whirl.ident import modal_filter as mf
from pyjsb_whirl.ident.damping import matrix_pencil

DT = 0.0025
T = np.arange(0.0, 6.0, DT)


def pole(zeta, wn):
    return complex(-zeta * wn, wn * math.sqrt(1.0 - zeta * zeta))


def shapes(rng, n_channels=8, n_modes=2):
    """Random complex shapes: every channel sees every mode (the co-rotating case, strongly mixed)."""
    return rng.normal(size=(n_channels, n_modes)) + 1j * rng.normal(size=(n_channels, n_modes))


def record(poles, phi, amps, noise=0.0, rng=None, t=T):
    """Real channels y = 2 Re(sum_k a_k phi_k exp(lambda_k t)) + white noise of ``noise`` x the rms."""
    y = 2.0 * np.real(sum(a * np.outer(phi[:, k], np.exp(p * t)) for k, (p, a) in enumerate(zip(poles, amps))))
    if noise:
        y = y + noise * np.sqrt(np.mean(y ** 2, axis=1, keepdims=True)) * rng.normal(size=y.shape)
    return y


# two whirl modes 0.3 rad/s apart, one decaying, one growing: the pair the coordinates (L +- R)/2 mix
TRUE = (pole(0.010, 55.0), pole(-0.004, 55.3))
NAMES = ("whirl backward symmetric", "whirl backward antisymmetric")


def test_mixed_modes_come_apart():
    rng = np.random.default_rng(0)
    phi = shapes(rng)
    y = record(TRUE, phi, (1.0, 0.3))
    out = mf.identify(T, y, NAMES, TRUE, phi)
    for name, lam in zip(NAMES, TRUE):
        e = out[name]
        assert e.ok, e.reason
        assert e.zeta == pytest.approx(mf._zeta(lam), abs=2e-5)
        assert e.pole.imag == pytest.approx(lam.imag, abs=1e-3)
        assert e.mac == pytest.approx(1.0, abs=1e-3)
        assert e.decided


def test_one_coordinate_sees_both_modes_where_the_filter_sees_one():
    """The independent check of the filter's point: a single mixed channel's pencil, asked for the
    least damped pole, reports the growing mode for both 'modes'; the filter gives each its own."""
    rng = np.random.default_rng(1)
    phi = shapes(rng)
    y = record(TRUE, phi, (1.0, 0.3))
    single = matrix_pencil(T, y[0], omega_hint=55.0, select="least_damped")
    assert single.zeta == pytest.approx(mf._zeta(TRUE[1]), abs=1e-3)
    out = mf.identify(T, y, NAMES, TRUE, phi)
    assert out[NAMES[0]].zeta == pytest.approx(mf._zeta(TRUE[0]), abs=1e-4)


def test_the_interval_covers_the_truth_as_often_as_it_claims():
    """60 noisy records (white noise at 20 % of each channel's rms): the 95 % interval holds the true
    damping ratio in at least 51 (the binomial 99.9 % lower bound of 95 % of 60 is 51); and it is
    informative: its half width stays below 0.003 (measured: at most 0.0017, the windows' spread of the
    estimate, with its t quantile for 3 degrees of freedom, being wider than the fit's own 0.0002)."""
    rng = np.random.default_rng(2)
    phi = shapes(rng)
    hits, widths = 0, []
    for _ in range(60):
        y = record(TRUE, phi, (1.0, 0.3), noise=0.2, rng=rng)
        e = mf.identify(T, y, NAMES, TRUE, phi)[NAMES[0]]
        assert e.ok, e.reason
        hits += e.zeta_lo <= mf._zeta(TRUE[0]) <= e.zeta_hi
        widths.append(0.5 * (e.zeta_hi - e.zeta_lo))
    assert hits >= 51
    assert max(widths) < 0.003


def test_a_short_noisy_record_of_a_neutral_mode_is_undecided():
    """Damping 0.0005 seen for 1 s under noise at the signal's rms: the interval includes zero, so the
    record cannot tell the mode's stability (``decided`` False); 6 s of a mode at 0.02 under noise at
    0.3 of the rms can."""
    rng = np.random.default_rng(3)
    phi = shapes(rng)
    t = np.arange(0.0, 1.0, DT)
    weak = (pole(0.0005, 55.0), pole(0.3, 90.0))
    e = mf.identify(t, record(weak, phi, (1.0, 0.0), noise=1.0, rng=rng, t=t), NAMES, weak, phi)[NAMES[0]]
    assert e.ok and not e.decided
    assert e.zeta_lo < 0.0 < e.zeta_hi
    clear = (pole(0.02, 55.0), pole(0.3, 90.0))
    e = mf.identify(T, record(clear, phi, (1.0, 0.0), noise=0.3, rng=rng), NAMES, clear, phi)[NAMES[0]]
    assert e.decided and e.zeta_lo > 0.0


def test_shapes_a_little_wrong_still_separate_and_a_wrong_shape_has_a_low_mac():
    rng = np.random.default_rng(4)
    phi = shapes(rng)
    y = record(TRUE, phi, (1.0, 0.3))
    off = phi * (1.0 + 0.05 * rng.normal(size=phi.shape))          # the linear model's shapes, 5 % off
    out = mf.identify(T, y, NAMES, TRUE, off)
    for name, lam in zip(NAMES, TRUE):
        assert out[name].zeta == pytest.approx(mf._zeta(lam), abs=2e-3)
        assert out[name].mac > 0.95
    assert mf.mac(phi[:, 0], phi[:, 1]) < 0.5


def test_an_unexcited_mode_and_a_short_record_are_reported_not_guessed():
    rng = np.random.default_rng(5)
    phi = shapes(rng)
    out = mf.identify(T, np.zeros((8, T.size)), NAMES, TRUE, phi)
    assert not out[NAMES[0]].ok and out[NAMES[0]].reason == "mode not excited"
    assert math.isnan(out[NAMES[0]].zeta) and not out[NAMES[0]].decided
    short = mf.identify(T[:40], record(TRUE, phi, (1.0, 0.3), t=T[:40]), NAMES, TRUE, phi)
    assert not short[NAMES[1]].ok


def test_to_dict_is_json_ready_and_names_the_interval():
    rng = np.random.default_rng(6)
    phi = shapes(rng)
    e = mf.identify(T, record(TRUE, phi, (1.0, 0.3)), NAMES, TRUE, phi)[NAMES[1]]
    d = e.to_dict()
    assert d["zeta_ci"] == [e.zeta_lo, e.zeta_hi] and d["zeta_ci"][0] <= d["zeta"] <= d["zeta_ci"][1]
    assert d["linear_zeta"] == pytest.approx(mf._zeta(TRUE[1]))
    assert all(isinstance(v, (float, bool, str, list)) for v in d.values())


def test_poles_closer_than_the_records_resolution_have_no_mac():
    """Two modes 0.05 rad/s apart seen for 6 s (their exponentials correlate 0.997 over it): no record
    of that length can part their shapes, so no MAC is claimed; their damping ratios still come from
    the filter. The pair of the other tests, 0.3 rad/s apart, correlates 0.45: resolved."""
    rng = np.random.default_rng(7)
    phi = shapes(rng)
    close = (pole(0.004, 55.0), pole(0.0045, 55.05))
    out = mf.identify(T, record(close, phi, (1.0, 0.8)), NAMES, close, phi)
    for name, lam in zip(NAMES, close):
        assert out[name].ok and math.isnan(out[name].mac) and "unresolved" in out[name].reason
        assert out[name].zeta == pytest.approx(mf._zeta(lam), abs=1e-4)
    assert mf.exponential_correlation(T, close)[0, 1] > mf.UNRESOLVED_CORRELATION
    assert mf.exponential_correlation(T, TRUE)[0, 1] < 0.5


# ---------------------------------------------------------------- against JSBSim and the linear model

@pytest.fixture(scope="module")
def filtered_runs():
    """Coupled runs (6 s, the default excitation) summarised with the modal filter: co-rotating open
    loop at 40 m/s (both backward modes growing), closed loop at 44 m/s (the symmetric mode mixed:
    0.63 of it in the symmetric coordinate), counter-rotating open loop at 38 m/s (the two backward
    modes 0.03 rad/s apart)."""
    from pyjsb_whirl.study.config import build_config
    from pyjsb_whirl.study.experiment import run_summary
    cases = {"co off 40": ([], "off", 40.0), "co on 44": ([], "on", 44.0),
             "counter off 38": (["rotation=counter"], "off", 38.0)}
    return {k: run_summary(build_config(None, sets, control=c), v, modal_filter=True)
            for k, (sets, c, v) in cases.items()}


def test_time_domain_and_linear_model_agree_mode_by_mode(filtered_runs):
    """Each backward whirl mode's damping from the modal filter against the linear model's at the same
    speed (measured: open loop within 0.0005; the mixed closed-loop mode 0.1455 against 0.1361, the
    time/linear difference of the closed loop, docs/validation.md), named as the linear model names it,
    and the shape the record has matches the linear one where the modes are resolved (MAC > 0.95);
    where they are not, no MAC is claimed."""
    for key, tol in (("co off 40", 1e-3), ("co on 44", 0.015), ("counter off 38", 1e-3)):
        modes = filtered_runs[key]["modes"]
        for sym in ("symmetric", "antisymmetric"):
            f = modes[sym]["filtered"]
            if key == "co on 44" and sym == "antisymmetric":
                continue        # linear zeta 0.51: decayed within 0.1 s of the doublet, nothing to fit
            assert f["ok"], (key, sym, f["reason"])
            assert f["name"] == f"whirl backward {sym}"
            assert f["zeta"] == pytest.approx(f["linear_zeta"], abs=tol), (key, sym)
            assert f["zeta_ci"][0] <= f["zeta"] <= f["zeta_ci"][1]
    assert filtered_runs["co on 44"]["modes"]["symmetric"]["filtered"]["mac"] > 0.95
    for key in ("co off 40", "counter off 38"):      # 0.2 and 0.03 rad/s apart over 4.4 s: no MAC claimed
        for sym in ("symmetric", "antisymmetric"):
            assert math.isnan(filtered_runs[key]["modes"][sym]["filtered"]["mac"])


def test_a_growing_mode_is_decided_unstable(filtered_runs):
    f = filtered_runs["co off 40"]["modes"]["antisymmetric"]["filtered"]
    assert f["decided"] and f["zeta_ci"][1] < 0.0


def test_the_sweep_row_carries_the_filters_damping_its_interval_and_mac(filtered_runs):
    from pyjsb_whirl.study.sweep import COLUMNS, summary_row
    s = filtered_runs["co on 44"]
    row = summary_row(s)
    f = s["modes"]["symmetric"]["filtered"]
    assert row["zeta_symmetric_filtered"] == f["zeta"]
    assert [row["zeta_symmetric_filtered_lo"], row["zeta_symmetric_filtered_hi"]] == f["zeta_ci"]
    assert row["mac_symmetric"] == f["mac"] and row["zeta_symmetric_linear"] == f["linear_zeta"]
    assert {"zeta_antisymmetric_filtered", "zeta_antisymmetric_filtered_lo", "mac_antisymmetric"} <= set(COLUMNS)


def test_a_record_is_lengthened_until_the_interval_excludes_zero():
    """Open loop at 38.16 m/s, 0.0004 m/s above the antisymmetric mode's crossing (12 s records: +0.00005
    at 38.1573): 6 s leave its interval across zero (measured: -0.00022 [-0.00062, 0.00018]), 12 s
    decide it (-0.000007, interval below zero). The summary says which record it took and how many runs."""
    from pyjsb_whirl.study.config import build_config
    from pyjsb_whirl.study.experiment import run_summary
    cfg = build_config(None, [], control="off")
    short = run_summary(cfg, 38.16, modal_filter=True)
    assert not short["modes"]["antisymmetric"]["filtered"]["decided"] and short["record_s"] == 6.0
    s = run_summary(cfg, 38.16, until_decided=("antisymmetric",))
    f = s["modes"]["antisymmetric"]["filtered"]
    assert f["decided"] and f["zeta_ci"][1] < 0.0
    assert s["record_s"] == 12.0 and s["runs"] == 2 and s["duration_s"] > 11.9


def test_a_run_the_linear_model_cannot_take_is_summarised_without_the_filter_and_says_why():
    """The paper's PID without its derivative filter runs in JSBSim, but the linear model refuses it:
    the run's summary has no filtered damping and a note saying why, and a run that asked for records
    decided by the filter is refused."""
    from pyjsb_whirl.core.errors import UserError
    from pyjsb_whirl.study.config import build_config
    from pyjsb_whirl.study.experiment import run_summary
    cfg = build_config(None, ["structure=paper", "derivative-filter-rad_s=0", "t_end=2.0"], control="on")
    s = run_summary(cfg, 36.0, modal_filter=True)
    assert "derivative filter" in s["modal_filter_note"] and "filtered" not in s["modes"]["symmetric"]
    with pytest.raises(UserError, match="derivative filter"):
        run_summary(cfg, 36.0, until_decided=("symmetric",))

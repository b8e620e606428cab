"""Summaries of a coupled run's log (numpy only; no JSBSim).

Damping and frequency of each nacelle's whirl response come from
:mod:`pyjsb_whirl.damping`; actuator rates are computed from logged positions
(JSBSim's ``<actuator>`` has no rate output).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

from . import damping

SETTLE_FRACTION = 0.05


def actuator_rate_deg_s(t: np.ndarray, pos_deg: np.ndarray) -> np.ndarray:
    """Surface rate, deg/s, by backward differences of the logged position (first sample 0)."""
    rate = np.zeros_like(pos_deg)
    if len(t) > 1:
        rate[1:] = np.diff(pos_deg) / np.diff(t)
    return rate


def whirl_band(t: np.ndarray, y: np.ndarray, omega_hint: float) -> np.ndarray:
    """Zero-phase high-pass of ``y`` at 0.4 omega_hint: removes trim offset and slow airframe motion."""
    fs = 1.0 / float(np.median(np.diff(t)))
    wc = 0.4 * omega_hint / (2 * math.pi)
    sos = signal.butter(4, wc, btype="highpass", fs=fs, output="sos")
    if len(y) <= 3 * (2 * len(sos) + 1):
        return y - np.mean(y)
    return signal.sosfiltfilt(sos, y)


def settling_time(t: np.ndarray, y_band: np.ndarray, t_from: float, fraction: float = SETTLE_FRACTION) -> float:
    """Time after ``t_from`` until |y| stays below ``fraction`` of its peak; NaN if never.

    ``y_band`` is the whirl-band signal (see :func:`whirl_band`); the last 0.3 s
    are ignored (filter edge).
    """
    keep = (t >= t_from) & (t <= t[-1] - 0.3)
    if keep.sum() < 10:
        return math.nan
    tt, yy = t[keep], np.abs(y_band[keep])
    peak = yy.max()
    if peak == 0:
        return 0.0
    above = np.nonzero(yy > fraction * peak)[0]
    if len(above) == 0 or above[-1] >= len(tt) - 1:
        return math.nan
    return float(tt[above[-1] + 1] - t_from)


def identify(t: np.ndarray, y: np.ndarray, omega_hint: float) -> dict:
    """Damping ratio and frequency of the whirl mode in ``y`` by both methods.

    The pencil reports the least damped mode within a factor 2 of the
    isolated whirl frequency (feedback can split the band into two modes);
    the peak fit, the paper's method, the dominant oscillation.
    """
    pk = damping.peak_fit(t, y, omega_hint=omega_hint)
    mp = damping.matrix_pencil(t, y, omega_hint=omega_hint, select="least_damped")
    return {
        "zeta_peak": pk.zeta if pk.ok else math.nan,
        "zeta_pencil": mp.zeta if mp.ok else math.nan,
        "omega_peak_rad_s": pk.omega_d_rad_s if pk.ok else math.nan,
        "omega_pencil_rad_s": mp.omega_d_rad_s if mp.ok else math.nan,
    }


def summarize(result, omega_hint: float = 55.0) -> dict:
    """JSON-ready summary of a :class:`pyjsb_whirl.run.RunResult`.

    Damping is identified on the response after the doublet
    (t > doublet end + 0.1 s); peaks are deviations from the trimmed value.
    """
    opt = result.options
    t = result.column("time_s")
    t_after = opt.doublet_start_s + 2 * opt.doublet_step_s + 0.1
    after = t >= t_after
    out = {"speed_mps": result.speed_mps, "diverged": result.diverged, "reason": result.reason,
           "control": opt.control, "duration_s": float(t[-1]) if len(t) else 0.0, "trim": result.trim}
    settle = []
    for side in ("left", "right"):
        for ang in ("theta", "psi"):
            y = result.column(f"{side}_{ang}_rad")
            dev = y - y[0]
            entry = {"peak_deg": float(np.degrees(np.max(np.abs(dev)))) if len(y) else math.nan}
            if after.sum() > 40:
                entry.update(identify(t[after], y[after], omega_hint))
                band = whirl_band(t, y, omega_hint)
                entry["settling_time_s"] = settling_time(t, band, opt.doublet_start_s)
                settle.append(entry["settling_time_s"])
            out[f"{side}_{ang}"] = entry
    rates, cmd_rates = {}, {}
    for surf in ("aileron", "rudder"):
        pos = result.column(f"{surf}_pos_deg")
        rates[surf] = float(np.max(np.abs(actuator_rate_deg_s(t, pos)))) if len(pos) else 0.0
        cmd = result.column(f"{surf}_cmd_deg")
        cmd_rates[surf] = float(np.max(np.abs(actuator_rate_deg_s(t, cmd)))) if len(cmd) else 0.0
        out[f"peak_{surf}_deg"] = float(np.max(np.abs(pos - pos[0]))) if len(pos) else 0.0
    # surface rates (the actuator holds them at or below its limit) and the rates the
    # controller asked for: above the limit means the loop was saturated
    out["peak_actuator_rate_deg_s"] = rates
    out["peak_command_rate_deg_s"] = cmd_rates
    out["settling_time_s"] = float(np.nanmax(settle)) if settle and not all(map(math.isnan, settle)) else math.nan
    z = [out["left_theta"].get("zeta_pencil", math.nan), out["left_theta"].get("zeta_peak", math.nan)]
    out["zeta"] = next((v for v in z if not math.isnan(v)), math.nan)
    out["frequency_rad_s"] = out["left_theta"].get("omega_pencil_rad_s", math.nan)
    return out


def whirl_damping(result, omega_hint: float = 55.0) -> tuple[float, float]:
    """(zeta, omega_d) of the left nacelle's pitch response after the doublet (pencil, else peaks)."""
    s = summarize(result, omega_hint)
    return s["zeta"], s["frequency_rad_s"]

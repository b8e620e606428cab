"""Summaries of a coupled run's log (numpy only; no JSBSim).

Damping and frequency of each nacelle's whirl response come from
:mod:`pyjsb_whirl.ident.damping`; actuator rates are computed from logged positions
(JSBSim's ``<actuator>`` has no rate output).
"""
from __future__ import annotations

import math

import numpy as np

from . import damping
from .outcome import run_outcome
from .signals import BAND_EDGE_S, Bands, actuator_rate_deg_s, rate_saturated_time, whirl_band

__all__ = ["BAND_EDGE_S", "actuator_rate_deg_s", "rate_saturated_time", "whirl_band", "run_outcome", "identify",
           "settling_time", "summarize", "ModePencils", "mode_signals", "mode_summaries", "filtered_modes"]

SETTLE_FRACTION = 0.05
#: a nacelle site's logged angles and rates (its columns are ``<site>_<quantity>``)
QUANTITIES = ("theta_rad", "psi_rad", "theta_dot_rad_s", "psi_dot_rad_s")
ID_GAP_S = 0.1         # identification starts this long after the doublet ends


def settling_time(t: np.ndarray, y_band: np.ndarray, t_from: float, fraction: float = SETTLE_FRACTION) -> float:
    """Time after ``t_from`` until |y| stays below ``fraction`` of its peak; NaN if never.

    ``y_band`` is the whirl-band signal (see :func:`whirl_band`); the last
    ``BAND_EDGE_S`` are ignored (filter edge). ``t`` increases (a log's time).
    """
    i0 = int(np.searchsorted(t, t_from, side="left"))                 # t increases: the samples
    i1 = int(np.searchsorted(t, t[-1] - BAND_EDGE_S, side="right"))   # t_from <= t <= end - edge
    if i1 - i0 < 10:
        return math.nan
    yy = np.abs(y_band[i0:i1])
    peak = yy.max()
    if peak == 0:
        return 0.0
    above = yy[::-1] > fraction * peak
    last = yy.size - 1 - int(np.argmax(above))                        # the last sample above
    if not above.any() or last >= yy.size - 1:
        return math.nan
    return float(t[i0 + last + 1] - t_from)


def identify(t: np.ndarray, y: np.ndarray, omega_hint: float, y_peaks: np.ndarray | None = None,
             pencil: damping.DampingEstimate | None = None, peak: damping.DampingEstimate | None = None) -> dict:
    """Damping ratio and frequency of the whirl mode in ``y`` by both methods.

    The peak fit (the paper's method) fits the peaks of ``y_peaks``: the
    summary passes the nacelle RATE, high-passed by :func:`whirl_band`
    (filtered over the whole record, so its edge transients lie outside the
    window). The angle itself carries the airframe's slow motion, 10-100
    times the whirl near the boundary, which shifts the peaks; the rate
    weights the whirl by its frequency, 5-8 times more than the airframe
    modes. Measured on 52 runs (30-55 m/s, open and closed loop): with the
    rate every peak fit that succeeded agreed with the pencil within 0.007;
    with the angle 6 of 22 missed by more than 0.01. When fewer than 4
    regular peaks remain (heavily damped or two-mode responses) the peak fit
    declines (NaN) rather than guess.
    The matrix pencil models the raw angle and reports the least damped mode
    within a factor 2 of the isolated whirl frequency (feedback can split the
    band into two modes). ``pencil``: that estimate where the caller has it (:class:`ModePencils`);
    ``peak``: the peak fit's, where the caller has it (:func:`~pyjsb_whirl.ident.damping.peak_fits` of
    several signals together).
    """
    pk = damping.peak_fit(t, y if y_peaks is None else y_peaks, omega_hint=omega_hint) if peak is None else peak
    mp = damping.matrix_pencil(t, y, omega_hint=omega_hint, select="least_damped") if pencil is None else pencil
    return {
        "zeta_peak": pk.zeta if pk.ok else math.nan,
        "zeta_pencil": mp.zeta if mp.ok else math.nan,
        "omega_peak_rad_s": pk.omega_d_rad_s if pk.ok else math.nan,
        "omega_pencil_rad_s": mp.omega_d_rad_s if mp.ok else math.nan,
    }


def summarize(result, omega_hint: float, basis=None) -> dict:
    """JSON-ready summary of a :class:`pyjsb_whirl.jsb.simulation.RunResult`.

    Damping is identified on the response after the doublet
    (t > doublet end + 0.1 s); peaks are deviations from the trimmed value.
    ``omega_hint`` (rad/s) is the whirl frequency the identification looks
    near (the isolated nacelle's, :func:`pyjsb_whirl.core.flutter.critical_speed`);
    the rate limit is the run's own (``result.rate_limit_deg_s``). Every
    nacelle site of the run is reported (``<site>_theta``, ``<site>_psi``).
    With ``basis`` (:class:`pyjsb_whirl.ident.modal_filter.ModalBasis`, the linear model's whirl
    modes at the run's speed) each mode's entry also has ``filtered``: its damping from the modal
    filter, with a 95 % interval (:func:`filtered_modes`).
    """
    opt = result.options
    t = result.column("time_s")
    t_after = opt.doublet_start_s + 2 * opt.doublet_step_s + ID_GAP_S
    after = (t >= t_after) & (t <= t[-1] - BAND_EDGE_S) if len(t) else t > 0
    out = {"speed_mps": result.speed_mps, "diverged": result.diverged, "reason": result.reason,
           "control": opt.control, "duration_s": float(t[-1]) if len(t) else 0.0, "trim": result.trim}
    settle = []
    bands = Bands(result, t, omega_hint)
    bands.prefetch(f"{side}_{q}" for side in result.sites for q in QUANTITIES)
    raw = t >= t_after
    pencils = ModePencils(result, t, after, raw, omega_hint)
    site_angles = [(side, ang) for side in result.sites for ang in ("theta", "psi")]
    long_enough = after.sum() > 40
    t_id = t[after]                                 # the identification's window, taken once
    peaks = damping.peak_fits(t_id, [bands.column(f"{side}_{ang}_dot_rad_s")[after] for side, ang in site_angles],
                              omega_hint=omega_hint) if long_enough else []
    for k, (side, ang) in enumerate(site_angles):
        y = result.column(f"{side}_{ang}_rad")
        dev = y - y[0]
        entry = {"peak_deg": float(np.degrees(np.max(np.abs(dev)))) if len(y) else math.nan}
        if long_enough:
            entry.update(identify(t_id, y[after], omega_hint, pencil=pencils.site(side, ang), peak=peaks[k]))
            entry["settling_time_s"] = settling_time(t, bands.column(f"{side}_{ang}_rad"), opt.doublet_start_s)
            settle.append(entry["settling_time_s"])
        out[f"{side}_{ang}"] = entry
    rates, cmd_rates, saturated = {}, {}, {}
    for surf in ("aileron", "rudder"):
        pos = result.column(f"{surf}_pos_deg")
        rate = actuator_rate_deg_s(t, pos)
        rates[surf] = float(np.max(np.abs(rate))) if len(pos) else 0.0
        saturated[surf] = rate_saturated_time(t, rate, t_after, result.rate_limit_deg_s)
        cmd = result.column(f"{surf}_cmd_deg")
        cmd_rates[surf] = float(np.max(np.abs(actuator_rate_deg_s(t, cmd)))) if len(cmd) else 0.0
        out[f"peak_{surf}_deg"] = float(np.max(np.abs(pos - pos[0]))) if len(pos) else 0.0
    # surface rates (the actuator holds them at or below its limit) and the rates the
    # controller asked for (its D term makes these spike at the doublet's edges)
    out["peak_actuator_rate_deg_s"] = rates
    out["peak_command_rate_deg_s"] = cmd_rates
    out["rate_saturated_s"] = saturated
    settled = settle and not all(map(math.isnan, settle)) and not result.diverged
    out["settling_time_s"] = float(np.nanmax(settle)) if settled else math.nan      # a diverged run never settles
    out["modes"] = mode_summaries(result, t, after, omega_hint, raw, bands, pencils)
    if basis is not None:
        for name, entry in filtered_modes(result, basis, t, raw).items():
            out["modes"][name]["filtered"] = entry
    out["outcome"] = run_outcome(result, omega_hint, bands)
    ranked = [(m["zeta"], name) for name, m in out["modes"].items() if not math.isnan(m["zeta"])]
    if ranked:
        zeta, name = min(ranked)
        out["zeta"], out["critical_mode"] = zeta, name
        out["frequency_rad_s"] = out["modes"][name]["frequency_rad_s"]
    else:
        out["zeta"], out["critical_mode"], out["frequency_rad_s"] = math.nan, None, math.nan
    return out


def filtered_modes(result, basis, t, raw) -> dict:
    """Each backward whirl mode's damping by the modal filter (:mod:`pyjsb_whirl.ident.modal_filter`),
    keyed by the run's mode coordinate it belongs to (``basis.symmetry``: the linear model's naming,
    so that time domain and linear model name the modes alike).

    The channels are each site's nacelle angles and rates as deviations from the trim, from the
    end of the excitation to the end of the record (``raw``). Not high-passed: the zero-phase
    filter leaves the poles as they are, but its end transient sits where a growing mode is
    largest (measured at 39 m/s open loop: -0.052 with it, -0.0176 without, against the linear
    model's -0.0169); the airframe's slower motion gets poles of its own. Entries: :meth:`~pyjsb_whirl.ident.modal_filter.ModalEstimate.to_dict` and ``name``
    (the linear model's name of the mode). A mode whose record is too short has ``ok`` False.
    """
    if raw.sum() <= 40:
        return {}
    y = np.array([(result.column(c) - result.column(c)[0])[raw] for c in basis.channels])
    found = basis.identify(t[raw], y)
    out = {}
    for name, sym, direction in zip(basis.names, basis.symmetry, basis.direction):
        if direction == "backward" and sym in result.mode_weights:
            out[sym] = {"name": name, **found[name].to_dict()}
    return out


#: a mode whose coordinate moves less than this (rad) after the excitation was not excited
NOT_EXCITED_RAD = 1e-9


def mode_terms(result, name: str, q: str) -> list:
    """The (column, weight) pairs whose sum is mode ``name``'s coordinate ``q`` (:func:`mode_signals`)."""
    k = 0 if q.startswith("theta") else 1
    return [(f"{site}_{q}", w[k]) for site, w in zip(result.sites, result.mode_weights[name])]


def mode_signals(result, name: str, quantities=QUANTITIES) -> dict:
    """One whirl mode's coordinates (theta, psi and their rates, or those of ``quantities``) from the
    sites' logs.

    The weighted sums of :attr:`pyjsb_whirl.jsb.simulation.RunResult.mode_weights` (e.g. (L + R)/2 and
    (L - R)/2 for a co-rotating pair).
    """
    return {q: sum(w * result.column(c) for c, w in mode_terms(result, name, q)) for q in quantities}


class ModePencils:
    """The run's whirl poles by one joint matrix pencil per nacelle angle, and each site's and mode's
    estimate from them.

    The modes' coordinates (:func:`mode_signals`, e.g. (L + R)/2 and (L - R)/2) of the modes that
    moved (``live``) are fitted together from the end of the excitation to the end of the record
    (``raw``), pitch angles in one :func:`~pyjsb_whirl.ident.damping.joint_fit` and yaw angles in
    another: one linear system, so the poles are common, each coordinate with its own amplitudes.
    The pitch fit gives the modal assignment (:meth:`modal_poles`); the pencil estimate of a mode's
    coordinate (:meth:`mode`) and of a site's angle (:meth:`site`: the site as the combination of
    the coordinates, the inverse of the mode weights) is the least damped pole with at least 1 % of
    the band's energy in it (:meth:`~pyjsb_whirl.ident.damping.JointFit.estimate`), as a pencil of
    that signal alone would choose. Two pencils for the run's eight signals and its modes, where
    each signal's own pencil and the modes' cost nine (issue 23: 60 s records). None where a record
    is too short, or the sites are not the modes' combinations (then :func:`identify` runs the
    signal's own pencil).
    """

    ANGLES = ("theta", "psi")

    def __init__(self, result, t, after, raw, omega_hint: float):
        names = list(result.mode_weights)
        self.omega_hint = omega_hint
        self.sigs = {name: mode_signals(result, name, QUANTITIES[:2]) for name in names}       # the angles
        self.moved = {}
        for name in names:
            y = self.sigs[name]["theta_rad"]
            self.moved[name] = bool(len(y) and after.sum() > 0 and float(np.ptp(y[after])) > NOT_EXCITED_RAD)
        self.live = [n for n in names if self.moved[n]]
        self.fits = {}
        if self.live and raw.sum() > 40:
            for ang in self.ANGLES:
                self.fits[ang] = damping.joint_fit(t[raw], [self.sigs[n][f"{ang}_rad"][raw] for n in self.live],
                                                   omega_hint=omega_hint)
        self._sites = {}
        live = [names.index(n) for n in self.live]
        for k, ang in enumerate(self.ANGLES):
            w = np.array([[wt[k] for wt in result.mode_weights[n]] for n in names], float)     # modes x sites
            if w.size and w.shape[0] == w.shape[1] and np.linalg.cond(w) < 1e8:
                inv = np.linalg.inv(w)                                                        # sites x modes
                self._sites.update({(site, ang): inv[i, live] for i, site in enumerate(result.sites)})

    def _estimate(self, ang: str, weights):
        fit = self.fits.get(ang)
        return None if fit is None else fit.estimate(weights, self.omega_hint)

    def site(self, site: str, ang: str):
        """The pencil estimate of ``site``'s angle ``ang`` (None: not from the joint fit)."""
        weights = self._sites.get((site, ang))
        return None if weights is None else self._estimate(ang, weights)

    def mode(self, name: str, ang: str):
        """The pencil estimate of mode ``name``'s coordinate of angle ``ang`` (None: the mode did not move)."""
        if name not in self.live:
            return None
        return self._estimate(ang, np.eye(len(self.live))[self.live.index(name)])

    def modal_poles(self) -> dict:
        """Each live mode's pole: the one that lives most in its pitch coordinate
        (:func:`~pyjsb_whirl.ident.damping.assign_poles` of the pitch fit's candidates with at least
        1e-6 of the band's energy)."""
        fit = self.fits.get("theta")
        if fit is None:
            return {}
        cands = damping.modal_candidates(fit, self.omega_hint, min_energy=1e-6)
        return dict(zip(self.live, damping.assign_poles(cands, len(self.live))))


def mode_summaries(result, t, after, omega_hint: float, raw=None, bands: Bands | None = None,
                   pencils: ModePencils | None = None) -> dict:
    """Damping, frequency and peaks of every whirl mode of the run (:func:`mode_signals`).

    The modes' coordinates (e.g. (L + R)/2 and (L - R)/2) are analysed
    together by the multi-channel matrix pencil (:class:`ModePencils`,
    :func:`pyjsb_whirl.ident.damping.joint_fit`): the whirl poles are
    common to both, and each mode takes the pole that lives most in its
    coordinate (:func:`~pyjsb_whirl.ident.damping.assign_poles`). (With
    co-rotating rotors and the hub flow the aircraft is not mirror
    symmetric and a mode shows in both coordinates; the least damped pole
    of one coordinate may be the other mode's.) ``zeta`` is that pole's;
    the peak fit (the paper's method) and the pencil's least damped pole of each
    coordinate are reported beside it. The pencil works on the raw
    coordinates, so it takes the record to its end (``raw``; the filtered
    estimates stop ``BAND_EDGE_S`` short of it). ``excited`` is False when the mode's
    coordinate did not move (then no damping is reported); ``dominant``
    marks the mode with the largest amplitude at the end of the record (the
    one that diverged, if the run did). ``bands``, ``pencils``: the run's whirl bands and
    :class:`ModePencils`, shared with the caller.
    """
    bands = Bands(result, t, omega_hint) if bands is None else bands
    raw = after if raw is None else raw
    pencils = ModePencils(result, t, after, raw, omega_hint) if pencils is None else pencils
    out = {}
    ends = {}
    names = list(result.mode_weights)
    sigs, moved = pencils.sigs, pencils.moved
    poles = pencils.modal_poles()
    long_enough = after.sum() > 40
    t_id = t[after]
    fitted = [(name, ang) for name in names for ang in ("theta", "psi") if moved[name] and long_enough]
    rates = [bands.combination(mode_terms(result, name, f"{ang}_dot_rad_s"))[after] for name, ang in fitted]
    peaks = dict(zip(fitted, damping.peak_fits(t_id, rates, omega_hint=omega_hint)))
    for name in names:
        sig = sigs[name]
        entry = {}
        for ang in ("theta", "psi"):
            y = sig[f"{ang}_rad"]
            dev = y - y[0] if len(y) else y
            entry[f"peak_{ang}_deg"] = float(np.degrees(np.max(np.abs(dev)))) if len(y) else math.nan
        entry["excited"] = moved[name]
        nan4 = {"zeta_peak": math.nan, "zeta_pencil": math.nan, "omega_peak_rad_s": math.nan,
                "omega_pencil_rad_s": math.nan}
        for ang in ("theta", "psi"):
            if (name, ang) in peaks:
                ident = identify(t_id, sig[f"{ang}_rad"][after], omega_hint, pencil=pencils.mode(name, ang),
                                 peak=peaks[name, ang])
            else:
                ident = nan4
            pre = "" if ang == "theta" else "psi_"
            entry.update({f"{pre}{k}": v for k, v in ident.items()})
        pole = poles.get(name)
        if pole is not None:
            entry["zeta_modal"] = -pole.real / abs(pole)
            entry["omega_modal_rad_s"] = pole.imag
        else:
            entry["zeta_modal"] = entry["omega_modal_rad_s"] = math.nan
        cands = [entry["zeta_modal"], entry["zeta_pencil"], entry["zeta_peak"]]
        entry["zeta"] = next((v for v in cands if not math.isnan(v)), math.nan) if moved[name] else math.nan
        freqs = [entry["omega_modal_rad_s"], entry["omega_pencil_rad_s"], entry["omega_peak_rad_s"]]
        entry["frequency_rad_s"] = next((v for v in freqs if not math.isnan(v)), math.nan)
        tail = t >= t[-1] - BAND_EDGE_S if len(t) else t > 0
        ends[name] = (float(np.max(np.abs(bands.combination(mode_terms(result, name, "theta_rad"))[tail])))
                      if tail.sum() > 3 else 0.0)
        out[name] = entry
    dominant = max(ends, key=ends.get) if ends else None
    for name in out:
        out[name]["dominant"] = name == dominant
    return out

"""Report figures (PNG, Agg, 150 dpi): the paper's time responses (Figs 5-10) and Figure 11.

Figures are built on :class:`matplotlib.figure.Figure` with an Agg canvas, not
through pyplot, so no GUI backend and no global figure state are involved;
each function saves the PNG and returns the Figure.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.transforms import blended_transform_factory

from ..core import outputs
from ..core.errors import UserError
from ..ident.analysis import actuator_rate_deg_s

DPI = 150
LOOP_STYLE = {"off": ("open loop", "tab:red"), "on": ("closed loop", "tab:blue")}


def _new_figure(width_in: float = 11.0, height_in: float = 7.5) -> Figure:
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path) -> None:
    """Write the PNG atomically, never over another kind of file (:mod:`pyjsb_whirl.core.outputs`)."""
    with outputs.atomic_output(path, outputs.PNG, binary=True) as fh:
        fig.savefig(fh, dpi=DPI, format="png")


def time_response_figure(results: Mapping[str, object], path, title: str | None = None,
                         side: str | None = None) -> Figure:
    """The paper's time response (Figs 5-10), one column per run, each on its own scale.

    Rows: nacelle pitch theta and yaw psi (deg, deviation from the trimmed
    value; every nacelle site, dashed for the second, so that the sites show
    where they differ); the surface deflections (aileron, rudder, elevator,
    deg, deviation from trim); their actuator rates (deg/s, backward
    differences of the logged positions), with the rate limit drawn where it
    is within reach of the data and stated in the title otherwise. The
    excitation window (doublet, antisymmetric offset) is shaded in every
    panel. A diverged run says so in its column title. Each run has its own
    axes: a diverging open loop does not set the scale of a 0.2 deg
    closed-loop response.

    Parameters
    ----------
    results : mapping of label -> :class:`pyjsb_whirl.jsb.simulation.RunResult`
        E.g. ``{"open loop": r_off, "closed loop": r_on}``.
    path : path
        PNG file to write.
    title : str, optional
    side : str, optional
        Draw only this nacelle site (default: every site).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not results:
        raise UserError("no runs to plot")
    first = next(iter(results.values()))
    sites = list(first.sites) if side is None else [side]
    for s_ in sites:
        if s_ not in first.sites:
            raise UserError(f"side must be one of {', '.join(first.sites)}, got {s_!r}")
    n = len(results)
    fig = _new_figure(5.5 * n + 1.0, 10.0)
    axes = np.array(fig.subplots(4, n, sharex="col", squeeze=False))
    for c, (label, res) in enumerate(results.items()):
        ax_th, ax_ps, ax_def, ax_rate = axes[:, c]
        t = res.column("time_s")
        opt = res.options
        t0, t1 = opt.doublet_start_s, opt.doublet_start_s + 2 * opt.doublet_step_s
        for k, s_ in enumerate(sites):
            ls = "-" if k == 0 else "--"
            for ax, ang in ((ax_th, "theta"), (ax_ps, "psi")):
                y = np.degrees(res.column(f"{s_}_{ang}_rad"))
                ax.plot(t, y - y[0] if len(y) else y, ls=ls, lw=1.0, label=f"{s_} nacelle")
        limit = res.rate_limit_deg_s
        peak_rate = 0.0
        for surf, color in (("aileron", "tab:blue"), ("rudder", "tab:orange"), ("elevator", "tab:green")):
            pos = res.column(f"{surf}_pos_deg")
            ax_def.plot(t, pos - pos[0] if len(pos) else pos, color=color, lw=1.0, label=surf)
            if surf != "elevator":
                rate = actuator_rate_deg_s(t, pos)
                peak_rate = max(peak_rate, float(np.max(np.abs(rate))) if len(rate) else 0.0)
                ax_rate.plot(t, rate, color=color, lw=1.0, label=surf)
        if peak_rate >= 0.5 * limit:
            for lim in (limit, -limit):
                ax_rate.axhline(lim, color="black", ls="--", lw=0.9,
                                label=f"rate limit \u00b1{limit:g} deg/s" if lim > 0 else None)
            ax_rate.set_title("actuator rate")
        else:
            ax_rate.set_title(f"actuator rate (limit \u00b1{limit:g} deg/s, off scale)")
        state = f"{label} (diverged: {res.reason})" if res.diverged else label
        ax_th.set_title(f"{state}\nnacelle pitch \u03b8", fontsize=9)
        ax_ps.set_title("nacelle yaw \u03c8")
        ax_def.set_title("surface deflection from trim")
        for ax in axes[:, c]:
            ax.axvspan(t0, t1, color="0.85", lw=0, label="excitation")
            ax.grid(True, alpha=0.4)
            handles, labels = ax.get_legend_handles_labels()
            uniq = dict(zip(labels, handles))
            ax.legend(uniq.values(), uniq.keys(), fontsize=7, loc="best")
        ax_rate.set_xlabel("time, s")
        if c == 0:
            ax_th.set_ylabel("\u03b8 - \u03b8 trim, deg")
            ax_ps.set_ylabel("\u03c8 - \u03c8 trim, deg")
            ax_def.set_ylabel("deflection, deg")
            ax_rate.set_ylabel("rate, deg/s")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)
    return fig


def figure11(df, path, open_loop_critical: float | None = None,
             closed_loop_critical: float | None = None) -> Figure:
    """The paper's Figure 11 from a sweep DataFrame (:func:`pyjsb_whirl.study.sweep.sweep`).

    Upper row: peak nacelle pitch and yaw deviation, deg (log scale), against
    airspeed; lower row: the damping ratio of each whirl mode (left
    symmetric, right antisymmetric: the paper's figure has one, this aircraft
    two), by the matrix pencil of both modes' coordinates together (line)
    and the oscillation peaks of the mode's pitch coordinate (the paper's
    method, dots), with the zero-damping line. Open loop red, closed loop blue; diverged cases are crosses (in the
    damping panels, along the bottom: a diverged run has no damping estimate);
    rows with an error or lost status are left out. Dashed vertical lines
    mark the critical speeds when given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    missing = {"speed_mps", "control", "status", "peak_theta_deg", "peak_psi_deg", "zeta_symmetric_peak",
               "zeta_symmetric_pencil", "zeta_antisymmetric_peak", "zeta_antisymmetric_pencil"} - set(df.columns)
    if missing:
        raise UserError(f"not a sweep table: missing column {sorted(missing)[0]}")
    rows = df[df["status"].isin(("ok", "diverged"))].sort_values("speed_mps")
    if rows.empty:
        raise UserError("no finished sweep cases to plot")
    fig = _new_figure()
    (ax_pt, ax_pp), (ax_zt, ax_zp) = fig.subplots(2, 2, sharex=True)
    for control, (label, color) in LOOP_STYLE.items():
        sel = rows[rows["control"] == control]
        if sel.empty:
            continue
        div = sel["status"] == "diverged"
        v = sel["speed_mps"].to_numpy(float)
        for ax, col in ((ax_pt, "peak_theta_deg"), (ax_pp, "peak_psi_deg")):
            ax.plot(v[~div.to_numpy()], sel.loc[~div, col], "o-", color=color, ms=3, lw=1.2, label=label)
            if div.any():
                ax.plot(v[div.to_numpy()], sel.loc[div, col], "x", color=color, ms=7, mew=1.5,
                        label=f"{label}, diverged")
        for ax, prefix in ((ax_zt, "zeta_symmetric"), (ax_zp, "zeta_antisymmetric")):
            pk = sel[f"{prefix}_peak"].to_numpy(float)
            pc = (sel[prefix] if prefix in sel else sel[f"{prefix}_pencil"]).to_numpy(float)
            ok_pk, ok_pc = ~np.isnan(pk), ~np.isnan(pc)
            failed = int(np.sum(~ok_pk & ~ok_pc & ~div.to_numpy()))
            note = f", {failed} not identified" if failed else ""
            ax.plot(v[ok_pc], pc[ok_pc], "-", color=color, lw=1.4, label=f"{label} (matrix pencil{note})")
            ax.plot(v[ok_pk], pk[ok_pk], "o", color=color, ms=3, label=f"{label} (peaks)")
            if div.any():
                trans = blended_transform_factory(ax.transData, ax.transAxes)
                ax.plot(v[div.to_numpy()], np.full(int(div.sum()), 0.04), "x", color=color, ms=7, mew=1.5,
                        transform=trans, label=f"{label}, diverged")
                ax.axvspan(float(v[div.to_numpy()].min()) - 0.5, float(v[div.to_numpy()].max()) + 0.5,
                           color=color, alpha=0.07, lw=0)
    for ax in (ax_pt, ax_pp):
        if all(line.get_ydata().size == 0 or np.all(np.asarray(line.get_ydata(), float) > 0) for line in ax.lines):
            ax.set_yscale("log")
    for crit, (label, color) in ((open_loop_critical, LOOP_STYLE["off"]), (closed_loop_critical, LOOP_STYLE["on"])):
        if crit is not None and math.isfinite(crit):
            for ax in (ax_pt, ax_pp, ax_zt, ax_zp):
                ax.axvline(crit, color=color, ls="--", lw=0.9,
                           label=f"{label} critical {crit:.1f} m/s")
    for ax in (ax_zt, ax_zp):
        ax.axhline(0.0, color="black", lw=0.9, label="zero damping")
    ax_pt.set_title("peak nacelle pitch \u03b8")
    ax_pp.set_title("peak nacelle yaw \u03c8")
    ax_zt.set_title("damping ratio, symmetric whirl mode")
    ax_zp.set_title("damping ratio, antisymmetric whirl mode")
    ax_pt.set_ylabel("peak |\u03b8 - \u03b8 trim|, deg")
    ax_pp.set_ylabel("peak |\u03c8 - \u03c8 trim|, deg")
    ax_zt.set_ylabel("damping ratio \u03b6, -")
    ax_zp.set_ylabel("damping ratio \u03b6, -")
    for ax in (ax_pt, ax_pp, ax_zt, ax_zp):
        ax.grid(True, which="both", alpha=0.4)
        handles, labels = ax.get_legend_handles_labels()
        uniq = dict(zip(labels, handles))
        ax.legend(uniq.values(), uniq.keys(), fontsize=7, loc="best")
    for ax in (ax_zt, ax_zp):
        ax.set_xlabel("airspeed, m/s")
    fig.suptitle("Whirl flutter: peak response and damping against airspeed")
    fig.tight_layout()
    _save(fig, path)
    return fig



MODE_COLORS = {"whirl backward symmetric": "tab:blue", "whirl backward antisymmetric": "tab:red",
               "whirl forward symmetric": "tab:cyan", "whirl forward antisymmetric": "tab:pink"}


def vg_vf_figure(doc: dict, path, title: str | None = None, whirl_only: bool = False) -> Figure:
    """V-g and V-f diagrams of the linear model (:func:`pyjsb_whirl.study.linear.analyse`).

    Upper: damping ratio zeta of every tracked mode against airspeed (the
    structural-damping g of a V-g diagram is about 2 zeta); lower: its
    frequency. Modes are followed by eigenvector continuity, so a line is
    one mode; whirl modes solid and coloured, oscillatory airframe and
    controller modes thin grey (real roots have no frequency to draw). Each
    whirl mode's critical speed is marked.
    """
    speeds = [s["speed_mps"] for s in doc["speeds"]]
    fig = _new_figure(9.0, 8.0)
    ax_g, ax_f = fig.subplots(2, 1, sharex=True)
    tables, tracks = doc["_tables"], doc["_tracks"]
    for m, track in zip(doc["modes"], tracks):
        whirl = m["name"].startswith("whirl")
        if whirl_only and not whirl:
            continue
        v = [speeds[k] for k, j in enumerate(track) if j is not None]
        z = [tables[k][j]["damping_ratio"] for k, j in enumerate(track) if j is not None]
        f = [tables[k][j]["frequency_rad_s"] for k, j in enumerate(track) if j is not None]
        if min(f, default=0.0) < 1e-3:
            continue                 # real roots (roll, spiral, neutral states): no place on a V-g diagram
        if whirl:
            c = MODE_COLORS.get(m["name"], "black")
            ax_g.plot(v, z, "-", color=c, lw=1.6, label=m["name"])
            ax_f.plot(v, f, "-", color=c, lw=1.6, label=m["name"])
            if m["critical_speed_mps"] is not None:
                for ax in (ax_g, ax_f):
                    ax.axvline(m["critical_speed_mps"], color=c, ls="--", lw=0.8)
                ax_g.annotate(f"{m['critical_speed_mps']:.2f} m/s", (m["critical_speed_mps"], 0.0), color=c,
                              fontsize=7, rotation=90, va="bottom", ha="right")
        else:
            ax_g.plot(v, z, "-", color="0.6", lw=0.7)
            ax_f.plot(v, f, "-", color="0.6", lw=0.7)
    ax_g.plot([], [], "-", color="0.6", lw=0.7, label="airframe and controller modes (oscillatory)")
    ax_g.axhline(0.0, color="black", lw=0.9)
    ax_g.set_ylim(-0.15, 0.35)
    ax_g.set_ylabel("damping ratio \u03b6 (g \u2248 2\u03b6), -")
    ax_f.set_yscale("log")
    ax_f.set_ylabel("frequency, rad/s")
    ax_f.set_xlabel("airspeed, m/s")
    for ax in (ax_g, ax_f):
        ax.grid(True, which="both", alpha=0.4)
    ax_g.legend(fontsize=7, loc="upper right")
    fig.suptitle(title or f"V-g and V-f, linear model, control {doc.get('control')}")
    fig.tight_layout()
    _save(fig, path)
    return fig


def root_locus_figure(locus: list[dict], path, speed: float) -> Figure:
    """Closed-loop eigenvalues against a common scale on the controller gains (0 = open loop)."""
    fig = _new_figure(9.0, 7.0)
    ax = fig.subplots()
    scales = np.array([p["scale"] for p in locus])
    norm = (scales - scales.min()) / (np.ptp(scales) or 1.0)
    for p, c in zip(locus, norm):
        pts = [(e["real"], e["imag"]) for e in p["eigenvalues"] if 20 < e["imag"] < 150]
        if pts:
            x, y = zip(*pts)
            ax.plot(x, y, "o", ms=3, color=(c, 0.2, 1 - c))
    for p, label in ((locus[0], f"scale {locus[0]['scale']:g}"), (locus[-1], f"scale {locus[-1]['scale']:g}")):
        pts = [(e["real"], e["imag"]) for e in p["eigenvalues"] if 20 < e["imag"] < 150]
        if pts:
            x, y = zip(*pts)
            ax.plot(x, y, "s", ms=6, mfc="none", color="black" if p is locus[0] else "tab:green", label=label)
    ax.axvline(0.0, color="black", lw=0.9)
    ax.set_xlabel("real part, 1/s")
    ax.set_ylabel("imaginary part, rad/s")
    ax.set_title(f"Root locus of the whirl band at {speed:.2f} m/s: every controller gain times the scale "
                 f"(blue {scales.min():g} \u2192 red {scales.max():g})")
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
    return fig


def loop_figure(responses: dict, margins: dict, omega, path, speed: float) -> Figure:
    """Bode plots of each surface's loop (loop at a time) with its gain and phase margins."""
    fig = _new_figure(10.0, 7.5)
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    for (surf, resp), color in zip(responses.items(), ("tab:blue", "tab:orange", "tab:green")):
        m = margins[surf]
        gm = "inf" if m["gain_margin_db"] is None else f"{m['gain_margin_db']:.1f} dB"
        pm = "inf" if m["phase_margin_deg"] is None else f"{m['phase_margin_deg']:.0f} deg"
        label = f"{surf.replace('_rad', '')} loop: GM {gm}, PM {pm}"
        ax_m.semilogx(omega, 20 * np.log10(np.abs(resp)), color=color, label=label)
        ax_p.semilogx(omega, np.degrees(np.unwrap(np.angle(resp))), color=color)
    ax_m.axhline(0.0, color="black", lw=0.8)
    for k in range(-3, 3):
        ax_p.axhline(-180.0 + 360.0 * k, color="black", lw=0.6, ls=":")
    ax_m.set_ylabel("|L(j\u03c9)|, dB")
    ax_p.set_ylabel("phase of L, deg")
    ax_p.set_xlabel("frequency, rad/s")
    ax_m.set_title(f"Loop at a time at {speed:.2f} m/s (broken at the surface, the other loop closed)")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.4)
    ax_m.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
    return fig


def robustness_figure(rows: list[dict], path) -> Figure:
    """The whole aircraft's closed-loop critical speed against sensor lag (linear model), per controller.

    ``rows`` as :func:`pyjsb_whirl.study.robustness.linear_rows` gives them;
    the nominal rows give the curves, the mount-parameter rows (no lag) the
    markers at 0 ms.
    """
    fig = _new_figure(8.0, 5.5)
    ax = fig.subplots()
    nominal = [r for r in rows if r["case"] == "nominal"]
    lag = [r["lag_ms"] for r in nominal]
    for key, label, color in (("per_side_mps", "per-side design", "tab:blue"), ("paper_mps", "paper's PID", "tab:red"),
                              ("open_mps", "open loop", "black")):
        ax.plot(lag, [r[key] for r in nominal], "o-", color=color, label=label)
    for r in rows:
        if r["case"] != "nominal":
            ax.plot([0.0], [r["per_side_mps"]], "v" if "x0.8" in r["case"] else "^", color="tab:blue", alpha=0.6)
            ax.annotate(r["case"], (0.0, r["per_side_mps"]), fontsize=7, xytext=(4, 0), textcoords="offset points")
    ax.set_xlabel("sensor lag, ms (a first-order servo of bandwidth f is the same loop: lag 1/(2 pi f))")
    ax.set_ylabel("critical speed (lowest whirl mode), m/s")
    ax.set_title("Robustness of the whirl suppression (linear model; markers: mount stiffness, damping x0.8, x1.2)")
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
    return fig


def envelope_figure(docs: Mapping[str, dict], path, title: str | None = None) -> Figure:
    """The amplitude-dependent boundary: speed across, disturbance amplitude up, one panel row per envelope.

    ``docs``: label -> :func:`pyjsb_whirl.study.envelope.envelope` document
    (e.g. open loop, the paper's PID, the default controller). The region
    survived is shaded up to the largest amplitude survived at each speed;
    a speed where even the family's smallest amplitude failed is marked at
    the bottom edge with an "x" and labelled; the small-signal (linear)
    boundary is a dashed line. The lower panel gives the amplitude of the
    limit cycles met (deg of nacelle angle) against speed.
    """
    fig = _new_figure(9.0, 7.5)
    ax, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    colors = ["tab:red", "tab:orange", "tab:blue", "tab:green", "tab:purple"]
    unit = ""
    for (label, doc), color in zip(docs.items(), colors):
        unit = doc["unit"]
        rows = doc["speeds"]
        v = np.array([r["speed_mps"] for r in rows])
        top = np.array([r["largest_survived"] if r["largest_survived"] is not None else np.nan for r in rows])
        ax.fill_between(v, 0.0, np.nan_to_num(top), where=~np.isnan(top), color=color, alpha=0.15)
        ax.plot(v, top, "o-", color=color, label=f"{label}: largest survived")    # broken where none was
        capped = [r for r in rows if r["capped"]]
        if capped:
            ax.plot([r["speed_mps"] for r in capped], [r["largest_survived"] for r in capped], "^", color=color,
                    ms=9, label=f"{label}: survived the family's cap")
        none = [r for r in rows if r["largest_survived"] is None]
        if none:
            ax.plot([r["speed_mps"] for r in none], [0.0] * len(none), "x", color=color, ms=9, clip_on=False,
                    label=f"{label}: fails even the smallest amplitude tried")
        ss = doc.get("small_signal_boundary_mps")
        if ss is not None:
            ax.axvline(ss, color=color, ls="--", lw=1.2, label=f"{label}: small-signal boundary {ss:.2f} m/s")
            ax2.axvline(ss, color=color, ls="--", lw=1.2)
        lv = [(r["speed_mps"], c["lco_amplitude_deg"]) for r in rows for c in r["limit_cycles"]]
        if lv:
            ax2.plot(*zip(*lv), "s", color=color, label=f"{label}: limit cycles")
    first = next(iter(docs.values()))
    ax.set_ylabel(f"{first['disturbance']} amplitude ({first['option']}), {unit}")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=7, loc="upper right")
    ax2.set_xlabel("true airspeed, m/s")
    ax2.set_ylabel("limit-cycle amplitude, deg")
    ax2.set_ylim(bottom=0.0)
    ax2.grid(True, alpha=0.4)
    if ax2.get_legend_handles_labels()[0]:
        ax2.legend(fontsize=7)
    else:
        ax2.text(0.5, 0.5, "no limit cycle met", transform=ax2.transAxes, ha="center", va="center", color="0.4")
    import textwrap
    shape = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in first["settings"].items())
    fig.suptitle(title or textwrap.fill(f"Survivable {first['disturbance']} amplitude against speed, bracketed to "
                                        f"{100 * (first['bracket_ratio'] - 1):.0f} % ({shape})", 110), fontsize=9)
    fig.tight_layout()
    _save(fig, path)
    return fig


def limit_cycle_figure(doc: dict, path) -> Figure:
    """Limit-cycle amplitude against speed per (backlash, rate limit) (:func:`pyjsb_whirl.study.envelope.limit_cycles`).

    A speed whose run decays is drawn at the bottom edge (open marker), a
    limit cycle by its amplitude (filled), a run that diverged by a cross at
    the top edge; colour by backlash, line style and marker by rate limit (so
    that curves that coincide both show); log amplitude axis, since backlash
    limit cycles scale with the free play.
    """
    fig = _new_figure(9.0, 5.5)
    ax = fig.subplots()
    floor = 1e-4
    top = 1.0
    backlashes = sorted({c["backlash_deg"] for c in doc["curves"]})
    rates = sorted({c["rate_limit_deg_s"] for c in doc["curves"]}, reverse=True)
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:brown"]
    styles = [("-", "o", 7), ("--", "s", 4), (":", "^", 4), ("-.", "v", 4)]
    for curve in doc["curves"]:
        color = colors[backlashes.index(curve["backlash_deg"]) % len(colors)]
        ls, marker, size = styles[rates.index(curve["rate_limit_deg_s"]) % len(styles)]
        label = f"backlash {curve['backlash_deg']:g} deg, rate limit {curve['rate_limit_deg_s']:g} deg/s"
        rows = curve["speeds"]
        lco = [(r["speed_mps"], r["amplitude_deg"]) for r in rows if r["outcome"] == "limit-cycle"]
        dec = [r["speed_mps"] for r in rows if r["outcome"] == "decays"]
        div = [r["speed_mps"] for r in rows if r["outcome"] == "diverges"]
        ax.plot(*(zip(*lco) if lco else ([], [])), ls=ls, marker=marker, ms=size, color=color, label=label)
        ax.plot(dec, [floor] * len(dec), marker, mfc="none", ms=size + 2, color=color, clip_on=False)
        ax.plot(div, [top] * len(div), "x", color=color, ms=size + 4, clip_on=False)
    ax.set_yscale("log")
    ax.set_ylim(floor, top)
    ax.set_xlabel("true airspeed, m/s")
    ax.set_ylabel("limit-cycle amplitude, deg of nacelle angle (zero-to-peak)")
    ax.text(0.01, 0.02, "open circles at the bottom: the response decays", transform=ax.transAxes, fontsize=7,
            color="0.3")
    ax.text(0.01, 0.95, "crosses at the top: the run diverges", transform=ax.transAxes, fontsize=7, color="0.3")
    ax.set_title(f"Limit cycles of the closed loop ({doc['excitation']} excitation, piloted, watched >= 16 s)",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    _save(fig, path)
    return fig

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
from matplotlib.transforms import blended_transform_factory, offset_copy

from ..core import outputs
from ..core.errors import UserError
from ..ident.analysis import actuator_rate_deg_s

DPI = 150
LOOP_STYLE = {"off": ("open loop", "tab:red"), "on": ("closed loop", "tab:blue")}


def _new_figure(width_in: float = 11.0, height_in: float = 7.5, layout: str | None = None) -> Figure:
    fig = Figure(figsize=(width_in, height_in), layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path) -> None:
    """Write the PNG atomically, never over another kind of file (:mod:`pyjsb_whirl.core.outputs`)."""
    with outputs.atomic_output(path, outputs.PNG, binary=True) as fh:
        fig.savefig(fh, dpi=DPI, format="png")


#: a diverged run whose nacelles moved by this share of the amplitude bound before the excitation
#: began grew from the trim: its title says so
EARLY_GROWTH = 0.01


def _excitation_name(opt) -> str:
    """What starts a run's response at ``doublet_start_s``, in words: "doublet" when the elevator
    doublet is part of it (excitation "all" or "elevator"), else "excitation"."""
    return "doublet" if getattr(opt, "excitation", "all") in ("all", "elevator") else "excitation"


def time_response_figure(results: Mapping[str, object], path, title: str | None = None,
                         side: str | None = None) -> Figure:
    """The paper's time response (Figs 5-10), one column per run, each on its own scale.

    Rows: nacelle pitch theta and yaw psi (deg, deviation from the trimmed
    value; every nacelle site, dashed for the second, so that the sites show
    where they differ); the surface deflections (aileron, rudder, elevator,
    deg, deviation from trim); their actuator rates (deg/s, backward
    differences of the logged positions), with the rate limit drawn where it
    is within reach of the data and stated in the title otherwise. Every
    panel shares one time axis. The excitation window (doublet,
    antisymmetric offset) is shaded in the columns whose run reached it. A
    diverged run says so in its column title, with the time it stopped; a
    run that diverged before the excitation began (it grew from the trim
    alone) is flagged "diverged before the doublet" and gets no shading: it
    is not a response to the excitation; one that had already moved by
    :data:`EARLY_GROWTH` of the amplitude bound before it is flagged
    "growing from the trim before the doublet", with that amplitude. Each run has its own vertical
    scale: a diverging open loop does not set the scale of a 0.2 deg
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
    fig = _new_figure(5.5 * n + 1.0, 10.0, layout="constrained")
    axes = np.array(fig.subplots(4, n, sharex=True, squeeze=False))
    for c, (label, res) in enumerate(results.items()):
        ax_th, ax_ps, ax_def, ax_rate = axes[:, c]
        t = res.column("time_s")
        opt = res.options
        t0, t1 = opt.doublet_start_s, opt.doublet_start_s + 2 * opt.doublet_step_s
        t_stop = float(t[-1]) if len(t) else 0.0
        before = res.diverged and t_stop < t0            # grew from the trim alone: no response to the excitation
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
        what = _excitation_name(opt)
        ahead = t < t0
        early = max((float(np.max(np.abs(np.degrees(res.column(f"{s_}_{ang}_rad")[ahead]
                                                    - res.column(f"{s_}_{ang}_rad")[0]))))
                     for s_ in sites for ang in ("theta", "psi")), default=0.0) if ahead.any() else 0.0
        if before:
            state = (f"{label}: diverged before the {what}\n(stopped at {t_stop:.2f} s, {res.reason}; "
                     f"the {what} was due at {t0:g} s)")
        elif res.diverged and early >= EARLY_GROWTH * opt.amplitude_bound_deg:
            state = (f"{label}: diverged, growing from the trim before the {what}\n(already {early:.2g} deg "
                     f"at {t0:g} s; stopped at {t_stop:.2f} s, {res.reason})")
        elif res.diverged:
            state = f"{label}: diverged\n(stopped at {t_stop:.2f} s, {res.reason})"
        else:
            state = label
        ax_th.set_title(f"{state}\nnacelle pitch \u03b8", fontsize=9, color="tab:red" if before else "black")
        ax_ps.set_title("nacelle yaw \u03c8")
        ax_def.set_title("surface deflection from trim")
        for ax in axes[:, c]:
            if not before:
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
    _save(fig, path)
    return fig


def _runs_of(values) -> list[tuple[float, float]]:
    """Contiguous runs of ``True`` in a boolean sequence, as (first, last) index pairs."""
    out, start = [], None
    for i, on in enumerate(list(values) + [False]):
        if on and start is None:
            start = i
        elif not on and start is not None:
            out.append((start, i - 1))
            start = None
    return out


#: a modal-filter point whose identified shape has a MAC below this with the linear model's is not drawn as the mode
MIN_MAC = 0.5


def _filtered_damping(sel, mode: str):
    """(zeta, lo, hi, mac) arrays of the modal filter's columns for ``mode``, or None when the sweep
    has none (a table of an earlier version, or every case unidentified)."""
    cols = [f"zeta_{mode}_filtered", f"zeta_{mode}_filtered_lo", f"zeta_{mode}_filtered_hi", f"mac_{mode}"]
    if not set(cols) <= set(sel.columns):
        return None
    arrays = [sel[c].to_numpy(float) for c in cols]
    return None if np.all(np.isnan(arrays[0])) else arrays


def figure11(df, path, open_loop_critical: float | None = None,
             closed_loop_critical: float | None = None) -> Figure:
    """The paper's Figure 11 from a sweep DataFrame (:func:`pyjsb_whirl.study.sweep.sweep`).

    Upper row: peak nacelle pitch and yaw deviation, deg (log scale), against
    airspeed; middle row: the damping ratio of each whirl mode (left
    symmetric, right antisymmetric: the paper's figure has one, this aircraft
    two): the damping the modal filter identifies (``zeta_<mode>_filtered``:
    the logged states projected on the linear model's mode shapes,
    :mod:`pyjsb_whirl.ident.modal_filter`; line) with its 95 % confidence
    band, and the oscillation peaks of the mode's pitch coordinate (the
    paper's method, dots), with the zero-damping line. A point whose
    identified shape is not the mode's (MAC below :data:`MIN_MAC`) is a
    hollow circle, not joined to the line. A sweep without the filter's
    columns draws the modal matrix pencil's ``zeta_<mode>`` instead. Open
    loop red, closed loop blue.

    A diverged run's record is cut at the amplitude bound, so its damping
    fit is not drawn: its case is a cross in the "diverged" row under the
    damping panels (one line per loop), not a point on the damping axis, and the speeds where a loop's runs diverged
    are shaded (a legend entry per loop). In the peak panels a diverged
    case is a cross at the peak it reached (the amplitude bound). Rows with
    an error or lost status are left out. Dashed vertical lines mark the
    critical speeds when given. One legend for the figure, below it.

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
    fig = _new_figure(11.0, 9.0, layout="constrained")
    grid = fig.add_gridspec(3, 2, height_ratios=[3.0, 3.0, 0.55])
    ax_pt = fig.add_subplot(grid[0, 0])
    ax_pp = fig.add_subplot(grid[0, 1], sharex=ax_pt)
    ax_zt = fig.add_subplot(grid[1, 0], sharex=ax_pt)
    ax_zp = fig.add_subplot(grid[1, 1], sharex=ax_pt)
    ax_dt = fig.add_subplot(grid[2, 0], sharex=ax_pt)
    ax_dp = fig.add_subplot(grid[2, 1], sharex=ax_pt)
    loops = [c for c in LOOP_STYLE if (rows["control"] == c).any()]
    for control, (label, color) in LOOP_STYLE.items():
        sel = rows[rows["control"] == control]
        if sel.empty:
            continue
        div = (sel["status"] == "diverged").to_numpy()
        v = sel["speed_mps"].to_numpy(float)
        for ax, col in ((ax_pt, "peak_theta_deg"), (ax_pp, "peak_psi_deg")):
            y = sel[col].to_numpy(float)
            ax.plot(v[~div], y[~div], "o-", color=color, ms=3, lw=1.2, label=label)
            if div.any():
                ax.plot(v[div], y[div], "x", color=color, ms=7, mew=1.5, label=f"{label}, diverged")
        row_y = loops.index(control)
        for ax, ax_d, mode in ((ax_zt, ax_dt, "symmetric"), (ax_zp, ax_dp, "antisymmetric")):
            prefix = f"zeta_{mode}"
            pk = sel[f"{prefix}_peak"].to_numpy(float)
            ok_pk = ~np.isnan(pk) & ~div
            filtered = _filtered_damping(sel, mode)
            if filtered is not None:
                # the modal filter's damping and its 95 % band; a point whose identified shape is
                # not the linear model's (MAC below MIN_MAC) is another mode's pole: marked, not joined
                z, lo, hi, mac = filtered
                ok = ~np.isnan(z) & ~div
                shape_ok = ok & ~(mac < MIN_MAC)
                other = ok & (mac < MIN_MAC)
                failed = int(np.sum(~ok_pk & ~ok & ~div))
                note = f", {failed} not identified" if failed else ""
                ax.fill_between(v[shape_ok], lo[shape_ok], hi[shape_ok], color=color, alpha=0.25, lw=0,
                                label=f"{label}: 95 % interval")
                ax.plot(v[shape_ok], z[shape_ok], "-", color=color, lw=1.4, label=f"{label} (modal filter{note})")
                if other.any():
                    ax.plot(v[other], z[other], "o", mfc="none", color=color, ms=5,
                            label=f"{label}: shape not the mode's (MAC < {MIN_MAC})")
            else:
                pc = (sel[prefix] if prefix in sel else sel[f"{prefix}_pencil"]).to_numpy(float)
                ok_pc = ~np.isnan(pc) & ~div
                failed = int(np.sum(~ok_pk & ~ok_pc & ~div))
                note = f", {failed} not identified" if failed else ""
                ax.plot(v[ok_pc], pc[ok_pc], "-", color=color, lw=1.4, label=f"{label} (matrix pencil{note})")
            ax.plot(v[ok_pk], pk[ok_pk], "o", color=color, ms=3, label=f"{label} (peaks, the paper's method)")
            if div.any():
                ax_d.plot(v[div], np.full(int(div.sum()), row_y), "x", color=color, ms=7, mew=1.5,
                          gid="diverged", label=f"{label}, diverged")
                step = float(np.min(np.diff(v))) if len(v) > 1 else 1.0
                for k, (a, b) in enumerate(_runs_of(div)):
                    for axs in (ax, ax_d):
                        axs.axvspan(v[a] - step / 2, v[b] + step / 2, color=color, alpha=0.12, lw=0,
                                    label=f"{label}: speeds where the runs diverged" if k == 0 else None)
    for ax in (ax_pt, ax_pp):
        if all(line.get_ydata().size == 0 or np.all(np.asarray(line.get_ydata(), float) > 0) for line in ax.lines):
            ax.set_yscale("log")
    for crit, (label, color) in ((open_loop_critical, LOOP_STYLE["off"]), (closed_loop_critical, LOOP_STYLE["on"])):
        if crit is not None and math.isfinite(crit):
            for ax in (ax_pt, ax_pp, ax_zt, ax_zp, ax_dt, ax_dp):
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
        ax.tick_params(labelbottom=False)
    for ax in (ax_dt, ax_dp):
        ax.set_ylim(-0.6, len(loops) - 0.4)
        ax.set_yticks(range(len(loops)), [LOOP_STYLE[c][0] for c in loops], fontsize=7)
        ax.set_ylabel("diverged\n(\u03b6 not drawn)", fontsize=7)
        ax.grid(True, axis="x", alpha=0.4)
        ax.set_xlabel("airspeed, m/s")
    handles = {}
    for ax in (ax_pt, ax_zt, ax_dt, ax_pp, ax_zp, ax_dp):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="outside lower center", ncol=3, fontsize=7)
    fig.suptitle("Whirl flutter: peak response and damping against airspeed")
    _save(fig, path)
    return fig


MODE_COLORS = {"whirl backward symmetric": "tab:blue", "whirl backward antisymmetric": "tab:red",
               "whirl forward symmetric": "tab:cyan", "whirl forward antisymmetric": "tab:pink"}
#: the V-f panel's frequency axis: linear in Hz (default) or logarithmic in rad/s
FREQUENCY_AXES = ("hz", "log")
LABEL_BOX = {"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.7", "lw": 0.5, "alpha": 0.95}


def _stacked_offsets(xs, span: float, near: float = 0.08) -> list[int]:
    """A stacking level per label at ``xs`` (data units, axis width ``span``): 0 unless the label
    before it (in x order) is nearer than ``near`` of the axis width, then one level higher."""
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    level = [0] * len(xs)
    for a, b in zip(order, order[1:]):
        if xs[b] - xs[a] < near * span:
            level[b] = level[a] + 1
    return level


def _edge_marks(ax, marks, limits, span_x: float) -> None:
    """Mark data that lie beyond ``limits`` (the y range of ``ax``) at the edge they leave by.

    ``marks``: (x, y, color, text) per off-scale mode, ``y`` its most distant
    value; a triangle on the edge (pointing out) and the value in a white
    box inside the axes, stacked where marks are close in x.
    """
    lo, hi = limits
    for side, sel in (("top", [m for m in marks if m[1] > hi]), ("bottom", [m for m in marks if m[1] < lo])):
        levels = _stacked_offsets([m[0] for m in sel], span_x)
        for (x, _, color, text), lev in zip(sel, levels):
            edge, marker, dy, va = (hi, "^", -10 - 13 * lev, "top") if side == "top" else \
                (lo, "v", 10 + 13 * lev, "bottom")
            ax.plot([x], [edge], marker, color=color, ms=7, clip_on=False, zorder=5, gid="off-scale")
            ax.annotate(text, (x, edge), xytext=(4, dy), textcoords="offset points", fontsize=7, color=color,
                        va=va, ha="left", bbox=LABEL_BOX, zorder=6, gid="off-scale")


def vg_vf_figure(doc, path, title: str | None = None, whirl_only: bool = False,
                 frequency_axis: str = "hz") -> Figure:
    """V-g and V-f diagrams of the linear model (:func:`pyjsb_whirl.linear.analysis.analyse`).

    Upper: damping ratio zeta of every tracked mode against airspeed (the
    structural-damping g of a V-g diagram is about 2 zeta); lower: its
    frequency. Modes are followed by eigenvector continuity, so a line is
    one mode; whirl modes solid and coloured, oscillatory airframe and
    controller modes thin grey (real roots have no frequency to draw).

    The damping axis is chosen from the data so that every whirl mode is
    on scale over the whole range; an airframe mode that leaves it is
    marked at the edge, with its farthest value. Each whirl mode's critical
    speed is marked by a dot on the zero line, a dashed line and a label
    beside the line (offset from it, in a white box, stacked where
    crossings are close), so no label is struck through by its own line.
    Symmetric whirl modes are drawn wide and antisymmetric ones narrow on
    top, so that modes which coincide (the open loop's pair) both show.

    Parameters
    ----------
    doc : pyjsb_whirl.linear.analysis.LinearAnalysis
        An :func:`~pyjsb_whirl.linear.analysis.analyse` result (its modes, tables and tracks).
    path : path
        PNG file to write.
    title : str, optional
    whirl_only : bool
        Draw the whirl modes alone.
    frequency_axis : {"hz", "log"}
        "hz" (default): a linear axis in Hz (rad/s on the right-hand
        axis), from 0 to just above the backward whirl modes, where the
        open- and closed-loop story lies (about 40-110 rad/s); the forward
        whirl modes, about ten times higher, are marked at the top edge with
        their frequency range. "log": a logarithmic axis in rad/s with every
        mode on it (it squeezes the whirl band into a fraction of a decade).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if frequency_axis not in FREQUENCY_AXES:
        raise UserError(f"frequency_axis must be one of {', '.join(FREQUENCY_AXES)}, got {frequency_axis!r}")
    hz = frequency_axis == "hz"
    fscale = 1.0 / (2.0 * math.pi) if hz else 1.0
    speeds = doc.grid_speeds
    tables, tracks = doc.tables, doc.tracks
    series = []
    for m, track in zip(doc.modes, tracks):
        whirl = m["name"].startswith("whirl")
        if whirl_only and not whirl:
            continue
        v = np.array([speeds[k] for k, j in enumerate(track) if j is not None])
        z = np.array([tables[k][j]["damping_ratio"] for k, j in enumerate(track) if j is not None])
        f = np.array([tables[k][j]["frequency_rad_s"] for k, j in enumerate(track) if j is not None])
        if not len(f) or f.min() < 1e-3:
            continue                 # real roots (roll, spiral, neutral states): no place on a V-g diagram
        series.append({"mode": m, "whirl": whirl, "v": v, "z": z, "f": f * fscale,
                       "color": MODE_COLORS.get(m["name"], "black") if whirl else "0.6"})
    whirls = [s for s in series if s["whirl"]] or series
    span_x = (max(speeds) - min(speeds)) or 1.0

    # damping: every whirl mode on scale, with room for the edge marks and the crossing labels
    zs = np.concatenate([s["z"] for s in whirls] + [np.zeros(1)])
    pad = 0.12 * max(float(np.ptp(zs)), 0.1)
    zlim = (max(float(zs.min()) - pad, -1.05), min(float(zs.max()) + pad, 1.05))
    # frequency: in Hz, from 0 to above the backward whirl modes (and everything below them)
    band = [s for s in whirls if "backward" in s["mode"]["name"]] or whirls
    flim = (0.0, 1.3 * max(float(s["f"].max()) for s in band)) if hz else None

    fig = _new_figure(9.5, 9.0, layout="constrained")
    ax_g, ax_f = fig.subplots(2, 1, sharex=True)
    z_marks, f_marks = [], []
    for s in series:
        m, v, z, f = s["mode"], s["v"], s["z"], s["f"]
        # symmetric whirl modes wide, antisymmetric ones narrow on top: where they coincide both show
        anti = "antisymmetric" in m["name"]
        lw, zo, label = ((1.3 if anti else 2.6), (3 if anti else 2), m["name"]) if s["whirl"] else (0.7, 1, None)
        ax_g.plot(v, z, "-", color=s["color"], lw=lw, zorder=zo, label=label)
        ax_f.plot(v, f, "-", color=s["color"], lw=lw, zorder=zo)
        for far, beyond in ((int(np.argmax(z)), z.max() > zlim[1]), (int(np.argmin(z)), z.min() < zlim[0])):
            if beyond:
                z_marks.append((v[far], z[far], s["color"], f"\u03b6 {z[far]:.2f}"))
        if flim is not None and f.max() > flim[1]:
            unit = "Hz" if hz else "rad/s"
            rng = f"{f.min():.1f}" if f.max() - f.min() < 0.05 else f"{f.min():.1f}-{f.max():.1f}"
            name = m["name"] if s["whirl"] else "airframe mode"
            f_marks.append((v[len(v) // 2], f.max(), s["color"], f"{name}: {rng} {unit}"))
    ax_g.plot([], [], "-", color="0.6", lw=0.7, label="airframe and controller modes (oscillatory)")
    ax_g.axhline(0.0, color="black", lw=0.9)
    ax_g.set_ylim(*zlim)
    _edge_marks(ax_g, z_marks, zlim, span_x)

    crossings = sorted((s["mode"]["critical_speed_mps"], s) for s in series
                       if s["whirl"] and s["mode"]["critical_speed_mps"] is not None)
    levels = _stacked_offsets([vc for vc, _ in crossings], span_x)
    x0 = min(speeds)
    for (vc, s), lev in zip(crossings, levels):
        for ax in (ax_g, ax_f):
            ax.axvline(vc, color=s["color"], ls="--", lw=0.8)
        ax_g.plot([vc], [0.0], "o", color=s["color"], ms=4, zorder=4)
        # the label starts beside the outermost line of its cluster of close crossings (right of it,
        # or left of it in the right third of the axes), so no line of the cluster runs through it
        cluster = [c for c, _ in crossings if abs(c - vc) < 0.08 * span_x]
        left = (vc - x0) > 0.7 * span_x
        x_lab, dx, ha = (min(cluster), -6, "right") if left else (max(cluster), 6, "left")
        sym = s["mode"].get("symmetry") or s["mode"]["name"]
        ax_g.annotate(f"{sym} {vc:.2f} m/s", (vc, 0.0), xytext=(x_lab, 0.0), fontsize=7, color=s["color"],
                      textcoords=offset_copy(ax_g.transData, fig=fig, x=dx, y=8 + 14 * lev, units="points"),
                      ha=ha, va="bottom", bbox=LABEL_BOX, zorder=6, gid="crossing",
                      arrowprops={"arrowstyle": "-", "color": s["color"], "lw": 0.6, "shrinkA": 0, "shrinkB": 2})
    ax_g.set_ylabel("damping ratio \u03b6 (g \u2248 2\u03b6), -")
    if hz:
        ax_f.set_ylim(*flim)
        ax_f.set_ylabel("frequency, Hz")
        sec = ax_f.secondary_yaxis("right", functions=(lambda x: x * 2 * math.pi, lambda x: x / (2 * math.pi)))
        sec.set_ylabel("frequency, rad/s")
        _edge_marks(ax_f, f_marks, flim, span_x)
    else:
        ax_f.set_yscale("log")
        ax_f.set_ylabel("frequency, rad/s")
    ax_f.set_xlabel("airspeed, m/s")
    for ax in (ax_g, ax_f):
        ax.grid(True, which="both", alpha=0.4)
    fig.legend(*ax_g.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle(title or f"V-g and V-f, linear model, control {doc.control}")
    _save(fig, path)
    return fig


def _branches(points_per_scale) -> list[dict]:
    """Join each scale's eigenvalues into branches: a point continues the branch of the same mode name
    whose last point is nearest (an assignment problem per step); a point that continues none starts
    a branch. ``points_per_scale``: per scale, its (mode name, eigenvalue) pairs. Returns a list of
    {"name", "scale_index", "values"} with the name most of the branch's points have."""
    from scipy.optimize import linear_sum_assignment
    live, done = [], []
    for k, pts in enumerate(points_per_scale):
        cost = np.full((len(live), len(pts)), 1e6)
        for a, b in enumerate(live):
            for c, (name, lam) in enumerate(pts):
                near = abs(lam - b["values"][-1]) / (abs(b["values"][-1]) + 1.0)
                cost[a, c] = near + (0.0 if name == b["names"][-1] else 1.0)
        rows, cols = linear_sum_assignment(cost) if cost.size else ((), ())
        taken, nxt = set(), []
        for a, c in zip(rows, cols):
            if cost[a, c] < 1.3:              # another mode's point, far off: not this branch
                live[a]["names"].append(pts[c][0])
                live[a]["values"].append(pts[c][1])
                live[a]["scale_index"].append(k)
                taken.add(c)
                nxt.append(live[a])
        done += [b for b in live if b not in nxt]
        for c, (name, lam) in enumerate(pts):
            if c not in taken:
                nxt.append({"names": [name], "values": [lam], "scale_index": [k]})
        live = nxt
    out = []
    for b in done + live:
        names = b.pop("names")
        out.append({**b, "name": max(set(names), key=names.count), "values": np.array(b["values"])})
    return out


#: constant-damping rays of the root locus
ZETA_RAYS = (0.05, 0.1, 0.2, 0.3, 0.5, 0.7)


def root_locus_figure(locus: list[dict], path, speed: float, nominal_scale: float = 1.0) -> Figure:
    """Closed-loop eigenvalues against a common scale on the controller gains (0 = open loop).

    The window is the whirl band: the backward whirl modes at every scale
    (however far the gains take them), with every other mode that falls
    in it. Points are coloured by the scale (colour bar); each branch is
    joined by a line and labelled by its mode; the open-loop poles (scale
    0) are crosses and the nominal gains (``nominal_scale``, 1: the
    controller as designed) filled diamonds; dashed rays from the origin are
    lines of constant damping ratio, labelled at the window's edge.

    Parameters
    ----------
    locus : list of dict
        :func:`pyjsb_whirl.linear.analysis.root_locus`: per scale, its ``scale``
        and ``eigenvalues`` (``mode``, ``real`` 1/s, ``imag`` rad/s).
    path : path
        PNG file to write.
    speed : float
        Airspeed of the locus, m/s (for the title).
    nominal_scale : float
        The scale of the gains as designed (default 1).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import Normalize
    scales = np.array([p["scale"] for p in locus], float)
    norm = Normalize(float(scales.min()), float(scales.max()) if np.ptp(scales) else float(scales.min()) + 1.0)
    cmap = "viridis"
    whirl = [complex(e["real"], e["imag"]) for p in locus for e in p["eigenvalues"]
             if e["mode"].startswith("whirl backward") and e["imag"] > 0]
    if whirl:
        im = np.imag(whirl)
        band = (0.35 * float(im.min()), 1.08 * float(im.max()))
    else:
        band = (20.0, 150.0)                   # no whirl mode named: the band of this aircraft's whirl modes
    per_scale = [[(e["mode"], complex(e["real"], e["imag"])) for e in p["eigenvalues"]
                  if band[0] <= e["imag"] <= band[1]] for p in locus]
    fig = _new_figure(9.5, 7.0, layout="constrained")
    ax = fig.subplots()
    named = set()
    greys = iter(("0.35", "0.55", "0.7", "0.45", "0.6"))
    for b in sorted(_branches(per_scale), key=lambda b: b["name"]):
        color = MODE_COLORS.get(b["name"]) or next(greys, "0.6")
        label = None if b["name"] in named else b["name"]
        named.add(b["name"])
        ax.plot(b["values"].real, b["values"].imag, "-", color=color, lw=1.4 if label else 1.0, label=label,
                zorder=2, gid="branch")
    pts = [(lam, s) for p, s, row in zip(locus, scales, per_scale) for _, lam in row]
    if pts:
        lam = np.array([q for q, _ in pts])
        sc = ax.scatter(lam.real, lam.imag, c=[s for _, s in pts], cmap=cmap, norm=norm, s=14, zorder=3,
                        edgecolors="none")
    else:
        from matplotlib.cm import ScalarMappable
        sc = ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sc, ax=ax, label="scale on every controller gain (0: open loop)")
    for target, style, text in ((0.0, dict(marker="x", ms=10, mew=2.0, color="black", ls="none"),
                                 "open-loop poles (scale 0)"),
                                (nominal_scale, dict(marker="D", ms=8, mfc="gold", mec="black", ls="none"),
                                 f"nominal gains (scale {nominal_scale:g})")):
        k = int(np.argmin(np.abs(scales - target)))
        if abs(scales[k] - target) < 1e-6 and per_scale[k]:
            lam = np.array([q for _, q in per_scale[k]])
            ax.plot(lam.real, lam.imag, zorder=4, label=text, **style)
    ax.axvline(0.0, color="black", lw=0.9)
    x_lo = min([float(np.real(q)) for q, _ in pts] or [-1.0])
    x_hi = max([float(np.real(q)) for q, _ in pts] or [0.0] + [0.0])
    pad = 0.06 * ((x_hi - x_lo) or 1.0)
    ax.set_xlim(x_lo - pad, max(x_hi, 0.0) + pad)
    ax.set_ylim(*band)
    (x0, _), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    for z in ZETA_RAYS:
        slope = -math.sqrt(1.0 - z * z) / z            # imag / real along the ray
        ax.axline((0.0, 0.0), slope=slope, color="0.5", ls=":", lw=0.8, zorder=1, gid="zeta-ray")
        x, y = y1 / slope, y1                          # where the ray leaves the window: top edge ...
        if x < x0:
            x, y = x0, slope * x0                      # ... or the left edge
        if y0 <= y <= y1:
            ax.annotate(f"\u03b6 = {z:g}", (x, y), fontsize=7, color="0.35", ha="left", va="top",
                        xytext=(2, -2), textcoords="offset points", bbox=LABEL_BOX, zorder=5, gid="zeta-ray")
    ax.set_xlabel("real part, 1/s")
    ax.set_ylabel("imaginary part, rad/s")
    ax.set_title(f"Root locus of the whirl band at {speed:.2f} m/s: every controller gain times a common scale "
                 f"({scales.min():g} to {scales.max():g})", fontsize=10)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=8, loc="best")
    _save(fig, path)
    return fig


def _wrapped_phase_deg(resp) -> np.ndarray:
    """Phase of ``resp`` in deg, wrapped into (-360, 0] so that -180 lies mid-axis, with NaN where it
    wraps (so that no line runs across the axis)."""
    ph = -np.mod(-np.degrees(np.angle(resp)), 360.0)
    out = ph.astype(float).copy()
    jumps = np.nonzero(np.abs(np.diff(ph)) > 180.0)[0]
    return np.insert(out, jumps + 1, np.nan)


def _with_breaks(x, resp) -> np.ndarray:
    """``x`` with NaN where :func:`_wrapped_phase_deg` of ``resp`` breaks its line."""
    ph = -np.mod(-np.degrees(np.angle(resp)), 360.0)
    jumps = np.nonzero(np.abs(np.diff(ph)) > 180.0)[0]
    return np.insert(np.asarray(x, float), jumps + 1, np.nan)


def _at(omega, resp, w) -> complex:
    """L(j w) between the grid's frequencies (magnitude and unwrapped phase interpolated in log w)."""
    lw = np.log(np.asarray(omega, float))
    mag = np.interp(math.log(w), lw, np.log(np.abs(resp)))
    ph = np.interp(math.log(w), lw, np.unwrap(np.angle(resp)))
    return complex(np.exp(mag) * np.exp(1j * ph))


#: the Nyquist panel's view: the unit circle and -1 with room around them, |L| up to this
NYQUIST_VIEW = 2.5


def loop_figure(responses: dict, margins: dict, omega, path, speed: float) -> Figure:
    """Bode and Nyquist plots of each surface's loop (loop at a time) with its gain and phase margins.

    Left: |L(j w)| in dB and its phase in deg against frequency, the phase
    wrapped into (-360, 0] so that the -180 deg line lies mid-axis (the
    unwrapped phase of these loops runs to -900 deg through the
    actuators' and sensors' lags); the gain margin is drawn on the
    magnitude curve at the phase crossover (a bar from |L| to 0 dB), the
    phase margin on the phase curve at the gain crossover (a bar to
    -180 deg). Right: the Nyquist plot (L for w > 0 solid, its mirror for
    w < 0 dashed), zoomed on the unit circle and -1 (the whirl resonance
    takes |L| far out: the title says how far); the margins' points are
    marked on it.

    The phase margin is reported as |PM|, the angle between L and -1 on
    the unit circle at the gain crossover: python-control's
    ``stability_margins`` gives it a sign by the side of -1 the curve
    passes (e.g. -72 deg for a loop whose curve passes 72 deg above -1,
    a stable loop here); the figure says so when it flips one.

    Parameters
    ----------
    responses : dict
        Surface input name -> L(j w) on ``omega``
        (:func:`pyjsb_whirl.linear.margins.loop_gain`).
    margins : dict
        Surface input name -> :func:`pyjsb_whirl.linear.margins.margins` entry
        (gain_margin_db, phase_margin_deg, phase_crossover_rad_s, gain_crossover_rad_s).
    omega : array
        Frequencies, rad/s.
    path : path
        PNG file to write.
    speed : float
        Airspeed, m/s (for the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    omega = np.asarray(omega, float)
    fig = _new_figure(14.0, 7.5, layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=[1.45, 1.0])
    ax_m = fig.add_subplot(grid[0, 0])
    ax_p = fig.add_subplot(grid[1, 0], sharex=ax_m)
    ax_n = fig.add_subplot(grid[:, 1])
    ax_n.set_label("nyquist")
    flipped = []
    for k, ((surf, resp), color) in enumerate(zip(responses.items(), ("tab:blue", "tab:orange", "tab:green"))):
        resp = np.asarray(resp, complex)
        m = margins[surf]
        name = surf.replace("_rad", "")
        gm_db, pm = m["gain_margin_db"], m["phase_margin_deg"]
        w_pc, w_gc = m.get("phase_crossover_rad_s"), m.get("gain_crossover_rad_s")
        gm = "inf" if gm_db is None else f"{gm_db:.1f} dB" + (f" at {w_pc:.3g} rad/s" if w_pc else "")
        pm_txt = "inf" if pm is None else f"{abs(pm):.1f} deg" + (f" at {w_gc:.3g} rad/s" if w_gc else "")
        if pm is not None and pm < 0:
            flipped.append(f"{name} {pm:.1f}")
        label = f"{name} loop: GM {gm}, |PM| {pm_txt}"
        ax_m.semilogx(omega, 20 * np.log10(np.abs(resp)), color=color, label=label)
        ax_p.semilogx(_with_breaks(omega, resp), _wrapped_phase_deg(resp), color=color, gid="phase")
        ax_n.plot(resp.real, resp.imag, "-", color=color, lw=1.3, label=f"{name} loop")
        ax_n.plot(resp.real, -resp.imag, "--", color=color, lw=0.7)
        if gm_db is not None and w_pc:
            lam = _at(omega, resp, w_pc)
            level = 20 * math.log10(abs(lam))
            ax_m.plot([w_pc, w_pc], [level, 0.0], "-", color=color, lw=2.5, alpha=0.8, gid="gain-margin")
            ax_m.annotate(f"GM {gm_db:.1f} dB", (w_pc, level / 2), xytext=(6, -14 * k), textcoords="offset points",
                          fontsize=7, color=color, va="center", bbox=LABEL_BOX, gid="gain-margin")
            ax_p.plot([w_pc], [-180.0], "o", color=color, ms=5)
            ax_n.plot([lam.real], [lam.imag], "s", color=color, ms=6, gid="gain-margin")
        if pm is not None and w_gc:
            lam = _at(omega, resp, w_gc)
            ph = float(-np.mod(-math.degrees(np.angle(lam)), 360.0))
            ax_p.plot([w_gc, w_gc], [ph, -180.0], "-", color=color, lw=2.5, alpha=0.8, gid="phase-margin")
            ax_p.annotate(f"|PM| {abs(pm):.1f} deg", (w_gc, (ph - 180.0) / 2), xytext=(6, -14 * k),
                          textcoords="offset points", fontsize=7, color=color, va="center", bbox=LABEL_BOX,
                          gid="phase-margin")
            ax_m.plot([w_gc], [0.0], "o", color=color, ms=5)
            ax_n.plot([lam.real], [lam.imag], "o", color=color, ms=6, gid="phase-margin")
    ax_m.axhline(0.0, color="black", lw=0.8)
    ax_p.axhline(-180.0, color="black", lw=0.8)
    ax_p.set_ylim(-360.0, 0.0)
    ax_p.set_yticks(np.arange(-360.0, 1.0, 90.0))
    ax_m.set_ylabel("|L(j\u03c9)|, dB")
    ax_p.set_ylabel("phase of L, deg (wrapped to -360...0)")
    ax_p.set_xlabel("frequency, rad/s")
    ax_m.set_title("Bode: margins marked at their crossovers", fontsize=10)
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.4)
    ax_m.legend(fontsize=8, loc="lower left")
    t = np.linspace(0.0, 2 * math.pi, 361)
    ax_n.plot(np.cos(t), np.sin(t), ":", color="0.4", lw=0.8, label="unit circle")
    ax_n.plot([-1.0], [0.0], "+", color="red", ms=14, mew=2.0, label="-1 (critical point)", gid="critical")
    ax_n.axhline(0.0, color="black", lw=0.6)
    ax_n.axvline(0.0, color="black", lw=0.6)
    ax_n.set_xlim(-NYQUIST_VIEW, NYQUIST_VIEW)
    ax_n.set_ylim(-NYQUIST_VIEW, NYQUIST_VIEW)
    ax_n.set_aspect("equal")
    ax_n.set_xlabel("Re L(j\u03c9)")
    ax_n.set_ylabel("Im L(j\u03c9)")
    ax_n.plot([], [], "o", color="0.3", label="gain crossover (|PM|)")
    ax_n.plot([], [], "s", color="0.3", label="phase crossover (GM)")
    peak, w_peak = max((float(np.max(np.abs(r))), float(omega[int(np.argmax(np.abs(r)))])) for r in responses.values())
    note = f"zoomed on -1: |L| reaches {peak:.3g} at {w_peak:.3g} rad/s" if peak > NYQUIST_VIEW else ""
    ax_n.set_title("Nyquist (solid \u03c9 > 0, dashed \u03c9 < 0)" + (f"\n{note}" if note else ""), fontsize=10)
    ax_n.grid(True, alpha=0.4)
    ax_n.legend(fontsize=7, loc="upper left")
    foot = "|PM|: the angle between L and -1 on the unit circle"
    if flipped:
        foot += f" (python-control's signed value: {', '.join(flipped)} deg; the sign tells the side of -1)"
    fig.suptitle(f"Loop at a time at {speed:.2f} m/s (broken at the surface, the other loop closed)\n{foot}",
                 fontsize=10)
    _save(fig, path)
    return fig


def robustness_figure(rows: list[dict], path) -> Figure:
    """The whole aircraft's closed-loop critical speed against sensor lag (linear model), per controller.

    ``rows`` as :func:`pyjsb_whirl.study.robustness.linear_rows` gives them;
    the nominal rows give the curves, the mount-parameter rows (no lag) the
    per-side design's hollow markers at 0 ms, one shape per case, named
    with their speed in the legend. The
    open loop is a wide pale band under the paper's PID (dashed, squares),
    so that the two show where they coincide (the paper's PID lies within a
    few hundredths of a m/s of the open loop); the figure says by how much.
    The title is wrapped to the figure's width.
    """
    import textwrap
    fig = _new_figure(8.0, 5.8, layout="constrained")
    ax = fig.subplots()
    nominal = [r for r in rows if r["case"] == "nominal"]
    lag = [r["lag_ms"] for r in nominal]
    styles = (("open_mps", "open loop", dict(color="black", lw=5.0, alpha=0.3, zorder=2, marker="o", ms=9)),
              ("paper_mps", "paper's PID", dict(color="tab:red", lw=1.6, ls="--", zorder=4, marker="s", ms=5)),
              ("per_side_mps", "per-side design", dict(color="tab:blue", lw=1.6, zorder=3, marker="o", ms=6)))
    for key, label, style in styles:
        ax.plot(lag, [r[key] for r in nominal], label=label, gid=key, **style)
    gap = [abs(r["paper_mps"] - r["open_mps"]) for r in nominal
           if math.isfinite(r["paper_mps"]) and math.isfinite(r["open_mps"])]
    if gap and max(gap) < 0.5:
        within = math.ceil(max(gap) * 100.0 - 1e-9) / 100.0       # rounded up: "within" holds
        ax.annotate(f"paper's PID within {within:.2f} m/s of the open loop", (lag[-1], nominal[-1]["paper_mps"]),
                    xytext=(0, 10), textcoords="offset points", ha="right", va="bottom", fontsize=8,
                    color="tab:red", bbox=LABEL_BOX)
    # the mount variants (no lag): hollow markers at 0 ms, one shape each, named in the legend (labels
    # beside them ran into each other and into the nominal point)
    shapes = iter("v^<>dph8")
    for r in rows:
        if r["case"] != "nominal":
            ax.plot([0.0], [r["per_side_mps"]], next(shapes, "o"), ms=9, mfc="none", mew=1.4, color="tab:blue",
                    zorder=5, ls="none", label=f"per-side, {r['case']} (no lag): {r['per_side_mps']:.2f} m/s",
                    gid="mount")
    ax.set_xlabel("sensor lag, ms (a first-order servo of bandwidth f is the same loop: lag 1/(2 pi f))")
    ax.set_ylabel("critical speed (lowest whirl mode), m/s")
    ax.set_title(textwrap.fill("Robustness of the whirl suppression (linear model): critical speed against "
                               "sensor lag; markers at 0 ms: mount stiffness and damping x0.8, x1.2", 80),
                 fontsize=10)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=7.5, loc="upper right")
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


#: pairs of axes whose diagonal is the isotropic mount (the closed form of docs/validation.md holds there)
ISOTROPIC_PAIRS = ({"k_theta", "k_psi"}, {"c_theta", "c_psi"})


def _axis_label(axis) -> str:
    unit = axis.unit
    return f"{axis.label}, {unit}" if unit and unit != "1" else f"{axis.label}, -"


def _label_positions(contours, xs, ys, away_from_diagonal: bool):
    """Where to label each iso-line: the vertex furthest from the diagonal (which would strike the label
    through), or the middle of its points; kept 6 % of the axes inside the frame."""
    xr, yr = xs[-1] - xs[0], ys[-1] - ys[0]
    out = []
    for segs in contours.allsegs:
        dense = [p for seg in segs if len(seg) > 1        # a coarse grid's lines have few vertices: fill them in
                 for a, b in zip(seg[:-1], seg[1:]) for p in np.linspace(a, b, 12)]
        pts = [p for p in dense
               if xs[0] + 0.06 * xr <= p[0] <= xs[-1] - 0.06 * xr and ys[0] + 0.06 * yr <= p[1] <= ys[-1] - 0.06 * yr]
        if not pts:
            continue
        if away_from_diagonal:
            out.append(max(pts, key=lambda p: abs((p[0] - xs[0]) / xr - (p[1] - ys[0]) / yr)))
        else:
            out.append(pts[len(pts) // 2])
    return out


def stability_map_figure(m, path) -> Figure:
    """The critical speed over two settings (:class:`~pyjsb_whirl.study.stability_map.StabilityMap`).

    Filled contours of the critical speed with labelled iso-speed lines (the
    one through the nominal configuration dashed red, the nominal itself a
    red star); the grid's points where a static divergence (a real root)
    comes first are marked "+", those without a critical speed "x" (the
    reason in the legend), and on a coarse grid (at most 100 points, as the
    coupled model's) every point evaluated is a dot. For k_theta x k_psi (or
    c_theta x c_psi) the diagonal, the isotropic mount, is dashed white and
    the labels sit away from it.
    """
    from matplotlib.ticker import MaxNLocator
    fig = _new_figure(8.5, 7.6)
    ax = fig.subplots()
    xs, ys = np.asarray(m.x.values), np.asarray(m.y.values)
    X, Y = np.meshgrid(xs, ys)
    Z = np.ma.masked_invalid(m.critical_speed_mps)
    finite = m.critical_speed_mps[np.isfinite(m.critical_speed_mps)]
    isotropic = (set(m.x.names) | set(m.y.names) in ISOTROPIC_PAIRS and len(m.x.names) == len(m.y.names) == 1
                 and max(xs[0], ys[0]) < min(xs[-1], ys[-1]))
    n = m.nominal
    v_nom = n["critical_speed_mps"]
    drawn = finite.size >= 4 and np.ptp(finite) > 0
    if drawn:
        levels = MaxNLocator(nbins=14, steps=[1, 2, 2.5, 5, 10]).tick_values(finite.min(), finite.max())
        filled = ax.contourf(X, Y, Z, levels=levels, cmap="viridis")
        bar = fig.colorbar(filled, ax=ax)
        bar.set_label("critical speed, m/s")
        lines = ax.contour(X, Y, Z, levels=levels[1:-1:2] if len(levels) > 8 else levels[1:-1], colors="white",
                           linewidths=0.8)
        ax.clabel(lines, fmt=lambda v: f"{v:g} m/s", fontsize=8, inline=True,
                  manual=_label_positions(lines, xs, ys, isotropic))
        if v_nom is not None and finite.min() < v_nom < finite.max():
            ax.contour(X, Y, Z, levels=[v_nom], colors="tab:red", linewidths=1.3, linestyles="--")
            ax.plot([], [], "--", color="tab:red", lw=1.3, label=f"iso-speed of the nominal, {v_nom:.2f} m/s")
    else:
        ax.text(0.5, 0.5, "no critical speed at any grid point" if not finite.size else
                f"critical speed {finite.min():.2f} m/s everywhere", transform=ax.transAxes, ha="center")
    if m.points <= 100:
        ax.plot(X.ravel(), Y.ravel(), ".", color="0.2", ms=3, clip_on=False, zorder=4,
                label=f"grid points ({m.points})")
    div = [(xs[j], ys[i]) for i, row in enumerate(m.mode) for j, mo in enumerate(row) if mo == "divergence"]
    if div:
        ax.plot(*zip(*div), "+", color="tab:orange", ms=7, mew=1.5, label="static divergence first (a real root)")
    none = [(xs[j], ys[i], m.status[i][j]) for i in range(len(ys)) for j in range(len(xs))
            if not np.isfinite(m.critical_speed_mps[i, j])]
    if none:
        why = none[0][2] if len({s for _, _, s in none}) == 1 else f"{none[0][2]}, ..."
        ax.plot([p[0] for p in none], [p[1] for p in none], "x", color="tab:red", ms=6,
                label=f"no critical speed: {why}")
    if n["x"] is not None and n["y"] is not None:
        what = f"{v_nom:.2f} m/s, {n['mode']}" if v_nom is not None else n["status"]
        inside = xs[0] <= n["x"] <= xs[-1] and ys[0] <= n["y"] <= ys[-1]
        ax.plot([n["x"]], [n["y"]], "*", color="tab:red", mec="white", ms=16, zorder=5,
                label=f"nominal ({n['x']:g}, {n['y']:g}): {what}" + ("" if inside else " (outside the grid)"))
    if isotropic:
        lo, hi = max(xs[0], ys[0]), min(xs[-1], ys[-1])
        ax.plot([lo, hi], [lo, hi], "--", color="white", lw=1.0, zorder=1.5,
                label=f"{m.x.label} = {m.y.label}: isotropic mount"
                      + (" (one complex equation: closed form)" if m.model == "isolated" else ""))
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    ax.set_xlabel(_axis_label(m.x))
    ax.set_ylabel(_axis_label(m.y))
    what = ("isolated nacelle, aircraft held fixed (eigenvalues)" if m.model == "isolated"
            else f"whole aircraft, linear model, control {m.control}")
    others = [f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in m.settings.get("values", {}).items()
              if k not in m.x.names + m.y.names]
    ax.set_title(f"Critical whirl-flutter speed: {what}" + (f"\nwith {', '.join(others)}" if others else ""),
                 fontsize=10)
    if ax.get_legend_handles_labels()[0]:        # below the axes: nothing of the map under it
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2, facecolor="0.72",
                  edgecolor="none", framealpha=1.0)        # grey: the white lines show in it
    fig.tight_layout()
    _save(fig, path)
    return fig


CAMPBELL_COLORS = {"whirl backward": "tab:blue", "whirl forward": "tab:orange", **MODE_COLORS}


def campbell_figure(c, path) -> Figure:
    """Whirl frequencies (upper) and damping ratios (lower) against rotor speed
    (:class:`~pyjsb_whirl.study.campbell.CampbellDiagram`).

    The n/rev lines w = n Omega (1/rev: imbalance; N_b/rev: blade passage)
    are dotted where they fall in the frequency range, their crossings with
    the whirl frequencies circled and labelled; the nominal rotor speed is a
    grey dashed line, the rotor speed where a whirl mode's damping crosses
    zero a red one. Rotor speed in rpm on the top axis, frequency in Hz on
    the right.
    """
    fig = _new_figure(9.0, 8.0)
    ax_f, ax_z = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    w = np.asarray(c.omega_rad_s)
    top = 0.0
    for name in c.modes:
        color = CAMPBELL_COLORS.get(name.rstrip("'"), "0.3")
        f, z = c.frequency_rad_s(name), c.damping_ratio(name)
        ls = "--" if "antisymmetric" in name else "-"      # the coupled model's pairs lie nearly on each other
        ax_f.plot(w, f, ls, color=color, lw=1.6, label=name)
        ax_z.plot(w, z, ls, color=color, lw=1.6, label=name)
        if np.isfinite(f).any():
            top = max(top, float(np.nanmax(f)))
    top = 1.15 * top if top > 0 else float(w[-1])
    for n, y_label in zip(c.orders, (0.45, 0.7)):
        line = n * w
        if line.min() < top:
            what = "1/rev (imbalance)" if n == 1 else f"{n}/rev (blade passage)"
            ax_f.plot(w, line, ":", color="0.35", lw=1.2)
            at = y_label * top
            if line.min() < at < line.max():
                ax_f.text(at / n, at, f" {what}", fontsize=8, color="0.2", ha="left", va="center",
                          bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.0})
    shown = [x for x in c.crossings if x["frequency_rad_s"] < top]
    if shown:
        ax_f.plot([x["omega_rad_s"] for x in shown], [x["frequency_rad_s"] for x in shown], "o", mfc="none",
                  mec="black", ms=8)
        rows = ["n/rev crossings (circled):"] + [
            f"{x['order']}/rev meets {x['mode'].replace('whirl ', '')} at \u03a9 = {x['omega_rad_s']:.1f} rad/s"
            for x in shown]
        ax_f.text(0.99, 0.3, "\n".join(rows), transform=ax_f.transAxes, fontsize=7.5, ha="right", va="bottom",
                  bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.9})
    for ax in (ax_f, ax_z):
        if w[0] <= c.nominal_omega_rad_s <= w[-1]:
            ax.axvline(c.nominal_omega_rad_s, color="0.5", ls="--", lw=1.0)
        crit = c.critical["omega_rad_s"]
        if crit is not None:
            ax.axvline(crit, color="tab:red", ls="-", lw=0.9, alpha=0.8)
        ax.grid(True, alpha=0.4)
    if w[0] <= c.nominal_omega_rad_s <= w[-1]:
        ax_z.plot([], [], "--", color="0.5", label=f"nominal \u03a9 = {c.nominal_omega_rad_s:g} rad/s")
    crit = c.critical
    if crit["omega_rad_s"] is not None:
        ax_z.plot([], [], "-", color="tab:red", label=f"\u03b6 = 0 at \u03a9 = {crit['omega_rad_s']:.1f} rad/s "
                                                      f"({crit['mode']})")
    ax_z.axhline(0.0, color="black", lw=0.9)
    ax_f.set_ylim(0.0, top)
    ax_f.set_ylabel("whirl frequency, rad/s")
    ax_z.set_ylabel("damping ratio \u03b6, -")
    ax_z.set_xlabel("rotor speed \u03a9, rad/s")
    ax_f.set_xlim(w[0], w[-1])
    rpm = ax_f.secondary_xaxis("top", functions=(lambda x: x * 60.0 / (2 * math.pi),
                                                 lambda x: x * 2 * math.pi / 60.0))
    rpm.set_xlabel("rotor speed, rpm")
    hz = ax_f.secondary_yaxis("right", functions=(lambda x: x / (2 * math.pi), lambda x: x * 2 * math.pi))
    hz.set_ylabel("Hz")
    ax_z.legend(fontsize=8, loc="best")          # the modes' colours are the same in both panels
    what = ("isolated nacelle, aircraft held fixed" if c.model == "isolated"
            else f"whole aircraft, linear model, control {c.control}")
    speed = f"{c.speed_mps:.2f} m/s" + ("" if c.speed_source == "given" else f" ({c.speed_source})")
    fig.suptitle(f"Campbell diagram: {what}, at {speed}", fontsize=10)
    fig.tight_layout()
    _save(fig, path)
    return fig

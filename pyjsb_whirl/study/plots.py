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
    """The paper's four-panel time response (Figs 5-10), several runs overlaid.

    Upper left: nacelle pitch theta, upper right: nacelle yaw psi (deg,
    deviation from the trimmed value, ``side`` nacelle); lower left: aileron
    (solid) and rudder (dashed) deflection, deg; lower right: their actuator
    rates, deg/s (backward differences of the logged positions), with the
    +-460 deg/s rate limit dashed.

    Parameters
    ----------
    results : mapping of label -> :class:`pyjsb_whirl.run.RunResult`
        E.g. ``{"open loop": r_off, "closed loop": r_on}``; a diverged run is
        labelled "(diverged)".
    path : path
        PNG file to write.
    title : str, optional
    side : str, optional
        Nacelle site whose angles are drawn (default: the runs' first site).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not results:
        raise UserError("no runs to plot")
    first = next(iter(results.values()))
    side = first.sites[0] if side is None else side
    if side not in first.sites:
        raise UserError(f"side must be one of {', '.join(first.sites)}, got {side!r}")
    limit = first.rate_limit_deg_s
    fig = _new_figure()
    ax_th, ax_ps, ax_def, ax_rate = fig.subplots(2, 2, sharex=True).ravel()
    colors = [f"C{i}" for i in range(10)]
    for i, (label, res) in enumerate(results.items()):
        color = colors[i % len(colors)]
        name = f"{label} (diverged)" if res.diverged else label
        t = res.column("time_s")
        for ax, ang in ((ax_th, "theta"), (ax_ps, "psi")):
            y = np.degrees(res.column(f"{side}_{ang}_rad"))
            ax.plot(t, y - y[0] if len(y) else y, color=color, lw=1.0, label=name)
        for surf, ls in (("aileron", "-"), ("rudder", "--")):
            pos = res.column(f"{surf}_pos_deg")
            ax_def.plot(t, pos, color=color, ls=ls, lw=1.0, label=f"{name}: {surf}")
            ax_rate.plot(t, actuator_rate_deg_s(t, pos), color=color, ls=ls, lw=1.0, label=f"{name}: {surf}")
    for lim in (limit, -limit):
        ax_rate.axhline(lim, color="black", ls="--", lw=0.9,
                        label=f"rate limit \u00b1{limit:g} deg/s" if lim > 0 else None)
    ax_th.set_title(f"nacelle pitch \u03b8 ({side} nacelle)")
    ax_ps.set_title(f"nacelle yaw \u03c8 ({side} nacelle)")
    ax_def.set_title("control surface deflection")
    ax_rate.set_title("actuator rate")
    ax_th.set_ylabel("\u03b8 - \u03b8 trim, deg")
    ax_ps.set_ylabel("\u03c8 - \u03c8 trim, deg")
    ax_def.set_ylabel("deflection, deg")
    ax_rate.set_ylabel("rate, deg/s")
    for ax in (ax_th, ax_ps, ax_def, ax_rate):
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize=7, loc="best")
    for ax in (ax_def, ax_rate):
        ax.set_xlabel("time, s")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)
    return fig


def figure11(df, path, open_loop_critical: float | None = None,
             closed_loop_critical: float | None = None) -> Figure:
    """The paper's Figure 11 from a sweep DataFrame (:func:`pyjsb_whirl.sweep.sweep`).

    Upper row: peak nacelle pitch and yaw deviation, deg (log scale), against
    airspeed; lower row: their damping ratios, by oscillation peaks (the
    paper's method, solid) and matrix pencil (dotted), with the zero-damping
    line. Open loop red, closed loop blue; diverged cases are crosses (in the
    damping panels, along the bottom: a diverged run has no damping estimate);
    rows with an error or lost status are left out. Dashed vertical lines
    mark the critical speeds when given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    missing = {"speed_mps", "control", "status", "peak_theta_deg", "peak_psi_deg", "zeta_peak",
               "zeta_pencil", "zeta_psi_peak", "zeta_psi_pencil"} - set(df.columns)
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
        for ax, prefix in ((ax_zt, "zeta"), (ax_zp, "zeta_psi")):
            ax.plot(v, sel[f"{prefix}_peak"], "o-", color=color, ms=3, lw=1.2, label=f"{label} (peaks)")
            ax.plot(v, sel[f"{prefix}_pencil"], ":", color=color, lw=1.2, label=f"{label} (matrix pencil)")
            if div.any():
                trans = blended_transform_factory(ax.transData, ax.transAxes)
                ax.plot(v[div.to_numpy()], np.full(int(div.sum()), 0.04), "x", color=color, ms=7, mew=1.5,
                        transform=trans, label=f"{label}, diverged")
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
    ax_zt.set_title("damping ratio, pitch \u03b8")
    ax_zp.set_title("damping ratio, yaw \u03c8")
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


"""Report figures: the four-panel time response (Figs 5-10) and Figure 11, as PNG files."""
import math

import numpy as np
import pandas as pd
import pytest

from pyjsb_whirl.study import plots
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.core.errors import UserError
RATE_LIMIT_DEG_S = 460.0     # the FCS system's default
from pyjsb_whirl.jsb.simulation import simulate_speed
from pyjsb_whirl.study.sweep import COLUMNS

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def runs():
    """Closed loop (tuned gains, paper formulation, symmetric excitation) at 46 m/s, stable, and
    open loop there, which diverges before t_end."""
    cfg = build_config(sets=["t_end=2.5", "formulation=paper", "excitation=elevator"])
    stable = simulate_speed(46.0, cfg.nacelle, cfg.options.replace(control="on"), cfg.gains)
    diverging = simulate_speed(46.0, cfg.nacelle, cfg.options, cfg.gains)
    return {"closed loop": stable, "open loop": diverging}


def sweep_table():
    rows = []
    for control in ("off", "on"):
        for v in (50.0, 55.0, 60.0, 65.0, 70.0):
            vc = 58.0 if control == "off" else 66.0
            z = 0.004 * (vc - v)
            diverged = v > vc + 3
            row = {c: math.nan for c in COLUMNS}
            row.update(speed_mps=v, control=control, diverged=diverged, reason="", zeta_symmetric_peak=z, zeta_symmetric=z, zeta_antisymmetric=z,
                       zeta_symmetric_pencil=z * 1.02, zeta_antisymmetric_peak=z, zeta_antisymmetric_pencil=z * 0.98,
                       frequency_symmetric_rad_s=55.0,
                       peak_theta_deg=10.0 if diverged else 0.05 * math.exp(-20 * z),
                       peak_psi_deg=10.0 if diverged else 0.06 * math.exp(-20 * z),
                       status="diverged" if diverged else "ok", config_hash="h")
            rows.append(row)
    rows.append({**rows[0], "speed_mps": 52.0, "status": "lost: worker died", "peak_theta_deg": math.nan})
    return pd.DataFrame(rows, columns=COLUMNS)


def check_png(path):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 20_000
    assert not [p.name for p in path.parent.iterdir() if p.name.endswith(".part")]    # no temporary file left


def legend_texts(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg else []


def test_time_response_figure(runs, tmp_path):
    """One column per run on its own scale; both nacelles; the excitation shaded; the rate limit."""
    assert runs["open loop"].diverged and not runs["closed loop"].diverged
    path = tmp_path / "response.png"
    fig = plots.time_response_figure(runs, path, title="46 m/s")
    check_png(path)
    assert len(fig.axes) == 8
    order = list(runs)                                        # one column per run, in the given order
    col = {label: fig.axes[i::2] for i, label in enumerate(order)}
    ax_th, ax_ps, ax_def, ax_rate = fig.axes[0::2]
    assert "deg" in ax_th.get_ylabel() and "\u03b8" in ax_th.get_ylabel()
    assert "deg" in ax_ps.get_ylabel() and "\u03c8" in ax_ps.get_ylabel()
    assert ax_def.get_ylabel() == "deflection, deg" and ax_rate.get_ylabel() == "rate, deg/s"
    assert fig.get_suptitle() == "46 m/s"
    assert "diverged" in col["open loop"][0].get_title() and "diverged" not in col["closed loop"][0].get_title()
    for ax in fig.axes:
        assert ax.get_title() and "excitation" in legend_texts(ax)
    assert {"left nacelle", "right nacelle"} <= set(legend_texts(ax_th))
    assert {"aileron", "rudder", "elevator"} <= set(legend_texts(ax_def))
    # each column its own scale: the closed loop's pitch axis is far smaller than the diverging one's
    assert col["closed loop"][0].get_ylim()[1] < 0.2 * col["open loop"][0].get_ylim()[1]
    # the rate limit: drawn where the rates come near it, stated in the title where they do not
    for ax in (col["open loop"][3], col["closed loop"][3]):
        limits = sorted(line.get_ydata()[0] for line in ax.lines if line.get_linestyle() == "--")
        assert limits == [-RATE_LIMIT_DEG_S, RATE_LIMIT_DEG_S] or "off scale" in ax.get_title()
    # theta is drawn as the deviation from trim: starts at zero
    first = ax_th.lines[0].get_ydata()
    assert first[0] == 0.0 and np.max(np.abs(first)) > 0
    # one time axis for every panel, side by side too
    assert len({ax.get_xlim() for ax in fig.axes}) == 1
    assert all(fig.axes[0].get_shared_x_axes().joined(fig.axes[0], ax) for ax in fig.axes)
    # the open loop diverged after the doublet: its title says when it stopped
    t_stop = runs["open loop"].column("time_s")[-1]
    assert t_stop > runs["open loop"].options.doublet_start_s
    assert f"diverged\n(stopped at {t_stop:.2f} s" in col["open loop"][0].get_title()


@pytest.fixture(scope="module")
def early_divergence():
    """Open loop at 59 m/s, far above its boundary: it grows from the trim alone and stops at the
    amplitude bound before the doublet at 1 s."""
    cfg = build_config(sets=["t_end=1.5"])
    return simulate_speed(59.0, cfg.nacelle, cfg.options, cfg.gains)


def test_time_response_flags_a_run_that_diverged_before_the_doublet(runs, early_divergence, tmp_path):
    res = early_divergence
    t = res.column("time_s")
    assert res.diverged and t[-1] < res.options.doublet_start_s
    fig = plots.time_response_figure({"open loop": res, "closed loop": runs["closed loop"]}, tmp_path / "r.png")
    early, late = fig.axes[0::2], fig.axes[1::2]
    assert "open loop: diverged before the doublet" in early[0].get_title()
    assert "before the" not in late[0].get_title()
    # not drawn as a response to the doublet: no excitation shaded where the run never reached it
    for ax in early:
        assert "excitation" not in legend_texts(ax) and not ax.patches
    for ax in late:
        assert "excitation" in legend_texts(ax)
    assert len({ax.get_xlim() for ax in fig.axes}) == 1                      # still one time axis


def test_time_response_says_a_run_grew_from_the_trim_before_the_doublet(runs, tmp_path):
    """Open loop at 50 m/s: it grows from the trim and reaches the bound during the doublet."""
    cfg = build_config(sets=["t_end=1.5"])
    res = simulate_speed(50.0, cfg.nacelle, cfg.options, cfg.gains)
    t = res.column("time_s")
    t0 = res.options.doublet_start_s
    assert res.diverged and t0 < t[-1]
    early = max(np.max(np.abs(np.degrees(res.column(f"{s}_{a}_rad")[t < t0] - res.column(f"{s}_{a}_rad")[0])))
                for s in res.sites for a in ("theta", "psi"))
    assert early > plots.EARLY_GROWTH * res.options.amplitude_bound_deg
    fig = plots.time_response_figure({"open loop": res, "closed loop": runs["closed loop"]}, tmp_path / "r.png")
    title = fig.axes[0].get_title()
    assert "growing from the trim before the doublet" in title and f"already {early:.2g} deg" in title
    assert "excitation" in legend_texts(fig.axes[0])                   # it did reach the doublet
    assert "growing" not in fig.axes[1].get_title()


def test_reproduce_response_titles_name_the_speed_once():
    from pyjsb_whirl.study.reproduce import PAPER_SPEEDS, response_cases
    cases = response_cases(38.158, 49.0781)
    assert [v for _, v, _ in cases] == [*(round(v, 2) for v in PAPER_SPEEDS), 38.16, 49.08]
    for label, v, title in cases:
        assert title.count(f"{v:g} m/s") == 1 and title.count("m/s") == 1, title


def test_figure11(tmp_path):
    path = tmp_path / "figure11.png"
    df = sweep_table()
    fig = plots.figure11(df, path, open_loop_critical=58.3, closed_loop_critical=66.8)
    check_png(path)
    assert len(fig.axes) == 6
    ax_pt, ax_pp, ax_zt, ax_zp, ax_dt, ax_dp = fig.axes
    assert "deg" in ax_pt.get_ylabel() and "deg" in ax_pp.get_ylabel()
    assert "damping" in ax_zt.get_ylabel() and "damping" in ax_zp.get_ylabel()
    assert ax_dt.get_xlabel() == ax_dp.get_xlabel() == "airspeed, m/s"
    assert ax_pt.get_yscale() == "log"
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"open loop", "closed loop", "open loop, diverged", "closed loop, diverged", "zero damping",
            "open loop critical 58.3 m/s", "closed loop critical 66.8 m/s"} <= set(texts)
    # the shaded speeds where each loop diverged have their legend entries
    assert {"open loop: speeds where the runs diverged", "closed loop: speeds where the runs diverged"} <= set(texts)
    for ax in fig.axes:
        verticals = {line.get_xdata()[0] for line in ax.lines if line.get_linestyle() == "--"}
        assert {58.3, 66.8} <= verticals
    # diverged cases have no damping: a row of their own under the damping panels, never a point
    # on the damping axis (where a mark at the bottom edge read as a damping of -0.16)
    diverged = {c: sorted(df[(df.status == "diverged") & (df.control == c)].speed_mps) for c in ("off", "on")}
    for ax_z, ax_d in ((ax_zt, ax_dt), (ax_zp, ax_dp)):
        marks = [ln for ln in ax_d.lines if ln.get_gid() == "diverged"]
        assert sorted(sorted(ln.get_xdata()) for ln in marks) == sorted(diverged.values())
        assert {ln.get_label() for ln in marks} == {"open loop, diverged", "closed loop, diverged"}
        assert {float(y) for ln in marks for y in ln.get_ydata()} == {0.0, 1.0}       # one line per loop
        assert [t.get_text() for t in ax_d.get_yticklabels()] == ["open loop", "closed loop"]
        drawn = {c: {float(x) for ln in ax_z.lines if ln.get_label().startswith(f"{name} (") for x in ln.get_xdata()}
                 for c, name in (("off", "open loop"), ("on", "closed loop"))}
        for c in ("off", "on"):
            assert drawn[c] and not drawn[c] & set(diverged[c])
    # the lost row is left out: 52 m/s appears in no line
    assert all(52.0 not in np.asarray(line.get_xdata(), float) for ax in fig.axes for line in ax.lines)


def test_figure11_draws_the_modal_filter_with_its_band_and_marks_a_foreign_shape(tmp_path):
    """With the modal filter's columns the damping line is the filter's, the band its 95 % interval
    (the polygon spans lo .. hi), and a case whose identified shape is another mode's (MAC 0.1) is a
    hollow mark off the line."""
    df = sweep_table()
    for m in ("symmetric", "antisymmetric"):
        df[f"zeta_{m}_filtered"] = df[f"zeta_{m}"] + 0.001
        df[f"zeta_{m}_filtered_lo"] = df[f"zeta_{m}_filtered"] - 0.002
        df[f"zeta_{m}_filtered_hi"] = df[f"zeta_{m}_filtered"] + 0.002
        df[f"mac_{m}"] = 0.99
    foreign = (df.control == "off") & (df.speed_mps == 55.0)
    df.loc[foreign, "mac_antisymmetric"] = 0.1
    fig = plots.figure11(df, tmp_path / "f.png")
    check_png(tmp_path / "f.png")
    ax_zt, ax_zp = fig.axes[2], fig.axes[3]
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"open loop (modal filter)", "open loop: 95 % interval", f"open loop: shape not the mode's (MAC < {plots.MIN_MAC})",
            "open loop (peaks, the paper's method)"} <= set(texts)
    assert not any("matrix pencil" in t for t in texts)
    line = next(ln for ln in ax_zp.lines if ln.get_label() == "open loop (modal filter)")
    assert 55.0 not in set(line.get_xdata()) and 50.0 in set(line.get_xdata())
    hollow = next(ln for ln in ax_zp.lines if ln.get_label().startswith("open loop: shape not"))
    assert list(hollow.get_xdata()) == [55.0]
    sym = next(ln for ln in ax_zt.lines if ln.get_label() == "open loop (modal filter)")
    assert 55.0 in set(sym.get_xdata())                              # the other mode's point is unaffected
    band = next(c for c in ax_zt.collections if c.get_label() == "open loop: 95 % interval")
    ys = band.get_paths()[0].vertices[:, 1]
    sel = df[(df.control == "off") & (df.status == "ok")]
    assert ys.min() == pytest.approx(sel.zeta_symmetric_filtered_lo.min())
    assert ys.max() == pytest.approx(sel.zeta_symmetric_filtered_hi.max())


def test_figure11_from_real_sweep_frame(tmp_path):
    from pyjsb_whirl.study.sweep import sweep

    def fake(cfg, speed):
        e = {"peak_deg": 0.1, "zeta_peak": 0.01, "zeta_pencil": 0.01}
        m = {"zeta": 0.01, "zeta_peak": 0.01, "zeta_pencil": 0.01, "frequency_rad_s": 55.0}
        return {"speed_mps": speed, "diverged": False, "reason": "completed", "control": cfg.options.control,
                "left_theta": e, "left_psi": e, "right_theta": e, "right_psi": e, "frequency_rad_s": 55.0,
                "modes": {"symmetric": m, "antisymmetric": m}, "zeta": 0.01, "critical_mode": "symmetric"}

    df = sweep(build_config(), [50.0, 60.0], ["off"], tmp_path, progress=False, case_runner=fake)
    fig = plots.figure11(df, tmp_path / "f.png")
    check_png(tmp_path / "f.png")
    assert len(fig.axes) == 6


def test_bad_input(tmp_path, runs):
    with pytest.raises(UserError, match="no runs"):
        plots.time_response_figure({}, tmp_path / "x.png")
    with pytest.raises(UserError, match="missing column"):
        plots.figure11(pd.DataFrame({"speed_mps": [50.0]}), tmp_path / "x.png")
    with pytest.raises(UserError, match="no finished sweep cases"):
        plots.figure11(sweep_table().assign(status="error: x"), tmp_path / "x.png")
    with pytest.raises(UserError, match="cannot write"):
        plots.time_response_figure(runs, tmp_path / "missing-dir" / "x.png")


# ---------------------------------------------------------------- V-g and V-f

def linear_doc(speeds=np.linspace(30.0, 50.0, 21)):
    """An :func:`pyjsb_whirl.linear.analysis.analyse` result (modes, per-speed tables, tracks) shaped like
    the closed loop's: a backward whirl mode crossing zero near another, a heavily damped antisymmetric
    and forward whirl, an airframe mode whose damping leaves the whirl modes' range, a real root; and the
    modes it was made of (name: symmetry, damping ratio, frequency, critical speed)."""
    v = np.asarray(speeds, float)
    modes = {   # name: (symmetry, damping ratio, frequency rad/s, critical speed)
        "whirl backward symmetric": ("symmetric", 0.02 * (38.3 - v), 55.0 - 0.2 * (v - 30), 38.3),
        "whirl backward antisymmetric": ("antisymmetric", 0.021 * (38.2 - v), 54.0 + 0.1 * (v - 30), 38.2),
        "whirl forward symmetric": ("symmetric", 0.46 + 0.001 * (v - 30), 540.0 + 0.1 * (v - 30), None),
        "whirl forward antisymmetric": ("antisymmetric", 0.5 + 0.0 * v, 530.0 - 0.5 * (v - 30), None),
        "Dutch roll": (None, 0.2 + 0.04 * (v - 30), 5.0 + 2.0 * (v - 30), None),
        "roll": (None, 1.0 + 0.0 * v, 0.0 * v, None),
    }
    tables = [[{"damping_ratio": float(z[k]), "frequency_rad_s": float(f[k])} for _, z, f, _ in modes.values()]
              for k in range(len(v))]
    from pyjsb_whirl.linear.analysis import LinearAnalysis
    doc = LinearAnalysis(control="on", critical_speed_mps=38.2, critical_mode="antisymmetric",
                         whirl_critical_speed_mps=38.2, whirl_critical_mode="antisymmetric",
                         modes=[{"name": n, "symmetry": sym, "critical_speed_mps": vc}
                                for n, (sym, _, _, vc) in modes.items()],
                         other_instabilities=[], speeds=[{"speed_mps": float(s)} for s in v],
                         tables=tables, tracks=[[i] * len(v) for i in range(len(modes))])
    return doc, modes


def test_vg_damping_axis_holds_every_whirl_mode_and_marks_the_rest_at_the_edge(tmp_path):
    doc, values = linear_doc()
    fig = plots.vg_vf_figure(doc, tmp_path / "vg.png")
    check_png(tmp_path / "vg.png")
    ax_g, ax_f = fig.axes[:2]
    lo, hi = ax_g.get_ylim()
    for name, (_, z, _, _) in values.items():
        if name.startswith("whirl"):
            assert lo <= z.min() and z.max() <= hi, name
    # the Dutch roll's damping runs above the whirl modes' range: marked at the top edge with its value
    z_dr = values["Dutch roll"][1]
    assert z_dr.max() > hi
    marks = [t.get_text() for t in ax_g.texts if t.get_gid() == "off-scale"]
    assert marks == [f"\u03b6 {z_dr.max():.2f}"]
    edge = [ln for ln in ax_g.lines if ln.get_gid() == "off-scale"]
    assert [tuple(ln.get_xydata()[0]) for ln in edge] == [(50.0, hi)]
    # every whirl mode in the legend, the legend outside the axes (it hides no mode)
    legend = fig.legends[0]
    assert {n for n in values if n.startswith("whirl")} <= {t.get_text() for t in legend.get_texts()}
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    assert not legend.get_window_extent(r).overlaps(ax_g.get_window_extent(r))


def test_vg_crossing_labels_apart_and_beside_their_lines(tmp_path):
    doc, values = linear_doc()
    fig = plots.vg_vf_figure(doc, tmp_path / "vg.png")
    ax_g = fig.axes[0]
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    labels = [t for t in ax_g.texts if t.get_gid() == "crossing"]
    assert sorted(t.get_text() for t in labels) == ["antisymmetric 38.20 m/s", "symmetric 38.30 m/s"]
    boxes = [t.get_bbox_patch().get_window_extent(r) for t in labels]        # the label's box, not its leader
    assert not boxes[0].overlaps(boxes[1])
    for t, box in zip(labels, boxes):
        vc = float(t.get_text().split()[1])
        x_line = ax_g.transData.transform((vc, 0.0))[0]
        assert not box.x0 <= x_line <= box.x1, t.get_text()           # not struck through by its line
        assert t.get_bbox_patch().get_facecolor()[:3] == (1.0, 1.0, 1.0)
        assert ax_g.get_window_extent(r).contains(box.x0, box.y0) and ax_g.get_window_extent(r).contains(box.x1, box.y1)


def test_vf_frequency_axis_linear_hz_by_default_log_rad_s_on_request(tmp_path):
    doc, values = linear_doc()
    fig = plots.vg_vf_figure(doc, tmp_path / "vg.png")
    ax_f = fig.axes[1]
    assert ax_f.get_yscale() == "linear" and "Hz" in ax_f.get_ylabel()
    lo, hi = ax_f.get_ylim()
    for name in ("whirl backward symmetric", "whirl backward antisymmetric", "Dutch roll"):
        f_hz = values[name][2] / (2 * math.pi)
        assert lo <= f_hz.min() and f_hz.max() <= hi, name
    marks = []
    for name in ("whirl forward symmetric", "whirl forward antisymmetric"):
        f_fw = values[name][2] / (2 * math.pi)
        assert f_fw.min() > hi
        marks.append(f"{name}: {f_fw.min():.1f}-{f_fw.max():.1f} Hz")
    assert sorted(t.get_text() for t in ax_f.texts if t.get_gid() == "off-scale") == sorted(marks)
    # the backward whirl band fills a good part of the axis (on a log axis it had an eighth)
    band = values["whirl backward symmetric"][2] / (2 * math.pi)
    assert band.min() / hi > 0.25

    fig = plots.vg_vf_figure(doc, tmp_path / "vg_log.png", frequency_axis="log")
    ax_f = fig.axes[1]
    assert ax_f.get_yscale() == "log" and "rad/s" in ax_f.get_ylabel()
    lo, hi = ax_f.get_ylim()
    assert lo <= 5.0 and 542.0 <= hi
    assert not [t for t in ax_f.texts if t.get_gid() == "off-scale"]
    with pytest.raises(UserError, match="frequency_axis"):
        plots.vg_vf_figure(doc, tmp_path / "x.png", frequency_axis="linear")


# ---------------------------------------------------------------- root locus

def locus_doc(scales=np.linspace(0.0, 3.0, 13)):
    """A :func:`pyjsb_whirl.linear.analysis.root_locus` list: two backward whirl branches leaving the
    imaginary axis with the gains (one far up), an airframe mode pulled into the band, and modes
    outside it (the forward whirl, a real root)."""
    out = []
    for k in scales:
        eig = {"whirl backward symmetric": complex(-0.1 - 12 * k, 55 + 1.0 * k),
               "whirl backward antisymmetric": complex(-20 * k, 54.7 + 30 * k),
               "Dutch roll": complex(-14 + 3 * k, 10 + 4 * k),
               "whirl forward symmetric": complex(-280, 540), "roll": complex(-56, 0.0)}
        out.append({"scale": float(k), "eigenvalues": [{"mode": n, "real": z.real, "imag": z.imag}
                                                       for n, z in eig.items()]})
    return out


def in_window(ax, z):
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return x0 <= z.real <= x1 and y0 <= z.imag <= y1


def test_root_locus_colour_bar_marks_rays_and_branches(tmp_path):
    locus = locus_doc()
    fig = plots.root_locus_figure(locus, tmp_path / "rl.png", 38.2)
    check_png(tmp_path / "rl.png")
    ax, cbar = fig.axes
    assert "scale" in cbar.get_ylabel() and cbar.get_ylim() == (0.0, 3.0)          # the colour bar of the gains
    eig = {p["scale"]: {e["mode"]: complex(e["real"], e["imag"]) for e in p["eigenvalues"]} for p in locus}
    whirl = [z for p in eig.values() for n, z in p.items() if n.startswith("whirl backward")]
    assert all(in_window(ax, z) for z in whirl)                  # every backward whirl point, at every scale
    assert not in_window(ax, eig[0.0]["whirl forward symmetric"])
    lines = {ln.get_label(): ln for ln in ax.lines}
    for label, scale in (("open-loop poles (scale 0)", 0.0), ("nominal gains (scale 1)", 1.0)):
        marked = {complex(x, y) for x, y in lines[label].get_xydata()}
        assert marked == {z for z in eig[scale].values() if in_window(ax, z)}, label
        assert marked >= {eig[scale]["whirl backward symmetric"], eig[scale]["whirl backward antisymmetric"]}
    # one labelled line per branch, through its points at every scale
    for name in ("whirl backward symmetric", "whirl backward antisymmetric"):
        branch = lines[name]
        assert branch.get_gid() == "branch"
        assert [complex(x, y) for x, y in branch.get_xydata()] == [eig[s][name] for s in sorted(eig)]
    assert {"whirl backward symmetric", "whirl backward antisymmetric", "Dutch roll", "open-loop poles (scale 0)",
            "nominal gains (scale 1)"} <= set(legend_texts(ax))
    # constant-damping rays, each label on its ray: zeta = -Re / |lambda| there
    rays = [t for t in ax.texts if t.get_gid() == "zeta-ray"]
    assert len(rays) >= 3
    for t in rays:
        x, y = t.xy
        assert -x / math.hypot(x, y) == pytest.approx(float(t.get_text().split("=")[1]), rel=1e-9)
    assert len([ln for ln in ax.lines if ln.get_gid() == "zeta-ray"]) == len(plots.ZETA_RAYS)


# ---------------------------------------------------------------- loop plots

def loop_case():
    """Two loops like the whirl loops (a lightly damped resonance near 55 rad/s, four lags: the
    unwrapped phase runs far past -360 deg), their responses and python-control's margins, in the
    form :func:`pyjsb_whirl.linear.margins.margins` gives them."""
    import control
    omega = np.logspace(-1, 3.5, 1500)
    s = control.tf("s")
    lags = (1 / (s / 40 + 1)) ** 4
    loops = {"aileron_rad": 0.6 * 55**2 / (s**2 + 1.1 * s + 55**2) * lags * (s + 2) / (s + 1),
             "rudder_rad": 0.3 * 55**2 / (s**2 + 0.6 * s + 55**2) * lags * (s + 3) / (s + 1)}
    resp, margins = {}, {}
    for name, sys in loops.items():
        r = sys(1j * omega)
        gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(r, omega), returnall=False)
        resp[name] = r
        margins[name] = {"gain_margin_db": 20 * math.log10(gm), "phase_margin_deg": pm,
                         "gain_crossover_rad_s": wgc, "phase_crossover_rad_s": wpc}
    return resp, margins, omega


def test_loop_figure_wraps_the_phase_marks_the_margins_and_adds_nyquist(tmp_path):
    resp, margins, omega = loop_case()
    for r in resp.values():
        assert np.ptp(np.degrees(np.unwrap(np.angle(r)))) > 400           # unwrapped, it would run off the axis
    # python-control may sign a stable loop's phase margin negative (the rudder loop's -72.1 at 38 m/s)
    margins["rudder_rad"]["phase_margin_deg"] = -abs(margins["rudder_rad"]["phase_margin_deg"])
    fig = plots.loop_figure(resp, margins, omega, tmp_path / "loops.png", 38.16)
    check_png(tmp_path / "loops.png")
    ax_m, ax_p, ax_n = fig.axes
    for ln in (ln for ln in ax_p.lines if ln.get_gid() == "phase"):
        y = np.asarray(ln.get_ydata(), float)
        assert np.all((y[~np.isnan(y)] <= 0.0) & (y[~np.isnan(y)] > -360.0))
    assert ax_p.get_ylim() == (-360.0, 0.0)
    texts = legend_texts(ax_m)
    for (name, m), r in zip(margins.items(), resp.values()):
        pm = abs(m["phase_margin_deg"])
        surf = name.replace("_rad", "")
        entry = next(t for t in texts if t.startswith(f"{surf} loop"))
        assert f"|PM| {pm:.1f} deg" in entry and f"GM {m['gain_margin_db']:.1f} dB" in entry
        assert f"-{pm:.1f}" not in entry
        # the margins drawn on the curves: GM a bar from |L| to 0 dB at the phase crossover,
        # |PM| a bar from the phase to -180 deg at the gain crossover, |PM| long
        gm_bar = next(ln for ln in ax_m.lines if ln.get_gid() == "gain-margin" and ln.get_color() == entry_color(ax_m, entry))
        assert gm_bar.get_xdata()[0] == pytest.approx(m["phase_crossover_rad_s"])
        assert gm_bar.get_ydata()[1] == 0.0 and gm_bar.get_ydata()[0] == pytest.approx(-m["gain_margin_db"], abs=0.05)
        pm_bar = next(ln for ln in ax_p.lines if ln.get_gid() == "phase-margin" and ln.get_color() == entry_color(ax_m, entry))
        assert pm_bar.get_xdata()[0] == pytest.approx(m["gain_crossover_rad_s"])
        assert pm_bar.get_ydata()[1] == -180.0 and abs(np.ptp(pm_bar.get_ydata())) == pytest.approx(pm, abs=0.5)
        assert f"|PM| {pm:.1f} deg" in [t.get_text() for t in ax_p.texts]
    assert "python-control" in fig.get_suptitle() and "rudder -" in fig.get_suptitle()
    # the Nyquist panel: each loop's L(j w), the critical point, the unit circle, an equal aspect
    assert ax_n.get_label() == "nyquist" and ax_n.get_xlabel().startswith("Re")
    crit = next(ln for ln in ax_n.lines if ln.get_gid() == "critical")
    assert tuple(crit.get_xydata()[0]) == (-1.0, 0.0)
    for name, r in resp.items():
        curve = next(ln for ln in ax_n.lines if ln.get_label() == f"{name.replace('_rad', '')} loop")
        np.testing.assert_allclose(curve.get_xdata(), r.real)
        np.testing.assert_allclose(curve.get_ydata(), r.imag)
    assert ax_n.get_aspect() == 1.0
    assert {"unit circle", "-1 (critical point)"} <= set(legend_texts(ax_n))


def entry_color(ax, text):
    """The colour of the legend entry ``text`` of ``ax``."""
    leg = ax.get_legend()
    return next(h.get_color() for h, t in zip(leg.legend_handles, leg.get_texts()) if t.get_text() == text)


# ---------------------------------------------------------------- robustness

def robustness_rows():
    """:func:`pyjsb_whirl.study.robustness.linear_rows`'s shape: the paper's PID a few hundredths of a
    m/s under the open loop at every lag (as the linear model has it), the per-side law above."""
    rows = [{"case": "nominal", "lag_ms": lag, "open_mps": 38.16, "paper_mps": 38.16 - 0.03 + 0.001 * lag,
             "per_side_mps": 48.8 + 0.2 * lag - 0.02 * lag**2} for lag in (0.0, 2.5, 5.0, 10.0, 20.0)]
    for case, f in (("k_theta+k_psi x0.8", 0.8), ("k_theta+k_psi x1.2", 1.2)):
        rows.append({"case": case, "lag_ms": 0.0, "open_mps": 38.16 * f, "paper_mps": 38.14 * f,
                     "per_side_mps": 48.8 * f})
    return rows


def test_robustness_title_whole_and_the_paper_pid_above_the_open_loop(tmp_path):
    rows = robustness_rows()
    fig = plots.robustness_figure(rows, tmp_path / "rob.png")
    check_png(tmp_path / "rob.png")
    ax = fig.axes[0]
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    title = ax.title.get_window_extent(r)
    assert fig.bbox.x0 <= title.x0 and title.x1 <= fig.bbox.x1 and title.y1 <= fig.bbox.y1   # not cut off
    assert ax.get_title().startswith("Robustness of the whirl suppression")
    lines = {ln.get_gid(): ln for ln in ax.lines if ln.get_gid()}
    open_, paper = lines["open_mps"], lines["paper_mps"]
    # nearly the same curve: the paper's PID on top, in another style, the open loop wide beneath it
    np.testing.assert_allclose(paper.get_ydata(), [r["paper_mps"] for r in rows if r["case"] == "nominal"])
    assert paper.get_zorder() > open_.get_zorder()
    assert paper.get_linestyle() != open_.get_linestyle() and paper.get_marker() != open_.get_marker()
    assert open_.get_linewidth() > 2 * paper.get_linewidth()
    gap = max(abs(r["paper_mps"] - r["open_mps"]) for r in rows if r["case"] == "nominal")
    note = next(t.get_text() for t in ax.texts if t.get_text().startswith("paper's PID within"))
    within = float(note.split()[3])
    assert gap - 1e-9 <= within < gap + 0.01                             # rounded up to the hundredth
    assert {"open loop", "paper's PID", "per-side design"} <= set(legend_texts(ax))
    mounts = [ln for ln in ax.lines if ln.get_gid() == "mount"]
    cases = [r for r in rows if r["case"] != "nominal"]
    assert len({ln.get_marker() for ln in mounts}) == len(mounts) == len(cases)       # one shape per case
    for ln, r in zip(mounts, cases):
        assert tuple(ln.get_xydata()[0]) == (0.0, r["per_side_mps"])
        assert ln.get_label() in legend_texts(ax) and r["case"] in ln.get_label()

"""The figures of ``pyjsb-whirl linear --plot``: V-g/V-f of every mode, and at the open-loop critical speed the
loops (margins) and the root locus of the controller in force."""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from ..jsb.config import Config
from ..linear import analysis, margins
from ..linear.assembly import DEFAULT_AIRFRAME
from . import plots

#: the figures' files, in the order written
FILES = ("vg_vf.png", "loops.png", "root_locus.png")
#: the root locus's gain scales (0: open loop, 1: the gains in force)
LOCUS_SCALES = np.linspace(0.0, 3.0, 31)


def open_loop_critical_speed(cfg: Config, doc: analysis.LinearAnalysis, speeds, open_loop: Callable[[], Config], *,
                             airframe: str = DEFAULT_AIRFRAME) -> float:
    """The open loop's critical speed: ``doc``'s (:func:`pyjsb_whirl.linear.analysis.analyse` of ``cfg``) with
    control off, else the lowest whirl mode's linear prediction of ``open_loop()`` (the configuration with
    control off); the middle of ``speeds`` when there is none."""
    if cfg.options.control == "off":
        v = doc.critical_speed_mps
    else:
        pred = analysis.predictions_for(open_loop(), airframe=airframe)
        v = min(pred.values()) if pred else None
    return v or speeds[len(speeds) // 2]


def write(cfg: Config, doc: analysis.LinearAnalysis, speeds, folder: Path, open_loop: Callable[[], Config], *,
          airframe: str = DEFAULT_AIRFRAME, frequency_axis: str = "hz") -> dict:
    """Write :data:`FILES` into ``folder`` (checked writable by the caller); the document's additions:
    ``margins_at_open_loop_critical_speed`` (its speed, each loop's margins) and ``figures`` (their paths)."""
    plots.vg_vf_figure(doc, folder / "vg_vf.png", whirl_only=False, frequency_axis=frequency_axis)
    v_ol = open_loop_critical_speed(cfg, doc, speeds, open_loop, airframe=airframe)
    m, resp, omega = margins.loops_in_force(cfg, v_ol, airframe=airframe)
    plots.loop_figure(resp, m, omega, folder / "loops.png", v_ol)
    locus = analysis.root_locus(cfg, v_ol, LOCUS_SCALES, airframe=airframe)
    plots.root_locus_figure(locus, folder / "root_locus.png", v_ol)
    return {"margins_at_open_loop_critical_speed": {"speed_mps": v_ol, "loops": m},
            "figures": [str(folder / f) for f in FILES]}

"""The surface loops' return ratios and stability margins, loop at a time, on the descriptor model."""
from __future__ import annotations

import math

import control
import numpy as np

from ..core.descriptor import Descriptor, feedback
from ..jsb import fcs
from ..jsb.config import Config
from .assembly import DEFAULT_AIRFRAME, LinearModel, linearize
from .controllers import controller, rename_outputs

#: the loops' frequencies, rad/s (``pyjsb-whirl linear --plot``)
LOOP_OMEGA = np.logspace(-1, 3.5, 1500)


def loop_gain(model: LinearModel, ctrl: Descriptor, surface: str, omega) -> np.ndarray:
    """Loop-at-a-time return ratio at the surface input ``surface``, the other loops closed.

    The loop is broken at the plant's ``surface`` input: L(j w) is minus the
    response of the controller's ``surface`` command to that input
    (negative-feedback convention, so that the usual gain and phase margins
    of ``control.stability_margins`` apply).
    """
    broken = rename_outputs(ctrl, {surface: surface + "_cmd"})
    sys = feedback(model.plant, broken)
    return -sys.frequency_response(np.asarray(omega, float), surface + "_cmd", surface)


def margins(model: LinearModel, ctrl: Descriptor, omega=None) -> dict:
    """Gain (dB) and phase (deg) margins of each surface loop (loop at a time), with their frequencies.

    Computed by python-control's ``stability_margins`` on the frequency
    response of the descriptor loop (an FRD), so the descriptor form needs
    no conversion.
    """
    omega = np.logspace(-1, 3.5, 3000) if omega is None else np.asarray(omega, float)
    out = {}
    for surface in ctrl.outputs:
        resp = loop_gain(model, ctrl, surface, omega)
        gm, pm, sm, wg, wp, ws = control.stability_margins(control.frd(resp, omega), returnall=False)
        out[surface] = {"gain_margin_db": 20 * math.log10(gm) if gm and math.isfinite(gm) and gm > 0 else None,
                        "phase_margin_deg": pm if math.isfinite(pm) else None,
                        "stability_margin": sm if math.isfinite(sm) else None,
                        "gain_crossover_rad_s": wp if math.isfinite(wp) else None,
                        "phase_crossover_rad_s": wg if math.isfinite(wg) else None}
    return out


def loops_in_force(cfg: Config, speed: float, *, airframe: str = DEFAULT_AIRFRAME, omega=None) -> tuple:
    """The loops of the controller in force (``cfg``'s gains over the system's declared defaults) at ``speed``:
    (:func:`margins`, each surface's :func:`loop_gain` over ``omega``, ``omega``; :data:`LOOP_OMEGA` unless given)."""
    omega = LOOP_OMEGA if omega is None else omega
    model = linearize(cfg, speed, airframe=airframe)
    ctrl = controller(model.sites, {**fcs.declared_defaults(cfg.root), **cfg.gains}, cfg.options.dt, model.speed_mps)
    return margins(model, ctrl, omega), {s: loop_gain(model, ctrl, s, omega) for s in ctrl.outputs}, omega

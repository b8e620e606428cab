"""The Python API: a run, a boundary, a sweep, the linear model, by the names ``--set`` uses.

>>> import pyjsb_whirl as pw
>>> log = pw.simulate(36.0, control="on")              # a time-indexed DataFrame
>>> doc = pw.boundary(model="coupled")                  # every whirl mode's critical speed
>>> df = pw.sweep([34, 36, 38], control=["off"])        # in memory (or out="DIR")
>>> lin = pw.linear([30, 35, 40])                       # eigenvalues of every mode

Settings are the names of ``pyjsb-whirl --set``: nacelle parameters
(``k_theta``), run options (``flow``, ``control``), ``formulation``, and the
controller settings of the FCS system (``aileron.kp``, ``sensor.lag-s``).
Names that are not Python identifiers go in ``settings={...}``; an unknown
name raises :class:`pyjsb_whirl.UserError` (a ``ValueError``).
"""
from __future__ import annotations

import tempfile
from pathlib import Path

from ..core.errors import UserError
from .config import Config, build_config


def config(settings: dict | None = None, params: str | Path | None = None, root: str | Path | None = None,
           script: str | Path | None = None, **kwargs) -> Config:
    """A validated :class:`~pyjsb_whirl.study.config.Config` from settings by name (later wins).

    ``script``: the JSBSim script it runs (the FCS step, for delays and the servo, is its ``<run dt>``).
    """
    merged = {**(settings or {}), **kwargs}
    sets = []
    for name, value in merged.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        sets.append(f"{name}={value}")
    return build_config(str(params) if params else None, sets, root=root, script=script)


def simulate(speed_mps: float | None = None, script: str | Path | None = None, *, settings: dict | None = None,
             params: str | Path | None = None, root: str | Path | None = None, **kwargs):
    """One coupled run: trimmed flight at ``speed_mps`` with the doublet, or a JSBSim ``script``.

    Returns
    -------
    pandas.DataFrame
        Indexed by ``time_s``; the columns of the CSV flight log (every
        nacelle site, the surfaces, the actuator rates). ``attrs`` holds the
        run: ``speed_mps``, ``diverged``, ``reason``, ``trim``, ``options``,
        ``nacelle``, ``settings`` and ``sites``.
    """
    from ..jsb.simulation import simulate_script, simulate_speed
    if (speed_mps is None) == (script is None):
        raise UserError("give a speed or a script (one of them)")
    cfg = config(settings, params, root, script=script, **kwargs)
    if script is not None:
        res = simulate_script(script, cfg.nacelle, cfg.options, cfg.gains, root=cfg.root)
    else:
        res = simulate_speed(float(speed_mps), cfg.nacelle, cfg.options, cfg.gains, root=cfg.root)
    return res.to_frame(index=True)


def boundary(model: str = "coupled", *, settings: dict | None = None, params=None, root=None,
             tol: float = 0.05, **kwargs) -> dict:
    """The critical whirl-flutter speed: ``model`` "coupled" (JSBSim runs, every mode),
    "isolated" (eigenvalues, aircraft fixed) or "linear" (the linear coupled model)."""
    cfg = config(settings, params, root, **kwargs)
    if model == "coupled":
        from .experiment import coupled_boundary
        from .linear import predictions_for
        return coupled_boundary(cfg, tol=tol, predictions=predictions_for(cfg))
    if model == "isolated":
        from ..core.onset import DIVERGENCE, onset          # as the CLI: a slow precession is a divergence too
        r = onset(cfg.nacelle)
        return {"model": "isolated", "critical_speed_mps": r.critical_speed_mps, "frequency_rad_s": r.frequency_rad_s,
                "mode": r.mode, "kind": "divergence" if r.mode == DIVERGENCE else "flutter"}
    if model == "linear":
        from .linear import analyse
        from ..jsb.fdm import TRIM_SPEED_RANGE_MPS
        lo, hi = TRIM_SPEED_RANGE_MPS
        doc = analyse(cfg, [lo + i * (hi - lo) / 50 for i in range(51)])
        return {k: v for k, v in doc.items() if not k.startswith("_")}
    raise UserError(f"unknown model '{model}'; valid models: coupled, isolated, linear")


def sweep(speeds, control=("off", "on"), *, out: str | Path | None = None, workers: int = 1,
          settings: dict | None = None, params=None, root=None, progress: bool = False, **kwargs):
    """Coupled runs over ``speeds`` (m/s) and ``control`` settings; the rows as a DataFrame.

    With ``out`` the rows are kept in ``out/sweep.csv`` (resumable, as the
    CLI's); without, in a temporary folder that is removed afterwards.
    """
    from .sweep import sweep as run_sweep
    cfg = config(settings, params, root, **kwargs)
    if out is not None:
        return run_sweep(cfg, speeds, control, out, workers=workers, progress=progress)
    with tempfile.TemporaryDirectory() as d:
        df = run_sweep(cfg, speeds, control, d, workers=workers, progress=progress)
        df.attrs["sweep"].pop("path", None)
        return df


def linear(speeds, *, settings: dict | None = None, params=None, root=None, **kwargs) -> dict:
    """The linear coupled model over ``speeds``: every mode named and tracked, each one's critical speed.

    Returns the document of ``pyjsb-whirl linear --json`` plus ``"models"``:
    the open-loop :class:`~pyjsb_whirl.core.descriptor.Descriptor` at each speed.
    """
    from .linear import analyse
    cfg = config(settings, params, root, **kwargs)
    doc = analyse(cfg, speeds)
    doc["models"] = [m.plant for m in doc.pop("_models")]
    doc.pop("_tables")
    doc.pop("_tracks")
    return doc

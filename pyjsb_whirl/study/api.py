"""The Python API: a run, a boundary, a sweep, the linear model, by the names ``--set`` uses.

>>> import pyjsb_whirl as pw
>>> log = pw.simulate(36.0, control="on")              # a time-indexed DataFrame
>>> doc = pw.boundary(model="coupled")                  # every whirl mode's critical speed
>>> df = pw.sweep([34, 36, 38], control=["off"])        # in memory (or out="DIR")
>>> lin = pw.linear([30, 35, 40])                       # eigenvalues of every mode
>>> m = pw.stability_map("k_theta=3:12:0.5", "k_psi=3:12:0.5")   # critical speed over two settings
>>> c = pw.campbell("50:1500:10")                       # whirl modes against rotor speed

Settings are the names of ``pyjsb-whirl --set``: nacelle parameters
(``k_theta``), run options (``flow``, ``control``), ``formulation``, and the
controller settings of the FCS system (``aileron.kp``, ``sensor.lag-s``).
Names that are not Python identifiers go in ``settings={...}``; an unknown
name raises :class:`pyjsb_whirl.UserError` (a ``ValueError``).
"""
from __future__ import annotations

import math
import numbers
import tempfile
from pathlib import Path

from ..core.errors import UserError
from . import settings as honoured
from ..jsb.config import Config
from .config import build_config


def config(settings: dict | None = None, params: str | Path | None = None, root: str | Path | None = None,
           script: str | Path | None = None, **kwargs) -> Config:
    """A validated :class:`~pyjsb_whirl.jsb.config.Config` from settings by name (later wins).

    ``script``: the JSBSim script it runs (the FCS step, for delays and the servo, is its ``<run dt>``).
    """
    return build_config(None if params is None else str(params), _sets(settings, kwargs), root=root, script=script)


def _sets(settings: dict | None, kwargs: dict) -> list[str]:
    """Settings by name as ``--set`` items (later wins; booleans as true/false)."""
    sets = []
    for name, value in {**(settings or {}), **kwargs}.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        sets.append(f"{name}={value}")
    return sets


def simulate(speed_mps: float | None = None, script: str | Path | None = None, *, settings: dict | None = None,
             params: str | Path | None = None, root: str | Path | None = None, **kwargs):
    """One coupled run: trimmed flight at ``speed_mps`` with the doublet, or a JSBSim ``script``.

    Parameters
    ----------
    speed_mps : float, optional
        True airspeed of the trimmed level flight, m/s.
    script : path, optional
        A JSBSim script. A path that exists relative to the working folder
        (or an absolute one) is used as it is; otherwise it is looked up in
        the JSBSim root (``root``, default the one the package ships), so
        that ``script="scripts/whirl12_v50.xml"`` runs the shipped script
        from any folder.
    settings, params, root, **kwargs
        As :func:`config`.

    Returns
    -------
    pandas.DataFrame
        Indexed by ``time_s``; the columns of the CSV flight log (every
        nacelle site, the surfaces, the actuator rates). ``attrs`` holds the
        run (:meth:`pyjsb_whirl.jsb.simulation.RunResult.to_frame`):

        * ``speed_mps`` - the commanded (speed) or trimmed (script) airspeed, m/s;
        * ``diverged``, ``reason`` - whether the run stopped at the amplitude bound, and why;
        * ``outcome`` - what the response did after its disturbances
          (:func:`pyjsb_whirl.ident.analysis.run_outcome`: "decays", "limit-cycle" or
          "diverges", its growth rate, amplitudes, time on the rate limit);
        * ``trim`` - the trimmed state;
        * ``options`` - the run options (:class:`~pyjsb_whirl.core.options.RunOptions`, as a dict);
        * ``nacelle`` - the nacelle parameters;
        * ``settings`` - the controller settings given;
        * ``sites`` - the nacelle sites, left to right;
        * ``meta`` - the log's metadata (what ``write_csv`` puts beside the CSV).

        A script run takes its step, end time and doublet from the script:
        ``dt``, ``t_end``, ``altitude_m`` and ``doublet_*`` are refused with it.
    """
    from ..jsb.simulation import simulate_script, simulate_speed
    if (speed_mps is None) == (script is None):
        raise UserError("give a speed or a script (one of them)")
    cfg = config(settings, params, root, script=script, **kwargs)
    honoured.for_control_off(cfg)
    if script is not None:
        res = simulate_script(script, cfg.nacelle, cfg.options, cfg.gains, root=cfg.root)
    else:
        res = simulate_speed(float(speed_mps), cfg.nacelle, cfg.options, cfg.gains, root=cfg.root)
    return res.to_frame(index=True)


def boundary(model: str = "coupled", *, settings: dict | None = None, params=None, root=None,
             tol: float | None = None, qualify: str | None = None, workers: int = 1, dt_levels: int | None = None,
             identification: str | None = None, **kwargs) -> dict:
    """The critical whirl-flutter speed: ``model`` "coupled" (JSBSim runs, every mode),
    "isolated" (eigenvalues, aircraft fixed) or "linear" (the linear coupled model).

    ``qualify`` (coupled only): a disturbance spec (:data:`pyjsb_whirl.study.qualify.SPECS`,
    e.g. "moderate"); the document then also holds ``qualified_critical_speed_mps``, the
    disturbance that sets it (``qualified_by``) and the ``qualification`` (as
    ``pyjsb-whirl flutter --model coupled --qualify SPEC --json``), run in ``workers`` processes.
    ``tol``: the coupled search's final bracket, m/s (default 0.05). ``dt_levels`` (coupled only):
    halvings of dt at each mode's crossing for its discretisation error (``dt_error_estimate_pct``,
    ``critical_speed_extrapolated_mps``; :mod:`pyjsb_whirl.study.convergence`; default
    ``convergence.DEFAULT_LEVELS``, 0: none), as ``flutter --model coupled --dt-levels N``.
    ``identification`` (coupled only): "coordinates" (default) or "modal-filter"
    (:data:`pyjsb_whirl.study.experiment.IDENTIFICATIONS`), as ``--identification``.

    Returns the document as a plain dict, JSON-ready (``json.dump`` takes it) and indexed by the
    keys ``--json`` prints, whichever model made it: the coupled model's is
    :meth:`pyjsb_whirl.study.results.CoupledBoundary.to_dict`, the linear model's
    :meth:`pyjsb_whirl.linear.analysis.LinearAnalysis.to_dict` (the typed results are those of
    :func:`pyjsb_whirl.study.experiment.coupled_boundary` and :func:`pyjsb_whirl.linear.analysis.analyse`).
    """
    from ..ident.boundary import check_tol
    from ..core.processes import check_workers
    cfg = config(settings, params, root, **kwargs)
    if model not in ("coupled", "isolated", "linear"):
        raise UserError(f"unknown model '{model}'; valid models: coupled, isolated, linear")
    if model != "coupled" and (qualify is not None or workers != 1 or tol is not None or dt_levels is not None
                               or identification is not None):
        raise UserError(f"tol, qualify, workers, dt_levels and identification are not used by the {model} model: "
                        f"they shape the coupled aircraft's JSBSim search; use model='coupled'")
    if model == "coupled":
        from .experiment import coupled_boundary
        from ..linear.analysis import predictions_for
        from .convergence import DEFAULT_LEVELS, check_levels
        tol = check_tol(0.05 if tol is None else tol)
        levels = check_levels(DEFAULT_LEVELS if dt_levels is None else dt_levels)
        check_workers(workers)
        honoured.for_control_off(cfg)
        if qualify is not None:
            from .qualify import qualified_speed, spec_cases
            spec_cases(qualify)
        from .experiment import check_identification
        ident = check_identification("coordinates" if identification is None else identification)
        b = coupled_boundary(cfg, tol=tol, predictions=predictions_for(cfg), dt_levels=levels, identification=ident)
        if qualify is not None:
            b = b.qualified(qualified_speed(cfg, qualify, upper=b.critical_speed_mps, workers=workers))
        return b.to_dict()
    if model == "isolated":
        honoured.for_isolated(cfg, None, None)
        from ..core.onset import DIVERGENCE, onset          # as the CLI: a slow precession is a divergence too
        r = onset(cfg.nacelle)
        return {"model": "isolated", "critical_speed_mps": r.critical_speed_mps, "frequency_rad_s": r.frequency_rad_s,
                "mode": r.mode, "kind": "divergence" if r.mode == DIVERGENCE else "flutter"}
    if model == "linear":
        from ..linear.analysis import analyse
        from ..jsb.fdm import TRIM_SPEED_RANGE_MPS
        honoured.for_linear(cfg)
        lo, hi = TRIM_SPEED_RANGE_MPS
        return analyse(cfg, [lo + i * (hi - lo) / 50 for i in range(51)]).to_dict()


def envelope(speeds, disturbance: str = "gust", *, settings: dict | None = None, params=None, root=None,
             workers: int = 1, **kwargs) -> dict:
    """Per speed, the largest ``disturbance`` ("gust", "turbulence", "offset", "doublet") survived,
    bracketed to 5 %, and the limit cycles met: the document of ``pyjsb-whirl envelope --json``."""
    from .envelope import envelope_for
    from ..core.processes import check_workers
    speeds = _speed_list(speeds)
    check_workers(workers)
    cfg = config(settings, params, root, **kwargs)
    honoured.for_control_off(cfg)
    return envelope_for(cfg, speeds, disturbance, workers)


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _speed_list(speeds, least: int = 1) -> list[float]:
    """Speeds, m/s: one number, or a non-empty iterable of finite numbers (not a string: "38,39" was taken
    character by character), at least ``least`` distinct, each in the trim range; sorted."""
    from .sweep import check_speeds
    if isinstance(speeds, (str, bytes)):
        raise UserError(f"speeds must be numbers (a list, or one number), got the string {speeds!r}")
    if _is_number(speeds):
        speeds = [speeds]
    try:
        out = list(speeds)
    except TypeError:
        raise UserError(f"speeds must be numbers (a list, or one number), got {speeds!r}") from None
    if not out or not all(_is_number(v) and math.isfinite(v) for v in out):
        raise UserError(f"speeds must be a non-empty list of numbers (finite, m/s), got {speeds!r}")
    out = check_speeds(out)
    if len(out) < least:
        raise UserError(f"speeds must hold at least {least} different speeds to follow the modes, got {speeds!r}")
    return out


def _out_folder(out):
    """``out``, refused when it is an empty path (it would be the current folder)."""
    if out is not None and not str(out).strip():
        raise UserError("out is an empty path; give a folder (or leave it out to keep the rows in memory)")
    return out


def sweep(speeds, control=("off", "on"), *, out: str | Path | None = None, workers: int = 1,
          settings: dict | None = None, params=None, root=None, progress: bool = False, **kwargs):
    """Coupled runs over ``speeds`` (m/s) and ``control`` settings; the rows as a DataFrame.

    With ``out`` the rows are kept in ``out/sweep.csv`` (resumable, as the
    CLI's); without, in a temporary folder that is removed afterwards.
    """
    from .sweep import parse_controls, sweep as run_sweep
    speeds = _speed_list(speeds)
    out = _out_folder(out)
    cfg = config(settings, params, root, **kwargs)
    control = parse_controls(control)
    if control == ["off"]:
        honoured.for_control_off(cfg)
    if out is not None:
        return run_sweep(cfg, speeds, control, out, workers=workers, progress=progress)
    with tempfile.TemporaryDirectory() as d:
        df = run_sweep(cfg, speeds, control, d, workers=workers, progress=progress)
        df.attrs["sweep"].pop("path", None)
        return df


def linear(speeds, *, settings: dict | None = None, params=None, root=None, export: str | Path | None = None,
           **kwargs) -> dict:
    """The linear coupled model over ``speeds``: every mode named and tracked, each one's critical speed.

    Returns the document of ``pyjsb-whirl linear --json`` as a plain dict
    (:meth:`pyjsb_whirl.linear.analysis.LinearAnalysis.to_dict`) plus ``"models"``:
    the open-loop :class:`~pyjsb_whirl.core.descriptor.Descriptor` at each speed
    (``model.to_statespace()`` gives it as a python-control ``StateSpace``). The
    typed result, with the mode tables and tracks, is
    :func:`pyjsb_whirl.linear.analysis.analyse`'s.
    ``export``: a ``.mat`` or ``.npz`` file to write the analysed system to at
    every speed, as ``pyjsb-whirl linear --export`` (:mod:`pyjsb_whirl.linear.linear_export`).
    """
    from ..linear.analysis import analyse, analysed_systems
    speeds = _speed_list(speeds, least=2)
    cfg = config(settings, params, root, **kwargs)
    honoured.for_linear(cfg)
    if export is not None:
        from ..linear.linear_export import check_export, write_export
        check_export(export)
    res = analyse(cfg, speeds)
    if export is not None:
        write_export(export, res.grid_speeds, analysed_systems(cfg, res), cfg.options.control)
    return {**res.to_dict(), "models": [m.plant for m in res.models]}


def _grid_config(settings, params, root, control, model, kwargs):
    from .config import build_config as build
    from .grids import controller_scope
    sets = _sets(settings, kwargs)
    params = None if params is None else str(params)
    return build(params, sets, root=root, control=control, controller=controller_scope(model)), params, sets


def stability_map(x, y, *, model: str = "isolated", control: str | None = None, workers: int = 1,
                  max_points: int | None = None, airframe: str | None = None, out: str | Path | None = None,
                  settings: dict | None = None, params=None, root=None, **kwargs):
    """The critical whirl-flutter speed over a grid of two settings, as ``pyjsb-whirl map``.

    Parameters
    ----------
    x, y : str or tuple
        ``"NAME=START:STOP:STEP"`` or ``(NAME, START, STOP, STEP)``; NAME a
        ``--set`` name, or names joined by ``+`` set together
        (``"k_theta+k_psi=2:12:0.5"``).
    model : {"isolated", "coupled"}
        The isolated nacelle (eigenvalues, milliseconds a point) or the linear
        model of the whole aircraft (seconds a point).
    control : {"off", "on"}, optional
        Coupled: the loop closed by the controller in force.
    workers, max_points, airframe, out
        As the command's ``--workers``, ``--max-points``, ``--airframe``,
        ``--out`` (figure, table, document in that folder).
    settings, params, root, **kwargs
        The nominal configuration, as :func:`config`.

    Returns
    -------
    pyjsb_whirl.study.stability_map.StabilityMap
        ``critical_speed_mps`` (rows: y), ``frequency_rad_s``, ``mode``,
        ``status``, ``nominal``; ``to_frame()`` one row a point,
        ``to_dict()`` the document ``--json`` prints.
    """
    from .stability_map import stability_map as run
    base, params, sets = _grid_config(settings, params, root, control, model, kwargs)
    return run(base, x, y, model=model, control=control, workers=workers, max_points=max_points, airframe=airframe,
               params=params, sets=sets, root=root, out=_out_folder(out))


def campbell(omega, speed: float | None = None, *, model: str = "isolated", control: str | None = None,
             workers: int = 1, max_points: int | None = None, airframe: str | None = None,
             out: str | Path | None = None, settings: dict | None = None, params=None, root=None, **kwargs):
    """The whirl modes' frequencies and damping against the rotor speed, as ``pyjsb-whirl campbell``.

    Parameters
    ----------
    omega : str or tuple
        Rotor speeds, ``"START:STOP:STEP"`` or ``(START, STOP, STEP)``, rad/s.
    speed : float, optional
        Airspeed, m/s; default the isolated nacelle's critical speed.
    model, control, workers, max_points, airframe, out, settings, params, root, **kwargs
        As :func:`stability_map`.

    Returns
    -------
    pyjsb_whirl.study.campbell.CampbellDiagram
        ``modes`` (name -> eigenvalues at each rotor speed), ``crossings``
        (n/rev), ``critical`` (the rotor speed where the damping crosses
        zero); ``to_frame()``, ``to_dict()``.
    """
    from .campbell import campbell as run
    base, params, sets = _grid_config(settings, params, root, control, model, kwargs)
    return run(base, omega, speed, model=model, control=control, workers=workers, max_points=max_points,
               airframe=airframe, params=params, sets=sets, root=root, out=_out_folder(out))

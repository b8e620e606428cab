"""The linear model against airspeed: every mode's eigenvalues over a speed grid, each one's critical speed.

:func:`analyse` linearises over a grid (:func:`pyjsb_whirl.linear.assembly.linearize`),
closes the loop where the controller is on (:mod:`pyjsb_whirl.linear.controllers`),
names and tracks the modes (:mod:`pyjsb_whirl.linear.modes`) and refines each
crossing by Brent's method, into a :class:`LinearAnalysis`; :func:`aircraft_critical_speed` searches the trim
range for the aircraft's boundary, :func:`predict` and :func:`predictions_for`
give the JSBSim search its start, :func:`root_locus` moves the gains.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..core.descriptor import Descriptor
from ..core.errors import UserError
from ..jsb import fcs
from ..jsb.config import Config
from ..jsb.coupling import MODES
from .assembly import DEFAULT_AIRFRAME, LinearModel, linearize
from .controllers import closed_loop, controller, gain_names_in_force, scaled_settings
from .modes import NEUTRAL_1_S, _mac, mode_table, track


@dataclass(frozen=True)
class LinearAnalysis:
    """The linear model over a grid of speeds (:func:`analyse`): every mode tracked, each one's critical speed.

    Attributes
    ----------
    control : {"off", "on"}
        Open loop, or closed by the controller in force.
    critical_speed_mps : float or None
        The lowest speed where a mode the controller answers for becomes unstable (not the pilot's
        slow modes, :data:`PILOT_1_S`); None where none does in the grid.
    critical_mode : str or None
        That mode: a whirl mode's symmetry, else the mode's name.
    whirl_critical_speed_mps, whirl_critical_mode : float or None, str or None
        The lowest whirl mode's crossing and its symmetry (or name).
    modes : list of dict
        Per tracked mode: ``name``, ``symmetry`` (None for the airframe's), ``critical_speed_mps``
        and ``frequency_rad_s`` there (None: no crossing), in the order of ``tracks``.
    other_instabilities : list of dict
        Every non-whirl crossing: ``name``, ``critical_speed_mps``, ``magnitude_1_s`` (|eigenvalue|
        there) and ``left_to_pilot``.
    speeds : list of dict
        Per grid speed (ascending): ``speed_mps`` and ``eigenvalues``, each tracked mode's ``mode``,
        ``symmetry``, ``real``, ``imag`` (1/s) and ``damping_ratio``.
    tables : list of list of dict
        Per grid speed, the mode table (:func:`pyjsb_whirl.linear.modes.mode_table`: eigenvalue,
        eigenvector, name, kind, frequency, damping ratio of each mode).
    tracks : list of list of int or None
        Per mode (as ``modes``), its row in each speed's table (None where the track has no row).
    models : list of LinearModel
        Per grid speed, the open-loop model (:class:`pyjsb_whirl.linear.assembly.LinearModel`).

    :meth:`to_dict` is the JSON document (``pyjsb-whirl linear --json``): every field but the
    tables, tracks and models, which hold arrays and objects JSON has no form for.
    """

    control: str
    critical_speed_mps: float | None
    critical_mode: str | None
    whirl_critical_speed_mps: float | None
    whirl_critical_mode: str | None
    modes: list
    other_instabilities: list
    speeds: list
    tables: list = field(default_factory=list, repr=False)
    tracks: list = field(default_factory=list, repr=False)
    models: list = field(default_factory=list, repr=False)

    @property
    def grid_speeds(self) -> list[float]:
        """The grid speeds analysed, m/s, ascending."""
        return [s["speed_mps"] for s in self.speeds]

    def to_dict(self) -> dict:
        """The JSON-ready document: ``model`` ("linear"), ``control``, the critical speeds and modes,
        ``modes``, ``other_instabilities``, ``speeds``."""
        return {"model": "linear", "control": self.control,
                "critical_speed_mps": self.critical_speed_mps, "critical_mode": self.critical_mode,
                "whirl_critical_speed_mps": self.whirl_critical_speed_mps,
                "whirl_critical_mode": self.whirl_critical_mode,
                "modes": self.modes, "other_instabilities": self.other_instabilities, "speeds": self.speeds}


#: an instability slower than this (1/s; time constant above 2 s) is the pilot's to fly (phugoid, spiral,
#: heading), not the controller's to avoid; anything faster sets the aircraft's critical speed (issue 18)
PILOT_1_S = 0.5


def _magnitude_at(mode: dict, speeds, tables) -> float:
    """|eigenvalue| (1/s) of a tracked mode where its real part crosses zero (linear between grid speeds)."""
    t, vc = mode["track"], mode["critical_speed_mps"]
    k = next((i for i in range(1, len(speeds)) if speeds[i - 1] <= vc <= speeds[i]
              and t[i] is not None and t[i - 1] is not None), None)
    if k is None:
        i = min(range(len(speeds)), key=lambda i: abs(speeds[i] - vc) if t[i] is not None else math.inf)
        return abs(tables[i][t[i]]["eigenvalue"])
    f = (vc - speeds[k - 1]) / (speeds[k] - speeds[k - 1]) if speeds[k] > speeds[k - 1] else 0.0
    a, b = abs(tables[k - 1][t[k - 1]]["eigenvalue"]), abs(tables[k][t[k]]["eigenvalue"])
    return float(a + f * (b - a))


def system_at(cfg: Config, speed: float, settings: dict | None = None, *, airframe: str = DEFAULT_AIRFRAME):
    """The model at ``speed``, the system to analyse (open loop, or closed by the paper's
    controller) and the controller's own poles (``airframe``: as :func:`~pyjsb_whirl.linear.assembly.linearize`)."""
    return _system_of(cfg, linearize(cfg, speed, settings, airframe=airframe), settings)


def _system_of(cfg: Config, model: LinearModel, settings: dict | None = None):
    """(model, the system to analyse, the controller's poles) for a model of :func:`linearize`."""
    if cfg.options.control == "on":
        merged = {**fcs.declared_defaults(cfg.root), **cfg.gains, **(settings or {})}
        ctrl = controller(model.sites, merged, cfg.options.dt, model.speed_mps)
        return model, closed_loop(model, ctrl), np.linalg.eigvals(ctrl.A) if ctrl.A.size else ()
    return model, model.plant, ()


def analysed_systems(cfg: Config, doc: LinearAnalysis, settings: dict | None = None) -> list[Descriptor]:
    """The system whose eigenvalues :func:`analyse` reports, at each of its grid speeds: the open-loop
    plant, or with ``control`` on the loop closed by the controller in force (as :func:`system_at`)."""
    return [_system_of(cfg, model, settings)[1] for model in doc.models]


def table_at(cfg: Config, speed: float, settings: dict | None = None, *, airframe: str = DEFAULT_AIRFRAME):
    model, system, poles = system_at(cfg, speed, settings, airframe=airframe)
    return model, system, mode_table(model, system, poles)


def _crossing(speeds, values):
    """First speed where ``values`` goes from negative to >= 0 (linear interpolation), else None."""
    for i in range(1, len(speeds)):
        a, b = values[i - 1], values[i]
        if a is not None and b is not None and a < 0 <= b:
            return speeds[i - 1] + (speeds[i] - speeds[i - 1]) * (-a) / (b - a), i
    return None, None


#: grid speeds per worker process below which :func:`analyse` (``workers=None``) stays in this process: a
#: forked worker starts in about 20 ms, one linearisation takes about 0.1 s
SPEEDS_PER_WORKER = 8


def analysis_workers(n_speeds: int) -> int:
    """How many processes :func:`analyse` uses by default for ``n_speeds`` grid speeds.

    One per usable CPU, at most one per :data:`SPEEDS_PER_WORKER` speeds, where
    workers can be forked (:func:`~pyjsb_whirl.core.processes.resolve_start_method`:
    Linux, this process running one thread and one BLAS thread) and this
    process is not itself a worker (a sweep's, a Dask cluster's); otherwise 1
    (in this process: a spawned worker spends about 1 s importing, and a
    calling script would need the ``__main__`` guard).
    """
    from ..core.processes import is_worker_process, resolve_start_method, usable_cpus
    if is_worker_process() or resolve_start_method() != "fork":
        return 1
    return max(1, min(usable_cpus(), n_speeds // SPEEDS_PER_WORKER))


def _grid_table(cfg: Config, speed: float, settings, airframe: str = DEFAULT_AIRFRAME):
    """One grid speed of :func:`analyse`: the model and its mode table."""
    model, _, table = table_at(cfg, speed, settings, airframe=airframe)
    return model, table


#: sub-brackets :func:`_refined_crossing` follows a mode through when Brent's method cannot, and how often
REFINE_SUBSTEPS = 4
REFINE_DEPTH = 3


def _refined_crossing(cfg: Config, settings, lo: float, hi: float, vec0, tol: float,
                      airframe: str = DEFAULT_AIRFRAME, depth: int = 0):
    """Brent's method on the real part of the mode nearest ``vec0`` (MAC) between ``lo`` and ``hi``:
    (speed, frequency), either None where it failed (as :func:`analyse` documents).

    Where two modes veer within the bracket (the closed loop's backward whirls at 41 and 43 rad/s near
    48.8 m/s), the mode nearest ``vec0`` at ``hi`` may be the other one: no sign change for Brent's
    method, or a root at the jump between them (its real part far from zero). The bracket is then cut
    into :data:`REFINE_SUBSTEPS` parts, the mode followed through them by MAC from one to the next,
    and the first part where its real part changes sign refined the same way (:data:`REFINE_DEPTH`
    times at most); before, the crossing was left to the grid's linear interpolation (48.99 for 48.83
    m/s on a 2 m/s grid).
    """
    tables = {}                     # by speed: Brent's method starts at the ends evaluated here

    def nearest(v, ref):
        if v not in tables:
            tables[v] = table_at(cfg, v, settings, airframe=airframe)[2]
        tab = tables[v]
        return max(tab, key=lambda e: _mac(e["vector"], ref) if len(e["vector"]) == len(ref) else 0)

    def real_at(v):
        real_at.last = nearest(v, vec0)
        return real_at.last["eigenvalue"].real

    try:
        f_lo, f_hi = real_at(lo), real_at(hi)
        vc = brentq(real_at, lo, hi, xtol=tol)
        # a true root: |f| within a few secant slopes times tol; a jump between modes: far more
        if abs(real_at(vc)) <= 10.0 * tol * (abs(f_lo) + abs(f_hi)) / (hi - lo):
            return vc, real_at.last["frequency_rad_s"]
    except ValueError:
        pass
    if depth >= REFINE_DEPTH:
        return None, None
    speeds = np.linspace(lo, hi, REFINE_SUBSTEPS + 1)
    ref, prev = vec0, None
    for a, b in zip(speeds[:-1], speeds[1:]):
        e_a = nearest(a, ref) if prev is None else prev
        e_b = nearest(b, e_a["vector"])
        if e_a["eigenvalue"].real < 0 <= e_b["eigenvalue"].real:
            return _refined_crossing(cfg, settings, float(a), float(b), e_a["vector"], tol, airframe, depth + 1)
        ref, prev = e_b["vector"], e_b
    return None, None


def analyse(cfg: Config, speeds, settings: dict | None = None, refine: bool = True, tol: float = 1e-3,
            workers: int | None = None, *, airframe: str = DEFAULT_AIRFRAME) -> LinearAnalysis:
    """Eigenvalues of every mode against airspeed, tracked and named; each mode's critical speed.

    The aircraft's critical speed (``critical_speed_mps``, ``critical_mode``) is the lowest speed where
    any mode becomes unstable, but for the slow flight-dynamics modes a pilot flies (phugoid, spiral,
    heading): a mode whose eigenvalue is slower than :data:`PILOT_1_S` (a time constant above 2 s) where
    it crosses zero is left to the pilot. Every non-whirl crossing is listed in ``other_instabilities``
    with its magnitude and whether it was left to the pilot; the lowest whirl crossing alone is
    ``whirl_critical_speed_mps`` (``whirl_critical_mode``).

    Each whirl mode's critical speed is refined, where its real part crosses
    zero between two grid speeds, by Brent's method on the real part of the
    eigenvalue nearest it (by eigenvector continuity) to ``tol`` m/s.

    The speeds (and the refinements, one mode per task) are linearised in
    ``workers`` processes (default :func:`analysis_workers`; 1: in this
    process); each is the same computation wherever it runs, so the document
    does not depend on ``workers``. ``airframe``: how the airframe block is linearised
    (:data:`pyjsb_whirl.linear.assembly.AIRFRAME_METHODS`), carried in each worker's task.
    """
    from ..core.processes import check_workers, ordered_map, worker_pool
    speeds = sorted(float(v) for v in speeds)
    workers = analysis_workers(len(speeds)) if workers is None else check_workers(workers)
    with worker_pool(min(workers, max(len(speeds), 1))) as pool:
        def each(fn, tasks):
            return ordered_map(pool, fn, tasks)

        grid = each(_grid_table, [(cfg, v, settings, airframe) for v in speeds])
        models = [m for m, _ in grid]
        tables = [t for _, t in grid]
        tracks = track(tables)
        crossings = []
        for t in tracks:
            first = next(k for k, j in enumerate(t) if j is not None)
            reals = [tables[k][j]["eigenvalue"].real if j is not None else None for k, j in enumerate(t)]
            mags = [abs(tables[k][j]["eigenvalue"]) for k, j in enumerate(t) if j is not None]
            vc, i = _crossing(speeds, reals) if max(mags) > NEUTRAL_1_S else (None, None)
            crossings.append((tables[first][t[first]], vc, i))
        todo = [k for k, (base, vc, i) in enumerate(crossings) if vc is not None and refine and base["kind"] == "whirl"]
        refined = dict(zip(todo, each(_refined_crossing, [
            (cfg, settings, speeds[crossings[k][2] - 1], speeds[crossings[k][2]],
             tables[crossings[k][2] - 1][tracks[k][crossings[k][2] - 1]]["vector"], tol, airframe) for k in todo])))
    modes = []
    for k, (t, (base, vc, i)) in enumerate(zip(tracks, crossings)):
        freq = None
        if vc is not None:
            j0, j1 = t[i - 1], t[i]
            if k in refined:
                rvc, rfreq = refined[k]
                if rvc is not None:
                    vc, freq = rvc, rfreq
            if freq is None:
                f0, f1 = tables[i - 1][j0]["frequency_rad_s"], tables[i][j1]["frequency_rad_s"]
                frac = (vc - speeds[i - 1]) / (speeds[i] - speeds[i - 1])
                freq = f0 + frac * (f1 - f0)
        modes.append({"name": base["name"], "symmetry": base.get("symmetry"), "kind": base["kind"],
                      "critical_speed_mps": vc, "frequency_rad_s": freq, "track": t})
    whirl = [m for m in modes if m["critical_speed_mps"] is not None and m["kind"] == "whirl"]
    low_whirl = min(whirl, key=lambda m: m["critical_speed_mps"]) if whirl else None
    others, counted = [], list(whirl)
    for m in modes:
        if m["critical_speed_mps"] is None or m["kind"] == "whirl":
            continue
        mag = _magnitude_at(m, speeds, tables)
        others.append({"name": m["name"], "critical_speed_mps": m["critical_speed_mps"], "magnitude_1_s": mag,
                       "left_to_pilot": mag < PILOT_1_S})
        if mag >= PILOT_1_S:
            counted.append(m)
    low = min(counted, key=lambda m: m["critical_speed_mps"]) if counted else None
    per_speed = []
    for k, v in enumerate(speeds):
        eig = []
        for m in modes:
            j = m["track"][k]
            if j is None:
                continue
            lam = tables[k][j]["eigenvalue"]
            eig.append({"mode": m["name"], "symmetry": m["symmetry"], "real": lam.real, "imag": lam.imag,
                        "damping_ratio": tables[k][j]["damping_ratio"]})
        per_speed.append({"speed_mps": v, "eigenvalues": eig})
    return LinearAnalysis(
        control=cfg.options.control,
        critical_speed_mps=low["critical_speed_mps"] if low else None,
        critical_mode=((low["symmetry"] if low["kind"] == "whirl" else None) or low["name"]) if low else None,
        whirl_critical_speed_mps=low_whirl["critical_speed_mps"] if low_whirl else None,
        whirl_critical_mode=low_whirl["symmetry"] or low_whirl["name"] if low_whirl else None,
        modes=[{k: m[k] for k in ("name", "symmetry", "critical_speed_mps", "frequency_rad_s")} for m in modes],
        other_instabilities=others, speeds=per_speed, tables=tables, tracks=tracks, models=models)


def predict(cfg: Config, around: float, half_width: float = 6.0, step: float = 2.0, tol: float = 0.01, *,
            airframe: str = DEFAULT_AIRFRAME) -> dict:
    """The linear model's critical speed of each whirl mode near ``around`` (m/s): a coarse grid,
    then Brent's method on the crossing (:func:`analyse`); mode -> speed."""
    from ..jsb.fdm import TRIM_SPEED_RANGE_MPS
    lo, hi = TRIM_SPEED_RANGE_MPS
    grid = [v for v in np.arange(around - half_width, around + half_width + 1e-9, step) if lo <= v <= hi]
    return whirl_predictions(analyse(cfg, grid, tol=tol, airframe=airframe))


def predictions_for(cfg: Config, *, airframe: str = DEFAULT_AIRFRAME) -> dict | None:
    """The linear model's prediction of each whirl mode's critical speed, to start the JSBSim search
    (:func:`pyjsb_whirl.study.experiment.coupled_boundary`); None when the nacelle has no whirl flutter."""
    from ..core.onset import DIVERGENCE, onset
    iso = onset(cfg.nacelle)
    if iso.mode == DIVERGENCE:
        return None
    return predict(cfg, iso.critical_speed_mps, half_width=12.0 if cfg.options.control == "on" else 6.0,
                   airframe=airframe)


#: half-width of :func:`aircraft_critical_speed`'s first window around the isolated speed, m/s
#: (as :func:`predictions_for`: the controller moves the boundary further)
WINDOW_HALF_WIDTH_MPS = {"off": 6.0, "on": 12.0}


#: windows :func:`aircraft_critical_speed` may look through before it gives up (the trim range takes 3-4)
MAX_WINDOWS = 8


def _whirl_real_max(table) -> float:
    """The largest real part among the nacelles' modes of one :func:`mode_table` (named at that speed: a
    track keeps the name of the speed where it began, which depends on the grid)."""
    return max((e["eigenvalue"].real for e in table if e["kind"] == "whirl"), default=-math.inf)


def aircraft_critical_speed(cfg: Config, tol: float = 0.01, step: float = 2.0, *,
                            airframe: str = DEFAULT_AIRFRAME) -> dict:
    """The linear model's critical speed of the whole aircraft (its lowest whirl mode) in the trim range.

    The boundary search of ``pyjsb-whirl linear`` (:func:`analyse`: modes
    tracked over a grid of ``step`` m/s, each whirl crossing refined by
    Brent's method to ``tol`` m/s) over a window around the isolated
    nacelle's critical speed (:data:`WINDOW_HALF_WIDTH_MPS`). Whether the
    window holds the boundary is read from the eigenvalues themselves, not
    from the tracks: the first grid speed at which a nacelle mode's real part
    is >= 0. The window moves down while that is its lowest speed, and up
    while there is none, within the trim range
    (:data:`pyjsb_whirl.jsb.fdm.TRIM_SPEED_RANGE_MPS`). The crossing
    :func:`analyse` refined is taken when it lies in that grid step. Where
    tracking lost the mode (the closed loop's whirls veer), Brent's method
    runs on the largest real part of the nacelle modes over that step, a
    continuous function whose first zero is the boundary.

    Returns
    -------
    dict
        ``critical_speed_mps``, ``frequency_rad_s`` and ``critical_mode``
        (the whirl mode's symmetry), None where there is none, with
        ``status`` saying why ("ok"; "unstable at 30 m/s, the bottom of the
        trim range"; "stable up to 80 m/s"; the isolated nacelle's static
        divergence); ``modes``: each whirl symmetry's lowest critical speed
        found by the tracks (:func:`whirl_predictions`); ``linearisations``:
        the grid speeds analysed (refinements not counted).
    """
    from ..core.onset import DIVERGENCE, onset
    from ..jsb.fdm import TRIM_SPEED_RANGE_MPS
    lo, hi = TRIM_SPEED_RANGE_MPS
    out = {"critical_speed_mps": None, "frequency_rad_s": None, "critical_mode": None, "modes": {},
           "linearisations": 0}
    try:
        iso = onset(cfg.nacelle)
    except UserError as exc:
        return {**out, "status": f"the isolated nacelle: {exc}"}
    if iso.mode == DIVERGENCE:
        return {**out, "status": f"the isolated nacelle diverges statically at {iso.critical_speed_mps:.2f} m/s"}
    half = WINDOW_HALF_WIDTH_MPS[cfg.options.control]
    a = min(max(iso.critical_speed_mps - half, lo), hi - 2 * step)
    b = min(a + 2 * half, hi)
    for _ in range(MAX_WINDOWS):
        grid = sorted({*np.arange(a, b, step).tolist(), b})
        doc = analyse(cfg, grid, tol=tol, workers=1, airframe=airframe)
        out["linearisations"] += len(grid)
        reals = [_whirl_real_max(t) for t in doc.tables]
        k = next((i for i, r in enumerate(reals) if r >= 0), None)
        if k == 0:
            if a <= lo:
                return {**out, "status": f"unstable at {lo:g} m/s, the bottom of the trim range"}
            a, b = max(lo, a - 2 * half), a           # down to the speed known unstable
            continue
        if k is None:
            if b >= hi:
                return {**out, "status": f"stable up to {hi:g} m/s, the top of the trim range"}
            a, b = b, min(hi, b + 2 * half)           # up from the speed known stable
            continue
        v0, v1 = grid[k - 1], grid[k]
        out.update(modes=whirl_predictions(doc), status="ok")
        vc = doc.whirl_critical_speed_mps             # the whirl's boundary (a map of whirl flutter)
        if vc is not None and v0 <= vc <= v1:
            low = next(m for m in doc.modes if m["critical_speed_mps"] == vc)
            return {**out, "critical_speed_mps": vc, "frequency_rad_s": low["frequency_rad_s"],
                    "critical_mode": doc.whirl_critical_mode}
        root = _largest_whirl_root(cfg, v0, v1, tol, airframe)
        sym = root["critical_mode"]
        out["modes"][sym] = min(out["modes"].get(sym, math.inf), root["critical_speed_mps"])
        return {**out, **root}
    return {**out, "status": f"no settled window after {MAX_WINDOWS} (the search moved back and forth)"}


def _largest_whirl_root(cfg: Config, lo: float, hi: float, tol: float, airframe: str = DEFAULT_AIRFRAME) -> dict:
    """Brent's method on the largest real part of the nacelle modes between ``lo`` (< 0) and ``hi`` (>= 0):
    the speed, and the frequency and symmetry of the mode that sets it there."""
    def g(v):
        tab = table_at(cfg, v, airframe=airframe)[2]
        g.last = max((e for e in tab if e["kind"] == "whirl"), key=lambda e: e["eigenvalue"].real)
        return g.last["eigenvalue"].real

    vc = brentq(g, lo, hi, xtol=tol)
    g(vc)
    return {"critical_speed_mps": vc, "frequency_rad_s": g.last["frequency_rad_s"],
            "critical_mode": g.last.get("symmetry") or g.last["name"]}


def whirl_predictions(doc: LinearAnalysis) -> dict:
    """The lowest critical speed per whirl-mode symmetry of an :func:`analyse` result."""
    out = {}
    for m in doc.modes:
        if m["symmetry"] in MODES and m["critical_speed_mps"] is not None and m["name"].startswith("whirl"):
            out[m["symmetry"]] = min(out.get(m["symmetry"], math.inf), m["critical_speed_mps"])
    return out


def root_locus(cfg: Config, speed: float, scales, settings: dict | None = None, *,
               airframe: str = DEFAULT_AIRFRAME) -> list[dict]:
    """Closed-loop eigenvalues at ``speed`` with every gain of the controller in force (the
    structure of the settings: :func:`controller`) times each of ``scales``."""
    model = linearize(cfg, speed, settings, airframe=airframe)
    base = {**fcs.declared_defaults(cfg.root), **cfg.gains, **(settings or {})}
    names = gain_names_in_force(base)
    out = []
    for k in scales:
        ctrl = controller(model.sites, scaled_settings(base, k, names), cfg.options.dt, model.speed_mps)
        sys = closed_loop(model, ctrl)
        tab = mode_table(model, sys, np.linalg.eigvals(ctrl.A) if ctrl.A.size else ())
        out.append({"scale": float(k), "eigenvalues": [{"mode": e["name"], "real": e["eigenvalue"].real,
                                                        "imag": e["eigenvalue"].imag} for e in tab]})
    return out


"""The lifecycle of a coupled run, in one place: build, trim, equilibrate, close the loop, step, log.

:class:`Simulation` owns the sequence; runs start either from a speed
(:meth:`Simulation.from_speed`: Python sets the initial condition and the
elevator doublet) or from a JSBSim script (:meth:`Simulation.from_script`:
the script's initial condition and events). :func:`simulate_speed` and
:func:`simulate_script` are the one-call forms.

1. build: an FDM with ``dt`` set before the model loads, the controller
   settings written, the initial condition run, the density matched;
2. trim with the loop open, the nacelles' static loads applied, iterated
   to a fixed point (:meth:`Simulation.trim`);
3. close the loop if ``options.control`` is "on" (:meth:`Simulation.close_loop`);
4. step and log until the end, the amplitude bound or a non-finite state
   (:meth:`Simulation.run`).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.errors import UserError
from ..core.flutter import check_step
from ..core.options import RunOptions
from ..core.params import NacelleParams
from ..core.validation import check_options, check_run_size, unstable_step_message
from ..core.fastkernel import BEYOND_BOUND, CHECK_ROW
from . import fcs, flight_log
from .coupling import WhirlCoupling, log_columns
from .disturbance import Disturbances
from .pilot import Pilot
from .messages import jsbsim_calls
from .fdm import (AIRCRAFT, TRIM_SPEED_RANGE_MPS, check_aircraft, check_speed, full_trim, level_flight,
                  find_script, make_fdm, match_density, script_dt_and_end, set_integrators)
from .paths import ROOT
from .sites import read_sites
from .units import KGM3_PER_SLUGFT3, M_PER_FT, N_PER_LBF

__all__ = ["RunResult", "Simulation", "simulate_speed", "simulate_script", "TRIM_SPEED_RANGE_MPS"]


@dataclass
class RunResult:
    """Outcome of one coupled run.

    Attributes
    ----------
    log : numpy.ndarray
        One row per step, columns ``columns`` (:func:`pyjsb_whirl.jsb.coupling.log_columns`); a run's
        own log is column-major (Fortran order), so that a column (:meth:`column`), which its
        analyses read, is contiguous (a summary of a 60 s record 11-12 % faster than from rows 39 values
        apart, measured in one process on the same record).
    diverged : bool
        True when the run stopped at the amplitude bound (or a non-finite state).
    reason : str
    speed_mps : float
    options : RunOptions
    trim : dict
        Trimmed alpha (deg), elevator (deg), throttle, thrust per engine (N),
        and the atmospheric temperature offset used (R).
    columns : list of str
    sites : tuple of str
        The nacelle sites, left to right.
    rate_limit_deg_s : float
        The actuators' rate limit in force during the run.
    config : dict
        What the run was given (:meth:`Simulation.config`): nacelle
        parameters, options, controller settings, root, aircraft, script.
    meta : dict
        ``config`` with the controller's declared defaults merged in, the
        package and JSBSim versions and the sha256 of every XML file JSBSim
        may load; worked out on first use (a flight log, a frame), not by
        every run of a sweep.
    mode_weights : dict
        Per whirl mode ("symmetric", "antisymmetric"), the weights
        (w_theta, w_psi) per site that make the mode's coordinate
        (:func:`pyjsb_whirl.jsb.coupling.mode_weights`).

    The run's data only: its flight log's table, DataFrame and files are
    made by :mod:`pyjsb_whirl.jsb.flight_log`; :meth:`to_frame` and
    :meth:`write_csv` are that module's :func:`~pyjsb_whirl.jsb.flight_log.frame`
    and :func:`~pyjsb_whirl.jsb.flight_log.write`, for this run.
    """

    log: np.ndarray
    diverged: bool
    reason: str
    speed_mps: float
    options: RunOptions
    trim: dict = field(default_factory=dict)
    columns: list = field(default_factory=list)
    sites: tuple = ("left", "right")
    rate_limit_deg_s: float = math.nan
    mode_weights: dict = field(default_factory=dict)
    config: dict = field(default_factory=dict)

    @functools.cached_property
    def meta(self) -> dict:
        from .model_files import model_digest, package_versions
        c = self.config
        if not c:
            return {}
        versions = package_versions()
        return {"package_version": versions["pyjsb_whirl"], "jsbsim_version": versions["jsbsim"], **c,
                "settings": {**fcs.declared_defaults(c["root"]), **c["settings"]},
                "xml_sha256": model_digest(c["root"], c["aircraft"])}

    def column(self, name: str) -> np.ndarray:
        """The logged column ``name`` (one of ``columns``), a view of ``log``."""
        return self.log[:, self.columns.index(name)]

    def to_frame(self, index: bool = False):
        """The flight log as a DataFrame: :func:`pyjsb_whirl.jsb.flight_log.frame` of this run."""
        return flight_log.frame(self, index)

    def write_csv(self, path: str | Path, inputs=()) -> None:
        """Write the flight log and its metadata ``<path>.json``: :func:`pyjsb_whirl.jsb.flight_log.write`."""
        flight_log.write(self, path, inputs)


class Simulation:
    """One coupled run: an FDM with its nacelle coupling, from build to log.

    Use :meth:`from_speed` or :meth:`from_script`, then :meth:`trim`,
    :meth:`close_loop` and :meth:`run` (or :meth:`start` for all three).

    Attributes
    ----------
    fdm : jsbsim.FGFDMExec
    coupling : WhirlCoupling
    options : RunOptions
    speed_mps : float
        The commanded (speed runs) or trimmed (script runs) true airspeed.
    trim_info : dict
        Filled by :meth:`trim`.
    """

    def __init__(self, fdm, params: NacelleParams, options: RunOptions, root: Path, aircraft: str,
                 speed_mps: float, doublet: bool):
        self.fdm, self.params, self.options, self.root = fdm, params, options, Path(root)
        self.speed_mps, self.doublet = speed_mps, doublet
        self.aircraft, self.settings, self.script = aircraft, {}, None
        if options.match_density:
            match_density(fdm, params.rho)
        sites = read_sites(check_aircraft(self.root, aircraft))
        self.coupling = WhirlCoupling(fdm, sites, params, options)
        check_run_size(options.t_end, options.dt, len(log_columns(self.coupling.names)))   # the log fits memory
        self.trim_info: dict = {}

    # ---- 1. build -----------------------------------------------------------
    @classmethod
    @jsbsim_calls
    def from_speed(cls, speed_mps: float, params: NacelleParams | None = None,
                   options: RunOptions | None = None, settings: dict | None = None,
                   root: Path = ROOT, aircraft: str = AIRCRAFT) -> "Simulation":
        """Wings-level flight at ``speed_mps`` (true airspeed), the elevator doublet of ``options``."""
        params = params or NacelleParams()
        options = options or RunOptions()
        if not math.isfinite(speed_mps):
            raise UserError(f"speed {speed_mps:g} m/s is not a finite number")
        check_speed(speed_mps)
        check_options(options)
        fdm = level_flight(speed_mps, options.altitude_m, options.dt, root, aircraft,
                           before_ic=lambda f: fcs.apply(f, settings))
        sim = cls(fdm, params, options, root, aircraft, speed_mps, doublet=True)
        sim.settings = dict(settings or {})
        return sim

    @classmethod
    @jsbsim_calls
    def from_script(cls, path: str | Path, params: NacelleParams | None = None,
                    options: RunOptions | None = None, settings: dict | None = None,
                    root: Path = ROOT) -> "Simulation":
        """A JSBSim script; it supplies the initial condition, the events, dt and the end time.

        ``path``: in the working folder, else in ``root`` (:func:`pyjsb_whirl.jsb.fdm.find_script`).
        """
        params = params or NacelleParams()
        path = find_script(path, root)
        dt, end, aircraft = script_dt_and_end(path)
        try:
            options = (options or RunOptions()).replace(dt=dt, t_end=end)
        except UserError as exc:
            raise UserError(f"script {path}: <run dt=\"{dt:g}\" end=\"{end:g}\">: {exc}") from None
        check_run_size(end, dt, what=f"script {path.name}")       # before JSBSim loads it
        check_aircraft(root, aircraft)
        fdm = make_fdm(dt, root)
        if not fdm.load_script(str(path)):
            raise UserError(f"JSBSim could not load script {path}")
        set_integrators(fdm)
        fcs.apply(fdm, settings)
        fdm.run_ic()
        sim = cls(fdm, params, options, root, aircraft, math.nan, doublet=False)
        sim.settings, sim.script = dict(settings or {}), str(path)
        return sim

    def config(self) -> dict:
        """What the run was given (its flight log's metadata adds the versions and XML digests:
        :attr:`RunResult.meta`)."""
        import dataclasses
        return {"nacelle": self.params.as_dict(), "options": dataclasses.asdict(self.options),
                "settings": dict(self.settings), "root": str(self.root), "aircraft": self.aircraft,
                "script": self.script}

    # ---- 2. trim ------------------------------------------------------------
    def trim(self, iterations: int = 6) -> dict:
        """Trim in level flight with the loop open and the nacelle static loads applied.

        Each pass: JSBSim full trim with the current (constant) external
        reactions, then each nacelle placed at its static equilibrium for the
        trimmed flow angles and its loads written; repeated until alpha moves
        < 1e-9 rad.
        """
        fdm, coupling = self.fdm, self.coupling
        alpha_prev = None
        for _ in range(iterations):
            try:
                full_trim(fdm)
            except UserError as exc:
                raise UserError(f"{exc}{fcs.trim_hint(fdm)}") from None
            state = coupling.base_motion()
            try:
                coupling.equilibrate(state)
            except ZeroDivisionError as exc:        # kernel.equilibrium: a singular static system
                raise UserError(f"cannot trim the nacelles: {exc} (k_theta, k_psi)") from None
            coupling.apply_loads(state)
            alpha = fdm["aero/alpha-rad"]
            if alpha_prev is not None and abs(alpha - alpha_prev) < 1e-9:
                break
            alpha_prev = alpha
        self.trim_info = {
            "alpha_deg": math.degrees(fdm["aero/alpha-rad"]),
            "elevator_deg": fdm["fcs/elevator-pos-deg"],
            "throttle": fdm["fcs/throttle-pos-norm[0]"],
            "thrust_n": [fdm[f"propulsion/engine[{s.engine}]/thrust-lbs"] * N_PER_LBF for s in coupling.sites],
            "rho_kg_m3": fdm["atmosphere/rho-slugs_ft3"] * KGM3_PER_SLUGFT3,
            "delta_T_R": fdm["atmosphere/delta-T"],
        }
        if math.isnan(self.speed_mps):          # script runs: the trimmed speed
            self.speed_mps = fdm["velocities/vt-fps"] * M_PER_FT
            lo, hi = TRIM_SPEED_RANGE_MPS
            if not lo - 0.5 <= self.speed_mps <= hi + 0.5:
                raise UserError(f"script speed {self.speed_mps:.1f} m/s is outside the trim range {lo:g}-{hi:g} m/s")
        return self.trim_info

    # ---- 3. close the loop ----------------------------------------------------
    def close_loop(self) -> None:
        """Switch the whirl suppression on or off, as ``options.control`` says (after the trim)."""
        fcs.set_enabled(self.fdm, self.options.control == "on")

    # ---- 4. step and log ----------------------------------------------------
    def run(self) -> RunResult:
        """Step to ``options.t_end``; stop early at the amplitude bound or a non-finite state.

        Excitation (``options.excitation``) at ``doublet_start_s``: the elevator
        doublet (speed runs; a script run has its own events) and/or a nacelle
        offset (:func:`excitation_offsets`). Gusts, turbulence and surface
        pulses (:class:`pyjsb_whirl.jsb.disturbance.Disturbances`) are written
        before each step, at the time the step ends.
        """
        fdm, coupling, options = self.fdm, self.coupling, self.options
        check_step(self.params, self.speed_mps, options.dt, self.trim_info.get("rho_kg_m3"))
        doublet = self.doublet and options.excitation in ("all", "elevator")
        offsets = excitation_offsets(coupling, options)
        offset_at = options.doublet_start_s if offsets else math.inf
        n_steps = int(round(options.t_end / options.dt))
        columns = log_columns(coupling.names)
        bound = math.radians(options.amplitude_bound_deg)
        rows = np.empty((n_steps + 1, len(columns)), order="F")      # column-major: RunResult.log
        t0 = fdm["simulation/sim-time-sec"]
        d0, d1, d2 = (options.doublet_start_s, options.doublet_start_s + options.doublet_step_s,
                      options.doublet_start_s + 2 * options.doublet_step_s)
        doublet_node = fdm.get_property_manager().get_node("fcs/elevator-doublet-deg", True)
        pilot = Pilot(fdm, options.dt, len(coupling.sites)) if options.pilot == "hold" else None
        disturbances = Disturbances(fdm, coupling, options, self.speed_mps, pilot)
        disturbed = disturbances.active
        write_elevator = doublet or options.pulse_surface == "elevator"
        n = 0
        diverged, reason = False, "completed"
        state = coupling.base_motion()
        coupling.apply_loads(state)
        # the compiled step (numba): coupling.step, coupling.log_row, the checks and the pilot's commands in
        # one call, the same log bit for bit; None: the pure-Python path (no numba, or PYJSB_WHIRL_JIT=0)
        aileron_at = disturbances.pilot_aileron_at if pilot is not None and options.pulse_surface == "aileron" else None
        fast = coupling.compiled(state, rows, bound, pilot, aileron_at, t0, disturbances)
        code = fast.log_row(0) if fast is not None else 0
        for k in range(n_steps + 1):
            if fast is None:
                row = coupling.log_row(state)
                if not math.isfinite(math.fsum(row)):          # any NaN or inf makes the sum non-finite
                    diverged, reason = True, "non-finite state"
                    break
                rows[n] = row
                beyond = coupling.max_angle() > bound
            else:                       # the row is written; the same check where it may fail
                if code & CHECK_ROW and not math.isfinite(math.fsum(rows[n].tolist())):
                    diverged, reason = True, "non-finite state"
                    break
                beyond = code & BEYOND_BOUND
            n += 1
            if beyond:
                diverged, reason = True, f"nacelle angle beyond {options.amplitude_bound_deg:g} deg"
                break
            if k == n_steps:
                break
            # the rule of the scripts' events ("sim-time-sec ge 1.0" ...): JSBSim advances the
            # clock before it runs the script, so an event sees the time at the END of the step
            t = (fdm["simulation/sim-time-sec"] if fast is None else fast.t) - t0 + options.dt
            if t >= offset_at:
                if fast is None:
                    coupling.displace(offsets)          # the state at the start of this step
                    coupling.apply_loads(state)
                else:
                    fast.displace(offsets)
                offset_at = math.inf
            amp = 0.0
            if doublet:
                amp = options.doublet_deg if d0 <= t < d1 else (-options.doublet_deg if d1 <= t < d2 else 0.0)
            if disturbed:
                amp = disturbances.before_step(t, amp)
            if write_elevator:
                doublet_node.set_double_value(amp)
            if pilot is not None and fast is None:      # the compiled step gave the pilot's commands
                pilot.before_step()
            if not fdm.run():
                reason = "JSBSim stopped the run"
                break
            if fast is None:
                state = coupling.step(state)        # nacelles to the new time, their loads written
            else:
                code = fast.step(n)                 # the same, and the log row of the new time
        if fast is not None:
            fast.state()                            # the coupling's nacelles where the run ended
        return RunResult(rows[:n], diverged, reason, self.speed_mps, options, dict(self.trim_info), columns,
                         coupling.names, fcs.rate_limit_deg_s(fdm), coupling.mode_weights, self.config())

    @jsbsim_calls
    def start(self) -> RunResult:
        """:meth:`trim`, :meth:`close_loop`, :meth:`run`."""
        self.trim()
        self.close_loop()
        try:
            return self.run()
        except (ArithmeticError, ValueError) as exc:   # the nacelle state overflowed inside a step
            if isinstance(exc, UserError):
                raise
            raise UserError(unstable_step_message(self.params, self.speed_mps, self.options.dt, exc)) from None


def excitation_offsets(coupling, options: RunOptions) -> list | None:
    """The nacelle offsets (theta, psi per site, rad) of ``options.excitation``, or None for none.

    "antisymmetric" (and "all") and "symmetric": ``offset_deg`` on every
    site along the mode's weights (:func:`pyjsb_whirl.jsb.coupling.mode_weights`:
    for a pair, +-offset); "left", "right": on that site alone.
    """
    exc = options.excitation
    delta = math.radians(options.offset_deg)
    if exc in ("all", "antisymmetric", "symmetric"):
        mode = "symmetric" if exc == "symmetric" else "antisymmetric"
        scale = delta * len(coupling.sites)
        return [(w_th * scale, w_ps * scale) for w_th, w_ps in coupling.mode_weights[mode]]
    if exc in ("left", "right"):
        if exc not in coupling.names:
            raise UserError(f"excitation={exc}: the aircraft has no nacelle site '{exc}' "
                            f"(its sites: {', '.join(coupling.names)})")
        return [(delta, delta) if name == exc else (0.0, 0.0) for name in coupling.names]
    return None


def simulate_speed(speed_mps: float, params: NacelleParams | None = None,
                   options: RunOptions | None = None, gains: dict | None = None,
                   root: Path = ROOT, aircraft: str = AIRCRAFT) -> RunResult:
    """Trimmed level flight at ``speed_mps`` (true airspeed) with the elevator doublet.

    ``gains``: controller settings by name (:mod:`pyjsb_whirl.jsb.fcs`).
    """
    return Simulation.from_speed(speed_mps, params, options, gains, root, aircraft).start()


def simulate_script(path: str | Path, params: NacelleParams | None = None,
                    options: RunOptions | None = None, gains: dict | None = None,
                    root: Path = ROOT) -> RunResult:
    """Run a JSBSim script with the whirl dynamics; the script supplies IC, doublet and end."""
    return Simulation.from_script(path, params, options, gains, root).start()

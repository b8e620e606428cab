"""Coupled runs: trim, initial nacelle equilibrium, time loop, divergence, log.

Runs start either from a speed (``simulate_speed``: Python sets the initial
condition and the elevator doublet) or from a JSBSim script
(``simulate_script``: the script's initial condition and events).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .coupling import (AIRCRAFT, KGM3_PER_SLUGFT3, LOG_COLUMNS, M_PER_FT, N_PER_LBF, ROOT, WhirlCoupling,
                       check_aircraft, full_trim, load_aircraft, make_fdm, set_integrators)
from .errors import UserError
from .options import RunOptions
from .params import NacelleParams

TRIM_SPEED_RANGE_MPS = (30.0, 80.0)


@dataclass
class RunResult:
    """Outcome of one coupled run.

    Attributes
    ----------
    log : numpy.ndarray
        One row per step, columns :data:`pyjsb_whirl.coupling.LOG_COLUMNS`.
    diverged : bool
        True when the run stopped at the amplitude bound (or a non-finite state).
    reason : str
    trim : dict
        Trimmed alpha (deg), elevator (deg), throttle, thrust per engine (N),
        and the atmospheric temperature offset used (R).
    """

    log: np.ndarray
    diverged: bool
    reason: str
    speed_mps: float
    options: RunOptions
    trim: dict = field(default_factory=dict)
    columns: list = field(default_factory=lambda: list(LOG_COLUMNS))

    def column(self, name: str) -> np.ndarray:
        return self.log[:, self.columns.index(name)]

    def to_frame(self):
        import pandas as pd
        return pd.DataFrame(self.log, columns=self.columns)

    def write_csv(self, path: str | Path) -> None:
        """Write the flight log, with the actuator rates (deg/s, from positions) appended."""
        from .analysis import actuator_rate_deg_s
        t = self.column("time_s")
        rates = [actuator_rate_deg_s(t, self.column(f"{s}_pos_deg")) for s in ("aileron", "rudder")]
        write_log_csv(path, self.columns + ["aileron_rate_deg_s", "rudder_rate_deg_s"],
                      np.column_stack([self.log, *rates]) if len(self.log) else self.log)


def write_log_csv(path: str | Path, columns, log: np.ndarray) -> None:
    """Write a flight log; written to a temporary file first so nothing half-written is left."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    try:
        with open(tmp, "w", newline="") as fh:
            fh.write(",".join(columns) + "\n")
            np.savetxt(fh, log, delimiter=",", fmt="%.10g")
        tmp.replace(path)
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc.strerror}") from None


def set_gains(fdm, gains: dict | None) -> None:
    """Set the FCS system's controller properties (``whirl/control/<name>``)."""
    for name, value in (gains or {}).items():
        fdm[f"whirl/control/{name}"] = float(value)


def switch_control(fdm, options: RunOptions) -> None:
    """Switch the whirl suppression on or off.

    Called after the trim: trimming with the loop closed would let the PID
    integrate the trim's residual rates (its integrator is held at 0 while the
    switch is off), and the nacelles start at rest anyway.
    """
    fdm["whirl/control/enabled"] = 1.0 if options.control == "on" else 0.0


def match_density(fdm, rho_target: float, iterations: int = 4) -> float:
    """Offset the atmosphere's temperature so that density at the IC equals ``rho_target``.

    At fixed pressure rho ~ 1/T, so T is scaled by rho/rho_target and the
    offset (``atmosphere/delta-T``, Rankine) updated; returns the offset.
    """
    for _ in range(iterations):
        rho = fdm["atmosphere/rho-slugs_ft3"] * KGM3_PER_SLUGFT3
        temp = fdm["atmosphere/T-R"]
        fdm["atmosphere/delta-T"] = fdm["atmosphere/delta-T"] + temp * (rho / rho_target - 1.0)
        fdm.run_ic()
    return fdm["atmosphere/delta-T"]


def trim(fdm, coupling: WhirlCoupling, iterations: int = 6) -> dict:
    """Trim in level flight with the nacelle static loads applied, iterated to a fixed point.

    Each pass: JSBSim full trim with the current (constant) external reactions,
    then each nacelle placed at its static equilibrium for the trimmed flow
    angles and its loads written; repeated until alpha moves < 1e-9 rad.
    """
    alpha_prev = None
    for _ in range(iterations):
        full_trim(fdm)
        state = coupling.base_motion()
        coupling.equilibrate(state)
        coupling.apply_loads(state)
        alpha = fdm["aero/alpha-rad"]
        if alpha_prev is not None and abs(alpha - alpha_prev) < 1e-9:
            break
        alpha_prev = alpha
    return {
        "alpha_deg": math.degrees(fdm["aero/alpha-rad"]),
        "elevator_deg": fdm["fcs/elevator-pos-deg"],
        "throttle": fdm["fcs/throttle-pos-norm[0]"],
        "thrust_n": [fdm[f"propulsion/engine[{i}]/thrust-lbs"] * N_PER_LBF for i in (0, 1)],
        "rho_kg_m3": fdm["atmosphere/rho-slugs_ft3"] * KGM3_PER_SLUGFT3,
        "delta_T_R": fdm["atmosphere/delta-T"],
    }


def _loop(fdm, coupling: WhirlCoupling, options: RunOptions, n_steps: int, doublet: bool):
    bound = math.radians(options.amplitude_bound_deg)
    rows = np.empty((n_steps + 1, len(LOG_COLUMNS)))
    t0 = fdm["simulation/sim-time-sec"]
    d0, d1, d2 = (options.doublet_start_s, options.doublet_start_s + options.doublet_step_s,
                  options.doublet_start_s + 2 * options.doublet_step_s)
    doublet_node = fdm.get_property_manager().get_node("fcs/elevator-doublet-deg", True)
    n = 0
    diverged, reason = False, "completed"
    state = coupling.base_motion()
    coupling.apply_loads(state)
    for k in range(n_steps + 1):
        row = coupling.log_row(state)
        if not math.isfinite(math.fsum(row)):          # any NaN or inf makes the sum non-finite
            diverged, reason = True, "non-finite state"
            break
        rows[n] = row
        n += 1
        if coupling.max_angle() > bound:
            diverged, reason = True, f"nacelle angle beyond {options.amplitude_bound_deg:g} deg"
            break
        if k == n_steps:
            break
        if doublet:
            # the rule of the scripts' events ("sim-time-sec ge 1.0" ...): JSBSim advances the
            # clock before it runs the script, so an event sees the time at the END of the step
            t = fdm["simulation/sim-time-sec"] - t0 + options.dt
            amp = options.doublet_deg if d0 <= t < d1 else (-options.doublet_deg if d1 <= t < d2 else 0.0)
            doublet_node.set_double_value(amp)
        if not fdm.run():
            reason = "JSBSim stopped the run"
            break
        state = coupling.step(state)        # nacelles to the new time, their loads written
    return rows[:n], diverged, reason


def level_flight(speed_mps: float, altitude_m: float, dt: float, root: Path = ROOT,
                 aircraft: str = AIRCRAFT, before_ic=None):
    """A loaded FDM initialised (not yet trimmed) in wings-level flight at ``speed_mps``, engines running.

    ``before_ic(fdm)``, if given, runs just before ``run_ic`` (e.g. to set FCS properties).
    """
    fdm = make_fdm(dt, root)
    load_aircraft(fdm, aircraft)
    fdm["ic/h-sl-ft"] = altitude_m / M_PER_FT
    fdm["ic/vt-fps"] = speed_mps / M_PER_FT
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/phi-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    fdm["ic/beta-deg"] = 0.0
    fdm["propulsion/set-running"] = -1
    if before_ic:
        before_ic(fdm)
    if not fdm.run_ic():
        raise UserError("JSBSim could not initialise the aircraft")
    return fdm


def simulate_speed(speed_mps: float, params: NacelleParams | None = None,
                   options: RunOptions | None = None, gains: dict | None = None,
                   root: Path = ROOT, aircraft: str = AIRCRAFT) -> RunResult:
    """Trimmed level flight at ``speed_mps`` (true airspeed) with the elevator doublet."""
    params = params or NacelleParams()
    options = options or RunOptions()
    lo, hi = TRIM_SPEED_RANGE_MPS
    if not (math.isfinite(speed_mps) and lo <= speed_mps <= hi):
        raise UserError(f"speed {speed_mps:g} m/s is outside the trim range {lo:g}-{hi:g} m/s")
    fdm = level_flight(speed_mps, options.altitude_m, options.dt, root, aircraft,
                       before_ic=lambda f: set_gains(f, gains))
    if options.match_density:
        match_density(fdm, params.rho)
    coupling = WhirlCoupling(fdm, params, options)
    trim_info = trim(fdm, coupling)
    switch_control(fdm, options)
    n_steps = int(round(options.t_end / options.dt))
    log, diverged, reason = _loop(fdm, coupling, options, n_steps, doublet=True)
    return RunResult(log, diverged, reason, speed_mps, options, trim_info)


def script_dt_and_end(path: Path) -> tuple[float, float, str]:
    """The ``<run dt end>`` and aircraft of a JSBSim script (checked before JSBSim sees it)."""
    if not path.is_file():
        raise UserError(f"script not found: {path}")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise UserError(f"malformed XML in script {path}: {exc}") from None
    run = root.find("run")
    use = root.find("use")
    if root.tag != "runscript" or run is None or use is None:
        raise UserError(f"{path} is not a JSBSim script (needs <runscript> with <use> and <run>)")
    try:
        return float(run.get("dt")), float(run.get("end")), use.get("aircraft", "")
    except (TypeError, ValueError):
        raise UserError(f"{path}: <run> needs numeric dt and end attributes") from None


def simulate_script(path: str | Path, params: NacelleParams | None = None,
                    options: RunOptions | None = None, gains: dict | None = None,
                    root: Path = ROOT) -> RunResult:
    """Run a JSBSim script with the whirl dynamics; the script supplies IC, doublet and end."""
    params = params or NacelleParams()
    path = Path(path).resolve()
    dt, end, aircraft = script_dt_and_end(path)
    options = (options or RunOptions()).replace(dt=dt, t_end=end)
    check_aircraft(root, aircraft)
    fdm = make_fdm(dt, root)
    if not fdm.load_script(str(path)):
        raise UserError(f"JSBSim could not load script {path}")
    set_integrators(fdm)
    set_gains(fdm, gains)
    fdm.run_ic()
    if options.match_density:
        match_density(fdm, params.rho)
    coupling = WhirlCoupling(fdm, params, options)
    trim_info = trim(fdm, coupling)
    switch_control(fdm, options)
    speed = fdm["velocities/vt-fps"] * M_PER_FT
    lo, hi = TRIM_SPEED_RANGE_MPS
    if not lo - 0.5 <= speed <= hi + 0.5:
        raise UserError(f"script speed {speed:.1f} m/s is outside the trim range {lo:g}-{hi:g} m/s")
    n_steps = int(round(end / dt))
    log, diverged, reason = _loop(fdm, coupling, options, n_steps, doublet=False)
    return RunResult(log, diverged, reason, speed, options, trim_info)

"""JSBSim FDM set-up: the executive, model and script loading, integrators, trim, atmosphere.

Verified JSBSim 1.3.3 facts this module relies on: ``set_dt``
must come before ``load_model`` (FCS components capture dt at load); output
files go to ``set_output_path``; the full trim raises ``TrimFailureError``.
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim

from ..core.errors import UserError
from .paths import ROOT, find_input, not_found
from .units import KGM3_PER_SLUGFT3, M_PER_FT

AIRCRAFT = "whirl12"
TRIM_SPEED_RANGE_MPS = (30.0, 80.0)
# JSBSim's FGPropagate enum: 1 rectangular Euler, 2 trapezoidal, 3 Adams-Bashforth 2, 4 AB3
AB2 = 3.0
DENSITY_MATCH_TOLERANCE = 1e-3     # relative; match_density refuses an altitude where it cannot get closer


def make_fdm(dt: float, root: Path = ROOT) -> jsbsim.FGFDMExec:
    """A silent FGFDMExec on ``root`` with ``dt`` set before any model load."""
    jsbsim.FGJSBBase().debug_lvl = 0     # no start-up banner
    fdm = jsbsim.FGFDMExec(str(root), None)
    fdm.set_debug_level(0)
    fdm.set_output_path(os.devnull if os.name != "nt" else "NUL")
    fdm.set_dt(dt)        # BEFORE load_model: FCS components capture dt at load
    return fdm


def check_xml(path: Path) -> ET.Element:
    """The root element of an XML file, or :class:`UserError` naming the file."""
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise UserError(f"malformed XML in {path}: {exc}") from None
    except OSError as exc:
        raise UserError(f"cannot read {path}: {exc.strerror}") from None


def aircraft_file(root: Path, aircraft: str) -> Path:
    return Path(root) / "aircraft" / aircraft / f"{aircraft}.xml"


def check_aircraft(root: Path, aircraft: str) -> ET.Element:
    """The aircraft definition under ``root``, parsed, else :class:`UserError`."""
    path = aircraft_file(root, aircraft)
    if not path.is_file():
        raise UserError(f"unknown aircraft '{aircraft}' (no {path})")
    return check_xml(path)


def set_integrators(fdm) -> None:
    """Second-order integration of the body rates and attitude (JSBSim default: Euler).

    JSBSim 1.3.3 integrates p, q, r and the attitude quaternion with rectangular
    Euler by default (translational rates already use AB2). With the whirl
    suppression on, the surfaces move the airframe at the whirl frequency and
    that first-order error moved the closed-loop boundary by 2 % per halving
    of dt; Adams-Bashforth 2 makes the whole coupled step second order.
    """
    fdm["simulation/integrator/rate/rotational"] = AB2
    fdm["simulation/integrator/position/rotational"] = AB2


def load_aircraft(fdm, aircraft: str = AIRCRAFT) -> None:
    check_aircraft(Path(fdm.get_root_dir()), aircraft)
    if not fdm.load_model(aircraft):
        raise UserError(f"JSBSim could not load aircraft '{aircraft}'")
    set_integrators(fdm)


def full_trim(fdm) -> None:
    """JSBSim's full trim in level flight; a failure is a :class:`UserError` (an untrimmed start is an error)."""
    try:
        fdm.do_trim(1)
    except (jsbsim.TrimFailureError, RuntimeError) as exc:
        raise UserError(f"cannot trim at {fdm['velocities/vt-fps'] * M_PER_FT:.2f} m/s: {exc}".strip()) from None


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
    rho = fdm["atmosphere/rho-slugs_ft3"] * KGM3_PER_SLUGFT3
    if not abs(rho / rho_target - 1.0) <= DENSITY_MATCH_TOLERANCE:     # JSBSim caps the offset, silently
        raise UserError(f"cannot match the air density {rho_target:g} kg/m^3 at {fdm['position/h-sl-ft'] * M_PER_FT:.0f} m "
                        f"(the temperature offset got it to {rho:.4g} kg/m^3): fly lower, or "
                        f"--set match_density=false")
    return fdm["atmosphere/delta-T"]


def check_speed(speed_mps: float) -> None:
    """A true airspeed inside :data:`TRIM_SPEED_RANGE_MPS`, else :class:`UserError`."""
    lo, hi = TRIM_SPEED_RANGE_MPS
    if not (speed_mps == speed_mps and lo <= speed_mps <= hi):
        raise UserError(f"speed {speed_mps:g} m/s is outside the trim range {lo:g}-{hi:g} m/s")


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


def find_script(path: str | Path, root: Path = ROOT) -> Path:
    """A script the user named, as an absolute path: in the working folder, else in ``root``
    (:func:`pyjsb_whirl.jsb.paths.find_input`); :class:`UserError` naming both places when neither has it."""
    found = find_input(path, root)
    if not found.exists():
        raise UserError(not_found("script", path, root))
    return found.resolve()


def script_dt_and_end(path: Path) -> tuple[float, float, str]:
    """The ``<run dt end>`` and aircraft of a JSBSim script (checked before JSBSim sees it)."""
    if path.exists() and not path.is_file():
        raise UserError(f"script {path} is not a regular file")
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
        dt, end = float(run.get("dt")), float(run.get("end"))
    except (TypeError, ValueError):
        raise UserError(f"{path}: <run> needs numeric dt and end attributes") from None
    if not (math.isfinite(dt) and math.isfinite(end) and dt > 0 and end > 0):
        raise UserError(f"{path}: <run> needs a positive finite dt and end, got dt={dt:g} end={end:g}")
    return dt, end, use.get("aircraft", "")

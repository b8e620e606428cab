"""Options of a coupled run (no JSBSim here): modelling choices the paper leaves open.

Every choice is a named option with a documented default; ``--set NAME=VALUE``
reaches them by the names below, beside the nacelle parameters of
:mod:`pyjsb_whirl.params`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

from .errors import UserError

CHOICES = {
    "rotation": ("co", "counter"),
    "flow": ("aircraft", "local"),
    "load_path": ("aero", "mount"),
    "control": ("off", "on"),
}
BOOLEANS = ("rotor_gyro", "match_density", "thrust_tilt")


@dataclass(frozen=True)
class RunOptions:
    """Options of one coupled JSBSim run.

    Attributes
    ----------
    rotation : {"co", "counter"}
        "co" (default): both rotors turn the same way (sense +1, as eqs 5-6 are
        printed). "counter": the right rotor is the mirror image (sense -1).
    flow : {"aircraft", "local"}
        Flow angles each nacelle sees. "aircraft" (default): the aircraft-level
        alpha, beta and their rates of eqs 7-10. "local": the flow at each hub,
        adding the velocity omega x r of the body rates p, q, r (linearised).
    load_path : {"aero", "mount"}
        Moment applied to the airframe at each pivot. "aero" (default, eq 20):
        the aerodynamic pivot moment (-M_y + aR F_z, M_z + aR F_y). "mount":
        the moment transmitted by the spring and damper (K theta + C theta').
    rotor_gyro : bool
        Add each rotor's gyroscopic moment due to the airframe's rotation,
        -omega x h with h = I_x Omega along the rotor axis (default True). The
        engines are thrust-only (JSBSim's propeller cannot hold this rotor's
        tiny inertia, see aircraft/whirl12/NOTES.md), so this is its only place;
        Reed's equations see the base motion through alpha', beta' only.
    match_density : bool
        Offset JSBSim's atmospheric temperature so that the air density at the
        start of the run equals the nacelle's ``rho`` (Table 1: 1.225 kg/m^3);
        default True, so airframe and nacelles fly in the same air as Table 1.
    thrust_tilt : bool
        Eq 23: rotate the thrust T0 with the nacelle angles (default True).
        JSBSim's propeller already applies T0 along body x, so only the
        difference R(theta, psi) T0 x - T0 x is added.
    control : {"off", "on"}
        Active whirl suppression (the FCS system's whirl/control/enabled).
    dt : float
        Integration step, s (JSBSim and the nacelle RK4 both). Default 1/400.
    t_end : float
        Length of a run started from a speed, s.
    doublet_deg, doublet_start_s, doublet_step_s : float
        Elevator doublet: +doublet_deg for doublet_step_s from doublet_start_s,
        then -doublet_deg for doublet_step_s (the paper: 0.25 deg, 0.1 s).
    amplitude_bound_deg : float
        A run stops, marked diverged, when |theta| or |psi| of a nacelle
        exceeds this (default 10 deg: well past the small-angle range of
        Reed's linear model).
    altitude_m : float
        Altitude of runs started from a speed (default 300 m).
    """

    rotation: str = "co"
    flow: str = "aircraft"
    load_path: str = "aero"
    rotor_gyro: bool = True
    match_density: bool = True
    thrust_tilt: bool = True
    control: str = "off"
    dt: float = 0.0025
    t_end: float = 6.0
    doublet_deg: float = 0.25
    doublet_start_s: float = 1.0
    doublet_step_s: float = 0.1
    amplitude_bound_deg: float = 10.0
    altitude_m: float = 300.0

    def __post_init__(self) -> None:
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                raise UserError(f"option '{name}' must be one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        for name in ("dt", "t_end", "doublet_step_s", "amplitude_bound_deg"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise UserError(f"option '{name}' must be a positive number, got {v!r}")
        for name in ("doublet_deg", "doublet_start_s", "altitude_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise UserError(f"option '{name}' must be a finite number, got {v!r}")
        if self.dt > 0.02:
            raise UserError(f"option 'dt' must be at most 0.02 s to resolve the whirl mode, got {self.dt}")

    def replace(self, **changes) -> "RunOptions":
        return dataclasses.replace(self, **changes)


def option_names() -> list[str]:
    return [f.name for f in fields(RunOptions)]


def coerce_option(name: str, value) -> object:
    """Convert a ``--set`` string to the option's type."""
    if name in CHOICES:
        return str(value)
    if name in BOOLEANS:
        s = str(value).lower()
        if s in ("1", "true", "yes", "on"):
            return True
        if s in ("0", "false", "no", "off"):
            return False
        raise UserError(f"option '{name}' must be true or false, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise UserError(f"option '{name}' must be a number, got {value!r}") from None

"""Options of a coupled run (no JSBSim here): modelling choices the paper leaves open.

Every choice is a named option with a documented default; ``--set NAME=VALUE``
reaches them by the names below, beside the nacelle parameters of
:mod:`pyjsb_whirl.core.params`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

from .disturbance import GUST_DIRECTIONS, GUST_SHAPES, TURBULENCE_LEVELS
from .errors import UserError

#: the loop's states, open and closed (the ``control`` option; a sweep's cases)
CONTROLS = ("off", "on")
CHOICES = {
    "rotation": ("co", "counter"),
    "flow": ("local", "aircraft"),
    "base_motion": ("kinematic", "paper"),
    "load_path": ("aero", "mount"),
    "control": CONTROLS,
    "excitation": ("all", "elevator", "antisymmetric", "symmetric", "left", "right", "none"),
    "gust_direction": GUST_DIRECTIONS,
    "gust_shape": GUST_SHAPES,
    "turbulence": TURBULENCE_LEVELS,
    "pulse_surface": ("none", "aileron", "rudder", "elevator"),
    "pilot": ("none", "hold"),
    "coupling": ("predicted", "held"),
}
#: the paper's formulation, by name (``--set formulation=paper`` sets both)
PAPER_FORMULATION = {"flow": "aircraft", "base_motion": "paper"}
BOOLEANS = ("rotor_gyro", "match_density", "thrust_tilt")
INTEGERS = ("turbulence_seed",)
#: JSBSim's turbulence generator is minstd_rand0 (seed mod 2^31 - 1, 0 taken as 1): each seed here is distinct
SEED_RANGE = (1, 2 ** 31 - 2)
#: the disturbance options (:mod:`pyjsb_whirl.core.disturbance`), recorded in every log's metadata
DISTURBANCE_OPTIONS = ("excitation", "offset_deg", "gust_mps", "gust_length_m", "gust_direction", "gust_shape",
                       "gust_start_s", "turbulence", "turbulence_seed", "turbulence_start_s", "turbulence_s", "turbulence_scale",
                       "pulse_surface", "pulse_deg", "pulse_s", "pilot")


@dataclass(frozen=True)
class RunOptions:
    """Options of one coupled JSBSim run.

    Attributes
    ----------
    rotation : {"co", "counter"}
        "co" (default): both rotors turn the same way (sense +1, as eqs 5-6 are
        printed). "counter": the right rotor is the mirror image (sense -1).
    flow : {"local", "aircraft"}
        Flow angles the angle terms of eqs 11-14 see. "local" (default): the
        flow at each hub, the aircraft's alpha and beta plus the hub velocity
        omega x r of the body rates (linearised: (p y - q x)/V and
        (r x - p z)/V). "aircraft": the aircraft-level alpha and beta at both
        hubs (the paper's eqs 7-8). Changes only the angle terms.
    base_motion : {"kinematic", "paper"}
        What the rate, inertia and gyroscopic terms of eqs 5-14 see of the
        airframe's motion (:mod:`pyjsb_whirl.core.nacelle`). "kinematic"
        (default, physically consistent): the body's rotation q, r and q', r';
        the hub-translation terms see the nacelle's own rotation. "paper":
        theta* = theta + alpha, psi* = psi + beta in every term, as eqs 5-10
        print them (alpha'' and beta'' in the inertia terms).
    load_path : {"aero", "mount"}
        Moment the nacelle puts on the airframe at its pivot. "aero" (default):
        eqs 20 + 22 term by term, the aerodynamic pivot moment, the nacelle's
        inertial reaction -I_n (theta'' + q') and the rotor's gyroscopic
        moment. "mount": the moment of the spring and damper
        (K theta + C theta'), which by eqs 5-6 is the same sum (a check).
    rotor_gyro : bool
        With ``load_path=aero``: include the rotor's gyroscopic moment
        -omega x h (h = I_x Omega along the rotor axis, omega the nacelle's
        inertial rate) in the moment on the airframe (default True). False is
        eqs 20-22 as printed, which leave it out. The engines are thrust-only
        (JSBSim's propeller cannot hold this rotor's tiny inertia, see
        aircraft/whirl12/NOTES.md), so the coupling is its only place; it is
        counted once in either load path. ``load_path=mount`` carries it
        always (False is refused there).
    excitation : {"all", "elevator", "antisymmetric", "symmetric", "left", "right", "none"}
        What starts the response at ``doublet_start_s``. "elevator": the
        paper's elevator doublet (symmetric: reaches the symmetric whirl mode
        only). "antisymmetric": an antisymmetric offset of the nacelles,
        ``offset_deg`` in theta and psi, opposite on the two sides (as their
        rotors' symmetry maps one side onto the other). "symmetric": the
        same offset, alike on both sides. "left", "right": ``offset_deg`` on
        that nacelle alone. "all" (default): the doublet and the
        antisymmetric offset, so that every whirl mode of the twin is
        excited. "none": neither (a run disturbed by a gust, turbulence or a
        surface pulse only).
    offset_deg : float
        Size of the nacelle offset, deg (default 0.02), in theta and in psi.
    gust_mps : float
        Peak of a discrete gust, m/s (default 0: no gust). Positive: upward
        (vertical) or from the right (lateral); :mod:`pyjsb_whirl.core.disturbance`.
    gust_length_m : float
        The gust's gradient distance H, m (default 10): the 1-cosine peaks H
        into the gust and ends at 2 H; the sharp gust is held for H / V.
    gust_direction : {"vertical", "lateral"}
    gust_shape : {"1-cosine", "sharp"}
    gust_start_s : float
        When the gust front reaches the CG, s (default 1). A hub ahead of the
        CG meets it x / V earlier (with ``flow=local``; ``flow=aircraft``:
        the hubs see the flow at the CG, as eqs 7-8 write it).
    turbulence : {"none", "light", "moderate", "severe"}
        Continuous turbulence by JSBSim's Milspec (Dryden) model at the
        MIL-HDBK-1797 level (W20 15, 30, 45 kt; :data:`pyjsb_whirl.core.disturbance.TURBULENCE`).
    turbulence_seed : int
        Seed of the turbulence's random generator, 1 to 2^31 - 2 (default
        1): the same seed gives the same turbulence, in any process.
    turbulence_start_s, turbulence_s : float
        When the turbulence starts (default 1 s) and how long it lasts
        (default 0: to the end of the run), s; after it the response is
        watched decay (or not).
    turbulence_scale : float
        A factor on the level's W20 (default 1): the turbulence envelope
        scans the intensity with it (below 1000 ft the Dryden intensities
        are proportional to W20).
    pulse_surface : {"none", "aileron", "rudder", "elevator"}
        A surface pulse at ``doublet_start_s``: ``pulse_deg`` added to the
        surface's command for ``pulse_s`` s.
    pulse_deg, pulse_s : float
        Size (deg) and length (s, default 0.1) of the surface pulse.
    pilot : {"none", "hold"}
        "hold": a test pilot holds the trimmed speed (throttle), pitch
        attitude (elevator) and wings level (aileron) with slow loops
        (:mod:`pyjsb_whirl.jsb.pilot`), so that a long disturbed run stays at
        its test speed; "none" (default): the controls stay at trim.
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
    coupling : {"predicted", "held"}
        When the nacelle's loads and the angles and rates the FCS reads are
        taken for, in each JSBSim step (:func:`pyjsb_whirl.core.kernel.outputs`).
        JSBSim's frame propagates the airframe first and then computes its
        FCS and forces at the new instant, so what Python writes before
        ``fdm.run()`` acts one step later than it was computed for.
        "predicted" (default): the loads extrapolated to that instant
        (2 F(t) - F(t - dt)) and the angles and rates there by Taylor's
        series: the coupled step's error is second order in dt (the
        closed-loop damping converges on the linear model like dt^2,
        docs/validation.md). "held" (0.2's): the loads of t held over the
        step and the FCS's signals of mid-step: first order.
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
    flow: str = "local"
    base_motion: str = "kinematic"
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
    excitation: str = "all"
    offset_deg: float = 0.02
    gust_mps: float = 0.0
    gust_length_m: float = 10.0
    gust_direction: str = "vertical"
    gust_shape: str = "1-cosine"
    gust_start_s: float = 1.0
    turbulence: str = "none"
    turbulence_seed: int = 1
    turbulence_start_s: float = 1.0
    turbulence_s: float = 0.0
    turbulence_scale: float = 1.0
    pulse_surface: str = "none"
    pulse_deg: float = 0.0
    pulse_s: float = 0.1
    pilot: str = "none"
    coupling: str = "predicted"

    def __post_init__(self) -> None:
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                raise UserError(f"option '{name}' must be one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        for name in ("dt", "t_end", "doublet_step_s", "amplitude_bound_deg", "gust_length_m", "pulse_s",
                     "turbulence_scale"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise UserError(f"option '{name}' must be a positive number, got {v!r}")
        for name in ("doublet_deg", "doublet_start_s", "altitude_m", "offset_deg", "gust_mps", "gust_start_s",
                     "turbulence_start_s", "turbulence_s", "pulse_deg"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise UserError(f"option '{name}' must be a finite number, got {v!r}")
        for name in BOOLEANS:
            if not isinstance(getattr(self, name), bool):
                raise UserError(f"option '{name}' must be true or false, got {getattr(self, name)!r}")
        for name in INTEGERS:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not SEED_RANGE[0] <= v <= SEED_RANGE[1]:
                raise UserError(f"option '{name}' must be a whole number from {SEED_RANGE[0]} to {SEED_RANGE[1]}, "
                                f"got {v!r}")
        if self.load_path == "mount" and not self.rotor_gyro:
            raise UserError("option 'rotor_gyro' false needs load_path=aero: the mount's moment always carries "
                            "the rotor's gyroscopic moment")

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
    if name in INTEGERS:
        try:
            f = float(value)
        except (TypeError, ValueError):
            raise UserError(f"option '{name}' must be a whole number, got {value!r}") from None
        if not (math.isfinite(f) and f == int(f)):
            raise UserError(f"option '{name}' must be a whole number, got {value!r}")
        return int(f)
    try:
        return float(value)
    except (TypeError, ValueError):
        raise UserError(f"option '{name}' must be a number, got {value!r}") from None

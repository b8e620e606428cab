"""Which settings each command honours: a setting it cannot honour is refused in one line naming it.

A setting is *given* when the user wrote it (``--set NAME=VALUE`` or a
table of ``--params FILE``; :attr:`pyjsb_whirl.jsb.config.Config.given`).
A command that would silently run without it refuses instead. This is the
policy the command line and the Python API (:mod:`pyjsb_whirl.study.api`)
share, one validation path; the refusals of commands and flags the API does
not have (``tune``, ``reproduce``, ``airframe``, ``sweep --control``,
``flutter --match-speed``) are the CLI's own, :mod:`pyjsb_whirl.cli.settings`.

* ``run SCRIPT``: the script owns the run's step and end time (``<run dt
  end>``), its initial condition (altitude) and its events (the doublet):
  :data:`SCRIPT_OWNED` are refused; ``control`` is honoured (the loop is
  closed after the trim, as ``--control on`` does);
* ``flutter --model isolated``: the aircraft is held fixed and nothing is
  simulated: every run option and controller setting is refused, and so are
  ``--control`` and ``--tol``; ``--match-speed`` belongs to it alone;
* ``map`` and ``campbell`` (:func:`for_grid`): the isolated model reads the
  nacelle parameters alone, as ``flutter --model isolated``; the coupled one
  is the linear model (:func:`for_linear`); an axis is named by its flag;
* ``design`` (:func:`for_design`): the loop, the structure and the gains it
  sets itself, and the models its linear model holds its own cases of.

And by the controller structure (:func:`for_structure`, called by
:func:`pyjsb_whirl.study.config.build_config`): the FCS system runs one
structure at a time, so a gain of another one would be read by nothing. Each
structure of the registry (:mod:`pyjsb_whirl.linear.structures`) names the
settings it alone reads (the paper's PID its gains, the derivative filter and
the rate source; the per-side law the names under ``k.`` and ``per-side.``)
and whether it drives the elevator (``surfaces=aileron,rudder,elevator``); a
given setting of a structure not in force is refused. The sensor model, the
servos and the rate limit act in all.
"""
from __future__ import annotations

from ..core.errors import UserError
from ..core.options import DISTURBANCE_OPTIONS, option_names
from ..jsb import fcs
from ..linear import structures
from ..linear.structures.per_side import SCHEDULE
from . import aliases

SCRIPT_OWNED = ("dt", "t_end", "altitude_m", "doublet_deg", "doublet_start_s", "doublet_step_s")


def for_structure(cfg, structure: str, default: bool = False) -> None:
    """Refuse a given setting that ``structure`` (a name of :data:`pyjsb_whirl.linear.structures.REGISTRY`)
    does not read: another structure's own (its names in their order, then its prefixes in the order
    given), and the elevator if ``structure`` does not drive it.

    ``default``: the structure is the system's default, not the user's choice (said in the message).
    """
    chosen = "the default" if default else "chosen"
    this = structures.named(structure)
    for other in structures.REGISTRY.values():
        if other is this:
            continue
        for name in [*other.settings, *(n for n in cfg.given if n.startswith(other.prefixes))]:
            if name in cfg.given:
                raise UserError(f"{cfg.given[name]} is not used by the {this.title} ({chosen}): "
                                f"it is a setting of {other.law}; {this.hint}")
    if this.no_elevator is not None:
        for name in ("surfaces", "use-elevator"):
            if name in cfg.given and cfg.gains.get("use-elevator", 0.0) >= 0.5:
                raise UserError(f"{cfg.given[name]} is not used by the {this.title} ({chosen}): {this.no_elevator}")


def refuse(given: dict, names, command: str, why: str) -> None:
    """:class:`UserError` for the first of ``names`` the user gave (``given``: :attr:`Config.given`)."""
    for name in names:
        if name in given:
            raise UserError(f"{given[name]} is not used by {command}: {why}")


def for_script_run(given: dict) -> None:
    """Called by :func:`pyjsb_whirl.study.config.build_config` for a script's configuration (CLI and API)."""
    refuse(given, SCRIPT_OWNED, "a script run",
           "the script sets the step and end time (<run dt end>), the initial condition and the doublet; "
           "edit the script, or use sweep or flutter --model coupled")


def controller_settings(cfg) -> list[str]:
    """The controller settings the user gave (FCS names and aliases), in the order given."""
    names = set(fcs.setting_names(cfg.root)) | set(aliases.NAMES)
    return [n for n in cfg.given if n in names]


#: the actuators' settings: the pilot's commands and the surface pulses pass the actuators too
ACTUATOR_SETTINGS = ("rate-limit-deg_s", "aileron.backlash-deg", "rudder.backlash-deg",
                     "actuator.rate_limit_deg_s", "actuator.backlash_deg")


def for_control_off(cfg) -> None:
    """Refuse a controller setting when the loop stays open (``control`` off): it would change nothing.

    The actuators' settings are honoured while the aileron or the rudder moves open loop (``pilot=hold``,
    ``pulse_surface=aileron|rudder``).
    """
    if cfg.options.control != "off":
        return
    o = cfg.options
    moved = o.pilot != "none" or o.pulse_surface in ("aileron", "rudder")
    for name in controller_settings(cfg):
        if not (moved and name in ACTUATOR_SETTINGS):
            raise UserError(f"{cfg.given[name]} has no effect with control off: the whirl-suppression "
                            f"controller is not running; add --control on (or leave the setting out)")


#: run options the linear model does not read: it is linearised about the trim, not stepped or disturbed
LINEAR_UNUSED = ("dt", "t_end", "doublet_deg", "doublet_start_s", "doublet_step_s", "amplitude_bound_deg",
                 *DISTURBANCE_OPTIONS)


def for_linear(cfg, plot: bool = False, command: str = "linear") -> None:
    """Refuse the options the linear model does not read (``dt`` only matters through a sensor delay in
    frames, when the controller is in the model: ``control`` on or ``plot``); ``command`` names the
    command in the message (``map --model coupled`` runs the linear model too)."""
    unused = list(LINEAR_UNUSED)
    frames = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    if (cfg.options.control == "on" or plot) and frames.get("sensor-model", 0.0) >= 0.5 \
            and frames.get("sensor.delay-frames", 0.0) > 0:
        unused.remove("dt")                 # the delay line's frames of dt, in the linear model a delay of frames x dt
    refuse(cfg.given, unused, command, "the linear model is linearised about the trim at each speed; it is not "
           "stepped in time nor disturbed (use sweep or run for time responses)")
    if not plot:
        for_control_off(cfg)


def for_isolated(cfg, control_flag, tol_flag) -> None:
    why = "the isolated model holds the aircraft fixed and runs no simulation; use --model coupled"
    refuse(cfg.given, option_names(), "flutter --model isolated", why)
    refuse(cfg.given, controller_settings(cfg), "flutter --model isolated", why)
    for flag, value in (("--control", control_flag), ("--tol", tol_flag)):
        if value is not None:
            raise UserError(f"{flag} is not used by flutter --model isolated: {why}")


def for_grid(cfg, command: str, model: str, control_flag=None) -> None:
    """``map`` and ``campbell``: the isolated model reads the nacelle parameters alone (every run option
    and controller setting refused, ``--control`` too); the coupled one is the linear model
    (:func:`for_linear`). ``cfg.given`` names the grid's axes by their flags (``--x k_theta``)."""
    if model == "isolated":
        why = "the isolated nacelle holds the aircraft fixed and runs no simulation nor controller; use --model coupled"
        if control_flag is not None:
            raise UserError(f"--control is not used by {command} --model isolated: {why}")
        refuse(cfg.given, option_names(), f"{command} --model isolated", why)
        refuse(cfg.given, controller_settings(cfg), f"{command} --model isolated", why)
    else:
        for_linear(cfg, command=f"{command} --model coupled")


#: the sensor, servo and backlash models: the design's linear model holds its own robustness cases instead
SENSOR_AND_SERVO = ("sensor-model", "sensor.lag-s", "sensor.noise-rad_sec", "sensor.delay-frames",
                    "sensor.quantum-rad_sec", "servo.bandwidth-hz", "aileron.backlash-deg", "rudder.backlash-deg",
                    "sensor.lag_s", "sensor.delay_s", "sensor.noise", "actuator.backlash_deg", "actuator.bandwidth_hz")


def for_design(cfg, check: bool = True) -> None:
    """Refuse what ``design`` does not read: the loop and the structure it sets itself, the gains it searches,
    the sensor and servo models (its cases are lag 0, 5 ms and one frame of delay), the disturbances but the
    nacelle offset (its check excites every mode), and with ``check`` off the JSBSim runs' own options."""
    refuse(cfg.given, ["control"], "design", "it closes the loop itself (the JSBSim check runs control on)")
    refuse(cfg.given, ["structure"], "design", "the structure designed is --structure")
    refuse(cfg.given, SCHEDULE, "design", "it designs the gains at authority 1 at every speed; schedule the "
           "designed gains in the runs that use them (flutter, linear --control on)")
    searched = [n for n in cfg.given if structures.owner(n) is not None]
    refuse(cfg.given, searched, "design", "it is one of the settings the design searches")
    refuse(cfg.given, SENSOR_AND_SERVO, "design", "its linear model holds its own cases (sensor lag 0 and 5 ms, "
           "one frame of delay) and no servo or backlash; check a model of them with linear --control on")
    refuse(cfg.given, [n for n in DISTURBANCE_OPTIONS if n != "offset_deg"], "design",
           "its JSBSim check excites every mode (excitation=all) undisturbed; qualify the gains with "
           "flutter --model coupled --control on --qualify moderate")
    if not check:
        refuse(cfg.given, ["t_end", "amplitude_bound_deg"], "design --no-check",
               "only the JSBSim check runs in time; leave out --no-check")

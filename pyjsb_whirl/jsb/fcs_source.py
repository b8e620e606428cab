"""The FCS system file from its table: ``systems/whirl-suppression.xml`` is generated here.

The file is about 1,400 lines of JSBSim components, most of them the same
block repeated for each nacelle site (left, right), each axis (pitch theta,
yaw psi) and each surface (aileron, rudder, elevator). This module holds the
table of sites, axes and surfaces, the declared settings (default and
documented range of each), and one function per kind of block; the committed
file is its output, byte for byte (``tests/test_fcs_source.py`` regenerates
it and compares). Edit the table or the blocks here, then write the file::

    python -m pyjsb_whirl.jsb.fcs_source --write     # regenerate systems/whirl-suppression.xml
    python -m pyjsb_whirl.jsb.fcs_source --check     # exit 1 (with a diff) when the file differs

The file itself stays plain JSBSim XML: the stock ``jsbsim`` command loads it,
and :mod:`pyjsb_whirl.jsb.fcs` reads its declarations at run time (a root of
one's own may carry an edited copy). ``design --write`` and ``tune --write``
rewrite the declared defaults in the file; in this repository the new values
belong in :data:`DEFAULTS` too, or the check fails (it names them).

Signal flow and conventions are in the file's own header (:data:`HEADER`).

The controller structures (one module each in ``pyjsb_whirl/linear/structures/``, which holds
everything else of a structure: its name and code, settings, linear block and design variables)
have their blocks here, because the file is one JSBSim system whose components run in the order
written and whose declarations are grouped by topic: a structure's blocks are interleaved with
the shared sensing, shaping and servo channels, and this layer cannot import the linear one.
Each structure's place:

* ``paper`` (code 0): its settings in :func:`declarations` (``source``, the PID gains, the
  derivative filter), its sensed rates in :func:`sensing_channel`, its PIDs in :func:`pid_channel`;
* ``per-side`` (code 1): its settings in :func:`declarations` (``per-side.*``, ``k.*``), its law in
  :func:`per_side_channel` and :func:`_per_side_row`;
* the choice between them: the ``structure`` declaration and its comment in :func:`declarations`
  (each code listed as ``CODE = NAME``, which ``tests/test_structures.py`` holds to the registry),
  the per-side gate ``per-side/on`` and the switch ``<surface>-cmd-rad`` at the end of
  :func:`pid_channel` (``structure LT 0.5``: the PID; ``per-side/on``: the gain matrix).

A new structure adds its settings to :data:`DEFAULTS` and :func:`declarations`, its channel to
:func:`generate` and a test of its code to that switch.

References (the command shaping of :func:`limiter_channel`, setting ``rate-limiter``)
-------------------------------------------------------------------------------------
* Rundqwist, L., Hillgren, R. (1996). Phase compensation of rate limiters in JAS 39 Gripen.
  AIAA Atmospheric Flight Mechanics Conference, AIAA paper 96-3368 (the phase-compensated
  limiter, mode 1: the limiter behind a differentiator, closed by a feedback of the deficit).
* Duda, H. (1997). Prediction of pilot-in-the-loop oscillations due to rate saturation.
  J. Guidance, Control, and Dynamics 20(3), 581-587 (the describing function of a saturated
  rate limiter: its phase lag, up to 90 deg, is what destabilises the loop).
* ArduPilot, "Limit cycle detection" (servo slew-rate limit ``SMAX``), ardupilot.org docs: the
  loop's gain lowered when the actuator's slew rate exceeds a limit (the idea of mode 2).
"""
from __future__ import annotations

import argparse
import difflib
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from ..core.validation import SURFACE_TRAVEL_DEG
from .paths import ROOT, SYSTEM_FILE_NAME

# --------------------------------------------------------------------- the table

#: nacelle sites, in the order of every per-site block
SITES = ("left", "right")


@dataclass(frozen=True)
class Axis:
    """A nacelle axis: the sensed rate of the paper's PID (``pitch``) and the nacelle angle it is the rate of."""

    name: str            #: pitch, yaw (``whirl/control/<name>-rate-rad_sec``)
    angle: str           #: theta, psi (``whirl/<site>/<angle>-dot-rad_sec``)
    seed: int            #: the paper path's noise generator (the per-side sensors take 3 onwards)
    surface: str         #: the surface the paper's PID drives from this axis
    equation: str        #: the paper's equation of that PID


AXES = (Axis("pitch", "theta", 1, "aileron", "25"), Axis("yaw", "psi", 2, "rudder", "26"))


@dataclass(frozen=True)
class Surface:
    """A control surface the whirl controller commands."""

    name: str
    channel: str | None          #: the JSBSim channel of its actuator here (None: the aircraft's channel owns it)
    gated_by: str | None = None  #: a setting that multiplies its per-side command (0 or 1)

    @property
    def travel_deg(self) -> float:
        """The surface's stop, deg: the pilot's full command (the one table, core.validation)."""
        return SURFACE_TRAVEL_DEG[self.name]


SURFACES = (Surface("aileron", "Roll"), Surface("rudder", "Yaw"), Surface("elevator", None, gated_by="use-elevator"))
#: the longest sensor (transport) delay, FCS frames
DELAY_FRAMES = 20
PREFIX = "whirl/control/"


def per_side_inputs() -> list[str]:
    """The per-side gain matrix's columns, ``left-theta-dot`` ... ``right-psi``: rates first, then angles."""
    return ([f"{s}-{a.angle}-dot" for s in SITES for a in AXES] +
            [f"{s}-{a.angle}" for s in SITES for a in AXES])


@dataclass(frozen=True)
class Range:
    """The values a setting documents; :func:`pyjsb_whirl.jsb.fcs.check_setting` holds a value to it."""

    low: float
    high: float
    whole: bool                  #: whole numbers only
    what: str                    #: the message's words: "control setting '<name>' must be <what>"
    positive: bool = False       #: the low end excluded


#: the declared default of every setting, by setting name (``aileron.kp`` is ``whirl/control/aileron/kp``);
#: the gains are the paper's PID tuned by ``tune`` and the per-side design of ``design`` (docs/control.md)
DEFAULTS = {
    "enabled": 0, "source": 2,
    "aileron.kp": -0.216013, "aileron.ki": 1.44727, "aileron.kd": 0.000840055,
    "rudder.kp": -0.0540415, "rudder.ki": -3.15105, "rudder.kd": 0.00187313,
    "structure": 1, "use-elevator": 0, "per-side.rolloff-s": 0.008, "per-side.washout-rad_s": 1,
    "per-side.schedule.speed1-mps": 0, "per-side.schedule.authority1": 1,
    "per-side.schedule.speed2-mps": 100, "per-side.schedule.authority2": 1,
    "k.aileron.left-theta-dot": 0.151586, "k.aileron.left-psi-dot": 0.0528504,
    "k.aileron.right-theta-dot": -0.116268, "k.aileron.right-psi-dot": -0.259925,
    "k.rudder.left-theta-dot": 0.0692117, "k.rudder.left-psi-dot": -0.180029,
    "k.rudder.right-theta-dot": -0.0778935, "k.rudder.right-psi-dot": -0.1259,
    "k.aileron.left-theta": 0.547437, "k.aileron.left-psi": -0.299427,
    "k.aileron.right-theta": 0.270516, "k.aileron.right-psi": 3.86308,
    "k.rudder.left-theta": 0.369351, "k.rudder.left-psi": 0.765332,
    "k.rudder.right-theta": 0.490953, "k.rudder.right-psi": -1.32538,
    **{f"k.elevator.{j}": 0 for j in per_side_inputs()},
    "rate-limit-deg_s": 460, "servo.bandwidth-hz": 0,
    "rate-limiter": 0, "rate-limiter.share": 1, "rate-limiter.k-rad_s": 50, "rate-limiter.hold-s": 0.5,
    "aileron.backlash-deg": 0, "rudder.backlash-deg": 0,
    "derivative-filter-rad_s": 100,
    "sensor-model": 0, "sensor.lag-s": 0, "sensor.noise-rad_sec": 0, "sensor.delay-frames": 0,
    "sensor.quantum-rad_sec": 0,
}

_INF = math.inf
#: the documented range of the settings that have one (the others are gains: any finite number)
RANGES = {
    "rate-limit-deg_s": Range(0.0, _INF, False, "a positive rate, deg/s", positive=True),
    "aileron.backlash-deg": Range(0.0, _INF, False, "a width >= 0, deg"),
    "rudder.backlash-deg": Range(0.0, _INF, False, "a width >= 0, deg"),
    "derivative-filter-rad_s": Range(0.0, _INF, False, "a bandwidth >= 0 rad/s (0: no filter)"),
    "sensor-model": Range(0.0, 1.0, True, "0 (ideal) or 1 (modelled)"),
    "sensor.lag-s": Range(0.0, _INF, False, "a time constant >= 0, s"),
    "sensor.noise-rad_sec": Range(0.0, _INF, False, "a standard deviation >= 0, rad/s"),
    "sensor.delay-frames": Range(0.0, float(DELAY_FRAMES), True, f"a whole number of frames, 0 to {DELAY_FRAMES}"),
    "sensor.quantum-rad_sec": Range(0.0, _INF, False, "a step >= 0, rad/s"),
    "source": Range(0.0, 2.0, True, "0 (left), 1 (right) or 2 (mean)"),
    "servo.bandwidth-hz": Range(0.0, _INF, False, "a bandwidth >= 0 Hz (0: ideal servo)"),
    "rate-limiter": Range(0.0, 2.0, True, "0 (plain), 1 (phase-compensated) or 2 (rate-envelope gain)"),
    "rate-limiter.share": Range(0.0, 1.0, False, "a fraction of the rate limit, 0 < share <= 1", positive=True),
    "rate-limiter.k-rad_s": Range(0.0, _INF, False, "a bandwidth >= 0 rad/s"),
    "rate-limiter.hold-s": Range(0.0, _INF, False, "a time constant > 0, s", positive=True),
    "per-side.schedule.speed1-mps": Range(0.0, _INF, False, "a true airspeed >= 0, m/s"),
    "per-side.schedule.speed2-mps": Range(0.0, _INF, False, "a true airspeed >= 0, m/s"),
    "per-side.schedule.authority1": Range(0.0, _INF, False, "a factor >= 0 on the per-side gains"),
    "per-side.schedule.authority2": Range(0.0, _INF, False, "a factor >= 0 on the per-side gains"),
}


def _num(x: float) -> str:
    """A number as JSBSim reads it back exactly: the shortest repr (``0.3490658503988659``)."""
    return repr(float(x))


# --------------------------------------------------------------------- the file's text

HEADER = """\
<?xml version="1.0"?>
<!--
  whirl-suppression: active whirl-flutter suppression FCS for the twin
  prop-rotor aircraft (pyjsb_whirl).  Paper eqs. 25-26:

    delta_aileron_cmd = Kp_a*thetadot + Ki_a*int(thetadot) + Kd_a*d(thetadot)/dt
    delta_rudder_cmd  = Kp_r*psidot   + Ki_r*int(psidot)   + Kd_r*d(psidot)/dt

  thetadot / psidot are the nacelle pitch / yaw rates (rad/s) written every
  step by the Python coupling to whirl/{left,right}/{theta,psi}-dot-rad_sec.

  Signal flow (per axis, pitch -> aileron, yaw -> rudder):

    whirl/left|right rates => [source] => raw => [sensor model, optional]
      => whirl/control/pitch-rate-rad_sec => PID => (x enabled)
      => whirl/control/aileron-cmd-rad => [command shaping, optional]
      => whirl/control/rate-limiter/aileron-rad => [servo lag, optional]
      => whirl/control/servo/aileron-rad  (+ pilot fcs/aileron-cmd-norm * 20 deg)
      = fcs/aileron-cmd-total-rad => clip +-20 deg => actuator (rate limit)
      => backlash (hysteresis) => fcs/aileron-pos-rad

  SIGN CONVENTION (JSBSim / c172x sense):
    aileron: positive fcs/aileron-pos-rad = left aileron trailing edge down,
             right aileron trailing edge up -> positive (right-wing-down)
             rolling moment for a positive Cl_da.  As in c172x:
             fcs/left-aileron-pos-rad  = +fcs/aileron-pos-rad
             fcs/right-aileron-pos-rad = -fcs/aileron-pos-rad
    rudder:  positive fcs/rudder-pos-rad = trailing edge left -> negative
             (nose-left) yawing moment for the usual negative Cn_dr.
    The PID adds its output with a plus sign; the sign of the feedback is
    therefore set by the sign of the gains.

  UNITS OF THE GAINS: surface deflection in rad per (nacelle rate in rad/s)
  for kp, per rad (integral of the rate) for ki, per rad/s^2 for kd.

  All settings are properties with defaults declared below, so the stock
  jsbsim executable loads this file.  NOTE (JSBSim 1.3.3): a <property
  value=...> declared here does NOT override a property that already exists
  (declared earlier, e.g. in the aircraft file); and
  fdm.reset_to_initial_conditions() resets every property declared here back
  to the default below - set gains again after a reset.

  Integrator: FGPID with <ki type="trap"> (trapezoidal rule:
  I += ki*dt*(u[n]+u[n-1])/2).  FGPID's default without a type would be
  Adams-Bashforth 2 (I += ki*dt*(1.5u[n]-0.5u[n-1])), weakly unstable for the
  ~30 Hz whirl signal at coarse dt.  Derivative: backward difference
  (u[n]-u[n-1])/dt.  The PID always runs (its u[n-1] is always current, so
  switching on gives no derivative kick).  Its <trigger> is
  whirl/control/pid-trigger = 0 when enabled, -1 when disabled; a negative
  trigger zeroes and holds the integrator, so no wind-up happens while off
  and switching on starts from a zero integral.  The output is then passed
  through a <switch> on enabled, so whirl/control/*-cmd-rad is exactly 0.0
  when disabled, whatever the rates and gains: enabled=0 gives the open-loop
  (pilot-only) run bit for bit.

  Components run in the order written, every FCS frame.  Properties read
  before they are written in a frame hold the previous frame's value; the
  delay line and the backlash element use that on purpose.
-->
<system name="whirl-suppression">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      Active whirl-flutter suppression (paper eqs 25-26): nacelle-rate sensor
      model, PID from nacelle pitch rate to aileron and from yaw rate to rudder,
      rate-limited actuators, backlash. Every setting is a declared property
      under whirl/control/ with its default.
    </description>
  </fileheader>
"""


def _declare(prop: str, value) -> str:
    return f'  <property value="{value}">{prop}</property>\n'


def _setting(name: str) -> str:
    return _declare(PREFIX + name.replace(".", "/"), format(float(DEFAULTS[name]), ".6g"))


def _settings(*names: str) -> str:
    return "".join(_setting(n) for n in names)


def declarations() -> str:
    """The inputs the coupling writes and every setting with its default, each with what it means."""
    inputs = ([f"whirl/{s}/{a.angle}-dot-rad_sec" for s in SITES for a in AXES] +
              [f"whirl/{s}/{a.angle}-rad" for s in SITES for a in AXES])
    surfaces = [x.name for x in SURFACES]
    pid_gains = [f"{a.surface}.k{g}" for a in AXES for g in "pid"]
    rate_gains = [f"k.{x}.{j}" for x in surfaces for j in per_side_inputs()[:2 * len(SITES)]]
    angle_gains = [f"k.{x}.{j}" for x in surfaces for j in per_side_inputs()[2 * len(SITES):]]
    backlash = [f"{x.name}.backlash-deg" for x in SURFACES if x.channel is not None]
    return f"""
  <!-- Inputs written by the Python coupling (declared so stock JSBSim loads). -->
{"".join(_declare(p, 0) for p in inputs)}
  <!-- Controller on/off: 0 = off (PID output exactly 0, integrator reset and
       held), 1 = on.  Values >= 0.5 count as on. -->
{_setting("enabled")}
  <!-- Which nacelle feeds the controller:
         0 = left nacelle, 1 = right nacelle, 2 = mean of both (default).
       (< 0.5 -> left, < 1.5 -> right, otherwise mean.) -->
{_setting("source")}
  <!-- PID gains (rad of surface per rad/s, per rad, per rad/s^2). -->
{_settings(*pid_gains)}

  <!-- CONTROLLER STRUCTURE (pyjsb_whirl.study.design, docs/control.md):
         0 = paper: the two PIDs of eqs 25-26 on the selected (mean) rates;
         1 = per-side: a static gain matrix from the four nacelle rates
             (left/right theta-dot, psi-dot, rad/s) and the four nacelle angles
             (rad; the integral of the rates) to the surfaces (rad):
               delta_s = sum_j k/s/j-dot * rate_j + k/s/j * angle_j,
               s = {", ".join(surfaces)}
             then a roll-off and the sensor model's lag and delay applied to each surface
             command (for a static gain lag and delay commute with it, so this
             is the same as lagging each of the four sensors). Sensor noise and
             quantisation act on each of the four rate sensors, before the gain.
       The elevator is used only with whirl/control/use-elevator = 1
       (set surfaces=aileron,rudder,elevator): its command is added to the
       aircraft's elevator command (aircraft/whirl12/whirl12.xml); it is
       exactly 0 otherwise. -->
  <!-- default 1 (per-side): the design below beats the paper's PIDs on the whole aircraft
       (48.8 against 38.1 m/s, docs/control.md); structure 0 runs the paper's PIDs -->
{_settings("structure", "use-elevator")}\
  <!-- per-side roll-off: a first-order low-pass 1/(tau s + 1) on every per-side command,
       tau in s (0 = none). It keeps the loop out of the forward whirl (~540 rad/s) and
       the surfaces' rates down (docs/control.md). -->
{_setting("per-side.rolloff-s")}\
  <!-- washout of the angle terms, s/(s + w), w in rad/s: the nacelles trim at a static
       deflection (0.1-0.45 deg at 38-60 m/s) that the angle gains must not turn into a
       surface offset when the loop closes -->
{_setting("per-side.washout-rad_s")}\
  <!-- AIRSPEED SCHEDULE of the per-side gains (issue 18): every per-side command is multiplied by
       the authority a(V), V the true airspeed (velocities/vt-fps), interpolated linearly between
       the breakpoints (speed1, authority1) and (speed2, authority2), m/s, and held beyond them, as
       a JSBSim table of two rows interpolates. The defaults (authority 1 at both) make a exactly
       1: the unscheduled loop, bit for bit. The linear model takes a at its trim speed. -->
{_settings("per-side.schedule.speed1-mps", "per-side.schedule.authority1", "per-side.schedule.speed2-mps",
           "per-side.schedule.authority2")}\
  <!-- per-side gains, rad of surface per rad/s of nacelle rate: the defaults are the design of
       pyjsb-whirl design (co-rotating, aileron + rudder; docs/control.md) -->
{_settings(*rate_gains)}\
  <!-- per-side angle gains, rad of surface per rad of nacelle angle (the integral of the rate) -->
{_settings(*angle_gains)}
  <!-- Actuator rate limit, deg/s (both surfaces; read every frame). -->
{_setting("rate-limit-deg_s")}
  <!-- SERVO MODEL (actuator.bandwidth_hz): a first-order servo of bandwidth f (-3 dB),
       w/(s + w), w = 2 pi f, on the whirl controller's command to each surface (aileron,
       rudder, elevator; lag_filter, Tustin), before the clip and the rate-limited actuator.
       The pilot's commands (trim, the elevator doublet) go around it, so the experiment's
       excitation is the same with any servo. 0 = ideal servo (default: exact bypass). -->
{_setting("servo.bandwidth-hz")}
  <!-- COMMAND SHAPING against the rate limit (issue 18; docs/control.md, "A rate limiter that
       keeps the phase"), on each surface's whirl command before the servo and the actuator:
         whirl/control/rate-limiter   0 = plain (default): the command goes to the actuator
                                      untouched and the actuator's rate limit acts alone;
                                      1 = phase-compensated rate limiter: the command's rate plus a
                                      feedback of the deficit, k (u - y), limited to share x the rate
                                      limit and integrated; it reverses with the command, not when
                                      its output meets the command, so it trades the plain
                                      limiter's phase lag for a gain reduction;
                                      2 = rate-envelope gain: the command times
                                      min(1, share x rate limit / envelope of its rate); the phase
                                      is kept, the amplitude shrinks.
       Below the limit (deficit 0, envelope under share x limit) both are exact pass-throughs,
       so the small-signal loop, and the linear model, are the plain loop's. The limiter
       integrates only while the loop is closed (no state through the trim).
         rate-limiter/share   the fraction of the actuator's rate limit given to the whirl
                              command (the rest is the pilot's), 0 < share <= 1;
         rate-limiter/k-rad_s bandwidth k of the deficit feedback of 1, rad/s (0: none;
                              large: the plain limiter);
         rate-limiter/hold-s  decay time constant of the rate envelope of 2, s. -->
{_settings("rate-limiter", "rate-limiter.share", "rate-limiter.k-rad_s", "rate-limiter.hold-s")}
  <!-- Backlash (full hysteresis width, deg) between actuator and surface.
       0 = none (exact pass-through). -->
{_settings(*backlash)}
  <!-- SENSOR MODEL.  JSBSim's <sensor> takes only fixed numbers, so the
       sensor is built from property-driven components instead:
         whirl/control/sensor-model   0 = ideal sensor (default): the
                                      selected rates go to the PID untouched;
                                      1 = apply the effects below, in the
                                      order lag -> noise -> delay -> quantize.
       Each effect is also off (exact bypass) while its parameter is 0:
         whirl/control/sensor/lag-s          first-order lag time constant, s
                                             (1/(tau s + 1), Tustin);
         whirl/control/sensor/noise-rad_sec  std dev of additive Gaussian
                                             noise, rad/s (private generators,
                                             seeds {AXES[0].seed} {AXES[0].name} / {AXES[1].seed} {AXES[1].name}, so the
                                             FDM's random sequence, e.g.
                                             turbulence, is not touched);
         whirl/control/sensor/delay-frames   transport delay in whole FCS
                                             frames, 0..{DELAY_FRAMES} (rounded; more
                                             is clipped to {DELAY_FRAMES}); delay in s =
                                             frames * simulation/dt;
         whirl/control/sensor/quantum-rad_sec  quantization step (LSB), rad/s;
                                             rounds to the nearest multiple.
       All may be changed at run time. -->
  <!-- Derivative filter of the PID: D(s) = kd N s / (s + N), the form of
       MATLAB/Simulink's PID Controller block (the paper's tool), whose default
       filter coefficient is N = 100 rad/s. Without it the ideal derivative
       closes an algebraic loop through the surfaces' direct effect on beta'
       (rudder side force) and alpha', which in turn drive the nacelle through
       the inertial terms of eqs 5-6: a fast real pole (~ 2000 1/s) that a
       coarse step hides and a fine one shows. N in rad/s; 0 turns the filter
       off (ideal derivative). -->
{_setting("derivative-filter-rad_s")}
{_settings("sensor-model", "sensor.lag-s", "sensor.noise-rad_sec", "sensor.delay-frames", "sensor.quantum-rad_sec")}"""


# --------------------------------------------------------------------- component blocks (4-space indent)

def _pure_gain(name: str, inp: str, gain, clip: float | None = None) -> str:
    clipto = "" if clip is None else (f"      <clipto>\n        <min>{_num(-clip)}</min>\n"
                                      f"        <max>{_num(clip)}</max>\n      </clipto>\n")
    return (f'    <pure_gain name="{name}">\n      <input>{inp}</input>\n      <gain>{gain}</gain>\n'
            f"{clipto}    </pure_gain>\n")


def _filter(kind: str, name: str, inp: str, c1: str) -> str:
    return f'    <{kind} name="{name}">\n      <input>{inp}</input>\n      <c1>{c1}</c1>\n    </{kind}>\n'


def _switch(name: str, default, *tests: tuple[str, list[str]]) -> str:
    """A switch: the first test (value, conditions; several are ANDed) that holds wins, else ``default``."""
    out = f'    <switch name="{name}">\n      <default value="{default}"/>\n'
    for value, conds in tests:
        logic = ' logic="AND"' if len(conds) > 1 else ""
        out += f'      <test{logic} value="{value}">\n' + "".join(f"        {c}\n" for c in conds) + "      </test>\n"
    return out + "    </switch>\n"


def _function(name: str, body: str) -> str:
    """An fcs_function; ``body`` is the function's element, indented for its place (8 spaces)."""
    return f'    <fcs_function name="{name}">\n      <function>\n{body}      </function>\n    </fcs_function>\n'


def _max_floor(prop: str, floor: str, indent: int = 8) -> str:
    """``max(prop, floor)``: a bandwidth or a step that is never 0."""
    p = " " * indent
    return f"{p}<max>\n{p}  <property>{prop}</property>\n{p}  <value>{floor}</value>\n{p}</max>\n"


def _guarded(op: str, first: str, prop: str, floor: str) -> str:
    """``<op>first max(prop, floor)</op>``."""
    return f"        <{op}>\n          {first}\n{_max_floor(prop, floor, 10)}        </{op}>\n"


def _quantizer(name: str, prop: str) -> str:
    return _function(name, _guarded("roundmultiple", f"<property>{prop}</property>", PREFIX + "sensor/quantum-rad_sec",
                                    "1.0e-12"))


def _delay_line(stage, first: str) -> str:
    """Stages ``DELAY_FRAMES`` .. 1, last-stage-first: stage k reads stage k - 1 of the previous frame."""
    out = ""
    for k in range(DELAY_FRAMES, 0, -1):
        inp = stage(k - 1) if k > 1 else first
        out += f'    <pure_gain name="{stage(k)}"><input>{inp}</input><gain>1.0</gain></pure_gain>\n'
    return out


SENSOR_ON = PREFIX + "sensor-model GE 0.5"


# --------------------------------------------------------------------- channels

def sensing_channel() -> str:
    """The paper's path: per axis the selected (or mean) rate through lag, noise, delay and quantisation."""
    out = ('\n  <channel name="Whirl sensing">\n\n'
           "    <!-- lag-filter bandwidth 1/tau (guarded: never divides by 0) -->\n")
    for name, prop in (("per-side/rolloff-c1-rad_sec", "per-side/rolloff-s"), ("sensor/lag-c1-rad_sec", "sensor/lag-s")):
        out += _function(PREFIX + name, _guarded("quotient", "<value>1.0</value>", PREFIX + prop, "1.0e-6")) + "\n"
    for axis in AXES:
        ax, angle = axis.name, axis.angle
        sensor = PREFIX + f"sensor/{ax}-"
        rate = {s: f"whirl/{s}/{angle}-dot-rad_sec" for s in SITES}
        raw = PREFIX + f"{ax}-rate-raw-rad_sec"
        stage = lambda k: f"{sensor}delay{k:02d}-rad_sec"      # noqa: E731
        out += (f"    <!-- ================= {ax} rate (nacelle {angle}-dot) ================= -->\n\n"
                "    <!-- delay line: stage k holds the noisy signal of k frames ago.  Written\n"
                f"         last-stage-first; stage 1 reads {sensor}noisy-rad_sec before it is\n"
                "         updated this frame, i.e. last frame's value. -->\n")
        out += _delay_line(stage, f"{sensor}noisy-rad_sec") + "\n"
        mean = "".join(f"            <property>{rate[s]}</property>\n" for s in SITES)
        out += _function(PREFIX + f"{ax}-rate-mean-rad_sec",
                         f"        <product>\n          <value>0.5</value>\n          <sum>\n{mean}"
                         "          </sum>\n        </product>\n") + "\n"
        out += "    <!-- source: 0 left, 1 right, 2 mean -->\n"
        out += _switch(raw, PREFIX + f"{ax}-rate-mean-rad_sec",
                       *[(rate[s], [PREFIX + f"source LT {i + 0.5:g}"]) for i, s in enumerate(SITES)]) + "\n"
        out += _filter("lag_filter", f"{sensor}lagfilter-rad_sec", raw, PREFIX + "sensor/lag-c1-rad_sec") + "\n"
        out += _switch(f"{sensor}lagged-rad_sec", raw,
                       (f"{sensor}lagfilter-rad_sec", [PREFIX + "sensor/lag-s GT 0"])) + "\n"
        out += _function(f"{sensor}noisy-rad_sec",
                         f"        <sum>\n          <property>{sensor}lagged-rad_sec</property>\n"
                         f"          <product>\n            <property>{PREFIX}sensor/noise-rad_sec</property>\n"
                         f'            <random seed="{axis.seed}"/>\n          </product>\n        </sum>\n') + "\n"
        frames = PREFIX + "sensor/delay-frames"
        out += (f'    <switch name="{sensor}delayed-rad_sec">\n      <default value="{stage(DELAY_FRAMES)}"/>\n'
                f'      <test value="{sensor}noisy-rad_sec">\n        {frames} LT 0.5\n      </test>\n')
        out += "".join(f'      <test value="{stage(k)}"> {frames} LT {k + 0.5:g} </test>\n' for k in range(1, DELAY_FRAMES))
        out += "    </switch>\n\n"
        out += _quantizer(f"{sensor}quantfn-rad_sec", f"{sensor}delayed-rad_sec") + "\n"
        out += _switch(f"{sensor}quantized-rad_sec", f"{sensor}delayed-rad_sec",
                       (f"{sensor}quantfn-rad_sec", [PREFIX + "sensor/quantum-rad_sec GT 0"])) + "\n"
        out += "    <!-- sensed signal fed to the PID -->\n"
        out += _switch(PREFIX + f"{ax}-rate-rad_sec", raw, (f"{sensor}quantized-rad_sec", [SENSOR_ON])) + "\n"
    return out + "  </channel>\n"


def per_side_channel() -> str:
    """Structure 1: each surface a row of gains on the four rates and the four washed-out angles."""
    ps = PREFIX + "per-side/"
    out = ('\n  <channel name="Whirl per-side">\n\n'
           "    <!-- 1 while the per-side structure is on and the loop closed, else 0 -->\n")
    out += _switch(ps + "on", 0, ("1", [PREFIX + "enabled GE 0.5", PREFIX + "structure GE 0.5"])) + "\n\n"
    sc = ps + "schedule/"
    out += ("    <!-- the gains' authority a(V) (per-side.schedule.*): authority1 + (authority2 - authority1)\n"
            "         x clip((V - speed1) / (speed2 - speed1), 0, 1), V = 0.3048 vt-fps m/s (a two-row table;\n"
            "         speed2 <= speed1 is a step at speed1) -->\n")
    out += _function(ps + "authority",
                     f"        <sum>\n          <property>{sc}authority1</property>\n          <product>\n"
                     f"            <difference><property>{sc}authority2</property><property>{sc}authority1</property>"
                     "</difference>\n"
                     "            <max>\n              <value>0</value>\n              <min>\n"
                     "                <value>1</value>\n                <quotient>\n"
                     "                  <difference>\n"
                     "                    <product><value>0.3048</value><property>velocities/vt-fps</property></product>\n"
                     f"                    <property>{sc}speed1-mps</property>\n                  </difference>\n"
                     "                  <max>\n"
                     f"                    <difference><property>{sc}speed2-mps</property><property>{sc}speed1-mps</property>"
                     "</difference>\n"
                     "                    <value>1.0e-9</value>\n                  </max>\n"
                     "                </quotient>\n              </min>\n            </max>\n"
                     "          </product>\n        </sum>\n") + "\n"
    out += "    <!-- angle terms: each nacelle angle through the washout s/(s + w) -->\n"
    for s in SITES:
        for a in AXES:
            out += _filter("washout_filter", f"{ps}{s}-{a.angle}-washed-rad", f"whirl/{s}/{a.angle}-rad",
                           ps + "washout-rad_s")
    seeds = max(a.seed for a in AXES)          # the per-side sensors take the next ones
    out += ("\n    <!-- the four rate sensors: noise (private generators, "
            f"seeds {seeds + 1}-{seeds + len(SITES) * len(AXES)}) then quantisation, while\n"
            "         the sensor model is on; exact pass-through otherwise (rate + 0). The angle terms read\n"
            "         the nacelle angles, noise-free (a real system would integrate the sensed rates: a\n"
            "         random walk of sigma sqrt(dt t) rad, which the washout bounds; not modelled). -->\n")
    out += _switch(ps + "sensor-on", 0, ("1", [SENSOR_ON]))
    for s in SITES:
        for a in AXES:
            seeds += 1
            j = f"{ps}{s}-{a.angle}-dot-"
            out += _function(j + "noisy-rad_sec",
                             f"        <sum>\n          <property>whirl/{s}/{a.angle}-dot-rad_sec</property>\n"
                             f"          <product>\n            <property>{PREFIX}sensor/noise-rad_sec</property>\n"
                             f"            <property>{ps}sensor-on</property>\n"
                             f'            <random seed="{seeds}"/>\n          </product>\n        </sum>\n')
            out += _quantizer(j + "quantfn-rad_sec", j + "noisy-rad_sec")
            out += _switch(j + "sensed-rad_sec", j + "noisy-rad_sec",
                           (j + "quantfn-rad_sec", [SENSOR_ON, PREFIX + "sensor/quantum-rad_sec GT 0"]))
    for x in SURFACES:
        out += "\n" + _per_side_row(x)
    return out + "\n\n  </channel>\n"


def _per_side_row(x: Surface) -> str:
    ps = PREFIX + "per-side/"
    sx = f"{ps}{x.name}-"
    terms = "".join(f"          <product><property>{PREFIX}k/{x.name}/{j}</property>"
                    f"<property>{ps}{j}-{'sensed-rad_sec' if j.endswith('-dot') else 'washed-rad'}</property></product>\n"
                    for j in per_side_inputs())
    gate = f"          <property>{PREFIX}{x.gated_by}</property>\n" if x.gated_by else ""
    out = (f"    <!-- ===== {x.name}: gain matrix row, then the sensor model (lag, delay) ===== -->\n"
           + _function(sx + "raw-rad", f"        <product>\n          <property>{ps}on</property>\n{gate}"
                                       f"          <property>{ps}authority</property>\n"
                                       f"          <sum>\n{terms}          </sum>\n        </product>\n") + "\n")
    out += _filter("lag_filter", sx + "rollofffilter-rad", sx + "raw-rad", ps + "rolloff-c1-rad_sec") + "\n"
    out += _switch(sx + "rolledoff-rad", sx + "raw-rad", (sx + "rollofffilter-rad", [ps + "rolloff-s GT 0"])) + "\n"
    out += _filter("lag_filter", sx + "lagfilter-rad", sx + "rolledoff-rad", PREFIX + "sensor/lag-c1-rad_sec") + "\n"
    out += _switch(sx + "lagged-rad", sx + "rolledoff-rad",
                   (sx + "lagfilter-rad", [SENSOR_ON, PREFIX + "sensor/lag-s GT 0"]))
    stage = lambda k: f"{sx}delay{k:02d}-rad"      # noqa: E731
    out += _delay_line(stage, sx + "lagged-rad")
    out += ("\n    <!-- delayed command: the first test that holds wins, so the longest delay is tested first -->\n"
            f'    <switch name="{sx}cmd-rad">\n      <default value="{sx}lagged-rad"/>\n')
    out += "".join(f'      <test logic="AND" value="{stage(k)}"> {SENSOR_ON}\n'
                   f"        {PREFIX}sensor/delay-frames GE {k - 0.5:g} </test>\n" for k in range(DELAY_FRAMES, 0, -1))
    return out + "    </switch>\n"


def pid_channel() -> str:
    """Structure 0: the paper's PIDs (eqs 25-26), P and I on the sensed rate, D on its filtered copy."""
    out = ('\n  <channel name="Whirl PID">\n\n'
           "    <!-- 0 while enabled (integrate), -1 while disabled (integrator reset\n"
           "         to 0 and held). -->\n")
    out += _switch(PREFIX + "pid-trigger", -1, ("0", [PREFIX + "enabled GE 0.5"])) + "\n"
    out += "    <!-- derivative-filter bandwidth, guarded like the sensor lag (never 0 in the filter) -->\n"
    out += _function(PREFIX + "derivative-filter-c1-rad_s", _max_floor(PREFIX + "derivative-filter-rad_s", "1.0e-6"))
    for a in AXES:
        x, rate = PREFIX + a.surface, PREFIX + f"{a.name}-rate-"
        out += (f"\n    <!-- paper eq. {a.equation}: P and I on the sensed rate, D on its filtered copy -->\n"
                f'    <pid name="{x}-pi-rad">\n      <input>{rate}rad_sec</input>\n'
                f"      <kp>{x}/kp</kp>\n      <ki type=\"trap\">{x}/ki</ki>\n"
                f"      <trigger>{PREFIX}pid-trigger</trigger>\n    </pid>\n\n")
        out += _filter("lag_filter", f"{rate}dfilter-rad_sec", f"{rate}rad_sec", PREFIX + "derivative-filter-c1-rad_s")
        out += "\n" + _switch(f"{rate}for-d-rad_sec", f"{rate}rad_sec",
                              (f"{rate}dfilter-rad_sec", [PREFIX + "derivative-filter-rad_s GT 0"]))
        out += ("\n    <!-- previous frame's D output: read before it is recomputed below -->\n"
                + _pure_gain(f"{x}-d-prev-rad", f"{x}-d-rad", "1.0")
                + f'\n    <pid name="{x}-d-rad">\n      <input>{rate}for-d-rad_sec</input>\n'
                f"      <kd>{x}/kd</kd>\n    </pid>\n\n"
                "    <!-- a backward difference is the derivative half a frame back; the output is\n"
                "         held over the next frame: extrapolate it half a frame, to the frame time\n"
                "         (3/2 d - 1/2 d_prev), like the second-order integrators around it -->\n")
        out += _function(f"{x}-d-lead-rad",
                         "        <difference>\n"
                         f"          <product><value>1.5</value><property>{x}-d-rad</property></product>\n"
                         f"          <product><value>0.5</value><property>{x}-d-prev-rad</property></product>\n"
                         "        </difference>\n")
        out += (f'\n    <summer name="{x}-pid-rad">\n      <input>{x}-pi-rad</input>\n'
                f"      <input>{x}-d-lead-rad</input>\n    </summer>\n\n")
        out += _switch(f"{x}-cmd-rad", 0,
                       (f"{x}-pid-rad", [PREFIX + "enabled GE 0.5", PREFIX + "structure LT 0.5"]),
                       (PREFIX + f"per-side/{a.surface}-cmd-rad", [PREFIX + "per-side/on GE 0.5"]))
    return out + "\n  </channel>\n"


def _command(x: Surface) -> str:
    """The whirl controller's command to ``x``: the PID's switch, or the per-side row for a surface without a PID."""
    if any(a.surface == x.name for a in AXES):
        return PREFIX + f"{x.name}-cmd-rad"
    return PREFIX + f"per-side/{x.name}-cmd-rad"


RATE_LIMITER = PREFIX + "rate-limiter"


def _shaped(x: Surface) -> str:
    """The whirl command to ``x`` after the command shaping of ``rate-limiter`` (the servo's input)."""
    return PREFIX + f"rate-limiter/{x.name}-rad"


def _clamp(prop: str, bound: str) -> str:
    """``max(-bound, min(bound, prop))``, 8 spaces in."""
    return ("        <max>\n          <product><value>-1.0</value><property>" + bound + "</property></product>\n"
            "          <min>\n            <property>" + prop + "</property>\n"
            "            <property>" + bound + "</property>\n          </min>\n        </max>\n")


def limiter_channel() -> str:
    """Command shaping against the actuator's rate limit (setting ``rate-limiter``), per surface.

    With ``u`` the whirl command, ``y`` the shaped one, ``R`` = share x the actuator's rate limit,
    per FCS frame of ``dt`` (every quantity a property; states read before they are written hold
    the previous frame's value):

    * 1, phase-compensated: ``d = u - u_prev + k dt e_prev`` (the step the command asks for, plus
      the deficit feedback), ``step = clamp(d, +-R dt)``, ``e = (1 - k dt) e_prev + (d - step)``,
      ``y = u - e``; so ``y - y_prev = step``: its rate never exceeds R. While the limit is not
      reached, ``d - step`` is exactly 0 and a zero deficit stays exactly 0: ``y = u - 0 = u``.
      Saturated by a sinusoid of frequency w, the step follows the sign of the command's own
      rate (plus ``k e``), so the output reverses with the command, not when it meets it: for a
      0.3 rad command at 55 rad/s (``tests/test_rate_limiter.py``) the plain actuator's first
      harmonic is 0.62 at -39 deg (-60 deg at 0.5 rad, up to -90 in deep saturation), this
      limiter's 0.60 at -17 deg with k = 50 rad/s (the declared default), 0.60 at -2 deg with
      k = 5; its gain is about 4 R / (pi w A), the triangle wave's. The smaller k, the less lag
      but the longer a deficit (a surface offset) outlives the saturation: with k = 5 rad/s the
      qualification failed on the nacelles' 3 deg bound (docs/control.md).
      This is the structure of the SAAB filter of JAS 39 Gripen (Rundqwist & Hillgren 1996):
      the limiter moved behind a differentiator and closed by a feedback of the output's
      deficit (``k``), which returns the output to the command once the saturation ends.
    * 2, rate-envelope gain: ``E = max(|u - u_prev| / dt, exp(-dt/hold) E_prev)`` (a peak hold of
      the command's rate), ``y = u R / max(E, R)``: no phase, the amplitude scaled so the rate
      stays near R (up to the envelope's decay between peaks, ~ 1/(w hold)); ``R / R`` is
      exactly 1 below the limit. The command shaping of slew-rate limiters that lower the
      loop's gain when the actuator's slew rate reaches a limit (ArduPilot's ``SMAX``).

    Both run only while the loop is closed (``enabled``) and their mode is selected; off, the
    states are exactly 0 and ``y`` is the switch's copy of ``u``.
    """
    rl = RATE_LIMITER + "/"
    dt = "simulation/dt"
    out = ('\n  <channel name="Whirl command shaping">\n\n'
           "    <!-- the whirl command's share of the actuator's rate, as a step per frame: R dt, rad -->\n")
    out += _function(rl + "step-max-rad",
                     f"        <product>\n          <property>{rl}share</property>\n"
                     f"          <property>{PREFIX}rate-limit-deg_s</property>\n"
                     f"          <value>{_num(math.pi / 180)}</value>\n          <property>{dt}</property>\n"
                     "        </product>\n")
    out += _function(rl + "rate-max-rad_sec",
                     f"        <product>\n          <property>{rl}share</property>\n"
                     f"          <property>{PREFIX}rate-limit-deg_s</property>\n"
                     f"          <value>{_num(math.pi / 180)}</value>\n        </product>\n")
    out += "    <!-- deficit feedback per frame, k dt; the envelope's decay per frame, exp(-dt/hold) -->\n"
    out += _function(rl + "kdt", f"        <product>\n          <property>{rl}k-rad_s</property>\n"
                                 f"          <property>{dt}</property>\n        </product>\n")
    out += _function(rl + "decay",
                     "        <exp>\n          <quotient>\n"
                     f"            <product><value>-1.0</value><property>{dt}</property></product>\n"
                     f"            <max>\n              <property>{rl}hold-s</property>\n"
                     "              <value>1.0e-6</value>\n            </max>\n          </quotient>\n        </exp>\n")
    on = PREFIX + "enabled GE 0.5"
    out += "    <!-- 1 while the loop is closed and the mode selected, else 0 (the states held at 0) -->\n"
    out += _switch(rl + "pc-on", 0, ("1", [on, RATE_LIMITER + " GE 0.5", RATE_LIMITER + " LT 1.5"]))
    out += _switch(rl + "envelope-on", 0, ("1", [on, RATE_LIMITER + " GE 1.5"]))
    for x in SURFACES:
        u, sx = _command(x), rl + x.name + "-"
        out += (f"\n    <!-- ===== {x.name}: u = {u} ===== -->\n"
                "    <!-- the step the command asks for, plus the deficit feedback: d = u - u_prev + k dt e_prev -->\n")
        out += _function(sx + "demand-rad",
                         f"        <sum>\n          <property>{u}</property>\n"
                         f"          <product><value>-1.0</value><property>{sx}u-prev-rad</property></product>\n"
                         f"          <product><property>{rl}kdt</property><property>{sx}deficit-rad</property></product>\n"
                         "        </sum>\n")
        out += _function(sx + "step-rad", _clamp(sx + "demand-rad", rl + "step-max-rad"))
        out += "    <!-- deficit e = (1 - k dt) e_prev + (d - step): exactly 0 while the limit is not reached -->\n"
        out += _function(sx + "deficit-rad",
                         f"        <product>\n          <property>{rl}pc-on</property>\n          <sum>\n"
                         f"            <product>\n              <difference><value>1.0</value>"
                         f"<property>{rl}kdt</property></difference>\n"
                         f"              <property>{sx}deficit-rad</property>\n            </product>\n"
                         f"            <difference><property>{sx}demand-rad</property>"
                         f"<property>{sx}step-rad</property></difference>\n"
                         "          </sum>\n        </product>\n")
        out += _function(sx + "pc-rad", f"        <difference>\n          <property>{u}</property>\n"
                                        f"          <property>{sx}deficit-rad</property>\n        </difference>\n")
        out += "    <!-- the rate envelope: a peak hold of |u - u_prev| / dt decaying as exp(-t/hold) -->\n"
        out += _function(sx + "envelope-rad_sec",
                         f"        <product>\n          <property>{rl}envelope-on</property>\n          <max>\n"
                         "            <quotient>\n              <abs><difference>"
                         f"<property>{u}</property><property>{sx}u-prev-rad</property></difference></abs>\n"
                         f"              <property>{dt}</property>\n            </quotient>\n"
                         f"            <product><property>{rl}decay</property>"
                         f"<property>{sx}envelope-rad_sec</property></product>\n"
                         "          </max>\n        </product>\n")
        out += _function(sx + "envelope-gain",
                         f"        <quotient>\n          <property>{rl}rate-max-rad_sec</property>\n"
                         f"          <max>\n            <property>{sx}envelope-rad_sec</property>\n"
                         f"            <property>{rl}rate-max-rad_sec</property>\n          </max>\n"
                         "        </quotient>\n")
        out += _function(sx + "envelope-rad", f"        <product>\n          <property>{u}</property>\n"
                                              f"          <property>{sx}envelope-gain</property>\n        </product>\n")
        out += "    <!-- this frame's command, read as u_prev next frame -->\n"
        out += _pure_gain(sx + "u-prev-rad", u, "1.0")
        out += _switch(_shaped(x), u, (sx + "pc-rad", [RATE_LIMITER + " GE 0.5", RATE_LIMITER + " LT 1.5"]),
                       (sx + "envelope-rad", [RATE_LIMITER + " GE 1.5"]))
    return out + "\n  </channel>\n"


def servo_channel() -> str:
    """The servo model: a first-order lag on each shaped whirl command (exact bypass at 0 Hz)."""
    out = ('\n  <channel name="Whirl servo">\n\n'
           "    <!-- servo bandwidth w = 2 pi f, rad/s (guarded: never 0) -->\n")
    out += _function(PREFIX + "servo/c1-rad_sec",
                     _guarded("product", f"<value>{_num(2 * math.pi)}</value>", PREFIX + "servo/bandwidth-hz",
                              "1.0e-6")) + "\n"
    for x in SURFACES:
        out += _filter("lag_filter", PREFIX + f"servo/{x.name}-lagfilter-rad", _shaped(x), PREFIX + "servo/c1-rad_sec")
        out += _switch(PREFIX + f"servo/{x.name}-rad", _shaped(x),
                       (PREFIX + f"servo/{x.name}-lagfilter-rad", [PREFIX + "servo/bandwidth-hz GT 0"])) + "\n"
    for x in SURFACES:
        if x.channel is None:
            out += (f"    <!-- the {x.name}'s whirl command in deg, added in the aircraft's pitch channel\n"
                    "         (this system loads, and runs, before the aircraft's flight_control) -->\n")
            out += _pure_gain(PREFIX + f"{x.name}-cmd-deg", PREFIX + f"servo/{x.name}-rad", _num(180 / math.pi)) + "\n"
    return out + "  </channel>\n"


def _surface_tail(x: Surface) -> str:
    """The surface's outputs beyond ``-pos-rad``: what FGFCS does and does not tie for it."""
    norm = _num(1 / math.radians(x.travel_deg))
    if x.name == "aileron":
        out = (f"    <!-- fcs/{x.name}-pos-* are ours (FGFCS has no centre aileron). -->\n"
               + _pure_gain(f"fcs/{x.name}-pos-deg", f"fcs/{x.name}-pos-rad", _num(180 / math.pi)) + "\n"
               + _pure_gain(f"fcs/{x.name}-pos-norm", f"fcs/{x.name}-pos-rad", norm) + "\n"
               "    <!-- c172x convention: left = +aileron, right = -aileron.  The -deg\n"
               "         of each side follows its -rad (tied in FGFCS, see the rudder). -->\n")
        for unit in ("rad", "norm"):
            for side, sign in (("left", ""), ("right", "-")):
                out += (f'    <pure_gain name="fcs/{side}-{x.name}-pos-{unit}">\n'
                        f"      <input>{sign}fcs/{x.name}-pos-{unit}</input>\n      <gain>1.0</gain>\n    </pure_gain>\n")
        return out
    return ("    <!-- JSBSIM QUIRK: fcs/rudder-pos-rad, -deg, -norm (and left/right-\n"
            "         aileron-pos-*) are tied by FGFCS to ONE stored value per unit:\n"
            "         writing -rad also sets -deg (= rad*180/pi), but writing -deg would\n"
            "         overwrite -rad with deg*pi/180 (round-off).  So -deg is NOT written\n"
            "         here; it follows -rad.  -norm is not updated by FGFCS from -rad, so\n"
            "         it is written below. -->\n\n"
            + _pure_gain(f"fcs/{x.name}-pos-norm", f"fcs/{x.name}-pos-rad", norm))


def surface_channel(x: Surface, first: bool) -> str:
    """Pilot + whirl command -> clip -> rate-limited actuator -> backlash -> ``fcs/<surface>-pos-rad``."""
    travel, f = math.radians(x.travel_deg), f"fcs/{x.name}-"
    out = (f'\n  <channel name="{x.channel}">\n\n'
           f"    <!-- pilot: cmd-norm -1..1 times the maximum deflection, {x.travel_deg:g} deg -->\n"
           + _pure_gain(f + "cmd-pilot-rad", f + "cmd-norm", _num(travel))
           + f'\n    <summer name="{f}cmd-total-rad">\n      <input>{f}cmd-pilot-rad</input>\n'
           f"      <input>{PREFIX}servo/{x.name}-rad</input>\n    </summer>\n\n"
           "    <!-- clip BEFORE the actuator: FGActuator rate-limits before it clips, so\n"
           "         an unclipped command beyond the stop would wind the rate limiter up\n"
           "         past the stop and delay the return. -->\n"
           + _pure_gain(f + "cmd-limited-rad", f + "cmd-total-rad", "1.0", clip=travel) + "\n")
    if first:        # the rate limit in rad/s, shared by every actuator (computed in the first channel)
        out += _pure_gain(PREFIX + "rate-limit-rad_sec", PREFIX + "rate-limit-deg_s", _num(math.pi / 180)) + "\n"
    half = PREFIX + f"{x.name}/backlash-half-rad"
    out += ("    <!-- servo: rate limit from whirl/control/rate-limit-deg_s (property,\n"
            "         read every frame).  FGActuator applies no rate limit on its first\n"
            "         frame and during trim (it jumps to the command). -->\n"
            f'    <actuator name="{f}actuator">\n      <input>{f}cmd-limited-rad</input>\n'
            f"      <rate_limit>{PREFIX}rate-limit-rad_sec</rate_limit>\n"
            f"      <clipto>\n        <min>{_num(-travel)}</min>\n        <max>{_num(travel)}</max>\n      </clipto>\n"
            f"      <output>{f}actuator-pos-rad</output>\n    </actuator>\n\n"
            + _pure_gain(half, PREFIX + f"{x.name}/backlash-deg", _num(math.pi / 360)) + "\n"
            "    <!-- backlash = hysteresis of full width backlash-deg (same law as\n"
            "         FGActuator's hysteresis_width, but property-driven):\n"
            "           pos = clamp(previous pos, act - w/2, act + w/2)\n"
            f"         It reads {f}pos-rad before writing it (= last frame).\n"
            "         With width 0 it is exactly pos = act. -->\n")
    act = f"<property>{f}actuator-pos-rad</property>"
    out += _function(f + "pos-rad",
                     "        <max>\n          <min>\n"
                     f"            <property>{f}pos-rad</property>\n"
                     f"            <sum>\n              {act}\n              <property>{half}</property>\n"
                     "            </sum>\n          </min>\n"
                     f"          <difference>\n            {act}\n            <property>{half}</property>\n"
                     "          </difference>\n        </max>\n")
    return out + "\n\n" + _surface_tail(x) + "\n  </channel>\n"


def generate() -> str:
    """The whole system file's text, from the table above."""
    actuated = [x for x in SURFACES if x.channel is not None]
    return (HEADER + declarations() + sensing_channel() + per_side_channel() + pid_channel() + limiter_channel()
            + servo_channel()
            + "".join(surface_channel(x, i == 0) for i, x in enumerate(actuated)) + "\n</system>\n")


# --------------------------------------------------------------------- check / write

def _declared(text: str) -> dict[str, str]:
    return dict((m.group(2), m.group(1)) for m in re.finditer(r'<property value="([^"]*)">\s*(\S+?)\s*</property>', text))


def differences(path: Path) -> str:
    """'' when ``path`` holds :func:`generate`'s text; else what differs (defaults by name, then a diff)."""
    want, have = generate(), Path(path).read_text() if Path(path).is_file() else ""
    if want == have:
        return ""
    table = _declared(want)
    moved = {p: (v, table[p]) for p, v in _declared(have).items() if table.get(p, v) != v}
    lines = [f"{path} is not the output of pyjsb_whirl.jsb.fcs_source.generate()"]
    if moved:
        lines.append("declared defaults that differ (file, table): " +
                     ", ".join(f"{p} {v} ({w})" for p, (v, w) in moved.items()) +
                     "; put the file's values in fcs_source.DEFAULTS if they are meant (design/tune --write), "
                     "then --write")
    lines += difflib.unified_diff(have.splitlines(), want.splitlines(), str(path), "generated", lineterm="", n=1)
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pyjsb_whirl.jsb.fcs_source",
                                 description="Generate the FCS system file from its table.")
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true", help="exit 1 (printing a diff) when the file differs")
    mode.add_argument("--write", action="store_true", help="write the file")
    mode.add_argument("--print", action="store_true", help="print the generated text")
    ap.add_argument("--root", default=str(ROOT), help="the JSBSim root (default: %(default)s)")
    args = ap.parse_args(argv)
    path = Path(args.root) / SYSTEM_FILE_NAME
    if args.print:
        sys.stdout.write(generate())
        return 0
    if args.write:
        path.write_text(generate())
        print(f"wrote {path}")
        return 0
    diff = differences(path)
    if diff:
        print(diff)
        return 1
    print(f"{path} is up to date")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Disturbances applied to a coupled JSBSim run: gusts, turbulence, surface pulses.

The shapes and levels are :mod:`pyjsb_whirl.core.disturbance`; this module
writes them into JSBSim at every step and tells the nacelle coupling what
its hubs see beyond the airframe.

* **Discrete gust.** Before the JSBSim step that ends at ``t`` the gust at
  the CG at ``t`` goes into ``atmosphere/gust-{north,east,down}-fps``
  (FGWinds adds it to the total wind; JSBSim's executive integrates first
  and then computes the flow angles of the new instant with the wind just
  set, so ``aero/alpha-rad`` after the step carries it). The airframe
  (JSBSim) sees the gust at its CG; each hub, ``x`` ahead of the CG, sees it
  ``x / V`` earlier: the difference goes into the hub's local-flow
  correction (:meth:`pyjsb_whirl.jsb.coupling.WhirlCoupling.set_flow_offsets`),
  which reaches the angle terms of eqs 11-14 (``flow=local``; with
  ``flow=aircraft`` both hubs see the CG's flow, as eqs 7-8 write it). The
  gust's rate is added to the flow-angle rates the nacelles read (JSBSim's
  ``aero/alphadot-rad_sec`` is the body's kinematic rate, without the wind's).
* **Turbulence.** JSBSim's Milspec (Dryden) model, ``atmosphere/turb-type``
  3, with the MIL-HDBK-1797 level's W20 and severity, switched on at
  ``turbulence_start_s`` and off after ``turbulence_s`` (its intensity set
  to zero: the filters' state then dies away with their own time
  constants, no step in the wind); its linear velocity
  reaches the flow angles, its rotation ``p, q, r`` the aerodynamic body
  rates that the hubs' local flow is made of (measured: JSBSim's gust
  properties add no body rates; its turbulence does). Seeded through
  ``atmosphere/randomseed`` (FGWinds' own generator, minstd_rand0) just
  before it is first switched on, after the trim: the trim's passes draw
  no numbers from it, so a seed gives the same turbulence in every FDM of a
  process, in a worker or not. Each run is a new FGFDMExec (reloading a
  model into one crashes JSBSim 1.3.3).
* **Surface pulse.** ``pulse_deg`` added to the pilot command of the surface
  (``fcs/aileron-cmd-norm``, ``fcs/rudder-cmd-norm``, the elevator's
  ``fcs/elevator-doublet-deg``) for ``pulse_s`` from ``doublet_start_s``.
"""
from __future__ import annotations

import math

from ..core.disturbance import gust_of, milspec_settings
from ..core.options import RunOptions
from ..core.validation import SURFACE_TRAVEL_DEG
from .units import M_PER_FT

#: a surface's pilot command and the degrees one unit of it moves the surface
PULSE_COMMANDS = {"aileron": ("fcs/aileron-cmd-norm", SURFACE_TRAVEL_DEG["aileron"]),
                  "rudder": ("fcs/rudder-cmd-norm", SURFACE_TRAVEL_DEG["rudder"]),
                  "elevator": ("fcs/elevator-doublet-deg", 1.0)}
TURB_TYPE_MILSPEC = 3
TURB_SEED = "atmosphere/randomseed"
TURB_PROPS = ("atmosphere/turb-type", "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
              "atmosphere/turbulence/milspec/severity")
GUST_PROPS = ("atmosphere/gust-north-fps", "atmosphere/gust-east-fps", "atmosphere/gust-down-fps")


class Disturbances:
    """The disturbances of one run, written into ``fdm`` and ``coupling`` step by step.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        Trimmed, before the first step of the run.
    coupling : pyjsb_whirl.jsb.coupling.WhirlCoupling
    options : RunOptions
    speed_mps : float
        The trimmed airspeed: the gust travels past the aircraft at it.
    pilot : pyjsb_whirl.jsb.pilot.Pilot, optional
        When the pilot flies the aileron, an aileron pulse adds to its command.
    """

    def __init__(self, fdm, coupling, options: RunOptions, speed_mps: float, pilot=None):
        self.fdm, self.coupling, self.options, self.pilot = fdm, coupling, options, pilot
        self.speed = speed_mps
        self.gust = gust_of(options)
        pm = fdm.get_property_manager()
        node = lambda name: pm.get_node(name, True)
        if self.gust is not None:
            psi = fdm["attitude/psi-rad"]
            if self.gust.direction == "vertical":      # positive up: the wind's down component is -u
                self._ned = (0.0, 0.0, -1.0)
            else:                                      # positive from the right: air moves along -y_body
                self._ned = (math.sin(psi), -math.cos(psi), 0.0)
            self._gust_set = tuple(node(p).set_double_value for p in GUST_PROPS)
            self._ahead = [arm[0] for arm in coupling.hub_arms]
            self._rate_prev = 0.0
            # no point of the aircraft (the CG, the hubs) in the gust: Gust.at is zero at all of them
            self._ahead_range = (min(0.0, *self._ahead), max(0.0, *self._ahead))
            self._settled = False       # the last step wrote the gust's zeros and a zero rate
        self._gust_handed = False       # the compiled coupling step flies the gust (hand_over_gust)
        self.turbulence = options.turbulence != "none"
        self._turb_on = self._seeded = False
        if self.turbulence:
            self._turb_from = options.turbulence_start_s
            self._turb_to = options.turbulence_start_s + options.turbulence_s if options.turbulence_s > 0 else math.inf
        self.pulse = None
        if options.pulse_surface != "none":
            prop, per_unit = PULSE_COMMANDS[options.pulse_surface]
            n = node(prop)
            self.pulse = (options.pulse_surface, n, n.get_double_value(), options.pulse_deg / per_unit,
                          options.doublet_start_s, options.doublet_start_s + options.pulse_s)

    @property
    def active(self) -> bool:
        return self.gust is not None or self.turbulence or self.pulse is not None

    def before_step(self, t: float, elevator_deg: float = 0.0) -> float:
        """Write the disturbances for the JSBSim step that ends at run time ``t`` (s).

        ``elevator_deg``: the doublet's value for the step (the elevator pulse
        adds to it on the same property). Returns the elevator input written.
        """
        if self.gust is not None and not self._gust_handed:
            self._gust_step(t)
        if self.turbulence:
            on = self._turb_from <= t < self._turb_to
            if on != self._turb_on:
                self._switch_turbulence(on)
        if self.pulse is not None:
            surface, node, base, amount, start, end = self.pulse
            value = amount if start <= t < end else 0.0
            if surface == "elevator":                  # the doublet's property: the run loop writes it
                elevator_deg += value
            elif surface == "aileron" and self.pilot is not None:
                self.pilot.aileron_extra = value       # the pilot writes the aileron command
            else:
                node.set_double_value(base + value)
        return elevator_deg

    def hand_over_gust(self):
        """The gust for the compiled coupling step, which computes what :meth:`before_step` would (the
        same expressions, :func:`pyjsb_whirl.core.fastkernel.gust_step`): (gust, speed, unit direction
        north-east-down, the gust properties' setters); :meth:`before_step` leaves the gust alone from
        then on. None without a gust."""
        if self.gust is None:
            return None
        self._gust_handed = True
        return self.gust, self.speed, self._ned, self._gust_set

    def pilot_aileron_at(self, t: float) -> float:
        """What :meth:`before_step` at run time ``t`` sets the pilot's ``aileron_extra`` to (an aileron pulse
        flown through the pilot; 0.0 without one)."""
        if self.pulse is None or self.pilot is None or self.pulse[0] != "aileron":
            return 0.0
        _, _, _, amount, start, end = self.pulse
        return amount if start <= t < end else 0.0

    def _gust_step(self, t: float) -> None:
        gust, speed = self.gust, self.speed
        # Gust.at's penetration at the CG; a point ahead_m ahead is at s + ahead_m
        s = speed * (t - gust.start_s)
        behind, ahead = self._ahead_range
        quiet = s + ahead < 0.0 or s + behind > gust.extent_m      # the whole aircraft before or past it
        if quiet and self._settled:
            return              # the same zeros as the last step wrote (Gust.at is 0.0 there): written already
        u, rate = gust.at(t, speed)
        fps = u / M_PER_FT
        for setter, d in zip(self._gust_set, self._ned):
            setter(fps * d)
        offsets = []
        for ahead in self._ahead:
            uh, _ = gust.at(t, speed, ahead)
            offsets.append((uh - u) / speed)
        # the rates the nacelles read lag one step (JSBSim's): the gust's rate of the step's start
        rate_in = self._rate_prev / speed
        self.coupling.set_flow_offsets(gust.direction, offsets, rate_in)
        self._rate_prev = rate
        self._settled = quiet and rate_in == 0.0 and math.copysign(1.0, rate_in) > 0.0   # +0.0, not -0.0

    def _switch_turbulence(self, on: bool) -> None:
        w20, severity = milspec_settings(self.options.turbulence)
        fdm = self.fdm
        if on and not self._seeded:
            fdm[TURB_SEED] = int(self.options.turbulence_seed)
            self._seeded = True
        # off: W20 to 0 only. The Dryden filters then get no new input and their state decays with
        # their own time constants (L/2V, seconds), as the turbulence of a frozen field would end;
        # turb-type 0 or severity 0 would zero the velocity at once, a step of the whole turbulent
        # velocity that measured as a gust of its own (the nacelles' largest deflection of a 60 s run)
        fdm[TURB_PROPS[1]] = w20 * self.options.turbulence_scale if on else 0.0
        if on:
            fdm[TURB_PROPS[2]] = severity
            fdm[TURB_PROPS[0]] = TURB_TYPE_MILSPEC
        self._turb_on = on

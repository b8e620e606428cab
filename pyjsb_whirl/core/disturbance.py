"""Disturbances of a coupled run, as functions of time and place (no JSBSim here).

Discrete gusts
--------------
A gust is a frozen field of air velocity that the aircraft flies into
(Taylor's hypothesis): its value depends on the distance ``s`` a point of the
aircraft has penetrated it, ``s = V (t - t_start) + x``, where ``x`` is how
far the point lies ahead of the centre of gravity (body x, m) and
``t_start`` the time the gust front reaches the CG. A hub ahead of the CG
meets the gust ``x / V`` earlier than the airframe does.

* ``1-cosine`` (MIL-HDBK-1797 sec. 4.9.2 / CS-25.341's discrete gust):
  ``u(s) = U/2 (1 - cos(pi s / H))`` for ``0 <= s <= 2 H``, zero elsewhere;
  ``H`` is the gradient distance (the peak ``U`` comes at ``s = H``).
* ``sharp``: a step ``u = U`` held for ``0 <= s < H`` (held ``H / V`` s).

Sign convention: a positive vertical gust blows UP (it raises the angle of
attack by ``U / V``); a positive lateral gust blows from the RIGHT (air moving
to the left: it raises JSBSim's sideslip, whose positive sense is wind from
the right, by ``U / V``).

Continuous turbulence
---------------------
The levels of MIL-HDBK-1797 (MIL-F-8785C), as JSBSim's Milspec model takes
them: the wind speed at 20 ft, ``W20``, and the probability of exceedance
(JSBSim's ``severity``) that sets the intensity above 2000 ft:

==========  ===========================  ==================
level       W20                          severity (P exc.)
==========  ===========================  ==================
light       15 kt = 25.3 ft/s            3 (1e-2)
moderate    30 kt = 50.6 ft/s            4 (1e-3)
severe      45 kt = 75.9 ft/s            6 (1e-5)
==========  ===========================  ==================

Below 1000 ft MIL-F-8785C gives sigma_w = 0.1 W20 and
sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4 (h in ft); JSBSim
implements that table (``FGWinds::Turbulence``).

References
----------
MIL-HDBK-1797, *Flying Qualities of Piloted Aircraft*, US DoD, 1997,
sec. 4.9.1-4.9.2 (turbulence and discrete gust models).
MIL-F-8785C, *Flying Qualities of Piloted Airplanes*, 1980, sec. 3.7.
Hoblit, F. M., *Gust Loads on Aircraft: Concepts and Applications*, AIAA,
1988, doi:10.2514/4.861888 (1-cosine gust, frozen-field penetration).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

KT_TO_FPS = 1.6878098571011957

GUST_SHAPES = ("1-cosine", "sharp")
GUST_DIRECTIONS = ("vertical", "lateral")
TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")
#: level -> (W20 in ft/s, JSBSim Milspec severity), MIL-HDBK-1797 (table above)
TURBULENCE = {
    "light": (15.0 * KT_TO_FPS, 3),
    "moderate": (30.0 * KT_TO_FPS, 4),
    "severe": (45.0 * KT_TO_FPS, 6),
}


@dataclass(frozen=True)
class Gust:
    """A discrete gust: peak ``peak_mps``, gradient distance ``length_m``, ``shape``, ``direction``,
    reaching the CG at ``start_s``."""

    peak_mps: float
    length_m: float
    shape: str = "1-cosine"
    direction: str = "vertical"
    start_s: float = 1.0

    def __post_init__(self):
        if self.shape not in GUST_SHAPES:
            raise ValueError(f"gust shape must be one of {', '.join(GUST_SHAPES)}, got {self.shape!r}")
        if self.direction not in GUST_DIRECTIONS:
            raise ValueError(f"gust direction must be one of {', '.join(GUST_DIRECTIONS)}, got {self.direction!r}")
        if not (self.length_m > 0 and math.isfinite(self.length_m)):
            raise ValueError(f"gust length must be positive, got {self.length_m!r}")

    @property
    def extent_m(self) -> float:
        """Distance over which the gust is non-zero, m (2 H for the 1-cosine, H for the sharp gust)."""
        return 2.0 * self.length_m if self.shape == "1-cosine" else self.length_m

    def at_distance(self, s: float) -> tuple[float, float]:
        """(u, du/ds): the gust velocity (m/s) at penetration ``s`` (m) and its gradient (1/s)."""
        h = self.length_m
        if self.shape == "sharp":
            return (self.peak_mps if 0.0 <= s < h else 0.0), 0.0
        if not 0.0 <= s <= 2.0 * h:
            return 0.0, 0.0
        k = math.pi / h
        return 0.5 * self.peak_mps * (1.0 - math.cos(k * s)), 0.5 * self.peak_mps * k * math.sin(k * s)

    def at(self, t: float, speed_mps: float, ahead_m: float = 0.0) -> tuple[float, float]:
        """(u, du/dt) seen at time ``t`` (s) by a point ``ahead_m`` (m) ahead of the CG flying at ``speed_mps``."""
        u, grad = self.at_distance(speed_mps * (t - self.start_s) + ahead_m)
        return u, grad * speed_mps

    def end_s(self, speed_mps: float) -> float:
        """When the gust has passed the CG (the airframe's point; the hubs, ahead of it, leave earlier), s."""
        return self.start_s + self.extent_m / speed_mps


def gust_of(options) -> Gust | None:
    """The discrete gust of a run's ``options``, or None (``gust_mps`` 0)."""
    if options.gust_mps == 0:
        return None
    return Gust(options.gust_mps, options.gust_length_m, options.gust_shape, options.gust_direction,
                options.gust_start_s)


def disturbance_end_s(options, speed_mps: float) -> float:
    """When every disturbance of a run's ``options`` (:class:`pyjsb_whirl.core.options.RunOptions`) has
    passed, s from the start of the run (0 for none): the gust has left the CG (the airframe's point;
    the hubs, ahead of it, leave earlier), the turbulence has stopped, the surface pulse ended.
    """
    ends = [0.0]
    if options.excitation in ("all", "elevator"):
        ends.append(options.doublet_start_s + 2.0 * options.doublet_step_s)
    elif options.excitation != "none":
        ends.append(options.doublet_start_s)
    if options.gust_mps != 0:
        ends.append(gust_of(options).end_s(speed_mps))
    if options.turbulence != "none":
        ends.append(options.turbulence_start_s + options.turbulence_s if options.turbulence_s > 0 else math.inf)
    if options.pulse_surface != "none":
        ends.append(options.doublet_start_s + options.pulse_s)
    return max(ends)


def milspec_settings(level: str) -> tuple[float, int]:
    """(W20 in ft/s, severity) of a MIL-HDBK-1797 turbulence level for JSBSim's Milspec model."""
    if level not in TURBULENCE:
        raise ValueError(f"turbulence level must be one of {', '.join(TURBULENCE)}, got {level!r}")
    return TURBULENCE[level]


def sigma_w_low_altitude_fps(w20_fps: float) -> float:
    """MIL-F-8785C's vertical intensity below 1000 ft: sigma_w = 0.1 W20 (ft/s)."""
    return 0.1 * w20_fps

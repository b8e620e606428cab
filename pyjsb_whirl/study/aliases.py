"""Controller settings by physical name (issue 15), mapped onto the FCS system's declared properties.

============================  ==================================================================
name (``--set``, TOML, API)   FCS settings it writes (:mod:`pyjsb_whirl.jsb.fcs`)
============================  ==================================================================
``sensor.lag_s``              ``sensor.lag-s`` (first-order lag, s) and ``sensor-model`` = 1
``sensor.delay_s``            ``sensor.delay-frames`` = round(delay / dt) (0..20) and ``sensor-model`` = 1
``sensor.noise``              ``sensor.noise-rad_sec`` (std dev, rad/s, on every rate sensor) and ``sensor-model`` = 1
``actuator.rate_limit_deg_s`` ``rate-limit-deg_s`` (aileron and rudder servos)
``actuator.bandwidth_hz``     ``servo.bandwidth-hz``: a first-order servo w/(s + w), w = 2 pi f, on the
                              controller's command to each surface, before the rate limit (0: ideal)
``actuator.backlash_deg``     ``aileron.backlash-deg`` and ``rudder.backlash-deg`` (full width, deg)
``surfaces``                  ``use-elevator``: ``aileron,rudder`` 0, ``aileron,rudder,elevator`` 1
``structure``                 ``structure``: ``paper`` 0, ``per-side`` 1
============================  ==================================================================

A delay in seconds becomes whole FCS frames of the run's dt (the system's
delay line), so it is resolved once the run options are known
(:func:`resolve`); one that is not a whole number of frames is refused with
the nearest that are. An alias and a setting it writes, both given
(``sensor.delay_s`` beside ``sensor.delay-frames``, ``sensor.noise`` beside
``sensor-model=0``), are refused as a pair (:func:`check_pairs`): one of them
would be dropped. The servo is discretised by the FCS (Tustin), which
resolves a bandwidth up to 1/(pi dt) (127 Hz at dt = 1/400 s; above, the
discrete lag rings at the frame rate): a higher one is refused, 0 is the
ideal servo.
"""
from __future__ import annotations

import math

from ..core.errors import UserError
from ..linear import structures

SURFACE_SETS = {"aileron,rudder": 0.0, "aileron,rudder,elevator": 1.0}


def structure_values() -> dict:
    """``structure``'s values: each registered structure's name and its code (written ``1``), by value
    (:data:`pyjsb_whirl.linear.structures.REGISTRY`)."""
    registry = structures.REGISTRY.values()
    return {**{s.name: s.code for s in registry}, **{f"{s.code:g}": s.code for s in registry}}
NAMES = ("sensor.lag_s", "sensor.delay_s", "sensor.noise", "actuator.rate_limit_deg_s",
         "actuator.backlash_deg", "actuator.bandwidth_hz", "surfaces", "structure")


def _number(name: str, value) -> float:
    try:
        if isinstance(value, bool):             # TOML true/false: not a number
            raise TypeError
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise UserError(f"setting '{name}' must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0:
        raise UserError(f"setting '{name}' must be a finite number >= 0, got {value!r}")
    return v


#: the FCS settings each alias writes (``sensor.delay_s`` through :func:`resolve`)
TARGETS = {"sensor.lag_s": ("sensor.lag-s", "sensor-model"), "sensor.delay_s": ("sensor.delay-frames", "sensor-model"),
           "sensor.noise": ("sensor.noise-rad_sec", "sensor-model"), "actuator.rate_limit_deg_s": ("rate-limit-deg_s",),
           "actuator.backlash_deg": ("aileron.backlash-deg", "rudder.backlash-deg"),
           "actuator.bandwidth_hz": ("servo.bandwidth-hz",), "surfaces": ("use-elevator",), "structure": ("structure",)}


def check_pairs(given_aliases, direct: dict, given: dict) -> None:
    """Refuse an alias given beside a setting it writes (``direct``: the FCS settings given by their own
    names); ``given``: where each name came from. The sensor aliases' ``sensor-model`` = 1 may be given too."""
    for alias in given_aliases:
        for target in TARGETS[alias]:
            if target not in direct:
                continue
            if target == "sensor-model":
                if _is_one(direct[target]):
                    continue
                raise UserError(f"{given[alias]} needs the sensor model on (sensor-model=1), and "
                                f"{given[target]} sets it to {direct[target]!r}: one would be dropped; give one")
            raise UserError(f"{given[alias]} and {given[target]} both set {target}: one would be dropped; give one")


def _is_one(value) -> bool:
    try:
        return float(value) == 1.0 and not isinstance(value, bool)
    except (TypeError, ValueError, OverflowError):
        return False


def expand(name: str, value) -> dict:
    """The FCS settings of one alias (``sensor.delay_s`` is kept for :func:`resolve`)."""
    if name == "sensor.lag_s":
        v = _number(name, value)
        return {"sensor.lag-s": v, "sensor-model": 1.0}
    if name == "sensor.delay_s":
        return {"sensor.delay_s": _number(name, value), "sensor-model": 1.0}
    if name == "sensor.noise":
        return {"sensor.noise-rad_sec": _number(name, value), "sensor-model": 1.0}
    if name == "actuator.rate_limit_deg_s":
        v = _number(name, value)
        if v <= 0:
            raise UserError(f"setting '{name}' must be positive, got {value!r}")
        return {"rate-limit-deg_s": v}
    if name == "actuator.bandwidth_hz":
        return {"servo.bandwidth-hz": _number(name, value)}
    if name == "actuator.backlash_deg":
        v = _number(name, value)
        return {"aileron.backlash-deg": v, "rudder.backlash-deg": v}
    if name == "surfaces":
        key = ",".join(p.strip() for p in str(value).split(","))
        code = _choice(key, {0.0: "aileron,rudder", 1.0: "aileron,rudder,elevator"}, SURFACE_SETS,
                       f"surfaces must be one of {' or '.join(SURFACE_SETS)}, got {value!r}")
        return {"use-elevator": code}
    if name == "structure":
        code = _choice(str(value).strip(), {s.code: f"{s.code:g}" for s in structures.REGISTRY.values()},
                       structure_values(), f"structure must be {structures.names_text()}, got {value!r}")
        return {"structure": code}
    raise KeyError(name)


def _choice(key: str, numeric: dict, table: dict, message: str) -> float:
    """A named choice's property value; its number (``numeric``: 0, 1) is accepted too (TOML, the FCS)."""
    try:
        key = numeric.get(float(key), key)
    except ValueError:
        pass
    if key not in table:
        raise UserError(message)
    return table[key]


MAX_DELAY_FRAMES = 20          # the FCS system's delay line
FRAME_TOLERANCE = 1e-9         # relative: a delay this close to whole frames is taken as whole


def delay_frames(delay: float, dt: float) -> int:
    """The whole number of frames of step ``dt`` that ``delay`` s is (0.001 s at 2.5 ms was rounded to 0)."""
    frames = delay / dt
    if not math.isfinite(frames):
        raise UserError(f"sensor.delay_s={delay:g} s is more than the delay line holds: {MAX_DELAY_FRAMES} "
                        f"frames of dt={dt:g} s (at most {MAX_DELAY_FRAMES * dt:g} s)")
    n = round(frames)
    if n > MAX_DELAY_FRAMES:
        raise UserError(f"sensor.delay_s={delay:g} s is {frames:.4g} frames of dt={dt:g} s; the delay line holds "
                        f"{MAX_DELAY_FRAMES} (at most {MAX_DELAY_FRAMES * dt:g} s)")
    if abs(frames - n) > FRAME_TOLERANCE * max(frames, 1.0):
        near = sorted({math.floor(frames), min(math.ceil(frames), MAX_DELAY_FRAMES)})
        raise UserError(f"sensor.delay_s={delay:g} s is {frames:.4g} frames of dt={dt:g} s; the delay line "
                        f"delays by whole frames: use " + " or ".join(f"{k * dt:g} s ({k} frame{'' if k == 1 else 's'})" for k in near))
    return n


def resolve(settings: dict, dt: float) -> dict:
    """``sensor.delay_s`` -> ``sensor.delay-frames`` of step ``dt`` (the delay line holds 0..20 frames)."""
    out = dict(settings)
    if "sensor.delay_s" in out:
        out["sensor.delay-frames"] = float(delay_frames(out.pop("sensor.delay_s"), dt))
    f = out.get("servo.bandwidth-hz", 0.0)
    if isinstance(f, (int, float)) and f > 1.0 / (math.pi * dt):
        raise UserError(f"actuator.bandwidth_hz={f:g} Hz is above 1/(pi dt) = {1.0 / (math.pi * dt):.0f} Hz, "
                        f"which the FCS frame of dt={dt:g} s does not resolve; use 0 for an ideal servo")
    return out

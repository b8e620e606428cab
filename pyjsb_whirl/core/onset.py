"""Which instability the isolated nacelle meets first, and where the damping identification should look.

:func:`pyjsb_whirl.core.flutter.critical_speed` finds the lowest speed at
which an eigenvalue crosses into the right half-plane. That crossing is a
whirl flutter when the eigenvalue crosses as an oscillation, and a static
divergence when it crosses (nearly) on the real axis: the mount's net
stiffness goes through zero (a stiff mount's aerodynamic stiffness, or a
rotor too slow to carry a whirl: ``k_theta=100``, ``omega=1e-9``). The
gyroscopic coupling then splits the real root into a precession of a
fraction of a rad/s, so "nearly" is measured against the mount:
a crossing below :data:`DIVERGENCE_SHARE` of the mount's natural frequency
sqrt(k / I_n) counts as divergence.

The coupled runs identify the damping near the whirl frequency
(``omega_hint``); :func:`whirl_hint` gives it, or says in one line that
there is no whirl to identify (a zero hint made the band filter fail).
"""
from __future__ import annotations

import dataclasses
import math

from .errors import UserError
from .flutter import FlutterResult, critical_speed, modes
from .params import NacelleParams

DIVERGENCE = "divergence"
DIVERGENCE_SHARE = 0.01


def mount_frequency_rad_s(p: NacelleParams) -> float:
    """The mount's undamped natural frequency sqrt(max(k_theta, k_psi) / I_n), rad/s."""
    return math.sqrt(max(p.k_theta, p.k_psi) / p.i_n)


def is_whirl(p: NacelleParams, frequency_rad_s: float, direction: str = "backward") -> bool:
    """An oscillation fast enough (against the mount) to be a whirl mode."""
    return direction != "none" and frequency_rad_s > DIVERGENCE_SHARE * mount_frequency_rad_s(p)


def onset(p: NacelleParams) -> FlutterResult:
    """:func:`critical_speed`, its ``mode`` set to :data:`DIVERGENCE` when the crossing is static."""
    res = critical_speed(p)
    if is_whirl(p, res.frequency_rad_s, res.mode):
        return res
    return dataclasses.replace(res, frequency_rad_s=0.0, mode=DIVERGENCE)


def whirl_hint(p: NacelleParams, speed_mps: float | None = None) -> float:
    """The whirl frequency (rad/s) the identification looks near.

    The isolated flutter frequency when the nacelle has a whirl flutter (as
    before: Table 1 gives 54.66 rad/s); otherwise, at ``speed_mps``, the
    frequency of its least damped whirl mode.

    Raises
    ------
    UserError
        No whirl mode to identify.
    """
    try:
        res = onset(p)
        if res.mode != DIVERGENCE:
            return res.frequency_rad_s
        why = f"the isolated nacelle diverges statically at {res.critical_speed_mps:.2f} m/s"
    except UserError as exc:
        why = str(exc)
    if speed_mps is not None and math.isfinite(speed_mps):
        whirls = [m for m in modes(p, speed_mps) if is_whirl(p, m.frequency_rad_s, m.direction)]
        if whirls:
            return max(whirls, key=lambda m: m.eigenvalue.real).frequency_rad_s
        at = f" and has no whirl mode at {speed_mps:g} m/s"
    else:
        at = ""
    raise UserError(f"nothing to identify: {why}{at} (no oscillation above "
                    f"{DIVERGENCE_SHARE * mount_frequency_rad_s(p):.3g} rad/s, "
                    f"{DIVERGENCE_SHARE:.0%} of the mount's frequency)")

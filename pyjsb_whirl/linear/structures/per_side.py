"""The per-side controller structure (code 1): its law as a linear block, the same the FCS system runs,
and its design variables.

``systems/whirl-suppression.xml`` with ``whirl/control/structure`` = 1: each
surface command is a static combination of the four nacelle rates
(left/right, pitch/yaw; rad/s),

    delta_s = sum_j K[s, j] * rate_j + sum_j K_a[s, j] * angle_j,   s in (aileron, rudder, elevator),

then a first-order roll-off 1/(tau_r s + 1) (``per-side.rolloff-s``), the
servo 1/(s/w + 1) (``servo.bandwidth-hz``, w = 2 pi f) and the
sensor model of the paper's structure, applied to the command: a
first-order lag 1/(tau s + 1) (``sensor.lag-s``) and a transport delay of
``sensor.delay-frames`` x dt (2nd-order Pade here, a delay line in JSBSim),
both only while ``sensor-model`` is on. For a static K lag and delay commute
with the gain (they are the same linear filter on every channel), so this is
exactly a lag and a delay on each of the four sensors. The elevator row acts
only with ``use-elevator`` = 1 (``surfaces=aileron,rudder,elevator``).

Which terms, and why (docs/control.md has the numbers): the rate gains alone
reached 47.1 m/s (+23 %) under the design rules; the angle gains (the
integral terms of the paper's PID, per side: the angles are the rates'
integrals and the coupling writes them, so no integrator state is needed)
add 90 deg of phase freedom per channel and reached 51 m/s. The roll-off
(8 ms) keeps the loop out of the forward whirl (~540 1/s), which a rate loop
otherwise pulls toward the axis, where the run's explicit step resolves it
badly (a design stable in the linear model went unstable in JSBSim at dt).
No derivative term: the rates are the derivative already. A washout on the
angles only: the nacelles trim at a static deflection, 0.1-0.45 deg at 38-60 m/s, which a washout s/(s + w)
on each angle, w = ``per-side.washout-rad_s`` = 1 rad/s, keeps from becoming a
surface offset when the loop closes; at 55 rad/s it changes the angle
terms by 1 % in gain and 1 deg in phase).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ...jsb.fcs_source import DEFAULTS
from ..filters import lags, servo_tau
from . import Design, Structure, design_case

if TYPE_CHECKING:
    import control

    from ...core.descriptor import Descriptor

SURFACE_NAMES = ("aileron", "rudder", "elevator")
SIDES = ("left", "right")
AXES = ("theta", "psi")


#: the measured signals: the four rates (rad/s), then the four angles (rad)
KINDS = ("dot", "angle")


def rate_inputs(sites=SIDES) -> list[str]:
    """The controller's inputs, plant outputs: ``{site}_{axis}_dot_rad_s`` then ``{site}_{axis}_rad``."""
    return [f"{s}_{a}_dot_rad_s" for s in sites for a in AXES] + [f"{s}_{a}_rad" for s in sites for a in AXES]


def gain_name(surface: str, site: str, axis: str, kind: str = "dot") -> str:
    """The setting of one gain: ``k.aileron.left-theta-dot`` (property whirl/control/k/aileron/left-theta-dot,
    rad per rad/s) or, for an angle, ``k.aileron.left-theta`` (rad per rad)."""
    return f"k.{surface}.{site}-{axis}-dot" if kind == "dot" else f"k.{surface}.{site}-{axis}"


def gain_names(surfaces=SURFACE_NAMES, sites=SIDES) -> list[str]:
    return [gain_name(u, s, a, k) for u in surfaces for k in KINDS for s in sites for a in AXES]


def _columns(sites):
    return [(s, a, k) for k in KINDS for s in sites for a in AXES]


#: the airspeed schedule's settings (per-side.schedule.*: the FCS's ``per-side/authority``)
SCHEDULE = ("per-side.schedule.speed1-mps", "per-side.schedule.authority1",
            "per-side.schedule.speed2-mps", "per-side.schedule.authority2")


def authority(settings: dict, speed_mps: float) -> float:
    """The per-side gains' factor a(V) at true airspeed ``speed_mps``, as the FCS computes it
    (``whirl/control/per-side/authority``): authority1 + (authority2 - authority1) x
    clip((V - speed1) / max(speed2 - speed1, 1e-9), 0, 1), a two-row table's interpolation (a setting
    not given: the system file's declared default)."""
    v1, a1, v2, a2 = (float(settings.get(n, DEFAULTS[n])) for n in SCHEDULE)
    return a1 + (a2 - a1) * max(0.0, min(1.0, (speed_mps - v1) / max(v2 - v1, 1e-9)))


def scheduled(settings: dict) -> bool:
    """Whether the settings schedule the per-side gains (authority1 != authority2, or either != 1)."""
    return authority(settings, 0.0) != 1.0 or authority(settings, math.inf) != 1.0


def surfaces_of(settings: dict) -> tuple[str, ...]:
    """The surfaces the per-side law drives (the elevator only with ``use-elevator``)."""
    return SURFACE_NAMES if settings.get("use-elevator", 0.0) >= 0.5 else SURFACE_NAMES[:2]


def gain_matrix(settings: dict, surfaces=SURFACE_NAMES, sites=SIDES) -> np.ndarray:
    """K (surfaces x 8: the 4 rates, rad per rad/s, then the 4 angles, rad per rad) from the settings
    (missing gains are 0)."""
    return np.array([[settings.get(gain_name(u, s, a, k), 0.0) for s, a, k in _columns(sites)] for u in surfaces])


def gain_settings(K: np.ndarray, surfaces=SURFACE_NAMES, sites=SIDES) -> dict:
    """Settings of K (surfaces x 4 rates, or x 8 with the angles)."""
    K = np.atleast_2d(K)
    cols = _columns(sites)[:K.shape[1]]
    return {gain_name(u, s, a, k): float(K[i, c]) for i, u in enumerate(surfaces) for c, (s, a, k) in enumerate(cols)}


def command_filter(settings: dict, dt: float) -> control.StateSpace:
    """The filter on every surface command (SISO, unit DC gain): the roll-off
    ``per-side.rolloff-s`` and the servo (``servo.bandwidth-hz``), then the sensor model's lag and
    delay (while ``sensor-model`` is on)."""
    import control
    sys = lags(settings.get("per-side.rolloff-s", 0.0), servo_tau(settings))
    if settings.get("sensor-model", 0.0) < 0.5:
        return sys
    sys = control.series(sys, lags(settings.get("sensor.lag-s", 0.0)))
    frames = min(max(round(settings.get("sensor.delay-frames", 0.0)), 0), 20)
    if frames > 0:
        num, den = control.pade(frames * dt, 2)
        sys = control.series(sys, control.tf2ss(control.tf(num, den)))
    return sys


def per_side_controller(sites, settings: dict, dt: float, K: np.ndarray | None = None,
                        speed_mps: float | None = None) -> Descriptor:
    """The per-side law as a standard system at true airspeed ``speed_mps``: inputs the four rates,
    outputs ``{surface}_rad``; the gains times the schedule's :func:`authority` there (a schedule
    without a speed is a ValueError: nothing read is ignored).

    ``K`` (surfaces x 8) overrides the gains of ``settings`` (the design loop uses it).
    """
    from ...core.descriptor import Descriptor
    surfaces = surfaces_of(settings)
    K = gain_matrix(settings, surfaces, sites) if K is None else np.atleast_2d(np.asarray(K, float))
    if scheduled(settings):
        if speed_mps is None:
            raise ValueError("the per-side gains are scheduled with airspeed (per-side.schedule.*): "
                             "the controller block needs the speed")
        K = authority(settings, speed_mps) * K
    surfaces = surfaces[:K.shape[0]]
    A, B, C, D = filtered_gain(K, command_filter(settings, dt))
    m, p = K.shape
    inputs = rate_inputs(sites)[:p]
    n = A.shape[0]
    states = [f"ctrl_{u}_{i}" for u in surfaces for i in range(n // m)]
    if p > 4:
        # washout z' = w (angle - z) on each angle, the gain sees angle - z
        w = settings.get("per-side.washout-rad_s", 1.0)
        na = p - 4
        Aw, Bw = -w * np.eye(na), np.hstack([np.zeros((na, 4)), w * np.eye(na)])
        Cw = np.vstack([np.zeros((4, na)), -np.eye(na)])            # measured -> [rates; angle - z]
        A = np.block([[A, B @ Cw], [np.zeros((na, n)), Aw]])
        B = np.vstack([B, Bw])
        C = np.hstack([C, D @ Cw])
        states = states + [f"ctrl_washout_{i}" for i in range(na)]
        n += na
    return Descriptor(np.eye(n), A, B, C, D, states, inputs, [f"{u}_rad" for u in surfaces])


def filtered_gain(K: np.ndarray, f: control.StateSpace):
    """(A, B, C, D) of u = f(s) K y: the SISO filter ``f`` on each of K's rows (block diagonal)."""
    K = np.atleast_2d(np.asarray(K, float))
    nf = f.nstates
    m, p = K.shape
    # per surface: x_i' = Af x_i + Bf (K_i y), u_i = Cf x_i + Df (K_i y)
    A = np.kron(np.eye(m), np.asarray(f.A)) if nf else np.zeros((0, 0))
    B = np.kron(np.eye(m), np.asarray(f.B)) @ K if nf else np.zeros((0, p))
    C = np.kron(np.eye(m), np.asarray(f.C)) if nf else np.zeros((m, 0))
    D = float(np.asarray(f.D)[0, 0]) * K
    n = m * nf
    return (np.asarray(A, float).reshape(n, n), np.asarray(B, float).reshape(n, p),
            np.asarray(C, float).reshape(m, n), D)


# ---------------------------------------------------------------- the design's variables

#: the design's fixed filters: the roll-off on every command (s) and the angle terms' washout (rad/s),
#: which the design plant holds as states (:func:`pyjsb_whirl.study.design.plant_grid`)
ROLLOFF_S = 0.008
WASHOUT_RAD_S = 1.0
#: the search variables are the gains over this: rate gains rad/(rad/s), angle gains 10 rad/rad
SCALE = np.r_[np.ones(4), 10.0 * np.ones(4)]


def lag_matrices(K, case, rolloff=None):
    """Controller (Ac, Bc, Cc, Dc) of the per-side law with gains K on the design plant's eight
    measurements: the roll-off (``ROLLOFF_S`` unless given), then a design case's sensor lag and delay
    (2nd-order Pade) on each command."""
    import control
    lag, delay = design_case(case)
    f = lags(ROLLOFF_S if rolloff is None else rolloff, lag)
    if delay > 0:
        f = control.series(f, control.tf2ss(control.tf(*control.pade(delay, 2))))
    return filtered_gain(K, f)


def design(n_surfaces: int) -> Design:
    """The variables: K (n_surfaces x 8) over SCALE, row by row."""
    def K_of(x):
        return np.asarray(x).reshape(n_surfaces, 8) * SCALE

    def ctrl(x, case):
        return lag_matrices(K_of(x), case)

    def settings(x):
        return {"structure": STRUCTURE.code, "per-side.rolloff-s": ROLLOFF_S, "per-side.washout-rad_s": WASHOUT_RAD_S,
                **gain_settings(K_of(x), SURFACE_NAMES[:n_surfaces])}
    return Design(ctrl, 8 * n_surfaces, settings)


def shipped(settings: dict, surfaces) -> np.ndarray:
    """The design variables of the gains ``settings`` hold (missing gains are 0)."""
    return (gain_matrix(settings, surfaces) / SCALE).ravel()


STRUCTURE = Structure(
    "per-side", 1.0, title="per-side controller structure", law="the per-side law",
    hint="add --set structure=paper to run the paper's PID, or set the per-side gains k.*",
    controller=per_side_controller, gain_names=lambda settings: tuple(gain_names(surfaces_of(settings))),
    design=design, shipped=shipped, prefixes=("k.", "per-side."), gain_sets=True)

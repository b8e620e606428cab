"""Values checked for the physics they feed, beyond type and sign (no JSBSim here).

:mod:`pyjsb_whirl.core.params` and :mod:`pyjsb_whirl.core.options` check each
value alone (a number, finite, positive); this module checks what the model
makes of them:

* :func:`check_model` - the nacelle's coefficients and state matrix stay
  finite over the speeds the package evaluates (``pivot_ratio=1e308`` made
  the eigenvalue solver fail on an infinite matrix, ``omega=1e300`` the
  aerodynamic integrals overflow);
* :func:`check_options` - the run options fit the run they shape (a
  doublet step of at least one time step, an altitude JSBSim's atmosphere
  can hold: far below ground it crashed the process);
* :func:`check_excitation_window` - the user's excitation ends before the
  run does (a doublet after the end gave every damping NaN);
* :func:`check_run_size` - the step count a run's log needs is bounded by
  the memory there is (``dt=1e-9`` asked for 1.7 TiB);
* :func:`typed_option` - a TOML value has the option's type
  (``rotor_gyro = 5`` was taken for true).

A controller setting's range is the FCS system's own, declared with it
(:func:`pyjsb_whirl.jsb.fcs.check_setting`).

Every problem is one :class:`~pyjsb_whirl.core.errors.UserError` line
naming the value; numpy's floating-point warnings are silenced here.
"""
from __future__ import annotations

import math
import os
import warnings

import numpy as np

from .errors import UserError

#: speeds at which the nacelle model must be finite: still air, the top of the trim range, the flutter scan's end
CHECK_SPEEDS_MPS = (0.0, 80.0, 400.0)
ALTITUDE_RANGE_M = (1.0, 20000.0)          # JSBSim's level flight: above the ground, inside its atmosphere
AMPLITUDE_BOUND_MAX_DEG = 90.0
DOUBLET_MAX_DEG = 20.0                     # the elevator's travel (aircraft/whirl12: +-1 stick = +-20 deg)
#: the surfaces' travel, deg (aircraft/whirl12 and systems/whirl-suppression.xml: the pilot's +-1 command)
SURFACE_TRAVEL_DEG = {"aileron": 20.0, "rudder": 25.0, "elevator": DOUBLET_MAX_DEG}
GUST_MAX_MPS = 15.0                        # a gust's peak: 15 m/s is 0.3-0.5 rad of flow angle at 30-50 m/s
LOG_MEMORY_SHARE = 0.5                     # a run's log may take this share of the memory available
FALLBACK_MEMORY_BYTES = 2 ** 31            # when the available memory cannot be read
LOG_COLUMNS_ESTIMATE = 64                  # a generous log width, for checks before the aircraft is loaded


def _deviating(p) -> str:
    """The parameters furthest from Table 1 (by orders of magnitude), as ``name=value`` items."""
    from .params import NacelleParams, field_names
    ref = NacelleParams.__dataclass_fields__
    far = []
    for name in field_names():
        v, d = getattr(p, name), ref[name].default
        if v and d and abs(math.log10(abs(v / d))) >= 3:
            far.append((abs(math.log10(abs(v / d))), f"{name}={v:g}"))
    return ", ".join(item for _, item in sorted(far, reverse=True)) or "these parameters"


def check_model(p) -> None:
    """Raise :class:`UserError` when the nacelle model of ``p`` is not finite at :data:`CHECK_SPEEDS_MPS`."""
    from . import kernel
    from .aero import hub_coefficients
    from .nacelle import state_matrix
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            k = kernel.constants(p)
            for v in CHECK_SPEEDS_MPS:
                c = hub_coefficients(p, v)
                values = [*c, *np.ravel(state_matrix(p, c)), *k, *kernel.coefficients(k, v, p.rho)]
                if not all(math.isfinite(float(x)) for x in values):
                    raise OverflowError
    except (OverflowError, ZeroDivisionError, FloatingPointError, ValueError):
        raise UserError(f"the nacelle model is not finite with {_deviating(p)} "
                        f"(its coefficients overflow); use values nearer Table 1") from None


def check_options(o) -> None:
    """Raise :class:`UserError` for run options the run cannot honour."""
    lo, hi = ALTITUDE_RANGE_M
    if not lo <= o.altitude_m <= hi:
        raise UserError(f"option 'altitude_m' must be between {lo:g} and {hi:g} m, got {o.altitude_m:g}")
    if o.doublet_step_s < o.dt:
        raise UserError(f"option 'doublet_step_s' ({o.doublet_step_s:g} s) is shorter than one step "
                        f"dt = {o.dt:g} s: the doublet would never be applied")
    if o.doublet_start_s < 0:
        raise UserError(f"option 'doublet_start_s' must not be negative, got {o.doublet_start_s:g}")
    if abs(o.doublet_deg) > DOUBLET_MAX_DEG:
        raise UserError(f"option 'doublet_deg' must be within +-{DOUBLET_MAX_DEG:g} deg, the elevator's "
                        f"travel (the paper's doublet is 0.25 deg), got {o.doublet_deg:g}")
    check_run_size(o.t_end, o.dt)
    if abs(o.gust_mps) > GUST_MAX_MPS:
        raise UserError(f"option 'gust_mps' must be within +-{GUST_MAX_MPS:g} m/s (a gust of U gives a flow angle "
                        f"of about U / V, beyond the small angles of eqs 5-18 past this), got {o.gust_mps:g}")
    for name in ("gust_start_s", "turbulence_start_s", "turbulence_s"):
        if getattr(o, name) < 0:
            raise UserError(f"option '{name}' must not be negative, got {getattr(o, name):g}")
    travel = SURFACE_TRAVEL_DEG.get(o.pulse_surface)
    if travel is None and o.pulse_deg != 0:
        raise UserError(f"option 'pulse_deg' ({o.pulse_deg:g}) needs a surface: add --set pulse_surface="
                        f"aileron|rudder|elevator")
    if travel is not None:
        if o.pulse_deg == 0 or abs(o.pulse_deg) > travel:
            raise UserError(f"option 'pulse_deg' must be non-zero and within +-{travel:g} deg, the {o.pulse_surface}'s "
                            f"travel, with pulse_surface={o.pulse_surface}; got {o.pulse_deg:g}")
        if o.pulse_s < o.dt:
            raise UserError(f"option 'pulse_s' ({o.pulse_s:g} s) is shorter than one step dt = {o.dt:g} s: "
                            f"the pulse would never be applied")
    if o.amplitude_bound_deg > AMPLITUDE_BOUND_MAX_DEG:
        raise UserError(f"option 'amplitude_bound_deg' must be at most {AMPLITUDE_BOUND_MAX_DEG:g} deg, "
                        f"got {o.amplitude_bound_deg:g}")


def check_excitation_window(o) -> None:
    """Refuse an excitation that ends at or after ``t_end``: the run would show nothing of its response
    (a doublet at 10 s of a 6 s run gave status "ok" with every damping NaN)."""
    ends = []
    if o.excitation in ("all", "elevator"):
        ends.append(("the doublet", "doublet_start_s + 2 doublet_step_s", o.doublet_start_s + 2 * o.doublet_step_s))
    elif o.excitation != "none":
        ends.append(("the nacelle offset", "doublet_start_s", o.doublet_start_s))
    if o.pulse_surface != "none":
        ends.append(("the surface pulse", "doublet_start_s + pulse_s", o.doublet_start_s + o.pulse_s))
    for what, formula, end in ends:
        if end >= o.t_end:
            raise UserError(f"{what} ends at {formula} = {end:g} s, not before the run's end t_end = {o.t_end:g} s: "
                            f"nothing of its response would be seen; start it earlier or run longer")


#: options that shape a disturbance, and the option without which they do nothing
DEPENDENT_OPTIONS = {
    "gust_length_m": ("gust_mps", "a gust: --set gust_mps=..."),
    "gust_direction": ("gust_mps", "a gust: --set gust_mps=..."),
    "gust_shape": ("gust_mps", "a gust: --set gust_mps=..."),
    "gust_start_s": ("gust_mps", "a gust: --set gust_mps=..."),
    "turbulence_seed": ("turbulence", "turbulence: --set turbulence=light|moderate|severe"),
    "turbulence_start_s": ("turbulence", "turbulence: --set turbulence=light|moderate|severe"),
    "turbulence_s": ("turbulence", "turbulence: --set turbulence=light|moderate|severe"),
    "turbulence_scale": ("turbulence", "turbulence: --set turbulence=light|moderate|severe"),
    "pulse_s": ("pulse_surface", "a pulse: --set pulse_surface=aileron|rudder|elevator"),
    "offset_deg": ("excitation", "a nacelle offset: excitation=all|antisymmetric|symmetric|left|right"),
}


def check_given(o, given) -> None:
    """Refuse an option the user gave (``given``: names) that the run's other options make do nothing.

    E.g. ``gust_length_m`` without a gust, ``turbulence_seed`` without
    turbulence, ``offset_deg`` with ``excitation=elevator``: each would leave
    the run unchanged, silently.
    """
    inactive = {"gust_mps": o.gust_mps == 0, "turbulence": o.turbulence == "none",
                "pulse_surface": o.pulse_surface == "none", "excitation": o.excitation in ("elevator", "none")}
    for name, (needs, what) in DEPENDENT_OPTIONS.items():
        if name in given and inactive[needs]:
            raise UserError(f"option '{name}' does nothing without {what} "
                            f"({needs} is {getattr(o, needs)!r})")


def available_memory_bytes() -> int:
    """Memory available to a new allocation: MemAvailable on Linux, else free pages, else 2 GiB."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return FALLBACK_MEMORY_BYTES


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PiB"          # pragma: no cover


def check_run_size(t_end: float, dt: float, n_columns: int = LOG_COLUMNS_ESTIMATE, what: str = "a run") -> int:
    """The step count of a run of ``t_end`` s at ``dt`` s; :class:`UserError` when its log does not fit.

    The log holds ``steps + 1`` rows of ``n_columns`` float64; it may take
    :data:`LOG_MEMORY_SHARE` of :func:`available_memory_bytes`.
    """
    steps = t_end / dt
    if not math.isfinite(steps):
        raise UserError(f"{what} of {t_end:g} s at dt {dt:g} s is not a finite number of steps")
    need = (steps + 1) * n_columns * 8
    have = available_memory_bytes() * LOG_MEMORY_SHARE
    if need > have:
        raise UserError(f"{what} of {t_end:g} s at dt {dt:g} s is {steps:.3g} steps, a log of {_size(need)}; "
                        f"more than the {_size(have)} that memory holds here (use a larger dt or a shorter run)")
    return int(round(steps))


def typed_option(name: str, value, booleans, choices) -> object:
    """A TOML (non-string) value for run option ``name``, type-checked; strings go to ``coerce_option``."""
    if name in booleans:
        if not isinstance(value, bool):
            raise UserError(f"option '{name}' must be true or false, got {value!r}")
        return value
    if name in choices:
        if not isinstance(value, str):
            raise UserError(f"option '{name}' must be one of {', '.join(choices[name])}, got {value!r}")
        return value
    from .options import INTEGERS
    if name in INTEGERS:
        if isinstance(value, bool) or not isinstance(value, int):
            raise UserError(f"option '{name}' must be a whole number, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"option '{name}' must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:                       # a TOML integer past the float range
        raise UserError(f"option '{name}' must be a finite number, got an integer of "
                        f"about {int(value.bit_length() * math.log10(2)) + 1} digits") from None


RK4_REAL_AXIS_LIMIT = 2.785      # |lambda dt| where RK4's stability region meets the negative real axis


def nacelle_rk4_ratio(p, speed_mps: float, dt: float) -> float:
    """max |lambda dt| of the isolated nacelle's eigenvalues (eqs 5-18) at ``speed_mps``: RK4 is stable
    while it stays below :data:`RK4_REAL_AXIS_LIMIT` (its forward whirl, ~600 1/s, is the fastest)."""
    from .aero import hub_coefficients
    from .nacelle import state_matrix
    return float(np.max(np.abs(np.linalg.eigvals(state_matrix(p, hub_coefficients(p, speed_mps)))))) * dt


def check_rk4_step(p, speed_mps: float, dt: float) -> None:
    """:class:`UserError` when RK4 at ``dt`` cannot integrate the nacelle at ``speed_mps``."""
    r = nacelle_rk4_ratio(p, speed_mps, dt)
    if not r < RK4_REAL_AXIS_LIMIT:
        raise UserError(f"dt = {dt:g} s is beyond the step RK4 can take on the nacelle at {speed_mps:g} m/s: "
                        f"|lambda dt| = {r:.3g} > {RK4_REAL_AXIS_LIMIT:g}; use dt <= "
                        f"{dt * RK4_REAL_AXIS_LIMIT / r:.3g} s")


def unstable_step_message(p, speed_mps: float, dt: float, exc: Exception) -> str:
    """Why a coupled run's arithmetic failed: the nacelle's eigenvalues against RK4's stability at ``dt``."""
    from .aero import hub_coefficients
    from .nacelle import state_matrix
    try:
        with np.errstate(all="ignore"):
            lam = float(np.max(np.abs(np.linalg.eigvals(state_matrix(p, hub_coefficients(p, speed_mps))))))
        scale = f"its eigenvalues reach {lam:.3g} 1/s, so |lambda dt| = {lam * dt:.3g}"
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        scale = "its eigenvalues are not finite"
    return (f"the nacelle integration became unstable ({exc}): {scale}, beyond the "
            f"{RK4_REAL_AXIS_LIMIT:g} RK4 can take at dt = {dt:g} s; use a smaller dt or values nearer Table 1")

"""Nacelle parameter set (paper Table 1) with validation and overrides.

All values SI. Field names are the project's public contract (``--set NAME=VALUE``,
TOML ``[nacelle]`` table).
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Mapping

from .errors import UserError


@dataclass(frozen=True)
class NacelleParams:
    """Reed/Bielawa 2-DoF nacelle parameters; defaults are the paper's Table 1.

    Attributes
    ----------
    omega : float
        Rotor angular velocity Omega, rad/s.
    n_blades : int
        Number of blades N_b.
    radius : float
        Rotor radius R, m.
    pivot_ratio : float
        a, distance pivot -> hub divided by R (dimensionless).
    i_x : float
        Rotor polar moment of inertia I_x, kg m^2.
    i_n : float
        Nacelle (+rotor) moment of inertia about the pivot I_n, kg m^2.
    c_theta, c_psi : float
        Structural pitch / yaw damping of the mount, N m s/rad.
    k_theta, k_psi : float
        Structural pitch / yaw stiffness of the mount, N m/rad.
    blade_chord : float
        Constant blade chord c_b, m.
    cl_alpha : float
        Blade section lift slope, 1/rad.
    rho : float
        Air density, kg/m^3.
    sense : int
        Rotation sense. +1: the rotation for which paper eqs 5-6 hold as printed,
        with theta nose-up and psi nose-right: the rotor angular momentum
        I_x*Omega points aft (counter-clockwise seen from behind; JSBSim
        propeller ``<sense>-1</sense>``). -1: the mirror image (clockwise seen
        from behind), obtained by reflecting y (psi -> -psi, beta -> -beta).
    """

    omega: float = 840.0
    n_blades: int = 2
    radius: float = 0.2032
    pivot_ratio: float = 0.25
    i_x: float = 1.03e-4
    i_n: float = 1.78e-4
    c_theta: float = 0.015
    c_psi: float = 0.015
    k_theta: float = 6.0
    k_psi: float = 6.0
    blade_chord: float = 0.026
    cl_alpha: float = 2.0 * math.pi
    rho: float = 1.225
    sense: int = 1

    def __post_init__(self) -> None:
        validate(self)

    def replace(self, **changes) -> "NacelleParams":
        """Return a copy with ``changes`` applied (validated)."""
        unknown = set(changes) - set(field_names())
        if unknown:
            raise UserError(_unknown_message(sorted(unknown)[0]))
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


#: each parameter's unit, as the docstring of :class:`NacelleParams` gives it ("1": a pure number)
UNITS = {"omega": "rad/s", "n_blades": "1", "radius": "m", "pivot_ratio": "1", "i_x": "kg m^2", "i_n": "kg m^2",
         "c_theta": "N m s/rad", "c_psi": "N m s/rad", "k_theta": "N m/rad", "k_psi": "N m/rad", "blade_chord": "m",
         "cl_alpha": "1/rad", "rho": "kg/m^3", "sense": "1"}

#: blades of one rotor: a whole number in this range (eqs 11-18 scale with N_b; 10^23 blades gave divergence at 0 m/s)
N_BLADES_RANGE = (1, 12)
_POSITIVE = ("omega", "n_blades", "radius", "i_x", "i_n", "blade_chord", "cl_alpha", "rho")
_NON_NEGATIVE = ("pivot_ratio", "c_theta", "c_psi", "k_theta", "k_psi")


def field_names() -> list[str]:
    """Names of the nacelle parameters, in Table 1 order."""
    return [f.name for f in fields(NacelleParams)]


def _unknown_message(name: str) -> str:
    return f"unknown parameter '{name}'; valid names: {', '.join(field_names())}"


def validate(p: NacelleParams) -> None:
    """Raise :class:`UserError` naming the first invalid field of ``p``."""
    for name in field_names():
        value = getattr(p, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UserError(f"parameter '{name}' must be a number, got {value!r}")
        if not math.isfinite(value):
            raise UserError(f"parameter '{name}' must be finite, got {value}")
    for name in _POSITIVE:
        if getattr(p, name) <= 0:
            raise UserError(f"parameter '{name}' must be positive, got {getattr(p, name)}")
    for name in _NON_NEGATIVE:
        if getattr(p, name) < 0:
            raise UserError(f"parameter '{name}' must not be negative, got {getattr(p, name)}")
    lo, hi = N_BLADES_RANGE
    if p.n_blades != int(p.n_blades) or not lo <= p.n_blades <= hi:
        raise UserError(f"parameter 'n_blades' must be a whole number from {lo} to {hi}, got {p.n_blades:g}")
    if p.sense not in (1, -1):
        raise UserError(f"parameter 'sense' must be 1 or -1, got {p.sense}")


def _short(value) -> str:
    """``value`` for a message; an integer past the float range by its size (its repr may not even be made)."""
    if isinstance(value, int) and abs(value) > 2 ** 64:
        return f"an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits"
    return repr(value)


def _coerce(name: str, value) -> float | int:
    if isinstance(value, bool):                 # TOML true/false: not a number (true was taken for 1)
        raise UserError(f"parameter '{name}' must be a number, got {value!r}")
    if name in ("n_blades", "sense"):
        try:
            f = float(value)
        except (TypeError, ValueError, OverflowError):
            raise UserError(f"parameter '{name}' must be a whole number, got {_short(value)}") from None
        if not math.isfinite(f) or f != int(f):
            raise UserError(f"parameter '{name}' must be a whole number, got {value!r}")
        return int(f)
    try:
        return float(value)
    except (TypeError, ValueError):
        raise UserError(f"parameter '{name}' must be a number, got {value!r}") from None
    except OverflowError:                       # a TOML integer past the float range
        raise UserError(f"parameter '{name}' must be finite, got {_short(value)}") from None


def parse_set_options(items: list[str] | None) -> dict[str, str]:
    """Parse repeated ``NAME=VALUE`` strings into a dict (values still strings)."""
    out: dict[str, str] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise UserError(f"malformed --set '{item}': expected NAME=VALUE")
        out[name] = value.strip()
    return out


MAX_PARAMS_BYTES = 1 << 20


def load_toml(path: str | Path) -> dict:
    """Read a TOML parameter file; return its tables as plain dicts."""
    path = Path(path)
    if path.exists() and not path.is_file():
        raise UserError(f"parameter file {path} is not a regular file")
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_PARAMS_BYTES + 1)
    except FileNotFoundError:
        raise UserError(f"parameter file not found: {path}") from None
    except OSError as exc:
        raise UserError(f"cannot read parameter file {path}: {exc.strerror}") from None
    if len(data) > MAX_PARAMS_BYTES:
        raise UserError(f"parameter file {path} is larger than {MAX_PARAMS_BYTES // 1024} KiB; not a parameter file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"parameter file {path} is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                        f"{exc.start}); TOML files are UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"malformed TOML in {path}: {exc}") from None
    except RecursionError:              # arrays or inline tables nested thousands deep
        raise UserError(f"parameter file {path} nests arrays or tables too deep to read; "
                        f"not a parameter file") from None
    except ValueError as exc:           # an integer past Python's digit limit (4300), ...
        raise UserError(f"parameter file {path}: a value cannot be read: {str(exc).split(';')[0]}") from None


def nacelle_params(overrides: Mapping[str, object] | None = None,
                   base: NacelleParams | None = None) -> NacelleParams:
    """Build a validated :class:`NacelleParams` from ``base`` (Table 1) and overrides."""
    base = base or NacelleParams()
    overrides = dict(overrides or {})
    valid = set(field_names())
    for name in overrides:
        if name not in valid:
            raise UserError(_unknown_message(name))
    coerced = {k: _coerce(k, v) for k, v in overrides.items()}
    return dataclasses.replace(base, **coerced)

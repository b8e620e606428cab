"""The controller's property interface: the one place that knows the FCS system's names.

The whirl-suppression system (``systems/whirl-suppression.xml``, generated
by :mod:`pyjsb_whirl.jsb.fcs_source` from its table) declares every setting
it reads as a property under ``whirl/control/`` with its default (gains, the
on/off switch, the feedback source, the rate limit, the derivative filter,
the sensor model, backlash). This module reads those declarations from the
root's file, so a run's names and defaults are the XML's:

* a *setting* is named like ``--set`` names it: the property path below
  ``whirl/control/`` with ``/`` written ``.`` (``aileron.kp`` is
  ``whirl/control/aileron/kp``); any declared property fits, so a gain
  matrix of another system (``k.aileron.left-theta-dot``) needs no code here;
* :func:`apply` writes settings into a loaded FDM, :func:`set_enabled` closes
  or opens the loop;
* :func:`check_setting` holds a value to the range the table documents
  (:data:`pyjsb_whirl.jsb.fcs_source.RANGES`);
* :func:`write_defaults` rewrites declared defaults in the XML (the only
  place the package edits XML).
"""
from __future__ import annotations

import re
from pathlib import Path

from ..core import outputs
from ..core.errors import UserError
from .fcs_source import RANGES
from .fdm import check_xml
from .paths import ROOT, SYSTEM_FILE_NAME

PREFIX = "whirl/control/"
ENABLED = PREFIX + "enabled"
RATE_LIMIT = PREFIX + "rate-limit-deg_s"
#: settings the run itself owns (the switch follows the ``control`` option)
RESERVED = ("enabled",)
_DECL_RE = r'(<property value=")([^"]*)(">\s*{name}\s*</property>)'


def system_file(root: Path = ROOT) -> Path:
    return Path(root) / SYSTEM_FILE_NAME


def setting_name(prop: str) -> str:
    """``whirl/control/aileron/kp`` -> ``aileron.kp``."""
    return prop[len(PREFIX):].replace("/", ".")


def property_name(setting: str) -> str:
    """``aileron.kp`` (or ``aileron/kp``) -> ``whirl/control/aileron/kp``."""
    return PREFIX + setting.replace(".", "/")


def declared_defaults(root: Path = ROOT) -> dict[str, float]:
    """Every ``whirl/control/*`` property the system declares, by setting name, with its default."""
    path = system_file(root)
    if not path.is_file():
        raise UserError(f"no FCS system file {path}")
    out = {}
    for el in check_xml(path).findall("property"):     # the declarations (settings), not uses in channels
        prop = (el.text or "").strip()
        if prop.startswith(PREFIX):
            try:
                out[setting_name(prop)] = float(el.get("value", "0"))
            except ValueError:
                raise UserError(f"{path}: default of {prop} is not a number") from None
    return out


def setting_names(root: Path = ROOT) -> list[str]:
    """The settings a user may give (every declared one but :data:`RESERVED`)."""
    return [n for n in declared_defaults(root) if n not in RESERVED]


#: the paper PID's gains (eqs 25-26), by setting name: the aileron's kp, ki, kd, then the rudder's
PAPER_GAINS = tuple(f"{s}.{g}" for s in ("aileron", "rudder") for g in ("kp", "ki", "kd"))


def gains(root: Path = ROOT) -> dict[str, float]:
    """The PID gains of eqs 25-26 among the defaults (``aileron.kp`` ... ``rudder.kd``)."""
    return {n: v for n, v in declared_defaults(root).items() if n in PAPER_GAINS}


def check_setting(name: str, value: float) -> None:
    """Raise :class:`UserError` when a controller setting with a documented range is out of it."""
    rule = RANGES.get(name)
    if rule is None:
        return
    if not rule.low <= value <= rule.high or (rule.whole and value != int(value)) or (rule.positive and value <= 0):
        raise UserError(f"control setting '{name}' must be {rule.what}, got {value:g}")


def apply(fdm, settings: dict | None) -> None:
    """Write settings (names as :func:`setting_name` gives them, or ``/``-separated) into ``fdm``."""
    for name, value in (settings or {}).items():
        fdm[property_name(name)] = float(value)


def set_enabled(fdm, on: bool) -> None:
    """Close (True) or open the whirl-suppression loop.

    Done after the trim: trimming with the loop closed would let the PID
    integrate the trim's residual rates (its integrator is held at 0 while
    the switch is off), and the nacelles start at rest anyway.
    """
    fdm[ENABLED] = 1.0 if on else 0.0


BACKLASH = ("aileron.backlash-deg", "rudder.backlash-deg")


def trim_hint(fdm) -> str:
    """Why a trim may have failed, from the settings in ``fdm``: a backlash the trim cannot solve through
    (inside its dead band a surface does not follow the trim's command; 1 deg failed at 40 m/s, 0.5 trimmed)."""
    widths = {name: fdm[property_name(name)] for name in BACKLASH}
    set_ = {name: w for name, w in widths.items() if w > 0}
    if not set_:
        return ""
    listed = ", ".join(f"{name} = {w:g} deg" for name, w in set_.items())
    return (f"; with the actuators' backlash ({listed}) the surfaces have a dead band in which JSBSim's trim "
            f"cannot move them: use a smaller actuator.backlash_deg")


def rate_limit_deg_s(fdm) -> float:
    """The actuators' rate limit in force, deg/s."""
    return float(fdm[RATE_LIMIT])


#: the FCS system file (the one input the package rewrites, on purpose)
SYSTEM_KIND = outputs.Kind("JSBSim system file", lambda head: b"<system" in head)


def check_writable_defaults(root: Path = ROOT) -> Path:
    """The system file :func:`write_defaults` would rewrite, if it lies inside ``root`` and may be rewritten.

    A root whose ``systems/`` (or the file) leads elsewhere, for instance to
    this package's own folder through a symbolic link, is refused: a tuning
    run on a root writes that root's file and no other.
    """
    path = system_file(root)
    inside = Path(root).resolve()
    real = path.resolve()
    if inside != real.parent.parent or real.relative_to(inside).as_posix() != SYSTEM_FILE_NAME:
        raise UserError(f"{path} leads to {real}, outside the root {inside}; not writing there "
                        f"(copy the file into the root, or use --no-write)")
    return outputs.check_target(path, SYSTEM_KIND)


def write_defaults(settings: dict, root: Path = ROOT) -> Path:
    """Write ``settings`` as the declared defaults of the system file (stock JSBSim uses them too)."""
    path = check_writable_defaults(root)
    text = path.read_text()
    for name, value in settings.items():
        text, n = re.subn(_DECL_RE.format(name=re.escape(property_name(name))),
                          lambda m: f"{m.group(1)}{float(value):.6g}{m.group(3)}", text)
        if n != 1:
            raise UserError(f"{path}: cannot set default for {property_name(name)}")
    outputs.write_text(path, text, SYSTEM_KIND)
    return path

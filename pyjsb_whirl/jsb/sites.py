"""Nacelle sites, read from the aircraft definition: which nacelles there are and where.

A nacelle site ``NAME`` is declared in the aircraft XML by an external force
``hub-NAME`` (where the hub force acts: the engine assembly point, eq 19) and
an external moment ``pivot-NAME`` (the pivot moment, eq 20), and is driven by
the engine whose thruster sits at the force's location (its thrust T0,
eq 19). Sites are ordered by their y (left to right); the rest of the
package names them, never indexes them by a fixed count.

Checked on load (:func:`read_sites`): every site is complete (its force,
its moment, its engine), and the sites come in mirror pairs about the plane
of symmetry (y = 0), which the symmetric and antisymmetric whirl modes
(:func:`pyjsb_whirl.jsb.coupling.mode_weights`) are made of: an aircraft with
one nacelle site ran and reported the two modes identical.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

from ..core.errors import UserError
from .units import structural_to_body_m

FORCE_PREFIX, MOMENT_PREFIX = "hub-", "pivot-"
_IN = {"IN": 1.0, "FT": 12.0, "M": 1.0 / 0.0254}
MIRROR_TOL_IN = 1e-3             # a mirror site's location, each coordinate, in


@dataclass(frozen=True)
class NacelleSite:
    """One nacelle of the aircraft.

    Attributes
    ----------
    name : str
        "left", "right", ... (from the reaction names).
    force, moment : str
        Names of its external reactions (``hub-NAME``, ``pivot-NAME``).
    engine : int
        Index of its engine (``propulsion/engine[i]``).
    location_in : tuple of float
        Pivot location, structural frame (in, x aft, y right, z up).
    """

    name: str
    force: str
    moment: str
    engine: int
    location_in: tuple

    def pivot_from_cg_m(self, cg_in) -> tuple:
        """The pivot from the CG ``cg_in`` (structural, in), body axes, m."""
        return structural_to_body_m(self.location_in, cg_in)


def _location(el: ET.Element | None, what: str) -> tuple:
    if el is None:
        raise UserError(f"aircraft: {what} has no <location>")
    scale = _IN.get(el.get("unit", "IN").upper())
    if scale is None:
        raise UserError(f"aircraft: {what}: unknown location unit {el.get('unit')!r}")
    try:
        return tuple(float(el.findtext(a)) * scale for a in ("x", "y", "z"))
    except (TypeError, ValueError):
        raise UserError(f"aircraft: {what}: <location> needs numeric x, y, z") from None


def read_sites(aircraft_root: ET.Element) -> tuple[NacelleSite, ...]:
    """The nacelle sites of a parsed aircraft definition (``<fdm_config>``), left to right."""
    ext = aircraft_root.find("external_reactions")
    forces = {f.get("name", ""): f for f in (ext.findall("force") if ext is not None else [])}
    moments = {m.get("name", "") for m in (ext.findall("moment") if ext is not None else [])}
    thrusters = [_location(e.find("thruster/location"), f"engine {i}")
                 for i, e in enumerate(aircraft_root.findall("propulsion/engine"))]
    for mname in sorted(moments):
        if mname.startswith(MOMENT_PREFIX) and FORCE_PREFIX + mname[len(MOMENT_PREFIX):] not in forces:
            raise UserError(f"aircraft: moment '{mname}' has no force '{FORCE_PREFIX + mname[len(MOMENT_PREFIX):]}'")
    sites = []
    for fname, el in forces.items():
        if not fname.startswith(FORCE_PREFIX):
            continue
        name = fname[len(FORCE_PREFIX):]
        if MOMENT_PREFIX + name not in moments:
            raise UserError(f"aircraft: force '{fname}' has no moment '{MOMENT_PREFIX + name}'")
        loc = _location(el.find("location"), f"force '{fname}'")
        engines = [i for i, t in enumerate(thrusters) if max(abs(a - b) for a, b in zip(t, loc)) < 1e-3]
        if len(engines) != 1:
            raise UserError(f"aircraft: force '{fname}' must sit on exactly one engine's thruster, found {len(engines)}")
        sites.append(NacelleSite(name, fname, MOMENT_PREFIX + name, engines[0], loc))
    if not sites:
        raise UserError("aircraft: no nacelle sites (external forces 'hub-NAME' with moments 'pivot-NAME')")
    check_mirror_pairs(sites, thrusters)
    return tuple(sorted(sites, key=lambda s: (s.location_in[1], s.name)))


def check_mirror_pairs(sites, thrusters=()) -> None:
    """:class:`UserError` naming the first site off the plane of symmetry without a site at its mirror image."""
    for s in sites:
        x, y, z = s.location_in
        image = (x, -y, z)
        if any(max(abs(a - b) for a, b in zip(o.location_in, image)) < MIRROR_TOL_IN for o in sites):
            continue
        engine = [i for i, t in enumerate(thrusters) if max(abs(a - b) for a, b in zip(t, image)) < MIRROR_TOL_IN]
        there = f" (engine {engine[0]}'s thruster is there)" if engine else ""
        raise UserError(f"aircraft: nacelle site '{s.name}' at y = {y:g} in has no mirror site: no force "
                        f"'{FORCE_PREFIX}NAME' with its moment '{MOMENT_PREFIX}NAME' at y = {-y:g} in{there}; "
                        f"the symmetric and antisymmetric whirl modes are those of a mirror pair of nacelles")

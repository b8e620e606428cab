"""The XML files JSBSim may read for an aircraft, and a digest of their content.

A result depends on every file JSBSim loads: the aircraft definition and the
files it names with ``file="..."`` (engines, thrusters, systems, and any
section kept in a file of its own), and the files those name in turn.
JSBSim looks such a name up in several folders (the aircraft's own folder,
its ``Engines/`` and ``Systems/``, the root's ``engine/`` and ``systems/``),
with and without ``.xml``; :func:`model_files` lists every candidate that
exists, a superset of what JSBSim opens, so that a change to any file it
could have read changes :func:`model_digest`.
"""
from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from pathlib import Path

from .fdm import aircraft_file

MAX_DEPTH = 8          # file references nested deeper than this are not followed


def _candidates(root: Path, aircraft: str, name: str) -> list[Path]:
    ac = root / "aircraft" / aircraft
    folders = (ac, ac / "Engines", ac / "Systems", root / "engine", root / "systems", root)
    names = (name,) if name.endswith(".xml") else (name + ".xml", name)
    return [f / n for f in folders for n in names]


def model_files(root: str | Path, aircraft: str) -> list[Path]:
    """The aircraft definition and every file it may load, sorted; unreadable XML is skipped."""
    root = Path(root)
    first = aircraft_file(root, aircraft)
    seen: set[Path] = set()
    todo = [(first, 0)] if first.is_file() else []
    while todo:
        path, depth = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        if depth >= MAX_DEPTH:
            continue
        try:
            tree = ET.parse(path).getroot()
        except (ET.ParseError, OSError):
            continue                # the run reports that file itself
        for el in tree.iter():
            name = (el.get("file") or "").strip()
            if name:
                todo += [(c, depth + 1) for c in _candidates(root, aircraft, name) if c.is_file()]
    return sorted(seen)


def package_versions() -> dict[str, str]:
    """Versions of this package (as installed, else as loaded) and of JSBSim: what a result was made with."""
    import sys
    from importlib import metadata

    import jsbsim
    try:
        own = metadata.version("pyjsb_whirl")
    except metadata.PackageNotFoundError:   # pragma: no cover - run from a source tree
        own = getattr(sys.modules.get(__package__.split(".")[0]), "__version__", "unknown")
    return {"pyjsb_whirl": own, "jsbsim": getattr(jsbsim, "__version__", "unknown")}


def model_digest(root: str | Path, aircraft: str) -> dict[str, str]:
    """sha256 of each file of :func:`model_files`, by its path relative to ``root``."""
    root = Path(root)
    out = {}
    for path in model_files(root, aircraft):
        try:
            data = path.read_bytes()
        except OSError:
            data = b""
        out[path.relative_to(root).as_posix()] = hashlib.sha256(data).hexdigest()
    return out

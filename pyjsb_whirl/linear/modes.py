"""The linear model's modes: every eigenvalue named by where its eigenvector lives, and tracked across speeds.

:func:`mode_table` names each finite eigenvalue of a system (:func:`classify`:
whirl modes by symmetry and direction, the airframe's short period, phugoid,
Dutch roll, roll and spiral, the controller's own poles); :func:`track`
follows each mode from one speed to the next by eigenvector continuity (the
modal assurance criterion), not by sorting.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..core.descriptor import Descriptor
from ..core.flutter import gyroscopic_frequencies, whirl_direction
from ..ident.modal_filter import ModalBasis
from ..jsb.coupling import MODES
from .assembly import LinearModel


LONGITUDINAL = ("speed_mps", "alpha_rad", "theta_body_rad", "q_rad_s", "altitude_m")
LATERAL = ("beta_rad", "phi_rad", "p_rad_s", "r_rad_s", "psi_body_rad")


def _groups(model: LinearModel, states):
    nac = [i for i, s in enumerate(states) if any(s.startswith(f"{site}_") for site in model.sites)]
    lon = [states.index(s) for s in LONGITUDINAL if s in states]
    lat = [states.index(s) for s in LATERAL if s in states]
    ctl = [i for i, s in enumerate(states) if s.startswith("ctrl_")]
    return nac, lon, lat, ctl


def _scaled(model: LinearModel, states, vec):
    """Eigenvector entries made comparable: speed per unit V, altitude per 10 m, angles as they are."""
    v = np.array(vec, complex)
    for name, scale in (("speed_mps", model.speed_mps), ("altitude_m", 10.0), ("latitude_rad", 1e-5),
                        ("longitude_rad", 1e-5)):
        if name in states:
            v[states.index(name)] /= scale
    return v


def classify(model: LinearModel, states, lam, vec, controller_poles=()) -> dict:
    """Name one eigenvalue by where its eigenvector lives among the plant's states (nacelles,
    longitudinal, lateral airframe); "controller" when it sits at one of the controller's own poles
    (its integrators, filters, lags: their state scale says nothing about the plant)."""
    v = _scaled(model, states, vec)
    nac, lon, lat, ctl = _groups(model, states)
    ctl = []
    # rates weigh with 1/|lambda| so that a mode's angles and rates count alike
    mag = np.abs(v)
    rate = [i for i, s in enumerate(states) if s.endswith("_rad_s") or s.endswith("_rad_s2")]
    w = mag.copy()
    if abs(lam) > 1e-9:
        w[rate] /= abs(lam)
    share = {g: float(np.sum(w[idx] ** 2)) for g, idx in (("nac", nac), ("lon", lon), ("lat", lat), ("ctl", ctl))}
    total = sum(share.values()) or 1.0
    share = {g: s / total for g, s in share.items()}
    top = max(share, key=share.get)
    osc = lam.imag > 1e-6
    entry = {"eigenvalue": complex(lam), "frequency_rad_s": abs(lam.imag), "damping_ratio":
             -lam.real / abs(lam) if abs(lam) > 0 else 0.0, "participation": share}
    near_ctrl = any(abs(lam - p) < 0.05 * abs(p) + 1e-3 for p in controller_poles)
    # a loop that feeds the nacelles back to the surfaces makes the airframe move with a whirl mode; an
    # oscillation at whirl frequency (above half the nacelle's backward whirl in vacuum, far above the
    # airframe's own modes) in which the nacelles take part is still that whirl mode
    whirl_band = osc and abs(lam.imag) >= 0.5 * gyroscopic_frequencies(model.params[0])[0] and share["nac"] >= 0.05
    if near_ctrl and share["nac"] < 0.9:
        entry.update(name="controller", symmetry=None, kind="controller")
    elif top == "nac" or whirl_band:
        col = {s: i for i, s in enumerate(states)}
        coords = {}
        for m, weights in model.mode_weights.items():
            th = sum(wt[0] * vec[col[f"{s}_theta_rad"]] for s, wt in zip(model.sites, weights))
            ps = sum(wt[1] * vec[col[f"{s}_psi_rad"]] for s, wt in zip(model.sites, weights))
            coords[m] = (th, ps)
        size = {m: abs(c[0]) ** 2 + abs(c[1]) ** 2 for m, c in coords.items()}
        sym = max(size, key=size.get)
        total = sum(size.values()) or 1.0
        th, ps = coords[sym]
        direction = whirl_direction(model.params[0], np.array([th, ps]), abs(lam.imag)) if osc else "none"
        entry.update(name=f"whirl {direction} {sym}" if osc else f"nacelle divergence {sym}", symmetry=sym,
                     kind="whirl", direction=direction, shares={m: v / total for m, v in size.items()})
    elif top == "lon":
        entry.update(name="phugoid or short period" if osc else "longitudinal real", symmetry=None, kind="lon")
    else:
        entry.update(name="Dutch roll" if osc else "lateral real", symmetry=None, kind="lat")
    return entry


#: eigenvalues this small (1/s) are the neutral heading and position states
NEUTRAL_1_S = 1e-3


def mode_table(model: LinearModel, system: Descriptor, controller_poles=()) -> list[dict]:
    """Every finite eigenvalue (one of each conjugate pair) of ``system``, named (:func:`classify`)."""
    lam, vecs = system.eig()
    out = []
    for j in range(len(lam)):
        if lam[j].imag < -1e-9:
            continue
        e = classify(model, system.states, lam[j], vecs[:, j], controller_poles)
        e["vector"] = vecs[:, j]
        out.append(e)
    # airframe names by frequency: short period above phugoid, roll faster than spiral
    lon = sorted([e for e in out if e["kind"] == "lon" and e["frequency_rad_s"] > 0], key=lambda e: abs(e["eigenvalue"]))
    for e, name in zip(lon[::-1], ("short period", "phugoid")):
        e["name"] = name
    for e in lon[2:]:
        e["name"] = "longitudinal oscillatory"
    # sym/anti within each whirl direction: with co-rotating rotors in the hub flow the aircraft is
    # not mirror symmetric and both modes show in both coordinates; the mode with the larger share
    # of the symmetric coordinate is "symmetric" (one mode per symmetry and direction)
    for direction in ("backward", "forward"):
        group = [e for e in out if e["kind"] == "whirl" and e.get("direction") == direction]
        if len(group) == len(MODES):
            cost = np.array([[-e["shares"][m] for m in MODES] for e in group])
            rows, cols = linear_sum_assignment(cost)
            for r, c in zip(rows, cols):
                group[r]["symmetry"] = MODES[c]
                group[r]["name"] = f"whirl {direction} {MODES[c]}"
    neutral = [e for e in out if abs(e["eigenvalue"]) < NEUTRAL_1_S and e["kind"] in ("lon", "lat")]
    for e in neutral:
        e["name"], e["kind"] = "neutral (heading, position)", "neutral"
    lat_real = sorted([e for e in out if e["kind"] == "lat" and e["frequency_rad_s"] == 0.0],
                      key=lambda e: e["eigenvalue"].real)
    for e, name in zip(lat_real, ("roll", "spiral")):
        e["name"] = name
    return out


#: the logged channels of each site the modal filter projects (log columns ``<site>_<q>``)
FILTER_QUANTITIES = ("theta_rad", "psi_rad", "theta_dot_rad_s", "psi_dot_rad_s")


def whirl_basis(model: LinearModel, system: Descriptor, table: list[dict]) -> ModalBasis:
    """The whirl modes of :func:`mode_table` ``table`` of ``system`` as a modal filter's basis
    (:class:`pyjsb_whirl.ident.modal_filter.ModalBasis`) on every site's nacelle angles and rates: as
    many modes (with their conjugates) as channels, so the projection is square."""
    channels = tuple(f"{s}_{q}" for s in model.sites for q in FILTER_QUANTITIES)
    rows = [system.states.index(c) for c in channels]
    whirl = [e for e in table if e["kind"] == "whirl" and e["eigenvalue"].imag > 0]
    return ModalBasis(channels=channels, names=tuple(e["name"] for e in whirl),
                      symmetry=tuple(e["symmetry"] for e in whirl), direction=tuple(e["direction"] for e in whirl),
                      poles=tuple(complex(e["eigenvalue"]) for e in whirl),
                      shapes=np.array([np.asarray(e["vector"])[rows] for e in whirl]).T)


def _mac(u, v) -> float:
    """Modal assurance criterion |u^H v|^2 / (|u|^2 |v|^2): 1 for the same shape."""
    num = abs(np.vdot(u, v)) ** 2
    den = (np.vdot(u, u).real * np.vdot(v, v).real) or 1.0
    return float(num / den)


def track(tables: list[list[dict]]) -> list[list[int | None]]:
    """Follow each mode across speeds by eigenvector continuity (MAC), not by sorting.

    ``tables[k]`` is :func:`mode_table` at the k-th speed. Returns the tracks:
    for each mode of the first table (and any that appear later), its index
    in every table (None where it is absent).
    """
    tracks = [[j] for j in range(len(tables[0]))]
    for k in range(1, len(tables)):
        prev, cur = tables[k - 1], tables[k]
        live = [t for t in tracks if t[-1] is not None]
        cost = np.ones((len(live), len(cur)))
        for a, t in enumerate(live):
            pa = prev[t[-1]]
            for b, e in enumerate(cur):
                mac = _mac(pa["vector"], e["vector"]) if len(pa["vector"]) == len(e["vector"]) else 0.0
                dl = abs(pa["eigenvalue"] - e["eigenvalue"]) / (abs(pa["eigenvalue"]) + 1.0)
                cost[a, b] = (1.0 - mac) + 0.1 * min(dl, 1.0)
        rows, cols = linear_sum_assignment(cost)
        taken = set()
        for a, b in zip(rows, cols):
            live[a].append(int(b))
            taken.add(int(b))
        for t in tracks:
            if len(t) < k + 1:
                t.append(None)
        for b in range(len(cur)):
            if b not in taken:
                tracks.append([None] * k + [b])
    return tracks

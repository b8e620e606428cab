"""The amplitude-dependent boundary: per speed, the largest disturbance the aircraft survives.

Per speed and disturbance family (:data:`FAMILIES`) the amplitude is
bracketed between a survived run and a failed one (survival:
:func:`pyjsb_whirl.study.qualify.survives`) until the two are within
:data:`BRACKET_RATIO` (5 %): doubled from the family's first amplitude
until a run fails (or the family's cap), halved until one survives (or the
family's floor), then bisected geometrically. The limit cycles met on the way
(outcome "limit-cycle" of a survived run) are reported by amplitude and
frequency; one that appears below the small-signal boundary is
*subcritical* (it needs a finite disturbance: the linear model says stable
there), above it *supercritical*.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.errors import UserError
from ..jsb.config import Config
from ..linear import structures
from .qualify import TEST_ALTITUDE_M, run_case

BRACKET_RATIO = 1.05


@dataclass(frozen=True)
class Family:
    """A disturbance whose size is one option: ``option`` (``unit``) over the fixed ``settings``."""

    option: str
    unit: str
    settings: tuple
    first: float
    floor: float
    cap: float
    scale: float = 1.0        # reported amplitude = option value x scale (turbulence: W20 in kt)

    def run_settings(self, amplitude: float) -> dict:
        return {**dict(self.settings), self.option: amplitude / self.scale}


#: the families of ``pyjsb-whirl envelope --disturbance``
FAMILIES = {
    "gust": Family("gust_mps", "m/s", (("gust_direction", "vertical"), ("gust_length_m", 10.0),
                                      ("gust_shape", "1-cosine"), ("gust_start_s", 1.0), ("pilot", "hold"),
                                      ("altitude_m", TEST_ALTITUDE_M)),
                   1.0, 0.02, 15.0),
    "turbulence": Family("turbulence_scale", "kt (W20)", (("turbulence", "moderate"), ("turbulence_seed", 1),
                                                         ("turbulence_start_s", 1.0), ("turbulence_s", 20.0),
                                                         ("pilot", "hold"), ("altitude_m", TEST_ALTITUDE_M)),
                         30.0, 0.3, 150.0, scale=30.0),
    "offset": Family("offset_deg", "deg", (("excitation", "antisymmetric"),), 0.5, 0.005, 10.0),
    "doublet": Family("doublet_deg", "deg", (("excitation", "elevator"),), 0.5, 0.01, 20.0),
}


#: the settings of each family that ``--set`` may change (the amplitude and the rest are the command's own)
OVERRIDABLE = {"gust": ("gust_direction", "gust_length_m", "gust_shape"),
               "turbulence": ("turbulence_seed", "turbulence_s"), "offset": (), "doublet": ()}


def family(name: str, overrides: dict | None = None) -> Family:
    """The family ``name``, its fixed settings overridden by ``overrides`` (e.g. a lateral gust)."""
    if name not in FAMILIES:
        raise UserError(f"unknown disturbance '{name}'; valid disturbances: {', '.join(FAMILIES)}")
    f = FAMILIES[name]
    if overrides:
        f = Family(f.option, f.unit, tuple({**dict(f.settings), **overrides}.items()), f.first, f.floor, f.cap,
                   f.scale)
    return f


def speed_envelope(cfg: Config, speed: float, fam: Family, ratio: float = BRACKET_RATIO) -> dict:
    """The largest amplitude of ``fam`` survived at ``speed``, bracketed to ``ratio``."""
    runs = []

    def attempt(a: float) -> bool:
        r = run_case(cfg, speed, fam.run_settings(a))
        runs.append({"amplitude": a, **r})
        return r["survived"]

    a = fam.first
    passed = failed = None
    if attempt(a):
        passed = a
        while failed is None and passed < fam.cap:
            a = min(2 * a, fam.cap)
            if attempt(a):
                passed = a
            else:
                failed = a
    else:
        failed = a
        while passed is None and failed > fam.floor:
            a = max(a / 2, fam.floor)
            if attempt(a):
                passed = a
            else:
                failed = a
    if passed is not None and failed is not None:
        while failed / passed > ratio:
            mid = math.sqrt(passed * failed)
            if attempt(mid):
                passed = mid
            else:
                failed = mid
    lcos = [{"amplitude": r["amplitude"], "lco_amplitude_deg": max(r["outcome"]["amplitude_deg"].values()),
             "frequency_rad_s": r["outcome"]["frequency_rad_s"]}
            for r in runs if r["survived"] and r["outcome"]["outcome"] == "limit-cycle"]
    fail = next((r for r in runs if r["amplitude"] == failed), None)
    return {"speed_mps": speed, "largest_survived": passed, "smallest_failed": failed,
            "failed_why": fail["why"] if fail else "", "capped": passed is not None and failed is None,
            "limit_cycles": lcos, "runs": len(runs),
            "_runs": [{k: v for k, v in r.items()} for r in runs]}


def envelope(cfg: Config, speeds, disturbance: str = "gust", overrides: dict | None = None,
             workers: int = 1, small_signal_mps: float | None = None, dask_address: str | None = None) -> dict:
    """:func:`speed_envelope` at every speed (one speed a task, in ``workers`` processes or on Dask)."""
    from ..core.processes import ordered_map, task_pool
    fam = family(disturbance, overrides)
    with task_pool(workers, dask_address) as pool:
        rows = ordered_map(pool, speed_envelope, [(cfg, float(v), fam) for v in speeds])
    for row in rows:
        for lco in row["limit_cycles"]:
            lco["kind"] = ("subcritical" if small_signal_mps is not None and row["speed_mps"] < small_signal_mps
                           else "supercritical" if small_signal_mps is not None else None)
    return {"disturbance": disturbance, "option": fam.option, "unit": fam.unit,
            "settings": dict(fam.settings), "bracket_ratio": BRACKET_RATIO,
            "small_signal_boundary_mps": small_signal_mps, "control": cfg.options.control, "speeds": rows}


def controllers() -> dict:
    """The controllers ``envelope --controllers`` compares: label -> (control, extra settings); the open
    loop, then every structure of the registry (:data:`pyjsb_whirl.linear.structures.REGISTRY`)."""
    return {"off": ("off", []), **{name: ("on", [f"structure={name}"]) for name in structures.REGISTRY}}


def envelope_for(cfg: Config, speeds, disturbance: str, workers: int = 1, dask_address: str | None = None) -> dict:
    """:func:`envelope` of ``cfg`` as the command and the API give it: the family's settings the user
    changed (``cfg.given``, :func:`family_overrides`), the small-signal boundary the linear model
    predicts drawn beside it, the per-run records left out."""
    from ..linear.analysis import predictions_for
    overrides = family_overrides(cfg, disturbance)
    pred = predictions_for(cfg) or {}
    small = min([v for v in pred.values() if v is not None], default=None)
    doc = envelope(cfg, speeds, disturbance, overrides, workers=workers, small_signal_mps=small,
                   dask_address=dask_address)
    for row in doc["speeds"]:
        row.pop("_runs")
    return doc


def family_overrides(cfg: Config, disturbance: str) -> dict:
    """The settings of ``disturbance``'s family the user changed (``cfg.given``), refused where the envelope
    sets them itself (:data:`OVERRIDABLE`)."""
    fam = family(disturbance)
    overrides = {}
    for name in cfg.given:
        if name in OVERRIDABLE[disturbance]:
            overrides[name] = getattr(cfg.options, name)
        elif name == fam.option or name in dict(fam.settings) or name in ("excitation", "pilot"):
            raise UserError(f"--set {name} is not used by envelope --disturbance {disturbance}: the command "
                            f"sets it (the amplitude scanned is {fam.option})")
    return overrides


def limit_cycles(cfg: Config, speeds, backlash_deg=(0.1, 0.5), rate_limit_deg_s=(460.0, 200.0),
                 workers: int = 1, observe_s: float = 16.0, dask_address: str | None = None) -> dict:
    """The limit cycles that actuator backlash and rate limits cause: per (backlash, rate limit) and speed,
    the outcome of the small-signal excitation (the run's ``excitation``, default the 0.25 deg doublet and
    the 0.02 deg offset), flown by the test pilot and watched ``observe_s`` (extended while the record cannot
    tell); a limit cycle's amplitude (deg of nacelle angle) and frequency."""
    from dataclasses import replace as dc_replace
    from ..core.processes import ordered_map, task_pool
    from .qualify import TEST_ALTITUDE_M, run_case
    grid = [(b, r) for b in backlash_deg for r in rate_limit_deg_s]
    tasks = []
    for b, r in grid:
        gains = {**cfg.gains, "aileron.backlash-deg": float(b), "rudder.backlash-deg": float(b),
                 "rate-limit-deg_s": float(r)}
        c = dc_replace(cfg, gains=gains)
        tasks += [(c, float(v), {"pilot": "hold", "excitation": cfg.options.excitation,
                                 "altitude_m": TEST_ALTITUDE_M}, observe_s) for v in speeds]
    with task_pool(workers, dask_address) as pool:
        results = ordered_map(pool, run_case, tasks)
    curves = []
    for i, (b, r) in enumerate(grid):
        rows = results[i * len(speeds):(i + 1) * len(speeds)]
        curves.append({"backlash_deg": b, "rate_limit_deg_s": r, "speeds": [
            {"speed_mps": row["speed_mps"], "outcome": row["outcome"]["outcome"], "decided": row["outcome"]["decided"],
             "amplitude_deg": max(row["outcome"]["amplitude_deg"].values(), default=math.nan),
             "frequency_rad_s": row["outcome"]["frequency_rad_s"],
             "growth_rate_1_s": row["outcome"]["growth_rate_1_s"], "survived": row["survived"], "why": row["why"],
             "rate_limited_fraction": row["rate_limited_fraction"], "observed_s": row["observed_s"]}
            for row in rows]})
    return {"control": cfg.options.control, "excitation": cfg.options.excitation, "curves": curves}

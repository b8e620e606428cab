"""Robustness and controllability tables of docs/control.md (issue 15): ``pyjsb-whirl robustness``.

* sensor lag 0, 2.5, 5, 10, 20 ms and +-20 % mount stiffness / damping: the linear
  model (:func:`pyjsb_whirl.study.design.critical_speed` of the per-side law, and
  :func:`pyjsb_whirl.linear.analysis.analyse`-equivalent matrices for the paper's PID);
* rate limit 460, 200, 100, 50 deg/s and backlash 0, 0.1, 0.25, 0.5 deg: not linear,
  JSBSim (:func:`pyjsb_whirl.study.experiment.coupled_boundary`, every mode excited);
* modal controllability per mode, surface, formulation and rotation
  (:func:`pyjsb_whirl.linear.bounds.modal_controllability`, at 38 m/s);
* the LQR bound against control weight (:func:`pyjsb_whirl.linear.bounds.lqr_bound`);
* the LQR bound under the real-air rule, in the qualification's turbulence
  (:func:`pyjsb_whirl.linear.bounds.real_air_bound`, the rule of :class:`pyjsb_whirl.study.design.RealAir`).

Each table is printed as markdown with the command that made it (:mod:`pyjsb_whirl.cli.robustness`).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.errors import UserError
from ..jsb import fcs
from ..linear import analysis, assembly, bounds, controllers, modes
from ..linear.structures import paper, per_side
from . import design
from .config import build_config
from .experiment import coupled_boundary


def _build(*args, **kwargs):
    """A configuration for this study, which runs the paper's PID and the per-side law both."""
    return build_config(*args, controller="any", **kwargs)


LAGS_S = (0.0, 0.0025, 0.005, 0.01, 0.02)
RATE_LIMITS = (460.0, 200.0, 100.0, 50.0)
BACKLASH_DEG = (0.0, 0.1, 0.25, 0.5)
SERVO_HZ = (0.0, 50.0, 20.0, 10.0)          # 0: ideal servo
MOUNT = (("k_theta", "k_psi"), ("c_theta", "c_psi"))


def linear_rows(gains: dict, sets=(), speeds=None) -> list[dict]:
    """Critical speeds (linear) of the open loop, the paper's PID (declared defaults) and the per-side
    gains, against sensor lag and the mount's stiffness and damping."""
    speeds = np.arange(34.0, 64.01, 1.0) if speeds is None else speeds
    surfaces = per_side.surfaces_of(gains)
    rows = []
    variants = [("nominal", [])]
    for names in MOUNT:
        for f in (0.8, 1.2):
            base = _build(None, list(sets)).nacelle
            variants.append((f"{'+'.join(names)} x{f:g}", [f"{n}={getattr(base, n) * f}" for n in names]))
    pid = {**fcs.declared_defaults(), **gains}
    for label, extra in variants:
        cfg = _build(None, list(sets) + extra)
        plant = design.plant_grid(cfg, speeds, surfaces)
        K = per_side.gain_matrix(gains, surfaces)
        ro = gains.get("per-side.rolloff-s", 0.0)
        lags = LAGS_S if label == "nominal" else (0.0,)
        for lag in lags:
            open_ = design.critical_speed(plant, per_side.lag_matrices(np.zeros_like(K), 0.0, 0.0), fine=True)
            ps = design.critical_speed(plant, per_side.lag_matrices(K, lag, ro), fine=True)
            pp = design.critical_speed(plant, paper.paper_matrices(paper.shipped(pid), lag), fine=True) \
                if len(surfaces) == 2 else float("nan")
            rows.append({"case": label, "lag_ms": lag * 1e3, "open_mps": open_, "paper_mps": pp, "per_side_mps": ps})
    return rows


JSBSIM_CASES = {"rate": ("rate limit deg/s", RATE_LIMITS, "actuator.rate_limit_deg_s"),
                "backlash": ("backlash deg", BACKLASH_DEG, "actuator.backlash_deg"),
                "servo": ("servo bandwidth Hz", SERVO_HZ, "actuator.bandwidth_hz")}


def jsbsim_rows(gains: dict, sets=(), tol=0.2, which=tuple(JSBSIM_CASES)) -> list[dict]:
    """Per-side closed loop (structure 1) in JSBSim against rate limit, backlash and servo bandwidth:
    coupled_boundary."""
    rows = []
    gains = {**gains, "structure": per_side.STRUCTURE.code}
    for name, values, key in (JSBSIM_CASES[w] for w in which):
        for v in values:
            cfg = _build(None, list(sets) + [f"{k}={x}" for k, x in gains.items()] + [f"{key}={v}"],
                               control="on")
            b = coupled_boundary(cfg, tol=tol)
            rows.append({"parameter": name, "value": v, "critical_speed_mps": b.critical_speed_mps,
                         "critical_mode": b.critical_mode,
                         "modes": {m["symmetry"]: m["critical_speed_mps"] for m in b.modes},
                         "peak_actuator_rate_deg_s": b.at_critical.peak_actuator_rate_deg_s})
    return rows


def controllability_rows(speed=38.0) -> list[dict]:
    rows = []
    for form in ("consistent", "paper"):
        for rot in ("co", "counter"):
            cfg = _build(None, [f"formulation={form}", f"rotation={rot}"])
            m = assembly.linearize(cfg, speed)
            for r in bounds.modal_controllability(m):
                rows.append({"formulation": form, "rotation": rot, **r})
    return rows


def activity_per_mode(cfg, speed=38.0) -> list[float]:
    """deg of surface per deg of nacelle of ``cfg``'s controller in each open-loop backward whirl
    mode at ``speed`` (the controller's frequency response at the mode's eigenvalue on its shape)."""
    m = assembly.linearize(_build(None, [], **{"flow": cfg.options.flow, "base_motion": cfg.options.base_motion,
                                                   "rotation": cfg.options.rotation}), speed)
    C = controllers.controller(m.sites, {**fcs.declared_defaults(cfg.root), **cfg.gains}, cfg.options.dt, m.speed_mps)
    tab = modes.mode_table(m, m.plant)
    st = m.plant.states
    nac = [st.index(f"{s}_{q}") for s in m.sites for q in ("theta_rad", "psi_rad")]
    out = []
    for sym in ("symmetric", "antisymmetric"):
        e = next(e for e in tab if e["name"] == f"whirl backward {sym}")
        v = e["vector"] / np.max(np.abs(e["vector"][nac]))
        y = np.array([v[st.index(n)] for n in C.inputs])
        H = C.C @ np.linalg.solve(e["eigenvalue"] * np.eye(C.A.shape[0]) - C.A, C.B) + C.D if C.A.size else C.D
        out.append(float(np.max(np.abs(H @ y))))
    return out


def mode_rows(speeds=None) -> list[dict]:
    """Each whirl mode's linear critical speed: open loop, the paper's PID (declared defaults), the
    per-side design (declared defaults, structure 1), in both formulations."""
    speeds = np.arange(36.0, 56.01, 1.0) if speeds is None else speeds
    rows = []
    for form in ("consistent", "paper"):
        for label, sets, ctl in (("open loop", [], "off"), ("paper PID", ["structure=paper"], "on"),
                                 ("per-side design", ["structure=per-side"], "on")):
            cfg = _build(None, [f"formulation={form}"] + sets, control=ctl)
            doc = analysis.analyse(cfg, speeds)
            rows.append({"formulation": form, "controller": label, **analysis.whirl_predictions(doc),
                         "aircraft": doc.critical_speed_mps,
                         "activity": activity_per_mode(cfg) if ctl == "on" else None})
    return rows


def inputs(gains_file: str | None, sets=()) -> tuple[dict, list[str]]:
    """The gains of a study (``gains_file``: gains.json of ``pyjsb-whirl design``, else the system's declared
    per-side gains ``k.*``, ``per-side.*``) with the gains of ``sets`` over them, and the rest of ``sets``
    (but the surfaces, the sensor and the actuators), for the tables' configurations."""
    sets = list(sets)
    if gains_file:
        try:
            gains = json.loads(Path(gains_file).read_text())
        except OSError as exc:
            raise UserError(f"cannot read --gains {gains_file}: {exc.strerror}") from None
        except ValueError as exc:
            raise UserError(f"--gains {gains_file} is not JSON: {exc}") from None
        if not isinstance(gains, dict):
            raise UserError(f"--gains {gains_file} is not a JSON object of gains")
    else:
        gains = {k: v for k, v in fcs.declared_defaults().items() if k.startswith(("k.", "per-side."))}
    given = _build(None, sets).gains
    gains.update(given)
    if per_side.scheduled(gains):
        raise UserError("the robustness tables take the per-side gains at authority 1 (the design's); a schedule "
                        "(per-side.schedule.*) is analysed by linear --control on and qualified by flutter --qualify")
    rest = [s for s in sets if s.split("=")[0] not in given and
            not s.startswith(("surfaces", "sensor.", "actuator."))]
    return gains, rest


def check_rows(gains: dict, sets, speed: float) -> list[dict]:
    """The per-side gains in JSBSim at 0.99 and 1.01 of ``speed``, dt, dt/2, dt/4
    (:func:`pyjsb_whirl.study.design.verify`); ``sets`` all the settings given."""
    return design.verify(_build(None, list(sets)), {**gains, "structure": per_side.STRUCTURE.code}, speed, workers=1)


def lqr_rows(gains: dict, sets=()) -> list[dict]:
    """The LQR bound against control weight on the surfaces of ``gains`` (:func:`pyjsb_whirl.linear.bounds.lqr_bound`)."""
    surf = tuple(f"{s}_rad" for s in per_side.surfaces_of(gains))
    return bounds.lqr_bound(_build(None, list(sets)), surf)


#: the rule's rate factors the bound is given for: the design's 2.0 and either side of it (the factor was
#: measured on one loop, docs/control.md "Designing for real air")
BOUND_RATE_FACTORS = (1.5, 2.0, 2.5)
BOUND_SPEEDS = tuple(float(v) for v in range(36, 47))


def real_air_bound_rows(gains: dict, sets=(), speeds=BOUND_SPEEDS, rate_factors=BOUND_RATE_FACTORS):
    """The LQR bound under the real-air rule on the surfaces of ``gains`` (:func:`pyjsb_whirl.linear.bounds.real_air_bound`):
    (rows, {rate factor: bound speed m/s or None}), the rule's angle allowance and turbulence the design's."""
    cfg = _build(None, list(sets))
    surf = tuple(f"{s}_rad" for s in per_side.surfaces_of(gains))
    rule = design.real_air_rule({**fcs.declared_defaults(cfg.root), **cfg.gains}.get("rate-limit-deg_s",
                                                                                   design.RATE_LIMIT_DEG_S))
    allow = [(rule.angle_deg / rule.angle_factor, rule.rate_limit_deg_s / f) for f in rate_factors]
    rows = bounds.real_air_bound(cfg, speeds, rule.turbulence, allow, surf)
    speed = {}
    for f, (a, r) in zip(rate_factors, allow):
        speed[f] = bounds.bound_speed([row for row in rows if row["rate_allowance_deg_s"] == r])
    return rows, speed

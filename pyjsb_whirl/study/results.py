"""Typed results of the study layer: a coupled aircraft's boundary, a controller design.

Each is a dataclass whose :meth:`to_dict` is the JSON document the CLI prints
(``pyjsb-whirl flutter --model coupled --json``, ``pyjsb-whirl design --json``)
and writes (``design.json``), key for key in the same order. Lists of per-mode
entries and per-run rows stay dicts: their keys are the document's, and vary
with what was run (a mode that was not found has a ``note``, one whose
discretisation error was estimated has ``dt_levels``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

#: the ``format`` tag of a design's document (``design.json``), by which an earlier one is recognised
DESIGN_FORMAT = "pyjsb_whirl design"


def qualification_document(q: dict) -> dict:
    """A qualification (:func:`pyjsb_whirl.study.qualify.qualified_speed`) as a result keeps it: without
    ``_verdicts``, every run's record, which is the search's working, not its result."""
    return {k: v for k, v in q.items() if k != "_verdicts"}


@dataclass(frozen=True)
class CriticalRun:
    """The run at the critical speed (:func:`pyjsb_whirl.study.experiment.coupled_boundary`'s ``report_run``).

    Attributes
    ----------
    peak_actuator_rate_deg_s, peak_command_rate_deg_s : dict
        Per surface ("aileron", "rudder"), the peak actuator and commanded rates after the doublet, deg/s.
    rate_saturated_s : dict
        Per surface, the time spent on the rate limit, s.
    peak_deflection_deg : dict
        Per surface, the peak deflection from trim, deg.
    settling_time_s : float
        The time the whirl took to settle after the doublet, s (NaN: it did not).
    """

    peak_actuator_rate_deg_s: dict
    peak_command_rate_deg_s: dict
    rate_saturated_s: dict
    peak_deflection_deg: dict
    settling_time_s: float

    def to_dict(self) -> dict:
        return {"peak_actuator_rate_deg_s": self.peak_actuator_rate_deg_s,
                "peak_command_rate_deg_s": self.peak_command_rate_deg_s, "rate_saturated_s": self.rate_saturated_s,
                "peak_deflection_deg": self.peak_deflection_deg, "settling_time_s": self.settling_time_s}


@dataclass(frozen=True)
class CoupledBoundary:
    """The coupled aircraft's critical whirl-flutter speed, every whirl mode's, found by JSBSim runs.

    Attributes
    ----------
    control : {"off", "on"}
    critical_speed_mps : float
        The aircraft's: the lowest of the modes' critical speeds.
    critical_mode : str
        The symmetry of the mode that sets it ("symmetric", "antisymmetric").
    frequency_rad_s : float
        That mode's whirl frequency at the crossing.
    bracket_mps : list of float
        The final bracket of that mode's search, [stable, unstable].
    modes : list of dict
        Per whirl mode: ``name``, ``symmetry``, ``predicted_speed_mps`` (where the search started),
        ``critical_speed_mps`` and ``frequency_rad_s`` (None, with a ``note``, where the mode stays
        stable or unexcited), ``bracket_mps``, ``history`` (speed, zeta, frequency of every run),
        ``simulations``; with the discretisation estimate, its ``dt_*`` entries
        (:func:`pyjsb_whirl.study.convergence.mode_estimate`).
    simulations : int
        JSBSim runs spent, the estimate's and the report run's included.
    isolated_critical_speed_mps : float
        The isolated nacelle's critical speed (aircraft held fixed).
    history : list of dict
        The critical mode's search (``modes``' ``history`` of that mode).
    warnings : list of str
        Runs below the boundary found that were unstable in some mode (a search that missed a crossing).
    dt_estimated : bool
        Whether the discretisation error was estimated (``dt_levels`` > 0); only then are
        ``dt_error_estimate_pct`` and ``critical_speed_extrapolated_mps`` (the critical mode's, None
        where it could not be estimated) in the document.
    dt_error_estimate_pct, critical_speed_extrapolated_mps : float or None
    at_critical : CriticalRun or None
        The run at the critical speed; None: not run (its keys are then absent from the document).
    gain_set : str or None
        The shipped per-side gain set in force (:mod:`pyjsb_whirl.jsb.gain_sets`), where the CLI reports it.
    qualification : dict or None
        The qualified critical speed's search (:func:`pyjsb_whirl.study.qualify.qualified_speed`, its
        record of every verdict left out), where one was run (:meth:`qualified`).
    identification : str
        How the runs' damping was identified (:data:`pyjsb_whirl.study.experiment.IDENTIFICATIONS`); with
        "modal-filter" the document also has it and ``records_s``.
    records_s : list of float or None
        With the modal filter: the record lengths (s) the runs took to decide their mode's stability.
    """

    control: str
    critical_speed_mps: float
    critical_mode: str
    frequency_rad_s: float
    bracket_mps: list
    modes: list
    simulations: int
    isolated_critical_speed_mps: float
    history: list
    warnings: list = field(default_factory=list)
    dt_estimated: bool = False
    dt_error_estimate_pct: float | None = None
    critical_speed_extrapolated_mps: float | None = None
    at_critical: CriticalRun | None = None
    gain_set: str | None = None
    qualification: dict | None = None
    identification: str = "coordinates"
    records_s: list | None = None

    @property
    def qualified_critical_speed_mps(self) -> float | None:
        """The qualified critical speed (None: not qualified, or no speed survived)."""
        return self.qualification["qualified_critical_speed_mps"] if self.qualification else None

    @property
    def qualified_by(self) -> str | None:
        """The disturbance case that set the qualified critical speed."""
        return self.qualification["set_by"] if self.qualification else None

    def qualified(self, q: dict) -> "CoupledBoundary":
        """This boundary with the qualification ``q`` of :func:`pyjsb_whirl.study.qualify.qualified_speed`
        (its ``_verdicts``, every run's record, left out: they are the search's working, not its result)."""
        return replace(self, qualification=qualification_document(q))

    def to_dict(self) -> dict:
        """The JSON-ready document of ``pyjsb-whirl flutter --model coupled --json``."""
        doc = {"model": "coupled", "control": self.control, "critical_speed_mps": self.critical_speed_mps,
               "critical_mode": self.critical_mode, "frequency_rad_s": self.frequency_rad_s,
               "bracket_mps": self.bracket_mps, "modes": self.modes, "simulations": self.simulations,
               "isolated_critical_speed_mps": self.isolated_critical_speed_mps, "history": self.history,
               "warnings": self.warnings}
        if self.identification != "coordinates":
            doc.update(identification=self.identification, records_s=self.records_s)
        if self.dt_estimated:
            doc.update(dt_error_estimate_pct=self.dt_error_estimate_pct,
                       critical_speed_extrapolated_mps=self.critical_speed_extrapolated_mps)
        if self.at_critical is not None:
            doc.update(self.at_critical.to_dict())
        if self.gain_set is not None:
            doc["gain_set"] = self.gain_set
        if self.qualification is not None:
            doc.update(qualified_critical_speed_mps=self.qualified_critical_speed_mps, qualified_by=self.qualified_by,
                       qualification=self.qualification)
        return doc


@dataclass(frozen=True)
class JSBSimCheck:
    """A design's check in JSBSim (:func:`pyjsb_whirl.study.design.verify`): runs around the linear boundary.

    Attributes
    ----------
    runs : list of dict
        Per run: ``speed_mps``, ``dt_s``, ``diverged``, ``zeta`` and ``peak_actuator_rate_deg_s``,
        ``peak_command_rate_deg_s`` per surface.
    brackets_boundary : bool
        Every run below the linear critical speed decays in every mode, every run above it does not.
    peak_rate_below_boundary_deg_s, peak_command_rate_below_boundary_deg_s : float
        The largest actuator and commanded rate of the runs below the linear critical speed.
    """

    runs: list
    brackets_boundary: bool
    peak_rate_below_boundary_deg_s: float
    peak_command_rate_below_boundary_deg_s: float

    @classmethod
    def of(cls, runs: list, v_crit: float) -> "JSBSimCheck":
        """The check of ``runs`` against the linear critical speed ``v_crit`` (m/s)."""
        below = [r for r in runs if r["speed_mps"] < v_crit]
        return cls(runs, all((min(r["zeta"].values()) > 0) == (r["speed_mps"] < v_crit) for r in runs),
                   max(max(r["peak_actuator_rate_deg_s"].values()) for r in below),
                   max(max(r["peak_command_rate_deg_s"].values()) for r in below))

    def to_dict(self) -> dict:
        return {"jsbsim": self.runs, "jsbsim_brackets_boundary": self.brackets_boundary,
                "jsbsim_peak_rate_below_boundary_deg_s": self.peak_rate_below_boundary_deg_s,
                "jsbsim_peak_command_rate_below_boundary_deg_s": self.peak_command_rate_below_boundary_deg_s}


@dataclass(frozen=True)
class Design:
    """A controller designed on the linear model (:func:`pyjsb_whirl.study.design.design`).

    Attributes
    ----------
    structure : {"paper", "per-side"}
    surfaces : list of str
        The surfaces the controller drives.
    settings : dict
        The designed controller settings (``--set`` names), as ``gains.json`` holds them.
    open_loop_critical_speed_mps : float
        The linear model's open-loop critical speed.
    critical_speed_mps : dict
        Per design case ("lag 0", "lag 20 ms", "delay 1 frame"), the closed loop's critical speed.
    increase_percent : dict
        Per case, 100 (closed / open - 1).
    margins_at_open_loop_critical_speed : list of dict
        Per loop (surface), its gain and phase margins there (:func:`pyjsb_whirl.study.design.loop_margins`).
    linear_doublet_rates_at_mps : float
        The grid speed (the last below the critical speed) of the linear doublet's surface rates.
    linear_doublet_peak_rate_deg_s : dict
        Per surface, the peak rate of the linear doublet response there.
    objective : {"small-signal", "real-air"}
    start : {"zeros", "shipped"}
    method : {"gradient", "nelder-mead"}
        The search's method (:data:`pyjsb_whirl.study.design.METHODS`; the real-air objective is searched
        by Nelder-Mead whatever is asked).
    evaluations, budget_evaluations : int
        Evaluations of the linear objective spent, and allowed (0: until a target fails).
    design_seconds : float
        Wall time of the linear design, s.
    seconds : float
        Wall time of the whole call (check and qualification included), s.
    check : JSBSimCheck or None
        The JSBSim check; None: not run (``check`` off, or no finite critical speed).
    real_air_rule : dict or None
        The real-air objective's limits (its turbulence level, rate limit and factors); only with it
        (``objective`` "real-air") are it and the two real-air speeds in the document.
    linear_real_air_speed_mps, linear_real_air_speed_shipped_mps : float or None
        The speed up to which the designed (shipped) gains keep the real-air rule.
    qualification : dict or None
        The designed loop's qualification in JSBSim (:func:`pyjsb_whirl.study.qualify.qualified_speed`).
    candidates : list of dict or None
        With ``--candidates``: every candidate JSBSim qualified (its origin, linear critical speed,
        qualified speed, what set it, its settings; :func:`pyjsb_whirl.study.design.qualify_candidates`),
        the design being the highest qualified.
    out : str or None
        The folder written (``gains.json``, ``design.json``, ``gains.toml``).
    written : str or None
        The system file whose defaults were set to the designed gains.

    :meth:`to_dict` is the document of ``pyjsb-whirl design --json``; ``design.json`` holds it
    without ``out`` and ``written`` (the file is written before either is known).
    """

    structure: str
    surfaces: list
    settings: dict
    open_loop_critical_speed_mps: float
    critical_speed_mps: dict
    increase_percent: dict
    margins_at_open_loop_critical_speed: list
    linear_doublet_rates_at_mps: float
    linear_doublet_peak_rate_deg_s: dict
    objective: str
    start: str
    method: str
    evaluations: int
    budget_evaluations: int
    design_seconds: float
    seconds: float = math.nan
    check: JSBSimCheck | None = None
    real_air_rule: dict | None = None
    linear_real_air_speed_mps: float | None = None
    linear_real_air_speed_shipped_mps: float | None = None
    qualification: dict | None = None
    candidates: list | None = None
    out: str | None = None
    written: str | None = None

    def to_dict(self) -> dict:
        """The JSON-ready document (NaN as it is: ``jsonable`` makes it null)."""
        doc = {"format": DESIGN_FORMAT, "structure": self.structure, "surfaces": self.surfaces,
               "settings": self.settings, "open_loop_critical_speed_mps": self.open_loop_critical_speed_mps,
               "critical_speed_mps": self.critical_speed_mps, "increase_percent": self.increase_percent,
               "margins_at_open_loop_critical_speed": self.margins_at_open_loop_critical_speed,
               "linear_doublet_rates_at_mps": self.linear_doublet_rates_at_mps,
               "linear_doublet_peak_rate_deg_s": self.linear_doublet_peak_rate_deg_s,
               "objective": self.objective, "start": self.start, "method": self.method,
               "evaluations": self.evaluations,
               "budget_evaluations": self.budget_evaluations, "design_seconds": self.design_seconds}
        if self.check is not None:
            doc.update(self.check.to_dict())
        if self.real_air_rule is not None:
            doc.update(real_air_rule=self.real_air_rule, linear_real_air_speed_mps=self.linear_real_air_speed_mps,
                       linear_real_air_speed_shipped_mps=self.linear_real_air_speed_shipped_mps)
        if self.qualification is not None:
            doc.update(qualification=self.qualification,
                       qualified_critical_speed_mps=self.qualification["qualified_critical_speed_mps"])
        if self.candidates is not None:
            doc["candidates"] = self.candidates
        doc["seconds"] = self.seconds
        for key in ("out", "written"):
            if getattr(self, key) is not None:
                doc[key] = getattr(self, key)
        return doc

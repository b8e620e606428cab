"""Typed results of the study layer: a coupled aircraft's boundary.

Each is a dataclass whose :meth:`to_dict` is the JSON document the CLI prints
(``pyjsb-whirl flutter --model coupled --json``), key for key in the same order. Lists of per-mode
entries and per-run rows stay dicts: their keys are the document's, and vary
with what was run (a mode that was not found has a ``note``, one whose
discretisation error was estimated has ``dt_levels``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace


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


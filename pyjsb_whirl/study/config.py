"""One place that turns ``--params FILE`` and ``--set NAME=VALUE`` into typed settings.

Names: the nacelle parameters (:func:`pyjsb_whirl.core.params.field_names`),
the run options (:func:`pyjsb_whirl.core.options.option_names`) and the
controller settings the FCS system declares (:func:`pyjsb_whirl.jsb.fcs.setting_names`:
``aileron.kp`` ... ``rudder.kd``, ``source`` (0 left, 1 right, 2 mean),
``rate-limit-deg_s``, ``sensor.lag-s``, ...). A TOML file holds them in
tables ``[nacelle]``, ``[run]`` and ``[control]``.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..core.errors import UserError
from ..core.options import BOOLEANS, CHOICES, PAPER_FORMULATION, RunOptions, coerce_option, option_names
from ..core.validation import check_excitation_window, check_given, check_model, check_options, typed_option
from ..core.params import field_names, load_toml, nacelle_params, parse_set_options
from ..jsb import fcs, gain_sets
from ..jsb.config import Config
from ..jsb.fdm import find_script, script_dt_and_end
from ..jsb.paths import ROOT
from ..linear import structures
from . import aliases, settings


#: presets of several options: ``formulation=paper`` is the paper's eqs 5-10 literally
#: (aircraft-level flow angles, theta* = theta + alpha in every term); "consistent" the defaults
FORMULATIONS = {"paper": PAPER_FORMULATION, "consistent": {"flow": "local", "base_motion": "kinematic"}}


def valid_names(root: Path = ROOT) -> list[str]:
    return field_names() + option_names() + ["formulation"] + list(aliases.NAMES) + fcs.setting_names(root)


def build_config(params_file: str | None = None, sets: list[str] | None = None,
                 root: str | Path | None = None, *, controller: str = "in force", script: str | Path | None = None,
                 **option_overrides) -> Config:
    """Merge defaults, the TOML file, then ``--set`` items (later wins).

    ``root`` is the JSBSim root directory (default: the one the package ships, :data:`pyjsb_whirl.jsb.paths.ROOT`).
    ``controller``: the structure whose settings the command reads (a name of
    :data:`pyjsb_whirl.linear.structures.REGISTRY`; "in force": the ``structure`` setting or the
    system's default; "any": a command that runs several), for :func:`pyjsb_whirl.study.settings.for_structure`.
    ``script``: the JSBSim script the configuration runs (in the working
    folder, else in ``root``: :func:`pyjsb_whirl.jsb.fdm.find_script`); the
    FCS then runs at its ``<run dt>``, not the ``dt`` option, and the delay in
    frames and the servo's highest bandwidth follow that step.
    """
    for what, value in (("parameter file", params_file), ("JSBSim root", root), ("script", script)):
        if value is not None and not str(value).strip():
            raise UserError(f"the {what} is an empty path; give a file or folder name (or leave it out)")
    root = Path(root).resolve() if root else ROOT
    if not (root / "aircraft").is_dir():
        raise UserError(f"not a JSBSim root directory (no aircraft/ folder): {root}")
    control_names = fcs.setting_names(root)
    nac: dict = {}
    run: dict = {}
    ctl: dict = {}                  # controller settings by their FCS names
    named: dict = {}                # controller settings by alias (aliases.NAMES), expanded below
    given: dict = {}
    if params_file:
        doc = load_toml(params_file)
        unknown = set(doc) - {"nacelle", "run", "control"}
        if unknown:
            raise UserError(f"{params_file}: unknown table '{sorted(unknown)[0]}'; valid tables: nacelle, run, control")
        for table, value in doc.items():
            if not isinstance(value, dict):
                raise UserError(f"{params_file}: '{table}' must be a table ([{table}] with NAME = VALUE lines), "
                                f"got {type(value).__name__} {value!r}")
        nac.update(doc.get("nacelle", {}))
        run.update(doc.get("run", {}))
        ctl.update(doc.get("control", {}))
        _flatten_control(ctl)
        for table, names in (("nacelle", nac), ("run", run), ("control", ctl)):
            given.update({n: f"[{table}] {n} in {params_file}" for n in names})
        for name in [n for n in ctl if n in aliases.NAMES]:
            named[name] = ctl.pop(name)
    for name, value in parse_set_options(sets).items():
        given[name] = f"--set {name}"
        if name in aliases.NAMES:
            named[name] = value
        elif name in field_names():
            nac[name] = value
        elif name in option_names() or name == "formulation":
            run[name] = value
        elif name in control_names:
            ctl[name] = value
        else:
            raise UserError(f"unknown parameter '{name}'; valid names: {', '.join(valid_names(root))}")
    if script is not None:
        settings.for_script_run(given)      # the script owns its step, end and events: before checking them
    aliases.check_pairs(named, ctl, given)
    for name, value in named.items():
        ctl.update(aliases.expand(name, value))
    for name in nac:
        if name not in field_names():
            raise UserError(f"unknown parameter '{name}' in [nacelle]; valid names: {', '.join(field_names())}")
    if "formulation" in run:
        form = str(run.pop("formulation"))
        if form not in FORMULATIONS:
            raise UserError(f"formulation must be one of {', '.join(FORMULATIONS)}, got {form!r}")
        for k, v in FORMULATIONS[form].items():
            run.setdefault(k, v)
    for name in run:
        if name not in option_names():
            raise UserError(f"unknown option '{name}' in [run]; valid names: {', '.join(option_names())}")
        if not isinstance(run[name], str):                 # a TOML value: its type must be the option's
            run[name] = typed_option(name, run[name], BOOLEANS, CHOICES)
    for name, value in option_overrides.items():       # the command's own flags (--control)
        if value is None:
            continue
        if name in run and str(run[name]) != str(value):
            raise UserError(f"--{name} {value} contradicts {given.get(name, name)} ({run[name]})")
        run[name] = value
    options = RunOptions(**{k: coerce_option(k, v) if isinstance(v, str) else v for k, v in run.items()})
    check_options(options)
    check_excitation_window(options)
    check_given(options, given)
    fcs_dt = script_dt_and_end(find_script(script, root))[0] if script else options.dt
    gains = aliases.resolve({name: _control_number(name, value, control_names) for name, value in ctl.items()},
                            fcs_dt)
    for name, v in gains.items():
        fcs.check_setting(name, v)
    nacelle = nacelle_params(nac)
    check_model(nacelle)                # each value valid alone; now the coefficients they give are finite
    cfg = Config(nacelle, options, gains, root, given)
    declared = fcs.declared_defaults(root)
    in_force = structures.in_force({**declared, **gains})
    if controller == "in force":
        settings.for_structure(cfg, in_force.name, default="structure" not in gains)
    elif controller != "any":
        settings.for_structure(cfg, controller)
    if in_force.gain_sets:
        _apply_gain_set(cfg, gains.get("use-elevator", declared.get("use-elevator", 0.0)),
                        closed=options.control == "on")
    return cfg


def _apply_gain_set(cfg: Config, use_elevator: float, closed: bool) -> None:
    """The per-side gains of the run's configuration (:mod:`pyjsb_whirl.jsb.gain_sets`) under the user's.

    The co-rotating aileron + rudder set is the system file's defaults (nothing to add); another
    configuration's set fills every ``k.*`` the user did not give. A configuration without a designed
    set is refused when its loop is to be closed (``closed``) on gains the user did not give; a command
    that closes it later (``sweep``, ``reproduce``) calls :func:`check_closable`."""
    chosen = gain_sets.for_configuration(cfg.options.rotation, use_elevator)
    own = any(n.startswith("k.") for n in cfg.gains)
    if chosen is None:
        if closed and not own:
            gain_sets.refuse_blocked(cfg.options.rotation, use_elevator)
        cfg.gain_set = "user" if own else "none"
        return
    if gain_sets.configuration(cfg.options.rotation, use_elevator) != gain_sets.DEFAULT:
        cfg.gains = {**chosen.gains, **cfg.gains}
    cfg.gain_set = chosen.name + (" with gains of the user's" if own else "")


def check_closable(cfg: Config) -> None:
    """Refuse to close the loop of a configuration that has no designed per-side gains (``gain_set`` "none")."""
    if cfg.gain_set == "none":
        gain_sets.refuse_blocked(cfg.options.rotation,
                                 {**fcs.declared_defaults(cfg.root), **cfg.gains}.get("use-elevator", 0.0))


def _control_number(name: str, value, control_names) -> float:
    """A controller setting's value as a finite float (``sensor.delay_s`` is resolved to frames after)."""
    if name not in control_names and name != "sensor.delay_s":
        raise UserError(f"unknown control setting '{name}'; valid names: {', '.join(control_names)}")
    try:
        if isinstance(value, bool):          # TOML true/false: not a number
            raise TypeError
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise UserError(f"control setting '{name}' must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise UserError(f"control setting '{name}' must be finite, got {value!r}")
    return v


def _flatten_control(ctl: dict) -> None:
    """``[control.aileron] kp = 1`` -> ``aileron.kp``."""
    for key in [k for k, v in ctl.items() if isinstance(v, dict)]:
        for k, v in ctl.pop(key).items():
            ctl[f"{key}.{k}"] = v

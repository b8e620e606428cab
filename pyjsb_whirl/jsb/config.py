"""A run's configuration: the nacelle parameters, the run options, the controller settings, the JSBSim root.

Only the record: :func:`pyjsb_whirl.study.config.build_config` makes one
from ``--params FILE`` and ``--set NAME=VALUE`` and checks it; here so that
the layers below the study (:mod:`pyjsb_whirl.linear`) take it without
depending on that policy.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..core.options import RunOptions
from ..core.params import NacelleParams
from .paths import ROOT


@dataclass
class Config:
    nacelle: NacelleParams = field(default_factory=NacelleParams)
    options: RunOptions = field(default_factory=RunOptions)
    gains: dict = field(default_factory=dict)   # controller setting (fcs.setting_name) -> value
    root: Path = ROOT                            # JSBSim root directory (aircraft/, engine/, systems/)
    given: dict = field(default_factory=dict)    # name -> where the user gave it ("--set", "[run] in FILE")
    gain_set: str = ""                           # the per-side gain set in force (jsb.gain_sets; "": not per-side)

    def open_loop(self) -> "Config":
        """The same aircraft and run with the loop open (``control=off``, no controller settings): the
        plant a design or a bound starts from."""
        return Config(self.nacelle, self.options.replace(control="off"), {}, self.root)

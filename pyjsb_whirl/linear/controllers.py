"""The controllers of the linear model: the laws the FCS system runs, as blocks joined by signal names.

:func:`controller` builds the block of the structure the settings select
(:func:`pyjsb_whirl.linear.structures.in_force`; each structure's module holds its law:
:mod:`pyjsb_whirl.linear.structures`); :func:`closed_loop` closes it on the
plant of :func:`pyjsb_whirl.linear.assembly.linearize`.
"""
from __future__ import annotations

from dataclasses import replace

from ..core.descriptor import Descriptor, feedback
from . import structures
from .assembly import LinearModel


def controller(sites, settings: dict, dt: float, speed_mps: float | None = None) -> Descriptor:
    """The controller the FCS system runs with ``settings`` at true airspeed ``speed_mps`` (a schedule of
    the gains is read there): the block of the structure in force."""
    return structures.in_force(settings).controller(sites, settings, dt, speed_mps=speed_mps)


def closed_loop(model: LinearModel, ctrl: Descriptor) -> Descriptor:
    return feedback(model.plant, ctrl)


def rename_outputs(ctrl: Descriptor, renames: dict) -> Descriptor:
    return replace(ctrl, outputs=[renames.get(o, o) for o in ctrl.outputs])


def scaled_settings(settings: dict, scale: float, names) -> dict:
    return {**settings, **{n: settings.get(n, 0.0) * scale for n in names}}


def gain_names_in_force(settings: dict) -> tuple[str, ...]:
    """The gains of the controller structure ``settings`` select (the paper PID's six, the per-side
    matrix of the surfaces it drives, ...)."""
    return tuple(structures.in_force(settings).gain_names(settings))

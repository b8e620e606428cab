"""Which settings each command honours: a setting it cannot honour is refused in one line naming it.

A setting is *given* when the user wrote it (``--set NAME=VALUE`` or a
table of ``--params FILE``; :attr:`pyjsb_whirl.study.config.Config.given`).
A command that would silently run without it refuses instead:

* ``run SCRIPT``: the script owns the run's step and end time (``<run dt
  end>``), its initial condition (altitude) and its events (the doublet):
  :data:`SCRIPT_OWNED` are refused; ``control`` is honoured (the loop is
  closed after the trim, as ``--control on`` does);
* ``flutter --model isolated``: the aircraft is held fixed and nothing is
  simulated: every run option and controller setting is refused, and so are
  ``--control`` and ``--tol``; ``--match-speed`` belongs to it alone;
* ``tune``: it searches the closed-loop PID gains, so ``control=off`` and
  the six gains it searches are refused (its other controller settings, the
  rate limit or the sensor model, are honoured);
* ``reproduce``: it runs open and closed loop both, so ``control`` is refused;
* ``sweep``: ``--set control=on`` is honoured as ``--control on``; both
  given and different is a contradiction.
"""
from __future__ import annotations

from ..core.errors import UserError
from ..core.options import option_names

SCRIPT_OWNED = ("dt", "t_end", "altitude_m", "doublet_deg", "doublet_start_s", "doublet_step_s")


def refuse(cfg, names, command: str, why: str) -> None:
    """:class:`UserError` for the first of ``names`` the user gave."""
    for name in names:
        if name in cfg.given:
            raise UserError(f"{cfg.given[name]} is not used by {command}: {why}")


def for_script_run(cfg) -> None:
    refuse(cfg, SCRIPT_OWNED, "a script run",
           "the script sets the step and end time (<run dt end>), the initial condition and the doublet; "
           "edit the script, or use sweep or flutter --model coupled")


def for_isolated(cfg, control_flag, tol_flag) -> None:
    why = "the isolated model holds the aircraft fixed and runs no simulation; use --model coupled"
    refuse(cfg, option_names(), "flutter --model isolated", why)
    refuse(cfg, sorted(cfg.gains), "flutter --model isolated", why)
    for flag, value in (("--control", control_flag), ("--tol", tol_flag)):
        if value is not None:
            raise UserError(f"{flag} is not used by flutter --model isolated: {why}")


def for_coupled(match_speed) -> None:
    if match_speed is not None:
        raise UserError("--match-speed is not used by flutter --model coupled: it asks which single parameter "
                        "change moves the isolated nacelle's flutter speed; use --model isolated")


def for_tune(cfg, searched) -> None:
    if cfg.options.control != "on":
        refuse(cfg, ["control"], "tune", "it searches closed-loop gains (control on)")
    refuse(cfg, searched, "tune", "it is one of the gains tune searches")


def for_reproduce(cfg) -> None:
    refuse(cfg, ["control"], "reproduce", "the experiment runs open and closed loop both")


def sweep_controls(cfg, control_flag: str | None) -> str:
    """The sweep's control list: ``--control``, else a given ``control`` setting, else "off,on"."""
    if "control" in cfg.given:
        given = cfg.options.control
        if control_flag is not None and control_flag.replace(" ", "") != given:
            raise UserError(f"--control {control_flag} contradicts {cfg.given['control']} ({given})")
        return control_flag or given
    return control_flag or "off,on"

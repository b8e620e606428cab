"""A run's flight log: its table, its DataFrame, its CSV file and the metadata written beside it.

A :class:`pyjsb_whirl.jsb.simulation.RunResult` holds the run; this module
makes what is read from it:

* :func:`table` - the logged columns plus the actuator rates (deg/s, from the positions);
* :func:`frame` - the same as a pandas DataFrame, the run's description in ``attrs``;
* :func:`write` - the CSV (:func:`write_log_csv`, ``%.10g``) and, beside it,
  ``<log>.json`` (:func:`metadata_path`): configuration, versions, XML digests,
  trim and outcome, enough to read the log back and run it again.

Both files are written atomically and never over an input or another kind of
file (:func:`pyjsb_whirl.core.outputs.atomic_output`); :data:`FLIGHT_LOG` and
:data:`LOG_METADATA` are the kinds they check.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from ..core import outputs
from ..core.jsonout import jsonable
from ..core.params import NacelleParams

__all__ = ["FLIGHT_LOG", "LOG_METADATA", "table", "frame", "write", "metadata_path", "write_log_csv"]

#: a flight log starts with its header, whose first column is the time
FLIGHT_LOG = outputs.starts_with("flight log", b"time_s,")
LOG_METADATA = outputs.Kind("flight log metadata", lambda head: b'"pyjsb_whirl flight log metadata"' in head)


def table(result) -> tuple[list, np.ndarray]:
    """The flight log as written: ``result.columns`` plus ``aileron_rate_deg_s`` and ``rudder_rate_deg_s``
    (:func:`pyjsb_whirl.ident.analysis.actuator_rate_deg_s` of the logged positions)."""
    from ..ident.analysis import actuator_rate_deg_s
    t = result.column("time_s")
    rates = [actuator_rate_deg_s(t, result.column(f"{s}_pos_deg")) for s in ("aileron", "rudder")]
    data = np.column_stack([result.log, *rates]) if len(result.log) else np.empty((0, len(result.columns) + 2))
    return result.columns + ["aileron_rate_deg_s", "rudder_rate_deg_s"], data


def frame(result, index: bool = False):
    """The flight log as a DataFrame, the same columns as the CSV; ``index``: indexed by ``time_s``.

    ``attrs`` holds the run's speed, whether it diverged and why, its
    outcome after its disturbances (:func:`pyjsb_whirl.ident.outcome.run_outcome`:
    "decays", "limit-cycle" or "diverges", growth rate, amplitudes,
    time on the rate limit), trim, options, nacelle parameters,
    controller settings, sites and metadata (:attr:`RunResult.meta
    <pyjsb_whirl.jsb.simulation.RunResult.meta>`).
    """
    import pandas as pd
    from ..core.onset import whirl_hint
    from ..ident.outcome import run_outcome
    columns, data = table(result)
    df = pd.DataFrame(data, columns=columns)
    if index:
        df = df.set_index("time_s")
    config = result.config
    params = NacelleParams(**config["nacelle"]) if config else NacelleParams()
    df.attrs.update(speed_mps=result.speed_mps, diverged=result.diverged, reason=result.reason,
                    outcome=run_outcome(result, whirl_hint(params, result.speed_mps)), trim=dict(result.trim),
                    options=dataclasses.asdict(result.options), sites=list(result.sites),
                    nacelle=dict(config.get("nacelle", {})), settings=dict(config.get("settings", {})),
                    meta=dict(result.meta))
    return df


def metadata(result, path: str | Path, columns: list) -> dict:
    """The document written beside the log at ``path``: its format, file name and columns, the run's
    :attr:`~pyjsb_whirl.jsb.simulation.RunResult.meta`, speed, whether it diverged and why, trim, sites
    and rate limit."""
    return {"format": "pyjsb_whirl flight log metadata", "log": Path(path).name, "columns": columns,
            **result.meta, "speed_mps": result.speed_mps, "diverged": result.diverged, "reason": result.reason,
            "trim": result.trim, "sites": list(result.sites), "rate_limit_deg_s": result.rate_limit_deg_s}


def write(result, path: str | Path, inputs=()) -> None:
    """Write the flight log (:func:`table`) to ``path`` and its :func:`metadata` to ``<path>.json``.

    ``inputs``: files the run read, which neither file may replace
    (:func:`pyjsb_whirl.core.outputs.atomic_output`). The metadata's target is
    checked before the log is written, so a refused run leaves neither file.
    """
    columns, data = table(result)
    meta_path = metadata_path(path)
    outputs.check_target(meta_path, LOG_METADATA, inputs)
    write_log_csv(path, columns, data, inputs)
    doc = metadata(result, path, columns)
    outputs.write_text(meta_path, json.dumps(jsonable(doc), indent=2, allow_nan=False) + "\n",
                       LOG_METADATA, inputs)


def metadata_path(path: str | Path) -> Path:
    """Where a flight log's metadata goes: ``log.csv`` -> ``log.csv.json``."""
    path = Path(path)
    return path.with_name(path.name + ".json")


def write_log_csv(path: str | Path, columns, log: np.ndarray, inputs=()) -> None:
    """Write a flight log atomically, never over an input or another kind of file
    (:func:`pyjsb_whirl.core.outputs.atomic_output`)."""
    with outputs.atomic_output(path, FLIGHT_LOG, inputs) as fh:
        fh.write(",".join(columns) + "\n")
        np.savetxt(fh, log, delimiter=",", fmt="%.10g")

"""Batch sweeps over airspeed: one coupled run per (speed, control) case, kept in a CSV.

Every finished case is appended at once to ``OUT/sweep.csv`` (flushed and
fsynced), so an interrupted sweep loses nothing; a rerun skips the cases
already there for the same configuration and, at the end, rewrites the file
sorted by (control, speed). A sweep killed halfway and rerun therefore leaves
the same file, byte for byte, as one that ran through.

Cases run in worker processes (:class:`concurrent.futures.ProcessPoolExecutor`)
or on a Dask cluster (optional extra ``dask``): a scheduler's, or one started here
(``dask_address="local"``). Worker processes start by
``fork`` where that is safe (Linux, this process running one thread, one BLAS
thread): they then inherit the imported modules, where a spawned worker first
spends about 0.8 s importing scipy; elsewhere by ``spawn`` (option
``start_method``). A case that raises is recorded
with status ``error: <message>``; a case whose worker process dies is recorded
as ``lost: worker died``. Both are retried by the next run.

The file itself is kept by :mod:`pyjsb_whirl.study.store`: one sweep per
folder (a second one is refused while the first holds the folder's lock),
a resume key over everything that decides a result (the content of every
XML the run loads among it), and only whole, well-formed rows reused.
Ctrl-C and SIGTERM stop the workers at once (:mod:`pyjsb_whirl.core.processes`);
the cases finished are kept.
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import io
import math
import sys
import time
from pathlib import Path
from typing import Callable, Iterable

from ..core import outputs
from ..core.errors import UserError
from ..core.options import CONTROLS
from ..jsb.coupling import MODES
from ..jsb.fdm import TRIM_SPEED_RANGE_MPS
from . import store
from .grids import number
from ..jsb.config import Config
from .config import check_closable
from ..core.processes import BLAS_THREAD_VARS, blas_limited, single_threaded_blas  # noqa: F401 (re-exported)
from ..core.processes import DASK_TIMEOUT_S, LOCAL_DASK, check_workers, dask_client, new_pool, require_distributed
from ..core.processes import starting_workers, stop_workers
from ..core.processes import START_METHODS, resolve_start_method  # noqa: F401 (re-exported)

CSV_NAME = "sweep.csv"
MODE_COLUMNS = [f"{q}_{m}{s}" for m in MODES for q, s in (
    ("zeta", ""), ("zeta", "_peak"), ("zeta", "_pencil"), ("zeta", "_psi_peak"), ("zeta", "_psi_pencil"),
    ("frequency", "_rad_s"), ("zeta", "_filtered"), ("zeta", "_filtered_lo"), ("zeta", "_filtered_hi"),
    ("mac", ""), ("zeta", "_linear"))]
COLUMNS = [
    "speed_mps", "control", "diverged", "reason", "zeta", "critical_mode",
    *MODE_COLUMNS,
    "peak_theta_deg", "peak_psi_deg", "peak_aileron_deg", "peak_rudder_deg",
    "peak_aileron_rate_deg_s", "peak_rudder_rate_deg_s", "settling_time_s",
    "outcome", "growth_rate_1_s", "amplitude_deg", "outcome_frequency_rad_s",
    "aileron_rate_limited_fraction", "rudder_rate_limited_fraction",
    "status", "config_hash",
]
TEXT_COLUMNS = ("control", "diverged", "reason", "critical_mode", "outcome", "status", "config_hash")
#: a number column's unit by the end of its name (JSBSim's way: ``speed_mps``, ``rate_deg_s``), first match
_UNIT_SUFFIXES = (("_deg_s", "deg/s"), ("_rad_s", "rad/s"), ("_1_s", "1/s"), ("_mps", "m/s"), ("_deg", "deg"),
                  ("_s", "s"), ("_fraction", "1"))


def column_unit(name: str) -> str | None:
    """The unit of a sweep column: None for a text column, "1" for a dimensionless number
    (damping ratios, MACs, fractions of the run)."""
    if name in TEXT_COLUMNS:
        return None
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    if name == "zeta" or name.startswith(("zeta_", "mac_")):
        return "1"
    raise KeyError(f"no unit for sweep column {name!r}")


#: every column's unit, as ``sweep.csv.json`` gives it
UNITS = {c: column_unit(c) for c in COLUMNS}
DONE_STATUSES = ("ok", "diverged")     # rows a rerun keeps; "error: ..." and "lost: ..." are retried
LOST_STATUS = "lost: worker died"
FLOAT_FORMAT = "%.10g"


# ---------------------------------------------------------------- speeds


def parse_speeds(text: str) -> list[float]:
    """Speeds, m/s, from ``START:STOP:STEP`` or a comma list ``50,55.5,60``.

    A range includes STOP when it lands on the grid (to 1e-6 m/s). Values are
    rounded to 1e-6, sorted and deduplicated; all must lie in the trim range
    :data:`pyjsb_whirl.jsb.fdm.TRIM_SPEED_RANGE_MPS`.

    Raises
    ------
    UserError
        Empty text, a non-number, a reversed range, a step that is not
        positive, or a speed outside the trim range.
    """
    s = (text or "").strip()
    if not s:
        raise UserError("empty speed list; give START:STOP:STEP (e.g. 50:70:0.5) or a comma list (e.g. 50,55.5,60)")
    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise UserError(f"speed range '{s}' must be START:STOP:STEP, e.g. 50:70:0.5")
        start, stop, step = (_number(p, s) for p in parts)
        if step <= 0:
            raise UserError(f"speed range '{s}': step must be positive, got {step:g}")
        if stop < start:
            raise UserError(f"speed range '{s}' is reversed: stop {stop:g} is below start {start:g}")
        n = int(math.floor((stop - start) / step + 1e-6 / step))
        if n > 100_000:
            raise UserError(f"speed range '{s}' has {n + 1} speeds; use a coarser step")
        values = [round(start + i * step, 6) for i in range(n + 1)]
    else:
        values = [_number(p, s) for p in s.split(",")]
    return check_speeds(values)


def check_speeds(values) -> list[float]:
    """Speeds (numbers, m/s) rounded to 1e-6, sorted and deduplicated, each in the trim range."""
    values = [round(float(v), 6) for v in values]
    lo, hi = TRIM_SPEED_RANGE_MPS
    for v in values:
        if not lo <= v <= hi:
            raise UserError(f"speed {v:g} m/s is outside the trim range {lo:g}-{hi:g} m/s")
    return sorted(set(values))


def _number(part: str, whole: str) -> float:
    return number(part, f"speed list '{whole}'")


def parse_controls(text: str | Iterable[str]) -> list[str]:
    """``"off,on"`` -> ``["off", "on"]`` (validated, order kept, duplicates dropped)."""
    items = text.split(",") if isinstance(text, str) else list(text)
    out = []
    for c in (i.strip() for i in items):
        if c not in CONTROLS:
            raise UserError(f"unknown control '{c}'; valid controls: off, on (comma list, e.g. off,on)")
        if c not in out:
            out.append(c)
    if not out:
        raise UserError("empty control list; give off, on or off,on")
    return out


# ---------------------------------------------------------------- one case


def config_hash(cfg: Config) -> str:
    """The resume key of everything but speed and control that decides a run's result.

    Nacelle parameters, run options, the effective controller settings, the
    content of every XML the run may load and the package versions
    (:func:`pyjsb_whirl.study.store.resume_key`).
    """
    return store.resume_key(cfg)


def summary_row(summary: dict) -> dict:
    """One sweep row (values, not yet formatted) from a :func:`pyjsb_whirl.study.experiment.run_summary` dict.

    Per whirl mode (``symmetric``, ``antisymmetric``): its damping
    (``zeta_<mode>``: the modes' coordinates analysed together, see
    :func:`pyjsb_whirl.ident.analysis.mode_summaries`), by the peak fit and
    the single-channel matrix pencil on its pitch coordinate and (``_psi_``)
    its yaw coordinate, and its frequency; by the modal filter (``zeta_<mode>_filtered``, its 95 %
    interval ``_lo`` .. ``_hi``, ``mac_<mode>``, the MAC of the identified shape with the linear
    model's, and ``zeta_<mode>_linear``, the linear model's damping of the mode at that speed:
    :func:`pyjsb_whirl.ident.analysis.filtered_modes`); ``zeta`` and ``critical_mode``
    are the least damped mode's. Peak angles are the largest of every
    nacelle site's deviations from trim.
    """
    nan = math.nan
    modes = summary.get("modes", {})

    def peak(ang):
        vals = [e.get("peak_deg", nan) for k, e in summary.items()
                if isinstance(e, dict) and k.endswith(f"_{ang}") and "peak_deg" in e]
        vals = [v for v in vals if not math.isnan(v)]
        return max(vals) if vals else nan

    per_mode = {}
    for m in MODES:
        e = modes.get(m, {})
        per_mode.update({f"zeta_{m}": e.get("zeta", nan), f"zeta_{m}_peak": e.get("zeta_peak", nan), f"zeta_{m}_pencil": e.get("zeta_pencil", nan),
                         f"zeta_{m}_psi_peak": e.get("psi_zeta_peak", nan),
                         f"zeta_{m}_psi_pencil": e.get("psi_zeta_pencil", nan),
                         f"frequency_{m}_rad_s": e.get("frequency_rad_s", nan)})
        f = e.get("filtered", {})
        lo, hi = f.get("zeta_ci", (nan, nan))
        per_mode.update({f"zeta_{m}_filtered": f.get("zeta", nan), f"zeta_{m}_filtered_lo": lo,
                         f"zeta_{m}_filtered_hi": hi, f"mac_{m}": f.get("mac", nan),
                         f"zeta_{m}_linear": f.get("linear_zeta", nan)})

    rates = summary.get("peak_actuator_rate_deg_s", {})
    diverged = bool(summary.get("diverged"))
    return {
        "speed_mps": summary["speed_mps"], "control": summary["control"], "diverged": diverged,
        "reason": summary.get("reason", ""), "zeta": summary.get("zeta", nan),
        "critical_mode": summary.get("critical_mode") or "", **per_mode,
        "peak_theta_deg": peak("theta"), "peak_psi_deg": peak("psi"),
        "peak_aileron_deg": summary.get("peak_aileron_deg", nan),
        "peak_rudder_deg": summary.get("peak_rudder_deg", nan),
        "peak_aileron_rate_deg_s": rates.get("aileron", nan), "peak_rudder_rate_deg_s": rates.get("rudder", nan),
        "settling_time_s": summary.get("settling_time_s", nan),
        **outcome_cells(summary.get("outcome") or {}),
        "status": "diverged" if diverged else "ok",
    }


def outcome_cells(o: dict) -> dict:
    """The outcome columns of a row (:func:`pyjsb_whirl.ident.outcome.run_outcome`): the outcome
    ("decays", "limit-cycle", "diverges"; with "?" appended when the record could not tell), its growth
    rate (1/s), the largest nacelle amplitude at the end (deg; a limit cycle's amplitude), its
    frequency and the share of the run each actuator spent on its rate limit."""
    nan = math.nan
    name = o.get("outcome") or ""
    if name and not o.get("decided", True):
        name += "?"
    limited = o.get("rate_limited_fraction", {})
    return {"outcome": name, "growth_rate_1_s": o.get("growth_rate_1_s", nan),
            "amplitude_deg": max(o.get("amplitude_deg", {}).values(), default=nan),
            "outcome_frequency_rad_s": o.get("frequency_rad_s", nan),
            "aileron_rate_limited_fraction": limited.get("aileron", nan),
            "rudder_rate_limited_fraction": limited.get("rudder", nan)}


def failed_row(speed: float, control: str, status: str) -> dict:
    row = {c: math.nan for c in COLUMNS}
    row.update(speed_mps=speed, control=control, diverged="", reason="", critical_mode="",
               status=" ".join(status.split()))
    return row


def run_case(case_runner: Callable, cfg: Config, speed: float, control: str) -> dict:
    """Run one case (in a worker); any exception becomes an ``error: ...`` row.

    ``case_runner(cfg, speed) -> summary dict`` is
    :func:`pyjsb_whirl.study.experiment.run_summary` unless a caller injects another
    (it must be a module-level function to reach worker processes).
    """
    case_cfg = dataclasses.replace(cfg, options=cfg.options.replace(control=control))
    try:
        row = summary_row(case_runner(case_cfg, speed))
        row["speed_mps"], row["control"] = speed, control
        return row
    except Exception as exc:   # noqa: BLE001 - recorded in the row, the sweep goes on
        msg = str(exc) if isinstance(exc, UserError) else f"{type(exc).__name__}: {exc}"
        return failed_row(speed, control, f"error: {msg}")


def _default_runner(cfg: Config, speed: float) -> dict:
    from .experiment import run_summary
    return run_summary(cfg, speed, modal_filter=True)


# ---------------------------------------------------------------- the CSV


def _fmt(value) -> str:
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else FLOAT_FORMAT % value
    if isinstance(value, int):
        return FLOAT_FORMAT % value
    return str(value)


def format_row(row: dict, hash_: str) -> list[str]:
    return [_fmt(row[c]) for c in COLUMNS[:-1]] + [hash_]


def _key(cells: list[str]) -> tuple:
    """(speed rounded to 1e-6, control, config_hash) of a formatted row."""
    return round(float(cells[0]), 6), cells[1], cells[-1]


def _sort_key(cells: list[str]) -> tuple:
    return cells[1], float(cells[0]), cells[-1]


def read_rows(path: Path) -> dict[tuple, list[str]]:
    """Rows of an existing sweep.csv by key, the last one of a key winning; torn and corrupt lines
    are dropped (:func:`pyjsb_whirl.study.store.read_rows`)."""
    return store.read_rows(path, COLUMNS, TEXT_COLUMNS, _key, log=_note)


def write_rows(path: Path, rows: Iterable[list[str]]) -> None:
    """Rewrite ``path`` atomically, sorted by (control, speed) (:func:`pyjsb_whirl.study.store.write_rows`)."""
    store.write_rows(path, COLUMNS, rows, _sort_key)


def _note(message: str) -> None:
    print(f"pyjsb-whirl: note: {message}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------- progress


class _Progress:
    """A progress bar with ETA (tqdm) on a terminal; nothing when the stream is not one (logs, pipes, --json)."""

    def __init__(self, total: int, enabled: bool, stream=None):
        self.stream = stream or sys.stderr
        self.bar = None
        if enabled and total and hasattr(self.stream, "isatty") and self.stream.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, file=self.stream, unit="case", dynamic_ncols=True, leave=True)

    def case(self, row: dict) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"{float(row['speed_mps']):g} m/s {row['control']}: {row['status']}")
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# ---------------------------------------------------------------- executors


def _run_local(cases, cfg, runner, workers, record, start_method="spawn") -> None:
    if workers == 1:
        for speed, control in cases:
            record(run_case(runner, cfg, speed, control))
        return
    with single_threaded_blas():
        _run_pool(cases, cfg, runner, workers, record, start_method)


def _run_pool(cases, cfg, runner, workers, record, start_method="spawn") -> None:
    pending = list(cases)       # not yet submitted
    suspects: list = []         # in flight when a worker died: rerun alone to find the culprit
    while pending or suspects:
        alone = bool(suspects)
        queue = suspects if alone else pending
        pool = new_pool(1 if alone else workers, start_method)
        inflight: dict = {}
        try:
            while queue or inflight:
                while queue and len(inflight) < (1 if alone else workers):
                    try:
                        with starting_workers():
                            fut = pool.submit(run_case, runner, cfg, *queue[0])
                    except cf.process.BrokenProcessPool:
                        break       # a worker died since the last wait: that wait below sorts it out
                    inflight[fut] = queue.pop(0)
                if not inflight:
                    break           # broken before anything ran: the next pass makes a new pool
                done, _ = cf.wait(inflight, return_when=cf.FIRST_COMPLETED)
                broken = []
                for fut in done:
                    case = inflight.pop(fut)
                    try:
                        record(fut.result())
                    except cf.process.BrokenProcessPool:
                        broken.append(case)
                if broken:
                    broken += list(inflight.values())
                    inflight.clear()
                    if alone:
                        for case in broken:
                            record(failed_row(*case, LOST_STATUS))
                    else:
                        suspects.extend(sorted(broken))
                    break
        except BaseException:           # Ctrl-C, SIGTERM, a full disk: the workers stop now, not after their case
            stop_workers(pool)
            raise
        finally:
            pool.shutdown(wait=not inflight, cancel_futures=True)


def _run_dask(cases, cfg, runner, address, timeout_s, record, workers=1) -> None:
    import distributed
    with dask_client(address, workers, timeout_s) as client:
        futs = {client.submit(run_case, runner, cfg, speed, control, pure=False): (speed, control)
                for speed, control in cases}
        for fut in distributed.as_completed(futs):
            try:
                record(fut.result())
            except distributed.KilledWorker:
                record(failed_row(*futs[fut], LOST_STATUS))
            except Exception as exc:  # noqa: BLE001 - e.g. a result that cannot travel back
                record(failed_row(*futs[fut], f"error: {exc}"))


# ---------------------------------------------------------------- the sweep


def sweep(cfg: Config, speeds: Iterable[float], controls: Iterable[str] = CONTROLS,
          out_dir: str | Path = ".", workers: int = 1, dask_address: str | None = None,
          progress: bool = True, case_runner: Callable | None = None,
          dask_timeout_s: float = DASK_TIMEOUT_S, start_method: str = "auto"):
    """Run every (speed, control) case not already in ``out_dir/sweep.csv``.

    Parameters
    ----------
    cfg : Config
        Configuration; its ``options.control`` is replaced per case.
    speeds : iterable of float
        True airspeeds, m/s (see :func:`parse_speeds`).
    controls : iterable of {"off", "on"}
    out_dir : path
        Created if missing; holds ``sweep.csv``.
    workers : int
        Worker processes (1: in this process, so a case that kills its
        process takes the sweep down; finished rows are kept all the same).
        Workers run one BLAS thread each.
    dask_address : str, optional
        Scheduler address (``tcp://host:8786``); cases go to that cluster
        instead. "local": a Dask cluster of ``workers`` processes started on
        this machine for the sweep (:func:`pyjsb_whirl.core.processes.dask_client`).
    progress : bool
        One progress line on stderr (a rewritten line on a terminal).
    case_runner : callable, optional
        ``(cfg, speed_mps) -> summary dict``; default
        :func:`pyjsb_whirl.study.experiment.run_summary`. A test hook; must be a
        module-level function when it goes to worker processes.
    dask_timeout_s : float
        How long to wait for the Dask scheduler to answer.
    start_method : {"auto", "fork", "spawn", "forkserver"}
        How worker processes start (:func:`resolve_start_method`). With
        "spawn" (and "auto" off Linux) a calling script needs the
        ``if __name__ == "__main__":`` guard.

    Returns
    -------
    pandas.DataFrame
        The rows of the requested cases (this configuration), sorted by
        (control, speed), columns :data:`COLUMNS`. ``df.attrs["sweep"]`` holds
        n_cases, n_done (simulated now), n_skipped (reused), n_error (error or
        lost) and path. Rows of other speeds or configurations already in the
        file stay in the file.

    Beside ``sweep.csv``, ``sweep.csv.json`` gives the unit of every column
    (:data:`UNITS`) and the configuration of every resume key in the file
    (:func:`pyjsb_whirl.study.store.resume_doc`, with the root it ran on),
    written before the first case runs. ``.sweep.lock`` is removed when the
    sweep ends.
    """
    import pandas as pd

    speeds = sorted({round(float(v), 6) for v in speeds})
    controls = parse_controls(controls)
    if "on" in controls:
        check_closable(cfg)
    lo, hi = TRIM_SPEED_RANGE_MPS
    for v in speeds:
        if not (math.isfinite(v) and lo <= v <= hi):
            raise UserError(f"speed {v:g} m/s is outside the trim range {lo:g}-{hi:g} m/s")
    if not speeds:
        raise UserError("empty speed list")
    check_workers(workers)
    start_method = resolve_start_method(start_method)
    if dask_address == LOCAL_DASK:
        require_distributed()                                   # before anything is written
    elif dask_address:
        with dask_client(dask_address, timeout_s=dask_timeout_s):    # the scheduler answers: before anything is written
            pass
    out_dir = outputs.make_folder(out_dir, "output directory")
    path = out_dir / CSV_NAME
    store.check_metadata(store.metadata_path(path))             # before any run: sweep.csv.json may be written
    runner = case_runner or _default_runner
    conf = store.resume_doc(cfg)
    hash_ = store.key_of(conf)

    book = store.Book(out_dir, path, read_rows, write_rows)     # one sweep per folder: a second is refused
    rows = book.open()
    book.describe(UNITS, hash_, {**conf, "root": str(cfg.root)}, {k[2] for k in rows})
    cases = [(v, c) for c in controls for v in speeds]
    keep = {k for k, cells in rows.items() if cells[COLUMNS.index("status")] in DONE_STATUSES}
    todo = [(v, c) for v, c in cases if (v, c, hash_) not in keep]
    book.rewrite(rows.values())                 # drop torn lines and duplicates; header once
    bar = _Progress(len(todo), progress)
    appender = book.appender()

    def record(row: dict) -> None:
        cells = format_row(row, hash_)
        # the row joins the final rewrite before it reaches the disk: a signal that lands after
        # the append (the row already on disk) must not let that rewrite drop it
        rows[_key(cells)] = cells
        appender.append(cells)
        bar.case(row)

    try:
        if todo and dask_address:
            _run_dask(todo, cfg, runner, dask_address, dask_timeout_s, record, workers)
        elif todo:
            _run_local(todo, cfg, runner, workers, record, start_method)
    finally:
        appender.close()
        bar.close()
        book.close(rows.values())               # sorted rewrite (also after an interrupt), unlock

    wanted = [rows[(v, c, hash_)] for v, c in cases]
    text = store.csv_line(COLUMNS) + "".join(store.csv_line(r) for r in sorted(wanted, key=_sort_key))
    df = pd.read_csv(io.StringIO(text), keep_default_na=False, na_values=["nan"],
                     dtype={c: (str if c in TEXT_COLUMNS else float) for c in COLUMNS})
    df["diverged"] = df["diverged"].map({"True": True, "False": False}).astype(object)
    status = df["status"].astype(str)
    df.attrs["sweep"] = {
        "n_cases": len(cases), "n_done": len(todo), "n_skipped": len(cases) - len(todo),
        "n_error": int((~status.isin(DONE_STATUSES)).sum()), "path": str(path),
    }
    return df

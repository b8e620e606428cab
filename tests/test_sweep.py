"""Batch sweeps: speed lists, the sweep CSV, resume, determinism, faults, Dask."""
import json
import multiprocessing
import os
import signal
import socket
import sys
import threading
import time

import pandas as pd
import pytest

from pyjsb_whirl.study import sweep as sw
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.core.errors import UserError

SPEEDS = [36.0, 38.0, 40.0]          # stable, next to the boundary, unstable (open loop)
SETS = ["t_end=2.5"]


# ---------------------------------------------------------------- case runners (module level: they reach workers)


def fake_summary(cfg, speed):
    """A cheap stand-in for run_summary, shaped like it."""
    z = (38.0 - speed) / 50.0
    entry = {"peak_deg": speed / 100.0, "zeta_peak": z, "zeta_pencil": z + 1e-4,
             "omega_peak_rad_s": 55.0, "omega_pencil_rad_s": 55.0, "settling_time_s": 1.0}
    mode = {"zeta": z, "zeta_peak": z, "zeta_pencil": z + 1e-4, "psi_zeta_peak": z, "psi_zeta_pencil": z,
            "frequency_rad_s": 55.0}
    return {"speed_mps": speed, "diverged": False, "reason": "completed", "control": cfg.options.control,
            "left_theta": entry, "left_psi": entry, "right_theta": entry, "right_psi": entry,
            "modes": {"symmetric": mode, "antisymmetric": mode}, "critical_mode": "symmetric",
            "peak_aileron_deg": 1.0, "peak_rudder_deg": 0.5,
            "peak_actuator_rate_deg_s": {"aileron": 10.0, "rudder": 5.0},
            "peak_command_rate_deg_s": {"aileron": 10.0, "rudder": 5.0},
            "settling_time_s": 1.0, "zeta": z, "frequency_rad_s": 55.0}


def raise_at_38(cfg, speed):
    if speed == 38.0:
        raise ValueError("bad case")
    return fake_summary(cfg, speed)


def exit_at_38(cfg, speed):
    if speed == 38.0:
        os._exit(3)           # the worker process dies
    return fake_summary(cfg, speed)


def killed_mid_run_at_38(cfg, speed):
    """The real case; at 38 m/s the worker is killed (SIGKILL) while its JSBSim run is under way."""
    if speed == 38.0:
        threading.Timer(0.03, os.kill, (os.getpid(), signal.SIGKILL)).start()
        sw._default_runner(cfg, speed)
        time.sleep(5)         # not reached: the run takes longer than 0.03 s
    return sw._default_runner(cfg, speed)


def must_not_run(cfg, speed):
    raise AssertionError(f"case {speed} {cfg.options.control} should have been skipped")


@pytest.fixture(scope="module")
def cfg():
    return build_config(sets=SETS)


@pytest.fixture(scope="module")
def reference(tmp_path_factory, cfg):
    """An uninterrupted sweep: 3 speeds x open/closed loop, real runs in 2 worker processes."""
    out = tmp_path_factory.mktemp("reference")
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), out, workers=2, progress=False)
    return df, (out / "sweep.csv").read_bytes()


# ---------------------------------------------------------------- speeds


@pytest.mark.parametrize("text, expected", [
    ("50:52:0.5", [50.0, 50.5, 51.0, 51.5, 52.0]),
    ("50:51:0.3", [50.0, 50.3, 50.6, 50.9]),          # stop off the grid: not included
    ("36:37:0.1", [round(36 + 0.1 * i, 6) for i in range(11)]),   # 37 lands on the grid despite rounding
    ("50,55.5,60", [50.0, 55.5, 60.0]),
    (" 60, 50 ,50", [50.0, 60.0]),
    ("45", [45.0]),
    ("30:80:50", [30.0, 80.0]),
])
def test_parse_speeds(text, expected):
    assert sw.parse_speeds(text) == expected


def test_parse_speeds_full_paper_range():
    v = sw.parse_speeds("50:70:0.5")
    assert len(v) == 41 and v[0] == 50.0 and v[-1] == 70.0 and v[1] == 50.5


@pytest.mark.parametrize("text, words", [
    ("", "empty"), ("  ", "empty"),
    ("70:50:1", "reversed"), ("50:70:0", "positive"), ("50:70:-1", "positive"),
    ("50:x:1", "not a number"), ("50,abc", "not a number"), ("50,,60", "not a number"),
    ("50:70", "START:STOP:STEP"), ("nan", "finite"),
    ("20:40:5", "trim range"), ("85", "trim range"),
])
def test_parse_speeds_errors(text, words):
    with pytest.raises(UserError, match=words) as exc:
        sw.parse_speeds(text)
    assert "\n" not in str(exc.value)


def test_parse_controls():
    assert sw.parse_controls("off,on") == ["off", "on"]
    assert sw.parse_controls("on, on") == ["on"]
    with pytest.raises(UserError, match="unknown control 'maybe'"):
        sw.parse_controls("off,maybe")


# ---------------------------------------------------------------- real sweep


def test_sweep_rows_and_columns(reference):
    df, data = reference
    assert list(df.columns) == sw.COLUMNS
    assert len(df) == 6
    assert list(zip(df.control, df.speed_mps)) == [(c, v) for c in ("off", "on") for v in SPEEDS]
    assert set(df.status) == {"ok"} and not df.diverged.any()
    assert df.config_hash.nunique() == 1
    off = df[df.control == "off"].set_index("speed_mps")
    assert off.loc[36.0, "zeta_symmetric_peak"] > 0.01 and off.loc[40.0, "zeta_symmetric_peak"] < -0.01   # the boundary lies between
    assert off.loc[36.0, "zeta_symmetric_pencil"] == pytest.approx(off.loc[36.0, "zeta_symmetric_peak"], abs=0.01)
    assert off.frequency_symmetric_rad_s.between(40, 70).all()
    assert off.loc[40.0, "peak_theta_deg"] > off.loc[36.0, "peak_theta_deg"]
    lines = data.decode().splitlines()
    assert lines[0] == ",".join(sw.COLUMNS) and len(lines) == 7
    on_disk = pd.read_csv(pd.io.common.StringIO(data.decode()))
    assert on_disk.zeta.tolist() == pytest.approx(df.zeta.tolist(), rel=1e-9, nan_ok=True)


def test_rerun_skips_every_case(reference, cfg, tmp_path):
    _, data = reference
    (tmp_path / "sweep.csv").write_bytes(data)
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, progress=False, case_runner=must_not_run)
    assert df.attrs["sweep"]["n_skipped"] == 6 and df.attrs["sweep"]["n_done"] == 0
    assert (tmp_path / "sweep.csv").read_bytes() == data


def test_interrupted_sweep_resumes_to_identical_file(cfg, tmp_path):
    whole, part = tmp_path / "whole", tmp_path / "part"
    sw.sweep(cfg, SPEEDS, ("off", "on"), whole, progress=False, case_runner=fake_summary)
    calls = []

    def interrupted_after_3(case_cfg, speed):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(speed)
        return fake_summary(case_cfg, speed)

    with pytest.raises(KeyboardInterrupt):
        sw.sweep(cfg, SPEEDS, ("off", "on"), part, progress=False, case_runner=interrupted_after_3)
    lines = (part / "sweep.csv").read_text().splitlines()
    assert len(lines) == 4 and lines[0] == ",".join(sw.COLUMNS)     # the 3 finished cases are on disk
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), part, progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 3 and df.attrs["sweep"]["n_skipped"] == 3
    assert (part / "sweep.csv").read_bytes() == (whole / "sweep.csv").read_bytes()


def test_a_signal_just_after_a_row_is_appended_keeps_that_row(cfg, tmp_path, monkeypatch):
    """Ctrl-C or SIGTERM can land the instant after a row reached the disk; the final rewrite keeps it."""
    from pyjsb_whirl.study import store
    real = store.Appender.append
    appended = []

    def append_then_interrupt(self, cells):
        real(self, cells)
        appended.append(cells)
        if len(appended) == 2:
            raise KeyboardInterrupt        # as the signal handler would, between two bytecodes after the fsync

    monkeypatch.setattr(store.Appender, "append", append_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, progress=False, case_runner=fake_summary)
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert lines[0] == ",".join(sw.COLUMNS) and len(lines) == 3, lines     # both appended rows survive


def test_in_process_sweep_gives_the_same_rows_as_workers(reference, cfg, tmp_path):
    # workers=1 runs in this process; open loop only, to keep the suite fast
    _, data = reference
    sw.sweep(cfg, SPEEDS, ["off"], tmp_path, workers=1, progress=False)
    expected = [line for i, line in enumerate(data.decode().splitlines(True)) if i == 0 or ",off," in line]
    assert (tmp_path / "sweep.csv").read_text() == "".join(expected)


# ---------------------------------------------------------------- config, file hygiene (fake runner)


def test_changed_config_does_not_reuse_rows(tmp_path):
    a, b = build_config(sets=SETS), build_config(sets=SETS + ["k_theta=7"])
    assert sw.config_hash(a) != sw.config_hash(b)
    assert sw.config_hash(a) == sw.config_hash(build_config(sets=SETS, control="on"))   # control is a column
    sw.sweep(a, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    df = sw.sweep(b, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 3 and len(df) == 3
    on_disk = pd.read_csv(tmp_path / "sweep.csv")
    assert len(on_disk) == 6 and on_disk.config_hash.nunique() == 2       # the other config's rows stay


def test_torn_last_line_is_dropped(tmp_path, cfg):
    sw.sweep(cfg, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    good = (tmp_path / "sweep.csv").read_bytes()
    with open(tmp_path / "sweep.csv", "ab") as fh:
        fh.write(b"42,off,False,compl")                   # killed mid-write
    df = sw.sweep(cfg, SPEEDS, ["off"], tmp_path, progress=False, case_runner=must_not_run)
    assert len(df) == 3 and (tmp_path / "sweep.csv").read_bytes() == good


def test_foreign_csv_is_refused(tmp_path, cfg):
    (tmp_path / "sweep.csv").write_text("a,b\n1,2\n")
    with pytest.raises(UserError, match="not a sweep file"):
        sw.sweep(cfg, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    assert (tmp_path / "sweep.csv").read_text() == "a,b\n1,2\n"


def test_unwritable_output_dir(tmp_path, cfg):
    (tmp_path / "file").write_text("x")
    with pytest.raises(UserError, match="cannot create output directory"):
        sw.sweep(cfg, SPEEDS, ["off"], tmp_path / "file" / "out", progress=False, case_runner=fake_summary)


def test_bad_workers(tmp_path, cfg):
    with pytest.raises(UserError, match="workers"):
        sw.sweep(cfg, SPEEDS, ["off"], tmp_path, workers=0, progress=False, case_runner=fake_summary)



# ---------------------------------------------------------------- faults


def test_case_that_raises_is_recorded_and_retried(tmp_path, cfg):
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, progress=False, case_runner=raise_at_38)
    assert len(df) == 6 and df.attrs["sweep"]["n_error"] == 2
    bad = df[df.speed_mps == 38.0]
    assert (bad.status == "error: ValueError: bad case").all() and bad.zeta.isna().all()
    assert (df[df.speed_mps != 38.0].status == "ok").all()
    ran = []

    def counting(case_cfg, speed):
        ran.append((speed, case_cfg.options.control))
        return fake_summary(case_cfg, speed)

    df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, progress=False, case_runner=counting)
    assert sorted(ran) == [(38.0, "off"), (38.0, "on")]
    assert (df.status == "ok").all() and len(pd.read_csv(tmp_path / "sweep.csv")) == 6


def test_user_error_message_is_recorded(tmp_path, cfg):
    def untrimmable(case_cfg, speed):
        raise UserError(f"cannot trim at {speed:.2f} m/s")

    df = sw.sweep(cfg, [36.0], ["off"], tmp_path, progress=False, case_runner=untrimmable)
    assert df.status.tolist() == ["error: cannot trim at 36.00 m/s"]


def test_dead_worker_is_reported_and_the_others_complete(tmp_path, cfg):
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, workers=2, progress=False, case_runner=exit_at_38)
    assert len(df) == 6
    assert (df[df.speed_mps == 38.0].status == sw.LOST_STATUS).all()
    assert (df[df.speed_mps != 38.0].status == "ok").all()
    assert df.attrs["sweep"]["n_error"] == 2
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, workers=2, progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 2 and (df.status == "ok").all()


@pytest.mark.parametrize("method", ["spawn", "fork", "forkserver"])
def test_start_methods_give_the_same_file(reference, cfg, tmp_path, method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} here")
    _, data = reference
    sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, workers=2, progress=False, start_method=method)
    assert (tmp_path / "sweep.csv").read_bytes() == data


@pytest.mark.parametrize("method", ["spawn", "fork"])
def test_dead_worker_with_each_start_method(tmp_path, cfg, method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} here")
    df = sw.sweep(cfg, SPEEDS, ["off"], tmp_path, workers=2, progress=False, case_runner=exit_at_38,
                  start_method=method)
    assert df.status.tolist() == ["ok", sw.LOST_STATUS, "ok"]


def test_auto_start_method_avoids_fork_with_threads_running():
    if not sys.platform.startswith("linux"):
        assert sw.resolve_start_method() == "spawn"
        return
    assert sw.resolve_start_method() == ("fork" if threading.active_count() == 1 else "spawn")
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert sw.resolve_start_method() == "spawn"
    finally:
        stop.set()
        t.join()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork is chosen on Linux only")
@pytest.mark.parametrize("first, env, expected", [
    ("import pyjsb_whirl.study.sweep as s", {}, "spawn"),     # nobody limited BLAS: importing sets nothing
    ("from pyjsb_whirl.core.processes import limit_blas_threads; limit_blas_threads(); "
     "import pyjsb_whirl.study.sweep as s", {}, "fork"),          # what the CLI does first
    ("import numpy; from pyjsb_whirl.core.processes import limit_blas_threads; limit_blas_threads(); "
     "import pyjsb_whirl.study.sweep as s", {}, "fork"),          # at run time: threadpoolctl limits numpy's BLAS
    ("import numpy; from pyjsb_whirl.core.processes import limit_blas_threads; limit_blas_threads(); "
     "import pyjsb_whirl.study.sweep as s", {"OPENBLAS_NUM_THREADS": "2"}, "spawn"),   # the user's setting wins
    ("import numpy; import pyjsb_whirl.study.sweep as s", {}, "spawn"),      # BLAS started unlimited
    ("import numpy; import pyjsb_whirl.study.sweep as s", {v: "1" for v in sw.BLAS_THREAD_VARS}, "fork"),
])
def test_auto_start_method_avoids_fork_with_blas_threads(first, env, expected):
    import subprocess
    clean = {k: v for k, v in os.environ.items() if k not in sw.BLAS_THREAD_VARS}
    out = subprocess.run([sys.executable, "-c", f"{first}; print(s.resolve_start_method())"],
                         env={**clean, **env}, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == expected


def test_bad_start_method(tmp_path, cfg):
    with pytest.raises(UserError, match="unknown start method 'thread'"):
        sw.sweep(cfg, SPEEDS, ["off"], tmp_path, workers=2, progress=False, case_runner=fake_summary,
                 start_method="thread")


def test_worker_killed_mid_run_loses_only_its_case(reference, cfg, tmp_path):
    """SIGKILL during a real run: that case is reported lost, the others match the undisturbed sweep."""
    if not hasattr(signal, "SIGKILL"):
        pytest.skip("no SIGKILL here")
    _, data = reference
    df = sw.sweep(cfg, SPEEDS, ["off"], tmp_path, workers=2, progress=False, case_runner=killed_mid_run_at_38)
    assert df.status.tolist() == ["ok", sw.LOST_STATUS, "ok"]
    lines = (tmp_path / "sweep.csv").read_text().splitlines(True)
    expected = [line for line in data.decode().splitlines(True) if ",off," in line and not line.startswith("38,")]
    assert [line for line in lines[1:] if not line.startswith("38,")] == expected
    df = sw.sweep(cfg, SPEEDS, ["off"], tmp_path, workers=2, progress=False)      # the rerun
    assert df.attrs["sweep"]["n_done"] == 1 and (df.status == "ok").all()
    assert (tmp_path / "sweep.csv").read_text().splitlines(True)[1:] == [
        line for line in data.decode().splitlines(True) if ",off," in line]


# ---------------------------------------------------------------- Dask


def test_dask_cluster_gives_the_same_file(reference, cfg, tmp_path):
    distributed = pytest.importorskip("distributed")
    _, data = reference
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path, dask_address=cluster.scheduler_address,
                      progress=False)
    assert df.attrs["sweep"]["n_done"] == 6
    assert (tmp_path / "sweep.csv").read_bytes() == data


def test_unreachable_dask_scheduler(tmp_path, cfg):
    pytest.importorskip("distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(UserError, match=f"cannot reach Dask scheduler at tcp://127.0.0.1:{port}"):
        sw.sweep(cfg, SPEEDS, ["off"], tmp_path, dask_address=f"tcp://127.0.0.1:{port}", dask_timeout_s=2,
                 progress=False, case_runner=fake_summary)


def test_dask_not_installed(tmp_path, cfg, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)
    with pytest.raises(UserError, match=r"pip install \.\[dask\]"):
        sw.sweep(cfg, SPEEDS, ["off"], tmp_path, dask_address="tcp://127.0.0.1:1", progress=False,
                 case_runner=fake_summary)


# ---------------------------------------------------------------- CLI


def _cli(argv, capsys):
    from pyjsb_whirl import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_sweep_json_and_table(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sw, "_default_runner", fake_summary)
    code, out, err = _cli(["sweep", "--speeds", "36:40:2", "--control", "off", "--set", "t_end=3",
                           "--out", tmp_path / "new", "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc == {"n_cases": 3, "n_done": 3, "n_skipped": 0, "n_error": 0,
                   "path": str(tmp_path / "new" / "sweep.csv")}
    code, out, err = _cli(["sweep", "--speeds", "36,38,40", "--control", "off", "--set", "t_end=3",
                           "--out", tmp_path / "new"], capsys)
    assert code == 0, err
    assert "3 cases: 0 run, 3 reused, 0 failed" in out and out.count(" ok") == 3


@pytest.mark.parametrize("argv, words", [
    (["--speeds", "70:50:1"], "reversed"),
    (["--speeds", "50", "--control", "both"], "unknown control"),
    (["--speeds", "50", "--set", "k_theta=-1"], "k_theta"),
    (["--speeds", "50", "--workers", "x"], "invalid int"),
])
def test_cli_sweep_bad_input(tmp_path, capsys, argv, words):
    code, out, err = _cli(["sweep", *argv, "--out", tmp_path], capsys)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "sweep.csv").exists()


def test_progress_bar_on_a_terminal_only():
    """A tqdm bar (count, ETA) on a terminal; not a character when the stream is a file or pipe."""
    import io

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        bar = sw._Progress(3, True, stream)
        for v in (34.0, 36.0, 38.0):
            bar.case({"speed_mps": v, "control": "off", "status": "ok"})
        bar.close()
    assert "3/3" in tty.getvalue() and "38 m/s off: ok" in tty.getvalue()
    assert pipe.getvalue() == ""


def modal_apart(cfg, speed):
    """fake_summary with each mode's headline damping (the modal pencil's) far from its single-channel
    pencil's, as at 36 m/s (0.44 in the file against 0.22 on the screen before)."""
    doc = fake_summary(cfg, speed)
    sym = {**doc["modes"]["symmetric"], "zeta": 0.44, "zeta_pencil": 0.22}
    anti = {**doc["modes"]["antisymmetric"], "zeta": 0.31, "zeta_pencil": 0.05}
    return {**doc, "modes": {"symmetric": sym, "antisymmetric": anti}, "zeta": 0.31, "critical_mode": "antisymmetric"}


def test_cli_sweep_table_shows_the_files_headline_damping(tmp_path, capsys, monkeypatch):
    """The terminal table's damping columns are sweep.csv's, by name and value: one headline damping."""
    monkeypatch.setattr(sw, "_default_runner", modal_apart)
    code, out, err = _cli(["sweep", "--speeds", "36,38", "--control", "off", "--out", tmp_path], capsys)
    assert code == 0, err
    lines = out.strip().splitlines()
    header = lines[0].split()
    assert {"zeta", "critical_mode", "zeta_symmetric", "zeta_antisymmetric"} <= set(header)
    assert set(header) <= set(sw.COLUMNS)                      # every column named as in the file
    df = pd.read_csv(tmp_path / "sweep.csv")
    shown = [dict(zip(header, ln.split())) for ln in lines[1:1 + len(df)]]
    for row, (_, csv_row) in zip(shown, df.iterrows()):
        for col in ("zeta", "zeta_symmetric", "zeta_antisymmetric"):
            assert float(row[col]) == pytest.approx(csv_row[col], abs=5e-5), col
        assert row["critical_mode"] == csv_row["critical_mode"]
        assert float(row["zeta_symmetric"]) != pytest.approx(csv_row["zeta_symmetric_pencil"], abs=1e-3)


def test_dask_local_cluster_gives_the_same_rows(tmp_path, cfg):
    """``dask_address="local"`` (``sweep --dask local``) starts a Dask cluster of ``workers`` processes
    here: the same file as the sweep in this process."""
    pytest.importorskip("distributed")
    sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path / "here", progress=False, case_runner=fake_summary)
    df = sw.sweep(cfg, SPEEDS, ("off", "on"), tmp_path / "dask", workers=2, dask_address="local",
                  progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 6 and df.attrs["sweep"]["n_error"] == 0
    assert (tmp_path / "dask" / "sweep.csv").read_bytes() == (tmp_path / "here" / "sweep.csv").read_bytes()
    assert not (tmp_path / "dask" / ".sweep.lock").exists()


def test_dask_local_cluster_has_the_workers_asked_for(monkeypatch):
    distributed = pytest.importorskip("distributed")
    from pyjsb_whirl.core import processes
    with processes.dask_client("local", workers=2) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        assert client.submit(sum, [1, 2]).result() == 3
        assert all(n == 1 for n in client.nthreads().values())
        cluster = client.cluster
    assert cluster.status.name == "closed"


def test_cli_sweep_dask_local(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(sw, "_default_runner", fake_summary)
    code, out, err = _cli(["sweep", "--speeds", "36,38", "--control", "off", "--out", tmp_path, "--dask", "local",
                           "--workers", "2", "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["n_done"] == 2

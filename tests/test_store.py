"""The sweep file store: resume key over every loaded XML, torn and corrupt rows, the folder lock."""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time

import pytest

from pyjsb_whirl.core.errors import UserError
from pyjsb_whirl.jsb.model_files import model_files
from pyjsb_whirl.jsb.paths import ROOT
from pyjsb_whirl.study import store
from pyjsb_whirl.study import sweep as sw
from pyjsb_whirl.study.config import build_config

from test_sweep import SETS, SPEEDS, fake_summary, must_not_run


def sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def root(tmp_path):
    """A private copy of the JSBSim root (aircraft, engines, systems)."""
    r = tmp_path / "root"
    for sub in ("aircraft", "engine", "systems"):
        shutil.copytree(ROOT / sub, r / sub)
    return r


def cfg_at(root, *sets):
    return build_config(sets=[*SETS, *sets], root=root)


# ---------------------------------------------------------------- resume key


def test_model_files_are_the_aircraft_its_engines_thrusters_and_system(root):
    names = sorted(p.relative_to(root).as_posix() for p in model_files(root, "whirl12"))
    assert names == ["aircraft/whirl12/whirl12.xml", "engine/whirl12_motor.xml", "engine/whirl12_thrust.xml",
                     "systems/whirl-suppression.xml"]


@pytest.mark.parametrize("rel", ["aircraft/whirl12/whirl12.xml", "engine/whirl12_motor.xml",
                                 "engine/whirl12_thrust.xml", "systems/whirl-suppression.xml"])
def test_a_changed_xml_changes_the_key_and_its_rows_run_again(root, tmp_path, rel):
    out = tmp_path / "out"
    sw.sweep(cfg_at(root), SPEEDS, ["off"], out, progress=False, case_runner=fake_summary)
    before = sw.config_hash(cfg_at(root))
    f = root / rel
    f.write_text(f.read_text() + "\n<!-- edited -->\n")
    after = sw.config_hash(cfg_at(root))
    assert after != before
    df = sw.sweep(cfg_at(root), SPEEDS, ["off"], out, progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 3 and df.attrs["sweep"]["n_skipped"] == 0
    assert set(df.config_hash) == {after}


def test_a_file_the_run_does_not_load_leaves_the_key(root):
    before = sw.config_hash(cfg_at(root))
    (root / "aircraft" / "whirl12" / "NOTES.md").write_text("edited")
    reset = root / "aircraft" / "whirl12" / "reset_v50.xml"      # speed runs set their own IC
    reset.write_text(reset.read_text() + "<!-- edited -->")
    assert sw.config_hash(cfg_at(root)) == before


def test_the_same_files_elsewhere_give_the_same_key(root):
    assert sw.config_hash(cfg_at(root)) == sw.config_hash(build_config(sets=SETS))


def test_the_package_versions_are_in_the_key(monkeypatch):
    before = sw.config_hash(build_config(sets=SETS))
    monkeypatch.setattr(store, "package_versions", lambda: {"pyjsb_whirl": "9.9", "jsbsim": "1.3.3"})
    assert sw.config_hash(build_config(sets=SETS)) != before


@pytest.mark.parametrize("sets", [["k_theta=7"], ["flow=aircraft"], ["dt=0.002"], ["k.rudder.left-psi-dot=0.1"],
                                  ["sensor.lag-s=0.01"]])
def test_parameters_options_and_settings_are_in_the_key(sets):
    assert sw.config_hash(build_config(sets=SETS + sets)) != sw.config_hash(build_config(sets=SETS))


# ---------------------------------------------------------------- torn and corrupt rows


@pytest.fixture
def good(tmp_path):
    """A finished sweep file, and its bytes."""
    cfg = build_config(sets=SETS)
    sw.sweep(cfg, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    return cfg, tmp_path / "sweep.csv", (tmp_path / "sweep.csv").read_bytes()


@pytest.mark.parametrize("cut", [3, 8, 15])        # characters cut from the end of the last row's hash
def test_row_torn_inside_its_hash_is_dropped_and_rerun(good, cut):
    cfg, path, data = good
    lines = data.decode().splitlines(True)
    last = lines[-1].rstrip("\n")
    path.write_text("".join(lines[:-1]) + last[:-cut])                  # killed mid-write: no newline
    ran = []

    def counting(case_cfg, speed):
        ran.append(speed)
        return fake_summary(case_cfg, speed)

    df = sw.sweep(cfg, SPEEDS, ["off"], path.parent, progress=False, case_runner=counting)
    assert ran == [SPEEDS[-1]] and len(df) == 3
    assert path.read_bytes() == data


def test_a_short_hash_with_its_newline_is_dropped_too(good):
    cfg, path, data = good
    lines = data.decode().splitlines(True)
    path.write_text("".join(lines) + lines[-1][:-6] + "\n")          # a row whose hash lost 5 digits
    sw.sweep(cfg, SPEEDS, ["off"], path.parent, progress=False, case_runner=must_not_run)
    assert path.read_bytes() == data


def test_corrupt_rows_are_dropped_with_one_note_and_rerun(good, capsys):
    cfg, path, data = good
    lines = data.splitlines(True)
    path.write_bytes(lines[0] + lines[1] + b"\xff\xfe garbage \x00\n" + lines[3] + b"38,off,x,y\n")
    df = sw.sweep(cfg, SPEEDS, ["off"], path.parent, progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 1 and path.read_bytes() == data
    err = capsys.readouterr().err.splitlines()
    assert err == [f"pyjsb-whirl: note: dropped 2 unreadable rows of {path}; their cases run again"]


def test_an_unreadable_header_is_moved_aside_and_the_sweep_starts_afresh(good, capsys):
    cfg, path, data = good
    junk = b"\x89\xff\xfe\x00binary junk\n" + data
    path.write_bytes(junk)
    df = sw.sweep(cfg, SPEEDS, ["off"], path.parent, progress=False, case_runner=fake_summary)
    assert df.attrs["sweep"]["n_done"] == 3 and path.read_bytes() == data
    assert (path.parent / "sweep.csv.corrupt").read_bytes() == junk
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "was corrupt" in err[0] and "sweep.csv.corrupt" in err[0]
    path.write_bytes(b"\xff" * 10)                                    # a second time: a second name
    sw.sweep(cfg, SPEEDS, ["off"], path.parent, progress=False, case_runner=fake_summary)
    assert (path.parent / "sweep.csv.corrupt.1").read_bytes() == b"\xff" * 10
    assert (path.parent / "sweep.csv.corrupt").read_bytes() == junk


def test_another_commands_file_is_refused_and_kept(tmp_path):
    log = tmp_path / "sweep.csv"
    log.write_text("time_s,speed_mps\n0,38\n")
    with pytest.raises(UserError, match="not a sweep file of this version"):
        sw.sweep(build_config(sets=SETS), SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    assert log.read_text() == "time_s,speed_mps\n0,38\n"


# ---------------------------------------------------------------- the lock


def test_a_held_folder_is_refused_naming_the_holder(tmp_path):
    import os
    probe = [sys.executable, "-c", "from pyjsb_whirl.study.store import FolderLock\n"
             f"try:\n    FolderLock({str(tmp_path)!r})\nexcept ValueError as e:\n    print(e)"]
    with store.FolderLock(tmp_path):
        out = subprocess.run(probe, capture_output=True, text=True, check=True).stdout
    assert out == (f"another sweep or reproduce (pid {os.getpid()}) is writing into {tmp_path}; "
                   "wait for it to finish or choose another --out\n")
    assert subprocess.run(probe, capture_output=True, text=True, check=True).stdout == ""   # released


def test_the_lock_is_reentrant_in_one_process_and_released_by_the_last(tmp_path):
    a = store.FolderLock(tmp_path)
    b = store.FolderLock(tmp_path)
    b.release()
    probe = [sys.executable, "-c", f"from pyjsb_whirl.study.store import FolderLock; FolderLock({str(tmp_path)!r})"]
    assert subprocess.run(probe, capture_output=True).returncode != 0          # a still holds it
    a.release()
    assert subprocess.run(probe, capture_output=True).returncode == 0


def test_concurrent_sweeps_into_one_folder(tmp_path):
    """A second sweep into a folder in use is refused in one line; the first ends with the undisturbed file."""
    argv = [sys.executable, "-m", "pyjsb_whirl", "sweep", "--speeds", "36:40:0.5", "--control", "off",
            "--set", "t_end=2.5"]
    ref = subprocess.run(argv + ["--out", str(tmp_path / "ref")], capture_output=True, text=True, timeout=300)
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "shared"
    first = subprocess.Popen(argv + ["--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    csv, deadline = out / "sweep.csv", time.monotonic() + 120      # the first sweep is under way once a
    while time.monotonic() < deadline and first.poll() is None:      # case is in its file (no progress
        if csv.exists() and len(csv.read_text().splitlines()) >= 2:  # lines off a terminal)
            break
        time.sleep(0.02)
    assert first.poll() is None, "the first sweep ended before the second started"
    second = subprocess.run(argv + ["--out", str(out)], capture_output=True, text=True, timeout=120)
    assert second.returncode == 2 and second.stdout == ""
    assert second.stderr.splitlines() == [f"pyjsb-whirl: error: another sweep or reproduce (pid {first.pid}) "
                                          f"is writing into {out}; wait for it to finish or choose another --out"]
    rest = first.communicate(timeout=300)
    assert first.returncode == 0, rest[1]
    assert (out / "sweep.csv").read_bytes() == (tmp_path / "ref" / "sweep.csv").read_bytes()


def test_a_finished_sweep_leaves_no_lock_file(tmp_path, cfg_fast):
    sw.sweep(cfg_fast, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    assert not (tmp_path / store.LOCK_NAME).exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.csv", "sweep.csv.json"]


def test_a_failed_sweep_leaves_no_lock_file_either(tmp_path, cfg_fast):
    (tmp_path / "sweep.csv").write_text("not,a,sweep\n")
    with pytest.raises(UserError, match="not a sweep file"):
        sw.sweep(cfg_fast, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    assert not (tmp_path / store.LOCK_NAME).exists()


def test_the_lock_file_goes_with_the_last_holder_only(tmp_path):
    a = store.FolderLock(tmp_path)
    b = store.FolderLock(tmp_path)
    b.release()
    assert (tmp_path / store.LOCK_NAME).exists()            # a still holds it
    a.release()
    assert not (tmp_path / store.LOCK_NAME).exists()


def test_a_lock_taken_on_a_removed_file_is_taken_again(tmp_path, monkeypatch):
    """Another process opened the lock file just before its holder removed it: its flock then lands on a
    file nobody else opens; it must take the file at the path instead (else two sweeps would write)."""
    real_lock = store._lock
    calls = []

    def lock_after_removal(fd):
        if not calls:                            # the holder lets go between our open and our lock
            os.unlink(tmp_path / store.LOCK_NAME)
        calls.append(fd)
        real_lock(fd)

    monkeypatch.setattr(store, "_lock", lock_after_removal)
    lock = store.FolderLock(tmp_path)
    try:
        assert len(calls) == 2
        assert store._same_file(lock.fd, tmp_path / store.LOCK_NAME)
        probe = [sys.executable, "-c", f"from pyjsb_whirl.study.store import FolderLock; FolderLock({str(tmp_path)!r})"]
        assert subprocess.run(probe, capture_output=True).returncode != 0     # the lock at the path is held
    finally:
        lock.release()


@pytest.fixture
def cfg_fast():
    return build_config(sets=SETS)


def test_the_metadata_gives_every_columns_unit_and_the_configuration(tmp_path, cfg_fast):
    sw.sweep(cfg_fast, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    doc = json.loads((tmp_path / "sweep.csv.json").read_text())
    assert doc["format"] == "pyjsb_whirl sweep metadata" and doc["file"] == "sweep.csv"
    assert list(doc["units"]) == sw.COLUMNS
    assert {c: doc["units"][c] for c in ("speed_mps", "zeta", "zeta_symmetric_pencil", "frequency_antisymmetric_rad_s",
                                         "peak_theta_deg", "peak_rudder_rate_deg_s", "settling_time_s",
                                         "growth_rate_1_s", "aileron_rate_limited_fraction", "control", "status")} == {
        "speed_mps": "m/s", "zeta": "1", "zeta_symmetric_pencil": "1", "frequency_antisymmetric_rad_s": "rad/s",
        "peak_theta_deg": "deg", "peak_rudder_rate_deg_s": "deg/s", "settling_time_s": "s",
        "growth_rate_1_s": "1/s", "aileron_rate_limited_fraction": "1", "control": None, "status": None}
    assert all(doc["units"][c] is None for c in sw.TEXT_COLUMNS)
    assert all(doc["units"][c] for c in sw.COLUMNS if c not in sw.TEXT_COLUMNS)
    keys = set(pd_hashes(tmp_path))
    assert set(doc["configurations"]) == keys == {sw.config_hash(cfg_fast)}
    conf = dict(doc["configurations"][keys.pop()])
    assert conf.pop("root") == str(cfg_fast.root)
    assert store.key_of(conf) == sw.config_hash(cfg_fast)           # the key is the hash of what is written
    assert conf["options"]["t_end"] == 2.5 and "control" not in conf["options"]
    assert conf["nacelle"]["k_theta"] == cfg_fast.nacelle.k_theta
    assert "systems/whirl-suppression.xml" in conf["files"]


def pd_hashes(folder):
    import csv
    with open(folder / "sweep.csv", newline="") as fh:
        return {r["config_hash"] for r in csv.DictReader(fh)}


def test_the_metadata_keeps_every_configuration_with_rows(tmp_path, cfg_fast):
    other = build_config(sets=[*SETS, "k_theta=6.5"])
    sw.sweep(cfg_fast, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    sw.sweep(other, SPEEDS, ["off"], tmp_path, progress=False, case_runner=fake_summary)
    doc = json.loads((tmp_path / "sweep.csv.json").read_text())
    assert set(doc["configurations"]) == pd_hashes(tmp_path) == {sw.config_hash(cfg_fast), sw.config_hash(other)}
    assert doc["configurations"][sw.config_hash(other)]["nacelle"]["k_theta"] == 6.5


def test_another_file_in_the_metadatas_place_is_refused_before_any_run(tmp_path, cfg_fast):
    notes = tmp_path / "sweep.csv.json"
    notes.write_text('{"my": "notes"}\n')
    with pytest.raises(UserError, match="sweep.csv.json exists and is not a sweep metadata"):
        sw.sweep(cfg_fast, SPEEDS, ["off"], tmp_path, progress=False, case_runner=must_not_run)
    assert notes.read_text() == '{"my": "notes"}\n' and not (tmp_path / "sweep.csv").exists()

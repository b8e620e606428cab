"""A full disk: one line, exit status 2, earlier results untouched, no partial file left, the rerun resumes.

The disk is a small tmpfs mounted for the test (``mount -t tmpfs``: root or
CAP_SYS_ADMIN); where that cannot be done the tests are skipped, saying why.
"""
import errno
import hashlib
import os
import shutil
import subprocess

import pytest

from pyjsb_whirl.cli import main
from pyjsb_whirl.jsb.paths import ROOT
from pyjsb_whirl.study import sweep as sw

from test_sweep import fake_summary

SCRIPT = str(ROOT / "scripts" / "whirl12_v38.xml")
PAGE = 4096


@pytest.fixture
def disk(tmp_path):
    """A 4 MiB tmpfs at tmp_path/disk."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    if not shutil.which("mount"):
        pytest.skip("no mount command here to make a small full disk")
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(mnt)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs to fill (needs root or CAP_SYS_ADMIN): {proc.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def fill(disk, leave=0):
    """Fill ``disk`` up, then free ``leave`` bytes (whole pages)."""
    filler = disk / ".filler"
    fd = os.open(filler, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    try:
        while os.write(fd, bytes(PAGE)):
            pass
    except OSError as exc:
        assert exc.errno == errno.ENOSPC
    finally:
        os.close(fd)
    size = filler.stat().st_size
    os.truncate(filler, max(0, size - leave))
    return filler


def files_under(d):
    out = {}
    for dirpath, _, names in os.walk(d):
        for name in names:
            p = os.path.join(dirpath, name)
            if name not in (".filler", ".sweep.lock"):
                with open(p, "rb") as fh:
                    out[os.path.relpath(p, d)] = hashlib.sha256(fh.read()).hexdigest()
    return out


def test_flight_log_on_a_full_disk(disk, capfd):
    log = disk / "log.csv"
    assert main(["run", SCRIPT, "--csv", str(log)]) == 0
    capfd.readouterr()
    before = files_under(disk)
    fill(disk)
    code = main(["run", SCRIPT, "--control", "on", "--csv", str(log)])
    out, err = capfd.readouterr()
    assert code == 2 and out == ""
    assert err.splitlines() == [f"pyjsb-whirl: error: cannot write {log}: No space left on device"]
    assert files_under(disk) == before                      # the earlier log as it was, no temporary file


def big_reason(cfg, speed):
    """fake_summary with a 1.5 kB reason: a few rows fill a page."""
    return {**fake_summary(cfg, speed), "reason": "r" * 1500}


@pytest.mark.parametrize("runner, when", [(big_reason, "appending a row"), (fake_summary, "the final rewrite")])
def test_sweep_on_a_full_disk_keeps_its_rows_and_resumes(disk, tmp_path, capfd, monkeypatch, runner, when):
    monkeypatch.setattr(sw, "_default_runner", runner)
    argv = ["sweep", "--speeds", "36:40:0.5", "--set", "t_end=2.5", "--json"]
    undisturbed = tmp_path / "undisturbed"
    assert main([*argv, "--out", str(undisturbed)]) == 0
    earlier = disk / "earlier"
    assert main([*argv, "--control", "off", "--out", str(earlier)]) == 0
    capfd.readouterr()
    before = files_under(earlier)
    out_dir = disk / "new"
    out_dir.mkdir()
    meta_pages = -(-(undisturbed / "sweep.csv.json").stat().st_size // PAGE)
    filler = fill(disk, leave=(2 + meta_pages) * PAGE)    # a page for the lock file, the metadata's, one for the rows
    code = main([*argv, "--out", str(out_dir)])
    out, err = capfd.readouterr()
    assert code == 2 and out == "" and "Traceback" not in err, err
    assert err.splitlines()[-1].startswith(f"pyjsb-whirl: error: cannot write {out_dir / 'sweep.csv'}: "
                                           f"No space left on device"), when
    assert files_under(earlier) == before
    assert not [p for p in out_dir.iterdir() if p.name.endswith(".part")]
    kept = (out_dir / "sweep.csv").read_bytes()
    rows = [line for line in kept.decode().splitlines(True)[1:] if line.endswith("\n")]
    assert rows and all(line in undisturbed.joinpath("sweep.csv").read_text() for line in rows)
    filler.unlink()                                         # space again: the rerun resumes
    assert main([*argv, "--out", str(out_dir)]) == 0
    done = __import__("json").loads(capfd.readouterr().out)
    assert done["n_skipped"] == len(rows) and done["n_done"] == 18 - len(rows)
    assert (out_dir / "sweep.csv").read_bytes() == (undisturbed / "sweep.csv").read_bytes()

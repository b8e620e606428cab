"""Safe outputs: atomic, never over an input, a non-regular file or another kind of file; no leftovers."""
import os

import pytest

from pyjsb_whirl.core import outputs
from pyjsb_whirl.core.errors import UserError

LOG = outputs.starts_with("flight log", b"time_s,")


def leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".part"))


def test_replaces_a_file_of_its_kind_atomically(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("time_s,x\n0,1\n")
    outputs.write_text(path, "time_s,x\n0,2\n", LOG)
    assert path.read_text() == "time_s,x\n0,2\n" and leftovers(tmp_path) == []


def test_new_file_gets_the_umask_mode(tmp_path):
    path = outputs.write_text(tmp_path / "new.csv", "time_s\n", LOG)
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_failure_inside_the_block_keeps_the_old_file_and_removes_the_part(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("time_s,x\nold\n")
    with pytest.raises(UserError, match=f"cannot write {path}: No space left"):
        with outputs.atomic_output(path, LOG) as fh:
            fh.write("time_s,x\nhalf")
            raise OSError(28, "No space left on device")
    assert path.read_text() == "time_s,x\nold\n" and leftovers(tmp_path) == []


def test_interrupt_inside_the_block_removes_the_part(tmp_path):
    path = tmp_path / "log.csv"
    with pytest.raises(KeyboardInterrupt):
        with outputs.atomic_output(path, LOG) as fh:
            fh.write("time_s\n")
            raise KeyboardInterrupt
    assert not path.exists() and leftovers(tmp_path) == []


@pytest.mark.parametrize("make, words", [
    (lambda d: (d / "s.xml").write_text("<runscript/>"), "is not a flight log"),
    (lambda d: (d / "s.xml").mkdir(), "is a folder"),
    (lambda d: os.mkfifo(d / "s.xml"), "is not a regular file"),
    (lambda d: ((d / "real").write_text("time_s\n"), (d / "s.xml").symlink_to(d / "real")), "symbolic link"),
])
def test_refused_targets_are_left_alone(tmp_path, make, words):
    make(tmp_path)
    target = tmp_path / "s.xml"
    before = os.lstat(target)
    with pytest.raises(UserError, match=words):
        outputs.write_text(target, "time_s\n", LOG)
    after = os.lstat(target)
    assert (before.st_ino, before.st_mtime_ns, before.st_size) == (after.st_ino, after.st_mtime_ns, after.st_size)
    assert leftovers(tmp_path) == []


def test_an_input_is_never_replaced_even_of_the_same_kind(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("time_s\n1\n")
    with pytest.raises(UserError, match="is an input of this command"):
        outputs.write_text(path, "time_s\n2\n", LOG, inputs=[tmp_path / "." / "log.csv"])
    assert path.read_text() == "time_s\n1\n"


def test_an_empty_file_may_be_replaced(tmp_path):
    path = tmp_path / "log.csv"
    path.touch()
    outputs.write_text(path, "time_s\n", LOG)
    assert path.read_text() == "time_s\n"


def test_missing_folder(tmp_path):
    with pytest.raises(UserError, match="folder .* does not exist"):
        outputs.write_text(tmp_path / "no" / "log.csv", "time_s\n", LOG)


def test_reproduce_may_rewrite_its_own_outputs_and_nothing_else(tmp_path):
    from pyjsb_whirl.study.reproduce import check_outputs
    from pyjsb_whirl.study.sweep import COLUMNS
    (tmp_path / "sweep.csv").write_text(",".join(COLUMNS) + "\n")
    (tmp_path / "summary.json").write_text('{\n  "open_loop_critical_speed_mps": 38.1\n}\n')
    (tmp_path / "summary.md").write_text("# pyjsb_whirl: this model beside the paper\n")
    (tmp_path / "figure11.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(8))
    (tmp_path / "notes.png").write_text("not a figure of ours, not ours to check")
    check_outputs(tmp_path)
    (tmp_path / "response_50.png").write_text("a text file")
    with pytest.raises(UserError, match="response_50.png exists and is not a PNG figure"):
        check_outputs(tmp_path)

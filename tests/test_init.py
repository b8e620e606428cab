"""``pyjsb-whirl init DIR``: a copy of the JSBSim root to start a variant from, run with ``--root DIR``."""
import json
import os
import shutil
import stat

import pytest

from pyjsb_whirl.cli import main
from pyjsb_whirl.jsb import paths
from pyjsb_whirl.jsb.paths import ROOT, root_files


def call(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_init_copies_every_folder_of_the_root(tmp_path, capsys):
    dest = tmp_path / "variant"
    code, out, err = call(["init", dest, "--json"], capsys)
    assert code == 0 and err == ""
    doc = json.loads(out)
    files = root_files(ROOT)
    assert doc["files"] == [f.as_posix() for f in files] and doc["root"] == str(dest.resolve())
    assert {f.parts[0] for f in files} == {"aircraft", "engine", "systems", "scripts", "data_output"}
    assert sorted(p.relative_to(dest) for p in dest.rglob("*") if p.is_file()) == sorted(files)
    for f in files:
        assert (dest / f).read_bytes() == (ROOT / f).read_bytes(), f
    assert "data_output/whirl12_output.xml" in doc["files"] and "aircraft/whirl12/whirl12.xml" in doc["files"]
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


def test_init_into_an_empty_folder_and_its_text(tmp_path, capsys):
    dest = tmp_path / "empty"
    dest.mkdir()
    code, out, _ = call(["init", dest], capsys)
    assert code == 0
    assert out.splitlines()[-1] == f"run it: pyjsb-whirl run {dest / 'scripts' / 'whirl12_v38.xml'} --root {dest}"
    assert (dest / "scripts" / "whirl12_v38.xml").is_file()


@pytest.mark.parametrize("what", ["non-empty folder", "file", "empty path", "link"])
def test_init_refuses(tmp_path, capsys, what):
    target = tmp_path / "t"
    if what == "non-empty folder":
        target.mkdir()
        (target / "mine.txt").write_text("keep")
        expected = f"{target} exists and is not empty"
    elif what == "file":
        target.write_text("keep")
        expected = f"{target} exists and is not a folder"
    elif what == "link":
        (tmp_path / "real").mkdir()
        target.symlink_to(tmp_path / "real")
        expected = f"{target} is a symbolic link"
    else:
        target = ""
        expected = "argument DIR: empty value"          # the CLI refuses an empty value to any option
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code, out, err = call(["init", target], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"pyjsb-whirl: error: {expected}"), err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_a_failed_copy_leaves_nothing(tmp_path, capsys, monkeypatch):
    real = shutil.copyfile
    done = []

    def full_disk_at_the_fifth(src, dst):
        if len(done) == 4:
            raise OSError(28, "No space left on device")
        done.append(dst)
        return real(src, dst)

    monkeypatch.setattr(paths.shutil, "copyfile", full_disk_at_the_fifth)
    dest = tmp_path / "variant"
    code, _, err = call(["init", dest], capsys)
    assert code == 2 and err == f"pyjsb-whirl: error: cannot create {dest}: No space left on device\n"
    assert list(tmp_path.iterdir()) == []


def test_the_copy_is_writable_when_the_installed_root_is_not(tmp_path, capsys):
    ro = tmp_path / "installed"
    for d in paths.JSBSIM_DIRS:
        shutil.copytree(ROOT / d, ro / d)
    for p in sorted(ro.rglob("*"), reverse=True):
        p.chmod(0o555 if p.is_dir() else 0o444)
    try:
        dest = tmp_path / "variant"
        assert call(["init", dest, "--root", ro], capsys)[0] == 0
        for p in [dest, *dest.rglob("*")]:
            assert os.stat(p).st_mode & stat.S_IWUSR, p
    finally:
        for p in ro.rglob("*"):
            p.chmod(0o755 if p.is_dir() else 0o644)


def log_meta(argv, log, capsys):
    code, out, err = call([*argv, "--csv", log, "--json"], capsys)
    assert code == 0, err
    return json.loads(out), json.loads(log.with_name(log.name + ".json").read_text())


def test_the_variant_runs_on_its_own_root_and_its_edits_count(tmp_path, capsys):
    dest = tmp_path / "variant"
    assert call(["init", dest], capsys)[0] == 0
    script = dest / "scripts" / "whirl12_v38.xml"
    base, base_meta = log_meta(["run", ROOT / "scripts" / "whirl12_v38.xml"], tmp_path / "shipped.csv", capsys)
    copy, copy_meta = log_meta(["run", script, "--root", dest], tmp_path / "copy.csv", capsys)
    assert copy_meta["root"] == str(dest.resolve()) and copy_meta["script"] == str(script.resolve())
    assert copy_meta["xml_sha256"] == base_meta["xml_sha256"]           # the same files: the same run
    assert copy["trim"] == base["trim"]

    aircraft = dest / "aircraft" / "whirl12" / "whirl12.xml"
    text = aircraft.read_text()
    assert '<emptywt unit="KG"> 11.1 </emptywt>' in text
    aircraft.write_text(text.replace('<emptywt unit="KG"> 11.1 </emptywt>', '<emptywt unit="KG"> 13.1 </emptywt>'))
    edited, edited_meta = log_meta(["run", script, "--root", dest], tmp_path / "edited.csv", capsys)
    name = "aircraft/whirl12/whirl12.xml"
    assert edited_meta["xml_sha256"][name] != base_meta["xml_sha256"][name]
    assert {k: v for k, v in edited_meta["xml_sha256"].items() if k != name} == \
        {k: v for k, v in base_meta["xml_sha256"].items() if k != name}
    assert edited["trim"]["alpha_deg"] > base["trim"]["alpha_deg"] + 0.05       # 2 kg heavier: more lift needed

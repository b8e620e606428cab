"""A script named by its repository path runs from any folder: found in the working folder first, else in
the JSBSim root (``--root``, default the one the package ships)."""
import json
import shutil

import pytest

import pyjsb_whirl as pw
from pyjsb_whirl.cli import main
from pyjsb_whirl.jsb.fdm import find_script
from pyjsb_whirl.jsb.paths import ROOT, find_input


def short_copy(src, dst, end="2.0"):
    """``src`` with its run ending at ``end`` s (a script that is told apart by its duration)."""
    text = src.read_text()
    assert 'end="6.0"' in text
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_text(text.replace('end="6.0"', f'end="{end}"'))
    return dst


def run_json(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def test_run_finds_the_shipped_script_from_another_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    doc = run_json(["run", "scripts/whirl12_v38.xml", "--json"], capsys)
    assert doc["speed_mps"] == pytest.approx(38.0, abs=0.05) and doc["duration_s"] == pytest.approx(6.0)
    assert list(tmp_path.iterdir()) == []


def test_simulate_finds_the_shipped_script_from_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = pw.simulate(script="scripts/whirl12_v50.xml")
    assert log.attrs["speed_mps"] == pytest.approx(50.0, abs=0.05)
    assert log.attrs["meta"]["script"] == str(ROOT / "scripts" / "whirl12_v50.xml")


def test_a_script_in_the_working_folder_wins(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    short_copy(ROOT / "scripts" / "whirl12_v38.xml", tmp_path / "scripts" / "whirl12_v38.xml")
    assert find_script("scripts/whirl12_v38.xml") == tmp_path / "scripts" / "whirl12_v38.xml"
    doc = run_json(["run", "scripts/whirl12_v38.xml", "--json"], capsys)
    assert doc["duration_s"] == pytest.approx(2.0)


def test_the_root_given_is_searched_not_the_shipped_one(tmp_path, monkeypatch, capsys):
    other = tmp_path / "other"
    for d in ("aircraft", "engine", "systems"):
        shutil.copytree(ROOT / d, other / d)
    short_copy(ROOT / "scripts" / "whirl12_v38.xml", other / "scripts" / "whirl12_v38.xml", end="1.5")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert find_input("scripts/whirl12_v38.xml", other) == other / "scripts" / "whirl12_v38.xml"
    doc = run_json(["run", "scripts/whirl12_v38.xml", "--root", str(other), "--json"], capsys)
    assert doc["duration_s"] == pytest.approx(1.5)


def test_a_script_found_nowhere_names_both_places(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "scripts/whirl12_v99.xml"]) == 2
    err = capsys.readouterr().err
    assert err == (f"pyjsb-whirl: error: script not found: scripts/whirl12_v99.xml (neither in the working folder "
                   f"{tmp_path} nor in the JSBSim root {ROOT})\n")


def test_an_absolute_path_is_never_looked_up_elsewhere(tmp_path):
    missing = tmp_path / "scripts" / "whirl12_v38.xml"
    assert find_input(missing) == missing
    with pytest.raises(ValueError, match=f"script not found: {missing}$"):
        find_script(missing)


def test_run_help_says_where_scripts_are_found(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "in the working folder, else in the JSBSim root" in out

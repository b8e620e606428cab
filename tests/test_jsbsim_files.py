"""The JSBSim files follow stock JSBSim's conventions (``aircraft/c172x``) and run in stock JSBSim.

* Every engine, system, reset and script file opens with a ``<fileheader>``
  (author, file creation date, version, description), as JSBSim's own
  aircraft files do.
* The stock ``jsbsim`` command (jsbsim wheel) runs every script at its
  ``<run dt>`` when given the rate the script's note names, and
  ``data_output/whirl12_output.xml`` logs the whirl properties (the scripts
  declare the nacelle angles). The command needs that option: it hands
  JSBSim its own step (1/120 s) whenever it loads a script, which overrides
  ``<run dt>``; JSBSim itself honours ``<run dt>``.
* The declarations are inert for ``pyjsb-whirl run``: the same log without them.
* ``scripts/`` holds scripts only (a loop over ``scripts/*.xml`` runs each); the
  output directive lives in ``data_output/``, where JSBSim keeps its own.
"""
import csv
import datetime
import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim
import pytest

from pyjsb_whirl.cli import main

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((REPO / "scripts").glob("whirl12_v*.xml"))
OUTPUT_DIRECTIVE = REPO / "data_output" / "whirl12_output.xml"
#: what pyjsb-whirl writes each step, per nacelle (jsb/coupling.py SIGNAL_PROPERTIES), that the log must carry
WHIRL_PROPERTIES = [f"whirl/{side}/{q}" for side in ("left", "right")
                    for q in ("theta-rad", "psi-rad", "theta-dot-rad_sec", "psi-dot-rad_sec")]
#: engine, system and script files, and every aircraft folder's files (definition, resets)
HEADED = sorted([*(REPO / "engine").glob("*.xml"), *(REPO / "systems").glob("*.xml"),
                 *(REPO / "scripts").glob("*.xml"), *(REPO / "data_output").glob("*.xml"),
                 *(REPO / "aircraft").glob("*/*.xml")])


def test_the_file_list_is_not_empty():
    names = {p.name for p in HEADED}
    assert {"whirl12_motor.xml", "whirl-suppression.xml", "reset00.xml", "whirl12_v50.xml",
            "whirl12_output.xml"} <= names


@pytest.mark.parametrize("path", sorted((REPO / "scripts").glob("*.xml")), ids=lambda p: p.name)
def test_every_file_in_scripts_is_a_script(path):
    """A loop over ``scripts/*.xml`` meets scripts only; the output directive is an ``<output>`` file."""
    assert ET.parse(path).getroot().tag == "runscript", f"{path.name} is not a JSBSim script"


def test_the_output_directive_is_in_data_output():
    assert ET.parse(OUTPUT_DIRECTIVE).getroot().tag == "output"
    assert SCRIPTS and set(SCRIPTS) == set((REPO / "scripts").glob("*.xml"))


@pytest.mark.parametrize("path", HEADED, ids=lambda p: str(p.relative_to(REPO)))
def test_fileheader(path):
    root = ET.parse(path).getroot()
    header = root.find("fileheader")
    assert header is not None, f"{path.name}: no <fileheader>"
    assert root[0] is header, f"{path.name}: <fileheader> is not the first element"
    for tag in ("author", "filecreationdate", "version", "description"):
        el = header.find(tag)
        assert el is not None and (el.text or "").strip(), f"{path.name}: empty or missing <{tag}>"
    datetime.date.fromisoformat(header.findtext("filecreationdate").strip())


def run_dt(script: Path) -> float:
    return float(ET.parse(script).getroot().find("run").get("dt"))


def test_jsbsim_itself_takes_the_step_of_the_script(tmp_path):
    fdm = jsbsim.FGFDMExec(str(REPO), None)
    fdm.set_debug_level(0)
    fdm.set_output_path(str(tmp_path))
    assert fdm.load_script(str(SCRIPTS[0]))
    assert fdm.get_delta_t() == run_dt(SCRIPTS[0])


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_stock_jsbsim_runs_the_script_at_its_step_and_logs_the_whirl_properties(script, tmp_path):
    note = ET.parse(script).getroot().find("fileheader").findtext("note")
    rates = re.findall(r"--simulation-rate=([0-9.]+)", note)
    assert rates and all(float(r) == pytest.approx(1 / run_dt(script)) for r in rates), note
    exe = shutil.which("jsbsim") or str(Path(sys.executable).with_name("jsbsim"))
    proc = subprocess.run([exe, f"--root={REPO}", f"--script=scripts/{script.name}", f"--simulation-rate={rates[0]}",
                           f"--logdirectivefile={OUTPUT_DIRECTIVE.relative_to(REPO)}", f"--outputpath={tmp_path}",
                           "--nohighlight", "--end=1.5"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "No property by the name" not in proc.stdout, proc.stdout
    assert "Trim Results" in proc.stdout and "Trim Failed" not in proc.stdout
    name = ET.parse(OUTPUT_DIRECTIVE).getroot().get("name")
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]
    with open(tmp_path / name, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.removeprefix("/fdm/jsbsim/") for h in rows[0]]
    assert set(WHIRL_PROPERTIES) <= set(header)
    steps = sorted({float(r[header.index("simulation/dt")]) for r in rows[1:]})
    assert steps == [0.0, pytest.approx(run_dt(script))]          # 0 in the row written at load
    assert float(rows[-1][0]) == pytest.approx(1.5, abs=0.01)


def test_the_declarations_leave_pyjsb_whirl_run_unchanged(tmp_path, capsys):
    """A script without its property declarations gives the same flight log, and stdout is the JSON alone."""
    bare = tmp_path / "root"
    for d in ("aircraft", "engine", "systems", "scripts"):
        shutil.copytree(REPO / d, bare / d)
    script = bare / "scripts" / "whirl12_v50.xml"
    text, n = re.subn(r'\n *<property value="0"> whirl/[a-z]+/[a-z-]+ </property>', "", script.read_text())
    assert n == 4
    script.write_text(text)
    logs = []
    for root, path in ((REPO, REPO / "scripts" / script.name), (bare, script)):
        logs.append(tmp_path / f"{len(logs)}.csv")
        code = main(["run", str(path), "--root", str(root), "--control", "on", "--csv", str(logs[-1]), "--json"])
        out, err = capsys.readouterr()
        assert code == 0 and err == "", err
        json.loads(out)
    assert logs[0].read_bytes() == logs[1].read_bytes()

"""Bad input end to end: one line naming the problem, exit status 2, nothing written is damaged."""
import shutil
import socket
import subprocess
import sys

import pytest

from pyjsb_whirl.jsb.paths import ROOT

SCRIPT = str(ROOT / "scripts" / "whirl12_v38.xml")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "bad.toml").write_text("[nacelle\nk_theta = 1\n")
    (d / "table.toml").write_text("[wing]\nspan = 2\n")
    (d / "neg.toml").write_text("[nacelle]\nk_psi = -3.0\n")
    (d / "bad_script.xml").write_text("<runscript><use aircraft=")
    (d / "ufo.xml").write_text('<?xml version="1.0"?><runscript name="x"><use aircraft="ufo" initialize="r"/>'
                               '<run start="0" end="1" dt="0.0025"/></runscript>')
    root = d / "root"
    for sub in ("aircraft", "engine", "systems"):
        shutil.copytree(ROOT / sub, root / sub)
    ac = root / "aircraft" / "whirl12" / "whirl12.xml"
    ac.write_text(ac.read_text().replace("</metrics>", "</metrix>", 1))
    (d / "noroot").mkdir()
    (d / "a_file").write_text("x")
    out = d / "done"
    out.mkdir()
    (out / "sweep.csv").write_text("precious,rows\n1,2\n")
    return d


CASES = [
    # (id, argv with {d} for the temp folder, text expected in the message)
    ("unknown --set", ["flutter", "--set", "stiffness=3"], "unknown parameter 'stiffness'"),
    ("malformed --set", ["flutter", "--set", "k_theta"], "malformed --set"),
    ("non-numeric value", ["flutter", "--set", "radius=big"], "'radius' must be a number"),
    ("negative stiffness", ["flutter", "--set", "k_theta=-6"], "'k_theta' must not be negative"),
    ("zero radius", ["flutter", "--set", "radius=0"], "'radius' must be positive"),
    ("zero blades", ["flutter", "--set", "n_blades=0"], "'n_blades' must be positive"),
    ("negative inertia", ["flutter", "--set", "i_n=-1e-4"], "'i_n' must be positive"),
    ("NaN density", ["flutter", "--set", "rho=nan"], "'rho' must be finite"),
    ("inf rotor speed", ["flutter", "--set", "omega=inf"], "'omega' must be finite"),
    ("malformed TOML", ["flutter", "--params", "{d}/bad.toml"], "malformed TOML"),
    ("unknown TOML table", ["flutter", "--params", "{d}/table.toml"], "unknown table 'wing'"),
    ("negative value in TOML", ["flutter", "--params", "{d}/neg.toml"], "'k_psi' must not be negative"),
    ("missing TOML", ["flutter", "--params", "{d}/none.toml"], "parameter file not found"),
    ("missing script", ["run", "{d}/none.xml"], "script not found"),
    ("malformed script", ["run", "{d}/bad_script.xml"], "malformed XML in script"),
    ("unknown aircraft", ["run", "{d}/ufo.xml"], "unknown aircraft 'ufo'"),
    ("malformed aircraft XML", ["flutter", "--model", "coupled", "--root", "{d}/root"], "malformed XML"),
    ("not a JSBSim root", ["run", SCRIPT, "--root", "{d}/noroot"], "not a JSBSim root directory"),
    ("reversed speed range", ["sweep", "--speeds", "50:40:1", "--out", "{d}/done"], "speed"),
    ("empty speed list", ["sweep", "--speeds", "", "--out", "{d}/done"], "speed"),
    ("zero speed step", ["sweep", "--speeds", "40:50:0", "--out", "{d}/done"], "step"),
    ("untrimmable speed", ["sweep", "--speeds", "90:95:1", "--out", "{d}/done"], "30"),
    ("unwritable output folder", ["sweep", "--speeds", "40", "--out", "{d}/a_file/sub"], "{d}/a_file"),
    ("Dask that does not answer", ["sweep", "--speeds", "41", "--out", "{d}/dask_out", "--dask",
                                   "tcp://127.0.0.1:{port}"], "cannot reach Dask scheduler"),
    ("zero workers", ["sweep", "--speeds", "40", "--out", "{d}/done", "--workers", "0"], "workers"),
    ("unknown start method", ["sweep", "--speeds", "40", "--out", "{d}/done", "--workers", "2",
                              "--start-method", "thread"], "invalid choice: 'thread'"),
    ("unknown option value", ["run", SCRIPT, "--set", "flow=sideways"], "'flow' must be one of"),
    ("dt too coarse", ["flutter", "--model", "coupled", "--set", "dt=0.1"], "RK4 is stable up to"),
    ("bad control source", ["run", SCRIPT, "--set", "source=5"], "'source' must be 0 (left)"),
    ("unknown command", ["fly"], "invalid choice"),
    ("unwritable CSV", ["run", SCRIPT, "--csv", "{d}/a_file/log.csv"], "cannot write"),
]


@pytest.mark.parametrize("argv, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(files, argv, message):
    port = free_port()
    fill = lambda s: s.format(d=files, port=port)
    proc = subprocess.run([sys.executable, "-m", "pyjsb_whirl", *map(fill, argv)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert fill(message) in lines[0] and lines[0].startswith("pyjsb-whirl: error:")
    assert "Traceback" not in proc.stderr
    assert (files / "done" / "sweep.csv").read_text() == "precious,rows\n1,2\n"


def test_at_least_twenty_cases():
    assert len(CASES) >= 20

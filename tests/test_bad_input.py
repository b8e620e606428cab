"""Bad input end to end, every command: one line naming the problem, exit status 2, nothing already written changed.

Each case runs the CLI (in this process; a sample also as a real
subprocess) in a folder that holds earlier results - a finished sweep, a
flight log, a reproduce summary and figure - beside the inputs: scripts,
parameter files, JSBSim roots. Every file there is hashed (sha256) before
and after each case: a refused command may create nothing, leave nothing
behind and change nothing (the sweep's lock file aside: it holds only the
pid of the last sweep).
"""
import hashlib
import os
import shutil
import socket
import subprocess
import sys

import pytest

from pyjsb_whirl.cli import main
from pyjsb_whirl.jsb.paths import ROOT

SCRIPT = ROOT / "scripts" / "whirl12_v38.xml"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def script_variant(path, **subs):
    text = SCRIPT.read_text()
    for old, new in subs.values():
        assert old in text, old
        text = text.replace(old, new)
    path.write_text(text)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    # ---- earlier results, which no refused command may touch
    from pyjsb_whirl.study import sweep as sw
    from pyjsb_whirl.study.config import build_config
    from test_sweep import fake_summary
    sw.sweep(build_config(sets=["t_end=2.5"]), [36.0, 38.0], ["off", "on"], d / "done", progress=False,
             case_runner=fake_summary)
    assert main(["run", str(SCRIPT), "--csv", str(d / "log.csv")]) == 0
    (d / "summary.json").write_text('{"open_loop_critical_speed_mps": 38.1}\n')
    (d / "figure11.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(64))
    # ---- inputs
    toml = {"bad": "[nacelle\nk_theta = 1\n", "table": "[wing]\nspan = 2\n", "neg": "[nacelle]\nk_psi = -3.0\n",
            "scalar": "nacelle = 5\n", "array": "[[nacelle]]\nk_theta = 5\n", "gyro": "[run]\nrotor_gyro = 5\n",
            "booldt": "[run]\nt_end = true\n", "ctlfile": "[control]\nsensor.lag-s = 0.01\n", "ctlscalar": "[control]\naileron = 5\n",
            "ctldeep": "[control.aileron.kp]\nx = 1\n", "runtable": "[run]\ndt = 0.002\n"}
    for name, text in toml.items():
        (d / f"{name}.toml").write_text(text)
    toml2 = {"blades_true": "[nacelle]\nn_blades = true\n", "sense_true": "[nacelle]\nsense = true\n",
             "ctlbool": "[control]\nsensor-model = true\n",
             "deep": "[nacelle]\nk_theta = " + "[" * 100_000 + "]" * 100_000 + "\n",
             "bigint": "[nacelle]\nk_theta = " + "7" * 5000 + "\n"}
    for name, text in toml2.items():
        (d / f"{name}.toml").write_text(text)
    (d / "latin1.toml").write_bytes(b"[nacelle]\nk_theta = 6 # \xe9t\xe9\n")
    (d / "toml_dir.toml").mkdir()
    (d / "bad_script.xml").write_text("<runscript><use aircraft=")
    (d / "ufo.xml").write_text('<?xml version="1.0"?><runscript name="x"><use aircraft="ufo" initialize="r"/>'
                               '<run start="0" end="1" dt="0.0025"/></runscript>')
    script_variant(d / "endless.xml", end=('end="6.0"', 'end="1e12"'))
    script_variant(d / "inf_end.xml", end=('end="6.0"', 'end="inf"'))
    script_variant(d / "coarse.xml", dt=('dt="0.0025"', 'dt="0.1"'))
    script_variant(d / "no_prop.xml", ev=('<set name="fcs/elevator-doublet-deg" value="0.25"/>',
                                          '<set name="no/such-property" value="0.25"/>'))
    script_variant(d / "no_reset.xml", init=('initialize="reset_v38"', 'initialize="reset_nowhere"'))
    script_variant(d / "bad_test.xml", cond=("<condition>simulation/sim-time-sec ge 1.0</condition>",
                                             "<condition>simulation/sim-time-sec ge 1.0 AND x gt 1</condition>"))
    (d / "script_dir.xml").mkdir()
    shutil.copy(SCRIPT, d / "mine.xml")
    root = d / "root"
    for sub in ("aircraft", "engine", "systems"):
        shutil.copytree(ROOT / sub, root / sub)
    ac = root / "aircraft" / "whirl12" / "whirl12.xml"
    ac.write_text(ac.read_text().replace("</metrics>", "</metrix>", 1))
    for name, cut in (("one_site_root", ("hub-right", "pivot-right")), ("no_hub_root", ("hub-right",))):
        r = d / name                       # the right nacelle's reactions taken out (force and moment, or the force)
        for sub in ("aircraft", "engine", "systems"):
            shutil.copytree(ROOT / sub, r / sub)
        ac = r / "aircraft" / "whirl12" / "whirl12.xml"
        text = ac.read_text()
        for reaction in cut:
            kind = "force" if reaction.startswith("hub") else "moment"
            start = text.index(f'<{kind} name="{reaction}"')
            text = text[:start] + text[text.index(f"</{kind}>", start) + len(f"</{kind}>"):]
        ac.write_text(text)
    (d / "map_taken").mkdir()
    (d / "map_taken" / "stability_map.json").write_text("my map notes\n")      # not a map document
    (d / "plot_taken").mkdir()
    (d / "plot_taken" / "loops.png").write_text("my loop notes\n")           # one of linear --plot's figures
    linked = d / "linked_root"
    for sub in ("aircraft", "engine"):
        shutil.copytree(ROOT / sub, linked / sub)
    (linked / "systems").symlink_to(ROOT / "systems")           # tune would write the package's own file
    (d / "noroot").mkdir()
    (d / "a_file").write_text("x")
    os.mkfifo(d / "fifo.csv")
    (d / "link.csv").symlink_to(d / "log.csv")
    (d / "csv_dir").mkdir()
    (d / "foreign").mkdir()
    (d / "foreign" / "sweep.csv").write_text("time_s,speed_mps\n0,38\n")      # a flight log named sweep.csv
    (d / "dir_sweep" / "sweep.csv").mkdir(parents=True)
    (d / "rep_out").mkdir()
    (d / "rep_out" / "summary.md").write_text("my own notes\n")                 # not a reproduce summary
    return d


def tree(d):
    """sha256 of every file under ``d`` (links and FIFOs by what they are), the lock files aside."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(d):
        for name in dirnames + filenames:
            p = os.path.join(dirpath, name)
            rel = os.path.relpath(p, d)
            if name == ".sweep.lock":
                continue
            if os.path.islink(p):
                out[rel] = "link:" + os.readlink(p)
            elif os.path.isdir(p):
                out[rel] = "dir"
            elif not os.path.isfile(p):
                out[rel] = "special"
            else:
                with open(p, "rb") as fh:
                    out[rel] = hashlib.sha256(fh.read()).hexdigest()
    return out


S = str(SCRIPT)
SW = ["sweep", "--out", "{d}/done", "--control", "off"]
CASES = [
    # (id, argv with {d} the folder and {port} a free port, text expected in the one line)
    # ---- flutter: parameters and --set
    ("unknown --set", ["flutter", "--set", "stiffness=3"], "unknown parameter 'stiffness'"),
    ("malformed --set", ["flutter", "--set", "k_theta"], "malformed --set"),
    ("non-numeric value", ["flutter", "--set", "radius=big"], "'radius' must be a number"),
    ("negative stiffness", ["flutter", "--set", "k_theta=-6"], "'k_theta' must not be negative"),
    ("zero radius", ["flutter", "--set", "radius=0"], "'radius' must be positive"),
    ("zero blades", ["flutter", "--set", "n_blades=0"], "'n_blades' must be positive"),
    ("10^23 blades", ["flutter", "--set", "n_blades=99999999999999999999999"],
     "'n_blades' must be a whole number from 1 to 12, got 1e+23"),
    ("13 blades", ["flutter", "--set", "n_blades=13"], "'n_blades' must be a whole number from 1 to 12"),
    ("negative inertia", ["flutter", "--set", "i_n=-1e-4"], "'i_n' must be positive"),
    ("NaN density", ["flutter", "--set", "rho=nan"], "'rho' must be finite"),
    ("inf rotor speed", ["flutter", "--set", "omega=inf"], "'omega' must be finite"),
    ("pivot ratio 1e308", ["flutter", "--set", "pivot_ratio=1e308"], "not finite with pivot_ratio=1e+308"),
    ("rotor speed 1e300", ["flutter", "--set", "omega=1e300"], "not finite with omega=1e+300"),
    ("stiffness 1e308", ["flutter", "--set", "k_theta=1e308"], "not finite with k_theta=1e+308"),
    ("tiny radius", ["flutter", "--set", "radius=1e-300"], "not finite with radius=1e-300"),
    ("unknown model", ["flutter", "--model", "banana"], "unknown model 'banana'"),
    ("bad match speed", ["flutter", "--match-speed", "nan"], "--match-speed must be a positive speed"),
    # ---- flutter: settings the isolated model cannot honour
    ("run option on isolated", ["flutter", "--set", "dt=0.001"], "--set dt is not used by flutter --model isolated"),
    ("gain on isolated", ["flutter", "--set", "aileron.kp=1"], "--set aileron.kp is not used by flutter --model"),
    ("--control on isolated", ["flutter", "--control", "on"], "--control is not used by flutter --model isolated"),
    ("--tol on isolated", ["flutter", "--tol", "0.1"], "--tol is not used by flutter --model isolated"),
    ("[run] table on isolated", ["flutter", "--params", "{d}/runtable.toml"],
     "[run] dt in {d}/runtable.toml is not used by flutter --model isolated"),
    ("--match-speed on coupled", ["flutter", "--model", "coupled", "--match-speed", "50"],
     "--match-speed is not used by flutter --model coupled"),
    # ---- settings of the controller structure not in force (the FCS runs one at a time)
    ("PID gain under per-side", ["run", S, "--control", "on", "--set", "aileron.kp=-5"],
     "--set aileron.kp is not used by the per-side controller structure (the default)"),
    ("derivative filter under per-side", ["flutter", "--model", "coupled", "--set", "derivative-filter-rad_s=50"],
     "--set derivative-filter-rad_s is not used by the per-side controller structure (the default)"),
    ("matrix gain under paper", SW + ["--speeds", "40", "--set", "structure=paper", "--set", "k.rudder.left-psi=1"],
     "--set k.rudder.left-psi is not used by the paper's controller structure (chosen)"),
    ("elevator under paper", ["linear", "--set", "structure=paper", "--set", "surfaces=aileron,rudder,elevator"],
     "--set surfaces is not used by the paper's controller structure (chosen)"),
    ("per-side gain to tune", ["tune", "--set", "per-side.rolloff-s=0.01"],
     "--set per-side.rolloff-s is not used by the paper's controller structure"),
    # ---- parameter files
    ("malformed TOML", ["flutter", "--params", "{d}/bad.toml"], "malformed TOML"),
    ("unknown TOML table", ["flutter", "--params", "{d}/table.toml"], "unknown table 'wing'"),
    ("negative value in TOML", ["flutter", "--params", "{d}/neg.toml"], "'k_psi' must not be negative"),
    ("missing TOML", ["flutter", "--params", "{d}/none.toml"], "parameter file not found"),
    ("TOML scalar for a table", ["flutter", "--params", "{d}/scalar.toml"], "'nacelle' must be a table"),
    ("TOML array of tables", ["flutter", "--params", "{d}/array.toml"], "'nacelle' must be a table"),
    ("TOML not UTF-8", ["flutter", "--params", "{d}/latin1.toml"], "is not UTF-8 text (byte 0xe9"),
    ("TOML is a folder", ["flutter", "--params", "{d}/toml_dir.toml"], "is not a regular file"),
    ("TOML is a device", ["flutter", "--params", "/dev/zero"], "/dev/zero is not a regular file"),
    ("TOML boolean option as 5", ["flutter", "--model", "coupled", "--params", "{d}/gyro.toml"],
     "'rotor_gyro' must be true or false, got 5"),
    ("TOML number option as true", ["flutter", "--model", "coupled", "--params", "{d}/booldt.toml"],
     "'t_end' must be a number, got True"),
    ("TOML control scalar", ["flutter", "--model", "coupled", "--params", "{d}/ctlscalar.toml"],
     "unknown control setting 'aileron'"),
    ("TOML blades as true", ["flutter", "--params", "{d}/blades_true.toml"], "'n_blades' must be a number, got True"),
    ("TOML sense as true", ["flutter", "--params", "{d}/sense_true.toml"], "'sense' must be a number, got True"),
    ("TOML control setting as true", ["flutter", "--model", "coupled", "--control", "on", "--params",
                                      "{d}/ctlbool.toml"], "control setting 'sensor-model' must be a number, got True"),
    ("TOML nested 100000 deep", ["flutter", "--params", "{d}/deep.toml"], "nests arrays or tables too deep"),
    ("TOML integer of 5000 digits", ["flutter", "--params", "{d}/bigint.toml"],
     "a value cannot be read: Exceeds the limit (4300 digits)"),
    ("TOML control too deep", ["flutter", "--model", "coupled", "--params", "{d}/ctldeep.toml"],
     "control setting 'aileron.kp' must be a number, got {{'x': 1}}"),
    # ---- flutter --model coupled: options and numbers
    ("malformed aircraft XML", ["flutter", "--model", "coupled", "--root", "{d}/root"], "malformed XML"),
    ("aircraft with one nacelle site", ["run", S, "--root", "{d}/one_site_root"],
     "nacelle site 'left' at y = -14.1732 in has no mirror site: no force 'hub-NAME' with its moment 'pivot-NAME' "
     "at y = 14.1732 in (engine 1's thruster is there)"),
    ("aircraft moment without its force", ["linear", "--speeds", "38,39", "--root", "{d}/no_hub_root"],
     "aircraft: moment 'pivot-right' has no force 'hub-right'"),
    ("dt too coarse", ["flutter", "--model", "coupled", "--set", "dt=0.1"], "RK4 is stable up to"),
    ("dt 1e-9", ["flutter", "--model", "coupled", "--set", "dt=1e-9"], "a log of 2.79 TiB; more than the"),
    ("endless run", ["flutter", "--model", "coupled", "--set", "t_end=1e300"], "steps, a log of"),
    ("--tol 0", ["flutter", "--model", "coupled", "--tol", "0"], "--tol must be a finite bracket width"),
    ("--dt-levels 9", ["flutter", "--model", "coupled", "--dt-levels", "9"], "--dt-levels must be a whole number"),
    ("--dt-levels on isolated", ["flutter", "--model", "isolated", "--dt-levels", "1"],
     "--dt-levels is not used by flutter --model isolated"),
    ("--identification on isolated", ["flutter", "--model", "isolated", "--identification", "modal-filter"],
     "--identification is not used by flutter --model isolated"),
    ("--identification unknown", ["flutter", "--model", "coupled", "--identification", "eyeball"],
     "argument --identification: invalid choice: 'eyeball'"),
    ("--tol nan", ["flutter", "--model", "coupled", "--tol", "nan"], "--tol must be a finite bracket width"),
    ("altitude far below ground", ["flutter", "--model", "coupled", "--set", "altitude_m=-1e6"],
     "'altitude_m' must be between 1 and 20000 m"),
    ("huge doublet", ["flutter", "--model", "coupled", "--set", "doublet_deg=1e300"], "'doublet_deg' must be within"),
    ("doublet shorter than a step", ["flutter", "--model", "coupled", "--set", "doublet_step_s=1e-9"],
     "shorter than one step"),
    ("doublet after the run's end", ["flutter", "--model", "coupled", "--set", "doublet_start_s=10"],
     "the doublet ends at doublet_start_s + 2 doublet_step_s = 10.2 s, not before the run's end t_end = 6 s"),
    ("offset at the run's end", [*SW, "--speeds", "40", "--set", "excitation=antisymmetric", "--set", "t_end=2",
                                 "--set", "doublet_start_s=2"], "the nacelle offset ends at doublet_start_s = 2 s"),
    ("amplitude bound past 90 deg", ["flutter", "--model", "coupled", "--set", "amplitude_bound_deg=1e300"],
     "'amplitude_bound_deg' must be at most 90"),
    ("static divergence, coupled", ["flutter", "--model", "coupled", "--set", "k_theta=100"],
     "diverges statically at 104.22 m/s"),
    ("density cannot be matched", ["flutter", "--model", "coupled", "--set", "altitude_m=5000"],
     "cannot match the air density 1.225 kg/m^3 at 5000 m"),
    ("negative rate limit", ["flutter", "--model", "coupled", "--set", "rate-limit-deg_s=-5"],
     "'rate-limit-deg_s' must be a positive rate"),
    ("delay of 1e9 frames", ["flutter", "--model", "coupled", "--set", "sensor.delay-frames=1e9"],
     "'sensor.delay-frames' must be a whole number of frames, 0 to 20"),
    ("sensor model 7", ["flutter", "--model", "coupled", "--set", "sensor-model=7"], "'sensor-model' must be 0"),
    ("negative derivative filter", ["flutter", "--model", "coupled", "--set", "derivative-filter-rad_s=-1"],
     "'derivative-filter-rad_s' must be"),
    ("bad control source", ["run", S, "--set", "source=5"], "'source' must be 0 (left)"),
    ("unknown option value", ["run", S, "--set", "flow=sideways"], "'flow' must be one of"),
    # ---- controller settings with the loop open, sensor delays, aliases beside what they set
    ("matrix gain with control off", ["run", S, "--control", "off", "--set", "k.aileron.left-theta=5"],
     "--set k.aileron.left-theta has no effect with control off"),
    ("rate limit with control off", ["run", S, "--set", "actuator.rate_limit_deg_s=300"],
     "--set actuator.rate_limit_deg_s has no effect with control off"),
    ("sensor noise with control off", ["flutter", "--model", "coupled", "--set", "sensor.noise=0.01"],
     "--set sensor.noise has no effect with control off"),
    ("backlash with control off", ["run", S, "--control", "off", "--set", "actuator.backlash_deg=2"],
     "--set actuator.backlash_deg has no effect with control off"),
    ("backlash the trim cannot solve through", ["run", S, "--control", "on", "--set", "actuator.backlash_deg=2"],
     "Trim Failed; with the actuators' backlash (aileron.backlash-deg = 2 deg, rudder.backlash-deg = 2 deg)"),
    ("controller setting to an open-loop sweep", [*SW, "--speeds", "40", "--set", "sensor.lag_s=0.01"],
     "--set sensor.lag_s has no effect with control off"),
    ("controller setting to the open-loop linear model", ["linear", "--speeds", "38,39", "--set",
                                                          "rate-limit-deg_s=300"],
     "--set rate-limit-deg_s has no effect with control off"),
    ("controller file setting with control off", ["run", S, "--params", "{d}/ctlfile.toml"],
     "[control] sensor.lag-s in {d}/ctlfile.toml has no effect with control off"),
    ("delay of 0.4 frames", ["run", S, "--control", "on", "--set", "sensor.delay_s=0.001"],
     "sensor.delay_s=0.001 s is 0.4 frames of dt=0.0025 s; the delay line delays by whole frames: "
     "use 0 s (0 frames) or 0.0025 s (1 frame)"),
    ("delay in seconds and in frames", ["flutter", "--model", "coupled", "--control", "on", "--set",
                                        "sensor.delay_s=0.01", "--set", "sensor.delay-frames=1"],
     "--set sensor.delay_s and --set sensor.delay-frames both set sensor.delay-frames"),
    ("noise with the sensor model off", ["flutter", "--model", "coupled", "--control", "on", "--set",
                                         "sensor-model=0", "--set", "sensor.noise=0.01"],
     "--set sensor.noise needs the sensor model on (sensor-model=1), and --set sensor-model sets it to '0'"),
    # ---- run: scripts
    ("missing script", ["run", "{d}/none.xml"], "script not found"),
    ("malformed script", ["run", "{d}/bad_script.xml"], "malformed XML in script"),
    ("unknown aircraft", ["run", "{d}/ufo.xml"], "unknown aircraft 'ufo'"),
    ("not a JSBSim root", ["run", S, "--root", "{d}/noroot"], "not a JSBSim root directory"),
    ("script is a folder", ["run", "{d}/script_dir.xml"], "is not a regular file"),
    ("script end inf", ["run", "{d}/inf_end.xml"], "<run> needs a positive finite dt and end"),
    ("script end 1e12 s", ["run", "{d}/endless.xml"], "script endless.xml of 1e+12 s at dt 0.0025 s is 4e+14 steps"),
    ("script dt too coarse", ["run", "{d}/coarse.xml"], "RK4 is stable up to"),
    ("script event on no property", ["run", "{d}/no_prop.xml"], 'JSBSim: No property, "no/such-property"'),
    ("script without its reset file", ["run", "{d}/no_reset.xml"], "reset_nowhere\" could not be read"),
    ("script with a broken test", ["run", "{d}/bad_test.xml"], "Conditional test is invalid"),
    ("untrimmable gain", ["run", S, "--control", "on", "--set", "structure=paper", "--set", "aileron.kp=1e300"],
     "JSBSim: Trim Failed"),
    ("damping too stiff for RK4", ["run", S, "--set", "c_theta=1e300"], "RK4 is stable up to"),
    ("no net mount stiffness", ["run", S, "--set", "k_theta=0", "--set", "k_psi=0", "--set", "cl_alpha=1e-300"],
     "cannot trim the nacelles: no static equilibrium"),
    # ---- run: settings a script run cannot honour
    ("t_end on a script run", ["run", S, "--set", "t_end=1"], "--set t_end is not used by a script run"),
    ("dt on a script run", ["run", S, "--set", "dt=0.001"], "--set dt is not used by a script run"),
    ("altitude on a script run", ["run", S, "--set", "altitude_m=500"], "--set altitude_m is not used by a script"),
    ("doublet on a script run", ["run", S, "--set", "doublet_deg=1"], "--set doublet_deg is not used by a script"),
    ("doublet start on a script run", ["run", S, "--set", "doublet_start_s=10"],
     "--set doublet_start_s is not used by a script"),
    ("--control contradicts --set", ["run", S, "--control", "off", "--set", "control=on"],
     "--control off contradicts --set control (on)"),
    # ---- run: outputs
    ("--csv over the script", ["run", "{d}/mine.xml", "--csv", "{d}/mine.xml"], "is an input of this command"),
    ("--csv over a sweep", ["run", S, "--csv", "{d}/done/sweep.csv"], "exists and is not a flight log"),
    ("--csv over a summary", ["run", S, "--csv", "{d}/summary.json"], "exists and is not a flight log"),
    ("--csv onto a FIFO", ["run", S, "--csv", "{d}/fifo.csv"], "fifo.csv is not a regular file"),
    ("--csv onto a folder", ["run", S, "--csv", "{d}/csv_dir"], "csv_dir is a folder"),
    ("--csv through a link", ["run", S, "--csv", "{d}/link.csv"], "is a symbolic link"),
    ("unwritable CSV", ["run", S, "--csv", "{d}/a_file/log.csv"], "cannot write"),
    # ---- sweep
    ("reversed speed range", [*SW, "--speeds", "50:40:1"], "reversed"),
    ("empty speed list", [*SW, "--speeds", ""], "argument --speeds: empty value"),
    ("zero speed step", [*SW, "--speeds", "40:50:0"], "step must be positive"),
    ("untrimmable speed", [*SW, "--speeds", "90:95:1"], "outside the trim range 30-80"),
    ("unknown control", ["sweep", "--out", "{d}/done", "--speeds", "40", "--control", "both"], "unknown control"),
    ("unwritable output folder", ["sweep", "--speeds", "40", "--out", "{d}/a_file/sub"], "{d}/a_file"),
    ("Dask that does not answer", ["sweep", "--speeds", "41", "--out", "{d}/dask_out", "--dask",
                                   "tcp://127.0.0.1:{port}"], "cannot reach Dask scheduler"),
    ("zero workers", [*SW, "--speeds", "40", "--workers", "0"], "--workers must be a whole number from 1"),
    ("10^20 workers", [*SW, "--speeds", "40", "--workers", "99999999999999999999"],
     "--workers must be a whole number from 1"),
    ("unknown start method", [*SW, "--speeds", "40", "--workers", "2", "--start-method", "thread"],
     "invalid choice: 'thread'"),
    ("another command's file as sweep.csv", ["sweep", "--speeds", "40", "--out", "{d}/foreign"],
     "not a sweep file of this version"),
    ("sweep.csv is a folder", ["sweep", "--speeds", "40", "--out", "{d}/dir_sweep"], "sweep.csv is a folder"),
    ("sweep --control contradicts --set", [*SW, "--speeds", "40", "--set", "control=on"],
     "--control off contradicts --set control (on)"),
    ("sweep dt 1e-9", [*SW, "--speeds", "40", "--set", "dt=1e-9"], "more than the"),
    ("sweep diverging nacelle parameters", [*SW, "--speeds", "40", "--set", "pivot_ratio=1e308"], "not finite"),
    # ---- linear and airframe: settings they do not read
    ("dt to the linear model", ["linear", "--speeds", "38,39", "--set", "dt=0.001"], "--set dt is not used by linear"),
    ("run length to the linear model", ["linear", "--speeds", "38,39", "--control", "on", "--set", "t_end=20"],
     "--set t_end is not used by linear"),
    ("turbulence to the linear model", ["linear", "--set", "turbulence=light"], "--set turbulence is not used by linear"),
    ("doublet to the linear model", ["linear", "--set", "doublet_deg=1"], "--set doublet_deg is not used by linear"),
    ("pilot to the linear model", ["linear", "--set", "pilot=hold"], "--set pilot is not used by linear"),
    ("stiffness to the airframe", ["airframe", "--speeds", "40", "--set", "k_theta=3"],
     "--set k_theta is not used by airframe"),
    ("gain to the airframe", ["airframe", "--speeds", "40", "--set", "k.aileron.left-theta=1"],
     "--set k.aileron.left-theta is not used by airframe"),
    ("dt to the airframe", ["airframe", "--speeds", "40", "--set", "dt=0.001"], "--set dt is not used by airframe"),
    ("linear --plot onto a taken figure", ["linear", "--speeds", "38,39", "--plot", "{d}/plot_taken"],
     "plot_taken/loops.png exists and is not a PNG figure"),
    # ---- map and campbell: grids, names, models, outputs
    ("map unknown name", ["map", "--x", "stiffness=1:2:0.5", "--y", "k_psi=3:4:1"],
     "--x stiffness=1:2:0.5: unknown parameter 'stiffness'; valid names: omega"),
    ("map reversed range", ["map", "--x", "k_theta=5:3:1", "--y", "k_psi=3:4:1"],
     "--x k_theta=5:3:1: START 5 must be below STOP 3"),
    ("map zero step", ["map", "--x", "k_theta=3:5:0", "--y", "k_psi=3:4:1"],
     "--x k_theta=3:5:0: STEP must be positive"),
    ("map one value", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:5"],
     "--y k_psi=3:4:5: STEP 5 is larger than STOP - START = 1; a grid needs at least two values"),
    ("map axis without a range", ["map", "--x", "k_theta", "--y", "k_psi=3:4:1"], "expected NAME=START:STOP:STEP"),
    ("map infinite stop", ["map", "--x", "k_theta=3:inf:1", "--y", "k_psi=3:4:1"], "'inf' is not a finite number"),
    ("map of 101101 points", ["map", "--x", "k_theta=0:100:0.1", "--y", "k_psi=0:10:0.1"],
     "1001 x 101 is 101101 points, more than 2500 (the default); use coarser steps or raise the limit with "
     "--max-points"),
    ("map step of 1e-300", ["map", "--x", "k_theta=3:5:1e-300", "--y", "k_psi=3:4:1"], "has 2e+300 values"),
    ("map negative stiffness", ["map", "--x", "k_theta=-2:4:1", "--y", "k_psi=3:4:1"],
     "--x k_theta=-2:4:1: parameter 'k_theta' must not be negative"),
    ("map half a blade", ["map", "--x", "k_theta=3:5:1", "--y", "n_blades=1:2:0.5"],
     "--y n_blades=1:2:0.5: parameter 'n_blades' must be a whole number, got 1.5"),
    ("map one setting twice", ["map", "--x", "k_theta=3:5:1", "--y", "k_theta+k_psi=3:4:1"],
     "--x and --y both set k_theta"),
    ("map run option on isolated", ["map", "--x", "dt=0.001:0.002:0.001", "--y", "k_psi=3:4:1"],
     "--x dt is not used by map --model isolated"),
    ("map gain on isolated", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--set", "aileron.kp=1"],
     "--set aileron.kp is not used by map --model isolated"),
    ("map --control on isolated", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--control", "on"],
     "--control is not used by map --model isolated"),
    ("map --airframe on isolated", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--airframe", "direct"],
     "--airframe is not used by map --model isolated"),
    ("map gain with control off", ["map", "--x", "k.aileron.left-theta=0:1:0.5", "--y", "k_psi=3:4:1", "--model",
                                   "coupled"], "--x k.aileron.left-theta has no effect with control off"),
    ("map dt to the linear model", ["map", "--x", "dt=0.001:0.002:0.001", "--y", "k_psi=3:4:1", "--model", "coupled"],
     "--x dt is not used by map --model coupled"),
    ("map unknown model", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--model", "banana"],
     "invalid choice: 'banana'"),
    ("map zero points allowed", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--max-points", "0"],
     "--max-points must be a whole number of points from 1"),
    ("map zero workers", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--workers", "0"],
     "--workers must be a whole number from 1"),
    ("map into a file", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--out", "{d}/a_file"],
     "cannot create {d}/a_file: it is a file, not a folder"),
    ("map over my notes", ["map", "--x", "k_theta=3:5:1", "--y", "k_psi=3:4:1", "--out", "{d}/map_taken"],
     "map_taken/stability_map.json exists and is not a stability map"),
    ("map without --y", ["map", "--x", "k_theta=3:5:1"], "the following arguments are required: --y"),
    ("campbell reversed range", ["campbell", "--omega", "900:800:10"], "--omega 900:800:10: START 900 must be below"),
    ("campbell from a standing rotor", ["campbell", "--omega", "0:100:10"],
     "--omega at 0 rad/s: parameter 'omega' must be positive"),
    ("campbell speed nan", ["campbell", "--omega", "100:200:10", "--speed", "nan"],
     "--speed must be a finite airspeed"),
    ("campbell coupled outside the trim range", ["campbell", "--omega", "100:200:10", "--model", "coupled", "--speed",
                                                 "90"], "speed 90 m/s is outside the trim range 30-80 m/s"),
    ("campbell workers on isolated", ["campbell", "--omega", "100:200:10", "--workers", "2"],
     "--workers is not used by campbell --model isolated"),
    ("campbell without a default speed", ["campbell", "--omega", "100:200:10", "--set", "k_theta=100"],
     "give --speed: the default, the isolated critical speed, does not exist (the isolated nacelle diverges "
     "statically at 104.22 m/s)"),
    ("campbell of 100000 points", ["campbell", "--omega", "1:100000:1"], "is 100000 points, more than 5000"),
    ("campbell dt to the linear model", ["campbell", "--omega", "100:200:10", "--model", "coupled", "--set", "dt=0.01"],
     "--set dt is not used by campbell --model coupled"),
    # ---- empty values
    ("reproduce into an empty path", ["reproduce", "--out", ""], "argument --out: empty value"),
    ("an empty script path", ["run", ""], "argument script: empty value"),
    ("an empty parameter file", ["flutter", "--params", ""], "argument --params: empty value"),
    ("an empty root", ["flutter", "--root", " "], "argument --root: empty value"),
    ("an empty CSV path", ["run", S, "--csv", ""], "argument --csv: empty value"),
    # ---- tune
    ("tune without evaluations", ["tune", "--evaluations", "0"], "--evaluations must be a whole number from 8"),
    ("tune open loop", ["tune", "--set", "control=off"], "--set control is not used by tune"),
    ("tune a searched gain", ["tune", "--set", "aileron.kp=0.1"], "--set aileron.kp is not used by tune"),
    ("tune through a linked systems/", ["tune", "--write", "--root", "{d}/linked_root"], "outside the root"),
    ("tune a diverging nacelle", ["tune", "--set", "k_theta=100"], "diverges statically"),
    # ---- reproduce
    ("reproduce zero workers", ["reproduce", "--out", "{d}/rep", "--workers", "0"], "--workers must be"),
    ("reproduce 10^20 workers", ["reproduce", "--out", "{d}/rep", "--workers", "99999999999999999999"],
     "--workers must be"),
    ("reproduce one loop", ["reproduce", "--out", "{d}/rep", "--set", "control=on"],
     "--set control is not used by reproduce"),
    ("reproduce into a file", ["reproduce", "--out", "{d}/a_file"], "cannot create output folder"),
    ("reproduce a step RK4 cannot take", ["reproduce", "--out", "{d}/rep_dt", "--set", "dt=0.1"],
     "RK4 is stable up to"),
    ("reproduce over my notes", ["reproduce", "--out", "{d}/rep_out"], "summary.md exists and is not a reproduce"),
    # ---- airframe and the parser
    ("airframe outside the trim range", ["airframe", "--speeds", "90"], "outside the trim range"),
    ("airframe no speeds", ["airframe", "--speeds", ""], "argument --speeds: empty value"),
    ("airframe speed not a number", ["airframe", "--speeds", "40,abc"], "'abc' is not a number"),
    ("unknown command", ["fly"], "invalid choice"),
    ("missing command", [], "missing command"),
    ("unknown flag", ["flutter", "--frobnicate"], "unrecognized arguments"),
]

# cases that also run as the real console entry point (fresh process, real stdout and stderr)
SUBPROCESS = ["TOML nested 100000 deep", "TOML integer of 5000 digits", "reproduce a step RK4 cannot take",
              "pivot ratio 1e308", "TOML not UTF-8", "dt 1e-9", "--tol 0", "static divergence, coupled",
              "altitude far below ground", "script event on no property", "script with a broken test",
              "--csv onto a FIFO", "10^20 workers", "tune through a linked systems/", "unknown command",
              "map of 101101 points", "campbell from a standing rotor"]


def fill(argv, d, port):
    return [a.format(d=d, port=port) for a in argv]


def check(files, out, err, code, message):
    assert code == 2, err
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("pyjsb-whirl: error:") and message in lines[0], lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize("argv, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(files, capfd, argv, message):
    port = free_port()
    before = tree(files)
    code = main(fill(argv, files, port))
    out, err = capfd.readouterr()
    check(files, out, err, code, message.format(d=files))
    assert tree(files) == before


@pytest.mark.parametrize("argv, message", [c[1:] for c in CASES if c[0] in SUBPROCESS],
                         ids=[c[0] for c in CASES if c[0] in SUBPROCESS])     # in the table's order
def test_bad_input_console(files, argv, message):
    assert set(SUBPROCESS) <= {c[0] for c in CASES}
    port = free_port()
    before = tree(files)
    proc = subprocess.run([sys.executable, "-m", "pyjsb_whirl", *fill(argv, files, port)],
                          capture_output=True, text=True, timeout=120)
    check(files, proc.stdout, proc.stderr, proc.returncode, message.format(d=files))
    assert tree(files) == before


def test_sweep_whose_every_case_fails_is_an_error(files, tmp_path, capfd):
    """Valid alone, but no case can run (the density cannot be matched at 2000 m): exit 2, not 0."""
    before = tree(files)
    code = main(["sweep", "--speeds", "40,41", "--control", "off", "--set", "altitude_m=2000",
                 "--out", str(tmp_path), "--json"])
    out, err = capfd.readouterr()
    assert code == 2 and out == "" and "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("pyjsb-whirl: error: all 2 cases failed, the first with \"error: cannot match the air")
    assert tree(files) == before


# ---- the standard streams: full, closed, or unable to show a name

def _shell(command, **env):
    """``command`` (a shell line, the CLI as ``$CLI``) in a fresh process: exit status, stdout, stderr."""
    cli = f"{sys.executable} -m pyjsb_whirl"
    proc = subprocess.run(["sh", "-c", command.replace("$CLI", cli)], capture_output=True, text=True, timeout=120,
                          env={**os.environ, **env})
    return proc.returncode, proc.stdout, proc.stderr


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_output_onto_a_full_disk_is_one_line_and_exit_2():
    code, out, err = _shell("$CLI flutter --json > /dev/full")
    assert code == 2 and "Traceback" not in err
    assert err.strip() == "pyjsb-whirl: error: cannot write the output to standard output: No space left on device"


def test_error_with_stderr_closed_stays_off_stdout():
    code, out, err = _shell("$CLI flutter --set k_theta=-6 2>&-")
    assert code == 2 and out == ""


@pytest.mark.parametrize("command", ["$CLI run {s} >&-", "$CLI flutter --json >&-"])
def test_output_with_stdout_closed_is_an_error(tmp_path, command):
    """stdout closed: nothing runs (the output would be lost), exit 2, one line on stderr."""
    code, out, err = _shell(command.format(s=SCRIPT))
    assert code == 2 and "Traceback" not in err
    assert err.strip().splitlines() == ["pyjsb-whirl: error: standard output is closed: the command's output "
                                        "would be lost; redirect it (> FILE, or > /dev/null to discard it)"]


def test_script_name_the_output_encoding_cannot_show(tmp_path):
    script = tmp_path / "whirl_\u00e9t\u00e9.xml"
    shutil.copy(SCRIPT, script)
    code, out, err = _shell(f"cd {tmp_path} && $CLI run {script.name}", PYTHONIOENCODING="ascii")
    assert code == 0, err
    assert out.startswith("whirl_\\xe9t\\xe9.xml: 38.00 m/s, control off, completed")

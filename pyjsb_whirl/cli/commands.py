"""The table of commands: one entry a subcommand (name, handler, help texts, arguments), in the order of
``pyjsb-whirl --help``. The handlers are grouped by what they do: :mod:`pyjsb_whirl.cli.flutter`,
:mod:`pyjsb_whirl.cli.envelope`, :mod:`pyjsb_whirl.cli.runs`, :mod:`pyjsb_whirl.cli.design`,
:mod:`pyjsb_whirl.cli.models`, :mod:`pyjsb_whirl.cli.maps`."""
from __future__ import annotations

from ..core.processes import START_METHODS
from ..linear.structures import REGISTRY as STRUCTURES      # live: a structure registered later is a choice too
from .design import cmd_design, cmd_tune
from .envelope import cmd_envelope, cmd_limit_cycles, cmd_pareto
from .flutter import cmd_flutter
from .maps import cmd_campbell, cmd_map
from .models import cmd_airframe, cmd_linear
from .robustness import ONLY, TABLES, cmd_robustness
from .runs import cmd_init, cmd_reproduce, cmd_run, cmd_sweep
from .common import TOL_DEFAULT
from .parser import Command, arg

#: --params, --set, --json, --root: the last options of every command but ``init``
COMMON = (
    arg("--params", metavar="FILE", help="TOML file with [nacelle], [run], [control] tables"),
    arg("--set", action="append", metavar="NAME=VALUE", help="override one parameter (repeatable)"),
    arg("--json", action="store_true", help="print one JSON object"),
    arg("--root", metavar="DIR", help="another JSBSim root directory (default: the one shipped with the package)"),
)


def _dask(what: str) -> dict:
    return dict(metavar="ADDRESS", help=f"run {what} on this Dask scheduler, or 'local': a local Dask cluster of "
                                       f"--workers processes (pip install .[dask])")


def _grid_model(command: str, each: str, workers_help: str) -> tuple:
    """The options ``map`` and ``campbell`` share: the model and how it is run."""
    files = {"map": "stability_map", "campbell": "campbell"}[command]
    return (
        arg("--model", choices=("isolated", "coupled"), default="isolated",
            help="isolated (the nacelle alone, aircraft held fixed: eigenvalues, fast) or coupled (the "
                 f"linear model of the whole aircraft at {each}, as pyjsb-whirl linear: seconds each)"),
        arg("--control", choices=("off", "on"), default=None,
            help="coupled: close the loop with the controller in force (default: off)"),
        arg("--airframe", choices=("fglinearization", "direct"), default=None,
            help="coupled: the airframe block, JSBSim's FGLinearization or direct differences through "
                 "JSBSim (the same model to about 1e-6, faster) (default: fglinearization)"),
        arg("--workers", type=int, default=1, help=workers_help),
        arg("--out", metavar="DIR", help=f"write DIR/{files}.png (the figure), .csv (one row a point) and "
                                         f".json (the grid, the units and the configuration)"),
    )


COMMANDS = (
    Command(
        "flutter", cmd_flutter,
        help="critical whirl-flutter speed (isolated nacelle or coupled aircraft)",
        description="The isolated nacelle's stability boundary (eigenvalues, aircraft held fixed), "
                    "or the coupled aircraft's for every whirl mode (JSBSim runs, each mode's "
                    "bracket started at the linear model's prediction).",
        epilog="examples: pyjsb-whirl flutter --model isolated; "
               "pyjsb-whirl flutter --model coupled --control on --set formulation=paper --json",
        arguments=(
            arg("--model", default="isolated", metavar="{isolated,coupled}",
                help="isolated (aircraft held fixed, eigenvalues) or coupled (JSBSim runs)"),
            arg("--control", choices=("off", "on"), default=None, help="active suppression (coupled; default: off)"),
            arg("--tol", type=float, default=None, help=f"final bracket width, m/s (coupled; default: {TOL_DEFAULT})"),
            arg("--guess", choices=("linear", "isolated"), default="linear",
                help="coupled: start each mode's bracket at the linear model's prediction, or "
                     "search from the isolated nacelle's speed"),
            arg("--dt-levels", type=int, default=None, metavar="N",
                help="coupled: run each mode's crossing again at up to N halvings of dt and estimate "
                     "the boundary's discretisation error (dt_error_estimate_pct; 0: none; default: "
                     "study.convergence.DEFAULT_LEVELS)"),
            arg("--identification", choices=("coordinates", "modal-filter"), default=None,
                help="coupled: each mode's damping from the modes' coordinates (default) or from the "
                     "modal filter on the linear model's mode shapes, each run's record lengthened "
                     "until its 95 %% interval excludes zero (at most 60 s)"),
            arg("--match-speed", type=float, metavar="V",
                help="isolated: the single parameter changes that would put flutter at V m/s"),
            arg("--qualify", metavar="SPEC", default=None,
                help="coupled: also the qualified critical speed, the highest speed below which every "
                     "disturbance of SPEC is survived (moderate: 60 s of moderate turbulence at seeds 1-3, "
                     "3 m/s 1-cosine gusts vertical and lateral at H = 10 and 30 m; or light)"),
            arg("--workers", type=int, default=1, help="coupled --qualify: worker processes"),
            arg("--dask", metavar="ADDRESS", help="coupled --qualify: run the cases on this Dask scheduler, or "
                "'local': a local Dask cluster of --workers processes"),
            *COMMON)),
    Command(
        "envelope", cmd_envelope,
        help="per speed, the largest disturbance survived (gust, turbulence, offset, doublet)",
        description="The amplitude-dependent boundary: at each speed the disturbance's amplitude is "
                    "bracketed to 5 % between a survived run and a failed one (survived: no divergence, "
                    "every nacelle angle within 3 deg of trim, no growth after the disturbance); "
                    "limit cycles met are reported by amplitude.",
        epilog="example: pyjsb-whirl envelope --speeds 36:50:2 --disturbance gust --control on "
               "--plot out/envelope --workers 2",
        arguments=(
            arg("--speeds", required=True, metavar="SPEC", help="START:STOP:STEP or a comma list, m/s"),
            arg("--disturbance", default="gust", choices=("gust", "turbulence", "offset", "doublet"),
                help="the family whose amplitude is bracketed: gust_mps (1-cosine, vertical, H = 10 m; "
                     "--set gust_direction/gust_length_m/gust_shape change it), turbulence W20 (kt, "
                     "20 s at seed 1), offset_deg (antisymmetric), doublet_deg (elevator)"),
            arg("--control", choices=("off", "on"), default=None, help="active suppression (default: off)"),
            arg("--controllers", metavar="LIST", default=None,
                help="compare controllers, a comma list of off (open loop), paper (the paper's PID), "
                     "per-side (the default controller): one envelope each, drawn in one figure"),
            arg("--workers", type=int, default=1, help="worker processes (one speed each)"),
            arg("--dask", **_dask("the speeds")),
            arg("--plot", metavar="DIR", help="write DIR/envelope_<disturbance>.png"),
            *COMMON)),
    Command(
        "limit-cycles", cmd_limit_cycles,
        help="closed-loop limit cycles caused by actuator backlash and rate limits, against speed",
        description="Per backlash width and rate limit and per speed, one piloted closed-loop run with "
                    "the small-signal excitation, watched until its outcome is told (decays, "
                    "limit cycle, diverges); a limit cycle is reported by its amplitude and frequency.",
        epilog="example: pyjsb-whirl limit-cycles --speeds 36:50:1 --backlash 0.1,0.5 "
               "--rate-limit 460,200 --plot out/lco --workers 2",
        arguments=(
            arg("--speeds", required=True, metavar="SPEC", help="START:STOP:STEP or a comma list, m/s"),
            arg("--backlash", default="0.1,0.5", metavar="LIST", help="backlash widths, deg (full width)"),
            arg("--rate-limit", default="460,200", metavar="LIST", help="actuator rate limits, deg/s"),
            arg("--workers", type=int, default=1, help="worker processes"),
            arg("--dask", **_dask("the cases")),
            arg("--plot", metavar="DIR", help="write DIR/limit_cycles.png"),
            *COMMON)),
    Command(
        "pareto", cmd_pareto,
        help="the authority trade-off: small-signal boundary against qualified speed, per-side gains times a",
        description="Every per-side gain k.* of the matrix in force times an authority factor a (the "
                    "simplest family of decreasing authority); for each a the linear model's small-signal "
                    "boundary and, with --qualify, the JSBSim qualified critical speed and what set it; "
                    "the open loop (a = 0) is the reference point of issue 18's targets.",
        epilog="example: pyjsb-whirl pareto --scales 1,0.7,0.5,0.35,0.25 --qualify moderate --workers 2 "
               "--plot out/pareto --json",
        arguments=(
            arg("--scales", default="1,0.8,0.6,0.45,0.3", metavar="LIST",
                help="authority factors a > 0, a comma list (1: the gains in force)"),
            arg("--qualify", metavar="SPEC", default=None,
                help="also each point's qualified critical speed against this disturbance spec (moderate, "
                     "light; about 5 minutes a point on 2 workers)"),
            arg("--survival", metavar="SPEEDS", default=None,
                help="with --qualify: also every point's verdict on the spec at these speeds "
                     "(START:STOP:STEP or a comma list, m/s)"),
            arg("--workers", type=int, default=1, help="worker processes for the qualification's runs"),
            arg("--plot", metavar="DIR", help="with --qualify: write DIR/pareto_authority.png"),
            *COMMON)),
    Command(
        "run", cmd_run,
        help="run a JSBSim script with the whirl dynamics",
        description="Run a JSBSim script (its initial condition, events, dt and end time) with both "
                    "nacelles coupled, and summarise every whirl mode's damping.",
        epilog="example: pyjsb-whirl run scripts/whirl12_v38.xml --control on --csv log.csv",
        arguments=(
            arg("script", help="JSBSim script, e.g. scripts/whirl12_v50.xml: a path in the working folder, "
                               "else in the JSBSim root (--root, or the one shipped with the package), so "
                               "that the repository's paths work from any folder"),
            arg("--csv", metavar="PATH", help="write the flight log"),
            arg("--control", choices=("off", "on"), default=None, help="active suppression (default: off)"),
            *COMMON)),
    Command(
        "init", cmd_init,
        help="copy the JSBSim root into a new folder, to start a variant from",
        description="Copy the JSBSim root (aircraft/, engine/, systems/, scripts/, data_output/) into "
                    "DIR, a new or empty folder; edit the copy and run it with --root DIR.",
        epilog="example: pyjsb-whirl init my-whirl12 && "
               "pyjsb-whirl run my-whirl12/scripts/whirl12_v38.xml --root my-whirl12",
        arguments=(
            arg("dir", metavar="DIR", help="the folder to create (it may exist if empty)"),
            arg("--root", metavar="DIR", help="the JSBSim root to copy (default: the one shipped with the package)"),
            arg("--json", action="store_true", help="print one JSON object"))),
    Command(
        "tune", cmd_tune,
        help="time-domain search of the PID gains (slow; a check of a design)",
        description="Nelder-Mead over the six PID gains of eqs 25-26, each scored by JSBSim "
                    "boundary searches at dt, dt/2 and dt/4 (about 20 s an evaluation). Prints the "
                    "best gains; writes them into the FCS system only with --write.",
        epilog="example: pyjsb-whirl tune --evaluations 24 --json",
        arguments=(
            arg("--evaluations", type=int, default=24, help="objective evaluations (at least 8)"),
            arg("--write", action="store_true", help="write the gains as the defaults of the FCS system file"),
            *COMMON)),
    Command(
        "design", cmd_design,
        help="controller gains on the linear model, checked in JSBSim",
        description="Gains of the paper's or the per-side controller that maximise the whole "
                    "aircraft's critical speed on the linear model (every whirl mode, margins, "
                    "sensor lag), then checked in JSBSim at dt, dt/2 and dt/4.",
        epilog="example: pyjsb-whirl design --structure per-side --out out/design",
        arguments=(
            arg("--structure", choices=STRUCTURES, default="per-side",
                help="the controller designed: the paper's PID (eqs 25-26) or the per-side gain matrix"),
            arg("--out", metavar="DIR", help="folder for gains.json, design.json and gains.toml (load with --params)"),
            arg("--write", action="store_true", help="write the gains as the defaults in systems/"),
            arg("--no-check", action="store_true", help="skip the JSBSim check"),
            arg("--objective", choices=("small-signal", "real-air"), default="small-signal",
                help="what the search raises: the small-signal critical speed, or the speed up to which the "
                     "RMS surface rates and nacelle angles in moderate turbulence stay within the rate limit "
                     "and the small-angle range (linear model, from the shipped gains)"),
            arg("--start", choices=("zeros", "shipped"), default=None,
                help="where the search starts: zero gains, or the gains shipped for the run's configuration "
                     "(jsb.gain_sets; default: zeros for small-signal, shipped for real-air)"),
            arg("--method", choices=("gradient", "nelder-mead"), default="gradient",
                help="the search: BFGS on the objective's analytic eigenvalue gradient (seconds), or "
                     "Nelder-Mead (derivative-free, 0.2's; the real-air objective always uses it)"),
            arg("--qualify", metavar="SPEC", choices=("moderate", "light"),
                help="then qualify the designed loop in JSBSim against this disturbance spec (many runs)"),
            arg("--candidates", type=int, default=0, metavar="N",
                help="with --qualify: qualify the search's last N met targets (and its start, from the shipped "
                     "gains) in JSBSim and keep the highest qualified (1-2 min each on 2 cores; 0: the "
                     "search's result alone)"),
            arg("--workers", type=int, default=2, help="processes for the JSBSim check"),
            arg("--budget", type=int, metavar="EVALUATIONS",
                help="evaluations of the linear objective the search may spend (a count, not a time: the "
                     "same gains on any machine; 0: until a target fails; default: study.design."
                     "DEFAULT_EVALUATIONS, within which the shipped configuration's search ends by itself)"),
            *COMMON)),
    Command(
        "robustness", cmd_robustness,
        help="robustness and controllability tables of the controllers (markdown, as in docs/control.md)",
        description="One table of docs/control.md, printed as markdown headed by the command that made it: "
                    "linear (critical speeds against sensor lag and the mount's stiffness and damping), jsbsim "
                    "(against rate limit, backlash and servo bandwidth: JSBSim boundary searches), check (JSBSim "
                    "at 0.99 and 1.01 of a boundary), modes (each whirl mode's linear critical speed), "
                    "controllability (per mode and surface), lqr (the LQR bound against control weight), real-air-bound "
                    "(the LQR bound under the real-air rule: the least worst RMS ratio any controller reaches in "
                    "the qualification's turbulence).",
        epilog="example: pyjsb-whirl robustness --table check --speed 50.074 --set sensor.lag_s=0.005",
        arguments=(
            arg("--gains", metavar="FILE", help="gains.json of 'pyjsb-whirl design' (default: the system's declared defaults)"),
            arg("--set", action="append", metavar="NAME=VALUE", help="override one parameter (repeatable)"),
            arg("--table", choices=TABLES, required=True, help="the table made (described above)"),
            arg("--speed", type=float, help="check: the boundary to bracket (JSBSim at 0.99 and 1.01 of it)"),
            arg("--only", choices=ONLY, help="jsbsim: one parameter only"),
            arg("--figure", metavar="PNG", help="linear: also draw the critical speed against sensor lag"))),
    Command(
        "reproduce", cmd_reproduce,
        help="the paper's experiment: boundaries, sweep, figures, summary",
        description="Every whirl mode's boundary in both formulations, open and closed loop; the "
                    "linear V-g/V-f; the 30-70 m/s sweep and Figure 11; time responses at the "
                    "paper's speeds; summary.md and summary.json beside the paper's numbers.",
        epilog="example: pyjsb-whirl reproduce --out out",
        arguments=(
            arg("--out", required=True, metavar="DIR", help="output folder"),
            arg("--workers", type=int, default=2, help="processes for the sweep"),
            *COMMON)),
    Command(
        "linear", cmd_linear,
        help="linear model of the whole aircraft: every mode against airspeed",
        description="Linearise the coupled aircraft (JSBSim's airframe linearisation, both "
                    "nacelles, the controller as blocks) at each speed; follow every mode by "
                    "eigenvector continuity; report each whirl mode's critical speed.",
        epilog="example: pyjsb-whirl linear --speeds 30:50:0.5 --control on --plot out/linear",
        arguments=(
            arg("--control", choices=("off", "on"), default="off", help="close the loop"),
            arg("--speeds", default="30:50:1", help="START:STOP:STEP or a list, m/s"),
            arg("--plot", metavar="DIR", help="write V-g/V-f, root locus and loop (margins) figures"),
            arg("--frequency-axis", choices=("hz", "log"), default="hz",
                help="--plot: the V-f frequency axis, linear in Hz (the whirl band at full height) or "
                     "logarithmic in rad/s (every mode)"),
            arg("--export", metavar="FILE",
                help="write every speed's model to FILE.mat (MATLAB) or FILE.npz (numpy): the descriptor "
                     "E, A, B, C, D, the state space ss_A ... ss_D, signal names and speeds (the closed loop "
                     "with --control on)"),
            arg("--airframe", choices=("fglinearization", "direct"), default="fglinearization",
                help="the airframe block: JSBSim's FGLinearization, or converged direct differences through "
                     "JSBSim (the same model to about 1e-6, in a third of the time or less)"),
            *COMMON)),
    Command(
        "airframe", cmd_airframe,
        help="bare airframe: trim and rigid-body modes (JSBSim linearisation)",
        description="Trim the bare airframe (no nacelle loads) and name the eigenvalues of JSBSim's "
                    "own linearisation: short period, phugoid, Dutch roll, roll, spiral.",
        epilog="example: pyjsb-whirl airframe --speeds 30:80:10 --json",
        arguments=(
            arg("--speeds", default="30:80:10", help="speeds, m/s (START:STOP:STEP or a list)"),
            *COMMON)),
    Command(
        "map", cmd_map,
        help="stability map: the critical whirl-flutter speed over a grid of two settings",
        description="The critical speed at every point of a grid of two settings (the nominal "
                    "configuration, --params and --set, with the two values set), drawn as filled "
                    "contours with labelled iso-speed lines and the nominal point marked. NAME is a --set "
                    "name, or names joined by + that take the value together (k_theta+k_psi: an "
                    "isotropic mount); START:STOP:STEP includes STOP when it is on the grid.",
        epilog="examples: pyjsb-whirl map --x k_theta=3:12:0.5 --y k_psi=3:12:0.5 --out out/map; "
               "pyjsb-whirl map --x k_theta+k_psi=2:12:0.5 --y c_theta+c_psi=0.005:0.05:0.0025; "
               "pyjsb-whirl map --x k_theta=5:7:0.5 --y k_psi=5:7:0.5 --model coupled --control on "
               "--airframe direct --workers 2 --out out/map_on",
        arguments=(
            arg("--x", required=True, metavar="NAME=START:STOP:STEP", help="the first setting and its values"),
            arg("--y", required=True, metavar="NAME=START:STOP:STEP", help="the second setting and its values"),
            arg("--max-points", type=int, default=None, help="the most grid points (default: 2500 isolated, 100 coupled)"),
            *_grid_model("map", "each grid point",
                         "worker processes (coupled: a grid point a task; isolated: a row of the grid)"),
            *COMMON)),
    Command(
        "campbell", cmd_campbell,
        help="Campbell diagram: whirl frequencies and damping against rotor speed, at one airspeed",
        description="The backward and forward whirl modes' frequencies and damping ratios against the "
                    "rotor speed omega (rad/s; Table 1: 840) at one airspeed, with the 1/rev and "
                    "blade-passage lines and their crossings, the nominal rotor speed and the one where "
                    "a whirl mode's damping crosses zero.",
        epilog="examples: pyjsb-whirl campbell --omega 50:1500:10 --out out/campbell; "
               "pyjsb-whirl campbell --omega 200:1400:50 --speed 40 --model coupled --airframe direct "
               "--workers 2",
        arguments=(
            arg("--omega", required=True, metavar="START:STOP:STEP", help="rotor speeds, rad/s"),
            arg("--speed", type=float, default=None,
                help="airspeed, m/s (default: the isolated nacelle's critical speed, where the backward whirl's "
                     "damping crosses zero at the nominal rotor speed)"),
            arg("--max-points", type=int, default=None,
                help="the most rotor speeds (default: 5000 isolated, 200 coupled)"),
            *_grid_model("campbell", "each rotor speed", "coupled: worker processes, a rotor speed a task"),
            *COMMON)),
    Command(
        "sweep", cmd_sweep,
        help="batch of coupled runs over airspeed, open and closed loop, to a CSV",
        description="One coupled JSBSim run per (speed, control) case, every whirl mode excited "
                    "and identified; each finished case is appended to OUT/sweep.csv at once, and a "
                    "rerun skips the cases already there.",
        epilog="example: pyjsb-whirl sweep --speeds 30:50:1 --control off,on --out out/sweep --workers 2",
        arguments=(
            arg("--speeds", required=True, metavar="SPEC",
                help="START:STOP:STEP (stop included when on the grid) or a comma list, m/s"),
            arg("--control", default=None, metavar="LIST", help="off, on or off,on (default: off,on)"),
            arg("--workers", type=int, default=1, help="worker processes"),
            arg("--start-method", choices=START_METHODS, default="auto",
                help="how worker processes start (auto: fork on Linux when safe, else spawn)"),
            arg("--dask", metavar="ADDRESS", help="run the cases on this Dask scheduler, or 'local': on a Dask "
                "cluster of --workers processes started here (pip install .[dask])"),
            arg("--out", required=True, metavar="DIR", help="output directory; sweep.csv is kept there"),
            *COMMON)),
)

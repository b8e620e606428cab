"""Real air: survival of a disturbed run, the qualified critical speed's search, the envelope."""
import math
import subprocess
import sys

import pytest

from pyjsb_whirl.study import envelope as env
from pyjsb_whirl.study import qualify
from pyjsb_whirl.study.api import config


# ---- the rule (no JSBSim) ----------------------------------------------------------------

def _outcome(name, decided=True, rate=-0.5):
    return {"outcome": name, "decided": decided, "growth_rate_1_s": rate}


@pytest.mark.parametrize("diverged, peak, outcome, ok, words", [
    (False, 1.0, _outcome("decays"), True, ""),
    (False, 1.0, _outcome("limit-cycle", rate=0.0), True, ""),            # a limit cycle inside 3 deg survives
    (True, 1.0, _outcome("diverges"), False, "diverged"),
    (False, 3.2, _outcome("decays"), False, "small-angle range"),
    (False, 1.0, _outcome("diverges", rate=0.3), False, "grows"),
    (False, 1.0, _outcome("decays", decided=False), False, "could not tell"),
])
def test_survival_rule(diverged, peak, outcome, ok, words):
    got, why = qualify.survives(diverged, peak, outcome)
    assert got is ok and words in why


def test_the_moderate_spec_is_the_documented_one():
    names = [c.name for c in qualify.SPECS["moderate"]]
    assert len(names) == 7
    assert sum("moderate turbulence" in n and n.startswith("60 s") for n in names) == 3
    gusts = [c.settings() for c in qualify.SPECS["moderate"] if "gust_mps" in c.settings()]
    assert sorted((g["gust_direction"], g["gust_length_m"], g["gust_mps"]) for g in gusts) == [
        ("lateral", 10.0, 3.0), ("lateral", 30.0, 3.0), ("vertical", 10.0, 3.0), ("vertical", 30.0, 3.0)]
    assert sorted(c.settings().get("turbulence_seed") for c in qualify.SPECS["moderate"]
                  if "turbulence" in c.settings()) == [1, 2, 3]
    assert all(c.settings()["pilot"] == "hold" for c in qualify.SPECS["moderate"])


def _fake_verdicts(monkeypatch, fails_from, also_fails=()):
    calls = []

    def verdict(cfg, speed, cases, pool=None):
        calls.append(speed)
        bad = speed >= fails_from or any(lo <= speed <= hi for lo, hi in also_fails)
        return {"speed_mps": speed, "survived": not bad, "failed_case": cases[0].name if bad else None,
                "why": "test" if bad else "", "cases": [{"survived": not bad}] * len(cases)}
    monkeypatch.setattr(qualify, "speed_verdict", verdict)
    return calls


@pytest.mark.parametrize("upper", [44.0, 47.0, 40.3])
def test_qualified_speed_search_brackets_the_first_failure(monkeypatch, upper):
    _fake_verdicts(monkeypatch, fails_from=43.37)
    q = qualify.qualified_speed(config(), upper=upper, tol=0.1)
    assert q["qualified_critical_speed_mps"] < 43.37 <= q["failed_speed_mps"]
    assert q["failed_speed_mps"] - q["qualified_critical_speed_mps"] <= 0.1
    # every speed below it that was checked passed, down to the bottom of the trim range
    checked = [s["speed_mps"] for s in q["speeds"] if s["speed_mps"] < q["qualified_critical_speed_mps"]]
    assert checked and min(checked) < 32.0 and all(s["survived"] for s in q["speeds"]
                                                    if s["speed_mps"] <= q["qualified_critical_speed_mps"])


def test_a_failure_below_a_passed_speed_sets_the_qualified_speed(monkeypatch):
    _fake_verdicts(monkeypatch, fails_from=45.0, also_fails=((38.0, 39.5),))
    q = qualify.qualified_speed(config(), upper=46.0, tol=0.1, check_step=2.0)
    assert q["qualified_critical_speed_mps"] < 38.0 <= q["failed_speed_mps"] <= 38.1


def test_a_failed_gust_spares_the_turbulence_runs(monkeypatch):
    ran = []

    def fake_run(cfg, speed, settings, **kw):
        ran.append(settings)
        bad = settings.get("gust_direction") == "lateral"
        return {"survived": not bad, "why": "test" if bad else ""}
    monkeypatch.setattr(qualify, "run_case", fake_run)
    v = qualify.speed_verdict(config(), 40.0, qualify.SPECS["moderate"])
    assert not v["survived"] and v["failed_case"].startswith("1-cosine gust 3 m/s lateral")
    assert len(ran) == 4 and not any("turbulence" in r for r in ran)
    assert [c["survived"] for c in v["cases"]][4:] == [None, None, None]
    ran.clear()
    monkeypatch.setattr(qualify, "run_case", lambda cfg, speed, settings, **kw: ran.append(settings) or
                        {"survived": True, "why": ""})
    assert qualify.speed_verdict(config(), 40.0, qualify.SPECS["moderate"])["survived"] and len(ran) == 7


def test_unknown_spec_refused():
    with pytest.raises(ValueError, match="unknown disturbance spec 'hard'"):
        qualify.spec_cases("hard")


def test_envelope_bracket_to_five_percent(monkeypatch):
    """A family whose runs survive below 2.7: the bracket holds 2.7 within 5 %."""
    def fake_run(cfg, speed, settings, **kw):
        a = settings["gust_mps"]
        return {"survived": a < 2.7, "why": "" if a < 2.7 else "test",
                "outcome": {"outcome": "limit-cycle" if a > 2.0 else "decays", "amplitude_deg": {"x": 0.1 * a},
                            "frequency_rad_s": 50.0}}
    monkeypatch.setattr(env, "run_case", fake_run)
    row = env.speed_envelope(config(), 40.0, env.family("gust"))
    assert row["largest_survived"] < 2.7 <= row["smallest_failed"] <= 1.05 * row["largest_survived"]
    assert row["limit_cycles"] and all(c["amplitude"] > 2.0 for c in row["limit_cycles"])


def test_envelope_family_overrides():
    f = env.family("gust", {"gust_direction": "lateral"})
    assert f.run_settings(2.0) == {"gust_direction": "lateral", "gust_length_m": 10.0, "gust_shape": "1-cosine",
                                   "gust_start_s": 1.0, "pilot": "hold", "altitude_m": 200.0, "gust_mps": 2.0}
    assert env.family("turbulence").run_settings(15.0)["turbulence_scale"] == pytest.approx(0.5)


# ---- JSBSim --------------------------------------------------------------------------------

def test_open_loop_below_the_isolated_boundary_survives_the_whole_default_spec():
    cfg = config()
    v = qualify.speed_verdict(cfg, 34.0, qualify.SPECS["moderate"])
    assert v["survived"], v
    assert all(c["outcome"]["outcome"] == "decays" for c in v["cases"])


def test_a_large_gust_above_the_boundary_is_not_survived():
    r = qualify.run_case(config(), 39.0, {"gust_mps": 3.0, "pilot": "hold"})
    assert not r["survived"] and r["outcome"]["outcome"] == "diverges"


def test_rate_limit_gives_a_limit_cycle_reported_by_amplitude():
    """Closed loop with a 100 deg/s rate limit near the boundary: the actuators saturate and the loop
    settles into a limit cycle (or diverges); the outcome names it and says how long the rate limit held."""
    cfg = config({"actuator.rate_limit_deg_s": 60}, control="on")
    r = qualify.run_case(cfg, 46.0, {"excitation": "all", "doublet_deg": 1.0})
    assert r["outcome"]["outcome"] in ("limit-cycle", "diverges")
    assert max(r["rate_limited_fraction"].values()) > 0.05


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pyjsb_whirl", *args], capture_output=True, text=True)


@pytest.mark.parametrize("args, words", [
    (["flutter", "--model", "isolated", "--qualify", "moderate"], "--qualify is not used by flutter --model isolated"),
    (["flutter", "--model", "coupled", "--qualify", "hard"], "unknown disturbance spec 'hard'"),
    (["envelope", "--speeds", "40", "--set", "gust_mps=3"], "--set gust_mps is not used by envelope"),
    (["envelope", "--speeds", "40", "--disturbance", "hail"], "invalid choice: 'hail'"),
    (["envelope", "--speeds", "40", "--workers", "0"], "--workers must be a whole number"),
])
def test_cli_refusals(args, words):
    p = _cli(*args)
    assert p.returncode == 2 and words in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and p.stdout == ""


@pytest.mark.parametrize("call, words", [
    (lambda pw: pw.boundary(model="isolated", tol=float("nan")), "tol, qualify, workers, dt_levels and identification are not used"),
    (lambda pw: pw.boundary(model="isolated", qualify="moderate"), "not used by the isolated model"),
    (lambda pw: pw.boundary(model="coupled", qualify="hard"), "unknown disturbance spec 'hard'"),
    (lambda pw: pw.boundary(model="coupled", tol=float("nan")), "tol must be a finite bracket width"),
    (lambda pw: pw.envelope("38"), "got the string '38'"),
    (lambda pw: pw.envelope([]), "non-empty list"),
    (lambda pw: pw.envelope([40], "hail"), "unknown disturbance 'hail'"),
    (lambda pw: pw.envelope([40], settings={"gust_mps": 3}), "--set gust_mps is not used by envelope"),
    (lambda pw: pw.envelope([40.5, True]), "non-empty list of numbers"),
])
def test_api_refusals(call, words):
    import pyjsb_whirl as pw
    with pytest.raises(pw.UserError, match=words.replace("(", r"\(").replace("'", "'")):
        call(pw)


def test_api_lists_its_functions():
    import pyjsb_whirl as pw
    assert {"simulate", "boundary", "sweep", "linear", "envelope"} <= set(dir(pw))


@pytest.mark.parametrize("args, words", [
    (["envelope", "--speeds", "40", "--controllers", "off,best"], "unknown controller 'best'"),
    (["envelope", "--speeds", "40", "--controllers", "off", "--control", "on"], "--control is not used with"),
])
def test_cli_controllers_refusals(args, words):
    p = _cli(*args)
    assert p.returncode == 2 and words in p.stderr and len(p.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args, words", [
    (["limit-cycles", "--speeds", "40", "--backlash", "a"], "--backlash must be a comma list of numbers"),
    (["limit-cycles", "--speeds", "40", "--rate-limit", "0"], "--rate-limit must be positive"),
    (["limit-cycles", "--speeds", "40", "--set", "actuator.backlash_deg=1"], "--set actuator.backlash_deg is not used"),
])
def test_limit_cycles_refusals(args, words):
    p = _cli(*args)
    assert p.returncode == 2 and words in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_backlash_makes_a_limit_cycle_between_the_open_and_closed_loop_boundaries():
    """With free play the loop is open for motions inside it: above the open-loop boundary (38.15 m/s) the
    nacelles grow until the surfaces move past the play, and settle there (a freeplay limit cycle)."""
    doc = env.limit_cycles(config(control="on"), [36.0, 41.0], backlash_deg=(0.5,), rate_limit_deg_s=(460.0,))
    below, above = doc["curves"][0]["speeds"]
    assert below["outcome"] == "decays"
    assert above["outcome"] == "limit-cycle" and 0.005 < above["amplitude_deg"] < 0.5
    assert 40.0 < above["frequency_rad_s"] < 70.0


def test_envelope_on_a_dask_cluster_equals_the_local_one():
    distributed = pytest.importorskip("distributed")
    cfg = config()
    fam = env.family("gust", {"gust_length_m": 30.0})
    local = env.envelope(cfg, [34.0], "gust", {"gust_length_m": 30.0})
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        there = env.envelope(cfg, [34.0], "gust", {"gust_length_m": 30.0}, dask_address=c.scheduler_address)
    strip = lambda d: [{k: v for k, v in r.items() if k != "_runs"} for r in d["speeds"]]
    assert strip(local) == strip(there) and fam.option == "gust_mps"


def test_unreachable_dask_scheduler_is_one_line():
    p = _cli("envelope", "--speeds", "40", "--dask", "tcp://127.0.0.1:9")
    assert p.returncode == 2 and "cannot reach Dask scheduler" in p.stderr and len(p.stderr.strip().splitlines()) == 1

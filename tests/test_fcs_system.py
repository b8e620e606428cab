"""Tests of systems/whirl-suppression.xml in stock JSBSim (no whirl coupling).

The system is loaded on the test-only rig ``tests/fixtures/fcs_rig`` (a point
mass, no aerodynamics, no engines); ``set_systems_path`` points JSBSim at the
repo's real ``systems/`` folder, so the file under test is the one shipped.
The nacelle rates are written to ``whirl/{left,right}/*-dot-rad_sec`` before
every ``fdm.run()``, as the Python coupling does.
"""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

REPO = Path(__file__).resolve().parents[1]
RIG_ROOT = REPO / "tests" / "fixtures" / "fcs_rig"
SYSTEMS = REPO / "systems"

DT = 1.0 / 200.0
D2R = np.pi / 180.0
AIL_MAX = 20.0 * D2R
RUD_MAX = 25.0 * D2R

RATES = ("whirl/left/theta-dot-rad_sec", "whirl/right/theta-dot-rad_sec",
         "whirl/left/psi-dot-rad_sec", "whirl/right/psi-dot-rad_sec")


GAINS = [f"whirl/control/{s}/{g}" for s in ("aileron", "rudder") for g in ("kp", "ki", "kd")]


def make_fdm(dt=DT, defaults=False, **props):
    """Load the rig with the real system; dt is set before load_model.

    The six PID gains start at 0 and the derivative filter is off (ideal
    derivative; each test sets what it checks) unless ``defaults``: then they
    keep the defaults declared in the file.
    """
    fdm = jsbsim.FGFDMExec(str(RIG_ROOT), None)
    fdm.set_debug_level(0)
    fdm.set_systems_path(str(SYSTEMS))
    fdm.set_dt(dt)
    assert fdm.load_model("rig")
    fdm["ic/h-sl-ft"] = 20000.0
    assert fdm.run_ic()
    fdm["whirl/control/structure"] = 0.0          # these tests check the paper's PID structure
    if not defaults:
        for k in GAINS:
            fdm[k] = 0.0
        fdm["whirl/control/derivative-filter-rad_s"] = 0.0
    for k, v in props.items():
        fdm[k] = v
    return fdm


def set_rates(fdm, pitch_left=0.0, pitch_right=None, yaw_left=0.0,
              yaw_right=None):
    fdm["whirl/left/theta-dot-rad_sec"] = pitch_left
    fdm["whirl/right/theta-dot-rad_sec"] = (
        pitch_left if pitch_right is None else pitch_right)
    fdm["whirl/left/psi-dot-rad_sec"] = yaw_left
    fdm["whirl/right/psi-dot-rad_sec"] = (
        yaw_left if yaw_right is None else yaw_right)


def drive(fdm, u_pitch, u_yaw=None, record=("whirl/control/aileron-cmd-rad",),
          pilot_ail=None, pilot_rud=None):
    """Write inputs sample by sample, run one step each, record outputs."""
    n = len(u_pitch)
    u_yaw = np.zeros(n) if u_yaw is None else u_yaw
    out = {name: np.empty(n) for name in record}
    for i in range(n):
        set_rates(fdm, u_pitch[i], None, u_yaw[i], None)
        if pilot_ail is not None:
            fdm["fcs/aileron-cmd-norm"] = pilot_ail[i]
        if pilot_rud is not None:
            fdm["fcs/rudder-cmd-norm"] = pilot_rud[i]
        assert fdm.run()
        for name in record:
            out[name][i] = fdm[name]
    return out


def signal(n, dt=DT, freq_hz=3.0):
    """A sine starting at 0 (so u[-1] = 0 = the PID's initial state)."""
    t = dt * np.arange(n)
    return t, 0.4 * np.sin(2 * np.pi * freq_hz * t)


# ---------------------------------------------------------------- loading ---

def test_defaults_declared():
    from pyjsb_whirl.jsb.fcs import gains as read_default_gains
    fdm = make_fdm(defaults=True)
    assert fdm["whirl/control/enabled"] == 0.0
    assert fdm["whirl/control/source"] == 2.0
    assert fdm["whirl/control/rate-limit-deg_s"] == 460.0
    assert fdm["whirl/control/sensor-model"] == 0.0
    for s in ("aileron", "rudder"):
        assert fdm[f"whirl/control/{s}/backlash-deg"] == 0.0
    # the tuned gains written by 'pyjsb-whirl tune' are what JSBSim loads
    tuned = read_default_gains(REPO)
    assert any(v != 0.0 for v in tuned.values())
    for name, value in tuned.items():
        assert fdm[f"whirl/control/{name.replace('.', '/')}"] == pytest.approx(value, rel=1e-12)
    # FCS components captured the dt set before load_model
    assert fdm["simulation/dt"] == pytest.approx(DT)


# -------------------------------------------------------------------- PID ---

@pytest.mark.parametrize("surf,axis", [("aileron", "pitch"), ("rudder", "yaw")])
def test_proportional(surf, axis):
    fdm = make_fdm(**{"whirl/control/enabled": 1,
                      f"whirl/control/{surf}/kp": 0.7})
    _, u = signal(300)
    args = (u, None) if axis == "pitch" else (np.zeros_like(u), u)
    y = drive(fdm, *args, record=(f"whirl/control/{surf}-cmd-rad",))
    np.testing.assert_allclose(y[f"whirl/control/{surf}-cmd-rad"], 0.7 * u,
                               rtol=0, atol=1e-15)


@pytest.mark.parametrize("surf,axis", [("aileron", "pitch"), ("rudder", "yaw")])
def test_integral_trapezoidal(surf, axis):
    ki = 2.5
    fdm = make_fdm(**{"whirl/control/enabled": 1,
                      f"whirl/control/{surf}/ki": ki})
    t, u = signal(400)
    args = (u, None) if axis == "pitch" else (np.zeros_like(u), u)
    y = drive(fdm, *args, record=(f"whirl/control/{surf}-cmd-rad",))
    y = y[f"whirl/control/{surf}-cmd-rad"]
    # FGPID <ki type="trap">: I[n] = I[n-1] + ki*dt*(u[n] + u[n-1])/2, u[-1]=0
    u_prev = np.concatenate(([0.0], u[:-1]))
    expected = np.cumsum(ki * DT * 0.5 * (u + u_prev))
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-12)
    # ... and it is the analytical integral ki*int(u) within O(dt^2)
    w = 2 * np.pi * 3.0
    analytic = ki * 0.4 * (1 - np.cos(w * t)) / w
    assert np.max(np.abs(y - analytic)) < ki * 0.4 * w * DT**2


@pytest.mark.parametrize("surf,axis", [("aileron", "pitch"), ("rudder", "yaw")])
def test_derivative_backward_difference_with_frame_lead(surf, axis):
    """D = kd (3/2 du_k - 1/2 du_(k-1))/dt: the backward difference extrapolated half a frame."""
    kd = 0.01
    fdm = make_fdm(**{"whirl/control/enabled": 1,
                      f"whirl/control/{surf}/kd": kd})
    t, u = signal(300)
    args = (u, None) if axis == "pitch" else (np.zeros_like(u), u)
    y = drive(fdm, *args, record=(f"whirl/control/{surf}-cmd-rad",))
    y = y[f"whirl/control/{surf}-cmd-rad"]
    du = np.diff(np.concatenate(([0.0], u)))
    du_prev = np.concatenate(([0.0], du[:-1]))
    np.testing.assert_allclose(y, kd * (1.5 * du - 0.5 * du_prev) / DT, rtol=0, atol=1e-12)
    # the analytical derivative at the frame's own time, to O(dt^2) (a bare
    # backward difference is O(dt): it is the derivative half a frame back)
    w = 2 * np.pi * 3.0
    analytic = kd * 0.4 * w * np.cos(w * t)
    assert np.max(np.abs(y - analytic)[2:]) < 0.5 * kd * 0.4 * w ** 3 * DT ** 2


@pytest.mark.parametrize("surf,axis", [("aileron", "pitch"), ("rudder", "yaw")])
def test_filtered_derivative_matches_continuous_response(surf, axis):
    """D(s) = kd N s/(s + N): steady-state sine response against the closed form."""
    kd, n_f = 0.01, 100.0
    fdm = make_fdm(**{"whirl/control/enabled": 1, f"whirl/control/{surf}/kd": kd,
                      "whirl/control/derivative-filter-rad_s": n_f})
    t, u = signal(1200, freq_hz=8.0)          # 6 s at 8 Hz (50 rad/s, the whirl band)
    args = (u, None) if axis == "pitch" else (np.zeros_like(u), u)
    y = drive(fdm, *args, record=(f"whirl/control/{surf}-cmd-rad",))[f"whirl/control/{surf}-cmd-rad"]
    w = 2 * np.pi * 8.0
    gain = kd * 0.4 * w * n_f / np.hypot(n_f, w)
    analytic = gain * np.cos(w * t - np.arctan2(w, n_f))
    late = t > 1.0                             # the filter transient (10 ms) is long gone
    assert np.max(np.abs(y - analytic)[late]) < 0.03 * gain
    assert np.max(np.abs(y[late])) == pytest.approx(gain, rel=0.03)
    # and clearly not the ideal derivative, whose amplitude is kd*0.4*w
    assert np.max(np.abs(y[late])) < 0.95 * kd * 0.4 * w


def test_defaults_filter_derivative_at_simulink_n():
    fdm = make_fdm(defaults=True)
    assert fdm["whirl/control/derivative-filter-rad_s"] == 100.0


def test_pid_sum_and_total_command():
    kp, ki, kd = 0.3, 1.2, 0.004
    fdm = make_fdm(**{"whirl/control/enabled": 1,
                      "whirl/control/aileron/kp": kp,
                      "whirl/control/aileron/ki": ki,
                      "whirl/control/aileron/kd": kd})
    _, u = signal(200)
    pilot = np.full(200, 0.1)
    y = drive(fdm, u, pilot_ail=pilot,
              record=("whirl/control/aileron-cmd-rad",
                      "fcs/aileron-cmd-total-rad"))
    u_prev = np.concatenate(([0.0], u[:-1]))
    du = u - u_prev
    du_prev = np.concatenate(([0.0], du[:-1]))
    pid = (kp * u + np.cumsum(ki * DT * 0.5 * (u + u_prev))
           + kd * (1.5 * du - 0.5 * du_prev) / DT)
    np.testing.assert_allclose(y["whirl/control/aileron-cmd-rad"], pid,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(y["fcs/aileron-cmd-total-rad"],
                               0.1 * AIL_MAX + pid, rtol=0, atol=1e-12)


# ------------------------------------------------------- source selection ---

def test_source_selection():
    fdm = make_fdm()
    n = 50
    rng = np.random.default_rng(0)
    vals = rng.normal(size=(n, 4))
    for source, pick in ((0, lambda l, r: l), (1, lambda l, r: r),
                         (2, lambda l, r: 0.5 * (l + r))):
        fdm["whirl/control/source"] = source
        for i in range(n):
            pl, pr, yl, yr = vals[i]
            set_rates(fdm, pl, pr, yl, yr)
            fdm.run()
            assert fdm["whirl/control/pitch-rate-rad_sec"] == pick(pl, pr)
            assert fdm["whirl/control/yaw-rate-rad_sec"] == pick(yl, yr)


def test_default_source_is_mean_and_feeds_pid():
    fdm = make_fdm(**{"whirl/control/enabled": 1,
                      "whirl/control/aileron/kp": 1.0,
                      "whirl/control/rudder/kp": 1.0})
    set_rates(fdm, 0.2, 0.6, -0.1, 0.3)
    fdm.run()
    assert fdm["whirl/control/aileron-cmd-rad"] == pytest.approx(0.4)
    assert fdm["whirl/control/rudder-cmd-rad"] == pytest.approx(0.1)


# ------------------------------------------------------ actuator limits ---

@pytest.mark.parametrize("surf,maxrad", [("aileron", AIL_MAX),
                                         ("rudder", RUD_MAX)])
def test_rate_limit_and_clip(surf, maxrad):
    fdm = make_fdm()
    for _ in range(5):                       # past FGActuator's first frame
        fdm.run()
    fdm[f"fcs/{surf}-cmd-norm"] = 1.0        # full step
    pos = [fdm[f"fcs/{surf}-pos-deg"]]
    for _ in range(60):
        fdm.run()
        pos.append(fdm[f"fcs/{surf}-pos-deg"])
    pos = np.array(pos)
    step = np.diff(pos)
    max_step = 460.0 * DT
    assert np.all(step <= max_step + 1e-9)
    slewing = pos[1:] < maxrad / D2R - 1e-9
    np.testing.assert_allclose(step[slewing], max_step, rtol=0, atol=1e-9)
    assert pos[-1] == pytest.approx(maxrad / D2R, abs=1e-12)
    assert fdm[f"fcs/{surf}-pos-rad"] == pytest.approx(maxrad, abs=1e-15)
    # way beyond the stop: clipped at the stop; return starts immediately
    fdm[f"whirl/control/enabled"] = 1
    fdm[f"whirl/control/{surf}/kp"] = 10.0
    set_rates(fdm, 1.0, None, 1.0, None)
    for _ in range(50):
        fdm.run()
    assert fdm[f"fcs/{surf}-cmd-total-rad"] > 5 * maxrad
    assert fdm[f"fcs/{surf}-pos-rad"] == pytest.approx(maxrad, abs=1e-15)
    set_rates(fdm, 0.0, None, 0.0, None)
    fdm[f"fcs/{surf}-cmd-norm"] = -1.0
    before = fdm[f"fcs/{surf}-pos-deg"]
    fdm.run()
    assert before - fdm[f"fcs/{surf}-pos-deg"] == pytest.approx(max_step,
                                                                abs=1e-9)
    for _ in range(60):
        fdm.run()
    assert fdm[f"fcs/{surf}-pos-rad"] == pytest.approx(-maxrad, abs=1e-15)


def test_rate_limit_is_a_property():
    fdm = make_fdm(**{"whirl/control/rate-limit-deg_s": 100.0})
    for _ in range(3):
        fdm.run()
    fdm["fcs/aileron-cmd-norm"] = 0.5
    p0 = fdm["fcs/aileron-pos-deg"]
    fdm.run()
    fdm.run()
    assert fdm["fcs/aileron-pos-deg"] - p0 == pytest.approx(2 * 100.0 * DT,
                                                            abs=1e-9)


def test_surface_outputs_and_aileron_sides():
    fdm = make_fdm()
    fdm["fcs/aileron-cmd-norm"] = 0.25
    fdm["fcs/rudder-cmd-norm"] = -0.5
    for _ in range(100):
        fdm.run()
    a = fdm["fcs/aileron-pos-rad"]
    assert a == pytest.approx(0.25 * AIL_MAX, abs=1e-15)
    assert fdm["fcs/aileron-pos-deg"] == pytest.approx(5.0, abs=1e-12)
    assert fdm["fcs/left-aileron-pos-rad"] == a
    assert fdm["fcs/right-aileron-pos-rad"] == -a
    assert fdm["fcs/rudder-pos-rad"] == pytest.approx(-0.5 * RUD_MAX, abs=1e-15)
    assert fdm["fcs/rudder-pos-deg"] == pytest.approx(-12.5, abs=1e-12)
    assert fdm["fcs/aileron-pos-norm"] == pytest.approx(0.25, abs=1e-15)
    assert fdm["fcs/left-aileron-pos-norm"] == pytest.approx(0.25, abs=1e-15)
    assert fdm["fcs/right-aileron-pos-norm"] == pytest.approx(-0.25, abs=1e-15)
    assert fdm["fcs/rudder-pos-norm"] == pytest.approx(-0.5, abs=1e-15)
    # FGFCS ties left/right-aileron-pos-deg and rudder-pos-deg to the -rad
    assert fdm["fcs/left-aileron-pos-deg"] == pytest.approx(5.0, abs=1e-12)
    assert fdm["fcs/right-aileron-pos-deg"] == pytest.approx(-5.0, abs=1e-12)


# ------------------------------------------------- off = open loop exactly ---

SURFACE_PROPS = ("fcs/aileron-pos-rad", "fcs/rudder-pos-rad",
                 "fcs/aileron-cmd-total-rad", "fcs/rudder-cmd-total-rad",
                 "whirl/control/aileron-cmd-rad", "whirl/control/rudder-cmd-rad")


def test_disabled_is_pilot_pass_through_bit_for_bit():
    n = 300
    t = DT * np.arange(n)
    pilot_a = 0.8 * np.sin(2 * np.pi * 1.3 * t)
    pilot_r = 0.6 * np.cos(2 * np.pi * 0.7 * t)
    rng = np.random.default_rng(1)
    up, uy = rng.normal(size=n), rng.normal(size=n)

    gains = {f"whirl/control/{s}/{g}": v for s in ("aileron", "rudder")
             for g, v in (("kp", 0.5), ("ki", 3.0), ("kd", 0.02))}
    off = make_fdm(**gains)                  # enabled defaults to 0
    y_off = drive(off, up, uy, record=SURFACE_PROPS,
                  pilot_ail=pilot_a, pilot_rud=pilot_r)
    ref = make_fdm()                         # no gains, no rates
    y_ref = drive(ref, np.zeros(n), np.zeros(n), record=SURFACE_PROPS,
                  pilot_ail=pilot_a, pilot_rud=pilot_r)
    for name in SURFACE_PROPS:
        assert np.array_equal(y_off[name], y_ref[name]), name
    assert np.all(y_off["whirl/control/aileron-cmd-rad"] == 0.0)
    assert np.all(y_off["whirl/control/rudder-cmd-rad"] == 0.0)
    np.testing.assert_array_equal(y_off["fcs/aileron-cmd-total-rad"],
                                  pilot_a * AIL_MAX)


def test_switch_on_later_has_no_windup_and_no_derivative_kick():
    ki, kd = 4.0, 0.01
    fdm = make_fdm(**{"whirl/control/aileron/ki": ki,
                      "whirl/control/aileron/kd": kd})
    slope = 2.0                               # u = 1 + slope*t, never zero
    n_off, n_on = 200, 100
    u = 1.0 + slope * DT * np.arange(n_off + n_on)
    y_off = drive(fdm, u[:n_off])["whirl/control/aileron-cmd-rad"]
    assert np.all(y_off == 0.0)
    fdm["whirl/control/enabled"] = 1
    y_on = drive(fdm, u[n_off:])["whirl/control/aileron-cmd-rad"]
    # integral starts at 0 at the switch-on frame (trapezoid over the last
    # interval), derivative uses the true previous sample (no kick)
    up = u[n_off - 1:-1]
    uc = u[n_off:]
    expected = np.cumsum(ki * DT * 0.5 * (uc + up)) + kd * (uc - up) / DT
    np.testing.assert_allclose(y_on, expected, rtol=0, atol=1e-12)
    assert y_on[0] == pytest.approx(
        ki * DT * 0.5 * (u[n_off - 1] + u[n_off]) + kd * slope, rel=1e-9)
    # switching off again zeroes the output and resets the integrator
    fdm["whirl/control/enabled"] = 0
    y = drive(fdm, np.ones(5))["whirl/control/aileron-cmd-rad"]
    assert np.all(y == 0.0)
    fdm["whirl/control/enabled"] = 1
    fdm["whirl/control/aileron/kd"] = 0.0
    y = drive(fdm, np.ones(3))["whirl/control/aileron-cmd-rad"]
    np.testing.assert_allclose(y, ki * DT * np.arange(1, 4), rtol=1e-12)


# ---------------------------------------------------------------- backlash ---

def test_backlash_is_hysteresis():
    width = 2.0                               # deg, full width
    fdm = make_fdm(**{"whirl/control/aileron/backlash-deg": width})
    # slow triangle 0 -> 5 deg -> -5 deg (well under the rate limit)
    up = np.linspace(0.0, 0.25, 101)
    down = np.linspace(0.25, -0.25, 201)[1:]
    pilot = np.concatenate((up, down))
    y = drive(fdm, np.zeros(len(pilot)), pilot_ail=pilot,
              record=("fcs/aileron-actuator-pos-rad", "fcs/aileron-pos-deg"))
    act = y["fcs/aileron-actuator-pos-rad"] / D2R
    pos = y["fcs/aileron-pos-deg"]
    np.testing.assert_allclose(act, pilot * 20.0, atol=1e-9)
    # reference: play operator of width `width`
    ref = np.empty_like(act)
    prev = 0.0
    for i, a in enumerate(act):
        prev = min(max(prev, a - width / 2), a + width / 2)
        ref[i] = prev
    np.testing.assert_allclose(pos, ref, atol=1e-9)
    # on the way up pos lags by w/2, after reversal it stays put until the
    # actuator has moved back by w, then leads by w/2
    assert pos[100] == pytest.approx(5.0 - width / 2, abs=1e-9)
    i_rev = 100 + int(np.ceil(width / (0.5 * 20.0 / 200))) - 1
    assert np.all(pos[100:i_rev] == pos[100])
    assert pos[-1] == pytest.approx(-5.0 + width / 2, abs=1e-9)


def test_zero_backlash_is_exact():
    fdm = make_fdm()
    pilot = 0.3 * np.sin(np.linspace(0, 6, 200))
    y = drive(fdm, np.zeros(200), pilot_ail=pilot, pilot_rud=pilot,
              record=("fcs/aileron-actuator-pos-rad", "fcs/aileron-pos-rad",
                      "fcs/rudder-actuator-pos-rad", "fcs/rudder-pos-rad"))
    assert np.array_equal(y["fcs/aileron-actuator-pos-rad"],
                          y["fcs/aileron-pos-rad"])
    assert np.array_equal(y["fcs/rudder-actuator-pos-rad"],
                          y["fcs/rudder-pos-rad"])


# ------------------------------------------------------------ sensor model ---

SENSED = ("whirl/control/pitch-rate-rad_sec", "whirl/control/yaw-rate-rad_sec")


def _sensed(fdm, u):
    y = drive(fdm, u, -u, record=SENSED)
    return y[SENSED[0]], y[SENSED[1]]


def test_sensor_off_by_default_is_exact_even_with_parameters_set():
    params = {"whirl/control/sensor/lag-s": 0.01,
              "whirl/control/sensor/noise-rad_sec": 0.1,
              "whirl/control/sensor/delay-frames": 3,
              "whirl/control/sensor/quantum-rad_sec": 0.01}
    _, u = signal(100)
    p, y = _sensed(make_fdm(**params), u)      # sensor-model defaults to 0
    assert np.array_equal(p, u) and np.array_equal(y, -u)
    p, y = _sensed(make_fdm(**{"whirl/control/sensor-model": 1}), u)
    assert np.array_equal(p, u) and np.array_equal(y, -u)  # all effects 0


@pytest.mark.parametrize("frames", [1, 4, 20])
def test_sensor_delay_frames(frames):
    fdm = make_fdm(**{"whirl/control/sensor-model": 1,
                      "whirl/control/sensor/delay-frames": frames})
    _, u = signal(120)
    p, y = _sensed(fdm, u)
    expected = np.concatenate((np.zeros(frames), u[:-frames]))
    assert np.array_equal(p, expected)
    assert np.array_equal(y, -expected)


def tustin_lag_step(n, c1, dt=DT):
    """FGFilter's lag (Tustin of c1/(s + c1)) driven by a unit step from rest."""
    c = dt * c1
    ca, cb = c / (2 + c), (2 - c) / (2 + c)
    out, y, u_prev = np.empty(n), 0.0, 0.0
    for i in range(n):
        y = ca * (1.0 + u_prev) + cb * y
        u_prev = 1.0
        out[i] = y
    return out


def test_sensor_lag_first_order():
    tau = 0.02
    fdm = make_fdm(**{"whirl/control/sensor-model": 1,
                      "whirl/control/sensor/lag-s": tau})
    n = 100
    fdm.run()                         # FGFilter's first frame just initializes
    p, _ = _sensed(fdm, np.ones(n))
    # FGFilter lag = Tustin (bilinear) discretization of 1/(tau s + 1):
    np.testing.assert_allclose(p, tustin_lag_step(n, 1.0 / tau), rtol=0, atol=1e-14)
    # ~ analytical step response (Tustin sees the step at t = -dt/2)
    t = DT * np.arange(n) + DT / 2
    np.testing.assert_allclose(p, 1 - np.exp(-t / tau), atol=0.01)
    assert p[-1] == pytest.approx(1.0, abs=1e-6)


def test_sensor_quantization():
    q = 0.05
    fdm = make_fdm(**{"whirl/control/sensor-model": 1,
                      "whirl/control/sensor/quantum-rad_sec": q})
    _, u = signal(100)
    p, _ = _sensed(fdm, u)
    np.testing.assert_allclose(p, np.round(u / q) * q, atol=1e-15)


def test_sensor_noise_gaussian_and_reproducible():
    sigma = 0.05
    props = {"whirl/control/sensor-model": 1,
             "whirl/control/sensor/noise-rad_sec": sigma}
    u = np.full(2000, 0.3)
    p1, y1 = _sensed(make_fdm(**props), u)
    p2, _ = _sensed(make_fdm(**props), u)
    assert np.array_equal(p1, p2)              # fixed private seeds
    e = p1 - u
    assert abs(e.mean()) < 4 * sigma / np.sqrt(len(u))
    assert np.std(e) == pytest.approx(sigma, rel=0.1)
    assert not np.allclose(e, -(y1 + u))        # pitch, yaw independent


PER_SIDE_SENSED = tuple(f"whirl/control/per-side/{s}-{a}-dot-sensed-rad_sec"
                        for s in ("left", "right") for a in ("theta", "psi"))


def _per_side_sensed(fdm, n, rates=(0.3, -0.2, 0.1, 0.4)):
    out = np.empty((n, 4))
    for i in range(n):
        for prop, r in zip(("whirl/left/theta-dot-rad_sec", "whirl/left/psi-dot-rad_sec",
                            "whirl/right/theta-dot-rad_sec", "whirl/right/psi-dot-rad_sec"), rates):
            fdm[prop] = r
        assert fdm.run()
        out[i] = [fdm[p] for p in PER_SIDE_SENSED]
    return out, np.array(rates)          # left theta, left psi, right theta, right psi


def test_per_side_sensors_exact_while_the_sensor_model_is_off():
    fdm = make_fdm(**{"whirl/control/structure": 1, "whirl/control/sensor/noise-rad_sec": 0.1,
                      "whirl/control/sensor/quantum-rad_sec": 0.01})
    y, rates = _per_side_sensed(fdm, 50)
    assert np.array_equal(y, np.tile(rates, (50, 1)))


def test_per_side_sensor_noise_and_quantisation():
    """sensor.noise acts on each of the four rate sensors of the per-side law: independent, reproducible."""
    sigma = 0.05
    props = {"whirl/control/structure": 1, "whirl/control/sensor-model": 1,
             "whirl/control/sensor/noise-rad_sec": sigma}
    y1, rates = _per_side_sensed(make_fdm(**props), 2000)
    y2, _ = _per_side_sensed(make_fdm(**props), 2000)
    assert np.array_equal(y1, y2)
    e = y1 - rates
    assert np.all(np.abs(e.mean(axis=0)) < 4 * sigma / np.sqrt(len(e)))
    np.testing.assert_allclose(e.std(axis=0), sigma, rtol=0.1)
    assert np.max(np.abs(np.corrcoef(e.T) - np.eye(4))) < 0.1          # four independent sensors
    q = 0.25
    y, rates = _per_side_sensed(make_fdm(**{**props, "whirl/control/sensor/noise-rad_sec": 0.0,
                                            "whirl/control/sensor/quantum-rad_sec": q}), 5)
    np.testing.assert_allclose(y, np.tile(np.round(rates / q) * q, (5, 1)), atol=1e-15)


@pytest.mark.parametrize("bandwidth_hz", [0.0, 5.0, 30.0])
def test_servo_bandwidth_is_a_first_order_lag_on_the_controller_command(bandwidth_hz):
    """actuator.bandwidth_hz: Tustin of w/(s + w), w = 2 pi f, between the controller's command and the
    actuator, on the aileron and rudder (the paper PID) and on the elevator (per-side); 0 = exact bypass."""
    kp = 0.2
    fdm = make_fdm(**{"whirl/control/enabled": 1, "whirl/control/aileron/kp": kp,
                      "whirl/control/rudder/kp": kp, "whirl/control/servo/bandwidth-hz": bandwidth_hz})
    fdm.run()                         # FGFilter's first frame just initializes
    n = 60
    y = drive(fdm, np.ones(n), np.ones(n), record=("whirl/control/aileron-cmd-rad", "whirl/control/servo/aileron-rad",
                                                   "whirl/control/servo/rudder-rad", "fcs/aileron-cmd-total-rad"))
    assert np.all(y["whirl/control/aileron-cmd-rad"] == kp)
    ref = np.full(n, kp) if bandwidth_hz == 0 else kp * tustin_lag_step(n, 2 * np.pi * bandwidth_hz)
    np.testing.assert_allclose(y["whirl/control/servo/aileron-rad"], ref, rtol=0, atol=1e-14)
    np.testing.assert_allclose(y["whirl/control/servo/rudder-rad"], ref, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(y["fcs/aileron-cmd-total-rad"], y["whirl/control/servo/aileron-rad"])
    # the elevator command of the per-side law goes through the same servo
    fdm = make_fdm(**{"whirl/control/enabled": 1, "whirl/control/structure": 1, "whirl/control/use-elevator": 1,
                      "whirl/control/per-side/rolloff-s": 0.0, "whirl/control/k/elevator/left-theta-dot": kp,
                      "whirl/control/servo/bandwidth-hz": bandwidth_hz})
    fdm.run()
    y = drive(fdm, np.ones(n), record=("whirl/control/elevator-cmd-deg",))
    np.testing.assert_allclose(y["whirl/control/elevator-cmd-deg"], np.degrees(ref), rtol=1e-12, atol=1e-12)


def test_reset_restores_declared_defaults():
    """JSBSim quirk: reset_to_initial_conditions() resets every property
    declared in the system file to its XML default."""
    fdm = make_fdm(**{"whirl/control/enabled": 1,
                      "whirl/control/aileron/kp": 0.5})
    fdm.run()
    fdm.reset_to_initial_conditions(0)
    assert fdm["whirl/control/enabled"] == 0.0
    from pyjsb_whirl.jsb.fcs import gains as read_default_gains
    assert fdm["whirl/control/aileron/kp"] == pytest.approx(
        read_default_gains(REPO)["aileron.kp"])


# ---------------------------------------------------------- stock jsbsim ---

CONTRACT = (
    "whirl/control/enabled", "whirl/control/source",
    "whirl/control/aileron/kp", "whirl/control/aileron/ki",
    "whirl/control/aileron/kd", "whirl/control/rudder/kp",
    "whirl/control/rudder/ki", "whirl/control/rudder/kd",
    "whirl/control/rate-limit-deg_s", "whirl/control/aileron/backlash-deg",
    "whirl/control/rudder/backlash-deg", "whirl/control/sensor-model",
    "whirl/control/pitch-rate-rad_sec", "whirl/control/yaw-rate-rad_sec",
    "whirl/control/aileron-cmd-rad", "whirl/control/rudder-cmd-rad",
    "fcs/aileron-cmd-total-rad", "fcs/rudder-cmd-total-rad",
    "fcs/aileron-pos-rad", "fcs/rudder-pos-rad", "fcs/aileron-pos-deg",
    "fcs/rudder-pos-deg", "fcs/left-aileron-pos-rad",
    "fcs/right-aileron-pos-rad")


def test_stock_jsbsim_cli_loads_the_system(tmp_path):
    exe = shutil.which("jsbsim", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("jsbsim executable not installed")
    shutil.copytree(RIG_ROOT / "aircraft", tmp_path / "aircraft")
    shutil.copytree(SYSTEMS, tmp_path / "systems")
    res = subprocess.run(
        [exe, f"--root={tmp_path}", "--aircraft=rig", "--initfile=reset00",
         "--end=0.1", "--catalog", "--nohighlight"],
        capture_output=True, timeout=60, cwd=tmp_path)
    assert res.returncode == 0
    text = res.stdout.decode(errors="replace")
    for name in CONTRACT:
        assert name in text, name

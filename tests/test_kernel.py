"""The coupled run's scalar kernel against the equation-by-equation reference of nacelle.py, both forms."""
import math

import numpy as np
import pytest

from pyjsb_whirl.core import kernel, nacelle
from pyjsb_whirl.core.aero import hub_coefficients
from pyjsb_whirl.core.params import NacelleParams
from pyjsb_whirl.jsb.coupling import rotation_matrix

CASES = [
    ({}, 37.3, 1.1),
    ({"sense": -1}, 37.3, 1.1),
    ({"k_psi": 9.0, "c_psi": 0.03, "pivot_ratio": 0.4}, 52.0, 1.225),
    ({"sense": -1, "i_x": 2e-4, "omega": 250.0}, 30.0, 0.9),
    ({}, 0.0, 1.225),                       # hover: lambda = 0 limits
    ({}, 1000.0, 1.225),                    # lambda > 4: the series branch of A1-A3
]
FORMS = ("kinematic", "paper")
DT = 0.0025


def _samples(seed=3, n=6):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        x = tuple(rng.normal(size=4) * [0.02, 0.02, 0.8, 0.8])
        b = tuple(rng.normal(size=6) * [0.05, 0.5, 20.0, 0.05, 0.5, 20.0])
        yield x, b


def _channels(seed=17):
    rng = np.random.default_rng(seed)
    return tuple(rng.normal(size=12) * [0.05, 0.5, 20.0, 0.3, 5.0, 0.01, 0.05, 0.5, 20.0, 0.3, 5.0, 0.01])


def _setup(changes, speed, rho, form):
    p = NacelleParams().replace(**changes)
    k = kernel.constants(p, form)
    return p, k, hub_coefficients(p, speed, rho), kernel.coefficients(k, speed, rho)


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("changes,speed,rho", CASES)
def test_loads_and_acceleration_equal_reference(changes, speed, rho, form):
    p, k, c_ref, c = _setup(changes, speed, rho, form)
    for x, b in _samples():
        np.testing.assert_allclose(kernel.loads(k, c, x, b), nacelle.loads(p, c_ref, x, b, form),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(kernel.acceleration(k, c, x, b), nacelle.derivative(p, c_ref, x, b, form)[2:],
                                   rtol=1e-12, atol=1e-9)


def test_forms_differ_only_with_base_motion():
    """Without base motion both forms are the isolated nacelle; with a pitch rate they part."""
    p = NacelleParams()
    c = hub_coefficients(p, 36.0)
    x = (0.01, -0.02, 0.3, 0.1)
    assert nacelle.derivative(p, c, x, form="paper") == nacelle.derivative(p, c, x, form="kinematic")
    b = (0.0, 0.4, 0.0, 0.0, 0.0, 0.0)
    assert nacelle.derivative(p, c, x, b, "paper")[2] != pytest.approx(nacelle.derivative(p, c, x, b, "kinematic")[2])


def test_kinematic_hub_translation_sees_only_the_nacelle_rotation():
    """A body pitch rate q reaches the disk (A2, A3) and gyroscopic terms, not the hub-translation
    terms (a A1, a A2): F_z changes by -f0 A2 (psi rate) only through yaw, so with q alone
    F_z is unchanged and F_y = f0 A2 q / Omega."""
    p = NacelleParams()
    c = hub_coefficients(p, 36.0)
    fy, fz, *_ = nacelle.loads(p, c, (0.0,) * 4, (0.0, 0.5, 0.0, 0.0, 0.0, 0.0), "kinematic")
    assert fz == 0.0
    assert fy == pytest.approx(c.f0 * c.a2 * 0.5 / c.omega, rel=1e-12)
    fy_p, fz_p, *_ = nacelle.loads(p, c, (0.0,) * 4, (0.0, 0.5, 0.0, 0.0, 0.0, 0.0), "paper")
    assert fz_p == pytest.approx(-c.f0 * c.a * c.a1 * 0.5 / c.omega, rel=1e-12)


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("changes,speed,rho", CASES)
def test_step_equals_reference_rk4(changes, speed, rho, form):
    p, k, c_ref, c = _setup(changes, speed, rho, form)
    for x, b in _samples(seed=5):
        for dt in (DT, DT / 5):
            nodes = {0.0: b, 0.5 * dt: tuple(v * 1.1 for v in b), dt: tuple(v * 0.8 for v in b)}
            np.testing.assert_allclose(kernel.step(k, c, x, dt, nodes[0.0], nodes[0.5 * dt], nodes[dt]),
                                       nacelle.step(p, c_ref, x, dt, form=form, base_at=nodes.__getitem__),
                                       rtol=1e-12, atol=1e-13)


def test_paper_quadratic_step_equals_reference():
    """nacelle.step's own quadratic (paper form) and the kernel fed the same nodes."""
    p, k, c_ref, c = _setup({}, 38.0, 1.2, "paper")
    x, b = next(_samples(seed=9))
    al, ald, aldd, be, bed, bedd = b
    node = lambda t: (al + t * (ald + 0.5 * t * aldd), ald + t * aldd, aldd, be + t * (bed + 0.5 * t * bedd),
                      bed + t * bedd, bedd)
    np.testing.assert_allclose(kernel.step(k, c, x, DT, node(0.0), node(DT / 2), node(DT)),
                               nacelle.step(p, c_ref, x, DT, b, form="paper"), rtol=1e-12, atol=1e-13)


def test_long_run_stays_with_reference():
    """2000 steps near the flutter speed, where rounding differences would grow fastest."""
    p, k, c_ref, c = _setup({}, 38.1, 1.225, "kinematic")
    x_ref = x = (0.01, -0.005, 0.0, 0.0)
    b = (0.02, 0.1, 0.0, 0.0, 0.0, 0.0)
    for _ in range(2000):
        x = kernel.step(k, c, x, DT, b, b, b)
        x_ref = nacelle.step(p, c_ref, x_ref, DT, form="kinematic", base_at=lambda t: b)
    np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("form", FORMS)
def test_advance_fits_quadratics_through_both_ends(form):
    """Angles and body rates over the step: given at both ends, the reported slope at t kept."""
    p, k, c_ref, c = _setup({"sense": -1}, 36.0, 1.2, form)
    x, _ = next(_samples(seed=7))
    ch = _channels()
    rd = (ch[0] + 0.004, 0.9, ch[3] + 0.02, 1.5, ch[5] + 0.001, ch[6] - 0.002, -0.3, ch[9] - 0.01, -0.7,
          ch[11] - 0.002)
    out = kernel.advance(k, c, x, ch, DT, rd)

    def quad(v0, v1, s0):
        cc = 2 * (v1 - v0 - s0 * DT) / DT ** 2
        return (lambda t: v0 + s0 * t + 0.5 * cc * t * t), (lambda t: s0 + cc * t), cc

    A, Ad, add = quad(ch[0], rd[0], rd[1])
    Q, Qd, _ = quad(ch[3], rd[2], rd[3])
    B, Bd, bdd = quad(ch[6], rd[5], rd[6])
    R, Rd, _ = quad(ch[9], rd[7], rd[8])
    dA = lambda t: ch[5] + (rd[4] - ch[5]) * t / DT
    dB = lambda t: ch[11] + (rd[9] - ch[11]) * t / DT
    if form == "paper":
        base_at = lambda t: (A(t) + dA(t), Ad(t), add, B(t) + dB(t), Bd(t), bdd)
    else:
        base_at = lambda t: (A(t) + dA(t), Q(t), Qd(t), B(t) + dB(t), R(t), Rd(t))
    np.testing.assert_allclose(out[:4], nacelle.step(p, c_ref, x, DT, form=form, base_at=base_at),
                               rtol=1e-11, atol=1e-13)
    end = out[4:]
    np.testing.assert_allclose(end, (rd[0], Ad(DT), add, rd[2], Qd(DT), rd[4], rd[5], Bd(DT), bdd, rd[7], Rd(DT),
                                     rd[9]), rtol=1e-12)


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("mount", [False, True])
@pytest.mark.parametrize("tilt", [False, True])
@pytest.mark.parametrize("sense", [1, -1])
def test_outputs_against_independent_assembly(form, mount, tilt, sense):
    """Held coupling: mid-step rates, hub loads, the pivot moment (eqs 20 + 22 + gyro, or the mount), eq 23."""
    p, k, c_ref, c = _setup({"sense": sense}, 37.0, 1.2, form)
    x, _ = next(_samples(seed=11))
    ch = _channels()
    b = kernel.base_of(k, ch)
    thrust, fu, mu = 6.0, 0.2248, 0.7376
    o = kernel.outputs(k, c, x, ch, DT, thrust, mount, tilt, True, fu, mu, False, kernel.NO_MEMORY)
    fy, fz, my, mz, _, _ = nacelle.loads(p, c_ref, x, b, form)
    mth, mps = nacelle.mount_moment(p, x) if mount else nacelle.pivot_reaction(p, c_ref, x, b, form, gyro=True)
    np.testing.assert_allclose(o[:7], (fy, fz, my, mz, mth, mps, thrust), rtol=1e-10, atol=1e-12)
    acc = nacelle.derivative(p, c_ref, x, b, form)[2:]
    mid = (x[0] + DT / 2 * x[2], x[1] + DT / 2 * x[3], x[2] + DT / 2 * acc[0], x[3] + DT / 2 * acc[1])
    np.testing.assert_allclose(o[7:11], mid, rtol=1e-12)
    np.testing.assert_allclose(o[11:15], (fy, fz, my, mz), rtol=1e-12, atol=1e-13)
    r = rotation_matrix(x[0], x[1])
    t0 = thrust if tilt else 0.0
    force = r @ [t0, fy, -fz] - [t0, 0.0, 0.0]
    moment = r @ [0.0, mth, mps]
    for got, vec, unit in ((o[15:19], force, fu), (o[19:23], moment, mu)):
        norm = np.linalg.norm(vec)
        assert got[0] == pytest.approx(norm * unit, rel=1e-10)
        np.testing.assert_allclose(got[1:], vec / norm, rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("sense", [1, -1])
def test_eqs_20_22_and_gyro_sum_to_the_mount_moment(form, sense):
    """The moment on the airframe counted term by term (aero pivot moment, the nacelle's inertia,
    the rotor's gyroscopic moment -omega x h) is the spring and damper's, by eqs 5-6: nothing
    counted twice or left out. Without the gyroscopic term (eqs 20-22 as printed) it is not."""
    p = NacelleParams(sense=sense)
    c = hub_coefficients(p, 40.0, 1.2)
    for x, b in _samples(seed=21):
        full = nacelle.pivot_reaction(p, c, x, b, form, gyro=True)
        np.testing.assert_allclose(full, nacelle.mount_moment(p, x), rtol=1e-9, atol=1e-12)
        h = p.i_x * p.omega
        bare = nacelle.pivot_reaction(p, c, x, b, form, gyro=False)
        np.testing.assert_allclose(np.subtract(full, bare), (sense * h * (x[3] + b[4]), -sense * h * (x[2] + b[1])),
                                   rtol=1e-9, atol=1e-12)


def test_gyroscopic_moment_is_minus_omega_cross_h():
    """The gyroscopic term against the cross product, in nacelle axes (x fwd, y right, z down)."""
    for sense in (1, -1):
        p = NacelleParams(sense=sense)
        c = hub_coefficients(p, 40.0, 1.2)
        x, b = (0.0, 0.0, 0.3, -0.2), (0.0, 0.1, 0.0, 0.0, 0.05, 0.0)
        full = np.subtract(nacelle.pivot_reaction(p, c, x, b, gyro=True), nacelle.pivot_reaction(p, c, x, b, gyro=False))
        omega = np.array([0.7, x[2] + b[1], x[3] + b[4]])
        h = np.array([-sense * p.i_x * p.omega, 0.0, 0.0])
        np.testing.assert_allclose(full, -np.cross(omega, h)[1:], rtol=1e-12)


def test_zero_vector_gets_direction_x():
    p, k, c_ref, c = _setup({}, 37.0, 1.2, "kinematic")
    o = kernel.outputs(k, c, (0.0,) * 4, (0.0,) * 12, DT, 0.0, False, True, False, 1.0, 1.0, True, kernel.NO_MEMORY)
    assert o[15:19] == (0.0, 1.0, 0.0, 0.0) and o[19:23] == (0.0, 1.0, 0.0, 0.0)


def test_advance_and_outputs_is_advance_then_outputs():
    p, k, c_ref, c = _setup({"sense": -1}, 40.0, 1.2, "kinematic")
    x, _ = next(_samples(seed=13))
    ch = _channels()
    rd = (ch[0] + 0.001, 0.5, ch[3], 0.1, ch[5], ch[6], -0.2, ch[9], 0.3, ch[11])
    mem = (1.0, -2.0, 3.0, 0.1, -0.2, 0.3, 1.0)
    for predict in (False, True):
        rest = (5.0, False, True, True, 0.2248, 0.7376, predict, mem)
        cn = kernel.coefficients(k, 41.0, 1.19)
        out = kernel.advance_and_outputs(k, c, x, ch, DT, cn, rd, *rest)
        xc = kernel.advance(k, c, x, ch, DT, rd)
        assert out == xc + kernel.outputs(k, cn, xc[:4], xc[4:], DT, *rest)
        assert len(out) == len(kernel.STEP_NAMES) and all(math.isfinite(v) for v in out)
        assert (out[-len(mem):] == mem) is not predict          # held: the memory passes through


def _free_response(k, c, x0, b, t, n=400):
    """The nacelle's state at ``t`` from ``x0`` under the constant base motion ``b`` (RK4, n steps: exact to ~1e-14)."""
    x = x0
    for _ in range(n):
        x = kernel.step(k, c, x, t / n, b, b, b)
    return x


@pytest.mark.parametrize("sense", [1, -1])
def test_predicted_coupling_writes_the_values_of_the_next_instant(sense):
    """coupling=predicted: what is written after the state of t is, to second order in dt, what
    holds at t + dt, where JSBSim uses it: the FCS's angles and rates (Taylor's series, error
    O(dt^2) in the rates) and the force and moment on the airframe (2 F(t) - F(t - dt), O(dt^2)),
    checked against the nacelle's own motion from t - dt to t + dt, the errors' orders by halving
    dt. Held (0.2's) writes the mid-step angles and the loads of t, one step late: first order."""
    p, k, c_ref, c = _setup({"sense": sense}, 38.0, 1.2, "kinematic")
    ch = _channels()
    b = kernel.base_of(k, ch)
    x_start = _free_response(k, c, (0.01, -0.008, 0.0, 0.0), b, 0.2, 4000)    # on its modes (no fast transient)
    rest = (6.0, False, True, True, 1.0, 1.0)
    sig = kernel.span(kernel.OUTPUT_NAMES, kernel.SIGNAL_NAMES)
    mems = kernel.span(kernel.OUTPUT_NAMES, kernel.MEMORY_NAMES)

    def vec(s, at):                                        # magnitude x direction
        return np.array(s[at + 1:at + 4]) * s[at]

    errs = {}
    for dt in (0.004, 0.002, 0.001):
        x_prev = x_start
        x_now = _free_response(k, c, x_start, b, dt)
        x_next = _free_response(k, c, x_start, b, 2 * dt)
        for predict in (True, False):
            first = kernel.outputs(k, c, x_prev, ch, dt, *rest, predict, kernel.NO_MEMORY)
            o = kernel.outputs(k, c, x_now, ch, dt, *rest, predict, first[mems])
            true = kernel.outputs(k, c, x_next, ch, dt, *rest, False, kernel.NO_MEMORY)[sig]
            s = o[sig]
            errs[predict, dt] = (np.abs(np.subtract(s[:4], x_next)).max() / np.abs(x_next).max(),
                                 np.abs(vec(s, 8) - vec(true, 8)).max() / np.abs(vec(true, 8)).max(),
                                 np.abs(vec(s, 12) - vec(true, 12)).max() / np.abs(vec(true, 12)).max())
            if predict:                                    # the memory of t - dt, passed through when held
                assert first[mems][-1] == 1.0
                assert kernel.outputs(k, c, x_now, ch, dt, *rest, False, first[mems])[mems] == first[mems]
    for j, order in enumerate((2, 2, 2)):                  # FCS signals, force, moment
        for dt in (0.004, 0.002):
            ratio = errs[True, dt][j] / errs[True, dt / 2][j]
            assert 2 ** order * 0.8 < ratio < 2 ** (order + 1) * 1.25, (j, dt, ratio)   # at least that order
            held = errs[False, dt][j] / errs[False, dt / 2][j]
            assert 1.6 < held < 3.0, (j, dt, held)          # first order: half a step (FCS) or a step (loads) late
        assert errs[True, 0.001][j] < 0.1 * errs[False, 0.001][j]     # an order of magnitude at dt/2.5


@pytest.mark.parametrize("form", FORMS)
def test_equilibrium_zeroes_the_acceleration(form):
    """The static equilibrium of the step's kernel against the state matrix's (an independent solve)."""
    p = NacelleParams(k_psi=8.0)
    k = kernel.constants(p, form)
    c = kernel.coefficients(k, 42.0, 1.2)
    b = (0.03, 0.0, 0.0, -0.02, 0.0, 0.0)
    x = kernel.equilibrium(k, c, b)
    np.testing.assert_allclose(kernel.acceleration(k, c, x, b), (0.0, 0.0), atol=1e-10)
    a = nacelle.state_matrix(p, hub_coefficients(p, 42.0, 1.2))
    g0 = np.array(nacelle.derivative(p, hub_coefficients(p, 42.0, 1.2), (0.0,) * 4, b, form))[2:]
    np.testing.assert_allclose(x[:2], np.linalg.solve(a[2:, :2], -g0), rtol=1e-10)


def test_coefficients_do_not_depend_on_the_rotation_sense():
    """The coupling computes one set for counter-rotating nacelles."""
    k1, k2 = (kernel.constants(NacelleParams(sense=s)) for s in (1, -1))
    assert kernel.coefficients(k1, 44.0, 1.2) == kernel.coefficients(k2, 44.0, 1.2)


def test_named_contract_slices():
    """The coupling slices the kernel's tuples by name; every part is found once and in place."""
    assert kernel.span(kernel.STEP_NAMES, kernel.STATE_NAMES) == slice(0, 4)
    assert kernel.span(kernel.STEP_NAMES, kernel.CHANNEL_NAMES) == slice(4, 16)
    assert kernel.span(kernel.STEP_NAMES, kernel.SIGNAL_NAMES).stop == kernel.span(kernel.STEP_NAMES, kernel.MEMORY_NAMES).start
    assert kernel.span(kernel.STEP_NAMES, kernel.MEMORY_NAMES).stop == len(kernel.STEP_NAMES)
    with pytest.raises(ValueError):
        kernel.span(kernel.STEP_NAMES, ("hub_fy_n",))           # a load and a signal: ambiguous

"""The linear coupled model against independent results: the isolated nacelle, the heavy-airframe
limit, python-control's own interconnection, and the time-domain boundary search in JSBSim."""
import control
import numpy as np
import pytest

from pyjsb_whirl.core import flutter
from pyjsb_whirl.core.params import NacelleParams
from pyjsb_whirl.jsb import fcs
from pyjsb_whirl.linear import analysis, assembly, controllers, margins
from pyjsb_whirl.linear.structures import paper
from pyjsb_whirl.study.config import build_config
from pyjsb_whirl.study.experiment import coupled_boundary

from test_coupled import heavy_root


def assert_same_spectrum(a, b, rtol):
    """Every eigenvalue of ``a`` has one of ``b`` within rtol (and the counts agree): order-free."""
    a, b = np.asarray(a), np.asarray(b)
    assert len(a) == len(b)
    for x in a:
        assert np.min(np.abs(b - x)) <= rtol * (abs(x) + 1.0), x


def test_nacelle_block_is_the_isolated_nacelle():
    """The nacelle rows alone (the airframe held fixed) have flutter --model isolated's eigenvalues."""
    m = assembly.linearize(build_config(), 36.0)
    p = m.plant
    for site in m.sites:
        idx = [p.states.index(f"{site}_{q}") for q in ("theta_rad", "psi_rad", "theta_dot_rad_s", "psi_dot_rad_s")]
        block = np.linalg.solve(p.E[np.ix_(idx, idx)], p.A[np.ix_(idx, idx)])
        got = np.sort_complex(np.linalg.eigvals(block))
        ref = np.sort_complex(np.linalg.eigvals(flutter.state_matrix(NacelleParams(),
                                                                     flutter.hub_coefficients(NacelleParams(), 36.0))))
        np.testing.assert_allclose(got, ref, rtol=1e-5)


@pytest.mark.parametrize("formulation", ["consistent", "paper"])
def test_heavy_airframe_gives_the_isolated_critical_speed(tmp_path, formulation):
    cfg = build_config(sets=[f"formulation={formulation}"], root=heavy_root(tmp_path))
    pred = analysis.predict(cfg, 38.0, half_width=2.0, step=1.0, tol=1e-4)
    iso = flutter.critical_speed(NacelleParams()).critical_speed_mps
    for mode in ("symmetric", "antisymmetric"):
        assert pred[mode] == pytest.approx(iso, rel=1e-3), mode


def test_a_crossing_between_veering_modes_is_refined_on_a_coarse_grid():
    """Closed loop, the backward whirls at 41 and 43 rad/s veer near 48.8 m/s: on a 2 m/s grid the mode
    nearest the lower end's shape at 50 m/s is the other one. The refinement follows the mode through
    sub-brackets and finds the fine grid's crossing (it was the 2 m/s grid's interpolation, 48.99), a root
    of the real part (with the direct airframe linearisation; JSBSim's own happened to pick the mode)."""
    cfg = build_config(control="on")
    coarse = analysis.analyse(cfg, list(np.arange(30.0, 50.01, 2.0)), tol=1e-3, workers=1, airframe="direct")
    fine = analysis.analyse(cfg, list(np.arange(47.0, 50.01, 0.5)), tol=1e-3, workers=1, airframe="direct")
    assert coarse.critical_speed_mps == pytest.approx(fine.critical_speed_mps, abs=2e-3)
    tab = analysis.table_at(cfg, coarse.critical_speed_mps)[2]
    assert min(abs(e["eigenvalue"].real) for e in tab if e["kind"] == "whirl") < 0.02


def test_pencil_equals_the_standard_form_where_e_is_invertible():
    m = assembly.linearize(build_config(), 38.0)
    a, _, _, _ = m.plant.standard()
    assert_same_spectrum(m.plant.eigenvalues(), np.linalg.eigvals(a), rtol=1e-7)


def test_closed_loop_by_descriptor_equals_python_control_interconnect():
    """Two assemblies of the same loop: ours (descriptor feedback by names) and control.interconnect."""
    cfg = build_config(control="on")
    m = assembly.linearize(cfg, 40.0)
    settings = {**fcs.declared_defaults(cfg.root), **cfg.gains}
    ctrl = paper.paper_controller(m.sites, settings, cfg.options.dt)
    ours = controllers.closed_loop(m, ctrl).eigenvalues()
    a, b, c, d = m.plant.standard()
    plant = control.ss(a, b, c, d, inputs=m.plant.inputs, outputs=m.plant.outputs, name="plant")
    k = control.ss(ctrl.A, ctrl.B, ctrl.C, ctrl.D, inputs=ctrl.inputs, outputs=ctrl.outputs, name="k")
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")             # the plant's other outputs are unused on purpose
        loop = control.interconnect([plant, k], inplist=["elevator_rad"], outlist=["alpha_rad"])
    assert_same_spectrum(ours, np.linalg.eigvals(loop.A), rtol=1e-6)


@pytest.mark.parametrize("structure", ["paper", "per-side"])
def test_paper_form_antisymmetric_mode_is_out_of_the_surfaces_reach(structure):
    """Paper formulation, co-rotating: L - R obeys the isolated equations, whatever the controller
    (the mean-rate PID, or the per-side gain matrix that feeds L - R back)."""
    cfg = build_config(sets=["formulation=paper", f"structure={structure}"], control="on")
    m, sys, poles = analysis.system_at(cfg, 40.0)
    iso = [mo.eigenvalue for mo in flutter.modes(NacelleParams(), 40.0)]
    lam = sys.eigenvalues()
    for e in iso:
        assert np.min(np.abs(lam - e)) < 1e-6 * abs(e)


@pytest.mark.parametrize("sets, control_", [([], "off"), (["formulation=paper"], "off")])
def test_agrees_with_the_time_domain_search_per_mode(sets, control_):
    """Within 0.5 % for every whirl mode (open loop), the JSBSim search started at the prediction."""
    cfg = build_config(sets=sets, control=control_)
    pred = analysis.predict(cfg, 38.0, half_width=4.0)
    doc = coupled_boundary(cfg, predictions=pred, report_run=False)
    for m in doc.modes:
        assert m["critical_speed_mps"] == pytest.approx(pred[m["symmetry"]], rel=0.005), m["symmetry"]
        assert m["simulations"] <= 4
    assert doc.critical_speed_mps == pytest.approx(min(pred.values()), rel=0.005)


@pytest.mark.parametrize("sets", [["structure=paper"], ["structure=paper", "rotation=counter"],
                                  ["dt=0.00125"]])
def test_closed_loop_aircraft_boundary_agrees_with_the_time_domain(sets):
    """Closed loop: the aircraft's boundary, its lowest whirl mode, within 0.5 %: the paper's PID, and the
    per-side design (the default; at dt/2: at dt the time domain sits 0.55 % above the continuous model,
    at dt/2 0.3 %, converging on it)."""
    cfg = build_config(sets=sets, control="on")
    pred = analysis.predictions_for(cfg)
    low = min(pred, key=pred.get)
    doc = coupled_boundary(cfg, predictions=pred, report_run=False)
    assert doc.critical_mode == low
    assert doc.critical_speed_mps == pytest.approx(pred[low], rel=0.005)


def test_margins_are_computed_from_the_loop_response():
    cfg = build_config(sets=["formulation=paper"], control="on")
    m = assembly.linearize(cfg, 38.1)
    ctrl = paper.paper_controller(m.sites, {**fcs.declared_defaults(cfg.root), **cfg.gains}, 0.0025)
    mg = margins.margins(m, ctrl)
    assert set(mg) == {"aileron_rad", "rudder_rad"}
    # the gain margin is where |L| = 1/GM at the phase crossover: check it on the response itself
    for surf, e in mg.items():
        if e["gain_margin_db"] is not None:
            resp = margins.loop_gain(m, ctrl, surf, [e["phase_crossover_rad_s"]])[0]
            assert 20 * np.log10(1 / abs(resp)) == pytest.approx(e["gain_margin_db"], abs=0.2)


@pytest.mark.parametrize("structure", ["per-side", "paper"])
def test_root_locus_scales_the_controller_in_force(structure):
    """Scale 1 is the closed loop of the structure in force, scale 0 the open loop (plus the controller's
    own poles): the locus of the per-side default moves its gain matrix, not the paper's PID."""
    on = build_config(sets=[f"structure={structure}"], control="on")
    off = build_config(sets=[f"structure={structure}"], control="off")
    locus = analysis.root_locus(on, 44.0, [0.0, 1.0])
    lam = {k: np.array([complex(e["real"], e["imag"]) for e in p["eigenvalues"]]) for k, p in zip((0, 1), locus)}
    closed = analysis.system_at(on, 44.0)[1].eigenvalues()
    open_ = analysis.system_at(off, 44.0)[1].eigenvalues()
    whirl = lambda z: np.sort_complex(z[(np.abs(z.imag) > 20) & (np.abs(z.imag) < 150) & (z.imag > 0)])
    np.testing.assert_allclose(whirl(lam[1]), whirl(closed), rtol=1e-6)
    for z in whirl(open_):
        assert np.min(np.abs(lam[0] - z)) < 1e-6 * abs(z)
    assert max(np.min(np.abs(lam[0] - z)) for z in whirl(lam[1])) > 1.0      # the gains move a whirl mode

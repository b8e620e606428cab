"""Test-session setup: one BLAS thread (as the package sets for itself) before numpy loads; the markers.

Two markers (``pyproject.toml``) select a quick suite, ``pytest -m "not slow and not jsbsim"``:

* ``jsbsim``: the test touches JSBSim, set here for every test, from the source: a test is marked when
  its function, a fixture it uses or anything they reference (followed through the test modules and the
  package, function by function) builds a ``jsbsim.FGFDMExec`` or starts a process (the CLI, the stock
  ``jsbsim``, a benchmark). Names that reach nothing of that kind (``build_config``, ``fcs_source``,
  the core) leave a test unmarked. Unmarked tests run with ``jsbsim.FGFDMExec`` replaced by a
  function that fails the test, so a rule that missed a path shows at once.
* ``slow``: the tests in :data:`SLOW`, measured above about 2 s each (``--durations``, one file at a
  time, on a loaded 2-core machine); new slow tests go there.
"""
import ast
import functools
import inspect
import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

TESTS = Path(__file__).resolve().parent
PKG = TESTS.parent / "pyjsb_whirl"

#: test file -> its tests measured above ~2 s: a function's name stands for all its parameter cases, a
#: ``name[case]`` for that case alone (a module fixture's set-up counts for the first test that uses it)
SLOW = {
    "test_api.py": {"test_linear_returns_models_and_the_mode_table", "test_simulate_frame_equals_the_csv_log"},
    "test_bad_input.py": {
        "test_bad_input[unknown --set]", "test_bad_input[elevator under paper]", "test_bad_input[dt too coarse]",
        "test_bad_input[Dask that does not answer]", "test_bad_input_console",
        "test_error_with_stderr_closed_stays_off_stdout", "test_output_onto_a_full_disk_is_one_line_and_exit_2",
        "test_script_name_the_output_encoding_cannot_show"},
    "test_benchmarks.py": {"test_benchmark_runs"},
    "test_bounds.py": {"test_the_shipped_loop_does_not_beat_the_bound"},
    "test_design_gradient.py": {"test_the_gradient_search_raises_the_boundary_within_a_small_budget",
                                "test_the_gradient_is_the_finite_differences"},
    "test_damping.py": {"test_long_record_slow_growth_or_decay_is_identified"},
    "test_blas_threads.py": {
        "test_a_forked_worker_limits_its_blas_at_run_time",
        "test_limit_blas_threads_limits_the_libraries_already_loaded"},
    "test_cli_runs.py": {
        "test_flight_log_has_its_metadata_beside_it", "test_flight_log_is_byte_identical_run_to_run",
        "test_json_is_json_alone_and_jsbsim_talks_on_stderr",
        "test_run_writes_log_with_units_and_json"},
    "test_config_property.py": {
        "test_any_set_value_gives_a_config_or_one_user_error",
        "test_any_toml_value_gives_a_config_or_one_user_error"},
    "test_control.py": {
        "test_each_surface_adds_damping_at_the_open_loop_boundary",
        "test_switch_off_gives_exactly_the_open_loop_run"},
    "test_convergence.py": {"test_the_converged_open_loop_boundary_meets_the_linear_model"},
    "test_coupled.py": {"test_heavy_airframe_reproduces_isolated_eigenvalue[33.0-kinematic]"},
    "test_coupled_boundary.py": {
        "test_both_damping_methods_agree_on_coupled_runs[44.0-on]",
        "test_both_damping_methods_agree_on_coupled_runs[46.0-on]",
        "test_halving_dt_moves_boundary_less_than_half_percent",
        "test_halving_dt_moves_closed_loop_boundary_toward_the_linear_model",
        "test_open_loop_boundary_close_to_isolated_and_bracketed"},
    "test_disturbance.py": {
        "test_the_pilot_holds_speed_and_wings_level_in_turbulence", "test_turbulence_intensity_is_the_levels",
        "test_vertical_gust_raises_alpha_by_u_over_v_at_its_onset"},
    "test_fast_loop.py": {
        "test_commands_that_run_no_simulation_import_no_numba",
        "test_restated_functions_return_the_kernels_floats",
        "test_without_numba_the_pure_path_is_taken_and_logs_the_same",
        "test_workers_forked_before_any_run_load_the_kernel_themselves"},
    "test_full_disk.py": {"test_flight_log_on_a_full_disk"},
    "test_init.py": {"test_the_variant_runs_on_its_own_root_and_its_edits_count"},
    "test_gain_sets.py": {
        "test_every_shipped_set_raises_the_boundary_and_destabilises_nothing_below_it",
        "test_in_jsbsim_every_mode_decays_just_below_a_sets_boundary",
        "test_commands_that_close_the_loop_later_refuse_it_too"},
    "test_install.py": {
        "test_installed_package_runs_from_another_folder_on_its_own_root",
        "test_root_option_still_selects_another_root", "test_the_readmes_run_command_works_from_another_folder",
        "test_wheel_carries_the_package_and_the_jsbsim_root"},
    "test_jsbsim_files.py": {"test_the_declarations_leave_pyjsb_whirl_run_unchanged"},
    "test_layers.py": {"test_the_core_imports_without_python_control"},
    "test_linear.py": {
        "test_agrees_with_the_time_domain_search_per_mode",
        "test_closed_loop_aircraft_boundary_agrees_with_the_time_domain",
        "test_heavy_airframe_gives_the_isolated_critical_speed",
        "test_margins_are_computed_from_the_loop_response"},
    "test_linear_export.py": {
        "test_the_mat_file_holds_the_closed_loop_in_matlabs_layout",
        "test_the_npz_file_holds_the_models_in_memory"},
    "test_linear_workers.py": {
        "test_a_spawned_worker_uses_this_process_airframe_method", "test_analyse_in_workers_equals_analyse_here",
        "test_default_workers"},
    "test_outputs.py": {"test_reproduce_may_rewrite_its_own_outputs_and_nothing_else"},
    "test_modal_filter.py": {"test_the_interval_covers_the_truth_as_often_as_it_claims",
                             "test_time_domain_and_linear_model_agree_mode_by_mode",
                             "test_a_record_is_lengthened_until_the_interval_excludes_zero"},
    "test_params_cli.py": {"test_console_json_contract"},
    "test_schedule.py": {"test_the_linear_model_at_44_mps_takes_the_schedule_there",
                         "test_the_fcs_authority_is_the_linear_ones_and_a_constant_schedule_the_scaled_gains"},
    "test_design_cli.py": {"test_the_highest_qualified_candidate_is_the_design"},
    "test_pareto.py": {"test_cli_refusals", "test_front_on_stubbed_runs",
                       "test_linear_boundary_at_a_0_is_the_open_loops_and_rises_with_authority",
                       "test_turbulence_rates_of_the_shipped_loop_and_of_a_0"},
    "test_per_side.py": {
        "test_design_cli_bad_input_is_one_line_and_exit_2", "test_jsbsim_boundary_brackets_the_linear_one",
        "test_jsbsim_closed_loop_agrees_with_linear",
        "test_jsbsim_servo_is_the_lag_of_its_bandwidth_and_agrees_with_linear",
        "test_servo_is_the_first_order_lag_of_its_bandwidth_in_the_loop"},
    "test_plots.py": {"test_figure11", "test_figure11_from_real_sweep_frame", "test_time_response_figure",
                      "test_figure11_draws_the_modal_filter_with_its_band_and_marks_a_foreign_shape",
                      "test_loop_figure_wraps_the_phase_marks_the_margins_and_adds_nyquist"},
    "test_qualify.py": {
        "test_api_refusals[<lambda>-unknown disturbance spec 'hard']",
        "test_backlash_makes_a_limit_cycle_between_the_open_and_closed_loop_boundaries",
        "test_cli_controllers_refusals", "test_cli_refusals",
        "test_envelope_on_a_dask_cluster_equals_the_local_one", "test_limit_cycles_refusals",
        "test_open_loop_below_the_isolated_boundary_survives_the_whole_default_spec",
        "test_unreachable_dask_scheduler_is_one_line"},
    "test_results.py": {"test_the_linear_analysis_document_is_the_cli_json_of_before",
                        "test_the_design_document_is_the_dict_of_before"},
    "test_settings.py": {"test_run_set_control_on_closes_the_loop"},
    "test_shipped_paths.py": {"test_run_finds_the_shipped_script_from_another_folder"},
    "test_signals.py": {
        "test_ctrl_c_of_the_process_group", "test_sigkill_of_the_parent_takes_its_workers",
        "test_sigterm_of_the_parent"},
    "test_store.py": {
        "test_a_held_folder_is_refused_naming_the_holder", "test_concurrent_sweeps_into_one_folder",
        "test_the_lock_is_reentrant_in_one_process_and_released_by_the_last"},
    "test_sweep.py": {
        "test_dask_cluster_gives_the_same_file", "test_dead_worker_with_each_start_method",
        "test_in_process_sweep_gives_the_same_rows_as_workers", "test_start_methods_give_the_same_file",
        "test_sweep_rows_and_columns", "test_unreachable_dask_scheduler",
        "test_worker_killed_mid_run_loses_only_its_case", "test_dask_local_cluster_has_the_workers_asked_for"},
}

# ---------------------------------------------------------------- which tests reach JSBSim

#: calls that start another process
_PROCESS_CALLS = {getattr(subprocess, n) for n in ("run", "Popen", "call", "check_call", "check_output")}


def _ours(module_name: str | None) -> bool:
    mod = sys.modules.get(module_name or "")
    path = getattr(mod, "__file__", None)
    return path is not None and (Path(path).is_relative_to(PKG) or Path(path).is_relative_to(TESTS))


@functools.cache
def _parsed(module_name: str):
    """(top-level definitions by name: functions, classes and assigned names; the module's import
    bindings anywhere in it, function-level ones too: local name -> dotted target)."""
    path = sys.modules[module_name].__file__
    tree = ast.parse(Path(path).read_text())
    package = module_name if path.endswith("__init__.py") else module_name.rpartition(".")[0]
    binds = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                binds[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            for a in node.names:
                binds[a.asname or a.name] = f"{mod}.{a.name}"
    defs = {}
    for n in tree.body:
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            defs[n.name] = n
        elif isinstance(n, (ast.Assign, ast.AnnAssign)) and n.value is not None:
            for t in (n.targets if isinstance(n, ast.Assign) else [n.target]):
                for name in ast.walk(t):
                    if isinstance(name, ast.Name):
                        defs[name.id] = n.value
    return defs, binds


def _chains(node):
    """Every dotted name the definition uses: ``Name`` and ``Name.attr.attr`` chains."""
    for n in ast.walk(node):
        chain = []
        while isinstance(n, ast.Attribute):
            chain.append(n.attr)
            n = n.value
        if isinstance(n, ast.Name):
            yield [n.id, *reversed(chain)]


@functools.cache
def _lookup(dotted: str):
    """The object a dotted import target names (``pkg.mod.func``), importing what it must; None if nothing."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = __import__(".".join(parts[:i]), fromlist=["_"])
        except Exception:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr, None)
        return obj
    return None


#: the libraries a path to JSBSim can pass through (the rest, numpy to pytest, cannot)
_THROUGH = {"pyjsb_whirl", "jsbsim", "subprocess"}


@functools.cache
def _resolve(module_name: str, chain: tuple[str, ...]):
    """What ``chain`` names in ``module_name``: a node (module, top-level name), ``"seed"`` or None."""
    defs, binds = _parsed(module_name)
    head, value = chain[0], getattr(sys.modules[module_name], chain[0], None)
    target = binds.get(head) or (value.__name__ if isinstance(value, types.ModuleType) else None)
    if target is not None and target.split(".")[0] not in _THROUGH and not _ours(target.split(".")[0]):
        return None                                         # numpy, pytest, ...: nothing there reaches JSBSim
    if head in defs and head not in binds and not isinstance(value, types.ModuleType):
        return (module_name, head)                          # defined here (``jsbsim = importorskip()`` is not)
    if head in binds:
        mod, _, name = binds[head].rpartition(".")
        if _ours(mod) and name in _parsed(mod)[0]:          # defined at the top of one of our modules
            return (mod, name)
        obj = _lookup(binds[head])
    elif value is None:
        return None                                         # a local name, a builtin
    else:
        obj = value
    for attr in chain[1:]:                                  # down to one of our functions or classes (a method
        if obj is None or _node(obj) is not None:           # stands for its class), or to a seed
            break
        obj = getattr(obj, attr, None)
    return _node(obj)


def _node(obj):
    try:
        obj = inspect.unwrap(obj) if callable(obj) else obj
    except Exception:
        return None
    if isinstance(obj, functools.partial):
        obj = obj.func
    jsbsim = sys.modules.get("jsbsim")
    try:
        if obj is not None and (jsbsim is not None and obj is getattr(jsbsim, "FGFDMExec", None)
                                or obj in _PROCESS_CALLS):
            return "seed"
    except TypeError:                                       # an unhashable object
        pass
    if isinstance(obj, (types.FunctionType, type)) and _ours(getattr(obj, "__module__", None)):
        top = obj.__qualname__.split(".")[0]
        if top in _parsed(obj.__module__)[0]:
            return (obj.__module__, top)
    return None


@functools.cache
def _uses(node) -> frozenset:
    module_name, name = node
    definition = _parsed(module_name)[0][name]
    chains = {tuple(c) for c in _chains(definition)}
    return frozenset(r for r in (_resolve(module_name, c) for c in chains) if r is not None)


_REACHES: dict = {}


def reaches_jsbsim(node) -> bool:
    """True when ``node`` (module, top-level name) uses, directly or through what it uses, an FDM or a process."""
    if node not in _REACHES:
        seen, todo = {node}, [node]
        while todo:                                   # everything reachable, then each one's answer
            for r in _uses(todo.pop()):
                if r != "seed" and r not in seen and r not in _REACHES:
                    seen.add(r)
                    todo.append(r)
        answer = {n: _REACHES.get(n, "seed" in _uses(n)) for n in seen}
        changed = True
        while changed:
            changed = False
            for n in seen:
                if not answer[n] and any(answer.get(r, _REACHES.get(r, False)) for r in _uses(n) if r != "seed"):
                    answer[n] = changed = True
        _REACHES.update(answer)
    return _REACHES[node]


def touches_jsbsim(item) -> bool:
    funcs = [getattr(item, "function", None)]
    info = getattr(item, "_fixtureinfo", None)
    for name in getattr(item, "fixturenames", ()):
        for fixturedef in (info.name2fixturedefs.get(name, ()) if info else ()):
            funcs.append(fixturedef.func)
    for f in funcs:
        node = _node(f) if f is not None else None
        if node == "seed" or node is not None and reaches_jsbsim(node):
            return True
    return False


@pytest.hookimpl(tryfirst=True)              # before -m deselects by the markers
def pytest_collection_modifyitems(config, items):
    for item in items:
        if touches_jsbsim(item):
            item.add_marker(pytest.mark.jsbsim)
        slow = SLOW.get(Path(str(item.fspath)).name, ())
        if item.name in slow or getattr(item, "originalname", item.name) in slow:
            item.add_marker(pytest.mark.slow)


@pytest.fixture(autouse=True)
def _no_jsbsim_unless_marked(request, monkeypatch):
    """A test not marked ``jsbsim`` that builds an FDM fails: the marking above missed a path to JSBSim."""
    try:
        import jsbsim
    except ImportError:
        return
    if request.node.get_closest_marker("jsbsim") is None:
        def refuse(*args, **kwargs):
            pytest.fail(f"{request.node.nodeid} builds a JSBSim FDM but is not marked jsbsim "
                        f"(tests/conftest.py: touches_jsbsim did not see the path)")
        monkeypatch.setattr(jsbsim, "FGFDMExec", refuse)

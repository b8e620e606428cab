"""The ``jsbsim`` and ``slow`` markers (tests/conftest.py): the rule follows the package, the table names tests."""
import ast
import importlib
from pathlib import Path

import pytest

import conftest

TESTS = Path(__file__).resolve().parent


def test_every_slow_entry_names_a_test_of_its_file():
    for file, names in conftest.SLOW.items():
        tree = ast.parse((TESTS / file).read_text())
        functions = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
        for name in names:
            assert name.split("[")[0] in functions, f"{file}: SLOW names {name}, not a test there"


@pytest.mark.parametrize("module,name,reaches", [
    ("pyjsb_whirl.jsb.fdm", "make_fdm", True),                  # builds the FDM
    ("pyjsb_whirl.jsb.simulation", "Simulation", True),
    ("pyjsb_whirl.study.api", "simulate", True),                 # through Simulation
    ("pyjsb_whirl.cli", "main", True),                           # through the commands' table
    ("pyjsb_whirl.study.sweep", "sweep", True),                  # its default case runner, in workers
    ("pyjsb_whirl.jsb.fdm", "script_dt_and_end", False),         # reads XML beside make_fdm
    ("pyjsb_whirl.study.config", "build_config", False),
    ("pyjsb_whirl.jsb.fcs_source", "generate", False),
    ("pyjsb_whirl.core.flutter", "critical_speed", False),
])
def test_the_rule_follows_the_package_function_by_function(module, name, reaches):
    importlib.import_module(module)
    assert conftest.reaches_jsbsim((module, name)) is reaches


def test_unmarked_tests_cannot_build_an_fdm():
    """This test reaches nothing of JSBSim, so the guard is on: building an FDM fails it."""
    jsbsim = pytest.importorskip("jsbsim")
    with pytest.raises(pytest.fail.Exception, match="not marked jsbsim"):
        jsbsim.FGFDMExec(None)

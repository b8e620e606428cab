"""The linear analysis in worker processes: the same document as in this process, whatever runs where."""
import concurrent.futures as cf
import multiprocessing
import subprocess
import sys
import threading

import numpy as np
import pytest

from pyjsb_whirl.core import processes
from pyjsb_whirl.linear import analysis
from pyjsb_whirl.study.config import build_config

FORK = "fork" in multiprocessing.get_all_start_methods()


def spectra(doc):
    return [np.array([e["eigenvalue"] for e in table]) for table in doc.tables]


@pytest.mark.parametrize("sets", [[], ["flow=aircraft", "base_motion=paper", "control=on"]])
def test_analyse_in_workers_equals_analyse_here(sets):
    """The grid and the Brent refinement of each crossing (one task per mode) in two workers give
    the document of one process, bit for bit (each linearisation is the same computation)."""
    cfg = build_config(sets=sets)
    speeds = [36.0, 44.0, 60.0, 68.0]
    here = analysis.analyse(cfg, speeds, workers=1)
    there = analysis.analyse(cfg, speeds, workers=2)
    assert here.critical_speed_mps is not None            # a crossing: the refinement ran in the workers
    assert there.to_dict() == here.to_dict()                                # floats compared exactly
    for a, b in zip(spectra(there), spectra(here)):
        assert np.array_equal(a, b)
    assert there.tracks == here.tracks
    for a, b in zip(there.models, here.models):
        assert np.array_equal(a.plant.A, b.plant.A) and np.array_equal(a.plant.E, b.plant.E)


def test_a_spawned_worker_uses_this_process_airframe_method():
    """A spawned worker imports the package afresh: the airframe method is no state of a process but
    goes with each task (the airframe option)."""
    cfg = build_config()
    _, here = analysis._grid_table(cfg, 40.0, None, "direct")
    with processes.worker_pool(2, "spawn") as pool:
        [(model, there)] = processes.ordered_map(pool, analysis._grid_table, [(cfg, 40.0, None, "direct")])
    assert np.array_equal([e["eigenvalue"] for e in there], [e["eigenvalue"] for e in here])
    _, fgl = analysis._grid_table(cfg, 40.0, None, "fglinearization")
    assert not np.array_equal([e["eigenvalue"] for e in there], [e["eigenvalue"] for e in fgl])


def fails_at(x):
    if x >= 2:
        raise ValueError(f"task {x}")
    return x


def test_ordered_map_keeps_the_order_and_raises_the_first_failure():
    with processes.worker_pool(2) as pool:
        assert processes.ordered_map(pool, fails_at, [(1,), (0,), (1,)]) == [1, 0, 1]
    with pytest.raises(ValueError, match="task 2"):
        with processes.worker_pool(2) as pool:
            processes.ordered_map(pool, fails_at, [(0,), (2,), (3,)])
    assert processes.ordered_map(None, fails_at, [(1,), (0,)]) == [1, 0]


def test_analyse_fails_as_in_one_process():
    cfg = build_config()
    with pytest.raises(ValueError, match="outside the trim range"):
        analysis.analyse(cfg, [40.0, 90.0, 95.0], workers=2)


@pytest.mark.skipif(not (FORK and sys.platform.startswith("linux")), reason="workers by default only where they fork")
def test_default_workers():
    """Workers where they fork (a fresh process, as the CLI sets itself up), else this process."""
    code = ("from pyjsb_whirl.core.processes import limit_blas_threads; limit_blas_threads(); "
            "from pyjsb_whirl.core import processes; from pyjsb_whirl.linear import analysis, assembly; "
            "print(analysis.analysis_workers(81), analysis.analysis_workers(analysis.SPEEDS_PER_WORKER - 1), "
            "processes.usable_cpus())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    big, small, cpus = map(int, out)
    assert big == min(cpus, 81 // analysis.SPEEDS_PER_WORKER) and small == 1
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert analysis.analysis_workers(81) == 1              # no fork with a thread running
    finally:
        stop.set()
        t.join()
    with cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as pool:
        assert pool.submit(analysis.analysis_workers, 81).result() == 1       # never workers of workers

"""The benchmark scripts still run against the package's API (a few steps each; no timing is asserted)."""
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks"


@pytest.mark.parametrize("script, args", [("bench_nacelle.py", []), ("profile_linear.py", []),
                                          ("bench_coupling.py", ["--steps", "20", "--repeat", "1"]),
                                          ("bench_realair.py", ["--seconds", "0.2", "--repeat", "1"]),
                                          ("bench_design.py", ["--budget", "20"]),
                                          ("bench_identification.py", ["--records", "1,2"])])
def test_benchmark_runs(script, args):
    proc = subprocess.run([sys.executable, str(BENCH / script), *args, "--json"], capture_output=True, text=True,
                          cwd=BENCH, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip().startswith("{")

"""Test-session setup: one BLAS thread (as the package sets for itself) before numpy loads."""
import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

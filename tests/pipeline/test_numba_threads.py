"""The stage packages select a threading layer that exits cleanly (pipeline/numba_threads.py)."""
import os
import subprocess
import sys

CODE = """
import dem
import numba
from numba import njit, prange

@njit(parallel=True)
def f(n):
    s = 0.0
    for i in prange(n):
        s += i
    return s

assert f(1000) == 499500.0
print(numba.threading_layer())
"""


def test_parallel_kernel_runs_on_omp_or_workqueue_never_tbb_and_the_process_exits():
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    r = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() in ("omp", "workqueue")


def test_workqueue_fallback_when_omp_cannot_be_loaded():
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    code = "import numba.np.ufunc as u, sys\nsys.modules['numba.np.ufunc.omppool'] = None\n" + CODE
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "workqueue"


def test_user_choice_is_respected():
    env = dict(os.environ, NUMBA_THREADING_LAYER="omp")
    r = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "omp"

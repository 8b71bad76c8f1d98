"""Check that the kernels load from numba's on-disk cache (no silent recompilation).

Runs a one-point simulation twice in fresh processes with an empty cache directory and
NUMBA_DEBUG_CACHE=1, and reports which entry points were compiled and saved the first time,
which were loaded the second time, and the time of each run.

    python scripts/check_numba_cache.py
"""

import os
import re
import subprocess
import sys
import tempfile
import time

CODE = (
    "from bevelsweep.config import load_config\n"
    "from bevelsweep.analysis.point import simulate_point\n"
    "r = simulate_point(load_config(None, ['integration.transient_periods=2', 'integration.record_periods=2']))\n"
    "print('label', r.label)\n"
)


def run(cache_dir):
    env = dict(os.environ, NUMBA_DEBUG_CACHE="1", NUMBA_CACHE_DIR=cache_dir)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, out.stdout + out.stderr


def names(text, verb):
    return sorted(set(re.findall(rf"\[cache\] data {verb} .*?/([\w.]+?)-\d+\.py\d+\.\d+\.nbc", text)))


def main():
    with tempfile.TemporaryDirectory() as d:
        t_cold, cold = run(d)
        t_warm, warm = run(d)
    saved, loaded = names(cold, "saved"), names(warm, "loaded")
    recompiled = names(warm, "saved")
    print(f"cold run {t_cold:.1f} s: compiled and saved {len(saved)} functions")
    print(f"warm run {t_warm:.2f} s: loaded {len(loaded)} functions, recompiled {len(recompiled)}")
    for name in ("integrator.run_periods", "model.mode_from_state"):  # the entry points called from Python
        print(f"  {name}: {'cached' if name in loaded else 'NOT CACHED'}")
    if "Cannot cache" in cold or recompiled:
        print("problem: some functions cannot be cached:", *(line for line in cold.splitlines() if "Cannot cache" in line))
        sys.exit(1)


if __name__ == "__main__":
    main()

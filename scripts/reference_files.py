"""Write the files of a fixed set of commands into a folder, to compare two checkouts file by file.

Every command runs the console script of the given environment (``--bevelsweep``, default: the one on
PATH), so that two checkouts, each installed in its own virtual environment, can be compared:

    python scripts/reference_files.py OUT_A --bevelsweep /path/to/a/.venv/bin/bevelsweep
    python scripts/reference_files.py OUT_B --bevelsweep /path/to/b/.venv/bin/bevelsweep
    python scripts/reference_files.py --compare OUT_A OUT_B

``--compare`` runs ``scripts/compare_files.py`` on every HDF5 file the two folders share (wall-clock
datasets and attributes skipped) and compares the exported tables byte for byte; it prints one line
per file and exits 1 if any differs.  ``--full`` adds the 100 x 100 plane and basin map of the bench.
"""

import argparse
import filecmp
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
C = ROOT / "configs"

# (output name, arguments); every run writes OUT/<name>
RUNS = [
    ("mesh.h5", ["mesh"]),
    ("mesh_physical.h5", ["mesh", C / "physical.toml"]),
    ("orbit_backside.h5", ["orbit", C / "case_backside.toml"]),
    ("orbit_physical.h5", ["orbit", C / "physical.toml"]),
    ("fig13.h5", ["run", C / "omega.toml", "--jobs", "2"]),
    ("fig13_j1.h5", ["run", C / "omega.toml", "--jobs", "1"]),
    ("fig13_fixed.h5", ["run", C / "omega.toml", "--jobs", "2", "--set", "sweep.points=200",
                        "--set", "integration.transient_mode=fixed"]),
    ("fig13_both.h5", ["run", C / "omega.toml", "--jobs", "2", "--set", "sweep.points=150",
                       "--set", "sweep.direction=both"]),
    ("fig13_dask.h5", ["run", C / "omega.toml", "--jobs", "2", "--backend", "dask",
                       "--set", "sweep.points=120"]),
    ("load.h5", ["run", C / "load.toml", "--jobs", "2", "--set", "sweep.points=300"]),
    ("physical.h5", ["run", C / "physical.toml", "--jobs", "2", "--set", "sweep.points=120"]),
    ("plane_small.h5", ["run", C / "plane_omega_F.toml", "--jobs", "2", "--set", "sweep.points=30",
                        "--set", "plane.points=12"]),
    ("basins_small.h5", ["basins", C / "basins_backside.toml", "--jobs", "2", "--set", "basins.points=[25,25]"]),
    ("branch.h5", ["continue", C / "continue_omega.toml"]),
]
FULL = [
    ("plane.h5", ["run", C / "plane_omega_F.toml", "--jobs", "2"]),
    ("basins.h5", ["basins", C / "basins_backside.toml", "--jobs", "2", "--set", "basins.points=[100,100]"]),
]
EXPORTS = ["fig13.h5"]


def write(out, exe, full):
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, BEVELSWEEP_NO_COMPILE_NOTE="1")
    for name, args in RUNS + (FULL if full else []):
        t0 = time.perf_counter()
        cmd = [exe, *map(str, args), "-o", str(out / name), "--overwrite"]
        if args[0] in ("run", "basins"):
            cmd.append("--no-progress")
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
        print(f"{name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    for name in EXPORTS:
        subprocess.run([exe, "export", str(out / name), "-o", str(out / (name + ".tables"))], check=True,
                       stdout=subprocess.DEVNULL, env=env)


def compare(a, b):
    bad = 0
    for fa in sorted(a.rglob("*")):
        fb = b / fa.relative_to(a)
        if fa.is_dir():
            continue
        if not fb.exists():
            print(f"{fa.relative_to(a)}: missing in {b}")
            bad += 1
            continue
        if fa.suffix == ".h5":
            r = subprocess.run([sys.executable, str(ROOT / "scripts/compare_files.py"), str(fa), str(fb)],
                               capture_output=True, text=True)
            last = (r.stdout.strip().splitlines() or ["?"])[-1]
            print(f"{fa.relative_to(a)}: {last}")
            if r.returncode:
                print(r.stdout)
                bad += 1
        else:
            same = filecmp.cmp(fa, fb, shallow=False)
            print(f"{fa.relative_to(a)}: {'identical' if same else 'DIFFERS'}")
            bad += not same
    print(f"reference files: {bad} differing")
    return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--bevelsweep", default="bevelsweep", help="the console script to run")
    ap.add_argument("--full", action="store_true", help="also the 100 x 100 plane and basin map")
    ap.add_argument("--compare", action="store_true", help="compare two folders written before")
    ns = ap.parse_args()
    if ns.compare:
        if len(ns.dirs) != 2:
            ap.error("--compare takes two folders")
        sys.exit(compare(*ns.dirs))
    if len(ns.dirs) != 1:
        ap.error("give one output folder")
    write(ns.dirs[0], ns.bevelsweep, ns.full)


if __name__ == "__main__":
    main()

"""Which motions a case reaches from a grid of initial states: a short form of ``bevelsweep basins``.

For each start (x_n, dx_n) on an n x n grid over [-span, span]^2, with every other state variable at its [initial]
value, the basin map of ``bevelsweep basins`` is run (fixed transient and record below, no TLE, as before) into a
temporary file, and one line per attractor is printed: its label, whether it has back-side impacts, and the number of
starts that reach it.

    python scripts/basins.py configs/case_backside.toml --set model.dofs=torsional
    python scripts/basins.py configs/case_disengage.toml --set model.coupling=as-printed --grid 13

``bevelsweep basins CONFIG`` keeps the file (the basin map, the attractors, their Γn points) and resumes.
"""

import argparse
import tempfile
from pathlib import Path

from bevelsweep.config import load_config
from bevelsweep.io.basins import read_basins
from bevelsweep.sweeps.basins import run_basins
from bevelsweep.runtime.pool import release


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ap.add_argument("--grid", type=int, default=13, help="starts per axis (default 13)")
    ap.add_argument("--span", type=float, default=3.0, help="half width of the grid (default 3)")
    ap.add_argument("--transient", type=int, default=400)
    ap.add_argument("--record", type=int, default=200)
    ap.add_argument("--jobs", type=int, default=-1)
    args = ap.parse_args()

    n, s = args.grid, args.span
    cfg = load_config(args.config, [*args.set, "lyapunov.enabled=false", "integration.transient_mode=fixed",
                                    f"integration.transient_periods={args.transient}",
                                    f"integration.record_periods={args.record}", "basins.variables=['x_n', 'dx_n']",
                                    f"basins.points=[{n}, {n}]", f"basins.start=[{-s}, {-s}]", f"basins.stop=[{s}, {s}]"])
    with tempfile.TemporaryDirectory() as tmp:
        try:
            run_basins(cfg, path=Path(tmp) / "basins.h5", jobs=args.jobs, progress=False)
        finally:
            release()
        att = read_basins(Path(tmp) / "basins.h5").attractors
    print(f"{args.config} {' '.join(args.set)}: {n * n} starts, x_n and dx_n in [{-s:g}, {s:g}], "
          f"{args.transient} + {args.record} periods")
    for i in range(att.size):
        back = "back-side impacts" if att.impacts[i, 1] else "no back-side impact"
        print(f"  {att.label[i]:>14s}  {back:20s} {att.count[i]}")


if __name__ == "__main__":
    main()

"""Which motions a case reaches from a grid of initial states (coexisting attractors).

For each start (x_n, dx_n) on an n x n grid over [-3, 3]^2, with every other state variable at
its [initial] value, the point is integrated for the transient and recorded periods below and
its motion label and whether it has back-side impacts are counted.

    python scripts/basins.py configs/case_backside.toml --set model.dofs=torsional
    python scripts/basins.py configs/case_disengage.toml --set model.coupling=as-printed --grid 13

Prints one line per (label, back contact) with the number of starts that reach it.
"""

import argparse
import collections
import itertools

import numpy as np
from joblib import Parallel, delayed

from bevelsweep.config import load_config
from bevelsweep.errors import Status
from bevelsweep.analysis.point import simulate_point


def outcome(path, sets, x0, v0, transient, record):
    cfg = load_config(path, [*sets, "lyapunov.enabled=false", f"initial.x_n={x0!r}", f"initial.dx_n={v0!r}",
                             f"integration.transient_periods={transient}", f"integration.record_periods={record}"])
    res = simulate_point(cfg)
    return res.label if res.status == Status.OK else Status(res.status).name.lower(), res.back.shape[0] > 0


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

    axis = np.linspace(-args.span, args.span, args.grid)
    starts = list(itertools.product(axis, axis))
    results = Parallel(n_jobs=args.jobs)(
        delayed(outcome)(args.config, args.set, float(x0), float(v0), args.transient, args.record)
        for x0, v0 in starts)
    counts = collections.Counter(results)
    print(f"{args.config} {' '.join(args.set)}: {len(starts)} starts, x_n and dx_n in "
          f"[{-args.span:g}, {args.span:g}], {args.transient} + {args.record} periods")
    for (label, back), n in counts.most_common():
        print(f"  {label:>10s}  {'back-side impacts' if back else 'no back-side impact':20s} {n}")


if __name__ == "__main__":
    main()

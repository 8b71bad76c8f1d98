"""Identify the mass ratios (rho_p, rho_g) the paper leaves open from the transitions of its Figs. 13, 16 and 18.

For every pair of a grid, runs the three sweeps of configs/omega.toml, load.toml and error.toml with
``[parameters] rho_p, rho_g`` set (converged transients, ``--points`` per sweep), finds the landmarks
below in each, and scores them against the paper's values (model-notes §6; docs/validation.md):

    Fig. 13 (omega, 0.5-3):  the end of the last 1-0-0 run (grazing, 0.79; a 1-1-0 window of a superharmonic
        resonance below it does not count); the end of the 1-1-0 that follows (Hopf, 0.87);
        the start of the longest 1-1-0 run before the first 2-2-0 (1.16); the first 2-2-0 (1.352); the first
        2-1-0 after it (1.43); the first chaos after that (1.52); the first 6-2-2 (2.226); the first 3-1-1
        (2.381); the start of the final 1-1-0 run (2.6)
    Fig. 16 (F, 0-0.5, omega = 2):  the first 6-2-2 (0.1374); the start of the last 2-1-0 run before the final
        1-0-0 run (0.3494); the start of the final 1-0-0 run (0.4482)
    Fig. 18 (epsilon, 0-0.3, omega = 2):  the end of the last 1-0-0 run (0.087); the first 2-2-0 (0.117); the first 2-1-0
        after it (0.195); the first 4-2-0 after that (0.224); the first chaos with back-side impacts (0.232)

The residual of a landmark is (found - paper) / span of its sweep (2.5, 0.5, 0.3); a landmark the sweep
does not show counts as MISSING = 0.25 (a quarter of the span).  The score of a pair is the RMS of its 17
residuals.  Files are kept in ``--out`` and reused (a rerun only analyses them), so the grid can grow.

The fit and its score use the same 17 landmarks, so the best score is an in-sample figure.  ``--holdout`` checks
how well the fit predicts what it did not see: for each figure, the pair fitted on the landmarks of the other two
is scored on that figure's landmarks alone; and for each landmark, the pair fitted on the other 16 gives that
landmark's residual (leave one out).

    python scripts/identify_mass_ratios.py --points 300 --grid 0.1 0.15 0.2 0.25 0.3 0.4 0.5 0.7 1.0
    python scripts/identify_mass_ratios.py --points 600 --pairs 0.2,0.25 0.25,0.25 --out out/ident600
    python scripts/identify_mass_ratios.py --summary            # the table of what --out holds
    python scripts/identify_mass_ratios.py --summary --holdout  # and the hold-out scores of the fit
"""

import argparse
import itertools
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FIGURES = {  # name: config, span
    "fig13": ("configs/omega.toml", 2.5),
    "fig16": ("configs/load.toml", 0.5),
    "fig18": ("configs/error.toml", 0.3),
}
PAPER = {  # (figure, landmark): the paper's value
    ("fig13", "end of 1-0-0 (grazing)"): 0.79,
    ("fig13", "end of the first 1-1-0 (Hopf)"): 0.87,
    ("fig13", "1-1-0 again after chaos"): 1.16,
    ("fig13", "first 2-2-0"): 1.352,
    ("fig13", "first 2-1-0"): 1.43,
    ("fig13", "chaos after 2-1-0"): 1.52,
    ("fig13", "first 6-2-2"): 2.226,
    ("fig13", "first 3-1-1"): 2.381,
    ("fig13", "final 1-1-0"): 2.6,
    ("fig16", "first 6-2-2"): 0.1374,
    ("fig16", "last 2-1-0 before 1-0-0"): 0.3494,
    ("fig16", "final 1-0-0"): 0.4482,
    ("fig18", "end of 1-0-0"): 0.087,
    ("fig18", "first 2-2-0"): 0.117,
    ("fig18", "first 2-1-0"): 0.195,
    ("fig18", "first 4-2-0"): 0.224,
    ("fig18", "chaos with back contact"): 0.232,
}
MISSING = 0.25
CHAOTIC = "chaotic"


def _runs(labels):
    """(label, first index, stop index) of the runs of equal labels."""
    out, start = [], 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            out.append((labels[start], start, i))
            start = i
    return out


def _first(labels, target, after=-1):
    for i in range(after + 1, len(labels)):
        if labels[i] == target:
            return i
    return None


def landmarks(value, label, back, figure):
    """{landmark: value or None} of one sweep (rows in grid order)."""
    lab = [str(x) for x in label]
    v = np.asarray(value, float)
    runs = _runs(lab)
    out = {}

    def at(i):
        return None if i is None else float(v[i])

    def final_run(target):
        return runs[-1][1] if runs and runs[-1][0] == target else None

    def after_last(target):
        """The point right after the last run of ``target`` (None when that run ends the sweep or is absent)."""
        last = [r for r in runs if r[0] == target]
        return last[-1][2] if last and last[-1][2] < len(lab) else None

    if figure == "fig13":
        end100 = after_last("1-0-0")
        hopf = None if end100 is None else next((i for i in range(end100, len(lab)) if lab[i] != lab[end100]), None)
        pd = None if hopf is None else _first(lab, "2-2-0", hopf)
        stop = pd if pd is not None else len(lab)
        between = [r for r in runs if r[0] == "1-1-0" and hopf is not None and r[1] > hopf and r[1] < stop]
        back110 = max(between, key=lambda r: r[2] - r[1])[1] if between else None
        p210 = None if pd is None else _first(lab, "2-1-0", pd)
        chaos = None if p210 is None else _first(lab, CHAOTIC, p210)
        p622 = _first(lab, "6-2-2")
        p311 = _first(lab, "3-1-1")
        out = {"end of 1-0-0 (grazing)": at(end100), "end of the first 1-1-0 (Hopf)": at(hopf),
               "1-1-0 again after chaos": at(back110), "first 2-2-0": at(pd), "first 2-1-0": at(p210),
               "chaos after 2-1-0": at(chaos), "first 6-2-2": at(p622), "first 3-1-1": at(p311),
               "final 1-1-0": at(final_run("1-1-0"))}
    elif figure == "fig16":
        fin = final_run("1-0-0")
        before = [r for r in runs if r[0] == "2-1-0" and (fin is None or r[2] <= fin)]
        out = {"first 6-2-2": at(_first(lab, "6-2-2")),
               "last 2-1-0 before 1-0-0": at(before[-1][1]) if before and fin is not None else None,
               "final 1-0-0": at(fin)}
    else:
        end100 = after_last("1-0-0")
        p220 = _first(lab, "2-2-0")
        p210 = None if p220 is None else _first(lab, "2-1-0", p220)
        p420 = None if p210 is None else _first(lab, "4-2-0", p210)
        chaos = next((i for i in range(len(lab)) if lab[i] == CHAOTIC and back[i] > 0 and v[i] > 0), None)
        out = {"end of 1-0-0": at(end100), "first 2-2-0": at(p220), "first 2-1-0": at(p210), "first 4-2-0": at(p420),
               "chaos with back contact": at(chaos)}
    return out


def residuals(found):
    """{(figure, landmark): (found, paper, residual)} over the paper's landmarks."""
    out = {}
    for (fig, name), paper in PAPER.items():
        value = found.get(fig, {}).get(name)
        span = FIGURES[fig][1]
        out[fig, name] = (value, paper, MISSING if value is None else (value - paper) / span)
    return out


def score(res, keys=None):
    """RMS residual of ``res`` over the landmarks ``keys`` (default: all of them)."""
    keys = list(res) if keys is None else list(keys)
    return math.sqrt(sum(res[k][2] ** 2 for k in keys) / len(keys))


def _fit(table, keys):
    """The pair of ``table`` with the lowest score over the landmarks ``keys``."""
    return min(table, key=lambda rho: score(table[rho], keys))


def holdout(table):
    """Print how the fit predicts landmarks it was not fitted on (by figure, and leave one landmark out)."""
    everything = list(PAPER)
    best = _fit(table, everything)
    print("\nhold-out by figure: fitted on the other two figures, scored on this one's landmarks")
    print(f"{'held out':>8} {'fitted pair':>12} {'held-out score':>15} {'all-17 fit':>11} {'best possible':>14}"
          f" {'rho = (1, 1)':>13}")
    for fig in FIGURES:
        held = [k for k in everything if k[0] == fig]
        rho = _fit(table, [k for k in everything if k[0] != fig])
        oracle = _fit(table, held)
        printed = f"{score(table[1.0, 1.0], held):13.4f}" if (1.0, 1.0) in table else f"{'-':>13}"
        print(f"{fig:>8} {rho[0]:5g}, {rho[1]:<5g} {score(table[rho], held):15.4f} "
              f"{score(table[best], held):11.4f} {score(table[oracle], held):14.4f} {printed}")
    print("\nleave one landmark out: fitted on the other 16, the residual of the one left out")
    held_out = []
    for key in everything:
        rho = _fit(table, [k for k in everything if k != key])
        r = table[rho][key][2]
        held_out.append(r)
        print(f"  {key[0]} {key[1]:<32} fitted {rho[0]:g}, {rho[1]:g}  residual {r:+.3f}"
              f"  (all-17 fit {table[best][key][2]:+.3f})")
    rms = math.sqrt(np.mean(np.square(held_out)))
    print(f"leave-one-out RMS {rms:.4f} against the in-sample score {score(table[best]):.4f} of {best[0]:g}, {best[1]:g}")


def _file(out, rho, fig):
    return out / f"rho_p{rho[0]:g}_g{rho[1]:g}_{fig}.h5"


def run_pair(rho, out, points, jobs):
    from bevelsweep.config import load_config
    from bevelsweep.sweeps.run import run_sweep

    for fig, (config, _) in FIGURES.items():
        path = _file(out, rho, fig)
        cfg = load_config(ROOT / config, [f"parameters.rho_p={rho[0]}", f"parameters.rho_g={rho[1]}",
                                          f"sweep.points={points}", "integration.transient_mode=converged",
                                          "output.engineering_samples_per_period=0"])
        run_sweep(cfg, path=path, jobs=jobs, progress=False)


def analyse(rho, out):
    from bevelsweep.io.read import read_sweep

    found = {}
    for fig in FIGURES:
        path = _file(out, rho, fig)
        if not path.exists():
            return None
        f = read_sweep(path, sections=False, what="sweep")
        if not f.complete:
            return None
        found[fig] = landmarks(f.value, f.label, f.q, fig)
    return residuals(found)


def _draw_surface(ps, gs, grid, best, path):
    """The score over the (rho_p, rho_g) grid as a colour map, the best pair marked."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    ax = fig.subplots()
    im = ax.imshow(grid.T, origin="lower", cmap="viridis_r", aspect="auto")
    ax.set_xticks(range(len(ps)), [f"{p:g}" for p in ps])
    ax.set_yticks(range(len(gs)), [f"{g:g}" for g in gs])
    for i in range(len(ps)):
        for j in range(len(gs)):
            if np.isfinite(grid[i, j]):
                ax.text(i, j, f"{grid[i, j]:.3f}", ha="center", va="center", fontsize=6.5,
                        color="w" if grid[i, j] > np.nanmedian(grid) else "k")
    ax.plot(ps.index(best[0]), gs.index(best[1]), "s", ms=18, mfc="none", mec="tab:red", mew=1.5)
    ax.set_xlabel("pinion mass ratio ρ_p = m_e / m_p")
    ax.set_ylabel("gear mass ratio ρ_g = m_e / m_g")
    fig.colorbar(im, ax=ax, label="score: RMS residual of the 17 landmarks (span units)")
    ax.set_title("Figs. 13, 16, 18 against the paper's transitions", fontsize=9)
    fig.savefig(path, dpi=120)


def _pairs_on_disk(out):
    pairs = set()
    for p in out.glob("rho_p*_g*_fig13.h5"):
        a, b = p.stem[len("rho_p"):-len("_fig13")].split("_g")
        pairs.add((float(a), float(b)))
    return sorted(pairs)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=float, nargs="*", default=[],
                        help="values of rho_p and rho_g: every pair of them is run")
    parser.add_argument("--pairs", nargs="*", default=[], help="pairs rho_p,rho_g to run")
    parser.add_argument("--points", type=int, default=300, help="points per sweep")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "ident")
    parser.add_argument("--summary", action="store_true", help="only analyse the files in --out")
    parser.add_argument("--json", type=Path, help="write the scores and residuals of every pair here")
    parser.add_argument("--figure", type=Path, help="draw the score surface over the grid (PNG) here")
    parser.add_argument("--matrix", action="store_true", help="print the score surface as a rho_p x rho_g table")
    parser.add_argument("--holdout", action="store_true",
                        help="score the fit on landmarks it was not fitted on (by figure; leave one out)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    pairs = [tuple(p) for p in itertools.product(args.grid, args.grid)]
    pairs += [tuple(float(x) for x in s.split(",")) for s in args.pairs]
    if not args.summary:
        for i, rho in enumerate(pairs):
            run_pair(rho, args.out, args.points, args.jobs)
            res = analyse(rho, args.out)
            print(f"[{i + 1}/{len(pairs)}] rho_p = {rho[0]:g}, rho_g = {rho[1]:g}: score {score(res):.4f}", flush=True)
    table = {}
    for rho in _pairs_on_disk(args.out):
        res = analyse(rho, args.out)
        if res is not None:
            table[rho] = res
    if not table:
        print("no complete pairs in", args.out)
        return 1
    ranked = sorted(table, key=lambda r: score(table[r]))
    print(f"{'rho_p':>6} {'rho_g':>6} {'score':>7} " + " ".join(f"{f:>6}" for f in FIGURES)
          + "  missing  found-RMS")
    for rho in ranked:
        res = table[rho]
        per = [math.sqrt(np.mean([r[2] ** 2 for k, r in res.items() if k[0] == f])) for f in FIGURES]
        miss = sum(1 for r in res.values() if r[0] is None)
        found = [r[2] for r in res.values() if r[0] is not None]
        rms = math.sqrt(np.mean(np.square(found))) if found else math.nan
        print(f"{rho[0]:6g} {rho[1]:6g} {score(res):7.4f} " + " ".join(f"{x:6.3f}" for x in per)
              + f"  {miss:7d}  {rms:9.4f}")
    best = ranked[0]
    print(f"\nbest: rho_p = {best[0]:g}, rho_g = {best[1]:g}, score {score(table[best]):.4f}")
    for (fig, name), (value, paper, r) in table[best].items():
        shown = "missing" if value is None else f"{value:.4g}"
        print(f"  {fig} {name:<32} paper {paper:<7g} found {shown:<8} residual {r:+.3f}")
    if args.matrix or args.figure:
        ps = sorted({r[0] for r in table})
        gs = sorted({r[1] for r in table})
        grid = np.full((len(ps), len(gs)), np.nan)
        for (p, g), res in table.items():
            grid[ps.index(p), gs.index(g)] = score(res)
        if args.matrix:
            print("\nscore: rows rho_p, columns rho_g\n" + "| rho_p \\ rho_g | " + " | ".join(f"{g:g}" for g in gs)
                  + " |\n|---|" + "---|" * len(gs))
            for i, p in enumerate(ps):
                print(f"| {p:g} | " + " | ".join("" if np.isnan(x) else f"{x:.3f}" for x in grid[i]) + " |")
        if args.figure:
            _draw_surface(ps, gs, grid, best, args.figure)
    if args.holdout:
        holdout(table)
    if args.json:
        args.json.write_text(json.dumps([{"rho_p": r[0], "rho_g": r[1], "score": score(table[r]),
                                          "landmarks": [{"figure": k[0], "landmark": k[1], "found": v[0],
                                                         "paper": v[1], "residual": v[2]}
                                                        for k, v in table[r].items()]} for r in ranked], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

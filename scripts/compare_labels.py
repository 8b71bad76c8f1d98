"""Compare the labels of two sweep files of the same grid: counts per class, agreement, every difference.

For each row whose label differs the line names a likely cause:

- ``next to a transition``: the reference's label changes within two grid steps of the row (a point
  next to a bifurcation, where transients are longest);
- ``coexisting attractor``: both runs found a settled motion, of different kinds, away from any
  transition of the reference (a different start reached another attractor);
- ``settled vs not``: one run found a settled periodic orbit, the other none (a transient too short, or
  an exponent within its uncertainty);
- otherwise ``class``.

For rows periodic in both with the same label it also prints the largest distance between their
stroboscopic orbits (each orbit's n points, as sets, relative to 1 + max |x|): the recorded ones (the last n
points of each record) and the Newton-refined ones (``/sections/orbit``), and lists the rows whose recorded
orbits differ by more than 1e-6 with their largest Floquet multiplier (a record next to a bifurcation, where
|mu_max| is close to 1, approaches its orbit slowly).

    python scripts/compare_labels.py reference.h5 other.h5 [--list]
"""

import argparse
import sys
from collections import Counter

import numpy as np

from bevelsweep.analysis.classify import MOTION_NAMES, Motion
from bevelsweep.io.read import read_sweep

NEAR = 2  # grid steps around a transition of the reference
SECTION_AGREEMENT = 1e-6  # periodic rows whose recorded orbits differ by more are listed with |mu_max|


def _orbit(f, row):
    pts, _ = f.sections["time"].of(row)
    n = int(f.n[row])
    return pts[-n:] if n > 0 and pts.shape[0] >= n else None


def orbit_distance(a, b):
    scale = 1.0 + max(np.max(np.abs(a)), np.max(np.abs(b)))
    d = np.abs(a[:, None, :] - b[None, :, :]).max(axis=2)
    return max(d.min(axis=1).max(), d.min(axis=0).max()) / scale


def compare(ref_path, other_path):
    ref, other = read_sweep(ref_path), read_sweep(other_path)
    if not np.array_equal(ref.value, other.value):
        raise SystemExit("the two files do not have the same grid")
    rows = ref.points
    change = np.zeros(rows, dtype=bool)
    change[1:] = ref.label[1:] != ref.label[:-1]
    near = np.zeros(rows, dtype=bool)
    for i in np.flatnonzero(change):
        near[max(0, i - NEAR - 1):min(rows, i + NEAR + 1)] = True
    diffs = []
    for i in np.flatnonzero(ref.label != other.label):
        a_periodic, b_periodic = ref.motion[i] == Motion.PERIODIC, other.motion[i] == Motion.PERIODIC
        if near[i]:
            cause = "next to a transition"
        elif a_periodic and b_periodic:
            cause = "coexisting attractor"
        elif a_periodic != b_periodic:
            cause = "settled vs not"
        else:
            cause = "class"
        diffs.append((i, ref.value[i], ref.label[i], other.label[i], ref.tle[i], other.tle[i], cause))
    worst, refined, unsettled = 0.0, 0.0, []
    for i in np.flatnonzero((ref.label == other.label) & (ref.motion == Motion.PERIODIC)):
        a, b = _orbit(ref, i), _orbit(other, i)
        if a is not None and b is not None and a.shape == b.shape:
            d = orbit_distance(a, b)
            worst = max(worst, d)
            if d > SECTION_AGREEMENT:
                unsettled.append((i, d))
        ra, rb = ref.sections["orbit"].of(i)[0], other.sections["orbit"].of(i)[0]
        if ra.shape[0] and rb.shape[0]:
            refined = max(refined, orbit_distance(ra, rb))
    return ref, other, diffs, (worst, refined, unsettled)


def counts(f):
    c = Counter(int(m) for m in f.motion)
    return ", ".join(f"{c[int(m)]} {MOTION_NAMES[m]}" for m in Motion if c.get(int(m)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference")
    ap.add_argument("other")
    ap.add_argument("--list", action="store_true", help="print every differing row")
    args = ap.parse_args(argv)
    ref, other, diffs, (worst, refined, unsettled) = compare(args.reference, args.other)
    print(f"{args.reference}: {counts(ref)}")
    print(f"{args.other}: {counts(other)}")
    agree = 1.0 - len(diffs) / ref.points
    causes = Counter(d[-1] for d in diffs)
    print(f"same label at {ref.points - len(diffs)} of {ref.points} rows ({100 * agree:.1f} %); differences: "
          + (", ".join(f"{n} {c}" for c, n in causes.most_common()) or "none"))
    print(f"periodic rows with the same label: largest distance between their recorded orbits {worst:.2g}, between "
          f"their Newton-refined orbits {refined:.2g} (relative); recorded orbits further apart than "
          f"{SECTION_AGREEMENT:g} at {len(unsettled)} rows")
    mu_ref, mu_other = (np.abs(f.multipliers[:, 0]) for f in (ref, other)) if unsettled else (None, None)
    for i, d in unsettled:
        mu = [m[i] for m in (mu_ref, mu_other) if np.isfinite(m[i])]
        print(f"  row {i:4d}  {ref.parameter} = {ref.value[i]:.5f}: {ref.label[i]} recorded orbits {d:.2g} apart, "
              f"|mu_max| {', '.join(f'{m:.4f}' for m in mu) or 'not computed'}")
    if args.list:
        for i, v, a, b, ta, tb, cause in diffs:
            print(f"  row {i:4d}  {ref.parameter} = {v:.5f}: {a:>15s} -> {b:<15s} TLE {ta:+.2e} -> {tb:+.2e}  ({cause})")
    print(f"label_agreement={agree:.4f} differences={len(diffs)} orbit_distance={worst:.2g} "
          f"refined_orbit_distance={refined:.2g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

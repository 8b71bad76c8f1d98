"""Compare two bevelsweep HDF5 files dataset by dataset, bit for bit.

Prints one line per dataset or attribute that differs (the wall times of the points, which differ
between any two runs, are skipped) and a final line with the counts; exit status 1 when anything
differs.  NaN equals NaN.

    python scripts/compare_files.py before.h5 after.h5
    python scripts/compare_files.py before.h5 after.h5 --ignore sweep/steps --ignore-attr config_toml
"""

import argparse
import sys

import h5py
import numpy as np

VOLATILE = ("sweep/wall_time",)  # datasets that differ between two runs of the same computation


def _items(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj) if isinstance(obj, h5py.Dataset) else None)
    return out


def _equal(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
        return False
    if a.dtype.kind == "f" or a.dtype.kind == "c":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def compare(path_a, path_b, *, ignore=(), ignore_attrs=()):
    """The differences between two files, as lines of text (empty when they are equal)."""
    lines = []
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        da, db = _items(fa), _items(fb)
        skip = set(VOLATILE) | set(ignore)
        for name in sorted(set(da) | set(db)):
            if name in skip:
                continue
            if name not in da or name not in db:
                lines.append(f"{name}: only in {'the first' if name in da else 'the second'} file")
                continue
            a, b = da[name][()], db[name][()]
            if not _equal(a, b):
                detail = ""
                if np.shape(a) == np.shape(b) and np.asarray(a).dtype.kind in "fiu":
                    diff = np.asarray(a, float) - np.asarray(b, float)
                    diff = diff[np.isfinite(diff)]
                    n = int(np.count_nonzero(np.asarray(a) != np.asarray(b)))
                    detail = f" ({n} values, largest |difference| {np.max(np.abs(diff)) if diff.size else np.nan:.3g})"
                elif np.shape(a) != np.shape(b):
                    detail = f" (shapes {np.shape(a)} and {np.shape(b)})"
                lines.append(f"{name}: differs{detail}")
        groups = {"/": (fa, fb)}
        for name in set(da) & set(db):
            groups[name] = (da[name], db[name])
        for name, (ga, gb) in sorted(groups.items()):
            for key in sorted(set(ga.attrs) | set(gb.attrs)):
                if key in ignore_attrs or key == "bevelsweep_version":
                    continue
                if key not in ga.attrs or key not in gb.attrs:
                    lines.append(f"{name} attr {key}: only in one file")
                    continue
                va, vb = ga.attrs[key], gb.attrs[key]
                if isinstance(va, (h5py.Reference,)) or isinstance(vb, (h5py.Reference,)):
                    continue
                if key in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"):
                    continue  # dimension-scale bookkeeping, compared through the datasets themselves
                try:
                    same = _equal(va, vb)
                except (TypeError, ValueError):
                    same = str(va) == str(vb)
                if not same:
                    lines.append(f"{name} attr {key}: differs")
    return lines, len(da)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first")
    parser.add_argument("second")
    parser.add_argument("--ignore", action="append", default=[], help="a dataset path to skip (repeatable)")
    parser.add_argument("--ignore-attr", action="append", default=[], help="an attribute name to skip")
    args = parser.parse_args(argv)
    lines, n = compare(args.first, args.second, ignore=args.ignore, ignore_attrs=args.ignore_attr)
    for line in lines:
        print(line)
    print(f"{args.first} vs {args.second}: {n} datasets, {len(lines)} differences")
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())

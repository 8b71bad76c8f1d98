"""`orbit --from SWEEP`: a point of a sweep re-run from the state it started from there gives the sweep's own
result, bit for bit (the start is the final state of the row before, which the file keeps as its last Γn point)."""

import json

import numpy as np
import pytest

from bevelsweep.io.read import read_sweep

from helpers import TINY, TORSIONAL, cli


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("from")
    for mode, extra in (("converged", ()), ("fixed", ("integration.transient_mode=fixed",
                                                      "integration.transient_periods=60",
                                                      "sweep.chunk_transient_periods=120"))):
        sets = sum((["--set", s] for s in (*TORSIONAL, *TINY, "sweep.points=12", *extra)), [])
        done = cli("run", *sets, "-o", tmp / f"{mode}.h5", "--jobs", "1", "--no-progress")
        assert done.returncode == 0, done.stderr
    return tmp


@pytest.mark.parametrize("mode", ["converged", "fixed"])
def test_a_point_re_run_from_its_sweep_start_is_the_sweep_s_point(sweep, mode):
    f = read_sweep(sweep / f"{mode}.h5")
    assert set(f.start[[0, 1]]) == {0, 1}  # the first row from [initial], the next from its predecessor
    for row in (0, 1, 4, 11):  # 4 opens the second chunk: it started from the repaired end of the first
        out = cli("orbit", "--from", sweep / f"{mode}.h5", "--row", row, "--json")
        assert out.returncode == 0, out.stderr
        point = json.loads(out.stdout)
        assert point["label"] == f.label[row]
        assert point["tle"] == f.tle[row] or (np.isnan(point["tle"]) and np.isnan(f.tle[row]))
    by_value = cli("orbit", "--from", sweep / f"{mode}.h5", "--at", repr(float(f.value[4])), "--json")
    assert json.loads(by_value.stdout)["tle"] == f.tle[4]


@pytest.mark.parametrize("args, message", [
    (["--at", "1.0"], "no point of"),
    (["--at", "nan"], "must be a value of omega on the grid"),
    (["--row", "99"], "row 99 is not a computed point"),
    ([], "--from needs one of --at VALUE and --row INDEX"),
])
def test_a_point_that_is_not_in_the_sweep_is_one_line(sweep, args, message):
    out = cli("orbit", "--from", sweep / "fixed.h5", *args)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and message in out.stderr, out.stderr


def test_at_without_from_is_refused():
    out = cli("orbit", "--row", "3")
    assert out.returncode == 2 and "--at and --row need --from SWEEP" in out.stderr

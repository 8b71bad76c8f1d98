"""Attractors along a parameter against an independent reference: the single-DOF backlash oscillator.

At F = 0.1, ε = 0.06, ζ = 0.05, D = 1 (the torsional constant-stiffness model is this oscillator) the period-1
branch is S-shaped: the non-resonant orbit is free of impacts up to its grazing at ω = 0.79386, then has one light
impact per period up to the upper fold at ω = 0.80387; the resonant impacting orbit exists above the lower fold at
ω = 0.53715 (both folds located by ``bevelsweep continue`` and by the exact solution, tests/test_branch.py).  The
reference here is the exact piecewise-linear solution of tests/oracles/pwl_oscillator.py (no bevelsweep code): at
every ω, Newton on its stroboscopic map from the orbit of the neighbouring ω along each stable part of the branch,
and the orbit counts where Newton converges to a stable orbit (|μ| < 1).
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from bevelsweep.analysis.along import binomial, coexistence, halton, identities, match, runs, start_box
from bevelsweep.config import load_config
from bevelsweep.io.along import read_along
from bevelsweep.sweeps.along import layout_of, points_of, run_along

from helpers import Stop, assert_same_file

sys.path.insert(0, str(Path(__file__).resolve().parent / "oracles"))
import pwl_oscillator as oracle  # noqa: E402  (the independent exact solution)

OSCILLATOR = ["model.dofs=torsional", "model.stiffness=constant", "model.friction=false", "parameters.F=0.1",
              "parameters.epsilon=0.06", "parameters.zeta=0.05", "parameters.D=1",
              "integration.transient_mode=converged", "lyapunov.enabled=false"]
EXACT = oracle.Params(F=0.1, eps=0.06, zeta=0.05, D=1.0)
LOWER_FOLD, GRAZING, UPPER_FOLD = 0.53714575190006, 0.7938615446479, 0.80386598006816
OMEGAS = np.round(0.46 + 0.02 * np.arange(20), 12)  # 0.46 .. 0.84: 0.80 lies between the grazing and the upper fold
STEP = 0.02


def _reference():
    """{"non-resonant": {ω: (x, v)}, "resonant": {ω: (x, v)}}: the exact stable period-1 orbits at t = 0."""
    out = {}
    for name, order, guess in (("non-resonant", OMEGAS, oracle.linear_orbit(EXACT.with_omega(OMEGAS[0]))[0]),
                               ("resonant", OMEGAS[::-1], np.array([0.774, 0.056]))):
        x, orbits = guess, {}
        for w in order:
            x, J, ok = oracle.find_periodic_orbit(x, EXACT.with_omega(w), maxit=8)
            if ok and np.abs(np.linalg.eigvals(J)).max() < 1:
                orbits[float(w)] = x.copy()
            else:
                break  # past its fold: the branch has no stable orbit here
        out[name] = orbits
    return out


@pytest.fixture(scope="module")
def reference():
    return _reference()


@pytest.fixture(scope="module")
def along(tmp_path_factory, reference):
    path = tmp_path_factory.mktemp("along") / "osc.h5"
    cfg = load_config(None, [*OSCILLATOR, "attractors.values=" + str(OMEGAS.tolist()), "attractors.starts=8"])
    report = run_along(cfg, path=path, jobs=1, progress=False)
    return report, read_along(path), reference


def test_the_reference_orbits_exist_between_the_folds(reference):
    """The oracle's own check: its two stable branches overlap exactly on the grid values between the folds."""
    ref = reference
    both = sorted(set(ref["non-resonant"]) & set(ref["resonant"]))
    assert both == [w for w in OMEGAS.tolist() if LOWER_FOLD < w < UPPER_FOLD]
    assert set(ref["non-resonant"]) | set(ref["resonant"]) == set(OMEGAS.tolist())


def test_two_attractors_between_the_folds_one_outside_each_at_the_exact_orbit(along):
    report, af, ref = along
    assert af.complete and af.done.all()
    fd = af.found
    for k, w in enumerate(OMEGAS):
        rows = np.flatnonzero(fd["value_index"] == k)
        expected = [ref[b][w] for b in ("non-resonant", "resonant") if w in ref[b]]
        assert rows.size == len(expected) == (2 if LOWER_FOLD < w < UPPER_FOLD else 1), w
        for x in expected:  # each exact orbit is one attractor's one stroboscopic point, to 1e-7
            hits = [r for r in rows if af.points(r).shape[0] == 1 and np.allclose(af.points(r)[0, 12:], x, atol=1e-7)]
            assert len(hits) == 1, (w, x, [af.points(r)[:, 12:] for r in rows])
    assert report.coexistence == [(OMEGAS[4], 0.8, (0, 1))]  # 0.54 .. 0.80: within one step of each fold


def _identity_of(af, k, x):
    fd = af.found
    (r,) = [r for r in np.flatnonzero(fd["value_index"] == k) if np.allclose(af.points(r)[0, 12:], x, atol=1e-7)]
    return int(fd["identity"][r]), str(fd["label"][r]), r


def test_each_branch_keeps_one_identity_the_non_resonant_one_across_its_grazing(along):
    _, af, ref = along
    for branch in ("non-resonant", "resonant"):
        seen = {_identity_of(af, int(np.flatnonzero(OMEGAS == w)[0]), x)[:2] for w, x in ref[branch].items()}
        assert len({i for i, _ in seen}) == 1, (branch, seen)
    nonres = {lab for w, x in ref["non-resonant"].items()
              for _, lab, _ in [_identity_of(af, int(np.flatnonzero(OMEGAS == w)[0]), x)]}
    assert nonres == {"1-0-0", "1-1-0"}  # the label changes at the grazing, the identity does not
    ids = af.identities
    assert ids["identity"].size == 2 and ids["first_value"].tolist() == [0.46, 0.54]
    assert ids["last_value"].tolist() == [0.80, 0.84]


def test_two_attractors_sharing_a_label_are_told_apart_by_state(along):
    """At ω = 0.80 (between the grazing and the upper fold) both are 1-1-0; the light-impact one, with its small
    basin, is found by a seed from its neighbour at 0.78 (no sampled start reaches it)."""
    _, af, ref = along
    k = int(np.flatnonzero(OMEGAS == 0.8)[0])
    a = _identity_of(af, k, ref["non-resonant"][0.8])
    b = _identity_of(af, k, ref["resonant"][0.8])
    assert a[1] == b[1] == "1-1-0" and a[0] != b[0]
    fd = af.found
    assert fd["count"][a[2]] == 0 and fd["round"][a[2]] >= 1 and fd["source_value"][a[2]] == k - 1
    assert fd["fraction"][a[2]] == 0 and 0 < fd["fraction_high"][a[2]] < 0.4  # the Wilson interval of 0 of 8


def test_fractions_add_up_and_impact_shares_follow_the_labels(along):
    _, af, _ = along
    fd, al = af.found, af.along
    for k in range(OMEGAS.size):
        assert fd["count"][fd["value_index"] == k].sum() == al["box"].shape[0]
    # a start ends with drive-side impacts exactly when its attractor is 1-1-0 (no back-side impacts anywhere)
    lab = {(int(v), int(i)): str(x) for v, i, x in zip(fd["value_index"], fd["identity"], fd["label"])}
    impacting = np.array([[lab[(k, int(i))] == "1-1-0" for i in row] for k, row in enumerate(al["attractor"])])
    assert np.array_equal(al["drive_side"] > 0, impacting) and not al["back_side"].any()
    assert np.allclose(al["drive_share"], impacting.mean(axis=1))
    # dimensionless inputs: no physical units, the outputs in them NaN
    assert not af.physical and np.isnan(al["scale_length_um"]).all() and np.isnan(fd["force_rms_N"]).all()


# --- the pieces -----------------------------------------------------------------------------------------------


def test_halton_is_the_radical_inverse():
    h = halton(7, 2)
    assert h[:, 0].tolist() == [1 / 2, 1 / 4, 3 / 4, 1 / 8, 5 / 8, 3 / 8, 7 / 8]
    assert np.allclose(h[:4, 1], [1 / 3, 2 / 3, 1 / 9, 4 / 9], rtol=0, atol=1e-15)


def test_the_grid_of_starts_varies_the_first_variable_slowest():
    cfg = load_config(None, ["attractors.sampling=grid", "attractors.grid_points=[2, 3]", "attractors.low=[0, 0]",
                             "attractors.high=[1, 2]"])
    assert start_box(cfg.attractors).tolist() == [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]]


def test_binomial_uncertainty_and_wilson_interval():
    f, se, lo, hi = binomial(np.array([0, 100, 400]), 400)
    assert f.tolist() == [0, 0.25, 1] and se[1] == pytest.approx(math.sqrt(0.25 * 0.75 / 400))
    assert lo[0] == 0 and hi[0] == pytest.approx(3.8415 / (400 + 3.8415), rel=1e-4)  # z² / (n + z²)
    assert hi[2] == 1 and lo[2] == pytest.approx(400 / (400 + 3.8415), rel=1e-4)
    assert lo[1] < 0.25 < hi[1] and hi[1] - lo[1] == pytest.approx(2 * 1.96 * se[1], rel=0.02)


class _F:  # the fields of Found that the matching reads
    def __init__(self, xs, outcome=None):
        self.outcome = outcome
        self.record = type("R", (), {"points": np.array(xs, dtype=float).reshape(-1, 2)})()


def test_matching_is_greedy_by_distance_and_leaves_the_unmatched_new():
    prev = [_F([0.0, 0.0]), _F([1.0, 0.0])]
    cur = [_F([0.95, 0.0]), _F([0.1, 0.0]), _F([5.0, 5.0])]
    assert match(prev, cur, (0, 1)) == [1, 0, -1]
    assert match(prev, cur, (0, 1), limit=0.08) == [1, -1, -1]  # 0.1 from its nearest: over the limit
    assert match([_F([0, 0], "unbounded")], [_F([0, 0]), _F([], "unbounded")], (0, 1)) == [-1, 0]
    va = [type("V", (), {"found": f})() for f in (prev, cur, [_F([5.1, 5.0])])]
    assert [i.tolist() for i in identities(va, (0, 1))] == [[0, 1], [1, 0, 2], [2]]


def test_runs_and_coexistence():
    assert runs(np.array([0, 1, 1, 0, 1])) == [(1, 2), (4, 4)]
    exists = np.array([[1, 0, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]], dtype=bool)
    assert coexistence(exists, np.array([True, True, False])) == [(1, 2, (0, 1))]


# --- conventions: any jobs, resume -----------------------------------------------------------------------------

SMALL = [*OSCILLATOR, "attractors.values=[0.76, 0.78, 0.8]", "attractors.starts=8", "attractors.block=3"]


@pytest.fixture(scope="module")
def one_job(tmp_path_factory):
    """The file of SMALL with --jobs 1, which every other way of running it must write."""
    path = tmp_path_factory.mktemp("one") / "one.h5"
    run_along(load_config(None, SMALL), path=path, jobs=1, progress=False)
    return path


def test_any_jobs_and_a_resumed_run_write_the_same_file_and_seeds_keep_a_small_basin(tmp_path, one_job):
    cfg = load_config(None, SMALL)
    run_along(cfg, path=tmp_path / "two.h5", jobs=2, progress=False)
    assert_same_file(one_job, tmp_path / "two.h5")

    def stop_after_first(index):
        raise Stop

    with pytest.raises(Stop):
        run_along(cfg, path=tmp_path / "resumed.h5", jobs=1, progress=False, on_value=stop_after_first)
    partial = read_along(tmp_path / "resumed.h5")
    assert not partial.complete and partial.done.sum() == 1
    report = run_along(cfg, path=tmp_path / "resumed.h5", jobs=1, progress=False)
    assert report.resumed == 1 and report.complete
    assert_same_file(one_job, tmp_path / "resumed.h5")
    # without the seeds the light-impact orbit at 0.80, which none of the 8 starts reaches, is lost
    seeded = read_along(one_job).found
    run_along(load_config(None, [*SMALL, "attractors.seeding=false"]), path=tmp_path / "unseeded.h5", jobs=1,
              progress=False)
    unseeded = read_along(tmp_path / "unseeded.h5")
    assert unseeded.complete and unseeded.seed_rounds == 0
    assert np.bincount(seeded["value_index"]).tolist() == [2, 2, 2]
    assert np.bincount(unseeded.found["value_index"]).tolist() == [2, 2, 1]


def test_any_parameter_and_physical_input_sets_each_value_s_point():
    """A [parameters] key moves the point and the derived [initial] state with it (x_n = D + F unless in the box);
    a physical input maps to its dimensionless value (ω ∝ speed)."""
    from bevelsweep.sweeps.along import layout_of, points_of, start_states

    cfg = load_config(None, [*OSCILLATOR, "attractors.parameter=F", "attractors.values=[0.1, 0.3]",
                             "attractors.variables=['dx_n']", "attractors.low=[-1]", "attractors.high=[1]",
                             "attractors.starts=3"])
    points = points_of(cfg)
    assert [p.parameters.F for p in points] == [0.1, 0.3]
    box = layout_of(cfg, points).box
    assert [start_states(p, ("dx_n",), box)[:, 12].tolist() for p in points] == [[1.1] * 3, [1.3] * 3]
    assert start_states(points[0], ("dx_n",), box)[:, 13].tolist() == [0.0, -0.5, 0.5]  # Halton base 2 on [-1, 1]
    phys = load_config(Path(__file__).resolve().parents[1] / "configs" / "attractors_physical.toml",
                       ["attractors.values=[9000, 12000]"])
    lay = layout_of(phys, points_of(phys))
    assert lay.dimensionless[1] / lay.dimensionless[0] == pytest.approx(12000 / 9000, rel=1e-12)


def test_the_dask_backend_writes_the_file_of_one_job(tmp_path, one_job):
    """An in-process dask cluster of two workers (tasks finish in any order) gives the file of --jobs 1."""
    distributed = pytest.importorskip("dask.distributed")
    cfg = load_config(None, SMALL)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        run_along(cfg, path=tmp_path / "dask.h5", backend="dask", scheduler=cluster.scheduler_address,
                  progress=False)
    assert_same_file(one_job, tmp_path / "dask.h5")


def test_a_start_settling_on_a_known_orbit_takes_its_record_and_reaches_the_same_attractors():
    """Two methods: every start run whole, and a task that lets a start which settles on an orbit an earlier start
    reached take that start's record; at 0.7 (both motions stable) the attractors, counts and records agree.  Run
    without the engineering outputs, every start has the same motion."""
    from bevelsweep.analysis.along import ValueAttractors, record_of
    from bevelsweep.sweeps.along import _run_task, start_states
    from bevelsweep.sweeps.chains import run_starts

    cfg = load_config(None, [*OSCILLATOR, "attractors.values=[0.7]", "attractors.starts=10"])
    (point,) = points_of(cfg)
    lay = layout_of(cfg, [point])
    states = start_states(point, lay.variables, lay.box)
    whole = [record_of(r, lay.columns) for r in run_starts(point, states)]
    shared = _run_task(point, states, lay.columns)
    taken = [k for k in range(1, len(shared)) if any(shared[k] is shared[j] for j in range(k))]
    assert len(taken) >= 5  # most starts land on one of the two orbits the first ones found
    a, b = (ValueAttractors.of_starts(r, tolerance=1e-4, overlap=0.5) for r in (whole, shared))
    assert len(a.found) == len(b.found) == 2 and a.ids.tolist() == b.ids.tolist()
    assert np.array_equal(a.impacts, b.impacts)
    for x, y in zip(a.found, b.found):
        assert x.record.label == y.record.label and np.array_equal(x.record.points, y.record.points)
    # without the engineering outputs: the same motion of every start, its outputs NaN until run again whole
    lean = _run_task(point, states, lay.columns, False)
    for x, y in zip(shared, lean):
        assert (x.label, x.tle, x.impacts, x.whole, y.whole) == (y.label, y.tle, y.impacts, True, False)
        assert np.array_equal(x.points, y.points) and np.array_equal(x.signature.points, y.signature.points)
        assert np.isfinite(x.outputs["dte_rms"]) and np.isnan(y.outputs["dte_rms"])

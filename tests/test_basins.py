"""Basins of attraction against an exact reference: the single-DOF backlash oscillator where two orbits coexist.

The oracle (tests/data/README.md) is the exact piecewise-linear solution of x'' + F_m = F + ε ω² cos ωt at
F = 0.1, ε = 0.06, ζ = 0.05, D = 1, ω = 0.7: a linear orbit and a resonant impacting orbit, both stable, with
finely interleaved basins on [-3, 3]²; its label grids give the attractor of every start.  The tool's
torsional constant-stiffness model is the same oscillator.
"""

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from bevelsweep.analysis.attractors import (
    AttractorMapper, basin_fractions, identify, same_attractor, signature_of, signature_of_result,
)
from bevelsweep.analysis.classify import START_GRID, Motion
from bevelsweep.analysis.point import active_columns, model_tables, simulate_point
from bevelsweep.config import load_config
from bevelsweep.errors import Status
from bevelsweep.io.basins import attractor_mapper, read_basins
from bevelsweep.sweeps.basins import run_basins
from bevelsweep.sweeps.plan import plan_basins

from helpers import Stop, assert_same_file, cli, stop

DATA = Path(__file__).resolve().parent / "data"
OSCILLATOR = ["model.dofs=torsional", "model.stiffness=constant", "parameters.F=0.1", "parameters.epsilon=0.06",
              "parameters.zeta=0.05", "parameters.D=1", "parameters.omega=0.7", "integration.transient_mode=converged",
              "lyapunov.enabled=false"]
LINEAR_ORBIT = (1.1565811321, 0.0054362264)     # the oracle's orbits at t = 0 (x, v)
IMPACTING_ORBIT = (0.6161586075, 0.0950601126)


def _oscillator(*sets):
    return load_config(None, [*OSCILLATOR, *sets])


def _oracle_ids(b, n):
    """The oracle's label grid of n x n starts, as our [x_n, dx_n] grid of attractor ids."""
    labels = np.load(DATA / f"oscillator_basins_{n}.npy").T  # the oracle indexes [iv, ix]
    linear = _id_of(b, LINEAR_ORBIT)
    impacting = _id_of(b, IMPACTING_ORBIT)
    return np.where(labels == 0, linear, impacting)


def _id_of(b, orbit):
    """The attractor of ``b`` whose one stroboscopic point is ``orbit`` (to 1e-6)."""
    hits = [i for i, p in enumerate(b.attractors.points)
            if p.shape[0] == 1 and np.allclose(p[0, 12:], orbit, atol=1e-6)]
    assert len(hits) == 1, f"no single attractor at {orbit}: {[p[:, 12:] for p in b.attractors.points]}"
    return hits[0]


@pytest.fixture(scope="module")
def basins_41(tmp_path_factory):
    path = tmp_path_factory.mktemp("basins") / "osc41.h5"
    report = run_basins(_oscillator(), path=path, jobs=2, progress=False, recheck=False)  # the first runs
    return path, report, read_basins(path)


def test_both_coexisting_orbits_are_found_with_the_oracle_s_basins(basins_41):
    """Two attractors, at the oracle's orbits (to 1e-6), and every one of the 1681 starts reaches the oracle's one."""
    _, report, b = basins_41
    assert b.attractors.size == 2 and list(b.attractors.label) == ["1-1-0", "1-0-0"]
    assert np.array_equal(b.ids, _oracle_ids(b, 41))
    assert b.attractors.count.tolist() == [981, 700]  # the oracle: 981 impacting, 700 linear
    assert np.allclose(b.attractors.fraction, [981 / 1681, 700 / 1681], rtol=0, atol=1e-15)
    assert report.summary().endswith("1681/1681 starts, 2 attractors: 1-1-0 58.4 %; 1-0-0 41.6 %")
    assert np.all(b.table.start == START_GRID) and np.all(b.table.status == Status.OK)


DIRECT_STRIDE = 5  # every 5th start of the 41 x 41 grid (337 starts; 5 and 41 coprime: every row and column)


def test_every_start_s_attractor_is_that_of_a_direct_run_from_it(basins_41):
    """Each start run on its own (simulate_point, the orbit command's engine) is on the attractor the map gives it:
    every 5th start, which visits every row and every column of the grid and both basins."""
    _, _, b = basins_41
    cfg = b.table.config
    mapper = attractor_mapper(b)
    tables = model_tables(cfg)
    starts = plan_basins(cfg).basins.states(0, b.table.points)
    rows = np.arange(0, b.table.points, DIRECT_STRIDE)
    direct = np.array([mapper.match(signature_of_result(simulate_point(cfg, starts[row], tables=tables),
                                                        active_columns(cfg))) for row in rows])
    mapped = b.ids.ravel()[rows]
    assert len(set(mapped.tolist())) == 2  # both attractors among the starts checked
    assert np.array_equal(direct, mapped)


def test_the_file_holds_the_grid_the_attractors_and_the_starts(basins_41):
    path, _, b = basins_41
    with h5py.File(path, "r") as f:
        assert f.attrs["kind"] == "basins" and f["chunks"].attrs["complete"]
        g, a = f["basins"], f["attractors"]
        assert np.array_equal(g["x_n"][()], np.linspace(-3, 3, 41)) and g["x_n"].is_scale
        assert [s.name for s in g["attractor"].dims[0].values()] == ["/basins/x_n"]
        assert [s.name for s in g["attractor"].dims[1].values()] == ["/basins/dx_n"]
        assert np.array_equal(g["attractor"][()], b.ids) and np.array_equal(g["row"][()].ravel(), np.arange(1681))
        assert list(g["variable"].asstr()[()])[12:] == ["x_n", "dx_n"]
        assert a["points"].shape == (2, 1, 14) and list(a["point_count"][()]) == [1, 1]
        for group in (g, a):
            for name, ds in group.items():
                assert "description" in ds.attrs, name
                if ds.dtype.kind in "fiub" and "flag_values" not in ds.attrs:  # numbers have units, codes and text not
                    assert "units" in ds.attrs, name
        # the start of row i N2 + j is (x_n[i], dx_n[j]), the other variables at [initial]
        row = 5 * 41 + 7
        assert f["sweep/value"][row] == row
        first = f["sections/time/state"][np.flatnonzero(f["sections/time/point"][()] == row)[0]]
    start = plan_basins(b.table.config).basins.states(row, row + 1)[0]
    assert (start[12], start[13]) == (np.linspace(-3, 3, 41)[5], np.linspace(-3, 3, 41)[7])
    assert np.all(start[:12] == 0) and np.all(first[:12] == 0)


def test_xarray_reads_the_groups(basins_41):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    path, _, b = basins_41
    grid = xr.open_dataset(path, group="basins", engine="h5netcdf")
    assert dict(grid.sizes) == {"x_n": 41, "dx_n": 41, "variable": 14}
    assert np.array_equal(grid["attractor"].values, b.ids)
    att = xr.open_dataset(path, group="attractors", engine="h5netcdf")
    assert list(att["label"].values) == ["1-1-0", "1-0-0"] and att["points"].dims == ("attractor", "sample", "variable")


def test_the_basin_fractions_converge_with_the_grid(tmp_path, basins_41):
    """The linear orbit's share on 21², 41², 81² and 161² starts: 0.4263, 0.4164, 0.3920, 0.3906 (the last two
    measured once, not run here; on 41² and 81² every start agrees with the oracle, whose shares are 0.41642 and
    0.39201).  The basins interleave finely, so the share converges slowly: it changes by 0.0099, 0.024 and 0.0014
    from one grid to the next."""
    run_basins(_oscillator("basins.points=[21, 21]"), path=tmp_path / "b21.h5", jobs=2, progress=False, recheck=False)
    coarse = read_basins(tmp_path / "b21.h5")
    fine = basins_41[2]
    share = {n: b.attractors.fraction[_id_of(b, LINEAR_ORBIT)] for n, b in ((21, coarse), (41, fine))}
    assert share[21] == 188 / 441 and share[41] == 700 / 1681
    assert abs(share[21] - share[41]) < 0.01
    # the 21² grid is every other start of the 41² one: the same starts reach the same attractors
    same = coarse.ids == np.where(fine.ids[::2, ::2] == _id_of(fine, LINEAR_ORBIT), _id_of(coarse, LINEAR_ORBIT),
                                  _id_of(coarse, IMPACTING_ORBIT))
    assert same.all()


def test_a_single_attractor_in_the_linear_regime(tmp_path):
    """At ω = 0.4 only the linear orbit is stable: every start of the grid reaches it, the orbit of the closed form
    x = D + F + Re(X e^{iωt}), X = ε ω² / (1 − ω² + 2iζω)."""
    cfg = _oscillator("parameters.omega=0.4", "basins.points=[15, 15]")
    run_basins(cfg, path=tmp_path / "linear.h5", jobs=1, progress=False)
    b = read_basins(tmp_path / "linear.h5")
    assert b.attractors.size == 1 and b.attractors.label[0] == "1-0-0" and b.attractors.fraction[0] == 1.0
    assert np.all(b.ids == 0) and b.attractors.count[0] == 225
    p, w = cfg.parameters, 0.4
    X = p.epsilon * w ** 2 / (1 - w ** 2 + 2j * p.zeta * w)
    assert np.allclose(b.attractors.points[0][0, 12:], [p.D + p.F + X.real, (1j * w * X).real], atol=1e-8)
    assert b.attractors.tle[0] == pytest.approx(-p.zeta, abs=1e-6)  # exp(-ζ T) per period: λ = −ζ exactly


def test_chaotic_starts_are_one_attractor_and_diverged_ones_a_class(tmp_path):
    """The torsional model at the Fig. 13 defaults (ω = 1.3) is chaotic from every start: one attractor by its
    overlapping Γn boxes; with a small divergence bound the far starts are a class of their own."""
    cfg = load_config(None, ["model.dofs=torsional", "model.stiffness=constant", "basins.points=[4, 4]",
                             "integration.transient_periods=100", "integration.record_periods=100"])
    run_basins(cfg, path=tmp_path / "chaos.h5", jobs=2, progress=False)
    b = read_basins(tmp_path / "chaos.h5")
    assert list(b.attractors.label) == ["chaotic"] and b.attractors.motion[0] == Motion.CHAOTIC
    assert np.all(b.attractors.box[0][:, 12:] == b.attractors.box[0][:, 12:])  # finite on x_n, dx_n
    cut = load_config(None, ["model.dofs=torsional", "model.stiffness=constant", "basins.points=[4, 1]",
                             "basins.start=[-40, 0]", "basins.stop=[2, 0]", "integration.divergence=10",
                             "integration.transient_periods=100", "integration.record_periods=100"])
    run_basins(cut, path=tmp_path / "cut.h5", jobs=1, progress=False)
    c = read_basins(tmp_path / "cut.h5")
    assert set(c.attractors.label) == {"chaotic", "unbounded"}
    assert c.ids[0, 0] == list(c.attractors.label).index("unbounded")


def test_interrupted_basins_resume_to_the_uninterrupted_file(tmp_path):
    cfg = _oscillator("basins.points=[9, 9]", "basins.chunks=4")
    run_basins(cfg, path=tmp_path / "whole.h5", jobs=1, progress=False)
    run_basins(cfg, path=tmp_path / "two.h5", jobs=2, progress=False)
    assert_same_file(tmp_path / "whole.h5", tmp_path / "two.h5")
    with pytest.raises(Stop):
        run_basins(cfg, path=tmp_path / "cut.h5", jobs=1, progress=False, on_chunk=stop)
    part = read_basins(tmp_path / "cut.h5")  # the attractors of the starts done so far
    assert not part.complete and 0 < int(part.table.done.sum()) < 81
    assert np.all(part.ids[~part.table.done.reshape(9, 9)] == -1)
    report = run_basins(cfg, path=tmp_path / "cut.h5", jobs=2, progress=False)
    assert report.chunks_skipped == 1
    assert_same_file(tmp_path / "whole.h5", tmp_path / "cut.h5")


def test_the_command_info_and_plot(tmp_path):
    out = cli("basins", *sum((["--set", s] for s in OSCILLATOR), []), "--set", "basins.points=[7, 7]",
                     "-o", tmp_path / "cli.h5", "--jobs", "1", "--no-progress")
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == (f"{tmp_path / 'cli.h5'}: 49/49 starts, 2 attractors: 1-1-0 51.0 %; 1-0-0 49.0 %; "
                                  "46 boundary starts rerun at 100 times tighter tolerances, 0 changed attractor")
    info = cli("info", tmp_path / "cli.h5")
    assert "0: 1-1-0, TLE -0.0198, basin 51.02 % (25 starts), Γn (0.616159, 0.0950601) in (x_n, dx_n)" in info.stdout
    assert "boundary starts rerun at rtol 1e-10, atol 1e-12: 46, of which 0 changed attractor" in info.stdout
    plot = cli("plot", tmp_path / "cli.h5", "-o", tmp_path / "figs")
    assert plot.returncode == 0 and plot.stdout.strip() == f"wrote {tmp_path / 'figs' / 'basins.png'}"


# --- the identification itself -------------------------------------------------------------------------------------

def _periodic(points, label="2-1-0", impacts=(True, False)):
    strobe = np.zeros((len(points), 14))
    strobe[:, 12:] = points
    return signature_of(Status.OK, Motion.PERIODIC, label, len(points), strobe, (12, 13), impacts=impacts)


def _cloud(lo, hi, label="chaotic", impacts=(True, True)):
    strobe = np.zeros((2, 14))
    strobe[:, 12:] = [lo, hi]
    return signature_of(Status.OK, Motion.CHAOTIC, label, 0, strobe, (12, 13), impacts=impacts)


def test_periodic_orbits_match_whatever_their_phase_and_only_to_the_tolerance():
    a = _periodic([[1.0, 0.1], [0.5, -0.2]])
    assert same_attractor(a, _periodic([[0.5, -0.2], [1.0, 0.1 + 1e-6]]))  # the other phase, 1e-6 apart
    assert not same_attractor(a, _periodic([[0.5, -0.2], [1.0, 0.1 + 1e-3]]))
    assert not same_attractor(a, _periodic([[1.0, 0.1], [0.5, -0.2]], label="2-2-0"))
    assert not same_attractor(a, _periodic([[1.0, 0.1], [0.5, -0.2]], impacts=(True, True)))
    assert same_attractor(a, _periodic([[0.5, -0.2], [1.0, 0.1 + 1e-3]]), tolerance=1e-3)


def test_clouds_are_grouped_by_overlapping_boxes_and_impact_signature():
    ids, found = identify([_cloud([0, 0], [1, 1]), _cloud([0.4, 0.2], [1.3, 1.1]), _cloud([5, 5], [6, 6]),
                           _cloud([0, 0], [1, 1], impacts=(True, False)), None])
    assert list(ids) == [0, 0, 1, 2, -1]  # two in the first; the far one and the other signature on their own
    assert found[0].count == 2 and np.array_equal(found[0].signature.points, [[0, 0], [1.3, 1.1]])  # the union
    assert np.allclose(basin_fractions(ids), [0.5, 0.25, 0.25])


def test_unbounded_and_failed_starts_are_classes_of_their_own():
    empty = np.zeros((0, 14))
    sigs = [signature_of(Status.DIVERGED, Motion.UNBOUNDED, "unbounded", 0, empty, (12, 13)),
            signature_of(Status.TOO_MANY_STEPS, Motion.FAILED, "failed", 0, empty, (12, 13)),
            signature_of(Status.CHATTER, Motion.FAILED, "failed", 0, empty, (12, 13)),
            signature_of(Status.DIVERGED, Motion.UNBOUNDED, "unbounded", 0, empty, (12, 13)),
            _periodic([[1.0, 0.1]], label="1-0-0")]
    ids, found = identify(sigs)
    labels = [found[i].label for i in ids]
    assert labels == ["unbounded", "failed", "failed", "unbounded", "1-0-0"]
    assert [a.count for a in found] == [2, 2, 1]
    assert AttractorMapper(attractors=found).match(sigs[2]) == list(ids)[1]
    assert math.isclose(sum(basin_fractions(ids)), 1.0)


@pytest.mark.parametrize("sets, message", [
    (["basins.variables=['x_n', 'x_n']"], r"\[basins\] variables = \['x_n', 'x_n'\]: must be two different state"),
    (["basins.variables=['x_n', 'v_n']"], r"\[basins\] variables\[1\] = 'v_n': must be one of"),
    (["model.dofs=torsional", "basins.variables=['y_p', 'x_n']"], r"y_p does not move in the torsional model"),
    (["basins.points=[1001, 1000]"], r"\[basins\] points = \[1001, 1000\]: 1,001,000 starts is more than 1,000,000"),
    (["basins.points=[3, 3]", "basins.start=[1, 0]", "basins.stop=[1, 1]"], r"\[basins\] stop\[0\] = 1.0: must differ"),
    (["basins.tolerance=0"], r"\[basins\] tolerance = 0: must be a number in \(0, 1\)"),
])
def test_basins_config_errors(sets, message):
    from bevelsweep.errors import ConfigError

    with pytest.raises(ConfigError, match=message):
        load_config(None, sets)


def test_the_basin_map_draws_the_file_s_data(basins_41):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from bevelsweep.plotting.basins import plot_basins

    _, _, b = basins_41
    art = plot_basins(b, ax=Figure().subplots())
    assert np.array_equal(art.mesh.get_array().reshape(41, 41), (b.ids + 1).T.astype(float))  # rows: dx_n
    for line, points in zip(art.points, b.attractors.points):
        assert np.array_equal(line.get_xdata(), points[:, 12]) and np.array_equal(line.get_ydata(), points[:, 13])
    assert [t.get_text() for t in art.legend.get_texts()] == ["0: 1-1-0 (58.4 %)", "1: 1-0-0 (41.6 %)"]

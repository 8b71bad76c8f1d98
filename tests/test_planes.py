"""Parameter planes: a sweep per row of an outer parameter, on the sweep machinery, bit for bit reproducible."""

import h5py
import numpy as np
import pytest

from bevelsweep.config import load_config
from bevelsweep.errors import BevelsweepError, ConfigError
from bevelsweep.io.plane import read_plane
from bevelsweep.io.read import read_sweep
from bevelsweep.sweeps.plan import DOWN, UP, plan_sweep
from bevelsweep.sweeps.run import run_sweep

from helpers import FAST, TINY, TORSIONAL, _equal, assert_same_file, cli, h5_content, kill_after_a_chunk, tiny

PLANE = ("plane.parameter=F", "plane.values=[0.1, 0.14, 0.2]")


def test_a_plane_is_a_sweep_per_row_whose_chunks_never_cross_rows():
    plan = plan_sweep(tiny(*PLANE, "sweep.direction=both").sweep, tiny(*PLANE).plane)
    g = plan.plane
    assert plan.rows == 3 * 2 * 8 and len(plan.chunks) == 3 * 6 and g.row.shape == (2, 3, 8)
    for c in plan.chunks:
        o = c.start // 16
        assert c.stop <= 16 * (o + 1) and c.chain == 16 * o and c.outer == g.outer[o]
    assert [c.opens_chain for c in plan.chunks[:6]] == [True, False, False, False, False, False]
    assert np.array_equal(plan.values[g.row], np.broadcast_to(g.inner, (2, 3, 8)))
    assert np.array_equal(plan.direction[g.row[0]], np.full((3, 8), UP))
    assert np.array_equal(plan.direction[g.row[1]], np.full((3, 8), DOWN))
    assert np.array_equal(np.sort(g.row.ravel()), np.arange(48))


def test_a_plane_of_one_row_is_the_sweep_of_that_row_bit_for_bit(tmp_path):
    """Three chunks with repairs, both directions: every dataset of the sweep is in the plane, equal."""
    sweep = tiny("sweep.direction=both", "parameters.F=0.12")
    run_sweep(sweep, path=tmp_path / "sweep.h5", jobs=2, progress=False)
    run_sweep(tiny("sweep.direction=both", "plane.parameter=F", "plane.values=[0.12]"), path=tmp_path / "plane.h5",
              jobs=2, progress=False)
    a, b = h5_content(tmp_path / "sweep.h5"), h5_content(tmp_path / "plane.h5")
    shared = [k for k in a if k.startswith(("sweep/", "sections/", "lyapunov/", "chunks/"))]
    assert len(shared) > 40 and all(k in b for k in shared)
    different = [k for k in shared if not _equal(a[k], b[k])]
    # but the coordinates of the section points: a plane's carry its outer value too
    assert all(k.startswith("sections/") and k.endswith("/state") for k in different)
    for k in different:
        coords_a, coords_b = a[k][2].pop("coordinates").split(), b[k][2].pop("coordinates").split()
        assert set(coords_b) == set(coords_a) | {"outer"} and _equal(a[k], b[k])
    assert set(b) - set(a) >= {"sweep/outer", "plane", "plane/label", "plane/F", "plane/omega"}


def test_planes_are_the_same_for_1_and_2_jobs_and_on_dask(tmp_path):
    cfg = tiny(*PLANE, "sweep.chunks=2", "sweep.points=6")
    run_sweep(cfg, path=tmp_path / "j1.h5", jobs=1, progress=False)
    run_sweep(cfg, path=tmp_path / "j2.h5", jobs=2, progress=False)
    assert_same_file(tmp_path / "j1.h5", tmp_path / "j2.h5")
    distributed = pytest.importorskip("dask.distributed")
    # threads of this process (tests/test_sweep.py runs a cluster of worker processes)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        run_sweep(cfg, path=tmp_path / "dask.h5", backend="dask", scheduler=cluster.scheduler_address,
                  progress=False)
    assert_same_file(tmp_path / "j1.h5", tmp_path / "dask.h5")


def test_the_grid_view_holds_each_point_s_results(tmp_path):
    """/plane/<field>[d, o, i] is the /sweep row of direction d, outer value o, inner value i; an outer ω sets
    the stroboscopic times of its rows."""
    cfg = tiny("sweep.parameter=F", "sweep.start=0.05", "sweep.stop=0.2", "sweep.points=4", "sweep.chunks=1",
               "plane.parameter=omega", "plane.values=[1.9, 1.1]", "sweep.direction=down")
    run_sweep(cfg, path=tmp_path / "p.h5", jobs=1, progress=False)
    pf = read_plane(tmp_path / "p.h5", sections=True)
    f = pf.table
    with h5py.File(tmp_path / "p.h5", "r") as h:
        g = h["plane"]
        assert list(g["omega"][()]) == [1.9, 1.1] and list(g["F"][()]) == list(np.linspace(0.05, 0.2, 4))
        assert [s.name for s in g["label"].dims[1].values()] == ["/plane/omega"]
        assert np.array_equal(g["label"].asstr()[()], pf.on_grid("label"))
        for name in ("tle", "x_n_max", "back_impacts"):
            assert np.array_equal(g[name][()], pf.on_grid(name), equal_nan=True)
        for name, ds in g.items():
            assert "description" in ds.attrs, name
            if ds.dtype.kind in "fiub" and "flag_values" not in ds.attrs:  # numbers have units; codes and text not
                assert "units" in ds.attrs, name
    row = pf.grid.row[0, 1, 2]  # ω = 1.1, F = 0.15: the down sweep runs F from 0.2, so its second point
    assert row == 4 + 1 and f.value[row] == pytest.approx(0.15) and pf.outer_value[row] == 1.1
    t = f.sections["time"].of(row)[1]
    assert np.allclose(np.diff(t), 2 * np.pi / 1.1)
    assert f.x_n_max[row] >= f.sections["time"].of(row)[0][:, 12].max()
    assert np.all(f.recorded[f.status == 0] == 20)
    assert np.array_equal(f.back_impacts, [f.sections["back"].of(i)[0].shape[0] for i in range(f.points)])


def test_xarray_reads_the_plane(tmp_path):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    run_sweep(tiny(*PLANE, "sweep.chunks=1"), path=tmp_path / "p.h5", jobs=1, progress=False)
    ds = xr.open_dataset(tmp_path / "p.h5", group="plane", engine="h5netcdf")
    assert dict(ds.sizes) == {"direction": 1, "F": 3, "omega": 8}
    assert ds["tle"].dims == ("direction", "F", "omega")
    assert np.array_equal(ds["label"].values, read_plane(tmp_path / "p.h5").on_grid("label"))


def test_a_killed_plane_resumes_to_the_file_of_an_uninterrupted_run(tmp_path):
    overrides = [*FAST, *TORSIONAL, "integration.transient_periods=100", "sweep.chunk_transient_periods=100",
                 "sweep.start=0.8", "sweep.stop=2.0", "sweep.points=6", "sweep.chunks=2", "plane.parameter=epsilon",
                 "plane.values=[0.1, 0.2, 0.3, 0.4]"]
    path = tmp_path / "killed.h5"
    kill_after_a_chunk(path, overrides, _chunks_done)
    cut = read_plane(path)
    assert 1 <= cut.table.chunk_done.sum() < 8, "the child finished before it was killed: make the plane longer"
    assert not cut.complete and np.all(cut.on_grid("n")[~cut.on_grid("done")] == -1)
    cfg = load_config(None, overrides)
    run_sweep(cfg, path=path, jobs=2, progress=False)
    run_sweep(cfg, path=tmp_path / "whole.h5", jobs=1, progress=False)
    assert_same_file(tmp_path / "whole.h5", path)


def _chunks_done(path):
    try:
        return int(read_sweep(path, sections=False, what="plane").chunk_done.sum())
    except BevelsweepError:
        return 0  # not created yet


def test_a_plane_file_is_not_resumed_as_a_sweep_or_with_another_grid(tmp_path):
    run_sweep(tiny(*PLANE), path=tmp_path / "p.h5", jobs=1, progress=False)
    with pytest.raises(BevelsweepError, match=r"p\.h5 exists \(a bevelsweep plane file\): use --overwrite"):
        run_sweep(tiny(), path=tmp_path / "p.h5", jobs=1, progress=False)
    with pytest.raises(BevelsweepError, match=r"plane of a different configuration \(\[plane\] values"):
        run_sweep(tiny("plane.parameter=F", "plane.values=[0.1]"), path=tmp_path / "p.h5", jobs=1, progress=False)
    # [basins] and [continuation] do not change a plane: a different one is no reason to refuse the file
    again = run_sweep(tiny(*PLANE, "basins.points=[3, 3]", "continuation.max_steps=5"), path=tmp_path / "p.h5",
                      jobs=1, progress=False)
    assert again.chunks_run == 0


@pytest.mark.parametrize("sets, message", [
    (["plane.parameter=omega"], r"\[plane\] parameter = 'omega': must differ from \[sweep\] parameter"),
    (["plane.parameter=F", "plane.points=2000"], r"\[plane\] points = 2000: 2,000,000 points \(2000 x 1000\) is more "
                                                  r"than 1,000,000"),
    (["plane.parameter=zeta", "plane.start=-0.1"], r"\[plane\] start = -0.1: must be a number >= 0 \(the range of "
                                                   r"\[parameters\] zeta\)"),
    (["plane.parameter=F", "plane.start=0.1", "plane.stop=0.1"], r"\[plane\] stop = 0.1: must differ from start"),
])
def test_plane_config_errors(sets, message):
    with pytest.raises(ConfigError, match=message):
        load_config(None, sets)


def test_the_command_info_and_plots(tmp_path):
    sets = sum((["--set", s] for s in (*FAST, *TORSIONAL, *TINY, *PLANE)), [])
    out = cli("run", *sets, "-o", tmp_path / "p.h5", "--jobs", "1", "--no-progress")
    assert out.returncode == 0, out.stderr
    info = cli("info", tmp_path / "p.h5")
    assert "rows: F values [0.1, 0.14, 0.2], a chain of continuation each" in info.stdout
    assert "label areas, share of the 24 grid points: " in info.stdout
    plot = cli("plot", tmp_path / "p.h5", "-o", tmp_path / "figs")
    assert plot.stdout.split() == [w for n in ("plane", "labels", "tle", "back")
                                   for w in ("wrote", str(tmp_path / "figs" / f"{n}.png"))]
    row = cli("plot", tmp_path / "p.h5", "-o", tmp_path / "figs", "--row", "0.14")
    assert row.returncode == 0, row.stderr
    assert (tmp_path / "figs" / "row_F=0.14" / "sweep.png").exists()
    for value, message in (("0.15", "no row at F = 0.15; the nearest rows are F = 0.1 and 0.14 (3 rows from 0.1 to 0.2)"),
                           ("7", "no row at F = 7; the nearest rows are F = 0.14 and 0.2"),
                           ("nan", "--row nan: must be a finite value of F")):
        off = cli("plot", tmp_path / "p.h5", "-o", tmp_path / "off", "--row", value)
        assert off.returncode == 2 and message in off.stderr and "Traceback" not in off.stderr, off.stderr
        assert not (tmp_path / "off").exists() or not any((tmp_path / "off").rglob("*.png"))


def test_a_crafted_outer_parameter_never_leads_out_of_the_output_folder(tmp_path):
    """The row folder is built from a checked name: a file whose outer parameter reads '../../escape' draws
    its row inside -o all the same (the attribute is data, not a path)."""
    import h5py

    sets = sum((["--set", s] for s in (*FAST, *TORSIONAL, *TINY, *PLANE)), [])
    assert cli("run", *sets, "-o", tmp_path / "p.h5", "--jobs", "1", "--no-progress").returncode == 0
    crafted = "../../../../escape"
    with h5py.File(tmp_path / "p.h5", "r+") as f:  # HDF5 takes '..' as a plain name: the file still reads
        f["plane"][crafted] = f["plane"]["F"][()]
        f.attrs["outer_parameter"] = crafted
    from bevelsweep.plotting import plot_file
    from bevelsweep.plotting.common import Style

    out = tmp_path / "deep" / "figs"
    plot_file(tmp_path / "p.h5", out, row=0.14, style=Style(panels=False), warn=pytest.fail)
    pngs = list(tmp_path.rglob("*.png"))
    assert pngs and all(out in p.parents for p in pngs), pngs
    assert (out / "row_outer=0.14" / "sweep.png").exists()


def test_the_maps_draw_the_file_s_data(tmp_path):
    """The n-p-q map's cells are the categories of the labels, the TLE map's the exponents (centred on 0), the
    back-side map's the impacts per period; both directions hatch where they differ; a partial plane draws too."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from bevelsweep.plotting import plane as pp
    from helpers import Stop, stop

    cfg = tiny(*PLANE, "sweep.direction=both", "sweep.chunks=1")
    run_sweep(cfg, path=tmp_path / "both.h5", jobs=2, progress=False)
    pf = read_plane(tmp_path / "both.h5")
    cats = pp.categories(pf)
    label = pf.on_grid("label")
    for i, name in enumerate(cats.names):
        if name in set(label.ravel()):
            assert np.all(label[cats.code == i] == name)
    ax = Figure().subplots()
    art = pp.plot_label_map(pf, direction=1, ax=ax)
    assert np.array_equal(art.mesh.get_array().reshape(3, 8), cats.code[1].astype(float))  # the grids are increasing
    assert [t.get_text().split(" (")[0] for t in art.legend.get_texts()][:len(cats.names)] == cats.names
    diff = pp.hysteresis(pf)
    assert diff.shape == (3, 8) and (art.outline is not None) == bool(diff.any())
    mesh, _ = pp.plot_tle_map(pf, ax=Figure().subplots())
    assert np.array_equal(mesh.get_array().filled(np.nan).reshape(3, 8), pf.on_grid("tle")[0], equal_nan=True)
    assert mesh.norm.vcenter == 0.0
    mesh, _ = pp.plot_back_map(pf, ax=Figure().subplots())
    rate = pf.on_grid("back_impacts")[0] / pf.on_grid("recorded")[0]
    shown = mesh.get_array().reshape(3, 8)
    assert np.allclose(shown[rate > 0], rate[rate > 0]) and np.all(shown.mask[rate == 0])
    assert len(pp.plane_figure(pf).axes) == 2 * 3 + 2 * 2  # two rows of three maps, two with a colour bar
    with pytest.raises(Stop):
        run_sweep(tiny(*PLANE), path=tmp_path / "cut.h5", jobs=1, progress=False, on_chunk=stop)
    from bevelsweep.plotting import plot_file

    warnings = []
    paths = plot_file(tmp_path / "cut.h5", tmp_path / "figs", warn=warnings.append)
    assert [p.name for p in paths] == ["plane.png", "labels.png", "tle.png", "back.png"]
    assert "points computed" in warnings[0]

"""Sweep and orbit files: layout, round trip, order independence, safety of partial files, clear errors."""

import dataclasses
import shutil

import h5py
import numpy as np
import pytest

from bevelsweep import __version__
from bevelsweep.analysis.classify import MOTION_NAMES, Motion
from bevelsweep.config import STATE_NAMES
from bevelsweep.errors import MESSAGES, BevelsweepError, Status
from bevelsweep.io import layout
from bevelsweep.io.orbit import write_orbit
from bevelsweep.io.read import read_sweep
from bevelsweep.io.resume import config_difference, prepare_sweep
from bevelsweep.io import sweep as sweep_io
from bevelsweep.io.files import partials
from bevelsweep.analysis.point import mesh_tables, simulate_point
from bevelsweep.sweeps.plan import plan_sweep
from bevelsweep.sweeps.run import run_sweep
from helpers import assert_same_file, h5_content, run_chunk, tiny, write_chunk

SWEEP_DATASETS = ("value", "n", "p", "q", "tle", "tle_error", "status", "motion", "label", "floquet_modulus", "margin",
                  "critical", "multiplier_real", "multiplier_imag", "orbit_residual", "transient", "recorded",
                  "drive_impacts", "back_impacts", "x_n_max", "x_n_min", "start", "steps", "rejected", "events",
                  "rhs_evaluations", "wall_time", "load_factor", "dte_rms", "dte_pp", "force_rms", "force_mean",
                  "drive_fraction", "free_fraction", "back_fraction", "impacts_per_period", "scale_length_um",
                  "scale_force_N", "scale_frequency_Hz", "dimensionless_value", "dte_rms_um", "dte_pp_um",
                  "force_rms_N", "force_mean_N")


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A finished tiny sweep (both directions) and its config."""
    cfg = tiny("sweep.direction=both", "sweep.points=5", "sweep.chunks=2")
    path = tmp_path_factory.mktemp("swept") / "both.h5"
    run_sweep(cfg, path=path, jobs=1, progress=False)
    return cfg, path


def _write_by_hand(cfg, path, order):
    """Run the chunks of ``cfg`` and write them in the given order, as parallel workers might finish."""
    plan = plan_sweep(cfg.sweep)
    prepare_sweep(path, cfg, dataclasses.replace(plan, chained=False))  # chunks written as they are: no repairs
    for i in order:
        c = plan.chunks[i]
        write_chunk(path, c.index, run_chunk(cfg, c.values), c.values)
    return plan


def test_layout(swept):
    cfg, path = swept
    with h5py.File(path, "r") as f:
        assert f.attrs["kind"] == "sweep" and f.attrs["bevelsweep_version"] == __version__
        assert f.attrs["parameter"] == "omega" and f.attrs["config_toml"] == cfg.to_toml()
        sw = f["sweep"]
        assert set(sw) == (set(SWEEP_DATASETS) - {"value"}) | {"omega", "point", "multiplier", "direction"}
        for name in set(sw) - {"multiplier"}:
            assert sw[name].shape == ((10, 14) if name.startswith("multiplier_") else (10,))
            assert "units" in sw[name].attrs or sw[name].dtype.kind == "O" or "flag_values" in sw[name].attrs, name
        assert sw["point"].is_scale and sw["multiplier"].is_scale and list(sw["point"][()]) == list(range(10))
        for name in set(sw) - {"point", "multiplier"}:
            assert [s.name for s in sw[name].dims[0].values()] == ["/sweep/point"]
        assert [s.name for s in sw["multiplier_real"].dims[1].values()] == ["/sweep/multiplier"]
        assert sw["omega"].attrs["units"] == "1" and sw["label"].attrs["coordinates"] == "omega direction"
        assert list(sw["status"].attrs["messages"]) == [MESSAGES[s] for s in Status]
        assert list(sw["status"].attrs["names"])[Status.DIVERGED] == "diverged"
        assert list(sw["motion"].attrs["names"]) == [MOTION_NAMES[m] for m in Motion]
        for name in layout.SECTIONS:
            g = f["sections"][name]
            assert set(g) == {"state", "point", "t", "section_point", "variable", "omega", "direction"}
            np.testing.assert_array_equal(g["omega"][()], sw["omega"][()][g["point"][()]])  # each point's row's
            assert list(g["state"].attrs["columns"]) == list(g["variable"].asstr()[()]) == list(STATE_NAMES)
            assert g["state"].shape[1] == 14 and g["point"].shape == g["t"].shape == g["state"].shape[:1]
            assert np.all(np.diff(g["point"][()]) >= 0)
        assert set(f["lyapunov"]) == {"history", "point", "sample"}
        assert list(f["chunks/done"][()]) == [True] * 4 and f["chunks"].attrs["complete"]
        assert list(f["chunks/start"][()]) == [0, 3, 5, 8]
        assert list(f["chunks/chain"][()]) == [0, 0, 0, 0]  # one chain: the down sweep continues the up sweep


def _expected(cfg, plan):
    """The points of the sweep, done directly: each chunk speculatively, then each repaired in chain order."""
    from bevelsweep.sweeps.chains import after, repair, signature

    final = []
    for c in plan.chunks:
        speculative = run_chunk(cfg, c.values)
        if c.index == 0:
            final += speculative
            continue
        state, code = after(final, None, 0)
        repaired = repair(cfg, c.values, state, code, [signature(r, cfg) for r in speculative])
        final += repaired + speculative[len(repaired):]
    return final


def test_round_trip_matches_the_points(swept):
    cfg, path = swept
    f = read_sweep(path)
    plan = plan_sweep(cfg.sweep)
    points = _expected(cfg, plan)
    assert f.config == cfg and f.parameter == "omega" and f.complete
    assert np.array_equal(f.value, plan.values)
    for i, r in enumerate(points):
        assert (f.n[i], f.p[i], f.q[i], f.label[i], f.motion[i], f.status[i]) == (
            r.n, r.p, r.q, r.label, r.motion, r.status)
        assert f.tle[i] == r.tle and f.steps[i] == r.steps
        assert np.array_equal(f.sections["time"].of(i)[0], r.strobe)
        state, t = f.sections["drive"].of(i)
        assert np.array_equal(state, r.drive) and np.array_equal(t, r.drive_t)
        assert np.array_equal(f.sections["back"].of(i)[0], r.back)
        assert np.array_equal(f.lyapunov_history.state[f.lyapunov_history.point == i], r.tle_history)


def test_stroboscopic_times_are_period_boundaries(swept):
    cfg, path = swept
    f = read_sweep(path)
    for i, omega in enumerate(f.value):
        _, t = f.sections["time"].of(i)
        j = t * omega / (2 * np.pi)
        assert np.allclose(j, np.arange(21, 41), atol=1e-9)  # 20 transient periods, then 20 recorded
        _, td = f.sections["drive"].of(i)
        assert np.all((td > t[0] - 2 * np.pi / omega) & (td <= t[-1]))


def test_the_file_does_not_depend_on_the_order_chunks_finish(tmp_path):
    cfg = tiny("sweep.chunks=4")
    _write_by_hand(cfg, tmp_path / "forward.h5", [0, 1, 2, 3])
    _write_by_hand(cfg, tmp_path / "shuffled.h5", [2, 0, 3, 1])
    assert_same_file(tmp_path / "forward.h5", tmp_path / "shuffled.h5")
    assert not list(tmp_path.glob("*.partial"))
    assert not list(tmp_path.glob("*.parts"))  # the part files are gone once the file is complete


def test_a_rebuild_stopped_part_way_leaves_the_file_being_computed(tmp_path, monkeypatch):
    cfg = tiny("sweep.chunks=4")
    path = tmp_path / "cut.h5"
    plan = _write_by_hand(cfg, path, [0, 1, 2])
    shutil.copy(path, tmp_path / "before.h5")  # what the run has written: the rebuild must not replace it
    read, calls = sweep_io.read_part, []

    class Cut(Exception):
        pass

    def cut_at_the_third(*args):
        calls.append(args)
        if len(calls) == 3:
            raise Cut  # Ctrl-C, an error, as the rebuild reads the parts
        return read(*args)

    monkeypatch.setattr(sweep_io, "read_part", cut_at_the_third)
    c = plan.chunks[3]
    with pytest.raises(Cut):
        write_chunk(path, c.index, run_chunk(cfg, c.values), c.values)
    monkeypatch.undo()
    assert len(calls) == 3 and not partials(path)
    assert_same_file(tmp_path / "before.h5", path)
    f = read_sweep(path)
    assert not f.complete and f.chunk_done.all()
    sweep_io.finish_sweep(path)  # and the next run completes it as if never cut
    _write_by_hand(cfg, tmp_path / "whole.h5", [0, 1, 2, 3])
    assert_same_file(tmp_path / "whole.h5", path)


def test_a_partial_file_reads_in_point_order(tmp_path):
    cfg = tiny("sweep.chunks=4")
    plan = plan_sweep(cfg.sweep)
    path = tmp_path / "partial.h5"
    prepare_sweep(path, cfg, dataclasses.replace(plan, chained=False))
    for i in (3, 1):
        write_chunk(path, i, run_chunk(cfg, plan.chunks[i].values), plan.chunks[i].values)
    f = read_sweep(path)
    assert not f.complete and list(f.chunk_done) == [False, True, False, True]
    assert list(f.done) == [False, False, True, True, False, False, True, True]
    assert np.all(np.diff(f.sections["time"].point) >= 0)
    assert set(f.sections["time"].point) == {2, 3, 6, 7}
    assert np.all(f.status[~f.done] == Status.NOT_RUN) and np.all(f.n[~f.done] == -1)
    assert np.all(f.label[~f.done] == "") and np.all(np.isnan(f.tle[~f.done]))


def test_writing_a_done_chunk_again_changes_nothing(tmp_path):
    cfg = tiny()
    plan = _write_by_hand(cfg, tmp_path / "a.h5", [0, 1, 2])
    before = h5_content(tmp_path / "a.h5")
    c = plan.chunks[1]
    write_chunk(tmp_path / "a.h5", 1, run_chunk(cfg, c.values), c.values)
    after = h5_content(tmp_path / "a.h5")
    assert before.keys() == after.keys()
    assert all(np.array_equal(before[k][1], after[k][1], equal_nan=before[k][1].dtype.kind == "f")
               for k in before if isinstance(before[k], tuple))


def test_without_lyapunov_history(tmp_path):
    run_sweep(tiny("output.store_lyapunov_history=false"), path=tmp_path / "h.h5", jobs=1, progress=False)
    with h5py.File(tmp_path / "h.h5", "r") as f:
        assert "lyapunov" not in f
    assert read_sweep(tmp_path / "h.h5").lyapunov_history is None


def test_config_difference_names_the_key():
    assert config_difference(tiny(), tiny()) == ""
    assert config_difference(tiny(), tiny("output.file=x.h5")) == ""
    assert config_difference(tiny(), tiny("integration.rtol=1e-9")) == (
        "[integration] rtol = 1e-08 in the file, 1e-09 here")


# --- clear errors for what is not a bevelsweep result file --------------------------------------

def test_not_a_result_file(tmp_path):
    with pytest.raises(BevelsweepError, match="no such file"):
        read_sweep(tmp_path / "missing.h5")
    (tmp_path / "text.h5").write_text("not hdf5")
    with pytest.raises(BevelsweepError, match="is not a readable HDF5 file"):
        read_sweep(tmp_path / "text.h5")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["data"] = np.arange(3)
    with pytest.raises(BevelsweepError, match="other.h5 is not a bevelsweep file, not a sweep file or orbit file"):
        read_sweep(tmp_path / "other.h5")
    with h5py.File(tmp_path / "mesh.h5", "w") as f:
        f.attrs.update(bevelsweep_version=__version__, kind="mesh")
    with pytest.raises(BevelsweepError, match="is a bevelsweep mesh file, not a sweep file or orbit file"):
        read_sweep(tmp_path / "mesh.h5")
    with h5py.File(tmp_path / "broken.h5", "w") as f:
        f.attrs.update(bevelsweep_version=__version__, kind="sweep")
    with pytest.raises(BevelsweepError, match="not a complete bevelsweep sweep file"):
        read_sweep(tmp_path / "broken.h5")


# --- orbit files --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def orbit_point():
    cfg = tiny("parameters.omega=1.3", "integration.record_periods=10", model=())
    return cfg, simulate_point(cfg, trajectory=True)


def test_orbit_file(tmp_path, orbit_point):
    cfg, r = orbit_point
    path = tmp_path / "orbit.h5"
    write_orbit(path, cfg, r, value=1.3, tables=mesh_tables(cfg))
    f = read_sweep(path, what="orbit")
    assert f.kind == "orbit" and f.points == 1 and f.complete and f.label[0] == r.label and f.tle[0] == r.tle
    assert np.array_equal(f.sections["time"].state, r.strobe) and np.array_equal(f.sections["drive"].t, r.drive_t)
    tr = f.trajectory
    assert set(tr) == {"t", "state", "F_m", "contact", "L1", "L2", "F1", "F2", "variable"}
    assert tr["state"].shape == (10 * cfg.output.trajectory_samples_per_period, 14)
    assert np.array_equal(tr["t"], r.trajectory["t"]) and np.array_equal(tr["F_m"], r.trajectory["F_m"])
    assert np.allclose(tr["L1"] + tr["L2"], 1.0) and np.allclose(tr["F1"] + tr["F2"], tr["F_m"])
    phi = np.mod(1.3 * tr["t"] / (2 * np.pi), 1.0)
    drive = mesh_tables(cfg).evaluate(0, phi)["L1"]
    assert np.array_equal(tr["L1"][tr["contact"] >= 0], drive[tr["contact"] >= 0])
    assert set(np.unique(tr["contact"])) <= {-1, 0, 1}
    with h5py.File(path, "r") as h:
        assert h["trajectory/t"].is_scale and list(h["trajectory/state"].attrs["columns"]) == list(STATE_NAMES)


def test_orbit_replaces_a_bevelsweep_file_with_overwrite_only(tmp_path, orbit_point, swept):
    cfg, r = orbit_point
    path = tmp_path / "orbit.h5"
    write_orbit(path, cfg, r, value=1.3, tables=mesh_tables(cfg))
    with pytest.raises(BevelsweepError, match=r"exists \(a bevelsweep orbit file\): use --overwrite to replace it"):
        write_orbit(path, cfg, r, value=1.3, tables=mesh_tables(cfg))
    write_orbit(path, cfg, r, value=1.3, tables=mesh_tables(cfg), overwrite=True)
    with pytest.raises(BevelsweepError, match=r"exists \(a bevelsweep sweep file\): use --overwrite"):
        write_orbit(swept[1], cfg, r, value=1.3, tables=mesh_tables(cfg))
    text = tmp_path / "notes.txt"
    text.write_text("keep me")
    with pytest.raises(BevelsweepError, match="exists and is not a bevelsweep file: it stays as it is"):
        write_orbit(text, cfg, r, value=1.3, tables=mesh_tables(cfg), overwrite=True)
    assert text.read_text() == "keep me"
    with pytest.raises(BevelsweepError, match="is a bevelsweep orbit file, not a sweep file"):
        read_sweep(path, what="sweep")


def test_a_reader_meets_the_end_of_the_run_and_reads_the_complete_file(tmp_path, monkeypatch):
    """The part files vanish as info or plot reads them (the run finished): the complete file is read instead."""
    from bevelsweep.io import read as read_module
    from bevelsweep.sweeps.run import run_sweep

    class Stop(Exception):
        pass

    def stop(index):
        raise Stop

    path, cfg = tmp_path / "r.h5", tiny()
    with pytest.raises(Stop):
        run_sweep(cfg, path=path, jobs=1, progress=False, on_chunk=stop)
    real, calls = read_module.sources, []

    def finished_meanwhile(p):
        listed = real(p)
        calls.append(p)
        if len(calls) == 1:  # between the listing and the reading, the run completes the file and removes its parts
            run_sweep(cfg, path=path, jobs=1, progress=False)
            assert not (tmp_path / "r.h5.parts").exists()
        return listed

    monkeypatch.setattr(read_module, "sources", finished_meanwhile)
    got = read_sweep(path)
    assert got.complete and got.done.all() and len(calls) >= 2

"""Every file kind opens in xarray: named dimensions with coordinates, UDUNITS units, descriptions, the
whole file as a DataTree (``tests.helpers.assert_netcdf``), and ``bevelsweep.read`` returns what xarray reads."""

import numpy as np
import pytest

from bevelsweep.analysis.point import mesh_tables, simulate_point
from bevelsweep.config import load_config
from bevelsweep.io.orbit import write_orbit
from bevelsweep.sweeps.basins import run_basins
from bevelsweep.sweeps.run import run_sweep
from helpers import FAST, TORSIONAL, assert_netcdf, cli, tiny

xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")

OSCILLATOR = [*TORSIONAL, "parameters.F=0.1", "parameters.epsilon=0.06", "parameters.zeta=0.05", "parameters.D=1",
              "parameters.omega=0.7", "lyapunov.enabled=false"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("netcdf")
    out = {}
    run_sweep(tiny(), path=tmp / "up.h5", jobs=1, progress=False)
    run_sweep(tiny("sweep.direction=both"), path=tmp / "both.h5", jobs=1, progress=False)
    run_sweep(tiny("plane.parameter=F", "plane.values=[0.1, 0.14]"), path=tmp / "plane.h5", jobs=1, progress=False)
    run_basins(load_config(None, [*OSCILLATOR, *FAST, "basins.points=[5, 4]"]), path=tmp / "basins.h5", jobs=1,
               progress=False)
    cfg = tiny("parameters.omega=1.3")
    write_orbit(tmp / "orbit.h5", cfg, simulate_point(cfg, trajectory=True), value=1.3, tables=mesh_tables(cfg))
    done = cli("mesh", "-o", tmp / "mesh.h5")
    assert done.returncode == 0, done.stderr
    sets = [*OSCILLATOR, "continuation.min=0.5", "continuation.max=1.0", "integration.transient_periods=200",
            "integration.transient_mode=fixed", "initial.x_n=0.62", "initial.dx_n=0.095"]
    done = cli("continue", *[a for s in sets for a in ("--set", s)], "-o", tmp / "branch.h5")
    assert done.returncode == 0, done.stderr
    for name in ("up", "both", "plane", "basins", "orbit", "mesh", "branch"):
        out[name] = tmp / f"{name}.h5"
    return out


@pytest.mark.parametrize("kind", ["up", "both", "plane", "basins", "orbit", "mesh", "branch"])
def test_every_group_opens_in_xarray(files, kind):
    assert_netcdf(files[kind])


def test_the_sweep_is_indexed_by_its_parameter(files):
    with xr.open_dataset(files["up"], group="sweep", engine="h5netcdf") as sw:
        assert "omega" in sw.coords and sw["omega"].dims == ("point",) and sw["omega"].attrs["units"] == "1"
        assert sw["label"].dims == ("point",) and sw["multiplier_real"].dims == ("point", "multiplier")
        picked = sw.swap_dims(point="omega").sel(omega=1.3, method="nearest")
        assert float(picked["omega"]) == pytest.approx(1.314285714, abs=1e-6)  # linspace(0.8, 2.0, 8)[3]
    with xr.open_dataset(files["up"], group="sections/time", engine="h5netcdf") as tm:
        assert tm["state"].dims == ("section_point", "variable") and list(tm["variable"].values)[12:] == ["x_n",
                                                                                                          "dx_n"]


def test_both_directions_on_a_grid(files):
    with xr.open_dataset(files["both"], group="grid", engine="h5netcdf") as g, \
            xr.open_dataset(files["both"], group="sweep", engine="h5netcdf") as sw:
        assert g["label"].dims == ("direction", "omega") and list(g["direction"].values) == [1, -1]
        at = g.sel(omega=1.3, method="nearest")
        for sign in (1, -1):
            row = int(at["row"].sel(direction=sign))
            assert int(sw["direction"][row]) == sign and float(sw["omega"][row]) == float(at["omega"])
            assert str(at["label"].sel(direction=sign).values) == str(sw["label"][row].values)
            np.testing.assert_array_equal(at["tle"].sel(direction=sign), sw["tle"][row])


def test_codes_carry_their_meanings(files):
    with xr.open_dataset(files["up"], group="sweep", engine="h5netcdf") as sw:
        motion = sw["motion"]
        meanings = motion.attrs["flag_meanings"].split()
        assert list(motion.attrs["flag_values"]) == list(range(-1, len(meanings) - 1))
        assert meanings[0] == "not_computed" and "periodic" in meanings


def test_read_is_the_datatree_xarray_opens(files):
    import bevelsweep

    for kind in ("up", "both", "orbit", "basins"):
        tree = bevelsweep.read(files[kind])
        with xr.open_datatree(files[kind], engine="h5netcdf") as ref:
            assert set(tree.groups) == set(ref.groups)
            xr.testing.assert_identical(tree["sweep"].to_dataset(), ref["sweep"].to_dataset().load())


def test_read_of_a_sweep_still_running(files, tmp_path):
    import bevelsweep
    from helpers import Stop, stop

    path = tmp_path / "cut.h5"
    with pytest.raises(Stop):
        run_sweep(tiny(), path=path, jobs=1, progress=False, on_chunk=stop)
    tree = bevelsweep.read(path)
    sw = tree["sweep"].to_dataset()
    with xr.open_dataset(files["up"], group="sweep", engine="h5netcdf") as whole:
        done = sw["status"].values != list(whole["status"].attrs["names"]).index("not_run")
        assert 0 < done.sum() < sw.sizes["point"]
        np.testing.assert_array_equal(sw["label"].values[done], whole["label"].values[done])
        np.testing.assert_array_equal(sw["omega"].values, whole["omega"].values)


def test_read_of_a_sweep_that_finishes_while_it_is_read(files, tmp_path, monkeypatch):
    """The run's last chunk lands after ``read`` has found the file incomplete: it reads the complete file."""
    import bevelsweep
    import bevelsweep.io.read as reading
    from helpers import Stop, stop

    path = tmp_path / "cut.h5"
    with pytest.raises(Stop):
        run_sweep(tiny(), path=path, jobs=1, progress=False, on_chunk=stop)
    read_sweep, finished = reading.read_sweep, []

    def finishing_first(*args, **kwargs):  # the run resumed and completed between the check and the read
        if not finished:
            finished.append(run_sweep(tiny(), path=path, jobs=1, progress=False))
        return read_sweep(*args, **kwargs)

    monkeypatch.setattr(reading, "read_sweep", finishing_first)
    tree = bevelsweep.read(path)
    assert finished, "the read did not look at the part files"
    with xr.open_datatree(files["up"], engine="h5netcdf") as whole:
        assert set(tree.groups) == set(whole.groups)
        xr.testing.assert_identical(tree["sweep"].to_dataset().drop_vars("wall_time"),
                                    whole["sweep"].to_dataset().drop_vars("wall_time").load())


def test_physical_outputs_and_the_swept_value_of_each_section_point(tmp_path):
    """With [physical] inputs the DTE is in µm and the forces in N beside the dimensionless outputs; the section
    groups carry the swept speed.  Oracles: the length unit b and the static mesh force T / r_b of the gear
    pair (bevelsweep.gear), the mean mesh force over a record being the static load (momentum balance)."""
    from bevelsweep.gear.physical import scales

    cfg = load_config(None, [
        *FAST, *TORSIONAL, "sweep.parameter=physical.speed_rpm", "sweep.start=10000", "sweep.stop=14000",
        "sweep.points=3", "sweep.chunks=1", "physical.torque_Nm=15", "physical.backlash_um=80"])
    run_sweep(cfg, path=tmp_path / "ph.h5", jobs=1, progress=False)
    sc = scales(cfg)
    assert sc.length_m == pytest.approx(40e-6)  # b = half the backlash, D = 1
    with xr.open_dataset(tmp_path / "ph.h5", group="sweep", engine="h5netcdf") as sw:
        assert sw["dte_rms_um"].attrs["units"] == "um" and sw["force_mean_N"].attrs["units"] == "N"
        np.testing.assert_allclose(sw["dte_rms_um"], sw["dte_rms"] * sc.length_m * 1e6, rtol=1e-12)
        np.testing.assert_allclose(sw["dte_pp_um"], sw["dte_pp"] * sc.length_m * 1e6, rtol=1e-12)
        np.testing.assert_allclose(sw["force_rms_N"], sw["force_rms"] * sc.force_N, rtol=1e-12)
        np.testing.assert_allclose(sw["force_mean_N"], 15.0 / sc.base_radius_m[0], rtol=1e-2)
        speeds = sw["speed_rpm"].values
    with xr.open_dataset(tmp_path / "ph.h5", group="grid", engine="h5netcdf") as grid:  # selected by speed
        np.testing.assert_allclose(grid["force_mean_N"].sel(speed_rpm=speeds[1]), 15.0 / sc.base_radius_m[0],
                                   rtol=1e-2)
    with xr.open_dataset(tmp_path / "ph.h5", group="sections/time", engine="h5netcdf") as tm:
        assert "speed_rpm" in tm.coords and tm["speed_rpm"].dims == ("section_point",)
        assert tm["speed_rpm"].attrs["units"] == "min-1"
        at = tm["state"].where(tm["speed_rpm"] == speeds[1], drop=True)  # no join with /sweep
        assert at.sizes["section_point"] == 20 and np.all(tm["point"].where(tm["speed_rpm"] == speeds[1],
                                                                           drop=True) == 1)
    tiny_file = tmp_path / "dimensionless.h5"
    run_sweep(tiny("sweep.points=2", "sweep.chunks=1"), path=tiny_file, jobs=1, progress=False)
    with xr.open_dataset(tiny_file, group="sweep", engine="h5netcdf") as sw:
        assert np.all(np.isnan(sw["dte_rms_um"])) and np.all(np.isfinite(sw["dte_rms"]))


def test_a_run_of_a_version_before_the_physical_outputs_resumes(tmp_path, monkeypatch):
    """Its part files lack the new fields: the rebuilt file holds them "not computed" for those points, and
    computed for the points run since (their length unit times their DTE)."""
    from bevelsweep.io import layout

    cfg = load_config(None, [*FAST, *TORSIONAL, "sweep.parameter=physical.speed_rpm", "sweep.start=10000",
                             "sweep.stop=14000", "sweep.points=3", "sweep.chunks=3", "physical.torque_Nm=15",
                             "physical.backlash_um=80"])
    path = tmp_path / "old.h5"
    earlier = {k: v for k, v in layout.FIELDS.items() if k not in layout.PHYSICAL_FIELDS}
    with monkeypatch.context() as m:
        m.setattr(layout, "FIELDS", earlier)

        def stop(chunk):
            raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            run_sweep(cfg, path=path, jobs=1, progress=False, on_chunk=stop)
    run_sweep(cfg, path=path, jobs=1, progress=False)
    with xr.open_dataset(path, group="sweep", engine="h5netcdf") as sw:
        assert sw["status"].values.tolist() == [0, 0, 0]
        before = np.isnan(sw["dte_rms_um"].values)
        assert before.sum() == 1 and np.isfinite(sw["dte_rms"].values).all()
        np.testing.assert_allclose(sw["dte_rms_um"].values[~before],
                                   (sw["dte_rms"] * sw["scale_length_um"]).values[~before], rtol=1e-12)

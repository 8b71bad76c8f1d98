"""``bevelsweep attractors`` and its file: the command line, info, plot, export and the documented layout.

The single-DOF backlash oscillator keeps every run short (tests/test_along.py checks the physics).
"""

import json
import re

import h5py
import numpy as np
import pytest

from bevelsweep.commands.attractors import summary, summary_lines
from bevelsweep.config import load_config
from bevelsweep.io.along import attractors_tables, read_along
from bevelsweep.io.kinds import KINDS
from bevelsweep.plotting import plot_file
from bevelsweep.sweeps.along import run_along

from helpers import bevelsweep
from test_hdf5_doc import DOC, datasets, documented

SETS = ["model.dofs=torsional", "model.stiffness=constant", "parameters.F=0.1", "parameters.epsilon=0.06",
        "parameters.zeta=0.05", "integration.transient_mode=converged", "lyapunov.enabled=false",
        "attractors.values=[0.6, 0.8, 0.82]", "attractors.starts=6"]
B_UM, K_N_PER_M = 40.0, 1.0e8  # the physical scales of the `small` run: they set units, not the dynamics
PHYSICAL = [f"physical.length_scale_um={B_UM}", f"physical.mesh_stiffness_N_per_m={K_N_PER_M}"]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    path = tmp_path_factory.mktemp("cmd") / "small.h5"
    run_along(load_config(None, [*SETS, *PHYSICAL]), path=path, jobs=1, progress=False)
    return path


def test_every_dataset_is_documented(small):
    tables = documented(DOC.read_text(encoding="utf-8"))
    patterns = [re.compile(p + r"\Z") for p in tables["Attractors files"]]
    found = datasets(small)
    assert found and [d for d in found if not any(p.match(d) for p in patterns)] == []
    with h5py.File(small, "r") as f:
        assert f.attrs["kind"] == "attractors" and f.attrs["complete"]


def test_info_lists_the_identities_and_where_they_coexist(small):
    d = summary(small)
    assert d["complete"] and d["done"] == 3 and d["starts"] == 6
    assert [c["from"] for c in d["coexistence"]] == [0.6] and d["coexistence"][0]["identities"] == [0, 1]
    lines = summary_lines(d)
    assert "  coexistence (two or more attractors):" in lines
    assert any(line.strip().startswith("omega = 0.6 (1 value): 0 + 1") for line in lines)
    json.dumps({k: v for k, v in d.items()})  # plain data


def test_physical_outputs_are_the_dimensionless_ones_in_the_config_s_units(small):
    """b is the given length unit and the force unit m_e b omega_n^2 is k b (omega_n^2 = k / m_e): 40 um and
    4000 N, from the configuration's numbers alone; the file, info and export carry the outputs in those units."""
    force_unit = K_N_PER_M * B_UM * 1e-6
    with h5py.File(small, "r") as f:
        fd = f["found"]
        for name, output, unit, scale in (("dte_rms_um", "dte_rms", "um", B_UM), ("dte_pp_um", "dte_pp", "um", B_UM),
                                          ("force_rms_N", "force_rms", "N", force_unit),
                                          ("force_mean_N", "force_mean", "N", force_unit)):
            assert fd[name].attrs["units"] == unit and np.isfinite(fd[output][:]).all()
            np.testing.assert_allclose(fd[name][:], fd[output][:] * scale, rtol=1e-12)
        np.testing.assert_allclose(f["along/scale_force_N"][:], force_unit, rtol=1e-12)
        assert f["along/scale_length_um"].attrs["units"] == "um"
        rows = {k: fd[k][:] for k in ("value_index", "force_mean_N", "dte_rms_um")}
    # the mean mesh force is the static load F = 0.1 in force units whatever the motion: 400 N
    np.testing.assert_allclose(rows["force_mean_N"], 0.1 * force_unit, rtol=0.02)
    d = summary(small)
    first = d["per_value"][0]["attractors"][0]
    assert d["physical"] and first["dte_rms_um"] == pytest.approx(rows["dte_rms_um"][0], rel=1e-12)
    assert f"({first['dte_rms_um']:.3g} µm, {first['force_rms_N']:.4g} N)" in "\n".join(summary_lines(d))
    table = attractors_tables(small, sections=False)["attractors"]
    np.testing.assert_array_equal(table["force_mean_N"], rows["force_mean_N"])
    assert set(table) >= {"dte_rms_um", "dte_pp_um", "force_rms_N", "scale_length_um", "scale_force_N"}


def test_plot_draws_one_figure_and_export_writes_the_tables(small, tmp_path):
    (png,) = plot_file(small, tmp_path / "plots")
    assert png.name == "attractors.png" and png.stat().st_size > 10_000
    tables = attractors_tables(small)
    af = read_along(small)
    rows = tables["attractors"]
    assert len(rows["identity"]) == af.found["row"].size == tables["values"]["attractors"].sum()
    assert np.allclose(np.bincount(rows["value_index"], weights=rows["fraction"]), 1.0)
    assert KINDS["attractors"].tables.resolve() is attractors_tables


def test_ctrl_c_keeps_the_finished_values_the_same_command_resumes_bad_input_is_refused(tmp_path):
    """SIGINT once the file shows a finished value: exit 130, one line naming the file, the values kept; the same
    command then runs only the others (--json), and once more nothing; bad input is one line, exit 2."""
    import os
    import signal

    from helpers import output_of, start_bevelsweep, wait_until

    path = tmp_path / "stopped.h5"
    args = ["attractors", *[a for s in SETS[:-2] for a in ("--set", s)], "--set", "attractors.start=0.5",
            "--set", "attractors.stop=0.8", "--set", "attractors.points=12", "--set", "attractors.starts=4",
            "-o", path, "--no-progress", "-j", "1"]
    proc = start_bevelsweep(*args, logs=tmp_path / "run")
    assert wait_until(path.exists, 120), output_of(tmp_path / "run")
    os.kill(proc.pid, signal.SIGINT)
    assert proc.wait(60) == 130
    err = output_of(tmp_path / "run")[1].strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and "resume" in err[0], err
    kept = int(read_along(path).done.sum())
    assert 1 <= kept < 12 and not read_along(path).complete
    again = bevelsweep(*args, "--json")
    assert again.returncode == 0, again.stderr
    report = json.loads(again.stdout)
    assert report["resumed"] == kept and report["complete"] and report["values"] == 12
    sets = [a for a in args[1:args.index("-o")] if a != "--set"]
    assert run_along(load_config(None, sets), path=path, progress=False).resumed == 12  # nothing left to run
    from click.testing import CliRunner

    from bevelsweep.cli import main

    bad = CliRunner().invoke(main, ["attractors", "--set", "attractors.low=[1]", "-o", str(tmp_path / "bad.h5")])
    assert bad.exit_code == 2 and bad.output.strip().splitlines() == [
        "Error: --set: [attractors] low = [1.0]: must hold one entry per variable (2: x_n, dx_n)"]
    assert not (tmp_path / "bad.h5").exists()

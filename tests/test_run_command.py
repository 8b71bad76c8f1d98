"""The commands ``run``, ``orbit`` and ``info``: their library bodies and their command-line wiring."""

import os

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from bevelsweep.cli import main
from bevelsweep.commands.info import info, label_intervals
from bevelsweep.commands.orbit import orbit
from bevelsweep.commands.run import run
from bevelsweep.io.read import read_sweep
from helpers import bevelsweep, cli
from helpers import FAST, TINY, TORSIONAL, assert_same_file, tiny

SETS = [arg for o in (*FAST, *TORSIONAL, *TINY) for arg in ("--set", o)]


def _lines(fn, *args, **kw):
    out = []
    fn(*args, echo=out.append, **kw)
    return out


# --- the command bodies --------------------------------------------------------------------------

def test_run_prints_one_summary_line(tmp_path):
    lines = _lines(run, tiny(), output=tmp_path / "r.h5", jobs=1, progress=False)
    assert len(lines) == 1
    assert lines[0].startswith(f"{tmp_path / 'r.h5'}: 8/8 points: ") and "no failures" in lines[0]
    again = _lines(run, tiny(), output=tmp_path / "r.h5", jobs=1, progress=False)
    assert again[0].endswith("3 of 3 chunks were already done")


def test_run_writes_the_config_stem_by_default(tmp_path, monkeypatch, write_config):
    monkeypatch.chdir(tmp_path)
    from bevelsweep.config import load_config

    cfg = load_config(write_config("[sweep]\npoints = 3\nchunks = 1\n", "omega3.toml"), [*FAST, *TORSIONAL])
    _lines(run, cfg, jobs=1, progress=False)
    assert (tmp_path / "omega3.h5").exists()


def test_label_intervals():
    value = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
    label = np.array(["1-0-0", "1-0-0", "chaotic", "chaotic", "1-0-0", "1-0-0"], dtype=object)
    done = np.array([True, True, True, True, False, True])
    assert label_intervals(value, label, done) == [
        ("1-0-0", 0.5, 0.6, 2), ("chaotic", 0.7, 0.8, 2), ("1-0-0", 1.0, 1.0, 1)]


def test_info_of_a_sweep(tmp_path):
    cfg = tiny("sweep.direction=both", "sweep.points=4", "sweep.chunks=2", "sweep.continuation=false")
    run_lines = _lines(run, cfg, output=tmp_path / "b.h5", jobs=1, progress=False)
    text = "\n".join(_lines(info, tmp_path / "b.h5"))
    f = read_sweep(tmp_path / "b.h5", sections=False)
    assert f"{tmp_path / 'b.h5'}: bevelsweep sweep file" in text and "complete" in text
    assert "swept: omega from 0.8 to 2 (4 points), direction both, continuation off, 4 chunks" in text
    assert "model: torsional, constant stiffness" in text
    assert "points done: 8 / 8 (4 / 4 chunks)" in text and "status: 8 ok" in text
    assert "labels (up):" in text and "labels (down):" in text
    # the interval lines add up to the points of each direction
    counts = [int(line.rsplit("(", 1)[1].split()[0]) for line in text.splitlines() if line.startswith("    ")]
    assert sum(counts) == 8
    first = f.label[0]
    assert f"    {first}: 0.8" in text
    assert run_lines[0].split(": ", 1)[1].startswith("8/8 points")


def test_info_of_a_partial_file_and_a_failure(tmp_path):
    cfg = tiny("sweep.parameter=epsilon", "integration.divergence=50", "sweep.values=[0.1, 1000.0, 0.1, 0.2]",
               "sweep.chunks=2")

    class Stop(Exception):
        pass

    def stop(index):
        raise Stop

    from bevelsweep.sweeps.run import run_sweep

    with pytest.raises(Stop):
        run_sweep(cfg, path=tmp_path / "p.h5", jobs=1, progress=False, on_chunk=stop)
    text = "\n".join(_lines(info, tmp_path / "p.h5"))
    assert "incomplete (run the same command again to resume)" in text
    assert "points done: 2 / 4 (1 / 2 chunks)" in text
    assert "unbounded: 1000 (1 point)" in text and "1 diverged" in text
    from bevelsweep.io.output import output_lock

    with output_lock(tmp_path / "p.h5"):  # as a run going on holds it
        first = _lines(info, tmp_path / "p.h5")[0]
    assert f"incomplete (being computed by PID {os.getpid()} on " in first


def test_orbit_summary_and_file(tmp_path):
    cfg = tiny("parameters.omega=0.5")
    lines = _lines(orbit, cfg, output=tmp_path / "o.h5")
    assert lines[0].startswith("omega = 0.5: ") and "TLE" in lines[0]
    assert "recorded 20 mesh periods after 20 transient" in lines[1] and "impacts" in lines[1]
    assert lines[2] == "  status: ok" and lines[-1] == f"  wrote {tmp_path / 'o.h5'}"
    text = "\n".join(_lines(info, tmp_path / "o.h5"))
    assert "bevelsweep orbit file" in text and "trajectory: 1280 samples" in text and "20 stroboscopic" in text


def test_orbit_plot_without_the_plotting_module(tmp_path, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "bevelsweep.plotting.orbit" else real(name, *a))
    lines = _lines(orbit, tiny("parameters.omega=0.5"), plot_dir=tmp_path / "figs")
    assert f"  wrote {tmp_path / 'figs' / 'orbit.h5'}" in lines
    assert lines[-1] == "  no figures: bevelsweep.plotting.orbit is not available in this installation"


# --- the command line -----------------------------------------------------------------------------

def test_cli_run_jobs_1_and_2_and_info(tmp_path):
    runner = CliRunner()
    for jobs in (1, 2):
        done = runner.invoke(main, ["run", *SETS, "-o", str(tmp_path / f"j{jobs}.h5"), "-j", str(jobs),
                                    "--no-progress"])
        assert done.exit_code == 0, done.output
        assert done.output.startswith(f"{tmp_path / f'j{jobs}.h5'}: 8/8 points: ")
    assert_same_file(tmp_path / "j1.h5", tmp_path / "j2.h5")
    shown = runner.invoke(main, ["info", str(tmp_path / "j1.h5")])
    assert shown.exit_code == 0 and "points done: 8 / 8" in shown.output


def test_cli_refuses_another_config_then_overwrites(tmp_path):
    runner = CliRunner()
    out = str(tmp_path / "r.h5")
    assert runner.invoke(main, ["run", *SETS, "-o", out, "-j", "1", "--no-progress"]).exit_code == 0
    refused = runner.invoke(main, ["run", *SETS, "--set", "parameters.F=0.1", "-o", out, "--no-progress"])
    assert refused.exit_code == 2
    assert refused.output == (f"Error: {out} holds a sweep of a different configuration ([parameters] F = 0.14 "
                              "in the file, 0.1 here); use --overwrite to replace it, or -o for another file\n")
    replaced = runner.invoke(main, ["run", *SETS, "--set", "parameters.F=0.1", "-o", out, "-j", "1",
                                    "--no-progress", "--overwrite"])
    assert replaced.exit_code == 0


def test_cli_orbit(tmp_path):
    done = CliRunner().invoke(main, ["orbit", *SETS, "--set", "parameters.omega=0.5", "-o", str(tmp_path / "o.h5")])
    assert done.exit_code == 0 and "omega = 0.5: " in done.output
    with h5py.File(tmp_path / "o.h5", "r") as f:
        assert f.attrs["kind"] == "orbit" and "trajectory" in f


@pytest.mark.parametrize("args, message", [
    (["run", "--set", "sweep.parameter=omgea"], "[sweep] parameter = 'omgea': must be one of"),
    (["run", "--set", "sweep.start=1.0", "--set", "sweep.stop=1.0"], "[sweep] stop = 1.0: must differ from start"),
    (["run", "--set", "sweep.parameter=zeta", "--set", "sweep.start=-1"],
     "[sweep] start = -1.0: must be a number >= 0 (the range of [parameters] zeta)"),
    (["run", "--set", "sweep.points=2", "-j", "0"], "jobs = 0: must be a number of workers >= 1"),
    (["info", "missing.h5"], "missing.h5: no such file"),
])
def test_cli_bad_input_is_one_line(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    done = CliRunner().invoke(main, args)
    assert done.exit_code == 2 and done.output.startswith("Error: ") and message in done.output
    assert done.output.count("\n") == 1 and "Traceback" not in done.output


def test_console_script_errors_and_quiet_run(tmp_path):
    text = tmp_path / "text.h5"
    text.write_text("hello")
    done = bevelsweep("info", text)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.startswith(f"Error: {text} is not a readable HDF5 file") and done.stderr.count("\n") == 1
    out = tmp_path / "q.h5"
    done = bevelsweep("run", *SETS, "-o", out, "-j", "1", "--no-progress")
    assert done.returncode == 0 and done.stderr == ""
    assert done.stdout.startswith(f"{out}: 8/8 points: ") and done.stdout.count("\n") == 1



def test_the_workers_run_the_package_the_command_imported(tmp_path):
    """Run from a folder that holds another ``bevelsweep/`` (a source tree, changed since it was installed), the
    command and its workers import the installed package: the file is the one a run from elsewhere writes.  The
    other package's points would all be labelled "wrong"."""
    import shutil

    import bevelsweep as installed

    other = tmp_path / "tree"
    shutil.copytree(os.path.dirname(installed.__file__), other / "bevelsweep",
                    ignore=shutil.ignore_patterns("__pycache__"))
    chains = other / "bevelsweep" / "sweeps" / "chains.py"
    source = chains.read_text()
    assert "    r.start = code\n" in source
    chains.write_text(source.replace("    r.start = code\n", "    r.start = code\n    r.label = 'wrong'\n"))
    sets = [*SETS, "--set", "sweep.chunks=2", "--no-progress"]
    inside = bevelsweep("run", *sets, "-j", "2", "-o", tmp_path / "inside.h5", cwd=other)
    outside = cli("run", *sets, "-j", "2", "-o", tmp_path / "outside.h5")  # the installed package, as this process
    assert inside.returncode == outside.returncode == 0, inside.stderr + outside.stderr
    assert "wrong" not in set(read_sweep(tmp_path / "inside.h5").label)
    assert_same_file(tmp_path / "outside.h5", tmp_path / "inside.h5")

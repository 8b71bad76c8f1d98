"""The command line in scripts and pipes: ``--json`` on stdout (and nothing else there), people's lines on stderr,
no progress bar when stderr is not a terminal, ``info`` on every kind of file."""

import json
import math

import numpy as np
import pytest

from bevelsweep.io.read import read_sweep

from helpers import FAST, TINY, TORSIONAL, bevelsweep, cli

TINY_SETS = [x for s in (*FAST, *TORSIONAL, *TINY) for x in ("--set", s)]


def _json(done):
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 1, done.stdout  # one object, one line: nothing else on stdout
    return json.loads(lines[0])


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("files")
    run = bevelsweep("run", *TINY_SETS, "-o", d / "s.h5", "-j", "1", "--json")  # a process: its real pipes
    orbit = cli("orbit", *TINY_SETS, "--set", "parameters.omega=0.9", "-o", d / "o.h5", "--json")
    mesh = cli("mesh", "-o", d / "m.h5")
    assert mesh.returncode == 0, mesh.stderr
    return d, run, orbit


def test_run_json_is_the_report_and_the_progress_bar_stays_off_a_pipe(files):
    d, run, _ = files
    report = _json(run)
    f = read_sweep(d / "s.h5", sections=False)
    assert report["file"] == str(d / "s.h5") and report["complete"] is True
    assert report["points"] == report["done"] == f.points == 8
    assert sum(report["motion"].values()) == 8
    assert report["motion"]["periodic"] == int(np.sum(f.motion == 0))
    # stderr is a pipe here: no progress bar, so no carriage returns in a log
    assert "\r" not in run.stderr and "pt/s" not in run.stderr


def test_progress_can_be_asked_for(tmp_path):
    done = cli("run", *TINY_SETS, "-o", tmp_path / "s.h5", "-j", "1", "--progress")
    assert done.returncode == 0, done.stderr
    assert "8/8" in done.stderr and "pt" in done.stderr  # tqdm's bar, on stderr
    assert "\r" not in done.stdout


def test_orbit_json_agrees_with_the_file(files):
    d, _, orbit = files
    data = _json(orbit)
    f = read_sweep(d / "o.h5")
    assert data["label"] == f.label[0] and data["n"] == f.n[0] and data["files"] == [str(d / "o.h5")]
    assert data["recorded_periods"] == f.sections["time"].point.size
    assert data["drive_impacts"] == f.sections["drive"].point.size
    if data["multipliers"]:
        assert math.isclose(math.hypot(*data["multipliers"][0]), f.floquet_modulus[0], rel_tol=1e-12)


@pytest.mark.parametrize("name", ["s.h5", "o.h5", "m.h5"])
def test_info_json_of_every_kind_is_one_object_and_the_text_is_the_same_description(files, name):
    d = files[0]
    data = _json(cli("info", d / name, "--json"))
    text = cli("info", d / name)
    assert text.returncode == 0 and text.stdout.startswith(f"{d / name}: bevelsweep {data['kind']} file")
    assert data["file"] == str(d / name) and isinstance(data["config"], dict)
    if data["kind"] == "sweep":
        runs = data["labels"][0]["runs"]
        assert sum(r["points"] for r in runs) == data["done"] == 8
        for r in runs:
            assert f"    {r['label']}: " in text.stdout
    elif data["kind"] == "orbit":
        assert data["point"]["label"] in text.stdout and data["point"]["sections"]["time"] == 20
    else:
        assert data["kind"] == "mesh" and 1 < data["contact_ratio"] < 2
        assert f"contact ratio {data['contact_ratio']:.5g}" in text.stdout
        assert data["k_min_N_per_m"] < data["k_mean_N_per_m"] < data["k_max_N_per_m"]


def test_info_json_of_a_damaged_code_warns_on_stderr_only(files, tmp_path):
    import shutil

    import h5py

    path = tmp_path / "bad.h5"
    shutil.copy(files[0] / "s.h5", path)
    with h5py.File(path, "r+") as f:
        f["sweep/motion"][0] = 42
    done = cli("info", path, "--json")
    data = _json(done)
    assert data["motion"]["invalid"] == 1 and "42" in done.stderr


def test_shell_completion_offers_the_config_keys(tmp_path):
    import os
    import subprocess

    from helpers import _script

    env = dict(os.environ, COMP_WORDS="bevelsweep run --set sweep.po", COMP_CWORD="3",
               _BEVELSWEEP_COMPLETE="bash_complete")
    done = subprocess.run([_script()], env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["plain,sweep.points="]
    env["COMP_WORDS"] = "bevelsweep orbit --set initial."
    offered = subprocess.run([_script()], env=env, capture_output=True, text=True, timeout=60).stdout.split()
    assert "plain,initial.x_n=" in offered and len(offered) == 14

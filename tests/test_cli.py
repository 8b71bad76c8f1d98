"""The installed ``bevelsweep`` console script: a light start-up, clean errors, and the wiring of its commands."""

import os
import subprocess
import sys
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner

from bevelsweep import __version__
from bevelsweep.cli import main
from bevelsweep.config import load_config

from helpers import FAST, TINY, TORSIONAL, _script, bevelsweep, cli


def test_version():
    done = bevelsweep("--version")  # fast: it imports nothing heavy (below); scripts/bench.py times it
    assert done.returncode == 0 and done.stdout.strip() == f"bevelsweep, version {__version__}"


def test_importing_the_cli_imports_nothing_heavy():
    code = ("import sys, bevelsweep.cli; "
            "print(sorted(m for m in ('numpy', 'numba', 'h5py', 'matplotlib', 'scipy') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_python_dash_m():
    done = subprocess.run([sys.executable, "-m", "bevelsweep", "--version"], capture_output=True, text=True)
    assert done.returncode == 0 and __version__ in done.stdout


def test_bad_key_is_one_clean_line(write_config):
    path = write_config("[parameters]\nomgea = 1.3\n")
    done = bevelsweep("mesh", path)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == f"Error: {path}: [parameters] omgea = 1.3: unknown key (did you mean 'omega'?)\n"


def test_debug_shows_the_traceback(write_config):
    path = write_config("[parameters]\nomgea = 1.3\n")
    done = bevelsweep("--debug", "mesh", path)
    assert done.returncode == 2
    assert "Traceback (most recent call last)" in done.stderr and "ConfigError" in done.stderr
    assert done.stderr.splitlines()[-1].startswith(f"Error: {path}: [parameters] omgea")


def test_bad_override_value():
    done = bevelsweep("mesh", "--set", "sweep.points=0")
    assert (done.returncode, done.stderr) == (2, "Error: --set: [sweep] points = 0: must be an integer >= 1\n")


def test_malformed_override_is_a_usage_error():
    done = bevelsweep("mesh", "--set", "points=3")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert ("Invalid value for '--set': 'points=3' must have the form section.key=value, e.g. sweep.points=200"
            in done.stderr)


def test_missing_config_file(tmp_path):
    path = tmp_path / "absent.toml"
    done = bevelsweep("mesh", path)
    assert (done.returncode, done.stderr) == (2, f"Error: {path}: No such file or directory\n")


def test_mesh_passes_the_config_to_the_library(write_config, monkeypatch):
    from bevelsweep.commands import mesh

    calls = []
    monkeypatch.setattr(mesh, "run", lambda gear, **kwargs: calls.append((gear, kwargs)))
    path = write_config("[gear]\nslices = 7\n")
    sets = ["parameters.mu_d=0.1", "model.friction_signs=as-printed"]
    result = CliRunner().invoke(main, ["mesh", str(path), "--set", sets[0], "--set", sets[1], "-o", "m.h5",
                                       "--plot", "figs", "--json"])
    assert result.exit_code == 0, result.output
    (gear, kwargs), = calls
    cfg = load_config(path, sets)
    assert gear == cfg.gear and gear.slices == 7
    assert kwargs == dict(mu_d=0.1, mu_k=0.05, friction=True, friction_signs="as-printed", output=Path("m.h5"),
                          plot_dir=Path("figs"), as_json=True, config_toml=cfg.to_toml(), echo=click.echo,
                          overwrite=False, protect=(path,))


def test_a_lost_worker_is_one_line_and_exit_status_1(tmp_path, monkeypatch):
    from bevelsweep.errors import WorkerLost
    from bevelsweep.sweeps import run as sweep_run

    def dies(cfg, **kwargs):
        kwargs["path"].write_bytes(b"")  # the file with the points finished before
        raise WorkerLost("a worker process died (The exit codes of the workers are {SIGKILL(-9)}): killed, "
                         "out of memory, or a crash")

    monkeypatch.setattr(sweep_run, "run_sweep", dies)
    result = CliRunner().invoke(main, ["run", "-o", str(tmp_path / "x.h5")])
    assert result.exit_code == 1
    assert result.output.strip().splitlines() == [
        "Error: a worker process died (The exit codes of the workers are {SIGKILL(-9)}): killed, out of memory, "
        f"or a crash; the points finished so far are in {tmp_path / 'x.h5'}: run the same command again to resume"]


def _cli_sweep(tmp_path):
    out = tmp_path / "s.h5"
    done = cli("run", "-o", out, "--no-progress", "-j", "1", *[a for s in (*FAST, *TORSIONAL, *TINY)
                                                              for a in ("--set", s)])
    assert done.returncode == 0, done.stderr
    return out


def test_a_reader_that_closes_the_pipe_early_ends_info_quietly(tmp_path):
    """``bevelsweep info f.h5 | head -3``: no "Broken pipe" error, exit status 0."""
    reader_gone = subprocess.Popen([_script(), "info", str(_cli_sweep(tmp_path))], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
    reader_gone.stdout.close()  # before the command writes its first line: every write fails with EPIPE
    err = reader_gone.stderr.read()
    assert (reader_gone.wait(), err) == (0, "")


def test_debug_after_the_command_name(write_config):
    path = write_config("[parameters]\nomgea = 1.3\n")
    done = bevelsweep("mesh", path, "--debug")
    assert done.returncode == 2
    assert "Traceback (most recent call last)" in done.stderr and "ConfigError" in done.stderr
    assert "--debug" in bevelsweep("info", "--help").stdout


def test_ctrl_c_and_sigterm_raise_in_the_main_thread_and_wait_for_a_step_to_end():
    import os
    import signal

    from bevelsweep.errors import Terminated
    from bevelsweep.runtime.signals import (
        EXIT_INTERRUPTED, EXIT_TERMINATED, deferred, exit_status, stop_line, stop_signals,
    )

    before = signal.getsignal(signal.SIGTERM)
    steps = []
    with pytest.raises(Terminated) as stopped:
        with stop_signals():
            with deferred():
                os.kill(os.getpid(), signal.SIGTERM)
                steps.append("the step ends")  # the signal waits for the end of the step
            steps.append("never")
    assert steps == ["the step ends"] and signal.getsignal(signal.SIGTERM) is before
    stopped.value.add_note("the points finished so far are in x.h5")
    assert stop_line(stopped.value) == "terminated (SIGTERM): the points finished so far are in x.h5"
    assert exit_status(stopped.value) == EXIT_TERMINATED == 143
    with pytest.raises(KeyboardInterrupt) as stopped:
        with stop_signals():
            os.kill(os.getpid(), signal.SIGINT)
    assert stop_line(stopped.value) == "interrupted" and exit_status(stopped.value) == EXIT_INTERRUPTED == 130


@pytest.mark.parametrize("finalizer", ["__del__", "weakref callback"])
def test_a_signal_that_arrives_in_a_finalizer_still_stops_the_command(finalizer):
    """The exception of a signal handled while a finalizer runs (an object's ``__del__``, a weakref callback) is
    dropped by the interpreter ("Exception ignored"); the stop stays asked for, and the next checkpoint (the top of
    a run's loop, the end of the command) raises it."""
    import gc
    import os
    import signal
    import weakref

    from bevelsweep.errors import Terminated
    from bevelsweep.runtime.signals import checkpoint, stop_requested, stop_signals

    ran = []

    def arrive():  # the signal, and enough bytecodes for its handler to run here, inside the finalizer
        ran.append("the finalizer runs")
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(1000):
            pass

    class Dying:
        def __del__(self):
            if finalizer == "__del__":
                arrive()

    gone = []
    with pytest.raises(Terminated):
        with stop_signals():
            dying = Dying()
            if finalizer == "weakref callback":
                keep = weakref.ref(dying, lambda ref: arrive())  # noqa: F841 (the callback needs the ref alive)
            del dying
            gc.collect()
            assert ran and stop_requested(), "the finalizer did not run, or the stop was forgotten"
            checkpoint()
            gone.append("ran on past the checkpoint")
    assert gone == []


def test_a_stop_that_code_swallows_is_raised_again_where_it_could_not_be_pending():
    """A signal's exception caught by code that swallows everything (``except BaseException: pass``, in a
    library, for a couple of bytecodes) would let the command run on: the next checkpoint, a place the
    exception could not be while it propagates (the top of a run's loop, the end of the command), raises it."""
    import os
    import signal

    from bevelsweep.runtime.signals import stop_signals
    from bevelsweep.errors import Terminated
    from bevelsweep.runtime.signals import checkpoint

    with pytest.raises(Terminated):
        with stop_signals():
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                for _ in range(1000):
                    pass
            except BaseException:  # noqa: B036 (the library code that swallows it)
                pass
            checkpoint()
    checkpoint()  # the stop was raised: nothing is left to raise, in this command or the next


def test_a_run_whose_stop_is_swallowed_stops_before_its_next_piece(tmp_path, monkeypatch):
    """The same inside a sweep (the signal swallowed while the run waits for its workers): the run stops before
    its next piece, and the file resumes to the whole one."""
    import os
    import signal

    from bevelsweep.runtime.signals import stop_signals
    from bevelsweep.errors import Terminated
    from bevelsweep.runtime import pool as pool_module
    from bevelsweep.sweeps.run import run_sweep
    from helpers import assert_same_file, tiny

    waits = []
    real = pool_module.InProcess.wait

    def swallowing(self, futures):
        waits.append(len(futures))
        if len(waits) == 2:
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                for _ in range(1000):
                    pass
            except BaseException:  # noqa: B036
                pass
        return real(self, futures)

    monkeypatch.setattr(pool_module.InProcess, "wait", swallowing)
    cfg = tiny("sweep.chunks=3")
    with pytest.raises(Terminated):
        with stop_signals():
            run_sweep(cfg, path=tmp_path / "cut.h5", jobs=1, progress=False)
    assert len(waits) == 2  # no piece after the one it was waiting for
    monkeypatch.undo()
    run_sweep(cfg, path=tmp_path / "cut.h5", jobs=1, progress=False)
    run_sweep(cfg, path=tmp_path / "whole.h5", jobs=1, progress=False)
    assert_same_file(tmp_path / "whole.h5", tmp_path / "cut.h5")


@pytest.mark.parametrize("command", ["run", "basins"])
def test_a_run_stopped_while_its_options_are_parsed_says_nothing_was_written(tmp_path, monkeypatch, command):
    """A SIGTERM that lands while the command line's options are parsed, before the command itself runs (the group
    has installed the handlers, click makes the command's context), says the same: nothing was written."""
    from bevelsweep.commands import basins as basins_command
    from bevelsweep.commands import run as run_command
    from bevelsweep.errors import Terminated

    def stopped(*args, **kwargs):
        raise Terminated()

    monkeypatch.setattr((run_command if command == "run" else basins_command).command, "make_context", stopped)
    result = CliRunner().invoke(main, [command, "-o", str(tmp_path / "x.h5")])
    assert result.exit_code == 143
    assert result.output.strip().splitlines() == [
        "terminated (SIGTERM): no point was finished, and no file was written"]
    assert not (tmp_path / "x.h5").exists()


@pytest.mark.parametrize("command", ["run", "basins"])
def test_a_run_stopped_while_it_reads_its_configuration_says_nothing_was_written(tmp_path, monkeypatch, command):
    """A SIGTERM that lands before the run begins (here: while the configuration is read) ends with the same one
    line as one before the first piece: what the run left, which is nothing."""
    from bevelsweep.commands import basins as basins_command
    from bevelsweep.commands import run as run_command
    from bevelsweep.errors import Terminated

    def stopped(config, overrides):
        raise Terminated()

    monkeypatch.setattr(run_command if command == "run" else basins_command, "load", stopped)
    result = CliRunner().invoke(main, [command, "-o", str(tmp_path / "x.h5")])
    assert result.exit_code == 143
    assert result.output.strip().splitlines() == [
        "terminated (SIGTERM): no point was finished, and no file was written"]


def test_the_orbit_summary_gives_the_exponent_with_its_uncertainty():
    """"quasi-periodic, TLE 0.0031 ± 0.0022": an exponent below the chaos threshold beside a label that is not
    periodic reads as the estimate it is; a periodic orbit's exponent (a Floquet exponent) has no ± part."""
    from bevelsweep.analysis.result import PointResult  # noqa: F401  (the fields the summary reads)
    from bevelsweep.commands.options import tle_text

    assert tle_text(0.0031329, 0.0022) == "0.003133 ± 0.0022"
    assert tle_text(-0.0161009, 0.0) == "-0.0161009"
    assert tle_text(float("nan"), 0.1) == "not computed"
    out = cli("orbit", "--set", "integration.transient_mode=fixed", "--set", "integration.transient_periods=50",
              "--set", "integration.record_periods=100", "--json")
    assert out.returncode == 0, out.stderr
    import json

    point = json.loads(out.stdout)
    text = cli("orbit", "--set", "integration.transient_mode=fixed", "--set", "integration.transient_periods=50",
               "--set", "integration.record_periods=100")
    first = text.stdout.splitlines()[0]
    assert first.endswith(f"TLE {tle_text(point['tle'], point['tle_error'])}"), (first, point)


@pytest.mark.parametrize("option, values", [("--xlim", ("nan", "nan")), ("--xlim", ("-inf", "inf")),
                                            ("--ylim", ("nan", "1")), ("--xlim", ("1", "1"))])
def test_axis_limits_are_two_finite_numbers_low_below_high(tmp_path, option, values):
    """NaN or infinite limits reached matplotlib as a traceback, and equal limits as a warning: one line, exit 2,
    before any file is read."""
    out = cli("plot", tmp_path / "absent.h5", "-o", tmp_path / "p", option, *values)
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert "must be two finite numbers, LOW < HIGH" in out.stderr and not (tmp_path / "p").exists()


def test_the_progress_bar_has_a_width_where_the_terminal_reports_none(monkeypatch):
    """`script` reports a terminal of 0 columns: a bar that follows it is 0 wide; it then takes 80."""
    import os
    from types import SimpleNamespace

    from bevelsweep.sweeps import run as sweep_run

    monkeypatch.setattr(os, "get_terminal_size", lambda fd=None: SimpleNamespace(columns=0, lines=0))
    assert sweep_run.bar_width() == {"ncols": sweep_run.FALLBACK_COLUMNS}
    monkeypatch.setattr(os, "get_terminal_size", lambda fd=None: SimpleNamespace(columns=120, lines=40))
    assert sweep_run.bar_width() == {"dynamic_ncols": True}

    def no_terminal(fd=None):
        raise OSError("not a terminal")

    monkeypatch.setattr(os, "get_terminal_size", no_terminal)
    assert sweep_run.bar_width() == {"dynamic_ncols": True}


def test_info_of_an_orbit_gives_the_orbit_s_own_record(tmp_path):
    """An orbit of 40 recorded periods was listed with the sweep's "12 recorded when settled, 600 when not"."""
    sets = ["--set", "integration.transient_mode=fixed", "--set", "integration.transient_periods=30",
            "--set", "integration.record_periods=40"]
    assert cli("orbit", *sets, "-o", tmp_path / "o.h5").returncode == 0
    info = cli("info", tmp_path / "o.h5")
    assert "  integration: 30 transient, 40 recorded periods, " in info.stdout, info.stdout
    assert "when settled" not in info.stdout


def _fake_cache(folder, mtime=None):
    """Index files named as numba names those of the kernels' entry points, in ``folder``."""
    from bevelsweep.runtime.coldstart import ENTRY_POINTS

    folder.mkdir(parents=True, exist_ok=True)
    for entry in ENTRY_POINTS:
        index = folder / f"{entry}-10.py{sys.version_info.major}{sys.version_info.minor}.nbi"
        index.write_bytes(b"")
        if mtime is not None:
            os.utime(index, (mtime, mtime))


def test_a_cold_cache_is_told_from_the_index_files_of_the_kernels(tmp_path):
    """No index, or one older than the kernel sources (numba compiles again), is cold; a fresh one is warm."""
    from bevelsweep.runtime.coldstart import ENTRY_POINTS, cold_kernels

    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    assert cold_kernels(env) == list(ENTRY_POINTS)
    _fake_cache(tmp_path / "numba" / "dynamics_0123abcd", mtime=1.0)  # numba's subfolder of a source folder
    assert cold_kernels(env) == list(ENTRY_POINTS)
    _fake_cache(tmp_path / "numba" / "dynamics_0123abcd")
    assert cold_kernels(env) == []


def test_the_first_run_says_once_that_the_kernels_compile(tmp_path, monkeypatch):
    """A cold cache: one note on stderr, before the points; a warm one: none."""
    from bevelsweep.runtime.coldstart import NOTE

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cold"))  # what the note reads (numba is loaded already)
    args = ["run", *[a for s in (*FAST, *TORSIONAL, "sweep.points=2", "sweep.chunks=1") for a in ("--set", s)],
            "-j", "1", "--no-progress"]
    cold = CliRunner().invoke(main, [*args, "-o", str(tmp_path / "a.h5")])
    assert cold.exit_code == 0, cold.output
    assert cold.stderr.count(NOTE) == 1 and cold.stderr.splitlines()[0] == f"note: {NOTE}"
    _fake_cache(tmp_path / "cold" / "dynamics_0123abcd")
    warm = CliRunner().invoke(main, [*args, "-o", str(tmp_path / "b.h5")])
    assert warm.exit_code == 0 and NOTE not in warm.stderr


def test_a_pool_compiles_a_cold_cache_once_before_its_workers_start(monkeypatch):
    """Two workers would each compile; the process that starts them compiles once, and they load."""
    from bevelsweep.analysis import point
    from bevelsweep.runtime import coldstart

    compiled, notes = [], []
    monkeypatch.setattr(coldstart, "cold_kernels", lambda environ=None: ["integrator.run_periods"])
    monkeypatch.setattr(point, "simulate_point", lambda cfg: compiled.append(cfg.integration.record_periods))
    assert coldstart.prepare_kernels(notes.append, 2) and compiled == [1] and notes == [coldstart.NOTE]
    assert coldstart.prepare_kernels(notes.append, 1) and compiled == [1]  # one worker compiles at its first point
    monkeypatch.setattr(coldstart, "cold_kernels", lambda environ=None: [])
    assert not coldstart.prepare_kernels(notes.append, 2) and len(notes) == 2


def test_a_library_warning_is_one_line(tmp_path, monkeypatch):
    """dask's "port in use" came as four lines (the message, then Python's file, line and source)."""
    import warnings

    from bevelsweep.commands import info as info_command

    def warns(path, warn=print):
        warnings.warn("Port 8787 is already in use.\nPerhaps you already have a cluster running?", UserWarning)
        return {"kind": "mesh"}

    monkeypatch.setattr(info_command, "describe", warns)
    monkeypatch.setattr(info_command, "text_lines", lambda d: ["ok"])
    done = CliRunner().invoke(main, ["info", str(tmp_path / "x.h5")])
    assert done.exit_code == 0 and done.stdout == "ok\n"
    assert done.stderr.splitlines() == ["warning: Port 8787 is already in use. Perhaps you already have a cluster "
                                        "running?"]


def test_info_of_a_basin_map_gives_each_exponent_with_its_uncertainty(tmp_path):
    from bevelsweep.commands.info import describe, text_lines
    from bevelsweep.commands.options import tle_text
    from bevelsweep.io.read import read_sweep
    from bevelsweep.sweeps.basins import run_basins

    sets = [*TORSIONAL, *FAST, "parameters.F=0.1", "parameters.epsilon=0.06", "parameters.omega=0.7",
            "lyapunov.enabled=false", "basins.points=[3, 2]", "basins.chunks=1"]
    run_basins(load_config(None, sets), path=tmp_path / "b.h5", jobs=1, progress=False)
    d = describe(tmp_path / "b.h5", warn=print)
    table = read_sweep(tmp_path / "b.h5", sections=False, what="basins")
    first = [int(np.flatnonzero(table.label == a["label"])[0]) for a in d["attractors"]]
    np.testing.assert_array_equal([a["tle_error"] for a in d["attractors"]], table.tle_error[first])
    lines = text_lines(d)
    for a in d["attractors"]:
        line = next(x for x in lines if x.startswith(f"    {a['id']}: "))
        if np.isnan(a["tle"]):
            assert "TLE" not in line
        else:
            assert f"TLE {tle_text(a['tle'], a['tle_error']) if a['tle_error'] > 0 else format(a['tle'], '.4g')}," \
                in line


def test_info_of_a_converged_orbit_gives_the_transient_it_ran(tmp_path):
    """A converged transient stops when the motion settles: the orbit's own count, not the sweep's bound."""
    from bevelsweep.analysis.point import mesh_tables, simulate_point
    from bevelsweep.commands.info import describe, text_lines
    from bevelsweep.io.orbit import write_orbit

    cfg = load_config(None, [*TORSIONAL, "parameters.omega=0.7", "lyapunov.enabled=false",
                             "integration.max_transient_periods=300"])
    result = simulate_point(cfg, trajectory=True)
    assert 0 < result.transient < 300  # settled before the bound
    write_orbit(tmp_path / "o.h5", cfg, result, value=0.7, tables=mesh_tables(cfg))
    line = next(x for x in text_lines(describe(tmp_path / "o.h5")) if x.startswith("  integration: "))
    assert line.startswith(f"  integration: {result.transient} transient (converged mode, at most 300), "
                           f"{result.strobe.shape[0]} recorded periods, "), line


def test_info_lists_a_branch_s_special_points_in_parameter_order(monkeypatch):
    """As `continue` prints them: a branch that turns at a fold holds them in arclength order, not in omega's."""
    from bevelsweep.commands import info as info_command
    from bevelsweep.io import branch as branch_io

    kinds = np.array(["start", "fold", "period-doubling", "end"])
    omega = np.array([0.8, 1.3, 1.1, 0.9])  # up to the fold at 1.3, then back down through a doubling at 1.1
    special = {"kind": kinds, "omega": omega, "multiplier_real": np.full(4, np.nan),
               "multiplier_imag": np.full(4, np.nan), "bracket": np.full(4, 1e-6), "note": np.array([""] * 4)}
    br = branch_io.BranchData(name="0", period=1, origin="the start", stops={"up": "fold"},
                              data={"omega": np.array([0.8, 1.3, 0.9]), "stable": np.array([1, 0, 0])},
                              special=special)
    fake = branch_io.BranchFile(path=Path("b.h5"), version="x", parameter="omega", config_toml="", config=None,
                                config_error="not loaded", start="s", sweep_file="", branches=[br])
    monkeypatch.setattr(branch_io, "read_branch", lambda path: fake)
    d = info_command._branch("b.h5")
    assert [sp["value"] for sp in d["branches"][0]["special"]] == sorted(omega)
    shown = [line.split()[0] for line in info_command.branch_lines(d) if line.startswith("    ") and "omega =" in line]
    assert shown == ["period-doubling", "fold"]

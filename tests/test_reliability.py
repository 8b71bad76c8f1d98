"""A run stopped at any moment: no process left behind, nothing finished lost, the resumed file the same.

The main process of ``bevelsweep run -j 2`` is killed (SIGKILL) or terminated (SIGTERM) while its workers
start, after its first piece is on disk, and half-way; its whole process group gets SIGTERM or SIGINT after
the first piece and while the workers load the kernels; then, after a short grace period, no
process of its process group may be alive and none of its semaphores left, and the same sweep resumed gives
the file of an uninterrupted run.
"""

import json
import os
import signal
import socket
import subprocess
import sys

import pytest

from bevelsweep.config import load_config
from bevelsweep.errors import Fault, WorkerLost
from bevelsweep.io.parts import parts_dir
from bevelsweep.sweeps.plan import plan_of
from bevelsweep.sweeps.run import run_sweep
from helpers import (
    RELIABILITY, assert_same_file, group_processes, output_of, semaphores_of, start_bevelsweep, tiny, wait_until,
)

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

KILL_SWEEP = ["integration.record_periods=20",
              "sweep.start=0.8", "sweep.stop=2.0", "sweep.points=48", "sweep.chunks=16"]
ROWS = 48
GRACE_S = 10  # the longest wait for the processes of a stopped run to go (they go at once; a loaded machine is slow)


def _rows_on_disk(path):
    """Rows in the part files of ``path`` (from their names: no file is opened)."""
    done = 0
    for part in parts_dir(path).glob("rows_*_*.h5"):
        start, stop = (int(x) for x in part.stem.split("_")[1:])
        done += stop - start
    return done


def _loading(pid, path):
    """A worker is loading the kernels (numpy is in) and no piece is on disk yet."""
    others = [p for p in group_processes(pid) if p != pid]
    return _rows_on_disk(path) == 0 and any(_maps(p, "numpy") for p in others)


def _maps(pid, name):
    try:
        with open(f"/proc/{pid}/maps") as f:
            return name in f.read()
    except OSError:  # ended meanwhile
        return False


MOMENTS = {
    "starting": lambda pid, path: len(group_processes(pid)) > 1,  # the workers are being started
    "loading": _loading,
    "first piece": lambda pid, path: _rows_on_disk(path) > 0,
    "half-way": lambda pid, path: _rows_on_disk(path) >= ROWS // 2,
}


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    path = tmp_path_factory.mktemp("whole") / "whole.h5"
    run_sweep(load_config(None, KILL_SWEEP), path=path, jobs=2, progress=False)
    return path


def _sets():
    return [arg for s in KILL_SWEEP for arg in ("--set", s)]


MAIN_MOMENTS = ("starting", "first piece", "half-way")
STOPS = [(signal.SIGKILL, "main", m) for m in MAIN_MOMENTS] + [(signal.SIGTERM, "main", m) for m in MAIN_MOMENTS] + [
    (signal.SIGTERM, "group", "first piece"),  # systemd, a batch system: every process of the job
    (signal.SIGINT, "group", "first piece"),   # Ctrl-C in a terminal: the whole foreground group
    (signal.SIGTERM, "group", "loading"),      # ... while the workers load the kernels
    (signal.SIGINT, "group", "loading"),
    (signal.SIGINT, "group twice", "first piece"),  # Ctrl-C, and Ctrl-C again while the first one's cleanup runs
]


def test_a_run_that_ends_in_bad_input_leaves_no_process(tmp_path):
    child = start_bevelsweep("run", "--set", "sweep.points=abc", "-o", tmp_path / "x.h5", logs=tmp_path / "run")
    child.wait(timeout=120)
    _, err = output_of(tmp_path / "run")
    assert child.returncode == 2 and err.startswith("Error: ") and len(err.splitlines()) == 1, err
    left = wait_until(lambda: not group_processes(child.pid), GRACE_S) or group_processes(child.pid)
    if left is not True:
        os.killpg(child.pid, signal.SIGKILL)
    assert left is True, f"processes left behind: {left}"


@pytest.mark.slow
@pytest.mark.parametrize("sig, whom, moment", STOPS,
                         ids=[f"{signal.Signals(s).name} to the {w}, {m}" for s, w, m in STOPS])
def test_a_stopped_run_leaves_no_process_and_resumes_to_the_same_file(tmp_path, uninterrupted, sig, whom, moment):
    path = tmp_path / "cut.h5"
    child = start_bevelsweep("run", *_sets(), "-o", path, "-j", "2", "--no-progress", logs=tmp_path / "run")
    try:
        reached = wait_until(lambda: MOMENTS[moment](child.pid, path) or child.poll() is not None, 120)
        assert reached and child.poll() is None, "the run ended before the moment: make the sweep longer"
        locked = (tmp_path / "cut.h5.lock").exists()
        if whom == "main":
            os.kill(child.pid, sig)  # the main process only, as the OOM killer or `kill PID` does
        else:
            os.killpg(child.pid, sig)
        if whom == "group twice":
            os.killpg(child.pid, sig)
        child.wait(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    out, err = output_of(tmp_path / "run")
    left = wait_until(lambda: not group_processes(child.pid), GRACE_S) or group_processes(child.pid)
    RELIABILITY["stops"] += 1
    if left is not True:
        RELIABILITY["orphaned processes"] += len(left)
        os.killpg(child.pid, signal.SIGKILL)  # not to leave them to the next test
    assert left is True, f"processes left behind: {left}"
    assert semaphores_of(child.pid) == []
    _, err = output_of(tmp_path / "run")  # the resource trackers, which unlink what is left, have ended too
    assert "resource_tracker" not in err, err  # unlinking after a killed process is their job, not a leak
    if sig == signal.SIGKILL:
        assert child.returncode == -signal.SIGKILL
    else:
        assert child.returncode == 128 + sig
        assert "Traceback" not in err and len(err.splitlines()) == 1, err
        assert err.startswith("terminated (SIGTERM): " if sig == signal.SIGTERM else "interrupted: ")
        kept = ([f"the points finished so far are in {path}; run the same command again to resume"] if path.exists()
                else ["no point was finished, and no file was written"])  # stopped before its first piece
        assert err.rstrip("\n").endswith(tuple(kept)), err
        assert out == ""
    assert (tmp_path / "cut.h5.lock").exists() == (sig == signal.SIGKILL and locked)  # released, but by a killed run
    notes = []
    run_sweep(load_config(None, KILL_SWEEP), path=path, jobs=2, progress=False, note=notes.append)
    assert_same_file(uninterrupted, path)
    assert not (tmp_path / "cut.h5.lock").exists()
    if sig == signal.SIGKILL and locked:  # the killed run's lock is stale: taken over, and said so
        assert any(n.startswith(f"{path}.lock was left by PID {child.pid} on ") for n in notes), notes


# --- two writers on one file ---------------------------------------------------------------------

def _holder_pid(path):
    from bevelsweep.io.output import lock_path

    try:
        return json.loads(lock_path(path).read_text()).get("pid")
    except (OSError, ValueError):
        return None


@pytest.mark.slow
def test_a_second_run_on_the_same_file_is_refused_at_once_and_the_first_goes_on(tmp_path, uninterrupted):
    path = tmp_path / "one.h5"
    first = start_bevelsweep("run", *_sets(), "-o", path, "-j", "1", "--no-progress", logs=tmp_path / "first")
    seconds = [["run", *_sets(), "-o", path, "-j", "2", "--no-progress"],
               ["run", *_sets(), "-o", path, "--overwrite", "--no-progress"],
               ["orbit", "-o", path, "--overwrite"], ["mesh", "-o", path, "--overwrite"]]
    try:
        assert wait_until(lambda: _holder_pid(path) == first.pid or first.poll() is not None, 120)
        assert first.poll() is None, "the first run ended before the second started: make the sweep longer"
        started = [start_bevelsweep(*command, logs=tmp_path / f"second{i}") for i, command in enumerate(seconds)]
        codes = [second.wait(timeout=120) for second in started]
        still = first.poll() is None  # every second writer was refused while the first still ran: at once
        assert first.wait(timeout=300) == 0
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    for i, code in enumerate(codes):
        out, err = output_of(tmp_path / f"second{i}")
        RELIABILITY["races"] += 1
        RELIABILITY["races lost"] += code != 2 or not still
        assert code == 2 and out == "" and "Traceback" not in err
        assert err == (f"Error: {path} is in use by PID {first.pid} on {socket.gethostname()} (bevelsweep "
                       f"{' '.join(map(str, first.args[1:]))}, since {err.split(', since ')[1].split(')')[0]}): one "
                       "file takes one writer; wait for that run to end or stop it, or choose another output file\n")
    assert still, "a second writer was not refused before the first run ended"
    out, err = output_of(tmp_path / "first")
    assert err == "" and out.startswith(f"{path}: {ROWS}/{ROWS} points")
    assert_same_file(uninterrupted, path)
    assert not (tmp_path / "one.h5.lock").exists() and not (tmp_path / "one.h5.parts").exists()


@pytest.mark.slow
def test_two_runs_started_together_one_writes_the_file(tmp_path, uninterrupted):
    path = tmp_path / "two.h5"
    runs = [start_bevelsweep("run", *_sets(), "-o", path, "-j", "1", "--no-progress", logs=tmp_path / f"run{i}")
            for i in range(2)]
    codes = sorted(run.wait(timeout=300) for run in runs)
    errors = [output_of(tmp_path / f"run{i}")[1] for i in range(2)]
    RELIABILITY["races"] += 1
    RELIABILITY["races lost"] += codes not in ([0, 2], [0, 0])
    assert all("Traceback" not in e for e in errors)
    # one took the lock; the other was refused at once, or (started after the first had finished) found it done
    assert codes == [0, 2] and any("is in use by PID" in e for e in errors) or codes == [0, 0]
    assert_same_file(uninterrupted, path)


# --- a dask cluster that fails: one line, never a hang -------------------------------------------------

def _dask_process(tmp_path, *args):
    """A process of the ``dask`` command (its own session), its output in files of ``tmp_path``."""
    exe = os.path.join(os.path.dirname(sys.executable), "dask")
    with open(tmp_path / f"{args[0]}.log", "w") as log:
        return subprocess.Popen([exe, *map(str, args)], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def _end(*children):
    for child in children:
        if child.poll() is None:
            child.kill()
        child.wait(timeout=60)


def test_a_scheduler_address_where_an_http_server_listens_fails_in_one_line(tmp_path, monkeypatch):
    """The client's own handshake waits for ever on a server that accepts and says nothing; the lock goes too."""
    pytest.importorskip("dask.distributed")
    import http.server
    import threading

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    monkeypatch.setenv("BEVELSWEEP_DASK_WAIT_S", "1")
    path = tmp_path / "d.h5"
    try:
        with pytest.raises(Fault, match=r"cannot connect to the dask scheduler tcp://127\.0\.0\.1:\d+: no answer "
                                        r"in 1 s \(BEVELSWEEP_DASK_WAIT_S"):
            run_sweep(tiny(), path=path, backend="dask", jobs=1, progress=False,
                      scheduler=f"tcp://127.0.0.1:{server.server_address[1]}")
    finally:
        server.shutdown()
        server.server_close()
    assert not path.exists() and not (tmp_path / "d.h5.lock").exists()


def test_a_cluster_without_workers_stops_in_one_line(tmp_path, monkeypatch):
    distributed = pytest.importorskip("dask.distributed")
    monkeypatch.setenv("BEVELSWEEP_DASK_WAIT_S", "1")
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        with pytest.raises(WorkerLost, match=r"the dask cluster at tcp://127\.0\.0\.1:\d+ has had no worker for 1 s"):
            run_sweep(tiny(), path=tmp_path / "d.h5", backend="dask", jobs=1, progress=False,
                      scheduler=cluster.scheduler_address)


def test_a_killed_scheduler_is_one_line_that_says_what_was_kept(tmp_path, monkeypatch):
    """The scheduler dies (SIGKILL) once a piece is on disk: exit 1 and one line that says where the points are,
    none of the client's tracebacks of its attempts to reconnect."""
    pytest.importorskip("dask.distributed")
    monkeypatch.setenv("BEVELSWEEP_DASK_WAIT_S", "5")
    info, path = tmp_path / "scheduler.json", tmp_path / "d.h5"
    scheduler = _dask_process(tmp_path, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                              "--scheduler-file", info)
    children = [scheduler]
    try:
        assert wait_until(lambda: info.exists() and info.stat().st_size, 60), (tmp_path / "scheduler.log").read_text()
        address = json.loads(info.read_text())["address"]
        children.append(_dask_process(tmp_path, "worker", address, "--nthreads", "1", "--no-dashboard"))
        log = tmp_path / "worker.log"
        assert wait_until(lambda: "Registered to:" in log.read_text(), 120), log.read_text()
        run = start_bevelsweep("run", *_sets(), "--backend", "dask", "--scheduler", address, "-j", "1",
                               "--no-progress", "-o", path, logs=tmp_path / "run")
        children.append(run)
        assert wait_until(lambda: _rows_on_disk(path) > 0 or run.poll() is not None, 120) and run.poll() is None
        scheduler.kill()
        run.wait(timeout=120)
    finally:
        _end(*children)
    out, err = output_of(tmp_path / "run")
    assert run.returncode == 1 and len(err.splitlines()) == 1 and out == "", err
    assert err.startswith(f"Error: the dask scheduler {address} went away"), err
    assert err.rstrip().endswith(f"the points finished so far are in {path}: run the same command again to resume")
    assert _rows_on_disk(path) > 0


def test_a_sigterm_after_the_sweep_completed_does_not_ask_to_resume(tmp_path):
    """SIGTERM once the file is complete (here as the last chunk is reported): the line says so."""
    from bevelsweep.commands.run import launch
    from bevelsweep.errors import Terminated
    from bevelsweep.io.sweep import is_complete
    from bevelsweep.runtime.signals import stop_line, stop_signals

    cfg, path = tiny(), tmp_path / "s.h5"
    last = len(plan_of(cfg).chunks) - 1

    def terminate(index):
        if index == last:
            os.kill(os.getpid(), signal.SIGTERM)

    with stop_signals(), pytest.raises(Terminated) as stopped:
        launch(None, cfg, output=path, echo=lambda text: None, jobs=1, progress=False, on_chunk=terminate)
    assert is_complete(path)
    assert stop_line(stopped.value) == f"terminated (SIGTERM): {path} is complete: nothing is left to run"


def test_a_stop_during_a_wait_on_the_loky_workers_comes_after_the_wait(monkeypatch):
    """SIGTERM raised in the middle of concurrent.futures' wait can leave a future's lock held; loky's shutdown
    then waits for ever for the thread that needs it (a group SIGTERM once left a run that never ended).  The
    pool's wait defers the stop to the end of one short wait, and raises it there."""
    from types import SimpleNamespace

    from bevelsweep.errors import Terminated
    from bevelsweep.runtime import pool
    from bevelsweep.runtime.signals import stop_signals

    seen = []

    def wait(futures, timeout=None, return_when=None):
        os.kill(os.getpid(), signal.SIGTERM)  # delivered here, while the wait runs
        seen.append(timeout)  # the wait went on
        return SimpleNamespace(done=set())

    monkeypatch.setattr(pool, "wait", wait)
    with stop_signals(), pytest.raises(Terminated):
        pool.Loky.wait(object.__new__(pool.Loky), ["a future"])  # no workers: only the wait is under test
    assert len(seen) == 1 and 0 < seen[0] <= 0.1  # one short wait (the stop waits no longer), then the stop

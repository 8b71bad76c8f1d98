"""The workers of a sweep: this process, a loky process pool, or a dask.distributed cluster.

:func:`workers` yields a pool with one small interface, whatever runs the tasks: ``slots`` (how many
tasks run at once), ``submit(fn, *args)`` (a future), ``wait(futures)`` (the done ones),
``result(future)`` (raising :class:`~bevelsweep.errors.WorkerLost` for a worker that died) and
``abort()``.

A loky worker lives exactly as long as the process that started it (:func:`worker_setup`, its
initializer): it ignores Ctrl-C and SIGTERM, which the main process handles for the whole run (it
stops its workers itself, and a worker never prints a traceback of its own), and on Linux it asks the
kernel with ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` to be killed the moment its parent dies, ``kill -9``
included; elsewhere a thread checks its parent every :data:`PARENT_CHECK_S` seconds (it runs when a
kernel hands the interpreter back, between periods).  With the workers gone, the resource trackers see
their pipes close, remove the semaphores and exit; the loky tracker is started before the first semaphore,
so that none exists that it does not know of.  (The kernel's signal comes when the *thread* that started
the worker ends: loky starts workers from the thread that submits, or from its manager thread, both of
which last as long as the pool; a library caller that runs sweeps from a short-lived thread gets fresh
workers for each run.)

The console script's workers (:func:`own_process`, Linux) are forked from one process that has loaded the
kernels once, multiprocessing's *forkserver* (:mod:`bevelsweep.preload`), started as the command starts
(:func:`prepare_workers`), while this process imports the rest: a worker then costs a fork instead of an
interpreter, numpy, numba and the kernels each (0.35 s of CPU), and loky's resource tracker, which imports
joblib (0.25 s), gives way to multiprocessing's, which does not.  The forkserver is started with SIGINT and
SIGTERM blocked, which its workers inherit, so a Ctrl-C or a SIGTERM sent to the whole process group
reaches the main process only, at whatever moment.  It dies with this process (``PR_SET_PDEATHSIG``), its
workers with it (each asks the same of the forkserver, its parent), and :func:`release` stops it.  A
library caller's process keeps loky's own start (the forkserver would import the caller's ``__main__``,
which loky never does).

``jobs`` is counted as joblib does (:func:`count_jobs`), with at most :data:`PER_CORE` loky workers per
core and never more workers than tasks that can run together (``tasks``: a sweep's chunks).
"""

import logging
import os
import pickle
import queue
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Future, wait
from contextlib import contextmanager

from ..errors import BevelsweepError, WorkerLost
from ..interrupts import STOPS, same_mask, uninterrupted

BACKENDS = ("loky", "dask")
CLUSTER_HINT = "pip install bevelsweep[cluster]"  # what a missing dask needs
CONNECT_TIMEOUT = "20s"  # how long to wait for a dask scheduler


WARM_UP = ("model.stiffness=constant", "model.dofs=torsional", "lyapunov.enabled=false",
           "integration.transient_mode=fixed", "integration.transient_periods=0", "integration.record_periods=1")


def warm_up():
    """Import the kernels and load their compiled code (a one-period run of the lumped model, :data:`WARM_UP`): a
    worker's first task, or the forkserver's, before it forks the workers.  Returns that run's result.

    The one period loads every kernel a sweep's point runs (the settling test and the monodromy matrix of a
    converged transient, the tangent map of the TLE), and costs 1 ms: in the converged mode it would not settle,
    and run the 1100 periods of an unsettled point first (50 ms more before the first fork).  What is loaded
    (numba's registries, the kernels: some 100 000 objects) is frozen out of the garbage collector's reach
    (``gc.freeze``): a full collection of a worker took 31 ms, and loky runs one after a worker's first task, and
    one every second when psutil is not installed; frozen, it takes microseconds.
    """
    import gc

    from ..analysis.point import simulate_point
    from ..config import load_config

    result = simulate_point(load_config(None, list(WARM_UP)))
    gc.freeze()
    return result


BLAS_PROBE = "scipy.linalg.cython_blas"  # what numba imports to learn whether np.dot and np.linalg can compile


def skip_blas_probe():
    """Keep numba from importing scipy.linalg in this process: for a process that runs only bevelsweep.

    The first time numba compiles or loads a kernel it imports :data:`BLAS_PROBE` when scipy is installed
    (with it, all of scipy.linalg: 0.15 s of wall time and 0.3 s of CPU per process), to know whether
    ``np.dot`` and ``np.linalg`` can be compiled.  The kernels use neither.  Marking the module as absent
    makes numba's probe fail at once; it also makes ``import scipy.linalg`` fail in this process, which is
    why only the loky workers of a sweep and the console script ask for it, never a library import.  A
    process that has loaded numba's registries already (the probe done) is left as it is.
    """
    if "numba.np.arraymath" not in sys.modules:
        sys.modules.setdefault(BLAS_PROBE, None)


PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h): the signal a process gets when its parent dies
PARENT_CHECK_S = 1.0  # without prctl: how often a worker checks that its parent is alive


def worker_setup(parent):
    """The initializer of every loky worker: ignore Ctrl-C and SIGTERM, die with the process ``parent``, and
    skip numba's BLAS probe (:func:`skip_blas_probe`).

    The worker is killed by the kernel (Linux: ``PR_SET_PDEATHSIG``, which acts even while a numba
    kernel holds the interpreter lock) or exits from a watchdog thread (elsewhere) once ``parent``, the
    process that runs the sweep, is gone.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    skip_blas_probe()
    if not _die_with_parent():
        threading.Thread(target=_watch_parent, args=(parent,), name="bevelsweep-parent-watch", daemon=True).start()
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def forkserver_setup():
    """The set-up of the console script's forkserver (:mod:`bevelsweep.preload`), before it loads anything.

    It is killed with the command's process (``PR_SET_PDEATHSIG``), and its workers with it, each asking
    the same of its parent, the forkserver.  Were the command gone before the request takes effect, the
    forkserver ends anyway as soon as it has loaded the kernels: it has no worker yet, and the pipe it
    watches closed with the command.  The numerical libraries get one thread per worker (set before numpy
    loads), and numba skips its BLAS probe.  SIGINT and SIGTERM are blocked since its start (:func:`_forkserver`).
    """
    _die_with_parent()
    os.environ.update(_ONE_THREAD)
    skip_blas_probe()


def _die_with_parent():
    """Ask the kernel to SIGKILL this process when its parent dies; False where that cannot be asked."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch_parent(parent):
    while os.getppid() == parent:
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


def _start_resource_tracker():
    """Start loky's resource tracker before the executor makes its first semaphore.

    loky starts the tracker when a semaphore registers, after creating it: a ``kill -9`` in the tens of
    milliseconds the tracker takes to start would leave that semaphore in /dev/shm with no one to remove it.
    """
    try:
        from joblib.externals.loky.backend.resource_tracker import ensure_running
    except ImportError:  # another joblib layout: loky starts it itself
        return
    with same_mask():  # it unblocks Ctrl-C and SIGTERM, which the console script may hold (hold_stops)
        ensure_running()


def prepare_workers(jobs):
    """Start what the workers need now if ``jobs`` may ask for more than one (a command, before its imports).

    For the console script (:func:`own_process`) that is the forkserver, which loads the kernels on another
    core while this process imports the rest; elsewhere loky's resource tracker, a process of its own that
    imports joblib (0.3 s of CPU).  Either ends with this process, or at :func:`release`.
    """
    if _FORKSERVER["preload"]:
        if jobs != 1 and _cores() > 1:  # joblib's count (cgroup quotas) is not needed for a maybe: it costs 0.3 s
            _forkserver()
    elif _loky_workers(jobs, None) > 1:
        _start_resource_tracker()


_FORKSERVER = {"preload": None, "pid": None}  # own_process() asks for it; the forkserver this process started


def own_process(preload):
    """This process runs only bevelsweep (the console script): skip numba's BLAS probe (:func:`skip_blas_probe`),
    and on Linux fork the workers from a forkserver that has imported the module ``preload`` (which loads the
    kernels: :mod:`bevelsweep.preload`)."""
    skip_blas_probe()
    _FORKSERVER["preload"] = preload if sys.platform.startswith("linux") and _forkserver_usable() else None


def _forkserver_usable():
    """multiprocessing's forkserver has the private parts used here (its pid, ``_stop``; Python 3.8 to 3.13 at
    least): without them the workers start as loky starts them."""
    try:
        from multiprocessing import forkserver
    except ImportError:
        return False
    server = getattr(forkserver, "_forkserver", None)
    return all(hasattr(server, name) for name in ("_forkserver_pid", "_stop", "ensure_running"))


def _cores():
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _forkserver():
    """multiprocessing's forkserver context, its server started (once) with the preload module and with SIGINT and
    SIGTERM blocked (a process inherits the blocked set through fork and exec; this process gets, when it
    unblocks them, a signal that came meanwhile)."""
    import multiprocessing
    from multiprocessing import forkserver, resource_tracker

    context = multiprocessing.get_context("forkserver")
    server = forkserver._forkserver
    if _FORKSERVER["pid"] is None or server._forkserver_pid != _FORKSERVER["pid"]:
        context.set_forkserver_preload([_FORKSERVER["preload"]])
    with same_mask():
        # the forkserver starts the resource tracker first, in the same way, but then unblocks both signals:
        # started here, it is running already
        resource_tracker.ensure_running()
        signal.pthread_sigmask(signal.SIG_BLOCK, STOPS)
        forkserver.ensure_running()
    _FORKSERVER["pid"] = server._forkserver_pid
    return context


def _stop_forkserver():
    """Kill the forkserver this process started (its workers die with it), and wait for it."""
    from multiprocessing import forkserver

    server = forkserver._forkserver
    pid, _FORKSERVER["pid"] = _FORKSERVER["pid"], None
    if pid is None or server._forkserver_pid != pid:
        return
    try:
        os.kill(pid, signal.SIGKILL)  # it may be loading the kernels still: closing its pipe would wait for that
    except ProcessLookupError:
        pass
    server._stop()  # closes the pipe, reaps it, and forgets it: a next run starts another


class _InProcess:
    """jobs = 1: each task runs at once, in this process."""

    slots = 1
    asked = 1  # the workers asked for (more than slots when there are fewer tasks than that)
    overlaps = False  # a task runs inside submit: nothing runs while results are written

    def submit(self, fn, *args):
        future = Future()
        future.set_result(fn(*args))
        return future

    def wait(self, futures):
        return wait(futures, return_when=FIRST_COMPLETED).done

    @staticmethod
    def done(futures):
        """The ones of ``futures`` that are done now (without waiting)."""
        return [f for f in futures if f.done()]

    def hand_on(self):
        """Let the pool hand the tasks just submitted to its workers before this process goes on (:data:`HAND_ON_S`)."""

    @staticmethod
    def result(future):
        return future.result()

    def abort(self):
        pass

    def close(self):
        pass


def _packed(fn, *args):
    """``fn(*args)`` pickled by the standard pickler, in a loky worker: what loky's own pickler (cloudpickle's, which
    calls back into Python for every object) would send.  A piece's results (150 kB, some 1000 small arrays and
    objects) then reach this process in 4 ms from the worker's return instead of 9-12 ms."""
    return pickle.dumps(fn(*args), protocol=pickle.HIGHEST_PROTOCOL)


class _Loky(_InProcess):
    """A pool of worker processes: joblib's loky executor, kept for the next run."""

    def __init__(self, n):
        from joblib.externals.loky import get_reusable_executor

        self.slots = n
        self.overlaps = True
        forked = bool(_FORKSERVER["preload"])
        if forked:
            context = _forkserver()  # the environment of _ONE_THREAD is set there (bevelsweep.preload)
            options = dict(context=context, initargs=(_FORKSERVER["pid"],))
        else:
            _start_resource_tracker()
            options = dict(env=_ONE_THREAD, initargs=(os.getpid(),))
        with uninterrupted():  # loky's semaphores and queues are made whole, or a stop leaves some in /dev/shm
            self._executor = get_reusable_executor(max_workers=n, timeout=WORKER_IDLE_S, initializer=worker_setup,
                                                   **options)
            # start the workers now, each loading the kernels, while this process prepares the run; forked ones
            # are ready when the forkserver is, and the first task forks them (a fork waits for it)
            if not forked:
                self._warm = [self._executor.submit(warm_up) for _ in range(n)]

    def submit(self, fn, *args):
        with uninterrupted():
            return self._executor.submit(_packed, fn, *args)

    def hand_on(self):
        time.sleep(HAND_ON_S)

    @staticmethod
    def result(future):
        try:
            return pickle.loads(future.result())
        except BrokenExecutor as exc:  # a worker was killed or crashed
            codes = [line.strip().rstrip(".") for line in str(exc).splitlines() if "exit code" in line]
            detail = codes[-1] if codes else type(exc).__name__
            raise WorkerLost(f"a worker process died ({detail}): killed, out of memory, or a crash") from exc

    def abort(self):
        _stop(self._executor, wait=False)


class _Dask:
    """The workers of a dask.distributed cluster (``jobs`` < 0: counted back from its worker threads)."""

    def __init__(self, client, jobs, tasks=None):
        self._client, self._jobs, self._tasks = client, jobs, tasks
        self._futures = []
        self.overlaps = True
        if jobs < 0:
            count_jobs(jobs, self._threads(), "worker threads of the dask cluster")  # refuses a count of none

    def _threads(self):
        return sum(self._client.nthreads().values())

    @property
    def asked(self):
        """The tasks ``jobs`` asks to run at once (read again as workers join or leave)."""
        return self._jobs if self._jobs > 0 else max(1, self._threads() + 1 + self._jobs)

    @property
    def slots(self):
        return self.asked if self._tasks is None else max(1, min(self.asked, self._tasks))

    def submit(self, fn, *args):
        future = self._client.submit(fn, *args, pure=False)
        self._futures.append(future)
        return future

    def wait(self, futures):
        from dask.distributed import wait as dask_wait

        return set(dask_wait(futures, return_when="FIRST_COMPLETED").done)

    done = staticmethod(_InProcess.done)
    hand_on = _Loky.hand_on

    @staticmethod
    def result(future):
        from distributed.scheduler import KilledWorker

        try:
            return future.result()
        except KilledWorker as exc:
            raise WorkerLost(f"a dask worker died running a piece ({exc})") from exc

    def abort(self):
        self._client.cancel(self._futures)

    def close(self):
        self._client.close()


def release():
    """Stop the reusable loky workers now, and the forkserver (a command ends here; a library caller keeps the
    workers for its next run).

    Without it the interpreter's exit joins the executor's threads and stops the workers itself, which
    takes about half a second.
    """
    if "joblib.externals.loky" in sys.modules:
        from joblib.externals.loky.reusable_executor import _executor

        if _executor is not None:
            _stop(_executor, wait=True)
    if _FORKSERVER["pid"] is not None:
        with uninterrupted():
            _stop_forkserver()


def _stop(executor, wait):
    """Kill the workers of a loky executor; the tasks not started are dropped."""
    with uninterrupted():
        # loky's manager thread, shutting down with kill_workers, forgets the tasks not yet handed to a worker
        # but not their ids (a KeyError and a traceback on stderr): take the ids back first
        ids = getattr(executor, "_work_ids", None)
        while ids is not None:
            try:
                ids.get_nowait()
            except queue.Empty:
                break
        executor.shutdown(wait=wait, kill_workers=True)


# The pool's threads (loky's manager and queue feeder, dask's event loop) need the interpreter lock to hand a task to
# a worker, and this process's writes that follow a submit hold it for up to ~10 ms at a time (h5py): a worker
# waited a median 6-7 ms from the submit to the start of its next piece, 1-3 ms with this pause after submitting
HAND_ON_S = 0.002
_ONE_THREAD = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
WORKER_IDLE_S = 300  # an idle loky worker exits after this
PER_CORE = 4  # the most loky workers per core: more only compete for the cores (each holds ~170 MB)


def count_jobs(jobs, available, what="cores"):
    """The number of workers ``jobs`` asks for, out of ``available``: joblib's rule for every backend.

    ``jobs`` >= 1 is that many; -1 is all ``available``, -2 all but one, and so on (``available + 1 + jobs``).

    Raises
    ------
    BevelsweepError
        For 0, or a negative count that leaves no worker.
    """
    if jobs == 0:
        raise BevelsweepError("jobs = 0: must be a number of workers >= 1, or negative (-1: all cores)")
    if jobs > 0:
        return jobs
    n = available + 1 + jobs
    if n < 1:
        raise BevelsweepError(f"--jobs {jobs}: a negative count is counted back from all {available} {what} "
                              f"(-1: all, -2: all but one, as joblib counts), and {jobs} leaves none: use -1 to "
                              f"-{available}, or a number of workers")
    return n


def _loky_workers(jobs, note):
    """How many loky workers ``jobs`` asks for, at most PER_CORE per core."""
    from joblib import cpu_count

    cores = cpu_count()
    n = count_jobs(jobs, cores)
    if n > PER_CORE * cores:
        if note is not None:
            note(f"--jobs {jobs}: starting at most {PER_CORE * cores} workers, {PER_CORE} per core on these "
                 f"{cores} cores (more would only compete for them)")
        n = PER_CORE * cores
    return n


@contextmanager
def workers(backend="loky", jobs=-1, scheduler=None, *, tasks=None, note=None):
    """The workers of a run: this process (jobs = 1), a loky process pool, or a dask.distributed cluster.

    ``backend = "dask"`` connects a ``dask.distributed.Client`` to ``scheduler`` (an address such as
    ``tcp://scheduler-host:8786``; None starts a local cluster).  Yields a pool with ``slots`` (how
    many tasks run at once), ``submit(fn, *args)`` (a future) and ``wait(futures)`` (the done ones).
    An exception inside the block (Ctrl-C included) stops the tasks in flight.

    ``jobs`` counts as joblib does (:func:`count_jobs`); loky starts at most :data:`PER_CORE` workers per
    core (with a ``note``), and neither backend runs more than ``tasks`` at once (the tasks that can run
    together: a sweep's chunks).
    """
    if backend not in BACKENDS:
        raise BevelsweepError(f"unknown backend {backend!r}: must be one of {', '.join(BACKENDS)}")
    if jobs == 0:
        count_jobs(jobs, 1)
    if backend == "loky":
        if scheduler is not None:
            raise BevelsweepError("--scheduler needs --backend dask")
        asked = _loky_workers(jobs, note)
        n = asked if tasks is None else max(1, min(asked, tasks))
        pool = _InProcess() if n == 1 else _Loky(n)  # a stop while it starts: release() stops the workers
        pool.asked = asked
    else:
        try:
            from dask.distributed import Client
        except ImportError:
            raise BevelsweepError(f"the dask backend needs dask.distributed: {CLUSTER_HINT}") from None
        try:
            # a local cluster's workers log only errors: a run stopped by Ctrl-C or SIGTERM is then one line
            client = Client(scheduler, timeout=CONNECT_TIMEOUT) if scheduler else Client(silence_logs=logging.ERROR)
        except (OSError, TimeoutError) as exc:
            raise BevelsweepError(f"cannot connect to the dask scheduler {scheduler}: {exc}") from None
        try:
            pool = _Dask(client, jobs, tasks)
        except BaseException:
            client.close()
            raise
    try:
        yield pool
    except BaseException:
        pool.abort()
        raise
    finally:
        pool.close()


__all__ = ["workers", "release", "warm_up", "worker_setup", "count_jobs", "prepare_workers", "skip_blas_probe",
           "own_process", "forkserver_setup", "BACKENDS", "CLUSTER_HINT", "PER_CORE"]

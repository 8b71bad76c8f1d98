"""The workers of a sweep: this process, a loky process pool, or a dask.distributed cluster.

:func:`workers` yields a pool with one small interface, whatever runs the tasks: ``slots`` (how many
tasks run at once), ``submit(fn, *args)`` (a future), ``wait(futures)`` (the done ones),
``result(future)`` (raising :class:`~bevelsweep.errors.WorkerLost` for a worker that died) and
``abort()``.

A loky worker lives exactly as long as the process that started it (:func:`worker_setup`, its
initializer): it ignores Ctrl-C and SIGTERM, which the main process handles for the whole run (it
stops its workers itself, and a worker never prints a traceback of its own), and on Linux it asks the
kernel with ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` to be killed the moment its parent dies, ``kill -9``
included; elsewhere a thread checks its parent every :data:`PARENT_CHECK_S` seconds.  With the workers
gone, the resource trackers see their pipes close, remove the semaphores and exit.
"""

import os
import queue
import signal
import sys
import threading
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Future, wait
from contextlib import contextmanager

from ..errors import BevelsweepError, WorkerLost
from ..interrupts import uninterrupted

BACKENDS = ("loky", "dask")
CLUSTER_HINT = "pip install bevelsweep[cluster]"  # what a missing dask needs
CONNECT_TIMEOUT = "20s"  # how long to wait for a dask scheduler


def warm_up():
    """Import the kernels and load their compiled code (a one-period run of the lumped model): a worker's first task."""
    from ..analysis.point import simulate_point
    from ..config import load_config

    simulate_point(load_config(None, ["model.stiffness=constant", "model.dofs=torsional", "lyapunov.enabled=false",
                                      "integration.transient_periods=0", "integration.record_periods=1"]))


PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h): the signal a process gets when its parent dies
PARENT_CHECK_S = 1.0  # without prctl: how often a worker checks that its parent is alive


def worker_setup(parent):
    """The initializer of every loky worker: ignore Ctrl-C and SIGTERM, and die with the process ``parent``.

    The worker is killed by the kernel (Linux: ``PR_SET_PDEATHSIG``, which acts even while a numba
    kernel holds the interpreter lock) or exits from a watchdog thread (elsewhere) once ``parent``, the
    process that runs the sweep, is gone.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if not _die_with_parent():
        threading.Thread(target=_watch_parent, args=(parent,), name="bevelsweep-parent-watch", daemon=True).start()
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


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
    import time

    while os.getppid() == parent:
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


class _InProcess:
    """jobs = 1: each task runs at once, in this process."""

    slots = 1
    overlaps = False  # a task runs inside submit: nothing runs while results are written

    def submit(self, fn, *args):
        future = Future()
        future.set_result(fn(*args))
        return future

    def wait(self, futures):
        return wait(futures, return_when=FIRST_COMPLETED).done

    @staticmethod
    def result(future):
        return future.result()

    def abort(self):
        pass

    def close(self):
        pass


class _Loky(_InProcess):
    """A pool of worker processes: joblib's loky executor, kept for the next run."""

    def __init__(self, n):
        from joblib.externals.loky import get_reusable_executor

        self.slots = n
        self.overlaps = True
        with uninterrupted():  # loky's semaphores and queues are made whole, or a stop leaves some in /dev/shm
            self._executor = get_reusable_executor(max_workers=n, timeout=WORKER_IDLE_S, env=_ONE_THREAD,
                                                   initializer=worker_setup, initargs=(os.getpid(),))
            # start the workers now, each loading the kernels, while this process prepares the run
            self._warm = [self._executor.submit(warm_up) for _ in range(n)]

    def submit(self, fn, *args):
        with uninterrupted():
            return self._executor.submit(fn, *args)

    @staticmethod
    def result(future):
        try:
            return future.result()
        except BrokenExecutor as exc:  # a worker was killed or crashed
            codes = [line.strip().rstrip(".") for line in str(exc).splitlines() if "exit code" in line]
            detail = codes[-1] if codes else type(exc).__name__
            raise WorkerLost(f"a worker process died ({detail}): killed, out of memory, or a crash") from exc

    def abort(self):
        _stop(self._executor, wait=False)


class _Dask:
    """The workers of a dask.distributed cluster (``jobs`` < 0: as many tasks as worker threads)."""

    def __init__(self, client, jobs):
        self._client, self._jobs = client, jobs
        self._futures = []
        self.overlaps = True

    @property
    def slots(self):
        if self._jobs > 0:
            return self._jobs
        return max(1, sum(self._client.nthreads().values()))  # read again as workers join or leave

    def submit(self, fn, *args):
        future = self._client.submit(fn, *args, pure=False)
        self._futures.append(future)
        return future

    def wait(self, futures):
        from dask.distributed import wait as dask_wait

        return set(dask_wait(futures, return_when="FIRST_COMPLETED").done)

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
    """Stop the reusable loky workers now (a command ends here; a library caller keeps them for its next run).

    Without it the interpreter's exit joins the executor's threads and stops the workers itself, which
    takes about half a second.
    """
    import sys

    if "joblib.externals.loky" not in sys.modules:
        return
    from joblib.externals.loky.reusable_executor import _executor

    if _executor is not None:
        _stop(_executor, wait=True)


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


_ONE_THREAD = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
WORKER_IDLE_S = 300  # an idle loky worker exits after this


@contextmanager
def workers(backend="loky", jobs=-1, scheduler=None):
    """The workers of a run: this process (jobs = 1), a loky process pool, or a dask.distributed cluster.

    ``backend = "dask"`` connects a ``dask.distributed.Client`` to ``scheduler`` (an address such as
    ``tcp://scheduler-host:8786``; None starts a local cluster).  Yields a pool with ``slots`` (how
    many tasks run at once), ``submit(fn, *args)`` (a future) and ``wait(futures)`` (the done ones).
    An exception inside the block (Ctrl-C included) stops the tasks in flight.
    """
    if backend not in BACKENDS:
        raise BevelsweepError(f"unknown backend {backend!r}: must be one of {', '.join(BACKENDS)}")
    if jobs == 0:
        raise BevelsweepError("jobs = 0: must be a number of workers >= 1, or negative (-1: all cores)")
    if backend == "loky":
        if scheduler is not None:
            raise BevelsweepError("--scheduler needs --backend dask")
        from joblib import effective_n_jobs

        n = effective_n_jobs(jobs)
        pool = _InProcess() if n == 1 else _Loky(n)  # a stop while it starts: release() stops the workers
    else:
        try:
            from dask.distributed import Client
        except ImportError:
            raise BevelsweepError(f"the dask backend needs dask.distributed: {CLUSTER_HINT}") from None
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT) if scheduler else Client()
        except (OSError, TimeoutError) as exc:
            raise BevelsweepError(f"cannot connect to the dask scheduler {scheduler}: {exc}") from None
        pool = _Dask(client, jobs)
    try:
        yield pool
    except BaseException:
        pool.abort()
        raise
    finally:
        pool.close()


__all__ = ["workers", "release", "warm_up", "worker_setup", "BACKENDS", "CLUSTER_HINT"]

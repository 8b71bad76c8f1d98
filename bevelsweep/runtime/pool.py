"""The workers of a run behind one small interface: this process, a loky process pool, or a dask cluster.

:func:`workers` yields a pool with ``slots`` (tasks run at once), ``asked`` (workers asked for), ``submit(fn,
*args)``, ``wait(futures)`` (those done, at least one), ``done(futures)`` (those done now) and ``result(future)``
(:class:`~bevelsweep.errors.WorkerLost` for a worker that died).  Leaving the block by an exception (Ctrl-C
included) kills the workers and the tasks in flight; loky's are otherwise kept for the next run until :func:`release`.
"""

from __future__ import annotations

import logging
import os
import pickle
import time
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, CancelledError, wait
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import BevelsweepError, Fault, WorkerLost
from .signals import blocked, deferred
from .worker import ONE_THREAD, worker_setup

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator
    from concurrent.futures import Future

    from dask.distributed import Client
    from dask.distributed import Future as DaskFuture

BACKENDS = ("loky", "dask")
CLUSTER_HINT = "pip install bevelsweep[cluster]"  # what a missing dask needs
DASK_WAIT_S = 30  # how long to wait for a dask scheduler to answer, or for a worker while the cluster has none
DASK_WAIT_VARIABLE = "BEVELSWEEP_DASK_WAIT_S"  # sets that time, in seconds
POLL_S = 1.0  # how often a wait on a dask cluster looks at its workers
STOP_POLL_S = 0.1  # the longest a Ctrl-C or SIGTERM waits while this process waits for the loky workers
LOCALHOST = "127.0.0.1"  # where a local cluster listens: never on every interface
SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")  # the comm protocols of dask.distributed addresses
WORKER_IDLE_S = 300  # an idle loky worker exits after this
TRACKER_WARNING = "ignore:resource_tracker:UserWarning"  # a tracker's "leaked semaphore objects" at its end
PER_CORE = 4  # the most loky workers per core: more only compete for the cores (each holds ~170 MB)
_EXECUTORS = set()  # the loky executor this process started, for release()


def check_address(address: str) -> None:
    """Refuse, in one line, a ``--scheduler`` that is no dask address ``[scheme://]host:port`` (the comm layer
    turns one into a traceback)."""
    scheme, sep, rest = str(address).rpartition("://")
    host, colon, port = rest.rpartition(":")
    if (sep and scheme not in SCHEMES) or not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise BevelsweepError(f"--scheduler {address!r}: not a dask scheduler address; give [scheme://]host:port, "
                              f"e.g. tcp://scheduler-host:8786 (schemes: {', '.join(SCHEMES)})")


def count_jobs(jobs: int, available: int, what: str = "cores") -> int:
    """The number of workers ``jobs`` asks for out of ``available``, as joblib counts: ``jobs`` >= 1 is that many,
    -1 all, -2 all but one...; BevelsweepError for 0 or a count that leaves none."""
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


@dataclass(eq=False)
class _Task:
    fn: object
    args: tuple


class InProcess:
    """jobs = 1: the tasks run in this process, one at a time, each when it is waited for."""

    slots = asked = 1

    def submit(self, fn: Callable, *args: object) -> _Task:
        return _Task(fn, args)

    def wait(self, futures: list) -> set:
        task = futures[0]
        if not hasattr(task, "value"):
            task.value = task.fn(*task.args)
        return {task}

    def result(self, future: _Task) -> object:
        return future.value

    def done(self, futures: list) -> list:
        return [f for f in futures if hasattr(f, "value")]

    def shutdown(self, abort: bool) -> None:
        pass


def _packed(fn, *args):
    """``fn(*args)`` pickled in a loky worker by the standard pickler: a piece's results (some 1000 small objects)
    travel twice as fast as through loky's own, which calls back into Python for every object."""
    return pickle.dumps(fn(*args), protocol=pickle.HIGHEST_PROTOCOL)


class Loky(InProcess):
    """A pool of worker processes: joblib's reusable loky executor, kept for the next run of this process."""

    def __init__(self, n: int) -> None:
        from multiprocessing import resource_tracker

        from joblib.externals.loky import get_reusable_executor
        from joblib.externals.loky.backend import resource_tracker as loky_tracker

        self.slots = n
        # loky's semaphores and queues are made whole, or a stop leaves some in /dev/shm.  The workers and the
        # threads that start them (the first submit starts them now, while the run prepares) inherit the stops
        # blocked until worker_setup ignores them.  The resource trackers start first: multiprocessing's, which
        # would unblock them as it starts, and loky's, which unlinks loky's semaphores once this process is gone
        # (kill -9 included) and, started by the first semaphore, would leave that one behind a kill meanwhile.
        with deferred():
            with _tracker_quiet():
                resource_tracker.ensure_running()
                loky_tracker.ensure_running()
            with blocked():
                self._executor = get_reusable_executor(max_workers=n, timeout=WORKER_IDLE_S,
                                                       initializer=worker_setup, initargs=(os.getpid(),),
                                                       env=ONE_THREAD)
                self._executor.submit(os.getpid)
            _EXECUTORS.add(self._executor)

    def submit(self, fn: Callable, *args: object) -> Future:
        with deferred():
            return self._executor.submit(_packed, fn, *args)

    def wait(self, futures: list) -> set:
        """The futures of ``futures`` that are done, once one is.  A stop is raised between two short waits,
        never inside one: raised in the middle of concurrent.futures' wait it can leave a future's lock held,
        and then the executor's shutdown waits for ever for the thread that needs that lock."""
        while True:
            with deferred():
                done = wait(futures, timeout=STOP_POLL_S, return_when=FIRST_COMPLETED).done
            if done:
                return done

    def done(self, futures: list) -> list:
        return [f for f in futures if f.done()]

    def result(self, future: Future) -> object:
        try:
            return pickle.loads(future.result())
        except BrokenExecutor as exc:  # a worker was killed or crashed
            codes = [line.strip().rstrip(".") for line in str(exc).splitlines() if "exit code" in line]
            detail = codes[-1] if codes else type(exc).__name__
            raise WorkerLost(f"a worker process died ({detail}): killed, out of memory, or a crash") from exc

    def shutdown(self, abort: bool) -> None:
        if abort:
            _stop(self._executor)


@contextmanager
def _tracker_quiet():
    """The resource trackers started in the block do not warn of "leaked" semaphores: once this process is gone
    (kill -9, a second Ctrl-C during the exit) unlinking what it left is their job, not a leak.  They are
    processes of their own, whose warnings only their environment (``PYTHONWARNINGS``) can filter."""
    before = os.environ.get("PYTHONWARNINGS")
    os.environ["PYTHONWARNINGS"] = ",".join(filter(None, (before, TRACKER_WARNING)))
    try:
        yield
    finally:
        if before is None:
            del os.environ["PYTHONWARNINGS"]
        else:
            os.environ["PYTHONWARNINGS"] = before


def _stop(executor):
    with deferred():
        executor.shutdown(wait=True, kill_workers=True)
        _EXECUTORS.discard(executor)


def release() -> None:
    """Stop the loky workers this process started (a command ends here; a library caller keeps them)."""
    for executor in list(_EXECUTORS):
        _stop(executor)


class Dask:
    """The workers of a dask.distributed cluster (``jobs`` < 0: counted back from its worker threads).

    A cluster that loses its scheduler, or has no worker for ``wait_s`` seconds, is a
    :class:`~bevelsweep.errors.WorkerLost`: a wait on it never hangs.
    """

    def __init__(self, client: Client, jobs: int, tasks: int | None = None, wait_s: float = DASK_WAIT_S) -> None:
        self.client, self._jobs, self._tasks, self._wait_s = client, jobs, tasks, wait_s  # client: dask's Client
        self._futures, self._gone, self._address = [], False, client.scheduler_info()["address"]
        if jobs < 0:
            count_jobs(jobs, self._threads(), "worker threads of the dask cluster")  # refuses a count of none

    def _threads(self):
        return sum(self.client.nthreads().values())

    @property
    def asked(self) -> int:
        """The tasks ``jobs`` asks to run at once (read again as workers join or leave)."""
        return self._jobs if self._jobs > 0 else max(1, self._threads() + 1 + self._jobs)

    @property
    def slots(self) -> int:
        return self.asked if self._tasks is None else max(1, min(self.asked, self._tasks))

    def submit(self, fn: Callable, *args: object) -> DaskFuture:
        future = self.client.submit(fn, *args, pure=False)
        self._futures.append(future)
        return future

    def _lost(self, exc):
        self._gone = True
        return WorkerLost(f"the dask scheduler {self._address} went away ({type(exc).__name__})")

    def wait(self, futures: list) -> set:
        from dask.distributed import wait as dask_wait

        alone = None  # since when the cluster has had no worker
        while True:
            try:
                return set(dask_wait(futures, timeout=min(POLL_S, self._wait_s), return_when="FIRST_COMPLETED").done)
            except TimeoutError:  # an OSError: first
                pass
            except (CancelledError, OSError) as exc:  # its futures cancelled, or its comm closed
                raise self._lost(exc) from None
            try:
                threads = self._threads()
            except OSError as exc:
                raise self._lost(exc) from None
            alone = None if threads else alone or time.monotonic()
            if alone is not None and time.monotonic() - alone >= self._wait_s:
                raise WorkerLost(f"the dask cluster at {self._address} has had no worker for "
                                 f"{self._wait_s:g} s ({DASK_WAIT_VARIABLE} sets how long to wait)")

    done = Loky.done

    def result(self, future: DaskFuture) -> object:
        from distributed.scheduler import KilledWorker

        try:
            return future.result()
        except KilledWorker as exc:
            raise WorkerLost(f"a dask worker died running a piece ({exc})") from exc
        except (CancelledError, OSError) as exc:
            raise self._lost(exc) from None

    def shutdown(self, abort: bool) -> None:
        if abort and not self._gone:
            self.client.cancel(self._futures)
        self.client.close(timeout=self._wait_s)


def _wait_s():
    """The time of :data:`DASK_WAIT_VARIABLE` (default :data:`DASK_WAIT_S`)."""
    text = os.environ.get(DASK_WAIT_VARIABLE, str(DASK_WAIT_S))
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0 < value < float("inf"):
        raise BevelsweepError(f"{DASK_WAIT_VARIABLE}={text!r}: must be a number of seconds > 0")
    return value


@contextmanager
def _silenced(*names):
    """The loggers ``names`` (and their children that have no level of their own) silent while the block runs."""
    levels = {name: logging.getLogger(name).level for name in names}
    for name in names:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for name, level in levels.items():
            logging.getLogger(name).setLevel(level)


def _connect(scheduler, wait_s):
    """Fail within ``wait_s`` at an address where no dask scheduler answers: the handshake of the client itself
    waits for ever on a server that accepts the connection and says nothing (an HTTP server)."""
    import asyncio

    from distributed.comm import connect

    async def handshake():
        comm = await asyncio.wait_for(connect(scheduler, timeout=wait_s), wait_s)
        await comm.close()

    asyncio.run(handshake())


def _dask(scheduler, jobs, tasks, stack):
    try:
        from dask.distributed import Client
    except ImportError:
        raise BevelsweepError(f"the dask backend needs dask.distributed: {CLUSTER_HINT}") from None
    # once imported (which sets the levels): a lost scheduler is one line, not the client's tracebacks
    stack.enter_context(_silenced("distributed", "distributed.client"))
    if scheduler:
        check_address(scheduler)
    wait_s = _wait_s()
    try:
        if scheduler:
            _connect(scheduler, wait_s)
        # a local cluster listens on this machine only (its scheduler and its dashboard, on a free port), and its
        # workers log only errors: a run stopped by Ctrl-C or SIGTERM is then one line
        client = (Client(scheduler, timeout=wait_s) if scheduler else
                  Client(silence_logs=logging.ERROR, host=LOCALHOST, dashboard_address=f"{LOCALHOST}:0"))
    except Exception as exc:  # an address no scheduler answers at: OSError, TimeoutError, or a comm's ValueError
        what = f"the dask scheduler {scheduler}" if scheduler else "a local dask cluster"
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if isinstance(exc, TimeoutError) and scheduler:
            reason = f"no answer in {wait_s:g} s ({DASK_WAIT_VARIABLE} sets how long to wait)"
        raise Fault(f"cannot connect to {what}: {reason}") from None
    try:
        return Dask(client, jobs, tasks, wait_s)
    except BaseException:
        client.close()
        raise


@contextmanager
def workers(backend: str = "loky", jobs: int = -1, scheduler: str | None = None, *, tasks: int | None = None,
            note: Callable[[str], None] | None = None) -> Iterator[InProcess | Dask]:
    """The workers of a run: this process (jobs = 1), a loky process pool, or a dask.distributed cluster at
    ``scheduler`` (None: a local one).  ``jobs`` counts as :func:`count_jobs`; loky starts at most
    :data:`PER_CORE` workers per core (with a ``note``), and no backend runs more than ``tasks`` at once."""
    if backend not in BACKENDS:
        raise BevelsweepError(f"unknown backend {backend!r}: must be one of {', '.join(BACKENDS)}")
    if jobs == 0:
        count_jobs(jobs, 1)
    with ExitStack() as stack:
        if backend == "dask":
            pool = _dask(scheduler, jobs, tasks, stack)
        elif scheduler is not None:
            raise BevelsweepError("--scheduler needs --backend dask")
        else:
            from joblib import cpu_count

            cores = cpu_count()
            asked = count_jobs(jobs, cores)
            if asked > PER_CORE * cores:
                if note is not None:
                    note(f"--jobs {jobs}: starting at most {PER_CORE * cores} workers, {PER_CORE} per core on these "
                         f"{cores} cores (more would only compete for them)")
                asked = PER_CORE * cores
            n = asked if tasks is None else max(1, min(asked, tasks))
            if note is not None:
                from .coldstart import prepare_kernels

                prepare_kernels(note, n)  # a first run: say that the kernels compile, and compile them once
            pool = InProcess() if n == 1 else Loky(n)
            pool.asked = asked
        try:
            yield pool
        except BaseException:
            pool.shutdown(abort=True)
            raise
        pool.shutdown(abort=False)

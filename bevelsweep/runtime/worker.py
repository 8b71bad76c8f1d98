"""The set-up of a worker process: it ignores Ctrl-C and SIGTERM, dies with its parent, and loads the kernels.

The main process handles both signals for the whole run (it stops its workers itself, and a worker never prints
a traceback of its own).  On Linux a worker asks the kernel with ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` to be
killed the moment the process that started it dies, ``kill -9`` included, even while a kernel holds the
interpreter lock; elsewhere it ends when the pool's pipes close.  (The kernel's signal comes when the *thread*
that started the worker ends: loky starts workers from the thread that submits, or from its manager thread,
both of which last as long as the pool.)
"""

from __future__ import annotations

import os
import signal
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..analysis.result import PointResult

PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h): the signal a process gets when its parent dies
ONE_THREAD = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
WARM_UP = ("model.stiffness=constant", "model.dofs=torsional", "lyapunov.enabled=false",
           "integration.transient_mode=fixed", "integration.transient_periods=0", "integration.record_periods=1")
BLAS_PROBE = "scipy.linalg.cython_blas"  # what numba imports to learn whether np.dot and np.linalg can compile


def worker_setup(parent: int) -> None:
    """The initializer of every worker process (``parent``: the pid of the process that runs the sweep).

    Ignores Ctrl-C and SIGTERM, dies with ``parent`` (:func:`die_with_parent`), skips numba's BLAS probe
    (:func:`skip_blas_probe`) and loads the kernels (:func:`warm_up`), so that its first task starts at once.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if die_with_parent() and os.getppid() != parent:  # the parent died before the request took effect
        os.kill(os.getpid(), signal.SIGKILL)
    skip_blas_probe()
    warm_up()


def die_with_parent() -> bool:
    """Ask the kernel to SIGKILL this process when its parent dies; False where that cannot be asked."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def skip_blas_probe() -> None:
    """Keep numba from importing scipy.linalg in this process (a worker's, or the console script's).

    The first time numba compiles or loads a kernel it imports :data:`BLAS_PROBE` when scipy is installed (with
    it, all of scipy.linalg, in every process), to know whether ``np.dot`` and ``np.linalg`` compile; the
    kernels use neither.  Marked absent, the probe fails at once; so would ``import scipy.linalg``, which is why a
    library import never asks for it.  A process whose numba has probed already is left as it is.
    """
    if "numba.np.arraymath" not in sys.modules:
        sys.modules.setdefault(BLAS_PROBE, None)


def warm_up() -> PointResult:
    """Import the kernels and load their compiled code: a one-period run of the lumped model (:data:`WARM_UP`).

    The one period loads every kernel a sweep's point runs (the settling test and the monodromy matrix of a
    converged transient, the tangent map of the TLE) at almost no cost.  What is loaded (numba's registries, the kernels:
    some 100 000 objects) is then frozen out of the garbage collector's reach (``gc.freeze``), so that a full
    collection in a worker does not walk them again.  Returns that run's result.
    """
    import gc

    from ..analysis.point import simulate_point
    from ..config import load_config

    result = simulate_point(load_config(None, list(WARM_UP)))
    gc.freeze()
    return result


__all__ = ["worker_setup", "die_with_parent", "skip_blas_probe", "warm_up", "ONE_THREAD"]

"""What the forkserver of the console script's workers loads, once, before it forks them.

multiprocessing's forkserver imports this module (:func:`bevelsweep.sweeps.workers.own_process`) before it
forks the first worker: the process setup of :func:`~bevelsweep.sweeps.workers.forkserver_setup` (death
with the command's process, one thread per worker for the numerical libraries, no BLAS probe), then the
kernels' compiled code (:func:`~bevelsweep.sweeps.workers.warm_up`).  A worker forked from here starts at
once (it runs the console script as ``__mp_main__``, which imports only :mod:`bevelsweep.__main__`).
Should the warm-up fail, each worker loads what it needs itself, and a task that fails there reports why.
"""

from bevelsweep.sweeps.workers import forkserver_setup, warm_up

forkserver_setup()
try:
    warm_up()
except Exception:  # noqa: BLE001  (the workers meet it again, and report it)
    pass

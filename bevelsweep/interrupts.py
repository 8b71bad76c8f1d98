"""Steps that Ctrl-C or SIGTERM must not cut in the middle: the signal waits for the end of the step.

The command line turns Ctrl-C and SIGTERM into an exception raised in the main thread
(:mod:`bevelsweep.commands.stopping`), which can land between any two bytecodes: in the middle of a
part file being written (a finished piece lost), of the lock file being taken, or of loky creating
its semaphores (a semaphore no tracker knows of, left in /dev/shm).  Such a step runs inside
:func:`uninterrupted`; a signal that arrives meanwhile is handed to :func:`deliver`, which keeps it,
and the step raises it when it ends.  Only the main thread, where Python runs signal handlers, defers;
elsewhere both are no-ops.  Each step is short (one part file, one lock, starting the workers), so a
stop is delayed by milliseconds.
"""

import threading
from contextlib import contextmanager

_depth = 0     # steps of the main thread in progress (they nest)
_pending = []  # the exception of a signal that arrived during a step


def _main_thread():
    return threading.current_thread() is threading.main_thread()


@contextmanager
def uninterrupted():
    """Run the block to its end; a Ctrl-C or SIGTERM that arrives meanwhile is raised when it ends."""
    global _depth
    if not _main_thread():
        yield
        return
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        if _depth == 0 and _pending:
            exc = _pending.pop()
            _pending.clear()
            raise exc


def deliver(exc):
    """Raise ``exc`` (a signal's exception) now, or at the end of the step in progress."""
    if _depth and _main_thread():
        _pending.append(exc)
        return
    raise exc


__all__ = ["uninterrupted", "deliver"]

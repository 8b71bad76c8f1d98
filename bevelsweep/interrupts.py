"""Steps that Ctrl-C or SIGTERM must not cut in the middle: the signal waits for the end of the step.

The command line turns Ctrl-C and SIGTERM into an exception raised in the main thread
(:mod:`bevelsweep.commands.stopping`), which can land between any two bytecodes: in the middle of a
part file being written (a finished piece lost), of the lock file being taken, or of loky creating
its semaphores (a semaphore no tracker knows of, left in /dev/shm).  Such a step runs inside
:func:`uninterrupted`; a signal that arrives meanwhile is handed to :func:`deliver`, which keeps it,
and the step raises it when it ends.  Only the main thread, where Python runs signal handlers, defers;
elsewhere both are no-ops.  An exception that some code swallows is raised again at the next
:func:`checkpoint`.  Each step is short (one part file, one lock, starting the workers), so a
stop is delayed by milliseconds.

Before the command line can handle either signal (the console script imports it, and meanwhile starts
the workers' forkserver), both are held blocked (:func:`hold_stops`): one that arrives then is handled
when the handlers are in place (:func:`release_stops`), instead of killing the process unannounced.
"""

import signal
import threading
from contextlib import contextmanager

_depth = 0     # steps of the main thread in progress (they nest)
_pending = []  # the exception of a signal that arrived during a step
_received = []  # the exception of the signal that stops the command (until the command ends)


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
    _received[:] = [exc]
    if _depth and _main_thread():
        _pending.append(exc)
        return
    raise exc


def checkpoint():
    """Raise again the exception of the signal that stops the command, if it was raised and then lost.

    An exception raised between any two bytecodes can land in code that swallows everything (a
    library's ``except BaseException: pass`` around a couple of lines), and the command would run on.
    Call this only where that exception cannot be while it propagates: the top of a loop it would have
    left, the end of the command.  Reaching it after a stop means the stop was lost.
    """
    if _received and not _depth and _main_thread():
        raise _received[0]


def received():
    """The exception of the signal that stops the command (None: no signal yet)."""
    return _received[0] if _received else None


def forget():
    """Forget the signal of the command (it ended; or its exception is delivered anew, :func:`deliver`)."""
    _received.clear()


STOPS = (signal.SIGINT, signal.SIGTERM)
_held = []  # hold_stops() blocked STOPS in the main thread


def hold_stops():
    """Block Ctrl-C and SIGTERM in the main thread until :func:`release_stops` (the console script, first thing)."""
    if hasattr(signal, "pthread_sigmask") and _main_thread() and not _held:
        signal.pthread_sigmask(signal.SIG_BLOCK, STOPS)
        _held.append(True)


@contextmanager
def same_mask():
    """Restore the main thread's blocked signals after the block (multiprocessing's resource tracker, started,
    unblocks Ctrl-C and SIGTERM, which it blocks while it starts its process).

    Where the block starts with them held (:func:`hold_stops`), one that comes meanwhile is delivered as the
    tracker unblocks them, when no handler of the command is in place yet: it would end the process by its default
    action.  Inside the block each is recorded instead, and sent again to the main thread once they are blocked
    anew: it is held, and handled with the others (:func:`release_stops`).
    """
    if not hasattr(signal, "pthread_sigmask") or not _main_thread():
        yield
        return
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    came, previous = [], {}
    for signum in STOPS:
        if signum in mask:
            previous[signum] = signal.signal(signum, lambda number, frame: came.append(number))
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)  # None: not set from Python
        for signum in came:
            signal.pthread_kill(threading.main_thread().ident, signum)  # blocked: pending until released


def release_stops():
    """Unblock what :func:`hold_stops` blocked: a signal that came meanwhile is handled now."""
    if _held:
        _held.clear()
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPS)


__all__ = ["uninterrupted", "deliver", "checkpoint", "received", "forget", "hold_stops", "release_stops",
           "same_mask", "STOPS"]

"""How a command stops when asked to: Ctrl-C and SIGTERM take the same way out, for every command.

While a command runs (:func:`stop_signals`, entered by the group in ``bevelsweep/cli.py``), Ctrl-C raises
:class:`KeyboardInterrupt` and SIGTERM raises :class:`~bevelsweep.errors.Terminated` (a KeyboardInterrupt)
in the main thread, so that each command's cleanup runs: a sweep's workers are stopped, a file being
written is removed, the output's lock is released.  The group then prints one line, what stopped the
command and what it left (the notes the command attached to the exception, :meth:`BaseException.add_note`),
and exits with the shell's status for the signal: 130 for Ctrl-C, 143 for SIGTERM.

A signal that arrives during a step that must not be cut (:func:`bevelsweep.interrupts.uninterrupted`:
a part file, the lock, starting the workers) is raised when the step ends.  A second signal while the
first is being handled ends the process at once (the same line, the same
status): nothing is lost, since every file appears complete or not at all, the workers die with their
parent, and the lock it leaves is taken over by the next run.
"""

import os
import signal
import sys
import threading
from contextlib import contextmanager

from ..errors import Terminated
from ..interrupts import deliver

EXIT_INTERRUPTED = 128 + signal.SIGINT   # 130
EXIT_TERMINATED = 128 + signal.SIGTERM   # 143


def exit_status(exc):
    """The exit status of a command stopped by ``exc`` (a KeyboardInterrupt or a Terminated)."""
    return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED


def stop_line(exc):
    """The one line that says what stopped the command, and what the command's notes say it left."""
    what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
    notes = "; ".join(getattr(exc, "__notes__", ()))
    return f"{what}: {notes}" if notes else what


@contextmanager
def stop_signals(echo_err):
    """Ctrl-C and SIGTERM raise in the main thread while the block runs; the handlers before are restored after.

    A signal whose disposition is "ignore" when the block starts (``nohup``, a background job of a
    script) stays ignored.  Outside the main thread (where Python cannot handle signals) nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    raised = []

    def handler(signum, frame):
        exc = Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
        if raised:  # a second signal while the first one's cleanup runs: stop now
            echo_err(stop_line(raised[0]))
            sys.stderr.flush()
            os._exit(exit_status(raised[0]))
        raised.append(exc)
        deliver(exc)  # now, or when the step in progress (a part file, the lock) is complete

    previous = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(signum) is not signal.SIG_IGN:
            previous[signum] = signal.signal(signum, handler)
    try:
        yield
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)

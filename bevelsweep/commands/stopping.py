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

A signal handled while a finalizer runs (an object's ``__del__``, a weakref callback: the garbage
collector runs them between any two bytecodes) raises inside the finalizer, and the interpreter drops
what a finalizer raises (``sys.unraisablehook``): the command would go on to its end.  The hook that
:func:`stop_signals` installs sees that exception and signals the main thread again, so that it is
raised in the code the finalizer interrupted.  One that other code swallows (a library's ``except
BaseException``) is raised again at the next checkpoint (:func:`bevelsweep.interrupts.checkpoint`: the
top of a run's loop, the end of the command).

The console script holds both signals blocked from its first line until the handlers are in place
(:func:`bevelsweep.interrupts.hold_stops`; it starts the workers' forkserver meanwhile): one that came
then is raised as the handlers are installed, and the line says the command stopped before it began.
"""

import _thread
import os
import signal
import sys
import threading
import time
from contextlib import contextmanager

from ..errors import Terminated
from ..interrupts import checkpoint, deliver, forget, received, release_stops

EXIT_INTERRUPTED = 128 + signal.SIGINT   # 130
EXIT_TERMINATED = 128 + signal.SIGTERM   # 143
AGAIN_S = 0.002  # a signal dropped in a finalizer comes again after this (the finalizer has ended by then)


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
    hooking = []  # the hook below runs: a raise in it is dropped as well
    active = [True]

    def again(signum):
        """The main thread gets ``signum`` once more, from a thread: after the finalizer, in the code it
        interrupted."""
        def later():
            time.sleep(AGAIN_S)
            if active:
                _thread.interrupt_main(signum)  # runs the handler in the main thread, as the signal does

        threading.Thread(target=later, name="bevelsweep-signal-again", daemon=True).start()

    def handler(signum, frame):
        if hooking:
            again(signum)
            return
        first = received()
        if first is not None:  # a second signal while the first one's cleanup runs: stop now
            echo_err(stop_line(first))
            sys.stderr.flush()
            os._exit(exit_status(first))
        # now, or when the step in progress (a part file, the lock) is complete
        deliver(Terminated() if signum == signal.SIGTERM else KeyboardInterrupt())

    hook = sys.unraisablehook

    def unraisable(info):
        hooking.append(True)
        try:
            first = received()
            if first is not None and info.exc_value is first:  # raised in a finalizer, and dropped: again
                again(signal.SIGTERM if isinstance(first, Terminated) else signal.SIGINT)
                forget()  # the same signal once more, not a second one; meanwhile no checkpoint raises this one
                return
        finally:
            hooking.clear()
        hook(info)

    forget()  # this command's signal is the first one from now
    previous = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(signum) is not signal.SIG_IGN:
            previous[signum] = signal.signal(signum, handler)
    sys.unraisablehook = unraisable
    try:
        release_stops()  # a signal that came while the console script started is handled now: raised here
        checkpoint()
    except KeyboardInterrupt as exc:
        exc.add_note(BEFORE)
        _restore(previous, hook, active)
        raise
    try:
        yield
    finally:
        _restore(previous, hook, active)


BEFORE = "it stopped before it began: nothing was written"  # the note of a stop that came as the command started


def _restore(previous, hook, active):
    active.clear()
    forget()
    sys.unraisablehook = hook
    for signum, old in previous.items():
        signal.signal(signum, old)

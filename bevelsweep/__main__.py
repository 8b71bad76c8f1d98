"""The ``bevelsweep`` console script, and ``python -m bevelsweep``: :func:`entry`."""

import sys

POOLED = ("run", "basins")  # the commands that run points on workers


def entry():
    """:func:`bevelsweep.cli.main` in a process that runs only bevelsweep.

    There numba's BLAS probe is skipped, 0.3 s of CPU off every command that runs a kernel, and the workers
    are forked from one process that has loaded the kernels (:func:`bevelsweep.sweeps.workers.own_process`).
    That process starts first thing when the command line may use workers (:func:`may_use_workers`), so that
    it loads the kernels on another core while this one imports the command line (0.1 s); it is stopped at
    the end, whether used or not.  Ctrl-C and SIGTERM are held blocked until the command can handle them
    (:func:`bevelsweep.interrupts.hold_stops`), and stay blocked where none runs (``--help``, ``--version``,
    a usage error: the process ends at once).  The process ends without the interpreter's teardown
    (:func:`leave`).  ``main`` itself, which tests and scripts invoke in their own process, leaves the process
    as it is.
    """
    from bevelsweep.interrupts import hold_stops

    hold_stops()  # until the command handles them (bevelsweep.commands.stopping)
    from bevelsweep.sweeps.workers import own_process, prepare_workers, release

    own_process(preload="bevelsweep.preload")
    try:
        if may_use_workers(sys.argv[1:]):
            prepare_workers(-1)
        from bevelsweep.cli import main

        main(prog_name="bevelsweep")
    except SystemExit as exc:  # the end of every command (click's standalone mode)
        code = exc.code
    else:
        code = 0
    finally:
        release()
    leave(code)


def leave(code):
    """End the console script's process with the exit status ``code`` once its command is done: the exit handlers
    run and the output is flushed, as at any exit, but the interpreter's teardown is skipped (``os._exit``), which
    frees its modules and objects one by one (numba's registries, h5py, the kernels: 50 ms of every command).
    Where that teardown may still matter (an HDF5 file open, a thread that is not a daemon, a status that is not a
    number) the process exits the usual way."""
    import atexit
    import os

    if _teardown_matters(code):
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a reader that closed the pipe (the command has made stdout quiet), or closed
            pass
    os._exit(code or 0)


def _teardown_matters(code):
    """Whether the process must exit the usual way (:func:`leave`): a status that is not a number, a thread that is
    not a daemon still running, an HDF5 file still open, or an interpreter without ``atexit._run_exitfuncs``."""
    import atexit
    import threading

    if not isinstance(code, (int, type(None))) or not hasattr(atexit, "_run_exitfuncs"):
        return True
    if any(not t.daemon for t in threading.enumerate() if t is not threading.current_thread()):
        return True
    h5py = sys.modules.get("h5py")
    return h5py is not None and h5py.h5f.get_obj_count(h5py.h5f.OBJ_ALL, h5py.h5f.OBJ_FILE) > 0


def may_use_workers(args):
    """Whether the command line ``args`` may start workers: a command of :data:`POOLED`, and neither ``--help``
    (``-h``), ``-j 1`` nor another backend than loky.  A guess, which costs a process that loads the kernels
    when wrong: the command starts (or stops) it itself when it knows."""
    command = next((a for a in args if not a.startswith("-")), None)
    if command not in POOLED or "--help" in args or "-h" in args:
        return False
    for i, arg in enumerate(args):
        for name in ("-j", "--jobs", "--backend"):
            if arg == name and i + 1 < len(args):
                value = args[i + 1]
            elif arg.startswith(name + "=") or (name == "-j" and arg.startswith("-j") and arg != "-j"):
                value = arg.split("=", 1)[1] if "=" in arg else arg[2:]
            else:
                continue
            if (name == "--backend" and value != "loky") or (name != "--backend" and value == "1"):
                return False
    return True


if __name__ == "__main__":
    entry()

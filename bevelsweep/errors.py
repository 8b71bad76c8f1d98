"""Errors raised at the edges, and the status codes of a simulated point.

Library code raises :class:`BevelsweepError` subclasses for bad input; the CLI turns them into
one line and exit status 2.  Failures *inside* a run (divergence, step-size underflow, ...) are
never exceptions: kernels return a :class:`Status` code (defined with them, in
:mod:`bevelsweep.dynamics.status`, and re-exported here) and the caller records it.
"""

from .dynamics.status import MESSAGES, Status  # noqa: F401  (re-exported: the codes are defined with the kernels)


class BevelsweepError(Exception):
    """Base class of every error meant to reach the user as one clean line."""


class WorkerLost(BevelsweepError):
    """A worker process of a sweep died (killed, out of memory, a crash): not bad input, exit status 1.

    The points finished before are on disk; the same command resumes the sweep.
    """


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread while a command runs: it stops the command exactly as Ctrl-C does.

    A :class:`KeyboardInterrupt`, so that every cleanup written for Ctrl-C (workers stopped, a file being
    written removed, the output's lock released) runs for it too; the command line then exits with 143.
    """


class ConfigError(BevelsweepError):
    """A configuration key has a bad value.

    The message names the file (when known), the key, the value and what is allowed:
    ``configs/run.toml: [sweep] points = 0: must be an integer >= 1``.
    """

    def __init__(self, key, value, reason, *, source=None):
        self.key, self.value, self.reason, self.source = key, value, reason, source
        super().__init__(self._format())

    def _format(self):
        where = f"{self.source}: " if self.source else ""
        section, _, name = self.key.rpartition(".")
        shown = f"[{section}] {name}" if section else f"{name}"
        if self.value is _MISSING:
            return f"{where}{shown}: {self.reason}"
        return f"{where}{shown} = {self.value!r}: {self.reason}"

    def with_source(self, source):
        """Return the same error, attributed to ``source`` (a file name or ``--set``)."""
        return ConfigError(self.key, self.value, self.reason, source=source)


class _Missing:
    def __repr__(self):
        return "<missing>"


_MISSING = _Missing()
MISSING = _MISSING  # value placeholder for errors about a key that has no value (e.g. unknown sections)



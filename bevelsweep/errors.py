"""Errors raised at the edges, and the status codes of a simulated point.

Library code raises :class:`BevelsweepError` subclasses for bad input; the CLI turns them into
one line and exit status 2.  Failures *inside* a run (divergence, step-size underflow, ...) are
never exceptions: kernels return a :class:`Status` code (defined in the bottom layer,
:mod:`bevelsweep.status`, and re-exported here) and the caller records it.
"""

from collections.abc import Mapping

from .status import MESSAGES, Status  # noqa: F401  (re-exported: the codes of bevelsweep.status)


class BevelsweepError(Exception):
    """Base class of every error meant to reach the user as one clean line."""


class Fault(BevelsweepError):
    """A failure of the machine or the cluster, not of the input (a full disk, a dead worker, a scheduler that
    does not answer): one line and exit status 1; what was finished is kept."""


class WorkerLost(Fault):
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

    A check of several keys together names the others in ``related`` ({full key: value}); once the
    loader knows where each value came from (:meth:`attributed`), the message blames the keys that were
    set, not a default: ``--set: [gear] module_mm = 2.0 makes the default [gear] face_width_mm = 10.0 too
    wide: ...``.  With ``key = None`` the check is of the related keys as a whole (the contact ratio of
    the gear pair), and the message names those that were set.
    """

    def __init__(self, key: str | None, value: object, reason: str, *, source: str | None = None,
                 related: Mapping[str, object] | None = None, effect: str = "invalid",
                 origins: Mapping[str, str] | None = None):
        self.key, self.value, self.reason, self.source = key, value, reason, source
        self.related = dict(related or {})
        self.effect = effect    # what the related keys make of the key's value: "too wide", "out of range"
        self.origins = origins  # full key -> where its value came from (a file, --set); None: not known yet
        super().__init__(self._format())

    def _format(self):
        where = f"{self.source}: " if self.source else ""
        if self.origins is None or not self.related:
            return where + self._plain()
        set_here = [k for k in self.related if self.origins.get(k) == self.source]
        elsewhere = [k for k in self.related if self.origins.get(k) not in (None, self.source)]
        also = f" (with {_assignments(elsewhere, self.related)} from {self.origins[elsewhere[0]]})" if elsewhere else ""
        if self.key is None:  # a check of the related keys together
            named = set_here or list(self.related)
            return f"{where}{_assignments(named, self.related)}{also}: {self.reason}"
        own = self.origins.get(_base(self.key))
        if own == self.source or not set_here:
            return where + self._plain() + also
        whose = f" (from {own})" if own else ""
        return (f"{where}{_assignments(set_here, self.related)} make{'s' if len(set_here) == 1 else ''} "
                f"{'' if own else 'the default '}{_shown(self.key)} = {self.value!r}{whose} {self.effect}{also}: "
                f"{self.reason}")

    def _plain(self):
        if self.key is None:
            return f"{_assignments(list(self.related), self.related)}: {self.reason}"
        if self.value is _MISSING:
            return f"{_shown(self.key)}: {self.reason}"
        return f"{_shown(self.key)} = {self.value!r}: {self.reason}"

    @property
    def keys(self) -> list[str]:
        """The full keys the check involves (the key first)."""
        return ([self.key] if self.key is not None else []) + list(self.related)

    def attributed(self, source: str, origins: dict[str, str]) -> "ConfigError":
        """The same error, blamed on ``source`` (a file name or ``--set``), knowing where each key came from."""
        return ConfigError(self.key, self.value, self.reason, source=source, related=self.related,
                           effect=self.effect, origins=origins)


def _base(key):
    """``gear.teeth`` of ``gear.teeth[1]``."""
    return key.partition("[")[0]


def _shown(key):
    section, _, name = key.rpartition(".")
    return f"[{section}] {name}" if section else f"{name}"


def _assignments(keys, values):
    """``[gear] teeth = [40, 60], pressure_angle_deg = 10.0``: the section written once per run of keys."""
    out, last = [], None
    for key in keys:
        section, _, name = key.rpartition(".")
        value = values[key]
        shown = list(value) if isinstance(value, tuple) else value
        out.append(f"{'' if section == last else f'[{section}] '}{name} = {shown!r}")
        last = section
    return ", ".join(out)


class _Missing:
    def __repr__(self):
        return "<missing>"


_MISSING = _Missing()
MISSING = _MISSING  # value placeholder for errors about a key that has no value (e.g. unknown sections)



"""Whether the kernels' compiled code is on disk, and the note of a first run that is about to compile them.

numba caches the kernels' machine code on disk (bevelsweep/dynamics/_jit.py), so only the first run in an
environment compiles them, silently for tens of seconds, which reads as a hang.  The cache is cold when an entry
point has no index file (``<module>.<function>-<line>.py<version>.nbi``) in any folder numba would cache it in,
or only ones older than the newest kernel source.  This reads the files without importing numba (the process
that runs a sweep never loads it); it is not beside the kernels, where a new file would empty their cache.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

DYNAMICS = Path(__file__).resolve().parents[1] / "dynamics"  # the kernels' sources
ENTRY_POINTS = ("integrator.run_periods", "model.mode_from_state", "model.field_args")  # called from Python
COMPILE_S = 15  # wall seconds of the compile on an idle 2-core machine (docs/performance.md: 12 s, and loading)
NOTE = (f"compiling the numba kernels, once (the first run in this environment, or after an update): about "
        f"{COMPILE_S} s on an idle machine, longer on a busy one; later runs load them from the cache")


def cache_folders(environ: dict | None = None) -> list[Path]:
    """The folders numba may cache the kernels in, in the order it picks them."""
    env = os.environ if environ is None else environ
    if env.get("NUMBA_CACHE_DIR"):
        return [Path(env["NUMBA_CACHE_DIR"])]
    user = Path(env.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "numba"
    return [DYNAMICS / "__pycache__", user]


def _indexes(folder: Path, entry: str) -> Iterable[Path]:
    pattern = f"{entry}-*.py{sys.version_info.major}{sys.version_info.minor}*.nbi"
    if folder == DYNAMICS / "__pycache__":
        return folder.glob(pattern)
    return folder.glob(f"**/{pattern}")  # a subfolder per source folder (its name and a hash of its path)


def cold_kernels(environ: dict | None = None) -> list[str]:
    """The entry points (``module.function``) that a new process would compile rather than load."""
    newest = max(p.stat().st_mtime for p in DYNAMICS.glob("*.py"))
    folders = [f for f in cache_folders(environ) if f.is_dir()]
    cold = []
    for entry in ENTRY_POINTS:
        fresh = False
        for folder in folders:
            try:
                fresh = any(index.stat().st_mtime >= newest for index in _indexes(folder, entry))
            except OSError:  # a folder numba cannot read is one it does not use
                continue
            if fresh:
                break
        if not fresh:
            cold.append(entry)
    return cold


def compile_note(note: Callable[[str], object]) -> bool:
    """Tell ``note`` (one line for people) that the kernels are about to be compiled, when the cache is cold;
    returns whether it did.  Called once per run, where its workers start.  Never fails: a cache it cannot
    read is no reason to stop a run."""
    try:
        cold = bool(cold_kernels())
    except OSError:
        return False
    if cold:
        note(NOTE)
    return cold


def prepare_kernels(note: Callable[[str], object], workers: int) -> bool:
    """Before a run's workers start: when the cache is cold, say so (:func:`compile_note`) and, for a pool of
    ``workers`` > 1 processes, compile the kernels here, once, so that each worker loads them from the cache
    instead of all compiling at once for n times the CPU.  Returns whether the cache was cold."""
    if not compile_note(note):
        return False
    if workers > 1:
        from ..analysis.point import simulate_point
        from ..config import load_config
        from .worker import WARM_UP, skip_blas_probe

        skip_blas_probe()
        simulate_point(load_config(None, list(WARM_UP)))  # every kernel a point runs, written to numba's cache
    return True


__all__ = ["prepare_kernels", "compile_note", "cold_kernels", "cache_folders", "ENTRY_POINTS", "NOTE"]

"""Resume policy: when an existing sweep file may be continued, and when it must be refused.

A file is resumed only when its stored configuration loads, holds every key of this version (a key
added since would have taken today's default, so its points would follow other model defaults),
equals the run's configuration key for key (``[output]`` keys that do not change the file aside),
and its grid and chunks follow from it.
"""

import dataclasses
import tomllib
from pathlib import Path

import numpy as np

from ..errors import BevelsweepError
from .parts import remove_parts
from .read import read_sweep
from .sweep import create_sweep

IGNORED_OUTPUT_KEYS = ("file", "trajectory_samples_per_period")  # keys that do not change a sweep file


def _keys_added(stored_toml, config):
    """``section.key`` names that ``config``, read from ``stored_toml``, writes and the stored text does not set:
    the keys added since the file was written, which took today's defaults when it was read back."""
    stored, now = tomllib.loads(stored_toml), tomllib.loads(config.to_toml())
    return [f"{s}.{k}" for s, keys in now.items() if isinstance(keys, dict) for k in keys if k not in stored.get(s, {})]


def prepare_sweep(path, cfg, *, values, direction, chunk_start, chunk_stop, overwrite=False, validate=False):
    """Open the sweep file of ``cfg`` for a run: a new file, or the one to resume.

    Returns
    -------
    done : ndarray of bool, shape (chunks,)
        The chunks already on disk (all False for a new file).

    Raises
    ------
    BevelsweepError
        When ``path`` exists, is not a sweep file of the same configuration, and not ``overwrite``.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        hint = "use --overwrite to replace it, or -o for another file"
        old = read_sweep(path, sections=False, what="sweep")
        if old.config is None:
            raise BevelsweepError(f"{path}: its configuration does not load ({old.config_error}); {hint}")
        missing = _keys_added(old.config_toml, old.config)
        if missing:
            raise BevelsweepError(f"{path} was written by an older bevelsweep, without {', '.join(missing)}: its points "
                                  f"follow other model defaults; {hint}")
        difference = config_difference(old.config, cfg)
        if difference:
            raise BevelsweepError(f"{path} holds a sweep of a different configuration ({difference}); {hint}")
        if not (np.array_equal(old.value, values) and np.array_equal(old.chunk_start, chunk_start)
                and np.array_equal(old.chunk_stop, chunk_stop)):
            raise BevelsweepError(f"{path}: its grid or chunks do not follow from its configuration; {hint}")
        return old.chunk_done.copy()
    remove_parts(path)  # parts of an older sweep at this path
    create_sweep(path, config_toml=cfg.to_toml(), parameter=cfg.sweep.parameter, values=values,
                 direction=direction, chunk_start=chunk_start, chunk_stop=chunk_stop,
                 store_history=cfg.output.store_lyapunov_history, validate=validate)
    return np.zeros(len(chunk_start), dtype=bool)


def config_difference(old, new):
    """The first key whose value differs between two configs, as text ("" when they match).

    ``[output] file`` and ``trajectory_samples_per_period`` are not compared: they do not change
    what a sweep file holds.
    """
    for section in dataclasses.fields(old):
        if section.name == "source":
            continue
        a, b = getattr(old, section.name), getattr(new, section.name)
        for key in dataclasses.fields(a):
            if section.name == "output" and key.name in IGNORED_OUTPUT_KEYS:
                continue
            va, vb = getattr(a, key.name), getattr(b, key.name)
            if va != vb:
                return f"[{section.name}] {key.name} = {va!r} in the file, {vb!r} here"
    return ""

"""Reading a run configuration: a TOML file, then ``--set section.key=value`` overrides, into a checked :class:`Config`.

The loader checks the names (a known section holding known keys, with a suggestion for a typo), builds
the sections (each checks its values), and blames a failed check on the keys that were set, naming
the file or ``--set``; messages are one line::

    configs/run.toml: [sweep] points = 0: must be an integer >= 1
    configs/run.toml: [parameters] omgea = 1.3: unknown key (did you mean 'omega'?)
    --set: [gear] teeth[1] = 4: must be an integer >= 5
"""

import difflib
import numbers
import tomllib
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path

from ..errors import MISSING, ConfigError
from .checks import ListOf, suggest
from .schema import (DEFAULTS_SOURCE, OVERRIDE_SOURCE, SECTIONS, Config, owner_text, set_elsewhere, toml_value,
                     unused_keys)


def load_config(path: str | Path | None, overrides: Sequence[str] = ()) -> Config:
    """Read a configuration file, apply ``--set`` overrides, and check everything.

    Parameters
    ----------
    path : str, Path or None
        The TOML file; None gives the built-in defaults (``source = "<defaults>"``).
    overrides : sequence of str
        ``"section.key=value"`` strings, applied after the file; the value is read as a TOML value,
        or else kept as a bare string (``--set sweep.direction=down``).

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        For a TOML syntax error, an unknown section or key, or a bad value; the message names the
        file (``--set`` for an override), the key, the value and what is allowed.
    OSError
        When the file cannot be read.
    """
    if path is None:
        return _build({}, DEFAULTS_SOURCE, overrides)
    source = str(path)
    raw = Path(path).read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError("invalid TOML", MISSING, f"not UTF-8 text (byte {exc.start})", source=source) from None
    return loads_config(text, overrides, source=source)


def broadcast_keys(path: str | Path | None, overrides: Sequence[str] = ()) -> list[tuple[str, object]]:
    """The keys of a config (file, then ``--set``) whose list of three is given as one number, and that number.

    One number for a bearing triple (``k_p = 0.2``) stands for all three directions, in a file, in
    ``--set`` and as a swept value alike; the command line says so in a note.  Call after
    :func:`load_config` has accepted the same inputs.
    """
    table = _given(path, overrides)
    found = []
    for name, cls in SECTIONS.items():
        for f in fields(cls):
            check = f.metadata.get("check") if f.metadata else None
            value = table.get(name, {}).get(f.name)
            if (isinstance(check, ListOf) and check.broadcast and isinstance(value, numbers.Real)
                    and not isinstance(value, bool)):
                found.append((f"{name}.{f.name}", value))
    return found


def ignored_notes(cfg: Config, path: str | Path | None, overrides: Sequence[str] = ()) -> list[str]:
    """One line per key set in the file or with ``--set`` that the modes of ``cfg`` leave unused, and why.

    ``cfg`` is the config :func:`load_config` built from the same inputs; the modes and the keys they
    leave unused are :func:`bevelsweep.config.schema.unused_keys`.  A key at its default is never named:
    the note is for a value someone wrote down and expects to matter.
    """
    table = _given(path, overrides)
    notes = []
    for full, why in unused_keys(cfg).items():
        section, _, key = full.partition(".")
        if key in table.get(section, {}):
            notes.append(f"[{section}] {key} = {toml_value(table[section][key])} is ignored {why}")
    return notes


def _given(path, overrides):
    """{section: {key: value}} of what the file (None: no file) and the overrides set, overrides last."""
    table = tomllib.loads(Path(path).read_text(encoding="utf-8")) if path is not None else {}
    for text in overrides:
        section, key, value = parse_override(text)
        table.setdefault(section, {})[key] = value
    return table


def loads_config(text: str, overrides: Sequence[str] = (), *, source: str | None = None) -> Config:
    """Like :func:`load_config`, from TOML text (such as the output of :meth:`Config.to_toml`)."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("invalid TOML", MISSING, str(exc), source=source) from None
    return _build(table, source, overrides)


def parse_override(text: str) -> tuple[str, str, object]:
    """Split ``"section.key=value"`` into ``(section, key, value)``, the value read as TOML.

    A value that is not TOML (``down``, ``out/run.h5``) is kept as a bare string.
    """
    lhs, eq, rhs = text.partition("=")
    section, _, key = lhs.strip().partition(".")
    if not (eq and section and key) or "." in key:
        raise ConfigError(OVERRIDE_SOURCE, text, "must have the form section.key=value, e.g. sweep.points=200")
    try:
        parsed = tomllib.loads(f"value = {rhs.strip()}")
        value = parsed["value"] if len(parsed) == 1 else rhs.strip()
    except tomllib.TOMLDecodeError:
        value = rhs.strip()
    return section.strip(), key.strip(), value


def _build(table, source, overrides):
    _check_names(table, source)
    origins = {f"{section}.{key}": source for section, keys in table.items() for key in keys}  # key -> its source
    for text in overrides:
        section, key, value = parse_override(text)
        _check_names({section: {key: value}}, OVERRIDE_SOURCE)
        table.setdefault(section, {})[key] = value
        origins[f"{section}.{key}"] = OVERRIDE_SOURCE
    overridden = {tuple(k.split(".", 1)) for k, where in origins.items() if where == OVERRIDE_SOURCE}
    try:
        cfg = Config(**{name: cls(**table.get(name, {})) for name, cls in SECTIONS.items()}, source=source)
        _check_both_given(cfg, table, overridden, source)
        return cfg
    except ConfigError as err:
        if err.source is not None:  # already attributed (a quantity given twice: both places are named)
            raise
        # blame the keys that were set (an override before the file), never a default they make invalid
        involved = {k: origins[k] for k in (key.partition("[")[0] for key in err.keys) if k in origins}
        culprit = OVERRIDE_SOURCE if OVERRIDE_SOURCE in involved.values() else source
        raise err.attributed(culprit, involved) from None



def _check_both_given(cfg, table, overridden, source):
    """Reject a [parameters] key that the physical inputs (or a TE table, or a swept physical key) set as well."""
    given = table.get("parameters", {})
    for name, owner in set_elsewhere(cfg).items():
        if name in given:
            culprit = OVERRIDE_SOURCE if ("parameters", name) in overridden else source
            raise ConfigError(f"parameters.{name}", given[name],
                              f"given together with {owner_text(owner)}, which sets it; give one of them",
                              source=culprit)


def _keys(section):
    return tuple(f.name for f in fields(SECTIONS[section]))


def _check_names(table, source):
    """Reject what is not a known section holding known keys."""
    for name, content in table.items():
        if not isinstance(content, dict):
            if name in SECTIONS:
                raise ConfigError(name, content, f"must be a section: a line [{name}], then its keys", source=source)
            owners = [s for s in SECTIONS if name in _keys(s)]
            hint = f" (did you mean [{owners[0]}] {name}?)" if owners else ""
            raise ConfigError(name, content, "must be inside a section" + hint, source=source)
        if name not in SECTIONS:
            match = difflib.get_close_matches(name, SECTIONS, n=1)
            hint = (f"did you mean [{match[0]}]?" if match
                    else "the sections are " + ", ".join(f"[{s}]" for s in SECTIONS))
            raise ConfigError(f"[{name}]", MISSING, f"unknown section ({hint})", source=source)
        known = _keys(name)
        for key, value in content.items():
            if key not in known:
                owners = [s for s in SECTIONS if key in _keys(s)]
                hint = (suggest(key, known) or (f" (it belongs in [{owners[0]}])" if owners else "")
                        or " (the keys are " + ", ".join(known) + ")")
                raise ConfigError(f"{name}.{key}", value, "unknown key" + hint, source=source)
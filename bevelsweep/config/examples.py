"""The example configurations shipped with the package: ``bevelsweep/configs/*.toml`` (``configs/`` in a checkout).

``default`` is every key at its default value, each with its meaning, unit and allowed values: the file
to start from.  The others set up the paper's cases and figures and worked physical examples.  They are
package data, so an installed bevelsweep has them too; ``bevelsweep init`` writes one to a file.
"""

import difflib
from importlib.resources import files
from importlib.resources.abc import Traversable

from ..errors import BevelsweepError

DEFAULT = "default"  # the example with every key at its default


class UnknownExample(BevelsweepError):
    """A name that is not one of the shipped examples."""


def examples_folder() -> Traversable:
    """The folder of the shipped example configs."""
    return files("bevelsweep") / "configs"


def example_names() -> list[str]:
    """The names of the shipped examples (file stems), ``default`` first, then alphabetically."""
    names = sorted(p.name[:-len(".toml")] for p in examples_folder().iterdir() if p.name.endswith(".toml"))
    return sorted(names, key=lambda name: name != DEFAULT)


def example_text(name: str = DEFAULT) -> str:
    """The TOML text of the example ``name`` (a stem, ``omega`` or ``omega.toml``), comments included.

    Raises
    ------
    UnknownExample
        For a name that is not shipped; the message suggests a close one and names ``--list``.
    """
    stem = name[:-len(".toml")] if name.endswith(".toml") else name
    names = example_names()
    if stem not in names:
        match = difflib.get_close_matches(stem, names, n=1)
        hint = f"did you mean {match[0]!r}? " if match else ""
        raise UnknownExample(f"{name!r} is not a shipped example config ({hint}bevelsweep init --list names them)")
    return (examples_folder() / f"{stem}.toml").read_text(encoding="utf-8")


def example_summary(name: str) -> str:
    """The first line of the example's opening comment: what it sets up."""
    lines = example_text(name).splitlines()
    return lines[0].lstrip("#").strip() if lines else ""


__all__ = ["DEFAULT", "UnknownExample", "example_names", "example_summary", "example_text", "examples_folder"]

"""The validation framework of the configuration: one small check object per kind of value.

A check is called with a value read from TOML (or given in code) and returns it normalised (a list
becomes a tuple, an integer a float where a real is wanted) or raises :class:`Invalid` with the
reason; its ``allowed()`` says in words what passes, for the message.  :class:`Section` runs the
check that each dataclass field carries (:func:`setting`), so that an invalid section cannot exist.
The schema (:mod:`.schema`) is written with these objects only; they know nothing of its keys.
"""

import difflib
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Protocol

from ..errors import MISSING, ConfigError


class Check(Protocol):
    """What every check is: called with a value, it returns it normalised or raises :class:`Invalid`."""

    def __call__(self, value: object) -> object: ...

    def allowed(self) -> str: ...

class Invalid(Exception):
    """A value failed its check; ``index`` locates the bad item of a list (``None``: the whole value)."""

    def __init__(self, reason: str, index: int | None = None, item: object = MISSING):
        super().__init__(reason)
        self.reason, self.index, self.item = reason, index, item


def kind_of(value: object) -> str:
    """What a value is, in TOML words, for "must be ..., not <kind>"."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, numbers.Integral):
        return "an integer"
    if isinstance(value, numbers.Real):
        return "a float"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def toml_quote(text: str) -> str:
    """A string as it is written in TOML."""
    return '"' + "".join(_ESCAPES.get(c, c) if ord(c) >= 0x20 and c != "\x7f" else f"\\u{ord(c):04x}"
                         for c in text) + '"'


_ESCAPES = {'"': '\\"', "\\": "\\\\"}


def suggest(name: str, known: Sequence[str]) -> str:
    """`` (did you mean 'x'?)`` for a close match among ``known``, or an empty string."""
    match = difflib.get_close_matches(name, known, n=1)
    return f" (did you mean {match[0]!r}?)" if match else ""


@dataclass(frozen=True, slots=True)
class Number:
    """A real (``integer=False``, ints accepted) or an integer, within optional bounds.

    ``gt``/``ge`` bound it from below (strictly / not), ``lt``/``le`` from above.  Booleans are
    never numbers, and non-finite reals are rejected.
    """

    integer: bool = False
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None

    def bounds(self) -> str:
        lo, lo_sym, lo_br = (self.gt, ">", "(") if self.gt is not None else (self.ge, ">=", "[")
        hi, hi_sym, hi_br = (self.lt, "<", ")") if self.lt is not None else (self.le, "<=", "]")
        if lo is not None and hi is not None:
            return f" in {lo_br}{lo:g}, {hi:g}{hi_br}"
        if lo is not None:
            return f" {lo_sym} {lo:g}"
        if hi is not None:
            return f" {hi_sym} {hi:g}"
        return ""

    def allowed(self) -> str:
        return ("an integer" if self.integer else "a number") + self.bounds()

    def __call__(self, value: object) -> object:
        wanted = numbers.Integral if self.integer else numbers.Real
        if isinstance(value, bool) or not isinstance(value, wanted):
            raise Invalid(f"must be {self.allowed()}, not {kind_of(value)}")
        try:
            value = int(value) if self.integer else float(value)
        except OverflowError:  # an integer beyond any float
            raise Invalid(f"must be a finite number{self.bounds()}") from None
        if not self.integer and not math.isfinite(value):
            raise Invalid(f"must be a finite number{self.bounds()}")
        inside = ((self.gt is None or value > self.gt) and (self.ge is None or value >= self.ge)
                  and (self.lt is None or value < self.lt) and (self.le is None or value <= self.le))
        if not inside:
            raise Invalid(f"must be {self.allowed()}")
        return value


def real(**bounds: float) -> Number:
    return Number(integer=False, **bounds)


def integer(**bounds: float) -> Number:
    return Number(integer=True, **bounds)


@dataclass(frozen=True, slots=True)
class OfType:
    """Any value of one Python type (``bool``: true or false; ``str``: a string)."""

    type: type
    description: str

    def allowed(self) -> str:
        return self.description

    def __call__(self, value: object) -> object:
        if not isinstance(value, self.type):
            raise Invalid(f"must be {self.allowed()}, not {kind_of(value)}")
        return value


FLAG = OfType(bool, "true or false")
TEXT = OfType(str, "a string")


@dataclass(frozen=True, slots=True)
class Choice:
    options: tuple[str, ...]

    def allowed(self) -> str:
        return "one of " + ", ".join(map(toml_quote, self.options))

    def __call__(self, value: object) -> object:
        if not isinstance(value, str):
            raise Invalid(f"must be {self.allowed()}, not {kind_of(value)}")
        if value not in self.options:
            match = difflib.get_close_matches(value, self.options, n=1)
            raise Invalid(f"must be {self.allowed()}" + (f" (did you mean {toml_quote(match[0])}?)" if match else ""))
        return value


@dataclass(frozen=True, slots=True)
class ListOf:
    """A list of ``size`` items (any number if None), each passing ``item``; stored as a tuple."""

    item: object
    size: int | None = None
    names: str = ""  # what the items are, e.g. "x, y, z"
    broadcast: bool = False  # one number stands for all ``size`` items

    def allowed(self) -> str:
        count = f"{self.size} " if self.size is not None else ""
        names = f" ({self.names})" if self.names else ""
        one = f", or one number for all {self.size}" if self.broadcast else ""
        return f"a list of {count}items{names}, each {self.item.allowed()}{one}"

    def __call__(self, value: object) -> object:
        if self.broadcast and isinstance(value, numbers.Real) and not isinstance(value, bool):
            try:
                return (self.item(value),) * self.size
            except Invalid as bad:
                raise Invalid(f"{bad.reason} ({self.names}: one number for all {self.size})") from None
        if isinstance(value, str) or not isinstance(value, Sequence):
            raise Invalid(f"must be {self.allowed()}, not {kind_of(value)}")
        if self.size is not None and len(value) != self.size:
            raise Invalid(f"must be {self.allowed()}")
        checked = []
        for i, item in enumerate(value):
            try:
                checked.append(self.item(item))
            except Invalid as bad:
                raise Invalid(bad.reason, index=i, item=item) from None
        return tuple(checked)


@dataclass(frozen=True, slots=True)
class WordOr:
    """Either the string ``word`` or a value passing ``other``."""

    word: str
    meaning: str
    other: object

    def allowed(self) -> str:
        return f"{toml_quote(self.word)} ({self.meaning}) or {self.other.allowed()}"

    def __call__(self, value: object) -> object:
        if isinstance(value, str):
            if value != self.word:
                raise Invalid(f"must be {self.allowed()}")
            return value
        if isinstance(value, Sequence):
            return self.other(value)
        raise Invalid(f"must be {self.allowed()}, not {kind_of(value)}")


@dataclass(frozen=True, slots=True)
class OrNone:
    """``None`` (the key is absent: a default derived from other keys) or a value passing ``other``."""

    other: object

    def allowed(self) -> str:
        return self.other.allowed()

    def __call__(self, value: object) -> object:
        return None if value is None else self.other(value)


def setting(default: object, check: Check) -> Any:
    """A config field: its default and the check its value must pass."""
    return field(default=default, metadata={"check": check})


class Section:
    """Validation shared by the section dataclasses: each field's check, then :meth:`_check_together`."""

    __slots__ = ()
    SECTION: ClassVar[str]

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                object.__setattr__(self, f.name, f.metadata["check"](value))
            except Invalid as bad:
                if bad.index is None:
                    raise ConfigError(f"{self.SECTION}.{f.name}", value, bad.reason) from None
                raise ConfigError(f"{self.SECTION}.{f.name}[{bad.index}]", bad.item, bad.reason) from None
        self._check_together()

    def _check_together(self):
        """Checks that involve several keys of the section (none unless a section defines them)."""

"""Run configuration: TOML files read into frozen, validated dataclasses.

One dataclass per TOML section (:class:`GearConfig` for ``[gear]``, ...), gathered in :class:`Config`.
Every field carries its check; a section checks its fields when it is built, so an invalid
configuration object cannot exist, whether it comes from a file, from ``--set`` or from code
(``dataclasses.replace`` checks again).  ``configs/default.toml`` documents every key.

Messages name the file, the key, the value and what is allowed, on one line::

    configs/run.toml: [sweep] points = 0: must be an integer >= 1
    configs/run.toml: [parameters] omgea = 1.3: unknown key (did you mean 'omega'?)
    --set: [gear] teeth[1] = 4: must be an integer >= 5

This module imports numpy only inside the methods that return arrays, so that the command line
starts fast.
"""

import dataclasses
import difflib
import math
import numbers
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import ClassVar

from bevelsweep import __version__
from bevelsweep.errors import MISSING, ConfigError

DEFAULTS_SOURCE = "<defaults>"  # Config.source when no file was read
OVERRIDE_SOURCE = "--set"  # the source named by errors in command-line overrides


# --- checks: one small object per kind of value ----------------------------------------------


class _Invalid(Exception):
    """A value failed its check; ``index`` locates the bad item of a list (``None``: the whole value)."""

    def __init__(self, reason, index=None, item=MISSING):
        super().__init__(reason)
        self.reason, self.index, self.item = reason, index, item


def _kind(value):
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


def _quote(text):
    """A string as it is written in TOML."""
    return '"' + "".join(_ESCAPES.get(c, c) if ord(c) >= 0x20 and c != "\x7f" else f"\\u{ord(c):04x}"
                         for c in text) + '"'


_ESCAPES = {'"': '\\"', "\\": "\\\\"}


def _suggest(name, known):
    """`` (did you mean 'x'?)`` for a close match among ``known``, or an empty string."""
    match = difflib.get_close_matches(name, known, n=1)
    return f" (did you mean {match[0]!r}?)" if match else ""


@dataclass(frozen=True, slots=True)
class _Number:
    """A real (``integer=False``, ints accepted) or an integer, within optional bounds.

    ``gt``/``ge`` bound it from below (strictly / not), ``lt``/``le`` from above.  Booleans are
    never numbers, and non-finite reals are rejected.
    """

    integer: bool = False
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None

    def bounds(self):
        lo, lo_sym, lo_br = (self.gt, ">", "(") if self.gt is not None else (self.ge, ">=", "[")
        hi, hi_sym, hi_br = (self.lt, "<", ")") if self.lt is not None else (self.le, "<=", "]")
        if lo is not None and hi is not None:
            return f" in {lo_br}{lo:g}, {hi:g}{hi_br}"
        if lo is not None:
            return f" {lo_sym} {lo:g}"
        if hi is not None:
            return f" {hi_sym} {hi:g}"
        return ""

    def allowed(self):
        return ("an integer" if self.integer else "a number") + self.bounds()

    def __call__(self, value):
        wanted = numbers.Integral if self.integer else numbers.Real
        if isinstance(value, bool) or not isinstance(value, wanted):
            raise _Invalid(f"must be {self.allowed()}, not {_kind(value)}")
        value = int(value) if self.integer else float(value)
        if not math.isfinite(value):
            raise _Invalid(f"must be a finite number{self.bounds()}")
        inside = ((self.gt is None or value > self.gt) and (self.ge is None or value >= self.ge)
                  and (self.lt is None or value < self.lt) and (self.le is None or value <= self.le))
        if not inside:
            raise _Invalid(f"must be {self.allowed()}")
        return value


def _real(**bounds):
    return _Number(integer=False, **bounds)


def _int(**bounds):
    return _Number(integer=True, **bounds)


@dataclass(frozen=True, slots=True)
class _OfType:
    """Any value of one Python type (``bool``: true or false; ``str``: a string)."""

    type: type
    description: str

    def allowed(self):
        return self.description

    def __call__(self, value):
        if not isinstance(value, self.type):
            raise _Invalid(f"must be {self.allowed()}, not {_kind(value)}")
        return value


_FLAG = _OfType(bool, "true or false")
_TEXT = _OfType(str, "a string")


@dataclass(frozen=True, slots=True)
class _Choice:
    options: tuple[str, ...]

    def allowed(self):
        return "one of " + ", ".join(map(_quote, self.options))

    def __call__(self, value):
        if not isinstance(value, str):
            raise _Invalid(f"must be {self.allowed()}, not {_kind(value)}")
        if value not in self.options:
            match = difflib.get_close_matches(value, self.options, n=1)
            raise _Invalid(f"must be {self.allowed()}" + (f" (did you mean {_quote(match[0])}?)" if match else ""))
        return value


@dataclass(frozen=True, slots=True)
class _List:
    """A list of ``size`` items (any number if None), each passing ``item``; stored as a tuple."""

    item: object
    size: int | None = None
    names: str = ""  # what the items are, e.g. "x, y, z"
    broadcast: bool = False  # one number stands for all ``size`` items

    def allowed(self):
        count = f"{self.size} " if self.size is not None else ""
        names = f" ({self.names})" if self.names else ""
        one = f", or one number for all {self.size}" if self.broadcast else ""
        return f"a list of {count}items{names}, each {self.item.allowed()}{one}"

    def __call__(self, value):
        if self.broadcast and isinstance(value, numbers.Real) and not isinstance(value, bool):
            try:
                return (self.item(value),) * self.size
            except _Invalid as bad:
                raise _Invalid(f"{bad.reason} ({self.names}: one number for all {self.size})") from None
        if isinstance(value, str) or not isinstance(value, Sequence):
            raise _Invalid(f"must be {self.allowed()}, not {_kind(value)}")
        if self.size is not None and len(value) != self.size:
            raise _Invalid(f"must be {self.allowed()}")
        checked = []
        for i, item in enumerate(value):
            try:
                checked.append(self.item(item))
            except _Invalid as bad:
                raise _Invalid(bad.reason, index=i, item=item) from None
        return tuple(checked)


@dataclass(frozen=True, slots=True)
class _WordOr:
    """Either the string ``word`` or a value passing ``other``."""

    word: str
    meaning: str
    other: object

    def allowed(self):
        return f"{_quote(self.word)} ({self.meaning}) or {self.other.allowed()}"

    def __call__(self, value):
        if isinstance(value, str):
            if value != self.word:
                raise _Invalid(f"must be {self.allowed()}")
            return value
        if isinstance(value, Sequence):
            return self.other(value)
        raise _Invalid(f"must be {self.allowed()}, not {_kind(value)}")


@dataclass(frozen=True, slots=True)
class _Optional:
    """``None`` (the key is absent: a default derived from other keys) or a value passing ``other``."""

    other: object

    def allowed(self):
        return self.other.allowed()

    def __call__(self, value):
        return None if value is None else self.other(value)


def _key(default, check):
    """A config field: its default and the check its value must pass."""
    return field(default=default, metadata={"check": check})


class _Section:
    """Validation shared by the section dataclasses: each field's check, then :meth:`_check_together`."""

    __slots__ = ()
    SECTION: ClassVar[str]

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                object.__setattr__(self, f.name, f.metadata["check"](value))
            except _Invalid as bad:
                if bad.index is None:
                    raise ConfigError(f"{self.SECTION}.{f.name}", value, bad.reason) from None
                raise ConfigError(f"{self.SECTION}.{f.name}[{bad.index}]", bad.item, bad.reason) from None
        self._check_together()

    def _check_together(self):
        """Checks that involve several keys of the section (none unless a section defines them)."""


# --- sections -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class GearConfig(_Section):
    """``[gear]``: the gear pair of paper Table 1 in named units, and what the mesh formulas need.

    Pairs (``teeth``, ``profile_shift``, ``inertia_kg_m2``) are ``(pinion, gear)``.
    """

    SECTION: ClassVar[str] = "gear"
    module_mm: float = _key(4.0, _real(gt=0))
    teeth: tuple[int, int] = _key((10, 16), _List(_int(ge=5), 2, "pinion, gear"))
    pressure_angle_deg: float = _key(25.0, _real(ge=10, le=35))
    face_width_mm: float = _key(10.0, _real(gt=0))
    shaft_angle_deg: float = _key(90.0, _real(ge=30, le=150))
    addendum_coefficient: float = _key(1.0, _real(ge=0.5, le=1.5))
    clearance_coefficient: float = _key(0.25, _real(ge=0, le=0.5))
    profile_shift: tuple[float, float] = _key((0.2809, -0.2809), _List(_real(ge=-1, le=1), 2, "pinion, gear"))
    root_fillet_coefficient: float = _key(0.38, _real(ge=0, le=0.5))
    bore_ratio: float = _key(2.0, _real(ge=1.2, le=4))
    root_flank: bool = _key(False, _FLAG)
    youngs_modulus_GPa: float = _key(206.0, _real(gt=0))
    poisson_ratio: float = _key(0.3, _real(ge=0, le=0.5))
    density_kg_m3: float = _key(7850.0, _real(gt=0))
    inertia_kg_m2: str | tuple[float, float] = _key(
        "blank", _WordOr("blank", "computed from the gear blanks", _List(_real(gt=0), 2, "I_p, I_g")))
    slices: int = _key(20, _int(ge=1, le=500))
    quadrature_points: int = _key(48, _int(ge=8, le=400))  # = gear.stiffness.QUADRATURE_POINTS (tested)
    table_degree: int = _key(24, _int(ge=4, le=64))

    @property
    def outer_cone_distance_mm(self) -> float:
        """R_e = m z_p / (2 sin delta_p), with tan delta_p = sin Sigma / (z_g/z_p + cos Sigma)."""
        sigma = math.radians(self.shaft_angle_deg)
        z_p, z_g = self.teeth
        delta_p = math.atan2(math.sin(sigma), z_g / z_p + math.cos(sigma))
        return self.module_mm * z_p / (2.0 * math.sin(delta_p))

    def contact_path(self):
        """(contact ratio, mesh-in point N1A in base pitches, why there is no path) of the virtual spur pair.

        Paper §2.1, Eqs. 28-31, in plain floating point: the values :func:`bevelsweep.gear.geometry.pair_geometry`
        computes for every slice (the same in all, every length scaling with the slice's module), here to
        check the pair when the configuration is read.  NaN, NaN and the reason where the pair has no path
        of contact (a tip circle inside its base circle, no working pressure angle); else the reason is "".
        """
        sigma = math.radians(self.shaft_angle_deg)
        z_p, z_g = self.teeth
        delta_p = math.atan2(math.sin(sigma), z_g / z_p + math.cos(sigma))
        z_v = (z_p / math.cos(delta_p), z_g / math.cos(sigma - delta_p))
        alpha = math.radians(self.pressure_angle_deg)
        shift = sum(self.profile_shift)
        inv_w = math.tan(alpha) - alpha + 2.0 * shift * math.tan(alpha) / (z_v[0] + z_v[1])
        alpha_w = _inverse_involute(inv_w) if abs(shift) > 1e-14 else alpha
        r_b = [0.5 * z * math.cos(alpha) for z in z_v]  # radii in modules
        r_a = [0.5 * z + self.addendum_coefficient + x for z, x in zip(z_v, self.profile_shift)]
        if not math.isfinite(alpha_w):
            return math.nan, math.nan, "the profile shifts leave the pair no working pressure angle"
        if not all(a > b > 0 for a, b in zip(r_a, r_b)):
            return math.nan, math.nan, "a tip circle lies inside its base circle"
        line = (r_b[0] + r_b[1]) * math.tan(alpha_w)
        tip_p, tip_g = (math.sqrt(a * a - b * b) for a, b in zip(r_a, r_b))
        pitch = math.pi * math.cos(alpha)
        return (tip_p + tip_g - line) / pitch, (line - tip_g) / pitch, ""

    def _check_together(self):
        half = self.outer_cone_distance_mm / 2.0
        if not self.face_width_mm < half:
            raise ConfigError("gear.face_width_mm", self.face_width_mm,
                              f"must be < half the outer cone distance, {half:.4g} mm for this module, "
                              "teeth and shaft angle", effect="too wide",
                              related={f"gear.{k}": getattr(self, k) for k in ("module_mm", "teeth", "shaft_angle_deg")})
        sigma = math.radians(self.shaft_angle_deg)
        z_p, z_g = self.teeth
        delta_p = math.degrees(math.atan2(math.sin(sigma), z_g / z_p + math.cos(sigma)))
        for name, delta in (("pinion", delta_p), ("gear", self.shaft_angle_deg - delta_p)):
            if not delta < 90.0:
                raise ConfigError(None, MISSING, f"the {name}'s pitch angle is {delta:.4g} deg: an internal bevel gear "
                                  "(>= 90 deg), which the virtual spur gears of the model do not describe; "
                                  "tan delta_p = sin Sigma / (z_g/z_p + cos Sigma)",
                                  related={"gear.teeth": self.teeth, "gear.shaft_angle_deg": self.shaft_angle_deg})
        eps, mesh_in, why = self.contact_path()
        pair = {f"gear.{k}": getattr(self, k) for k in _PAIR_KEYS}
        where = "; it follows from " + ", ".join(_PAIR_KEYS)
        if not 1.0 < eps < 2.0:
            found = f"is {eps:.4f}" if math.isfinite(eps) else f"is not defined ({why})"
            raise ConfigError(None, MISSING, f"the contact ratio of this pair {found}: it must lie in (1, 2), one "
                              f"or two tooth pairs in mesh at a time, the meshing the model describes{where}",
                              related=pair)
        if not mesh_in > 0.0:
            raise ConfigError(None, MISSING, "the gear's tip reaches below the pinion's base circle (interference): "
                              f"the path of contact must start on the line of action{where}", related=pair)


_PAIR_KEYS = ("teeth", "shaft_angle_deg", "pressure_angle_deg", "addendum_coefficient", "profile_shift")  # -> eps


def _inverse_involute(v):
    """The angle a in (0, pi/2) with tan(a) - a = v (NaN for v <= 0), by Newton's method."""
    if not v > 0.0:
        return math.nan
    a = (3.0 * v) ** (1.0 / 3.0)
    for _ in range(60):
        step = (math.tan(a) - a - v) / math.tan(a) ** 2
        a -= step
        if abs(step) < 1e-15:
            break
    return a if 0.0 < a < math.pi / 2 else math.nan


_XYZ = _List(_real(ge=0), 3, "x, y, z", broadcast=True)  # the bearing triples of [parameters]


@dataclass(frozen=True, slots=True, kw_only=True)
class ParametersConfig(_Section):
    """``[parameters]``: the dimensionless parameters of paper §3.1; triples are (x, y, z).

    ``rho_p``, ``rho_g`` are the mass ratios m_e/m_p, m_e/m_g that the mesh-force term of the pinion and gear
    bearing rows carries once each row is divided by its own mass (docs/model.md §5); 1 is the printed Eq. 37.
    """

    SECTION: ClassVar[str] = "parameters"
    omega: float = _key(1.3, _real(gt=0))
    F: float = _key(0.14, _real())
    epsilon: float = _key(0.2, _real(ge=0))
    zeta: float = _key(0.05, _real(ge=0))
    D: float = _key(1.0, _real(ge=0))
    d: float = _key(1.0, _real(ge=0))
    zeta_p: tuple[float, float, float] = _key((0.04, 0.04, 0.04), _XYZ)
    zeta_g: tuple[float, float, float] = _key((0.06, 0.06, 0.06), _XYZ)
    k_p: tuple[float, float, float] = _key((0.16, 0.16, 0.16), _XYZ)
    k_g: tuple[float, float, float] = _key((0.2, 0.2, 0.2), _XYZ)
    rho_p: float = _key(1.0, _real(gt=0))
    rho_g: float = _key(1.0, _real(gt=0))
    mu_d: float = _key(0.05, _real(ge=0, le=1))
    mu_k: float = _key(0.05, _real(ge=0, le=1))


SWEEPABLE = tuple(f.name for f in fields(ParametersConfig))  # every [parameters] key can be swept

_OPTIONAL_XYZ = _Optional(_List(_real(ge=0), 3, "x, y, z"))


@dataclass(frozen=True, slots=True, kw_only=True)
class PhysicalConfig(_Section):
    """``[physical]``: the dynamics inputs in physical units, mapped to ``[parameters]`` (paper §3.1, Eqs. 22, 37).

    Every key is optional (``None``: not given).  A key that is given sets the dimensionless
    parameters of :data:`PHYSICAL_PARAMETERS` (the mapping is :func:`bevelsweep.gear.physical.resolve`,
    docs/model.md §13); giving such a parameter in ``[parameters]`` as well is an error.  The
    masses ``mass_kg`` (default ``"blank"`` once needed) set the mass ratios ``rho_p``, ``rho_g`` whenever
    a bearing quantity is given physically or the masses are given.
    """

    SECTION: ClassVar[str] = "physical"
    speed_rpm: float | None = _key(None, _Optional(_real(gt=0)))
    torque_Nm: float | None = _key(None, _Optional(_real()))
    backlash_um: float | None = _key(None, _Optional(_real(ge=0)))
    length_scale_um: float | None = _key(None, _Optional(_real(gt=0)))
    te_amplitude_um: float | None = _key(None, _Optional(_real(ge=0)))
    bearing_clearance_um: float | None = _key(None, _Optional(_real(ge=0)))
    mesh_damping_N_s_per_m: float | None = _key(None, _Optional(_real(ge=0)))
    mesh_stiffness_N_per_m: float | None = _key(None, _Optional(_real(gt=0)))
    pinion_bearing_stiffness_N_per_m: tuple[float, float, float] | None = _key(None, _OPTIONAL_XYZ)
    gear_bearing_stiffness_N_per_m: tuple[float, float, float] | None = _key(None, _OPTIONAL_XYZ)
    pinion_bearing_damping_N_s_per_m: tuple[float, float, float] | None = _key(None, _OPTIONAL_XYZ)
    gear_bearing_damping_N_s_per_m: tuple[float, float, float] | None = _key(None, _OPTIONAL_XYZ)
    mass_kg: str | tuple[float, float] | None = _key(None, _Optional(
        _WordOr("blank", "solid blanks bounded by the pitch cones", _List(_real(gt=0), 2, "m_p, m_g"))))

    def given(self):
        """The names of the keys that are given, in field order."""
        return tuple(f.name for f in fields(self) if getattr(self, f.name) is not None)

    @property
    def masses_used(self):
        """Whether the member masses enter: a bearing quantity is given physically, or the masses are."""
        return self.mass_kg is not None or any(getattr(self, k) is not None for k in _BEARING_KEYS)

    @property
    def has_length(self):
        """Whether the length unit b is known (``length_scale_um``, or half the backlash)."""
        return self.length_scale_um is not None or (self.backlash_um is not None and self.backlash_um > 0)

    def _check_together(self):
        lengths = [k for k in ("backlash_um", "torque_Nm", "te_amplitude_um", "bearing_clearance_um")
                   if getattr(self, k) is not None]
        if lengths and not self.has_length:
            raise ConfigError(f"physical.{lengths[0]}", getattr(self, lengths[0]),
                              "needs the length unit b: give backlash_um > 0 (b = half the backlash) or "
                              "length_scale_um")


_BEARING_KEYS = ("pinion_bearing_stiffness_N_per_m", "gear_bearing_stiffness_N_per_m",
                 "pinion_bearing_damping_N_s_per_m", "gear_bearing_damping_N_s_per_m")

# [physical] key -> the [parameters] keys it sets (mass_kg: the mass ratios; length_scale_um and
# mesh_stiffness_N_per_m set none directly: they are scales)
PHYSICAL_PARAMETERS = {
    "speed_rpm": ("omega",), "torque_Nm": ("F",), "backlash_um": ("D",), "length_scale_um": (),
    "te_amplitude_um": ("epsilon",), "bearing_clearance_um": ("d",), "mesh_damping_N_s_per_m": ("zeta",),
    "mesh_stiffness_N_per_m": (), "pinion_bearing_stiffness_N_per_m": ("k_p",),
    "gear_bearing_stiffness_N_per_m": ("k_g",), "pinion_bearing_damping_N_s_per_m": ("zeta_p",),
    "gear_bearing_damping_N_s_per_m": ("zeta_g",), "mass_kg": ("rho_p", "rho_g"),
}
PHYSICAL_SWEEPABLE = tuple(f"physical.{f.name}" for f in fields(PhysicalConfig) if f.name != "mass_kg")
SWEEP_CHOICES = SWEEPABLE + PHYSICAL_SWEEPABLE  # the values of [sweep] parameter


def dimensionless_axis(parameter):
    """The [parameters] key a sweep of ``parameter`` moves along ("" when no single one: length_scale_um,
    mesh_stiffness_N_per_m): the key itself for a [parameters] sweep, the first key a [physical] key sets."""
    section, _, key = parameter.rpartition(".")
    if section != "physical":
        return parameter
    names = PHYSICAL_PARAMETERS[key]
    return names[0] if names else ""


def mapped_parameters(physical, model=None):
    """{[parameters] key: the [physical] key (or [model] key) that sets it} for a config's physical inputs.

    ``mass_kg`` counts once the masses are used (:attr:`PhysicalConfig.masses_used`); with
    ``[model] transmission_error = "table"`` the table replaces ``epsilon``.
    """
    out = {}
    for key in physical.given():
        for name in PHYSICAL_PARAMETERS[key]:
            out[name] = key
    if physical.masses_used and physical.mass_kg is None:
        out["rho_p"] = out["rho_g"] = 'mass_kg (its default "blank", used since a bearing row is given physically)'
    elif physical.masses_used:
        out["rho_p"] = out["rho_g"] = "mass_kg"
    if model is not None and model.transmission_error == "table":
        out["epsilon"] = "[model] transmission_error"
    return out


@dataclass(frozen=True, slots=True, kw_only=True)
class ModelConfig(_Section):
    """``[model]``: which equations of motion and which mesh stiffness."""

    SECTION: ClassVar[str] = "model"
    dofs: str = _key("torsional-bending-axial", _Choice(("torsional-bending-axial", "torsional")))
    stiffness: str = _key("micro-element", _Choice(("micro-element", "constant", "harmonic", "table")))
    stiffness_amplitude: float = _key(0.0, _real(ge=0, lt=1))
    coupling: str = _key("consistent", _Choice(("consistent", "as-printed")))
    friction: bool = _key(True, _FLAG)
    friction_signs: str = _key("consistent", _Choice(("consistent", "as-printed")))
    transmission_error: str = _key("harmonic", _Choice(("harmonic", "table")))
    table_file: str = _key("", _TEXT)
    table_jumps: str | tuple[float, ...] = _key(
        "detect", _WordOr("detect", "found from the table", _List(_real(ge=0, lt=1))))
    te_harmonics: int = _key(8, _int(ge=1, le=64))

    def _check_together(self):
        users = [key for key, value in (("stiffness", self.stiffness), ("transmission_error",
                                                                         self.transmission_error)) if value == "table"]
        if users and not self.table_file:
            raise ConfigError("model.table_file", self.table_file,
                              f"must name a CSV file when {users[0]} = \"table\" (the mesh cycle table)")
        jumps = self.table_jumps
        if not isinstance(jumps, str):
            for i in range(1, len(jumps)):
                if not jumps[i] > jumps[i - 1]:
                    raise ConfigError(f"model.table_jumps[{i}]", jumps[i],
                                      f"must be above table_jumps[{i - 1}] = {jumps[i - 1]:g}: the jump phases "
                                      "increase strictly")


@dataclass(frozen=True, slots=True, kw_only=True)
class IntegrationConfig(_Section):
    """``[integration]``: the adaptive integrator, its event location and its limits."""

    SECTION: ClassVar[str] = "integration"
    rtol: float = _key(1e-8, _real(ge=1e-14, le=1e-2))
    atol: float = _key(1e-10, _real(gt=0))
    max_step: float = _key(0.25, _real(gt=0, le=1))
    transient_periods: int = _key(500, _int(ge=0))
    record_periods: int = _key(300, _int(ge=1))
    max_steps_per_period: int = _key(100000, _int(ge=100))
    max_events_per_period: int = _key(1000, _int(ge=10))
    event_tolerance: float = _key(1e-13, _real(ge=1e-16, le=1e-6))
    divergence: float = _key(1e6, _real(gt=0))
    transient_mode: str = _key("converged", _Choice(("fixed", "converged")))
    max_transient_periods: int = _key(500, _int(ge=0))
    unsettled_record_periods: int = _key(600, _int(ge=1))
    settle_tolerance: float = _key(1e-5, _real(gt=0, le=1e-2))
    settle_cycles: int = _key(3, _int(ge=1))
    settle_min_periods: int = _key(10, _int(ge=0))
    settled_record_periods: int = _key(12, _int(ge=1))

    @property
    def unsettled_record(self):
        """Mesh periods a sweep's point records after a transient that did not settle: ``unsettled_record_periods``
        in the converged mode, ``record_periods`` (every point) in the fixed one."""
        return self.unsettled_record_periods if self.transient_mode == "converged" else self.record_periods

    def _check_together(self):
        if self.settle_tolerance < 10.0 * self.rtol:
            raise ConfigError("integration.settle_tolerance", self.settle_tolerance,
                              f"must be >= 10 rtol = {10.0 * self.rtol:g}: a state cannot repeat more closely than "
                              "the integration resolves it", related={"integration.rtol": self.rtol},
                              effect="too small")


@dataclass(frozen=True, slots=True, kw_only=True)
class InitialConfig(_Section):
    """``[initial]``: the initial state, in the order of :data:`STATE_NAMES`.

    ``x_n`` is ``None`` unless given: the run then starts at ``x_n = D + F``, the static deflection
    in drive-side contact.
    """

    SECTION: ClassVar[str] = "initial"
    x_p: float = _key(0.0, _real())
    dx_p: float = _key(0.0, _real())
    y_p: float = _key(0.0, _real())
    dy_p: float = _key(0.0, _real())
    z_p: float = _key(0.0, _real())
    dz_p: float = _key(0.0, _real())
    x_g: float = _key(0.0, _real())
    dx_g: float = _key(0.0, _real())
    y_g: float = _key(0.0, _real())
    dy_g: float = _key(0.0, _real())
    z_g: float = _key(0.0, _real())
    dz_g: float = _key(0.0, _real())
    x_n: float | None = _key(None, _Optional(_real()))
    dx_n: float = _key(0.0, _real())

    def state(self, parameters):
        """The initial state, ndarray of shape (14,), with ``x_n = D + F`` unless ``x_n`` is set."""
        import numpy as np

        x_n = parameters.D + parameters.F if self.x_n is None else self.x_n
        return np.array([x_n if name == "x_n" else getattr(self, name) for name in STATE_NAMES])


STATE_NAMES = tuple(f.name for f in fields(InitialConfig))  # the 14 state variables, paper order


MAX_POINTS = 10_000_000  # the most values of a sweep or plane grid
_POINTS_BOUND = ("a sweep keeps about 1 kB per point in memory and at least 150 B per recorded period of each point "
                 "on disk: 10^7 points take gigabytes of memory and terabytes of file")


class _Grid:
    """What ``[sweep]`` and ``[plane]`` share: a grid of ``values``, or ``linspace(start, stop, points)``."""

    __slots__ = ()

    def _check_together(self):
        s = self.SECTION
        if not self.values and self.points > 1 and self.start == self.stop:
            raise ConfigError(f"{s}.stop", self.stop,
                              f"must differ from start = {self.start:g} when points > 1 (an empty range); "
                              "set points = 1 for a single value",
                              related={f"{s}.start": self.start, f"{s}.points": self.points})
        if self.points > MAX_POINTS:
            raise ConfigError(f"{s}.points", self.points, f"must be at most {MAX_POINTS} ({_POINTS_BOUND})")
        if len(self.values) > MAX_POINTS:
            raise ConfigError(f"{s}.values", MISSING, f"holds {len(self.values)} values: at most {MAX_POINTS} "
                              f"({_POINTS_BOUND})")

    def grid(self):
        """The values in the order given: ``values`` if any, else ``linspace(start, stop, points)``."""
        import numpy as np

        if self.values:
            return np.array(self.values)
        return np.linspace(self.start, self.stop, self.points)

    @property
    def size(self):
        """The number of grid values."""
        return len(self.values) if self.values else self.points


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepConfig(_Grid, _Section):
    """``[sweep]``: the swept parameter, its grid, and how the grid is cut into parallel blocks."""

    SECTION: ClassVar[str] = "sweep"
    parameter: str = _key("omega", _Choice(SWEEP_CHOICES))
    start: float = _key(0.5, _real())
    stop: float = _key(3.0, _real())
    points: int = _key(1000, _int(ge=1))
    values: tuple[float, ...] = _key((), _List(_real()))
    direction: str = _key("up", _Choice(("up", "down", "both")))
    continuation: bool = _key(True, _FLAG)
    chunks: int = _key(8, _int(ge=1))
    chunk_transient_periods: int = _key(1000, _int(ge=0))

    @property
    def directions(self):
        """How many times the grid is run: 2 for ``direction = "both"``, else 1."""
        return 2 if self.direction == "both" else 1


NO_PLANE = ""  # [plane] parameter of a plain sweep


@dataclass(frozen=True, slots=True, kw_only=True)
class PlaneConfig(_Grid, _Section):
    """``[plane]``: a second, outer, parameter axis; each of its values is a row, a sweep of ``[sweep]``."""

    SECTION: ClassVar[str] = "plane"
    parameter: str = _key(NO_PLANE, _Choice((NO_PLANE, *SWEEPABLE)))
    start: float = _key(0.0, _real())
    stop: float = _key(0.5, _real())
    points: int = _key(100, _int(ge=1))
    values: tuple[float, ...] = _key((), _List(_real()))

    @property
    def enabled(self):
        return self.parameter != NO_PLANE


@dataclass(frozen=True, slots=True, kw_only=True)
class BasinsConfig(_Section):
    """``[basins]``: a grid of initial states over two state variables, and when two starts share an attractor."""

    SECTION: ClassVar[str] = "basins"
    variables: tuple[str, str] = _key(("x_n", "dx_n"), _List(_Choice(STATE_NAMES), 2, "first axis, second axis"))
    start: tuple[float, float] = _key((-3.0, -3.0), _List(_real(), 2, "first axis, second axis"))
    stop: tuple[float, float] = _key((3.0, 3.0), _List(_real(), 2, "first axis, second axis"))
    points: tuple[int, int] = _key((41, 41), _List(_int(ge=1), 2, "first axis, second axis"))
    chunks: int = _key(16, _int(ge=1))
    tolerance: float = _key(1e-4, _real(gt=0, lt=1))
    box_overlap: float = _key(0.5, _real(gt=0, le=1))

    def _check_together(self):
        if self.variables[0] == self.variables[1]:
            raise ConfigError("basins.variables", list(self.variables), "must be two different state variables")
        for i in range(2):
            if self.points[i] > 1 and self.start[i] == self.stop[i]:
                raise ConfigError(f"basins.stop[{i}]", self.stop[i],
                                  f"must differ from start[{i}] = {self.start[i]:g} when points[{i}] > 1")

    def axes(self):
        """The two grid axes, ``linspace(start[i], stop[i], points[i])``."""
        import numpy as np

        return tuple(np.linspace(self.start[i], self.stop[i], self.points[i]) for i in range(2))

    @property
    def size(self):
        return self.points[0] * self.points[1]


@dataclass(frozen=True, slots=True, kw_only=True)
class ContinuationConfig(_Section):
    """``[continuation]``: periodic-orbit continuation in one parameter (``bevelsweep continue``, docs/model.md §11).

    The branch starts at the config's point (``[parameters]``, the value of ``parameter`` there) and is
    followed by pseudo-arclength continuation while the parameter stays in [``min``, ``max``].
    """

    SECTION: ClassVar[str] = "continuation"
    parameter: str = _key("omega", _Choice(SWEEPABLE))
    min: float = _key(0.5, _real())
    max: float = _key(3.0, _real())
    period: int = _key(0, _int(ge=0, le=64))
    direction: str = _key("both", _Choice(("both", "up", "down")))
    step: float = _key(0.01, _real(gt=0))
    min_step: float = _key(1e-6, _real(gt=0))
    max_step: float = _key(0.05, _real(gt=0))
    max_steps: int = _key(400, _int(ge=1))
    tolerance: float = _key(1e-10, _real(ge=1e-14, le=1e-4))
    newton_iterations: int = _key(8, _int(ge=2, le=50))
    fd_step: float = _key(1e-6, _real(ge=1e-10, le=1e-2))
    locate_tolerance: float = _key(1e-8, _real(ge=1e-13, le=1e-2))
    grazing: str = _key("stop", _Choice(("stop", "continue")))
    switch_period_doubling: bool = _key(False, _FLAG)
    samples_per_period: int = _key(256, _int(ge=16, le=65536))

    def _check_together(self):
        if not self.min < self.max:
            raise ConfigError("continuation.max", self.max, f"must be > min = {self.min:g}")
        if not self.min_step <= self.step <= self.max_step:
            raise ConfigError("continuation.step", self.step,
                              f"must lie in [min_step, max_step] = [{self.min_step:g}, {self.max_step:g}]")


@dataclass(frozen=True, slots=True, kw_only=True)
class LyapunovConfig(_Section):
    """``[lyapunov]``: the top Lyapunov exponent (TLE)."""

    SECTION: ClassVar[str] = "lyapunov"
    enabled: bool = _key(True, _FLAG)
    method: str = _key("variational", _Choice(("variational", "two-trajectory")))
    renormalize_periods: int = _key(1, _int(ge=1))
    perturbation: float = _key(1e-8, _real(gt=0))
    saltation: bool = _key(True, _FLAG)


@dataclass(frozen=True, slots=True, kw_only=True)
class LabelConfig(_Section):
    """``[label]``: how a recorded motion gets its n-p-q label."""

    SECTION: ClassVar[str] = "label"
    max_period: int = _key(12, _int(ge=1, le=64))
    tolerance: float = _key(1e-6, _real(gt=0))
    chaos_threshold: float = _key(1e-3, _real(gt=0))


@dataclass(frozen=True, slots=True, kw_only=True)
class OutputConfig(_Section):
    """``[output]``: the HDF5 result file and what goes into it."""

    SECTION: ClassVar[str] = "output"
    file: str = _key("", _TEXT)
    trajectory_samples_per_period: int = _key(64, _int(ge=4))
    store_lyapunov_history: bool = _key(True, _FLAG)
    engineering_samples_per_period: int = _key(64, _int(ge=0))


SECTIONS = {cls.SECTION: cls for cls in (GearConfig, ParametersConfig, PhysicalConfig, ModelConfig,
                                         IntegrationConfig, InitialConfig, SweepConfig, PlaneConfig, BasinsConfig,
                                         ContinuationConfig, LyapunovConfig, LabelConfig,
                                         OutputConfig)}  # TOML section name -> dataclass, in file order


MAX_GRID_POINTS = 1_000_000  # most points of a sweep or plane, or starts of a basin map, in one run and file: the
                              # run keeps about 0.3 kB per point in memory, the file 1.5 kB (a settled orbit) to
                              # 35 kB (300 recorded periods) per point


def _check_grid(grid):
    """The values of a ``[sweep]`` or ``[plane]`` grid must lie in its parameter's range: its ends, or every value."""
    check = _parameter_check(grid.parameter)
    if grid.values:
        named = [(f"values[{i}]", v) for i, v in enumerate(grid.values)]
    else:
        named = [("start", grid.start)] + ([("stop", grid.stop)] if grid.points > 1 else [])
    for key, value in named:
        try:
            check(value)
        except _Invalid as bad:
            raise ConfigError(f"{grid.SECTION}.{key}", value,
                              f"{bad.reason} (the range of {_range_of(grid.parameter)})",
                              related={f"{grid.SECTION}.parameter": grid.parameter}, effect="out of range") from None


def _parameter_check(name):
    """The check of one value of the sweepable ``name`` (one component for the (x, y, z) keys).

    ``name`` is a [parameters] key or ``physical.<key>``.
    """
    section, _, key = name.rpartition(".")
    cls = PhysicalConfig if section == "physical" else ParametersConfig
    check = next(f for f in fields(cls) if f.name == key).metadata["check"]
    if isinstance(check, _Optional):
        check = check.other
    return check.item if isinstance(check, _List) else check


def _range_of(name):
    """How the range of a sweepable is named in messages: ``[parameters] omega``, ``[physical] speed_rpm``."""
    section, _, key = name.rpartition(".")
    return f"[{section or 'parameters'}] {key}"


@dataclass(frozen=True, slots=True, kw_only=True)
class Config:
    """A complete, checked run configuration; build it with :func:`load_config`.

    ``source`` names where it came from (a file name, ``"<defaults>"``, or None when built in
    code); it is not part of equality.
    """

    gear: GearConfig = field(default_factory=GearConfig)
    parameters: ParametersConfig = field(default_factory=ParametersConfig)
    physical: PhysicalConfig = field(default_factory=PhysicalConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    integration: IntegrationConfig = field(default_factory=IntegrationConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    sweep: SweepConfig = field(default_factory=SweepConfig)
    plane: PlaneConfig = field(default_factory=PlaneConfig)
    basins: BasinsConfig = field(default_factory=BasinsConfig)
    continuation: ContinuationConfig = field(default_factory=ContinuationConfig)
    lyapunov: LyapunovConfig = field(default_factory=LyapunovConfig)
    label: LabelConfig = field(default_factory=LabelConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    source: str | None = field(default=None, compare=False)

    def __post_init__(self):
        _check_grid(self.sweep)
        plane = self.plane
        if plane.enabled:
            if plane.parameter == self.sweep.parameter:
                raise ConfigError("plane.parameter", plane.parameter,
                                  "must differ from [sweep] parameter: the plane's rows sweep that one")
            _check_grid(plane)
        rows = plane.size if plane.enabled else 1
        points = rows * self.sweep.size * self.sweep.directions
        if points > MAX_GRID_POINTS:
            key, value = ("plane.points", plane.points) if plane.enabled else ("sweep.points", self.sweep.points)
            shape = f"{rows} x {self.sweep.size}" + (" x 2 directions" if self.sweep.directions == 2 else "")
            raise ConfigError(key, value, f"{points:,} points ({shape}) is more than {MAX_GRID_POINTS:,}, what one "
                                          "result file and run are sized for; split the grid into several runs")
        if self.basins.size > MAX_GRID_POINTS:
            raise ConfigError("basins.points", list(self.basins.points),
                              f"{self.basins.size:,} starts is more than {MAX_GRID_POINTS:,}, what one result file "
                              "and run are sized for; use a coarser grid or several runs")
        if self.model.dofs == "torsional":
            frozen = [v for v in self.basins.variables if v not in ("x_n", "dx_n")]
            if frozen:
                raise ConfigError("basins.variables", list(self.basins.variables),
                                  f"{frozen[0]} does not move in the torsional model; use x_n and dx_n")
        # the continuation range must be valid for its parameter
        cont = self.continuation
        check = _parameter_check(cont.parameter)
        for key in ("min", "max"):
            value = getattr(cont, key)
            try:
                check(value)
            except _Invalid as bad:
                raise ConfigError(f"continuation.{key}", value,
                                  f"{bad.reason} (the range of [parameters] {cont.parameter})",
                                  related={"continuation.parameter": cont.parameter}, effect="out of range") from None
        phys, model = self.physical, self.model
        if model.transmission_error == "table" and not phys.has_length:
            raise ConfigError("model.transmission_error", "table",
                              "needs the length unit b for the table's te_um column: give [physical] "
                              "length_scale_um or backlash_um > 0")
        if model.transmission_error == "table" and (phys.te_amplitude_um is not None
                                                    or self.sweep.parameter == "physical.te_amplitude_um"):
            raise ConfigError("physical.te_amplitude_um", phys.te_amplitude_um if phys.te_amplitude_um is not None
                              else MISSING, "is replaced by the table of [model] transmission_error = \"table\"; "
                              "give one of them")
        if phys.mesh_stiffness_N_per_m is not None and model.stiffness in ("micro-element", "table"):
            raise ConfigError("physical.mesh_stiffness_N_per_m", phys.mesh_stiffness_N_per_m,
                              f"is given by the {model.stiffness} mesh model (its mean k_av); give it only with "
                              "[model] stiffness = \"constant\" or \"harmonic\"")

    def replace_parameter(self, name: str, value) -> "Config":
        """A copy with ``[parameters] name = value`` (or ``[physical] key = value`` for ``name =
        "physical.key"``), checked; for the (x, y, z) keys a number sets all three.

        A physical value changes the inputs only: :func:`bevelsweep.gear.physical.resolve` maps them.

        Parameters
        ----------
        name : str, one of :data:`SWEEP_CHOICES`
        value : float, or a sequence of 3 floats for k_p, k_g, zeta_p, zeta_g and the bearing keys of [physical]

        Raises
        ------
        ConfigError
            For an unknown name, a value outside the parameter's range, or a [parameters] key that the
            physical inputs set.
        """
        section, _, key = name.rpartition(".")
        if section == "physical" and name in PHYSICAL_SWEEPABLE:
            target, label = self.physical, "physical"
        elif not section and name in SWEEPABLE:
            target, label = self.parameters, "parameters"
            owner = mapped_parameters(self.physical, self.model).get(name)
            if owner is not None:
                raise ConfigError(f"parameters.{name}", MISSING,
                                  f"is set by {_owner_text(owner)}; sweep or set that instead")
        else:
            raise ConfigError(f"parameters.{name}", MISSING, "unknown parameter" + _suggest(name, SWEEP_CHOICES))
        current = getattr(target, key)
        if isinstance(current, tuple) and isinstance(value, numbers.Real) and not isinstance(value, bool):
            value = (value,) * len(current)
        if label == "physical" and current is None and isinstance(value, numbers.Real) and key in _BEARING_KEYS:
            value = (value,) * 3
        return dataclasses.replace(self, **{label: dataclasses.replace(target, **{key: value})})

    def output_path(self) -> Path:
        """The HDF5 result file: ``[output] file``, else ``<config stem>.h5`` (``bevelsweep.h5``) here."""
        if self.output.file:
            return Path(self.output.file)
        from_file = self.source not in (None, DEFAULTS_SOURCE)
        return Path((Path(self.source).stem if from_file else "bevelsweep") + ".h5")

    def to_toml(self) -> str:
        """The fully resolved configuration as TOML text; :func:`loads_config` reads it back equal.

        The [parameters] keys that the physical inputs set are left out (as comments): they follow from
        [physical] when the text is read back.
        """
        lines = [f"# bevelsweep {__version__} resolved configuration (source: {self.source or 'code'})"]
        mapped = set_elsewhere(self)
        for name in SECTIONS:
            section = getattr(self, name)
            lines += ["", f"[{name}]"]
            for f in fields(section):
                value = getattr(section, f.name)
                if name == "parameters" and f.name in mapped:
                    lines.append(f"# {f.name} is set by {_owner_text(mapped[f.name])}")
                elif value is None and name == "physical":
                    lines.append(f"# {f.name} not given")
                elif value is None and name == "initial" and f.name == "x_n":  # derived: D + F, at each point
                    swept = {self.sweep.parameter, self.plane.parameter}
                    given = not {"D", "F"} & (set(mapped) | swept)
                    here = f" = {self.parameters.D + self.parameters.F:.12g} here" if given else ""
                    lines.append(f"# x_n not set: its default D + F{here} applies (the static deflection; "
                                 "derived at each point from its D and F)")
                elif value is None:  # a default derived from other keys: leave the key out
                    lines.append(f"# {f.name} not set: its default, derived from other keys, applies")
                else:
                    lines.append(f"{f.name} = {_toml_value(value)}")
        return "\n".join(lines) + "\n"


def _owner_text(owner):
    """How the key that sets a mapped [parameters] key is named in messages."""
    return owner if owner.startswith(("[", "the ")) else f"[physical] {owner}"


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)  # the shortest text that reads back to the same float; valid TOML
    if isinstance(value, str):
        return _quote(value)
    return "[" + ", ".join(map(_toml_value, value)) + "]"


# --- reading ------------------------------------------------------------------------------------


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
    table = tomllib.loads(Path(path).read_text(encoding="utf-8")) if path is not None else {}
    for text in overrides:
        section, key, value = parse_override(text)
        table.setdefault(section, {})[key] = value
    found = []
    for name, cls in SECTIONS.items():
        for f in fields(cls):
            check = f.metadata.get("check") if f.metadata else None
            value = table.get(name, {}).get(f.name)
            if (isinstance(check, _List) and check.broadcast and isinstance(value, numbers.Real)
                    and not isinstance(value, bool)):
                found.append((f"{name}.{f.name}", value))
    return found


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


def set_elsewhere(cfg):
    """{[parameters] key: what sets it} for a config: its physical inputs, a TE table and a swept [physical] key."""
    mapped = mapped_parameters(cfg.physical, cfg.model)
    section, _, key = cfg.sweep.parameter.rpartition(".")
    if section == "physical":
        for name in PHYSICAL_PARAMETERS[key]:
            mapped.setdefault(name, f"the swept [physical] {key}")
    return mapped


def _check_both_given(cfg, table, overridden, source):
    """Reject a [parameters] key that the physical inputs (or a TE table, or a swept physical key) set as well."""
    given = table.get("parameters", {})
    for name, owner in set_elsewhere(cfg).items():
        if name in given:
            culprit = OVERRIDE_SOURCE if ("parameters", name) in overridden else source
            raise ConfigError(f"parameters.{name}", given[name],
                              f"given together with {_owner_text(owner)}, which sets it; give one of them",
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
                hint = (_suggest(key, known) or (f" (it belongs in [{owners[0]}])" if owners else "")
                        or " (the keys are " + ", ".join(known) + ")")
                raise ConfigError(f"{name}.{key}", value, "unknown key" + hint, source=source)

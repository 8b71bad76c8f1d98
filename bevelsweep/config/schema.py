"""The schema of a run configuration: one frozen dataclass per TOML section, gathered in :class:`Config`.

Every field carries its check (:mod:`.checks`); a section checks its fields when it is built, and
checks that involve several keys run in ``_check_together``, so an invalid configuration object cannot
exist, whether it comes from a file, from ``--set`` or from code (``dataclasses.replace`` checks again).
The gear pair's checks read its geometry from the plain functions of :mod:`bevelsweep.gear.geometry`,
imported when a [gear] section is checked, so that reading the schema imports no numpy.
"""

import dataclasses
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from ..errors import MISSING, ConfigError
from ..version import __version__
from .checks import (FLAG, TEXT, Choice, Invalid, ListOf, OrNone, Section, WordOr, integer, real, setting, suggest,
                     toml_quote)

if TYPE_CHECKING:  # annotations only: the schema imports numpy in the methods that return arrays
    import numpy as np

DEFAULTS_SOURCE = "<defaults>"  # Config.source when no file was read
OVERRIDE_SOURCE = "--set"  # the source named by errors in command-line overrides

# --- sections -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class GearConfig(Section):
    """``[gear]``: the gear pair of paper Table 1 in named units, and what the mesh formulas need.

    Pairs (``teeth``, ``profile_shift``, ``inertia_kg_m2``) are ``(pinion, gear)``.
    """

    SECTION: ClassVar[str] = "gear"
    module_mm: float = setting(4.0, real(ge=0.05, le=200))  # from instrument gears to mill drives
    teeth: tuple[int, int] = setting((10, 16), ListOf(integer(ge=5), 2, "pinion, gear"))
    pressure_angle_deg: float = setting(25.0, real(ge=10, le=35))
    face_width_mm: float = setting(10.0, real(gt=0, le=2000))
    shaft_angle_deg: float = setting(90.0, real(ge=30, le=150))
    addendum_coefficient: float = setting(1.0, real(ge=0.5, le=1.5))
    clearance_coefficient: float = setting(0.25, real(ge=0, le=0.5))
    profile_shift: tuple[float, float] = setting((0.2809, -0.2809), ListOf(real(ge=-1, le=1), 2, "pinion, gear"))
    root_fillet_coefficient: float = setting(0.38, real(ge=0, le=0.5))
    bore_ratio: float = setting(2.0, real(ge=1.2, le=4))
    root_flank: bool = setting(False, FLAG)
    youngs_modulus_GPa: float = setting(206.0, real(ge=0.1, le=2000))  # from plastics to carbides
    poisson_ratio: float = setting(0.3, real(ge=0, le=0.5))
    density_kg_m3: float = setting(7850.0, real(ge=100, le=30000))
    inertia_kg_m2: str | tuple[float, float] = setting(
        "blank", WordOr("blank", "computed from the gear blanks", ListOf(real(gt=0), 2, "I_p, I_g")))
    slices: int = setting(20, integer(ge=1, le=500))
    quadrature_points: int = setting(48, integer(ge=8, le=400))  # = gear.stiffness.QUADRATURE_POINTS (tested)
    table_degree: int = setting(24, integer(ge=4, le=64))

    @property
    def outer_cone_distance_mm(self) -> float:
        """R_e = m z_p / (2 sin delta_p): :func:`bevelsweep.gear.geometry.plain_outer_cone_distance`."""
        from ..gear.geometry import plain_outer_cone_distance

        return plain_outer_cone_distance(self.module_mm, self.teeth, self.shaft_angle_deg)

    def contact_path(self) -> tuple[float, float, str]:
        """(contact ratio, mesh-in point N1A in base pitches, why there is no path) of the virtual spur pair:
        :func:`bevelsweep.gear.geometry.plain_contact_path` of this pair."""
        from ..gear.geometry import plain_contact_path

        return plain_contact_path(self.teeth, self.shaft_angle_deg, self.pressure_angle_deg,
                                  self.addendum_coefficient, self.profile_shift)

    def _check_together(self):
        from ..gear.geometry import plain_pitch_angles

        half = self.outer_cone_distance_mm / 2.0
        if not self.face_width_mm < half:
            raise ConfigError("gear.face_width_mm", self.face_width_mm,
                              f"must be < half the outer cone distance, {half:.4g} mm for this module, "
                              "teeth and shaft angle", effect="too wide",
                              related={f"gear.{k}": getattr(self, k) for k in ("module_mm", "teeth", "shaft_angle_deg")})
        delta_p, _ = plain_pitch_angles(self.teeth, self.shaft_angle_deg)
        delta_p = math.degrees(delta_p)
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


_XYZ = ListOf(real(ge=0), 3, "x, y, z", broadcast=True)  # the bearing triples of [parameters]


@dataclass(frozen=True, slots=True, kw_only=True)
class ParametersConfig(Section):
    """``[parameters]``: the dimensionless parameters of paper §3.1; triples are (x, y, z).

    ``rho_p``, ``rho_g`` are the mass ratios m_e/m_p, m_e/m_g that the mesh-force term of the pinion and gear
    bearing rows carries once each row is divided by its own mass (docs/model.md §5); 1 is the printed Eq. 37.
    """

    SECTION: ClassVar[str] = "parameters"
    omega: float = setting(1.3, real(gt=0))
    F: float = setting(0.14, real())
    epsilon: float = setting(0.2, real(ge=0))
    zeta: float = setting(0.05, real(ge=0))
    D: float = setting(1.0, real(ge=0))
    d: float = setting(1.0, real(ge=0))
    zeta_p: tuple[float, float, float] = setting((0.04, 0.04, 0.04), _XYZ)
    zeta_g: tuple[float, float, float] = setting((0.06, 0.06, 0.06), _XYZ)
    k_p: tuple[float, float, float] = setting((0.16, 0.16, 0.16), _XYZ)
    k_g: tuple[float, float, float] = setting((0.2, 0.2, 0.2), _XYZ)
    rho_p: float = setting(1.0, real(gt=0))
    rho_g: float = setting(1.0, real(gt=0))
    mu_d: float = setting(0.05, real(ge=0, le=1))
    mu_k: float = setting(0.05, real(ge=0, le=1))


SWEEPABLE = tuple(f.name for f in fields(ParametersConfig))  # every [parameters] key can be swept

_OPTIONAL_XYZ = OrNone(ListOf(real(ge=0), 3, "x, y, z"))


@dataclass(frozen=True, slots=True, kw_only=True)
class PhysicalConfig(Section):
    """``[physical]``: the dynamics inputs in physical units, mapped to ``[parameters]`` (paper §3.1, Eqs. 22, 37).

    Every key is optional (``None``: not given).  A key that is given sets the dimensionless
    parameters of :data:`PHYSICAL_PARAMETERS` (the mapping is :func:`bevelsweep.gear.physical.resolve`,
    docs/model.md §13); giving such a parameter in ``[parameters]`` as well is an error.  The
    masses ``mass_kg`` (default ``"blank"`` once needed) set the mass ratios ``rho_p``, ``rho_g`` whenever
    a bearing quantity is given physically or the masses are given.
    """

    SECTION: ClassVar[str] = "physical"
    speed_rpm: float | None = setting(None, OrNone(real(gt=0)))
    torque_Nm: float | None = setting(None, OrNone(real()))
    backlash_um: float | None = setting(None, OrNone(real(ge=0)))
    length_scale_um: float | None = setting(None, OrNone(real(gt=0)))
    te_amplitude_um: float | None = setting(None, OrNone(real(ge=0)))
    bearing_clearance_um: float | None = setting(None, OrNone(real(ge=0)))
    mesh_damping_N_s_per_m: float | None = setting(None, OrNone(real(ge=0)))
    mesh_stiffness_N_per_m: float | None = setting(None, OrNone(real(gt=0)))
    pinion_bearing_stiffness_N_per_m: tuple[float, float, float] | None = setting(None, _OPTIONAL_XYZ)
    gear_bearing_stiffness_N_per_m: tuple[float, float, float] | None = setting(None, _OPTIONAL_XYZ)
    pinion_bearing_damping_N_s_per_m: tuple[float, float, float] | None = setting(None, _OPTIONAL_XYZ)
    gear_bearing_damping_N_s_per_m: tuple[float, float, float] | None = setting(None, _OPTIONAL_XYZ)
    mass_kg: str | tuple[float, float] | None = setting(None, OrNone(
        WordOr("blank", "solid blanks bounded by the pitch cones", ListOf(real(gt=0), 2, "m_p, m_g"))))

    def given(self) -> tuple[str, ...]:
        """The names of the keys that are given, in field order."""
        return tuple(f.name for f in fields(self) if getattr(self, f.name) is not None)

    @property
    def masses_used(self) -> bool:
        """Whether the member masses enter: a bearing quantity is given physically, or the masses are."""
        return self.mass_kg is not None or any(getattr(self, k) is not None for k in _BEARING_KEYS)

    @property
    def has_length(self) -> bool:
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


def dimensionless_axis(parameter: str) -> str:
    """The [parameters] key a sweep of ``parameter`` moves along ("" when no single one: length_scale_um,
    mesh_stiffness_N_per_m): the key itself for a [parameters] sweep, the first key a [physical] key sets."""
    section, _, key = parameter.rpartition(".")
    if section != "physical":
        return parameter
    names = PHYSICAL_PARAMETERS[key]
    return names[0] if names else ""


def mapped_parameters(physical: "PhysicalConfig", model: "ModelConfig | None" = None) -> dict[str, str]:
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
class ModelConfig(Section):
    """``[model]``: which equations of motion and which mesh stiffness."""

    SECTION: ClassVar[str] = "model"
    dofs: str = setting("torsional-bending-axial", Choice(("torsional-bending-axial", "torsional")))
    stiffness: str = setting("micro-element", Choice(("micro-element", "constant", "harmonic", "table")))
    stiffness_amplitude: float = setting(0.0, real(ge=0, lt=1))
    coupling: str = setting("consistent", Choice(("consistent", "as-printed")))
    friction: bool = setting(True, FLAG)
    friction_signs: str = setting("consistent", Choice(("consistent", "as-printed")))
    transmission_error: str = setting("harmonic", Choice(("harmonic", "table")))
    table_file: str = setting("", TEXT)
    table_jumps: str | tuple[float, ...] = setting(
        "detect", WordOr("detect", "found from the table", ListOf(real(ge=0, lt=1))))
    te_harmonics: int = setting(8, integer(ge=1, le=64))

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
class IntegrationConfig(Section):
    """``[integration]``: the adaptive integrator, its event location and its limits."""

    SECTION: ClassVar[str] = "integration"
    rtol: float = setting(1e-8, real(ge=1e-14, le=1e-2))
    atol: float = setting(1e-10, real(gt=0))
    max_step: float = setting(0.25, real(gt=0, le=1))
    transient_periods: int = setting(500, integer(ge=0))
    record_periods: int = setting(300, integer(ge=1))
    max_steps_per_period: int = setting(100000, integer(ge=100))
    max_events_per_period: int = setting(1000, integer(ge=10))
    event_tolerance: float = setting(1e-13, real(ge=1e-16, le=1e-6))
    divergence: float = setting(1e6, real(gt=0))
    transient_mode: str = setting("converged", Choice(("fixed", "converged")))
    max_transient_periods: int = setting(500, integer(ge=0))
    unsettled_record_periods: int = setting(600, integer(ge=1))
    settle_tolerance: float = setting(1e-5, real(gt=0, le=1e-2))
    settle_cycles: int = setting(3, integer(ge=1))
    settle_min_periods: int = setting(10, integer(ge=0))
    settled_record_periods: int = setting(12, integer(ge=1))
    tangent_error: bool = setting(False, FLAG)
    max_record_periods: int = setting(2400, integer(ge=0))
    recheck_transient_periods: int = setting(2000, integer(ge=0))

    @property
    def unsettled_record(self) -> int:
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
class InitialConfig(Section):
    """``[initial]``: the initial state, in the order of :data:`STATE_NAMES`.

    ``x_n`` is ``None`` unless given: the run then starts at ``x_n = D + F``, the static deflection
    in drive-side contact.
    """

    SECTION: ClassVar[str] = "initial"
    x_p: float = setting(0.0, real())
    dx_p: float = setting(0.0, real())
    y_p: float = setting(0.0, real())
    dy_p: float = setting(0.0, real())
    z_p: float = setting(0.0, real())
    dz_p: float = setting(0.0, real())
    x_g: float = setting(0.0, real())
    dx_g: float = setting(0.0, real())
    y_g: float = setting(0.0, real())
    dy_g: float = setting(0.0, real())
    z_g: float = setting(0.0, real())
    dz_g: float = setting(0.0, real())
    x_n: float | None = setting(None, OrNone(real()))
    dx_n: float = setting(0.0, real())

    def state(self, parameters: "ParametersConfig") -> "np.ndarray":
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
        if not self.values and self.points > 1 and not math.isfinite(self.stop - self.start):
            raise ConfigError(None, None, "the range stop - start is larger than the largest number (1.8e308): "
                              "choose a narrower range", related={f"{s}.start": self.start, f"{s}.stop": self.stop})
        if self.points > MAX_POINTS:
            raise ConfigError(f"{s}.points", self.points, f"must be at most {MAX_POINTS} ({_POINTS_BOUND})")
        if len(self.values) > MAX_POINTS:
            raise ConfigError(f"{s}.values", MISSING, f"holds {len(self.values)} values: at most {MAX_POINTS} "
                              f"({_POINTS_BOUND})")

    def grid(self) -> "np.ndarray":
        """The values in the order given: ``values`` if any, else ``linspace(start, stop, points)``."""
        import numpy as np

        if self.values:
            return np.array(self.values)
        return np.linspace(self.start, self.stop, self.points)

    @property
    def size(self) -> int:
        """The number of grid values."""
        return len(self.values) if self.values else self.points


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepConfig(_Grid, Section):
    """``[sweep]``: the swept parameter, its grid, and how the grid is cut into parallel blocks."""

    SECTION: ClassVar[str] = "sweep"
    parameter: str = setting("omega", Choice(SWEEP_CHOICES))
    start: float = setting(0.5, real())
    stop: float = setting(3.0, real())
    points: int = setting(1000, integer(ge=1))
    values: tuple[float, ...] = setting((), ListOf(real()))
    direction: str = setting("up", Choice(("up", "down", "both")))
    continuation: bool = setting(True, FLAG)
    chunks: int = setting(8, integer(ge=1))
    chunk_transient_periods: int = setting(1000, integer(ge=0))

    @property
    def directions(self) -> int:
        """How many times the grid is run: 2 for ``direction = "both"``, else 1."""
        return 2 if self.direction == "both" else 1


NO_PLANE = ""  # [plane] parameter of a plain sweep


@dataclass(frozen=True, slots=True, kw_only=True)
class PlaneConfig(_Grid, Section):
    """``[plane]``: a second, outer, parameter axis; each of its values is a row, a sweep of ``[sweep]``."""

    SECTION: ClassVar[str] = "plane"
    parameter: str = setting(NO_PLANE, Choice((NO_PLANE, *SWEEP_CHOICES)))
    start: float = setting(0.0, real())
    stop: float = setting(0.5, real())
    points: int = setting(100, integer(ge=1))
    values: tuple[float, ...] = setting((), ListOf(real()))

    @property
    def enabled(self) -> bool:
        return self.parameter != NO_PLANE


@dataclass(frozen=True, slots=True, kw_only=True)
class BasinsConfig(Section):
    """``[basins]``: a grid of initial states over two state variables, and when two starts share an attractor."""

    SECTION: ClassVar[str] = "basins"
    variables: tuple[str, str] = setting(("x_n", "dx_n"), ListOf(Choice(STATE_NAMES), 2, "first axis, second axis"))
    start: tuple[float, float] = setting((-3.0, -3.0), ListOf(real(ge=-1e6, le=1e6), 2, "first axis, second axis"))
    stop: tuple[float, float] = setting((3.0, 3.0), ListOf(real(ge=-1e6, le=1e6), 2, "first axis, second axis"))
    points: tuple[int, int] = setting((41, 41), ListOf(integer(ge=1), 2, "first axis, second axis"))
    chunks: int = setting(16, integer(ge=1))
    tolerance: float = setting(1e-4, real(gt=0, lt=1))
    box_overlap: float = setting(0.5, real(gt=0, le=1))

    def _check_together(self):
        if self.variables[0] == self.variables[1]:
            raise ConfigError("basins.variables", list(self.variables), "must be two different state variables")
        for i in range(2):
            if self.points[i] > 1 and self.start[i] == self.stop[i]:
                raise ConfigError(f"basins.stop[{i}]", self.stop[i],
                                  f"must differ from start[{i}] = {self.start[i]:g} when points[{i}] > 1")

    def axes(self) -> "tuple[np.ndarray, np.ndarray]":
        """The two grid axes, ``linspace(start[i], stop[i], points[i])``."""
        import numpy as np

        return tuple(np.linspace(self.start[i], self.stop[i], self.points[i]) for i in range(2))

    @property
    def size(self) -> int:
        return self.points[0] * self.points[1]


SAMPLINGS = ("halton", "grid")  # [attractors] sampling: a quasi-random sequence, or a product grid


@dataclass(frozen=True, slots=True, kw_only=True)
class AttractorsConfig(_Grid, Section):
    """``[attractors]``: attractors and basin fractions along a parameter (``bevelsweep attractors``).

    At each value of ``parameter`` (the grid of ``values``, or ``linspace(start, stop, points)``) the same starts
    run: a box ``low`` .. ``high`` of the state ``variables`` (the others at ``[initial]``), sampled by a Halton
    sequence of ``starts`` points or a product grid of ``grid_points``; ``seeding`` adds starts on the neighbouring values'
    attractors, and ``match_distance`` (0: no limit) bounds how far an attractor may move from one value to the
    next and keep its identity (docs/model.md §19).
    """

    SECTION: ClassVar[str] = "attractors"
    parameter: str = setting("omega", Choice(SWEEP_CHOICES))
    start: float = setting(0.5, real())
    stop: float = setting(1.0, real())
    points: int = setting(11, integer(ge=1))
    values: tuple[float, ...] = setting((), ListOf(real()))
    variables: tuple[str, ...] = setting(("x_n", "dx_n"), ListOf(Choice(STATE_NAMES)))
    low: tuple[float, ...] = setting((-3.0, -3.0), ListOf(real(ge=-1e6, le=1e6)))
    high: tuple[float, ...] = setting((3.0, 3.0), ListOf(real(ge=-1e6, le=1e6)))
    sampling: str = setting("halton", Choice(SAMPLINGS))
    starts: int = setting(100, integer(ge=1))
    grid_points: tuple[int, ...] = setting((10, 10), ListOf(integer(ge=1)))
    seeding: bool = setting(True, FLAG)
    match_distance: float = setting(0.0, real(ge=0))
    block: int = setting(25, integer(ge=1))

    def _check_together(self):
        _Grid._check_together(self)
        k = len(self.variables)
        if k == 0 or len(set(self.variables)) != k:
            raise ConfigError("attractors.variables", list(self.variables), "must be one or more different state "
                              "variables")
        for key in ("low", "high") + (("grid_points",) if self.sampling == "grid" else ()):
            if len(getattr(self, key)) != k:
                raise ConfigError(f"attractors.{key}", list(getattr(self, key)),
                                  f"must hold one entry per variable ({k}: {', '.join(self.variables)})")
        for i in range(k):
            if not self.low[i] < self.high[i]:
                raise ConfigError(f"attractors.high[{i}]", self.high[i], f"must be > low[{i}] = {self.low[i]:g}")

    @property
    def start_count(self) -> int:
        """The starts at each value: ``starts``, or the product of ``grid``."""
        return math.prod(self.grid_points) if self.sampling == "grid" else self.starts


@dataclass(frozen=True, slots=True, kw_only=True)
class ContinuationConfig(Section):
    """``[continuation]``: periodic-orbit continuation in one parameter (``bevelsweep continue``, docs/model.md §11).

    The branch starts at the config's point (``[parameters]``, the value of ``parameter`` there) and is
    followed by pseudo-arclength continuation while the parameter stays in [``min``, ``max``].
    """

    SECTION: ClassVar[str] = "continuation"
    parameter: str = setting("omega", Choice(SWEEPABLE))
    min: float = setting(0.5, real())
    max: float = setting(3.0, real())
    period: int = setting(0, integer(ge=0, le=64))
    direction: str = setting("both", Choice(("both", "up", "down")))
    step: float = setting(0.01, real(gt=0))
    min_step: float = setting(1e-6, real(gt=0))
    max_step: float = setting(0.05, real(gt=0))
    max_steps: int = setting(400, integer(ge=1))
    tolerance: float = setting(1e-10, real(ge=1e-14, le=1e-4))
    newton_iterations: int = setting(8, integer(ge=2, le=50))
    fd_step: float = setting(1e-6, real(ge=1e-10, le=1e-2))
    locate_tolerance: float = setting(1e-8, real(ge=1e-13, le=1e-2))
    grazing: str = setting("stop", Choice(("stop", "continue")))
    switch_period_doubling: bool = setting(False, FLAG)
    samples_per_period: int = setting(256, integer(ge=16, le=65536))

    def _check_together(self):
        if not self.min < self.max:
            raise ConfigError("continuation.max", self.max, f"must be > min = {self.min:g}")
        if not self.min_step <= self.step <= self.max_step:
            raise ConfigError("continuation.step", self.step,
                              f"must lie in [min_step, max_step] = [{self.min_step:g}, {self.max_step:g}]")


@dataclass(frozen=True, slots=True, kw_only=True)
class LyapunovConfig(Section):
    """``[lyapunov]``: the top Lyapunov exponent (TLE)."""

    SECTION: ClassVar[str] = "lyapunov"
    enabled: bool = setting(True, FLAG)
    method: str = setting("variational", Choice(("variational", "two-trajectory")))
    renormalize_periods: int = setting(1, integer(ge=1))
    perturbation: float = setting(1e-8, real(gt=0))
    saltation: bool = setting(True, FLAG)


@dataclass(frozen=True, slots=True, kw_only=True)
class LabelConfig(Section):
    """``[label]``: how a recorded motion gets its n-p-q label."""

    SECTION: ClassVar[str] = "label"
    max_period: int = setting(12, integer(ge=1, le=64))
    tolerance: float = setting(1e-6, real(gt=0))
    chaos_threshold: float = setting(1e-3, real(gt=0))


@dataclass(frozen=True, slots=True, kw_only=True)
class OutputConfig(Section):
    """``[output]``: the HDF5 result file and what goes into it."""

    SECTION: ClassVar[str] = "output"
    file: str = setting("", TEXT)
    trajectory_samples_per_period: int = setting(64, integer(ge=4))
    store_lyapunov_history: bool = setting(True, FLAG)
    engineering_samples_per_period: int = setting(64, integer(ge=0))


SECTIONS = {cls.SECTION: cls for cls in (GearConfig, ParametersConfig, PhysicalConfig, ModelConfig,
                                         IntegrationConfig, InitialConfig, SweepConfig, PlaneConfig, BasinsConfig,
                                         AttractorsConfig, ContinuationConfig, LyapunovConfig, LabelConfig,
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
        except Invalid as bad:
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
    if isinstance(check, OrNone):
        check = check.other
    return check.item if isinstance(check, ListOf) else check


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
    attractors: AttractorsConfig = field(default_factory=AttractorsConfig)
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
            for section in ("basins", "attractors"):
                variables = getattr(self, section).variables
                frozen = [v for v in variables if v not in ("x_n", "dx_n")]
                if frozen:
                    raise ConfigError(f"{section}.variables", list(variables),
                                      f"{frozen[0]} does not move in the torsional model; use x_n and dx_n")
        _check_grid(self.attractors)
        along = self.attractors.size * self.attractors.start_count
        if along > MAX_GRID_POINTS:
            raise ConfigError("attractors.starts", self.attractors.start_count,
                              f"{self.attractors.size} values x {self.attractors.start_count} starts is more than "
                              f"{MAX_GRID_POINTS:,} runs, what one result file and run are sized for")
        # the continuation range must be valid for its parameter
        cont = self.continuation
        check = _parameter_check(cont.parameter)
        for key in ("min", "max"):
            value = getattr(cont, key)
            try:
                check(value)
            except Invalid as bad:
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

    def replace_parameter(self, name: str, value: float | Sequence[float]) -> "Config":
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
                                  f"is set by {owner_text(owner)}; sweep or set that instead")
        else:
            raise ConfigError(f"parameters.{name}", MISSING, "unknown parameter" + suggest(name, SWEEP_CHOICES))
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
                    lines.append(f"# {f.name} is set by {owner_text(mapped[f.name])}")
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
                    lines.append(f"{f.name} = {toml_value(value)}")
        return "\n".join(lines) + "\n"


_CONVERGED = 'with [integration] transient_mode = "converged" (the transient runs until the orbit settles)'
_FIXED = 'with [integration] transient_mode = "fixed" (every point integrates transient_periods, then records)'
_SETTLING = ("max_transient_periods", "unsettled_record_periods", "settle_tolerance", "settle_cycles",
             "settle_min_periods", "settled_record_periods", "max_record_periods")  # the converged mode's keys


def unused_keys(cfg: "Config") -> dict[str, str]:
    """{full key: with which setting it is unused} for the keys that the modes of ``cfg`` never read.

    A key listed here has no effect on any result of ``cfg`` (the mode that would read it is off), so a
    value given for it is a value someone may expect to matter; the loader says so in a note
    (:func:`bevelsweep.config.loader.ignored_notes`).
    """
    it, sw, model = cfg.integration, cfg.sweep, cfg.model
    out = {}
    if it.transient_mode == "converged":
        out["integration.transient_periods"] = _CONVERGED
        out["sweep.chunk_transient_periods"] = _CONVERGED
    else:
        out.update({f"integration.{k}": _FIXED for k in _SETTLING})
        if not sw.continuation:
            out["sweep.chunk_transient_periods"] = ("with [sweep] continuation = false (every point starts from "
                                                    "[initial] and integrates transient_periods)")
    if not sw.continuation:
        out["integration.recheck_transient_periods"] = ("with [sweep] continuation = false (it reruns a point after "
                                                        "which the chain settles)")
    if model.stiffness != "harmonic":
        out["model.stiffness_amplitude"] = f'with [model] stiffness = "{model.stiffness}" (it is the harmonic model\'s)'
    if model.stiffness != "table":
        out["model.table_jumps"] = f'with [model] stiffness = "{model.stiffness}" (it marks the jumps of a stiffness table)'
    if model.transmission_error != "table":
        out["model.te_harmonics"] = (f'with [model] transmission_error = "{model.transmission_error}" (it is the '
                                     "tabulated error's)")
    if model.stiffness != "micro-element":
        out["model.friction_signs"] = (f'with [model] stiffness = "{model.stiffness}" (the lumped contact has no '
                                       "friction)")
    elif not model.friction:
        out["model.friction_signs"] = "with [model] friction = false"
    return out


def owner_text(owner: str) -> str:
    """How the key that sets a mapped [parameters] key is named in messages."""
    return owner if owner.startswith(("[", "the ")) else f"[physical] {owner}"


def toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)  # the shortest text that reads back to the same float; valid TOML
    if isinstance(value, str):
        return toml_quote(value)
    return "[" + ", ".join(map(toml_value, value)) + "]"


def set_elsewhere(cfg: "Config") -> dict[str, str]:
    """{[parameters] key: what sets it} for a config: its physical inputs, a TE table and a swept [physical] key."""
    mapped = mapped_parameters(cfg.physical, cfg.model)
    section, _, key = cfg.sweep.parameter.rpartition(".")
    if section == "physical":
        for name in PHYSICAL_PARAMETERS[key]:
            mapped.setdefault(name, f"the swept [physical] {key}")
    return mapped


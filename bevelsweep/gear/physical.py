"""Physical inputs and the dimensionless parameters of paper §3.1 (Eqs. 22 and 37), both ways (numpy).

``[physical]`` gives a gearbox in rpm, N·m, µm, N/m, N·s/m and kg; :func:`resolve` maps it onto the
``[parameters]`` the kernels read, :func:`physical_values` maps any parameter set back, and
:func:`units_report` is the conversion table of ``bevelsweep units``.

Description
-----------
The scales (docs/model.md §13):

* base radii R_bj = r_bj cos δ_j: the virtual base radius of the mean slice times cos δ_j, the real
  base radius at the mean cone distance (the torque arm of the normal force about the gear axis over
  cos α_n); the paper's R'_bj are the virtual radii with the virtual inertias I_j / cos² δ_j, which
  gives the same m_e and F;
* inertias I_j about the gear axes (``[gear] inertia_kg_m2``, "blank": solid frustums bounded by the
  pitch cones), masses m_j (``[physical] mass_kg``, "blank": the same frustums);
* equivalent mass m_e = I_p I_g / (R_bp² I_g + R_bg² I_p), mean mesh stiffness k_av (the micro-element
  mean, a table's mean, or ``mesh_stiffness_N_per_m`` for the constant and harmonic models),
  ω_n = sqrt(k_av / m_e);
* the length unit b: ``length_scale_um``, else half the backlash (then D = 1).

The mapping (each line only for a key that is given)::

    ω = ω_h / ω_n,  ω_h = 2π z_p n_p / 60          F = (T_p / R_bp) / (m_e b ω_n²)
    D = D_n / b,  2 D_n = backlash                 d = d_b / b,  2 d_b = bearing clearance
    ε = e_a / b                                    ζ = C_m / (2 m_e ω_n)
    k_1j = k_pj / (m_p ω_n²),  k_2j = k_gj / (m_g ω_n²)
    ζ_1j = c_pj / (2 m_p ω_n),  ζ_2j = c_gj / (2 m_g ω_n)
    ρ_p = m_e / m_p,  ρ_g = m_e / m_g

The mean force is the paper's F̄ = (R_bp I_g T_p + R_bg I_p T_g) / (R_bp² I_g + R_bg² I_p) (its printed
denominator repeats R'_bp where m_e's R'_bg is meant) with the torques in balance, T_g = T_p R_bg / R_bp,
for which it is T_p / R_bp.

References
----------
Gou, Li & Zhu, Mech. Mach. Theory 171 (2022) 104779, §3.1, Eqs. 22, 37.
"""

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, TypeVar

import numpy as np

from .geometry import blank_mass, pair_geometry
from .tables import micro_element_key, model_key, tables_for_key

UM = 1e-6  # metres per micrometre
RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
C = TypeVar("C")  # a run configuration: resolve returns one of the type it is given


@dataclass(frozen=True)
class Scales:
    """What the mapping between physical and dimensionless quantities needs (SI units)."""

    base_radius_m: tuple       # (R_bp, R_bg), real base radii at the mean cone distance
    inertia_kg_m2: tuple       # (I_p, I_g) about the gear axes
    inertia_source: str        # "blank" or "given"
    mass_kg: tuple             # (m_p, m_g)
    mass_source: str           # "blank" or "given"
    masses_used: bool          # the masses enter the parameters (rho, bearing rows)
    equivalent_mass_kg: float  # m_e
    k_av_N_per_m: float
    k_source: str              # where k_av comes from
    omega_n: float             # rad/s
    length_m: float            # b (nan when not known)
    length_source: str
    pinion_teeth: int

    @property
    def force_N(self) -> float:
        """The force unit m_e b ω_n² (= k_av b): F_m = 1 is this many newtons."""
        return self.equivalent_mass_kg * self.length_m * self.omega_n ** 2

    @property
    def natural_frequency_Hz(self) -> float:
        return self.omega_n / (2.0 * math.pi)

    def mesh_frequency_Hz(self, omega: float) -> float:
        """f_h = ω ω_n / 2π of the dimensionless mesh frequency ``omega``."""
        return omega * self.omega_n / (2.0 * math.pi)

    def speed_rpm(self, omega: float) -> float:
        """The pinion speed of the dimensionless mesh frequency ``omega``: n_p = 60 ω ω_n / (2π z_p)."""
        return omega * self.omega_n / (RPM * self.pinion_teeth)


# [physical] keys that give a scale and set no [parameters] key by themselves
SCALE_KEYS = ("length_scale_um", "mesh_stiffness_N_per_m")


def mean_stiffness(cfg: Any) -> tuple[float, str]:
    """(k_av in N/m, where it comes from) for the model of ``cfg``."""
    stiffness = cfg.model.stiffness
    if stiffness in ("micro-element", "table"):
        return tables_for_key(model_key(cfg)).k_mean_N_per_m, f"{stiffness} mean"
    given = cfg.physical.mesh_stiffness_N_per_m
    if given is not None:
        return float(given), "[physical] mesh_stiffness_N_per_m"
    return tables_for_key(micro_element_key(cfg)).k_mean_N_per_m, "micro-element mean of [gear]"


def scales(cfg: Any) -> Scales:
    """The :class:`Scales` of ``cfg`` (cached by what they depend on)."""
    k_av, k_source = mean_stiffness(cfg)
    ph = cfg.physical
    return _scales(cfg.gear, float(k_av), k_source, ph.mass_kg, ph.masses_used, ph.length_scale_um, ph.backlash_um)


@lru_cache(maxsize=64)
def _scales(gear, k_av, k_source, mass_kg, masses_used, length_scale_um, backlash_um):
    geom = pair_geometry(gear)
    delta = geom.pitch_angle
    rb = geom.mean_base_radius_mm * np.cos(delta) * 1e-3
    inertia = geom.inertia_kg_m2
    if mass_kg is None or isinstance(mass_kg, str):
        mass = blank_mass(delta, geom.outer_cone_distance_mm, geom.face_width_mm, gear.density_kg_m3)
        mass_source = "blank"
    else:
        mass, mass_source = np.asarray(mass_kg, float), "given"
    ip, ig = inertia
    m_e = ip * ig / (rb[0] ** 2 * ig + rb[1] ** 2 * ip)
    if length_scale_um is not None:
        b, b_source = length_scale_um * UM, "[physical] length_scale_um"
    elif backlash_um is not None and backlash_um > 0:
        b, b_source = 0.5 * backlash_um * UM, "half the backlash"
    else:
        b, b_source = float("nan"), "not known"
    return Scales(
        base_radius_m=(float(rb[0]), float(rb[1])), inertia_kg_m2=(float(ip), float(ig)),
        inertia_source="blank" if isinstance(gear.inertia_kg_m2, str) else "given",
        mass_kg=(float(mass[0]), float(mass[1])), mass_source=mass_source, masses_used=bool(masses_used),
        equivalent_mass_kg=float(m_e), k_av_N_per_m=k_av, k_source=k_source, omega_n=math.sqrt(k_av / m_e),
        length_m=float(b), length_source=b_source, pinion_teeth=int(gear.teeth[0]),
    )


# --- the mapping, both ways ----------------------------------------------------------------------------------------


def dimensionless_values(given: Mapping[str, float | tuple[float, ...]], sc: Scales, *,
                         te_table: bool = False) -> dict[str, float | tuple[float, ...]]:
    """{[parameters] key: value} for the keys the physical inputs set (module description).

    Parameters
    ----------
    given : {[physical] key: value} of the physical inputs given (numbers; triples for the bearing keys)
    sc : Scales; its ``masses_used`` decides whether the mass ratios are set
    te_table : bool, the transmission error is tabulated (epsilon = 0: the table replaces it)
    """
    ph, wn, me, b = given, sc.omega_n, sc.equivalent_mass_kg, sc.length_m
    mp, mg = sc.mass_kg
    out = {}
    if ph.get("speed_rpm") is not None:
        out["omega"] = RPM * sc.pinion_teeth * ph["speed_rpm"] / wn
    if ph.get("torque_Nm") is not None:
        out["F"] = (ph["torque_Nm"] / sc.base_radius_m[0]) / (me * b * wn ** 2)
    if ph.get("backlash_um") is not None:
        out["D"] = 0.5 * ph["backlash_um"] * UM / b
    if ph.get("te_amplitude_um") is not None:
        out["epsilon"] = ph["te_amplitude_um"] * UM / b
    if ph.get("bearing_clearance_um") is not None:
        out["d"] = 0.5 * ph["bearing_clearance_um"] * UM / b
    if ph.get("mesh_damping_N_s_per_m") is not None:
        out["zeta"] = ph["mesh_damping_N_s_per_m"] / (2.0 * me * wn)
    for key, name, m in (("pinion_bearing_stiffness_N_per_m", "k_p", mp), ("gear_bearing_stiffness_N_per_m", "k_g", mg)):
        if ph.get(key) is not None:
            out[name] = tuple(k / (m * wn ** 2) for k in ph[key])
    for key, name, m in (("pinion_bearing_damping_N_s_per_m", "zeta_p", mp),
                         ("gear_bearing_damping_N_s_per_m", "zeta_g", mg)):
        if ph.get(key) is not None:
            out[name] = tuple(c / (2.0 * m * wn) for c in ph[key])
    if sc.masses_used:
        out["rho_p"], out["rho_g"] = me / mp, me / mg
    if te_table:
        out["epsilon"] = 0.0
    return out


def physical_values(parameters: Mapping[str, float | tuple[float, ...]],
                    sc: Scales) -> dict[str, float | tuple[float, ...]]:
    """Every dynamics input of ``parameters`` ({[parameters] key: value}, numbers) in physical units: a dict.

    Keys as in [physical] (and ``mass_kg`` from the mass ratios, m_j = m_e / ρ_j); the lengths and the
    torque are NaN when the length unit b is not known.
    """
    p, wn, me, b = parameters, sc.omega_n, sc.equivalent_mass_kg, sc.length_m
    mp, mg = me / p["rho_p"], me / p["rho_g"]
    return {
        "speed_rpm": p["omega"] * wn / (RPM * sc.pinion_teeth),
        "torque_Nm": p["F"] * me * b * wn ** 2 * sc.base_radius_m[0],
        "backlash_um": 2.0 * p["D"] * b / UM,
        "te_amplitude_um": p["epsilon"] * b / UM,
        "bearing_clearance_um": 2.0 * p["d"] * b / UM,
        "mesh_damping_N_s_per_m": 2.0 * p["zeta"] * me * wn,
        "pinion_bearing_stiffness_N_per_m": tuple(k * mp * wn ** 2 for k in p["k_p"]),
        "gear_bearing_stiffness_N_per_m": tuple(k * mg * wn ** 2 for k in p["k_g"]),
        "pinion_bearing_damping_N_s_per_m": tuple(2.0 * z * mp * wn for z in p["zeta_p"]),
        "gear_bearing_damping_N_s_per_m": tuple(2.0 * z * mg * wn for z in p["zeta_g"]),
        "mass_kg": (mp, mg),
    }


def given_inputs(physical: Any) -> dict[str, float | tuple[float, ...]]:
    """{[physical] key: value} of the keys a ``[physical]`` section gives (those not None)."""
    return {key: getattr(physical, key) for key in physical.given()}


def resolve(cfg: C) -> C:
    """``cfg`` with the [parameters] that its physical inputs (and a tabulated TE) set: what the kernels run.

    Returns ``cfg`` itself when nothing is mapped (no physical input but the scales of :data:`SCALE_KEYS`,
    no TE table); otherwise a copy with those parameters replaced (the physical inputs are kept, so
    resolving again gives the same config).  Cached by content.
    """
    if cfg.model.transmission_error != "table" and all(key in SCALE_KEYS for key in cfg.physical.given()):
        return cfg
    params = _resolved_parameters(cfg, model_key(cfg) if cfg.model.stiffness == "table" else None)
    if params == cfg.parameters:
        return cfg
    return dataclasses.replace(cfg, parameters=params)


@lru_cache(maxsize=256)
def _resolved_parameters(cfg, _table_stamp):
    values = dimensionless_values(given_inputs(cfg.physical), scales(cfg),
                                  te_table=cfg.model.transmission_error == "table")
    return dataclasses.replace(cfg.parameters, **values)


def te_coefficients(cfg: Any) -> np.ndarray:
    """(N, 2) array of the dimensionless harmonics (a_n / b, b_n / b) of a tabulated TE; empty without one."""
    if cfg.model.transmission_error != "table":
        return np.zeros((0, 2))
    from .cycletable import read_cycle_table, te_series

    table = read_cycle_table(cfg.model.table_file, cfg.gear.teeth[0])
    series = te_series(table, cfg.model.te_harmonics)
    return series.harmonics / scales(cfg).length_m


# --- the conversion table ---------------------------------------------------------------------------------------

QUANTITIES = (  # (physical key, label, unit, [parameters] key, symbol)
    ("speed_rpm", "pinion speed", "rpm", "omega", "ω"),
    ("torque_Nm", "pinion torque", "N m", "F", "F"),
    ("backlash_um", "backlash 2 D_n", "µm", "D", "D"),
    ("te_amplitude_um", "transmission-error amplitude", "µm", "epsilon", "ε"),
    ("bearing_clearance_um", "bearing clearance 2 d_b", "µm", "d", "d"),
    ("mesh_damping_N_s_per_m", "mesh damping C_m", "N s/m", "zeta", "ζ"),
    ("pinion_bearing_stiffness_N_per_m", "pinion bearing stiffness", "N/m", "k_p", "k_1j"),
    ("gear_bearing_stiffness_N_per_m", "gear bearing stiffness", "N/m", "k_g", "k_2j"),
    ("pinion_bearing_damping_N_s_per_m", "pinion bearing damping", "N s/m", "zeta_p", "ζ_1j"),
    ("gear_bearing_damping_N_s_per_m", "gear bearing damping", "N s/m", "zeta_g", "ζ_2j"),
    ("mass_kg", "masses m_p, m_g", "kg", ("rho_p", "rho_g"), "ρ_p, ρ_g"),
)


def _plain(v):
    if isinstance(v, tuple):
        return [float(x) for x in v]
    return float(v)


def units_report(cfg: Any) -> dict:
    """The conversion table of ``cfg`` as a JSON-ready dict (``bevelsweep units``).

    ``scales``: the derived quantities; ``quantities``: per dynamics input its physical value, the
    dimensionless value, and where it was given ("physical", "parameters", or the [model] key);
    ``mesh``: what the mesh model implies (for a table: the lumped reading and the fit).
    """
    sc = scales(cfg)
    res = resolve(cfg)
    par = res.parameters
    te_table = cfg.model.transmission_error == "table"
    mapped = set(dimensionless_values(given_inputs(cfg.physical), sc, te_table=te_table))  # the keys they set
    phys = physical_values(dataclasses.asdict(par), sc)
    given = set(cfg.physical.given())
    rows = []
    for key, label, unit, pname, symbol in QUANTITIES:
        names = pname if isinstance(pname, tuple) else (pname,)
        dimless = tuple(getattr(par, n) for n in names)
        source = "physical" if key in given else ("physical" if all(n in mapped for n in names) else "parameters")
        if names == ("epsilon",) and te_table:
            source = "[model] transmission_error = table"
        rows.append({"key": key, "quantity": label, "unit": unit, "physical": _plain(phys[key]),
                     "parameter": "/".join(names), "symbol": symbol,
                     "dimensionless": _plain(dimless if len(dimless) > 1 else dimless[0]), "source": source})
    omega = par.omega
    out = {
        "scales": {
            "base_radius_mm": [1e3 * r for r in sc.base_radius_m],
            "inertia_kg_m2": list(sc.inertia_kg_m2), "inertia_source": sc.inertia_source,
            "mass_kg": list(sc.mass_kg), "mass_source": sc.mass_source, "masses_used": sc.masses_used,
            "equivalent_mass_kg": sc.equivalent_mass_kg,
            "k_av_N_per_m": sc.k_av_N_per_m, "k_av_source": sc.k_source,
            "omega_n_rad_per_s": sc.omega_n, "natural_frequency_Hz": sc.natural_frequency_Hz,
            "length_scale_um": sc.length_m / UM if math.isfinite(sc.length_m) else None,
            "length_scale_source": sc.length_source,
            "force_scale_N": sc.force_N if math.isfinite(sc.length_m) else None,
            "mesh_frequency_Hz": sc.mesh_frequency_Hz(omega),
            "mean_mesh_force_N": par.F * sc.force_N if math.isfinite(sc.length_m) else None,
            "static_deflection_um": par.F * sc.length_m / UM if math.isfinite(sc.length_m) else None,
        },
        "quantities": rows,
        "mesh": mesh_reading(cfg),
    }
    return out


def mesh_reading(cfg: Any) -> dict:
    """What the stiffness model of ``cfg`` assumes about load sharing and friction, and its table fit."""
    m = cfg.model
    out = {"stiffness": m.stiffness, "transmission_error": m.transmission_error}
    if m.stiffness == "micro-element":
        out["contact"] = ("micro elements across the face width, load shares by inverse unitary potential, friction "
                          + ("on" if m.friction else "off"))
    elif m.stiffness == "table":
        t = tables_for_key(model_key(cfg))
        out["contact"] = ("one lumped contact along the line of action of Eq. 2 (r = (sin a cos d_g, sin a sin d_g, "
                          "cos a), h = 1), no load sharing, no friction (mu_d, mu_k unused); the back side reads "
                          "the same curve")
        out["table_file"] = m.table_file
        out["jumps"] = list(t.jumps)
        out["fit_residual_over_k_av"] = t.fit_residual
        out["k_min_N_per_m"], out["k_max_N_per_m"] = t.k_min_N_per_m, t.k_max_N_per_m
    else:
        out["contact"] = "one lumped contact along the line of action of Eq. 2, h = 1, no load sharing"
    if m.transmission_error == "table":
        from .cycletable import read_cycle_table, te_series

        series = te_series(read_cycle_table(m.table_file, cfg.gear.teeth[0]), m.te_harmonics)
        out["te_harmonics"] = m.te_harmonics
        out["te_amplitude_um"] = series.amplitude / UM
        out["te_fit_residual_rms_um"] = series.residual_rms / UM
    return out


__all__ = ["Scales", "scales", "mean_stiffness", "dimensionless_values", "physical_values", "given_inputs", "resolve",
           "te_coefficients", "units_report", "mesh_reading", "UM", "RPM", "SCALE_KEYS"]

"""ISO 6336-1 Method B resonance regimes of the pair from its own mesh stiffness and reduced mass (numpy).

ISO 6336-1 (Method B of the dynamic factor: clause 6.4 of the 2006 edition, whose equation numbers are quoted,
clause 6.5 of the 2019 edition) places the operating speed against the main resonance of the mesh, a single
mass–spring system of the reduced mass and the mean mesh stiffness:

    n_E1  = 30000 / (π z_1) · sqrt(c_γα / m_red)          [min⁻¹]      (Eq. 6)
    m_red = J*_1 J*_2 / (J*_1 r_b2² + J*_2 r_b1²)         [kg/mm]      (J* per unit face width; Eq. 30 solid)
    N     = n_1 / n_E1                                                  (Eq. 9)
    N_S   = 0.5 + 0.35 sqrt(F_t K_A / (100 b))  for F_t K_A / b < 100 N/mm, else 0.85   (Eqs. 11, 12)

    subcritical N <= N_S,  main resonance N_S < N <= 1.15,  intermediate 1.15 < N < 1.5,  supercritical N >= 1.5

with c_γα the mean mesh stiffness per unit face width in N/(mm·µm) and r_b the base radii in mm.  Here
c_γα = k_av / b (the model's own mean, not ISO's empirical c_γα of clause 9) and J*_j = I_j / b with the
inertias and real base radii of the physical scales, so m_red b = m_e and n_E1 is the speed whose mesh
frequency is ω_n: N equals the dimensionless mesh frequency ω.  F_t is the nominal tangential force at the
mean pitch circle of the pinion, F_t = T_1 / r_m1, r_m1 = (R_e − b/2) sin δ_1, and K_A = 1 (the mean torque of
the config is the load).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .geometry import pair_geometry
from .physical import RPM, physical_values, resolve, scales

if TYPE_CHECKING:
    from typing import Any

MAIN_RESONANCE_TOP = 1.15   # N: upper end of the main resonance range
SUPERCRITICAL = 1.5         # N: start of the supercritical range
N_S_HIGH_LOAD = 0.85        # N_S for F_t K_A / b >= 100 N/mm
LOW_LOAD_N_PER_MM = 100.0
RANGES = ("subcritical", "main resonance", "intermediate", "supercritical")


def resonance_speed_rpm(z1: int, c_gamma_alpha: float, m_red: float) -> float:
    """n_E1 in min⁻¹ (Eq. 6): ``c_gamma_alpha`` in N/(mm·µm), ``m_red`` in kg/mm."""
    return 30000.0 / (math.pi * z1) * math.sqrt(c_gamma_alpha / m_red)


def reduced_mass(inertia_kg_m2: tuple[float, float], base_radius_mm: tuple[float, float],
                 face_width_mm: float) -> float:
    """m_red in kg/mm of inertias about the gear axes and base radii, per unit face width."""
    j1, j2 = (i * 1e6 / face_width_mm for i in inertia_kg_m2)  # kg mm² per mm of face width
    r1, r2 = base_radius_mm
    return j1 * j2 / (j1 * r2 ** 2 + j2 * r1 ** 2)


def main_resonance_start(load_per_width: float | None) -> float:
    """N_S (Eqs. 11, 12) for the specific load F_t K_A / b in N/mm (None: unknown, the high-load 0.85)."""
    if load_per_width is None or not math.isfinite(load_per_width) or load_per_width >= LOW_LOAD_N_PER_MM:
        return N_S_HIGH_LOAD
    return 0.5 + 0.35 * math.sqrt(abs(load_per_width) / LOW_LOAD_N_PER_MM)


def regime(N: float, n_s: float) -> str:
    """The name of the range of the resonance ratio ``N`` (one of :data:`RANGES`)."""
    if N <= n_s:
        return RANGES[0]
    if N <= MAIN_RESONANCE_TOP:
        return RANGES[1]
    if N < SUPERCRITICAL:
        return RANGES[2]
    return RANGES[3]


@dataclass(frozen=True)
class ResonanceRegimes:
    """The Method B ranges of a pair: boundaries as resonance ratios N, pinion speeds and dimensionless ω."""

    c_gamma_alpha: float      # N/(mm µm), k_av / b
    m_red: float              # kg/mm
    n_E1_rpm: float
    load_per_width: float | None  # F_t K_A / b in N/mm (None: no torque known)
    N_S: float
    boundaries_N: tuple       # (N_S, 1.15, 1.5)
    boundaries_rpm: tuple
    boundaries_omega: tuple
    operating_N: float | None     # N of the config's speed (None without one)

    @property
    def operating_regime(self) -> str | None:
        return None if self.operating_N is None else regime(self.operating_N, self.N_S)

    def ranges_rpm(self) -> list[tuple[str, float, float]]:
        """[(name, low rpm, high rpm)] of the four ranges (0 and infinity at the ends)."""
        edges = (0.0, *self.boundaries_rpm, math.inf)
        return [(name, edges[i], edges[i + 1]) for i, name in enumerate(RANGES)]

    def ranges_omega(self) -> list[tuple[str, float, float]]:
        """[(name, low ω, high ω)] of the four ranges."""
        edges = (0.0, *self.boundaries_omega, math.inf)
        return [(name, edges[i], edges[i + 1]) for i, name in enumerate(RANGES)]


def resonance_regimes(cfg: Any) -> ResonanceRegimes:
    """The :class:`ResonanceRegimes` of ``cfg``: its k_av, inertias, base radii and mean torque."""
    sc = scales(cfg)
    geom = pair_geometry(cfg.gear)
    b = geom.face_width_mm
    c = sc.k_av_N_per_m * 1e-6 / b  # N/m → N/(mm·µm) per mm of face width
    m_red = reduced_mass(sc.inertia_kg_m2, tuple(1e3 * r for r in sc.base_radius_m), b)
    z1 = sc.pinion_teeth
    n_e1 = resonance_speed_rpm(z1, c, m_red)
    res = resolve(cfg)
    torque = cfg.physical.torque_Nm
    if torque is None and math.isfinite(sc.length_m):
        torque = physical_values(res.parameters, sc)["torque_Nm"]
    load = None
    if torque is not None:
        r_m1 = (geom.outer_cone_distance_mm - 0.5 * b) * math.sin(geom.pitch_angle[0])  # mm
        load = abs(torque) * 1e3 / r_m1 / b  # F_t / b with K_A = 1, N/mm
    n_s = main_resonance_start(load)
    bounds = (n_s, MAIN_RESONANCE_TOP, SUPERCRITICAL)
    rpm = tuple(N * n_e1 for N in bounds)
    omega = tuple(RPM * z1 * n / sc.omega_n for n in rpm)
    speed = cfg.physical.speed_rpm
    return ResonanceRegimes(c_gamma_alpha=c, m_red=m_red, n_E1_rpm=n_e1, load_per_width=load, N_S=n_s,
                            boundaries_N=bounds, boundaries_rpm=rpm, boundaries_omega=omega,
                            operating_N=None if speed is None else speed / n_e1)


def regimes_report(cfg: Any) -> dict[str, Any]:
    """:func:`resonance_regimes` as a JSON-ready dict (``bevelsweep units``); an open upper end is None."""
    r = resonance_regimes(cfg)

    def finite(v):
        return v if math.isfinite(v) else None

    lows_n, highs_n = (0.0, *r.boundaries_N), (*r.boundaries_N, math.inf)
    ranges = [{"range": name, "N": [lo_n, finite(hi_n)], "rpm": [lo, finite(hi)], "omega": [lo_w, finite(hi_w)]}
              for (name, lo, hi), (_, lo_w, hi_w), lo_n, hi_n in zip(r.ranges_rpm(), r.ranges_omega(), lows_n, highs_n)]
    return {
        "method": "ISO 6336-1 Method B (Eqs. 6, 9, 11, 12, 30), c_gamma_alpha = k_av / b, K_A = 1",
        "c_gamma_alpha_N_per_mm_um": r.c_gamma_alpha, "m_red_kg_per_mm": r.m_red, "n_E1_rpm": r.n_E1_rpm,
        "load_per_width_N_per_mm": r.load_per_width, "N_S": r.N_S, "ranges": ranges,
        "operating_N": r.operating_N, "operating_range": r.operating_regime,
    }


__all__ = ["resonance_speed_rpm", "reduced_mass", "main_resonance_start", "regime", "ResonanceRegimes",
           "resonance_regimes", "regimes_report", "RANGES", "MAIN_RESONANCE_TOP", "SUPERCRITICAL"]

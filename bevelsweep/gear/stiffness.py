"""Time-varying mesh stiffness by the potential-energy method on the virtual spur gears (paper §2.3).

Per slice ``o`` and tooth pair ``i`` the compliances of the contact (Hertz, Eq. 14) and of each
tooth (bending, shear, axial compression, Eqs. 15-17; fillet foundation, Eq. 18) add in series;
slices add in parallel and so do the pairs in contact (Eq. 21, one foundation term per gear).

Description
-----------
The tooth is a non-uniform cantilever on the base circle (Yang & Lin 1987; Tian 2004).  With the
involute parametrised by the angle ``a`` in ``[-alpha_1, alpha_2]`` (``alpha_1`` the load angle,
``alpha_2`` the half tooth angle on the base circle), lengths in units of ``r_b``::

    x(a) = cos a - (alpha_2 - a) sin a        h(a) = sin a + (alpha_2 - a) cos a
    dx   = (alpha_2 - a) cos a da

    1/k_b = int 3 (1 - cos(alpha_1) x)^2 / (2 E b h^3) dx           (bending, Eq. 15)
    1/k_s = int 1.2 (1 + nu) cos^2(alpha_1) / (E b h) dx             (shear, Eq. 17)
    1/k_a = int sin^2(alpha_1) / (2 E b h) dx                         (axial, Eq. 16)
    1/k_h = 4 (1 - nu^2) / (pi E b)                                   (Hertz, Eq. 14)

with ``alpha_2 = pi/(2 z) + inv(alpha_n) + 2 x tan(alpha_n)/z`` (Eq. 19 with the profile-shift term
the print drops) and ``alpha_1 = tan(alpha_c) - alpha_2`` at a contact of pressure angle
``alpha_c``.  When the root circle lies below the base circle the tooth is clamped on the base
circle (the integrals above); with ``root_flank`` the part between them is added as a beam of
constant half thickness ``r_b sin(alpha_2)`` (integrated in closed form, Chen & Shao 2011).  When
the root lies above the base circle, the involute integral stops at the root circle.  The fillet
foundation (Sainsot, Velex & Duverger 2004) is::

    1/k_f = cos^2(alpha_1)/(E b) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2(alpha_1))]

with ``u_f = r_b/cos(alpha_1) - r_f`` (load line on the tooth centreline to the root circle),
``S_f = 2 r_f theta_f`` the root arc thickness, and ``L*, M*, P*, Q*`` the polynomials of
:data:`SAINSOT` in ``h_f = r_f/r_int`` and ``theta_f``.  Integrals use Gauss-Legendre quadrature.

References
----------
Tian, MSc thesis, Univ. Alberta (2004); Yang & Lin, J. Mech. Transm. Autom. Des. 109 (1987);
Sainsot, Velex & Duverger, J. Mech. Des. 126 (2004) 748-752; Chen & Shao, Eng. Fail. Anal. 18
(2011) 2149-2164; Gou, Li & Zhu (2022) Eqs. 14-21.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .geometry import DRIVE, GEAR, PINION, contact_kinematics, pair_positions

if TYPE_CHECKING:
    from numpy.typing import ArrayLike
    from .geometry import PairGeometry

COMPONENTS = ("hertz", "bending", "shear", "axial", "foundation")  # order of the compliance axis
QUADRATURE_POINTS = 48  # Gauss-Legendre points of each potential-energy integral (the [gear] quadrature_points default)
_MM = 1e-3  # metres per millimetre

# Sainsot et al. (2004) Table: X* = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F
SAINSOT = np.array([
    #  A           B            C            D            E        F
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],  # L*
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],  # M*
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],  # P*
    [-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904],  # Q*
])


@dataclass(frozen=True)
class MeshStiffness:
    """Mesh stiffness at a set of phases of one contact side.

    Attributes
    ----------
    phi : ndarray, shape (P,), mesh phases
    contact : ndarray of bool, shape (2, P), pair 0 = entering, pair 1 = leaving
    u : ndarray, shape (2, P), drive-equivalent path positions (base pitches from A)
    k : ndarray, shape (P,), total mesh stiffness, N/m
    k_pair : ndarray, shape (2, P), stiffness of each pair (0 when not in contact), N/m
    k_slice : ndarray, shape (2, P, N), stiffness of each pair in each slice, N/m
    compliance : ndarray, shape (5, 2, P, N), m/N, components in :data:`COMPONENTS` order, each
        summed over pinion and gear tooth (Hertz once); computed also for pairs out of contact
        (at the clipped position), so use ``contact`` to mask.
    """

    phi: np.ndarray
    contact: np.ndarray
    u: np.ndarray
    k: np.ndarray
    k_pair: np.ndarray
    k_slice: np.ndarray
    compliance: np.ndarray


def hertz_compliance(width_m: ArrayLike, E: float, nu: float) -> np.ndarray:
    """Eq. 14: 1/k_h = 4 (1 - nu^2) / (pi E b), m/N."""
    return 4.0 * (1.0 - nu**2) / (np.pi * E * np.asarray(width_m))


def foundation_coefficients(h_f: ArrayLike, theta_f: ArrayLike) -> np.ndarray:
    """Sainsot's L*, M*, P*, Q* at root/bore ratio ``h_f`` and root half angle ``theta_f``."""
    h, t = np.asarray(h_f, float), np.asarray(theta_f, float)
    basis = np.stack(np.broadcast_arrays(1 / t**2, h**2, h / t, 1 / t, h, np.ones_like(h * t)))
    return np.tensordot(SAINSOT, basis, axes=(1, 0))


def tooth_compliance(rb: ArrayLike, rf: ArrayLike, alpha2: float, alpha1: ArrayLike, width_m: ArrayLike, E: float,
                     nu: float, r_int: ArrayLike, quadrature_points: int = QUADRATURE_POINTS,
                     flank: bool = False) -> np.ndarray:
    """Bending, shear, axial and fillet-foundation compliance of one tooth, m/N.

    Parameters
    ----------
    rb, rf : array_like, base and root radius (any length unit; only ratios enter)
    alpha2 : float, half tooth angle on the base circle, rad
    alpha1 : array_like, load angle, rad (broadcast against ``rb``)
    width_m : array_like, slice face width, m
    E, nu : float, Young's modulus (Pa) and Poisson's ratio
    r_int : array_like, bore radius (same unit as ``rb``)
    quadrature_points : int, Gauss-Legendre points on the involute
    flank : bool, where the root circle lies below the base circle, add the part between them as a
        beam of constant half thickness (else the tooth is clamped on the base circle)

    Returns
    -------
    ndarray, shape (4,) + broadcast shape: bending, shear, axial, foundation.
    """
    rb, rf, alpha1 = np.broadcast_arrays(*(np.asarray(v, float) for v in (rb, rf, alpha1)))
    ratio = rf / rb
    t_root = np.sqrt(np.clip(ratio**2 - 1.0, 0.0, None))  # roll angle of the root circle if above r_b
    a_low = alpha2 - t_root  # involute parameter where the tooth meets the root (or base) circle
    nodes, weights = np.polynomial.legendre.leggauss(quadrature_points)
    half = 0.5 * (a_low + alpha1)[..., None]
    a = 0.5 * (a_low - alpha1)[..., None] + half * nodes
    w = half * weights
    t = alpha2 - a
    x = np.cos(a) - t * np.sin(a)
    h = np.sin(a) + t * np.cos(a)
    dx = t * np.cos(a)
    ca, sa = np.cos(alpha1), np.sin(alpha1)
    bend = np.sum(w * 1.5 * (1.0 - ca[..., None] * x) ** 2 * dx / h**3, axis=-1)
    shear = 1.2 * (1.0 + nu) * ca**2 * np.sum(w * dx / h, axis=-1)
    axial = 0.5 * sa**2 * np.sum(w * dx / h, axis=-1)
    hb = np.sin(alpha2)  # half thickness on the base circle / r_b
    below = ratio < 1.0
    if flank:  # the part between root and base circle (where r_f < r_b) as a constant-section beam
        xr = np.sqrt(np.clip(ratio**2 - hb**2, 0.0, None))
        xb = np.cos(alpha2)
        length = np.where(below, xb - xr, 0.0)
        bend = bend + np.where(below, ((1 - ca * xr) ** 3 - (1 - ca * xb) ** 3) / (3 * ca) * 1.5 / hb**3, 0.0)
        shear = shear + 1.2 * (1.0 + nu) * ca**2 * length / hb
        axial = axial + 0.5 * sa**2 * length / hb
    # fillet foundation (Sainsot 2004) on the root circle
    h_root = np.where(below, hb, np.sin(a_low) + t_root * np.cos(a_low))  # half thickness / r_b
    theta_f = np.arcsin(np.clip(h_root / ratio, -1.0, 1.0))
    s_f = 2.0 * theta_f * ratio
    u_f = 1.0 / ca - ratio
    lc, mc, pc, qc = foundation_coefficients(rf / r_int, theta_f)
    found = ca**2 * (lc * (u_f / s_f) ** 2 + mc * (u_f / s_f) + pc * (1.0 + qc * np.tan(alpha1) ** 2))
    return np.stack([bend, shear, axial, found]) / (E * np.asarray(width_m))


def pair_compliance(geom: PairGeometry, u: ArrayLike, quadrature_points: int = QUADRATURE_POINTS) -> np.ndarray:
    """Compliance components of a tooth pair at drive-equivalent positions ``u`` (base pitches).

    Returns
    -------
    ndarray, shape (5,) + u.shape + (N,), m/N in :data:`COMPONENTS` order (pinion + gear).
    """
    kin = contact_kinematics(geom, u)
    width = geom.slice_width_mm * _MM
    E, nu = geom.youngs_modulus_Pa, geom.poisson_ratio
    out = np.zeros((5,) + kin["S_p"].shape)
    out[0] = hertz_compliance(width, E, nu)
    for j, s in ((PINION, kin["S_p"]), (GEAR, kin["S_g"])):
        rb = geom.base_radius_mm[j]
        alpha1 = s / rb - geom.half_tooth_angle[j]  # tan(alpha_c) - alpha_2
        out[1:] += tooth_compliance(rb, geom.root_radius_mm[j], geom.half_tooth_angle[j], alpha1,
                                    width, E, nu, geom.bore_radius_mm[j], quadrature_points, geom.root_flank)
    return out


def mesh_stiffness(geom: PairGeometry, phi: ArrayLike, side: int = DRIVE, *, quadrature_points: int = QUADRATURE_POINTS,
                   state_phi: ArrayLike | None = None) -> MeshStiffness:
    """Mesh stiffness over mesh phases ``phi`` of one contact side.

    Parameters
    ----------
    geom : PairGeometry
    phi : array_like, mesh phases in [0, 1]
    side : int, DRIVE (0) or BACK (1)
    quadrature_points : int
    state_phi : array_like, optional, phases that decide which pairs touch (see
        :func:`bevelsweep.gear.geometry.pair_positions`)

    Returns
    -------
    MeshStiffness
    """
    phi = np.atleast_1d(np.asarray(phi, float))
    u, contact = pair_positions(geom, side, phi, state_phi)
    comp = pair_compliance(geom, np.clip(u, 0.0, geom.contact_ratio), quadrature_points)
    k_slice = np.where(contact[..., None], 1.0 / comp.sum(axis=0), 0.0)
    k_pair = k_slice.sum(axis=-1)
    return MeshStiffness(phi=phi, contact=contact, u=u, k=k_pair.sum(axis=0), k_pair=k_pair,
                         k_slice=k_slice, compliance=comp)


def mean_stiffness(geom: PairGeometry, *, quadrature_points: int = QUADRATURE_POINTS, points: int = 32) -> float:
    """Mean drive-side mesh stiffness over one cycle, N/m (Gauss-Legendre on each zone)."""
    nodes, weights = np.polynomial.legendre.leggauss(points)
    total = 0.0
    for lo, hi in ((0.0, geom.contact_ratio - 1.0), (geom.contact_ratio - 1.0, 1.0)):
        phi = 0.5 * (hi + lo) + 0.5 * (hi - lo) * nodes
        ms = mesh_stiffness(geom, phi, DRIVE, quadrature_points=quadrature_points,
                            state_phi=np.full_like(phi, 0.5 * (hi + lo)))
        total += 0.5 * (hi - lo) * np.dot(weights, ms.k)
    return total


def component_stiffness(ms: MeshStiffness) -> np.ndarray:
    """The mesh stiffness each compliance component alone would give, at each phase of a :class:`MeshStiffness`.

    Returns
    -------
    ndarray, shape (5, P), N/m, in :data:`COMPONENTS` order: Σ over the pairs in contact and the slices of
    1 / c_component (the contacts in parallel, as for the total)
    """
    c = ms.contact[None, ..., None]
    return np.where(c, 1.0 / ms.compliance, 0.0).sum(axis=(1, 3))


def component_summary(ms: MeshStiffness) -> dict[str, tuple[float, float]]:
    """Per-component summary of a :class:`MeshStiffness` on a uniform phase grid.

    Returns a dict ``{component: (stiffness_N_per_m, deflection_share)}``:  the mean over the
    phases of the mesh stiffness that component alone would give (all contacts in parallel), and
    the mean fraction of the mesh deflection it causes (each pair's compliance share, weighted by
    the pair's load, i.e. by its stiffness).
    """
    c = ms.contact[..., None]
    total = ms.compliance.sum(axis=0)
    alone = component_stiffness(ms)
    out = {}
    for n, name in enumerate(COMPONENTS):
        share = np.where(c, ms.k_slice * ms.compliance[n] / total, 0.0).sum(axis=(0, 2)) / ms.k
        out[name] = (float(alone[n].mean()), float(share.mean()))
    return out

"""Straight bevel gear pair as slices of virtual (Tredgold back-cone) spur gears (paper §2.1).

The face width is cut into ``N`` slices; slice ``o`` sits at cone distance
``R_o = R_e - b + (o - 1/2) b/N`` and is an independent virtual spur gear pair with local
module ``m_o = m R_o/R_e`` and virtual tooth numbers ``z_v = z / cos(delta)``.  Every length of a
slice is proportional to ``m_o``, so the contact ratio, the zone fractions and the position of
the pitch point (in base pitches) are the same in every slice.

Positions on the path of contact are measured in base pitches from the mesh-in point ``A`` of the
drive side (``u = 0`` at A, ``u = eps`` at D).  A pair on the back side at path position ``s'``
(measured from its own mesh-in point, the pinion tip) touches the pinion where the drive-side pair
at ``u = eps - s'`` does (Appendix A, symmetric teeth), so every contact is described by its
*drive-equivalent* position ``u``.

Mesh phase: ``phi`` in [0, 1) of one mesh cycle (one base pitch).  On each side the pair that
enters at ``phi = 0`` sits at path position ``phi``; the pair that entered one cycle earlier sits
at ``phi + 1`` and is in contact while ``phi < eps - 1`` (double zone ``[0, eps - 1)``, single
zone ``[eps - 1, 1)``, paper Eq. 45).

References
----------
Gou, Li & Zhu, Mech. Mach. Theory 171 (2022) 104779, Eqs. 13, 28-36, 45 and Appendix A.
"""

import math
from dataclasses import dataclass

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

DRIVE, BACK = 0, 1  # contact sides, the index used by every table
PINION, GEAR = 0, 1  # member index of the (2, ...) arrays
_MM = 1e-3  # metres per millimetre


def involute(a: ArrayLike) -> np.ndarray:
    """inv(a) = tan(a) - a."""
    return np.tan(a) - a


def _inverse_involute(v):
    """Solve inv(a) = v for a in (0, pi/2) by Newton's method (v >= 0)."""
    a = np.cbrt(3.0 * v)  # inv(a) ~ a^3/3 for small a
    for _ in range(40):
        step = (involute(a) - v) / np.tan(a) ** 2
        a = a - step
        if abs(step) < 1e-15:
            break
    return a


@dataclass(frozen=True)
class PairGeometry:
    """Geometry of the virtual spur gear pairs of all slices.

    Arrays indexed ``(2, N)`` are ``[pinion, gear] x slice``; lengths in millimetres, angles in
    radians.  Build it with :func:`pair_geometry` (bevel pair) or :func:`spur_geometry`.
    """

    pitch_angle: np.ndarray  # (2,) delta_p, delta_g (0 for a spur pair)
    shaft_angle: float  # Sigma
    outer_cone_distance_mm: float  # R_e (nan for a spur pair)
    face_width_mm: float  # b
    cone_distance_mm: np.ndarray  # (N,) R_o of the slice centres
    slice_width_mm: np.ndarray  # (N,) b_o = b/N
    module_mm: np.ndarray  # (N,) m_o
    teeth: np.ndarray  # (2,) real tooth numbers
    virtual_teeth: np.ndarray  # (2,) z_v = z/cos(delta)
    profile_shift: np.ndarray  # (2,) x
    pressure_angle: float  # alpha_n (generating)
    working_pressure_angle: float  # alpha' of the virtual pair
    pitch_radius_mm: np.ndarray  # (2, N) r_v
    base_radius_mm: np.ndarray  # (2, N) r_b
    tip_radius_mm: np.ndarray  # (2, N) r_a
    root_radius_mm: np.ndarray  # (2, N) r_f
    base_pitch_mm: np.ndarray  # (N,) p_b = pi m_o cos(alpha_n)
    contact_ratio: float  # eps (same for every slice)
    start_u: float  # S_p at A in base pitches: distance N1-A / p_b
    line_u: float  # tangent length N1N2 in base pitches: (r_bp + r_bg) tan(alpha')/p_b
    pitch_u: float  # position of the pitch point P on the drive path, base pitches from A
    half_tooth_angle: np.ndarray  # (2,) alpha_2: half tooth angle on the base circle
    mean_base_radius_mm: np.ndarray  # (2,) R'_b: virtual base radius of the mean slice
    arm_ratio: np.ndarray  # (N,) p_o = R_bpo/R'_bp = R_bgo/R'_bg
    inertia_kg_m2: np.ndarray  # (2,) I_p, I_g about the gear axes
    torsion_weight: np.ndarray  # (2,) w_p, w_g of the friction-moment term of h
    bore_radius_mm: np.ndarray  # (2,) fixed bore radius of each virtual gear (fillet foundation)
    root_flank: bool  # the tooth between root and base circle as a constant-section beam (else clamped on r_b)
    youngs_modulus_Pa: float
    poisson_ratio: float

    @property
    def slices(self) -> int:
        return self.cone_distance_mm.size

    @property
    def double_zone_fraction(self) -> float:
        return self.contact_ratio - 1.0

    def pitch_phase(self, side: int) -> float:
        """Phase in [0, 1) at which a pair crosses the pitch point on ``side``; nan if never."""
        u = self.pitch_u if side == DRIVE else self.contact_ratio - self.pitch_u
        return float(u % 1.0) if 0.0 < u < self.contact_ratio else float("nan")


# --- construction ---------------------------------------------------------------------------


def pitch_angles(teeth: ArrayLike, shaft_angle: float) -> np.ndarray:
    """Pitch cone angles: tan(delta_p) = sin(Sigma) / (z_g/z_p + cos(Sigma))."""
    zp, zg = teeth
    dp = np.arctan2(np.sin(shaft_angle), zg / zp + np.cos(shaft_angle))
    return np.array([dp, shaft_angle - dp])


def _virtual_pair(module_mm, z_v, x, alpha, ha, c):
    """Radii (2, N), base pitch, working pressure angle of virtual spur pairs of modules m_o."""
    m = np.asarray(module_mm, float)[None, :]
    zv = np.asarray(z_v, float)[:, None]
    xs = np.asarray(x, float)[:, None]
    r = 0.5 * m * zv
    rb = r * np.cos(alpha)
    ra = r + (ha + xs) * m
    rf = r - (ha + c - xs) * m
    # working pressure angle of the virtual pair at the zero-backlash centre distance
    inv_w = involute(alpha) + 2.0 * (x[0] + x[1]) * np.tan(alpha) / (z_v[0] + z_v[1])
    alpha_w = _inverse_involute(inv_w) if abs(x[0] + x[1]) > 1e-14 else alpha
    pb = np.pi * m[0] * np.cos(alpha)
    return r, rb, ra, rf, pb, alpha_w


def _contact_path(rb, ra, pb, alpha_w):
    """Contact ratio and path positions (base pitches) from the radii of one slice."""
    line = (rb[0] + rb[1]) * np.tan(alpha_w)  # N1N2
    tip_p = np.sqrt(ra[0] ** 2 - rb[0] ** 2)  # N1 to the pinion tip contact (D)
    tip_g = np.sqrt(ra[1] ** 2 - rb[1] ** 2)  # N2 to the gear tip contact (A)
    start = line - tip_g  # N1A
    eps = (tip_p + tip_g - line) / pb
    return eps, start / pb, line / pb, rb[0] * np.tan(alpha_w) / pb - start / pb


def _tooth_angle(z, x, alpha):
    """Half tooth angle on the base circle: pi/(2z) + inv(alpha) + 2 x tan(alpha)/z."""
    return np.pi / (2 * z) + involute(alpha) + 2.0 * x * np.tan(alpha) / z


def blank_inertia(pitch_angle: ArrayLike, outer_cone_distance_mm: float, face_width_mm: float,
                  density: float) -> np.ndarray:
    """Mass moment of inertia (kg m^2) of a solid conical frustum bounded by the pitch cone.

    The frustum spans cone distances ``R_e - b .. R_e``; its radius is ``R sin(delta)`` and its
    axial length ``b cos(delta)``:  ``I = pi rho cos(delta) sin^4(delta) (R_e^5 - R_i^5) / 10``.
    """
    re = outer_cone_distance_mm * _MM
    ri = (outer_cone_distance_mm - face_width_mm) * _MM
    d = np.asarray(pitch_angle, float)
    return np.pi * density * np.cos(d) * np.sin(d) ** 4 * (re**5 - ri**5) / 10.0


def blank_mass(pitch_angle: ArrayLike, outer_cone_distance_mm: float, face_width_mm: float,
               density: float) -> np.ndarray:
    """Mass (kg) of the solid conical frustum of :func:`blank_inertia`.

    Radius ``R sin(delta)`` over the axial length ``b cos(delta)``:
    ``m = pi rho cos(delta) sin^2(delta) (R_e^3 - R_i^3) / 3``.
    """
    re = outer_cone_distance_mm * _MM
    ri = (outer_cone_distance_mm - face_width_mm) * _MM
    d = np.asarray(pitch_angle, float)
    return np.pi * density * np.cos(d) * np.sin(d) ** 2 * (re**3 - ri**3) / 3.0


def pair_geometry(gear: Any) -> PairGeometry:
    """Slices of virtual spur gears of a straight bevel pair.

    Parameters
    ----------
    gear : GearConfig-like
        Any object with the attributes of :class:`bevelsweep.config.GearConfig` (module_mm,
        teeth, pressure_angle_deg, face_width_mm, shaft_angle_deg, addendum_coefficient,
        clearance_coefficient, profile_shift, bore_ratio, root_flank, youngs_modulus_GPa, poisson_ratio,
        density_kg_m3, inertia_kg_m2, slices).

    Returns
    -------
    PairGeometry
    """
    teeth = np.asarray(gear.teeth, float)
    sigma = np.radians(gear.shaft_angle_deg)
    delta = pitch_angles(teeth, sigma)
    alpha = np.radians(gear.pressure_angle_deg)
    b, n = float(gear.face_width_mm), int(gear.slices)
    re = gear.module_mm * teeth[0] / (2.0 * np.sin(delta[0]))
    ro = re - b + (np.arange(n) + 0.5) * b / n
    mo = gear.module_mm * ro / re
    zv = teeth / np.cos(delta)
    x = np.asarray(gear.profile_shift, float)
    inertia = _inertia(gear, delta, re, b)
    return _assemble(
        delta=delta, sigma=sigma, re=re, b=b, ro=ro, width=np.full(n, b / n), mo=mo, teeth=teeth,
        zv=zv, x=x, alpha=alpha, ha=gear.addendum_coefficient, c=gear.clearance_coefficient,
        mean_module=gear.module_mm * (re - b / 2) / re, bore_ratio=gear.bore_ratio,
        root_flank=bool(gear.root_flank),
        inertia=inertia, real_base_scale=np.cos(delta), E=gear.youngs_modulus_GPa * 1e9,
        nu=gear.poisson_ratio,
    )


def spur_geometry(teeth: tuple[int, int], module_mm: float, pressure_angle_deg: float, face_width_mm: float, *,
                  profile_shift: tuple[float, float] = (0.0, 0.0), addendum_coefficient: float = 1.0,
                  clearance_coefficient: float = 0.25, bore_ratio: float = 2.0, root_flank: bool = False,
                  youngs_modulus_GPa: float = 206.0, poisson_ratio: float = 0.3) -> PairGeometry:
    """A spur gear pair as one slice, for checking the stiffness code against spur results."""
    teeth = np.asarray(teeth, float)
    mo = np.array([float(module_mm)])
    return _assemble(
        delta=np.zeros(2), sigma=0.0, re=float("nan"), b=float(face_width_mm), ro=np.array([np.nan]),
        width=np.array([float(face_width_mm)]), mo=mo, teeth=teeth, zv=teeth,
        x=np.asarray(profile_shift, float), alpha=np.radians(pressure_angle_deg),
        ha=addendum_coefficient, c=clearance_coefficient, mean_module=float(module_mm),
        bore_ratio=bore_ratio, root_flank=root_flank, inertia=np.array([1.0, 1.0]), real_base_scale=np.ones(2),
        E=youngs_modulus_GPa * 1e9, nu=poisson_ratio,
    )


def _inertia(gear, delta, re, b):
    given = gear.inertia_kg_m2
    if isinstance(given, str):
        if given != "blank":
            raise ValueError(f"inertia_kg_m2 must be 'blank' or (I_p, I_g), not {given!r}")
        return blank_inertia(delta, re, b, gear.density_kg_m3)
    return np.asarray(given, float)


def _assemble(*, delta, sigma, re, b, ro, width, mo, teeth, zv, x, alpha, ha, c, mean_module,
              bore_ratio, root_flank, inertia, real_base_scale, E, nu):
    r, rb, ra, rf, pb, alpha_w = _virtual_pair(mo, zv, x, alpha, ha, c)
    eps, start_u, line_u, pitch_u = _contact_path(rb[:, 0], ra[:, 0], pb[0], alpha_w)
    if not 1.0 < eps < 2.0:
        raise ValueError(f"contact ratio {eps:.4f} outside (1, 2): only single/double-pair meshing is modelled")
    if start_u <= 0.0:
        raise ValueError("the gear tip reaches below the pinion base circle (interference)")
    rb_mean = 0.5 * mean_module * zv * np.cos(alpha)
    # mean-slice root radius over the bore ratio gives the bore, fixed along the face width
    rf_mean = 0.5 * mean_module * zv - (ha + c - x) * mean_module
    # real base radii of the mean slice (Eq. 31) weight the friction moments of pinion and gear
    rb_real = rb_mean * real_base_scale * _MM
    ip, ig = inertia
    wp = rb_real[0] ** 2 * ig / (rb_real[0] ** 2 * ig + rb_real[1] ** 2 * ip)
    return PairGeometry(
        pitch_angle=delta, shaft_angle=float(sigma), outer_cone_distance_mm=float(re), face_width_mm=b,
        cone_distance_mm=ro, slice_width_mm=width, module_mm=mo, teeth=teeth, virtual_teeth=zv,
        profile_shift=x, pressure_angle=float(alpha), working_pressure_angle=float(alpha_w),
        pitch_radius_mm=r, base_radius_mm=rb, tip_radius_mm=ra, root_radius_mm=rf, base_pitch_mm=pb,
        contact_ratio=float(eps), start_u=float(start_u), line_u=float(line_u), pitch_u=float(pitch_u),
        half_tooth_angle=_tooth_angle(zv, x, alpha), mean_base_radius_mm=rb_mean,
        arm_ratio=rb[0] / rb_mean[0], inertia_kg_m2=np.asarray(inertia, float),
        torsion_weight=np.array([wp, 1.0 - wp]), bore_radius_mm=rf_mean / bore_ratio, root_flank=bool(root_flank),
        youngs_modulus_Pa=float(E), poisson_ratio=float(nu),
    )


# --- the pair in plain floating point: the checks of a configuration --------------------------------


def plain_pitch_angles(teeth: tuple[int, int], shaft_angle_deg: float) -> tuple[float, float]:
    """(delta_p, delta_g) in radians: tan delta_p = sin Sigma / (z_g/z_p + cos Sigma), delta_g = Sigma - delta_p.

    The formula of :func:`pitch_angles` in Python floats (math), for the checks that run when a
    configuration is read (no arrays, no numpy); numpy's scalar atan2 may differ from it in the last bit,
    so the tables keep :func:`pitch_angles` and every check keeps this one.
    """
    sigma = math.radians(shaft_angle_deg)
    z_p, z_g = teeth
    delta_p = math.atan2(math.sin(sigma), z_g / z_p + math.cos(sigma))
    return delta_p, sigma - delta_p


def plain_outer_cone_distance(module_mm: float, teeth: tuple[int, int], shaft_angle_deg: float) -> float:
    """R_e = m z_p / (2 sin delta_p) in millimetres, in Python floats (:func:`plain_pitch_angles`)."""
    delta_p, _ = plain_pitch_angles(teeth, shaft_angle_deg)
    return module_mm * teeth[0] / (2.0 * math.sin(delta_p))


def plain_contact_path(teeth: tuple[int, int], shaft_angle_deg: float, pressure_angle_deg: float,
                       addendum_coefficient: float, profile_shift: tuple[float, float]) -> tuple[float, float, str]:
    """(contact ratio, mesh-in point N1A in base pitches, why there is no path) of the virtual spur pair.

    Paper §2.1, Eqs. 28-31, in Python floats: the values :func:`pair_geometry` computes for every slice
    (the same in all, every length scaling with the slice's module), here to check a pair before any table
    is built.  NaN, NaN and the reason where the pair has no path of contact (a tip circle inside its base
    circle, no working pressure angle); else the reason is "".
    """
    delta_p, delta_g = plain_pitch_angles(teeth, shaft_angle_deg)
    z_v = (teeth[0] / math.cos(delta_p), teeth[1] / math.cos(delta_g))
    alpha = math.radians(pressure_angle_deg)
    shift = sum(profile_shift)
    inv_w = math.tan(alpha) - alpha + 2.0 * shift * math.tan(alpha) / (z_v[0] + z_v[1])
    alpha_w = _plain_inverse_involute(inv_w) if abs(shift) > 1e-14 else alpha
    r_b = [0.5 * z * math.cos(alpha) for z in z_v]  # radii in modules
    r_a = [0.5 * z + addendum_coefficient + x for z, x in zip(z_v, profile_shift)]
    if not math.isfinite(alpha_w):
        return math.nan, math.nan, "the profile shifts leave the pair no working pressure angle"
    if not all(a > b > 0 for a, b in zip(r_a, r_b)):
        return math.nan, math.nan, "a tip circle lies inside its base circle"
    line = (r_b[0] + r_b[1]) * math.tan(alpha_w)
    tip_p, tip_g = (math.sqrt(a * a - b * b) for a, b in zip(r_a, r_b))
    pitch = math.pi * math.cos(alpha)
    return (tip_p + tip_g - line) / pitch, (line - tip_g) / pitch, ""


def _plain_inverse_involute(v):
    """The angle a in (0, pi/2) with tan(a) - a = v (NaN for v <= 0), by Newton's method in Python floats."""
    if not v > 0.0:
        return math.nan
    a = (3.0 * v) ** (1.0 / 3.0)
    for _ in range(60):
        step = (math.tan(a) - a - v) / math.tan(a) ** 2
        a -= step
        if abs(step) < 1e-15:
            break
    return a if 0.0 < a < math.pi / 2 else math.nan


# --- contact kinematics along the mesh cycle ------------------------------------------------


def pair_positions(geom: PairGeometry, side: int, phi: ArrayLike,
                   state_phi: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Drive-equivalent path positions of the two pairs and whether each is in contact.

    Parameters
    ----------
    geom : PairGeometry
    side : int, DRIVE (0) or BACK (1)
    phi : array_like, mesh phases in [0, 1]
    state_phi : array_like, optional
        Phases that decide the discrete state (which pairs touch); defaults to ``phi``.  The
        table builder passes the segment midpoint so that a segment's closed ends evaluate the
        one-sided limits.

    Returns
    -------
    u : ndarray, shape (2, P), base pitches from A on the drive path (pair 0 = entering)
    contact : ndarray of bool, shape (2, P)
    """
    phi = np.atleast_1d(np.asarray(phi, float))
    sphi = phi if state_phi is None else np.broadcast_to(np.asarray(state_phi, float), phi.shape)
    eps = geom.contact_ratio
    s = np.stack([phi, phi + 1.0])  # path positions from this side's mesh-in point
    contact = np.stack([np.ones(phi.shape, bool), sphi + 1.0 < eps])
    u = s if side == DRIVE else eps - s
    return u, contact


def contact_kinematics(geom: PairGeometry, u: ArrayLike) -> dict[str, np.ndarray]:
    """Distances, radii, pressure angles and sliding sign at drive-equivalent positions ``u``.

    With ``p_b`` the slice base pitch (Eqs. 34-36, 28-30, 32-33; lengths in mm):

    * ``S_p = p_b (u_A + u)``: base-tangent point N1 to the contact point on the pinion,
    * ``S_g = p_b (u_L - u_A - u)``: N2 to the contact point on the gear,
    * ``R_j = sqrt(r_bj^2 + S_j^2)``, ``alpha_j = arccos(r_bj/R_j) = arctan(S_j/r_bj)``,
    * ``lambda = sign(omega_vp S_p - omega_vg S_g) = sign(u - u_P)`` with the virtual angular
      speeds (``omega_vp r_bp = omega_vg r_bg``), so it flips exactly at the pitch point.

    Returns a dict of arrays with shape ``u.shape + (N,)`` (``alpha``: ``u.shape``; the angles are
    the same in every slice).
    """
    u = np.asarray(u, float)
    pb = geom.base_pitch_mm
    sp = (geom.start_u + u)[..., None] * pb
    sg = (geom.line_u - geom.start_u - u)[..., None] * pb
    rbp, rbg = geom.base_radius_mm
    return {
        "S_p": sp, "S_g": sg,
        "R_p": np.hypot(rbp, sp), "R_g": np.hypot(rbg, sg),
        "alpha_p": np.arctan(sp[..., 0] / rbp[0]), "alpha_g": np.arctan(sg[..., 0] / rbg[0]),
        "lam": np.sign(u - geom.pitch_u),
    }

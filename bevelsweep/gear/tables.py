"""Mesh tables: the phase functions the equations of motion read, per contact side (Appendix B).

The gear pair enters the dynamics only through functions of the mesh phase ``phi`` in [0, 1):
the dimensionless stiffness ``k`` and the meshing-state functions ``r_x, r_y, r_z, h``
(Eqs. B-1..B-8), one set for the drive side and one for the back side.  They are smooth between
known jump phases (tooth-pair switching at ``phi = 0`` and ``phi = eps - 1``, friction reversal
where a pair crosses the pitch point), so each is stored as a Chebyshev series on every segment
between consecutive breakpoints and fitted once per gear pair by interpolation at Chebyshev
points of the first kind.

Description
-----------
With ``L_i`` the load shares, ``J_o`` the slice weights, ``alpha_gio`` the gear pressure angle at
the contact point, ``lambda_io`` the sliding sign, ``S_pio, S_gio`` the friction arms, ``p_o`` the
arm ratios and ``w_p, w_g`` the torsion weights (see :mod:`bevelsweep.gear.geometry`)::

    r_x = cos(delta_g) sum_i sum_o J_o L_i [sin(alpha_gio) + s_r lambda_io mu cos(alpha_gio)]
    r_y = sin(delta_g) sum_i sum_o J_o L_i [sin(alpha_gio) + s_r lambda_io mu cos(alpha_gio)]
    r_z =              sum_i sum_o J_o L_i [cos(alpha_gio) + s_t lambda_io mu sin(alpha_gio)]
    h   = sum_o p_o J_o sum_i L_i + s_t mu sum_i sum_o L_i lambda_io J_o [w_p S_pio/R'_bp + w_g S_gio/R'_bg]
    k   = sum_i sum_o k_io / k_av

with the friction signs ``s_r, s_t`` of :func:`friction_sign_factors` (Eqs. B-1..B-8 print ``+1``).

``mu`` is ``mu_d`` on the drive side and ``mu_k`` on the back side (0 without friction); a pair out
of contact has ``L_i = 0``.  ``k_av`` is the mean of the drive-side stiffness over one cycle.
"""

from functools import lru_cache
from typing import Any

import numpy as np
from numpy.polynomial import chebyshev
from numpy.typing import ArrayLike

from .geometry import BACK, DRIVE, GEAR, PairGeometry, contact_kinematics, pair_geometry, pair_positions, pitch_angles
from .loadshare import face_load, load_shares
from .meshtables import QUANTITIES, MeshTables, chebyshev_fit, chebyshev_points, segment_means
from .stiffness import QUADRATURE_POINTS, component_summary, mesh_stiffness

_BREAK_TOL = 1e-9  # breakpoints closer than this (in phase) are merged
_SUMMARY_POINTS = 400  # uniform phases for the stiffness-component summary


# --- exact phase functions ------------------------------------------------------------------


def friction_sign_factors(side: int, reading: str) -> tuple[float, float]:
    """Signs (radial, tangential) of the friction terms of r_x, r_y and of r_z, h on ``side``.

    ``"consistent"``: the friction force is perpendicular to the normal force and opposes the
    sliding on both sides (on the back side the normal force is ``F_m < 0`` along the drive line,
    so the tangential terms change sign there).  ``"as-printed"``: Eqs. B-1..B-8, ``+`` throughout.
    """
    if reading == "as-printed":
        return 1.0, 1.0
    if reading == "consistent":
        return -1.0, (1.0 if side == DRIVE else -1.0)
    raise ValueError(f"unknown friction_signs reading {reading!r}")


def mesh_state(geom: PairGeometry, side: int, phi: ArrayLike, *, mu: float, quadrature_points: int = QUADRATURE_POINTS,
               state_phi: ArrayLike | None = None, signs: str = "consistent") -> dict[str, np.ndarray]:
    """The quantities of :data:`QUANTITIES` at phases ``phi``, with k, k1, k2 in N/m.

    ``state_phi`` decides the discrete state (pairs in contact, sliding sign); the table builder
    passes each segment's midpoint so that the segment ends give one-sided limits.  ``signs`` is
    the reading of the friction signs (:func:`friction_sign_factors`).
    """
    phi = np.atleast_1d(np.asarray(phi, float))
    sphi = phi if state_phi is None else np.broadcast_to(np.asarray(state_phi, float), phi.shape)
    ms = mesh_stiffness(geom, phi, side, quadrature_points=quadrature_points, state_phi=sphi)
    L = load_shares(ms)  # (2, P)
    J = face_load(geom)  # (N,)
    kin = contact_kinematics(geom, np.clip(ms.u, 0.0, geom.contact_ratio))
    u_state, _ = pair_positions(geom, side, sphi)
    lam = np.sign(u_state - geom.pitch_u)[..., None]  # (2, P, 1), constant on a segment
    ag = np.broadcast_to(kin["alpha_g"][..., None], kin["S_p"].shape)
    s_rad, s_tan = friction_sign_factors(side, signs)
    normal = np.einsum("o,ipo->p", J, L[..., None] * (np.sin(ag) + s_rad * lam * mu * np.cos(ag)))
    axial = np.einsum("o,ipo->p", J, L[..., None] * (np.cos(ag) + s_tan * lam * mu * np.sin(ag)))
    wp, wg = geom.torsion_weight
    rbp, rbg = geom.mean_base_radius_mm
    arms = wp * kin["S_p"] / rbp + wg * kin["S_g"] / rbg
    h = np.dot(geom.arm_ratio, J) * L.sum(axis=0) + s_tan * mu * np.einsum("o,ipo->p", J, L[..., None] * lam * arms)
    dg = geom.pitch_angle[GEAR]
    return {
        "k": ms.k, "r_x": np.cos(dg) * normal, "r_y": np.sin(dg) * normal, "r_z": axial, "h": h,
        "L1": L[0], "L2": L[1], "k1": ms.k_pair[0], "k2": ms.k_pair[1],
    }


def table_breakpoints(geom: PairGeometry, mu: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """Union over both sides of the jump phases: 0, eps - 1, 1 and the pitch-point crossings."""
    points = [0.0, geom.contact_ratio - 1.0, 1.0]
    for side in (DRIVE, BACK):
        p = geom.pitch_phase(side)
        if mu[side] != 0.0 and np.isfinite(p):
            points.append(p)
    out = []
    for p in sorted(points):
        if not out or p - out[-1] > _BREAK_TOL:
            out.append(p)
    out[-1] = 1.0
    return np.array(out)


def build_tables(gear: Any, *, mu_d: float, mu_k: float, friction: bool = True,
                 friction_signs: str = "consistent") -> MeshTables:
    """Tabulate the mesh quantities of both contact sides once for a gear pair.

    Parameters
    ----------
    gear : GearConfig-like (see :func:`bevelsweep.gear.geometry.pair_geometry`); uses also
        ``quadrature_points`` and ``table_degree``
    mu_d, mu_k : float, friction coefficients of the drive and back side
    friction : bool, if False the friction terms of r and h are dropped (mu = 0)
    friction_signs : str, ``"consistent"`` or ``"as-printed"`` (:func:`friction_sign_factors`)

    Returns
    -------
    MeshTables
    """
    geom = pair_geometry(gear)
    nq, nc = int(gear.quadrature_points), int(gear.table_degree) + 1
    mu = (float(mu_d), float(mu_k)) if friction else (0.0, 0.0)
    bp = table_breakpoints(geom, mu)
    lo, hi = bp[:-1], bp[1:]
    x = chebyshev_points(nc)
    phi = (lo[:, None] + 0.5 * (x[None, :] + 1.0) * (hi - lo)[:, None]).ravel()
    state = np.repeat(0.5 * (lo + hi), nc)
    coef = np.empty((2, lo.size, len(QUANTITIES), nc))
    for side in (DRIVE, BACK):
        vals = mesh_state(geom, side, phi, mu=mu[side], quadrature_points=nq, state_phi=state, signs=friction_signs)
        stacked = np.stack([vals[q].reshape(lo.size, nc) for q in QUANTITIES], axis=1)
        coef[side] = chebyshev_fit(stacked)
    k_av = segment_means(coef[DRIVE, :, 0], hi - lo)
    for q in ("k", "k1", "k2"):
        coef[:, :, QUANTITIES.index(q)] /= k_av
    dense = np.linspace(-1.0, 1.0, 201)
    k_dense = chebyshev.chebval(dense, coef[DRIVE, :, 0].T, tensor=True) * k_av  # (S, 201)
    eps = geom.contact_ratio
    dz = eps - 1.0
    ends = mesh_state(geom, DRIVE, [0.0, dz], mu=mu[DRIVE], quadrature_points=nq, state_phi=[0.5 * dz] * 2,
                      signs=friction_signs)
    grid = (np.arange(_SUMMARY_POINTS) + 0.5) / _SUMMARY_POINTS
    summary = component_summary(mesh_stiffness(geom, grid, DRIVE, quadrature_points=nq))
    return MeshTables(
        breakpoints=bp, coef=np.ascontiguousarray(coef), contact_ratio=eps, double_zone_fraction=dz,
        base_pitch_mm=float(np.pi * gear.module_mm * (1 - 0.5 * geom.face_width_mm / geom.outer_cone_distance_mm)
                            * np.cos(geom.pressure_angle)),
        k_mean_N_per_m=k_av, k_min_N_per_m=float(k_dense.min()), k_max_N_per_m=float(k_dense.max()),
        slices=geom.slices, pitch_phase=(geom.pitch_phase(DRIVE), geom.pitch_phase(BACK)), mu=mu,
        friction_signs=friction_signs,
        load_at_points={"A": float(ends["L1"][0]), "B": float(ends["L1"][1]),
                        "C": float(ends["L2"][0]), "D": float(ends["L2"][1])},
        component_means=summary,
    )


def lumped_tables(gear: Any) -> MeshTables:
    """Constant-stiffness lumped contact: k = 1, h = 1, r = (sin a cos d_g, sin a sin d_g, cos a).

    One segment [0, 1]; L1 = 1, L2 = 0, k1 = 1, k2 = 0 on both sides.  Used to check the dynamics
    against exact invariants.
    """
    dg = pitch_angles(gear.teeth, np.radians(gear.shaft_angle_deg))[1]
    a = np.radians(gear.pressure_angle_deg)
    const = {"k": 1.0, "r_x": np.sin(a) * np.cos(dg), "r_y": np.sin(a) * np.sin(dg), "r_z": np.cos(a),
             "h": 1.0, "L1": 1.0, "L2": 0.0, "k1": 1.0, "k2": 0.0}
    nc = int(gear.table_degree) + 1
    coef = np.zeros((2, 1, len(QUANTITIES), nc))
    coef[:, 0, :, 0] = [const[q] for q in QUANTITIES]
    return MeshTables(
        breakpoints=np.array([0.0, 1.0]), coef=coef, contact_ratio=1.0, double_zone_fraction=0.0,
        base_pitch_mm=float(np.pi * gear.module_mm * np.cos(a)), k_mean_N_per_m=float("nan"),
        k_min_N_per_m=float("nan"), k_max_N_per_m=float("nan"), slices=1,
        pitch_phase=(float("nan"), float("nan")), mu=(0.0, 0.0), source="lumped",
    )


def pair_loads(tables: MeshTables, t: ArrayLike, contact: ArrayLike, omega: float) -> list[np.ndarray]:
    """Load shares (L1, L2) of the entering and leaving pair at times ``t``.

    Read from the tables at the mesh phase φ = ωt/2π mod 1, on the back side (1) in back-side
    contact and on the drive side (0) otherwise.
    """
    phi = np.mod(omega * np.asarray(t) / (2.0 * np.pi), 1.0)
    back = np.asarray(contact) < 0
    out = []
    for q in ("L1", "L2"):
        drive_side, back_side = tables.evaluate(0, phi)[q], tables.evaluate(1, phi)[q]
        out.append(np.where(back, back_side, drive_side))
    return out


@lru_cache(maxsize=8)
def _model_tables_cached(gear, stiffness, mu_d, mu_k, friction, friction_signs, table):
    if stiffness == "micro-element":  # kept on disk between runs (:mod:`.tablecache`)
        from .tablecache import cached

        return cached(lambda: build_tables(gear, mu_d=mu_d, mu_k=mu_k, friction=friction, friction_signs=friction_signs),
                      MeshTables, gear, float(mu_d), float(mu_k), bool(friction), str(friction_signs))
    if stiffness == "table":
        from .cycletable import STIFFNESS_COLUMN, read_cycle_table, require, table_mesh_tables

        path, jumps = table[0], table[1]
        cycle = read_cycle_table(path, gear.teeth[0])
        require(cycle, STIFFNESS_COLUMN, "stiffness")
        return table_mesh_tables(gear, cycle, jumps)
    return lumped_tables(gear)


def model_key(cfg: Any) -> tuple:
    """What the mesh tables of a config depend on (hashable): gear, stiffness model, friction, the table file."""
    return _mesh_key(cfg, cfg.model.stiffness)


def micro_element_key(cfg: Any) -> tuple:
    """The :func:`model_key` of the micro-element tables of the pair and friction of ``cfg``, whatever its
    stiffness model: the mean stiffness that scales a lumped model without a given one comes from them."""
    return _mesh_key(cfg, "micro-element")


def _mesh_key(cfg, stiffness):
    par, model = cfg.parameters, cfg.model
    table = None
    if stiffness == "table":
        import os

        try:
            st = os.stat(model.table_file)
            stamp = (st.st_mtime_ns, st.st_size)
        except OSError:
            stamp = None  # reported by the reader
        table = (model.table_file, model.table_jumps, stamp)
    return cfg.gear, stiffness, par.mu_d, par.mu_k, model.friction, model.friction_signs, table


def tables_for_key(key: tuple) -> MeshTables:
    """The master mesh tables for a :func:`model_key` (built once per key and cached)."""
    return _model_tables_cached(*key)

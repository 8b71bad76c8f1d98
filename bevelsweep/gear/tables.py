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

from dataclasses import dataclass, field
from functools import lru_cache
from typing import ClassVar

import numpy as np
from numpy.polynomial import chebyshev

from .geometry import BACK, DRIVE, GEAR, contact_kinematics, pair_geometry, pair_positions, pitch_angles
from .loadshare import face_load, load_shares
from .stiffness import QUADRATURE_POINTS, component_summary, mesh_stiffness

QUANTITIES = ("k", "r_x", "r_y", "r_z", "h", "L1", "L2", "k1", "k2")  # coef axis 2; dynamics read the first 5
_BREAK_TOL = 1e-9  # breakpoints closer than this (in phase) are merged
_SUMMARY_POINTS = 400  # uniform phases for the stiffness-component summary


@dataclass(frozen=True)
class MeshTables:
    """Chebyshev tables of the mesh quantities over one mesh cycle, for both contact sides.

    Attributes
    ----------
    breakpoints : ndarray, shape (S + 1,), phases in [0, 1], strictly increasing, 0 and 1 included
    coef : ndarray, shape (2, S, len(QUANTITIES), degree + 1), C-contiguous float64; on segment s
        the series variable is ``x = 2 (phi - bp[s]) / (bp[s+1] - bp[s]) - 1``; side 0 drive, 1 back
    contact_ratio, double_zone_fraction : float
    base_pitch_mm : float, base pitch of the mean slice
    k_mean_N_per_m, k_min_N_per_m, k_max_N_per_m : float, drive-side mesh stiffness
    slices : int
    pitch_phase : tuple of 2 floats, phase of the pitch-point crossing per side (nan if none)
    mu : tuple of 2 floats, friction coefficients used (drive, back)
    friction_signs : str, the reading of the friction signs (:func:`friction_sign_factors`)
    load_at_points : dict, load share of a pair at A, B (entering pair) and C, D (leaving pair)
    component_means : dict, ``{component: (mean stiffness alone N/m, mean deflection share)}``
    source : str, "micro-element", "lumped" or "table" (a user's mesh-cycle table, :mod:`.cycletable`)
    fit_residual : float, a table only: the largest |fit − row| of its stiffness over k_av
    jumps : tuple, a table only: the jump phases kept as breakpoints
    """

    QUANTITIES: ClassVar[tuple] = QUANTITIES
    breakpoints: np.ndarray
    coef: np.ndarray
    contact_ratio: float
    double_zone_fraction: float
    base_pitch_mm: float
    k_mean_N_per_m: float
    k_min_N_per_m: float
    k_max_N_per_m: float
    slices: int
    pitch_phase: tuple
    mu: tuple
    friction_signs: str = "consistent"
    load_at_points: dict = field(default_factory=dict)
    component_means: dict = field(default_factory=dict)
    source: str = "micro-element"
    fit_residual: float = float("nan")
    jumps: tuple = ()

    @property
    def degree(self):
        return self.coef.shape[-1] - 1

    def segment(self, phi):
        """Index of the segment holding each phase (phases are taken modulo 1; 1.0 stays 1.0)."""
        phi = np.asarray(phi, float)
        bp = self.breakpoints
        return np.clip(np.searchsorted(bp, phi, side="right") - 1, 0, bp.size - 2)

    def evaluate(self, side, phi):
        """Evaluate every quantity at phases ``phi`` on ``side``: dict of arrays shaped like phi."""
        phi = np.asarray(phi, float)
        flat = phi.ravel()
        flat = np.where((flat < 0.0) | (flat > 1.0), np.mod(flat, 1.0), flat)
        seg = self.segment(flat)
        lo, hi = self.breakpoints[seg], self.breakpoints[seg + 1]
        x = 2.0 * (flat - lo) / (hi - lo) - 1.0
        c = np.moveaxis(self.coef[side, seg], -1, 0).transpose(0, 2, 1)  # (NC, NQ, P)
        vals = chebyshev.chebval(x, c, tensor=False)
        return {q: vals[n].reshape(phi.shape) for n, q in enumerate(QUANTITIES)}


# --- exact phase functions ------------------------------------------------------------------


def friction_sign_factors(side, reading):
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


def mesh_state(geom, side, phi, *, mu, quadrature_points=QUADRATURE_POINTS, state_phi=None, signs="consistent"):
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


def table_breakpoints(geom, mu=(0.0, 0.0)):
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


def chebyshev_fit(values):
    """Coefficients from values at the first-kind Chebyshev points (last axis), DCT-II formula."""
    n = values.shape[-1]
    k = np.arange(n)
    basis = np.cos(np.pi * np.outer(k, k + 0.5) / n)  # T_j(x_k)
    c = 2.0 / n * values @ basis.T
    c[..., 0] *= 0.5
    return c


def chebyshev_points(n):
    return np.cos(np.pi * (np.arange(n) + 0.5) / n)


def _segment_means(coef_k, widths):
    """Integral over [0, 1] of a piecewise Chebyshev series (coef_k: (S, NC))."""
    j = np.arange(coef_k.shape[-1], dtype=float)
    half_int = np.zeros_like(j)  # (1/2) int_{-1}^{1} T_j dx = 1/(1 - j^2) for even j, 0 for odd j
    half_int[::2] = 1.0 / (1.0 - j[::2] ** 2)
    return float(np.sum(widths * (coef_k @ half_int)))


def build_tables(gear, *, mu_d, mu_k, friction=True, friction_signs="consistent"):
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
    k_av = _segment_means(coef[DRIVE, :, 0], hi - lo)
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


def lumped_tables(gear):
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


def pair_loads(tables, t, contact, omega):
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


def model_key(cfg):
    """What the mesh tables of a config depend on (hashable): gear, stiffness model, friction, the table file."""
    par, model = cfg.parameters, cfg.model
    table = None
    if model.stiffness == "table":
        import os

        try:
            st = os.stat(model.table_file)
            stamp = (st.st_mtime_ns, st.st_size)
        except OSError:
            stamp = None  # reported by the reader
        table = (model.table_file, model.table_jumps, stamp)
    return cfg.gear, model.stiffness, par.mu_d, par.mu_k, model.friction, model.friction_signs, table


def tables_for_key(key):
    """The master mesh tables for a :func:`model_key` (built once per key and cached)."""
    return _model_tables_cached(*key)


def model_mesh_tables(cfg):
    """The master mesh tables of the model of ``cfg``: micro-element, lumped (constant, harmonic) or a user table."""
    return tables_for_key(model_key(cfg))


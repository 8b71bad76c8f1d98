"""Linear modes: the model linearised about its static equilibrium in drive-side contact (numpy only).

In drive-side contact, with the mesh tables replaced by their means over one cycle (k̄ = 1, r̄_x, r̄_y,
r̄_z, h̄ of the drive side: the mean stiffness) and the bearings outside their clearances, the field of
:mod:`bevelsweep.dynamics.model` is linear (docs/model.md §5):

    q̈_j = −2ζ_j q̇_j − σ_j k_j q_j + g_j F_m,     g_j = ρ_j s_j r̄_{j mod 3}
    ẍ_n = −h̄ F_m + Σ_j c_j q̈_j,                  F_m = k̄ x_n + 2ζ ẋ_n   (about the equilibrium)

with σ_j = 1 for a loaded bearing, 0 for one resting inside its clearance.  The static equilibrium is
F_m = F/h̄, f2(q_j) = g_j F/(h̄ k_j), x_n = D + F/(h̄ k̄).  The first-order state matrix A (14 × 14 in the
kernel's state order, or 2 × 2 on (x_n, ẋ_n) in the torsional model) has eigenvalues λ; each complex pair
is a mode with natural frequency ω = |λ| (dimensionless: per ω_n) and damping ratio ζ = −Re λ / |λ|.
Mode shapes are the displacement part of the eigenvectors, scaled so that the largest component is 1.

What is kept and why.  The friction enters through the means of r and h (it shifts them by O(μ)) and is
kept: it is part of the mean mesh; its sign reversal at the pitch point is a parametric effect, as is the
stiffness variation, and neither belongs to a linearisation at the mean.  The harmonic factor
(1 + κ cos ωt) and the transmission error are excitations, not part of A.  The mass ratios ρ_p, ρ_g,
the coupling vector c of the configured reading, bearing stiffness and damping and the mesh damping are
all kept exactly as the kernel reads them (the parameter vector of :func:`~bevelsweep.analysis.inputs.pack_params`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..config import STATE_NAMES
from ..dynamics import layout as ly
from ..gear.physical import scales
from .inputs import active_columns, mesh_tables, pack_params

if TYPE_CHECKING:
    from ..config import Config
    from ..dynamics.kernel_tables import KernelTables

MEAN_QUANTITIES = ("k", "r_x", "r_y", "r_z", "h")  # what the field reads from the tables
COORDINATES = tuple(STATE_NAMES[0::2])              # x_p, y_p, z_p, x_g, y_g, z_g, x_n
DOMINANT = 0.5   # a coordinate is named as dominant when its share of the shape is at least this
_OSCILLATORY = 1e-12  # |Im λ| / |λ| below this is a real eigenvalue (an overdamped or rigid motion)
_DEGENERATE = 1e-9    # eigenvalues this close (relative) form one eigenspace


def table_means(tables: KernelTables, side: int = 0) -> dict[str, float]:
    """The means over one mesh cycle of k, r_x, r_y, r_z, h on ``side`` (0 drive): a dict of floats.

    Exact for the piecewise Chebyshev tables: Gauss–Legendre with degree + 1 nodes on every segment.
    """
    nodes, weights = np.polynomial.legendre.leggauss(tables.coef.shape[-1])
    bp = tables.breakpoints
    lo, hi = bp[:-1, None], bp[1:, None]
    phi = lo + 0.5 * (nodes[None, :] + 1.0) * (hi - lo)
    w = 0.5 * weights[None, :] * (hi - lo)
    vals = tables.evaluate(side, phi)
    return {q: float(np.sum(w * vals[q])) for q in MEAN_QUANTITIES}


@dataclass(frozen=True)
class Linearisation:
    """The linear system of :func:`linearise`: its state matrix and where it was taken."""

    matrix: np.ndarray        # (n, n) first-order state matrix on ``columns``
    columns: tuple            # indices of the kernel's state the matrix acts on
    means: dict               # the drive-side table means used (k, r_x, r_y, r_z, h)
    equilibrium: np.ndarray | None  # (14,) static equilibrium in drive-side contact (None when F <= 0)
    bearing_slopes: np.ndarray  # (6,) σ_j: 1 loaded bearing, 0 inside its clearance
    note: str                 # why the equilibrium is missing, or ""


def state_matrix(p: np.ndarray, means: dict[str, float], bearing_slopes: np.ndarray | None = None) -> np.ndarray:
    """The 14 × 14 first-order matrix of the drive-side field, about any state, for parameter vector ``p``.

    ``means`` holds k, r_x, r_y, r_z, h; ``bearing_slopes`` the slope σ_j of f2 for each bearing (default 1).
    The torsional flag of ``p`` freezes the bearing rows (q̇ = q̈ = 0), as the kernel does.
    """
    slopes = np.ones(ly.N_BEARINGS) if bearing_slopes is None else np.asarray(bearing_slopes, float)
    k, h, zeta = means["k"], means["h"], p[ly.P_ZETA]
    r = (means["r_x"], means["r_y"], means["r_z"])
    dF = np.zeros(ly.N_STATE)  # gradient of F_m
    dF[ly.IX], dF[ly.IV] = k, 2.0 * zeta
    A = np.zeros((ly.N_STATE, ly.N_STATE))
    acc_sum = np.zeros(ly.N_STATE)
    if p[ly.P_TORSIONAL] == 0.0:
        for j in range(ly.N_BEARINGS):
            i = 2 * j
            rho = p[ly.P_RHO_P] if j < 3 else p[ly.P_RHO_G]
            row = ly.FORCE_SIGN[j] * r[j % 3] * rho * dF
            row[i] -= slopes[j] * p[ly.P_KB + j]
            row[i + 1] -= 2.0 * p[ly.P_ZB + j]
            A[i, i + 1] = 1.0
            A[i + 1] = row
            acc_sum += p[ly.P_C + j] * row
    A[ly.IX, ly.IV] = 1.0
    A[ly.IV] = -h * dF + acc_sum
    return A


def equilibrium(p: np.ndarray, means: dict[str, float]) -> tuple[np.ndarray | None, np.ndarray, str]:
    """(state, bearing slopes, note): the static equilibrium in drive-side contact of the mean system.

    F_m = F/h̄; each bearing carries g_j F_m (f2(q_j) = g_j F_m / k_j); x_n = D + F_m/k̄.  With F <= 0 there is
    none (the teeth are not pressed together): state None, every bearing slope 1, and the note says so.
    """
    F, h, k = p[ly.P_F], means["h"], means["k"]
    slopes = np.ones(ly.N_BEARINGS)
    if not F > 0.0:
        return None, slopes, f"F = {F:g} <= 0: no static drive-side contact; the modes are those of the engaged mesh"
    Fm = F / h
    y = np.zeros(ly.N_STATE)
    y[ly.IX] = p[ly.P_D] + Fm / k
    d = p[ly.P_DB]
    r = (means["r_x"], means["r_y"], means["r_z"])
    if p[ly.P_TORSIONAL] == 0.0:
        for j in range(ly.N_BEARINGS):
            rho = p[ly.P_RHO_P] if j < 3 else p[ly.P_RHO_G]
            load = ly.FORCE_SIGN[j] * r[j % 3] * rho * Fm
            kj = p[ly.P_KB + j]
            if load == 0.0:
                slopes[j] = 0.0 if d > 0.0 else 1.0
                continue
            if kj == 0.0:
                return None, np.ones(ly.N_BEARINGS), f"bearing {COORDINATES[j]} has no stiffness but carries load"
            y[2 * j] = load / kj + math.copysign(d, load)
    return y, slopes, ""


def linearise(cfg: Config) -> Linearisation:
    """The :class:`Linearisation` of the model of ``cfg`` about its drive-side static equilibrium."""
    p = pack_params(cfg)
    means = table_means(mesh_tables(cfg), 0)
    y0, slopes, note = equilibrium(p, means)
    cols = tuple(int(c) for c in active_columns(cfg))
    A = state_matrix(p, means, slopes)[np.ix_(cols, cols)]
    return Linearisation(matrix=A, columns=cols, means=means, equilibrium=y0, bearing_slopes=slopes, note=note)


@dataclass(frozen=True)
class Mode:
    """One mode: an eigenvalue pair of the state matrix."""

    omega: float             # natural frequency |λ| per ω_n
    zeta: float              # damping ratio −Re λ / |λ|
    eigenvalue: complex      # λ with Im λ > 0
    shape: np.ndarray        # (7,) complex on COORDINATES (0 for frozen ones), largest component 1
    dominant: tuple          # names of the coordinates with |shape| >= DOMINANT, largest first


@dataclass(frozen=True)
class Modes:
    """The modes of a linearisation, lowest frequency first, and the real eigenvalues (overdamped or rigid)."""

    modes: tuple
    real_eigenvalues: np.ndarray
    linearisation: Linearisation


def _axis_basis(vectors, rows):
    """A basis of the span of ``vectors`` (columns) with each column 1 at its own pivot row and 0 at the others.

    A degenerate eigenvalue (two bearings of equal stiffness and damping that the mesh does not tell apart)
    has an eigenspace, not a shape: any combination is an eigenvector.  The pivots are the rows (among
    ``rows``, the displacements) that carry the most of the space, picked greedily, so the shapes returned
    are the ones that each move one coordinate and not the others' pivots.
    """
    sub = vectors[rows].copy()
    pivots = []
    for _ in range(vectors.shape[1]):
        i = int(np.argmax(np.linalg.norm(sub, axis=1)))
        pivots.append(i)
        q = sub[i] / np.linalg.norm(sub[i])
        sub = sub - np.outer(sub @ q.conj(), q)
    return vectors @ np.linalg.inv(vectors[rows][pivots])


def modes_of(lin: Linearisation) -> Modes:
    """The :class:`Modes` of a :class:`Linearisation` (degenerate pairs split along the coordinates)."""
    lam, vec = np.linalg.eig(lin.matrix)
    disp = [k for k, c in enumerate(lin.columns) if c % 2 == 0]  # rows of the displacements
    coord = [lin.columns[k] // 2 for k in disp]                   # their index in COORDINATES
    real = [v.real for v in lam if v == 0.0 or abs(v.imag) <= _OSCILLATORY * abs(v)]
    upper = [n for n in range(lam.size) if lam[n].imag > _OSCILLATORY * abs(lam[n])]
    upper.sort(key=lambda n: (abs(lam[n]), lam[n].real))
    out, done = [], set()
    for n in upper:
        if n in done:
            continue
        cluster = [m for m in upper if m not in done and abs(lam[m] - lam[n]) <= _DEGENERATE * abs(lam[n])]
        done.update(cluster)
        basis = _axis_basis(vec[:, cluster], disp) if len(cluster) > 1 else vec[:, cluster]
        for b in range(basis.shape[1]):
            shape = np.zeros(len(COORDINATES), complex)
            shape[coord] = basis[disp, b]
            shape /= shape[np.argmax(np.abs(shape))]
            order = np.argsort(-np.abs(shape), kind="stable")
            dominant = tuple(COORDINATES[i] for i in order if abs(shape[i]) >= DOMINANT)
            mag = abs(lam[cluster[b]])
            out.append(Mode(omega=float(mag), zeta=float(-lam[cluster[b]].real / mag),
                            eigenvalue=complex(lam[cluster[b]]), shape=shape, dominant=dominant))
    return Modes(modes=tuple(out), real_eigenvalues=np.sort(np.array(real, float)), linearisation=lin)


def linear_modes(cfg: Config) -> Modes:
    """The natural frequencies, damping ratios and mode shapes of ``cfg`` (:class:`Modes`)."""
    return modes_of(linearise(cfg))


def _complex_list(z):
    return [[float(v.real), float(v.imag)] for v in z]


def modes_report(cfg: Config) -> dict:
    """The modes of ``cfg`` as a JSON-ready dict (``bevelsweep modes``).

    ``modes``: per mode ω, ζ, the eigenvalue, the shape ([re, im] per coordinate), the dominant coordinates;
    with ``[physical]`` inputs also f in Hz and the pinion speed in rpm whose mesh frequency is f
    (n_p = 60 f / z_p).  ``linearisation``: the table means, the equilibrium, the bearing slopes.
    """
    res = linear_modes(cfg)
    lin = res.linearisation
    physical = bool(cfg.physical.given())
    sc = scales(cfg) if physical else None
    rows = []
    for m in res.modes:
        row = {"omega": m.omega, "zeta": m.zeta, "eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag],
               "dominant": list(m.dominant), "shape": dict(zip(COORDINATES, _complex_list(m.shape)))}
        if sc is not None:
            row["frequency_Hz"] = sc.mesh_frequency_Hz(m.omega)
            row["speed_rpm"] = sc.speed_rpm(m.omega)
        rows.append(row)
    eq = lin.equilibrium
    out = {
        "model": {"dofs": cfg.model.dofs, "stiffness": cfg.model.stiffness, "coupling": cfg.model.coupling},
        "modes": rows,
        "real_eigenvalues": [float(v) for v in res.real_eigenvalues],
        "linearisation": {
            "means": lin.means,
            "equilibrium": None if eq is None else dict(zip(STATE_NAMES, (float(v) for v in eq))),
            "bearing_slopes": dict(zip(COORDINATES[:6], (float(v) for v in lin.bearing_slopes))),
            "note": lin.note,
        },
    }
    if sc is not None:
        out["scales"] = {"omega_n_rad_per_s": sc.omega_n, "natural_frequency_Hz": sc.natural_frequency_Hz,
                         "pinion_teeth": sc.pinion_teeth}
    return out


__all__ = ["table_means", "state_matrix", "equilibrium", "linearise", "Linearisation", "Mode", "Modes", "modes_of",
           "linear_modes", "modes_report", "COORDINATES", "DOMINANT"]

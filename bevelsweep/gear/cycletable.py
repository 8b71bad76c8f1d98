"""A mesh-cycle table from the user: stiffness and transmission error over one mesh cycle, read from CSV (numpy).

``[model] stiffness = "table"`` and ``transmission_error = "table"`` read ``[model] table_file``: a header
line, then one row per phase of one mesh cycle.

Description
-----------
*Format.*  Comma-separated values; blank lines and lines starting with ``#`` are skipped.  The header
names the columns: one phase column, ``phase`` (the fraction of the mesh cycle, in [0, 1)) or
``roll_angle_deg`` (the pinion roll angle in degrees, in [0, 360/z_p): one mesh cycle), and
``stiffness_N_per_m`` (the mesh stiffness along the line of action, > 0) and/or ``te_um`` (the
transmission error along the line of action, µm).  Phases increase strictly; at least
:data:`MIN_ROWS` rows; their gap across the end of the cycle, 1 + φ_first − φ_last, may be at most
:data:`WRAP_FACTOR` times the largest step between two rows (otherwise the rows do not cover one
cycle).  Every defect is one :class:`TableError` line naming the file, the line and the cell.

*Stiffness* (:func:`table_mesh_tables`).  The jumps of the curve (tooth pairs entering and leaving)
are kept as jumps: at the phases of ``[model] table_jumps``, or, with ``"detect"``, between two rows
whose step exceeds :data:`JUMP_FACTOR` times the median step (and 1e-6 of the mean), half-way
between them (so the jump is placed to within half a row spacing).  A row at a jump phase belongs
to the piece that starts there.  Each smooth piece between consecutive jumps (around the cycle)
is fitted by least squares with a Chebyshev series of degree min(table_degree, n − 1, ⌊2√n⌋) for
its n rows (the bound keeps a fit on equally spaced rows well conditioned), then tabulated like the
micro-element tables on the segments between the breakpoints {0, 1} ∪ jumps, and divided by its
exact mean k_av.  The table carries the stiffness only, so it is read as one lumped contact: r along
the line of action of paper Eq. 2, r = (sin α_n cos δ_g, sin α_n sin δ_g, cos α_n), h = 1, no load
sharing (L1 = 1) and no friction; the back side reads the same curve at the same phase (as the
paper's single k(t) does).

*Transmission error* (:func:`te_series`).  The paper's x_n equation is driven by −ë(t) (its
ε ω² cos ωt for e = ε cos ωt).  Differentiating sampled values twice amplifies their noise by
1/Δt², so the tabulated e(φ) is fitted instead, by least squares, with a Fourier series of
``te_harmonics`` = N harmonics of the mesh frequency, e(φ) ≈ a_0 + Σ_n a_n cos 2πnφ + b_n sin 2πnφ, and
differentiated exactly: −ë(t) = Σ_n (nω)² (a_n cos nωt + b_n sin nωt) (φ = ωt/2π).  Noise of standard
deviation σ in the rows adds about σ √(2/rows) to each coefficient, weighed by at most (Nω)² in −ë;
harmonics above N are not represented (a jump in the TE curve becomes a smooth step).

References
----------
Gou, Li & Zhu, Mech. Mach. Theory 171 (2022) 104779, Eqs. 2, 37 and §3.1.
"""

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.polynomial import chebyshev

from ..errors import BevelsweepError
from .geometry import pitch_angles, plain_outer_cone_distance
from .meshtables import QUANTITIES, MeshTables, chebyshev_fit, chebyshev_points, segment_means

PHASE_COLUMNS = ("phase", "roll_angle_deg")
STIFFNESS_COLUMN = "stiffness_N_per_m"
TE_COLUMN = "te_um"
COLUMNS = PHASE_COLUMNS + (STIFFNESS_COLUMN, TE_COLUMN)
MIN_ROWS = 16          # rows of a table at the least
MIN_PIECE_ROWS = 4     # rows of a smooth piece between two jumps at the least
WRAP_FACTOR = 2.0      # the gap across the end of the cycle may be at most this many times the largest step
JUMP_FACTOR = 10.0     # a step this many times the median step is a jump ("detect")
JUMP_FLOOR = 1e-6      # ... and larger than this fraction of the mean stiffness
_UM = 1e-6             # metres per micrometre


class TableError(BevelsweepError):
    """A mesh-cycle table that cannot be used: one line naming the file, the line and what is wrong."""


@dataclass(frozen=True, eq=False)
class CycleTable:
    """The rows of a mesh-cycle table, checked.

    path : str, the file
    phase : ndarray (P,), mesh phases in [0, 1), strictly increasing
    stiffness : ndarray (P,) of N/m, or None without the column
    te : ndarray (P,) of metres, or None without the column
    phase_column : "phase" or "roll_angle_deg"
    lines : ndarray (P,) of int, the line of each row in the file
    """

    path: str
    phase: np.ndarray
    stiffness: np.ndarray | None
    te: np.ndarray | None
    phase_column: str
    lines: np.ndarray


def _fail(path, text):
    raise TableError(f"{path}: {text}")


def read_cycle_table(path: str | os.PathLike, pinion_teeth: int) -> "CycleTable":
    """Read and check a mesh-cycle table (see the module description); cached by file content.

    Parameters
    ----------
    path : str, the CSV file
    pinion_teeth : int, z_p (one mesh cycle is 360/z_p degrees of pinion roll)

    Returns
    -------
    CycleTable

    Raises
    ------
    TableError
        Missing or unreadable file, a bad header, a row with another number of cells, a cell that is not a
        number or not finite, a non-positive stiffness, phases that do not increase strictly, fewer than
        :data:`MIN_ROWS` rows, or phases that are not one mesh cycle.
    """
    try:
        stat = os.stat(path)
    except OSError:
        _fail(path, "no such file (the [model] table_file)")
    return _read_cached(str(path), int(pinion_teeth), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _read_cached(path, pinion_teeth, mtime, size):
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except UnicodeDecodeError as exc:
        _fail(path, f"not UTF-8 text (byte {exc.start})")
    except OSError as exc:
        _fail(path, exc.strerror or "cannot be read")
    rows = [(n, line) for n, line in enumerate(text.splitlines(), 1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        _fail(path, "empty: a header line and at least {MIN_ROWS} rows are needed".format(MIN_ROWS=MIN_ROWS))
    head_line, head = rows[0]
    names = [c.strip() for c in head.split(",")]
    for name in names:
        if name not in COLUMNS:
            _fail(path, f"line {head_line}: unknown column {name!r} (the columns are {', '.join(COLUMNS)})")
    if len(set(names)) != len(names):
        _fail(path, f"line {head_line}: a column is named twice ({head.strip()})")
    phase_cols = [c for c in names if c in PHASE_COLUMNS]
    if len(phase_cols) != 1 or not ({STIFFNESS_COLUMN, TE_COLUMN} & set(names)):
        _fail(path, f"line {head_line}: the header must name one phase column (phase or roll_angle_deg) and "
                    f"{STIFFNESS_COLUMN} and/or {TE_COLUMN}, not {head.strip()!r}")
    values = {name: [] for name in names}
    lines = []
    for n, line in rows[1:]:
        cells = line.split(",")
        if len(cells) != len(names):
            _fail(path, f"line {n}: {len(cells)} cells, the header names {len(names)}")
        for name, cell in zip(names, cells):
            try:
                v = float(cell.strip())
            except ValueError:
                _fail(path, f"line {n}, column {name}: {cell.strip()!r} is not a number")
            if not math.isfinite(v):
                _fail(path, f"line {n}, column {name}: {cell.strip()} (every cell must be a finite number)")
            if name == STIFFNESS_COLUMN and not v > 0.0:
                _fail(path, f"line {n}, column {name}: {v:g} (the stiffness must be > 0)")
            values[name].append(v)
        lines.append(n)
    if len(lines) < MIN_ROWS:
        _fail(path, f"{len(lines)} rows: at least {MIN_ROWS} are needed over one mesh cycle")
    column = phase_cols[0]
    raw = np.array(values[column])
    cycle = 1.0 if column == "phase" else 360.0 / pinion_teeth
    unit = "" if column == "phase" else " deg"
    for i in range(1, raw.size):
        if raw[i] == raw[i - 1]:
            _fail(path, f"line {lines[i]}: {column} {raw[i]:g} repeats line {lines[i - 1]} (the phases must "
                        "increase strictly; mark a jump with [model] table_jumps)")
        if raw[i] < raw[i - 1]:
            _fail(path, f"line {lines[i]}: {column} {raw[i]:g} is below {raw[i - 1]:g} on line {lines[i - 1]} "
                        "(the phases must increase strictly)")
    if raw[0] < 0.0 or raw[-1] >= cycle:
        _fail(path, f"{column} from {raw[0]:g} to {raw[-1]:g}{unit}: one mesh cycle is [0, {cycle:g}){unit}")
    phase = raw / cycle
    gap = 1.0 + phase[0] - phase[-1]
    if gap > WRAP_FACTOR * np.max(np.diff(phase)):
        _fail(path, f"{column} from {raw[0]:g} to {raw[-1]:g}{unit} is not one mesh cycle: the rows leave a gap "
                    f"of {gap * cycle:g}{unit} across its end, over {WRAP_FACTOR:g} times their largest step")
    return CycleTable(
        path=path, phase=phase,
        stiffness=np.array(values[STIFFNESS_COLUMN]) if STIFFNESS_COLUMN in values else None,
        te=np.array(values[TE_COLUMN]) * _UM if TE_COLUMN in values else None,
        phase_column=column, lines=np.array(lines))


def require(table: "CycleTable", column: str, key: str) -> None:
    """The column ``column`` of ``table`` (raises :class:`TableError` naming ``key`` when it is absent)."""
    data = table.stiffness if column == STIFFNESS_COLUMN else table.te
    if data is None:
        _fail(table.path, f"no {column} column, which [model] {key} = \"table\" reads")
    return data


# --- the stiffness ----------------------------------------------------------------------------------------------


def detect_jumps(phase: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Phases of the jumps of a sampled periodic curve: steps over JUMP_FACTOR times the median step.

    The step between the last row and the first (across the end of the cycle) counts too; a jump is put
    half-way between its two rows.  Returns a sorted array of phases in [0, 1).
    """
    k = np.asarray(k, float)
    steps = np.abs(np.diff(np.append(k, k[0])))
    limit = max(JUMP_FACTOR * float(np.median(steps)), JUMP_FLOOR * float(np.mean(k)))
    nxt = np.append(phase[1:], phase[0] + 1.0)
    where = np.flatnonzero(steps > limit)
    return np.sort(np.mod(0.5 * (phase[where] + nxt[where]), 1.0))


def _pieces(jumps):
    """The smooth pieces around the cycle, as (start, end) with end possibly beyond 1."""
    if len(jumps) == 0:
        return [(0.0, 1.0)]
    j = list(jumps)
    return [(j[i], j[i + 1] if i + 1 < len(j) else j[0] + 1.0) for i in range(len(j))]


def _unwrap(phi, start):
    return np.where(phi >= start, phi, phi + 1.0)


def fit_pieces(table: "CycleTable", values: np.ndarray, jumps: np.ndarray,
               max_degree: int) -> tuple[list[tuple[float, float, np.ndarray]], float]:
    """Least-squares Chebyshev series of each smooth piece between the jumps.

    Returns a list of (start, end, coefficients) and the largest |fit − row| over the rows.
    """
    phase = table.phase
    out, worst = [], 0.0
    for start, end in _pieces(jumps):
        u = _unwrap(phase, start)
        inside = (u >= start - 1e-15) & (u < end - 1e-15)
        n = int(np.count_nonzero(inside))
        if n < MIN_PIECE_ROWS:
            _fail(table.path, f"{n} rows between the jumps at phases {start % 1.0:g} and {end % 1.0:g}: at least "
                              f"{MIN_PIECE_ROWS} are needed to fit a piece (check [model] table_jumps)")
        degree = int(min(max_degree, n - 1, math.floor(2.0 * math.sqrt(n))))
        x = 2.0 * (u[inside] - start) / (end - start) - 1.0
        c = chebyshev.chebfit(x, values[inside], degree)
        worst = max(worst, float(np.max(np.abs(chebyshev.chebval(x, c) - values[inside]))))
        out.append((start, end, c))
    return out, worst


def table_mesh_tables(gear: Any, table: "CycleTable", jumps: str | Sequence[float], *,
                      normalise: bool = True) -> MeshTables:
    """MeshTables of a tabulated stiffness: one lumped contact, both sides, jumps kept (module description).

    Parameters
    ----------
    gear : GearConfig-like (pressure_angle_deg, teeth, shaft_angle_deg, module_mm, face_width_mm, table_degree)
    table : CycleTable with a stiffness column
    jumps : "detect" or a sequence of phases in [0, 1)
    normalise : bool, divide k by its exact mean (the tables the dynamics read); False keeps N/m

    Returns
    -------
    MeshTables
        With ``source = "table"``, ``fit_residual`` (largest |fit − row| over k_av) and ``jumps``.
    """
    k = table.stiffness
    found = detect_jumps(table.phase, k) if isinstance(jumps, str) else np.sort(np.asarray(jumps, float))
    pieces, worst = fit_pieces(table, k, found, int(gear.table_degree))
    bp = np.unique(np.concatenate([[0.0, 1.0], np.mod(found, 1.0)]))
    nc = int(gear.table_degree) + 1
    x = chebyshev_points(nc)
    coef = np.zeros((2, bp.size - 1, len(QUANTITIES), nc))
    dg = pitch_angles(gear.teeth, np.radians(gear.shaft_angle_deg))[1]
    a = np.radians(gear.pressure_angle_deg)
    const = {"r_x": np.sin(a) * np.cos(dg), "r_y": np.sin(a) * np.sin(dg), "r_z": np.cos(a), "h": 1.0, "L1": 1.0,
             "L2": 0.0, "k2": 0.0}
    for s in range(bp.size - 1):
        lo, hi = bp[s], bp[s + 1]
        mid = 0.5 * (lo + hi)
        for start, end, c in pieces:  # the piece the segment lies in (a piece may wrap past the end of the cycle)
            shift = 0.0 if mid >= start else 1.0
            if start <= mid + shift < end:
                break
        u = lo + shift + 0.5 * (x + 1.0) * (hi - lo)
        values = chebyshev.chebval(2.0 * (u - start) / (end - start) - 1.0, c)
        ck = chebyshev_fit(values[None, :])[0]
        for q, name in enumerate(QUANTITIES):
            if name in ("k", "k1"):
                coef[:, s, q] = ck
            else:
                coef[:, s, q, 0] = const[name]
    k_av = segment_means(coef[0, :, 0], np.diff(bp))
    if normalise:
        for q in ("k", "k1"):
            coef[:, :, QUANTITIES.index(q)] /= k_av
    dense = np.linspace(-1.0, 1.0, 201)
    k_dense = chebyshev.chebval(dense, coef[0, :, 0].T, tensor=True) * (k_av if normalise else 1.0)
    outer = plain_outer_cone_distance(gear.module_mm, gear.teeth, gear.shaft_angle_deg)
    mean_module = gear.module_mm * (1.0 - 0.5 * gear.face_width_mm / outer)
    return MeshTables(
        breakpoints=bp, coef=np.ascontiguousarray(coef), contact_ratio=float("nan"),
        double_zone_fraction=float("nan"), base_pitch_mm=float(np.pi * mean_module * np.cos(a)),
        k_mean_N_per_m=float(k_av), k_min_N_per_m=float(k_dense.min()), k_max_N_per_m=float(k_dense.max()),
        slices=0, pitch_phase=(float("nan"), float("nan")), mu=(0.0, 0.0), source="table",
        fit_residual=worst / k_av, jumps=tuple(float(v) for v in np.mod(found, 1.0)),
    )


# --- the transmission error -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TeSeries:
    """The Fourier fit of a tabulated transmission error (metres): e(φ) = a0 + Σ a_n cos 2πnφ + b_n sin 2πnφ."""

    mean: float              # a0
    harmonics: np.ndarray    # (N, 2): a_n, b_n
    residual_rms: float      # RMS of fit − row over the rows
    amplitude: float         # largest |e − a0| of the fit over the cycle


def te_series(table: "CycleTable", harmonics: int) -> "TeSeries":
    """Least-squares Fourier series of ``harmonics`` harmonics of the TE column (module description)."""
    e = require(table, TE_COLUMN, "transmission_error")
    rows = e.size
    if rows < 2 * harmonics + 1:
        _fail(table.path, f"{rows} rows of {TE_COLUMN}: te_harmonics = {harmonics} needs at least "
                          f"{2 * harmonics + 1}")
    n = np.arange(1, harmonics + 1)
    arg = 2.0 * np.pi * np.outer(table.phase, n)
    A = np.column_stack([np.ones(rows), np.cos(arg), np.sin(arg)])
    sol, *_ = np.linalg.lstsq(A, e, rcond=None)
    fit = A @ sol
    ab = np.column_stack([sol[1:harmonics + 1], sol[harmonics + 1:]])
    grid = 2.0 * np.pi * np.outer(np.linspace(0.0, 1.0, 721), n)
    curve = np.cos(grid) @ ab[:, 0] + np.sin(grid) @ ab[:, 1]
    return TeSeries(mean=float(sol[0]), harmonics=ab, residual_rms=float(np.sqrt(np.mean((fit - e) ** 2))),
                    amplitude=float(np.max(np.abs(curve))))


__all__ = ["CycleTable", "TableError", "TeSeries", "read_cycle_table", "require", "detect_jumps", "fit_pieces",
           "table_mesh_tables", "te_series", "MIN_ROWS", "COLUMNS"]

"""Engineering outputs of one operating point, from dense samples of its recorded periods (numpy).

What a test rig measures, per point: the dynamic load factor, the dynamic transmission error, the
dynamic mesh force, the time in each contact state and the impact rate.

Description
-----------
The recording of a point samples the state, the mesh force F_m and the contact state at s =
``[output] engineering_samples_per_period`` uniform times per mesh period, t_k = 2π(j + k/s)/ω, k = 1..s
(:meth:`bevelsweep.analysis.trajectory.Trajectory.advance` with ``spp``), over whole mesh periods
(a settled orbit: whole cycles of its period).  From the N samples:

* K_v = max F_m / F, the dynamic load factor (F the mean load; with F < 0, max of −F_m over −F): the
  largest sample refined by the parabola through it and its neighbours (:func:`peak`), or the force at a
  jump of the tables, the larger of its one-sided limits (:func:`jump_forces`), whichever is larger;
* the dynamic transmission error x_n about its mean: RMS = sqrt(mean (x_n − x̄_n)²) and peak to peak
  max x_n − min x_n, both extremes refined by :func:`peak` (x_n is the dynamic mesh deflection along the
  line of action; a rig's angular DTE also holds the kinematic error, x_n + e(t));
* the RMS dynamic mesh force sqrt(mean (F_m − F̄_m)²) and the mean F̄_m;
* the fractions of time in drive-side contact, disengaged and in back-side contact: on each interval
  between two samples the switching functions x_n ∓ D and the trial forces K f(x_n) + 2ζẋ_n of both
  sides are interpolated linearly, and the interval is split where they cross zero (drive contact
  where x_n > D and the drive trial force > 0, back contact where x_n < −D and the back trial force
  < 0, disengaged elsewhere); the first interval starts from the state at the start of the record;
* impacts per mesh period: the drive- and back-side impacts of the record (located exactly by the
  integrator) over the recorded periods.

Errors of the sampling, Δ = 1/s of a period: means and RMS values are rectangle-rule averages over
whole periods, exact for trigonometric polynomials of degree < s, O(Δ) where F_m jumps (impacts,
tooth-pair switching) and O(Δ²) at kinks; an extreme on a smooth stretch is found to O(Δ³) (to (π/s)⁴
of the amplitude for a sinusoid), next to a contact change to O(Δ²), on a jump of the tables to O(Δ²)
(the state interpolated linearly); each contact switch is located to O(Δ²) of a period, and a contact
excursion that begins and ends between two samples is missed.  docs/model.md §15 gives the errors
measured at s = 64.

References
----------
Gou, Li & Zhu, Mech. Mach. Theory 171 (2022) 104779, §3.1 (contact states), Eq. 44 (mesh force).
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.layout import IV, IX

if TYPE_CHECKING:
    from ..config import Config
    from ..dynamics.kernel_tables import KernelTables

LEFT = 1e-13  # a phase this far before a sample's reads the left limit of a table jump there
NAMES = ("load_factor", "dte_rms", "dte_pp", "force_rms", "force_mean", "drive_fraction", "free_fraction",
         "back_fraction", "impacts_per_period")


def empty() -> dict[str, float]:
    """Every output NaN (a point without samples)."""
    return dict.fromkeys(NAMES, math.nan)


def _both(g1a, g1b, g2a, g2b):
    """Length of {θ: g1(θ) > 0 and g2(θ) > 0} for linear g1, g2 on [0, 1]: an interval of each, intersected."""
    def interval(a, b):
        with np.errstate(divide="ignore", invalid="ignore"):
            theta = np.clip(np.nan_to_num(a / (a - b)), 0.0, 1.0)
        lo = np.where(a > 0, 0.0, np.where(b > 0, theta, 1.0))
        hi = np.where(a > 0, np.where(b > 0, 1.0, theta), np.where(b > 0, 1.0, 0.0))
        return lo, hi

    lo1, hi1 = interval(g1a, g1b)
    lo2, hi2 = interval(g2a, g2b)
    return np.clip(np.minimum(hi1, hi2) - np.maximum(lo1, lo2), 0.0, 1.0)


def stiffness_at(tables: KernelTables, side: int, phase: np.ndarray) -> np.ndarray:
    """The tabulated stiffness k of ``side`` at phases in [0, 1] (Clenshaw on each phase's segment; the k row only)."""
    seg = tables.segment(phase)
    lo, hi = tables.breakpoints[seg], tables.breakpoints[seg + 1]
    x = 2.0 * (phase - lo) / (hi - lo) - 1.0
    c = tables.coef[side, seg, 0, :]  # (P, n)
    b1 = np.zeros_like(x)
    b2 = np.zeros_like(x)
    for j in range(c.shape[1] - 1, 0, -1):
        b1, b2 = 2.0 * x * b1 - b2 + c[:, j], b1
    return x * b1 - b2 + c[:, 0]


def _breakpoint_limits(tables):
    """(bp, right, left): the breakpoints of the tables in [0, 1) (1 is 0 of the next period), and per side the
    right and left limits of k there (the left limit at 0 is that at 1)."""
    bp = tables.breakpoints[:-1]
    before = np.where(bp > 0.0, bp - LEFT, 1.0)
    return (bp, tuple(stiffness_at(tables, side, bp) for side in (0, 1)),
            tuple(stiffness_at(tables, side, before) for side in (0, 1)))


def _jumps(bp, right, left):
    """The breakpoints where k jumps on either side, from :func:`_breakpoint_limits`."""
    jump = [np.abs(r - l) > 1e-9 * (1.0 + np.abs(r)) for r, l in zip(right, left)]
    return bp[jump[0] | jump[1]]


def table_jumps(tables: KernelTables) -> np.ndarray:
    """The breakpoints of the tables (in [0, 1)) where k jumps on either side (the others are kinks at most)."""
    return _jumps(*_breakpoint_limits(tables))


class _Facts:
    """What the outputs read of one set of tables, whatever the point: computed once per tables (:func:`_facts`)."""

    def __init__(self, tables):
        self.bp, right, left = _breakpoint_limits(tables)
        self.jumps = _jumps(self.bp, right, left)
        self.jump_k = tuple(np.maximum(r, l) for r, l in zip(right, left))  # the larger limit of k, per side
        self._grids = {}
        self._tables = weakref.ref(tables)

    def grid(self, spp):
        """(near, k_drive, k_back) for ``spp`` samples per period: whether a jump of k lies within one sample of
        sample k = 1..spp, and k of each side at phase 0 and the spp sample phases (read as left limits)."""
        if spp not in self._grids:
            tables = self._tables()
            pos = np.arange(1, spp + 1) / spp
            bp = np.concatenate([self.jumps - 1.0, self.jumps, self.jumps + 1.0])
            near = np.array([np.any((bp > p - 1.0 / spp - 1e-12) & (bp < p + 1.0 / spp + 1e-12)) for p in pos])
            phase = np.concatenate([[0.0], np.arange(1, spp + 1) / spp - LEFT])
            self._grids[spp] = (near, stiffness_at(tables, 0, phase), stiffness_at(tables, 1, phase))
        return self._grids[spp]


_FACTS = {}  # id(tables) -> _Facts, for the tables alive (a sweep's are the same for every point)


def _facts(tables):
    """The :class:`_Facts` of ``tables``, computed on first use and kept while the tables live."""
    facts = _FACTS.get(id(tables))
    if facts is None or facts._tables() is not tables:
        facts = _Facts(tables)
        _FACTS[id(tables)] = facts
        weakref.finalize(tables, _FACTS.pop, id(tables), None)
    return facts


def peak(values: np.ndarray, contact: np.ndarray, smooth: bool) -> float:
    """The largest of uniformly sampled values, refined by the parabola through the largest sample and its neighbours.

    The refinement applies where both neighbours are in the same contact state as the largest sample and no table
    breakpoint lies between them (``smooth[i]``: a smooth stretch, so the error falls from O(Δ²) to O(Δ³)); the
    vertex is kept within one sample of it.
    """
    i = int(np.argmax(values))
    best = float(values[i])
    if 0 < i < values.size - 1 and smooth[i] and contact[i - 1] == contact[i] == contact[i + 1]:
        a, b, c = float(values[i - 1]), best, float(values[i + 1])
        curv = a - 2.0 * b + c
        if curv < 0.0:
            shift = 0.5 * (a - c) / curv
            if abs(shift) <= 1.0:
                best = b - 0.25 * (a - c) * shift
    return best


def jump_forces(tables: KernelTables, spp: int, x: np.ndarray, xd: np.ndarray, contact: np.ndarray, D: float,
                zeta: float, factor: float, side_sign: float) -> float:
    """The largest mesh force at the jumps of the tables (the larger of their two limits), on the contact side.

    A jump at phase φ_b lies in the sample interval (k − 1)/spp < φ_b <= k/spp of every period; x_n and ẋ_n are
    interpolated linearly between its two samples (exact at φ_b = 0, the period's end), and the force is
    max(K(φ_b⁻), K(φ_b⁺)) f(x_n) + 2ζẋ_n where both samples are in contact on that side (f(x_n) > 0 there).  ``x``, ``xd``, ``contact``,
    ``factor`` include the start of the record first.  Returns −inf when no jump lies in contact.
    """
    side = 0 if side_sign > 0 else 1
    best = -math.inf
    facts = _facts(tables)
    n = x.size - 1
    for phi_b, k_right in zip(facts.bp, facts.jump_k[side]):
        k = max(int(math.ceil(phi_b * spp - 1e-9)), 0)  # the sample at or after the jump, in the period's numbering
        theta = phi_b * spp - (k - 1) if k > 0 else 1.0
        idx = np.arange(k, n + 1, spp) if k > 0 else np.arange(spp, n + 1, spp)  # the sample after the jump
        idx = idx[idx >= 1]
        lo = idx - 1
        both = (contact[lo] == side_sign) & (contact[idx] == side_sign)
        if not np.any(both):
            continue
        lo, idx = lo[both], idx[both]
        xi = x[lo] + theta * (x[idx] - x[lo])
        vi = xd[lo] + theta * (xd[idx] - xd[lo])
        f = k_right * (factor[idx] if factor is not None else 1.0)
        force = f * (xi - side_sign * D) + 2.0 * zeta * vi
        best = max(best, float(np.max(side_sign * force)))
    return best


def contact_fractions(x: np.ndarray, xd: np.ndarray, k_drive: np.ndarray, k_back: np.ndarray, D: float,
                      zeta: float) -> tuple[float, float, float]:
    """(drive, disengaged, back) fractions of the intervals between consecutive samples.

    ``x``, ``xd``: x_n and ẋ_n at the samples (the first is the start of the record); ``k_drive``, ``k_back``:
    the stiffness K(t) of each side at the samples.  Each interval is split by the linear interpolants of
    x_n ∓ D and of the trial forces (module description).
    """
    fd = k_drive * (x - D) + 2.0 * zeta * xd
    fb = k_back * (x + D) + 2.0 * zeta * xd
    drive = _both(x[:-1] - D, x[1:] - D, fd[:-1], fd[1:])
    back = _both(-(x[:-1] + D), -(x[1:] + D), -fb[:-1], -fb[1:])
    n = drive.size
    d, b = float(drive.sum()) / n, float(back.sum()) / n
    return d, 1.0 - d - b, b


def engineering_outputs(cfg: Config, tables: KernelTables, start_state: np.ndarray, samples_t: np.ndarray,
                        samples_y: np.ndarray, samples_F: np.ndarray, samples_contact: np.ndarray, impacts: np.ndarray,
                        periods: int) -> dict[str, float]:
    """The outputs of :data:`NAMES` for one recorded point (dimensionless; module description).

    Parameters
    ----------
    cfg : Config, resolved (its [parameters] are the point)
    tables : MeshTables, the master tables of the model (for the trial forces between samples)
    start_state : ndarray (14,), the state at the start of the record (t = 2π j0/ω)
    samples_t, samples_y, samples_F, samples_contact : the dense samples of the record (times, states, mesh force,
        contact state)
    impacts : int, drive- and back-side impacts in the record
    periods : int, the recorded mesh periods

    Returns
    -------
    dict, name -> float (NaN for a record without samples)
    """
    n = samples_t.size
    if n == 0 or periods <= 0:
        return empty()
    par = cfg.parameters
    omega = par.omega
    spp = n // periods
    x, xd, F = samples_y[:, IX], samples_y[:, IV], samples_F
    contact = np.asarray(samples_contact)
    # a sample is in a smooth stretch when no jump of k lies within one sample of it (its neighbours' span)
    near, k_drive, k_back = _facts(tables).grid(spp)
    smooth = ~near[np.arange(n) % spp]
    out = {}
    out["dte_rms"] = float(np.sqrt(np.mean((x - x.mean()) ** 2)))
    out["dte_pp"] = float(peak(x, contact, smooth) + peak(-x, contact, smooth))
    out["force_mean"] = float(F.mean())
    out["force_rms"] = float(np.sqrt(np.mean((F - F.mean()) ** 2)))
    # the phases of the samples are k/spp, k = 1..spp, each read as a left limit (a sample belongs to the step that
    # ends at it, the last of a period to the period's last segment); the start of the record is phase 0, a right limit
    k = (np.arange(n) % spp) + 1
    row = np.concatenate([[0], k])  # the phase of each sample (phase 0, then the spp phases of a period), the start first
    t = np.concatenate([[samples_t[0] - 2.0 * math.pi / (omega * spp)], samples_t])
    factor = 1.0
    if cfg.model.stiffness == "harmonic":
        factor = 1.0 + cfg.model.stiffness_amplitude * np.cos(omega * t)
    kd = k_drive[row] * factor
    kb = k_back[row] * factor
    xs = np.concatenate([[start_state[IX]], x])
    vs = np.concatenate([[start_state[IV]], xd])
    out["drive_fraction"], out["free_fraction"], out["back_fraction"] = contact_fractions(xs, vs, kd, kb, par.D,
                                                                                        par.zeta)
    load = par.F
    if load == 0.0:
        out["load_factor"] = math.nan
    else:
        sign = math.copysign(1.0, load)
        jumps = jump_forces(tables, spp, xs, vs, np.concatenate([[contact[-1]], contact]), par.D, par.zeta,
                            factor if np.ndim(factor) else None, int(sign))
        out["load_factor"] = float(max(peak(sign * F, contact, smooth), jumps) / abs(load))
    out["impacts_per_period"] = impacts / periods
    return out


__all__ = ["NAMES", "engineering_outputs", "contact_fractions", "stiffness_at", "table_jumps", "peak", "jump_forces",
           "empty"]

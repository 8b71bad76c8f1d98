"""The top Lyapunov exponent of a point: both estimates in one place (numpy; the kernels do the integration).

Description
-----------
*Variational* (default).  The tangent vector v is integrated with the state by the kernel
(:func:`bevelsweep.dynamics.integrator.run_periods` with ``nz = 28``), mapped by the saltation
matrix at impacts and renormalised every Δ = ``renormalize_periods`` mesh periods, which stores
ln|v| of each interval; :func:`tle_from_logs` forms

    λ_1 ≈ Σ_k ln|v(t_k)| / (K Δ T),     T = 2π/ω,

and its running history after each interval.

*Two-trajectory* (Benettin et al. 1976).  A second trajectory starts at distance d_0 =
``perturbation`` along the unit vector of the active variables, with its own mode and event
location; every Δ periods the separation d_k is measured and reset to d_0 along its own direction:
λ_1 ≈ Σ_k ln(d_k/d_0) / (K Δ T) (:func:`two_trajectory`).  It needs no Jacobian and no saltation
matrix, so it checks the variational estimate.

References
----------
Benettin, G., Galgani, L., Strelcyn, J.-M. (1976). Phys. Rev. A 14, 2338-2345.
Benettin, G., Galgani, L., Giorgilli, A., Strelcyn, J.-M. (1980). Meccanica 15, 9-30.
Müller, P. C. (1995). Chaos, Solitons & Fractals 5, 1671-1681.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.layout import N_STATE, TWO_PI
from ..dynamics.status import Status

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..config import Config
    from .trajectory import Trajectory


def tle_from_logs(logs: np.ndarray, periods_per_log: int, T: float) -> tuple[float, np.ndarray]:
    """(TLE, running history) from the log growths of consecutive intervals of ``periods_per_log`` periods.

    Returns (nan, empty) when there are no logs.
    """
    if logs.size == 0:
        return math.nan, np.zeros(0)
    cum = np.cumsum(logs)
    elapsed = periods_per_log * T * np.arange(1, logs.size + 1)
    history = cum / elapsed
    return float(history[-1]), history


def two_trajectory(cfg: Config, ref: Trajectory, pert: Trajectory, n_periods: int, columns: Sequence[int], *,
                   spp: int = 0) -> tuple:
    """Benettin's two-trajectory estimate over ``n_periods``; advances both trajectories.

    Parameters
    ----------
    cfg : Config (its ``[lyapunov]`` and ω)
    ref, pert : Trajectory, the reference and the perturbed trajectory, at the same time
    n_periods : int
    columns : sequence of int, the state variables the separation is measured in
    spp : int, dense samples per period of the reference trajectory (0: none)

    Returns
    -------
    tle : float (nan when no full interval was integrated)
    history : ndarray, the running estimate after each interval
    strobe, impacts : lists of ndarray, what the reference trajectory recorded (its sections)
    records : list of Recorded, the reference trajectory's records (its dense samples)
    """
    lyc = cfg.lyapunov
    T = TWO_PI / cfg.parameters.omega
    d0 = lyc.perturbation
    cols = list(columns)
    logs, strobe, impacts, records = [], [], [], []
    block = lyc.renormalize_periods
    left = n_periods
    while left > 0 and ref.status == Status.OK and pert.status == Status.OK:
        nb = min(block, left)
        r = ref.advance(nb, record=True, spp=spp)
        pert.advance(nb, record=False)
        strobe.append(r.strobe)
        impacts.append(r.impacts)
        records.append(r)
        left -= nb
        if pert.status != Status.OK:
            break
        dz = pert.z[:N_STATE] - ref.z[:N_STATE]
        dist = float(np.sqrt(np.sum(dz[cols] ** 2)))
        if not dist > 0.0 or not math.isfinite(dist):
            break
        if nb == block:  # a final partial block is not used in the estimate
            logs.append(math.log(dist / d0))
        pert.z[:N_STATE] = ref.z[:N_STATE] + dz * (d0 / dist)
        pert.reset_mode()
    tle, hist = tle_from_logs(np.array(logs), block, T)
    return tle, hist, strobe, impacts, records

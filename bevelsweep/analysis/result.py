"""What one operating point recorded: :class:`PointResult` (numpy only).

:func:`bevelsweep.analysis.point.simulate_point` fills it in the process that runs the point; a
sweep's workers send it back to the main process, which writes it and never loads numba.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..dynamics.layout import N_STATE
from .classify import START_INITIAL
from .outputs import empty as outputs_empty


@dataclass
class PointResult:
    """Everything recorded at one operating point."""

    status: int
    message: str
    strobe: np.ndarray              # (m, 14): Γn, the state at t = 2πj/ω
    drive_t: np.ndarray             # (a,): times of drive-side impacts (x_n crossing D upward)
    drive: np.ndarray               # (a, 14): Γp
    back_t: np.ndarray              # (b,)
    back: np.ndarray                # (b, 14): Γq
    n: int
    p: int
    q: int
    label: str
    motion: int
    tle: float                      # the Floquet exponent of a settled periodic orbit, else the Benettin estimate
    tle_history: np.ndarray         # running Benettin estimate after each renormalisation (empty when not computed)
    final_state: np.ndarray         # (14,): state at the end of the recording
    final_period: int               # mesh-period index at the end
    tle_error: float = math.nan     # uncertainty of tle (0 for a Floquet exponent)
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=complex))  # Floquet, largest first
    orbit: np.ndarray = field(default_factory=lambda: np.zeros((0, N_STATE)))  # (m, 14) the Newton-refined orbit's
                                    # stroboscopic points P^1(x*) .. P^m(x*) = x* (empty: no periodic orbit)
    orbit_residual: float = math.nan  # |P^n(x*) − x*| / (1 + |x*|) of the refined orbit
    transient: int = 0              # transient periods integrated
    x_n_max: float = math.nan       # largest x_n over the record (dense samples, Hermite-refined; NaN: not sampled)
    x_n_min: float = math.nan       # smallest x_n over the record
    start: int = START_INITIAL      # where the start came from (START_*), set by the sweeps
    steps: int = 0
    rejected: int = 0
    events: int = 0
    rhs_evaluations: int = 0
    wall_time: float = 0.0
    trajectory: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=outputs_empty)  # engineering outputs (analysis/outputs.py), dimensionless
    scale_length_um: float = math.nan   # b of the physical inputs (NaN: dimensionless inputs only)
    scale_force_N: float = math.nan     # m_e b ω_n²
    scale_frequency_Hz: float = math.nan  # ω_n / 2π
    dimensionless_value: float = math.nan  # the [parameters] value a swept physical value maps to (set by sweeps)


__all__ = ["PointResult"]

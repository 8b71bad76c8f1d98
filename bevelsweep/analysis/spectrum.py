"""Amplitude spectra of the points of a sweep, re-simulated from the states the sweep stored.

A sweep file holds, per point, its stroboscopic section Γn: one state per mesh period.  That record is
sampled once per period, so it cannot hold any frequency above half the mesh frequency (everything folds
onto [0, ½) of the mesh order), and it is too short for a spectrum of the mesh harmonics.  The spectra of a
waterfall are therefore taken from a new record of each point: :func:`sweep_spectra` starts each point
from the last state of its Γn (on the attractor the sweep found, at a stroboscopic time, where the field
is the same as at t = 0) and integrates ``periods`` mesh periods with ``samples_per_period`` uniform dense
samples (the integrator's dense output, which does not change the trajectory).  Each point is independent:
the function takes any subset of rows, so that it can be mapped over workers.

The spectrum of x_n − mean (the dynamic transmission error) or of F_m − mean is the one-sided amplitude
spectrum with a periodic Hann window, scaled so that a sinusoid of amplitude a on a bin shows as a; bin k is at
k / periods mesh orders (frequency k ω / periods in units of ω_n).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import layout as ly
from ..dynamics.status import Status
from ..gear.physical import resolve
from .trajectory import Trajectory, model_tables

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import Any
    from ..config import Config

SIGNALS = ("dte", "F_m")
MIN_PERIODS = 8  # fewer mesh periods than this resolve no subharmonic: refused


@dataclass(frozen=True)
class Spectra:
    """Amplitude spectra of rows of a sweep, on a common grid of mesh orders."""

    rows: np.ndarray        # (R,) the sweep rows
    orders: np.ndarray      # (K,) frequency of each bin in multiples of the mesh frequency
    amplitude: np.ndarray   # (R, K) dimensionless amplitude (x_n in b, F_m in m_e b ω_n²); NaN: no spectrum
    omega: np.ndarray       # (R,) the dimensionless mesh frequency of each row
    signal: str             # "dte" or "F_m"
    periods: int
    samples_per_period: int
    notes: tuple            # (row, why it has no spectrum)


def amplitude_spectrum(signal: np.ndarray, periods: int) -> tuple[np.ndarray, np.ndarray]:
    """(orders, amplitudes) of a record of ``periods`` whole mesh periods of uniform samples (mean removed)."""
    x = np.asarray(signal, float)
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(x.size) / x.size)  # periodic Hann: exact on a bin
    amp = 2.0 * np.abs(np.fft.rfft((x - x.mean()) * window)) / window.sum()
    return np.arange(amp.size) / periods, amp


def start_states(f: Any) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """(rows, states): the last Γn state of every row of a sweep file that has one, and the rows without one."""
    sec = f.sections["time"]
    rows, states, missing = [], [], []
    for i in range(f.points):
        state, _ = sec.of(i)
        if state.shape[0] and bool(f.done[i]):
            rows.append(i)
            states.append(state[-1])
        else:
            missing.append(i)
    return np.array(rows, dtype=np.int64), np.array(states).reshape(-1, ly.N_STATE), missing


def sweep_spectra(cfg: Config, parameter: str, values: Sequence[float], states: np.ndarray, *,
                  rows: Sequence[int] | None = None, signal: str = "dte", periods: int = 64,
                  samples_per_period: int = 32) -> Spectra:
    """The :class:`Spectra` of points of a sweep of ``parameter`` at ``values`` from ``states``.

    Parameters
    ----------
    cfg : Config of the sweep (the file's ``config``)
    parameter : the swept key (``omega``, ``physical.speed_rpm``, …)
    values : (R,) the swept values; states : (R, 14) the start state of each
    rows : (R,) the sweep rows they belong to (default 0 … R − 1), carried into the result
    signal : "dte" (x_n) or "F_m"
    periods, samples_per_period : the length and resolution of the new record (bins of 1/periods orders up to
        samples_per_period / 2)
    """
    if signal not in SIGNALS:
        raise ValueError(f"signal {signal!r}: one of {', '.join(SIGNALS)}")
    if periods < MIN_PERIODS:
        raise ValueError(f"{periods} mesh periods are too short for a spectrum: at least {MIN_PERIODS}")
    values = np.asarray(values, float)
    rows = np.arange(values.size) if rows is None else np.asarray(rows, dtype=np.int64)
    n = periods * samples_per_period
    orders = np.arange(n // 2 + 1) / periods
    amp = np.full((values.size, orders.size), np.nan)
    omega = np.full(values.size, np.nan)
    notes = []
    for k, (value, state) in enumerate(zip(values, np.asarray(states, float))):
        point = resolve(cfg.replace_parameter(parameter, float(value)))
        omega[k] = point.parameters.omega
        tr = Trajectory(point, state, model_tables(point))
        rec = tr.advance(periods, record=True, spp=samples_per_period)
        if tr.status != Status.OK or rec.samples_t.size < n:
            notes.append((int(rows[k]), f"the new record ended early ({tr.status.name.lower()} after "
                                        f"{rec.periods} of {periods} periods)"))
            continue
        x = rec.samples_y[-n:, ly.IX] if signal == "dte" else rec.samples_F[-n:]
        amp[k] = amplitude_spectrum(x, periods)[1]
    return Spectra(rows=rows, orders=orders, amplitude=amp, omega=omega, signal=signal, periods=periods,
                   samples_per_period=samples_per_period, notes=tuple(notes))


def file_spectra(f: Any, *, signal: str = "dte", periods: int = 64, samples_per_period: int = 32) -> Spectra:
    """:func:`sweep_spectra` of every row of a sweep file (read with sections) that has a Γn to start from.

    A row without one (not computed, or failed before recording) is in ``notes``.
    """
    if f.config is None:
        raise ValueError(f"{f.path}: its configuration does not load ({f.config_error}); no point can be re-run")
    if "time" not in f.sections:
        raise ValueError(f"{f.path}: read without its sections; the start states are in /sections/time")
    rows, states, missing = start_states(f)
    out = sweep_spectra(f.config, f.parameter, f.value[rows], states, rows=rows, signal=signal, periods=periods,
                        samples_per_period=samples_per_period)
    notes = tuple((int(i), "no stroboscopic state stored to start from") for i in missing) + out.notes
    return Spectra(**{**out.__dict__, "notes": notes})


__all__ = ["Spectra", "SIGNALS", "MIN_PERIODS", "amplitude_spectrum", "start_states", "sweep_spectra",
           "file_spectra"]

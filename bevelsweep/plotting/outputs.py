"""Physical units in the sweep figures, and the engineering outputs along a sweep.

A sweep file of physical inputs holds the swept physical value (``/sweep/value``: rpm, N m, µm), the
dimensionless value it maps to (``/sweep/dimensionless_value``) and the scales of every point (the length
unit b in µm, the force unit m_e b ω_n² in N, ω_n/2π in Hz).  :func:`view` gives the figures either axis
(``units = "physical"``: the physical value, with the dimensionless one on a secondary axis; or
``"dimensionless"``) and scales x_n and the other displacements to µm, velocities to mm/s and the TLE to 1/s.
:func:`outputs_figure` draws the engineering outputs of every point (docs/model.md §15) against the same axis:
load factor, dynamic transmission error, RMS mesh force, contact fractions, impact rate.

References
----------
Gou, Li & Zhu, Mech. Mach. Theory 171 (2022) 104779, §3.1 (the dimensionless quantities and their scales).
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np
from matplotlib.figure import Figure

from ..config import STATE_NAMES
from ..errors import BevelsweepError
from ..io.layout import OUTPUT_FIELDS as OUTPUTS  # noqa: F401  (re-exported: the --var names of the outputs)
from .common import parameter_label

UNITS = ("physical", "dimensionless")
FRACTION_COLOURS = {"drive_fraction": "tab:blue", "free_fraction": "0.75", "back_fraction": "tab:green"}


class View(NamedTuple):
    """How a sweep file is drawn."""

    file: object          # the SweepFile to draw (axis values, sections and history in the units chosen)
    physical: bool        # lengths in µm, forces in N, rates per second
    secondary: tuple      # (forward, inverse, label) of a secondary x axis, or None


def has_physical(f):
    """Whether the file's points carry the scales of physical inputs."""
    s = f.scale_length_um
    return s is not None and np.any(np.isfinite(s))


def _monotone(x, y):
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2:
        return None
    order = np.argsort(x)
    x, y = x[order], y[order]
    if np.all(np.diff(y) > 0):
        return x, y
    return None


def view(f, units=None):
    """The :class:`View` of ``f`` in ``units`` ("physical", "dimensionless", or None: physical when it can be).

    Raises
    ------
    BevelsweepError
        ``units = "physical"`` for a file without physical inputs, or an unknown ``units``.
    """
    if units not in (None,) + UNITS:
        raise BevelsweepError(f"--units {units!r}: must be one of {', '.join(UNITS)}")
    physical = has_physical(f) if units is None else units == "physical"
    if physical and not has_physical(f):
        raise BevelsweepError(f"{f.path}: --units physical needs physical inputs ([physical] with a length unit); "
                              "this sweep has dimensionless inputs only")
    swept_physical = f.parameter.startswith("physical.")
    out, secondary = f, None
    if swept_physical and not physical and f.dimensionless_parameter:
        out = dataclasses.replace(f, value=f.dimensionless_value, parameter=f.dimensionless_parameter)
    elif swept_physical and f.dimensionless_parameter:
        pairs = _monotone(f.value, f.dimensionless_value)
        if pairs is not None:
            x, y = pairs
            secondary = (lambda v: _interp(v, x, y), lambda w: _interp(w, y, x),
                         parameter_label(f.dimensionless_parameter))
    if physical:
        out = _scaled(out)
    return View(out, physical, secondary)


def _interp(v, x, y):
    """Piecewise-linear y(v) through the points (x, y), continued linearly beyond both ends."""
    v = np.asarray(v, dtype=float)
    out = np.interp(v, x, y)
    lo, hi = v < x[0], v > x[-1]
    out = np.where(lo, y[0] + (v - x[0]) * (y[1] - y[0]) / (x[1] - x[0]), out)
    return np.where(hi, y[-1] + (v - x[-1]) * (y[-1] - y[-2]) / (x[-1] - x[-2]), out)


def _scaled(f):
    """A copy whose sections hold lengths in µm and velocities in mm/s, and whose TLE is per second."""
    b = np.nan_to_num(f.scale_length_um, nan=1.0)  # µm per unit of length
    rate = 2.0 * math.pi * np.nan_to_num(f.scale_frequency_Hz, nan=1.0)  # 1/s per unit of inverse time
    col = np.array(_column_scales())
    sections = {}
    for name, sec in f.sections.items():
        rows = sec.point
        factor = np.where(col[None, :] == 0, b[rows][:, None], b[rows][:, None] * rate[rows][:, None] * 1e-3)
        sections[name] = dataclasses.replace(sec, state=sec.state * factor)
    return dataclasses.replace(f, sections=sections, tle=f.tle * rate)


def scaled_orbit(f):
    """An orbit file in physical units: sections and trajectory states in µm and mm/s, forces in N.

    Returns (the scaled copy, the length unit b in µm); the TLE stays per unit dimensionless time.
    """
    g = _scaled(f)
    b = float(f.scale_length_um[0])
    rate = 2.0 * math.pi * float(f.scale_frequency_Hz[0])
    force = float(f.scale_force_N[0])
    tr = dict(f.trajectory or {})
    if "state" in tr:
        col = np.array(_column_scales())
        tr["state"] = tr["state"] * np.where(col == 0, b, b * rate * 1e-3)[None, :]
    for name in ("F_m", "F1", "F2"):
        if name in tr:
            tr[name] = tr[name] * force
    return dataclasses.replace(g, trajectory=tr, tle=f.tle), b


def _column_scales():
    """Per state variable: 0 for a displacement (µm), 1 for a velocity (mm/s)."""
    return [1 if name.startswith("d") else 0 for name in STATE_NAMES]


def state_unit(var):
    """The physical unit of a state variable: µm or mm/s."""
    return "mm/s" if var.startswith("d") else "µm"


def add_secondary(ax, v):
    """The secondary x axis of a view below ``ax`` (its lowest panel), or None."""
    if v.secondary is None:
        return None
    fwd, inv, label = v.secondary
    sec = ax.secondary_xaxis(-0.42, functions=(fwd, inv))
    sec.set_xlabel(label, fontsize=9)
    return sec


# --- the engineering outputs ----------------------------------------------------------------------------------

def _rows(f):
    rows = np.flatnonzero(f.done)
    return rows[np.argsort(f.value[rows], kind="stable")]


def output_values(f, name, physical):
    """(values, unit label) of output ``name`` per row; physical: µm, N, 1/s where the output has a unit."""
    data = np.asarray(getattr(f, name), dtype=float)
    if not physical:
        units = {"dte_rms": "b", "dte_pp": "b", "force_rms": "m_e b ω_n²", "force_mean": "m_e b ω_n²",
                 "impacts_per_period": "per mesh period"}
        return data, units.get(name, "")
    if name in ("dte_rms", "dte_pp"):
        return data * f.scale_length_um, "µm"
    if name in ("force_rms", "force_mean"):
        return data * f.scale_force_N, "N"
    if name == "impacts_per_period":
        omega = f.dimensionless_value if f.dimensionless_parameter == "omega" else np.full(f.points, np.nan)
        if not np.any(np.isfinite(omega)) and f.config is not None:
            from ..gear.physical import resolve

            omega = np.full(f.points, resolve(f.config).parameters.omega)
        return data * omega * f.scale_frequency_Hz, "per second"
    return data, ""


OUTPUT_LABELS = {
    "load_factor": "load factor K_v = max F_m / F", "dte_rms": "DTE, RMS", "dte_pp": "DTE, peak to peak",
    "force_rms": "mesh force F_m, RMS", "force_mean": "mean mesh force", "drive_fraction": "drive contact",
    "free_fraction": "disengaged", "back_fraction": "back contact", "impacts_per_period": "impacts",
}


SHORT_LABELS = {"load_factor": "K_v = max F_m / F", "dte_rms": "DTE RMS", "dte_pp": "DTE p-p", "force_rms": "F_m RMS",
                "force_mean": "mean F_m", "impacts_per_period": "impacts"}


def plot_output(f, name, *, physical=False, ax=None):
    """One engineering output against the swept parameter (the contact fractions: stacked)."""
    rows = _rows(f)
    x = f.value[rows]
    if name in FRACTION_COLOURS:
        stack = [np.asarray(getattr(f, n), float)[rows] for n in FRACTION_COLOURS]
        arts = ax.stackplot(x, *stack, colors=list(FRACTION_COLOURS.values()),
                            labels=[OUTPUT_LABELS[n] for n in FRACTION_COLOURS], lw=0)
        ax.set_ylim(0.0, 1.0)
        ax.set_ylabel("fraction of time")
        ax.legend(loc="upper right", fontsize=7, ncol=3)
        return arts
    values, unit = output_values(f, name, physical)
    (line,) = ax.plot(x, values[rows], "-", lw=0.9, marker="o" if rows.size <= 200 else "", ms=2.5, mew=0,
                      color="0.15", label=OUTPUT_LABELS[name])
    ax.set_ylabel(SHORT_LABELS.get(name, OUTPUT_LABELS[name]) + (f" [{unit}]" if unit else ""), fontsize=9)
    return [line]


def outputs_figure(f, *, physical=False, secondary=None, title=""):
    """The engineering outputs of a sweep: load factor, DTE (RMS and peak to peak), RMS mesh force, contact
    fractions and impact rate, one panel each on the swept axis."""
    fig = Figure(figsize=(10.0, 10.0), layout="constrained")
    axes = fig.subplots(5, 1, sharex=True)
    plot_output(f, "load_factor", physical=physical, ax=axes[0])
    axes[0].axhline(1.0, color="0.6", lw=0.6)
    rms = plot_output(f, "dte_rms", physical=physical, ax=axes[1])
    rows = _rows(f)
    pp, unit = output_values(f, "dte_pp", physical)
    axes[1].plot(f.value[rows], pp[rows], "-", lw=0.9, color="tab:orange", label="peak to peak")
    rms[0].set_label("RMS")
    axes[1].set_ylabel("DTE" + (f" [{unit}]" if unit else ""), fontsize=9)
    axes[1].legend(loc="upper left", fontsize=7)
    plot_output(f, "force_rms", physical=physical, ax=axes[2])
    plot_output(f, "drive_fraction", physical=physical, ax=axes[3])
    plot_output(f, "impacts_per_period", physical=physical, ax=axes[4])
    for ax in axes:
        ax.grid(alpha=0.25, lw=0.5)
    axes[-1].set_xlabel(parameter_label(f.parameter))
    if secondary is not None:
        fwd, inv, label = secondary
        sec = axes[-1].secondary_xaxis(-0.42, functions=(fwd, inv))
        sec.set_xlabel(label, fontsize=9)
    fig.suptitle(title or "engineering outputs", fontsize=11)
    return fig


def output_figure(f, name, *, physical=False, secondary=None, title=""):
    """One engineering output on its own (``bevelsweep plot --var NAME``)."""
    fig = Figure(figsize=(10.0, 3.6), layout="constrained")
    ax = fig.subplots()
    plot_output(f, name, physical=physical, ax=ax)
    ax.grid(alpha=0.25, lw=0.5)
    ax.set_xlabel(parameter_label(f.parameter))
    if secondary is not None:
        fwd, inv, label = secondary
        sec = ax.secondary_xaxis(-0.42, functions=(fwd, inv))
        sec.set_xlabel(label, fontsize=9)
    fig.suptitle(title, fontsize=11)
    return fig


__all__ = ["UNITS", "OUTPUTS", "View", "view", "has_physical", "state_unit", "add_secondary", "plot_output",
           "outputs_figure", "output_figure", "output_values"]

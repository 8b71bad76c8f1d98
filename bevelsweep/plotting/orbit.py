"""Orbit plots in the manner of the paper's Figs. 10–12.

(a) the phase portrait (x_n, ẋ_n) of the recorded periods with its Poincaré (stroboscopic) points and the
contact boundaries x_n = ±D; (b) the time history of the total normal mesh force F_m; (c) the normal forces of
the two tooth pairs, F1 = L1 F_m and F2 = L2 F_m, with the load shares L1, L2 over a few mesh periods, where the
tooth switching shows.

Each ``plot_*`` function draws on ``ax`` (the current axes of pyplot when None) and returns its
artists; :func:`plot_orbit_file` writes the combined figure and each panel on its own.
"""

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from matplotlib.figure import Figure

from ..analysis.classify import MOTION_NAMES, Motion
from ..config import STATE_NAMES
from .common import FORMATS, axes_or_current, parameter_label, save

X_N, DX_N = STATE_NAMES.index("x_n"), STATE_NAMES.index("dx_n")
FORCE_PERIODS = 20  # mesh periods of the F_m time history (b): the last ones recorded
ZOOM_PERIODS = 3  # mesh periods of the pair forces (c): the last ones recorded
POINCARE_COLOUR = "tab:red"  # the paper's "●"
TRAJECTORY_COLOUR = "tab:blue"
PAIR_COLOURS = ("tab:blue", "tab:orange")  # entering pair, leaving pair


def _omega(f):
    return f.config.parameters.omega if f.config is not None else None


def _last_periods(f, periods):
    """Index range of the trajectory samples of the last ``periods`` mesh periods (all without ω)."""
    t = f.trajectory["t"]
    omega = _omega(f)
    if omega is None or t.size == 0:
        return slice(None)
    start = t[-1] - periods * 2.0 * math.pi / omega
    return slice(int(np.searchsorted(t, start - 1e-12)), t.size)


class PhaseArtists(NamedTuple):
    trajectory: object  # Line2D (x_n, ẋ_n) of the recorded periods
    poincare: object    # Line2D of the stroboscopic points (markers)
    bounds: list        # the lines x_n = D and x_n = -D


def plot_phase(f, *, ax=None):
    """Phase portrait (x_n, ẋ_n) with the Poincaré points (red) and the lines x_n = ±D (Figs. 10a–12a).

    Parameters
    ----------
    f : SweepFile of kind "orbit", read with ``sections=True``
    ax : matplotlib Axes, optional

    Returns
    -------
    PhaseArtists
    """
    ax = axes_or_current(ax)
    state = f.trajectory["state"]
    (traj,) = ax.plot(state[:, X_N], state[:, DX_N], "-", lw=0.5, color=TRAJECTORY_COLOUR, label="trajectory",
                      rasterized=state.shape[0] > 50_000)
    strobe = f.sections["time"].state
    (poincare,) = ax.plot(strobe[:, X_N], strobe[:, DX_N], ls="none", marker="o", ms=4.5, mew=0.0,
                          color=POINCARE_COLOUR, label="Poincaré map (Γn)", zorder=3)
    bounds = []
    if f.config is not None:
        bounds = _boundaries(ax, state[:, X_N], f.config.parameters.D)
    ax.set_xlabel("relative displacement $x_n$")
    ax.set_ylabel(r"relative velocity $\dot{x}_n$")
    ax.legend(loc="upper left", fontsize=8)
    return PhaseArtists(traj, poincare, bounds)


def _boundaries(ax, x, D):
    """The lines x_n = ±D; the x range is that of the orbit, widened to a boundary only when it is near.

    A boundary far from the orbit would squeeze the orbit into a sliver; it is named in a corner instead.
    """
    lo, hi = (float(np.min(x)), float(np.max(x))) if x.size else (-D, D)
    span = max(hi - lo, 1e-3 * max(1.0, D))
    shown, lines = [lo, hi], []
    for b, name in ((D, "D"), (-D, "−D")):
        if lo - span <= b <= hi + span:
            shown.append(b)
            lines.append(ax.axvline(b, color="0.3", ls="--", lw=0.8,
                                    label=r"$x_n = \pm D$" if not lines else None))
        else:
            side = "left" if b < lo else "right"
            ax.text(0.99, 0.02, f"$x_n$ = {name} = {b:g} is off scale ({side})".replace("-", "−"),
                    transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.3")
    a, c = min(shown), max(shown)
    ax.set_xlim(a - 0.06 * (c - a), c + 0.06 * (c - a))
    return lines


class ForceArtists(NamedTuple):
    line: object    # Line2D (t, F_m)
    zero: object    # the line F_m = 0
    window: object  # the span of panel (c), or None


def plot_force(f, *, periods=FORCE_PERIODS, zoom_periods=ZOOM_PERIODS, ax=None):
    """Time history of the total normal mesh force F_m over the last ``periods`` mesh periods (Figs. 10b–12b).

    The last ``zoom_periods`` periods, enlarged in :func:`plot_pair_forces`, are shaded and marked "c"
    (``zoom_periods=0``: no shading).
    """
    ax = axes_or_current(ax)
    tr = f.trajectory
    rows = _last_periods(f, periods)
    (line,) = ax.plot(tr["t"][rows], tr["F_m"][rows], "-", lw=0.7, color="k", label="$F_m$")
    zero = ax.axhline(0.0, color="0.5", lw=0.6)
    window = None
    if zoom_periods and tr["t"].size:
        z = _last_periods(f, zoom_periods)
        t0, t1 = tr["t"][z][0], tr["t"][z][-1]
        window = ax.axvspan(t0, t1, color="tab:orange", alpha=0.15, lw=0)
        ax.text(0.5 * (t0 + t1), 0.97, "c", transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=9)
    ax.set_xlabel("dimensionless time t")
    ax.set_ylabel("total normal force $F_m$")
    return ForceArtists(line, zero, window)


class PairArtists(NamedTuple):
    F1: object      # Line2D, normal force of the entering pair
    F2: object      # Line2D, of the leaving pair
    F_m: object     # Line2D, the total
    L1: object      # Line2D on the twin axis, load share of the entering pair
    L2: object      # Line2D on the twin axis
    shares_ax: object  # the twin axis of the load shares


def plot_pair_forces(f, *, periods=ZOOM_PERIODS, ax=None):
    """Normal forces F1 = L1 F_m, F2 = L2 F_m and F_m, and the load shares L1, L2, over the last few periods.

    The paper's Figs. 10c–12c: in the double-pair zones the force is shared, at the switching
    points it jumps.  The load shares are on a twin axis (right).
    """
    ax = axes_or_current(ax)
    tr = f.trajectory
    rows = _last_periods(f, periods)
    t = tr["t"][rows]
    F_m = ax.plot(t, tr["F_m"][rows], "-", lw=1.4, color="k", label="$F_m$")[0]
    F1 = ax.plot(t, tr["F1"][rows], "-", lw=1.0, color=PAIR_COLOURS[0], label="$F_1 = L_1 F_m$ (entering pair)")[0]
    F2 = ax.plot(t, tr["F2"][rows], "-", lw=1.0, color=PAIR_COLOURS[1], label="$F_2 = L_2 F_m$ (leaving pair)")[0]
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("dimensionless time t")
    ax.set_ylabel("normal force")
    twin = ax.twinx()
    L1 = twin.plot(t, tr["L1"][rows], ":", lw=1.0, color=PAIR_COLOURS[0], label="$L_1$")[0]
    L2 = twin.plot(t, tr["L2"][rows], ":", lw=1.0, color=PAIR_COLOURS[1], label="$L_2$")[0]
    twin.set_ylim(-0.05, 1.6)
    twin.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
    twin.set_ylabel("load share L (dotted)")
    handles = [F_m, F1, F2, L1, L2]
    ax.legend(handles=handles, loc="upper left", fontsize=7, ncol=3)
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.35 * (hi - lo))  # room for the legend
    return PairArtists(F1, F2, F_m, L1, L2, twin)


def orbit_title(f):
    """File, point, label, motion class and TLE of an orbit file."""
    motion = int(f.motion[0])
    name = MOTION_NAMES[Motion(motion)] if motion >= 0 else "not computed"
    label = f.label[0] if f.label[0] == name else f"{f.label[0]} ({name})"
    tle = "not computed" if math.isnan(f.tle[0]) else f"{f.tle[0]:.3g}"
    return f"{Path(f.path).name}: {parameter_label(f.parameter)} = {f.value[0]:g}, {label}, TLE {tle}"


def orbit_figure(f):
    """(a) the phase portrait on the left, (b) F_m and (c) the pair forces on the right."""
    fig = Figure(figsize=(12.0, 6.0), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.25])
    a = fig.add_subplot(grid[:, 0])
    b = fig.add_subplot(grid[0, 1])
    c = fig.add_subplot(grid[1, 1])
    plot_phase(f, ax=a)
    plot_force(f, ax=b)
    plot_pair_forces(f, ax=c)
    for ax, tag in ((a, "(a) phase portrait and Poincaré map"), (b, f"(b) total normal force, last {FORCE_PERIODS} "
                                                                     "mesh periods"),
                    (c, f"(c) pair forces and load shares, last {ZOOM_PERIODS} mesh periods")):
        ax.set_title(tag, fontsize=9, loc="left")
        ax.grid(alpha=0.25, lw=0.5)
    fig.suptitle(orbit_title(f), fontsize=11)
    return fig


PANELS = {"phase": (plot_phase, (6.0, 5.0)), "force": (plot_force, (8.0, 3.5)),
          "pair_forces": (plot_pair_forces, (8.0, 4.0))}  # file stem: (drawing function, figure size)


def plot_orbit_file(path, out_dir, *, fmt="png"):
    """Write ``orbit.<fmt>`` (the three panels) and each panel on its own into ``out_dir``.

    Parameters
    ----------
    path : path of an orbit file (``bevelsweep orbit -o``)
    out_dir : path, created if needed
    fmt : "png", "pdf" or "svg"

    Returns
    -------
    list of Path
        ``orbit``, ``phase``, ``force``, ``pair_forces``, in that order.

    Raises
    ------
    BevelsweepError
        When ``path`` is not an orbit file.
    """
    from ..io.read import read_sweep

    f = read_sweep(path, what="orbit")
    return write_orbit_plots(f, out_dir, fmt=fmt)


def write_orbit_plots(f, out_dir, *, fmt="png"):
    """:func:`plot_orbit_file` for an orbit file already read."""
    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r}: one of {', '.join(FORMATS)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [save(orbit_figure(f), out / f"orbit.{fmt}")]
    for stem, (draw, size) in PANELS.items():
        fig = Figure(figsize=size, layout="constrained")
        ax = fig.subplots()
        draw(f, ax=ax)
        ax.grid(alpha=0.25, lw=0.5)
        fig.suptitle(orbit_title(f), fontsize=10)
        paths.append(save(fig, out / f"{stem}.{fmt}"))
    return paths


__all__ = ["PhaseArtists", "ForceArtists", "PairArtists", "plot_phase", "plot_force", "plot_pair_forces",
           "orbit_figure", "plot_orbit_file", "write_orbit_plots"]

"""Basin maps: which attractor each start of the grid reaches, with the attractors' stroboscopic points.

One colour per attractor (black for unbounded starts, grey for failed ones, white for starts not
computed yet); the legend names each attractor by its label with its basin fraction; each attractor's
representative Γn points are drawn over the map in the two grid variables, as stars in its colour edged
in black.
The starts and the Γn points lie in the same section (t = 0 modulo the mesh period), so a periodic
attractor's points sit inside its own basin; a non-periodic attractor's points are drawn as small dots.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from ..analysis.attractors import FAILED, UNBOUNDED
from ..analysis.classify import Motion
from ..config import STATE_NAMES
from .common import DEFAULT_STYLE, axes_or_current, cell_edges, output_dir, save, share_text, state_label

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from ..io.basins import Attractors, BasinsFile
    from .common import Style

ATTRACTOR_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
                     "#17becf", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2")
OUTCOME_COLOURS = {UNBOUNDED: "#000000", FAILED: "#7f7f7f"}
MISSING_COLOUR = "#ffffff"
LEGEND_ENTRIES = 16  # attractors named in the legend (the rest as "others")


def attractor_colours(att: Attractors) -> list:
    """One colour per attractor id: unbounded black, failed grey, the others in turn."""
    colours, k = [], 0
    for lab in att.label:
        if lab in OUTCOME_COLOURS:
            colours.append(OUTCOME_COLOURS[lab])
        else:
            colours.append(ATTRACTOR_COLOURS[k % len(ATTRACTOR_COLOURS)])
            k += 1
    return colours


class BasinArtists(NamedTuple):
    mesh: object     # QuadMesh of the attractor ids
    points: list     # one Line2D per attractor: its representative Γn points in the grid variables
    legend: object
    colours: list    # the colour of each attractor id


def plot_basins(b: BasinsFile, *, ax: Axes | None = None) -> BasinArtists:
    """The basin map of a :class:`~bevelsweep.io.basins.BasinsFile` with the attractors' Γn points.

    Returns
    -------
    BasinArtists
    """
    from matplotlib.patches import Patch

    ax = axes_or_current(ax)
    att, g = b.attractors, b.grid
    colours = attractor_colours(att)
    cmap = ListedColormap([MISSING_COLOUR, *colours])
    a0, a1 = np.argsort(g.axes[0], kind="stable"), np.argsort(g.axes[1], kind="stable")
    ids = b.ids[np.ix_(a0, a1)].astype(float) + 1.0  # 0: not computed
    mesh = ax.pcolormesh(cell_edges(g.axes[0][a0]), cell_edges(g.axes[1][a1]), ids.T, cmap=cmap, vmin=-0.5,
                         vmax=att.size + 0.5)
    c0, c1 = (STATE_NAMES.index(v) for v in g.variables)
    points = []
    for i in range(att.size):
        p = att.points[i]
        if att.motion[i] == Motion.PERIODIC:  # one period of the orbit: stars over everything
            style = dict(marker="*", ms=12, mfc=colours[i], mec="black", mew=1.0, zorder=4)
        else:  # a cloud of points: small dots under the stars
            style = dict(marker="o", ms=2.0, mfc=colours[i], mec="black", mew=0.3, zorder=3)
        (line,) = ax.plot(p[:, c0], p[:, c1], ls="none", **style)
        points.append(line)
    handles = [Patch(facecolor=colours[i], edgecolor="0.4", lw=0.5,
                     label=f"{i}: {att.label[i]} ({share_text(att.fraction[i])})")
               for i in range(min(att.size, LEGEND_ENTRIES))]
    if att.size > LEGEND_ENTRIES:
        rest = float(np.sum(att.fraction[LEGEND_ENTRIES:]))
        handles.append(Patch(facecolor="white", edgecolor="0.4", lw=0.5,
                             label=f"{att.size - LEGEND_ENTRIES} others ({100 * rest:.1f} %)"))
    legend = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False,
                       title="attractor (basin fraction)", title_fontsize=8)
    ax.set_xlabel(f"initial {state_label(g.variables[0])}")
    ax.set_ylabel(f"initial {state_label(g.variables[1])}")
    return BasinArtists(mesh, points, legend, colours)


def title(b: BasinsFile) -> str:
    cfg = b.table.config
    head = f"{Path(b.path).name}: basins of attraction"
    if cfg is not None:
        p, m = cfg.parameters, cfg.model
        head += (f" at ω = {p.omega:g}, F = {p.F:g}, ε = {p.epsilon:g}, ζ = {p.zeta:g}\n"
                 f"({m.dofs}, {m.stiffness} stiffness, {m.coupling} coupling)")
    done = b.table.done
    if not done.all():
        head += f"\nincomplete: {int(done.sum())} of {done.size} starts computed"
    return head


def basins_figure(b: BasinsFile, *, style: Style = DEFAULT_STYLE) -> Figure:
    """The basin map with the attractors' Γn points; ``style``: title (or only the incomplete-file caption)."""
    fig = Figure(figsize=(9.0, 6.2), layout="constrained")
    ax = fig.subplots()
    plot_basins(b, ax=ax)
    done = b.table.done
    if style.title:
        fig.suptitle(title(b), fontsize=10, color="tab:red" if not done.all() else "black")
    elif not done.all():
        fig.suptitle(f"incomplete: {int(done.sum())} of {done.size} starts computed", fontsize=10, color="tab:red")
    return fig


def write_basins_plots(b: BasinsFile, out_dir: str | Path, *, fmt: str = "png",
                       style: Style = DEFAULT_STYLE) -> list[Path]:
    """Write ``basins.<fmt>`` into ``out_dir``; returns the paths written."""
    out = output_dir(out_dir, fmt)
    return [save(basins_figure(b, style=style), out / f"basins.{fmt}", style)]


__all__ = ["BasinArtists", "attractor_colours", "plot_basins", "basins_figure", "write_basins_plots"]

"""``bevelsweep plot``: the figures of a sweep, orbit, mesh, plane or basin file.

Example::

    bevelsweep plot omega.h5                      # omega_plots/sweep.png, strip.png, bifurcation.png, ...
    bevelsweep plot omega.h5 -o figs --format pdf --var dx_n
    bevelsweep plot drive.h5                      # an orbit file: orbit.png, phase.png, force.png, ...
    bevelsweep plot plane.h5                      # a plane: plane.png, labels.png, tle.png, back.png
    bevelsweep plot plane.h5 --row 0.14           # the sweep plots of the row F = 0.14
    bevelsweep plot basins.h5                     # a basin map: basins.png
"""

from pathlib import Path

import click

from ..config import STATE_NAMES
from ..plotting import FORMATS
from .options import echo_err


def plot(path, *, out_dir=None, fmt="png", var=None, row=None, echo=print, warn=echo_err):
    """Write the figures of the file ``path`` and print the path of each.

    Parameters
    ----------
    path : path of a sweep, orbit or mesh file
    out_dir : path, optional (default: ``<stem>_plots/`` next to the file)
    fmt : "png", "pdf" or "svg"
    var : str, optional, state variable of a sweep's bifurcation diagram (default x_n)
    row : float, optional, for a plane: the sweep plots of the outer row nearest this value
    echo : callable, receives each ``wrote <path>`` line (stdout)
    warn : callable, receives warnings such as "412 of 1000 points computed" (stderr)

    Returns
    -------
    list of Path
    """
    from ..plotting import plot_file

    paths = plot_file(path, out_dir, fmt=fmt, var=var, row=row, warn=warn)
    for p in paths:
        echo(f"wrote {p}")
    return paths


@click.command("plot")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write the figures into DIR (default: <file stem>_plots/ next to FILE).")
@click.option("--format", "fmt", type=click.Choice(FORMATS), default="png", show_default=True,
              help="File format of the figures (mesh plots are PNG only).")
@click.option("--var", type=click.Choice(STATE_NAMES), metavar="NAME",
              help="State variable of the bifurcation diagram of a sweep or plane row (default x_n; one of "
                   + ", ".join(STATE_NAMES) + ").")
@click.option("--row", type=float, metavar="VALUE",
              help="A plane: draw the sweep plots of the row at this value of the outer parameter (the nearest).")
def command(file, out_dir, fmt, var, row):
    """Figures of a sweep, orbit, mesh, plane or basin file; the kind is read from the file.

    A sweep: the n-p-q strip, the bifurcation diagram in Γn, the impact sections Γp and Γq and the TLE, in one
    figure and each on its own (paper Figs. 13, 16, 18). An orbit: phase portrait with Poincaré points, F_m and
    the pair forces (Figs. 10-12). A mesh file: the mesh plots. A plane: the n-p-q, TLE and back-side-contact
    maps (--row VALUE: the sweep plots of one row). A basin map: the attractor of every start, with the
    attractors' stroboscopic points. A run still going or interrupted is drawn as far as it is complete, with a
    note on stderr and in the figures.

    \b
    Example:
      bevelsweep plot omega.h5
      bevelsweep plot omega.h5 -o figs --format pdf --var dx_n
      bevelsweep plot plane_omega_F.h5 --row 0.14
    """
    plot(file, out_dir=out_dir, fmt=fmt, var=var, row=row, echo=click.echo, warn=echo_err)

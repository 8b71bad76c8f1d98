"""``bevelsweep export``: the tables of a bevelsweep file of any kind, as CSV or Parquet, for pandas and friends.

Example::

    bevelsweep export omega.h5                       # omega_points.csv, omega_outputs.csv, omega_sections.csv
    bevelsweep export omega.h5 --format parquet -o tables/
    bevelsweep export basins.h5 --no-sections        # basins_points.csv (the start grid), ..._attractors.csv
"""

from pathlib import Path

import click


@click.command("export")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write the tables into DIR (default: next to FILE).")
@click.option("--format", "fmt", type=click.Choice(["csv", "parquet"]), default="csv", show_default=True,
              help="Table format (parquet needs pyarrow: pip install bevelsweep[data]).")
@click.option("--sections/--no-sections", default=True, show_default=True,
              help="Also write the table of section points (Γn, Γp, Γq), one row per section point, of a sweep, "
                   "orbit, plane or basin map.")
@click.option("--overwrite", is_flag=True, help="Replace tables that exist (without it nothing is written then).")
def command(file: Path, out_dir: Path | None, fmt: str, sections: bool, overwrite: bool) -> None:
    """The tables of FILE, one row per point, named FILE-STEM_<table>.<format>; the kind is read from the file.

    \b
    sweep:   points (parameter, direction, label, n, p, q, motion, status, TLE, impacts, ...),
             outputs (the engineering outputs; with [physical] inputs also n_p_rpm, dte_rms_um, F_m_max_N, ...),
             sections
    orbit:   points, outputs, sections, trajectory (t, the state, F_m, the pair forces; physical units too)
    plane:   points, outputs, sections, each with both coordinates
    basins:  points (a row per start: its grid coordinates, attractor id and label), outputs, sections,
             attractors
    branch:  points (a row per branch point; [physical] inputs: n_p_rpm, x_n_um, ...), special
    mesh:    mesh (a row per side and phase; stiffness also in N/m), coefficients (Chebyshev)

    \b
    Example:
      bevelsweep export omega.h5
      bevelsweep export omega.h5 --format parquet -o tables/
      bevelsweep export branch.h5 --overwrite
    """
    from ..io.export import export

    for path in export(file, out_dir, fmt=fmt, sections=sections, overwrite=overwrite):
        click.echo(f"wrote {path}")

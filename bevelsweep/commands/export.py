"""``bevelsweep export``: the tables of a sweep or orbit file, as CSV or Parquet, for pandas and friends.

Example::

    bevelsweep export omega.h5                       # omega_points.csv, omega_sections.csv next to the file
    bevelsweep export omega.h5 --format parquet -o tables/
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
              help="Also write the table of section points (Γn, Γp, Γq), one row per point.")
def command(file, out_dir, fmt, sections):
    """The per-point table (parameter, label, n, p, q, motion, status, TLE, impacts, ...) and the sections.

    \b
    Example:
      bevelsweep export omega.h5
      bevelsweep export omega.h5 --format parquet -o tables/
    """
    from ..io.export import export

    for path in export(file, out_dir, fmt=fmt, sections=sections):
        click.echo(f"wrote {path}")

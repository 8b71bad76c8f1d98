"""The ``bevelsweep`` command line.

Commands are thin: load the configuration, call the library, write. numpy, numba, h5py and
matplotlib are imported inside the commands only, so that ``bevelsweep --version`` and ``--help``
answer at once.  Bad input (:class:`~bevelsweep.errors.BevelsweepError`, or a file that cannot be
read or written) becomes one line ``Error: ...`` on stderr and exit status 2; ``--debug`` adds the
traceback.
"""

import traceback
from pathlib import Path

import click

from bevelsweep import __version__
from bevelsweep.config import STATE_NAMES, load_config, parse_override
from bevelsweep.errors import BevelsweepError, ConfigError, WorkerLost

EXIT_BAD_INPUT = 2  # exit status for bad input; click uses the same for usage errors


class BadInput(click.ClickException):
    """Shown as ``Error: <message>`` on stderr, exit status 2."""

    exit_code = EXIT_BAD_INPUT


class KeyValue(click.ParamType):
    """``--set section.key=value``: checks the shape here; the key and value are checked with the config."""

    name = "section.key=value"

    def convert(self, value, param, ctx):
        try:
            parse_override(value)
        except ConfigError as exc:
            self.fail(f"{value!r} {exc.reason}", param, ctx)
        return value


def _one_line(exc):
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return " ".join(str(exc).splitlines())


class _Group(click.Group):
    """A click group that turns bad input raised by any command into a clean :class:`BadInput`."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except (BevelsweepError, OSError) as exc:
            if ctx.params.get("debug"):
                traceback.print_exc()
            if isinstance(exc, WorkerLost):
                raise click.ClickException(_one_line(exc)) from exc  # exit status 1: a failure, not bad input
            raise BadInput(_one_line(exc)) from exc


def config_options(command):
    """The CONFIG argument and the repeatable ``--set`` option that every command takes."""
    command = click.option(
        "--set", "overrides", type=KeyValue(), multiple=True, metavar="SECTION.KEY=VALUE",
        help="Override one key of the config, after the file (repeatable), e.g. --set gear.slices=40.",
    )(command)
    return click.argument("config", required=False, type=click.Path(dir_okay=False, path_type=Path))(command)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "-V", "--version", prog_name="bevelsweep")
@click.option("--debug", is_flag=True, help="Show the full traceback of an error.")
def main(debug):
    """Multi-state meshing dynamics of straight bevel gear drives (Gou, Li & Zhu, MMT 171 (2022) 104779).

    Every command takes an optional CONFIG file (TOML; configs/default.toml documents every key; without one the
    defaults apply) and any number of --set section.key=value overrides.
    """


@main.command()
@config_options
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="Write the mesh tables and the geometry to this HDF5 file.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write PNG figures of k(t) and L(t) into DIR.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of the summary.")
def mesh(config, overrides, output, plot_dir, as_json):
    """Mesh stiffness k(t) and load sharing L(t) of the gear pair (paper §2).

    \b
    Example:
      bevelsweep mesh configs/paper.toml --plot figures/ -o mesh.h5
      bevelsweep mesh --set gear.slices=40 --json
    """
    cfg = load_config(config, overrides)
    from bevelsweep.commands import mesh as mesh_command

    mesh_command.run(
        cfg.gear, mu_d=cfg.parameters.mu_d, mu_k=cfg.parameters.mu_k, friction=cfg.model.friction,
        friction_signs=cfg.model.friction_signs, output=output, plot_dir=plot_dir, as_json=as_json,
        config_toml=cfg.to_toml(), echo=click.echo,
    )


# --- orbit, run, plot, info -------------------------------------------------------------------------------------
# Each further command follows `mesh`: `@main.command()`, `@config_options`, its own options, then
# `cfg = load_config(config, overrides)` and one lazily imported call into the library (`bevelsweep.commands.<name>`).
# Errors need no handling here: _Group converts them.
#   orbit  one parameter point: time history, sections, label, TLE (configs/case_*.toml)
#   run    the sweep of [sweep] into an HDF5 file (configs/omega.toml, load.toml, error.toml)
#   plot   figures from a result file
#   info   what a result file holds, with the count of each status


@main.command()
@config_options
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="Write the orbit file (trajectory, sections, label) to this HDF5 file.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write PNG figures of the orbit into DIR (and the orbit file, as DIR/orbit.h5 without -o).")
def orbit(config, overrides, output, plot_dir):
    """One operating point: trajectory, Poincaré sections, n-p-q label and TLE (paper §4).

    \b
    Example:
      bevelsweep orbit configs/case_drive.toml -o drive.h5 --plot figures/
      bevelsweep orbit --set parameters.omega=1.8 -o orbit.h5
    """
    cfg = load_config(config, overrides)
    from bevelsweep.commands import orbit as orbit_command

    orbit_command.orbit(cfg, output=output, plot_dir=plot_dir, echo=click.echo)


@main.command()
@config_options
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="The result file (default: [output] file, else <config stem>.h5, bevelsweep.h5 without CONFIG).")
@click.option("-j", "--jobs", type=int, default=-1, show_default=True,
              help="Parallel workers (-1: all cores, or all dask workers); the file does not depend on it.")
@click.option("--backend", type=click.Choice(["loky", "dask"]), default="loky", show_default=True,
              help="Run the chunks on local processes (loky) or a dask.distributed cluster (pip install "
                   "bevelsweep[cluster]).")
@click.option("--scheduler", metavar="ADDRESS",
              help="Address of the dask scheduler, e.g. tcp://scheduler-host:8786 (default: a local cluster).")
@click.option("--progress/--no-progress", default=True, help="Show a progress bar on stderr.")
@click.option("--overwrite", is_flag=True, help="Replace an existing result file instead of resuming it.")
def run(config, overrides, output, jobs, backend, scheduler, progress, overwrite):
    """Sweep one parameter (the [sweep] section) into a resumable HDF5 file.

    Without CONFIG the default sweep runs: omega from 0.5 to 3, the paper's Fig. 13. Run the same command again
    after an interruption to resume; the points already finished are kept.

    \b
    Example:
      bevelsweep run configs/omega.toml -j 8
      bevelsweep run --set sweep.points=200 --set sweep.direction=both -o fig13.h5
    """
    cfg = load_config(config, overrides)
    from bevelsweep.commands import run as run_command

    run_command.run(cfg, output=output, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress,
                    overwrite=overwrite, echo=click.echo)


@main.command()
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write the figures into DIR (default: <file stem>_plots/ next to FILE).")
@click.option("--format", "fmt", type=click.Choice(["png", "pdf", "svg"]), default="png", show_default=True,
              help="File format of the figures (mesh plots are PNG only).")
@click.option("--var", type=click.Choice(STATE_NAMES), metavar="NAME",
              help="State variable of the bifurcation diagram of a sweep (default x_n; one of "
                   + ", ".join(STATE_NAMES) + ").")
def plot(file, out_dir, fmt, var):
    """Figures of a sweep, orbit or mesh file; the kind is read from the file.

    A sweep: the n-p-q strip, the bifurcation diagram in Γn, the impact sections Γp and Γq and the TLE, in one
    figure and each on its own (paper Figs. 13, 16, 18). An orbit: phase portrait with Poincaré points, F_m and
    the pair forces (Figs. 10-12). A mesh file: the mesh plots. A sweep still running or interrupted is drawn
    as far as it is complete, with a note on stderr and in the figures.

    \b
    Example:
      bevelsweep plot omega.h5
      bevelsweep plot omega.h5 -o figs --format pdf --var dx_n
    """
    from bevelsweep.commands import plot as plot_command

    plot_command.plot(file, out_dir=out_dir, fmt=fmt, var=var, echo=click.echo,
                      warn=lambda line: click.echo(line, err=True))


@main.command()
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
def info(file):
    """What a sweep or orbit file holds: configuration, points done, motion classes, label intervals.

    \b
    Example:
      bevelsweep info omega.h5
    """
    from bevelsweep.commands import info as info_command

    info_command.info(file, echo=click.echo)

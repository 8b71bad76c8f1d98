"""``bevelsweep run``: the sweep of ``[sweep]`` into a resumable HDF5 file.

Example::

    bevelsweep run configs/omega.toml -j 8          # writes ./omega.h5; the same command resumes a stopped run
    bevelsweep run --set sweep.points=200 -o fig13.h5
    bevelsweep run configs/load.toml --backend dask --scheduler tcp://scheduler-host:8786
"""

from pathlib import Path

import click

from ..config import load_config
from ..errors import WorkerLost
from .options import config_options, echo_err


def run(cfg, *, output=None, jobs=-1, backend="loky", scheduler=None, progress=True, overwrite=False,
        echo=print):
    """Run (or resume) the sweep of ``cfg`` and print the summary line.

    Parameters
    ----------
    cfg : Config
    output : path, optional, the result file (default ``cfg.output_path()``)
    jobs, backend, scheduler, progress, overwrite : as :func:`bevelsweep.sweeps.run.run_sweep`
    echo : callable, receives each printed string

    Returns
    -------
    SweepReport
    """
    from ..sweeps.run import run_sweep
    from ..sweeps.workers import release

    path = Path(output) if output is not None else cfg.output_path()
    try:
        report = run_sweep(cfg, path=path, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress,
                           overwrite=overwrite, note=lambda text: echo_err(f"note: {text}"))
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: the line the command line prints says what is kept
        exc.add_note(f"the points finished so far are in {path}; run the same command again to resume"
                     if path.exists() else "no point was finished, and no file was written")
        raise
    except WorkerLost as exc:
        kept = (f"the points finished so far are in {path}: run the same command again to resume" if path.exists()
                else "no point was finished, and no file was written")
        raise WorkerLost(f"{exc}; {kept}") from exc
    finally:
        release()
    echo(report.summary())
    return report


@click.command("run")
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
def command(config, overrides, output, jobs, backend, scheduler, progress, overwrite):
    """Sweep one parameter (the [sweep] section) into a resumable HDF5 file.

    Without CONFIG the default sweep runs: omega from 0.5 to 3, the paper's Fig. 13. Run the same command again
    after an interruption to resume; the points already finished are kept.

    \b
    Example:
      bevelsweep run configs/omega.toml -j 8
      bevelsweep run --set sweep.points=200 --set sweep.direction=both -o fig13.h5
    """
    run(load_config(config, overrides), output=output, jobs=jobs, backend=backend, scheduler=scheduler,
        progress=progress, overwrite=overwrite, echo=click.echo)

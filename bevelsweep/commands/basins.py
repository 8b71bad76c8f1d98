"""``bevelsweep basins``: the basin map of ``[basins]`` at the point of ``[parameters]`` into a resumable HDF5 file.

Example::

    bevelsweep basins configs/basins_backside.toml -j 2     # writes ./basins_backside.h5
    bevelsweep basins configs/case_backside.toml --set basins.points=[61,61] -o backside_basins.h5
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from .options import config_options, load, progress_default, run_options
from .run import run

if TYPE_CHECKING:
    from pathlib import Path
    from typing import Any
    from ..config import Config
    from ..sweeps.basins import BasinsReport


def basins(cfg: Config, **kw: Any) -> BasinsReport:
    """Run (or resume) the basin map of ``cfg`` with its boundary recheck
    (:func:`bevelsweep.sweeps.basins.run_basins`), and print the summary line (the attractors and their fractions,
    the starts rerun and how many changed).

    The keywords are those of :func:`bevelsweep.commands.run.run` (output, jobs, backend, scheduler, progress,
    overwrite, echo, as_json); returns the :class:`~bevelsweep.sweeps.basins.BasinsReport`.
    """
    from ..sweeps.basins import run_basins

    return run(cfg, runner=run_basins, **kw)


@click.command("basins")
@config_options
@run_options
def command(config: Path | None, overrides: tuple[str, ...], output: Path | None, jobs: int, backend: str,
            scheduler: str | None, progress: bool | None, overwrite: bool, as_json: bool) -> None:
    """Which attractor each initial state reaches: a grid of starts over two state variables ([basins]).

    Every start runs the transient and the record of [integration] at the point of [parameters], the state
    variables other than the two of the grid at [initial]; the attractors are identified when the last start is
    done (docs/model.md §12). bevelsweep plot draws the basin map, bevelsweep info lists the attractors. Run the
    same command again after an interruption to resume.

    \b
    Example:
      bevelsweep basins configs/basins_backside.toml -j 2
      bevelsweep basins configs/case_backside.toml --set basins.points=[61,61] -o backside_basins.h5
    """
    basins(load(config, overrides), output=output, jobs=jobs, backend=backend, scheduler=scheduler,
           progress=progress_default(progress), overwrite=overwrite, echo=click.echo, as_json=as_json)

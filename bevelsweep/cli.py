"""The ``bevelsweep`` command line: the group that assembles the commands of :mod:`bevelsweep.commands`.

Each command lives in its own module (``bevelsweep/commands/<name>.py``): its click options, then one
call into the library, imported inside the command so that ``bevelsweep --version`` and ``--help``
answer at once.  Bad input (:class:`~bevelsweep.errors.BevelsweepError`, or a file that cannot be
read or written) raised by any command becomes one line ``Error: ...`` on stderr and exit status 2
here; ``--debug`` adds the traceback.
"""

import traceback

import click

from bevelsweep import __version__
from bevelsweep.commands import basins, continuation, export, info, mesh, orbit, plot, run
from bevelsweep.commands.options import EXIT_BAD_INPUT, BadInput  # noqa: F401  (EXIT_BAD_INPUT: re-exported)
from bevelsweep.errors import BevelsweepError, WorkerLost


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


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "-V", "--version", prog_name="bevelsweep")
@click.option("--debug", is_flag=True, help="Show the full traceback of an error.")
def main(debug):
    """Multi-state meshing dynamics of straight bevel gear drives (Gou, Li & Zhu, MMT 171 (2022) 104779).

    Every command takes an optional CONFIG file (TOML; configs/default.toml documents every key; without one the
    defaults apply) and any number of --set section.key=value overrides.
    """


for _module in (mesh, orbit, run, basins, continuation, plot, info, export):
    main.add_command(_module.command)

"""What every command shares: the CONFIG argument and ``--set`` overrides, and the error for bad input.

Nothing here imports numpy, numba, h5py or matplotlib: the commands import the library inside their
functions, so that ``bevelsweep --version`` and ``--help`` answer at once.
"""

from pathlib import Path

import click

from ..config import parse_override
from ..errors import ConfigError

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


def config_options(command):
    """The CONFIG argument and the repeatable ``--set`` option that every command on a config takes."""
    command = click.option(
        "--set", "overrides", type=KeyValue(), multiple=True, metavar="SECTION.KEY=VALUE",
        help="Override one key of the config, after the file (repeatable), e.g. --set gear.slices=40.",
    )(command)
    return click.argument("config", required=False, type=click.Path(dir_okay=False, path_type=Path))(command)


def echo_err(line):
    """One line for people, on stderr (stdout is data)."""
    click.echo(line, err=True)

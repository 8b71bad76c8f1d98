"""What every command shares: the CONFIG argument and ``--set`` overrides, and the error for bad input.

Nothing here imports numpy, numba, h5py or matplotlib: the commands import the library inside their
functions, so that ``bevelsweep --version`` and ``--help`` answer at once.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..config import parse_override
from ..errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    from click.shell_completion import CompletionItem
    from ..config import Config
    from typing import Any

EXIT_BAD_INPUT = 2  # exit status for bad input; click uses the same for usage errors


class BadInput(click.ClickException):
    """Shown as ``Error: <message>`` on stderr, exit status 2."""

    exit_code = EXIT_BAD_INPUT


class KeyValue(click.ParamType):
    """``--set section.key=value``: checks the shape here; the key and value are checked with the config."""

    name = "section.key=value"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> str:
        try:
            parse_override(value)
        except ConfigError as exc:
            self.fail(f"{value!r} {exc.reason}", param, ctx)
        return value

    def shell_complete(self, ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
        """Complete ``section.key=`` from the keys of the configuration (click's shell completion)."""
        from dataclasses import fields

        from click.shell_completion import CompletionItem

        from ..config import SECTIONS

        keys = [f"{name}.{f.name}=" for name, cls in SECTIONS.items() for f in fields(cls)
                if not f.name.startswith("_") and f.name != "SECTION"]
        return [CompletionItem(k, type="plain") for k in keys if k.startswith(incomplete)]


def config_options(command: Callable) -> Callable:
    """The CONFIG argument and the repeatable ``--set`` option that every command on a config takes."""
    command = click.option(
        "--set", "overrides", type=KeyValue(), multiple=True, metavar="SECTION.KEY=VALUE",
        help="Override one key of the config, after the file (repeatable), e.g. --set gear.slices=40.",
    )(command)
    return click.argument("config", required=False, type=click.Path(dir_okay=False, path_type=Path))(command)


def load(config: Path | None, overrides: Sequence[str]) -> Config:
    """The checked config of a command (file, then ``--set``), with a note on stderr for each bearing triple
    given as one number (it sets all three directions) and for each key set that its modes leave unused."""
    from ..config import broadcast_keys, ignored_notes, load_config

    cfg = load_config(config, overrides)
    for key, value in broadcast_keys(config, overrides):
        echo_err(f"note: {key} = {value} sets all three directions (x, y, z)")
    for line in ignored_notes(cfg, config, overrides):
        echo_err(f"note: {line}")
    return cfg


def echo_err(line: str) -> None:
    """One line for people, on stderr (stdout is data)."""
    click.echo(line, err=True)


def run_options(command: Callable) -> Callable:
    """The options of a command that runs points into a resumable file: output, jobs, backend, progress, overwrite."""
    for option in reversed([
        click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
                     help="The result file (default: [output] file, else <config stem>.h5, bevelsweep.h5 without "
                          "CONFIG)."),
        click.option("-j", "--jobs", type=int, default=-1, show_default=True,
                     help="Parallel workers (-1: all cores, or all dask workers); the file does not depend on it."),
        click.option("--backend", type=click.Choice(["loky", "dask"]), default="loky", show_default=True,
                     help="Run the chunks on local processes (loky) or a dask.distributed cluster (pip install "
                          "bevelsweep[cluster])."),
        click.option("--scheduler", metavar="ADDRESS",
                     help="Address of the dask scheduler, e.g. tcp://scheduler-host:8786 (default: a local "
                          "cluster)."),
        click.option("--progress/--no-progress", default=None,
                     help="Show a progress bar on stderr (default: only when stderr is a terminal, so that logs "
                          "stay free of it)."),
        click.option("--overwrite", is_flag=True, help="Replace an existing result file instead of resuming it."),
        json_option("the summary of the run"),
    ]):
        command = option(command)
    return command


def json_option(what: str) -> Callable[[Callable], Callable]:
    """``--json``: ``what`` as one JSON object on stdout instead of the lines for people."""
    return click.option("--json", "as_json", is_flag=True,
                        help=f"Print {what} as one JSON object on stdout (for scripts and pipes).")


def progress_default(progress: bool | None) -> bool:
    """``--progress/--no-progress`` as given, else whether stderr is a terminal."""
    import sys

    return sys.stderr.isatty() if progress is None else bool(progress)


def echo_json(data: Any) -> None:
    """``data`` as one line of JSON on stdout (NaN and infinities as null, paths as text)."""
    import json
    import math

    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {str(k): clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        if isinstance(x, Path):
            return str(x)
        if hasattr(x, "item") and not isinstance(x, (str, bytes)):  # a numpy scalar
            return clean(x.item())
        return x

    click.echo(json.dumps(clean(data), ensure_ascii=False, allow_nan=False))


def tle_text(tle: float, error: float = float("nan")) -> str:
    """The exponent with its uncertainty, "0.00313 ± 0.0012" ("not computed" for NaN): a value below the chaos
    threshold next to a chaotic label is then read for what it is, an estimate."""
    import math

    if math.isnan(tle):
        return "not computed"
    if math.isfinite(error) and error > 0:
        return f"{tle:.4g} ± {error:.2g}"
    return f"{tle:.6g}"

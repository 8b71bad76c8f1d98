"""``bevelsweep continue``: a branch of periodic orbits in one parameter, with its bifurcations and grazings.

Example::

    bevelsweep continue configs/continue_omega.toml -o branch.h5
    bevelsweep continue configs/continue_omega.toml --from omega.h5 --at 2.1 -o branch.h5 --overwrite
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..errors import BevelsweepError
from .options import config_options, echo_err, echo_json, json_option, load

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    import numpy as np
    from ..analysis.branch import Branch, SpecialPoint
    from ..config import Config

SAME_MODEL = ("gear", "model")  # sections a sweep file must share with the config (and [parameters] but the
                                # continued one) to give it a start


def sweep_start(cfg: Config, path: Path, *, at: float | None = None,
                row: int | None = None) -> tuple[Config, np.ndarray, int, str]:
    """(config at the row's value, state, period, description) of a row of the sweep file ``path``.

    The row is ``row``, or the computed row nearest to ``at`` with a period (n > 0).
    """
    import numpy as np

    from ..io.read import read_sweep

    f = read_sweep(path, what="sweep")
    param = cfg.continuation.parameter
    if f.parameter != param:
        raise BevelsweepError(f"{path} sweeps {f.parameter}, not the continued parameter {param}")
    if f.config is not None:
        for name in SAME_MODEL:
            if getattr(f.config, name) != getattr(cfg, name):
                raise BevelsweepError(f"{path} was computed with another [{name}] section than the config; "
                                      "continue with the config of the sweep")
        mine = cfg.replace_parameter(param, float(f.value[0])).parameters
        theirs = f.config.replace_parameter(param, float(f.value[0])).parameters
        differ = [k for k in mine.__slots__ if getattr(mine, k) != getattr(theirs, k)]
        if differ:
            raise BevelsweepError(f"{path} was computed with other [parameters] ({', '.join(differ)}) than the "
                                  "config; continue with the config of the sweep")
    done = f.done & (f.n > 0)
    if row is None:
        if at is None:
            raise BevelsweepError("--from needs --at VALUE or --row INDEX")
        lo, hi = float(np.min(f.value)), float(np.max(f.value))
        step = (hi - lo) / max(f.points - 1, 1)
        if not math.isfinite(at) or not lo - step / 2 <= at <= hi + step / 2:
            raise BevelsweepError(f"--at {at:g}: must be a value of {param} inside the sweep of {path}, "
                                  f"{lo:.6g} .. {hi:.6g}")
        rows = np.flatnonzero(done)
        if rows.size == 0:
            raise BevelsweepError(f"{path} has no periodic point to start from")
        row = int(rows[np.argmin(np.abs(f.value[rows] - at))])
    if not 0 <= row < f.points or not f.done[row]:
        raise BevelsweepError(f"{path}: row {row} is not a computed point (0 .. {f.points - 1})")
    if f.n[row] <= 0 and cfg.continuation.period == 0:
        raise BevelsweepError(f"{path}: row {row} ({param} = {f.value[row]:g}) is {f.label[row]}, not periodic; "
                              "choose another row or set [continuation] period")
    strobe, _ = f.sections["time"].of(row)
    if strobe.shape[0] == 0:
        raise BevelsweepError(f"{path}: row {row} stores no stroboscopic state")
    point = cfg.replace_parameter(param, float(f.value[row]))
    text = f"row {row} of {path} ({param} = {f.value[row]:g}, {f.label[row]})"
    return point, strobe[-1], int(f.n[row]), text


def continue_(cfg: Config, *, output: Path | None = None, source: Path | None = None, at: float | None = None,
              row: int | None = None, overwrite: bool = False, echo: Callable[[str], None] = print,
              note: Callable[[str], None] = echo_err, as_json: bool = False) -> list[Branch]:
    """Follow the branch of ``cfg``'s ``[continuation]``, write the branch file, print its special points.

    Parameters
    ----------
    cfg : Config
    output : path, optional (default ``cfg.output_path()``)
    source : path, optional, a sweep file to start from (its row ``row``, or the one nearest ``at``)
    overwrite : bool, replace an existing output file
    echo : callable, receives the summary lines (stdout); note : progress lines (stderr)
    as_json : bool, print the summary as one JSON object (:func:`summary`) instead of lines

    Returns
    -------
    list of Branch
    """
    from ..analysis.branch import continue_from, start_value
    from ..io.branch import write_branch

    from ..io.output import claim, config_file

    path = Path(output) if output is not None else cfg.output_path()
    protect = (config_file(cfg),) + ((Path(source),) if source is not None else ())
    with claim(path, overwrite=overwrite, protect=protect, note=note):  # checked and locked before computing
        state, period = None, 0
        if source is not None:
            cfg, state, period, text = sweep_start(cfg, source, at=at, row=row)
        else:
            text = f"{cfg.continuation.parameter} = {start_value(cfg):g} from [initial] after the transient"
        branches = continue_from(cfg, state, period=period, note=note)
        write_branch(path, cfg, branches, start=text, sweep_file=str(source or ""), overwrite=overwrite)
    if as_json:
        echo_json(summary(branches, cfg.continuation.parameter, path))
        return branches
    for line in summary_lines(branches, cfg.continuation.parameter):
        echo(line)
    echo(f"  wrote {path}")
    return branches


def in_order(branch: Branch) -> list[SpecialPoint]:
    """The special points of a branch in increasing parameter (ties in branch order)."""
    return sorted(branch.special, key=lambda sp: sp.parameter)


def summary_lines(branches: Sequence[Branch], parameter: str) -> list[str]:
    """The branches and their special points in parameter order, as lines of text."""
    lines = []
    for i, br in enumerate(branches):
        lam = br.values()
        lines.append(f"branch {i}: period {br.period}, {len(br.points)} points, {parameter} {lam.min():.6g} .. "
                     f"{lam.max():.6g} ({br.origin})")
        for sp in in_order(br):
            lines.append("  " + special_line(sp.kind, sp.parameter, parameter, sp.multiplier, sp.bracket, sp.note,
                                             sp.located))
    return lines


def summary(branches: Sequence[Branch], parameter: str, path: Path) -> dict:
    """The branches, their ends and their special points in parameter order, as a JSON-ready dict."""
    out = []
    for br in branches:
        lam = br.values()
        out.append({"period": br.period, "points": len(br.points), "origin": br.origin, "stops": dict(br.stops),
                    "range": [float(lam.min()), float(lam.max())],
                    "special": [{"kind": sp.kind, parameter: sp.parameter, "point": sp.index, "located": sp.located,
                                 "bracket": sp.bracket, "multiplier": [sp.multiplier.real, sp.multiplier.imag],
                                 "note": sp.note} for sp in in_order(br)]})
    return {"file": str(path), "parameter": parameter, "branches": out}


def special_line(kind: str, value: float, parameter: str, multiplier: complex, bracket: float, note: str,
                 located: bool | None = None) -> str:
    """One special point for people: kind, value, critical multiplier, location bracket, note.

    A point not located to the tolerance shows its bracket as "detected within", never "located to";
    ``located`` None reads that from the note (a branch file keeps it there: "not located to ...").
    """
    import math

    if located is None:
        located = "not located to " not in (note or "")

    text = f"{kind:<17} {parameter} = {value:.10g}"
    if not (math.isnan(multiplier.real) or math.isnan(multiplier.imag)):
        text += f"  mu = {multiplier.real:.6g}{multiplier.imag:+.6g}i (|mu| = {abs(multiplier):.8g})"
    if not math.isnan(bracket):
        text += f"  (located to {bracket:.1e})" if located else f"  (detected within {bracket:.1e})"
    if note:
        text += f"  {note}"
    return text


@click.command("continue")
@config_options
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="The branch file (default: [output] file, else <config stem>.h5, bevelsweep.h5 without CONFIG).")
@click.option("--from", "source", type=click.Path(dir_okay=False, path_type=Path), metavar="SWEEP",
              help="Start from a row of this sweep file (its last stroboscopic state) instead of [initial].")
@click.option("--at", type=float, metavar="VALUE", help="With --from: the periodic row nearest to this value.")
@click.option("--row", type=int, metavar="INDEX", help="With --from: this row of the sweep file.")
@click.option("--overwrite", is_flag=True, help="Replace an existing output file.")
@json_option("the branches and their special points")
def command(config: Path | None, overrides: tuple[str, ...], output: Path | None, source: Path | None, at: float | None,
            row: int | None, overwrite: bool, as_json: bool) -> None:
    """Follow a branch of periodic orbits in one parameter (the [continuation] section).

    The orbit is found by Newton on the n-period stroboscopic map (multiple shooting) and followed by
    pseudo-arclength continuation in both directions; folds, period doublings, Neimark-Sacker points and
    grazings are located on it. The branch and its special points go into an HDF5 file that `info` lists
    and `plot` draws (over a sweep with --sweep).

    \b
    Example:
      bevelsweep continue configs/continue_omega.toml -o branch.h5
      bevelsweep continue configs/continue_omega.toml --from omega.h5 --at 2.1 -o branch.h5
    """
    if (at is not None or row is not None) and source is None:
        raise BevelsweepError("--at and --row need --from SWEEP")
    continue_(load(config, overrides), output=output, source=source, at=at, row=row, overwrite=overwrite,
              echo=click.echo, note=echo_err, as_json=as_json)

"""``bevelsweep attractors``: which attractors exist at each value of a parameter, and the basin share of each.

Example::

    bevelsweep attractors configs/attractors_oscillator.toml -j 2     # writes ./attractors_oscillator.h5
    bevelsweep info attractors_oscillator.h5                          # identities, coexistence intervals
    bevelsweep plot attractors_oscillator.h5                          # stacked basin fractions, Γn above
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from .options import config_options, load, progress_default, run_options
from .run import run

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path
    from typing import Any
    from ..config import Config
    from ..sweeps.along import AlongReport

SHOWN_ROWS = 40  # per-value lines ``info`` prints (``--json`` has them all)


def attractors(cfg: Config, **kw: Any) -> AlongReport:
    """Run (or resume) the attractors of ``cfg`` along ``[attractors] parameter`` and print the summary line.

    The keywords are those of :func:`bevelsweep.commands.run.run` (output, jobs, backend, scheduler, progress,
    overwrite, echo, as_json); returns the :class:`~bevelsweep.sweeps.along.AlongReport`.
    """
    from ..sweeps.along import run_along

    return run(cfg, runner=run_along, **kw)


@click.command("attractors")
@config_options
@run_options
def command(config: Path | None, overrides: tuple[str, ...], output: Path | None, jobs: int, backend: str,
            scheduler: str | None, progress: bool | None, overwrite: bool, as_json: bool) -> None:
    """Attractors and basin fractions along a parameter ([attractors]): which motions coexist at each value.

    At every value of [attractors] parameter the same starts run (a Halton sample or a grid over a box of state
    variables), their attractors are identified as by bevelsweep basins, seeds on the neighbouring values'
    attractors find motions no start reached, and each attractor keeps one identity along the range (matched by
    the distance of its stroboscopic points, not its label). bevelsweep info lists where attractors coexist,
    bevelsweep plot draws the basin fractions as stacked bands. Run the same command again to resume.

    \b
    Example:
      bevelsweep attractors configs/attractors_oscillator.toml -j 2
      bevelsweep attractors configs/paper.toml --set attractors.parameter=F -o along_F.h5
    """
    attractors(load(config, overrides), output=output, jobs=jobs, backend=backend, scheduler=scheduler,
               progress=progress_default(progress), overwrite=overwrite, echo=click.echo, as_json=as_json)


# --- info ------------------------------------------------------------------------------------------------------

def summary(path: str | Path, warn: Callable[[str], Any] = print) -> dict:
    """An attractors file: its state, the identities with where each exists, the coexistence intervals, and per
    value the attractors with their basin fractions (with physical inputs also their outputs in µm and N) and the
    shares of impacting starts."""
    from ..io.along import read_along
    from ..io.layout import PHYSICAL_FIELDS
    from ..io.output import writer

    af = read_along(path)
    running = None if af.complete else writer(path)
    fd, al = af.found, af.along
    values = []
    for k in range(af.values.size):
        rows = [r for r in range(fd["row"].size) if fd["value_index"][r] == k]
        values.append({"value": float(af.values[k]), "done": bool(af.done[k]),
                       "drive_share": float(al["drive_share"][k]), "back_share": float(al["back_share"][k]),
                       "attractors": [{"identity": int(fd["identity"][r]), "label": str(fd["label"][r]),
                                       "fraction": float(fd["fraction"][r]), "fraction_se": float(fd["fraction_se"][r]),
                                       "seeded": bool(fd["round"][r] > 0), "tle": float(fd["tle"][r]),
                                       **({name: float(fd[name][r]) for name in PHYSICAL_FIELDS} if af.physical
                                          else {})}
                                      for r in rows]})
    d = {"file": str(af.path), "kind": "attractors", "version": af.version, "complete": af.complete,
         "state": ("complete" if af.complete else f"incomplete (being computed by {running})" if running
                   else "incomplete (run the same command again to resume)"),
         "parameter": af.parameter, "values": int(af.values.size), "done": int(af.done.sum()),
         "starts": int(al["box"].shape[0]), "variables": [str(v) for v in al["variable"]],
         "seed_rounds": af.seed_rounds, "identities": af.intervals(), "coexistence": af.coexistence(),
         "physical": af.physical, "per_value": values}
    for i in d["identities"]:
        i["runs"] = [[float(af.values[a]), float(af.values[b])] for a, b in i["runs"]]
    return d


def summary_lines(d: dict) -> list[str]:
    """The lines of :func:`summary`."""
    p = d["parameter"]
    lines = [f"{d['file']}: bevelsweep attractors file (bevelsweep {d['version']}), {d['state']}",
             f"  {d['done']} / {d['values']} values of {p}, {d['starts']} starts each over "
             f"{', '.join(d['variables'])}, {d['seed_rounds']} seed round{'s' * (d['seed_rounds'] != 1)}"]
    lines.append(f"  attractors ({len([i for i in d['identities'] if not i['outcome']])}):")
    for i in d["identities"]:
        span = f"{i['first']:g}" if i["values"] == 1 else f"{i['first']:g} – {i['last']:g}"
        lines.append(f"    {i['identity']}: {i['labels']}, at {p} = {span} ({i['values']} value"
                     f"{'s' * (i['values'] != 1)}), basin up to {100 * i['largest_fraction']:.1f} %")
    if d["coexistence"]:
        lines.append("  coexistence (two or more attractors):")
        for c in d["coexistence"]:
            span = f"{c['from']:g}" if c["values"] == 1 else f"{c['from']:g} – {c['to']:g}"
            lines.append(f"    {p} = {span} ({c['values']} value{'s' * (c['values'] != 1)}): "
                         + " + ".join(str(i) for i in c["identities"]))
    else:
        lines.append("  coexistence: nowhere (one attractor at every value done)")
    physical = d.get("physical", False)
    lines.append("  per value: attractor label fraction (± standard error; * found by a seed"
                 + ("; RMS dynamic transmission error and mesh force" if physical else "") + "), impacting starts")
    shown = [v for v in d["per_value"] if v["done"]]
    for v in shown[:SHOWN_ROWS]:
        parts = ", ".join(f"{a['identity']} {a['label']} {100 * a['fraction']:.1f} ± {100 * a['fraction_se']:.1f} %"
                          + ("*" if a["seeded"] else "")
                          + (f" ({a['dte_rms_um']:.3g} µm, {a['force_rms_N']:.4g} N)" if physical else "")
                          for a in v["attractors"])
        lines.append(f"    {v['value']:<10.6g} {parts}; drive-side {100 * v['drive_share']:.0f} %, back-side "
                     f"{100 * v['back_share']:.0f} %")
    if len(shown) > SHOWN_ROWS:
        lines.append(f"    ... {len(shown) - SHOWN_ROWS} more values (info --json lists them all)")
    return lines


__all__ = ["attractors", "command", "summary", "summary_lines"]

"""``bevelsweep modes``: natural frequencies, damping ratios and mode shapes of the linearised model.

Example::

    bevelsweep modes configs/paper.toml
    bevelsweep modes configs/physical.toml --json
    bevelsweep modes --set model.dofs=torsional
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import click

from .options import config_options, echo_json, json_option, load

if TYPE_CHECKING:
    from pathlib import Path


def _shape_text(mode):
    """The dominant coordinates with their amplitude, signed when in or out of phase, else with the phase."""
    parts = []
    for name in mode["dominant"]:
        re, im = mode["shape"][name]
        amp, phase = math.hypot(re, im), math.degrees(math.atan2(im, re))
        if abs(phase) < 2.0 or abs(phase) > 178.0:
            parts.append(f"{name} {math.copysign(amp, re):+.2f}")
        else:
            parts.append(f"{name} {amp:.2f} at {phase:.0f} deg")
    return ", ".join(parts)


def text_lines(report: dict, source: str) -> list[str]:
    """The readable table of :func:`bevelsweep.analysis.modes.modes_report`."""
    lin = report["linearisation"]
    mm = report["model"]
    means = lin["means"]
    physical = "scales" in report
    lines = [f"linear modes of {source} ({mm['dofs']} model, {mm['stiffness']} stiffness, {mm['coupling']} coupling)",
             "  about the static equilibrium in drive-side contact, at the mean mesh: "
             + ", ".join(f"{k} = {v:.5g}" for k, v in means.items())]
    if lin["note"]:
        lines.append(f"  note: {lin['note']}")
    free = [k for k, v in lin["bearing_slopes"].items() if v == 0.0]
    if free:
        lines.append(f"  unloaded inside the clearance (no stiffness): {', '.join(free)}")
    if physical:
        s = report["scales"]
        lines.append(f"  omega_n = {s['natural_frequency_Hz']:.6g} Hz; speed = the pinion rpm whose mesh frequency "
                     f"is the natural frequency (n_p = 60 f / z_p, z_p = {s['pinion_teeth']})")
    head = f"  {'mode':>4} {'omega':>10} {'zeta':>8}"
    if physical:
        head += f" {'f [Hz]':>11} {'n_p [rpm]':>11}"
    lines.append(head + "  dominant coordinates (|shape| >= 0.5 of the largest)")
    for i, m in enumerate(report["modes"], 1):
        row = f"  {i:>4} {m['omega']:>10.6f} {m['zeta']:>8.5f}"
        if physical:
            row += f" {m['frequency_Hz']:>11.6g} {m['speed_rpm']:>11.6g}"
        lines.append(row + "  " + _shape_text(m))
    if report["real_eigenvalues"]:
        lines.append("  real eigenvalues (overdamped or rigid motions): "
                     + ", ".join(f"{v:.6g}" for v in report["real_eigenvalues"]))
    return lines


@click.command("modes")
@config_options
@json_option("the modes")
def command(config: Path | None, overrides: tuple[str, ...], as_json: bool) -> None:
    """Natural frequencies, damping ratios and mode shapes of the model linearised at the mean mesh.

    The linearisation is taken about the static equilibrium in drive-side contact, with the mesh tables
    replaced by their means over one cycle (docs/model.md, "Linear modes").  omega is per omega_n (the
    dimensionless mesh frequency at which the mesh excites the mode); with [physical] inputs also in Hz and
    as the pinion speed whose mesh frequency it is.

    \b
    Example:
      bevelsweep modes configs/paper.toml
      bevelsweep modes configs/physical.toml --json
    """
    from ..analysis.modes import modes_report

    cfg = load(config, overrides)
    report = modes_report(cfg)
    if as_json:
        echo_json(report)
    else:
        for line in text_lines(report, cfg.source):
            click.echo(line)


__all__ = ["command", "text_lines"]

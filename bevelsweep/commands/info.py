"""``bevelsweep info``: what a sweep or orbit file holds.

Example::

    bevelsweep info omega.h5
"""

import math
from collections import Counter
from pathlib import Path

import click


def label_intervals(value, label, done):
    """Runs of consecutive rows with the same label: list of (label, first value, last value, count).

    Rows not on disk end a run and belong to none.
    """
    from ..analysis.classify import label_runs

    return [(label[a], value[a], value[b - 1], b - a) for a, b in label_runs(label, done) if done[a]]


def _config_lines(f):
    cfg = f.config
    if cfg is None:
        return [f"  configuration: does not load with this version ({f.config_error})"]
    sw, m, it, par = cfg.sweep, cfg.model, cfg.integration, cfg.parameters
    fixed = ", ".join(f"{name} = {_value(getattr(par, name))}" for name in par.__slots__
                      if not (f.kind == "sweep" and name == sw.parameter))
    lines = []
    if f.kind == "sweep":
        grid = (f"values {_value(sw.values)}" if sw.values
                else f"from {sw.start:g} to {sw.stop:g} ({sw.points} points)")
        lines.append(f"  swept: {sw.parameter} {grid}, direction {sw.direction}, "
                     f"continuation {'on' if sw.continuation else 'off'}, {f.chunk_start.size} chunks")
    friction = f"on ({m.friction_signs} signs)" if m.friction else "off"
    lines += [
        f"  model: {m.dofs}, {m.stiffness} stiffness, {m.coupling} coupling, friction {friction}",
        f"  parameters: {fixed}",
        f"  integration: {it.transient_periods} transient + {it.record_periods} recorded periods, "
        f"rtol {it.rtol:g}, atol {it.atol:g}; TLE {cfg.lyapunov.method if cfg.lyapunov.enabled else 'off'}",
    ]
    return lines


def _value(v):
    if isinstance(v, tuple):
        return "[" + ", ".join(f"{x:g}" for x in v) + "]"
    return f"{v:g}"


def _counts(names, codes):
    """``"412 ok, 3 diverged, 1 invalid"`` and the codes that are none of ``names`` ({code: count})."""
    c = Counter(int(x) for x in codes)
    unknown = {k: n for k, n in sorted(c.items()) if k not in names}
    counted = [f"{c[k]} {name}" for k, name in names.items() if c.get(k)]
    if unknown:
        counted.append(f"{sum(unknown.values())} invalid")
    return ", ".join(counted), unknown


def _invalid(path, what, unknown, warn):
    n = sum(unknown.values())
    codes = ", ".join(str(k) for k in unknown)
    warn(f"warning: {path}: {n} point{'s' * (n != 1)} with a {what} code this bevelsweep does not know ({codes}), "
         "counted as invalid: the file is damaged, or written by a newer bevelsweep")


def info(path, echo=print, warn=print):
    """Print the summary of the sweep or orbit file ``path``.

    Config summary, points done, counts per motion class and status, and the intervals of each
    n-p-q label along the swept parameter (one list per direction).  Status and motion codes this
    version does not know are counted as "invalid", with a line to ``warn``.
    """
    from ..analysis.classify import MOTION_NAMES, Motion
    from ..errors import Status
    from ..io.read import read_sweep
    from ..sweeps.plan import DIRECTION_NAMES

    from ..io.output import writer

    f = read_sweep(path, sections=False)
    running = None if f.complete else writer(path)
    state = ("complete" if f.complete else f"incomplete (being computed by {running})" if running
             else "incomplete (run the same command again to resume)")
    echo(f"{f.path}: bevelsweep {f.kind} file (bevelsweep {f.version}), {state}")
    for line in _config_lines(f):
        echo(line)
    done = f.done
    echo(f"  points done: {int(done.sum())} / {f.points} ({int(f.chunk_done.sum())} / {f.chunk_done.size} chunks)")
    if not done.any():
        return
    for what, names, codes in (("motion", {int(m): MOTION_NAMES[m] for m in Motion}, f.motion[done]),
                               ("status", {int(s): s.name.lower() for s in Status}, f.status[done])):
        text, unknown = _counts(names, codes)
        echo(f"  {what}: {text}")
        if unknown:
            _invalid(f.path, what, unknown, warn)
    if f.kind == "orbit":
        _orbit_lines(f, echo)
        return
    directions = [None] if f.direction is None else list(DIRECTION_NAMES)
    for sign in directions:
        rows = slice(None) if sign is None else f.direction == sign
        title = "labels" if sign is None else f"labels ({DIRECTION_NAMES[sign]})"
        echo(f"  {title}:")
        for lab, lo, hi, count in label_intervals(f.value[rows], f.label[rows], done[rows]):
            span = f"{lo:g}" if count == 1 else f"{lo:g} – {hi:g}"
            echo(f"    {lab}: {span} ({count} point{'s' if count != 1 else ''})")


def _orbit_lines(f, echo):
    from ..io.read import read_sweep

    full = read_sweep(f.path)
    tle = "not computed" if math.isnan(f.tle[0]) else f"{f.tle[0]:.6g}"
    echo(f"  point: {f.parameter} = {f.value[0]:g}: {f.label[0]}, TLE {tle}")
    sizes = {name: s.point.size for name, s in full.sections.items()}
    echo(f"  sections: {sizes['time']} stroboscopic, {sizes['drive']} drive-side and {sizes['back']} back-side "
         "impact points")
    if full.trajectory is not None:
        t = full.trajectory["t"]
        span = f" over t = {t[0]:.6g} .. {t[-1]:.6g}" if t.size else ""
        echo(f"  trajectory: {t.size} samples{span}")


@click.command("info")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
def command(file):
    """What a sweep or orbit file holds: configuration, points done, motion classes, label intervals.

    \b
    Example:
      bevelsweep info omega.h5
    """
    from .options import echo_err

    info(file, echo=click.echo, warn=echo_err)

"""``bevelsweep info``: what a sweep, orbit, branch, plane or basin file holds.

Example::

    bevelsweep info omega.h5
    bevelsweep info plane_omega_F.h5
    bevelsweep info basins_backside.h5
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


def _grid_text(grid, unit="points"):
    """"from 0.5 to 3 (100 points)" or "values [...]" for a [sweep] or [plane] grid."""
    if grid.values:
        return f"values {_value(grid.values)}"
    return f"from {grid.start:g} to {grid.stop:g} ({grid.points} {unit})"


def _config_lines(f):
    cfg = f.config
    if cfg is None:
        return [f"  configuration: does not load with this version ({f.config_error})"]
    sw, m, it, par, pl, b = cfg.sweep, cfg.model, cfg.integration, cfg.parameters, cfg.plane, cfg.basins
    swept = {"sweep": (sw.parameter,), "plane": (sw.parameter, pl.parameter)}.get(f.kind, ())
    fixed = ", ".join(f"{name} = {_value(getattr(par, name))}" for name in par.__slots__ if name not in swept)
    lines = []
    if f.kind in ("sweep", "plane"):
        chunks = (f"{f.chunk_start.size} chunks" if f.kind == "sweep" else
                  f"{f.chunk_start.size // max(pl.size, 1)} chunk{'s' * (f.chunk_start.size != pl.size)} per row")
        lines.append(f"  swept: {sw.parameter} {_grid_text(sw)}, direction {sw.direction}, "
                     f"continuation {'on' if sw.continuation else 'off'}, {chunks}")
    if f.kind == "plane":
        lines.append(f"  rows: {pl.parameter} {_grid_text(pl, 'rows')}, a chain of continuation each")
    if f.kind == "basins":
        axes = " x ".join(f"{v} from {a:g} to {z:g} ({n})"
                          for v, a, z, n in zip(b.variables, b.start, b.stop, b.points))
        lines.append(f"  starts: {axes}, the other state variables at [initial]; same orbit to {b.tolerance:g}, "
                     f"boxes overlapping by {b.box_overlap:g}")
    friction = f"on ({m.friction_signs} signs)" if m.friction else "off"
    transient = (f"{it.transient_periods} transient" if it.transient_mode == "fixed" else
                 f"converged transient (at most {it.max_transient_periods}; {it.settled_record_periods} recorded "
                 "when settled)")
    lines += [
        f"  model: {m.dofs}, {m.stiffness} stiffness, {m.coupling} coupling, friction {friction}",
        f"  parameters: {fixed}",
        f"  integration: {transient} + {it.record_periods} recorded periods, "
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
    """Print the summary of the sweep, orbit, branch, plane or basin file ``path``.

    Config summary, points done, counts per motion class and status; for a sweep the intervals of each
    n-p-q label along the swept parameter (one list per direction), for a plane the share of the grid
    of each label, for a basin map the attractors with their basin fractions.  Status and motion codes
    this version does not know are counted as "invalid", with a line to ``warn``.
    """
    from ..analysis.classify import MOTION_NAMES, Motion
    from ..errors import BevelsweepError, Status
    from ..io.files import file_kind
    from ..io.read import read_sweep
    from ..sweeps.plan import DIRECTION_NAMES

    from ..io.output import writer

    kind = file_kind(path) if Path(path).is_file() else None
    if kind == "branch":
        _branch_info(path, echo)
        return
    if kind == "mesh":
        raise BevelsweepError(f"{path} is a bevelsweep mesh file; bevelsweep info reads sweep, orbit, branch, plane "
                              "and basins files (bevelsweep plot draws a mesh file)")
    f = read_sweep(path, sections=False, what=kind if kind in ("plane", "basins") else None)
    running = None if f.complete else writer(path)
    state = ("complete" if f.complete else f"incomplete (being computed by {running})" if running
             else "incomplete (run the same command again to resume)")
    echo(f"{f.path}: bevelsweep {f.kind} file (bevelsweep {f.version}), {state}")
    for line in _config_lines(f):
        echo(line)
    done = f.done
    what = "starts" if f.kind == "basins" else "points"
    echo(f"  {what} done: {int(done.sum())} / {f.points} ({int(f.chunk_done.sum())} / {f.chunk_done.size} chunks)")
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
    if f.kind == "plane":
        _plane_lines(path, echo)
        return
    if f.kind == "basins":
        _basins_lines(path, echo)
        return
    directions = [None] if f.direction is None else list(DIRECTION_NAMES)
    for sign in directions:
        rows = slice(None) if sign is None else f.direction == sign
        title = "labels" if sign is None else f"labels ({DIRECTION_NAMES[sign]})"
        echo(f"  {title}:")
        for lab, lo, hi, count in label_intervals(f.value[rows], f.label[rows], done[rows]):
            span = f"{lo:g}" if count == 1 else f"{lo:g} – {hi:g}"
            echo(f"    {lab}: {span} ({count} point{'s' if count != 1 else ''})")


PLANE_LABELS = 10  # labels listed with their share of a plane


def _plane_lines(path, echo):
    import numpy as np

    from ..io.plane import read_plane
    from ..sweeps.plan import DIRECTION_NAMES

    pf = read_plane(path)
    g = pf.grid
    label, done, back = pf.on_grid("label"), pf.on_grid("done"), pf.on_grid("back_impacts")
    for d, sign in enumerate(g.directions):
        title = "label areas" if g.directions.size == 1 else f"label areas ({DIRECTION_NAMES[int(sign)]})"
        computed = done[d]
        if not computed.any():
            continue
        names, counts = np.unique(label[d][computed], return_counts=True)
        order = np.argsort(-counts, kind="stable")
        total = int(computed.sum())
        shown = ", ".join(f"{names[i]} {100 * counts[i] / total:.1f} %" for i in order[:PLANE_LABELS])
        rest = int(counts[order[PLANE_LABELS:]].sum())
        more = f", {len(order) - PLANE_LABELS} others {100 * rest / total:.1f} %" if rest else ""
        echo(f"  {title}, share of the {total} grid points: {shown}{more}")
        echo(f"  back-side contact at {100 * np.count_nonzero(back[d][computed] > 0) / total:.1f} % of the grid points")
    if g.directions.size == 2 and done.all():
        echo(f"  up and down labels differ (hysteresis) at {100 * np.mean(label[0] != label[1]):.1f} % of the grid "
             "points")


def _basins_lines(path, echo):
    from ..io.basins import read_basins

    b = read_basins(path)
    att, (v0, v1) = b.attractors, b.grid.variables
    from ..config import STATE_NAMES

    c0, c1 = STATE_NAMES.index(v0), STATE_NAMES.index(v1)
    echo(f"  attractors ({att.size}, by decreasing basin):")
    for i in range(att.size):
        tle = "" if math.isnan(att.tle[i]) else f", TLE {att.tle[i]:.4g}"
        pts = att.points[i]
        if pts.shape[0] == 0:
            where = ""
        elif pts.shape[0] <= 2:
            where = ", Γn " + "; ".join(f"({p[c0]:.6g}, {p[c1]:.6g})" for p in pts) + f" in ({v0}, {v1})"
        else:
            where = (f", Γn in {v0} [{pts[:, c0].min():.4g}, {pts[:, c0].max():.4g}], "
                     f"{v1} [{pts[:, c1].min():.4g}, {pts[:, c1].max():.4g}] ({pts.shape[0]} points)")
        echo(f"    {i}: {att.label[i]}{tle}, basin {100 * att.fraction[i]:.2f} % ({att.count[i]} starts){where}")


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


def _branch_info(path, echo):
    """The summary of a branch file: its start, and each branch with its special points."""
    from ..io.branch import read_branch
    from .continuation import special_line

    f = read_branch(path)
    echo(f"{f.path}: bevelsweep branch file (bevelsweep {f.version}), {len(f.branches)} branch"
         f"{'es' if len(f.branches) != 1 else ''} in {f.parameter}")
    echo(f"  start: {f.start}")
    if f.config is not None:
        c = f.config.continuation
        echo(f"  continuation: {c.parameter} in [{c.min:g}, {c.max:g}], steps {c.min_step:g} .. {c.max_step:g}, "
             f"tolerance {c.tolerance:g}, located to {c.locate_tolerance:g}, grazing: {c.grazing}")
    else:
        echo(f"  configuration: does not load with this version ({f.config_error})")
    for br in f.branches:
        lam, stable = br.data[f.parameter], br.data["stable"].astype(bool)
        echo(f"  branch {br.name}: period {br.period}, {lam.size} points, {f.parameter} {lam.min():.6g} .. "
             f"{lam.max():.6g}, {int(stable.sum())} stable ({br.origin})")
        for direction, reason in br.stops.items():
            echo(f"    ends ({direction}): {reason}")
        sp = br.special
        for i in range(sp["kind"].size):
            if sp["kind"][i] in ("start", "end"):
                continue
            mu = complex(sp["multiplier_real"][i], sp["multiplier_imag"][i])
            echo("    " + special_line(sp["kind"][i], float(sp[f.parameter][i]), f.parameter, mu,
                                       float(sp["bracket"][i]), sp["note"][i]))


@click.command("info")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
def command(file):
    """What a sweep, orbit, branch, plane or basin file holds: configuration, points done, motion classes, labels.

    A sweep: the intervals of each label; a branch file: its branches and special points; a plane: the share of
    the grid of each label; a basin map: the attractors with their basin fractions.

    \b
    Example:
      bevelsweep info omega.h5
      bevelsweep info basins_backside.h5
    """
    from .options import echo_err

    info(file, echo=click.echo, warn=echo_err)

"""Helpers shared by the test modules (not a test module): configs, trajectories, the gear pair, tiny sweeps,
file comparison, and the installed console script."""

import dataclasses
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from bevelsweep.analysis.point import Trajectory, model_tables
from bevelsweep.config import load_config
from bevelsweep.io.layout import VOLATILE

# --- configs and trajectories -------------------------------------------------------------------

# a torsional / lumped setting with every optional effect off
LINEAR = [
    "model.dofs=torsional", "model.stiffness=constant", "model.friction=false",
    "lyapunov.enabled=false",
]
FIXED = "integration.transient_mode=fixed"  # the transients the tests state (the default mode stops them when settled)


def cfg_of(*sets, path=None):
    """A Config from the defaults (or ``path``) and ``section.key=value`` overrides."""
    flat = []
    for s in sets:
        flat.extend([s] if isinstance(s, str) else list(s))
    return load_config(path, flat)


def trajectory(cfg, state=None, tangent=None):
    """A kernel trajectory of ``cfg`` from ``state`` (default [initial]) at t = 0."""
    if state is None:
        state = cfg.initial.state(cfg.parameters)
    return Trajectory(cfg, np.asarray(state, float), model_tables(cfg), tangent=tangent)


# --- the gear pair ------------------------------------------------------------------------------

try:
    from bevelsweep.config import GearConfig as _Gear
except ImportError:  # the config module is optional for the gear package
    @dataclasses.dataclass(frozen=True)
    class _Gear:
        module_mm: float = 4.0
        teeth: tuple = (10, 16)
        pressure_angle_deg: float = 25.0
        face_width_mm: float = 10.0
        shaft_angle_deg: float = 90.0
        addendum_coefficient: float = 1.0
        clearance_coefficient: float = 0.25
        profile_shift: tuple = (0.2809, -0.2809)
        root_fillet_coefficient: float = 0.38
        bore_ratio: float = 2.0
        root_flank: bool = False
        youngs_modulus_GPa: float = 206.0
        poisson_ratio: float = 0.3
        density_kg_m3: float = 7850.0
        inertia_kg_m2: object = "blank"
        slices: int = 20
        quadrature_points: int = 48
        table_degree: int = 24


def gear(**changes):
    """The Table 1 pair (paper preset, x = +-0.2809) with ``changes``."""
    return dataclasses.replace(_Gear(), **changes)


# --- tiny sweeps ------------------------------------------------------------------------------

FAST = (FIXED, "integration.transient_periods=20", "integration.record_periods=20", "sweep.chunk_transient_periods=20")
TORSIONAL = ("model.dofs=torsional", "model.stiffness=constant")
TINY = ("sweep.start=0.8", "sweep.stop=2.0", "sweep.points=8", "sweep.chunks=3")


def tiny(*overrides, model=TORSIONAL):
    """A tiny, fast sweep config: 8 points in 3 chunks, 20 + 20 periods, torsional constant-stiffness model."""
    return load_config(None, [*FAST, *model, *TINY, *overrides])


# --- comparing files ---------------------------------------------------------------------------

_REFERENCE_ATTRS = ("DIMENSION_LIST", "REFERENCE_LIST")  # object references: compared through the scale names


def h5_content(path, skip=VOLATILE):
    """Every dataset and attribute of an HDF5 file, by name (dimension scales as the names attached)."""
    out = {}

    def attrs(obj):
        return {k: v for k, v in obj.attrs.items() if k not in _REFERENCE_ATTRS}

    def visit(name, obj):
        if name in skip:
            return
        if isinstance(obj, h5py.Dataset):
            scales = [[s.name for s in obj.dims[i].values()] for i in range(obj.ndim)]
            out[name] = (obj.dtype.str, obj[()], attrs(obj), scales)
        else:
            out[name] = attrs(obj)

    with h5py.File(path, "r") as f:
        out["/"] = attrs(f)
        f.visititems(visit)
    return out


def _equal(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "f":
        return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
    return a.shape == b.shape and np.array_equal(a, b)


def assert_same_file(p1, p2):
    c1, c2 = h5_content(p1), h5_content(p2)
    assert c1.keys() == c2.keys()
    different = [k for k in c1 if not _equal(c1[k], c2[k])]
    assert not different, f"{p1} and {p2} differ in {different}"


# --- the console script -----------------------------------------------------------------------

def _script():
    beside = Path(sys.executable).with_name("bevelsweep")
    found = str(beside) if beside.exists() else shutil.which("bevelsweep")
    if found is None:
        pytest.fail("the bevelsweep console script is not installed: pip install -e .")
    return found


def bevelsweep(*args, cwd=None):
    """The console script run in a process of its own: for what only a process shows (the exit status of a
    traceback, the working directory's packages, signals, pipes); :func:`cli` runs a command in this process."""
    return subprocess.run([_script(), *map(str, args)], capture_output=True, text=True, timeout=120, cwd=cwd)


def cli(*args):
    """``bevelsweep ARGS`` run in this process by click's test runner, as a ``subprocess.CompletedProcess``
    (``returncode``, ``stdout``, ``stderr``).  An exception that the command did not turn into an exit status is
    raised here: the console script would print its traceback, which is never what a test wants."""
    from click.testing import CliRunner

    from bevelsweep.cli import main

    try:
        runner = CliRunner(mix_stderr=False)  # click 8.1; later versions always keep stderr apart
    except TypeError:
        runner = CliRunner()
    argv = [str(a) for a in args]
    done = runner.invoke(main, argv, prog_name="bevelsweep")
    if done.exception is not None and not isinstance(done.exception, SystemExit):
        raise done.exception
    return subprocess.CompletedProcess(["bevelsweep", *argv], done.exit_code, done.stdout, done.stderr)


# what the reliability tests saw, for the summary line of the suite (tests/conftest.py)
BATTERY = {"invocations": 0, "clean errors": 0, "accepted": 0, "tracebacks": 0}
RELIABILITY = {"stops": 0, "orphaned processes": 0, "races": 0, "races lost": 0}


def start_bevelsweep(*args, logs, cwd=None):
    """The console script started in a session of its own (its process group is its PID).

    Its stdout and stderr go to the files ``<logs>.stdout`` and ``<logs>.stderr`` (not pipes, which a process
    left behind would hold open); read them with :func:`output_of`.
    """
    with open(f"{logs}.stdout", "w") as out, open(f"{logs}.stderr", "w") as err:
        return subprocess.Popen([_script(), *map(str, args)], cwd=cwd, stdout=out, stderr=err, text=True,
                                start_new_session=True)


def output_of(logs):
    """(stdout, stderr) of a process started by :func:`start_bevelsweep` with ``logs``."""
    return Path(f"{logs}.stdout").read_text(), Path(f"{logs}.stderr").read_text()


# --- processes (Linux: /proc) ------------------------------------------------------------------

def group_processes(pgid):
    """PIDs of the live processes of the process group ``pgid`` (zombies, which hold nothing, left out)."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat") as f:
                stat = f.read()
        except OSError:  # ended meanwhile
            continue
        state, _, _, group = stat[stat.rindex(")") + 2:].split()[:4]
        if int(group) == pgid and state != "Z":
            found.append(int(name))
    return found


def semaphores_of(pid):
    """The named semaphores loky made for the process ``pid`` that are still in /dev/shm."""
    shm = Path("/dev/shm")
    return sorted(p.name for p in shm.glob(f"sem.loky-{pid}-*")) if shm.is_dir() else []


def wait_until(condition, timeout, step=0.01):
    """Poll ``condition`` until it is true or ``timeout`` seconds have passed; returns its last value."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value or time.monotonic() > deadline:
            return value
        time.sleep(step)


# --- interrupting runs ------------------------------------------------------------------------------------------

class Stop(Exception):
    """Raised by :func:`stop` to interrupt a run between two chunks (``on_chunk=stop``)."""


def stop(index):
    raise Stop


_CHILD = """
import sys
from bevelsweep.config import load_config
from bevelsweep.sweeps.run import run_sweep
run_sweep(load_config(None, sys.argv[2:]), path=sys.argv[1], jobs=1, progress=False)
"""


def kill_after_a_chunk(path, overrides, chunks_done, timeout=120):
    """Run the sweep (or plane) of the defaults with ``overrides`` into ``path`` in a child process and kill -9 it as
    soon as ``chunks_done(path)`` reaches 1."""
    child = subprocess.Popen([sys.executable, "-c", _CHILD, str(path), *overrides])
    try:
        deadline = time.monotonic() + timeout
        while chunks_done(path) < 1 and child.poll() is None and time.monotonic() < deadline:
            time.sleep(0.002)
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait()


# --- netCDF-style files ------------------------------------------------------------------------

UNITS = r"^(1|[A-Za-z]+(-?\d+)?( [A-Za-z]+(-?\d+)?)*)$"  # UDUNITS products: "1", "s", "N m-1", "kg m2", "rad s-1"


def assert_netcdf(path):
    """Every group of ``path`` opens with xarray (h5netcdf) on its own: every axis a named dimension with a
    coordinate, no phony dimension; every numeric variable with UDUNITS ``units``, every variable described;
    and the whole file opens as a DataTree. Returns {group: Dataset}."""
    import re

    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    groups = [""]
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: groups.append(name) if isinstance(obj, h5py.Group) else None)
    out = {}
    for g in groups:
        with xr.open_dataset(path, group=g or None, engine="h5netcdf", phony_dims="access") as ds:
            ds = ds.load()
        phony = [d for d in ds.dims if str(d).startswith("phony_dim")]
        assert not phony, f"{path}:/{g}: unlabelled axes {phony} in {[v for v in ds.variables if set(ds[v].dims) & set(phony)]}"
        assert set(ds.dims) <= set(ds.coords), f"{path}:/{g}: dimensions without a coordinate {set(ds.dims) - set(ds.coords)}"
        for name, var in ds.variables.items():
            where = f"{path}:/{g}/{name}"
            assert var.attrs.get("description") or var.attrs.get("long_name"), f"{where}: no description"
            if var.dtype.kind in "fiu" and "flag_values" not in var.attrs:
                units = var.attrs.get("units")
                assert units is not None and re.match(UNITS, units), f"{where}: units {units!r}"
        out[g] = ds
    tree = xr.open_datatree(path, engine="h5netcdf")
    tree.close()
    return out


def frozen_after_warm_up():
    """How many objects a process has frozen out of the garbage collector's reach once its kernels are loaded."""
    import gc

    from bevelsweep.runtime.worker import warm_up

    warm_up()
    return gc.get_freeze_count()


def modules_after_warm_up(names):
    """Which of ``names`` a process has imported once its kernels are loaded (run in a sweep's worker)."""
    from bevelsweep.runtime.worker import warm_up

    warm_up()
    return [name for name in names if name in sys.modules]


# --- small files of the command-line kinds -----------------------------------------------------------------------

# the lumped backlash oscillator at a point with a stable period-1 orbit (an impact each period)
OSCILLATOR = [*TORSIONAL, "parameters.F=0.1", "parameters.epsilon=0.06", "parameters.zeta=0.05", "parameters.D=1",
              "parameters.omega=0.7", "lyapunov.enabled=false"]


def mesh_file(path):
    """``bevelsweep mesh -o path`` of the default pair."""
    done = bevelsweep("mesh", "-o", path)
    assert done.returncode == 0, done.stderr
    return path


def branch_file(path):
    """``bevelsweep continue -o path``: the oscillator's period-1 branch over omega in [0.5, 1]."""
    sets = [*OSCILLATOR, "continuation.min=0.5", "continuation.max=1.0", "integration.transient_periods=200",
            "integration.transient_mode=fixed", "initial.x_n=0.62", "initial.dx_n=0.095"]
    done = bevelsweep("continue", *[a for s in sets for a in ("--set", s)], "-o", path)
    assert done.returncode == 0, done.stderr
    return path


# --- the points of a chunk, by hand (what a run's workers compute and its main process writes) -----------

def run_chunk(cfg, values, state=None, *, code=None, tables=None):
    """Consecutive points of the sweep of ``cfg`` from ``state`` (default ``[initial]``), in one process."""
    from bevelsweep.analysis.classify import START_INITIAL
    from bevelsweep.sweeps.chains import run_points

    return run_points(cfg, values, state, START_INITIAL if code is None else code, tables=tables)


def write_chunk(path, index, points, omegas):
    """Write the points of chunk ``index`` of the sweep file ``path``; True when the file is complete."""
    from bevelsweep.io.sweep import write_points

    with h5py.File(path, "r") as f:
        start, stop = int(f["chunks/start"][index]), int(f["chunks/stop"][index])
    if len(points) != stop - start:
        raise ValueError(f"chunk {index} has {stop - start} points, got {len(points)}")
    return write_points(path, start, points, omegas)

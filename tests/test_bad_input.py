"""The bad-input battery: what a hostile user tries, through the installed console script.

Every case is one invocation, run in a fresh directory holding a few sample files (a finished sweep, an
orbit file, a plain HDF5 file, a text file, a config).  Each asserts the exit status, that no traceback
is printed, that an error is one line naming what is wrong (its key words), and, where the case is about
a file, that the file is left as it was.  The suite's summary line counts them (tests/conftest.py).
"""

import os
import shutil
import socket
from dataclasses import dataclass

import h5py
import pytest

from bevelsweep.sweeps.run import run_sweep
from helpers import BATTERY, FAST, TINY, TORSIONAL, bevelsweep, tiny

SWEEP = [arg for s in (*FAST, *TORSIONAL, *TINY) for arg in ("--set", s)]  # a tiny sweep, seconds to run
CONTACT_4 = ["--set", "gear.teeth=[40,60]", "--set", "gear.pressure_angle_deg=10",
             "--set", "gear.addendum_coefficient=1.5"]  # the pair: contact ratio 3.757
SELF_TOML = "[sweep]\npoints = 3\nchunks = 1\n[integration]\ntransient_mode = \"fixed\"\ntransient_periods = 5\nrecord_periods = 5\n"


@dataclass
class Case:
    """One invocation: its arguments (run in the sample directory), what it must do, and what it must not touch."""

    name: str
    args: list
    status: int = 2                      # the exit status
    words: tuple = ()                    # in stderr (an error: its one line)
    lines: int = 1                       # lines on stderr (click's usage errors: 4, with the usage)
    untouched: tuple = ()                # sample files that must be left byte for byte
    absent: tuple = ()                   # paths that must not exist afterwards
    made: tuple = ()                     # paths that must exist afterwards
    prepare: object = None               # callable(directory): more files; may return a callable to undo after


def _write(name, text):
    def prepare(d):
        (d / name).write_text(text)

    return prepare


# a directory this user cannot write in: a read-only one, or for root (who writes anywhere) sysfs
_UNWRITABLE = "/sys/x.h5" if os.geteuid() == 0 else "locked/x.h5"


def _lock_out(d):
    (d / "locked").mkdir()
    (d / "locked").chmod(0o555)


def _held_elsewhere(d):
    """A lock of x.h5 held (by this process) in the name of a run on another host; the case closes it after."""
    import fcntl

    fd = os.open(d / "x.h5.lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.write(fd, b'{"format": "bevelsweep-lock-1", "pid": 4242, "host": "elsewhere.example", '
                 b'"started": "2026-01-01T00:00:00+00:00", "command": "bevelsweep run"}\n')
    return lambda: os.close(fd)


class _Stop(Exception):
    pass


def _stop(index):
    raise _Stop


_PART = "cut.h5.parts/rows_000000000_000000003.h5"  # the first piece of the interrupted sample


def _damage_part(content):
    """Replace the first part file of cut.h5 by ``content`` (None: an HDF5 file without the rows)."""
    def prepare(d):
        if content is None:
            with h5py.File(d / _PART, "w") as f:
                f.attrs["start"] = 0
        else:
            (d / _PART).write_bytes(content)

    return prepare


def _rename_part(d):
    (d / _PART).rename(d / "cut.h5.parts/rows_000000000_000000002.h5")


def _stale_lock(d):
    (d / "x.h5.lock").write_text('{"format": "bevelsweep-lock-1", "pid": 999999999, "host": "%s", "started": '
                                 '"2026-01-01T00:00:00+00:00", "command": "bevelsweep run"}\n' % socket.gethostname())


def _invalid_codes(d):
    with h5py.File(d / "done.h5", "a") as f:
        f["sweep/status"][0] = 99
        f["sweep/status"][1] = 42


CASES = [
    # --- the configuration (the cases that were clean already) ---
    Case("unknown key in a file", ["mesh", "bad.toml"], words=("bad.toml: [parameters] omgea = 1.3", "did you mean"),
         prepare=_write("bad.toml", "[parameters]\nomgea = 1.3\n")),
    Case("bad --set value", ["mesh", "--set", "sweep.points=0"], words=("--set: [sweep] points = 0", ">= 1")),
    Case("malformed --set", ["mesh", "--set", "points=3"], words=("must have the form section.key=value",), lines=4),
    Case("missing config", ["mesh", "absent.toml"], words=("absent.toml: No such file or directory",)),
    Case("config not UTF-8", ["mesh", "latin.toml"], words=("not UTF-8",),
         prepare=lambda d: (d / "latin.toml").write_bytes(b"[gear]\n# \xe9\n")),
    Case("config not TOML", ["mesh", "broken.toml"], words=("broken.toml", "invalid TOML"),
         prepare=_write("broken.toml", "[gear\nslices = 3\n")),
    Case("unknown swept parameter", ["run", "--set", "sweep.parameter=omgea"], words=("must be one of",)),
    Case("empty range", ["run", "--set", "sweep.start=1.0", "--set", "sweep.stop=1.0"],
         words=("[sweep] stop = 1.0: must differ from start",)),
    Case("start outside the parameter's range", ["run", "--set", "sweep.parameter=zeta", "--set", "sweep.start=-1"],
         words=("(the range of [parameters] zeta)",)),
    Case("zero jobs", ["run", "--set", "sweep.points=2", "-j", "0"], words=("jobs = 0",)),
    Case("scheduler without dask", ["run", *SWEEP, "--scheduler", "tcp://127.0.0.1:1"],
         words=("--scheduler needs --backend dask",), absent=("bevelsweep.h5",)),
    # --- the output: where, what is there, who else writes it ---
    Case("output.file a directory", ["run", *SWEEP, "--set", "output.file=subdir"],
         words=("subdir is a directory: the output must be a file",)),
    Case("-o in a missing directory", ["run", *SWEEP, "-o", "nowhere/x.h5"],
         words=("cannot write nowhere/x.h5: the directory nowhere does not exist",)),
    Case("-o below a file", ["run", *SWEEP, "-o", "notes.txt/x.h5"],
         words=("cannot write notes.txt/x.h5: notes.txt is not a directory",)),
    Case("run: the config as output, --overwrite", ["run", "self.toml", "-o", "self.toml", "--overwrite"],
         words=("self.toml is the configuration file of this run",), untouched=("self.toml",)),
    Case("run: the config as output", ["run", "self.toml", "-o", "self.toml"],
         words=("self.toml is the configuration file of this run",), untouched=("self.toml",)),
    Case("orbit: the config as output, --overwrite", ["orbit", "self.toml", "-o", "self.toml", "--overwrite"],
         words=("self.toml is the configuration file of this run",), untouched=("self.toml",)),
    Case("mesh: the config as output, --overwrite", ["mesh", "self.toml", "-o", "self.toml", "--overwrite"],
         words=("self.toml is the configuration file of this run",), untouched=("self.toml",)),
    Case("run --overwrite on a text file", ["run", *SWEEP, "-o", "notes.txt", "--overwrite"],
         words=("notes.txt exists and is not a bevelsweep file: it stays as it is",), untouched=("notes.txt",)),
    Case("run --overwrite on a plain HDF5 file", ["run", *SWEEP, "-o", "plain.h5", "--overwrite"],
         words=("plain.h5 exists and is not a bevelsweep file",), untouched=("plain.h5",)),
    Case("orbit --overwrite on a text file", ["orbit", "-o", "notes.txt", "--overwrite"],
         words=("notes.txt exists and is not a bevelsweep file",), untouched=("notes.txt",)),
    Case("mesh --overwrite on a text file", ["mesh", "-o", "notes.txt", "--overwrite"],
         words=("notes.txt exists and is not a bevelsweep file",), untouched=("notes.txt",)),
    Case("orbit -o an existing file", ["orbit", "-o", "done.h5"],
         words=("done.h5 exists (a bevelsweep sweep file): use --overwrite",), untouched=("done.h5",)),
    Case("mesh -o an existing file", ["mesh", "-o", "done.h5"],
         words=("done.h5 exists (a bevelsweep sweep file): use --overwrite",), untouched=("done.h5",)),
    Case("run -o an orbit file", ["run", *SWEEP, "-o", "orbit.h5"],
         words=("orbit.h5 exists (a bevelsweep orbit file): use --overwrite",), untouched=("orbit.h5",)),
    Case("orbit writes [output] file", ["orbit", *SWEEP, "--set", "output.file=o.h5"], status=0, lines=0,
         made=("o.h5",)),
    Case("orbit: [output] file exists", ["orbit", *SWEEP, "--set", "output.file=orbit.h5"],
         words=("orbit.h5 exists (a bevelsweep orbit file): use --overwrite",), untouched=("orbit.h5",)),
    Case("run on a sweep of another config", ["run", *SWEEP, "--set", "parameters.F=0.1", "-o", "done.h5"],
         words=("done.h5 holds a sweep of a different configuration", "use --overwrite"), untouched=("done.h5",)),
    Case("a lock file that is not a lock", ["run", *SWEEP, "-o", "x.h5"],
         words=("x.h5.lock exists and is not a bevelsweep lock file: move it away",), untouched=("x.h5.lock",),
         absent=("x.h5",), prepare=_write("x.h5.lock", "my notes\n")),
    Case("a lock left by a killed run", ["run", *SWEEP, "-o", "x.h5", "--no-progress"], status=0,
         words=("note: x.h5.lock was left by PID 999999999 on", "which ended without releasing it: taken over"),
         absent=("x.h5.lock",),
         prepare=_stale_lock),
    Case("foreign files in the parts folder, --overwrite", ["run", *SWEEP, "-o", "done.h5", "--overwrite",
                                                            "--set", "parameters.F=0.1"],
         words=("done.h5.parts holds files that are not part files (mine.txt)", "move them away"),
         untouched=("done.h5",), prepare=lambda d: ((d / "done.h5.parts").mkdir(),
                                                    (d / "done.h5.parts" / "mine.txt").write_text("keep"))),
    Case("the parts folder is a file", ["run", *SWEEP, "-o", "y.h5"],
         words=("y.h5.parts is not the folder of the part files of y.h5",), prepare=_write("y.h5.parts", "x")),
    Case("an unwritable directory", ["run", *SWEEP, "-o", _UNWRITABLE],
         words=(f"cannot write {_UNWRITABLE}: no permission to write in",), prepare=_lock_out),
    Case("a lock held from another host", ["run", *SWEEP, "-o", "x.h5"],
         words=("x.h5 is in use by PID 4242 on elsewhere.example (bevelsweep run", "one file takes one writer",
                "if no such run is going on on elsewhere.example, delete x.h5.lock"), absent=("x.h5",),
         prepare=_held_elsewhere),
    # --- valid-looking input the model cannot take: refused when the config is read, before any file ---
    Case("run: contact ratio 3.76", ["run", *CONTACT_4], absent=("bevelsweep.h5", "bevelsweep.h5.lock"),
         words=("--set: [gear] teeth = [40, 60], pressure_angle_deg = 10.0, addendum_coefficient = 1.5: the contact "
                "ratio of this pair is 3.7574: it must lie in (1, 2)",)),
    Case("mesh: contact ratio 3.76", ["mesh", *CONTACT_4, "-o", "m.h5"], absent=("m.h5",),
         words=("the contact ratio of this pair is 3.7574",)),
    Case("orbit: contact ratio 3.76", ["orbit", *CONTACT_4, "-o", "o.h5"], absent=("o.h5",),
         words=("the contact ratio of this pair is 3.7574",)),
    Case("contact ratio not defined", ["run", "--set", "gear.addendum_coefficient=0.5", "--set",
                                       "gear.profile_shift=[-1, 0.9]", "--set", "gear.pressure_angle_deg=20"],
         words=("the contact ratio of this pair is not defined (a tip circle lies inside its base circle)",),
         absent=("bevelsweep.h5",)),
    Case("an internal bevel gear", ["mesh", "--set", "gear.teeth=[37, 10]", "--set", "gear.shaft_angle_deg=146"],
         words=("the pinion's pitch angle is 135 deg: an internal bevel gear",)),
    Case("a trillion points", ["run", "--set", "sweep.points=1000000000000"],
         words=("[sweep] points = 1000000000000: must be at most 10000000",), absent=("bevelsweep.h5",)),
    Case("a million points, both ways", ["run", "--set", "sweep.points=1000000", "--set", "sweep.direction=both"],
         words=("[sweep] points = 1000000: 2,000,000 points (1 x 1000000 x 2 directions) is more than 1,000,000",),
         absent=("bevelsweep.h5",)),
    Case("a sweep larger than the disk", ["run", "--set", "sweep.points=1000000", "--set",
                                          "integration.transient_mode=fixed", "--set",
                                          "integration.record_periods=100000"],
         words=("a sweep of 1000000 rows writes about", "make it smaller, or write it elsewhere"),
         absent=("bevelsweep.h5",)),
    Case("a billion recorded periods", ["orbit", "--set", "integration.record_periods=1000000000", "-o", "o.h5"],
         words=("an orbit of 1000000000 recorded periods (64000000000 trajectory samples) needs about",
                "of memory"), absent=("o.h5",)),
    Case("the module makes the default face width too wide", ["mesh", "--set", "gear.module_mm=2"],
         words=("--set: [gear] module_mm = 2.0 makes the default [gear] face_width_mm = 10.0 too wide",)),
    Case("the swept parameter makes the default stop out of range", ["run", "--set", "sweep.parameter=mu_d"],
         words=("--set: [sweep] parameter = 'mu_d' makes the default [sweep] stop = 3.0 out of range",)),
    Case("rtol makes the default settle tolerance too small", ["orbit", "--set", "integration.rtol=1e-5"],
         words=("--set: [integration] rtol = 1e-05 makes the default [integration] settle_tolerance",)),
    Case("one number for a bearing triple", ["mesh", "--set", "parameters.k_p=0.2", "--json"], status=0,
         words=("note: parameters.k_p = 0.2 sets all three directions (x, y, z)",)),
    Case("one number for a bearing triple in the file", ["units", "triple.toml"], status=0,
         words=("note: parameters.k_g = 0.3 sets all three directions (x, y, z)",),
         prepare=_write("triple.toml", "[parameters]\nk_g = 0.3\n")),
    Case("two numbers for a bearing triple", ["mesh", "--set", "parameters.k_p=[0.2, 0.1]"],
         words=("[parameters] k_p = [0.2, 0.1]: must be a list of 3 items (x, y, z)", "or one number for all 3")),
    # --- the workers ---
    Case("negative jobs that leave none", ["run", *SWEEP, "-j", "-1000"],
         words=("--jobs -1000: a negative count is counted back from all", "leaves none"), absent=("bevelsweep.h5",)),
    Case("ten thousand jobs", ["run", *SWEEP, "--set", "sweep.chunks=1", "-j", "10000", "-o", "j.h5", "--no-progress"],
         status=0, lines=2, made=("j.h5",),
         words=("note: --jobs 10000: starting at most", "per core", "note: 1 chunk keeps at most 1 of the",
                "workers asked for busy (a chunk runs point after point): 1 started")),
    # --- files that are not what they seem ---
    Case("info: no such file", ["info", "missing.h5"], words=("missing.h5: no such file",)),
    Case("info: a text file", ["info", "notes.txt"], words=("notes.txt is not a readable HDF5 file",)),
    Case("info: a directory", ["info", "subdir"], words=("File 'subdir' is a directory",), lines=4),
    Case("info: a plain HDF5 file", ["info", "plain.h5"], words=("plain.h5 is not a bevelsweep file",)),
    Case("plot: a text file", ["plot", "notes.txt"], words=("notes.txt is not a readable HDF5 file",)),
    Case("plot: a plain HDF5 file", ["plot", "plain.h5"], words=("plain.h5 is not a bevelsweep file",)),
    Case("plot -o a file", ["plot", "done.h5", "-o", "notes.txt"], words=("'notes.txt' is a file",), lines=4),
    # --- a damaged part file of an interrupted sweep: named, with what to do, by every reader and by resume ---
    *[Case(f"{command}: a part file that is not HDF5", [command, *args], prepare=_damage_part(b"garbage"),
           words=(f"{_PART} is damaged (not a readable HDF5 file): delete it, then run the same bevelsweep run command "
                  "again to recompute its points (rows 0 to 2); the other points are kept",))
      for command, args in (("info", ["cut.h5"]), ("plot", ["cut.h5"]), ("run", [*SWEEP, "-o", "cut.h5"]))],
    Case("info: a part file without its rows", ["info", "cut.h5"], prepare=_damage_part(None),
         words=(f"{_PART} is damaged (sweep/status, sweep/label, sweep/motion, sweep/n, resume/final_state",
                "missing): delete it")),
    Case("run: a part file with other rows than its name", ["run", *SWEEP, "-o", "cut.h5"], prepare=_rename_part,
         words=("is damaged (it holds 3 rows from row 0, its name says 2 from row 0): delete it",)),
    # --- status codes this version does not know ---
    Case("info: invalid status codes", ["info", "done.h5"], status=0, prepare=_invalid_codes,
         words=("warning: done.h5: 2 points with a status code this bevelsweep does not know (42, 99), counted as "
                "invalid",)),
    Case("run: a finished file with invalid status codes", ["run", *SWEEP, "-o", "done.h5", "--no-progress"],
         status=0, lines=0, prepare=_invalid_codes),
    Case("plot: invalid status codes", ["plot", "done.h5"], status=0, lines=0, prepare=_invalid_codes),
]


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    """The sample files every case starts from."""
    d = tmp_path_factory.mktemp("samples")
    run_sweep(tiny(), path=d / "done.h5", jobs=1, progress=False)
    with pytest.raises(_Stop):
        run_sweep(tiny(), path=d / "cut.h5", jobs=1, progress=False, on_chunk=_stop)
    assert (d / _PART).exists()
    done = bevelsweep("orbit", *SWEEP, "--set", "parameters.omega=0.8", "-o", d / "orbit.h5")
    assert done.returncode == 0, done.stderr
    with h5py.File(d / "plain.h5", "w") as f:
        f["x"] = 1
    (d / "notes.txt").write_text("my notes, not a result\n")
    (d / "self.toml").write_text(SELF_TOML)
    (d / "subdir").mkdir()
    return d


def _run_case(case, samples, tmp_path):
    work = tmp_path / "work"
    shutil.copytree(samples, work)
    release = case.prepare(work) if case.prepare is not None else None  # a callable: what to undo after
    before = {name: (work / name).read_bytes() for name in case.untouched}
    try:
        done = bevelsweep(*case.args, cwd=work)
    finally:
        if callable(release):
            release()
    BATTERY["invocations"] += 1
    traceback = "Traceback" in done.stderr
    BATTERY["tracebacks"] += traceback
    ok = done.returncode == case.status and not traceback
    if ok:
        BATTERY["clean errors" if case.status else "accepted"] += 1
    return work, done, before


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_invocation(case, samples, tmp_path):
    work, done, before = _run_case(case, samples, tmp_path)
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode == case.status, done.stderr
    assert len(done.stderr.splitlines()) == case.lines, done.stderr
    if case.status == 2 and case.lines == 1:
        assert done.stderr.startswith("Error: ") and done.stdout == ""
    for word in case.words:
        assert word in done.stderr, done.stderr
    for name, data in before.items():
        assert (work / name).read_bytes() == data, f"{name} was changed"
    for name in case.absent:
        assert not (work / name).exists(), f"{name} was left"
    for name in case.made:
        assert (work / name).is_file(), f"{name} was not written"
    assert not list(work.glob("*.partial")), "a .partial file was left"
    kept = {"x.h5.lock"} if case.prepare is _held_elsewhere or "x.h5.lock" in case.untouched else set()
    assert {p.name for p in work.glob("*.lock")} == kept, "a lock file was left"  # released on every way out

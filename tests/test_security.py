"""Files are data, never code: a planted link at a temporary, lock or parts name, an alias of an output, or a
crafted attribute turns nothing against the user: nothing outside the output is written, read as code, or run
(the table cache's pickle and a crafted row name: test_tablecache, test_planes).  Each test lists the files
around the output before and after."""

import os

import h5py
import pytest

from bevelsweep.io.files import new_file, partial, partials
from bevelsweep.io.output import lock_path, output_lock

from helpers import FAST, TINY, TORSIONAL, bevelsweep, cli, tiny

SWEEP = [arg for s in (*FAST, *TORSIONAL, *TINY) for arg in ("--set", s)]


def _invoke(*args, cwd):
    """(exit status, stderr) of ``bevelsweep ARGS`` run in this process in ``cwd``."""
    from click.testing import CliRunner

    from bevelsweep.cli import main

    here = os.getcwd()
    os.chdir(cwd)
    try:
        result = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    finally:
        os.chdir(here)
    return result.exit_code, result.stderr


def _tree(folder):
    """{relative path: bytes or link target} of everything under ``folder``: what a test compares before and
    after."""
    return {str(p.relative_to(folder)): (os.readlink(p) if p.is_symlink() else p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _victim(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    return victim


def test_a_link_at_the_old_temporary_name_is_never_followed(tmp_path):
    """`ln -s victim.txt out.h5.partial; bevelsweep mesh -o out.h5` made victim.txt an HDF5 file and out.h5 a
    link to it; the temporary file is now a new name created exclusively, and the link stays untouched."""
    victim = _victim(tmp_path)
    (tmp_path / "out.h5.partial").symlink_to(victim)
    out = cli("mesh", "-o", tmp_path / "out.h5")
    assert out.returncode == 0, out.stderr
    assert victim.read_text() == "precious\n"
    assert (tmp_path / "out.h5").is_file() and not (tmp_path / "out.h5").is_symlink()
    assert (tmp_path / "out.h5.partial").is_symlink() and os.readlink(tmp_path / "out.h5.partial") == str(victim)
    assert partials(tmp_path / "out.h5") == []  # nothing left behind


def test_temporary_files_are_new_and_unique(tmp_path):
    target = tmp_path / "x.h5"
    a, b = partial(target), partial(target)
    assert a != b and a.parent == tmp_path and a.name.startswith("x.h5.") and a.name.endswith(".partial")
    assert a.stat().st_size == 0 and not a.is_symlink()
    assert partials(target) == sorted([a, b])
    a.unlink(), b.unlink()
    with new_file(target) as f:
        f.attrs["x"] = 1
        (written,) = partials(target)  # written under its temporary name, then renamed
    assert target.is_file() and partials(target) == [] and not written.exists()


def test_a_link_at_the_lock_name_is_refused_and_its_target_untouched(tmp_path):
    """An empty file behind a link at ``out.h5.lock`` got the lock record written into it."""
    victim = tmp_path / "victim.txt"
    victim.write_text("")
    (tmp_path / "out.h5.lock").symlink_to(victim)
    out = cli("mesh", "-o", tmp_path / "out.h5")
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1 and "is a symbolic link" in out.stderr and "Traceback" not in out.stderr
    assert victim.read_text() == ""
    assert not (tmp_path / "out.h5").exists()


def test_an_alias_of_an_output_shares_its_lock(tmp_path):
    """After `ln -s s.h5 alias.h5` a second writer through the alias ran beside the first: the lock is the
    resolved file's, so the second is refused."""
    real = tmp_path / "s.h5"
    assert cli("mesh", "-o", real).returncode == 0
    alias = tmp_path / "alias.h5"
    alias.symlink_to(real)
    assert lock_path(alias) == lock_path(real)
    with output_lock(real):
        out = bevelsweep("mesh", "-o", alias, "--overwrite")
    assert out.returncode != 0 and "in use by PID" in out.stderr and "Traceback" not in out.stderr, out.stderr
    assert not (tmp_path / "alias.h5.parts").exists()


def test_a_scheduler_address_that_is_no_dask_address_is_one_line(tmp_path):
    """`notaurl`, `tcp://` and `foo://h:1` reached dask's comm layer and came back as tracebacks."""
    for address in ("notaurl", "tcp://", "foo://h:1", "tcp://host:99999"):
        out = cli("run", "--backend", "dask", "--scheduler", address, "--set", "sweep.points=4",
                  "-o", tmp_path / "d.h5")
        assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
        assert "not a dask scheduler address" in out.stderr and "Traceback" not in out.stderr
        assert not (tmp_path / "d.h5").exists()


def test_a_local_cluster_listens_on_this_machine_only():
    """The scheduler and the dashboard of the local cluster the tool starts are bound to 127.0.0.1."""
    from bevelsweep.runtime.pool import workers

    with workers("dask", jobs=1) as pool:
        address, link = pool.client.scheduler_info()["address"], pool.client.dashboard_link
    assert address.startswith("tcp://127.0.0.1:"), address
    assert link.startswith("http://127.0.0.1:"), link


@pytest.mark.parametrize("command", [["mesh"], ["run", *SWEEP, "--jobs", "1", "--no-progress"]])
def test_a_planted_link_at_the_old_temporary_name_leaves_everything_outside_as_it_was(tmp_path, command):
    """`run` too: the link and its target stay as they were, and the output is a regular file of its own."""
    outside = tmp_path / "outside"
    outside.mkdir()
    victim = _victim(outside)
    work = tmp_path / "work"
    work.mkdir()
    (work / "out.h5.partial").symlink_to(victim)
    before = _tree(outside)
    status, err = _invoke(*command, "-o", work / "out.h5", cwd=work)
    assert status == 0, err
    assert _tree(outside) == before
    assert sorted(p.name for p in work.iterdir()) == ["out.h5", "out.h5.partial"]
    assert (work / "out.h5").is_file() and not (work / "out.h5").is_symlink()


def test_a_planted_link_at_the_parts_folder_is_refused(tmp_path):
    """`ln -s elsewhere x.h5.parts`: the part files of a sweep would go to another folder, and its clean-up
    remove files there; the run is refused before anything is written, and the folder behind stays as it was."""
    from bevelsweep.errors import BevelsweepError
    from bevelsweep.sweeps.run import run_sweep

    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "rows_000000000_000000003.h5").write_text("mine, named like a part file\n")
    work = tmp_path / "work"
    work.mkdir()
    (work / "x.h5.parts").symlink_to(outside, target_is_directory=True)
    before = _tree(outside)
    with pytest.raises(BevelsweepError, match="x.h5.parts is not the folder of the part files of"):
        run_sweep(tiny(), path=work / "x.h5", jobs=1, progress=False)
    assert _tree(outside) == before
    assert sorted(p.name for p in work.iterdir()) == ["x.h5.parts"]


def test_a_crafted_output_file_in_a_sweep_never_chooses_where_orbit_from_writes(tmp_path):
    """`orbit --from` runs a point with the configuration the sweep file stores; a crafted ``[output] file`` in
    it named where the orbit was written (outside the folder, anywhere).  The file's configuration chooses no
    output: without -o, --plot or the user's own --set, nothing is written."""
    from bevelsweep.sweeps.run import run_sweep

    work = tmp_path / "work"
    work.mkdir()
    run_sweep(tiny(), path=work / "s.h5", jobs=1, progress=False)
    with h5py.File(work / "s.h5", "r+") as f:
        toml = str(f.attrs["config_toml"])
        at = toml.index("\nfile = ", toml.index("[output]"))
        f.attrs["config_toml"] = toml[:at] + '\nfile = "../escaped.h5"' + toml[toml.index("\n", at + 1):]
    before = _tree(tmp_path)
    status, err = _invoke("orbit", "--from", work / "s.h5", "--row", "0", "--json", cwd=work)  # ../ is tmp_path
    assert status == 0, err
    assert _tree(tmp_path) == before  # not ../escaped.h5, and nothing else
    status, err = _invoke("orbit", "--from", work / "s.h5", "--row", "0", "--set", "output.file=mine.h5", cwd=work)
    assert status == 0, err
    assert (work / "mine.h5").is_file() and not (tmp_path / "escaped.h5").exists()


def test_a_crafted_table_cache_runs_nothing_through_the_command_line(tmp_path):
    """The issue's attack end to end: a pickle that would create a file, planted at every name the table cache
    could read, and `bevelsweep orbit` run with that cache folder in new processes (this one may hold the tables in
    memory from an earlier test, and then writes no file): the marker never appears, and the folder holds plain
    archives afterwards."""
    import pickle

    class Payload:
        def __reduce__(self):
            return (open, (str(tmp_path / "ran"), "w"))

    cache = tmp_path / "cache" / "tables"
    cache.mkdir(parents=True)
    fast = [arg for s in FAST for arg in ("--set", s)]  # the gear's own stiffness: tables from the cache
    env_run = ["orbit", *fast, "-o", tmp_path / "o.h5"]
    first = _with_cache(tmp_path / "cache", env_run)  # a new process: the tables are in no memory, so it writes them
    assert first.returncode == 0, first.stderr
    names = [p.name for p in cache.iterdir()]
    assert names, "the orbit wrote no table file: the cache was not used"
    for name in names:  # every key the command reads
        stem = name.split(".")[0]
        for planted in (f"{stem}.pickle", f"{stem}.npz"):
            (cache / planted).write_bytes(pickle.dumps(Payload()))
    again = _with_cache(tmp_path / "cache", [*env_run, "--overwrite"])
    assert again.returncode == 0, again.stderr
    assert not (tmp_path / "ran").exists()
    import numpy as np

    for archive in cache.glob("*.npz"):
        with np.load(archive, allow_pickle=False):  # plain arrays again
            pass


def _with_cache(folder, args):
    import subprocess

    from helpers import _script

    return subprocess.run([_script(), *map(str, args)], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, BEVELSWEEP_CACHE_DIR=str(folder), BEVELSWEEP_NO_COMPILE_NOTE="1"))

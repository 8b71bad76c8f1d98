"""Files are data, never code: a planted link at a temporary or lock name, or an alias of an output, turns
nothing against the user (the table cache's pickle and a crafted row name: test_tablecache, test_planes)."""

import os

from bevelsweep.io.files import new_file, partial, partials
from bevelsweep.io.output import lock_path, output_lock

from helpers import bevelsweep


def _victim(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    return victim


def test_a_link_at_the_old_temporary_name_is_never_followed(tmp_path):
    """`ln -s victim.txt out.h5.partial; bevelsweep mesh -o out.h5` made victim.txt an HDF5 file and out.h5 a
    link to it; the temporary file is now a new name created exclusively, and the link stays untouched."""
    victim = _victim(tmp_path)
    (tmp_path / "out.h5.partial").symlink_to(victim)
    out = bevelsweep("mesh", "-o", tmp_path / "out.h5")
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
    out = bevelsweep("mesh", "-o", tmp_path / "out.h5")
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1 and "is a symbolic link" in out.stderr and "Traceback" not in out.stderr
    assert victim.read_text() == ""
    assert not (tmp_path / "out.h5").exists()


def test_an_alias_of_an_output_shares_its_lock(tmp_path):
    """After `ln -s s.h5 alias.h5` a second writer through the alias ran beside the first: the lock is the
    resolved file's, so the second is refused."""
    real = tmp_path / "s.h5"
    assert bevelsweep("mesh", "-o", real).returncode == 0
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
        out = bevelsweep("run", "--backend", "dask", "--scheduler", address, "--set", "sweep.points=4",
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

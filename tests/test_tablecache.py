"""The tables kept on disk between runs are the tables built afresh, for the right gear pair only."""

import dataclasses
import numpy as np

from bevelsweep.config import load_config
from bevelsweep.gear import tables as T
from bevelsweep.gear.meshtables import MeshTables
from bevelsweep.gear.tablecache import cached, table_key


def _same(a, b):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), f.name
        else:
            np.testing.assert_equal(x, y, err_msg=f.name)  # NaN equals NaN, in tuples and dicts too


def _fresh(cfg):
    T._model_tables_cached.cache_clear()  # the in-process cache: only the disk may answer
    return T.tables_for_key(T.model_key(cfg))


def test_kept_tables_are_the_built_tables_bit_for_bit(tmp_path, monkeypatch):
    monkeypatch.setenv("BEVELSWEEP_CACHE_DIR", str(tmp_path))
    cfg = load_config(None)
    built = T.build_tables(cfg.gear, mu_d=cfg.parameters.mu_d, mu_k=cfg.parameters.mu_k,
                           friction_signs=cfg.model.friction_signs)
    first = _fresh(cfg)
    files = list((tmp_path / "tables").glob("*.npz"))
    assert len(files) == 1
    again = _fresh(cfg)
    assert again is not first  # read from the file, not kept in memory
    _same(built, first)
    _same(built, again)
    other = load_config(None, ["gear.module_mm=3.5"])
    assert _fresh(other).base_pitch_mm != built.base_pitch_mm
    assert len(list((tmp_path / "tables").glob("*.npz"))) == 2
    T._model_tables_cached.cache_clear()


def test_the_key_follows_every_input():
    gear = load_config(None).gear
    keys = {table_key(gear, 0.05, 0.05, True, "consistent"), table_key(gear, 0.06, 0.05, True, "consistent"),
            table_key(gear, 0.05, 0.05, False, "consistent"), table_key(gear, 0.05, 0.05, True, "as-printed"),
            table_key(dataclasses.replace(gear, slices=gear.slices + 1), 0.05, 0.05, True, "consistent")}
    assert len(keys) == 5


def test_a_damaged_file_is_built_again(tmp_path, monkeypatch):
    monkeypatch.setenv("BEVELSWEEP_CACHE_DIR", str(tmp_path))
    calls = []

    def build():
        calls.append(1)
        return T.lumped_tables(load_config(None).gear)

    first = cached(build, MeshTables, "pair")
    (path,) = (tmp_path / "tables").glob("*.npz")
    path.write_bytes(path.read_bytes()[:40])  # truncated, as by a full disk
    again = cached(build, MeshTables, "pair")
    assert len(calls) == 2
    _same(first, again)
    assert cached(build, MeshTables, "pair") is not None and len(calls) == 2  # the rewritten file is read
    assert not list((tmp_path / "tables").glob(".tables-*"))  # no temporary file left


def test_off_or_unwritable_the_tables_are_built(tmp_path, monkeypatch):
    built = []

    def build():
        built.append(1)
        return T.lumped_tables(load_config(None).gear)

    monkeypatch.setenv("BEVELSWEEP_CACHE_DIR", "")
    assert cached(build, MeshTables, "x") is not None
    blocked = tmp_path / "a file"
    blocked.write_text("not a folder")  # the cache folder cannot be made, whoever runs this
    monkeypatch.setenv("BEVELSWEEP_CACHE_DIR", str(blocked))
    assert cached(build, MeshTables, "x") is not None
    assert len(built) == 2 and blocked.read_text() == "not a folder"


def test_a_planted_pickle_never_runs(tmp_path, monkeypatch):
    """A crafted pickle at the predictable name of a table file is not loaded: the cache reads no pickle."""
    import pickle

    monkeypatch.setenv("BEVELSWEEP_CACHE_DIR", str(tmp_path))
    marker = tmp_path / "ran"

    class Payload:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    key = table_key("pair")
    folder = tmp_path / "tables"
    folder.mkdir()
    for name in (f"{key}.pickle", f"{key}.npz"):  # the old name and the new one
        (folder / name).write_bytes(pickle.dumps(Payload()))
    obj = cached(lambda: T.lumped_tables(load_config(None).gear), MeshTables, "pair")
    assert isinstance(obj, MeshTables)
    assert not marker.exists()
    with np.load(folder / f"{key}.npz", allow_pickle=False) as data:  # replaced by a plain archive
        assert str(data["key"][()]) == key


def test_a_file_written_for_another_key_is_not_taken(tmp_path, monkeypatch):
    """A table file copied under another key's name is rebuilt, not used: the file names its own key."""
    monkeypatch.setenv("BEVELSWEEP_CACHE_DIR", str(tmp_path))
    gear = load_config(None).gear
    small = cached(lambda: T.lumped_tables(gear), MeshTables, "small")
    other = dataclasses.replace(gear, module_mm=3.5)
    big = cached(lambda: T.lumped_tables(other), MeshTables, "big")
    folder = tmp_path / "tables"
    (folder / f"{table_key('big')}.npz").write_bytes((folder / f"{table_key('small')}.npz").read_bytes())
    calls = []

    def build():
        calls.append(1)
        return T.lumped_tables(other)

    again = cached(build, MeshTables, "big")
    assert calls == [1]
    _same(big, again)
    assert small.base_pitch_mm != big.base_pitch_mm

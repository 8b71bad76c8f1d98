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
    files = list((tmp_path / "tables").glob("*.pickle"))
    assert len(files) == 1
    again = _fresh(cfg)
    assert again is not first  # read from the file, not kept in memory
    _same(built, first)
    _same(built, again)
    other = load_config(None, ["gear.module_mm=3.5"])
    assert _fresh(other).base_pitch_mm != built.base_pitch_mm
    assert len(list((tmp_path / "tables").glob("*.pickle"))) == 2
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
    (path,) = (tmp_path / "tables").glob("*.pickle")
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

"""The body of ``bevelsweep mesh``: summary, JSON, HDF5 file and plots."""

import json

import h5py
import numpy as np
import pytest

import bevelsweep
from bevelsweep.commands.mesh import run
from bevelsweep.gear.tables import QUANTITIES, build_tables
from bevelsweep.io.mesh import read_tables
from helpers import gear

KEYS = ("contact_ratio", "double_zone_fraction", "k_mean_N_per_m", "k_min_N_per_m", "k_max_N_per_m", "slices")


def _run(**kw):
    lines = []
    run(gear(), mu_d=0.05, mu_k=0.05, friction=True, echo=lines.append, **kw)
    return lines


def test_json_has_the_keys():
    lines = _run(as_json=True)
    assert len(lines) == 1
    data = json.loads(lines[0])
    for k in KEYS:
        assert k in data
    assert data["contact_ratio"] == pytest.approx(1.353, abs=5e-4)
    assert data["slices"] == 20
    assert data["k_min_N_per_m"] < data["k_mean_N_per_m"] < data["k_max_N_per_m"]
    assert data["k_mean_N_per_mm_um"] == pytest.approx(data["k_mean_N_per_m"] / 10e6)


def test_readable_summary():
    text = "\n".join(_run())
    for word in ("contact ratio", "k_av", "k_min", "k_max", "N/(mm.um)", "foundation", "load share"):
        assert word in text


def test_output_file(tmp_path):
    path = tmp_path / "mesh.h5"
    _run(output=path, config_toml="[gear]\nslices = 20\n")
    with h5py.File(path, "r") as f:
        assert f.attrs["kind"] == "mesh"
        assert f.attrs["bevelsweep_version"] == bevelsweep.__version__
        assert f.attrs["config_toml"].startswith("[gear]")
        assert f["drive/phase"].shape == f["back/phase"].shape == (1001,)
        for side in ("drive", "back"):
            for q in QUANTITIES:
                assert f[f"{side}/{q}"].shape == (1001,)
        assert f["drive/k_slice_N_per_m"].shape == (1001, 2, 20)
        assert f["geometry/cone_distance_mm"].attrs["units"] == "mm"
        assert f["tables/coef"].ndim == 4
    t = read_tables(path)
    ref = build_tables(gear(), mu_d=0.05, mu_k=0.05)
    assert np.array_equal(t.coef, ref.coef) and np.array_equal(t.breakpoints, ref.breakpoints)
    phi = np.linspace(0, 1, 7)
    assert np.allclose(t.evaluate(1, phi)["h"], ref.evaluate(1, phi)["h"])


def test_plots(tmp_path):
    lines = _run(plot_dir=tmp_path / "figs", as_json=True)
    pngs = sorted(p.name for p in (tmp_path / "figs").glob("*.png"))
    assert pngs == ["load_share_profile.png", "load_surface.png", "mesh_stiffness_components.png",
                    "mesh_stiffness_cycle.png", "mesh_stiffness_surface.png"]
    assert all((tmp_path / "figs" / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert len(json.loads(lines[0])["plots"]) == 5

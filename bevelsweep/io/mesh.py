"""Mesh files (``kind = "mesh"``): the geometry, the mesh tables and the quantities on a phase grid.

Layout (see docs/hdf5.md); netCDF-style, every group self-contained (its axes are dimension scales of
its own), so that ``xarray.open_dataset(path, group=..., engine="h5netcdf")`` reads each one::

    /                 attrs: bevelsweep_version, kind = "mesh", config_toml (optional)
    /geometry         attrs: scalars of the pair; datasets on (slice,) and (gear, slice)
    /drive, /back     every quantity of MeshTables.QUANTITIES on (phase,); /drive/k_slice_N_per_m (phase, pair, slice)
    /tables           breakpoints (breakpoint,), coef (side, segment, quantity, degree), attrs with the summary numbers
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import h5py
import numpy as np

from ..version import __version__
from ..gear.geometry import BACK, DRIVE
from ..gear.loadshare import face_load
from ..gear.stiffness import QUADRATURE_POINTS, mesh_stiffness
from ..gear.tables import QUANTITIES, MeshTables
from .files import STR, dataset, new_file
from .output import claim

if TYPE_CHECKING:
    from collections.abc import Sequence
    from pathlib import Path
    from ..gear.geometry import PairGeometry

GRID_POINTS = 1001  # phases of the fine grid, 0 and 1 included
_SIDES = {DRIVE: "drive", BACK: "back"}
_UNITS = {q: "1" for q in QUANTITIES}
_LONG_NAMES = {"k": "mesh stiffness k / k_mean", "k1": "stiffness of the entering pair / k_mean",
               "k2": "stiffness of the leaving pair / k_mean", "r_x": "direction cosine r_x of the mesh force",
               "r_y": "direction cosine r_y of the mesh force", "r_z": "direction cosine r_z of the mesh force",
               "h": "friction term h", "L1": "load share of the entering pair", "L2": "load share of the leaving pair"}


def _scale(group, name, values, *, units, description, **kw):
    """A dimension scale named ``name`` in ``group`` (text values as UTF-8 strings)."""
    values = np.asarray(values)
    text = values.dtype.kind in "UO"
    d = dataset(group, name, values.astype(object) if text else values, dtype=STR if text else None,
                units=None if text else units, description=description, **kw)
    d.make_scale(name)
    return d


def _phase(group, phase):
    return _scale(group, "phase", phase, units="1", description="mesh phase phi in [0, 1] (mesh cycles)",
                  long_name="mesh phase")


def write_mesh(path: str | Path, tables: MeshTables, geom: PairGeometry, *, config_toml: str | None = None,
               quadrature_points: int = QUADRATURE_POINTS, overwrite: bool = False, grid_points: int = GRID_POINTS,
               protect: Sequence[str | Path | None] = ()) -> None:
    """Write a mesh file, atomically; an existing bevelsweep file is replaced only with ``overwrite``, and a
    file that is not a bevelsweep file never is (:func:`bevelsweep.io.output.claim`)."""
    with claim(path, overwrite=overwrite, protect=protect), new_file(path) as f:
        f.attrs["bevelsweep_version"] = __version__
        f.attrs["kind"] = "mesh"
        if config_toml is not None:
            f.attrs["config_toml"] = config_toml
        _write_geometry(f.create_group("geometry"), geom)
        phase = np.linspace(0.0, 1.0, grid_points)
        for side, name in _SIDES.items():
            g = f.create_group(name)
            g.attrs["description"] = f"the {name}-side mesh quantities over one mesh cycle, from the tables"
            g.attrs["mu"] = tables.mu[side]
            g.attrs["pitch_phase"] = tables.pitch_phase[side]
            ph = _phase(g, phase)
            vals = tables.evaluate(side, phase)
            for q in QUANTITIES:
                dataset(g, q, np.asarray(vals[q]), units=_UNITS[q], scales=(ph,), long_name=_LONG_NAMES[q],
                        description=_LONG_NAMES[q] + (" (k_mean: the /tables attribute k_mean_N_per_m)"
                                                      if q.startswith("k") else ""))
        d = f["drive"]
        ms = mesh_stiffness(geom, phase, DRIVE, quadrature_points=quadrature_points)
        pair = _scale(d, "pair", np.array(["entering", "leaving"]), units=None, description="the two tooth pairs")
        sl = _scale(d, "slice", np.arange(geom.cone_distance_mm.size), units="1",
                    description="slice index along the face width, from the toe (/geometry/cone_distance_mm)")
        dataset(d, "k_slice_N_per_m", np.moveaxis(ms.k_slice, 0, 1), units="N m-1", scales=(d["phase"], pair, sl),
                long_name="slice stiffness", description="stiffness of each pair in each slice (0 when not in "
                                                         "contact)")
        t = f.create_group("tables")
        t.attrs.update(
            quantities=list(QUANTITIES), sides=["drive", "back"], contact_ratio=tables.contact_ratio,
            double_zone_fraction=tables.double_zone_fraction, base_pitch_mm=tables.base_pitch_mm,
            k_mean_N_per_m=tables.k_mean_N_per_m, k_min_N_per_m=tables.k_min_N_per_m,
            k_max_N_per_m=tables.k_max_N_per_m, slices=tables.slices, friction_signs=tables.friction_signs,
            convention="numpy.polynomial.chebyshev; on segment s, x = 2 (phi - bp[s])/(bp[s+1] - bp[s]) - 1",
            **{f"load_{p}": v for p, v in tables.load_at_points.items()},
        )
        nseg, _, deg = tables.coef.shape[1:]
        bp = _scale(t, "breakpoint", np.arange(tables.breakpoints.size), units="1",
                    description="index of the segment ends")
        dataset(t, "breakpoints", tables.breakpoints, units="1", scales=(bp,), long_name="segment ends",
                description="segment ends in mesh cycles: every jump phase of either side, 0 and 1 included")
        axes = (_scale(t, "side", np.array(["drive", "back"]), units=None, description="the flank in contact"),
                _scale(t, "segment", np.arange(nseg), units="1", description="segment between breakpoints"),
                _scale(t, "quantity", np.array(QUANTITIES), units=None, description="the tabulated quantity"),
                _scale(t, "degree", np.arange(deg), units="1", description="Chebyshev degree"))
        dataset(t, "coef", tables.coef, units="1", scales=axes, long_name="Chebyshev coefficients",
                description="Chebyshev coefficients of each quantity on each segment (k in units of k_mean)")


def _write_geometry(g, geom):
    g.attrs.update(
        contact_ratio=geom.contact_ratio, pitch_angle_deg=np.degrees(geom.pitch_angle),
        shaft_angle_deg=np.degrees(geom.shaft_angle), outer_cone_distance_mm=geom.outer_cone_distance_mm,
        face_width_mm=geom.face_width_mm, teeth=geom.teeth, virtual_teeth=geom.virtual_teeth,
        profile_shift=geom.profile_shift, pressure_angle_deg=np.degrees(geom.pressure_angle),
        working_pressure_angle_deg=np.degrees(geom.working_pressure_angle),
        pitch_point_base_pitches=geom.pitch_u, mean_base_radius_mm=geom.mean_base_radius_mm,
        inertia_kg_m2=geom.inertia_kg_m2, torsion_weight=geom.torsion_weight,
        bore_radius_mm=geom.bore_radius_mm, root_flank=geom.root_flank, youngs_modulus_Pa=geom.youngs_modulus_Pa,
        poisson_ratio=geom.poisson_ratio,
    )
    g.attrs["description"] = "the gear pair: its virtual spur gears slice by slice along the face width"
    sl = _scale(g, "slice", np.arange(geom.cone_distance_mm.size), units="1",
                description="slice index along the face width, from the toe")
    gear = _scale(g, "gear", np.array(["pinion", "gear"]), units=None, description="the member of the pair")
    for name, data, units, text in (
        ("cone_distance_mm", geom.cone_distance_mm, "mm", "cone distance R_o of the slice centre"),
        ("module_mm", geom.module_mm, "mm", "module m_o of the slice"),
        ("slice_width_mm", geom.slice_width_mm, "mm", "width b_o of the slice"),
        ("base_pitch_mm", geom.base_pitch_mm, "mm", "base pitch p_bo of the slice"),
        ("J", face_load(geom), "1", "load weight J_o of the slice (Eq. 13)"),
        ("arm_ratio", geom.arm_ratio, "1", "arm ratio p_o of the slice"),
    ):
        dataset(g, name, np.asarray(data), units=units, scales=(sl,), long_name=text, description=text)
    for name in ("pitch_radius_mm", "base_radius_mm", "tip_radius_mm", "root_radius_mm"):
        what = name.removesuffix("_mm").replace("_", " ")
        dataset(g, name, getattr(geom, name), units="mm", scales=(gear, sl), long_name=f"virtual-gear {what}",
                description=f"{what} of the virtual spur gear of each member in each slice")


def read_config_toml(path: str | Path) -> str | None:
    """The resolved configuration text stored in a bevelsweep file (None if it holds none)."""
    with h5py.File(path, "r") as f:
        toml = f.attrs.get("config_toml")
    return None if toml is None else str(toml)


def read_attributes(path: str | Path) -> tuple[dict, dict, str | None, str]:
    """The summary a mesh file carries as attributes: ``(tables, geometry, config_toml, version)``, the first two
    as plain dicts (what ``bevelsweep info`` shows without rebuilding the tables)."""
    with h5py.File(path, "r") as f:
        toml = f.attrs.get("config_toml")
        return (dict(f["tables"].attrs), dict(f["geometry"].attrs), None if toml is None else str(toml),
                str(f.attrs.get("bevelsweep_version", "")))


def read_tables(path: str | Path) -> MeshTables:
    """Rebuild the :class:`MeshTables` stored in a mesh file."""
    with h5py.File(path, "r") as f:
        if f.attrs.get("kind") != "mesh":
            raise ValueError(f"{path}: not a mesh file (kind = {f.attrs.get('kind')!r})")
        t = f["tables"]
        a = dict(t.attrs)
        return MeshTables(
            breakpoints=t["breakpoints"][()], coef=np.ascontiguousarray(t["coef"][()]),
            contact_ratio=float(a["contact_ratio"]), double_zone_fraction=float(a["double_zone_fraction"]),
            base_pitch_mm=float(a["base_pitch_mm"]), k_mean_N_per_m=float(a["k_mean_N_per_m"]),
            k_min_N_per_m=float(a["k_min_N_per_m"]), k_max_N_per_m=float(a["k_max_N_per_m"]),
            slices=int(a["slices"]), pitch_phase=(float(f["drive"].attrs["pitch_phase"]),
                                                  float(f["back"].attrs["pitch_phase"])),
            mu=(float(f["drive"].attrs["mu"]), float(f["back"].attrs["mu"])),
            friction_signs=str(a.get("friction_signs", "as-printed")),  # files before the attribute: Eqs. B-1..B-8
            load_at_points={p: float(a[f"load_{p}"]) for p in "ABCD"},
        )

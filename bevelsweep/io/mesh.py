"""Mesh files (``kind = "mesh"``): the geometry, the mesh tables and the quantities on a phase grid.

Layout (see docs/hdf5.md)::

    /                 attrs: bevelsweep_version, kind = "mesh", config_toml (optional)
    /geometry         attrs: scalars of the pair; datasets along the slice axis
    /grid/phase       uniform mesh-phase grid (dimension scale "phase")
    /drive, /back     every quantity of MeshTables.QUANTITIES on the grid; /drive/k_slice_N_per_m
    /tables           breakpoints, coef (Chebyshev), attrs with the summary numbers
"""

import h5py
import numpy as np

from .. import __version__
from ..gear.geometry import BACK, DRIVE
from ..gear.loadshare import face_load
from ..gear.stiffness import QUADRATURE_POINTS, mesh_stiffness
from ..gear.tables import QUANTITIES, MeshTables
from .files import dataset, new_file
from .output import claim

GRID_POINTS = 1001  # phases of the fine grid, 0 and 1 included
_SIDES = {DRIVE: "drive", BACK: "back"}
_UNITS = {"k": "1 (k_mean_N_per_m)", "k1": "1 (k_mean_N_per_m)", "k2": "1 (k_mean_N_per_m)",
          "r_x": "1", "r_y": "1", "r_z": "1", "h": "1", "L1": "1", "L2": "1"}


def write_mesh(path, tables, geom, *, config_toml=None, quadrature_points=QUADRATURE_POINTS, overwrite=False,
               grid_points=GRID_POINTS, protect=()):
    """Write a mesh file, atomically; an existing bevelsweep file is replaced only with ``overwrite``, and a
    file that is not a bevelsweep file never is (:func:`bevelsweep.io.output.claim`)."""
    with claim(path, overwrite=overwrite, protect=protect), new_file(path) as f:
        f.attrs["bevelsweep_version"] = __version__
        f.attrs["kind"] = "mesh"
        if config_toml is not None:
            f.attrs["config_toml"] = config_toml
        _write_geometry(f.create_group("geometry"), geom)
        phase = np.linspace(0.0, 1.0, grid_points)
        grid = f.create_group("grid")
        ph = dataset(grid, "phase", phase, units="1 (mesh cycles)", description="mesh phase phi in [0, 1]")
        ph.make_scale("phase")
        for side, name in _SIDES.items():
            g = f.create_group(name)
            g.attrs["mu"] = tables.mu[side]
            g.attrs["pitch_phase"] = tables.pitch_phase[side]
            vals = tables.evaluate(side, phase)
            for q in QUANTITIES:
                dataset(g, q, np.asarray(vals[q]), units=_UNITS[q], scales=(ph,))
        ms = mesh_stiffness(geom, phase, DRIVE, quadrature_points=quadrature_points)
        ks = dataset(f["drive"], "k_slice_N_per_m", np.moveaxis(ms.k_slice, 0, 1), units="N/m", scales=(ph,),
                     description="stiffness of pair (entering, leaving) in each slice; axes phase, pair, slice")
        ks.dims[2].attach_scale(f["geometry/cone_distance_mm"])
        t = f.create_group("tables")
        t.attrs.update(
            quantities=list(QUANTITIES), sides=["drive", "back"], contact_ratio=tables.contact_ratio,
            double_zone_fraction=tables.double_zone_fraction, base_pitch_mm=tables.base_pitch_mm,
            k_mean_N_per_m=tables.k_mean_N_per_m, k_min_N_per_m=tables.k_min_N_per_m,
            k_max_N_per_m=tables.k_max_N_per_m, slices=tables.slices, friction_signs=tables.friction_signs,
            convention="numpy.polynomial.chebyshev; on segment s, x = 2 (phi - bp[s])/(bp[s+1] - bp[s]) - 1",
            **{f"load_{p}": v for p, v in tables.load_at_points.items()},
        )
        dataset(t, "breakpoints", tables.breakpoints, units="1 (mesh cycles)")
        dataset(t, "coef", tables.coef, units="as the quantity", description="axes side, segment, quantity, degree")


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
    ro = dataset(g, "cone_distance_mm", geom.cone_distance_mm, units="mm", description="R_o of slice centres")
    ro.make_scale("slice")
    for name, data, units in (
        ("module_mm", geom.module_mm, "mm"), ("slice_width_mm", geom.slice_width_mm, "mm"),
        ("base_pitch_mm", geom.base_pitch_mm, "mm"), ("J", face_load(geom), "1"),
        ("arm_ratio", geom.arm_ratio, "1"),
    ):
        dataset(g, name, np.asarray(data), units=units, scales=(ro,))
    for name in ("pitch_radius_mm", "base_radius_mm", "tip_radius_mm", "root_radius_mm"):
        d = dataset(g, name, getattr(geom, name), units="mm", description="axes (pinion, gear), slice")
        d.dims[1].attach_scale(ro)


def read_config_toml(path):
    """The resolved configuration text stored in a bevelsweep file (None if it holds none)."""
    with h5py.File(path, "r") as f:
        toml = f.attrs.get("config_toml")
    return None if toml is None else str(toml)


def read_attributes(path):
    """The summary a mesh file carries as attributes: ``(tables, geometry, config_toml, version)``, the first two
    as plain dicts (what ``bevelsweep info`` shows without rebuilding the tables)."""
    with h5py.File(path, "r") as f:
        toml = f.attrs.get("config_toml")
        return (dict(f["tables"].attrs), dict(f["geometry"].attrs), None if toml is None else str(toml),
                str(f.attrs.get("bevelsweep_version", "")))


def read_tables(path):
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

"""``bevelsweep mesh``: contact ratio, mesh stiffness and load sharing of the gear pair (paper §2).

Example::

    bevelsweep mesh                       # Table 1 pair, readable summary
    bevelsweep mesh --json                # one JSON object on stdout
    bevelsweep mesh -o mesh.h5 --plot figs
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import click

from .options import config_options, load

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    from ..config import GearConfig
    from ..gear.geometry import PairGeometry
    from ..gear.meshtables import MeshTables

_N_PER_MM_UM = 1e6  # N/m per N/(mm um) for each mm of face width


def summary(cfg_gear: GearConfig, tables: MeshTables, geom: PairGeometry) -> dict:
    """The numbers of the summary as a JSON-ready dict."""
    from ..gear.stiffness import COMPONENTS

    b = geom.face_width_mm
    comp = tables.component_means
    return {
        "contact_ratio": tables.contact_ratio,
        "double_zone_fraction": tables.double_zone_fraction,
        "single_zone_fraction": 1.0 - tables.double_zone_fraction,
        "base_pitch_mm": tables.base_pitch_mm,
        "k_mean_N_per_m": tables.k_mean_N_per_m,
        "k_min_N_per_m": tables.k_min_N_per_m,
        "k_max_N_per_m": tables.k_max_N_per_m,
        "k_mean_N_per_mm_um": tables.k_mean_N_per_m / (b * _N_PER_MM_UM),
        "k_min_N_per_mm_um": tables.k_min_N_per_m / (b * _N_PER_MM_UM),
        "k_max_N_per_mm_um": tables.k_max_N_per_m / (b * _N_PER_MM_UM),
        "components_N_per_m": {c: comp[c][0] for c in COMPONENTS},
        "components_deflection_share": {c: comp[c][1] for c in COMPONENTS},
        "load_share": tables.load_at_points,
        "pitch_phase": {"drive": tables.pitch_phase[0], "back": tables.pitch_phase[1]},
        "mu": {"drive": tables.mu[0], "back": tables.mu[1]},
        "friction_signs": tables.friction_signs,
        "slices": tables.slices,
        "pitch_angle_deg": [float(v) for v in geom.pitch_angle * 180.0 / 3.141592653589793],
        "outer_cone_distance_mm": geom.outer_cone_distance_mm,
        "virtual_teeth": [float(v) for v in geom.virtual_teeth],
    }


def _text(s, cfg_gear):
    from ..gear.stiffness import COMPONENTS

    zp, zg = cfg_gear.teeth
    lines = [
        f"straight bevel pair {zp}/{zg}, m = {cfg_gear.module_mm:g} mm, b = {cfg_gear.face_width_mm:g} mm, "
        f"delta = {s['pitch_angle_deg'][0]:.4f}/{s['pitch_angle_deg'][1]:.4f} deg, "
        f"R_e = {s['outer_cone_distance_mm']:.3f} mm, {s['slices']} slices",
        f"  virtual teeth         {s['virtual_teeth'][0]:.3f} / {s['virtual_teeth'][1]:.3f}",
        f"  contact ratio         {s['contact_ratio']:.4f}",
        f"  zones (of a cycle)    double {s['double_zone_fraction']:.4f}, single {s['single_zone_fraction']:.4f}",
        f"  base pitch            {s['base_pitch_mm']:.4f} mm (mean slice)",
        "  mesh stiffness        N/m          N/(mm.um) of face width",
    ]
    for key, label in (("mean", "k_av"), ("min", "k_min"), ("max", "k_max")):
        lines.append(f"    {label:<20}{s[f'k_{key}_N_per_m']:.4e}   {s[f'k_{key}_N_per_mm_um']:.3f}")
    lines.append("  components (drive side, cycle mean): stiffness of the component alone, share of deflection")
    for c in COMPONENTS:
        lines.append(f"    {c:<20}{s['components_N_per_m'][c]:.4e} N/m  {100 * s['components_deflection_share'][c]:5.1f} %")
    L = s["load_share"]
    lines.append(f"  load share            A {L['A']:.4f}  B {L['B']:.4f} (entering pair), "
                 f"C {L['C']:.4f}  D {L['D']:.4f} (leaving pair), 1 in the single zone")
    p, mu = s["pitch_phase"], s["mu"]
    lines.append(f"  friction reversal     phase {p['drive']:.4f} (drive, mu_d = {mu['drive']:g}), "
                 f"{p['back']:.4f} (back, mu_k = {mu['back']:g}); friction signs {s['friction_signs']}")
    return "\n".join(lines)


def run(cfg_gear: GearConfig, *, mu_d: float, mu_k: float, friction: bool, friction_signs: str = "consistent",
        output: Path | None = None, plot_dir: Path | None = None, as_json: bool = False,
        echo: Callable[[str], None] = print, config_toml: str | None = None, overwrite: bool = False,
        protect: Sequence[Path | None] = ()) -> None:
    """Build the mesh tables of ``cfg_gear``; print a summary, optionally write HDF5 and PNGs.

    Parameters
    ----------
    cfg_gear : GearConfig
    mu_d, mu_k : float, friction coefficients (drive, back side)
    friction : bool, include the friction terms of r and h
    friction_signs : str, reading of the friction signs (``[model] friction_signs``)
    output : path, optional, HDF5 mesh file (layout in docs/hdf5.md)
    plot_dir : path, optional, directory for the PNG figures
    as_json : bool, print one JSON object instead of the readable summary
    echo : callable, receives each printed string
    config_toml : str, optional, stored in the file's ``config_toml`` attribute
    overwrite : bool, replace an existing bevelsweep file at ``output`` (never another file)
    protect : paths ``output`` must not be (the configuration file)
    """
    from contextlib import nullcontext

    from ..io.output import claim

    with nullcontext() if output is None else claim(output, overwrite=overwrite, protect=protect):
        _run(cfg_gear, mu_d=mu_d, mu_k=mu_k, friction=friction, friction_signs=friction_signs, output=output,
             plot_dir=plot_dir, as_json=as_json, echo=echo, config_toml=config_toml, overwrite=overwrite)


def _run(cfg_gear, *, mu_d, mu_k, friction, friction_signs, output, plot_dir, as_json, echo, config_toml,
         overwrite):
    from ..gear.geometry import pair_geometry
    from ..gear.tables import build_tables

    tables = build_tables(cfg_gear, mu_d=mu_d, mu_k=mu_k, friction=friction, friction_signs=friction_signs)
    geom = pair_geometry(cfg_gear)
    s = summary(cfg_gear, tables, geom)
    if output is not None:
        from ..io.mesh import write_mesh

        write_mesh(output, tables, geom, config_toml=config_toml,
                   quadrature_points=cfg_gear.quadrature_points, overwrite=overwrite)
    plots = []
    if plot_dir is not None:
        from ..plotting.mesh import write_mesh_plots

        plots = write_mesh_plots(geom, tables, plot_dir, quadrature_points=cfg_gear.quadrature_points)
    if as_json:
        if output is not None:
            s["output"] = str(output)
        if plots:
            s["plots"] = [str(p) for p in plots]
        echo(json.dumps(s))
        return
    echo(_text(s, cfg_gear))
    if output is not None:
        echo(f"  wrote {output}")
    for p in plots:
        echo(f"  wrote {p}")


@click.command("mesh")
@config_options
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="Write the mesh tables and the geometry to this HDF5 file.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write PNG figures of k(φ), its components and L(φ) into DIR.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of the summary.")
@click.option("--overwrite", is_flag=True, help="Replace an existing bevelsweep file at -o (never another file).")
def command(config: Path | None, overrides: tuple[str, ...], output: Path | None, plot_dir: Path | None, as_json: bool,
            overwrite: bool) -> None:
    """Mesh stiffness k(t) and load sharing L(t) of the gear pair (paper §2).

    \b
    Example:
      bevelsweep mesh configs/paper.toml --plot figures/ -o mesh.h5
      bevelsweep mesh --set gear.slices=40 --json
    """
    cfg = load(config, overrides)
    run(cfg.gear, mu_d=cfg.parameters.mu_d, mu_k=cfg.parameters.mu_k, friction=cfg.model.friction,
        friction_signs=cfg.model.friction_signs, output=output, plot_dir=plot_dir, as_json=as_json,
        config_toml=cfg.to_toml(), echo=click.echo, overwrite=overwrite, protect=(config,))

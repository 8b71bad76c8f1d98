"""``bevelsweep units``: the conversion table between the physical and the dimensionless inputs of a config.

Example::

    bevelsweep units configs/physical.toml
    bevelsweep units configs/physical.toml --json
    bevelsweep units --set physical.speed_rpm=3000      # what 3000 rpm is for the Table 1 pair
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING

import click

from .options import config_options, load

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path
    from ..config import Config


def _num(v, digits=5):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (list, tuple)):
        if len(set(v)) == 1:
            return _num(v[0], digits)
        return "[" + ", ".join(_num(x, digits) for x in v) + "]"
    return f"{v:.{digits}g}"


def text_lines(report: dict, source: str) -> list[str]:
    """The readable form of :func:`bevelsweep.gear.physical.units_report`."""
    s = report["scales"]
    m = report["mesh"]
    lines = [f"conversion table of {source}", "  scales (docs/model.md §13)"]
    rows = [
        ("base radii R_bp, R_bg", f"{_num(s['base_radius_mm'])} mm (real, at the mean cone distance)"),
        ("inertias I_p, I_g", f"{_num(s['inertia_kg_m2'])} kg m^2 ({s['inertia_source']})"),
        ("masses m_p, m_g", f"{_num(s['mass_kg'])} kg ({s['mass_source']}; "
                            f"{'set rho_p, rho_g' if s['masses_used'] else 'not used: rho from [parameters]'})"),
        ("equivalent mass m_e", f"{_num(s['equivalent_mass_kg'])} kg"),
        ("mean mesh stiffness k_av", f"{_num(s['k_av_N_per_m'])} N/m ({s['k_av_source']})"),
        ("natural frequency omega_n", f"{_num(s['omega_n_rad_per_s'])} rad/s = {_num(s['natural_frequency_Hz'])} Hz"),
        ("length unit b", f"{_num(s['length_scale_um'])} um ({s['length_scale_source']})"),
        ("force unit m_e b omega_n^2", f"{_num(s['force_scale_N'])} N"),
        ("mesh frequency f_h", f"{_num(s['mesh_frequency_Hz'])} Hz"),
        ("mean mesh force", f"{_num(s['mean_mesh_force_N'])} N, static deflection "
                                     f"{_num(s['static_deflection_um'])} um"),
    ]
    lines += [f"    {name:<28}{value}" for name, value in rows]
    lines.append(f"  {'quantity':<32}{'physical':<30}{'dimensionless':<34}from")
    for q in report["quantities"]:
        phys = f"{_num(q['physical'])} {q['unit']}"
        dim = f"{q['parameter']} = {_num(q['dimensionless'])}"
        lines.append(f"    {q['quantity']:<30}{phys:<30}{dim:<34}{q['source']}")
    lines.append(f"  mesh model: {m['stiffness']} stiffness: {m['contact']}")
    if "table_file" in m:
        jumps = ", ".join(f"{j:.6g}" for j in m["jumps"]) or "none"
        lines.append(f"    table {m['table_file']}: jumps at {jumps}; fit residual {m['fit_residual_over_k_av']:.2g} of "
                     f"k_av; k from {_num(m['k_min_N_per_m'])} to {_num(m['k_max_N_per_m'])} N/m")
    if "te_harmonics" in m:
        lines.append(f"  transmission error: table, {m['te_harmonics']} harmonics, amplitude "
                     f"{_num(m['te_amplitude_um'])} um, fit residual {_num(m['te_fit_residual_rms_um'], 3)} um RMS")
    else:
        lines.append("  transmission error: epsilon cos(omega t)")
    if "iso6336" in report:
        lines += iso_lines(report["iso6336"])
    return lines


def iso_lines(iso: dict) -> list[str]:
    """The ISO 6336-1 resonance ranges of :func:`bevelsweep.gear.iso6336.regimes_report` (docs/model.md)."""
    load = iso["load_per_width_N_per_mm"]
    lines = [f"  ISO 6336-1 resonance ranges (Method B): c_gamma_alpha = {_num(iso['c_gamma_alpha_N_per_mm_um'])} "
             f"N/(mm um), m_red = {_num(iso['m_red_kg_per_mm'])} kg/mm, n_E1 = {_num(iso['n_E1_rpm'])} rpm, N_S = "
             f"{iso['N_S']:.4f} ({'F_t/b = ' + _num(load, 4) + ' N/mm' if load is not None else 'load not known'})"]
    for r in iso["ranges"]:
        hi_n, hi_rpm, hi_w = (("inf",) * 3 if r["N"][1] is None else
                              (f"{r['N'][1]:.4g}", _num(r["rpm"][1]), f"{r['omega'][1]:.4g}"))
        lines.append(f"    {r['range']:<16}N {r['N'][0]:>6.4g} to {hi_n:<8}{_num(r['rpm'][0]):>8} to {hi_rpm:<8} rpm"
                     f"  (omega {r['omega'][0]:.4g} to {hi_w})")
    if iso["operating_N"] is not None:
        lines.append(f"    operating speed: N = {iso['operating_N']:.4f}, {iso['operating_range']} range")
    return lines


def units(cfg: Config, *, as_json: bool = False, echo: Callable[[str], None] = print) -> dict:
    """Print the conversion table of ``cfg`` (:func:`bevelsweep.gear.physical.units_report`).

    Returns
    -------
    dict, the report
    """
    from ..gear.iso6336 import regimes_report
    from ..gear.physical import units_report

    report = units_report(cfg)
    report["iso6336"] = regimes_report(cfg)
    if as_json:
        echo(json.dumps(report))
    else:
        for line in text_lines(report, cfg.source):
            echo(line)
    return report


@click.command("units")
@config_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout instead of the table.")
def command(config: Path | None, overrides: tuple[str, ...], as_json: bool) -> None:
    """The physical inputs, the scales derived from them and the dimensionless values they map to (paper §3.1).

    For every dynamics input: its physical value, its dimensionless value and where it was given ([physical] or
    [parameters]); the equivalent mass, k_av, omega_n (rad/s and Hz), the length and force units, the mesh frequency;
    and what the stiffness model assumes about load sharing and friction.

    \b
    Example:
      bevelsweep units configs/physical.toml
      bevelsweep units --set physical.speed_rpm=3000 --json
    """
    units(load(config, overrides), as_json=as_json, echo=click.echo)


__all__ = ["units", "text_lines", "command"]

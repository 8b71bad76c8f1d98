"""Mesh plots in the manner of the paper's Figs. 4, 6, 7 and 8 (matplotlib, Agg).

Each ``plot_*`` function draws on ``ax`` (a new axes when None) and returns its artists;
:func:`write_mesh_plots` computes the data and writes the PNG files.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..gear.geometry import DRIVE  # noqa: E402
from ..gear.loadshare import face_load, inverse_unitary_potential, load_shares  # noqa: E402
from ..gear.stiffness import QUADRATURE_POINTS, mesh_stiffness  # noqa: E402

_POINTS = 600  # samples along one mesh cycle / along the path of contact


def _ax(ax, projection=None):
    if ax is None:
        ax = plt.figure().add_subplot(projection=projection)
    return ax


def path_profile(geom, *, quadrature_points=QUADRATURE_POINTS, points=_POINTS):
    """The mesh seen by one tooth pair travelling A -> D on the drive side.

    Returns a dict: ``u`` (base pitches from A), ``s_mm`` (mm along the mean slice's path),
    ``k_slice`` (N, points) mesh stiffness of each slice at that instant, N/m, ``L`` load share of
    the travelling pair, ``v`` its inverse unitary potential (N/m), ``J`` (N,).
    """
    eps = geom.contact_ratio
    u = np.linspace(0.0, eps - 1e-9, points)  # D itself closes the contact
    phi = np.where(u < 1.0, u, u - 1.0)
    pair = (u >= 1.0).astype(int)
    ms = mesh_stiffness(geom, phi, DRIVE, quadrature_points=quadrature_points)
    cols = np.arange(points)
    L = load_shares(ms)[pair, cols]
    v = inverse_unitary_potential(ms)[pair, cols]
    mid = geom.slices // 2
    return {"u": u, "s_mm": u * geom.base_pitch_mm[mid], "k_slice": ms.k_slice.sum(axis=0).T,
            "L": L, "v": v, "J": face_load(geom), "pb_mm": geom.base_pitch_mm[mid]}


def _mark_points(ax, geom, pb_mm):
    eps = geom.contact_ratio
    for name, u in (("A", 0.0), ("B", eps - 1.0), ("P", geom.pitch_u), ("C", 1.0), ("D", eps)):
        ax.axvline(u * pb_mm, color="0.6", lw=0.7, ls=":")
        ax.text(u * pb_mm, 1.01, name, transform=ax.get_xaxis_transform(), ha="center", va="bottom")


def plot_stiffness_cycle(tables, *, ax=None):
    """k over one mesh cycle: total and per pair (drive side), in 1e8 N/m (Fig. 7)."""
    ax = _ax(ax)
    phi = np.linspace(0.0, 1.0, _POINTS)
    phi = np.sort(np.r_[phi, tables.breakpoints - 1e-9, tables.breakpoints + 1e-9].clip(0, 1))
    v = tables.evaluate(DRIVE, phi)
    scale = tables.k_mean_N_per_m / 1e8
    lines = [ax.plot(phi, v["k"] * scale, "k-", lw=1.8, label="total k(τ)")[0],
             ax.plot(phi, np.where(v["k1"] > 0, v["k1"], np.nan) * scale, "C0--", label="entering pair")[0],
             ax.plot(phi, np.where(v["k2"] > 0, v["k2"], np.nan) * scale, "C3-.", label="leaving pair")[0]]
    ax.axhline(scale, color="0.5", lw=0.8, ls=":", label=f"k_av = {tables.k_mean_N_per_m:.3e} N/m")
    ax.axvspan(0.0, tables.double_zone_fraction, color="C2", alpha=0.08, label="double-pair zone")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, None)
    ax.set_xlabel("mesh phase φ = t/T₀ (cycles)")
    ax.set_ylabel("mesh stiffness (10⁸ N/m)")
    ax.set_title("Mesh stiffness over one mesh cycle (drive side)")
    ax.legend(loc="lower right", fontsize=8)
    return lines


def _width_axis(geom):
    return geom.cone_distance_mm - (geom.outer_cone_distance_mm - geom.face_width_mm)


def plot_surface_map(x, y, z, *, ax=None, xlabel, ylabel, zlabel, title, surface=False):
    """Nephogram (``surface=False``) or 3-D surface of ``z[y, x]``."""
    if surface:
        ax = _ax(ax, "3d")
        X, Y = np.meshgrid(x, y)
        art = ax.plot_surface(X, Y, z, cmap="viridis", linewidth=0, antialiased=True)
        ax.set_zlabel(zlabel, labelpad=8)
    else:
        ax = _ax(ax)
        art = ax.pcolormesh(x, y, z, shading="auto", cmap="viridis")
        ax.figure.colorbar(art, ax=ax, label=zlabel)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, pad=16)
    return art


def plot_load_profile(geom, prof, *, axes=None):
    """Inverse unitary potential and load share of a pair along the working depth (Fig. 4)."""
    if axes is None:
        _, axes = plt.subplots(2, 1, sharex=True)
    s, pb = prof["s_mm"], prof["pb_mm"]
    a = axes[0].plot(s, prof["v"] / 1e8, "C0-")
    axes[0].set_ylabel("inverse unitary\npotential (10⁸ N/m)")
    axes[0].set_title("Load sharing along the path of contact (drive side)", pad=16)
    b = axes[1].plot(s, prof["L"], "C3-")
    axes[1].set_ylim(0, 1.05)
    axes[1].set_ylabel("load share L")
    axes[1].set_xlabel("position along the path of contact, mean slice (mm from A)")
    for ax in axes:
        _mark_points(ax, geom, pb)
        ax.grid(alpha=0.3)
    return a + b


def write_mesh_plots(geom, tables, plot_dir, *, quadrature_points=QUADRATURE_POINTS):
    """Write the mesh PNGs into ``plot_dir`` (created if needed); returns the paths."""
    out = Path(plot_dir)
    out.mkdir(parents=True, exist_ok=True)
    prof = path_profile(geom, quadrature_points=quadrature_points)
    width = _width_axis(geom)
    k_unit = prof["k_slice"] / geom.slice_width_mm[:, None] * 1e-6  # (N/m)/mm -> N/(mm um)
    load = prof["L"][None, :] * prof["J"][:, None] * geom.slices  # relative to a uniform spread
    paths = []

    fig, ax = plt.subplots(figsize=(7, 4.2))
    plot_stiffness_cycle(tables, ax=ax)
    paths.append(_save(fig, out / "mesh_stiffness_cycle.png"))

    xl, yl = "position along the path of contact (mm from A)", "face width (mm from small end)"
    for name, z, zl, title in (
        ("mesh_stiffness_surface.png", k_unit, "k per unit width (N/(mm·µm))", "Mesh stiffness per slice"),
        ("load_surface.png", load, "L·J_o·N (1 = uniform)", "Load distribution over the tooth"),
    ):
        fig = plt.figure(figsize=(13, 4.8))
        ax1 = fig.add_subplot(1, 2, 1)
        plot_surface_map(prof["s_mm"], width, z, ax=ax1, xlabel=xl, ylabel=yl, zlabel=zl,
                         title=f"{title}: nephogram")
        _mark_points(ax1, geom, prof["pb_mm"])
        ax2 = fig.add_subplot(1, 2, 2, projection="3d")
        plot_surface_map(prof["s_mm"], width, z, ax=ax2, xlabel="path (mm)", ylabel="width (mm)",
                         zlabel=zl, title=f"{title}: surface", surface=True)
        paths.append(_save(fig, out / name))

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    plot_load_profile(geom, prof, axes=axes)
    paths.append(_save(fig, out / "load_share_profile.png"))
    return paths


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

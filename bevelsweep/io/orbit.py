"""Orbit files (``kind = "orbit"``): the sweep layout with one row, plus ``/trajectory``, the dense samples."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..config import STATE_NAMES
from ..gear.tables import pair_loads
from .files import dataset, new_file
from .output import claim, config_file
from .layout import create_layout, label_axes, point_rows, put_rows, names_scale

if TYPE_CHECKING:
    from ..analysis.result import PointResult
    from ..config import Config
    from ..gear.tables import MeshTables


def write_orbit(path: str | Path, cfg: Config, result: PointResult, *, value: float, tables: MeshTables,
                overwrite: bool = False) -> None:
    """Write the orbit file of one point: the sweep layout with one row, plus ``/trajectory``.

    An existing bevelsweep file is replaced only with ``overwrite``; a file that is not a bevelsweep file
    never is (:func:`bevelsweep.io.output.claim`).

    Parameters
    ----------
    path : path
    cfg : Config, the point
    result : PointResult, from ``simulate_point(cfg, trajectory=True)``
    value : float, the value of ``[sweep] parameter`` at the point
    tables : MeshTables, the tables of the point (for the load shares L1, L2)
    overwrite : bool, replace an existing bevelsweep file
    """
    path = Path(path)
    with claim(path, overwrite=overwrite, protect=(config_file(cfg),)), new_file(path) as f:
        create_layout(f, kind="orbit", config_toml=cfg.to_toml(), parameter=cfg.sweep.parameter,
                       values=[value], direction=None, chunk_start=[0], chunk_stop=[1],
                       store_history=cfg.output.store_lyapunov_history)
        put_rows(f, 0, point_rows(0, [result], [cfg.parameters.omega], cfg.output.store_lyapunov_history))
        f["chunks/done"][0] = True
        f["chunks"].attrs["complete"] = True
        _write_trajectory(f.create_group("trajectory"), result.trajectory, cfg.parameters.omega, tables)
        label_axes(f)


def _write_trajectory(g, traj, omega, tables):
    g.attrs["description"] = "dense samples of the recorded periods"
    t = np.asarray(traj.get("t", np.zeros(0)), dtype=np.float64)
    state = np.asarray(traj.get("state", np.zeros((0, len(STATE_NAMES)))), dtype=np.float64)
    F_m = np.asarray(traj.get("F_m", np.zeros(0)), dtype=np.float64)
    contact = np.asarray(traj.get("contact", np.zeros(0)), dtype=np.int8)
    L1, L2 = pair_loads(tables, t, contact, omega) if t.size else (np.zeros(0), np.zeros(0))
    ts = dataset(g, "t", t, units="1", description="sample times in dimensionless time (ω_n t), from the start of "
                                                 "the run")
    ts.make_scale("t")
    st = dataset(g, "state", state, units="1", description="full state; columns in attr columns")
    st.attrs["columns"] = list(STATE_NAMES)
    st.dims[1].attach_scale(names_scale(g))
    data = [st,
            dataset(g, "F_m", F_m, units="1", description="total normal mesh force F_m"),
            dataset(g, "contact", contact, units="1",
                     description="contact state: +1 drive side, -1 back side, 0 no force"),
            dataset(g, "L1", L1, units="1", description="load share of the entering pair (tables at the phase)"),
            dataset(g, "L2", L2, units="1", description="load share of the leaving pair"),
            dataset(g, "F1", L1 * F_m, units="1", description="normal force of the entering pair, L1 F_m"),
            dataset(g, "F2", L2 * F_m, units="1", description="normal force of the leaving pair, L2 F_m")]
    for d in data:
        d.dims[0].attach_scale(ts)

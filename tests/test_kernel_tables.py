"""The kernel's piecewise copy of the mesh tables against the master tables."""

import numpy as np

from bevelsweep.config import load_config
from bevelsweep.dynamics.model import NQ_KERNEL, table_eval
from bevelsweep.analysis.point import mesh_tables
from bevelsweep.dynamics.kernel_tables import kernel_tables

NAMES = ("k", "r_x", "r_y", "r_z", "h")


def test_kernel_tables_reproduce_the_master_tables():
    tables = mesh_tables(load_config(None))
    coef = kernel_tables(tables)
    bp = tables.breakpoints
    out = np.zeros(16)
    rng = np.random.default_rng(1)
    # random phases, plus both ends of every segment and of every piece
    edges = [bp[s] + (bp[s + 1] - bp[s]) * np.linspace(0, 1, coef.shape[2] + 1) for s in range(bp.size - 1)]
    for side in (0, 1):
        worst = 0.0
        for seg in range(bp.size - 1):
            phis = np.concatenate([rng.uniform(bp[seg], bp[seg + 1], 300), edges[seg]])
            phis = np.clip(phis, bp[seg], np.nextafter(bp[seg + 1], 0))
            ref = tables.evaluate(side, phis)
            for i, ph in enumerate(phis):
                table_eval(coef, bp, side, seg, ph, NQ_KERNEL, out)
                worst = max(worst, max(abs(out[q] - ref[n][i]) for q, n in enumerate(NAMES)))
                table_eval(coef, bp, side, seg, ph, 1, out)  # the stiffness alone, as the event scan reads it
                worst = max(worst, abs(out[0] - ref["k"][i]))
        assert worst < 1e-12


def test_stiffness_bounds_hold_on_every_segment():
    from bevelsweep.dynamics.kernel_tables import stiffness_bounds

    tables = mesh_tables(load_config(None))
    bp = tables.breakpoints
    bounds = stiffness_bounds(bp, kernel_tables(tables))
    for side in (0, 1):
        for seg in range(bp.size - 1):
            phi = np.linspace(bp[seg], bp[seg + 1], 2001)[1:-1]
            k = tables.evaluate(side, phi)["k"]
            slope = np.abs(np.diff(k) / np.diff(phi))
            assert np.max(np.abs(k)) <= bounds[side, seg, 0]
            assert np.max(slope) <= bounds[side, seg, 1]
            assert bounds[side, seg, 0] < 3 * np.max(np.abs(k))  # and not uselessly loose

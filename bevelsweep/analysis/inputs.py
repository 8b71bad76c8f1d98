"""A point's inputs in the kernel's layout: its parameter vector, its tables, its moving state variables.

numpy only (the layout comes from :mod:`bevelsweep.dynamics.layout`): a sweep's main process packs
and checks the inputs of its points with these, and never loads numba, which only its workers need.
:class:`~bevelsweep.analysis.trajectory.Trajectory` hands them to the kernel.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import layout as md
from ..dynamics.kernel_tables import KernelTables
from ..gear.coupling import coupling_vector
from ..gear.physical import resolve, te_coefficients
from ..gear.tables import model_key, tables_for_key

if TYPE_CHECKING:
    from ..config import Config
    from ..gear.meshtables import MeshTables

N_STATE = md.N_STATE
TORSIONAL_COLUMNS = (md.IX, md.IV)


# --- set-up: config -> kernel arrays -----------------------------------------------------------

def mesh_tables(cfg: Config) -> MeshTables:
    """The master mesh tables of the model of ``cfg`` (built once per gear pair and cached by content)."""
    return tables_for_key(model_key(cfg))


@lru_cache(maxsize=8)
def _kernel_tables_cached(key):
    return KernelTables.from_mesh(tables_for_key(key))


def model_tables(cfg: Config) -> KernelTables:
    """The kernel's tables of the model of ``cfg`` (:class:`KernelTables`, cached by content)."""
    return _kernel_tables_cached(model_key(cfg))


def pack_params(cfg: Config) -> np.ndarray:
    """The kernel's parameter vector (layout in :mod:`bevelsweep.dynamics.layout`).

    The config is resolved first (:func:`bevelsweep.gear.physical.resolve`: physical inputs mapped onto
    [parameters]); a tabulated transmission error adds its harmonics after ``N_PARAMS``.
    """
    cfg = resolve(cfg)
    par = cfg.parameters
    te = te_coefficients(cfg)
    p = np.zeros(md.N_PARAMS + te.size)
    p[md.P_OMEGA] = par.omega
    p[md.P_F] = par.F
    p[md.P_EPS] = par.epsilon
    p[md.P_ZETA] = par.zeta
    p[md.P_D] = par.D
    p[md.P_DB] = par.d
    p[md.P_ZB:md.P_ZB + md.N_BEARINGS] = tuple(par.zeta_p) + tuple(par.zeta_g)
    p[md.P_KB:md.P_KB + md.N_BEARINGS] = tuple(par.k_p) + tuple(par.k_g)
    p[md.P_C:md.P_C + md.N_BEARINGS] = coupling_vector(cfg.gear, cfg.model.coupling)
    if cfg.model.stiffness == "harmonic":
        p[md.P_KAPPA] = cfg.model.stiffness_amplitude
    p[md.P_TORSIONAL] = 1.0 if cfg.model.dofs == "torsional" else 0.0
    p[md.P_RHO_P] = par.rho_p
    p[md.P_RHO_G] = par.rho_g
    p[md.P_NH] = te.shape[0]
    p[md.P_TE:] = te.ravel()
    return p


def active_columns(cfg: Config) -> tuple[int, ...]:
    """State variables that move in the model of ``cfg``."""
    if cfg.model.dofs == "torsional":
        return TORSIONAL_COLUMNS
    return tuple(range(N_STATE))


def unit_tangent(cfg: Config) -> np.ndarray:
    """The initial tangent vector: equal weights on the active state variables, unit length."""
    v = np.zeros(N_STATE)
    cols = list(active_columns(cfg))
    v[cols] = 1.0 / math.sqrt(len(cols))
    return v


__all__ = ["mesh_tables", "model_tables", "pack_params", "active_columns", "unit_tangent", "N_STATE",
           "TORSIONAL_COLUMNS"]

"""The straight bevel gear pair (paper §2): geometry, mesh stiffness, load sharing, mesh tables.

numpy only; nothing here imports h5py, matplotlib, click, tqdm or joblib.
"""

from .geometry import BACK, DRIVE, PairGeometry, pair_geometry, spur_geometry
from .loadshare import face_load, load_shares
from .stiffness import COMPONENTS, MeshStiffness, mean_stiffness, mesh_stiffness
from .meshtables import QUANTITIES, MeshTables
from .tables import build_tables, lumped_tables, mesh_state

__all__ = [
    "BACK", "COMPONENTS", "DRIVE", "QUANTITIES", "MeshStiffness", "MeshTables", "PairGeometry",
    "build_tables", "face_load", "load_shares", "lumped_tables", "mean_stiffness", "mesh_state",
    "mesh_stiffness", "pair_geometry", "spur_geometry",
]

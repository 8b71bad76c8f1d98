"""Load distribution between tooth pairs and along the face width (paper §2.2, Eqs. 5-13).

Description
-----------
The unitary potential of pair ``i`` in slice ``o`` is the strain energy per unit squared load of
bending, axial compression and shear of both teeth (Eqs. 6-9); with ``U = F^2/(2k)`` it is half
the corresponding compliance, so the inverse unitary potential is (up to the common factor 2)::

    v_io = 1 / (c_b,io + c_a,io + c_s,io)         (pinion + gear tooth, Eq. 10)
    L_i  = sum_o v_io / sum_i sum_o v_io           (pairs in contact, Eq. 11)

so ``L_1 + L_2 = 1`` in the double zone and ``L = 1`` in the single zone.  Hertz and fillet
foundation terms are not part of the paper's unitary potential and are left out here as well.

Along the face width the load per slice grows linearly with the slice base radius (Eq. 13),
read as normalised::

    J_o = R_bpo / sum_o R_bpo,    sum_o J_o = 1.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .geometry import PINION
from .stiffness import COMPONENTS

if TYPE_CHECKING:
    from .geometry import PairGeometry
    from .stiffness import MeshStiffness

_POTENTIAL = [COMPONENTS.index(c) for c in ("bending", "axial", "shear")]  # terms of Eqs. 6-8


def face_load(geom: PairGeometry) -> np.ndarray:
    """Slice load weights J_o (Eq. 13), shape (N,), summing to 1."""
    rb = geom.base_radius_mm[PINION]
    return rb / rb.sum()


def inverse_unitary_potential(ms: MeshStiffness) -> np.ndarray:
    """Inverse unitary potential of each pair summed over the slices, N/m, shape (2, P).

    ``ms`` is a :class:`bevelsweep.gear.stiffness.MeshStiffness`; pairs out of contact give 0.
    """
    c = ms.compliance[_POTENTIAL].sum(axis=0)
    return np.where(ms.contact, (1.0 / c).sum(axis=-1), 0.0)


def load_shares(ms: MeshStiffness) -> np.ndarray:
    """Load share L_i of each pair (Eq. 11), shape (2, P): pair 0 entering, pair 1 leaving."""
    v = inverse_unitary_potential(ms)
    return v / v.sum(axis=0)

"""The kinematic coupling vector of the x_n equation: gear kinematics (numpy).

x_n is the relative displacement of the teeth along the line of action; its equation of motion
(paper Eq. 43) holds the bearing accelerations through c · q̈ with q = (x_p, y_p, z_p, x_g, y_g, z_g).
docs/model.md §5 states both readings.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .geometry import pitch_angles

if TYPE_CHECKING:
    from typing import Any

READINGS = ("consistent", "as-printed")  # [model] coupling


def coupling_vector(gear: Any, reading: str) -> np.ndarray:
    """Kinematic coupling c on q = (x_p, y_p, z_p, x_g, y_g, z_g) (docs/model.md §5).

    ``"consistent"``: x_n is the projection of the motion on the line of action along which
    F_m acts, c = (−a_x, a_y, −a_z, a_x, −a_y, a_z), a = (sin α cos δ_g, sin α sin δ_g, cos α).
    ``"as-printed"``: paper Eq. 1 with its printed a1..a6, c = (a1, a3, −a5, −a2, −a4, a6).

    Parameters
    ----------
    gear : GearConfig-like (pressure_angle_deg, teeth, shaft_angle_deg)
    reading : one of :data:`READINGS`

    Returns
    -------
    ndarray, shape (6,)
    """
    alpha = math.radians(gear.pressure_angle_deg)
    dp, dg = pitch_angles(gear.teeth, math.radians(gear.shaft_angle_deg))
    sa, ca = math.sin(alpha), math.cos(alpha)
    if reading == "consistent":
        ax, ay, az = sa * math.cos(dg), sa * math.sin(dg), ca
        return np.array([-ax, ay, -az, ax, -ay, az])
    if reading == "as-printed":
        a1, a2 = math.cos(dp) * sa, math.cos(dg) * sa
        a3, a4 = math.sin(dp) * sa, math.sin(dg) * sa
        a5, a6 = math.cos(dp) * sa, math.cos(dg) * sa
        return np.array([a1, a3, -a5, -a2, -a4, a6])
    raise ValueError(f"unknown coupling reading {reading!r}")

"""Load sharing between the pairs (Eqs. 9-11) and along the face width (Eq. 13)."""

import numpy as np
import pytest

from bevelsweep.gear.geometry import BACK, DRIVE, pair_geometry
from bevelsweep.gear.loadshare import face_load, inverse_unitary_potential, load_shares
from bevelsweep.gear.stiffness import mesh_stiffness
from helpers import gear


@pytest.mark.parametrize("side", [DRIVE, BACK])
def test_shares_sum_to_one_and_single_zone_is_one(side):
    g = pair_geometry(gear())
    dz = g.double_zone_fraction
    phi = np.linspace(0, 1, 501)[:-1]
    L = load_shares(mesh_stiffness(g, phi, side))
    assert np.allclose(L.sum(axis=0), 1.0, atol=1e-14)
    single = phi >= dz
    assert np.all(L[0, single] == 1.0) and np.all(L[1, single] == 0.0)
    assert np.all((L[:, ~single] > 0.2) & (L[:, ~single] < 0.8))


def test_share_is_the_ratio_of_inverse_unitary_potentials():
    g = pair_geometry(gear())
    ms = mesh_stiffness(g, [0.1])
    v = inverse_unitary_potential(ms)
    idx = [1, 2, 3]  # bending, shear, axial of both teeth, each slice
    direct = (1 / ms.compliance[idx].sum(axis=0)).sum(axis=-1)
    assert np.allclose(v, direct)
    assert load_shares(ms)[0, 0] == pytest.approx(v[0, 0] / v[:, 0].sum())


def test_pair_near_the_pinion_root_takes_less_load():
    """At A the entering pair touches the pinion near its root, where the pair is more compliant."""
    g = pair_geometry(gear())
    L = load_shares(mesh_stiffness(g, [0.0], state_phi=[0.1]))
    assert L[0, 0] < 0.5 < L[1, 0]


def test_face_load():
    g = pair_geometry(gear(slices=13))
    J = face_load(g)
    assert J.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.all(np.diff(J) > 0)  # grows toward the large end
    assert np.allclose(J / J[0], g.cone_distance_mm / g.cone_distance_mm[0])  # linear in R_bpo

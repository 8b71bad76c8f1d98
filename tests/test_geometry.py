"""Geometry of the virtual spur gears: contact ratio, path of contact, kinematics (paper §2.1)."""

import dataclasses

import numpy as np
import pytest

from bevelsweep.gear.geometry import BACK, DRIVE, contact_kinematics, pair_geometry, pair_positions

from helpers import gear

def test_table1_pitch_angles_and_cone_distance():
    g = pair_geometry(gear())
    assert np.degrees(g.pitch_angle) == pytest.approx([32.0054, 57.9946], abs=1e-4)
    assert g.outer_cone_distance_mm == pytest.approx(37.736, abs=1e-3)


@pytest.mark.parametrize("shift, eps", [((0.0, 0.0), 1.393), ((0.2809, -0.2809), 1.353)])
def test_contact_ratio(shift, eps):
    g = pair_geometry(gear(profile_shift=shift))
    assert g.contact_ratio == pytest.approx(eps, abs=5e-4)


def test_contact_ratio_from_path_length_directly():
    """eps = (sqrt(ra_p^2 - rb_p^2) + sqrt(ra_g^2 - rb_g^2) - a sin(alpha)) / p_b in every slice."""
    g = pair_geometry(gear(profile_shift=(0.0, 0.0)))
    ra, rb, r = g.tip_radius_mm, g.base_radius_mm, g.pitch_radius_mm
    path = np.sqrt(ra[0] ** 2 - rb[0] ** 2) + np.sqrt(ra[1] ** 2 - rb[1] ** 2) - (r[0] + r[1]) * np.sin(g.pressure_angle)
    assert np.allclose(path / g.base_pitch_mm, g.contact_ratio, rtol=1e-12)


def test_slices_cover_the_face_width():
    g = pair_geometry(gear(slices=7))
    re, b = g.outer_cone_distance_mm, g.face_width_mm
    edges = np.r_[g.cone_distance_mm - b / 14, g.cone_distance_mm[-1] + b / 14]
    assert edges[0] == pytest.approx(re - b) and edges[-1] == pytest.approx(re)
    assert np.allclose(g.module_mm, 4.0 * g.cone_distance_mm / re)


def test_zones_and_back_side_mirror():
    g = pair_geometry(gear())
    eps = g.contact_ratio
    phi = np.array([0.1, eps - 1 + 0.05])
    u, contact = pair_positions(g, DRIVE, phi)
    assert contact.tolist() == [[True, True], [True, False]]
    ub, cb = pair_positions(g, BACK, phi)
    assert np.allclose(ub, eps - u) and (cb == contact).all()


def test_kinematics_pitch_point_and_sliding_sign():
    g = pair_geometry(gear())
    kin = contact_kinematics(g, np.array([g.pitch_u]))
    # at the pitch point both pressure angles equal the working pressure angle
    assert kin["alpha_p"][0] == pytest.approx(g.working_pressure_angle, abs=1e-12)
    assert kin["alpha_g"][0] == pytest.approx(g.working_pressure_angle, abs=1e-12)
    # sliding velocity with the virtual angular speeds changes sign there
    u = np.array([0.0, g.pitch_u - 0.01, g.pitch_u + 0.01, g.contact_ratio])
    kin = contact_kinematics(g, u)
    rbp, rbg = g.base_radius_mm[:, 0]
    v = kin["S_p"][:, 0] / rbp - kin["S_g"][:, 0] / rbg  # omega_vp = 1/rbp, omega_vg = 1/rbg
    assert np.array_equal(np.sign(v), kin["lam"]) and kin["lam"].tolist() == [-1, -1, 1, 1]
    # A is where the gear tip touches, D where the pinion tip touches (Eqs. 34-35)
    assert kin["R_g"][0, 0] == pytest.approx(g.tip_radius_mm[1, 0])
    assert kin["R_p"][-1, 0] == pytest.approx(g.tip_radius_mm[0, 0])
    assert np.allclose(kin["S_p"] + kin["S_g"], (rbp + rbg) * np.tan(g.working_pressure_angle) * g.module_mm / g.module_mm[0])


def test_blank_inertia_and_weights():
    g = pair_geometry(gear())
    # solid pitch-cone frustum, checked against a numerical integral of discs
    R = np.linspace(g.outer_cone_distance_mm - 10, g.outer_cone_distance_mm, 20001) * 1e-3
    d = g.pitch_angle[0]
    integrand = np.pi * 7850 / 2 * (R * np.sin(d)) ** 4 * np.cos(d)
    assert g.inertia_kg_m2[0] == pytest.approx(getattr(np, "trapezoid", getattr(np, "trapz", None))(integrand, R), rel=1e-6)
    assert g.torsion_weight.sum() == pytest.approx(1.0)
    given = pair_geometry(gear(inertia_kg_m2=(1e-5, 1e-5)))
    rb = given.mean_base_radius_mm * np.cos(given.pitch_angle)
    assert given.torsion_weight[0] == pytest.approx(rb[0] ** 2 / (rb[0] ** 2 + rb[1] ** 2))


def test_the_config_checks_the_contact_ratio_the_geometry_computes():
    """GearConfig.contact_path (plain floats, run when a config is read) agrees with the geometry, and the pairs
    the config refuses are those the geometry cannot build."""
    import warnings
    from types import SimpleNamespace

    from bevelsweep.config import GearConfig

    rng = np.random.default_rng(18)
    base = {f.name: getattr(GearConfig(), f.name) for f in dataclasses.fields(GearConfig)}
    built = refused = 0
    for _ in range(400):
        pair = SimpleNamespace(**{**base, "face_width_mm": 1.0, "slices": 3,
                                  "teeth": (int(rng.integers(5, 60)), int(rng.integers(5, 100))),
                                  "shaft_angle_deg": float(rng.uniform(30, 150)),
                                  "pressure_angle_deg": float(rng.uniform(10, 35)),
                                  "addendum_coefficient": float(rng.uniform(0.5, 1.5)),
                                  "profile_shift": tuple(float(x) for x in rng.uniform(-1, 1, 2))})
        eps, mesh_in, _ = GearConfig.contact_path(pair)
        accepted = 1.0 < eps < 2.0 and mesh_in > 0.0
        sigma = np.radians(pair.shaft_angle_deg)
        delta_p = np.arctan2(np.sin(sigma), pair.teeth[1] / pair.teeth[0] + np.cos(sigma))
        if max(delta_p, sigma - delta_p) >= np.pi / 2:
            continue  # a pitch angle >= 90 deg: the config refuses it first (its virtual teeth are negative)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # the square root of a negative tip length
                g = pair_geometry(pair)
        except ValueError:
            assert not accepted, pair
            refused += 1
            continue
        assert accepted, pair
        assert eps == pytest.approx(g.contact_ratio, rel=1e-12) and mesh_in == pytest.approx(g.start_u, rel=1e-9)
        built += 1
    assert built > 50 and refused > 50

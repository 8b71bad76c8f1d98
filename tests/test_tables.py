"""Mesh tables: Chebyshev fits, breakpoints, normalisation, lumped contact."""


import numpy as np
import pytest

from bevelsweep.gear.geometry import BACK, DRIVE, contact_kinematics, pair_geometry, pair_positions
from bevelsweep.gear.meshtables import QUANTITIES
from bevelsweep.gear.tables import build_tables, lumped_tables, mesh_state
from helpers import gear

MU = 0.05


@pytest.fixture(scope="module")
def tables():
    return build_tables(gear(), mu_d=MU, mu_k=MU)


def test_layout(tables):
    bp, c = tables.breakpoints, tables.coef
    assert tables.QUANTITIES == QUANTITIES == ("k", "r_x", "r_y", "r_z", "h", "L1", "L2", "k1", "k2")
    assert bp[0] == 0.0 and bp[-1] == 1.0 and np.all(np.diff(bp) > 0)
    assert c.dtype == np.float64 and c.flags.c_contiguous
    assert c.shape == (2, bp.size - 1, len(QUANTITIES), 25)


def test_breakpoints_are_the_jumps(tables):
    g = pair_geometry(gear())
    expected = sorted({0.0, g.contact_ratio - 1, g.pitch_phase(DRIVE), g.pitch_phase(BACK), 1.0})
    assert np.allclose(tables.breakpoints, expected)
    e = 1e-9
    for side in (DRIVE, BACK):
        at = lambda p: tables.evaluate(side, np.array([p]))  # noqa: E731
        dz = tables.double_zone_fraction
        lo, hi = at(dz - e), at(dz + e)
        assert lo["k"][0] - hi["k"][0] > 0.4 and hi["L1"][0] == pytest.approx(1.0)  # pair leaves at D
        assert lo["L2"][0] > 0.3 and hi["L2"][0] == pytest.approx(0.0, abs=1e-10)
        p = tables.pitch_phase[side]
        lo, hi = at(p - e), at(p + e)
        assert abs(hi["h"][0] - lo["h"][0]) > 1e-2 and hi["k"][0] == pytest.approx(lo["k"][0], rel=1e-6)
        # the wrap 1 -> 0 is where a new pair enters: k jumps up
        assert at(e)["k"][0] - at(1 - e)["k"][0] > 0.4


@pytest.mark.parametrize("side", [DRIVE, BACK])
def test_chebyshev_tables_match_direct_evaluation(tables, side):
    g = pair_geometry(gear())
    bp = tables.breakpoints
    for s in range(bp.size - 1):
        phi = np.linspace(bp[s], bp[s + 1], 41)[1:-1]
        direct = mesh_state(g, side, phi, mu=MU)
        got = tables.evaluate(side, phi)
        for q in QUANTITIES:
            ref = direct[q] / (tables.k_mean_N_per_m if q in ("k", "k1", "k2") else 1.0)
            assert np.max(np.abs(got[q] - ref)) < 1e-11, q


def test_normalisation_and_sums(tables):
    phi = (np.arange(4000) + 0.5) / 4000
    for side in (DRIVE, BACK):
        v = tables.evaluate(side, phi)
        assert v["k"].mean() == pytest.approx(1.0, abs=1e-5)
        assert np.allclose(v["k"], v["k1"] + v["k2"], atol=1e-12)
        assert np.allclose(v["L1"] + v["L2"], 1.0, atol=1e-12)
    assert tables.k_min_N_per_m < tables.k_mean_N_per_m < tables.k_max_N_per_m


def test_frictionless_r_is_a_direction_and_h_near_one():
    t = build_tables(gear(), mu_d=MU, mu_k=MU, friction=False)
    assert t.breakpoints.size == 3  # only pair switching without friction
    v = t.evaluate(DRIVE, np.linspace(0, 1, 200))
    # without friction, r is the load-weighted mean of unit vectors: |r| <= 1, close to 1
    norm = np.sqrt(v["r_x"] ** 2 + v["r_y"] ** 2 + v["r_z"] ** 2)
    assert np.all((norm <= 1 + 1e-12) & (norm > 0.99))
    assert np.all(np.abs(v["h"] - 1.0) < 0.01)  # sum p_o J_o, slightly above 1


def test_lumped():
    t = lumped_tables(gear())
    a, dg = np.radians(25.0), np.radians(57.9946)
    v = t.evaluate(BACK, np.array([0.0, 0.3, 1.0]))
    assert np.allclose(v["k"], 1) and np.allclose(v["h"], 1) and np.allclose(v["L2"], 0)
    assert np.allclose([v["r_x"][0], v["r_y"][0], v["r_z"][0]],
                       [np.sin(a) * np.cos(dg), np.sin(a) * np.sin(dg), np.cos(a)], atol=1e-6)
    assert t.breakpoints.tolist() == [0.0, 1.0]


def test_gear_package_imports_no_io_or_ui_modules():
    import subprocess
    import sys

    code = ("import sys, bevelsweep.gear; "
            "bad = [m for m in ('h5py', 'matplotlib', 'click', 'tqdm', 'joblib', 'scipy') if m in sys.modules]; "
            "print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def _spur_friction_on_gear(rbp, rbg, alpha_w, s_p, side):
    """Friction on the gear per unit mu |N| at a contact ``s_p`` from the pinion's base-tangent point.

    An independent planar construction of the virtual spur pair: the pinion turns counter-
    clockwise about the origin and drives the gear clockwise about (a, 0); the friction on the gear
    acts along the profile tangent in the direction of the pinion's sliding over it.  Returns its
    components along the gear's direction of rotation and along the inward radius at the contact, and
    the moments of the friction on the pinion and on the gear, each in its own direction of rotation.
    """
    rwp, rwg = rbp / np.cos(alpha_w), rbg / np.cos(alpha_w)
    centre = np.array([rwp + rwg, 0.0])
    sa, ca = np.sin(alpha_w), np.cos(alpha_w)
    n = np.array([sa, ca]) if side == DRIVE else np.array([sa, -ca])  # the normal force on the gear
    tangent = np.array([n[1], -n[0]])
    p = np.array([rwp, 0.0]) + (s_p - rwp * sa) * n  # the line passes the pitch point, tangent at N1
    w_p, w_g = 1.0, -rbp / rbg
    v_p = w_p * np.array([-p[1], p[0]])
    rel = p - centre
    v_g = w_g * np.array([-rel[1], rel[0]])
    f = np.sign((v_p - v_g) @ tangent) * tangent
    e_t, e_r = v_g / np.linalg.norm(v_g), -rel / np.linalg.norm(rel)
    m_p = -f @ (v_p / np.linalg.norm(v_p)) * np.linalg.norm(p)
    m_g = f @ e_t * np.linalg.norm(rel)
    return f @ e_t, f @ e_r, m_p, m_g


@pytest.mark.parametrize("side", [DRIVE, BACK])
def test_friction_terms_follow_the_sliding_and_are_perpendicular(side):
    """One slice, single-pair zone: the friction part of (r_x, r_y, r_z) is the friction force of the
    planar construction above (tangential: r_z; radial: r_x / cos(delta_g)), times sign(F_m); on the
    drive side it is perpendicular to the normal force of Eq. 26.  Eqs. B-1..B-6 as printed are
    neither.  The friction part of h is the friction moments' share of x_n'' (x_n = r_bp theta_p -
    r_bg theta_g: the pinion's moment counts against, the gear's for), in both readings on the drive
    side and only in the consistent one on the back side.  (On the back side the model's normal force lies along the drive line, docs/model.md §5,
    so the perpendicularity is that of the planar construction's own normal.)"""
    g = pair_geometry(gear(slices=1))
    dz, pitch = g.contact_ratio - 1.0, g.pitch_phase(side)
    phi = np.array([a for a in np.linspace(dz, 1.0, 12)[1:-1] if abs(a - pitch) > 0.02])
    u, on = pair_positions(g, side, phi)
    s_p = np.where(on, contact_kinematics(g, np.clip(u, 0.0, g.contact_ratio))["S_p"][..., 0], 0.0).sum(axis=0)
    rbp, rbg = g.base_radius_mm[:, 0]
    planar = np.array([_spur_friction_on_gear(rbp, rbg, g.working_pressure_angle, s, side) for s in s_p]).T
    want = planar[:2]
    w_p, w_g = g.torsion_weight
    rbp_m, rbg_m = g.mean_base_radius_mm
    want_h = -planar[2] * w_p / rbp_m + planar[3] * w_g / rbg_m
    sign_fm = 1.0 if side == DRIVE else -1.0
    dg = g.pitch_angle[1]
    for reading, agrees in (("consistent", True), ("as-printed", False)):
        dry = mesh_state(g, side, phi, mu=0.0, signs=reading)
        wet = mesh_state(g, side, phi, mu=MU, signs=reading)
        d = {q: (wet[q] - dry[q]) / MU for q in ("r_x", "r_y", "r_z", "h")}
        got = np.array([d["r_z"], d["r_x"] / np.cos(dg)]) * sign_fm
        normal = np.array([dry["r_x"], dry["r_y"], dry["r_z"]])
        dot = normal[0] * d["r_x"] + normal[1] * d["r_y"] + normal[2] * d["r_z"]
        assert np.allclose(np.sum(normal**2, axis=0), 1.0)  # one contact: a unit direction
        assert np.allclose(d["r_y"] / np.sin(dg), d["r_x"] / np.cos(dg))
        assert np.allclose(d["h"] * sign_fm, want_h, atol=1e-9) == (agrees or side == DRIVE)
        if agrees:
            assert np.allclose(got, want, atol=1e-9)
            assert side == BACK or np.max(np.abs(dot)) < 1e-12
        else:
            assert not np.allclose(got, want, atol=1e-3)
            assert side == BACK or np.min(np.abs(dot)) > 0.1

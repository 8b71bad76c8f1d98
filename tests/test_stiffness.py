"""Mesh stiffness by the potential-energy method (paper §2.3, Eqs. 14-21)."""

import numpy as np
import pytest
from scipy.integrate import quad

from bevelsweep.gear.geometry import DRIVE, involute, pair_geometry, spur_geometry
from bevelsweep.gear.stiffness import (COMPONENTS, hertz_compliance, mean_stiffness, mesh_stiffness,
                                       pair_compliance, tooth_compliance)
from helpers import gear

# Spur pair of Tian (2004, MSc thesis, Univ. Alberta) and Wu, Zuo & Parey (J. Sound Vib. 317, 2008):
# z = 19/48, m = 3.2 mm, alpha = 20 deg, b = 16 mm, E = 206.8 GPa, nu = 0.3.
TIAN = dict(teeth=(19, 48), module_mm=3.2, pressure_angle_deg=20.0, face_width_mm=16.0,
            youngs_modulus_GPa=206.8, poisson_ratio=0.3)


def iso6336_mesh_stiffness(z1, z2, x1, x2, alpha_deg, eps, hfp=1.25):
    """ISO 6336-1:2019 §9: c' = C_M C_R C_B / q' (solid blanks, C_R = 1) and c_gamma_alpha, N/(mm um)."""
    q = (0.04723 + 0.15551 / z1 + 0.25791 / z2 - 0.00635 * x1 - 0.11654 * x1 / z1 - 0.00193 * x2
         - 0.24188 * x2 / z2 + 0.00529 * x1**2 + 0.00182 * x2**2)
    c_b = (1 + 0.5 * (1.2 - hfp)) * (1 - 0.02 * (20 - alpha_deg))
    c_single = 0.8 * 1.0 * c_b / q
    return c_single, c_single * (0.75 * eps + 0.25)


def _polar_tooth(z, x, alpha, rb, rf, r_contact, alpha1, E, nu, b, flank):
    """Independent evaluation of the cantilever integrals in the radius, with scipy quad.

    Half thickness from the involute tooth-thickness formula psi(r) = pi/(2z) + 2x tan(a)/z +
    inv(a) - inv(a_r); below the base circle the section is constant (r_b sin psi_b).
    """
    psi_b = np.pi / (2 * z) + 2 * x * np.tan(alpha) / z + involute(alpha)
    ca, sa = np.cos(alpha1), np.sin(alpha1)

    def section(r):
        ar = np.arccos(rb / r)
        psi = psi_b - involute(ar)
        return r * np.cos(psi), r * np.sin(psi), np.cos(psi) + np.sin(psi) * np.tan(ar)  # x, h, dx/dr

    def involute_part(f):
        lo = max(rb, rf)
        return quad(lambda r: f(*section(r)[:2]) * section(r)[2], lo, r_contact, epsabs=0, epsrel=1e-12, limit=200)[0]

    bend = involute_part(lambda xx, h: 1.5 * (rb - ca * xx) ** 2 / h**3)
    shear = involute_part(lambda xx, h: 1.2 * (1 + nu) * ca**2 / h)
    axial = involute_part(lambda xx, h: 0.5 * sa**2 / h)
    if flank and rf < rb:
        hb = rb * np.sin(psi_b)
        xr, xb = np.sqrt(rf**2 - hb**2), rb * np.cos(psi_b)
        bend += quad(lambda xx: 1.5 * (rb - ca * xx) ** 2 / hb**3, xr, xb)[0]
        shear += 1.2 * (1 + nu) * ca**2 * (xb - xr) / hb
        axial += 0.5 * sa**2 * (xb - xr) / hb
    return np.array([bend, shear, axial]) / (E * b)


@pytest.mark.parametrize("flank", [False, True])
@pytest.mark.parametrize("member", [0, 1])
def test_spur_tooth_integrals_match_independent_quadrature(member, flank):
    """Tian's alpha-parametrised integrals (Eqs. 15-17) equal the beam integrals in the radius,
    with the tooth clamped on the base circle or continued to the root at constant thickness."""
    g = spur_geometry(**TIAN)
    z, x = g.virtual_teeth[member], g.profile_shift[member]
    rb, rf = g.base_radius_mm[member, 0], g.root_radius_mm[member, 0]
    alpha2 = g.half_tooth_angle[member]
    for r_c in np.linspace(max(rb, rf) * 1.02, g.tip_radius_mm[member, 0], 4):
        alpha1 = np.sqrt((r_c / rb) ** 2 - 1) - alpha2
        ours = tooth_compliance(rb, rf, alpha2, alpha1, 16e-3, 206.8e9, 0.3, rf / 2, 48, flank)[:3]
        ref = _polar_tooth(z, x, g.pressure_angle, rb, rf, r_c, alpha1, 206.8e9, 0.3, 16e-3, flank)
        assert ours == pytest.approx(ref, rel=1e-8)


def test_spur_mean_stiffness_vs_iso6336():
    """The Tian/Wu pair as a spur gear: mean stiffness per width within 10 % of ISO 6336-1 c_gamma_alpha."""
    g = spur_geometry(**TIAN)
    ours = mean_stiffness(g) / (16.0 * 1e6)  # N/(mm um)
    _, c_ga = iso6336_mesh_stiffness(19, 48, 0, 0, 20, g.contact_ratio)
    assert g.contact_ratio == pytest.approx(1.646, abs=1e-3)
    assert 0.9 < ours / c_ga < 1.1  # 20.3 vs 19.0


@pytest.mark.parametrize("shift", [(0.0, 0.0), (0.2809, -0.2809)])
def test_table1_mean_stiffness_vs_iso6336(shift):
    """Mean stiffness per unit width of the bevel pair vs c_gamma_alpha of its virtual gears (docs/model.md §2)."""
    g = pair_geometry(gear(profile_shift=shift))
    ours = mean_stiffness(g) / (g.face_width_mm * 1e6)
    _, c_ga = iso6336_mesh_stiffness(*g.virtual_teeth, *shift, 25.0, g.contact_ratio)
    assert 1 / 1.25 < ours / c_ga < 1.25  # 18.3-19.0 vs 16.0-16.1


def test_table1_magnitudes():
    """Table 1 with x = 0 against the magnitudes the model notes give for this reading (the tooth
    clamped on the base circle, one foundation term per gear, bore ratio 2): k_av 1.9e8 N/m,
    k_max/k_min 1.8.  Continuing the tooth below the base circle (root_flank) makes it softer."""
    g = pair_geometry(gear(profile_shift=(0.0, 0.0)))
    ms = mesh_stiffness(g, np.linspace(0, 1, 801)[:-1])
    assert ms.k.mean() == pytest.approx(1.9e8, rel=0.03)
    assert ms.k.max() / ms.k.min() == pytest.approx(1.8, abs=0.05)
    soft = mean_stiffness(pair_geometry(gear(profile_shift=(0.0, 0.0), root_flank=True)))
    assert 0.8 < soft / mean_stiffness(g) < 0.95


def test_slice_convergence():
    """k_av changes by < 1e-5 relative from 10 to 20 to 40 slices (the midpoint rule is O(1/N^2))."""
    k = [mean_stiffness(pair_geometry(gear(slices=n))) for n in (10, 20, 40)]
    assert abs(k[1] / k[0] - 1) < 1e-5 and abs(k[2] / k[1] - 1) < 3e-6
    assert abs(k[2] - k[1]) < abs(k[1] - k[0]) / 3  # second order


def test_quadrature_convergence():
    """Gauss-Legendre: 24 points already agree with 96 to 1e-9."""
    g = pair_geometry(gear())
    k = {n: mean_stiffness(g, quadrature_points=n) for n in (6, 12, 24, 48, 96)}
    assert abs(k[12] / k[96] - 1) < 1e-5
    assert abs(k[24] / k[96] - 1) < 1e-9 and abs(k[48] / k[96] - 1) < 1e-12


def test_series_and_parallel_assembly():
    g = pair_geometry(gear())
    phi = np.array([0.1, 0.7])
    ms = mesh_stiffness(g, phi)
    comp = pair_compliance(g, np.clip(ms.u, 0, g.contact_ratio))
    assert np.allclose(ms.k_slice[ms.contact], 1 / comp.sum(axis=0)[ms.contact])
    assert np.allclose(ms.k, ms.k_slice.sum(axis=(0, 2)))
    assert ms.k_pair[1, 1] == 0.0  # single zone: one pair
    # Hertz once per contact (Eq. 14); the foundation term is the sum of one term per gear
    assert np.allclose(comp[0], hertz_compliance(g.slice_width_mm * 1e-3, 206e9, 0.3))
    assert COMPONENTS[-1] == "foundation"
    kin_u = ms.u[0, 0]
    one = []
    for j, s in enumerate((g.start_u + kin_u, g.line_u - g.start_u - kin_u)):
        rb = g.base_radius_mm[j, 0]
        a1 = s * g.base_pitch_mm[0] / rb - g.half_tooth_angle[j]
        one.append(tooth_compliance(rb, g.root_radius_mm[j, 0], g.half_tooth_angle[j], a1,
                                    g.slice_width_mm[0] * 1e-3, 206e9, 0.3, g.bore_radius_mm[j])[3])
    assert comp[4, 0, 0, 0] == pytest.approx(one[0] + one[1], rel=1e-12)


def test_back_side_has_the_same_mean():
    g = pair_geometry(gear())
    phi = (np.arange(2000) + 0.5) / 2000
    kd = mesh_stiffness(g, phi, DRIVE).k.mean()
    kb = mesh_stiffness(g, phi, 1).k.mean()
    assert kb == pytest.approx(kd, rel=1e-4)

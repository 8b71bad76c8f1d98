"""ISO 6336-1 Method B resonance regimes against hand computations.

Textbook case: a solid steel spur pair z = 20/40, m = 5 mm, α = 20° (d_1 = 100 mm, d_2 = 200 mm), ρ = 7.85e-6 kg/mm³,
c_γα = 20 N/(mm µm), F_t/b = 50 N/mm.  By hand, with ISO's solid-disc form of the reduced mass (Eq. 30,
q = 0, u = 2):

    m_red = π/8 (d_1/d_b1)² d_1² / (1/ρ + 1/(ρ u²)) = 0.3926991 · 1.1324743 · 10⁴ · 6.28e-6 = 0.02792852 kg/mm
    n_E1  = 30000/(20 π) · sqrt(20 / 0.02792852) = 477.4648 · 26.76030 = 12777.10 min⁻¹
    N_S   = 0.5 + 0.35 sqrt(50/100) = 0.747487
"""

import json
import math

import pytest

from bevelsweep.gear.iso6336 import (
    RANGES, main_resonance_start, reduced_mass, regime, resonance_regimes, resonance_speed_rpm,
)
from bevelsweep.gear.physical import scales

from helpers import cli, cfg_of

RHO = 7.85e-6  # kg/mm³


def _disc_inertia_kg_m2(d_mm, b_mm):
    """A solid steel disc of diameter d and width b about its axis: π ρ d⁴ b / 32, in kg m²."""
    return math.pi * RHO * d_mm ** 4 * b_mm / 32 * 1e-6


def test_reduced_mass_and_resonance_speed_of_a_spur_pair_by_hand():
    b = 30.0
    alpha = math.radians(20.0)
    inertia = (_disc_inertia_kg_m2(100.0, b), _disc_inertia_kg_m2(200.0, b))
    m_red = reduced_mass(inertia, (50.0 * math.cos(alpha), 100.0 * math.cos(alpha)), b)
    assert m_red == pytest.approx(0.02792852, rel=1e-6)
    # the general form of the inertias equals ISO's solid-disc form (Eq. 30) exactly
    eq30 = math.pi / 8 * (1 / math.cos(alpha)) ** 2 * 100.0 ** 2 / (1 / RHO + 1 / (RHO * 4))
    assert m_red == pytest.approx(eq30, rel=1e-13)
    assert resonance_speed_rpm(20, 20.0, m_red) == pytest.approx(12777.10, rel=1e-6)


def test_main_resonance_start_and_ranges():
    assert main_resonance_start(50.0) == pytest.approx(0.747487, abs=1e-6)
    assert main_resonance_start(100.0) == 0.85 and main_resonance_start(400.0) == 0.85
    assert main_resonance_start(None) == 0.85
    assert main_resonance_start(99.999) == pytest.approx(0.85, abs=1e-5)  # continuous at 100 N/mm
    n_s = 0.8
    assert [regime(N, n_s) for N in (0.5, 0.8, 0.81, 1.15, 1.16, 1.49, 1.5, 3.0)] == [
        RANGES[0], RANGES[0], RANGES[1], RANGES[1], RANGES[2], RANGES[2], RANGES[3], RANGES[3]]


def test_resonance_speed_of_the_model_is_the_speed_of_omega_one():
    """With c_γα = k_av/b and m_red = m_e/b, n_E1 is the speed whose mesh frequency is ω_n: N = ω."""
    cfg = cfg_of(path="configs/physical.toml")
    r = resonance_regimes(cfg)
    sc = scales(cfg)
    assert r.m_red == pytest.approx(sc.equivalent_mass_kg / 10.0, rel=1e-13)
    assert r.c_gamma_alpha == pytest.approx(sc.k_av_N_per_m / 10.0 * 1e-6, rel=1e-13)
    assert r.n_E1_rpm == pytest.approx(sc.speed_rpm(1.0), rel=1e-13)
    for N, w in zip(r.boundaries_N, r.boundaries_omega):
        assert w == pytest.approx(N, rel=1e-13)
    # 15 N m on the mean pitch radius (R_e − b/2) sin δ_p = 32.736 · 0.52999 mm, over b = 10 mm
    r_m1 = (37.736 - 5.0) * math.sin(math.radians(32.0054))
    assert r.load_per_width == pytest.approx(15e3 / r_m1 / 10.0, rel=1e-4)
    assert r.N_S == pytest.approx(0.5 + 0.35 * math.sqrt(r.load_per_width / 100.0), rel=1e-13)
    assert r.operating_N == pytest.approx(12000.0 / r.n_E1_rpm, rel=1e-13)


def test_units_lists_the_ranges():
    out = cli("units", "configs/physical.toml", "--json")
    assert out.returncode == 0, out.stderr
    iso = json.loads(out.stdout)["iso6336"]
    assert [r["range"] for r in iso["ranges"]] == list(RANGES)
    assert iso["ranges"][-1]["rpm"][1] is None
    text = cli("units", "configs/physical.toml")
    assert "ISO 6336-1" in text.stdout and "main resonance" in text.stdout

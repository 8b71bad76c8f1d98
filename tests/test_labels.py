"""Labels that mean what they say: a period only for a settled orbit, an exponent with its uncertainty.

The reproductions of the labels-and-continuation issue, on the Fig. 13 parameters (F = 0.14,
ε = 0.2, the default config), each from the default start with the default 500 + 300 periods; the
reference is the orbit refined by Newton on the n-period map, whose Floquet multipliers come from the
kernel's monodromy matrix (checked against finite differences in tests/test_floquet.py).
"""

import math

import numpy as np
import pytest

from bevelsweep.analysis.classify import (
    KIND_MINUS, Motion, exponent_uncertainty, find_period, motion_class, multiplier_kind,
)
from bevelsweep.analysis.point import simulate_point

from helpers import FIXED, cfg_of


def _point(omega, *sets):
    return simulate_point(cfg_of(f"parameters.omega={omega}", *sets))


MODES = [FIXED, "integration.transient_mode=converged"]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("omega, fake, true", [(1.35303, 5, "1-1-0"), (2.4005, 8, "2-1-0")])
def test_an_orbit_that_has_not_settled_gets_its_true_period(omega, fake, true, mode):
    """1.35303 spirals in with |μ| = 0.98 at an argument near 2π/5: its lag-5 residual passes the label
    tolerance while its lag-1 residual does not.  The record alone reads a false period; the Newton
    refinement finds the fixed point (of period 1, or 2 at 2.4005)."""
    r = _point(omega, mode)
    assert r.label == true and r.motion == Motion.PERIODIC
    assert np.max(np.abs(r.multipliers)) < 1 and r.orbit_residual < 1e-9
    # a lower period than the record's own, taken at face value, would read
    record_period = find_period(r.strobe, 12, 1e-6)
    assert record_period == 0 or record_period >= r.n


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("omega", [2.178, 2.1795])
def test_next_to_the_period_doubling_the_orbit_is_still_period_one(omega, mode):
    """Before the doubling the period-1 orbit converges slowly (multiplier −0.99...): its lag-2 residual
    is the smaller one, and the record read 2-2-0, shifting the bifurcation."""
    r = _point(omega, mode)
    assert r.label == "1-1-0"
    mu = r.multipliers[0]
    assert multiplier_kind(mu) == KIND_MINUS and -1.0 < mu.real < -0.99


@pytest.mark.parametrize("mode", MODES)
def test_a_chaotic_looking_transient_that_settles_is_not_chaotic(mode):
    """2.1848 read chaotic (TLE +1.7e-3) after 500 + 300 periods, but settles to 2-2-0 (Floquet exponent
    −5.23e-3); its point now carries the exact exponent of the orbit it settles on."""
    r = _point(2.1848, mode)
    assert r.label == "2-2-0"
    T = 2 * math.pi / 2.1848
    assert r.tle == pytest.approx(math.log(abs(r.multipliers[0])) / (2 * T), rel=1e-12)
    assert r.tle == pytest.approx(-5.23e-3, abs=0.02e-3)
    assert r.tle_error == 0.0


def test_the_floquet_exponent_replaces_the_biased_benettin_average():
    """At ω = 1.8 (1-1-0) the 300-period Benettin estimate is several percent off the exponent of the
    orbit; the point's TLE is the exponent of its Floquet multiplier."""
    r = _point(1.8, FIXED)
    T = 2 * math.pi / 1.8
    floquet = math.log(abs(r.multipliers[0])) / T
    assert r.tle == floquet
    assert abs(r.tle_history[-1] - floquet) > 1e-3 * abs(floquet)  # the average over the record, biased


def _running(logs):
    """The running estimate after each interval from per-interval log growths (unit interval)."""
    return np.cumsum(logs) / np.arange(1, len(logs) + 1)


def test_exponent_classes_use_the_uncertainty():
    k = np.arange(301)
    # a torus: the tangent's length stays bounded, ln|v| = A sin(0.37 k) + B sin(0.1 k)
    torus = _running(np.diff(0.8 * np.sin(0.37 * k) + 0.5 * np.sin(0.1 * k)))
    sigma = exponent_uncertainty(torus)
    assert abs(torus[-1]) < 2 * sigma
    assert motion_class(False, torus[-1], sigma, 1e-3) == Motion.QUASIPERIODIC
    # a stable orbit of period 17 that has settled: a steady decay with a periodic wobble
    stable = _running(-4e-3 + 0.05 * np.diff(np.sin(2 * np.pi * k / 17)))
    sigma = exponent_uncertainty(stable)
    assert sigma < 1e-3 * 4e-3 * 300 and stable[-1] < 0
    assert motion_class(False, stable[-1], sigma, 1e-3) == Motion.NOT_SETTLED
    assert motion_class(False, stable[-1], sigma, 1e-3, long_period=True) == Motion.LONG_PERIOD
    # chaos: log growths scattered about a positive mean
    rng = np.random.default_rng(3)
    chaos = _running(0.01 + 0.05 * rng.standard_normal(300))
    sigma = exponent_uncertainty(chaos)
    assert motion_class(False, chaos[-1], sigma, 1e-3) == Motion.CHAOTIC
    # chaos only when the exponent clearly exceeds both the threshold and its uncertainty
    assert motion_class(False, 1.7e-3, 1e-3, 1e-3) == Motion.QUASIPERIODIC
    assert motion_class(False, 5e-3, 1e-3, 1e-3) == Motion.CHAOTIC

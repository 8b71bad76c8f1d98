"""Floquet multipliers and settled periodic orbits against independent references.

- The single-DOF linear regime (constant stiffness, contact throughout): the stroboscopic map is
  affine with the multipliers exp((−ζ ± i√(1 − ζ²)) T) exactly, and its fixed point is the
  analytic forced response.
- The full 7-DOF model at an impacting period-1 point (ω = 1.8, 1-1-0): the monodromy matrix from
  the variational equations with saltation equals a central finite-difference Jacobian of the
  stroboscopic map (which needs neither) to 1e-6.
- Newton's minimal period: a fixed point of P found through P^5 or P^2 is reported with period 1.
"""

import math

import numpy as np
import pytest

from bevelsweep.analysis.floquet import (
    KIND_COMPLEX, KIND_MINUS, minimal_period, monodromy, newton, periodic_orbit, same_point_tolerance,
)
from bevelsweep.analysis.point import simulate_point
from bevelsweep.analysis.trajectory import SettleTest, Trajectory, model_tables

from helpers import LINEAR, cfg_of

TIGHT = ["integration.rtol=1e-11", "integration.atol=1e-13"]


def _linear(omega=1.3, zeta=0.05):
    return cfg_of(LINEAR, f"parameters.omega={omega}", "parameters.F=0.5", "parameters.epsilon=0.01",
                  f"parameters.zeta={zeta}", *TIGHT)


@pytest.mark.parametrize("omega, zeta", [(1.3, 0.05), (0.7, 0.1), (2.4, 0.02)])
def test_linear_regime_multipliers_and_orbit_are_exact(omega, zeta):
    cfg = _linear(omega, zeta)
    tables = model_tables(cfg)
    orbit = periodic_orbit(cfg, tables, cfg.initial.state(cfg.parameters), 1)
    T = 2 * math.pi / omega
    exact = np.exp((-zeta + 1j * math.sqrt(1 - zeta * zeta)) * T)
    assert orbit.period == 1 and orbit.stable and orbit.kind == KIND_COMPLEX
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers), np.sort_complex([exact, exact.conjugate()]),
                               atol=1e-9)
    assert orbit.exponent == pytest.approx(-zeta, rel=1e-8)
    # the fixed point: the steady forced response of x'' + 2ζx' + (x − D) = F + εω² cos ωt, at t = 0
    eps, F, D = cfg.parameters.epsilon, cfg.parameters.F, cfg.parameters.D
    H = eps * omega**2 / complex(1 - omega**2, 2 * zeta * omega)
    x_n, v_n = D + F + H.real, -omega * H.imag
    assert orbit.state[12] == pytest.approx(x_n, abs=1e-9) and orbit.state[13] == pytest.approx(v_n, abs=1e-9)
    assert orbit.impact_counts() == (0, 0)


def _settled(cfg, tables, periods=1500):
    tr = Trajectory(cfg, cfg.initial.state(cfg.parameters), tables)
    tr.advance(periods)
    return tr.state


def test_monodromy_equals_a_finite_difference_jacobian_at_an_impacting_orbit():
    cfg = cfg_of("parameters.omega=1.8", *TIGHT)
    tables = model_tables(cfg)
    orbit = periodic_orbit(cfg, tables, _settled(cfg, tables), 1)
    assert orbit.period == 1 and orbit.impact_counts() == (1, 0) and orbit.residual < 1e-11
    x = orbit.state
    M = monodromy(cfg, tables, x, 1).matrix

    def P(y):
        tr = Trajectory(cfg, y, tables)
        tr.advance(1)
        return tr.state

    h = 1e-6
    fd = np.column_stack([(P(x + h * e) - P(x - h * e)) / (2 * h) for e in np.eye(14)])
    assert np.max(np.abs(M - fd)) < 1e-6 * max(1.0, np.max(np.abs(M)))
    # the exponent of the point is the Floquet exponent of this matrix
    T = 2 * math.pi / 1.8
    assert orbit.exponent == pytest.approx(math.log(np.max(np.abs(np.linalg.eigvals(M)))) / T, rel=1e-9)


def test_a_fixed_point_found_through_a_higher_iterate_has_period_one():
    """ω = 1.35303: the orbit spirals in with a complex multiplier of argument near 2π/5, so the state
    repeats after 5 periods before it does after 1; Newton on P^5 lands on the fixed point of P."""
    cfg = cfg_of("parameters.omega=1.35303")
    tables = model_tables(cfg)
    tr = Trajectory(cfg, cfg.initial.state(cfg.parameters), tables)
    part = tr.advance(2000, settle=SettleTest(1e-5, 10, 3, 12))
    assert part.settled == 5
    mono, res, _ = newton(cfg, tables, tr.state, 5)
    cols = list(range(14))
    assert minimal_period(mono.strobe, mono.start, 5, cols, same_point_tolerance(cfg)) == 1
    orbit = periodic_orbit(cfg, tables, tr.state, 5)
    assert orbit.period == 1 and orbit.stable and orbit.kind == KIND_COMPLEX
    # μ^5 is near 1 (argument 5θ within 0.4 rad of 2π) while μ is not: the lag-5 residual is the smaller
    theta = abs(np.angle(orbit.multipliers[0]))
    assert abs(5 * theta - 2 * math.pi) < 0.4 and abs(orbit.multipliers[0] ** 5 - 1) < 0.5 * abs(orbit.multipliers[0] - 1)


def test_period_doubling_a_real_multiplier_crosses_minus_one_where_the_labels_change():
    """The Fig. 13 period doubling 1-1-0 -> 2-2-0 near ω = 2.18: on a grid through it the label
    changes between two neighbouring values, and there the critical multiplier of the period-1 orbit
    is real, negative and crosses −1."""
    grid = np.round(np.arange(2.176, 2.1861, 0.001), 6)
    cfg = cfg_of("integration.transient_mode=converged")
    tables = model_tables(cfg)
    labels, state = [], None
    for w in grid:
        r = simulate_point(cfg.replace_parameter("omega", float(w)), state, tables=tables)
        labels.append(r.label)
        state = r.final_state
    change = [i for i in range(len(grid) - 1) if labels[i] == "1-1-0" and labels[i + 1] == "2-2-0"]
    assert len(change) == 1, labels
    i = change[0]
    below = periodic_orbit(cfg.replace_parameter("omega", float(grid[i])), tables, state_of(cfg, grid[i], tables), 1)
    above = periodic_orbit(cfg.replace_parameter("omega", float(grid[i + 1])), tables,
                           below.state, 1)  # the period-1 orbit continues, unstable, past the doubling
    assert below.kind == KIND_MINUS and above.kind == KIND_MINUS
    assert below.multipliers[0].real > -1.0 > above.multipliers[0].real


def state_of(cfg, omega, tables):
    """A settled state of the point ω of cfg (from [initial], converged transient)."""
    r = simulate_point(cfg.replace_parameter("omega", float(omega)), tables=tables)
    return r.final_state


OSCILLATOR = ["model.dofs=torsional", "model.stiffness=constant", "parameters.F=0.1", "parameters.epsilon=0.06",
              "parameters.zeta=0.05", "parameters.D=1", *TIGHT]


@pytest.mark.parametrize("omega, start, impacts", [
    (0.7, (1.15658, 0.00544), 0),   # the non-impacting orbit of the coexistence interval
    (0.7, (0.61616, 0.09506), 1),   # the resonant impacting orbit beside it
    (1.2, (0.9, 0.5), 1),           # the resonant branch well inside its range
])
def test_orbits_and_multipliers_agree_with_the_exact_piecewise_linear_solution(omega, start, impacts):
    """The single-DOF backlash oscillator against tests/oracles/pwl_oscillator.py: the regime-by-regime
    closed-form solution, its own event location, and the analytic Jacobian of the map with the saltation
    matrix [[1, 0], [-2ζ, 1]] at impacts; nothing shared with the kernel."""
    import pwl_oscillator as exact

    p = exact.Params(F=0.1, eps=0.06, zeta=0.05, D=1.0, omega=omega)
    x_exact, _, ok = exact.find_periodic_orbit(np.array(start, dtype=float), p)
    assert ok
    mu_exact = exact.floquet_multipliers(x_exact, p)
    cfg = cfg_of(OSCILLATOR, f"parameters.omega={omega}")
    state = cfg.initial.state(cfg.parameters)
    state[12:] = x_exact
    orbit = periodic_orbit(cfg, model_tables(cfg), state, 1)
    assert orbit.period == 1 and orbit.impact_counts() == (impacts, 0)
    np.testing.assert_allclose(orbit.state[12:], x_exact, atol=1e-9)
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers), np.sort_complex(mu_exact), atol=1e-8)


def _linear_default(omega, zeta, *sets):
    return cfg_of(LINEAR, f"parameters.omega={omega}", "parameters.F=0.5", "parameters.epsilon=0.01",
                  f"parameters.zeta={zeta}", *sets)


def _multiplier_error(orbit, omega, zeta):
    exact = np.exp((-zeta + 1j * math.sqrt(1 - zeta * zeta)) * 2 * math.pi / omega)
    return np.max(np.abs(np.sort_complex(orbit.multipliers) - np.sort_complex([exact, exact.conjugate()]))) / abs(exact)


@pytest.mark.parametrize("omega", [0.3, 0.5, 0.7, 1.3, 2.4])
def test_multipliers_at_the_default_tolerance_are_exact_to_1e_7(omega):
    """The linear regime's exact multipliers exp((−ζ ± i√(1 − ζ²)) T) to 1e-7 relative, and its exponent −ζ, at
    the default tolerances (rtol 1e-8) with the tangent in the error norm; ω = 0.3 is the slow, lightly damped
    case, a mesh period of 21 time units."""
    zeta = 0.05
    cfg = _linear_default(omega, zeta, "integration.tangent_error=true")
    assert cfg.integration.rtol == 1e-8
    orbit = periodic_orbit(cfg, model_tables(cfg), cfg.initial.state(cfg.parameters), 1)
    assert _multiplier_error(orbit, omega, zeta) < 1e-7 and orbit.exponent == pytest.approx(-zeta, rel=2e-7)


def test_without_the_tangent_in_the_error_norm_the_multipliers_are_off():
    """With ``tangent_error = false`` (the default) the state alone sets the steps, and at ω = 0.3 the fundamental matrix is 5e-5
    off: the bound of 1e-5 it does not come under shows that the check above can fail."""
    omega, zeta = 0.3, 0.05
    cfg = _linear_default(omega, zeta, "integration.tangent_error=false")
    orbit = periodic_orbit(cfg, model_tables(cfg), cfg.initial.state(cfg.parameters), 1)
    assert _multiplier_error(orbit, omega, zeta) > 1e-5


@pytest.mark.parametrize("omega, start", [(0.7, (1.15658, 0.00544)), (0.7, (0.61616, 0.09506)), (0.3, (1.1, 0.0)),
                                          (1.2, (0.9, 0.5))])
def test_impacting_multipliers_at_the_default_tolerance(omega, start):
    """The backlash oscillator's exact multipliers (saltation at every impact) to 1e-7 relative at the default
    tolerances (rtol 1e-8), with the tangent in the error norm."""
    import pwl_oscillator as exact

    p = exact.Params(F=0.1, eps=0.06, zeta=0.05, D=1.0, omega=omega)
    x_exact, _, ok = exact.find_periodic_orbit(np.array(start, dtype=float), p)
    assert ok
    mu_exact = np.sort_complex(exact.floquet_multipliers(x_exact, p))
    cfg = cfg_of(OSCILLATOR[:-2], f"parameters.omega={omega}", "integration.tangent_error=true")
    assert cfg.integration.rtol == 1e-8
    state = cfg.initial.state(cfg.parameters)
    state[12:] = x_exact
    orbit = periodic_orbit(cfg, model_tables(cfg), state, 1)
    assert orbit.period == 1
    assert np.max(np.abs(np.sort_complex(orbit.multipliers) - mu_exact)) < 1e-7 * np.max(np.abs(mu_exact))

"""The exact-switching integrator against closed-form solutions.

Oracles: the forced response of the damped linear oscillator (teeth always in contact), the
double integral of the excitation in free flight (contact impossible), straight-line motion
through the bearing clearances (several switches inside one maximal step), and the exact
crossing time of a parabola that grazes x_n = D between two interpolant samples.
"""

import math

import numpy as np
import pytest

from bevelsweep.dynamics.model import G_BEARING
from bevelsweep.errors import Status
from bevelsweep.analysis.point import simulate_point

from helpers import FIXED, LINEAR, cfg_of, trajectory


def _steady(omega, F, eps, zeta, D, t):
    """x_n, ẋ_n of the steady forced response of ẍ + 2ζẋ + (x − D) = F + εω² cos ωt."""
    H = eps * omega ** 2 / (1 - omega ** 2 + 2j * zeta * omega)
    e = np.exp(1j * omega * t)
    return D + F + (H * e).real, (1j * omega * H * e).real, abs(H)


@pytest.mark.parametrize("omega", [0.6, 1.3, 2.5])
def test_linear_limit_matches_the_damped_forced_oscillator(omega):
    F, eps, zeta, D = 0.5, 0.05, 0.05, 1.0
    cfg = cfg_of(LINEAR, f"parameters.omega={omega}", f"parameters.F={F}",
                 f"parameters.epsilon={eps}", f"parameters.zeta={zeta}",
                 "integration.rtol=1e-12", "integration.atol=1e-14",
                 "integration.transient_periods=0", "integration.record_periods=30",
                 "output.trajectory_samples_per_period=32")
    x0, v0, amp = _steady(omega, F, eps, zeta, D, 0.0)
    assert amp < F  # the teeth never separate
    state = cfg.initial.state(cfg.parameters)
    state[12], state[13] = x0, v0
    res = simulate_point(cfg, state, trajectory=True)
    assert res.status == Status.OK and res.label == "1-0-0"
    T = 2 * math.pi / omega
    t = T * np.arange(1, 31)
    xs, vs, _ = _steady(omega, F, eps, zeta, D, t)
    assert np.max(np.abs(res.strobe[:, 12] - xs)) < 1e-8
    assert np.max(np.abs(res.strobe[:, 13] - vs)) < 1e-8
    # the steady amplitude, by least squares on the dense samples of the last 10 periods
    tr = res.trajectory
    sel = tr["t"] > 20 * T
    basis = np.column_stack([np.ones(sel.sum()), np.cos(omega * tr["t"][sel]), np.sin(omega * tr["t"][sel])])
    coef = np.linalg.lstsq(basis, tr["state"][sel, 12], rcond=None)[0]
    assert abs(math.hypot(coef[1], coef[2]) - amp) < 1e-8
    assert abs(coef[0] - (D + F)) < 1e-8


@pytest.mark.parametrize("dofs", ["torsional", "torsional-bending-axial"])
def test_free_flight_is_the_double_integral_of_the_excitation(dofs):
    omega, F, eps = 1.7, 0.02, 0.3
    cfg = cfg_of(FIXED, f"model.dofs={dofs}", "parameters.D=1e5", f"parameters.omega={omega}",
                 f"parameters.F={F}", f"parameters.epsilon={eps}", "initial.x_n=0.5",
                 "initial.dx_n=-0.1", "integration.rtol=1e-11", "integration.atol=1e-13",
                 "integration.transient_periods=0", "integration.record_periods=40",
                 "lyapunov.enabled=false", "output.trajectory_samples_per_period=16")
    res = simulate_point(cfg, trajectory=True)
    assert res.status == Status.OK
    assert res.drive.size == 0 and res.back.size == 0

    def exact(t):
        return 0.5 - 0.1 * t + 0.5 * F * t ** 2 + eps * (1 - np.cos(omega * t))

    tr = res.trajectory
    scale = 1 + np.max(np.abs(tr["state"][:, 12]))
    assert np.max(np.abs(tr["state"][:, 12] - exact(tr["t"]))) < 1e-9 * scale
    T = 2 * math.pi / omega
    assert np.max(np.abs(res.strobe[:, 12] - exact(T * np.arange(1, 41)))) < 1e-9 * scale
    # nothing pushes the bearings: they stay at rest
    assert np.all(res.strobe[:, :12] == 0.0)


def test_recorded_impacts_sit_on_the_backlash_boundary():
    cfg = cfg_of(FIXED, "parameters.omega=1.3", "integration.transient_periods=100",
                 "integration.record_periods=100", "lyapunov.enabled=false")
    res = simulate_point(cfg)
    assert res.status == Status.OK and res.drive.shape[0] > 50
    assert np.max(np.abs(res.drive[:, 12] - cfg.parameters.D)) < 1e-10
    assert np.all(res.drive[:, 13] > 0)
    cfg = cfg_of(FIXED, "model.dofs=torsional", "parameters.omega=1.2", "parameters.F=0.1",
                 "integration.transient_periods=100", "integration.record_periods=100",
                 "lyapunov.enabled=false")
    res = simulate_point(cfg)  # a 2-1-1 motion: one drive-side and one back-side impact
    assert res.back.shape[0] > 10 and res.drive.shape[0] > 10
    assert np.max(np.abs(res.drive[:, 12] - cfg.parameters.D)) < 1e-10
    assert np.max(np.abs(res.back[:, 12] + cfg.parameters.D)) < 1e-10
    assert np.all(res.back[:, 13] < 0)


def test_several_switches_inside_one_maximal_step():
    # no bearing stiffness or damping, no contact: every coordinate moves on a straight line,
    # which Dormand–Prince integrates exactly, so the error control takes whole-period steps
    omega = 2 * math.pi  # T = 1
    d = 0.5
    v = np.array([0.36, 0.42, 0.47, 0.55, 0.61, 0.68])
    cfg = cfg_of("parameters.D=1e4", f"parameters.d={d}", f"parameters.omega={omega}",
                 "parameters.F=0", "parameters.epsilon=0", "parameters.zeta=0",
                 "parameters.k_p=[0,0,0]", "parameters.k_g=[0,0,0]",
                 "parameters.zeta_p=[0,0,0]", "parameters.zeta_g=[0,0,0]",
                 "model.stiffness=constant", "model.friction=false", "integration.max_step=1.0",
                 "integration.rtol=1e-6", "integration.atol=1e-8", "lyapunov.enabled=false")
    state = np.zeros(14)
    state[0:12:2] = -2.0
    state[1:12:2] = v
    state[12] = 0.0
    tr = trajectory(cfg, state)
    tr.advance(12)
    # each coordinate crosses -d at (2 - d)/v and +d at (2 + d)/v: all within t in [2.2, 7]
    crossings = np.concatenate([(2 - d) / v, (2 + d) / v])
    per_period = np.bincount(np.floor(crossings).astype(int))
    assert per_period.max() >= 3  # several switches fall inside one period, hence one step
    assert tr.work["events"][0] == 12
    # one step per period, plus one more for every switch that cut a step short
    assert tr.work["steps"][0] <= 12 + 12 + 4
    t = tr.t
    np.testing.assert_allclose(tr.z[0:12:2], -2.0 + v * t, rtol=1e-13)
    assert np.all(tr.mode[G_BEARING:] == 1)  # every coordinate ended beyond +d


def test_a_grazing_excursion_between_samples_is_found():
    # free parabola x_n(t) = x0 + v0 t - a t²/2 peaking 1e-6 above D inside one step
    omega = 2 * math.pi
    D, a, v0 = 1.0, 0.4, 0.5
    peak = D + 1e-6
    x0 = peak - v0 ** 2 / (2 * a)
    cfg = cfg_of("model.dofs=torsional", "model.stiffness=constant", "model.friction=false",
                 f"parameters.D={D}", f"parameters.F={-a}", "parameters.epsilon=0",
                 f"parameters.omega={omega}", "integration.max_step=1.0",
                 "integration.rtol=1e-6", "integration.atol=1e-8", "lyapunov.enabled=false")
    state = np.zeros(14)
    state[12], state[13] = x0, v0
    tr = trajectory(cfg, state)
    rec = tr.advance(3, record=True)
    t_hit = (v0 - math.sqrt(v0 ** 2 - 2 * a * (D - x0))) / a
    assert rec.impacts.shape[0] >= 1
    first = rec.impacts[0]
    assert first[1] == 1  # a drive-side impact
    assert abs(first[0] - t_hit) < 1e-9
    assert abs(first[2 + 12] - D) < 1e-10


def test_failures_end_the_point_with_a_status():
    # free flight under a constant load leaves any bound: unbounded motion, not an exception
    res = simulate_point(cfg_of("parameters.D=1e9", "parameters.F=0.5", "integration.divergence=100",
                                "integration.transient_periods=200", "lyapunov.enabled=false"))
    assert res.status == Status.DIVERGED and res.label == "unbounded"
    res = simulate_point(cfg_of("integration.max_steps_per_period=100", "integration.rtol=1e-13",
                                "integration.atol=1e-15", "integration.transient_periods=5"))
    assert res.status == Status.TOO_MANY_STEPS and res.label == "failed"
    # a slow mesh with a tight bearing clearance switches about 30 times per period
    res = simulate_point(cfg_of("parameters.omega=0.2", "parameters.F=0.02", "parameters.d=0.02",
                                "integration.max_events_per_period=10", "integration.transient_periods=50"))
    assert res.status == Status.CHATTER
    # a tolerance that no step representable at t ~ 5e10 can meet: the step size underflows
    res = simulate_point(cfg_of("integration.rtol=1e-14", "integration.atol=1e-300", "integration.transient_periods=2",
                                "lyapunov.enabled=false"), t0_period=10**10)
    assert res.status == Status.STEP_UNDERFLOW and res.label == "failed"


def test_a_nonfinite_state_ends_the_run_with_nonfinite():
    cfg = cfg_of("lyapunov.enabled=false")
    state = cfg.initial.state(cfg.parameters)
    state[3] = math.nan  # the config refuses non-finite values: the kernel sees one only from code
    tr = trajectory(cfg, state)
    tr.advance(2)
    assert tr.status == Status.NONFINITE and tr.work["steps"][0] == 0

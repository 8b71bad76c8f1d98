"""bevelsweep's integrator against an independent reference integration (tests/reference_model.py).

The reference is plain numpy + scipy's DOP853 with one terminal event per switching surface.  It is first
checked against closed-form solutions (a linear oscillator in permanent contact, free flight to an impact,
a bearing in its dead zone), then compared with ``simulate_point`` over 50 mesh periods from t = 0:

* the full 14-state model (micro-element tables, friction on) at period-1 points with one drive-side impact
  per mesh period, which also cross the bearing clearances;
* the torsional model with the harmonic stiffness (κ = 0.3) at a period-3 point with drive- and back-side
  impacts.

The points are chosen where the 50-period transient is not sensitive: at strongly sensitive points (e.g.
torsional, harmonic, ω = 1.3, F = 0.02, ε = 0.2) the stroboscopic states of either integrator move by ~1e-5
between rtol = 1e-11 and rtol = 1e-14, and no comparison at 1e-7 is meaningful there.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from bevelsweep.config import load_config
from bevelsweep.analysis.point import mesh_tables, simulate_point

from reference_model import QUANTITIES, ReferenceModel

PERIODS = 50
TOL = 1e-7

COMMON = [
    "integration.transient_mode=fixed",
    "integration.rtol=1e-11",
    "integration.atol=1e-13",
    "integration.transient_periods=0",
    f"integration.record_periods={PERIODS}",
    "lyapunov.enabled=false",
]

FULL_POINTS = {
    "disengage-as-printed": ("configs/case_disengage.toml", ["model.coupling=as-printed"]),
    "backside": ("configs/case_backside.toml", []),
}

TORSIONAL_HARMONIC = [
    "model.dofs=torsional",
    "model.stiffness=harmonic",
    "model.stiffness_amplitude=0.3",
    "parameters.omega=2.0",
    "parameters.F=0.05",
    "parameters.epsilon=0.7",
]


def _config(path, overrides):
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    return load_config(None if path is None else root / path, list(overrides) + COMMON)


def _relative(a, b):
    return float(np.max(np.abs(a - b) / (1.0 + np.abs(b)))) if a.size else 0.0


def _compare(cfg):
    """Run bevelsweep and the reference from the same initial state; return both and the agreement figures."""
    bs = simulate_point(cfg)
    assert bs.status == 0, bs.message
    model = ReferenceModel.from_config(cfg)
    ref = model.run(cfg.initial.state(cfg.parameters), PERIODS, rtol=1e-12, atol=1e-12)
    return bs, ref


def _assert_agree(bs, ref):
    assert bs.strobe.shape == ref.strobe.shape == (PERIODS, 14)
    strobe_err = _relative(bs.strobe, ref.strobe)
    assert len(bs.drive_t) == len(ref.drive_t), (len(bs.drive_t), len(ref.drive_t))
    assert len(bs.back_t) == len(ref.back_t), (len(bs.back_t), len(ref.back_t))
    drive_err = float(np.max(np.abs(bs.drive_t - ref.drive_t), initial=0.0))
    back_err = float(np.max(np.abs(bs.back_t - ref.back_t), initial=0.0))
    state_err = max(_relative(bs.drive, ref.drive), _relative(bs.back, ref.back))
    msg = f"strobe {strobe_err:.2e}, drive times {drive_err:.2e}, back times {back_err:.2e}, impact states {state_err:.2e}"
    assert strobe_err < TOL, msg
    assert drive_err < TOL, msg
    assert back_err < TOL, msg
    assert state_err < TOL, msg


# --- the reference against closed forms ------------------------------------------------------------------------


def _flat_tables(side, phi):
    phi = np.asarray(phi, dtype=float)
    one = np.ones_like(phi)
    return {"k": one, "r_x": 0.3 * one, "r_y": 0.4 * one, "r_z": 0.8 * one, "h": one}


def _model(**kw):
    args = dict(
        omega=1.3,
        F=0.1,
        epsilon=0.0,
        zeta=0.05,
        D=1.0,
        d=1.0,
        zeta_q=[0.04] * 3 + [0.06] * 3,
        k_q=[0.16] * 3 + [0.2] * 3,
        coupling=np.zeros(6),
        kappa=0.0,
        breakpoints=[0.0, 0.3, 0.7, 1.0],  # no jumps, but the segmenting is exercised
        evaluate=_flat_tables,
        torsional=True,
        degree=4,
    )
    args.update(kw)
    return ReferenceModel(**args)


def test_reference_linear_oscillator_in_permanent_contact():
    # u = x_n − D:  ü + 2ζu̇ + u = F + εω² cos ωt,  u(0) = F, u̇(0) = 0; F large enough to keep contact.
    om, F, eps, zeta = 1.3, 2.0, 0.2, 0.05
    model = _model(omega=om, F=F, epsilon=eps, zeta=zeta)
    y0 = np.zeros(14)
    y0[12] = 1.0 + F
    res = model.run(y0, 10)
    A = eps * om**2 / (1.0 - om**2 + 2j * zeta * om)
    wd = np.sqrt(1.0 - zeta**2)
    c1 = -A.real
    c2 = (om * A.imag + zeta * c1) / wd
    t = res.strobe_t
    u = F + (A * np.exp(1j * om * t)).real + np.exp(-zeta * t) * (c1 * np.cos(wd * t) + c2 * np.sin(wd * t))
    du = (1j * om * A * np.exp(1j * om * t)).real + np.exp(-zeta * t) * (
        (-zeta * c1 + wd * c2) * np.cos(wd * t) + (-zeta * c2 - wd * c1) * np.sin(wd * t)
    )
    np.testing.assert_allclose(t, 2 * np.pi * np.arange(1, 11) / om, rtol=1e-15)
    np.testing.assert_allclose(res.strobe[:, 12], 1.0 + u, rtol=0, atol=1e-10)
    np.testing.assert_allclose(res.strobe[:, 13], du, rtol=0, atol=1e-10)
    assert len(res.drive_t) == len(res.back_t) == 0 and not res.events


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_reference_free_flight_to_impact(sign):
    # In the gap: x_n = F t²/2 + ε (1 − cos ωt) from rest at 0; the first impact is the root of |x_n| = D.
    om, F, eps = 1.3, 0.1 * sign, 0.05 * sign
    model = _model(omega=om, F=F, epsilon=eps)
    res = model.run(np.zeros(14), 2)
    x = lambda t: F * t**2 / 2 + eps * (1.0 - np.cos(om * t))  # noqa: E731
    t_hit = brentq(lambda t: abs(x(t)) - 1.0, 0.0, 10.0, xtol=1e-15)
    impacts, states = (res.drive_t, res.drive) if sign > 0 else (res.back_t, res.back)
    others = res.back_t if sign > 0 else res.drive_t
    assert len(impacts) >= 1 and len(others) == 0
    assert abs(impacts[0] - t_hit) < 1e-10
    assert abs(states[0, 12] - sign) < 1e-12
    assert abs(states[0, 13] - (F * t_hit + eps * om * np.sin(om * t_hit))) < 1e-10


def test_reference_bearing_dead_zone_and_coupling():
    # No contact (D large): q̈_j = −2ζ_j q̇_j while |q_j| ≤ d, so q_j = q0 + v0 (1 − e^{−2ζ_j t}) / (2ζ_j), and
    # ẍ_n = F + Σ c_j q̈_j gives x_n = x_n0 + F t²/2 + Σ c_j (q_j − q0_j − v0_j t).  q_0 leaves the dead zone at d.
    c = np.array([0.3, -0.2, 0.1, -0.3, 0.2, -0.1])
    model = _model(D=50.0, torsional=False, coupling=c, F=0.01)
    y0 = np.zeros(14)
    q0 = np.array([0.5, 0.0, -0.2, 0.1, 0.0, 0.0])
    v0 = np.array([0.2, 0.01, -0.01, 0.02, -0.02, 0.0])
    y0[0:12:2], y0[1:12:2] = q0, v0
    res = model.run(y0, 1)
    z = model.zeta_q
    first = res.events[0]
    t_cross = -np.log(1.0 - (1.0 - q0[0]) * 2 * z[0] / v0[0]) / (2 * z[0])
    assert first[1] == 4 and first[2] == 1.0  # q_0 − d turned positive
    assert abs(first[0] - t_cross) < 1e-10
    # Check the state just before: integrate to a time inside the dead zone for all coordinates.
    short = _model(D=50.0, torsional=False, coupling=c, F=0.01, omega=2 * np.pi / (0.9 * t_cross))
    s = short.run(y0, 1)
    t = s.strobe_t[0]
    q = q0 + v0 * (1.0 - np.exp(-2 * z * t)) / (2 * z)
    xn = 0.01 * t**2 / 2 + c @ (q - q0 - v0 * t)
    np.testing.assert_allclose(s.strobe[0, 0:12:2], q, atol=1e-12)
    np.testing.assert_allclose(s.strobe[0, 12], xn, atol=1e-12)


def test_reference_tables_reproduce_evaluate():
    cfg = _config(*FULL_POINTS["disengage-as-printed"])
    tables = mesh_tables(cfg)
    model = ReferenceModel.from_config(cfg, tables)
    rng = np.random.default_rng(1)
    phi = np.concatenate([rng.random(100), tables.breakpoints[:-1]])  # at a breakpoint: the right limit
    for side in (0, 1):
        ev = tables.evaluate(side, phi)
        mine = np.array([model.table_values(side, p) for p in phi])
        for i, q in enumerate(QUANTITIES):
            np.testing.assert_allclose(mine[:, i], ev[q], rtol=0, atol=1e-12, err_msg=f"{q}, side {side}")


# --- bevelsweep against the reference ------------------------------------------------------------------------


@pytest.mark.parametrize("point", sorted(FULL_POINTS))
def test_full_model_matches_reference(point):
    cfg = _config(*FULL_POINTS[point])
    assert cfg.model.dofs == "torsional-bending-axial" and cfg.model.stiffness == "micro-element"
    assert cfg.model.friction
    bs, ref = _compare(cfg)
    assert len(ref.drive_t) >= 40  # about one drive-side impact per mesh period
    assert any(i >= 4 for _, i, _ in ref.events)  # the bearing clearances are crossed too
    _assert_agree(bs, ref)


def test_full_model_with_mass_ratios_matches_reference():
    # the mass ratios multiply the mesh force of the bearing rows only: the reference writes them in its own rows
    cfg = _config("configs/case_disengage.toml", ["parameters.rho_p=0.35", "parameters.rho_g=0.22"])
    bs, ref = _compare(cfg)
    assert len(ref.drive_t) >= 40  # about one drive-side impact per mesh period
    assert any(i >= 4 for _, i, _ in ref.events)
    _assert_agree(bs, ref)
    # and they change the motion: the bearing excursions differ from those of the printed model
    printed = simulate_point(_config("configs/case_disengage.toml", []))
    assert np.max(np.abs(printed.strobe[:, :12] - bs.strobe[:, :12])) > 1e-2


def test_torsional_harmonic_with_backside_impacts_matches_reference():
    cfg = _config(None, TORSIONAL_HARMONIC)
    bs, ref = _compare(cfg)
    assert len(ref.back_t) >= 10 and len(ref.drive_t) >= 10
    # The bearing coordinates stay frozen.
    np.testing.assert_array_equal(bs.strobe[:, :12], 0.0)
    _assert_agree(bs, ref)

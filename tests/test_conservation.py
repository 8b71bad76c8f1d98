"""Energy and normal modes of the undamped, unforced 7-DOF model (consistent coupling).

With every damping and friction term off, ε = 0 and constant stiffness (one lumped contact,
h = 1, r = (a_x, a_y, a_z)), the consistent reading of the coupling makes the system a
Lagrangian one with unit masses:

    E = ½|q̇|² + ½u̇² + Σ_j ½ k_j f2(q_j)² + ½ k f(x_n)² − F u,   u = x_n − c·q,

which the integrator must conserve through contact changes and bearing-clearance crossings.
With the mass ratios ρ_j = m_e/m_j of the bearing rows (docs/model.md §5) the energy, in units of
m_e, weighs each bearing term by m_j/m_e = 1/ρ_j:

    E = ½ Σ_j q̇_j²/ρ_j + ½u̇² + Σ_j ½ (k_j/ρ_j) f2(q_j)² + ½ k f(x_n)² − F u.

Without clearance (d = 0) and with the teeth in contact the system is linear; its normal modes
follow from the Hessian of E and the mass matrix diag(1/ρ_j, 1), and a motion started on one mode
must stay on it at its frequency.
"""

import math

import numpy as np
import pytest
import scipy.linalg

from bevelsweep.analysis.point import simulate_point
from bevelsweep.gear.coupling import coupling_vector

from helpers import FIXED, LINEAR, cfg_of

UNDAMPED = [
    "model.stiffness=constant", "model.friction=false", "model.coupling=consistent",
    "parameters.zeta=0", "parameters.zeta_p=[0,0,0]", "parameters.zeta_g=[0,0,0]",
    "parameters.epsilon=0", "lyapunov.enabled=false",
]


RATIOS = [(1.0, 1.0), (0.3, 0.2), (2.5, 0.6)]  # (rho_p, rho_g): the printed model, light and heavy members


def _rho(par):
    return np.repeat([par.rho_p, par.rho_g], 3)


def energy(states, c, par):
    q, qd = states[:, 0:12:2], states[:, 1:12:2]
    x, xd = states[:, 12], states[:, 13]
    u, ud = x - q @ c, xd - qd @ c
    rho = _rho(par)
    kb = np.array(par.k_p + par.k_g)
    d, D = par.d, par.D
    f2 = np.where(q > d, q - d, np.where(q < -d, q + d, 0.0))
    f = np.where(x > D, x - D, np.where(x < -D, x + D, 0.0))
    return (0.5 * (qd ** 2 / rho).sum(1) + 0.5 * ud ** 2 + 0.5 * (kb / rho * f2 ** 2).sum(1) + 0.5 * f ** 2
            - par.F * u)


@pytest.mark.parametrize("rho", RATIOS, ids=lambda r: f"rho={r[0]:g},{r[1]:g}")
def test_energy_is_conserved_over_1000_mesh_periods(rho):
    cfg = cfg_of(UNDAMPED, "parameters.F=0.1", "parameters.omega=1.3", f"parameters.rho_p={rho[0]}",
                 f"parameters.rho_g={rho[1]}",
                 "integration.rtol=1e-12", "integration.atol=1e-14",
                 "integration.transient_periods=0", "integration.record_periods=1000")
    state = cfg.initial.state(cfg.parameters)  # bearings at rest inside their clearance
    state[13] = 0.05
    res = simulate_point(cfg, state)
    c = coupling_vector(cfg.gear, "consistent")
    E = energy(res.strobe, c, cfg.parameters)
    E0 = energy(state[None, :], c, cfg.parameters)[0]
    # the motion does cross the bearing clearances (the conservation is not trivial)
    assert res.events > 100
    scale = abs(E0)
    assert scale > 1e-3
    assert np.max(np.abs(E - E0)) / scale < 1e-8


@pytest.mark.parametrize("rho", RATIOS, ids=lambda r: f"rho={r[0]:g},{r[1]:g}")
def test_small_oscillations_follow_the_normal_modes(rho):
    """The motion from a start on mode i, recorded from t = 0 (the fixed mode with no transient: the start's own
    oscillation, not a periodic orbit the converged mode would refine), stays on mode i at its frequency."""
    F = 0.5
    cfg = cfg_of(UNDAMPED, FIXED, f"parameters.F={F}", "parameters.d=0", "parameters.omega=1.3",
                 f"parameters.rho_p={rho[0]}", f"parameters.rho_g={rho[1]}",
                 "integration.rtol=1e-12", "integration.atol=1e-14",
                 "integration.transient_periods=0", "integration.record_periods=150",
                 "output.trajectory_samples_per_period=64")
    par = cfg.parameters
    c = coupling_vector(cfg.gear, "consistent")
    kb = np.array(par.k_p + par.k_g)
    rho = _rho(par)
    w = np.append(c, 1.0)  # x_n - D = w·(q, u) - D
    H = np.diag(np.append(kb / rho, 0.0)) + np.outer(w, w)  # Hessian of E in X = (q, u), k = 1
    M = np.diag(np.append(1.0 / rho, 1.0))  # the kinetic energy ½ Ẋ·M Ẋ
    lam, modes = scipy.linalg.eigh(H, M)  # M-orthonormal modes
    q_eq = -c * F * rho / kb
    u_eq = par.D + F - c @ q_eq
    X_eq = np.append(q_eq, u_eq)
    amp = 1e-3
    for i in range(7):
        X0 = X_eq + amp * modes[:, i]
        state = np.zeros(14)
        state[0:12:2] = X0[:6]
        state[12] = X0[6] + c @ X0[:6]
        res = simulate_point(cfg, state, trajectory=True)
        tr = res.trajectory
        assert np.all(tr["contact"] == 1)
        Y = tr["state"]
        X = np.column_stack([Y[:, 0:12:2], Y[:, 12] - Y[:, 0:12:2] @ c]) - X_eq
        eta = X @ (M @ modes)  # modal coordinates
        others = np.delete(eta, i, axis=1)
        assert np.max(np.abs(others)) < 1e-8 * amp / 1e-3  # the motion stays on mode i
        # frequency from the zero crossings of the modal coordinate
        e = eta[:, i]
        idx = np.nonzero(np.sign(e[1:]) != np.sign(e[:-1]))[0]
        tc = tr["t"][idx] - e[idx] * (tr["t"][idx + 1] - tr["t"][idx]) / (e[idx + 1] - e[idx])
        measured = math.pi * (len(tc) - 1) / (tc[-1] - tc[0])
        assert measured == pytest.approx(math.sqrt(lam[i]), rel=2e-5)


def test_with_unit_ratios_the_field_is_the_printed_field_bit_for_bit():
    """ρ = 1 multiplies by 1.0 (exact): the field equals the printed Eq. 43, written out here in the kernel's order
    of operations, bit for bit, in every contact state, with the tangent rows."""
    import bevelsweep.dynamics.model as md
    from bevelsweep.analysis.point import model_tables, pack_params

    cfg = cfg_of("parameters.omega=1.7")
    p = pack_params(cfg)
    assert p[md.P_RHO_P] == p[md.P_RHO_G] == 1.0 and p[md.P_NH] == 0.0 and p.size == md.N_PARAMS
    tables = model_tables(cfg)
    rng = np.random.default_rng(7)
    for trial in range(200):
        z = rng.normal(size=28) * 2.0
        t = rng.uniform(0.0, 2 * math.pi / p[md.P_OMEGA])
        seg = int(np.searchsorted(tables.breakpoints, p[md.P_OMEGA] * t / (2 * math.pi), side="right") - 1)
        mode = rng.integers(-1, 2, size=md.N_MODE).astype(np.int64)
        mode[md.G_FORCE] = mode[md.G_BACKLASH] if trial % 3 else -mode[md.G_BACKLASH]
        tab = np.zeros(md.TAB_SIZE)
        args = md.FieldArgs(p, tables.breakpoints, tables.coef, mode, 0, seg, tab)
        out = np.zeros(28)
        Fm = md.rhs(t, z, 28, args, out)
        contact = md.contact_of(mode)
        # the printed field, operation by operation
        if contact != 0:
            md.table_eval(tables.coef, tables.breakpoints, 0 if contact > 0 else 1, seg,
                          md.phase(t, p[md.P_OMEGA], 0), md.NQ_KERNEL, tab)
            K = tab[0] * 1.0
            delta = z[12] - p[md.P_D] if contact > 0 else z[12] + p[md.P_D]
            F_print = K * delta + 2.0 * p[md.P_ZETA] * z[13]
            hh = tab[4]
        else:
            F_print, hh, K = 0.0, 0.0, 0.0
        acc, dacc = 0.0, 0.0
        dF = K * z[14 + 12] + 2.0 * p[md.P_ZETA] * z[14 + 13] if contact != 0 else 0.0
        for j in range(6):
            q = z[2 * j]
            reg = mode[md.G_BEARING + j]
            f2 = q - p[md.P_DB] if reg > 0 else (q + p[md.P_DB] if reg < 0 else 0.0)
            a = -2.0 * p[md.P_ZB + j] * z[2 * j + 1] - p[md.P_KB + j] * f2
            da = -2.0 * p[md.P_ZB + j] * z[14 + 2 * j + 1] - (p[md.P_KB + j] * z[14 + 2 * j] if reg != 0 else 0.0)
            if contact != 0:
                a += md.FORCE_SIGN[j] * tab[1 + j % 3] * F_print
                da += md.FORCE_SIGN[j] * tab[1 + j % 3] * dF
            assert out[2 * j + 1] == a and out[14 + 2 * j + 1] == da
            acc += p[md.P_C + j] * a
            dacc += p[md.P_C + j] * da
        w = p[md.P_OMEGA]
        assert Fm == F_print
        assert out[13] == p[md.P_F] + p[md.P_EPS] * w * w * math.cos(w * t) - hh * F_print + acc
        assert out[14 + 13] == -hh * dF + dacc


@pytest.mark.parametrize("omega", [0.5, 1.3, 2.1])
def test_an_undamped_oscillation_keeps_its_energy_in_the_converged_mode(omega):
    """x'' + (x − D) = F (single DOF, ζ = ε = 0) from x = D + F + a: every motion is a circle
    (x − D − F)² + ẋ² = a² around the equilibrium, a neutral one (|μ| = 1). The converged mode must record the
    start's own circle, not refine it onto the equilibrium it never approaches: the record keeps the start's
    energy. At ω = 0.5 the free period is half the mesh period, so every circle is a period-1 orbit and the label
    1-0-0 is right; at 1.3 and 2.1 nothing is periodic. At the default tolerance, with steps of a quarter period,
    the integrator's own energy drift is 4e-6 a² a period, 5e-3 over the 1100 periods: within the check's 1e-2,
    while the equilibrium has none of the start's energy. The margin that tells a neutral orbit from an attracting
    one needs multipliers resolved to better than it: the tangent in the error norm (without it the equilibrium's
    multipliers, integrated in steps of a quarter period at rest, are 1e-2 off)."""
    a = 1e-3
    cfg = cfg_of(LINEAR, "parameters.zeta=0", "parameters.epsilon=0", "parameters.F=0.5", f"parameters.omega={omega}",
                 "integration.tangent_error=true")
    state = cfg.initial.state(cfg.parameters)
    state[12], state[13] = cfg.parameters.D + cfg.parameters.F + a, 0.0
    res = simulate_point(cfg, state)
    r2 = (res.strobe[:, 12] - cfg.parameters.D - cfg.parameters.F) ** 2 + res.strobe[:, 13] ** 2
    assert res.strobe.shape[0] >= 12
    np.testing.assert_allclose(r2, a * a, rtol=1e-2)
    assert (res.label == "1-0-0") == (omega == 0.5)

"""Energy and normal modes of the undamped, unforced 7-DOF model (consistent coupling).

With every damping and friction term off, ε = 0 and constant stiffness (one lumped contact,
h = 1, r = (a_x, a_y, a_z)), the consistent reading of the coupling makes the system a
Lagrangian one with unit masses:

    E = ½|q̇|² + ½u̇² + Σ_j ½ k_j f2(q_j)² + ½ k f(x_n)² − F u,   u = x_n − c·q,

which the integrator must conserve through contact changes and bearing-clearance crossings.
Without clearance (d = 0) and with the teeth in contact the system is linear; its normal modes
follow from the Hessian of E, and a motion started on one mode must stay on it at its frequency.
"""

import math

import numpy as np
import pytest

from bevelsweep.analysis.point import simulate_point
from bevelsweep.gear.coupling import coupling_vector

from helpers import cfg_of

UNDAMPED = [
    "model.stiffness=constant", "model.friction=false", "model.coupling=consistent",
    "parameters.zeta=0", "parameters.zeta_p=[0,0,0]", "parameters.zeta_g=[0,0,0]",
    "parameters.epsilon=0", "lyapunov.enabled=false",
]


def energy(states, c, par):
    q, qd = states[:, 0:12:2], states[:, 1:12:2]
    x, xd = states[:, 12], states[:, 13]
    u, ud = x - q @ c, xd - qd @ c
    kb = np.array(par.k_p + par.k_g)
    d, D = par.d, par.D
    f2 = np.where(q > d, q - d, np.where(q < -d, q + d, 0.0))
    f = np.where(x > D, x - D, np.where(x < -D, x + D, 0.0))
    return 0.5 * (qd ** 2).sum(1) + 0.5 * ud ** 2 + 0.5 * (kb * f2 ** 2).sum(1) + 0.5 * f ** 2 - par.F * u


def test_energy_is_conserved_over_1000_mesh_periods():
    cfg = cfg_of(UNDAMPED, "parameters.F=0.1", "parameters.omega=1.3",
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


def test_small_oscillations_follow_the_normal_modes():
    F = 0.5
    cfg = cfg_of(UNDAMPED, f"parameters.F={F}", "parameters.d=0", "parameters.omega=1.3",
                 "integration.rtol=1e-12", "integration.atol=1e-14",
                 "integration.transient_periods=0", "integration.record_periods=150",
                 "output.trajectory_samples_per_period=64")
    par = cfg.parameters
    c = coupling_vector(cfg.gear, "consistent")
    kb = np.array(par.k_p + par.k_g)
    w = np.append(c, 1.0)  # x_n - D = w·(q, u) - D
    H = np.diag(np.append(kb, 0.0)) + np.outer(w, w)  # Hessian of E in X = (q, u), k = 1
    lam, modes = np.linalg.eigh(H)
    q_eq = -c * F / kb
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
        eta = X @ modes  # modal coordinates
        others = np.delete(eta, i, axis=1)
        assert np.max(np.abs(others)) < 1e-8 * amp / 1e-3  # the motion stays on mode i
        # frequency from the zero crossings of the modal coordinate
        e = eta[:, i]
        idx = np.nonzero(np.sign(e[1:]) != np.sign(e[:-1]))[0]
        tc = tr["t"][idx] - e[idx] * (tr["t"][idx + 1] - tr["t"][idx]) / (e[idx + 1] - e[idx])
        measured = math.pi * (len(tc) - 1) / (tc[-1] - tc[0])
        assert measured == pytest.approx(math.sqrt(lam[i]), rel=2e-5)

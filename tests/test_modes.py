"""Linear modes against independent eigen-analyses.

- The kernel's own right-hand side (dynamics/model.py), with the mesh tables replaced by constant tables
  of their cycle means (the means by adaptive quadrature between the breakpoints, not by the module's
  Gauss rule), differenced about the equilibrium: the second-order matrices M = I, C, K, and the quadratic
  eigenproblem (λ² M + λ C + K) φ = 0 solved on its companion pencil by scipy.linalg.eig.
- The undamped, friction-free, lumped model with the consistent coupling is Lagrangian (docs/model.md §5):
  K = diag(k_j/ρ_j) + w wᵀ, M = diag(1/ρ_j, 1) on (q, u), w = (c, 1); scipy.linalg.eigh gives ω².
- Torsional model with one lumped contact: ẍ + 2ζẋ + x = 0, so ω = 1 exactly and ζ the mesh damping.
- A 2-DOF system written out by hand: one bearing coupled to the mesh.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from bevelsweep.analysis.inputs import mesh_tables, pack_params
from bevelsweep.analysis.modes import COORDINATES, linear_modes, modes_of, state_matrix, Linearisation
from bevelsweep.dynamics import layout as ly
from bevelsweep.dynamics import model as md
from bevelsweep.dynamics.kernel_tables import KernelTables
from bevelsweep.gear.coupling import coupling_vector
from bevelsweep.gear.tables import lumped_tables

from helpers import cli, cfg_of

UNFORCED = ["parameters.epsilon=0"]
UNDAMPED = ["parameters.zeta=0", "parameters.zeta_p=[0,0,0]", "parameters.zeta_g=[0,0,0]"]


def _quad_means(tables):
    """Cycle means of k, r_x, r_y, r_z, h on the drive side by scipy.integrate.quad between the breakpoints."""
    out = {}
    bp = tables.breakpoints
    for q in ("k", "r_x", "r_y", "r_z", "h"):
        total = 0.0
        for a, b in zip(bp[:-1], bp[1:]):
            mid = 0.5 * (a + b)
            f = lambda x, a=a, b=b, mid=mid: float(tables.evaluate(0, mid + (x - mid) * (1 - 1e-13))[q])
            total += scipy.integrate.quad(f, a, b, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
        out[q] = total
    return out


def _constant_kernel_tables(gear, means):
    lumped = lumped_tables(gear)
    coef = np.zeros_like(lumped.coef)
    for n, q in enumerate(("k", "r_x", "r_y", "r_z", "h")):
        coef[:, 0, n, 0] = means[q]
    return KernelTables.from_mesh(dataclasses.replace(lumped, coef=coef))


def _kernel_pencil(cfg):
    """(λ of the quadratic eigenproblem from the differenced kernel, the residual of the field at equilibrium)."""
    means = _quad_means(mesh_tables(cfg))
    kt = _constant_kernel_tables(cfg.gear, means)
    p = pack_params(cfg)
    lin = linear_modes(cfg).linearisation
    y0 = lin.equilibrium
    mode = np.zeros(ly.N_MODE, dtype=np.int64)
    mode[ly.G_BACKLASH] = mode[ly.G_FORCE] = 1
    for j in range(ly.N_BEARINGS):
        mode[ly.G_BEARING + j] = 1 if (p[ly.P_DB] == 0.0 or y0[2 * j] > 0) else -1
    args = md.FieldArgs(p, kt.breakpoints, kt.coef, mode, 0, 0, np.zeros(ly.TAB_SIZE))

    def f(z):
        out = np.zeros(ly.N_STATE)
        md.rhs(0.0, z, ly.N_STATE, args, out)
        return out

    J = np.zeros((ly.N_STATE, ly.N_STATE))
    h = 1e-6
    for i in range(ly.N_STATE):
        e = np.zeros(ly.N_STATE)
        e[i] = h
        J[:, i] = (f(y0 + e) - f(y0 - e)) / (2 * h)
    pos, vel = np.arange(0, 14, 2), np.arange(1, 14, 2)
    if cfg.model.dofs == "torsional":
        pos, vel = pos[-1:], vel[-1:]
    K = -J[np.ix_(vel, pos)]  # the acceleration rows are the velocity indices
    C = -J[np.ix_(vel, vel)]
    n = pos.size
    eye, zero = np.eye(n), np.zeros((n, n))
    a = np.block([[zero, eye], [-K, -C]])
    b = np.block([[eye, zero], [zero, eye]])  # M = I: the kernel's accelerations are explicit
    lam = scipy.linalg.eig(a, b, right=False)
    return lam, f(y0)


def _freqs(lam):
    lam = lam[lam.imag > 1e-12 * abs(lam)]
    return np.sort(np.abs(lam)), np.array([-v.real / abs(v) for v in sorted(lam, key=abs)])


CASES = {  # unforced (ε = 0), so that the equilibrium is one of the kernel's field at every time
    "paper": ("configs/paper.toml", UNFORCED),
    "physical": ("configs/physical.toml", ["physical.te_amplitude_um=0"]),
    "as-printed": ("configs/paper.toml", UNFORCED + ["model.coupling=as-printed"]),
    "rho": ("configs/paper.toml", UNFORCED + ["parameters.rho_p=0.35", "parameters.rho_g=0.22", "parameters.d=0"]),
    "torsional": ("configs/paper.toml", UNFORCED + ["model.dofs=torsional"]),
}


@pytest.mark.parametrize("case", CASES)
def test_frequencies_and_damping_equal_the_differenced_kernel(case):
    path, sets = CASES[case]
    cfg = cfg_of(sets, path=path)
    lam, residual = _kernel_pencil(cfg)
    assert np.max(np.abs(residual)) < 1e-12  # the equilibrium is one of the kernel's field
    w_ref, z_ref = _freqs(lam)
    modes = linear_modes(cfg).modes
    w = np.array([m.omega for m in modes])
    z = np.array([m.zeta for m in modes])
    assert w.size == w_ref.size == (1 if case == "torsional" else 7)
    np.testing.assert_allclose(w, w_ref, rtol=1e-8)
    np.testing.assert_allclose(z, z_ref, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("rho", [(1.0, 1.0), (0.3, 0.2), (2.5, 0.6)])
def test_undamped_lumped_modes_are_those_of_the_lagrangian(rho):
    cfg = cfg_of(UNFORCED, UNDAMPED, "model.stiffness=constant", "model.friction=false", "parameters.d=0",
                 f"parameters.rho_p={rho[0]}", f"parameters.rho_g={rho[1]}", "parameters.k_p=[0.16,0.3,0.5]",
                 "parameters.k_g=[0.2,0.7,1.1]")
    par = cfg.parameters
    c = coupling_vector(cfg.gear, "consistent")
    r6 = np.repeat([par.rho_p, par.rho_g], 3)
    w = np.append(c, 1.0)
    K = np.diag(np.append(np.array(par.k_p + par.k_g) / r6, 0.0)) + np.outer(w, w)
    M = np.diag(np.append(1.0 / r6, 1.0))
    ref = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))
    modes = linear_modes(cfg).modes
    np.testing.assert_allclose([m.omega for m in modes], ref, rtol=1e-10)
    assert max(abs(m.zeta) for m in modes) < 1e-12  # undamped: ζ = 0


def test_undamped_full_model_has_zero_damping_ratios():
    cfg = cfg_of(UNDAMPED, path="configs/paper.toml")
    modes = linear_modes(cfg).modes
    assert len(modes) == 7
    # friction makes the mean stiffness non-symmetric, but without velocity terms λ² are the eigenvalues of −K:
    # real and negative here, so every λ is imaginary
    assert max(abs(m.zeta) for m in modes) < 1e-12


def test_torsional_lumped_contact_has_omega_one_exactly():
    cfg = cfg_of("model.dofs=torsional", "model.stiffness=constant", "parameters.zeta=0.07")
    (m,) = linear_modes(cfg).modes
    assert abs(m.omega - 1.0) < 4e-16
    assert abs(m.zeta - 0.07) < 1e-15
    assert m.dominant == ("x_n",)
    undamped = linear_modes(cfg_of("model.dofs=torsional", "model.stiffness=constant", "parameters.zeta=0")).modes
    assert undamped[0].omega == 1.0 and undamped[0].zeta == 0.0


def test_torsional_micro_element_mode_is_the_square_root_of_mean_h():
    cfg = cfg_of("model.dofs=torsional", "parameters.zeta=0", path="configs/paper.toml")
    (m,) = linear_modes(cfg).modes
    h = _quad_means(mesh_tables(cfg))["h"]
    assert abs(m.omega - math.sqrt(h)) < 1e-12


def test_two_degrees_of_freedom_by_hand():
    """One bearing q (stiffness k1, ratio ρ) on the mesh with coupling c and force share r: undamped,

        q̈ = −k1 q + ρ r k x,     ẍ = −c k1 q − (h − c ρ r) k x,

    so ω⁴ − [k1 + (h − cρr) k] ω² + k1 h k = 0."""
    k1, rho, r, c, h, k = 0.3, 0.4, 0.6, -0.6, 1.1, 1.0
    p = np.zeros(ly.N_PARAMS)
    p[ly.P_KB] = k1
    p[ly.P_KB + 1:ly.P_KB + 6] = 5.0  # uncoupled: r = 0 for the others and c = 0
    p[ly.P_C] = c
    p[ly.P_RHO_P] = p[ly.P_RHO_G] = rho
    means = {"k": k, "r_x": r, "r_y": 0.0, "r_z": 0.0, "h": h}
    A = state_matrix(p, means)
    A[:, 6:12] = A[6:12, :] = 0.0  # drop x_g … so that the ``r_x`` row of the gear is not coupled
    keep = (0, 1, 12, 13)
    lin = Linearisation(matrix=A[np.ix_(keep, keep)], columns=keep, means=means, equilibrium=None,
                        bearing_slopes=np.ones(6), note="")
    tr, det = k1 + (h - c * rho * r) * k, k1 * h * k
    disc = math.sqrt(tr * tr - 4 * det)
    ref = sorted([math.sqrt((tr - disc) / 2), math.sqrt((tr + disc) / 2)])
    modes = modes_of(lin).modes
    np.testing.assert_allclose([m.omega for m in modes], ref, rtol=1e-13)
    # the shape: from the q row, (k1 − ω²) q = ρ r k x
    for m in modes:
        q, x = m.shape[0], m.shape[COORDINATES.index("x_n")]
        assert abs((k1 - m.omega ** 2) * q - rho * r * k * x) < 1e-12


def test_physical_frequencies_are_the_mesh_frequencies_of_the_speeds():
    from bevelsweep.analysis.modes import modes_report
    from bevelsweep.gear.physical import scales

    cfg = cfg_of(path="configs/physical.toml")
    rep = modes_report(cfg)
    sc = scales(cfg)
    for m in rep["modes"]:
        assert abs(m["frequency_Hz"] - m["omega"] * sc.omega_n / (2 * math.pi)) < 1e-9 * m["frequency_Hz"]
        assert abs(m["speed_rpm"] - 60.0 * m["frequency_Hz"] / cfg.gear.teeth[0]) < 1e-9 * m["speed_rpm"]


def test_modes_command_text_and_json():
    r = cli("modes", "configs/physical.toml", "--json")
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert len(data["modes"]) == 7 and data["modes"][-1]["dominant"][0] == "x_n"
    assert 19000 < data["modes"][-1]["speed_rpm"] < 21000
    t = cli("modes", "--set", "model.dofs=torsional", "--set", "model.stiffness=constant")
    assert t.returncode == 0, t.stderr
    assert "1.000000" in t.stdout and "x_n" in t.stdout
    bad = cli("modes", "--set", "model.dofs=wobbly")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr

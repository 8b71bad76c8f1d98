"""Reference integration of the 14-state gear dynamics model, in plain numpy and scipy.

This is a deliberately simple, independent implementation of the equations of motion, used by
``tests/test_reference.py`` to check the production integrator.  It favours transparency over speed:

* the vector field of one contact state is written out directly (:meth:`ReferenceModel.rhs`);
* the integration is done by :func:`scipy.integrate.solve_ivp` (DOP853) one smooth piece at a time: the
  mesh cycle is cut at the table breakpoints, and every switching surface is a terminal event, so the field
  is fixed and smooth inside every ``solve_ivp`` call;
* the discrete state is the vector of signs of the switching functions; a located event flips the sign of the
  surface that was crossed, and the contact state and bearing pieces are derived from the signs.

State y (14): x_p, ẋ_p, y_p, ẏ_p, z_p, ż_p, x_g, ẋ_g, y_g, ẏ_g, z_g, ż_g, x_n, ẋ_n; the bearing coordinates
q = (x_p, y_p, z_p, x_g, y_g, z_g) are y[0:12:2], their velocities y[1:12:2].

Equations, in a given contact state (mesh phase φ = frac(ωt / 2π)):

    K(t)  = k_side(φ) (1 + κ cos ωt)
    F_m   = K (x_n − D) + 2ζ ẋ_n   (drive-side contact, side-0 tables)
          = K (x_n + D) + 2ζ ẋ_n   (back-side contact, side-1 tables)
          = 0                      (no contact)
    q̈_j  = −2ζ_j q̇_j − k_j f2(q_j) + ρ_j s_j r_{j mod 3} F_m,   s = (+, −, +, −, +, −)
    ẍ_n  = F + ε ω² cos ωt + Σ_n (nω)² (a_n cos nωt + b_n sin nωt) − h F_m + Σ_j c_j q̈_j

with ρ_j the mass ratio of q_j's member (ρ_p for the pinion rows, ρ_g for the gear rows) and (a_n, b_n) the
harmonics of a tabulated transmission error e_T(t) (its −ë_T)
with f2 the dead-zone function of half-width d.  Contact rule: drive-side contact iff x_n > D and the side-0
trial force K (x_n − D) + 2ζ ẋ_n > 0; back-side contact iff x_n < −D and the side-1 trial force
K (x_n + D) + 2ζ ẋ_n < 0; no contact otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

#: Table quantities the equations read, in the order of the per-segment coefficient matrices.
QUANTITIES = ("k", "r_x", "r_y", "r_z", "h")

#: Sign of the mesh force in each bearing equation, q = (x_p, y_p, z_p, x_g, y_g, z_g).
FORCE_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])

# Switching functions, by index into the sign vector.
S_DRIVE_GAP = 0  # x_n − D
S_BACK_GAP = 1  # x_n + D
S_DRIVE_FORCE = 2  # side-0 trial force  K0 (x_n − D) + 2ζ ẋ_n
S_BACK_FORCE = 3  # side-1 trial force  K1 (x_n + D) + 2ζ ẋ_n
S_BEARING_UPPER = 4  # q_j − d, j = 0..5  -> indices 4..9
S_BEARING_LOWER = 10  # q_j + d, j = 0..5  -> indices 10..15
N_SURFACES = 16

DRIVE, NONE, BACK = 1, 0, -1


@dataclass
class ReferenceResult:
    """What :meth:`ReferenceModel.run` records."""

    strobe_t: np.ndarray  # (m,) stroboscopic times 2πj/ω
    strobe: np.ndarray  # (m, 14) states at strobe_t
    drive_t: np.ndarray  # drive-side impact times (x_n crossing D upward)
    drive: np.ndarray  # (p, 14) states at those times
    back_t: np.ndarray  # back-side impact times (x_n crossing −D downward)
    back: np.ndarray  # (q, 14)
    final_state: np.ndarray
    calls: int = 0  # solve_ivp calls
    events: list = field(default_factory=list)  # (t, surface index, new sign) of every located switch


class ReferenceModel:
    """The gear dynamics model with explicit contact states; see the module docstring."""

    def __init__(
        self,
        *,
        omega,
        F,
        epsilon,
        zeta,
        D,
        d,
        zeta_q,
        k_q,
        coupling,
        kappa,
        breakpoints,
        evaluate,
        torsional=False,
        degree=None,
        rho=(1.0, 1.0),
        te_harmonics=(),
    ):
        self.omega = float(omega)
        self.F = float(F)
        self.epsilon = float(epsilon)
        self.zeta = float(zeta)
        self.D = float(D)
        self.d = float(d)
        self.zeta_q = np.asarray(zeta_q, dtype=float).reshape(6)
        self.k_q = np.asarray(k_q, dtype=float).reshape(6)
        self.c = np.asarray(coupling, dtype=float).reshape(6)
        self.kappa = float(kappa)
        self.torsional = bool(torsional)
        self.rho_q = np.repeat(np.asarray(rho, dtype=float).reshape(2), 3)
        self.te = np.asarray(te_harmonics, dtype=float).reshape(-1, 2)
        self.period = 2.0 * np.pi / self.omega
        self.bp = np.asarray(breakpoints, dtype=float)
        if self.bp[0] != 0.0 or self.bp[-1] != 1.0 or np.any(np.diff(self.bp) <= 0):
            raise ValueError("breakpoints must increase strictly from 0 to 1")
        self._fit_segments(evaluate, degree)

    # ------------------------------------------------------------------------------------------------------------
    @staticmethod
    def coupling_of(gear, reading):
        """The coefficient vector c of the x_n row, written again from model-notes §4.

        consistent: c = −s ∘ (a, a), the projection of the bearing motion on the line of action, with
        a = (sin α_n cos δ_g, sin α_n sin δ_g, cos α_n) and s the force signs; as printed: the a1 … a6 of
        Eq. 1 in the order of the printed row, ẍ_n − a1ẍ_p + a2ẍ_g − a3ÿ_p + a4ÿ_g + a5z̈_p − a6z̈_g.
        """
        z_p, z_g = gear.teeth
        shaft = np.radians(gear.shaft_angle_deg)
        d_p = np.arctan2(np.sin(shaft), z_g / z_p + np.cos(shaft))
        d_g = shaft - d_p
        alpha = np.radians(gear.pressure_angle_deg)
        if reading == "consistent":
            a = np.array([np.sin(alpha) * np.cos(d_g), np.sin(alpha) * np.sin(d_g), np.cos(alpha)])
            return -FORCE_SIGN * np.concatenate([a, a])
        a1, a2, a3, a4, a5, a6 = np.sin(alpha) * np.array(
            [np.cos(d_p), np.cos(d_g), np.sin(d_p), np.sin(d_g), np.cos(d_p), np.cos(d_g)])
        # q = (x_p, y_p, z_p, x_g, y_g, z_g): the row's terms moved to the right-hand side
        return np.array([a1, a3, -a5, -a2, -a4, a6])

    @classmethod
    def from_config(cls, cfg, tables=None):
        """A :class:`ReferenceModel` with the parameters, tables and coupling of a bevelsweep config."""
        from bevelsweep.analysis.point import mesh_tables

        if tables is None:
            tables = mesh_tables(cfg)
        p = cfg.parameters
        kappa = cfg.model.stiffness_amplitude if cfg.model.stiffness == "harmonic" else 0.0
        return cls(
            omega=p.omega,
            F=p.F,
            epsilon=p.epsilon,
            zeta=p.zeta,
            D=p.D,
            d=p.d,
            zeta_q=list(p.zeta_p) + list(p.zeta_g),
            k_q=list(p.k_p) + list(p.k_g),
            coupling=cls.coupling_of(cfg.gear, cfg.model.coupling),
            kappa=kappa,
            breakpoints=tables.breakpoints,
            evaluate=tables.evaluate,
            torsional=cfg.model.dofs == "torsional",
            degree=getattr(cfg.gear, "table_degree", None),
            rho=(getattr(p, "rho_p", 1.0), getattr(p, "rho_g", 1.0)),
        )

    # ------------------------------------------------------------------------------------------------------------
    def _fit_segments(self, evaluate, degree):
        """Chebyshev interpolants of the table quantities on every smooth segment, for both sides.

        Each quantity is smooth (a polynomial of degree ``degree`` when the tables are Chebyshev tables of that
        degree) between two breakpoints, so sampling ``evaluate`` at the Chebyshev points of the segment and
        interpolating reproduces it to rounding.  Only the public ``evaluate(side, phi)`` is used; the sample
        points are interior, so the jumps at the breakpoints play no part.
        """
        n = 65 if degree is None else int(degree) + 1
        self.n_cheb = n
        kk = np.arange(n)
        nodes = np.cos(np.pi * (kk + 0.5) / n)  # Chebyshev points of the first kind, in (−1, 1)
        # Discrete cosine transform: coefficients of the interpolant at the first-kind points.
        T = np.cos(np.outer(kk, np.pi * (kk + 0.5) / n))  # T[m, i] = T_m(nodes[i])
        self.coef = np.empty((2, len(self.bp) - 1, n, len(QUANTITIES)))
        for side in (0, 1):
            for s in range(len(self.bp) - 1):
                a, b = self.bp[s], self.bp[s + 1]
                phi = a + (nodes + 1.0) * (b - a) / 2.0
                values = evaluate(side, phi)
                V = np.stack([np.asarray(values[q], dtype=float) for q in QUANTITIES], axis=1)  # (n, 5)
                C = (2.0 / n) * (T @ V)
                C[0] /= 2.0
                self.coef[side, s] = C
        self._cheb_n = kk.astype(float)

    def segment_values(self, side, seg, phi):
        """Table quantities (k, r_x, r_y, r_z, h) of ``side`` on segment ``seg`` at phase ``phi`` (clipped to it)."""
        a, b = self.bp[seg], self.bp[seg + 1]
        x = 2.0 * (phi - a) / (b - a) - 1.0
        x = min(1.0, max(-1.0, x))
        return np.cos(self._cheb_n * np.arccos(x)) @ self.coef[side, seg]

    def table_values(self, side, phi):
        """Table quantities at phase ``phi`` in [0, 1), right limit at a breakpoint (like ``evaluate``)."""
        phi = float(phi) % 1.0
        seg = int(np.searchsorted(self.bp, phi, side="right") - 1)
        seg = min(max(seg, 0), len(self.bp) - 2)
        return self.segment_values(side, seg, phi)

    # ------------------------------------------------------------------------------------------------------------
    def _phase(self, t, period_index):
        return self.omega * t / (2.0 * np.pi) - period_index

    def stiffness(self, side, seg, t, period_index):
        """K(t) of ``side`` on segment ``seg`` of mesh period ``period_index``."""
        k = self.segment_values(side, seg, self._phase(t, period_index))[0]
        return k * (1.0 + self.kappa * np.cos(self.omega * t))

    def rhs(self, t, y, contact, pieces, seg, period_index):
        """Vector field of one contact state and one set of bearing pieces (each −1, 0, +1)."""
        dy = np.empty(14)
        xn, vn = y[12], y[13]
        if contact == NONE:
            Fm = 0.0
            r = np.zeros(3)
            h = 0.0
        else:
            side = 0 if contact == DRIVE else 1
            vals = self.segment_values(side, seg, self._phase(t, period_index))
            K = vals[0] * (1.0 + self.kappa * np.cos(self.omega * t))
            Fm = K * (xn - contact * self.D) + 2.0 * self.zeta * vn
            r = vals[1:4]
            h = vals[4]
        if self.torsional:
            qdd = np.zeros(6)
            dy[0:12] = 0.0
        else:
            q = y[0:12:2]
            qd = y[1:12:2]
            f2 = (q - pieces * self.d) * np.abs(pieces)
            qdd = -2.0 * self.zeta_q * qd - self.k_q * f2 + self.rho_q * FORCE_SIGN * np.tile(r, 2) * Fm
            dy[0:12:2] = qd
            dy[1:12:2] = qdd
        dy[12] = vn
        dy[13] = (
            self.F
            + self.epsilon * self.omega**2 * np.cos(self.omega * t)
            + self.te_forcing(t)
            - h * Fm
            + (0.0 if self.torsional else float(self.c @ qdd))
        )
        return dy

    def te_forcing(self, t):
        """−ë_T(t) of the transmission-error harmonics (0 without them)."""
        n = np.arange(1, self.te.shape[0] + 1)
        w = n * self.omega
        return float(np.sum(w**2 * (self.te[:, 0] * np.cos(w * t) + self.te[:, 1] * np.sin(w * t))))

    # ------------------------------------------------------------------------------------------------------------
    def switching(self, i, t, y, seg, period_index):
        """Value of switching function ``i`` at (t, y)."""
        if i == S_DRIVE_GAP:
            return y[12] - self.D
        if i == S_BACK_GAP:
            return y[12] + self.D
        if i == S_DRIVE_FORCE:
            return self.stiffness(0, seg, t, period_index) * (y[12] - self.D) + 2.0 * self.zeta * y[13]
        if i == S_BACK_FORCE:
            return self.stiffness(1, seg, t, period_index) * (y[12] + self.D) + 2.0 * self.zeta * y[13]
        if S_BEARING_UPPER <= i < S_BEARING_LOWER:
            return y[2 * (i - S_BEARING_UPPER)] - self.d
        return y[2 * (i - S_BEARING_LOWER)] + self.d

    @staticmethod
    def contact_state(signs):
        """Contact state from the signs of the switching functions (the memoryless contact rule)."""
        if signs[S_DRIVE_GAP] > 0 and signs[S_DRIVE_FORCE] > 0:
            return DRIVE
        if signs[S_BACK_GAP] < 0 and signs[S_BACK_FORCE] < 0:
            return BACK
        return NONE

    @staticmethod
    def bearing_pieces(signs):
        """Piece of f2 for every bearing coordinate: +1 (q > d), −1 (q < −d), 0 (dead zone)."""
        upper = signs[S_BEARING_UPPER:S_BEARING_LOWER]
        lower = signs[S_BEARING_LOWER:N_SURFACES]
        return np.where(upper > 0, 1.0, np.where(lower < 0, -1.0, 0.0))

    def _active(self, signs):
        """Switching functions watched in the current state."""
        active = [S_DRIVE_GAP, S_BACK_GAP]
        # A trial force only matters on its side of the gap; off that side its sign is re-read from its value.
        if signs[S_DRIVE_GAP] > 0:
            active.append(S_DRIVE_FORCE)
        if signs[S_BACK_GAP] < 0:
            active.append(S_BACK_FORCE)
        if not self.torsional:
            active.extend(range(S_BEARING_UPPER, N_SURFACES))
        return active

    def _sign_of(self, i, t, y, seg, period_index):
        return 1.0 if self.switching(i, t, y, seg, period_index) >= 0.0 else -1.0

    # ------------------------------------------------------------------------------------------------------------
    def run(self, y0, periods, *, t0_period=0, rtol=1e-12, atol=1e-12, max_step_fraction=1.0 / 16.0,
            method="DOP853"):
        """Integrate ``periods`` mesh periods from t0 = 2π t0_period / ω and state ``y0``.

        ``method`` is the ``solve_ivp`` method (the benchmark uses RK45, the tests DOP853).
        """
        y = np.array(y0, dtype=float).copy()
        t = self.period * t0_period
        nseg = len(self.bp) - 1
        max_step = self.period * max_step_fraction

        signs = np.array([self._sign_of(i, t, y, 0, t0_period) for i in range(N_SURFACES)])

        strobe_t, strobe, drive_t, drive, back_t, back = [], [], [], [], [], []
        log = []
        calls = 0
        for j in range(t0_period, t0_period + periods):
            for seg in range(nseg):
                t_b = self.period * (j + self.bp[seg + 1])
                # The stiffness tables may jump at a breakpoint: re-read the trial-force signs there.
                for i in (S_DRIVE_FORCE, S_BACK_FORCE):
                    signs[i] = self._sign_of(i, t, y, seg, j)
                while t < t_b:
                    contact = self.contact_state(signs)
                    pieces = self.bearing_pieces(signs)
                    active = self._active(signs)
                    events = []
                    for i in active:
                        ev = _event(self, i, seg, j)
                        ev.terminal = True
                        ev.direction = -signs[i]  # only a crossing out of the current side counts
                        events.append(ev)
                    sol = solve_ivp(
                        lambda tt, yy: self.rhs(tt, yy, contact, pieces, seg, j),
                        (t, t_b),
                        y,
                        method=method,
                        rtol=rtol,
                        atol=atol,
                        max_step=max_step,
                        events=events,
                    )
                    calls += 1
                    if sol.status < 0:
                        raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
                    t_new = sol.t[-1]
                    y = sol.y[:, -1].copy()
                    if sol.status == 1:
                        fired = [i for i, te in zip(active, sol.t_events) if len(te) and te[-1] == t_new]
                        for i in fired:
                            signs[i] = -signs[i]
                            log.append((t_new, i, signs[i]))
                            if i == S_DRIVE_GAP and signs[i] > 0:
                                drive_t.append(t_new)
                                drive.append(y.copy())
                            elif i == S_BACK_GAP and signs[i] < 0:
                                back_t.append(t_new)
                                back.append(y.copy())
                        # Inactive trial forces are re-read from their values, so that they are right the moment
                        # they become active (x_n entering |x_n| > D).
                        for i in (S_DRIVE_FORCE, S_BACK_FORCE):
                            if i not in active:
                                signs[i] = self._sign_of(i, t_new, y, seg, j)
                        t = t_new
                    else:
                        t = t_b
            strobe_t.append(t)
            strobe.append(y.copy())

        def arr(rows):
            return np.array(rows, dtype=float).reshape(-1, 14)

        return ReferenceResult(
            strobe_t=np.array(strobe_t),
            strobe=arr(strobe),
            drive_t=np.array(drive_t),
            drive=arr(drive),
            back_t=np.array(back_t),
            back=arr(back),
            final_state=y,
            calls=calls,
            events=log,
        )


def _event(model, i, seg, period_index):
    def g(t, y):
        return model.switching(i, t, y, seg, period_index)

    return g

"""Curves of special points in two parameters (bevelsweep.analysis.curves) against independent computations.

The single-DOF backlash oscillator (torsional, constant stiffness, F = 0.1, ε = 0.06, ζ = 0.05, D = 1):

- its grazing curve in (ω, F), where the period-1 orbit's free flight just touches x = D, against a shooting
  solver written here on scipy's solve_ivp (DOP853, events at the contact switches) and scipy.optimize.root on
  the periodic-orbit condition together with min x = D: it shares no code with bevelsweep;
- its fold curves: at fixed values of F along a fold curve, the one-parameter branch in ω has its fold on the
  curve (the tool's own continuation), and so does the exact piecewise-linear solution of
  ``tests/oracles/pwl_oscillator.py`` (its augmented Newton, det(M − I) = 0).

A flip curve (the torsional model with its varying stiffness) and a Neimark–Sacker curve (the Fig. 13 model)
against the one-parameter branches at fixed F, whose points are located by the branch's test functions
(Illinois in arclength), another method than the curve's augmented system.
"""

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import root

from bevelsweep.analysis.branch import ShootingProblem, continue_branch
from bevelsweep.analysis.curves import CurveConfig, curve_from, grazing_surface

from helpers import cfg_of

sys.path.insert(0, str(Path(__file__).resolve().parent / "oracles"))
import pwl_oscillator as oracle  # noqa: E402  (the independent exact solution)

F0, EPS, ZETA, D = 0.1, 0.06, 0.05, 1.0
OSCILLATOR = ["model.dofs=torsional", "model.stiffness=constant", "model.friction=false", f"parameters.F={F0}",
              f"parameters.epsilon={EPS}", f"parameters.zeta={ZETA}", f"parameters.D={D}", "lyapunov.enabled=false",
              "integration.rtol=1e-10", "integration.atol=1e-12"]
EXACT = oracle.Params(F=F0, eps=EPS, zeta=ZETA, D=D)


@pytest.fixture(scope="module")
def branch():
    """The oscillator's period-1 branch through both grazings and both folds (0.3 .. 2)."""
    cfg = cfg_of(*OSCILLATOR, "parameters.omega=0.5", "continuation.min=0.3", "continuation.max=2.0",
                 "continuation.grazing=continue")
    br = continue_branch(ShootingProblem(cfg, "omega", 1), cfg.initial.state(cfg.parameters), 0.5, cfg.continuation)
    return cfg, br


def _special(br, kind, near):
    return min((s for s in br.special if s.kind == kind), key=lambda s: abs(s.parameter - near))


def _curve(cfg, sp, points, steps=None, **keys):
    cs = CurveConfig(parameter="F", min=0.02, max=0.3, max_points=points, **keys)
    surface = grazing_surface(sp.note) if sp.kind == "grazing" else 0
    return curve_from(cfg, sp.kind, sp.point.sections, sp.point.parameter, cfg.continuation, cs, surface=surface,
                      steps=steps)


# --- an independent shooting solver for the grazing orbit ------------------------------------------------------


def _field(contact, omega, F):
    def f(t, y):
        x, v = y
        e = F + EPS * omega**2 * math.cos(omega * t)
        force = (x - D) + 2 * ZETA * v if contact else 0.0
        return [v, e - force]
    return f


def _period(y0, omega, F, record=False):
    """One forcing period of the drive-side oscillator from y0 at t = 0 (contact: x > D and (x − D) + 2ζv > 0):
    the end state, and the values of x at the minima of the free flights."""
    T = 2 * math.pi / omega
    t, y = 0.0, np.asarray(y0, float)
    contact = y[0] > D and (y[0] - D) + 2 * ZETA * y[1] > 0
    minima = []
    while t < T - 1e-14:
        if contact:
            release = lambda s, z: (z[0] - D) + 2 * ZETA * z[1]  # noqa: E731
            release.terminal, release.direction = True, -1
            events = [release]
        else:
            recontact = lambda s, z: min(z[0] - D, (z[0] - D) + 2 * ZETA * z[1])  # noqa: E731
            recontact.terminal, recontact.direction = True, 1
            lowest = lambda s, z: z[1]  # noqa: E731
            lowest.terminal, lowest.direction = False, 1
            events = [recontact, lowest]
        sol = solve_ivp(_field(contact, omega, F), (t, T), y, method="DOP853", rtol=1e-12, atol=1e-13,
                        events=events)
        if not contact:
            minima += [float(z[0]) for z in sol.y_events[1]]
        y, t = sol.y[:, -1], sol.t[-1]
        if sol.status == 1:  # a switch: the other regime, nudged off the surface
            contact = not contact
    return y, minima


def _grazing_orbit(omega, guess):
    """(x0, v0, F) of the period-1 orbit whose free flight touches x = D, by root on P(y) − y = 0, min x − D = 0."""
    def residual(z):
        y, minima = _period(z[:2], omega, z[2])
        low = min(minima) if minima else min(z[0], y[0])  # no free flight: the contact orbit's start
        return [y[0] - z[0], y[1] - z[1], low - D]
    sol = root(residual, guess, method="hybr", options={"xtol": 1e-12})
    assert sol.success, sol.message
    return sol.x


def test_the_grazing_curve_is_that_of_an_independent_shooting_solver(branch):
    cfg, br = branch
    sp = _special(br, "grazing", 0.79)
    curve = _curve(cfg, sp, 4)
    assert {e.code for e in curve.ends.values()} == {"points"}
    assert len(curve.points) == 9
    values = curve.values()
    assert np.ptp(values[:, 1]) > 0.02  # the curve spans a range of F, not a point
    worst = 0.0
    for p in curve.points[::2]:
        x0, v0, F = _grazing_orbit(p.p1, [p.sections[0, 12], p.sections[0, 13], p.p2])
        worst = max(worst, abs(F - p.p2), abs(x0 - p.sections[0, 12]), abs(v0 - p.sections[0, 13]))
        assert abs(p.condition) <= 1e-8
    print(f"grazing curve: {len(curve.points)} points, worst difference {worst:.2e}")
    assert worst < 1e-7, worst


def _branch_near(p, F=None):
    """The one-parameter branch in ω at the F of curve point p, from its orbit on the side of the fold where
    the orbits exist (Newton at fixed ω 0.003 to one side or the other)."""
    from bevelsweep.analysis.branch import Failure

    for side in (0.003, -0.003):
        w = p.p1 + side
        at = cfg_of(*OSCILLATOR, f"parameters.F={p.p2 if F is None else F!r}", f"parameters.omega={w!r}",
                    f"continuation.min={p.p1 - 0.05!r}", f"continuation.max={p.p1 + 0.05!r}")
        try:
            return continue_branch(ShootingProblem(at, "omega", 1), p.sections[0], w, at.continuation)
        except Failure:
            continue
    raise AssertionError(f"no orbit next to the fold at omega = {p.p1}, F = {p.p2}")


def test_the_fold_curves_pass_through_the_folds_of_the_one_parameter_branches(branch):
    """At fixed F along each fold curve, the branch in ω has its fold on the curve: the tool's continuation
    and the exact solution's augmented Newton (the curve point is its start only)."""
    cfg, br = branch
    worst_tool = worst_exact = 0.0
    for near in (0.537, 0.804):
        curve = _curve(cfg, _special(br, "fold", near), 3)
        for p in curve.points[::3]:
            assert abs(p.critical - 1.0) < 1e-7
            one = _branch_near(p)
            folds = [s.parameter for s in one.special if s.kind == "fold"]
            assert folds, [(s.kind, s.parameter) for s in one.special]
            worst_tool = max(worst_tool, min(abs(w - p.p1) for w in folds))
            exact = oracle.locate_fold(np.array([*p.sections[0, 12:14], p.p1]), replace(EXACT, F=p.p2))
            worst_exact = max(worst_exact, abs(exact["omega"] - p.p1))
    print(f"fold curves: one-parameter folds {worst_tool:.2e} off the curve, exact ones {worst_exact:.2e}")
    assert worst_tool < 1e-7 and worst_exact < 1e-7, (worst_tool, worst_exact)


def test_a_curve_ends_at_its_box_and_says_so(branch):
    cfg, br = branch
    cs = CurveConfig(parameter="F", min=0.08, max=0.12, max_points=50)
    sp = _special(br, "fold", 0.804)
    curve = curve_from(cfg, "fold", sp.point.sections, sp.point.parameter, cfg.continuation, cs)
    ends = {e.code: e for e in curve.ends.values()}
    assert set(ends) == {"box"}
    assert sorted(curve.values()[[0, -1], 1]) == pytest.approx([0.08, 0.12], abs=1e-12)
    assert all(abs(p.critical - 1) < 1e-7 for p in curve.points)


def test_a_fold_curve_in_the_physical_torque_is_the_one_in_f_it_maps_to(branch, tmp_path):
    """The torque sets F = T / (r_b m_e b ω_n²), linear: the fold curve followed in physical.torque_Nm, each point
    mapped to F, lies on the fold curve followed in F (both from the fold at F = 0.1)."""
    from bevelsweep.gear.physical import resolve

    cfg, br = branch
    sp = _special(br, "fold", 0.804)
    in_f = _curve(cfg, sp, 3)
    sets = [s for s in OSCILLATOR if not s.startswith(("parameters.F=", "parameters.D="))]
    per_newton = resolve(cfg_of(*sets, "physical.backlash_um=80", "physical.torque_Nm=1")).parameters.F
    torque = F0 / per_newton
    phys = cfg_of(*sets, "physical.backlash_um=80", f"physical.torque_Nm={torque!r}",
                  f"parameters.omega={sp.point.parameter!r}", "continuation.min=0.3", "continuation.max=2.0")
    cs = CurveConfig(parameter="physical.torque_Nm", min=0.02 / per_newton, max=0.3 / per_newton, max_points=3,
                     step=0.01 / per_newton, min_step=1e-5 / per_newton, max_step=0.05 / per_newton)
    in_t = curve_from(phys, "fold", sp.point.sections, sp.point.parameter, phys.continuation, cs)
    v = in_t.values()
    assert np.ptp(v[:, 1]) * per_newton > 0.02 and all(abs(p.critical - 1.0) < 1e-7 for p in in_t.points)
    ref = in_f.values()
    order = np.argsort(ref[:, 1])
    inside = (v[:, 1] * per_newton >= ref[:, 1].min()) & (v[:, 1] * per_newton <= ref[:, 1].max())
    assert inside.sum() >= 3
    # a fold at fixed F: the tool's own one-parameter fold there, independent of how the curve was followed
    for p in in_t.points[1::3]:
        one = _branch_near(p, F=p.p2 * per_newton)
        folds = [s.parameter for s in one.special if s.kind == "fold"]
        assert min(abs(w - p.p1) for w in folds) < 1e-7
    np.testing.assert_allclose(v[inside, 0], np.interp(v[inside, 1] * per_newton, ref[order, 1], ref[order, 0]),
                               atol=2e-4)
    import h5py

    from bevelsweep.io.curve import write_curves

    write_curves(tmp_path / "t.h5", phys, "[curve]\n", [in_t])
    with h5py.File(tmp_path / "t.h5") as h:
        assert h["curves/0/physical.torque_Nm"].attrs["units"] == "N m" and h["curves/0/omega"].attrs["units"] == "1"


def test_a_second_parameter_that_is_or_sets_the_first_or_that_a_physical_input_sets_is_refused():
    from bevelsweep.commands.curve import _check_parameters
    from bevelsweep.errors import BevelsweepError

    cfg = cfg_of(*OSCILLATOR[:3], "physical.backlash_um=80", "physical.torque_Nm=15")
    for parameter, message in (("omega", "is the continued parameter"),
                               ("physical.speed_rpm", "sets omega, the continued parameter"),
                               ("F", 'is set by the physical input torque_Nm: give curve.parameter = '
                                     '"physical.torque_Nm" instead')):
        with pytest.raises(BevelsweepError, match=message):
            _check_parameters(cfg, CurveConfig(parameter=parameter))
    _check_parameters(cfg, CurveConfig(parameter="physical.torque_Nm", max=40.0))
    with pytest.raises(BevelsweepError, match=r"parameter = 'physical.mass_kg': must be .* or a physical input \(physical.speed_rpm"):
        CurveConfig(parameter="physical.mass_kg")


# --- the command and its file ------------------------------------------------------------------------------------


def test_the_curve_command_writes_a_netcdf_style_file_from_a_branch_file(tmp_path):
    import json

    import h5py

    from bevelsweep.io.curve import read_curves

    from helpers import cli

    base = ("[model]\ndofs = \"torsional\"\nstiffness = \"constant\"\nfriction = false\n[parameters]\nomega = 0.7\n"
            f"F = {F0}\nepsilon = {EPS}\nzeta = {ZETA}\nD = {D}\n[initial]\nx_n = 0.62\ndx_n = 0.095\n"
            "[lyapunov]\nenabled = false\n"
            "[continuation]\nmin = 0.5\nmax = 1.0\n")
    (tmp_path / "osc.toml").write_text(base)
    (tmp_path / "curve.toml").write_text(base + "[curve]\nparameter = \"F\"\nmin = 0.05\nmax = 0.2\nmax_points = 3\n")
    done = cli("continue", tmp_path / "osc.toml", "-o", tmp_path / "branch.h5")
    assert done.returncode == 0, done.stderr
    done = cli("curve", tmp_path / "curve.toml", "--from", tmp_path / "branch.h5", "--kind", "fold", "--near",
                      0.8, "-o", tmp_path / "fold.h5", "--json")
    assert done.returncode == 0, done.stderr
    (c,) = json.loads(done.stdout)["curves"]
    assert c["kind"] == "fold" and c["points"] == 7 and c["first"] == "omega" and c["second"] == "F"
    assert {e["code"] for e in c["ends"].values()} == {"points"}
    f = read_curves(tmp_path / "fold.h5")
    (cd,) = f.curves
    assert cd.data["omega"].size == 7 and cd.data["sections"].shape == (7, 1, 14)
    assert np.all(np.abs(cd.data["critical_real"] - 1.0) < 1e-7) and "parameter = \"F\"" in f.curve_toml
    with h5py.File(tmp_path / "fold.h5") as h:
        g = h["curves/0"]
        assert g["F"].attrs["units"] == "1" and g["condition"].dims[0][0].name.endswith("/point")
    # bad input: one clean line
    bad = cli("curve", tmp_path / "curve.toml", "--from", tmp_path / "branch.h5", "--kind", "fold", "--near",
                     0.8, "--set", "curve.parameter=omega", "-o", tmp_path / "bad.h5")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "continued parameter" in bad.stderr
    bad = cli("curve", tmp_path / "curve.toml", "--from", tmp_path / "branch.h5", "--point", 1,
                     "--set", "curve.max_points=0", "-o", tmp_path / "bad.h5")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "curve.max_points" in bad.stderr.replace(
        "[curve] max_points", "curve.max_points")
    # located on the fly: the config's branch is followed first, the same fold is found
    done = cli("curve", tmp_path / "curve.toml", "--kind", "fold", "--near", 0.8, "-o", tmp_path / "fly.h5",
                      "--json")
    assert done.returncode == 0, done.stderr
    (fly,) = json.loads(done.stdout)["curves"]
    assert all(fly["range"][k] == pytest.approx(c["range"][k], abs=1e-8) for k in ("omega", "F"))


# --- a stopped curve resumes ---------------------------------------------------------------------------------


def _same_curve(a, b):
    """Two curves hold the same points and ends, bit for bit."""
    assert len(a.points) == len(b.points)
    for p, q in zip(a.points, b.points):
        for name in ("z", "tangent", "multipliers", "sections"):
            np.testing.assert_array_equal(getattr(p, name), getattr(q, name))
        assert (p.critical, p.condition, p.residual, p.iterations, p.signature, p.others) == \
            (q.critical, q.condition, q.residual, q.iterations, q.signature, q.others)
    assert {d: repr(e) for d, e in a.ends.items()} == {d: repr(e) for d, e in b.ends.items()}  # NaN brackets too


def test_a_curve_stopped_in_either_direction_resumes_bit_for_bit(branch, tmp_path):
    """Stopped after a step going up, or one going down, the curve resumed from its kept steps is the curve
    that was never stopped: a resumed run must not change the result, only save the work."""
    from bevelsweep.io.curve import CurveSteps

    cfg, br = branch
    sp = _special(br, "fold", 0.8)
    whole = _curve(cfg, sp, 4)
    identity = {"config_toml": cfg.to_toml()}

    class Stopping(CurveSteps):
        def __init__(self, path, after):
            super().__init__(path, identity)
            self.left = after

        def step(self, name, point, ds):
            super().step(name, point, ds)
            self.left -= 1
            if self.left == 0:
                raise KeyboardInterrupt

    for after in (2, 6):  # the up direction has 4 steps, then the down one runs
        path = tmp_path / f"stopped_{after}.h5"
        with pytest.raises(KeyboardInterrupt):
            _curve(cfg, sp, 4, steps=Stopping(path, after))
        kept = CurveSteps(path, identity)
        assert kept.first() is not None and len(kept.direction("up")[0]) == min(after, 4)
        _same_curve(_curve(cfg, sp, 4, steps=kept), whole)


def test_the_curve_command_killed_by_sigterm_keeps_its_steps_and_the_same_command_resumes(tmp_path):
    import signal

    from bevelsweep.commands.continuation import continue_
    from bevelsweep.commands.curve import curve
    from bevelsweep.io.curve import read_curves, steps_dir

    from helpers import output_of, start_bevelsweep, wait_until

    config = tmp_path / "osc.toml"
    config.write_text("[model]\ndofs = \"torsional\"\nstiffness = \"constant\"\nfriction = false\n[parameters]\n"
                      f"omega = 0.7\nF = {F0}\nepsilon = {EPS}\nzeta = {ZETA}\nD = {D}\n[initial]\nx_n = 0.62\n"
                      "dx_n = 0.095\n[lyapunov]\nenabled = false\n[continuation]\nmin = 0.5\nmax = 1.0\n"
                      "[curve]\nparameter = \"F\"\nmin = 0.05\nmax = 0.2\nmax_points = 5\n")
    from bevelsweep.commands.curve import load_curve_config

    continue_(load_curve_config(config, ())[0], output=tmp_path / "branch.h5", echo=lambda line: None,
              note=lambda line: None)
    args = (config, "--from", tmp_path / "branch.h5", "--kind", "fold", "--near", 0.8)
    run = start_bevelsweep("curve", *args, "-o", tmp_path / "fold.h5", logs=tmp_path / "run")
    folder = steps_dir(tmp_path / "fold.h5")
    try:
        assert wait_until(lambda: (folder / "up_000002.h5").is_file() or run.poll() is not None, 60)
        run.send_signal(signal.SIGTERM)
        assert run.wait(60) == 143
    finally:
        if run.poll() is None:
            run.kill()
    err = output_of(tmp_path / "run")[1]
    assert "run the same command again to resume" in err and not (tmp_path / "fold.h5").exists()
    kept = sorted(p.name for p in folder.iterdir())
    assert {"special.h5", "start.h5", "up_000000.h5", "up_000001.h5", "up_000002.h5"} <= set(kept)
    notes = []
    curve(config, (), source=tmp_path / "branch.h5", kind="fold", near=0.8, output=tmp_path / "fold.h5",
          note=notes.append)
    assert any("resuming" in n for n in notes) and not folder.exists()
    curve(config, (), source=tmp_path / "branch.h5", kind="fold", near=0.8, output=tmp_path / "whole.h5",
          note=notes.append)
    a, b = (read_curves(tmp_path / name).curves[0] for name in ("fold.h5", "whole.h5"))
    assert a.data.keys() == b.data.keys() and a.ends == b.ends and a.end_points == b.end_points
    for name in a.data:
        np.testing.assert_array_equal(a.data[name], b.data[name])
    # the steps of another curve (here: another [curve] max_points) are refused, not mixed in
    from bevelsweep.errors import BevelsweepError
    from bevelsweep.io.curve import CurveSteps

    other = CurveSteps(tmp_path / "other.h5", {"curve_toml": "[curve]\nmax_points = 3\n"})
    other.keep_special({"kind": "fold"})
    with pytest.raises(BevelsweepError, match="holds the steps of another curve"):
        curve(config, (), source=tmp_path / "branch.h5", kind="fold", near=0.8, output=tmp_path / "other.h5",
              note=notes.append)


# --- flips and Neimark-Sacker points: on the curve, the one-parameter branches locate theirs --------------------


def _branch_kind_near(sets, kind, w, period=1):
    """The value of the ``kind`` point nearest ω = w on the one-parameter branch through the orbit at w − 0.02."""
    cfg = cfg_of(*sets, f"parameters.omega={w - 0.02!r}", f"continuation.min={w - 0.04!r}",
                 f"continuation.max={w + 0.04!r}", f"continuation.period={period}")
    from bevelsweep.analysis.branch import continue_from

    (one,) = continue_from(cfg)
    found = [s.parameter for s in one.special if s.kind == kind and s.located]
    assert found, [(s.kind, s.parameter) for s in one.special]
    return min(found, key=lambda v: abs(v - w))


MATHIEU = ["model.dofs=torsional", "lyapunov.enabled=false", "parameters.epsilon=0.05", "parameters.zeta=0.05"]


def test_along_a_flip_curve_the_branches_at_fixed_load_flip_on_it():
    """The torsional model with its varying mesh stiffness flips near ω = 2.125 (parametric resonance): the flip
    curve in F, and at two of its loads the flips of one-parameter branches in ω (located by the branch's own test
    function, not by the curve's condition)."""
    from bevelsweep.analysis.branch import continue_from

    cfg = cfg_of(*MATHIEU, "parameters.F=0.14", "parameters.omega=2.1", "continuation.min=2.0",
                 "continuation.max=2.2", "continuation.period=1", "continuation.direction=up")
    (main,) = continue_from(cfg)
    pd = next(s for s in main.special if s.kind == "period-doubling")
    curve = curve_from(cfg, "period-doubling", pd.point.sections, pd.parameter, cfg.continuation,
                       CurveConfig(parameter="F", min=0.05, max=0.3, max_points=3))
    assert all(abs(p.critical + 1) < 1e-7 for p in curve.points)
    worst = 0.0
    for p in (curve.points[0], curve.points[-1]):
        w = _branch_kind_near([*MATHIEU, f"parameters.F={p.p2!r}"], "period-doubling", p.p1)
        worst = max(worst, abs(w - p.p1))
    print(f"flip curve: the one-parameter flips {worst:.2e} off the curve")
    assert worst < 1e-6, worst


def test_along_a_neimark_sacker_curve_the_branches_at_fixed_load_lose_stability_on_it():
    """The Fig. 13 model (full 7-DOF): the resonant 1-1-0 orbit becomes stable at a Neimark–Sacker point near
    ω = 1.302 (F = 0.14); along its curve in F the one-parameter branches in ω have their point on it."""
    from bevelsweep.analysis.branch import continue_from

    sets = ["parameters.epsilon=0.2", "parameters.zeta=0.05", "parameters.k_g=0.2", "lyapunov.enabled=false"]
    cfg = cfg_of(*sets, "parameters.F=0.14", "parameters.omega=1.33", "continuation.min=1.28",
                 "continuation.max=1.36", "continuation.period=1")
    (main,) = continue_from(cfg)
    ns = next(s for s in main.special if s.kind == "neimark-sacker")
    assert ns.parameter == pytest.approx(1.3022256, abs=1e-6)  # docs/model.md §11
    curve = curve_from(cfg, "neimark-sacker", ns.point.sections, ns.parameter, cfg.continuation,
                       CurveConfig(parameter="F", min=0.1, max=0.2, max_points=2, step=0.01))
    assert all(abs(abs(p.critical) - 1) < 1e-7 for p in curve.points)
    worst = 0.0
    for p in (curve.points[0], curve.points[-1]):
        at = cfg_of(*sets, f"parameters.F={p.p2!r}", f"parameters.omega={p.p1 + 0.005!r}",
                    f"continuation.min={p.p1 - 0.02!r}", f"continuation.max={p.p1 + 0.02!r}")
        one = continue_branch(ShootingProblem(at, "omega", 1), p.sections[0], p.p1 + 0.005, at.continuation)
        found = [s.parameter for s in one.special if s.kind == "neimark-sacker" and s.located]
        assert found, [(s.kind, s.parameter) for s in one.special]
        worst = max(worst, min(abs(w - p.p1) for w in found))
    print(f"Neimark-Sacker curve: the one-parameter points {worst:.2e} off the curve")
    assert worst < 1e-6, worst


# --- a curve file in info, export and plot, and over a plane's maps ---------------------------------------------

def _hand_curve_file(path, cfg, first, second, values, *, kind="fold"):
    """A curve file of one curve through ``values`` ((m, 2) in (first, second)), written by the file's own writer
    from a hand-made Curve: what info, export and plot read does not depend on how the points were found."""
    from bevelsweep.analysis.curves import Curve, CurveEnd, CurvePoint
    from bevelsweep.io.curve import write_curves

    values = np.asarray(values, dtype=float)
    mu = -1.0 if kind == "period-doubling" else 1.0
    points = [CurvePoint(z=np.array([0.5, 0.0, a, b]), sections=np.full((1, 14), 0.5),
                         multipliers=np.array([mu + 0j, 0.2 + 0j]), critical=mu + 0j, condition=1e-10 * i,
                         tangent=np.zeros(4), residual=1e-12, iterations=2, signature=(1, 1, 0, 0), others=0)
              for i, (a, b) in enumerate(values)]
    ends = {"down": CurveEnd("box", f"reached {second} = {values[0, 1]:g}, the box", *values[0]),
            "up": CurveEnd("turn", f"turns back in {second}", *values[-1])}
    curve = Curve(kind=kind, first=first, second=second, period=1, points=points, ends=ends, origin="by hand")
    write_curves(path, cfg, "[curve]\n", [curve], start="by hand", overwrite=True)
    return path


FOLD = np.array([[1.0, 0.10], [1.2, 0.12], [1.4, 0.15]])  # (omega, F): inside the plane below


@pytest.fixture(scope="module")
def plane(tmp_path_factory):
    """A plane of omega (inner, 0.8 .. 2) x F (outer, 0.1 .. 0.2), torsional, 8 x 3 points."""
    from bevelsweep.sweeps.run import run_sweep

    from helpers import tiny

    tmp = tmp_path_factory.mktemp("plane")
    cfg = tiny("plane.parameter=F", "plane.values=[0.1, 0.14, 0.2]", "sweep.chunks=1")
    run_sweep(cfg, path=tmp / "plane.h5", jobs=1, progress=False)
    return cfg, tmp / "plane.h5"


def test_info_and_export_of_a_curve_file_give_its_points_and_ends(plane, tmp_path):
    import json

    import pandas as pd

    from helpers import cli

    cfg, _ = plane
    path = _hand_curve_file(tmp_path / "fold.h5", cfg, "omega", "F", FOLD)
    text = cli("info", path)
    assert text.returncode == 0, text.stderr
    assert "1 curve in (omega, F)" in text.stdout and "3 points, omega 1 .. 1.4, F 0.1 .. 0.15" in text.stdout
    assert "ends (up) at omega = 1.4, F = 0.15: turn: turns back in F" in text.stdout
    d = json.loads(cli("info", path, "--json").stdout)
    (c,) = d["curves"]
    assert d["kind"] == "curve" and c["range"] == {"omega": [1.0, 1.4], "F": [0.1, 0.15]}
    assert {k: e["code"] for k, e in c["ends"].items()} == {"down": "box", "up": "turn"}
    done = cli("export", path, "-o", tmp_path / "tables")
    assert done.returncode == 0, done.stderr
    points, ends = (pd.read_csv(tmp_path / "tables" / f"fold_{t}.csv") for t in ("points", "ends"))
    np.testing.assert_array_equal(points[["omega", "F"]].to_numpy(), FOLD)
    assert list(points["label"]) == ["1-1-0"] * 3 and set(points["kind"]) == {"fold"}
    np.testing.assert_array_equal(points["critical_real"], 1.0)
    assert list(ends["code"]) == ["box", "turn"] and ends["text"][1] == "turns back in F"
    assert "n_p_rpm" not in points and "torque_Nm" not in points  # dimensionless inputs: no physical columns


def test_a_curve_with_physical_inputs_exports_speed_and_torque_that_convert_back(tmp_path):
    """At the omega and F that 7000 rpm and 15 N m resolve to, the columns give 7000 rpm and 15 N m back; a
    parameter no physical input sets (zeta here) stays dimensionless only."""
    from bevelsweep.gear.physical import resolve
    from bevelsweep.io.export import curve_tables

    from helpers import TORSIONAL

    cfg = cfg_of(*TORSIONAL, "physical.speed_rpm=7000", "physical.torque_Nm=15", "physical.backlash_um=80")
    p = resolve(cfg).parameters
    path = _hand_curve_file(tmp_path / "rpm.h5", cfg, "omega", "F", [[p.omega, p.F], [2 * p.omega, 2 * p.F]])
    t = curve_tables(path)["points"]
    np.testing.assert_allclose(t["n_p_rpm"], [7000.0, 14000.0], rtol=1e-12)
    np.testing.assert_allclose(t["torque_Nm"], [15.0, 30.0], rtol=1e-12)
    np.testing.assert_allclose(t["f_mesh_Hz"], np.array([7000.0, 14000.0]) / 60 * cfg.gear.teeth[0], rtol=1e-12)
    zeta = curve_tables(_hand_curve_file(tmp_path / "zeta.h5", cfg, "zeta", "epsilon", [[0.05, 0.1], [0.06, 0.1]]))
    assert "mesh_damping_N_s_per_m" in zeta["points"] and "n_p_rpm" not in zeta["points"]


def test_plot_of_a_curve_file_draws_its_curves(plane, tmp_path):
    from bevelsweep.io.curve import read_curves
    from bevelsweep.plotting.curves import curve_figure

    from helpers import cli

    path = _hand_curve_file(tmp_path / "fold.h5", plane[0], "omega", "F", FOLD)
    (line, *_) = curve_figure(read_curves(path)).axes[0].lines
    np.testing.assert_array_equal(np.column_stack(line.get_data()), FOLD)
    done = cli("plot", path, "-o", tmp_path / "figs")
    assert done.returncode == 0 and done.stdout.split() == ["wrote", str(tmp_path / "figs" / "curves.png")]


def _curve_lines(ax):
    """The lines of curves in ``ax`` (a map draws none of its own): their (x, y) points."""
    return [np.column_stack(line.get_data()) for line in ax.lines if len(line.get_xdata()) > 1]


def test_curves_go_over_the_plane_maps_in_its_axes_in_either_order(plane, tmp_path):
    """A curve in (omega, F) and one in (F, omega) both draw omega horizontally, over the n-p-q and TLE maps
    of every direction, and leave the maps' extent alone."""
    from bevelsweep.io.plane import read_plane
    from bevelsweep.plotting import plane_curves
    from bevelsweep.plotting.plane import plane_figure

    cfg, path = plane
    a = _hand_curve_file(tmp_path / "a.h5", cfg, "omega", "F", FOLD)
    b = _hand_curve_file(tmp_path / "b.h5", cfg, "F", "omega", FOLD[:, ::-1] + [0.01, 0.0], kind="period-doubling")
    pf = read_plane(path)
    bare = plane_figure(pf).axes
    fig = plane_figure(pf, curves=plane_curves(pf, [a, b]))
    labels, tle, back = fig.axes[0], fig.axes[1], fig.axes[2 + 1]  # the TLE map's colour bar comes after it
    for ax in (labels, tle):
        lines = _curve_lines(ax)
        assert len(lines) == 2
        np.testing.assert_array_equal(lines[0], FOLD)
        np.testing.assert_allclose(lines[1], FOLD + [0.0, 0.01])
    assert _curve_lines(back) == []
    assert labels.get_xlim() == bare[0].get_xlim() and labels.get_ylim() == bare[0].get_ylim()


def test_plot_plane_with_curves_and_the_refusal_of_other_parameters(plane, tmp_path):
    from helpers import cli

    cfg, path = plane
    a = _hand_curve_file(tmp_path / "a.h5", cfg, "omega", "F", FOLD)
    done = cli("plot", path, "--curves", a, "--curves", a, "-o", tmp_path / "figs")
    assert done.returncode == 0, done.stderr
    assert [p.name for p in sorted((tmp_path / "figs").iterdir())] == ["back.png", "labels.png", "plane.png",
                                                                        "tle.png"]
    other = _hand_curve_file(tmp_path / "other.h5", cfg, "omega", "epsilon", FOLD)
    for args, message in (
            ((path, "--curves", other), "its curves are in (omega, epsilon), the plane"),
            ((path, "--curves", other, "--curves", a), "give a curve file of the plane's two parameters"),
            ((path, "--curves", a, "--row", "0.14"), "--curves goes over the maps of the plane, not with --row"),
            ((a, "--curves", a), "--curves applies to plane files only, not to a curve file"),
            ((path, "--curves", tmp_path / "none.h5"), "none.h5: no such file")):
        bad = cli("plot", *args, "-o", tmp_path / "bad")
        assert bad.returncode == 2 and message in bad.stderr, bad.stderr
        assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_docs_hdf5_documents_every_dataset_of_a_curve_file(plane, tmp_path):
    import re

    from test_hdf5_doc import DOC, datasets, documented

    path = _hand_curve_file(tmp_path / "fold.h5", plane[0], "omega", "F", FOLD)
    tables = documented(DOC.read_text(encoding="utf-8"), {"c": ["0"], "first": ["omega"], "second": ["F"]})
    patterns = [re.compile(p + r"\Z") for p in tables["Curve files"]]
    found = datasets(path)
    assert len(found) > 10
    assert [d for d in found if not any(p.match(d) for p in patterns)] == []


def test_curves_go_over_a_plane_in_rpm_at_the_speeds_their_omega_means(tmp_path):
    """A plane over the pinion speed: a curve in (omega, F) is drawn at the speeds whose mesh frequency its omega
    is (9000 and 12000 rpm converted to omega and back), F unchanged."""
    from bevelsweep.gear.physical import dimensionless_values, scales
    from bevelsweep.io.plane import read_plane
    from bevelsweep.plotting import plane_curves
    from bevelsweep.plotting.plane import plane_figure
    from bevelsweep.sweeps.run import run_sweep

    from helpers import tiny

    cfg = tiny("sweep.parameter=physical.speed_rpm", "sweep.start=8000", "sweep.stop=16000", "sweep.points=3",
               "sweep.chunks=1", "physical.backlash_um=80", "plane.parameter=F", "plane.values=[0.1, 0.2]")
    run_sweep(cfg, path=tmp_path / "rpm.h5", jobs=1, progress=False)
    omega = [dimensionless_values({"speed_rpm": n}, scales(cfg))["omega"] for n in (9000.0, 12000.0)]
    path = _hand_curve_file(tmp_path / "c.h5", cfg, "omega", "F", np.column_stack([omega, [0.12, 0.18]]))
    pf = read_plane(tmp_path / "rpm.h5")
    (line,) = _curve_lines(plane_figure(pf, curves=plane_curves(pf, [path])).axes[0])
    np.testing.assert_allclose(line, [[9000.0, 0.12], [12000.0, 0.18]], rtol=1e-12)


def test_with_curves_over_it_the_legend_of_the_label_map_stays_inside_the_figure(plane, tmp_path):
    """The n-p-q map's legend sits outside its axes: the layout makes room for it only while it is the axes'
    legend, so the key of the curves must not take its place (it goes inside the axes)."""
    from bevelsweep.io.plane import read_plane
    from bevelsweep.plotting import plane_curves
    from bevelsweep.plotting.plane import panel_figure

    cfg, path = plane
    pf = read_plane(path)
    fig = panel_figure(pf, "labels", curves=plane_curves(pf, [_hand_curve_file(tmp_path / "a.h5", cfg, "omega", "F",
                                                                               FOLD)]))
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    ax = fig.axes[0]
    renderer = canvas.get_renderer()
    page = fig.bbox
    legends = [ax.get_legend()] + [a for a in ax.artists if a.__class__.__name__ == "Legend"]
    assert len(legends) == 2 and "n-p-q" in legends[0].get_title().get_text()
    for legend in legends:
        box = legend.get_window_extent(renderer)
        assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1
    curves_key = legends[1].get_window_extent(renderer)
    assert ax.get_window_extent(renderer).contains(curves_key.x0 + 1, curves_key.y0 + 1)

"""Engineering outputs of a point (bevelsweep/analysis/outputs.py, docs/model.md §15): the linear forced response in
closed form, contact fractions that sum to 1 and converge with the sampling, and the outputs in the sweep file."""

import math

import h5py
import numpy as np
import pytest

from bevelsweep.analysis.point import simulate_point
from bevelsweep.sweeps.run import run_sweep

from helpers import LINEAR, cfg_of, tiny

OMEGA, EPS, ZETA, F = 1.3, 0.2, 0.05, 2.0  # F large: the teeth never separate


@pytest.mark.parametrize("spp", [16, 64])
def test_linear_regime_follows_the_forced_response(spp):
    # x_n - D = u:  u'' + 2 zeta u' + u = F + eps omega^2 cos(omega t), in permanent drive-side contact:
    # u = F + A cos(omega t - p),  F_m = u + 2 zeta u' = F + A_F cos(omega t - p'),  A_F = A sqrt(1 + (2 zeta omega)^2)
    cfg = cfg_of(LINEAR, f"parameters.omega={OMEGA}", f"parameters.epsilon={EPS}", f"parameters.zeta={ZETA}",
                 f"parameters.F={F}", "integration.transient_periods=400", "integration.record_periods=50",
                 "integration.rtol=1e-11", "integration.atol=1e-13", f"output.engineering_samples_per_period={spp}")
    A = EPS * OMEGA**2 / math.hypot(1 - OMEGA**2, 2 * ZETA * OMEGA)
    A_F = A * math.sqrt(1 + (2 * ZETA * OMEGA) ** 2)
    out = simulate_point(cfg).outputs
    # means and RMS values over whole periods of a sinusoid: exact under the sampling
    assert out["dte_rms"] == pytest.approx(A / math.sqrt(2), rel=1e-8)
    assert out["force_rms"] == pytest.approx(A_F / math.sqrt(2), rel=1e-8)
    assert out["force_mean"] == pytest.approx(F, rel=1e-9)
    # extremes: the largest sample misses a sinusoid's peak by at most 1 - cos(pi / spp) of its amplitude; the parabola
    # through it and its neighbours leaves an error of the order (pi / spp)^4
    miss = (math.pi / spp) ** 4
    assert out["dte_pp"] == pytest.approx(2 * A, rel=miss)
    assert out["load_factor"] == pytest.approx((F + A_F) / F, rel=miss * A_F / (F + A_F))
    assert (out["drive_fraction"], out["free_fraction"], out["back_fraction"]) == (1.0, 0.0, 0.0)
    assert out["impacts_per_period"] == 0.0


IMPACTING = ["integration.transient_periods=300", "integration.record_periods=40", "lyapunov.enabled=false"]


@pytest.mark.parametrize("sets, what", [
    (["model.dofs=torsional", "model.stiffness=constant", "parameters.omega=2.4", "parameters.F=0.14"], "1-1-0"),
    (["model.dofs=torsional", "model.stiffness=harmonic", "model.stiffness_amplitude=0.3", "parameters.omega=2.0",
      "parameters.F=0.05", "parameters.epsilon=0.7"], "back-side impacts"),
    (["parameters.omega=2.0"], "full model, micro-element"),
])
def test_contact_fractions_sum_to_one_and_converge(sets, what):
    runs = {}
    for spp in (32, 128, 2048):
        res = simulate_point(cfg_of(IMPACTING, sets, f"output.engineering_samples_per_period={spp}"))
        o = res.outputs
        f = np.array([o["drive_fraction"], o["free_fraction"], o["back_fraction"]])
        assert np.all(f >= 0.0) and abs(f.sum() - 1.0) < 1e-12
        runs[spp] = f
        impacts = res.drive_t.size + res.back_t.size
        assert o["impacts_per_period"] == impacts / res.strobe.shape[0]  # exact: from the located impacts
    assert 0.0 < runs[2048][0] < 1.0 and runs[2048][1] > 0.0  # the motion does disengage
    if what == "back-side impacts":
        assert runs[2048][2] > 0.0
    # each switch located by linear interpolation of the switching functions: the error falls as 1/spp^2
    e32, e128 = np.abs(runs[32] - runs[2048]).max(), np.abs(runs[128] - runs[2048]).max()
    assert e128 < 2e-4 and e128 < e32 / 6, (e32, e128)


def test_outputs_are_in_the_sweep_file(tmp_path):
    cfg = tiny("sweep.points=4", "sweep.chunks=2")
    path = tmp_path / "s.h5"
    run_sweep(cfg, path=path, jobs=1, progress=False)
    with h5py.File(path) as f:
        sw = f["sweep"]
        total = sw["drive_fraction"][()] + sw["free_fraction"][()] + sw["back_fraction"][()]
        np.testing.assert_allclose(total, 1.0, rtol=0, atol=1e-12)
        assert np.all(sw["load_factor"][()] >= 1.0) and np.all(sw["dte_rms"][()] > 0)
        assert np.all(np.isnan(sw["scale_length_um"][()]))  # dimensionless inputs: no physical scales
        assert sw["dimensionless_value"].attrs["parameter"] == "omega"
        np.testing.assert_array_equal(sw["dimensionless_value"][()], sw["omega"][()])
    off = tmp_path / "off.h5"
    run_sweep(tiny("sweep.points=4", "sweep.chunks=2", "output.engineering_samples_per_period=0"), path=off, jobs=1,
              progress=False)
    with h5py.File(off) as g, h5py.File(path) as f:
        assert np.all(np.isnan(g["sweep/load_factor"][()]))
        # the samples do not touch the motion: every section point is the same with and without them
        for name in ("time", "drive", "back"):
            np.testing.assert_array_equal(g[f"sections/{name}/state"][()], f[f"sections/{name}/state"][()])
        np.testing.assert_array_equal(g["sweep/tle"][()], f["sweep/tle"][()])


def test_the_facts_of_the_tables_are_those_of_the_tables_given():
    """The jumps and sample-phase stiffnesses the outputs keep per tables: recomputed for other tables (another
    gear), equal to a fresh computation, and dropped with their tables."""
    import dataclasses
    import gc

    from bevelsweep.analysis import outputs
    from bevelsweep.analysis.point import mesh_tables

    a = mesh_tables(cfg_of())
    b = mesh_tables(cfg_of("gear.teeth=[12, 18]"))
    fa, fb = outputs._facts(a), outputs._facts(b)
    assert outputs._facts(a) is fa and fb is not fa
    near, kd, kb = fb.grid(64)
    phase = np.concatenate([[0.0], np.arange(1, 65) / 64 - outputs.LEFT])
    np.testing.assert_array_equal(kb, outputs.stiffness_at(b, 1, phase))
    assert not np.array_equal(fa.grid(64)[2], kb)
    np.testing.assert_array_equal(fb.jumps, outputs.table_jumps(b))
    c = dataclasses.replace(b)  # tables of their own (mesh_tables keeps b in its cache)
    assert outputs._facts(c) is not fb
    key = id(c)
    del c
    gc.collect()
    assert key not in outputs._FACTS

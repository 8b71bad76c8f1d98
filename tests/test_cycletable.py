"""Mesh-cycle tables (bevelsweep/gear/cycletable.py, docs/model.md §14): every bad table one pinned line, and the
tabulated stiffness and transmission error against the models they must reproduce."""

import dataclasses
import math
import re

import numpy as np
import pytest

from bevelsweep.analysis.point import mesh_tables, simulate_point
from bevelsweep.dynamics.kernel_tables import KernelTables
from bevelsweep.gear.cycletable import TableError, detect_jumps, read_cycle_table, te_series
from bevelsweep.gear.meshtables import QUANTITIES
from bevelsweep.gear.tables import build_tables

from helpers import cli, cfg_of
from reference_model import ReferenceModel


def write_csv(path, header, rows):
    lines = [",".join(header)] + [",".join(c if isinstance(c, str) else f"{c:.17g}" for c in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def good_rows(n=32):
    phi = np.arange(n) / n
    return [[p, 1e8 * (1.0 + 0.2 * math.cos(2 * math.pi * p))] for p in phi]


# --- bad tables ------------------------------------------------------------------------------------------------


def _bad(rows_edit=None, header=("phase", "stiffness_N_per_m"), rows=None):
    rows = good_rows() if rows is None else rows
    if rows_edit:
        rows = rows_edit([list(r) for r in rows])
    return header, rows


BAD = {  # name: (header, rows, message after "<path>: ")
    "non-numeric": (*_bad(lambda r: r[:5] + [[r[5][0], "abc"]] + r[6:]),
                    "line 7, column stiffness_N_per_m: 'abc' is not a number"),
    "nan": (*_bad(lambda r: r[:5] + [[r[5][0], "nan"]] + r[6:]),
            "line 7, column stiffness_N_per_m: nan (every cell must be a finite number)"),
    "unsorted": (*_bad(lambda r: r[:5] + [r[6], r[5]] + r[7:]),
                 "line 8: phase 0.15625 is below 0.1875 on line 7 (the phases must increase strictly)"),
    "repeated": (*_bad(lambda r: r[:6] + [[r[5][0], r[6][1]]] + r[7:]),
                 "line 8: phase 0.15625 repeats line 7 (the phases must increase strictly; mark a jump with [model] "
                 "table_jumps)"),
    "too few rows": (*_bad(lambda r: r[::4]), "8 rows: at least 16 are needed over one mesh cycle"),
    "non-positive stiffness": (*_bad(lambda r: r[:3] + [[r[3][0], 0.0]] + r[4:]),
                               "line 5, column stiffness_N_per_m: 0 (the stiffness must be > 0)"),
    "beyond one cycle": (*_bad(lambda r: [[2 * p, k] for p, k in r]),
                         "phase from 0 to 1.9375: one mesh cycle is [0, 1)"),
    "part of a cycle": (*_bad(lambda r: [[0.5 * p, k] for p, k in r]),
                        "phase from 0 to 0.484375 is not one mesh cycle: the rows leave a gap of 0.515625 across its "
                        "end, over 2 times their largest step"),
    "unknown column": (("phase", "stiffness"), good_rows(),
                       "line 1: unknown column 'stiffness' (the columns are phase, roll_angle_deg, stiffness_N_per_m, "
                       "te_um)"),
    "no phase column": (("stiffness_N_per_m", "te_um"), good_rows(),
                        "line 1: the header must name one phase column (phase or roll_angle_deg) and stiffness_N_per_m "
                        "and/or te_um, not 'stiffness_N_per_m,te_um'"),
    "cells": (*_bad(lambda r: r[:2] + [r[2] + [1.0]] + r[3:]), "line 4: 3 cells, the header names 2"),
    "no stiffness column": (("phase", "te_um"), good_rows(),
                            'no stiffness_N_per_m column, which [model] stiffness = "table" reads'),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_table_is_one_pinned_line(name, tmp_path):
    header, rows, message = BAD[name]
    path = write_csv(tmp_path / "k.csv", header, rows)
    cfg = cfg_of("model.stiffness=table", f"model.table_file={path}")
    with pytest.raises(TableError, match="^" + re.escape(f"{path}: {message}") + "$"):
        mesh_tables(cfg)


def test_missing_file_and_exit_status(tmp_path):
    path = tmp_path / "absent.csv"
    with pytest.raises(TableError, match="^" + re.escape(f"{path}: no such file (the [model] table_file)") + "$"):
        read_cycle_table(str(path), 10)
    done = cli("units", "--set", "model.stiffness=table", "--set", f"model.table_file={path}")
    assert done.returncode == 2 and done.stderr == f"Error: {path}: no such file (the [model] table_file)\n"
    bad = write_csv(tmp_path / "bad.csv", *BAD["nan"][:2])
    done = cli("orbit", "--set", "model.stiffness=table", "--set", f"model.table_file={bad}")
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and done.stderr.startswith(f"Error: {bad}: line 7")


def test_too_few_rows_for_the_te_harmonics_and_between_jumps(tmp_path):
    path = write_csv(tmp_path / "te.csv", ("phase", "te_um"), [[p, 1.0] for p in np.arange(16) / 16])
    with pytest.raises(TableError, match=re.escape(f"{path}: 16 rows of te_um: te_harmonics = 8 needs at least 17")):
        te_series(read_cycle_table(str(path), 10), 8)
    k = write_csv(tmp_path / "k.csv", ("phase", "stiffness_N_per_m"), good_rows())
    cfg = cfg_of("model.stiffness=table", f"model.table_file={k}", "model.table_jumps=[0.0, 0.05]")
    with pytest.raises(TableError, match=re.escape(f"{k}: 2 rows between the jumps at phases 0 and 0.05: at least 4 "
                                                   "are needed to fit a piece (check [model] table_jumps)")):
        mesh_tables(cfg)
    with pytest.raises(Exception, match=re.escape('[model] table_file = \'\': must name a CSV file when stiffness = '
                                                  '"table" (the mesh cycle table)')):
        cfg_of("model.stiffness=table")
    with pytest.raises(Exception, match=re.escape("[model] transmission_error = 'table': needs the length unit b")):
        cfg_of("model.transmission_error=table", f"model.table_file={path}")


# --- the stiffness ----------------------------------------------------------------------------------------------

KAPPA = 0.3


def test_a_cosine_table_is_the_harmonic_stiffness(tmp_path):
    rows = [[p, 2.4e8 * (1.0 + KAPPA * math.cos(2 * math.pi * p))] for p in np.arange(200) / 200]
    path = write_csv(tmp_path / "cos.csv", ("phase", "stiffness_N_per_m"), rows)
    run = ["integration.transient_periods=200", "integration.record_periods=20", "lyapunov.enabled=false",
           "model.friction=false", "parameters.omega=1.1"]
    table = cfg_of(run, "model.stiffness=table", f"model.table_file={path}")
    harmonic = cfg_of(run, "model.stiffness=harmonic", f"model.stiffness_amplitude={KAPPA}")
    t = mesh_tables(table)
    assert t.jumps == () and t.fit_residual < 1e-13  # "detect" finds no jump in a smooth curve
    assert t.k_mean_N_per_m == pytest.approx(2.4e8, rel=1e-14)
    a, b = simulate_point(table), simulate_point(harmonic)
    assert a.status == b.status == 0 and a.label == b.label and a.n >= 1
    assert np.max(np.abs(a.strobe - b.strobe)) < 1e-9


def _micro_element_rows(tables, n):
    """(phase, k in N/m) of the drive-side micro-element k at n phases of the cycle, none exactly at a jump."""
    phi = (np.arange(n) + 0.5) / n
    return phi, tables.evaluate(0, phi)["k"] * tables.k_mean_N_per_m


def _lumped_micro_element(tables):
    """The micro-element tables in the lumped-load reading of a table: h = 1, the back side reads the drive curve."""
    coef = tables.coef.copy()
    h = QUANTITIES.index("h")
    coef[:, :, h, :] = 0.0
    coef[:, :, h, 0] = 1.0
    coef[1] = coef[0]
    return dataclasses.replace(tables, coef=coef)


TORSIONAL = ["model.dofs=torsional", "model.friction=false", "lyapunov.enabled=false",
             "integration.transient_periods=400", "integration.record_periods=24"]


@pytest.mark.parametrize("omega", [0.9, 1.2, 2.4])
def test_a_sampled_micro_element_curve_reproduces_the_micro_element_model(omega, tmp_path):
    base = cfg_of(TORSIONAL, f"parameters.omega={omega}")
    me = build_tables(base.gear, mu_d=0.0, mu_k=0.0, friction=False)
    dz = me.contact_ratio - 1.0
    phi, k = _micro_element_rows(me, 600)
    path = write_csv(tmp_path / "me.csv", ("phase", "stiffness_N_per_m"), np.column_stack([phi, k]))
    table = cfg_of(TORSIONAL, f"parameters.omega={omega}", "model.stiffness=table", f"model.table_file={path}",
                   f"model.table_jumps=[0.0, {dz!r}]")
    t = mesh_tables(table)
    assert t.fit_residual < 1e-10 and t.k_mean_N_per_m == pytest.approx(me.k_mean_N_per_m, rel=1e-10)
    reference = simulate_point(base, tables=KernelTables.from_mesh(_lumped_micro_element(me)))
    mine = simulate_point(table)
    assert reference.status == mine.status == 0
    assert reference.label == mine.label and reference.n >= 1, (reference.label, mine.label)
    assert np.max(np.abs(mine.strobe - reference.strobe)) < 1e-6


def test_jumps_are_detected_half_way_between_rows():
    me = build_tables(cfg_of().gear, mu_d=0.0, mu_k=0.0, friction=False)
    phi, k = _micro_element_rows(me, 400)
    jumps = detect_jumps(phi, k)
    # the rows sit at (i + 1/2)/400: the jump at 0 is found at 0 (between the last row and the first), the one at
    # eps - 1 = 0.3530 half-way between its two rows, within half a row spacing of it
    assert jumps.size == 2 and jumps[0] == pytest.approx(0.0, abs=1e-12)
    assert abs(jumps[1] - (me.contact_ratio - 1.0)) <= 0.5 / 400


def test_roll_angle_column(tmp_path):
    rows = good_rows()
    by_phase = write_csv(tmp_path / "p.csv", ("phase", "stiffness_N_per_m"), rows)
    by_angle = write_csv(tmp_path / "a.csv", ("roll_angle_deg", "stiffness_N_per_m"), [[36.0 * p, k] for p, k in rows])
    a, b = read_cycle_table(str(by_phase), 10), read_cycle_table(str(by_angle), 10)  # one cycle = 360/10 deg
    np.testing.assert_allclose(a.phase, b.phase, rtol=0, atol=1e-15)
    with pytest.raises(TableError, match=re.escape("roll_angle_deg from 0 to 72 deg: one mesh cycle is [0, 36) deg")):
        read_cycle_table(str(write_csv(tmp_path / "c.csv", ("roll_angle_deg", "stiffness_N_per_m"),
                                       [[72.0 * p / 0.96875, k] for p, k in rows])), 10)


# --- the transmission error ---------------------------------------------------------------------------------------

B_UM = 25.0  # the length unit of these runs


def test_a_first_harmonic_te_table_is_the_epsilon_model(tmp_path):
    eps = 0.2
    phi = np.arange(90) / 90
    rows = np.column_stack([phi, 3.0 + eps * B_UM * np.cos(2 * np.pi * phi)])  # a static offset does not count
    path = write_csv(tmp_path / "te.csv", ("phase", "te_um"), rows)
    run = ["integration.transient_periods=400", "integration.record_periods=20", "lyapunov.enabled=false",
           f"physical.length_scale_um={B_UM}", "parameters.omega=0.9"]
    table = cfg_of(run, "model.transmission_error=table", f"model.table_file={path}")
    harmonic = cfg_of(run, f"parameters.epsilon={eps}")
    a, b = simulate_point(table), simulate_point(harmonic)
    assert a.status == b.status == 0 and a.label == b.label and a.n >= 1
    assert np.max(np.abs(a.strobe - b.strobe)) < 1e-8


def test_te_harmonics_drive_the_x_n_row_as_the_reference_model_says(tmp_path):
    # e(phi) with a second and a third harmonic: the kernel's forcing against the reference integration's
    phi = np.arange(120) / 120
    e_um = 5.0 * np.cos(2 * np.pi * phi) + 1.2 * np.sin(4 * np.pi * phi) - 0.5 * np.cos(6 * np.pi * phi + 0.3)
    path = write_csv(tmp_path / "te.csv", ("phase", "te_um"), np.column_stack([phi, e_um]))
    cfg = cfg_of("model.transmission_error=table", f"model.table_file={path}", "model.te_harmonics=4",
                 f"physical.length_scale_um={B_UM}", "integration.rtol=1e-11", "integration.atol=1e-13",
                 "integration.transient_periods=0", "integration.record_periods=30", "lyapunov.enabled=false",
                 "integration.transient_mode=fixed", "model.dofs=torsional", "model.stiffness=harmonic", "model.stiffness_amplitude=0.2",
                 "parameters.omega=1.3", "parameters.F=0.1")
    series = te_series(read_cycle_table(str(path), 10), 4)
    expected = np.array([[5.0, 0.0], [0.0, 1.2], [-0.5 * math.cos(0.3), 0.5 * math.sin(0.3)], [0.0, 0.0]]) * 1e-6
    np.testing.assert_allclose(series.harmonics, expected, rtol=0, atol=1e-18)
    from bevelsweep.gear.physical import resolve

    res = resolve(cfg)
    assert res.parameters.epsilon == 0.0
    bs = simulate_point(res)
    model = ReferenceModel.from_config(res)
    model.te = series.harmonics / (B_UM * 1e-6)
    ref = model.run(res.initial.state(res.parameters), 30, rtol=1e-12, atol=1e-12)
    assert len(ref.drive_t) == len(bs.drive_t) and len(ref.drive_t) > 5
    assert len(ref.back_t) == len(bs.back_t) and len(ref.back_t) > 3  # back-side impacts too
    assert np.max(np.abs(bs.strobe - ref.strobe) / (1 + np.abs(ref.strobe))) < 1e-7

"""Chains that mean what they say: every point starts from its predecessor, whatever the chunks.

The reproductions of the labels-and-continuation issue, each against a reference that does not use
the chunked machinery: a one-chunk run, and for the single-DOF backlash oscillator its fold, located
independently by continuation of the exact piecewise-linear solution (tests/oracles: the resonant
impacting branch of F = 0.1, ε = 0.06, ζ = 0.05, D = 1 ends in a fold at ω = 0.53714575, the
non-impacting one at 0.80386598).
"""

import numpy as np
import pytest

from bevelsweep.analysis import point as point_module
from bevelsweep.analysis.classify import START_INITIAL, START_PREDECESSOR, START_RESTART, Motion
from bevelsweep.errors import Status
from bevelsweep.io.read import read_sweep
from bevelsweep.sweeps import chains
from bevelsweep.sweeps import run as run_module
from bevelsweep.sweeps.run import run_sweep

from helpers import cfg_of

OSCILLATOR = ["model.dofs=torsional", "model.stiffness=constant", "parameters.F=0.1", "parameters.epsilon=0.06",
              "parameters.zeta=0.05", "parameters.D=1"]
DOWN = [*OSCILLATOR, "sweep.start=0.4", "sweep.stop=1.6", "sweep.points=241", "sweep.direction=down",
        "integration.transient_periods=300", "integration.record_periods=50", "sweep.chunk_transient_periods=300"]
FOLD = 0.53714575  # the lower fold of the impacting branch (exact piecewise-linear solution, to 1e-8)


@pytest.fixture(scope="module")
def down_sweeps(tmp_path_factory):
    """The oscillator's down sweep through its primary resonance with 1, 8 and 16 chunks."""
    tmp = tmp_path_factory.mktemp("down")
    out = {}
    for chunks in (1, 8, 16):
        run_sweep(cfg_of(DOWN, f"sweep.chunks={chunks}"), path=tmp / f"c{chunks}.h5", jobs=2, progress=False)
        out[chunks] = read_sweep(tmp / f"c{chunks}.h5", sections=False)
    return out


def test_the_resonant_branch_persists_to_its_fold_whatever_the_chunks(down_sweeps):
    """Before: the impacting 1-1-0 branch was lost at ω = 0.70 with 8 chunks and 0.775 with 16 (block
    starts from [initial]); it persists to 0.54 with one chunk.  The lowest 1-1-0 point is the last grid
    value above the fold of the exact solution, for every chunking."""
    step = 1.2 / 240
    for chunks, f in down_sweeps.items():
        impacting = f.value[f.label == "1-1-0"]
        assert FOLD < impacting.min() < FOLD + step, chunks
        assert np.array_equal(f.label, down_sweeps[1].label), chunks
        assert f.start[0] == START_INITIAL and np.all(f.start[1:] == START_PREDECESSOR)


def test_the_down_sweep_of_both_continues_from_the_up_sweep_s_end(tmp_path):
    """Before: every down row of ω 1.15-1.20 differed from the up rows (the down run started from
    [initial]); continued from the up run's end, it matches them."""
    cfg = cfg_of("sweep.start=1.15", "sweep.stop=1.20", "sweep.points=16", "sweep.direction=both", "sweep.chunks=1")
    run_sweep(cfg, path=tmp_path / "both.h5", jobs=1, progress=False)
    f = read_sweep(tmp_path / "both.h5", sections=False)
    up, down = f.label[:16], f.label[16:][::-1]
    assert set(up) == {"1-0-0", "1-1-0"}
    assert np.array_equal(up, down)
    assert f.start[16] == START_PREDECESSOR


def test_after_a_failed_point_the_chain_restarts_from_the_last_good_point(tmp_path, monkeypatch):
    """Before: one diverged point at ω = 1.1923 made the next six chaotic or quasi-periodic instead of
    1-1-0, the chain restarting from [initial].  Now the point after it restarts from the last good
    state (and the file says so), and the labels after it are those of the run without the failure."""
    values = [1.1850, 1.1873, 1.1896, 1.1923, 1.1946, 1.1969, 1.1992, 1.2015, 1.2038]
    cfg = cfg_of(f"sweep.values={values}", "sweep.chunks=1")
    run_sweep(cfg, path=tmp_path / "clean.h5", jobs=1, progress=False)
    real = point_module.simulate_point

    def fails_at_1_1923(point, *args, **kw):
        if point.parameters.omega == 1.1923:  # a point that diverges: a tiny bound on the state
            point = point.replace_parameter("omega", 1.1923)
            import dataclasses
            point = dataclasses.replace(point, integration=dataclasses.replace(point.integration, divergence=0.5))
        return real(point, *args, **kw)

    monkeypatch.setattr(point_module, "simulate_point", fails_at_1_1923)  # where the sweep looks it up, at each point
    run_sweep(cfg, path=tmp_path / "forced.h5", jobs=1, progress=False)
    clean, forced = (read_sweep(tmp_path / name, sections=False) for name in ("clean.h5", "forced.h5"))
    assert forced.status[3] == Status.DIVERGED and forced.start[4] == START_RESTART
    assert list(forced.label[4:]) == list(clean.label[4:])
    assert set(clean.label[4:]) == {"1-1-0"}


def test_a_chain_of_repairs_in_one_task_is_the_repairs_one_at_a_time():
    """repair_chain (the ready chunks of a chain in one task) against repairing chunk after chunk, each from the
    final rows of the one before: the same points, bit for bit; with ``points`` it stops after a chunk."""
    from bevelsweep.sweeps.plan import plan_sweep
    from helpers import run_chunk

    cfg = cfg_of(DOWN, "sweep.points=24", "sweep.chunks=4", "sweep.start=0.5", "sweep.stop=0.9",
                 "integration.transient_periods=100", "sweep.chunk_transient_periods=100")
    plan = plan_sweep(cfg.sweep)
    spec = [run_chunk(cfg, c.values) for c in plan.chunks]
    sigs = [[chains.signature(r, cfg) for r in s] for s in spec]
    final, by_one = list(spec[0]), []
    for c, s, g in zip(plan.chunks[1:], spec[1:], sigs[1:]):
        state, code = chains.after(final, None, START_INITIAL)
        repaired = chains.repair(cfg, c.values, state, code, g)
        by_one.append(repaired)
        final += repaired + s[len(repaired):]
    assert any(len(r) > 1 for r in by_one)  # a repair that re-runs more than one point: the chaining is tested
    state, code = chains.after(spec[0], None, START_INITIAL)
    rest = plan.chunks[1:]
    args = ([cfg] * len(rest), [c.values for c in rest], state, code, sigs[1:],
            [([r.status for r in s], [r.final_state for r in s]) for s in spec[1:]])
    chained = chains.repair_chain(*args)
    assert [len(r) for r in chained] == [len(r) for r in by_one]
    for a, b in zip(sum(chained, []), sum(by_one, [])):
        assert a.label == b.label and a.start == b.start
        np.testing.assert_array_equal(a.final_state, b.final_state)
        np.testing.assert_array_equal(a.strobe, b.strobe)
    assert len(chains.repair_chain(*args, points=1)) == 1


def test_every_repair_starts_once_from_the_final_rows_before_it(tmp_path, monkeypatch, down_sweeps):
    """A chunk is repaired only once the chunk before it is final, from the final state of the row before it
    (never from a guess), once per chunk (a chain of repairs in one task counts its chunks); the labels are those
    of the one-chunk sweep."""
    starts = {}
    real = run_module._repair_task

    def recording(cfgs, values, state, code, *rest):
        out = real(cfgs, values, state, code, *rest)
        for vals, redone in zip(values, out[0]):
            starts.setdefault(float(vals[0]), []).append(redone[0].start)
        starts[float(values[0][0])][-1] = None if state is None else state.copy()
        return out

    monkeypatch.setattr(run_module, "_repair_task", recording)
    path = tmp_path / "c16.h5"
    run_sweep(cfg_of(DOWN, "sweep.chunks=16"), path=path, jobs=1, progress=False)
    f = read_sweep(path)
    assert np.array_equal(f.label, down_sweeps[1].label)
    assert len(starts) == 15 and all(len(s) == 1 for s in starts.values()), starts
    rows = {float(v): i for i, v in enumerate(f.value)}
    for value, (tried,) in starts.items():
        if isinstance(tried, np.ndarray):  # the first chunk of a task: its start state is the task's
            before, _ = f.sections["time"].of(rows[value] - 1)
            assert np.array_equal(tried, before[-1]), value


def test_the_value_after_a_chunk_is_the_next_of_its_direction():
    """Up then down over six values in two chunks a direction: a chunk is followed by the next chunk's first value
    while the direction goes on, by nothing at the turn and at the end; a plane's rows each end their chain."""
    from bevelsweep.sweeps.plan import plan_of

    grid = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    plan = plan_of(cfg_of(f"sweep.values={grid}", "sweep.chunks=2", "sweep.direction=both"))
    assert [plan.following(c, c.stop) for c in plan.chunks] == [0.8, None, 0.7, None]
    assert [plan.following(c, c.start + 1) for c in plan.chunks] == [0.6, 0.9, 0.9, 0.6]  # inside a chunk
    plane = plan_of(cfg_of(f"sweep.values={grid}", "sweep.chunks=2", "plane.parameter=F", "plane.start=0.1",
                           "plane.stop=0.2", "plane.points=2"))
    assert [plane.following(c, c.stop) for c in plane.chunks] == [0.8, None, 0.8, None]


def test_a_repaired_chunk_s_last_point_is_rechecked_against_the_next_chunk():
    """The backlash oscillator far from its orbit (tests/test_labels.py): 5 + 20 periods leave ω = 0.3 not settled,
    and the chain continued to ω = 0.301 settles on 1-0-0. When ω = 0.3 ends a chunk that a repair re-runs, the
    recheck looks at the next chunk's first value as inside a chunk: the point runs on for 100 periods and is the
    linear orbit, with its exponent −ζ."""
    from test_labels import SLOW

    cfg = cfg_of(SLOW, "sweep.values=[0.299, 0.3, 0.301]", "sweep.chunks=3",
                 "integration.recheck_transient_periods=100")
    start = cfg.initial.state(cfg.parameters)
    spec = chains.run_points(cfg, np.array([0.3]), start, START_PREDECESSOR, following=0.301)
    twin = [chains.signature(spec[0], cfg)]
    assert spec[0].label == "1-0-0"  # as a piece with 0.301 after it
    [alone] = chains.repair(cfg, np.array([0.3]), start, START_PREDECESSOR, twin)  # nothing after it: no recheck
    assert alone.motion == Motion.NOT_SETTLED
    [[repaired]] = chains.repair_chain([cfg], [np.array([0.3])], start, START_PREDECESSOR, [twin],
                                       [([spec[0].status], [spec[0].final_state])], following=[0.301])
    assert repaired.label == "1-0-0" and repaired.transient == 5 + 20 + 100
    assert repaired.tle == pytest.approx(-0.01, rel=1e-4)

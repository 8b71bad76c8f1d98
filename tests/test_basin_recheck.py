"""Basin boundaries rechecked: which starts are next to a boundary, the tighter tolerances, and the map after."""

from pathlib import Path

import h5py
import numpy as np

from bevelsweep.analysis.attractors import (
    RECHECK_TIGHTER, boundary_starts, recheck_config,
)
from bevelsweep.config import load_config

DATA = Path(__file__).resolve().parent / "data"


def test_boundary_starts_are_those_with_a_neighbour_on_another_attractor():
    ids = np.array([[0, 0, 1],
                    [0, 0, 1],
                    [0, -1, 0]])
    rows = boundary_starts(ids.ravel(), ids.shape)
    # (0,1)|(0,2), (1,1)|(1,2), (1,2)|(2,2), (2,2) and its left neighbour not computed; diagonals do not count
    assert list(rows) == [1, 2, 4, 5, 8]
    assert boundary_starts(np.zeros(9, dtype=int), (3, 3)).size == 0


def test_recheck_tolerances_are_a_hundred_times_tighter():
    cfg = load_config(None)
    tight = recheck_config(cfg)
    assert tight.integration.rtol == cfg.integration.rtol / RECHECK_TIGHTER == 1e-10
    assert tight.integration.atol == cfg.integration.atol / RECHECK_TIGHTER
    assert recheck_config(load_config(None, ["integration.rtol=1e-13"])).integration.rtol == 1e-14


OSCILLATOR = ["model.dofs=torsional", "model.stiffness=constant", "parameters.F=0.1", "parameters.epsilon=0.06",
              "parameters.zeta=0.05", "parameters.D=1", "parameters.omega=0.7", "integration.transient_mode=converged",
              "lyapunov.enabled=false", "basins.points=[5,5]", "basins.chunks=1"]
COARSE = ["integration.rtol=1e-3", "integration.atol=1e-5", "integration.settle_tolerance=1e-2"]


def test_the_recheck_moves_boundary_starts_to_the_exact_solution_s_attractor(tmp_path):
    """The backlash oscillator of tests/test_basins.py, whose exact piecewise-linear solution gives every start's
    attractor (tests/data: the 41 x 41 grid; every 10th start is this 5 x 5 one).  At rtol 1e-3 some starts reach
    the wrong one of its two coexisting orbits; rerun at 1e-5 where a neighbour reached the other, every start
    is on the oracle's orbit, and the file and ``info`` count the starts rerun and those that changed.  The library's
    ``run_basins`` does it (the command calls it); with ``recheck=False`` the first runs stand until a later call."""
    from bevelsweep.commands.info import basins_lines, basins_summary
    from bevelsweep.io.basins import read_basins
    from bevelsweep.sweeps.basins import run_basins

    impacting = np.load(DATA / "oscillator_basins_41.npy").T[::10, ::10] == 1  # the oracle indexes [iv, ix]
    path = tmp_path / "coarse.h5"
    cfg = load_config(None, [*OSCILLATOR, *COARSE])
    plain = run_basins(cfg, path=path, jobs=1, progress=False, recheck=False)
    first_ids = read_basins(path).ids
    assert plain.rechecked is None and "rerun" not in plain.summary()
    report = run_basins(cfg, path=path, jobs=1, progress=False)
    b = read_basins(path)
    first = b.table.label.reshape(b.grid.shape) == "1-1-0"  # /sweep keeps the first runs
    final = np.array([label == "1-1-0" for label in b.attractors.label])[b.ids]
    assert np.count_nonzero(first != impacting) >= 3  # the coarse runs miss the oracle ...
    assert np.array_equal(final, impacting)            # ... and the reruns at the boundary put every start right
    unchecked = np.array([label == "1-1-0" for label, _, _ in plain.attractors])[first_ids]
    assert not np.array_equal(unchecked, impacting)  # recheck=False: the first runs' map, as it was
    with h5py.File(path) as f:
        mark = f["basins/rechecked"][()]
        assert f["basins"].attrs["recheck_rtol"] == 1e-5
    assert np.all(mark[first != impacting] == 2) and report.changed == np.count_nonzero(mark == 2)
    assert report.rechecked == np.count_nonzero(mark) < mark.size
    summary = basins_summary(path, warn=lambda text: None)
    assert summary["boundary_recheck"]["changed"] == report.changed
    assert f"{report.rechecked}, of which {report.changed} changed attractor" in basins_lines(summary)[-1]
    again = run_basins(cfg, path=path, jobs=1, progress=False)
    assert (again.rechecked, again.changed) == (report.rechecked, report.changed)  # resumed: nothing more to do

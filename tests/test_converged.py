"""Converged transients against a long fixed-mode reference: the same motions for a fraction of the work.

The reference integrates 2000 transient and 600 recorded periods at every point of a coarse Fig. 13
grid (with continuation, as the paper's sweeps); the default converged mode stops a transient once the
motion has settled.  They must name the same motion almost everywhere (a difference only where the
reference's label changes within two grid steps, or between two non-periodic classes, which the
exponent of a finite record separates), find the same periodic orbits (Newton-refined, to 1e-6), and
the converged mode must integrate far fewer periods.
"""

import numpy as np
import pytest

from bevelsweep.analysis.classify import Motion
from bevelsweep.config import load_config
from bevelsweep.io.read import read_sweep
from bevelsweep.sweeps.run import run_sweep

ROOT_CONFIG = "configs/omega.toml"
GRID = ["sweep.points=60", "sweep.chunks=2"]
NEAR = 2  # grid steps around a transition of the reference


def _orbit_distance(a, b):
    scale = 1.0 + max(np.max(np.abs(a)), np.max(np.abs(b)))
    d = np.abs(a[:, None, :] - b[None, :, :]).max(axis=2)
    return max(d.min(axis=1).max(), d.min(axis=0).max()) / scale


@pytest.mark.slow
def test_converged_transients_find_the_motions_of_a_long_reference(tmp_path, request):
    root = request.config.rootpath
    ref_path, conv_path = tmp_path / "reference.h5", tmp_path / "converged.h5"
    run_sweep(load_config(root / ROOT_CONFIG, GRID + [
        "integration.transient_mode=fixed", "integration.transient_periods=2000", "integration.record_periods=600",
        "sweep.chunk_transient_periods=2000"]), path=ref_path, jobs=2, progress=False)
    run_sweep(load_config(root / ROOT_CONFIG, GRID), path=conv_path, jobs=2, progress=False)
    ref, conv = read_sweep(ref_path), read_sweep(conv_path)
    assert np.array_equal(ref.value, conv.value)

    change = np.zeros(ref.points, dtype=bool)
    change[1:] = ref.label[1:] != ref.label[:-1]
    near = np.zeros(ref.points, dtype=bool)
    for i in np.flatnonzero(change):
        near[max(0, i - NEAR - 1):i + NEAR + 1] = True
    periodic = (ref.motion == Motion.PERIODIC, conv.motion == Motion.PERIODIC)
    differ = np.flatnonzero(ref.label != conv.label)
    unexplained = [i for i in differ if not near[i] and (periodic[0][i] or periodic[1][i])]
    assert len(differ) <= 0.05 * ref.points, list(zip(ref.value[differ], ref.label[differ], conv.label[differ]))
    assert unexplained == [], [(ref.value[i], ref.label[i], conv.label[i]) for i in unexplained]

    same = np.flatnonzero((ref.label == conv.label) & periodic[0] & periodic[1])
    assert same.size > 0.8 * ref.points
    worst = 0.0
    for i in same:
        a, b = ref.sections["orbit"].of(i)[0], conv.sections["orbit"].of(i)[0]
        if a.shape[0] and b.shape[0]:
            worst = max(worst, _orbit_distance(a, b))
    assert worst < 1e-6

    work = lambda f: float(np.sum(f.transient) + np.sum(f.recorded))  # noqa: E731 -- integrated mesh periods
    assert work(conv) < 0.2 * work(ref)

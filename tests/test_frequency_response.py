"""The frequency response of a sweep in both directions, and --xlim on the output figures.

Up and down rows are two curves, each in the order its sweep ran, holding exactly that direction's rows;
jumps (the ends of a hysteresis loop) are found on a curve with a known loop; every output panel and the
single-output figure take the x limits.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from bevelsweep.config import load_config  # noqa: E402
from bevelsweep.io.read import read_sweep  # noqa: E402
from bevelsweep.plotting import plot_file  # noqa: E402
from bevelsweep.plotting.outputs import jumps, output_figure, outputs_figure, regime_spans  # noqa: E402

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
SHORT = ("sweep.points=10", "integration.transient_periods=30", "integration.record_periods=20",
         "sweep.chunk_transient_periods=30", "sweep.chunks=2", "model.dofs=torsional", "sweep.start=1.0",
         "sweep.stop=2.6", "lyapunov.enabled=false")


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    from bevelsweep.commands.run import run

    path = tmp_path_factory.mktemp("fr") / "both.h5"
    run(load_config(CONFIGS / "omega.toml", [*SHORT, "sweep.direction=both"]), output=path, jobs=1, progress=False,
        echo=lambda *_: None)
    return read_sweep(path)


def _curves(ax):
    return [line for line in ax.get_lines() if line.get_label().startswith("sweep")]


def test_up_and_down_rows_are_two_curves_in_their_sweep_order(both):
    fig = outputs_figure(both)
    up, down = _curves(fig.axes[0])
    assert up.get_label() == "sweep up" and down.get_label() == "sweep down"
    assert up.get_linestyle() != down.get_linestyle()
    for line, sign in ((up, 1), (down, -1)):
        rows = np.flatnonzero(both.direction == sign)
        x = np.asarray(line.get_xdata())
        assert np.all(np.diff(x) * sign > 0)  # the order the sweep ran, never a zig-zag between directions
        order = np.argsort(both.value[rows])[:: sign]
        np.testing.assert_array_equal(line.get_ydata(), both.load_factor[rows][order])


def test_jumps_are_the_ends_of_a_hysteresis_loop():
    x = np.linspace(0.5, 2.0, 61)
    up = np.where(x < 1.4, 1.0 + 3.0 * (x - 0.5), 0.6)     # climbs the resonant branch, drops at 1.4
    down = np.where(x < 1.1, 1.0 + 3.0 * (x - 0.5), 0.6)   # stays low down to 1.1, then jumps up
    assert list(jumps(x, up)) == [int(np.flatnonzero(x < 1.4)[-1])]
    xd, yd = x[::-1], down[::-1]
    assert list(jumps(xd, yd)) == [int(np.flatnonzero(xd >= 1.1)[-1])]
    assert jumps(x, 1.0 + 0.01 * np.sin(5 * x)).size == 0  # a smooth curve has none


def test_xlim_applies_to_every_output_panel_and_to_one_output(both, tmp_path):
    lim = (1.2, 2.0)
    fig = outputs_figure(both, xlim=lim)
    for ax in fig.axes:
        if ax.get_label() != "<colorbar>":
            assert ax.get_xlim() == pytest.approx(lim)
    for line in _curves(fig.axes[0]):
        x = np.asarray(line.get_xdata())
        assert x.size and x.min() >= lim[0] and x.max() <= lim[1]  # the value axis fits what is shown
    one = output_figure(both, "dte_rms", xlim=lim)
    assert one.axes[0].get_xlim() == pytest.approx(lim)
    from bevelsweep.plotting.common import Style

    paths = plot_file(both.path, tmp_path, var="dte_rms", style=Style(xlim=lim), warn=pytest.fail)
    assert [p.name for p in paths][-2:] == ["outputs.png", "dte_rms.png"]


def test_iso_ranges_only_for_physical_inputs(both):
    assert regime_spans(both, physical=False) == []


def test_a_chaotic_band_has_no_jumps_but_a_change_of_motion_has():
    x = np.arange(25.0)
    y = np.r_[1.0 + 0.01 * np.arange(20), [5.0, 2.0, 6.0, 2.5, 5.5]]
    labels = ["1-0-0"] * 20 + ["chaotic"] * 5
    assert list(jumps(x, y)) == [19, 20, 21, 22, 23]  # by size alone the scatter counts too
    assert list(jumps(x, y, labels)) == [19]

"""Plots of sweep, orbit and mesh files (Agg backend), checked against the data of real files.

The sweep files are short real sweeps of configs/omega.toml (12 points, 30 + 20 periods, torsional
model); the plotted artists must hold exactly the section points, labels and TLE of the file.
"""

from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from bevelsweep.cli import main  # noqa: E402
from bevelsweep.commands.info import label_intervals  # noqa: E402
from bevelsweep.config import load_config  # noqa: E402
from bevelsweep.errors import BevelsweepError  # noqa: E402
from bevelsweep.io.read import Section, read_sweep  # noqa: E402
from bevelsweep.plotting import plot_file  # noqa: E402
from bevelsweep.plotting import sweep as sp  # noqa: E402
from bevelsweep.plotting.orbit import (  # noqa: E402
    amplitude_spectrum, plot_force, plot_pair_forces, plot_phase, plot_poincare,
)

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
SHORT = ("sweep.points=12", "integration.transient_periods=30", "integration.record_periods=20",
         "sweep.chunk_transient_periods=30", "sweep.chunks=3", "model.dofs=torsional")
X_N, DX_N = 12, 13


def _quiet(*_):
    pass


def _config(*extra, name="omega.toml"):
    return load_config(CONFIGS / name, [*SHORT, *extra])


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Real files: an up sweep, a both-directions sweep, an interrupted sweep."""
    from bevelsweep.commands.run import run
    from bevelsweep.sweeps.run import run_sweep

    d = tmp_path_factory.mktemp("plots")
    run(_config(), output=d / "up.h5", jobs=1, progress=False, echo=_quiet)
    run(_config("sweep.points=6", "sweep.direction=both"), output=d / "both.h5", jobs=1, progress=False,
        echo=_quiet)

    class Stop(Exception):
        pass

    def stop(index):
        raise Stop

    with pytest.raises(Stop):
        run_sweep(_config(), path=d / "partial.h5", jobs=1, progress=False, on_chunk=stop)
    return {name: d / f"{name}.h5" for name in ("up", "both", "partial")}


@pytest.fixture(scope="module")
def up(files):
    return read_sweep(files["up"])


def _ax():
    return Figure().subplots()


def _points(lines):
    return sum(line.get_xdata().size for line in lines)


# --- the point clouds --------------------------------------------------------------------------------------------

def test_bifurcation_draws_every_stroboscopic_point(up):
    lines = sp.plot_bifurcation(up, ax=_ax())
    sec = up.sections["time"]
    assert len(lines) == 1 and _points(lines) == sec.point.size > 0
    np.testing.assert_array_equal(lines[0].get_xdata(), up.value[sec.point])
    np.testing.assert_array_equal(lines[0].get_ydata(), sec.state[:, X_N])
    assert lines[0].get_rasterized() and lines[0].get_linestyle() == "None"


def test_bifurcation_of_another_state_variable(up):
    (line,) = sp.plot_bifurcation(up, var="dx_p", ax=_ax())
    np.testing.assert_array_equal(line.get_ydata(), up.sections["time"].state[:, 1])
    assert "dot" in line.axes.get_ylabel()
    with pytest.raises(ValueError, match="unknown state variable 'v_n'"):
        sp.plot_bifurcation(up, var="v_n", ax=_ax())


def test_impacts_are_blue_drive_side_and_green_back_side(up):
    drive, back = sp.plot_impacts(up, ax=_ax())
    for line, name, colour in ((drive, "drive", "tab:blue"), (back, "back", "tab:green")):
        sec = up.sections[name]
        assert line.get_xdata().size == sec.point.size
        np.testing.assert_array_equal(line.get_ydata(), sec.state[:, DX_N])
        assert to_rgba(line.get_color()) == to_rgba(colour)
    assert up.sections["drive"].point.size > 0


def test_tle_line_and_zero_line(up):
    art = sp.plot_tle(up, ax=_ax())
    (line,) = art.lines
    order = np.argsort(up.value)
    np.testing.assert_array_equal(line.get_xdata(), up.value[order])
    np.testing.assert_array_equal(line.get_ydata(), up.tle[order])
    assert list(art.zero.get_ydata()) == [0, 0]


# --- the n-p-q strip ---------------------------------------------------------------------------------------------

def test_label_bands_of_a_synthetic_grid():
    value = np.array([0.3, 0.1, 0.2, 0.4, 0.5, 0.6])  # any order: sorted by value
    label = np.array(["2-1-0", "1-0-0", "1-0-0", "2-1-0", "", "chaotic"], dtype=object)
    motion = np.array([0, 0, 0, 0, -1, 2])
    done = np.array([True, True, True, True, False, True])
    bands = sp.label_bands(value, label, motion, done)
    assert [(b.label, b.first, b.last, b.count, b.done) for b in bands] == [
        ("1-0-0", 0.1, 0.2, 2, True), ("2-1-0", 0.3, 0.4, 2, True), ("", 0.5, 0.5, 1, False),
        ("chaotic", 0.6, 0.6, 1, True)]
    np.testing.assert_allclose([b.lo for b in bands], [0.05, 0.25, 0.45, 0.55])
    np.testing.assert_allclose([b.hi for b in bands], [0.25, 0.45, 0.55, 0.65])


def test_strip_bands_match_the_labels(up):
    ax = Figure(figsize=(10, 2), layout="constrained").subplots()
    strip = sp.plot_strip(up, ax=ax)
    expected = label_intervals(up.value, up.label, up.done)  # the intervals `bevelsweep info` prints
    assert [(b.label, b.first, b.last, b.count) for b in strip.band_data] == expected
    assert len(strip.bands) == len(expected)
    for rect, band in zip(strip.bands, strip.band_data):
        assert rect.get_x() == pytest.approx(band.lo) and rect.get_x() + rect.get_width() == pytest.approx(band.hi)
    edges = [b.lo for b in strip.band_data] + [strip.band_data[-1].hi]
    assert np.all(np.diff(edges) > 0)  # contiguous, in order
    # one transition line at every inner edge, and band texts only from the labels of the file
    segs = strip.transitions[0].get_segments()
    np.testing.assert_allclose([s[0][0] for s in segs], edges[1:-1])
    shown = {sp.BAND_TEXT.get(b.label, (b.label,))[0] for b in strip.band_data} | {"QP", "AP"}
    assert {t.get_text() for t in strip.texts} <= shown
    # every transition value written is the first value of a band
    firsts = {f"{b.first:.{sp._decimals(up.value)}f}" for b in strip.band_data[1:]}
    assert {t.get_text() for t in strip.values} <= firsts


def test_narrow_bands_are_named_in_a_key():
    value = np.linspace(0, 1, 400)
    label = np.array(["1-0-0"] * 200 + ["3-1-0"] * 2 + ["1-1-0"] * 198, dtype=object)
    f = SimpleNamespace(value=value, label=label, motion=np.zeros(400, int), done=np.ones(400, bool),
                        direction=None, points=400)  # the fields plot_strip reads
    strip = sp.plot_strip(f, ax=Figure(figsize=(8, 1.5)).subplots())
    assert sorted(t.get_text() for t in strip.texts) == ["1-0-0", "1-1-0"]
    assert [name for name, _ in strip.key] == ["3-1-0"]


# --- up and down ---------------------------------------------------------------------------------------------------

def test_up_and_down_sweeps_in_two_colours(files):
    f = read_sweep(files["both"])
    lines = sp.plot_bifurcation(f, ax=_ax())
    assert len(lines) == 2 and to_rgba(lines[0].get_color()) != to_rgba(lines[1].get_color())
    sec = f.sections["time"]
    for line, sign in zip(lines, (1, -1)):
        assert line.get_xdata().size == np.count_nonzero(f.direction[sec.point] == sign)
    assert _points(lines) == sec.point.size
    impacts = sp.plot_impacts(f, ax=_ax())
    assert len(impacts) == 4 and len({to_rgba(line.get_color()) for line in impacts}) == 4
    tle = sp.plot_tle(f, ax=_ax())
    assert len(tle.lines) == 2 and tle.lines[0].get_color() != tle.lines[1].get_color()
    strip = sp.plot_strip(f, ax=_ax())
    for sign in (1, -1):
        rows = f.direction == sign
        assert sum(1 for b in strip.band_data if b.done and b.first in f.value[rows]) >= 1
    assert len(strip.band_data) == sum(len(label_intervals(f.value[f.direction == s][::s], f.label[f.direction == s]
                                                           [::s], f.done[f.direction == s])) for s in (1, -1))


# --- files ---------------------------------------------------------------------------------------------------------

def test_sweep_file_writes_the_combined_figure_and_each_panel(files, tmp_path):
    paths = plot_file(files["up"], tmp_path, warn=pytest.fail)
    assert [p.name for p in paths] == ["sweep.png", "strip.png", "bifurcation.png", "impacts.png", "tle.png",
                                       "floquet.png", "outputs.png"]
    assert all(p.stat().st_size > 5000 for p in paths)
    svg = plot_file(files["up"], tmp_path, fmt="svg", var="dx_n", warn=pytest.fail)
    assert svg[0].suffix == ".svg" and "<image" in svg[0].read_text()  # the clouds are rasterised


def test_an_interrupted_sweep_draws_what_is_complete(files, tmp_path):
    from bevelsweep.plotting.common import Style

    f = read_sweep(files["partial"])
    done = f.done
    assert not f.complete and 0 < done.sum() < f.points
    caption = sp.missing_caption(f)
    assert caption.startswith(f"incomplete: {done.sum()} of {f.points} points computed; not yet: omega ")
    fig = sp.sweep_figure(f)
    assert fig.get_suptitle().splitlines()[1] == caption
    lines = sp.plot_bifurcation(f, ax=_ax())
    assert _points(lines) == f.sections["time"].point.size > 0
    assert set(np.unique(lines[0].get_xdata())) <= set(f.value[done])
    strip = sp.plot_strip(f, ax=_ax())
    missing = [b for b in strip.band_data if not b.done]
    assert sum(b.count for b in missing) == f.points - done.sum()
    warnings = []
    paths = plot_file(files["partial"], tmp_path, style=Style(panels=False), warn=warnings.append)
    assert [p.name for p in paths] == ["sweep.png", "outputs.png"]
    assert len(warnings) == 1 and f"{done.sum()} of {f.points} points" in warnings[0]


def test_dense_sweep_is_one_artist_per_cloud(up, tmp_path):
    """10⁶ stroboscopic points: one artist per cloud (drawn in seconds), rasterised in vector files."""
    import dataclasses

    sec = up.sections["time"]
    reps = 10**6 // sec.point.size + 1
    rng = np.random.default_rng(1)
    big = Section(state=np.tile(sec.state, (reps, 1)) + rng.normal(0, 0.01, (sec.point.size * reps, 14)),
                  point=np.tile(sec.point, reps), t=np.tile(sec.t, reps))
    f = dataclasses.replace(up, sections={**up.sections, "time": big})
    fig = sp.sweep_figure(f)
    sp.save(fig, tmp_path / "dense.png")
    sp.save(sp.sweep_figure(f), tmp_path / "dense.pdf")
    bifurcation = fig.axes[1]
    assert sum(line.get_xydata().shape[0] for line in bifurcation.lines) >= big.point.size
    assert len(bifurcation.lines) <= 4  # one artist per cloud, not one per point
    assert (tmp_path / "dense.pdf").stat().st_size < 2_000_000  # rasterised, not a path per point


def test_orbit_file(tmp_path):
    from bevelsweep.commands.orbit import orbit

    cfg = load_config(CONFIGS / "case_drive.toml", ["integration.transient_periods=30",
                                                     "integration.record_periods=20"])
    orbit(cfg, output=tmp_path / "drive.h5", echo=_quiet)
    paths = plot_file(tmp_path / "drive.h5", warn=pytest.fail)
    assert paths[0] == tmp_path / "drive_plots" / "orbit.png"
    assert [p.name for p in paths] == ["orbit.png", "phase.png", "poincare.png", "history.png", "spectrum.png",
                                       "force.png", "pair_forces.png"]
    f = read_sweep(tmp_path / "drive.h5")
    ph = plot_phase(f, ax=_ax())
    poincare = plot_poincare(f, ax=_ax())
    np.testing.assert_array_equal(poincare.points.get_xdata(), f.sections["time"].state[:, X_N])
    assert ph.trajectory.get_xdata().size == f.trajectory["t"].size
    assert [line.get_xdata()[0] for line in ph.bounds] == [cfg.parameters.D]  # -D is far from this orbit
    force = plot_force(f, ax=_ax())
    assert force.line.get_ydata().size == round(20 * cfg.output.trajectory_samples_per_period)
    pairs = plot_pair_forces(f, ax=_ax())
    np.testing.assert_allclose(pairs.F1.get_ydata() + pairs.F2.get_ydata(), pairs.F_m.get_ydata(), atol=1e-12)


def test_the_spectrum_finds_a_known_harmonic():
    """x_n = 1 + 0.3 cos(ωt) + 0.01 cos(2ωt) sampled 64 times a period over 50 periods: peaks of 0.3 at 1
    and 0.01 at 2 multiples of the mesh frequency."""
    omega, spp, periods = 1.7, 64, 50
    t = 2 * np.pi / omega * np.arange(1, spp * periods + 1) / spp
    state = np.zeros((t.size, 14))
    state[:, X_N] = 1 + 0.3 * np.cos(omega * t) + 0.01 * np.cos(2 * omega * t)
    f = SimpleNamespace(trajectory={"t": t, "state": state}, config=load_config(None, [f"parameters.omega={omega}"]))
    order, amp = amplitude_spectrum(f)
    for k, a in ((1, 0.3), (2, 0.01)):
        i = int(np.argmin(np.abs(order - k)))
        assert order[i] == pytest.approx(k, abs=1e-9) and amp[i] == pytest.approx(a, rel=1e-3)


def test_mesh_file(tmp_path):
    from bevelsweep.commands.mesh import run

    cfg = load_config(None, ["gear.slices=8", "gear.quadrature_points=16"])
    run(cfg.gear, mu_d=0.05, mu_k=0.05, friction=True, output=tmp_path / "mesh.h5", config_toml=cfg.to_toml(),
        echo=_quiet)
    paths = plot_file(tmp_path / "mesh.h5", tmp_path / "m", fmt="pdf", warn=pytest.fail)
    assert [p.name for p in paths] == ["mesh_stiffness_cycle.pdf", "mesh_stiffness_components.pdf",
                                       "mesh_stiffness_surface.pdf", "load_surface.pdf", "load_share_profile.pdf"]
    assert all(p.read_bytes().startswith(b"%PDF") for p in paths)


def _mesh_file(tmp_path):
    """A small mesh file (8 slices), ``tmp_path/mesh.h5``."""
    from bevelsweep.commands.mesh import run

    cfg = load_config(None, ["gear.slices=8", "gear.quadrature_points=16"])
    mesh = tmp_path / "mesh.h5"
    run(cfg.gear, mu_d=0.05, mu_k=0.05, friction=True, output=mesh, config_toml=cfg.to_toml(), echo=_quiet)
    return mesh


def test_options_a_kind_does_not_take_are_named_and_ignored(files, tmp_path):
    """Which options apply is each kind's record (bevelsweep.io.kinds): the others warn, and --row refuses."""
    from bevelsweep.plotting.common import Style

    mesh = _mesh_file(tmp_path)
    warnings = []
    plot_file(mesh, tmp_path / "m", var="dx_n", sweep=files["up"], style=Style(xlim=(0.0, 1.0)),
              warn=warnings.append)
    assert warnings == [f"{mesh}: --sweep applies to branch files only; ignored",
                        f"{mesh}: --var applies to sweep files and plane rows only; ignored for a mesh file",
                        f"{mesh}: --xlim and --ylim apply to sweep, orbit, branch, curve, plane and attractors figures; "
                        "ignored for a mesh file"]
    with pytest.raises(BevelsweepError, match=r"--row applies to plane files only, not to a sweep file"):
        plot_file(files["up"], tmp_path / "s", row=1.0)


def test_not_a_bevelsweep_file(tmp_path):
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(BevelsweepError,
                       match=r"other\.h5 is not a bevelsweep file; plot a sweep, orbit, mesh, branch, curve, plane, basins or "
                             r"attractors file"):
        plot_file(tmp_path / "other.h5", tmp_path)
    (tmp_path / "text.h5").write_text("hello")
    with pytest.raises(BevelsweepError, match="is not a readable HDF5 file"):
        plot_file(tmp_path / "text.h5", tmp_path)


# --- the command line ----------------------------------------------------------------------------------------------

def test_cli_plot(files, tmp_path):
    from helpers import cli

    done = cli("plot", files["partial"], "-o", tmp_path / "p", "--format", "pdf")
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [f"wrote {tmp_path / 'p' / n}.pdf" for n in
                                        ("sweep", "strip", "bifurcation", "impacts", "tle", "floquet", "outputs")]
    assert "points computed" in done.stderr
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = 1
    bad = cli("plot", tmp_path / "other.h5")
    assert bad.returncode == 2 and bad.stderr.startswith("Error: ") and len(bad.stderr.splitlines()) == 1
    assert cli("plot", files["up"], "--var", "v_n").returncode == 2


def test_figure_style_title_limits_and_resolution(files, tmp_path):
    from bevelsweep.plotting.common import Style

    f = read_sweep(files["up"])
    plain = sp.sweep_figure(f, style=Style(title=False, xlim=(1.0, 1.5), ylim=(-1.0, 2.0)))
    assert plain.get_suptitle() == ""
    assert plain.axes[0].get_xlim() == (1.0, 1.5) and plain.axes[1].get_ylim() == (-1.0, 2.0)
    small = plot_file(files["up"], tmp_path / "small", style=Style(dpi=50, panels=False), warn=pytest.fail)[0]
    large = plot_file(files["up"], tmp_path / "large", style=Style(dpi=150, panels=False), warn=pytest.fail)[0]
    from PIL import Image  # matplotlib's own dependency

    assert Image.open(large).size[0] == 3 * Image.open(small).size[0]


def test_back_side_impacts_are_in_the_legend_only_when_there_are_some(files):
    f = read_sweep(files["up"])
    labels = [line.get_label() for line in sp.plot_impacts(f, ax=_ax())]
    assert any("Γp" in name for name in labels)
    assert any("Γq" in name for name in labels) == (f.sections["back"].point.size > 0)


# --- physical units and engineering outputs -------------------------------------------------------------------------

def test_the_cli_lists_the_outputs_of_the_layout():
    from bevelsweep.commands.plot import OUTPUT_FIELDS
    from bevelsweep.io.layout import OUTPUT_FIELDS as LAYOUT

    assert OUTPUT_FIELDS == LAYOUT


@pytest.fixture(scope="module")
def rpm(tmp_path_factory):
    """A speed sweep in rpm of the torsional model (physical inputs)."""
    from bevelsweep.sweeps.run import run_sweep

    cfg = load_config(None, [*SHORT, "physical.backlash_um=50", "physical.torque_Nm=10",
                             "sweep.parameter=physical.speed_rpm", "sweep.start=40000", "sweep.stop=200000"])
    path = tmp_path_factory.mktemp("rpm") / "rpm.h5"
    run_sweep(cfg, path=path, jobs=1, progress=False)
    return read_sweep(path)


def test_physical_axis_with_the_dimensionless_one_below(rpm):
    from bevelsweep.plotting.outputs import view

    v = view(rpm)
    assert v.physical and rpm.dimensionless_parameter == "omega"
    fwd, inv, label = v.secondary
    np.testing.assert_allclose(fwd(rpm.value), rpm.dimensionless_value, rtol=1e-12)  # rpm -> omega, linear
    np.testing.assert_allclose(inv(fwd(np.array([35000.0, 210000.0]))), [35000.0, 210000.0], rtol=1e-12)
    fig = sp.sweep_figure(rpm)
    bif = fig.axes[1]
    assert fig.axes[4].get_xlabel() == "pinion speed $n_p$ [rpm]" and "[µm]" in bif.get_ylabel()
    x, y = bif.lines[0].get_xdata(), bif.lines[0].get_ydata()
    np.testing.assert_array_equal(x, rpm.value[rpm.sections["time"].point])
    np.testing.assert_allclose(y, rpm.sections["time"].state[:, X_N] * 25.0, rtol=1e-15)  # b = 25 um
    assert any(getattr(a, "get_xlabel", lambda: "")() == r"mesh frequency $\omega$" for a in fig.axes[4].child_axes)
    dim = view(rpm, "dimensionless")
    np.testing.assert_array_equal(dim.file.value, rpm.dimensionless_value) and dim.secondary is None


def test_outputs_in_physical_units_and_one_output_on_its_own(rpm, tmp_path):
    from bevelsweep.plotting.outputs import output_values

    dte, unit = output_values(rpm, "dte_rms", True)
    assert unit == "µm" and np.allclose(dte, rpm.dte_rms * 25.0)
    force, unit = output_values(rpm, "force_rms", True)
    assert unit == "N" and np.allclose(force, rpm.force_rms * rpm.scale_force_N)
    rate, unit = output_values(rpm, "impacts_per_period", True)
    # impacts per second = impacts per mesh period x the mesh frequency z_p n_p / 60
    assert unit == "per second" and np.allclose(rate, rpm.impacts_per_period * 10 * rpm.value / 60, rtol=1e-12)
    paths = plot_file(rpm.path, tmp_path, var="load_factor", warn=pytest.fail)
    assert [p.name for p in paths][-2:] == ["outputs.png", "load_factor.png"]


def test_physical_units_need_physical_inputs(up, tmp_path):
    with pytest.raises(BevelsweepError, match="--units physical needs physical inputs"):
        plot_file(up.path, tmp_path, units="physical", warn=pytest.fail)
    runner = CliRunner()
    assert runner.invoke(main, ["plot", str(up.path), "--units", "physical"]).exit_code == 2


def test_plot_waterfall_of_a_sweep_and_its_refusals(files, tmp_path):
    """``plot SWEEP --waterfall [--var dte|F_m]`` writes waterfall_<var>.<fmt> and nothing else; the signal names
    belong to the waterfall, and a file that is not a sweep refuses it, each in one line with exit status 2."""
    from bevelsweep.sweeps.run import run_sweep

    from helpers import cli, tiny

    path = tmp_path / "linear.h5"
    run_sweep(tiny("sweep.points=3", "sweep.chunks=1", "parameters.F=1.0", "parameters.epsilon=0.05",
                   "lyapunov.enabled=false"), path=path, jobs=1, progress=False)
    done = cli("plot", path, "--waterfall", "-o", tmp_path / "w")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["wrote", str(tmp_path / "w" / "waterfall_dte.png")]
    done = cli("plot", path, "--waterfall", "--var", "F_m", "--format", "svg", "-o", tmp_path / "w")
    assert done.returncode == 0 and done.stdout.split() == ["wrote", str(tmp_path / "w" / "waterfall_F_m.svg")]
    assert sorted(p.name for p in (tmp_path / "w").iterdir()) == ["waterfall_F_m.svg", "waterfall_dte.png"]
    mesh = _mesh_file(tmp_path)
    for args, message in (((path, "--waterfall", "--var", "x_n"), "--var 'x_n': the waterfall draws one of dte, F_m"),
                          ((path, "--var", "F_m"), "--var F_m: a signal of the waterfall (--waterfall)"),
                          ((files["up"].with_name("none.h5"), "--waterfall"), "none.h5"),
                          ((mesh, "--waterfall"), "--waterfall applies to sweep files only, not to a mesh file")):
        bad = cli("plot", *args, "-o", tmp_path / "bad")
        assert bad.returncode == 2 and message in bad.stderr, bad.stderr
        assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_transition_values_are_written_to_the_grid_s_resolution():
    """A value is written with the fewest decimals that keep the grid values apart: whole rpm on a 73-rpm grid
    (it printed 15245.61), three decimals on the 0.0025-step ω grid of Fig. 13."""
    import numpy as np

    from bevelsweep.plotting import sweep as sp

    assert sp._decimals(np.linspace(5000.0, 20000.0, 206)) == 0
    assert sp._decimals(np.linspace(0.5, 3.0, 1000)) == 3
    assert sp._decimals(np.linspace(0.0, 0.5, 101)) == 3
    assert sp._decimals([0.5, 0.564, 0.628]) == 2


# --- one colour per label, the same in every figure ------------------------------------------------------------------

def _plane_of(label, motion, tle=None):
    """The fields of a one-direction PlaneFile that the map functions read, on a small grid."""
    shape = (1, *label.shape)
    grids = {"label": label.reshape(shape), "motion": motion.reshape(shape), "done": np.ones(shape, bool),
             "tle": (tle if tle is not None else np.zeros(label.shape)).reshape(shape)}
    g = SimpleNamespace(inner=np.arange(label.shape[1], dtype=float), outer=np.arange(label.shape[0], dtype=float),
                        inner_parameter="omega", outer_parameter="F", directions=np.array([1]))
    return SimpleNamespace(grid=g, on_grid=lambda name: grids[name])


def _attractors(labels, motions):
    k = len(labels)
    return SimpleNamespace(label=np.array(labels, dtype=object), motion=np.array(motions), size=k,
                           fraction=np.full(k, 1.0 / k), points=[np.full((1, 14), 0.1 * i) for i in range(k)])


def test_a_label_has_one_colour_in_the_strip_the_plane_the_basins_and_the_branches(up):
    from matplotlib.colors import rgb_to_hsv

    from bevelsweep.plotting import colours
    from bevelsweep.plotting.basins import attractor_colours
    from bevelsweep.plotting.plane import categories

    strip = sp.plot_strip(up, ax=_ax())
    band = {b.label: to_rgba(r.get_facecolor()) for r, b in zip(strip.bands, strip.band_data) if b.done}
    labels = np.array([["1-0-0", "1-1-0", "2-1-0"], ["chaotic", "quasi-periodic", "1-1-0"]], dtype=object)
    motion = np.array([[0, 0, 0], [2, 1, 0]])
    cats = categories(_plane_of(labels, motion))
    plane = dict(zip(cats.names, map(to_rgba, cats.colours)))
    basins = dict(zip(["2-1-0", "1-1-0", "chaotic", "unbounded"],
                      map(to_rgba, attractor_colours(_attractors(["2-1-0", "1-1-0", "chaotic", "unbounded"],
                                                                 [0, 0, 2, 3])))))
    shared = set(band) & set(plane) & set(basins)
    assert shared >= {"1-1-0"}  # the short sweep has 1-1-0; more labels are compared where they exist
    for lab in set(band) | set(plane) | set(basins):
        seen = {d[lab] for d in (band, plane, basins) if lab in d}
        assert seen == {to_rgba(colours.label_colour(lab))}, lab
        hue = rgb_to_hsv(to_rgba(colours.line_colour(lab))[:3])[0]  # a branch's line: the band's hue, darker
        assert hue == pytest.approx(rgb_to_hsv(seen.pop()[:3])[0], abs=0.02)
    # by label, not by order: the first label of a file does not take the first colour
    assert sp.band_colours(list(reversed(strip.band_data))) == sp.band_colours(strip.band_data)
    assert colours.label_colour("7-5-2") == colours.label_colour("7-5-2") != colours.label_colour("undecided")


def test_the_colours_keep_the_classes_apart():
    from matplotlib.colors import rgb_to_hsv

    from bevelsweep.plotting import colours

    periodic = list(colours.PERIODIC_COLOURS.values()) + list(colours.SPARE_COLOURS)
    assert len(set(colours.PERIODIC_COLOURS.values())) == len(colours.PERIODIC_COLOURS)
    assert not set(periodic) & set(colours.CLASS_COLOURS.values())
    r, g, b, _ = to_rgba(colours.label_colour("undecided"))
    assert r == g == b  # the neutral grey of the undecided class
    for c in periodic:  # no periodic label is grey, red or orange (those are the classes' colours)
        h, s, v = rgb_to_hsv(to_rgba(c)[:3])
        assert s > 0.15 and not (h < 0.11 or h > 0.97), c
    rgb = np.array([to_rgba(c)[:3] for c in periodic])
    apart = np.sqrt(((rgb[:, None] - rgb[None]) ** 2).sum(-1)) + 9 * np.eye(len(periodic))
    assert apart.min() > 0.075  # two labels of one map never look alike
    for c in periodic + [colours.CLASS_COLOURS[k] for k in ("quasi-periodic", "chaotic", "undecided")]:
        r, g, b, _ = to_rgba(c)
        assert 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.35, c  # black band text reads on it


def test_two_attractors_of_one_label_share_its_colour_and_differ_by_hatch_and_marker():
    from bevelsweep.plotting import colours
    from bevelsweep.plotting.basins import plot_basins

    att = _attractors(["1-1-0", "1-1-0", "quasi-periodic"], [0, 0, 1])
    att.points[2] = np.full((5, 14), 0.3)
    g = SimpleNamespace(axes=[np.linspace(-1, 1, 4), np.linspace(-1, 1, 3)], variables=("x_n", "dx_n"))
    ids = np.array([[0, 1, 2], [0, 0, 1], [1, 1, 2], [0, 2, 2]])
    art = plot_basins(SimpleNamespace(attractors=att, grid=g, ids=ids), ax=_ax())
    assert art.colours[0] == art.colours[1] == colours.label_colour("1-1-0")
    assert len(art.hatches) == 1 and art.points[0].get_marker() != art.points[1].get_marker()
    assert [t.get_text() for t in art.legend.get_texts()] == ["0: 1-1-0 (33.3 %)", "1: 1-1-0 (33.3 %)",
                                                               "2: quasi-periodic (33.3 %)"]
    stars, dots = art.markers.legend_handles
    assert stars.get_marker() == "*" and dots.get_marker() == "o"
    assert [t.get_text() for t in art.markers.get_texts()] == ["a periodic attractor: one period",
                                                               "a non-periodic attractor: its points"]
    handles = art.legend.legend_handles
    assert handles[1].get_hatch() and not handles[0].get_hatch()


# --- the strip: values, abbreviations, up over down ------------------------------------------------------------------

def test_the_strip_explains_its_abbreviations_and_names_the_values_without_room():
    value = np.linspace(0.0, 1.0, 401)
    label = np.array(["1-0-0"] * 100 + ["quasi-periodic"] * 20 + ["1-1-0", "2-1-0"] * 40 + ["1-1-0"] * 201,
                     dtype=object)
    motion = np.where(label == "quasi-periodic", 1, 0)
    f = SimpleNamespace(value=value, label=label, motion=motion, done=np.ones(401, bool), direction=None, points=401)
    fig = Figure(figsize=(8, 2), layout="constrained")
    strip = sp.plot_strip(f, ax=fig.subplots())
    assert "QP" in {t.get_text() for t in strip.texts}
    assert "QP: quasi-periodic" in [name for name, _ in strip.key]
    # the values written are VALUE_ROOM font sizes apart at least; the others are named in the key
    fig.draw_without_rendering()
    xs = sorted(t.get_window_extent().x0 for t in strip.values)
    assert np.min(np.diff(xs)) >= sp.VALUE_FONTSIZE * fig.dpi / 72.0 * 1.2
    assert len(strip.values) + len(strip.unwritten) == len(strip.band_data) - 1 and strip.unwritten
    legend = sp.strip_key(fig, strip)
    assert strip.unwritten[0] in legend.get_title().get_text()


def test_the_down_sweep_is_drawn_beneath_the_up_sweep(files):
    f = read_sweep(files["both"])
    up_line, down_line = sp.plot_bifurcation(f, ax=_ax())
    assert down_line.get_zorder() < up_line.get_zorder() and down_line.get_markerfacecolor() == "none"
    impacts = sp.plot_impacts(f, ax=_ax())
    assert max(line.get_zorder() for line in impacts[len(impacts) // 2:]) < min(
        line.get_zorder() for line in impacts[:len(impacts) // 2])
    tle = sp.plot_tle(f, ax=_ax())
    assert tle.lines[1].get_zorder() < tle.lines[0].get_zorder() and tle.lines[1].get_linestyle() == "--"
    floquet = sp.plot_floquet(f, ax=_ax())
    downs = [p for p in floquet.points if "(down)" in p.get_label()]
    assert downs and all(p.get_zorder() < sp.UP_ZORDER for p in downs)


# --- axes and bars -------------------------------------------------------------------------------------------------

def test_the_tle_bar_states_its_two_scales():
    from bevelsweep.plotting.plane import plot_tle_map

    tle = np.array([[-0.025, -0.01, 0.0], [0.02, 0.15, -0.005]])
    fig = Figure()
    mesh, bar = plot_tle_map(_plane_of(np.full((2, 3), "1-0-0", dtype=object), np.zeros((2, 3), int), tle),
                             ax=fig.subplots())
    norm = mesh.norm
    assert (norm.vmin, norm.vcenter, norm.vmax) == (-0.025, 0.0, 0.15)
    assert norm(-0.025) == 0.0 and norm(0.0) == 0.5 and norm(0.15) == 1.0  # each side linear to its own end
    ticks = bar.get_ticks()
    assert min(ticks) < 0 < max(ticks) and 0.0 in ticks
    assert "two linear scales" in bar.ax.get_ylabel() and "-0.025" in bar.ax.get_ylabel()


def test_the_log_axis_of_the_mesh_components_labels_every_curve():
    from bevelsweep.plotting.mesh import log_ticks

    fig = Figure()
    ax = fig.subplots()
    ax.semilogy([0, 1], [1.4, 2.6])  # a total stiffness between two labelled decades of the old axis
    log_ticks(ax)
    fig.draw_without_rendering()
    lo, hi = ax.get_ylim()
    shown = [t for t in ax.yaxis.get_majorticklocs() if lo <= t <= hi]
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert len(shown) >= 2 and {"1.5", "2"} <= set(labels)


def test_the_branch_legend_says_dashed_is_unstable_and_sits_beside_the_axes():
    from bevelsweep.plotting import colours
    from bevelsweep.plotting.branch import branch_legend, plot_branches

    n = 6
    data = {"omega": np.linspace(1.0, 1.5, n), "sections": np.zeros((n, 1, 14)),
            "stable": np.array([1, 1, 1, 0, 0, 0]), "label": np.array(["1-1-0"] * 3 + ["1-0-0"] * 3),
            "modulus": np.linspace(0.5, 1.5, n)}
    data["sections"][:, 0, 12] = np.linspace(0.2, 0.8, n)
    special = {"kind": np.array([], dtype=object)}
    bf = SimpleNamespace(parameter="omega", branches=[SimpleNamespace(name="0", period=1, data=data, special=special)])
    ax = _ax()
    out = plot_branches(bf, ax=ax)
    lines = out["branches"][0]
    assert [line.get_linestyle() for line in lines] == ["-", "--"]
    assert [line.get_color() for line in lines] == [colours.line_colour("1-1-0"), colours.line_colour("1-0-0")]
    legend = branch_legend(ax, out)
    texts = [t.get_text() for t in legend.get_texts()]
    assert "unstable orbit (dashed)" in texts and "stable orbit (solid)" in texts and "1-1-0" in texts
    ax.figure.draw_without_rendering()
    assert legend.get_window_extent().x0 >= ax.get_window_extent().x1  # beside the data, not over it


# --- titles ----------------------------------------------------------------------------------------------------------

def test_a_cjk_file_name_in_a_title_draws_without_glyph_warnings(up, tmp_path):
    import warnings

    from bevelsweep.plotting.common import display_name

    assert display_name("/x/齿轮 sweep.h5") == "?? sweep.h5" and display_name("omega.h5") == "omega.h5"
    f = SimpleNamespace(**{**vars(up), "path": tmp_path / "齿轮.h5"})
    fig = Figure()
    fig.suptitle(sp.title(f))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig.savefig(tmp_path / "t.png")
    assert sp.title(f).startswith("??.h5: ")


def test_a_speed_is_titled_with_its_unit_and_mesh_frequency():
    from bevelsweep.plotting.common import value_text

    assert value_text("physical.speed_rpm", 12000.0) == "pinion speed $n_p$ = 12\u2009000 rpm"
    assert value_text("physical.speed_rpm", 12000.0, also=("omega", 0.92381)) == \
        "pinion speed $n_p$ = 12\u2009000 rpm ($\\omega$ = 0.9238)"
    assert value_text("omega", 1.8) == "mesh frequency $\\omega$ = 1.8"


def test_a_physical_orbit_has_its_force_in_newtons_and_its_speed_in_rpm(tmp_path):
    from bevelsweep.commands.orbit import orbit
    from bevelsweep.plotting.orbit import orbit_figure
    from bevelsweep.plotting.outputs import scaled_orbit

    cfg = load_config(CONFIGS / "physical.toml", ["model.dofs=torsional", "integration.transient_mode=fixed",
                                                   "integration.transient_periods=20", "integration.record_periods=4"])
    orbit(cfg, output=tmp_path / "rpm.h5", echo=_quiet)
    f = read_sweep(tmp_path / "rpm.h5")
    g, b = scaled_orbit(f)
    fig = orbit_figure(g, length_um=b)
    force = fig.axes[4]
    n = force.lines[0].get_ydata().size
    np.testing.assert_allclose(force.lines[0].get_ydata(), f.trajectory["F_m"][-n:] * f.scale_force_N[0], rtol=1e-12)
    assert force.get_ylabel().endswith("[N]") and f.scale_force_N[0] > 10  # newtons, not units of m_e b omega_n^2
    head = fig.get_suptitle()
    assert "12\u2009000 rpm (" in head and "[rpm] =" not in head


def test_two_labels_of_one_colour_on_a_plane_differ_by_hatch():
    from bevelsweep.plotting import colours
    from bevelsweep.plotting.plane import plot_label_map

    a, b = "8-6-0", "2-4-0"  # two rare labels the checksum gives one spare colour
    assert colours.label_colour(a) == colours.label_colour(b)
    labels = np.array([[a, a, b], [b, "1-1-0", "1-1-0"]], dtype=object)
    art = plot_label_map(_plane_of(labels, np.zeros((2, 3), int)), ax=_ax())
    handles = {t.get_text().split(" (")[0]: h for t, h in zip(art.legend.get_texts(), art.legend.legend_handles)}
    assert to_rgba(handles[a].get_facecolor()) == to_rgba(handles[b].get_facecolor())
    assert bool(handles[a].get_hatch()) != bool(handles[b].get_hatch())

"""Spectra of sweep points and the waterfall figure.

Oracles: the amplitude of a sinusoid on a bin; the forced response of the linear torsional oscillator
(constant stiffness, permanent contact: F > A at every ω here), A = εω²/|1 − ω² + 2iζω| at the mesh frequency, from the exact
steady state; the mesh-order lines at m × z_p n_p / 60 Hz of a speed sweep; a row without a start state named.
"""

import dataclasses
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from bevelsweep.analysis.spectrum import amplitude_spectrum, file_spectra, sweep_spectra  # noqa: E402
from bevelsweep.config import load_config  # noqa: E402
from bevelsweep.io.read import read_sweep  # noqa: E402
from bevelsweep.plotting.waterfall import ORDERS, waterfall, waterfall_figure  # noqa: E402

from helpers import cfg_of  # noqa: E402

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
LINEAR = ["model.dofs=torsional", "model.stiffness=constant", "parameters.F=1.0", "parameters.epsilon=0.05",
          "parameters.zeta=0.05", "lyapunov.enabled=false"]


def test_a_sinusoid_on_a_bin_shows_its_amplitude():
    periods, spp = 16, 32
    t = np.arange(1, periods * spp + 1) / spp  # in mesh periods, as the dense samples are
    x = 3.0 + 0.7 * np.cos(2 * np.pi * t + 0.3) + 0.2 * np.sin(2 * np.pi * 0.5 * t)
    orders, amp = amplitude_spectrum(x, periods)
    assert amp[np.argmin(abs(orders - 1.0))] == pytest.approx(0.7, rel=1e-12)
    assert amp[np.argmin(abs(orders - 0.5))] == pytest.approx(0.2, rel=1e-12)
    assert amp[0] == pytest.approx(0.0, abs=1e-12)  # the mean is removed


@pytest.mark.parametrize("omega", [0.6, 1.0, 1.7])
def test_linear_forced_response_at_the_mesh_frequency(omega):
    cfg = cfg_of(LINEAR, f"parameters.omega={omega}")
    par = cfg.parameters
    h = 1.0 - omega ** 2 + 2j * par.zeta * omega
    A, phi = par.epsilon * omega ** 2 / abs(h), np.angle(h)
    state = np.zeros(14)
    state[12] = par.D + par.F + A * math.cos(-phi)   # x_n(0) of D + F + A cos(ωt − φ)
    state[13] = -A * omega * math.sin(-phi)
    s = sweep_spectra(cfg, "omega", [omega], [state], periods=32, samples_per_period=32)
    k1 = np.argmin(abs(s.orders - 1.0))
    assert s.amplitude[0, k1] == pytest.approx(A, rel=1e-6)
    others = np.delete(s.amplitude[0], [k1 - 1, k1, k1 + 1])  # the Hann window spreads a bin into its neighbours
    assert others.max() < 1e-6 * A
    assert s.omega[0] == omega and not s.notes


def test_too_short_a_record_is_refused():
    with pytest.raises(ValueError, match="too short"):
        sweep_spectra(cfg_of(LINEAR), "omega", [1.0], [np.zeros(14)], periods=4)


@pytest.fixture(scope="module")
def rpm(tmp_path_factory):
    from bevelsweep.commands.run import run

    path = tmp_path_factory.mktemp("wf") / "rpm.h5"
    cfg = load_config(CONFIGS / "physical.toml", [
        "sweep.points=5", "sweep.start=6000", "sweep.stop=24000", "model.dofs=torsional", "lyapunov.enabled=false",
        "integration.transient_mode=fixed", "integration.transient_periods=40", "integration.record_periods=20",
        "sweep.chunk_transient_periods=40", "sweep.chunks=1"])
    run(cfg, output=path, jobs=1, progress=False, echo=lambda *_: None)
    return read_sweep(path)


def test_waterfall_of_a_speed_sweep_in_hz_and_rpm(rpm):
    s = file_spectra(rpm, periods=16, samples_per_period=16)
    assert s.amplitude.shape == (5, 16 * 16 // 2 + 1) and np.all(np.isfinite(s.amplitude))
    fig = Figure()
    ax = fig.subplots()
    art = waterfall(rpm, "dte", ax, spectra=s)
    for m, line in zip(ORDERS, art.order_lines):
        # m × the mesh frequency z_p n_p / 60 in Hz over the speed in rpm
        np.testing.assert_allclose(line.get_ydata(), m * 10 * np.asarray(line.get_xdata()) / 60.0, rtol=1e-9)
    assert ax.get_ylabel() == "response frequency [Hz]" and "rpm" in ax.get_xlabel()
    # the colours are the spectra, in µm (b = 40 µm)
    shown = np.asarray(art.mesh.get_array()).reshape(-1, 5)
    keep = s.orders * np.nanmin(s.omega) * np.nanmin(rpm.scale_frequency_Hz) <= ax.get_ylim()[1] * 1.0001
    top = np.nanmax(s.amplitude) * 40.0
    np.testing.assert_allclose(np.nanmax(shown), top, rtol=1e-12)
    assert shown.shape[0] == int(keep.sum())
    mesh_mode = [t for t in ax.texts if t.get_text().startswith("mesh mode")]
    assert mesh_mode and art.caption is None


def test_a_point_without_a_start_state_is_named(rpm):
    sec = rpm.sections["time"]
    keep = sec.point != 2
    gone = dataclasses.replace(rpm, sections={**rpm.sections, "time": dataclasses.replace(
        sec, state=sec.state[keep], point=sec.point[keep], t=sec.t[keep])})
    fig, art = waterfall_figure(gone, "F_m", periods=8, samples_per_period=8)
    assert art.caption is not None and "no spectrum at" in art.caption.get_text()
    assert f"{rpm.value[2]:.6g}" in art.caption.get_text()
    assert "no stroboscopic state" in art.caption.get_text()


def test_write_waterfall_names_its_file_and_takes_the_limits(rpm, tmp_path):
    from bevelsweep.plotting.common import Style
    from bevelsweep.plotting.waterfall import write_waterfall

    path = write_waterfall(rpm, tmp_path, var="F_m", style=Style(xlim=(8000.0, 20000.0), ylim=(0.0, 5000.0)),
                           periods=8, samples_per_period=8, warn=pytest.fail)
    assert path == tmp_path / "waterfall_F_m.png" and path.stat().st_size > 0

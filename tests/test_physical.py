"""Physical inputs (paper §3.1, Eqs. 22, 37; docs/model.md §13): the mapping by hand, its round trip, the config
rules, the units command, and a sweep over the pinion speed that is the dimensionless sweep bit for bit."""

import dataclasses
import json
import math
import re

import h5py
import numpy as np
import pytest

from bevelsweep.config import load_config, loads_config
from bevelsweep.errors import ConfigError
from bevelsweep.gear.physical import dimensionless_values, given_inputs, physical_values, resolve, scales

from helpers import cli, cfg_of, h5_content, _equal

# a gearbox on the Table 1 pair, every dynamics input physical: given inertias and masses (shafts and hubs), a
# constant mesh stiffness of 2e8 N/m, so that every number below follows by hand
HAND = [
    "model.stiffness=constant", "gear.inertia_kg_m2=[2e-4, 8e-4]", "physical.mass_kg=[1.5, 2.5]",
    "physical.mesh_stiffness_N_per_m=2e8", "physical.speed_rpm=12000", "physical.torque_Nm=20",
    "physical.backlash_um=60", "physical.te_amplitude_um=4", "physical.bearing_clearance_um=30",
    "physical.mesh_damping_N_s_per_m=600", "physical.pinion_bearing_stiffness_N_per_m=[1e8, 2e8, 3e8]",
    "physical.gear_bearing_stiffness_N_per_m=[4e8, 5e8, 6e8]",
    "physical.pinion_bearing_damping_N_s_per_m=[100, 200, 300]",
    "physical.gear_bearing_damping_N_s_per_m=[400, 500, 600]",
]


def test_the_mapping_by_hand():
    cfg = cfg_of(HAND)
    # Table 1: tan d_p = 10/16 at a 90 deg shaft angle; R_e = m z_p / (2 sin d_p); mean cone distance R_e - b/2.
    # Real base radius at the mean point: R_bj = (m (R_e - b/2)/R_e) z_j cos(alpha_n) / 2 (the virtual base radius of
    # the mean slice, m_m z_j / (2 cos d_j) cos alpha_n, times cos d_j)
    d_p = math.atan(10 / 16)
    R_e = 4.0 * 10 / (2 * math.sin(d_p))  # 37.736 mm
    m_mean = 4.0 * (R_e - 5.0) / R_e
    alpha = math.radians(25.0)
    R_bp = m_mean * 10 * math.cos(alpha) / 2 * 1e-3  # 0.015724 m
    R_bg = m_mean * 16 * math.cos(alpha) / 2 * 1e-3  # 0.025159 m
    I_p, I_g, m_p, m_g, k_av = 2e-4, 8e-4, 1.5, 2.5, 2e8
    m_e = I_p * I_g / (R_bp**2 * I_g + R_bg**2 * I_p)
    w_n = math.sqrt(k_av / m_e)
    b = 30e-6  # half the backlash
    omega = 2 * math.pi * 10 * 12000 / 60 / w_n  # mesh frequency 2000 Hz over omega_n
    F = (20 / R_bp) / (m_e * b * w_n**2)  # T_p / R_bp over k_av b
    sc = scales(cfg)
    assert sc.base_radius_m == pytest.approx((R_bp, R_bg), rel=1e-14)
    assert sc.equivalent_mass_kg == pytest.approx(m_e, rel=1e-14)
    assert sc.omega_n == pytest.approx(w_n, rel=1e-14)
    assert (sc.mass_kg, sc.inertia_kg_m2) == ((1.5, 2.5), (2e-4, 8e-4)) and sc.length_m == pytest.approx(b, rel=1e-15)
    p = resolve(cfg).parameters
    expected = {
        "omega": omega, "F": F, "D": 1.0, "epsilon": 4e-6 / b, "d": 15e-6 / b, "zeta": 600 / (2 * m_e * w_n),
        "k_p": tuple(k / (m_p * w_n**2) for k in (1e8, 2e8, 3e8)),
        "k_g": tuple(k / (m_g * w_n**2) for k in (4e8, 5e8, 6e8)),
        "zeta_p": tuple(c / (2 * m_p * w_n) for c in (100, 200, 300)),
        "zeta_g": tuple(c / (2 * m_g * w_n) for c in (400, 500, 600)),
        "rho_p": m_e / m_p, "rho_g": m_e / m_g,
    }
    for name, value in expected.items():
        assert getattr(p, name) == pytest.approx(value, rel=1e-13), name
    # and the numbers, to the digits a reader can check: R_bp = 15.724 mm, R_bg = 25.159 mm,
    # m_e = 1 / (R_bp^2/I_p + R_bg^2/I_g) = 1 / (1.2362 + 0.7913) = 0.49321 kg, omega_n = sqrt(2e8 / 0.49321) = 20137 rad/s,
    # omega = 2 pi 2000 Hz / 20137 = 0.62404, F = (20 / 0.015724) N / (2e8 N/m x 30 um) = 1271.9 / 6000 = 0.21198
    assert (R_bp, R_bg) == pytest.approx((0.015724, 0.025159), rel=5e-5)
    assert (m_e, w_n, omega, F) == pytest.approx((0.49321, 20137.1, 0.62404, 0.21198), rel=5e-5)


def test_round_trip_physical_dimensionless_physical():
    cfg = cfg_of(HAND)
    sc = scales(cfg)
    back = physical_values(dataclasses.asdict(resolve(cfg).parameters), sc)
    for key in cfg.physical.given():
        if key in ("length_scale_um", "mesh_stiffness_N_per_m"):
            continue
        np.testing.assert_allclose(back[key], getattr(cfg.physical, key), rtol=1e-12, atol=0, err_msg=key)
    # and the other way: every dimensionless input of the paper's set, to physical units and back
    paper = cfg_of("model.stiffness=constant", "gear.inertia_kg_m2=[2e-4, 8e-4]", "parameters.rho_p=0.3",
                   "parameters.rho_g=0.2")
    phys = physical_values(dataclasses.asdict(paper.parameters), sc)
    again = cfg_of("model.stiffness=constant", "gear.inertia_kg_m2=[2e-4, 8e-4]", "physical.length_scale_um=30",
                   "physical.mesh_stiffness_N_per_m=2e8",
                   *(f"physical.{k}={list(v) if isinstance(v, tuple) else v!r}" for k, v in phys.items()))
    values = dimensionless_values(given_inputs(again.physical), scales(again))
    for name, value in values.items():
        np.testing.assert_allclose(value, getattr(paper.parameters, name), rtol=1e-12, atol=0, err_msg=name)


def test_the_default_pair_with_blank_masses():
    # solid blanks of steel: m = pi rho cos(d) sin(d)^2 (R_e^3 - R_i^3) / 3, I as in docs/model.md §1
    cfg = cfg_of("physical.speed_rpm=30000", "physical.pinion_bearing_stiffness_N_per_m=[5e7, 5e7, 5e7]")
    sc = scales(cfg)
    d = math.atan(10 / 16), math.atan(16 / 10)
    R_e, R_i = 0.037736, 0.027736
    mass = [math.pi * 7850 * math.cos(x) * math.sin(x) ** 2 * (R_e**3 - R_i**3) / 3 for x in d]
    assert sc.mass_kg == pytest.approx(mass, rel=2e-5)  # R_e to 5 digits
    assert sc.k_av_N_per_m == pytest.approx(1.825e8, rel=1e-3)  # the micro-element mean of Table 1
    p = resolve(cfg).parameters
    assert (p.rho_p, p.rho_g) == pytest.approx((sc.equivalent_mass_kg / mass[0], sc.equivalent_mass_kg / mass[1]),
                                               rel=2e-5)
    assert p.k_g == (0.2,) * 3  # not given physically: the dimensionless value stands


def test_nothing_physical_leaves_the_config_alone():
    cfg = load_config(None)
    assert resolve(cfg) is cfg
    only_scale = cfg_of("physical.length_scale_um=20")
    assert resolve(only_scale) is only_scale  # a length unit alone sets no parameter


def test_resolve_is_idempotent_and_the_toml_reads_back():
    cfg = cfg_of(HAND)
    r = resolve(cfg)
    assert resolve(r) == r and r != cfg
    again = loads_config(r.to_toml())
    assert again == cfg and resolve(again) == r
    assert "# omega is set by [physical] speed_rpm" in r.to_toml()
    swept = cfg_of("sweep.parameter=physical.speed_rpm", "sweep.start=1000", "sweep.stop=2000")
    assert loads_config(swept.to_toml()) == swept  # the swept key's parameter is not written either


@pytest.mark.parametrize("sets, message", [
    (["physical.speed_rpm=3000", "parameters.omega=1.2"],
     "--set: [parameters] omega = 1.2: given together with [physical] speed_rpm, which sets it; give one of them"),
    (["physical.pinion_bearing_stiffness_N_per_m=[1e8, 1e8, 1e8]", "parameters.rho_p=0.5"],
     '--set: [parameters] rho_p = 0.5: given together with [physical] mass_kg (its default "blank", used since a '
     "bearing row is given physically), which sets it; give one of them"),
    (["sweep.parameter=physical.speed_rpm", "sweep.start=1000", "sweep.stop=2000", "parameters.omega=1.2"],
     "--set: [parameters] omega = 1.2: given together with the swept [physical] speed_rpm, which sets it; give one "
     "of them"),
    (["physical.torque_Nm=5"],
     "--set: [physical] torque_Nm = 5.0: needs the length unit b: give backlash_um > 0 (b = half the backlash) or "
     "length_scale_um"),
    (["physical.mesh_stiffness_N_per_m=2e8"],
     '--set: [physical] mesh_stiffness_N_per_m = 200000000.0: is given by the micro-element mesh model (its mean '
     'k_av); give it only with [model] stiffness = "constant" or "harmonic"'),
    (["physical.speed_rpm=-5"], "--set: [physical] speed_rpm = -5: must be a number > 0"),
    (["physical.backlash_um=0"], "--set: [physical] backlash_um = 0.0: needs the length unit b: give backlash_um > 0 "
                                 "(b = half the backlash) or length_scale_um"),
    (["physical.te_amplitude_um=3", "physical.length_scale_um=20", "model.transmission_error=table",
      "model.table_file=t.csv"],
     '--set: [physical] te_amplitude_um = 3.0: is replaced by the table of [model] transmission_error = "table"; give '
     "one of them"),
    (["physical.mass_kg=[1, 0]"], "--set: [physical] mass_kg[1] = 0: must be a number > 0"),
    (["sweep.parameter=physical.speed_rpm", "sweep.start=-10"],
     "--set: [sweep] start = -10.0: must be a number > 0 (the range of [physical] speed_rpm)"),
])
def test_config_messages(sets, message):
    with pytest.raises(ConfigError, match="^" + re.escape(message) + "$"):
        cfg_of(sets)


def test_a_sweep_whose_values_do_not_map_stops_before_it_runs(tmp_path):
    from bevelsweep.sweeps.run import run_sweep

    cfg = cfg_of("physical.torque_Nm=5", "physical.backlash_um=50", "sweep.parameter=physical.backlash_um",
                 "sweep.values=[60, 0, 40]")
    with pytest.raises(ConfigError, match=re.escape("[physical] backlash_um = 0.0: needs the length unit b")):
        run_sweep(cfg, path=tmp_path / "s.h5", jobs=1, progress=False)
    assert not (tmp_path / "s.h5").exists()


def test_a_mapped_parameter_cannot_be_swept():
    cfg = cfg_of("physical.speed_rpm=3000")
    with pytest.raises(ConfigError, match=re.escape("[parameters] omega: is set by [physical] speed_rpm; sweep or "
                                                    "set that instead")):
        cfg.replace_parameter("omega", 1.0)
    assert resolve(cfg.replace_parameter("physical.speed_rpm", 6000.0)).parameters.omega == pytest.approx(
        2 * resolve(cfg).parameters.omega, rel=1e-15)


def test_units_command_text_and_json(tmp_path):
    path = tmp_path / "gearbox.toml"
    path.write_text("[physical]\nspeed_rpm = 30000.0\ntorque_Nm = 10.0\nbacklash_um = 50.0\n")
    done = cli("units", path, "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    s = report["scales"]
    assert s["length_scale_um"] == 25.0 and s["length_scale_source"] == "half the backlash"
    assert s["mesh_frequency_Hz"] == pytest.approx(5000.0, rel=1e-12)  # 10 teeth x 30000 rpm / 60
    rows = {q["key"]: q for q in report["quantities"]}
    assert rows["speed_rpm"]["source"] == "physical" and rows["mesh_damping_N_s_per_m"]["source"] == "parameters"
    assert rows["backlash_um"]["dimensionless"] == 1.0
    text = cli("units", path)
    assert text.returncode == 0 and "pinion speed" in text.stdout and "omega = 0.36534" in text.stdout
    assert "13686 Hz" in text.stdout  # omega_n / 2 pi of the Table 1 pair on solid blanks
    bad = cli("units", path, "--set", "parameters.omega=2")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "given together with" in bad.stderr


SHORT = ["integration.transient_periods=30", "integration.record_periods=20", "sweep.chunk_transient_periods=40",
         "sweep.chunks=2"]
PHYSICAL_SWEEP = SHORT + [
    "physical.torque_Nm=12", "physical.backlash_um=50", "physical.te_amplitude_um=4",
    "physical.pinion_bearing_stiffness_N_per_m=[6e6, 6e6, 6e6]", "physical.gear_bearing_stiffness_N_per_m=[1e7, 1e7, 1e7]",
    "sweep.parameter=physical.speed_rpm", "sweep.start=40000", "sweep.stop=160000", "sweep.points=6",
]


def test_a_speed_sweep_is_the_dimensionless_sweep_bit_for_bit(tmp_path):
    from bevelsweep.sweeps.plan import swept_omegas
    from bevelsweep.sweeps.run import run_sweep

    phys = cfg_of(PHYSICAL_SWEEP)
    omegas = swept_omegas(phys, phys.sweep.grid())
    par = resolve(phys).parameters
    keep = ("F", "D", "epsilon", "k_p", "k_g", "rho_p", "rho_g")
    assert par.rho_p < 1.0 and par.rho_g < 1.0
    given = [f"parameters.{k}={list(v) if isinstance(v, tuple) else repr(v)}" for k in keep for v in [getattr(par, k)]]
    dimless = cfg_of(SHORT, given, f"sweep.values={[float(w) for w in omegas]!r}")
    a, b = tmp_path / "rpm.h5", tmp_path / "omega.h5"
    run_sweep(phys, path=a, jobs=1, progress=False)
    run_sweep(dimless, path=b, jobs=1, progress=False)
    ca, cb = h5_content(a), h5_content(b)
    physical_only = {"sweep/speed_rpm", "sweep/omega", "grid/speed_rpm", "grid/omega", "sweep/scale_length_um",
                     "sweep/scale_force_N", "sweep/scale_frequency_Hz",
                     "sweep/dimensionless_value", "/", "sweep", "grid"}
    from bevelsweep.io.layout import PHYSICAL_FIELDS, SECTIONS  # in physical units, or the swept value by name

    physical_only |= {f"{g}/{name}" for g in ("sweep", "grid") for name in PHYSICAL_FIELDS}
    physical_only |= {f"sections/{s}/{name}" for s in SECTIONS for name in ("speed_rpm", "omega")}
    compared = [k for k in ca if k not in physical_only]
    assert "sections/time/state" in compared and "sweep/load_factor" in compared
    assert ca.keys() - physical_only == cb.keys() - physical_only
    different = [k for k in compared if not _equal(ca[k][1] if isinstance(ca[k], tuple) else ca[k],
                                                   cb[k][1] if isinstance(cb[k], tuple) else cb[k])]
    assert not different
    with h5py.File(a) as fa, h5py.File(b) as fb:
        assert np.array_equal(fa["sweep/dimensionless_value"][()], fb["sweep/omega"][()])
        assert fa["sweep/speed_rpm"].attrs["units"] == "min-1"
        assert fa["sweep/dimensionless_value"].attrs["parameter"] == "omega"
        assert np.array_equal(fa["sweep/speed_rpm"][()], phys.sweep.grid())
        assert np.all(fa["sweep/scale_length_um"][()] == 25.0) and np.all(np.isnan(fb["sweep/scale_length_um"][()]))
        labels = set(fa["sweep/label"].asstr()[()])
    assert len(labels) > 1  # the sweep crosses transitions, so agreement is not trivial

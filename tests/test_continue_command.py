"""``bevelsweep continue``: the command, its file (netCDF-style, readable by xarray), ``info`` and ``plot``, errors.

The backlash oscillator (torsional, constant stiffness) keeps every run short.
"""

import h5py
import numpy as np
import pytest

from bevelsweep.io.branch import read_branch

from helpers import cli

CONFIG = """
[model]
dofs = "torsional"
stiffness = "constant"
friction = false
[parameters]
omega = 0.7
F = 0.1
epsilon = 0.06
zeta = 0.05
D = 1.0
[initial]
x_n = 0.62
dx_n = 0.095
[integration]
record_periods = 20
[lyapunov]
enabled = false
[continuation]
min = 0.5
max = 1.0
"""


@pytest.fixture(scope="module")
def branch_file(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cont")
    cfg = tmp / "osc.toml"
    cfg.write_text(CONFIG)
    done = cli("continue", cfg, "-o", tmp / "branch.h5")
    assert done.returncode == 0, done.stderr
    return tmp, cfg, done


def test_continue_writes_the_branch_and_prints_its_special_points(branch_file):
    tmp, _, done = branch_file
    lines = done.stdout.splitlines()
    assert lines[0].startswith("branch 0: period 1") and lines[-1] == f"  wrote {tmp / 'branch.h5'}"
    assert sum(line.lstrip().startswith("fold") for line in lines) == 2
    assert "grazing" in done.stdout and "fold at omega = 0.53714575" in done.stderr
    f = read_branch(tmp / "branch.h5")
    (br,) = f.branches
    kinds = list(br.special["kind"])
    assert kinds.count("fold") == 2 and kinds[0] == "end" and kinds[-1] == "end"
    assert br.data["sections"].shape == (br.data["omega"].size, 1, 14)
    assert set(br.data["label"]) == {"1-1-0"} and br.stops.keys() == {"down", "up"}


def test_the_file_is_netcdf_style(branch_file):
    tmp, _, _ = branch_file
    with h5py.File(tmp / "branch.h5", "r") as f:
        assert f.attrs["kind"] == "branch" and f.attrs["parameter"] == "omega"

        def check(name, obj):
            if isinstance(obj, h5py.Dataset):
                assert obj.attrs.get("description"), name
                if obj.dtype.kind in "fiub" and "flag_values" not in obj.attrs:  # numbers have units; text has none
                    assert "units" in obj.attrs, name
                assert obj.is_scale or all(len(obj.dims[i]) == 1 for i in range(obj.ndim)), f"{name}: an axis " \
                    "without a scale"

        f.visititems(check)
        g = f["branches/0"]
        assert [d[0].name.rsplit("/", 1)[1] for d in g["sections"].dims] == ["point", "section", "variable"]
        assert [d[0].name.rsplit("/", 1)[1] for d in g["multiplier_real"].dims] == ["point", "multiplier"]
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    ds = xr.open_dataset(tmp / "branch.h5", group="branches/0", engine="h5netcdf")
    assert ds["sections"].dims == ("point", "section", "variable") and "omega" in ds.coords
    assert list(ds["variable"].values[-2:]) == ["x_n", "dx_n"] and ds["omega"].attrs["units"].startswith("1")
    sp = xr.open_dataset(tmp / "branch.h5", group="branches/0/special", engine="h5netcdf")
    assert list(sp["kind"].values).count("fold") == 2


def test_info_lists_the_special_points(branch_file):
    tmp, _, _ = branch_file
    done = cli("info", tmp / "branch.h5")
    assert done.returncode == 0, done.stderr
    assert "bevelsweep branch file" in done.stdout and done.stdout.count("fold ") == 2
    assert "ends (down): grazing" in done.stdout


def test_plot_draws_the_branch_over_a_sweep(branch_file):
    tmp, cfg, _ = branch_file
    done = cli("run", cfg, "-o", tmp / "sweep.h5", "--no-progress", "-j", "1", "--set", "sweep.start=0.5",
                      "--set", "sweep.stop=1.0", "--set", "sweep.points=26", "--set", "sweep.direction=both",
                      "--set", "sweep.chunks=1")
    assert done.returncode == 0, done.stderr
    done = cli("plot", tmp / "branch.h5", "--sweep", tmp / "sweep.h5", "-o", tmp / "plots")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"wrote {tmp / 'plots' / 'branch.png'}"
    assert (tmp / "plots" / "branch.png").stat().st_size > 10_000


def test_continue_from_a_sweep_row(branch_file):
    tmp, cfg, _ = branch_file
    if not (tmp / "sweep.h5").exists():
        pytest.skip("needs the sweep of test_plot_draws_the_branch_over_a_sweep")
    done = cli("continue", cfg, "--from", tmp / "sweep.h5", "--at", 0.9, "-o", tmp / "from_row.h5",
                      "--set", "continuation.direction=up")
    assert done.returncode == 0, done.stderr
    f = read_branch(tmp / "from_row.h5")
    assert f.start.startswith("row ") and "omega = 0.9" in f.start and f.sweep_file == str(tmp / "sweep.h5")
    assert f.branches[0].data["omega"][0] == pytest.approx(0.9)
    for at in ("nan", "inf", "-inf", "99"):  # these picked a row without a word: the nearest, or an arbitrary one
        off = cli("continue", cfg, "--from", tmp / "sweep.h5", f"--at={at}", "-o", tmp / "off.h5")
        assert off.returncode == 2 and off.stderr.count("\n") == 1, off.stderr
        assert f"--at {at}: must be a value of omega inside the sweep of" in off.stderr
        assert not (tmp / "off.h5").exists()


@pytest.mark.parametrize("args, message", [
    (["--set", "continuation.min=0.8"], "[parameters] omega = 0.7: the start of the continuation must lie in"),
    (["--set", "continuation.max=0.4"], "[continuation] max = 0.4: must be > min = 0.5"),
    (["--set", "continuation.grazing=go"], "[continuation] grazing = 'go': must be one of \"stop\", \"continue\""),
    (["--at", "0.9"], "--at and --row need --from SWEEP"),
])
def test_bad_input_is_one_clean_line(branch_file, args, message):
    tmp, cfg, _ = branch_file
    done = cli("continue", cfg, "-o", tmp / "bad.h5", *args)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and message in done.stderr, done.stderr


def test_an_existing_file_needs_overwrite(branch_file):
    tmp, cfg, _ = branch_file
    done = cli("continue", cfg, "-o", tmp / "branch.h5")
    assert done.returncode == 2 and "exists (a bevelsweep branch file): use --overwrite to replace it" in done.stderr
    assert np.isfinite(read_branch(tmp / "branch.h5").branches[0].data["omega"]).all()


def test_the_special_points_are_listed_in_parameter_order_and_as_json(branch_file):
    """The text lists each branch's special points by increasing parameter (the branch order runs down, then up,
    and back again round a fold); --json gives every one of them, with whether it is located."""
    import json

    tmp, cfg, done = branch_file
    values = [float(line.split(" = ")[1].split()[0]) for line in done.stdout.splitlines()[1:-1]]
    assert len(values) >= 6 and values == sorted(values)
    again = cli("continue", cfg, "-o", tmp / "again.h5", "--json")
    assert again.returncode == 0, again.stderr
    data = json.loads(again.stdout)
    (br,) = data["branches"]
    kinds = [sp["kind"] for sp in br["special"]]
    assert kinds.count("fold") == 2 and "grazing" in kinds and data["file"] == str(tmp / "again.h5")
    assert [sp["omega"] for sp in br["special"]] == pytest.approx(sorted(values), abs=1e-9)
    assert all(sp["located"] and sp["bracket"] is None or sp["bracket"] <= 1e-8 for sp in br["special"])


def test_a_point_not_located_is_never_shown_as_located():
    from bevelsweep.commands.continuation import special_line

    shown = special_line("fold", 1.477363047, "omega", complex(0.999, 0), 2.4e-4,
                         "not located to 1e-08: the correction failed inside the bracket")
    assert "detected within 2.4e-04" in shown and "located to 2.4e-04" not in shown
    assert "(located to 3.0e-09)" in special_line("fold", 1.2, "omega", complex(1, 0), 3e-9, "")

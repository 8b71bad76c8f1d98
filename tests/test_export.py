"""``bevelsweep export``: the per-point and section tables of a file, read back with pandas."""

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from bevelsweep.cli import main
from bevelsweep.config import STATE_NAMES
from bevelsweep.io.read import read_sweep
from bevelsweep.sweeps.run import run_sweep

from helpers import tiny


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    path = tmp_path_factory.mktemp("export") / "both.h5"
    run_sweep(tiny("sweep.direction=both"), path=path, jobs=1, progress=False)
    return path


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_the_tables_hold_every_point_and_section_row(swept, tmp_path, fmt):
    result = CliRunner().invoke(main, ["export", str(swept), "-o", str(tmp_path), "--format", fmt])
    assert result.exit_code == 0, result.output
    read = pd.read_csv if fmt == "csv" else pd.read_parquet
    points, sections = read(tmp_path / f"both_points.{fmt}"), read(tmp_path / f"both_sections.{fmt}")
    f = read_sweep(swept)
    assert list(points["omega"]) == list(f.value)
    assert list(points["direction"]) == ["up" if d > 0 else "down" for d in f.direction]
    assert list(points["label"]) == list(f.label) and list(points["n"]) == list(f.n)
    np.testing.assert_array_equal(points["tle"].to_numpy(), f.tle)
    assert list(points["impacts_drive"]) == list(np.bincount(f.sections["drive"].point, minlength=f.points))
    for name in ("time", "drive", "back"):
        rows = sections[sections["section"] == name]
        np.testing.assert_array_equal(rows[list(STATE_NAMES)].to_numpy(), f.sections[name].state)
        np.testing.assert_array_equal(rows["row"].to_numpy(), f.sections[name].point)
    assert set(sections.columns) >= {"row", "omega", "direction", "section", "t", *STATE_NAMES}


def test_without_sections(swept, tmp_path):
    result = CliRunner().invoke(main, ["export", str(swept), "-o", str(tmp_path), "--no-sections"])
    assert result.exit_code == 0 and result.output.strip() == f"wrote {tmp_path / 'both_points.csv'}"

"""docs/hdf5.md documents every dataset of every file kind: one small file of each kind is written, and each of
its dataset paths must match a path of the tables of that kind's section (``<name>`` stands for one path
component, ``{a,b}`` for either name, and bare names after a path share its group)."""

import itertools
import re
from pathlib import Path

import h5py
import pytest

from bevelsweep.analysis.point import mesh_tables, simulate_point
from bevelsweep.config import load_config
from bevelsweep.io.orbit import write_orbit
from bevelsweep.sweeps.basins import run_basins
from bevelsweep.sweeps.run import run_sweep
from helpers import FAST, OSCILLATOR, branch_file, mesh_file, tiny

DOC = Path(__file__).resolve().parents[1] / "docs" / "hdf5.md"
SECTIONS = {  # file kind: the sections of docs/hdf5.md that describe it
    "mesh": ["Mesh files"],
    "sweep": ["Sweep files"],
    "plane": ["Sweep files", "Plane files"],
    "basins": ["Sweep files", "Basin files"],
    "orbit": ["Sweep files", "Orbit files"],
    "branch": ["Branch files"],
}
BRANCH = "/branches/<b>"  # the branch table's paths are relative to each branch's group


def _expand(token):
    """``a/{b,c}_d`` -> [``a/b_d``, ``a/c_d``]."""
    parts = re.split(r"\{([^}]*)\}", token)
    choices = [p.split(",") if i % 2 else [p] for i, p in enumerate(parts)]
    return ["".join(c) for c in itertools.product(*choices)]


def documented(text, names=None):
    """{section title: [path regex]} of the first column of every table of docs/hdf5.md.

    A placeholder ``<x>`` matches the names ``names[x]`` when given (a file's own parameter, say), else the
    names the row's last column lists in backquotes, else any one path component."""
    names = names or {}
    out, title = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            title = line[3:].split(" (")[0].strip()
            out[title] = []
            continue
        if title is None or not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if cells[0].endswith("attrs"):
            continue  # attributes, not datasets
        listed = [w for token in re.findall(r"`([^`]+)`", cells[-1]) for w in token.split()]
        parent = BRANCH if title == "Branch files" else ""
        for token in re.findall(r"`([^`]+)`", cells[0]):
            if token.startswith("/"):
                path = token
                parent = token.rsplit("/", 1)[0]
            elif title == "Branch files" and "/" in token:
                path = f"{BRANCH}/{token}"
                parent = path.rsplit("/", 1)[0]
            else:
                path = f"{parent}/{token}"
            for p in _expand(path):
                pieces = re.split(r"<([^>]+)>", p)
                regex = ""
                for i, piece in enumerate(pieces):
                    if i % 2 == 0:
                        regex += re.escape(piece)
                    elif piece in names:
                        regex += "(" + "|".join(map(re.escape, names[piece])) + ")"
                    elif listed and piece not in ("b", "s"):
                        regex += "(" + "|".join(map(re.escape, listed)) + ")"
                    else:
                        regex += "[^/]+"
                out[title].append(regex)
    return out


def names_of(path):
    """What the placeholders of docs/hdf5.md stand for in the file ``path``."""
    with h5py.File(path, "r") as f:
        inner = str(f.attrs.get("parameter", "")).rsplit(".", 1)[-1]
        outer = str(f.attrs.get("outer_parameter", "")).rsplit(".", 1)[-1]
        variables = [str(v) for v in f["basins"].attrs["variables"]] if "basins" in f else []
    return {"parameter": [inner], "inner": [inner], "outer": [outer], "var1": variables[:1], "var2": variables[1:],
            "s": ["time", "drive", "back", "orbit"], "b": [str(i) for i in range(10)]}


def datasets(path):
    found = []
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: found.append("/" + name) if isinstance(obj, h5py.Dataset) else None)
    return found


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """One small file of each kind, the sweep with physical inputs (their columns) and both directions."""
    tmp = tmp_path_factory.mktemp("kinds")
    run_sweep(tiny("sweep.direction=both", "sweep.parameter=physical.speed_rpm", "sweep.start=8000",
                   "sweep.stop=16000", "physical.torque_Nm=15", "physical.backlash_um=80"),
              path=tmp / "sweep.h5", jobs=1, progress=False)
    run_sweep(tiny("plane.parameter=F", "plane.values=[0.1, 0.14]", "sweep.points=3", "sweep.chunks=1"),
              path=tmp / "plane.h5", jobs=1, progress=False)
    run_basins(load_config(None, [*OSCILLATOR, *FAST, "basins.points=[3, 2]", "basins.chunks=2"]),
               path=tmp / "basins.h5", jobs=1, progress=False)
    cfg = tiny("parameters.omega=1.3")
    write_orbit(tmp / "orbit.h5", cfg, simulate_point(cfg, trajectory=True), value=1.3, tables=mesh_tables(cfg))
    mesh_file(tmp / "mesh.h5")
    branch_file(tmp / "branch.h5")
    return {kind: tmp / f"{kind}.h5" for kind in SECTIONS}


def test_the_doc_has_a_section_per_kind():
    tables = documented(DOC.read_text(encoding="utf-8"))
    for kind, titles in SECTIONS.items():
        for title in titles:
            assert tables.get(title), f"docs/hdf5.md has no table under '## {title}' (the {kind} kind)"


@pytest.mark.parametrize("kind", list(SECTIONS))
def test_every_dataset_is_documented(files, kind):
    tables = documented(DOC.read_text(encoding="utf-8"), names_of(files[kind]))
    patterns = [re.compile(p + r"\Z") for title in SECTIONS[kind] for p in tables[title]]
    with h5py.File(files[kind], "r") as f:
        assert f.attrs["kind"] == kind
    found = datasets(files[kind])
    assert found, f"{files[kind]} holds no datasets"
    missing = [name for name in found if not any(p.match(name) for p in patterns)]
    assert not missing, f"datasets of a {kind} file not in docs/hdf5.md: {missing}"


def test_the_check_sees_an_undocumented_dataset(files, tmp_path):
    """The matcher is not vacuous: a dataset the doc does not name is reported."""
    tables = documented(DOC.read_text(encoding="utf-8"), names_of(files["sweep"]))
    patterns = [re.compile(p + r"\Z") for p in tables["Sweep files"]]
    assert any(p.match("/sweep/label") for p in patterns)
    assert not any(p.match("/sweep/not_a_documented_field") for p in patterns)
    assert not any(p.match("/sweep_extra/label") for p in patterns)

"""The layers of the package: each imports only those below it, and the edges own their libraries.

The layers, bottom to top (docs: README "The model in brief"):

    config, errors, runtime/signals (and dynamics/status)  →  gear  →  dynamics  →  analysis  →  io  →  sweeps  →  plotting  →  commands, cli

(cli and the console script in __main__ are the top layer; the rest of runtime/, the workers, sits with sweeps.)

A module may import bevelsweep modules of its own layer or below.  numba is for dynamics/ only;
h5py for io/ only; matplotlib for plotting/ only; click for commands/ and cli.py only; joblib and dask
for runtime/pool.py only; tqdm for sweeps/ only.  Imports inside functions count.
"""

import ast
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "bevelsweep"

RANKS = {"config": 0, "errors": 0, "runtime.signals": 0, "dynamics.status": 0, "__init__": 0, "__main__": 8, "runtime": 5,
         "gear": 1, "dynamics": 2,
         "analysis": 3, "io": 4, "sweeps": 5, "plotting": 6, "commands": 7, "cli": 8}
LIBRARIES = {  # third-party module -> the only places that may import it
    "numba": ("dynamics",),
    "h5py": ("io",),
    "matplotlib": ("plotting",),
    "click": ("commands", "cli"),
    "joblib": ("runtime.pool",),
    "dask": ("runtime.pool",),
    "distributed": ("runtime.pool",),
    "tqdm": ("sweeps",),
}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" and len(rel.parts) > 1 else rel.parts
        yield ".".join(parts), path


def _rank(module):
    """The layer of a module name relative to the package (``dynamics.model``), by its longest known prefix."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        key = ".".join(parts[:n])
        if key in RANKS:
            return RANKS[key]
    if not (PACKAGE / parts[0]).exists() and not (PACKAGE / f"{parts[0]}.py").exists():
        return RANKS["__init__"]  # a name of the package itself (from bevelsweep import __version__)
    raise KeyError(module)


def _imports(module, path):
    """(imported module, line) of every import in the file, relative imports resolved, inside functions too."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                name = ".".join(["bevelsweep", *base] + ([node.module] if node.module else []))
                if not node.module:  # from . import x: each x is a module
                    for alias in node.names:
                        yield f"{name}.{alias.name}", node.lineno
                    continue
            else:
                name = node.module
            yield name, node.lineno


def _violations():
    found = []
    for module, path in _modules():
        mine = _rank(module)
        for name, line in _imports(module, path):
            where = f"bevelsweep/{path.relative_to(PACKAGE)}:{line} imports {name}"
            top = name.split(".")[0]
            if top == "bevelsweep":
                inner = name[len("bevelsweep."):] if name != "bevelsweep" else "__init__"
                if _rank(inner) > mine:
                    found.append(f"{where}, a layer above")
            elif top in LIBRARIES and not any(module == p or module.startswith(p + ".") for p in LIBRARIES[top]):
                found.append(f"{where}, which belongs to {', '.join(LIBRARIES[top])} only")
    return found


def test_every_module_has_a_layer():
    for module, _ in _modules():
        _rank(module)


def test_layers_import_only_downwards_and_the_edges_own_their_libraries():
    assert _violations() == []


def test_the_check_sees_a_violation(tmp_path, monkeypatch):
    """The check itself: an h5py import in the dynamics layer and an upward import are both reported."""
    fake = tmp_path / "bevelsweep"
    (fake / "dynamics").mkdir(parents=True)
    (fake / "dynamics" / "bad.py").write_text("import h5py\nfrom ..sweeps import run\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", fake)
    found = _violations()
    assert len(found) == 2 and "belongs to io only" in found[0] and "a layer above" in found[1]


@pytest.mark.parametrize("modules", [
    "bevelsweep.gear, bevelsweep.dynamics.integrator, bevelsweep.dynamics.kernel_tables",
    "bevelsweep.analysis.point, bevelsweep.analysis.lyapunov, bevelsweep.analysis.classify",
])
def test_importing_the_numerical_layers_loads_no_io_ui_or_parallelism(modules):
    code = (f"import sys, {modules}\n"
            "print(','.join(m for m in ('h5py', 'matplotlib', 'click', 'tqdm', 'joblib', 'dask') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def _imported(stderr):
    """The modules a ``-X importtime`` run imported, from its stderr."""
    return {line.rsplit("|", 1)[1].strip() for line in stderr.splitlines() if line.startswith("import time:")}


@pytest.mark.skipif(importlib.util.find_spec("scipy") is None, reason="numba probes for a BLAS only with scipy installed")
def test_the_console_script_and_the_workers_skip_numbas_blas_probe(tmp_path):
    """numba's first kernel load imports scipy.linalg to probe for a BLAS (0.3 s of CPU) where scipy is
    installed; the processes that run only bevelsweep skip it, a library caller's process keeps it."""
    from helpers import _script, modules_after_warm_up

    from bevelsweep.runtime.pool import workers

    orbit = ["orbit", "--set", "integration.transient_periods=1", "--set", "integration.record_periods=1",
             "-o", str(tmp_path / "o.h5"), "--overwrite"]
    env = {**os.environ, "PYTHONPROFILEIMPORTTIME": "1"}
    called = subprocess.run([sys.executable, "-c", "import sys; from bevelsweep.cli import main; main(sys.argv[1:])",
                             *orbit], capture_output=True, text=True, env=env, timeout=120)
    script = subprocess.run([_script(), *orbit], capture_output=True, text=True, env=env, timeout=120)
    assert called.returncode == script.returncode == 0, called.stderr[-2000:] + script.stderr[-2000:]
    assert {"numba.np.arraymath", "scipy.linalg"} <= _imported(called.stderr)  # the probe, where another program calls
    assert "numba.np.arraymath" in _imported(script.stderr) and "scipy.linalg" not in _imported(script.stderr)
    with workers("loky", 2, tasks=2) as pool:
        found = [pool.result(f) for f in [pool.submit(modules_after_warm_up, ["numba.np.arraymath", "scipy.linalg"])
                                          for _ in range(pool.slots)]]
    assert found == [["numba.np.arraymath"]] * 2


WARMED = """
import sys
from numba.core.registry import CPUDispatcher
from bevelsweep.runtime.worker import warm_up

def overloads():
    return {f"{m.__name__}.{k}": len(v.overloads) for m in list(sys.modules.values())
            if getattr(m, "__name__", "").startswith("bevelsweep") for k, v in vars(m).items()
            if isinstance(v, CPUDispatcher)}

warm = warm_up()
before = overloads()
from bevelsweep.config import load_config
from bevelsweep.gear.physical import resolve
from bevelsweep.sweeps.chains import run_points
from bevelsweep.sweeps.plan import plan_of
from bevelsweep.sweeps.run import _tables
for mode, omega in (("converged", 1.8), ("converged", 1.0), ("fixed", 1.8)):  # settles; chaotic; the fixed mode
    cfg = resolve(load_config("configs/omega.toml", [f"integration.transient_mode={mode}", "integration.rtol=1e-8",
                                                      "integration.transient_periods=60",
                                                      "integration.record_periods=40"]))
    run_points(cfg, [omega], None, 0, tables=_tables(cfg, plan_of(cfg)))
after = overloads()
print(warm.transient, warm.final_period, sum(before.values()), {k: (before.get(k, 0), n) for k, n in after.items()
                                                                 if before.get(k, 0) != n})
"""


def test_the_warm_up_loads_every_kernel_of_a_sweeps_points_in_one_period():
    """The warm-up (a worker's initializer, before its first task) loads every
    kernel that a sweep's points run, converged or fixed, settled or chaotic, and integrates one period for it: in
    the converged mode its point would not settle, and ran 1100 periods (50 ms) before the first task."""
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", WARMED], capture_output=True, text=True, timeout=300, cwd=root)
    assert out.returncode == 0, out.stderr[-3000:]
    transient, periods, loaded, new = out.stdout.split(maxsplit=3)
    assert (int(transient), int(periods)) == (0, 1)
    assert int(loaded) > 0 and new.strip() == "{}", f"kernels loaded after the warm-up: {new}"


def test_a_workers_garbage_collector_leaves_the_loaded_kernels_alone():
    """numba's registries and the kernels (some 100 000 objects) are frozen once loaded: loky runs a full collection
    after a worker's first task, and one every second without psutil (31 ms each, unfrozen)."""
    from helpers import frozen_after_warm_up

    from bevelsweep.runtime.pool import workers

    with workers("loky", 2, tasks=2) as pool:
        frozen = [pool.result(f) for f in [pool.submit(frozen_after_warm_up) for _ in range(pool.slots)]]
    assert min(frozen) > 50_000, frozen


@pytest.mark.parametrize("kind", ["sweep", "basins"])
def test_the_main_process_of_a_pooled_run_never_loads_numba(tmp_path, kind):
    """With workers, the main process only schedules and writes: it never runs a kernel, so it does not
    import numba (0.3 s of start-up that would delay the workers' first tasks)."""
    runner = ("from bevelsweep.sweeps.run import run_sweep as runner" if kind == "sweep" else
              "from bevelsweep.sweeps.basins import run_basins as runner")
    sets = (["sweep.points=6", "sweep.chunks=2"] if kind == "sweep" else
            ["basins.points=[3, 2]", "basins.chunks=2"])
    code = (f"import sys\n{runner}\nfrom bevelsweep.config import load_config\n"
            f"cfg = load_config(None, {sets!r} + ['integration.transient_periods=2', 'integration.record_periods=2'])\n"
            f"runner(cfg, path={str(tmp_path / 'x.h5')!r}, jobs=2, progress=False)\n"
            "print(','.join(m for m in ('numba', 'llvmlite') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip() == ""

"""The layers of the package: each imports only those below it, no module imports itself through others, and
the edges own their libraries.

The layers, bottom to top (docs: README "The model in brief"):

    status, errors, runtime.signals, version  →  gear  →  config  →  dynamics  →  analysis  →  io  →  sweeps, runtime
    →  plotting  →  commands  →  cli

(cli, the console script in __main__ and the package's own ``__init__``, whose ``bevelsweep.read`` opens any file,
are the top layer; the rest of runtime/, the pool and the workers, sits with sweeps.)  The gear layer takes plain
numbers and duck-typed sections, so the configuration sits above it and its checks call the gear's geometry.

A module may import bevelsweep modules of its own layer or below, and the modules' imports form no cycle.  numba
is for dynamics/ only; h5py for io/ only; matplotlib for plotting/ only; click for commands/ and cli.py only;
joblib and dask for runtime/pool.py only; tqdm for sweeps/ only.  Imports inside functions count.
"""

import ast
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "bevelsweep"

RANKS = {"status": 0, "errors": 0, "runtime.signals": 0, "version": 0, "gear": 1, "config": 2, "dynamics": 3,
         "analysis": 4, "io": 5, "sweeps": 6, "runtime": 6, "plotting": 7, "commands": 8,
         "cli": 9, "__main__": 9, "__init__": 9}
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
    """(imported module, line) of every import in the file, relative imports resolved, inside functions too.

    ``from package import name`` yields ``package.name`` when that is a module of the package, else ``package``.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = [] if module == "__init__" else module.split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                name = ".".join(["bevelsweep", *base] + ([node.module] if node.module else []))
            else:
                name = node.module
            submodules = [f"{name}.{alias.name}" for alias in node.names if _is_module(f"{name}.{alias.name}")]
            yield from ((sub, node.lineno) for sub in submodules)
            if len(submodules) < len(node.names):
                yield name, node.lineno


def _is_module(name):
    """Whether ``name`` (``bevelsweep.gear.tables``) is a module or package of the checked package."""
    parts = name.split(".")
    if parts[0] != "bevelsweep" or len(parts) < 2:
        return False
    where = PACKAGE.joinpath(*parts[1:])
    return where.with_suffix(".py").is_file() or (where / "__init__.py").is_file()


def _inner(name):
    """The module name relative to the package (``gear.tables``; ``__init__`` for the package itself)."""
    return name[len("bevelsweep."):] if name != "bevelsweep" else "__init__"


def _violations():
    found = []
    for module, path in _modules():
        mine = _rank(module)
        for name, line in _imports(module, path):
            where = f"bevelsweep/{path.relative_to(PACKAGE)}:{line} imports {name}"
            top = name.split(".")[0]
            if top == "bevelsweep":
                if _rank(_inner(name)) > mine:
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


def _graph():
    """{module: {imported module of the package: first line}}, every module of the package a key."""
    known = {module for module, _ in _modules()}
    graph = {}
    for module, path in _modules():
        edges = graph.setdefault(module, {})
        for name, line in _imports(module, path):
            if name.split(".")[0] == "bevelsweep":
                target = _inner(name)
                while target not in known and "." in target:  # a name defined in a module: its module
                    target = target.rpartition(".")[0]
                if target in known and target != module:
                    edges.setdefault(target, line)
    return graph


def _cycles():
    """One cycle per strongly connected group of modules (Tarjan), each as ``a:line → b:line → a``."""
    graph, index, low, stack, on_stack, groups = _graph(), {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.add(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(group)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_shown_cycle(graph, group) for group in groups]


def _shown_cycle(graph, group):
    """A shortest path from the group's first module back to itself, inside the group, with the import lines."""
    start = min(group)
    paths, queue = {start: [start]}, [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(graph[v]):
            if w == start:
                hops = paths[v] + [start]
                return " → ".join(f"{a} (line {graph[a][b]})" for a, b in zip(hops, hops[1:])) + f" → {start}"
            if w in group and w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    raise AssertionError(f"no cycle through {start}")  # a strongly connected group always has one


def test_no_import_cycles():
    cycles = _cycles()
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_the_check_sees_a_cycle_through_an_import_inside_a_function(tmp_path, monkeypatch):
    fake = tmp_path / "bevelsweep"
    (fake / "gear").mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "gear" / "__init__.py").write_text("")
    (fake / "gear" / "a.py").write_text("from .b import f\n")
    (fake / "gear" / "b.py").write_text("def f():\n    from . import a\n")
    (fake / "gear" / "c.py").write_text("from bevelsweep.gear import a\n")  # imports the cycle, is not in it
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", fake)
    assert _cycles() == ["gear.a (line 1) → gear.b (line 2) → gear.a"]


def test_the_layers_are_in_the_documented_order():
    """The ranks give the order of the module docstring: each layer named there is one step above the last."""
    order = __doc__.split("bottom to top")[1].split("(cli,")[0]
    layers = [[name.strip() for name in step.split(",")] for step in order.split("):", 1)[1].split("→")]
    assert [sorted({RANKS[name] for name in layer}) for layer in layers] == [[n] for n in range(len(layers))]
    assert {name for layer in layers for name in layer} | {"__main__", "__init__"} == set(RANKS)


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

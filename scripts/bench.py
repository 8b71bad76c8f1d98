"""Benchmark: the paper's Fig. 13 sweep in both transient modes, a scipy baseline, scaling and start-up, in one run.

Prints one line per figure and a final summary line

    bench: converged_sweep_s=… sweep_s=… label_agreement=… per_point_ms=… speedup_vs_scipy=…
           parallel_efficiency=… parallel_efficiency_fixed=… parallel_ceiling=… cold_start_s=… warm_start_s=…
           cold_start_pool_s=… peak_rss_mb=… plane_s=… basins_s=… attractors_s=…

It asserts nothing about time: the figures are ratios and rates measured in the same run, to be
read, not gated on.  (a) is the Fig. 13 sweep in the default, converged transient mode and in the
fixed one (500 + 300 periods); (e) the label agreement of the converged sweep with a 2000 + 600-period
reference; ``parallel_efficiency`` is that of the converged sweep of (a) (``--jobs 1`` against
``--jobs N``, run alternately, the faster of two runs each), ``parallel_efficiency_fixed`` that of the fixed one,
measured alike (a single pair of runs minutes apart measured the machine's drift as much as the program); (c)
prints it also for a short sweep (256 points), where the fixed costs of a run weigh more, and
``parallel_ceiling``, what two processes of the kernel give on this machine against one (the higher of a
measurement before and one after the efficiencies): no program's efficiency exceeds it.  On a
machine shared with other work every wall time varies by 10 % or more from run to run.  ``--quick``
runs a smaller version in a few minutes.  (f) runs the 100 x 100 (ω, F) plane of
configs/plane_omega_F.toml (full model) and (g) a 100 x 100 basin map of the §4.3 case
(configs/basins_backside.toml), each once, with where their time goes; ``--quick`` runs them on
10 x 10 and 20 x 20 grids.  (h) runs 100 values x 400 starts of configs/attractors_paper.toml (attractors along ω,
full model; ``--quick``: 10 x 40, the full size extrapolated); ``--attractors [VxS]`` runs (h) alone.

    python scripts/bench.py            # (a)-(h) at full size
    python scripts/bench.py --quick
    python scripts/bench.py --attractors 20x80   # (h) alone, a fraction of it

``--curve`` runs only (i), a fold curve of the Fig. 13 model followed in F across the (ω, F) plane (200 points
and more), and prints ``bench: curve_s=… curve_points=…``.

``--against CHECKOUT`` compares this checkout with another one side by side instead: the converged sweep of (a),
the plane of (f) and the basin map of (g), each run by this checkout's console script and by the other's
(``CHECKOUT/.venv/bin/bevelsweep``, or ``CHECKOUT/.venv/bin/python -m bevelsweep``) alternately, ``--repeats``
times each, the faster run of each kept; it prints the wall times and their ratio (this / other).

    python scripts/bench.py --against /path/to/other/checkout [--only sweep,plane,basins] [--repeats 2]
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the plain-numpy reference model lives with the tests

from bevelsweep.config import load_config  # noqa: E402
from bevelsweep.io.read import read_sweep  # noqa: E402
from bevelsweep.analysis.point import mesh_tables, model_tables, simulate_point  # noqa: E402


def sweep_sets(points, transient, record, mode="fixed"):
    sets = ["--set", f"sweep.points={points}", "--set", f"integration.transient_periods={transient}",
            "--set", f"integration.record_periods={record}", "--set", "integration.rtol=1e-8",
            "--set", f"integration.transient_mode={mode}"]
    return sets


def run_cli(args, env=None):
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bevelsweep", *args], check=True, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def sweep_command(out, jobs, points, transient, record, mode="fixed"):
    """``bevelsweep run`` of the Fig. 13 config into ``out`` at the given size."""
    return ["run", str(ROOT / "configs/omega.toml"), "-o", str(out), "--jobs", str(jobs), "--no-progress",
            "--overwrite", *sweep_sets(points, transient, record, mode)]


def run_measured(args, cpu=False, exe=None):
    """Wall time of a bevelsweep command and the peak RSS of its process tree (largest process, MB); with ``cpu``
    also the CPU time of the whole tree (user + system, the workers included: they are waited for).  ``exe``: the
    command that runs bevelsweep (default: this interpreter's ``-m bevelsweep``)."""
    code = ("import resource, subprocess, sys, time\n"
            "t0 = time.perf_counter()\n"
            "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)\n"
            "r = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
            "print(time.perf_counter() - t0, r.ru_maxrss / 1024.0, r.ru_utime + r.ru_stime)\n")
    exe = [sys.executable, "-m", "bevelsweep"] if exe is None else exe
    out = subprocess.run([sys.executable, "-c", code, *exe, *args], capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"{' '.join(exe)} {' '.join(args)} failed:\n{out.stderr}")
    wall, rss, seconds = (float(x) for x in out.stdout.split())
    return (wall, rss, seconds) if cpu else (wall, rss)


def part_a(tmp, points, transient, record, jobs, mode, repeats=1):
    """(a) the Fig. 13 sweep in one transient mode: the faster of ``repeats`` runs, its work and its memory."""
    out = tmp / f"omega_{mode}.h5"
    runs = [run_measured(sweep_command(out, jobs, points, transient, record, mode)) for _ in range(repeats)]
    wall, rss_mb = min(r[0] for r in runs), max(r[1] for r in runs)
    sf = read_sweep(out, sections=False)
    periods = float(np.sum(sf.transient)) + points * record if mode == "fixed" else None
    cpu = float(np.nansum(sf.wall_time))
    steps = int(np.sum(sf.steps))
    rhs = int(np.sum(sf.rhs_evaluations))
    best = f" (the faster of {repeats})" if repeats > 1 else ""
    what = f"({transient}+{record}) periods" if mode == "fixed" else "converged transients"
    print(f"(a) Fig. 13 sweep, {mode} mode, {points} points x {what}, TLE on, jobs={jobs}: "
          f"wall {wall:.1f} s{best} (start-up and file included)")
    print(f"(a)   time per point {1e3 * wall / points:.1f} ms wall, {1e3 * cpu / points:.1f} ms in the kernel; "
          f"{1e9 * cpu / rhs:.0f} ns per right-hand side (whole kernel time / evaluations)")
    if periods is not None:
        print(f"(a)   mesh periods per second {periods / wall:.0f} (wall), {periods / cpu:.0f} per core; "
              f"steps per mesh period {steps / periods:.1f}")
    else:
        print(f"(a)   transient periods: median {np.median(sf.transient):.0f}, mean {np.mean(sf.transient):.0f}, "
              f"at the maximum {int(np.sum(sf.transient >= sf.config.integration.max_transient_periods))} points")
    print(f"(a)   peak RSS of the run {rss_mb:.0f} MB (largest process)")
    return wall, 1e3 * wall / points, rss_mb, out


def faster_alternately(measure, kinds, repeats):
    """``measure(kind)`` for each of ``kinds`` in turn, ``repeats`` times over, and the smallest result of each kind, in
    the order of ``kinds``: the machine's speed drifts over minutes, and runs of one kind far apart in time from those
    of another would bias their ratio."""
    runs = {kind: [] for kind in kinds}
    for _ in range(repeats):
        for kind in kinds:
            runs[kind].append(measure(kind))
    return [min(runs[kind]) for kind in kinds]


def sweep_jobs_1(tmp, points, transient, record, jobs, mode, repeats=1):
    """(c) on the sweep of (a) itself: --jobs 1 against --jobs N, the two run alternately ``repeats`` times each
    (the machine's speed drifts over minutes: runs far apart in time would bias the ratio), the faster of each."""
    (wall1, _, cpu1), (wall_jobs, _, cpu_jobs) = faster_alternately(
        lambda n: run_measured(sweep_command(tmp / f"omega{n}_{mode}.h5", n, points, transient, record, mode), cpu=True),
        (1, jobs), repeats)
    eff = wall1 / (jobs * wall_jobs)
    short = "; a short sweep: the start of the workers and the file weigh" if wall_jobs < 10 else ""
    best = f", the faster of {repeats} each, run alternately" if repeats > 1 else ", one after the other"
    print(f"(c) the {mode} sweep of (a) with --jobs 1: {wall1:.1f} s against {wall_jobs:.1f} s with --jobs {jobs}"
          f"{best}: parallel efficiency {100 * eff:.0f} % (start-up and file included{short})")
    print(f"(c)   CPU time of the whole process tree: {cpu1:.1f} s with --jobs 1, {cpu_jobs:.1f} s with --jobs {jobs} "
          f"(the main process writes the file): even with every core "
          f"busy from start to end the efficiency could be at most {100 * cpu1 / cpu_jobs:.0f} %")
    return eff


def machine_ceiling(tmp, quick, repeats=2):
    """(c) what two cores of this machine give for the kernel: a one-process sweep run alone, and two copies of it
    run at once, alternately ``repeats`` times (the faster of each).  On a machine whose two cores share one
    physical core, or its caches and clock, with each other or with other work, the two copies take longer than one
    alone, and no program reaches a parallel efficiency above the ratio."""
    points = 12 if quick else 48

    def measure(copies):
        t0 = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-m", "bevelsweep",
                                   *sweep_command(tmp / f"ceiling{k}.h5", 1, points, 100, 100)],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for k in range(copies)]
        for p in procs:
            if p.wait():
                raise subprocess.CalledProcessError(p.returncode, p.args)
        return time.perf_counter() - t0

    alone, both = faster_alternately(measure, (1, 2), repeats)
    ceiling = alone / both
    print(f"(c) this machine's ceiling: one run of the kernel alone {alone:.2f} s, two at once {both:.2f} s "
          f"(the faster of {repeats} each): two processes reach at most {100 * ceiling:.0f} % of twice one's speed")
    return ceiling


def part_e(tmp, converged, points, jobs):
    """(e) the converged sweep's labels against a 2000 + 600-period fixed-mode reference of the same grid."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from compare_labels import compare

    ref = tmp / "omega_long.h5"
    wall, _ = run_measured(sweep_command(ref, jobs, points, 2000, 600, "fixed")
                           + ["--set", "sweep.chunk_transient_periods=2000"])
    _, _, diffs, (worst, refined, unsettled) = compare(ref, converged)
    agree = 1.0 - len(diffs) / points
    print(f"(e) labels of the converged sweep against a 2000 + 600-period reference ({wall:.0f} s): the same at "
          f"{points - len(diffs)} of {points} points ({100 * agree:.1f} %); periodic orbits of the same label within "
          f"{refined:.1g} when refined by Newton, {worst:.1g} as recorded ({len(unsettled)} beyond 1e-6) (relative)")
    return agree


def peak_rss_small(tmp, jobs):
    """Peak RSS of a 20-point run, to show that memory does not grow with the number of points."""
    return run_measured(sweep_command(tmp / "small.h5", jobs, 20, 100, 60))[1]


REPEATS = 21  # runs of the same point by bevelsweep in (b), whose median is compared


def part_b(omegas, periods):
    """Time per mesh period of the baseline and of bevelsweep over the same periods from the same state."""
    try:
        import scipy  # noqa: F401  (the baseline integrates with scipy.integrate.solve_ivp)
    except ImportError:
        print("(b) skipped: the scipy baseline needs the test extra (pip install '.[test]')")
        return float("nan")
    from reference_model import ReferenceModel

    ratios = []
    for om in omegas:
        cfg = load_config(ROOT / "configs/omega.toml",
                          [f"parameters.omega={om}", "integration.rtol=1e-8", "integration.atol=1e-10",
                           "integration.transient_mode=fixed",
                           "integration.transient_periods=0", f"integration.record_periods={periods}",
                           "lyapunov.enabled=false"])
        tables = model_tables(cfg)
        simulate_point(cfg, tables=tables, record=2)  # compiled / loaded before timing
        runs = []
        for _ in range(REPEATS):  # the same mesh periods as the baseline, from the same state; median
            t0 = time.perf_counter()
            ours = simulate_point(cfg, tables=tables)
            runs.append(time.perf_counter() - t0)
        t_ours = float(np.median(runs))
        ref = ReferenceModel.from_config(cfg, mesh_tables(cfg))
        t0 = time.perf_counter()
        ref.run(cfg.initial.state(cfg.parameters), periods, rtol=1e-8, atol=1e-10,
                max_step_fraction=cfg.integration.max_step,
                method="RK45")
        t_ref = time.perf_counter() - t0
        ratio = t_ref / t_ours
        ratios.append(ratio)
        print(f"(b) omega={om}: scipy RK45 {1e3 * t_ref / periods:.1f} ms/period, "
              f"bevelsweep {1e3 * t_ours / periods:.3f} ms/period, ratio {ratio:.0f}x ({ours.label})")
    speedup = math.exp(np.mean(np.log(ratios)))
    print(f"(b) speed-up over solve_ivp (geometric mean) {speedup:.0f}x")
    return speedup


def line_fit(x, y, unit):
    """``a s + b ms per unit``, and the largest relative deviation of the points from that line."""
    b, a = np.polyfit(x, y, 1)
    off = np.max(np.abs(a + b * x - y) / y)
    return f"a line {a:.2f} s + {1e3 * b:.2f} ms per {unit} fits them within {100 * off:.1f} %"


def part_c(tmp, quick):
    from bevelsweep.sweeps.run import run_sweep

    def sweep_time(points, record, jobs, name):
        cfg = load_config(ROOT / "configs/omega.toml",
                          [f"sweep.points={points}", "integration.transient_periods=100",
                           f"integration.record_periods={record}", "integration.rtol=1e-8",
                           "sweep.chunk_transient_periods=100", "integration.transient_mode=fixed"])
        path = tmp / f"{name}.h5"
        t0 = time.perf_counter()
        run_sweep(cfg, path=path, jobs=jobs, progress=False, overwrite=True)
        wall = time.perf_counter() - t0
        return wall, float(np.nansum(read_sweep(path, sections=False).wall_time))

    n0 = 8 if quick else 32
    sweep_time(4, 20, 1, "warm1")
    sweep_time(4, 20, 2, "warm2")  # start the worker pool before timing (joblib reuses it)
    npts = np.array([n0, 2 * n0, 4 * n0])
    tp = np.array([sweep_time(n, 100, 1, f"pts{n}")[0] for n in npts])
    print(f"(c) wall time vs points ({', '.join(map(str, npts))}; 200 periods each; jobs 1): "
          + ", ".join(f"{w:.2f} s" for w in tp) + "; " + line_fit(npts, tp, "point"))
    rec = np.array([100, 200, 400])
    tr = np.array([sweep_time(n0, r, 1, f"rec{r}")[1] for r in rec])
    print(f"(c) kernel time vs recorded periods ({', '.join(map(str, rec))} after 100 transient; {n0} points): "
          + ", ".join(f"{k:.2f} s" for k in tr) + "; " + line_fit(rec, tr, "period"))
    n_eff = 4 * n0 if quick else 8 * n0
    t1, t2 = faster_alternately(lambda jobs: sweep_time(n_eff, 300, jobs, f"j{jobs}")[0], (1, 2), 2)
    eff = t1 / (2 * t2)
    print(f"(c) {n_eff} points x 400 periods (the faster of 2 each, run alternately): jobs 1 {t1:.2f} s, jobs 2 {t2:.2f} s, "
          f"parallel efficiency {100 * eff:.0f} %")
    return eff


def part_d(tmp):
    one = ["run", str(ROOT / "configs/omega.toml"), "-o", str(tmp / "one.h5"), "--no-progress", "--overwrite",
           "--jobs", "1", "--set", "sweep.points=1", "--set", "integration.transient_periods=10",
           "--set", "integration.record_periods=10"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp / "numba-cache"))
    cold = run_cli(one, env)
    warm = run_cli(one, env)
    version = run_cli(["--version"])
    print(f"(d) one-point run with an empty numba cache {cold:.1f} s (compile time {cold - warm:.1f} s), "
          f"cached {warm:.2f} s; bevelsweep --version {version:.2f} s")
    return cold, warm


def part_d_pool(tmp, jobs):
    """(d) the first ``bevelsweep run`` as a new user starts it: a pool of ``jobs`` workers on an empty numba
    cache (``NUMBA_CACHE_DIR`` a new folder, so that no cache of the checkout or the user is read).  The process
    that starts the pool compiles once, its workers load (bevelsweep/runtime/coldstart.py); returns the wall time."""
    cmd = sweep_command(tmp / "pool.h5", jobs, 2 * jobs, 10, 10)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp / "numba-cache-pool"))
    cold = run_cli(cmd, env)
    warm = run_cli(cmd, env)
    print(f"(d) first run of {2 * jobs} points on {jobs} workers with an empty numba cache {cold:.1f} s, cached "
          f"{warm:.2f} s")
    return cold


def _breakdown(f, wall, jobs):
    """Where the time of a plane or basin run went: per point, by motion class, transient periods, overhead."""
    from collections import Counter

    from bevelsweep.analysis.classify import MOTION_NAMES, Motion

    done = f.done
    cpu = float(np.nansum(f.wall_time[done]))
    by = Counter()
    for m, w in zip(f.motion[done], f.wall_time[done]):
        by[MOTION_NAMES[Motion(int(m))]] += w
    classes = ", ".join(f"{name} {100 * w / cpu:.0f} %" for name, w in by.most_common())
    settled = f.transient[done][f.motion[done] == Motion.PERIODIC]
    return (f"{1e3 * cpu / max(done.sum(), 1):.1f} ms of kernel per point; kernel time by class: {classes}; "
            f"median transient of the periodic points {np.median(settled) if settled.size else 0:.0f} periods; "
            f"outside the points (start-up, files, idle workers) {100 * max(0.0, 1 - cpu / (jobs * wall)):.0f} %")


def part_f(tmp, quick, jobs):
    """(f) the (ω, F) plane of configs/plane_omega_F.toml with the full model."""
    from bevelsweep.io.read import read_sweep as read

    size = ["--set", "sweep.points=10", "--set", "plane.points=10"] if quick else []
    out = tmp / "plane.h5"
    wall, rss = run_measured(["run", str(ROOT / "configs/plane_omega_F.toml"), "-o", str(out), "--jobs", str(jobs),
                              "--no-progress", "--overwrite", *size])
    f = read(out, sections=False, what="plane")
    print(f"(f) plane {'10 x 10' if quick else '100 x 100'} (omega, F), full model, converged transients, "
          f"jobs={jobs}: wall {wall:.1f} s, peak RSS {rss:.0f} MB; {_breakdown(f, wall, jobs)}")
    return wall


def part_g(tmp, quick, jobs):
    """(g) a basin map of the §4.3 case (configs/basins_backside.toml) on a 100 x 100 grid."""
    from bevelsweep.io.read import read_sweep as read

    n = 20 if quick else 100
    out = tmp / "basins.h5"
    wall, rss = run_measured(["basins", str(ROOT / "configs/basins_backside.toml"), "-o", str(out), "--jobs",
                              str(jobs), "--no-progress", "--overwrite", "--set", f"basins.points=[{n}, {n}]"])
    f = read(out, sections=False, what="basins")
    print(f"(g) basin map {n} x {n} of the 4.3 case, full model, converged transients, jobs={jobs}: wall {wall:.1f} s, "
          f"peak RSS {rss:.0f} MB; {_breakdown(f, wall, jobs)}")
    return wall


def part_i(tmp):
    """(i) a fold curve of 200 points and more across the Fig. 13 (ω, F) plane: the branch of
    configs/continue_omega.toml (F = 0.14, not timed), then `bevelsweep curve` from its fold at ω ≈ 1.24 in F
    over [0, 0.5] (timed: one process, the curve's steps are sequential)."""
    import json

    branch = tmp / "branch.h5"
    cont = ["continue", str(ROOT / "configs/continue_omega.toml"), "--set", "continuation.grazing=continue",
            "-o", str(branch), "--overwrite"]
    subprocess.run([sys.executable, "-m", "bevelsweep", *cont], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    out = tmp / "fold_F.h5"
    args = ["curve", str(ROOT / "configs/continue_omega.toml"), "--from", str(branch), "--kind", "fold", "--near",
            "1.24", "--set", "curve.parameter=F", "--set", "curve.min=0", "--set", "curve.max=0.5", "--set",
            "curve.step=0.01", "--set", "curve.max_step=0.02", "--set", "curve.max_points=300", "-o", str(out),
            "--overwrite"]
    wall, rss, cpu = run_measured(args, cpu=True)
    info = json.loads(subprocess.run([sys.executable, "-m", "bevelsweep", "info", str(out), "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    (c,) = info["curves"]
    points = c["points"]
    ends = "; ".join(f"{d}: {e['code']}" for d, e in c["ends"].items())
    print(f"(i) fold curve of the Fig. 13 model in (omega, F): {points} points, omega "
          f"{c['range']['omega'][0]:.3f} .. {c['range']['omega'][1]:.3f}, F {c['range']['F'][0]:.3f} .. "
          f"{c['range']['F'][1]:.3f} ({ends}): wall {wall:.1f} s, CPU {cpu:.1f} s, {1000 * wall / points:.0f} ms a "
          f"point, peak RSS {rss:.0f} MB")
    return wall, points


ATTRACTORS_SIZE = (100, 400)  # (h): parameter values x starts of configs/attractors_paper.toml
ATTRACTORS_BUDGET_S = 600.0   # (h): the limit for the full size on 2 cores


def part_h(tmp, jobs, values=None, starts=None):
    """(h) attractors along ω for the paper's model (configs/attractors_paper.toml): 100 values x 400 starts, or a
    fraction of it (``values`` x ``starts`` over the same range) with the full size extrapolated from the CPU time
    of the whole process tree (the kernel time per start and the fixed costs do not depend on the size)."""
    from bevelsweep.io.along import read_along

    values, starts = values or ATTRACTORS_SIZE[0], starts or ATTRACTORS_SIZE[1]
    out = tmp / "attractors.h5"
    wall, rss, cpu = run_measured(["attractors", str(ROOT / "configs/attractors_paper.toml"), "-o", str(out),
                                   "--jobs", str(jobs), "--no-progress", "--overwrite",
                                   "--set", f"attractors.points={values}", "--set", f"attractors.starts={starts}"],
                                  cpu=True)
    af = read_along(out)
    scale = ATTRACTORS_SIZE[0] * ATTRACTORS_SIZE[1] / (values * starts)
    seeds = int((af.found["round"] > 0).sum())
    line = (f"(h) attractors along omega, {values} values x {starts} starts, full model, jobs={jobs}: wall {wall:.1f} s, "
            f"CPU {cpu:.1f} s ({1e3 * cpu / (values * starts):.1f} ms per start), peak RSS {rss:.0f} MB, "
            f"{af.seed_rounds} seed rounds, {seeds} attractors found by seeds, {af.identities['identity'].size} "
            "identities")
    full = wall if scale == 1 else cpu * scale / jobs  # the full size's wall time, measured or extrapolated
    if scale != 1:
        line += (f"; the full {ATTRACTORS_SIZE[0]} x {ATTRACTORS_SIZE[1]}: about {full:.0f} s on {jobs} "
                 f"cores from the CPU time ({wall * scale:.0f} s from this wall time)")
    line += (f"; budget {ATTRACTORS_BUDGET_S:.0f} s, {'wall' if scale == 1 else 'extrapolated'} / budget = "
             f"{full / ATTRACTORS_BUDGET_S:.2f}")
    print(line, flush=True)
    return full


def compile_bytecode():
    """Compile the package's modules to bytecode first, as installing it does: where none is written at import
    (an editable install run with PYTHONDONTWRITEBYTECODE, as on the machine of the README's table), every
    process of every run would compile each module it imports (0.05 s in each worker alone)."""
    import compileall

    import bevelsweep

    compileall.compile_dir(Path(bevelsweep.__file__).parent, quiet=1)


def bevelsweep_of(checkout):
    """The command that runs the bevelsweep installed in ``checkout``'s virtual environment."""
    bin_dir = Path(checkout) / ".venv" / "bin"
    if (bin_dir / "bevelsweep").exists():
        return [str(bin_dir / "bevelsweep")]
    if (bin_dir / "python").exists():
        return [str(bin_dir / "python"), "-m", "bevelsweep"]
    raise SystemExit(f"{checkout}: no .venv/bin/bevelsweep nor .venv/bin/python")


AGAINST = {  # name -> the arguments of its command (its output file appended) for a grid of n x n (None: the bench's)
    "sweep": lambda quick, jobs, n: ["run", str(ROOT / "configs/omega.toml"), "--jobs", str(jobs), "--no-progress",
                                     "--overwrite", *sweep_sets(*((50, 100, 60) if quick else (1000, 500, 300)),
                                                                mode="converged")],
    "plane": lambda quick, jobs, n: ["run", str(ROOT / "configs/plane_omega_F.toml"), "--jobs", str(jobs),
                                     "--no-progress", "--overwrite",
                                     *(["--set", f"sweep.points={n or 10}", "--set", f"plane.points={n or 10}"]
                                       if quick or n else [])],
    "basins": lambda quick, jobs, n: ["basins", str(ROOT / "configs/basins_backside.toml"), "--jobs", str(jobs),
                                      "--no-progress", "--overwrite", "--set",
                                      f"basins.points=[{n or (20 if quick else 100)}, {n or (20 if quick else 100)}]"],
}


def against(other, names, quick, jobs, repeats, grid=None):
    """The workloads ``names`` run by this checkout and by ``other`` alternately; prints wall times and ratios."""
    mine = bevelsweep_of(ROOT) if (ROOT / ".venv").exists() else [sys.executable, "-m", "bevelsweep"]
    theirs = bevelsweep_of(other)
    with tempfile.TemporaryDirectory() as d:
        os.chdir(d)  # neither checkout's source tree in the working directory (a forkserver would import it)
        for name in names:
            args = AGAINST[name](quick, jobs, grid)
            this, that = faster_alternately(
                lambda exe: run_measured([*args, "-o", str(Path(d) / f"{name}_{exe == tuple(mine)}.h5")], exe=exe)[0],
                (tuple(mine), tuple(theirs)), repeats)
            print(f"against {name}: {this:.2f} s here, {that:.2f} s in {other} (the faster of {repeats} each, run "
                  f"alternately): ratio {this / that:.3f}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a smaller version, about a minute")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--against", metavar="CHECKOUT", help="compare with another checkout, side by side")
    ap.add_argument("--only", default="sweep,plane,basins", help="with --against: the workloads, comma-separated")
    ap.add_argument("--repeats", type=int, default=2, help="with --against: runs of each workload per checkout")
    ap.add_argument("--grid", type=int, help="with --against: the plane and the basin map on an N x N grid")
    ap.add_argument("--curve", action="store_true", help="only (i): a curve of 200 points across the Fig. 13 plane")
    ap.add_argument("--attractors", metavar="VALUESxSTARTS", nargs="?", const="100x400",
                    help="only (h), attractors along omega: 100x400 (the default) or a fraction, e.g. 20x80")
    args = ap.parse_args()
    if args.curve:
        with tempfile.TemporaryDirectory() as d:
            wall, points = part_i(Path(d))
        print(f"bench: curve_s={wall:.1f} curve_points={points}")
        return None
    if args.attractors:
        values, starts = (int(n) for n in args.attractors.lower().split("x"))
        compile_bytecode()
        with tempfile.TemporaryDirectory() as d:
            return part_h(Path(d), args.jobs, values, starts)
    if args.against:
        return against(args.against, args.only.split(","), args.quick, args.jobs, args.repeats, args.grid)
    repeats = 1 if args.quick else 2
    compile_bytecode()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        cold, warm = part_d(tmp)
        cold_pool = part_d_pool(tmp, args.jobs)
        size = (50, 100, 60) if args.quick else (1000, 500, 300)
        conv_wall, per_point, rss, conv_file = part_a(tmp, *size, args.jobs, "converged", repeats)
        fixed_wall, _, _, _ = part_a(tmp, *size, args.jobs, "fixed")
        speed = part_b([1.8], 20) if args.quick else part_b([1.0, 1.8, 2.5], 50)
        small = peak_rss_small(tmp, args.jobs)
        print(f"(a) peak RSS of a 20-point run {small:.0f} MB (results go to disk piece by piece)")
        part_c(tmp, args.quick)
        ceiling = machine_ceiling(tmp, args.quick)
        eff = sweep_jobs_1(tmp, *size, args.jobs, "converged", repeats)
        eff_fixed = sweep_jobs_1(tmp, *size, args.jobs, "fixed", repeats)
        ceiling = max(ceiling, machine_ceiling(tmp, args.quick))  # before and after (the machine drifts): the higher
        agree = part_e(tmp, conv_file, size[0], args.jobs)
        plane = part_f(tmp, args.quick, args.jobs)
        basins = part_g(tmp, args.quick, args.jobs)
        along = part_h(tmp, args.jobs, *((10, 40) if args.quick else (None, None)))
    print(f"bench: converged_sweep_s={conv_wall:.1f} sweep_s={fixed_wall:.1f} label_agreement={agree:.3f} "
          f"per_point_ms={per_point:.1f} speedup_vs_scipy={speed:.0f} parallel_efficiency={eff:.2f} "
          f"parallel_efficiency_fixed={eff_fixed:.2f} parallel_ceiling={ceiling:.2f} cold_start_s={cold:.1f} warm_start_s={warm:.2f} "
          f"cold_start_pool_s={cold_pool:.1f} "
          f"peak_rss_mb={rss:.0f} plane_s={plane:.1f} basins_s={basins:.1f} attractors_s={along:.0f}")


if __name__ == "__main__":
    main()

"""Fixtures shared by the test modules; ``tests/oracles`` (independent reference solutions) on the import path."""

import signal
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "oracles"))

# A shell without job control starts a background command (`.ci/run &`, nohup) with SIGINT ignored, and every
# process started from it inherits that: Ctrl-C would then do nothing in the tests that send it, in this process or
# in the commands it starts.  Give the test processes (and, through exec, their children) the default handling back.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_configure(config):
    """Under pytest-xdist, compile the kernels into numba's on-disk cache once, before the workers start.

    Every worker, and every process a test starts, then loads the kernels from that one cache instead of each
    compiling them at the same time (a cold compile takes about 13 s of CPU).  The compile runs in a child
    process, so that this process imports no numba; numba writes each cache file whole and renames it into
    place, so a later compile of the same kernel by two processes at once is safe too.
    """
    if hasattr(config, "workerinput") or not config.getoption("numprocesses", None):
        return  # a worker, or a serial run: the first test compiles, in the process that runs the tests
    subprocess.run([sys.executable, "-c", "from bevelsweep.runtime.worker import warm_up; warm_up()"], check=True)


# modules whose tests share a module-scoped fixture that writes files (a sweep, a basin map, a branch, ...): under
# pytest-xdist each worker that runs one of their tests would compute the fixture again, so each module's tests
# go to one worker (--dist loadgroup, in the addopts of pyproject.toml)
SHARED_FIXTURES = {
    "test_along.py", "test_attractors_command.py", "test_bad_input.py", "test_basins.py", "test_branch.py",
    "test_branch_fig13.py", "test_chains.py", "test_continue_command.py", "test_curves.py", "test_diff.py",
    "test_export.py", "test_faults.py", "test_frequency_response.py", "test_hdf5_doc.py", "test_netcdf.py",
    "test_orbit_from.py", "test_parts.py", "test_plotting.py", "test_reliability.py", "test_results_h5.py",
    "test_scripting.py", "test_tables.py", "test_waterfall.py",
}


def pytest_collection_modifyitems(config, items):
    """Put the tests of each module of :data:`SHARED_FIXTURES` in one xdist group (unless a test names its own)."""
    for item in items:
        if item.path.name in SHARED_FIXTURES and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.path.stem))


@pytest.fixture
def write_config(tmp_path):
    """Write TOML text to ``tmp_path/<name>`` and return its path."""

    def write(text, name="run.toml"):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write


def pytest_sessionfinish(session):
    """An xdist worker hands what its reliability tests saw to the controller, which prints the summary."""
    if hasattr(session.config, "workeroutput"):
        from helpers import BATTERY, RELIABILITY

        session.config.workeroutput["battery"] = dict(BATTERY)
        session.config.workeroutput["reliability"] = dict(RELIABILITY)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """The controller adds up the figures of each xdist worker as it finishes (see pytest_sessionfinish)."""
    from helpers import BATTERY, RELIABILITY

    output = getattr(node, "workeroutput", {})
    for key, total in (("battery", BATTERY), ("reliability", RELIABILITY)):
        for name, count in output.get(key, {}).items():
            total[name] += count


def pytest_terminal_summary(terminalreporter):
    """The figures of the reliability battery (tests/test_bad_input.py, tests/test_reliability.py), when they ran."""
    from helpers import BATTERY, RELIABILITY

    if BATTERY["invocations"]:
        terminalreporter.write_line("bad-input battery: " + ", ".join(f"{v} {k}" for k, v in BATTERY.items()))
    if RELIABILITY["stops"] or RELIABILITY["races"]:
        terminalreporter.write_line("stops and races: " + ", ".join(f"{v} {k}" for k, v in RELIABILITY.items()))

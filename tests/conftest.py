"""Fixtures shared by the test modules; ``tests/oracles`` (independent reference solutions) on the import path."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "oracles"))


@pytest.fixture
def write_config(tmp_path):
    """Write TOML text to ``tmp_path/<name>`` and return its path."""

    def write(text, name="run.toml"):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write


def pytest_terminal_summary(terminalreporter):
    """The figures of the reliability battery (tests/test_bad_input.py, tests/test_reliability.py), when they ran."""
    from helpers import BATTERY, RELIABILITY

    if BATTERY["invocations"]:
        terminalreporter.write_line("bad-input battery: " + ", ".join(f"{v} {k}" for k, v in BATTERY.items()))
    if RELIABILITY["stops"] or RELIABILITY["races"]:
        terminalreporter.write_line("stops and races: " + ", ".join(f"{v} {k}" for k, v in RELIABILITY.items()))

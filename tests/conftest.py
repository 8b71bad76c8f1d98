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

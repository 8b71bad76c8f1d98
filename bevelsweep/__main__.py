"""``python -m bevelsweep``: the same as the ``bevelsweep`` command."""

from bevelsweep.cli import entry

if __name__ == "__main__":
    entry()

"""The version of bevelsweep, in the bottom layer: the files and the table cache that record it import it from here,
and the package re-exports it as ``bevelsweep.__version__``."""

__version__ = "0.1.0"

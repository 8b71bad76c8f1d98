"""The status codes of a simulated point, as the kernels see them: :mod:`bevelsweep.status`.

They are defined in the bottom layer so that every layer (the errors, the files, the analysis) reads
the same codes without importing the kernels; numba compiles the members as integer constants.
"""

from ..status import BUFFER_FULL, MESSAGES, SETTLED, Status

__all__ = ["BUFFER_FULL", "MESSAGES", "SETTLED", "Status"]

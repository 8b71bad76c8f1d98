"""Status codes of a simulated point: what the kernels return and the files store (no imports).

Failures inside a run (divergence, step-size underflow, ...) are never exceptions: the kernels
return a :class:`Status` and the caller records it with its message.  The module sits in the bottom
layer, below the kernels and the errors, so that every layer shares this one definition; numba
compiles the members as integer constants.
"""

from enum import IntEnum


class Status(IntEnum):
    """Outcome of one simulated point; stored in HDF5 with :data:`MESSAGES` in its attributes."""

    OK = 0
    DIVERGED = 1
    STEP_UNDERFLOW = 2
    TOO_MANY_STEPS = 3
    CHATTER = 4
    NONFINITE = 5
    NOT_RUN = 6


MESSAGES = {
    Status.OK: "ok",
    Status.DIVERGED: "the state exceeded [integration] divergence; the motion is unbounded for these parameters",
    Status.STEP_UNDERFLOW: "the step size fell below the floating-point resolution of t; loosen [integration] rtol/atol",
    Status.TOO_MANY_STEPS: "more than [integration] max_steps_per_period steps in one mesh period; raise it or loosen rtol",
    Status.CHATTER: "more than [integration] max_events_per_period contact switches in one mesh period (chattering)",
    Status.NONFINITE: "a non-finite value appeared in the state or its derivative",
    Status.NOT_RUN: "not computed yet",
}

BUFFER_FULL = 100  # internal to the driver: the impact buffer cannot hold one more period; grow it and call again
SETTLED = 101      # internal to the driver: the settle test stopped the run (a converged transient)

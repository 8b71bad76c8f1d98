"""Convergence under refinement of the tolerance, on a periodic point of the full model."""

import numpy as np

from bevelsweep.analysis.point import simulate_point

from helpers import cfg_of


def test_stroboscopic_points_converge_with_rtol():
    # ω = 1.8, paper Fig. 13 parameters: a 1-1-0 motion (one impact per mesh period)
    base = ["parameters.omega=1.8", "integration.transient_periods=500", "integration.record_periods=20",
            "lyapunov.enabled=false"]
    coarse = simulate_point(cfg_of(base, "integration.rtol=1e-8", "integration.atol=1e-10"))
    fine = simulate_point(cfg_of(base, "integration.rtol=1e-10", "integration.atol=1e-12"))
    assert coarse.label == fine.label == "1-1-0"
    diff = np.max(np.abs(coarse.strobe - fine.strobe))
    assert diff < 1e-7
    # and the change is the integration error, not zero (the test can fail)
    assert diff > 0.0

"""A published transition value: the onset of tooth disengagement in the paper's Fig. 18.

Paper §5.3 (ω = 2.0, F = 0.13, the Fig. 13 parameters otherwise): the motion is 1-0-0 for
ε < 0.087 and grazing of x_n = D turns it into 1-1-0 at ε = 0.087.  With the coupling row of
Eq. 43 read as printed this model puts the grazing at ε = 0.090 (docs/model.md §9).
"""

import numpy as np
import pytest

from bevelsweep.analysis.point import simulate_point

from helpers import cfg_of


@pytest.mark.slow
def test_grazing_onset_of_fig18_as_printed():
    values = np.round(np.arange(0.080, 0.1001, 0.001), 4)
    labels = []
    state = None
    for eps in values:  # continuation, as in the paper's sweep
        cfg = cfg_of(f"parameters.epsilon={eps}", "model.coupling=as-printed", "lyapunov.enabled=false",
                     path="configs/error.toml")
        res = simulate_point(cfg, state)
        labels.append(res.label)
        state = res.final_state
    first = next(v for v, lab in zip(values, labels) if lab != "1-0-0")
    assert all(lab == "1-0-0" for v, lab in zip(values, labels) if v < first)
    assert labels[list(values).index(first)] == "1-1-0"
    assert first == pytest.approx(0.087, rel=0.05)

"""The case studies of paper §4 (Figs. 10-12), with the paper's reported motions as the oracle.

The mesh tables cannot be rebuilt bit for bit from the printed text and the kinematic coupling
has two readings (docs/model.md §5), so some cases land on another motion type than the paper's.
Those are marked ``xfail(strict=True)``: the list of disagreements is kept honest, and a change
that makes one of them agree is flagged.  docs/model.md §9 discusses each, and the starts from which
the paper's motion is reached all the same (the last test).
"""

import numpy as np
import pytest

from bevelsweep.analysis.point import simulate_point

from helpers import cfg_of

DISAGREE = "this reading of the model reaches another motion type than the paper (docs/model.md §9)"


def _run(case, coupling):
    return simulate_point(cfg_of(f"model.coupling={coupling}", "lyapunov.enabled=false",
                                 path=f"configs/{case}.toml"))


@pytest.mark.parametrize("coupling", [
    "consistent",
    pytest.param("as-printed", marks=pytest.mark.xfail(strict=True, reason=DISAGREE)),
])
def test_drive_side_meshing_case_stays_in_contact(coupling):
    res = _run("case_drive", coupling)  # paper §4.1: period-1, x_n > D throughout
    assert res.label == "1-0-0"
    assert np.all(res.strobe[:, 12] > 1.0)


@pytest.mark.parametrize("coupling", [
    pytest.param("consistent", marks=pytest.mark.xfail(strict=True, reason=DISAGREE)),
    "as-printed",
])
def test_tooth_disengagement_case_is_period_one_with_impacts(coupling):
    res = _run("case_disengage", coupling)  # paper §4.2: period-1 with tooth disengagement
    assert res.n == 1 and res.p >= 1


@pytest.mark.parametrize("coupling", [
    pytest.param("consistent", marks=pytest.mark.xfail(strict=True, reason=DISAGREE)),
    pytest.param("as-printed", marks=pytest.mark.xfail(strict=True, reason=DISAGREE)),
])
def test_back_side_case_has_disengagement_and_back_contact(coupling):
    res = _run("case_backside", coupling)  # paper §4.3: chaos with back-side contact
    assert res.drive.shape[0] > 0 and res.back.shape[0] > 0


@pytest.mark.parametrize("case, coupling, start, check", [
    ("case_disengage", "consistent", (2.0, -1.5), lambda r: r.n == 1 and r.p >= 1),
    ("case_backside", "as-printed", (2.5, 0.0), lambda r: r.drive.shape[0] > 0 and r.back.shape[0] > 0),
])
def test_the_papers_motion_coexists_from_another_start(case, coupling, start, check):
    """The paper gives no initial state.  Where the default start lands elsewhere, the paper's motion
    is still an attractor of this model: reached from the starts that scripts/basins.py finds on its
    grid (docs/model.md §9: §4.2 period 1 with impacts; §4.3 disengagement and back-side contact)."""
    res = simulate_point(cfg_of(f"model.coupling={coupling}", "lyapunov.enabled=false",
                                f"initial.x_n={start[0]}", f"initial.dx_n={start[1]}", path=f"configs/{case}.toml"))
    assert res.status == 0 and check(res)

"""An unreachable apex says what its best reachable apex is, and the highest jump's apex.

The best reachable apex (the highest the COM gets at the top of a flight) is reached by
stretching up onto the toe and barely leaving the ground, so it tops the highest jump's
apex; the message says so, with both numbers."""

import re

import pytest

from jumpbot.planning import InfeasibleTarget, Mesh, PlanSolver, Target, plan


def test_unreachable_apex_names_the_best_apex_and_the_highest_jumps():
    with pytest.raises(InfeasibleTarget) as exc:
        plan("paper", Target("height", apex=0.5),
             solver=PlanSolver(mesh=Mesh(8, 3, 4), progress=False, max_iter=5))
    msg, best = str(exc.value), exc.value.best_plan
    m = re.search(r"best reachable apex is ([\d.]+) m \(the COM's height at the top of the "
                  r"flight: it lifts off at ([\d.]+) m and rises ([\d.]+) mm\); the highest "
                  r"jump \(the largest rise in flight: the height objective without an apex\) "
                  r"rises ([\d.]+) mm, to an apex of ([\d.]+) m", msg)
    assert m, msg
    apex, lift, rise, high_rise, high_apex = map(float, m.groups())
    assert apex == pytest.approx(best.apex, rel=1e-3) and apex == pytest.approx(0.2221, abs=2e-3)
    assert lift == pytest.approx(best.liftoff_com[1], rel=1e-3)
    assert lift + 1e-3 * rise == pytest.approx(apex, rel=1e-3)
    # the highest jump rises more and peaks lower than the best apex: paper's 28.7 mm, 0.177 m
    assert high_rise > 10 * rise and high_rise == pytest.approx(28.7, rel=0.02)
    assert high_apex < apex and high_apex == pytest.approx(0.177, rel=0.01)

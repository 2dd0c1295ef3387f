"""The highest vertical jump of humanoid4 with documented actuators
(examples/robots/humanoid4_actuated.toml: human joint strengths and speeds, both legs
lumped): the height plan converges, stays inside the actuators' envelope between the
nodes, and its replay in the whole-jump simulator reaches the planned apex.

One default-mesh solve and one replay: about 50 s on this machine (2 cores, one in use)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import jumpbot
from jumpbot.planning import PlanSolver, plan

ROBOT = Path(__file__).resolve().parents[1] / "examples" / "robots" / "humanoid4_actuated.toml"


@pytest.fixture(scope="module")
def humanoid_height_plan():
    return plan(jumpbot.load_robot(ROBOT), "height", solver=PlanSolver(progress=False))


def test_robot_file_has_an_actuator_on_every_joint():
    r = jumpbot.load_robot(ROBOT)
    assert r.name == "humanoid4_actuated"
    assert all(j.actuator is not None for j in r.joints)
    # the same body as the built-in humanoid4 (which stays without actuators)
    base = jumpbot.load_robot("humanoid4")
    np.testing.assert_array_equal(r.lengths, base.lengths)
    assert r.total_mass == base.total_mass
    assert all(j.actuator is None for j in base.joints)


def test_height_plan_converges(humanoid_height_plan):
    p = humanoid_height_plan
    assert p.solver["success"], p.solver["status"]
    assert p.solver["max_violation"] <= 1e-6
    assert p.jump_height > 0.1 and p.apex > p.liftoff_com[1]
    assert 0.0 < p.servo_work <= p.work_bound
    assert 0.0 < p.bound_fraction < 1.0


def test_torques_within_the_actuator_envelope(humanoid_height_plan):
    assert humanoid_height_plan.envelope_excess(10) <= 1e-6


def test_replay_reaches_the_planned_apex(humanoid_height_plan):
    p = humanoid_height_plan
    c = p.compare(p.replay())
    assert c["replayed"]["apex"] is not None, c["status"]
    assert abs(c["relative_error"]["apex"]) < 0.02, c
    assert abs(c["relative_error"]["liftoff_time"]) < 0.02, c

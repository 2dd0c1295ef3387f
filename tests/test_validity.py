"""jumpbot.sim.validity: what a motion violates, checked on runs whose answer is known."""

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.options import Actuation
from jumpbot.sim import validity
from jumpbot.sim.tracking import Case

ROBOT = jumpbot.load_robot("paper")


def kinds(tr, **kw):
    return {v.kind for v in validity.check(ROBOT, tr, **kw)}


def test_the_paper_case_on_the_flat_foot_violates_ground_and_centre_of_pressure():
    # Section 4: q(0) = (1, 0) puts the shank 1 rad from a foot lying along +x; the knee
    # then dips below the floor and the centre of pressure leaves the 6 cm foot
    tr = jumpbot.track(ROBOT, "computed_torque", "paper", 5.0, case=Case(q0=[1.0, 0.0]))
    found = {v.kind: v for v in validity.check(ROBOT, tr)}
    assert {"below_ground", "cop_outside_foot"} <= set(found)
    # the depth is the lowest chain point's: recompute it independently
    pts = jumpbot.kinematics.joint_positions(ROBOT, tr.theta)
    assert found["below_ground"].worst == pytest.approx(-pts[:, 1:, 1].min(), rel=1e-12)


def test_a_standing_posture_held_still_is_possible():
    tr = jumpbot.track(ROBOT, "computed_torque", jumpbot.references.StepReference(
        target=(np.pi / 2, 0.0)), 1.0, case=Case(q0=[np.pi / 2, 0.0]))
    # upright over the foot's middle? The shank stands at the foot tip: the COP is at the
    # tip, inside the foot (x = 0); nothing below ground, no pull, limits kept
    assert kinds(tr) <= {"cop_outside_foot"}
    assert "below_ground" not in kinds(tr) and "pulling_ground" not in kinds(tr)


def test_joint_limits_and_saturation_are_reported():
    stiff = jumpbot.ControllerSettings("computed_torque", Kp=400.0, Kv=40.0)
    tr = jumpbot.track(ROBOT, stiff, jumpbot.references.StepReference(target=(2.0, 0.0)), 2.0,
                       case=Case(q0=[1.0, 0.0]),
                       actuation=Actuation(servo=True, joint_stops=False))
    found = {v.kind: v for v in validity.check(ROBOT, tr)}
    assert found["joint_limits"].worst == pytest.approx(
        (tr.q[:, 0] - ROBOT.joint_upper[0]).max(), rel=1e-12)
    assert "servo_saturated" in found


def test_friction_needs_mu():
    tr = jumpbot.track(ROBOT, "computed_torque", "paper", 2.0, case=Case(q0=[1.0, 0.0]))
    assert "friction" not in kinds(tr)
    assert "friction" in kinds(tr, mu=1e-6)


def test_track_cli_prints_the_validity_line(capsys):
    assert main(["track", "--duration", "2"]) == 0
    out = capsys.readouterr().out
    assert "validity: below ground" in out and "centre" not in out.split("validity:")[0][-5:]

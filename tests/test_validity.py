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
    # the shank and thigh stand straight up on the ankle (x = l_1, the foot's far end from
    # its tip at the origin), held still: statics puts the centre of pressure under the
    # COM, sum m_i x_i / M with the foot's COM at com_ratio l_1 and the rest at x = l_1,
    # 0.0591 m, inside the 0.06 m foot; the normal force is the weight; nothing violated
    l1 = ROBOT.lengths[0]
    x_com = (ROBOT.masses[0] * ROBOT.com_ratios[0] * l1 + ROBOT.masses[1:].sum() * l1) \
        / ROBOT.total_mass
    assert 0.0 < x_com < l1
    np.testing.assert_allclose(tr.center_of_pressure, x_com, rtol=1e-9)
    np.testing.assert_allclose(tr.ground_force[:, 1], ROBOT.total_mass * ROBOT.gravity,
                               rtol=1e-9)
    assert validity.check(ROBOT, tr, mu=1e-6) == []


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
    """``jumpbot track``'s last line is the validity of its run: the paper case (q(0) = (1,
    0) on the flat plant, computed torque, 2 s) dips the knee below the floor and puts the
    centre of pressure off the foot (Section 4), each with its worst value recomputed here
    from the same run through the API."""
    assert main(["track", "--duration", "2"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    tr = jumpbot.track(ROBOT, "computed_torque", "paper", 2.0, case=Case(q0=[1.0, 0.0]))
    depth = -jumpbot.kinematics.joint_positions(ROBOT, tr.theta)[:, 1:, 1].min()
    x = tr.center_of_pressure * np.cos(tr.theta[:, 0])      # along the foot from its tip
    off = np.maximum(-x, x - ROBOT.lengths[0])
    assert depth > 0 and off.max() > 0
    assert line.startswith("validity: ")
    parts = line[len("validity: "):].split("; ")
    assert [p.split(":")[0] for p in parts] == ["below ground", "cop outside foot"], line
    worst = [float(p.rsplit("worst ", 1)[1].split()[0]) for p in parts]
    assert worst == pytest.approx([depth, off.max()], rel=5e-3), line   # printed to 3 digits


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_friction_checks_the_size_of_the_tangential_force(sign):
    """The cone is |F_t| <= mu F_n on both sides: a tangential force of either sign just
    inside it is possible, just outside it is reported (worst |F_t| - mu F_n), with mu well
    away from 0 so that the sign of F_t is what is tested."""
    import dataclasses

    tr = jumpbot.jump("paper", duration=0.05, require_progress=False)
    assert set(tr.phase) == {"flat"}
    Fn = tr.ground_force[:, 1]
    mu = 0.5

    def with_ft(ratio):
        F = np.array(tr.ground_force)
        F[:, 0] = sign * ratio * mu * Fn
        return dataclasses.replace(tr, ground_force=F, validity=())

    assert "friction" not in kinds(with_ft(0.99), mu=mu)
    found = {v.kind: v for v in validity.check(ROBOT, with_ft(1.01), mu=mu)}
    assert found["friction"].fraction == 1.0
    assert found["friction"].worst == pytest.approx(0.01 * mu * Fn.max(), rel=1e-9)


def test_the_instant_a_contact_starts_to_slide_is_on_the_cone_to_the_events_precision():
    """At a ``slide`` event the cone's guard mu F_n - |F_t| has just crossed zero, so the
    samples at that instant lie on the cone to the event's precision: an excess up to
    EVENT_PRECISION of the force there is not a violation (on humanoid4_actuated's lift-offs
    it reached 2.4e-8 N, over the 1e-9 N of TOL), a larger one is, and the same excess at an
    instant without the event is too."""
    import dataclasses

    from jumpbot.options import Ground

    mu = 0.1
    tr = jumpbot.jump("paper", duration=0.16, ground=Ground(mu=mu), require_progress=False)
    t_slide = next(e.t for e in tr.events if e.kind == "slide" and e.phase_before == "stance")
    (k,) = np.nonzero((tr.t == t_slide) & (tr.phase == "stance"))[0]
    other = k - 1     # the sample before, on the ground, at no event's instant
    assert tr.phase[other] in ("flat", "stance")
    assert tr.t[other] < t_slide and tr.t[other] not in {e.t for e in tr.events}
    assert "friction" not in kinds(tr, mu=mu)

    def with_excess(j, excess):
        F = np.array(tr.ground_force)
        F[j, 0] = np.sign(F[j, 0]) * (mu * F[j, 1] + excess)
        return dataclasses.replace(tr, ground_force=F, validity=())

    size = float(np.hypot(*tr.ground_force[k]))
    assert "friction" not in kinds(with_excess(k, 0.5 * validity.EVENT_PRECISION * size), mu=mu)
    assert "friction" in kinds(with_excess(k, 2.0 * validity.EVENT_PRECISION * size), mu=mu)
    assert "friction" in kinds(with_excess(other, 0.5 * validity.EVENT_PRECISION * size), mu=mu)

"""Issue 8: the landing stages' two controls, and what they change.

- ``CaptureReference(keep_rates=False)``: a stage that starts at an impact starts its
  reference from the joints' angles at rest, not from the jumped rates.
- ``Stage.cop_margin``: on the flat foot the controller's command is limited so that the
  centre of pressure stays the margin inside both ends of the foot, the ankle's
  acceleration giving way and every other joint's kept.

The CoP checks read the trajectory's ground force and ground torque, which the plant's own
flat-foot dynamics computes (kernels/jump.py ``evaluate``), not the limiter's prediction
(``_held_ground``): the limiter's affine solve must put the plant's CoP on the bound.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.jumps import (
    COP_MARGIN,
    JumpProgram,
    Stage,
    default_program,
    landing_stages,
    stand_posture,
    table,
)
from jumpbot.references import CaptureReference, StepReference, Switch

from .test_default_landing import landing_problems
from jumpbot.options import Actuation, Ground
from jumpbot.state import FlatState


def _at_event(tr, t):
    """Index of the sample just after the event at time t (the trajectory holds the state
    before and the state after an event, both at t)."""
    return int(np.searchsorted(tr.t, t, side="right")) - 1


# -- keep_rates ------------------------------------------------------------------------

@pytest.mark.parametrize("robot", ["paper", "humanoid4"])
def test_landing_starts_from_rest_at_the_touchdown(robot):
    """keep_rates=False: at the touchdown the landing stage's reference is the joints'
    angle with zero rate; keep_rates=True keeps the (jumped) rates."""
    prog = default_program(robot)
    tr = jumpbot.jump(robot, prog, duration=0.6)
    td = next(e for e in tr.events if e.kind == "touchdown")
    i = _at_event(tr, td.t)
    assert tr.phase[i] != "flight"
    np.testing.assert_allclose(tr.q_d[i], tr.q[i], atol=1e-9)
    np.testing.assert_allclose(tr.qd_d[i], 0.0, atol=1e-9)
    assert np.max(np.abs(tr.qd[i])) > 0.1           # the impact left the joints moving

    st = list(prog.stages)
    k = next(j for j, s in enumerate(st) if s.name == "toe landing")
    r = st[k].reference
    st[k] = dataclasses.replace(st[k], reference=CaptureReference(r.target, r.duration, True))
    kept = jumpbot.jump(robot, dataclasses.replace(prog, stages=tuple(st)), duration=0.6)
    i = _at_event(kept, td.t)
    np.testing.assert_allclose(kept.qd_d[i], kept.qd[i], atol=1e-9)


def test_capture_keep_rates_must_be_a_bool():
    with pytest.raises(InputError, match="keep_rates"):
        CaptureReference((0.1, 0.2), 0.3, keep_rates="no").segment(2)


# -- cop_margin ------------------------------------------------------------------------

def _lean_program(robot, dq, margin, T):
    """From standing, the joints moved by ``dq`` in T s (a rest-to-rest quintic), tracked
    stiffly (computed torque, K_p = 400): in every case below the ankle torque that asks for
    takes the centre of pressure beyond ``margin`` of the foot's ends, or off the foot."""
    r = jumpbot.load_robot(robot)
    q0 = stand_posture(r, 0.1)
    ref = table([0.0, T], [q0, q0 + np.asarray(dq)])
    return JumpProgram((Stage(ref, None, name="lean", cop_margin=margin),),
                       controller=jumpbot.ControllerSettings("computed_torque", Kp=400.0,
                                                             Kv=40.0)), q0


def _flat_cop(tr, r):
    """The centre of pressure (m from the tip) at the flat samples with a real load."""
    Fy = tr.ground_force[:, 1]
    keep = (tr.phase == "flat") & (Fy > 0.05 * r.total_mass * r.gravity)
    return tr.center_of_pressure[keep]


LEANS = [("paper", (0.3, -0.6), 0.15), ("paper", (0.2, -0.4), 0.15),
         ("paper", (-0.15, 0.1), 0.15), ("humanoid4", (0.1, -0.2, 0.0), 0.4)]


@pytest.mark.parametrize("robot,dq,T", LEANS)
def test_cop_margin_keeps_the_centre_of_pressure_on_the_foot(robot, dq, T):
    r = jumpbot.load_robot(robot)
    l1 = float(r.lengths[0])
    b = 0.1 * l1
    kw = dict(duration=0.5, actuation=Actuation(servo=False, joint_stops=False))
    prog, q0 = _lean_program(robot, dq, b, T)
    tr = jumpbot.jump(robot, prog, start=FlatState(q0, np.zeros(len(q0))), **kw)
    assert tr.status == "duration reached"
    assert np.all(tr.phase == "flat")
    cop = _flat_cop(tr, r)
    assert cop.size > 400
    assert np.all(cop >= b - 1e-7) and np.all(cop <= l1 - b + 1e-7), (cop.min(), cop.max())
    on = np.isclose(cop, b, atol=1e-7) | np.isclose(cop, l1 - b, atol=1e-7)
    assert on.sum() > 10          # the limit acted: the CoP sat on a bound for a while
    # without the margin the same command takes the CoP beyond it, or the foot rolls or tips
    free, _ = _lean_program(robot, dq, None, T)
    tf = jumpbot.jump(robot, free, start=FlatState(q0, np.zeros(len(q0))), **kw)
    cf = _flat_cop(tf, r)
    assert any(e.kind in ("roll", "tipped") for e in tf.events) \
        or cf.min() < b - 1e-4 or cf.max() > l1 - b + 1e-4
    # the bookkeeping still closes: the limit changes the command, not the physics
    E = tr.kinetic_energy + tr.potential_energy
    scale = np.max(np.abs(E)) + np.max(np.abs(tr.work_servo.sum(axis=1)))
    assert np.max(np.abs(tr.energy_balance)) <= 1e-6 * scale


@pytest.mark.parametrize("robot,dq,T", LEANS)
def test_cop_limit_gives_way_at_the_ankle_only(robot, dq, T):
    """Where the limit binds, only the ankle's acceleration gives way: every other joint
    keeps the acceleration the controller asked for (computed torque on the exact model:
    qdd_d + K_v (qd_d - qd) + K_p (q_d - q)), so the knee and hip keep holding the body
    while the ground holds what it can. Limiting the ankle's torque alone (the law of 0.2)
    changed the knee's acceleration through the mass matrix's coupling, and the knee sagged
    while the ankle was clipped (paper's landings tipped so)."""
    r = jumpbot.load_robot(robot)
    l1 = float(r.lengths[0])
    b = 0.1 * l1
    prog, q0 = _lean_program(robot, dq, b, T)
    tr = jumpbot.jump(robot, prog, start=FlatState(q0, np.zeros(len(q0))), duration=0.5,
                      actuation=Actuation(servo=False, joint_stops=False))
    want = tr.qdd_d + 40.0 * (tr.qd_d - tr.qd) + 400.0 * (tr.q_d - tr.q)
    Fy = tr.ground_force[:, 1]
    loaded = (tr.phase == "flat") & (Fy > 0.05 * r.total_mass * r.gravity)
    cop = tr.center_of_pressure
    on = loaded & (np.isclose(cop, b, atol=1e-7) | np.isclose(cop, l1 - b, atol=1e-7))
    free = loaded & (cop > b + 1e-4) & (cop < l1 - b - 1e-4)
    assert on.sum() > 10 and free.sum() > 10
    scale = np.max(np.abs(want))
    # inside the window the law is the controller's: every joint gets what it asked for
    np.testing.assert_allclose(tr.qdd[free], want[free], atol=1e-6 * scale)
    # on a bound the joints beyond the ankle still do; the ankle does not
    np.testing.assert_allclose(tr.qdd[on][:, 1:], want[on][:, 1:], atol=1e-6 * scale)
    assert np.max(np.abs(tr.qdd[on][:, 0] - want[on][:, 0])) > 1e-2 * scale


def test_cop_margin_with_a_ground_that_would_pull():
    """A stiff step from rest asks the ground to pull (F_y < 0 at the start); the limit then
    asks for no ground torque, continuously as F_y crosses 0, and the run integrates
    (switching the limit off there made the steps collapse)."""
    r = jumpbot.load_robot("humanoid4")
    q0 = stand_posture(r, 0.1)
    target = q0.copy()
    target[0] += 0.4
    prog = JumpProgram((Stage(StepReference(tuple(target), 0.0, tuple(q0)), None,
                              cop_margin=0.1 * r.lengths[0]),),
                       controller=jumpbot.ControllerSettings("computed_torque", Kp=400.0,
                                                             Kv=40.0))
    start = FlatState(q0, np.zeros(len(q0)))
    tr = jumpbot.jump(r, prog, duration=0.3, actuation=Actuation(servo=False), start=start)
    # without the limit the same command needs the ground to pull at the start
    free = jumpbot.jump(r, dataclasses.replace(prog, stages=(dataclasses.replace(
        prog.stages[0], cop_margin=None),)), duration=0.3, actuation=Actuation(servo=False),
        start=start)
    assert free.phase[0] == "flat" and free.ground_force[0, 1] < 0.0
    # with it the ground holds no torque there: the centre of pressure is at the foot tip
    # (tau_g = 0, the law's limit as F_y -> 0+) under a normal force that now pushes
    assert tr.phase[0] == "flat" and tr.ground_force[0, 1] > 0.0
    assert abs(tr.center_of_pressure[0]) <= 1e-9 * r.lengths[0]
    # with the CoP on the tip's edge the foot holds (the joints beyond the ankle keep their
    # accelerations) until the ankle's reference is near: it rolls onto its tip at 10.8 ms,
    # comes down on its heel, pivots there, and settles flat on the tip's strike; the run
    # goes on through the events (no collapse of the steps, which raises) to its end
    # (recorded; the command is computed torque at Kp = 400 with no servo limit)
    kinds = [e.kind for e in tr.events]
    assert kinds[:4] == ["roll", "liftoff", "heel_strike", "tip_strike"], kinds
    assert 0.0108 < tr.events[0].t < 0.0109 and tr.events[2].phase_after == "heel"
    assert tr.events[3].phase_after == "flat"
    assert tr.status == "duration reached", tr.status


@pytest.mark.parametrize("bad", [-0.001, 0.03, float("nan"), True])
def test_cop_margin_bad_values(bad):
    with pytest.raises(InputError, match="cop_margin"):
        prog = JumpProgram((Stage(StepReference((1.0, 1.0)), None, cop_margin=bad),))
        jumpbot.jump("paper", prog, duration=0.01)


def test_program_file_takes_cop_margin_and_keep_rates():
    prog = JumpProgram.from_dict({"stages": [
        {"reference": {"kind": "step", "target": [1.2, 1.4]},
         "until": {"trigger": "event", "event": "liftoff"}, "cop_margin": 0.004},
        {"reference": {"kind": "capture", "target": [1.2, 1.4], "keep_rates": False}}]})
    assert prog.stages[0].cop_margin == 0.004
    assert prog.stages[1].reference.keep_rates is False
    with pytest.raises(InputError, match="keep_rates"):
        JumpProgram.from_dict({"stages": [
            {"reference": {"kind": "capture", "target": [1.0, 1.0], "keep_rates": "yes"}}]})


# -- the landings they make possible ---------------------------------------------------

def _without(prog, *, keep_rates=None, cop=True):
    st = list(prog.stages)
    for k, s in enumerate(st):
        if s.name in ("toe landing", "stand"):
            r = s.reference
            st[k] = dataclasses.replace(
                s, reference=CaptureReference(r.target, r.duration,
                                              r.keep_rates if keep_rates is None
                                              else keep_rates),
                cop_margin=s.cop_margin if cop else None)
    return dataclasses.replace(prog, stages=tuple(st))


@pytest.mark.parametrize("crouch,kw", [
    (0.25, {}), (0.3, {}), (0.25, {"ground": Ground(mu=0.5)}), (0.3, {"ground": Ground(mu=0.5)}),
    (0.3, {"ground": Ground(contact="frictionless")})])
def test_paper_lands_a_shallow_squat_with_the_landing_controls(crouch, kw):
    """paper, from a shallow squat (the knee's reference within about 1.2 times the MG995's
    no-load speed), lands on its foot with the landing stages of :func:`landing_stages`
    (the heel strike unilateral: the foot rocks between its ends and settles flat).
    Without the CoP margin it tips in every case. With the rates kept at the impacts it
    lands too (with mu = 0.5 it tipped until a heel strike while the tip slides became an
    impact, issue 22); ``test_landing_starts_from_rest_at_the_touchdown`` holds what
    keep_rates changes."""
    prog = default_program("paper", crouch=crouch, land_check=False)
    tr = jumpbot.jump("paper", prog, **kw)
    assert landing_problems(tr, "paper") == []
    assert landing_problems(jumpbot.jump("paper", _without(prog, cop=False), **kw),
                            "paper") != []
    kept = landing_problems(jumpbot.jump("paper", _without(prog, keep_rates=True), **kw),
                            "paper")
    assert kept == []


def test_landing_stages_margin_is_a_fraction_of_the_foot():
    for name in ("paper", "humanoid4"):
        r = jumpbot.load_robot(name)
        toe, stand = landing_stages(r, np.zeros(r.n - 1), np.zeros(r.n - 1))
        assert math.isclose(toe.cop_margin, COP_MARGIN * r.lengths[0])
        assert stand.until is None and toe.until == Switch("event", event="flat")
        assert not toe.reference.keep_rates and not stand.reference.keep_rates

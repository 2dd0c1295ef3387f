"""Feed-forward torque (issue 9): a TabulatedReference may carry ``tau_ff``; the ``pd`` law
then commands tau_ff - K_p e - K_v e' in place of its gravity compensation while the table
runs. A plan's program carries the plan's torque that way, so PD, the controller a servo
builder has, replays the plan about its torques instead of chasing it with the error."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import jumpbot
from jumpbot.options import Actuation, Ground
from jumpbot.state import FlatState
from jumpbot import ControllerSettings
from jumpbot.control import JointSpaceModel
from jumpbot.errors import InputError
from jumpbot.jumps import jump
from jumpbot.references import TabulatedReference, has_feedforward
from jumpbot.sim.tracking import Case

# paper's plans are solved once per process (tests/paper_plans.py): `make test` runs every
# module that replays them on one worker (--dist loadgroup), so each is solved once
pytestmark = pytest.mark.xdist_group("paper_plans")

KP, KV = 3.0, 0.4


def _table(with_ff=True):
    t = np.linspace(0.0, 1.0, 21)
    q = np.c_[1.0 + 0.2 * np.sin(2 * t), -0.3 * np.sin(3 * t)]
    qd = np.c_[0.4 * np.cos(2 * t), -0.9 * np.cos(3 * t)]
    qdd = np.c_[-0.8 * np.sin(2 * t), 2.7 * np.sin(3 * t)]
    ff = np.c_[0.1 + 0.2 * t, -0.3 * np.cos(3 * t)] if with_ff else None
    return TabulatedReference(t, q, qd, qdd, ff)


def test_pd_commands_the_feedforward_on_the_table_and_gravity_after_it():
    robot = jumpbot.load_robot("paper")
    ref = _table()
    tr = jumpbot.track(robot, ControllerSettings("pd", KP, KV), ref, duration=1.5,
                       case=Case(q0=[1.0, 0.0]))
    ctrl = ControllerSettings("pd", KP, KV).build(JointSpaceModel(robot, "flat", 0.0))
    on = tr.t <= ref.times[-1]
    ff = np.c_[[np.interp(tr.t[on], ref.times, ref.tau_ff[:, i]) for i in range(2)]].T
    e, ed = tr.q - tr.q_d, tr.qd - tr.qd_d
    np.testing.assert_allclose(tr.tau_command[on], ff - KP * e[on] - KV * ed[on], atol=1e-9)
    # after the table: PD + gravity compensation again, the law without a feed-forward
    after = np.flatnonzero(~on)
    assert after.size > 10
    for k in after:
        tau, *_ = ctrl.evaluate_law(tr.q[k], tr.qd[k], (tr.q_d[k], tr.qd_d[k], tr.qdd_d[k]),
                                    np.zeros(0))
        np.testing.assert_allclose(tr.tau_command[k], tau, atol=1e-9)
    # and the feed-forward is not the gravity term it replaced
    k = int(np.flatnonzero(on)[len(ff) // 2])
    tau, *_ = ctrl.evaluate_law(tr.q[k], tr.qd[k], (tr.q_d[k], tr.qd_d[k], tr.qdd_d[k]),
                                np.zeros(0))
    assert np.max(np.abs(tau - tr.tau_command[k])) > 1e-2


def test_computed_torque_ignores_the_feedforward():
    a = jumpbot.track("paper", "computed_torque", _table(True), duration=1.2,
                      case=Case(q0=[1.0, 0.0]))
    b = jumpbot.track("paper", "computed_torque", _table(False), duration=1.2,
                      case=Case(q0=[1.0, 0.0]))
    np.testing.assert_array_equal(a.tau_command, b.tau_command)


def test_feedforward_table_refused_on_scipy_path():
    assert has_feedforward(_table()) and not has_feedforward(_table(False))
    with pytest.raises(InputError, match="feed-forward"):
        jumpbot.track("paper", "pd", _table(), duration=0.5, case=Case(q0=[1.0, 0.0]),
                      solver=jumpbot.Solver(method="DOP853"))


@pytest.mark.parametrize("bad", [np.zeros((21, 3)), np.full((21, 2), np.nan)])
def test_bad_feedforward_shape_or_value(bad):
    ref = dataclasses.replace(_table(), tau_ff=bad)
    with pytest.raises(InputError, match="tau_ff"):
        jumpbot.track("paper", "pd", ref, duration=0.5, case=Case(q0=[1.0, 0.0]))


def _without_ff(program):
    stages = tuple(
        dataclasses.replace(s, reference=dataclasses.replace(s.reference, tau_ff=None))
        if isinstance(s.reference, TabulatedReference) else s for s in program.stages)
    return dataclasses.replace(program, stages=stages)


@pytest.fixture(scope="module")
def plans():
    from .paper_plans import paper_plan
    return {"height": paper_plan("height"), "distance": paper_plan("distance")}


@pytest.mark.parametrize("objective", ["height", "distance"])
@pytest.mark.parametrize("gains", [(10.0, 0.2), (30.0, 0.5)])
def test_pd_about_the_plans_torque_replays_the_plan(plans, objective, gains):
    """PD about the plan's feed-forward torque replays the plan (lift-off on time, the apex
    and jump height to 1 %); the same PD without it, compensating gravity only, lifts off
    at another time (height: 9.7 % late; distance: its heel slides and it lifts off 4 %
    early, 80 % lower), a different jump: the feed-forward is what replays it."""
    p = plans[objective]
    ctrl = ControllerSettings("pd", *gains)
    prog = p.to_program(controller=ctrl)
    assert all(s.reference.tau_ff is not None for s in prog.stages[:2])
    duration = float(p.t[-1]) + 0.3
    q0 = p.s[0, 1:]
    kw = dict(ground=Ground(mu=p.settings["mu"]), actuation=Actuation(servo=True),
              start=FlatState(q0, np.zeros(len(q0))))
    c = p.compare(jump(p.robot, prog, duration, **kw))
    err = c["relative_error"]
    assert abs(err.get("liftoff_time", np.inf)) < 5e-3, c
    assert abs(err["apex"]) < 1e-2 and abs(err["jump_height"]) < 1e-2, c
    if objective == "distance":
        assert abs(err["distance"]) < 0.05, c
    c0 = p.compare(jump(p.robot, _without_ff(prog), duration, **kw))
    # more than four times the replay's lift-off tolerance (none: inf)
    assert abs(c0["relative_error"].get("liftoff_time", np.inf)) > 0.02, c0

"""Whole jumps with the guards checked at the integrator's stages (kernels/jump.solve's
default, dopri ``samples`` = 0, the contact guards reusing each stage's right-hand side)
against the same jumps with 8 dense samples of every guard per step: detection does not
steer the step size, so both must take the same steps and find the same events, and
every sample must agree bit for bit, over jumps that exercise every guard (push-off, roll,
slide, lift-off, apex, touchdown, bounces, heel strike, fell and tipped ends).

Both runs share the guards' reuse of the last right-hand side (kernels/jump._memo_hit), so a
wrong reuse would pass here: test_jumps.py's lift-off check (the normal force of
forward_dynamics changes sign at the event) is what fails on it (a memo that always hits
was tried)."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import jumpbot
from jumpbot.jumps import JumpProgram, Stage
from jumpbot.kernels import jump as kjump
from jumpbot.kinematics import com_position
from jumpbot.options import Actuation, Ground
from jumpbot.references import StepReference
from jumpbot.sim.tracking import ControllerSettings, Solver
from jumpbot.state import FlightState, s_to_theta

PAPER = jumpbot.load_robot("paper")
HUMANOID = jumpbot.load_robot("humanoid4")


def _upright_drop(e):
    s = np.array([math.pi / 2, 0.0, 0.0])
    rel = com_position(PAPER, s_to_theta(s))
    start = FlightState(s, np.array([0.0, 0.05 + rel[1]]), np.zeros(3), np.zeros(2))
    prog = JumpProgram((Stage(StepReference((0.0, 0.0)), name="hold"),), name="hold",
                       controller=ControllerSettings("computed_torque", Kp=400.0, Kv=40.0))
    return dict(robot=PAPER, program=prog, duration=0.6, start=start,
                ground=Ground(restitution=e, contact="frictionless", mu=None))


CASES = {
    "paper default": dict(robot=PAPER),
    "paper mu 0.3": dict(robot=PAPER, ground=Ground(mu=0.3)),
    "paper crouch 0.5": dict(robot=PAPER, program=jumpbot.default_program(PAPER, crouch=0.5)),
    "humanoid4 default": dict(robot=HUMANOID),
    "humanoid4 sticking, e 0.3": dict(robot=HUMANOID,
                                      ground=Ground(restitution=0.3, contact="sticking")),
    "humanoid4 uncertain": dict(robot=HUMANOID, actuation=Actuation(uncertainty="default")),
    "paper bouncing drop": _upright_drop(0.5),
}


def _run(monkeypatch, samples, kw):
    monkeypatch.setattr(kjump, "solve", functools.partial(_SOLVE, samples=samples))
    kw = dict(kw)
    robot = kw.pop("robot")
    return jumpbot.jump(robot, solver=Solver(rtol=1e-9, atol=1e-11), **kw)


_SOLVE = kjump.solve


@pytest.mark.parametrize("case", list(CASES))
def test_stage_guards_give_the_eight_sample_jump(monkeypatch, case):
    a = _run(monkeypatch, 8, CASES[case])
    b = _run(monkeypatch, 0, CASES[case])
    assert [(e.kind, e.phase_before, e.phase_after) for e in b.events] == \
        [(e.kind, e.phase_before, e.phase_after) for e in a.events]
    assert [e.t for e in b.events] == [e.t for e in a.events]
    assert (b.info["steps"], b.info["rejected"]) == (a.info["steps"], a.info["rejected"])
    assert b.info["nfev"] == a.info["nfev"]
    np.testing.assert_array_equal(b.t, a.t)
    np.testing.assert_array_equal(b.theta, a.theta)
    np.testing.assert_array_equal(b.com_pos, a.com_pos)
    assert b.status == a.status
    kinds = {e.kind for e in a.events}
    assert len(kinds) >= 2, kinds   # every case switches phase at least once


def test_the_cases_cover_every_guard(monkeypatch):
    kinds = set()
    for kw in CASES.values():
        kinds |= {e.kind for e in _run(monkeypatch, 0, kw).events}
    for k in ("roll", "liftoff", "apex", "touchdown", "bounce", "heel_strike"):
        assert k in kinds, (k, kinds)

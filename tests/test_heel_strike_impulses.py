"""The foot's two-point impacts (kernels/jump.py) against Pinocchio's impulse dynamics, and
the validity check that reports an impact the ground would have to pull (issue 22, item 1).

A heel strike (the heel striking while the tip is pinned, or first in flight) and a tip
strike (the tip striking while the foot pivots on its heel) are solved over both points:
Pinocchio's floating-base model (its mass matrix and contact Jacobians) is solved with each
candidate contact set (both points: the other point's x and y and the struck point's y;
then the struck point alone, its x and y), the held rows stopped and the struck normal
reversed times e, and the first set whose normal impulses are >= 0 (and whose free point
does not move into the ground) is the answer. The
whole jump's events must match it: the set (the phase after), the impulses and the rates.
On ``paper`` the pinned tip would have needed a pull (the audit's 1.21 mN s): the tip
leaves and the foot pivots on its heel; humanoid4's tip pushes and its foot lands flat.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import jumpbot
from jumpbot.options import Ground
from jumpbot.sim import validity
from jumpbot.sim.trajectory import Event, Violation
from tests.reference.pinocchio_model import build_model, to_pinocchio


def _pinocchio_candidates(robot, traj, i, struck, e):
    """The two-point impact at sample i from Pinocchio's model (its joint-space mass matrix,
    ``crba``, and its contact Jacobians), each candidate contact set in turn, keeping the
    first whose normal impulses are >= 0 and whose free point does not move into the
    ground: (the rows' impulses, how many points held, absolute rates after). The targets:
    the held points' velocities zero, the struck point's normal velocity -e times its own
    (Newton's restitution on the normal, the contact sticking)."""
    model, data = build_model(robot)
    q, v = to_pinocchio(traj.theta[i], traj.omega[i], traj.foot_pos[i], traj.foot_vel[i])
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    pin.computeJointJacobians(model, data, q)
    tip = pin.getFrameJacobian(model, data, model.getFrameId("foot_tip"),
                               pin.LOCAL_WORLD_ALIGNED)[:2]
    heel = pin.getJointJacobian(model, data, 4, pin.LOCAL_WORLD_ALIGNED)[:2]   # joint 1
    s_pt, o_pt = (heel, tip) if struck == "heel" else (tip, heel)
    vn = s_pt[1] @ v
    # 1. both held: the other point's x and y, the struck point's y; 2. the struck alone
    for J, target in ((np.vstack([o_pt, s_pt[1:]]), [0.0, 0.0, -e * vn]),
                      (s_pt, [0.0, -e * vn])):
        MiJt = np.linalg.solve(M, J.T)
        lam = np.linalg.solve(J @ MiJt, np.asarray(target) - J @ v)
        dq = v + MiJt @ lam
        if len(target) == 3 and min(lam[1], lam[2]) < 0.0:
            continue
        assert (o_pt[1] @ dq) >= -1e-9 and lam[-1] >= 0.0
        return lam, len(target) - 1, np.cumsum(dq[2:])
    raise AssertionError("no contact set satisfies every sign")


RUNS = {
    "paper default": ("paper", Ground(), 1.5),
    "paper e 0.2": ("paper", Ground(restitution=0.2), 1.5),
    "humanoid4 default": ("humanoid4", Ground(), 0.8),
}


@pytest.fixture(scope="module", params=list(RUNS))
def run(request):
    name, ground, duration = RUNS[request.param]
    robot = jumpbot.load_robot(name)
    tr = jumpbot.jump(robot, duration=duration, ground=ground)
    return request.param, robot, tr


def test_two_point_impacts_match_pinocchio(run):
    """Every heel strike and tip strike of the whole jump: the contact set, the impulses and
    the rates after are Pinocchio's complementarity solution (each candidate set tried)."""
    case, robot, tr = run
    strikes = [e for e in tr.events if e.kind in ("heel_strike", "tip_strike")]
    assert strikes, f"{case}: no heel strike"
    for ev in strikes:
        i = int(np.searchsorted(tr.t, ev.t))          # the sample before the event's reset
        struck = "heel" if ev.kind == "heel_strike" else "tip"
        assert tr.phase[i] == ("heel" if struck == "tip" else "stance") or \
            (struck == "heel" and tr.phase[i] == "flight")
        vb, va = ev.data[f"{struck}_vy_before"], ev.data[f"{struck}_vy_after"]
        e = -va / vb
        lam, held, omega_plus = _pinocchio_candidates(robot, tr, i, struck, e)
        other = "tip" if struck == "heel" else "heel"
        scale = abs(ev.data["impulse_y"])
        if held == 2:    # both points stayed: flat (e = 0) or the struck point bounced
            assert ev.phase_after in ("flat", tr.phase[i])
            assert ev.data[f"{other}_impulse_x"] == pytest.approx(lam[0], abs=1e-9 * scale)
            assert ev.data[f"{other}_impulse_y"] == pytest.approx(lam[1], abs=1e-9 * scale)
            assert ev.data["impulse_y"] == pytest.approx(lam[2], rel=1e-9)
        else:            # the struck point alone; the other left
            assert ev.phase_after in ("flight", "heel" if struck == "heel" else "stance")
            assert ev.data[f"{other}_impulse_y"] == 0.0
            assert ev.data[f"{struck}_impulse_x"] == pytest.approx(lam[0], abs=1e-9 * scale)
            assert ev.data["impulse_y"] == pytest.approx(lam[1], rel=1e-9)
        # the rates just after (the next sample, at the same instant) are Pinocchio's
        assert tr.t[i + 1] == pytest.approx(ev.t, abs=1e-12)
        np.testing.assert_allclose(tr.omega[i + 1][1:] - tr.omega[i + 1][0],
                                   omega_plus[1:] - omega_plus[0],
                                   atol=1e-8 * (1 + np.abs(omega_plus).max()))


def test_no_impact_needs_a_pulling_ground(run):
    """The audit's case: paper's heel strike would have needed the pinned tip pulled down
    (by 1.21 mN s); solved over both points, the tip leaves instead and the foot pivots on
    its heel, rising at about 0.1 m/s; humanoid4's tip pushes, so its foot lands flat."""
    case, robot, tr = run
    assert not [v for v in tr.validity if v.kind in ("impact_pulls", "impact_friction")], \
        tr.validity_line
    first = next(e for e in tr.events if e.kind == "heel_strike")
    if robot.name == "paper" and case == "paper default":
        assert first.phase_after == "heel"
        i = int(np.searchsorted(tr.t, first.t)) + 1
        assert tr.phase[i] == "heel"
        # the tip rises at the speed the audit predicted for a free tip (93-124 mm/s)
        assert 0.090 < tr.foot_vel[i, 1] < 0.124
    if robot.name == "humanoid4":
        assert first.phase_after == "flat"
        assert first.data["tip_impulse_y"] > 0.0


def _traj_with(events):
    """A short run of ``paper`` standing (no impact), with these impact events instead."""
    tr = jumpbot.jump("paper", duration=0.05, require_progress=False)
    return dataclasses.replace(tr, events=tuple(events), validity=())


@pytest.mark.parametrize("kind,keys", [("touchdown", ("impulse_x", "impulse_y", None)),
                                       ("bounce", ("impulse_x", "impulse_y", None)),
                                       ("heel_strike", ("tip_impulse_x", "tip_impulse_y",
                                                        "impulse_y")),
                                       ("tip_strike", ("heel_impulse_x", "heel_impulse_y",
                                                       "impulse_y"))])
def test_impact_checks_sign_and_cone(kind, keys):
    x, y, heel = keys

    def ev(t, px, py, ph=0.0):
        return Event(t, kind, "flight", "stance", {x: px, y: py, **({heel: ph} if heel else {})})

    ok = ev(0.01, 0.4, 1.0)
    pulled = ev(0.02, 0.0, -0.003)
    sliding = ev(0.03, -0.9, 1.0)
    tr = _traj_with([ok, pulled, sliding])
    robot = jumpbot.load_robot("paper")
    found = {v.kind: v for v in validity.check(robot, tr, mu=0.8)}
    assert found["impact_pulls"] == Violation("impact_pulls", 1 / 3, 0.0, 0.003, "N s", 1)
    assert found["impact_friction"].impacts == 1
    assert found["impact_friction"].worst == pytest.approx(0.9 - 0.8)
    assert "1 impact (33.3 % of them), worst 0.003 N s" in found["impact_pulls"].describe()
    none = {v.kind for v in validity.check(robot, tr, mu=None)}
    assert "impact_friction" not in none and "impact_pulls" in none
    clean = {v.kind for v in validity.check(robot, _traj_with([ok]), mu=0.8)}
    assert not clean & {"impact_pulls", "impact_friction"}
    if heel:
        # the heel's normal impulse counts in the foot's cone, and a pulled heel is pulled
        held = {v.kind for v in validity.check(robot, _traj_with([ev(0.03, -0.9, 1.0, 0.5)]),
                                               mu=0.8)}
        assert not held & {"impact_pulls", "impact_friction"}
        pulled_heel = validity.check(robot, _traj_with([ev(0.03, 0.0, 1.0, -0.25)]), mu=0.8)
        assert [(v.kind, v.worst) for v in pulled_heel if v.kind.startswith("impact")] == \
            [("impact_pulls", 0.25)]


def test_the_sliding_loss_is_named_apart_from_joint_friction(run):
    """paper has no joint friction: what its slides lose is the ground's (1.2073e-3 J on the
    default jump, the issue's number), in ``loss_sliding``; the balance closes with it."""
    case, robot, tr = run
    assert tr.loss_sliding is not None
    if case == "paper default":
        assert "slide" in set(tr.phase)
        assert tr.loss_friction[-1] == 0.0
        assert tr.loss_sliding[-1] == pytest.approx(1.2073e-3, rel=1e-3)
    assert np.all(np.diff(tr.loss_sliding) >= -1e-15)
    scale = float(np.max(np.abs(tr.energy)) + np.abs(tr.work_servo).sum(axis=1).max())
    assert np.max(np.abs(tr.energy_balance)) <= 1e-6 * scale

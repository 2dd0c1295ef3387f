"""The jump family's lean (where the push-off keeps the COM along the foot) and heel_down
(the flight turns the foot for the touchdown): the geometry they promise, the touchdown
they make, and the landing rate they buy over issue 22's distribution (paper, two joints:
its push-off rolls onto the toe and leaves moving heelward)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.jump_design import JumpCandidate, SearchGrid, candidate_program
from jumpbot.kinematics import com_position
from jumpbot.landing_rate import landing_rate
from jumpbot.program_design import (check_heel_down, check_lean, com_height_reference,
                                    default_program, stand_posture, touchdown_tilt)
from jumpbot.robot_files import load_robot
from jumpbot.state import s_to_theta


def _com_along(robot, q):
    """The COM's distance along the flat foot from its tip, as a fraction of its length."""
    return com_position(robot, s_to_theta(np.r_[0.0, q]))[0] / robot.lengths[0]


@pytest.mark.parametrize("robot_name, crouch", [("paper", 0.5), ("humanoid4", 0.2)])
@pytest.mark.parametrize("lean", [0.3, 0.5, 0.7])
def test_the_push_off_keeps_the_com_at_its_lean_along_the_foot(robot_name, crouch, lean):
    robot = load_robot(robot_name)
    q0 = stand_posture(robot, 0.1, lean=lean)
    q1 = stand_posture(robot, crouch, lean=lean)
    assert _com_along(robot, q0) == pytest.approx(lean, abs=1e-6)
    assert _com_along(robot, q1) == pytest.approx(lean, abs=1e-6)
    h = [com_position(robot, s_to_theta(np.r_[0.0, q]))[1] for q in (q0, q1)]
    ref = com_height_reference(robot, [h[0], h[1], h[0]], [0.2, 0.1], lean=lean)
    along = [_com_along(robot, q) for q in ref.q_d]
    np.testing.assert_allclose(along, lean, atol=1e-5)


def test_the_default_lean_and_heel_down_are_the_default_program():
    a = default_program("paper").to_dict()
    b = default_program("paper", lean=0.5, heel_down=None).to_dict()
    assert json.dumps(a) == json.dumps(b)
    c = candidate_program("paper", JumpCandidate(crouch=0.32, lean=0.5, heel_down=None))
    assert json.dumps(c.to_dict()["stages"]) == json.dumps(
        candidate_program("paper", JumpCandidate(crouch=0.32)).to_dict()["stages"])


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.2, float("nan"), True, "0.3", None])
def test_bad_leans(bad):
    with pytest.raises(InputError, match="lean"):
        check_lean(bad)
    with pytest.raises(InputError, match="lean"):
        default_program("paper", lean=bad)


@pytest.mark.parametrize("bad", [0.6, -0.51, float("nan"), float("inf"), True, "0.03"])
def test_bad_heel_downs(bad):
    with pytest.raises(InputError, match="heel_down"):
        check_heel_down(bad)
    with pytest.raises(InputError, match="heel_down"):
        candidate_program("paper", JumpCandidate(crouch=0.32, heel_down=bad))


@pytest.mark.parametrize("kw", [{"lean": (0.0,)}, {"lean": (1.0,)}, {"lean": ()},
                                {"heel_down": ()}, {"heel_down": (0.9,)},
                                {"heel_down": ("hold",)}, {"heel_down": (float("nan"),)}])
def test_bad_grids(kw):
    with pytest.raises(InputError, match="search grid"):
        SearchGrid(**kw)


def test_the_grid_crosses_lean_and_heel_down():
    g = SearchGrid(crouch=(0.5,), extend=(1.0,), gains=((900.0, 60.0),), land_time=(0.3,),
                   land_stiffness=(0.25,), lean=(0.5, 0.3), heel_down=(None, 0.06))
    got = {(c.lean, c.heel_down) for c in g.candidates()}
    assert got == {(0.5, None), (0.5, 0.06), (0.3, None), (0.3, 0.06)}


def _touchdown(robot, program):
    """(kind of the first contact after the lift-off, the foot's tilt just before it, rad)."""
    traj = jumpbot.jump(robot, program, 0.6)
    kinds = [e.kind for e in traj.events]
    i = kinds.index("liftoff")
    first = next(e for e in traj.events[i + 1:] if e.kind in ("touchdown", "heel_strike"))
    return first.kind, touchdown_tilt(traj)


@pytest.mark.parametrize("crouch", [0.48, 0.64, 0.8])
def test_heel_down_is_the_foot_tilt_at_the_nominal_touchdown(crouch):
    """paper leaves tilted onto its toe (theta_1 = 0.06-0.18 rad at lift-off). Holding the
    ankle it comes down on the toe, still tilted (0.018-0.06 rad); with heel_down the
    flight's ankle brings the foot to that tilt, heel down, within 3 mrad (the sample before
    the contact), and the heel meets the ground first. A correction with its sign flipped
    ends far off the asked tilt at every squat; a first guess q_1 - theta_1 at two of the
    three (at 0.48 the corrections still bring it in)."""
    robot = load_robot("paper")
    base = dict(crouch=crouch, Kp=900.0, Kv=60.0, land_time=0.3, land_stiffness=0.25,
                lean=0.3)
    hold = _touchdown(robot, candidate_program(robot, JumpCandidate(**base)))
    assert hold[0] == "touchdown" and hold[1] > 0.015
    for heel_down in (0.0, 0.02, 0.04):
        kind, tilt = _touchdown(robot, candidate_program(
            robot, JumpCandidate(**base, heel_down=heel_down)))
        assert tilt == pytest.approx(-heel_down, abs=3e-3)
        if heel_down > 0:
            assert kind == "heel_strike"


def test_lean_and_heel_down_make_the_higher_jump_land_over_the_distribution():
    """Issue 22's distribution, 60 draws: the 0.8 squat with the default program's lean and
    a held ankle rises 16 mm and tips in nearly every draw (it leaves moving heelward at
    0.1 m/s and lands on its toe); leaning the push-off toward the toe (0.3) and coming down
    heel first (0.06 rad) lands the same squat (14 mm) in nearly all (measured on 1,000
    draws in docs/jump_design.md). Either part alone is not enough."""
    robot = load_robot("paper")
    base = dict(crouch=0.8, Kp=900.0, Kv=60.0, land_time=0.3, land_stiffness=0.25)
    rates = {}
    for key, kw in {"old": {}, "lean": {"lean": 0.3}, "heel": {"heel_down": 0.06},
                    "both": {"lean": 0.3, "heel_down": 0.06}}.items():
        p = candidate_program(robot, JumpCandidate(**base, **kw))
        rates[key] = landing_rate(robot, p, draws=60, seed=7, workers=2).rate
    assert rates["both"] >= 0.9, rates
    assert rates["old"] <= 0.2 and max(rates["lean"], rates["heel"]) <= 0.8, rates


def test_design_help_states_the_default_grid(capsys):
    """--jump's grid options say their defaults: the same values as SearchGrid()'s."""
    import re

    from .cli_run import run

    code, out, _ = run(capsys, "design", "--help")
    assert code == 0
    text = " ".join(out.split())
    g = SearchGrid()

    def said(flag):
        m = re.search(re.escape(flag) + r" \S+ --jump: .*?\(default ([^);]+)", text)
        assert m, flag
        return m.group(1).strip()

    def nums(v):
        return ",".join(f"{x:g}" for x in v)

    assert said("--crouch") == nums(g.crouch)
    assert said("--extend") == nums(g.extend)
    assert said("--gains") == ",".join(f"{a:g}:{b:g}" for a, b in g.gains)
    assert said("--land-time") == nums(g.land_time)
    assert said("--cop-margin") == nums(g.cop_margin)
    assert said("--land-stiffness") == nums(g.land_stiffness)
    assert said("--lean") == nums(g.lean)
    assert said("--heel-down") == ",".join("hold" if x is None else f"{x:g}"
                                           for x in g.heel_down)


def test_a_heel_first_landing_ends_the_flight_and_its_impulse_is_the_momentum_change():
    """The summary of a jump that comes down heel first: its flight ends at the heel strike,
    its peak ground impulse is that impact's, equal to the COM's momentum change across it
    (m dv, gravity adding nothing over an instant), and the joint impulse, which a heel
    strike does not log, is None, not 0."""
    from pathlib import Path

    robot = load_robot("paper")
    root = Path(__file__).resolve().parents[1]
    traj = jumpbot.jump(robot, jumpbot.load_program(root / "examples" / "programs"
                                                    / "paper_design.toml"), 0.6)
    lift = next(e for e in traj.events if e.kind == "liftoff")
    strike = next(e for e in traj.events if e.kind == "heel_strike")
    assert strike.phase_before == "flight"
    assert not any(e.kind == "touchdown" for e in traj.events)
    s = traj.summary
    assert s.touchdown_time == strike.t and s.flight_time == pytest.approx(strike.t - lift.t)
    k = int(np.searchsorted(traj.t, strike.t))          # the samples before and after it
    assert traj.t[k] == traj.t[k + 1] == strike.t
    dp = robot.masses.sum() * (traj.com_vel[k + 1] - traj.com_vel[k])
    assert s.peak_ground_impulse == pytest.approx(float(np.hypot(*dp)), rel=1e-9)
    assert s.peak_joint_impulse is None

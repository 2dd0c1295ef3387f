"""Issue 8: the default program makes a robot jump and land on its foot.

A landing, checked from the physics of the run rather than recorded numbers:

- the run reaches its duration (no terminal ``fell``, ``tipped`` or ``slip`` event);
- there was a real flight: a lift-off, then a touchdown after it;
- the run ends with the foot flat on the ground and the COM above the foot (its horizontal
  distance from the foot tip between 0 and the foot's length);
- the validity check finds no pulling ground and no centre of pressure off the foot.

Both land. paper's default program is the deepest of its squats that lands in its own
nominal simulation (jumpbot.jumps.lands, crouch 0.32, a 2.3 mm hop): the deeper ones ask
the knee for 1.4 to 1.7 times the MG995's no-load speed, the foot rolls onto its tip early
and the landing tips. The check below is this file's own, stricter than ``lands`` (it also
reads the validity check), and it sees the deepest squat's fall.
"""

from __future__ import annotations

import math

import jumpbot

TERMINAL = ("fell", "tipped", "slip", "impact_failed", "chatter")


def landing_problems(tr, robot: str) -> list[str]:
    """What keeps the run ``tr`` of jumpbot.jump(robot) from being a jump that lands on the
    foot (empty: it lands)."""
    problems = []
    status = tr.status
    if status != "duration reached":
        problems.append(f"status {status!r}")
    kinds = [e.kind for e in tr.events]
    ended = [k for k in kinds if k in TERMINAL]
    if ended:
        problems.append(f"terminal events {ended}")
    lift = [e.t for e in tr.events if e.kind == "liftoff"]
    land = [e.t for e in tr.events if e.kind == "touchdown" and lift and e.t > lift[0]]
    if not lift or not land:
        problems.append(f"no flight (lift-offs {lift}, touchdowns after them {land})")
    if tr.phase[-1] != "flat":
        problems.append(f"final phase {tr.phase[-1]!r}, not flat")
    foot = float(jumpbot.load_robot(robot).lengths[0])
    along = (tr.com_pos[-1, 0] - tr.foot_pos[-1, 0]) * math.cos(tr.theta[-1, 0])
    if not 0.0 <= along <= foot:
        problems.append(f"COM {along:.4g} m from the foot tip along the foot (foot {foot:g} m)")
    bad = [v.kind for v in tr.validity if v.kind in ("pulling_ground", "cop_outside_foot")]
    if bad:
        problems.append(tr.validity_line)
    return problems


def test_humanoid4_default_jump_lands():
    tr = jumpbot.jump("humanoid4")
    assert landing_problems(tr, "humanoid4") == []


def test_paper_default_jump_lands():
    tr = jumpbot.jump("paper")
    assert landing_problems(tr, "paper") == []


def test_the_check_sees_the_deepest_squats_fall():
    """The check itself: paper's deepest squat (land_check off) ends at its landing (the
    foot chatters at the ground: `chatter`),
    and the check reports it, for the reasons the run shows."""
    tr = jumpbot.jump("paper", jumpbot.default_program("paper", land_check=False))
    problems = landing_problems(tr, "paper")
    assert any("terminal events" in p for p in problems)
    assert any("status" in p for p in problems)


def test_land_check_picks_a_shallower_squat_for_paper_only():
    """humanoid4's deepest squat lands, so land_check leaves it; paper's does not, so the
    program with land_check is another (shallower) squat."""
    for name, same in (("humanoid4", True), ("paper", False)):
        a = jumpbot.default_program(name)
        b = jumpbot.default_program(name, land_check=False)
        assert (a.stages[0].reference.times[-1] == b.stages[0].reference.times[-1]) == same

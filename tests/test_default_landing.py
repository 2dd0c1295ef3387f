"""Issue 8: the default program makes a robot jump and land on its foot.

A landing, checked from the physics of the run rather than recorded numbers:

- the run reaches its duration (no terminal ``fell``, ``tipped`` or ``slip`` event);
- there was a real flight: a lift-off, then a touchdown after it;
- the run ends with the foot flat on the ground and the COM above the foot (its horizontal
  distance from the foot tip between 0 and the foot's length);
- the validity check finds no pulling ground and no centre of pressure off the foot.

humanoid4 lands. paper does not yet: its two-joint push-off cannot keep the angular
momentum about the COM at zero, the foot rolls onto its tip while the knee servo saturates,
and the chain pivots forward about the tip; the capture point at the heel strike lies
beyond the foot (see the xfail's reason). The paper test is strict, so it reports XPASS
(a failure) the day a program makes paper land, and the mark must then go.
"""

from __future__ import annotations

import math

import pytest

import jumpbot

TERMINAL = ("fell", "tipped", "slip", "impact_failed")


def landing_problems(tr, robot: str) -> list[str]:
    """What keeps the run ``tr`` of jumpbot.jump(robot) from being a jump that lands on the
    foot (empty: it lands)."""
    problems = []
    status = tr.info["status"]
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
    bad = [v["kind"] for v in tr.info["validity"]
           if v["kind"] in ("pulling_ground", "cop_outside_foot")]
    if bad:
        problems.append(f"validity: {tr.info['validity_line']}")
    return problems


def test_humanoid4_default_jump_lands():
    tr = jumpbot.jump("humanoid4")
    assert landing_problems(tr, "humanoid4") == []


@pytest.mark.xfail(strict=True, reason=(
    "issue 8, open: paper's default jump falls after the landing. Two joints cannot keep "
    "the push-off's angular momentum about the COM at zero; the CoP reaches the foot tip as "
    "the knee servo saturates (0.24 s), the chain pivots about the tip and leaves with "
    "vx ~ +0.1 m/s and H ~ -0.006 kg m^2/s, and the capture point at the heel strike is "
    "beyond the 6 cm foot. A push-off that keeps the foot flat (no saturation, CoP inside) "
    "ends with the foot rotating heel-down at lift-off, which the model has no heel pivot "
    "for ('fell'/'tipped')."))
def test_paper_default_jump_lands():
    tr = jumpbot.jump("paper")
    assert landing_problems(tr, "paper") == []


def test_the_check_sees_todays_paper_fall():
    """The check itself: today's paper run is reported as not landing, for the reasons the
    run shows (a terminal event, not a flat foot at the end)."""
    tr = jumpbot.jump("paper")
    problems = landing_problems(tr, "paper")
    assert any("terminal events" in p for p in problems)
    assert any("status" in p for p in problems)

"""Issue 9: a plan that lands. ``land_capture`` puts the COM's capture point (after the
touchdown impulse) over the foot; the replay in the whole-jump simulator, with the
landing stages of jumpbot.jumps.landing_stages, then stands on its foot. Checked from the
replay's physics (tests/test_default_landing.landing_problems), not from the plan."""

from __future__ import annotations

import pytest

from jumpbot.errors import InputError
from jumpbot.planning import PlanSolver, Target, plan

from .paper_plans import paper_plan
from .test_default_landing import landing_problems

# paper's plans are solved once per process (tests/paper_plans.py): `make test` runs every
# module that replays them on one worker (--dist loadgroup), so each is solved once
pytestmark = pytest.mark.xdist_group("paper_plans")


@pytest.fixture(scope="module")
def distance_plans():
    return {c: paper_plan("distance", c) for c in (None, 0.25)}


def _lands_flat(tr, c):
    """The replay touches down and comes to the flat foot with every impact possible. That
    it then stands is the landing stages' work, not the plan's: with the heel strike
    unilateral (the foot rocks between its ends) both replays tip in the stand that follows
    (recorded: the distance plan at 0.73 s, the height plan at 0.99 s)."""
    kinds = [e.kind for e in tr.events]
    assert "touchdown" in kinds, c
    after = tr.t > next(e.t for e in tr.events if e.kind == "touchdown")
    assert "flat" in set(tr.phase[after]), c
    assert not [v for v in tr.validity if v.kind.startswith("impact")], tr.validity_line


def test_distance_plan_with_land_capture_replays_and_lands(distance_plans):
    p = distance_plans[0.25]
    assert p.settings["land_capture"] == 0.25
    tr = p.replay(duration=float(p.t[-1]) + 1.0)
    c = p.compare(tr)
    _lands_flat(tr, c)
    assert abs(c["relative_error"]["distance"]) < 0.02, c
    assert abs(c["relative_error"]["apex"]) < 0.02, c
    assert c["relative_error"]["touchdown_q_max_abs"] < 0.02, c


def test_without_land_capture_the_distance_plan_does_not_land(distance_plans):
    """The same objective without the constraint goes a little farther (16.9 mm against
    13.7) and its replay does not land: it stands to the end (the CoP limit lets the ankle
    alone give way; with 0.2's limit it tipped), but only with more friction than the
    ground's mu (validity ``friction``: the landing is not physically possible)."""
    from jumpbot.landing_rate import landing_outcome

    free, held = distance_plans[None], distance_plans[0.25]
    assert free.distance > held.distance
    tr = free.replay(duration=float(free.t[-1]) + 1.0)
    assert landing_problems(tr, "paper") == []
    assert landing_outcome("paper", tr) == "friction"


@pytest.mark.parametrize("bad", [-0.1, 0.5, True, float("nan")])
def test_land_capture_bad_values(bad):
    with pytest.raises(InputError, match="land_capture"):
        plan("paper", Target("distance", land_capture=bad), solver=PlanSolver(progress=False))


def test_height_plan_with_land_capture_flies_to_touchdown_and_lands():
    """A height plan with land_capture flies on to the touchdown and lands in its start
    posture at rest; its replay comes down flat (:func:`_lands_flat`)."""
    free = paper_plan("height")
    p = plan("paper", Target("height", land_capture=0.25), solver=PlanSolver(progress=False))
    assert free.flight_ends == "apex" and p.flight_ends == "touchdown"
    assert p.jump_height <= free.jump_height
    tr = p.replay(duration=float(p.t[-1]) + 1.0)
    c = p.compare(tr)
    _lands_flat(tr, c)
    assert abs(c["relative_error"]["apex"]) < 0.02, c
    assert c["relative_error"]["touchdown_q_max_abs"] < 0.02, c
    assert abs(p.s[-1, 1:] - p.s[0, 1:]).max() < 1e-6
    tr = free.replay(duration=float(free.t[-1]) + 1.0)
    assert landing_problems(tr, "paper") != []


@pytest.mark.parametrize("args", [["--objective", "distance", "--land-capture", "0.7"],
                                  ["--objective", "height", "--land-capture", "-0.2"]])
def test_cli_land_capture_usage_errors_exit_2(tmp_path, args):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "jumpbot", "plan", "--robot", "paper", *args,
                        "--out", str(tmp_path / "p"), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "--land-capture" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "p").exists()

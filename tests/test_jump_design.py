"""The jump design's search and the controllers compared (jumpbot.jump_design): the family,
the choice, the bad inputs. Quick: tiny grids, few draws, short runs; the choice's logic on
made-up rates."""

from __future__ import annotations

import json

import numpy as np
import pytest

import jumpbot.jump_design as jd
from jumpbot.errors import InputError
from jumpbot.jump_design import (JumpCandidate, SearchGrid, candidate_program, check_actuated,
                                 check_target, compare_controllers, controller_programs,
                                 design_jump)
from jumpbot.landing_rate import LandingRate, PlantDistribution, wilson_interval
from jumpbot.program_design import COP_MARGIN, LAND_TIME, default_program, landing_stages
from jumpbot.robot_files import load_robot


def test_the_default_candidate_at_the_default_squat_is_the_default_program():
    d = default_program("paper")
    p = candidate_program("paper", JumpCandidate(crouch=0.4 * 0.8))
    a, b = p.to_dict(), d.to_dict()
    a.pop("name"), b.pop("name")
    assert json.dumps(a) == json.dumps(b)       # as text: NaN (a held joint) equals itself


def test_landing_stages_defaults_unchanged_and_parameters_used():
    robot = load_robot("paper")
    q = (0.1, 0.2)
    a = landing_stages(robot, q, q)
    assert a == landing_stages(robot, q, q, LAND_TIME, COP_MARGIN)
    b = landing_stages(robot, q, q, 0.3, 0.2)
    assert b[0].reference.duration == 0.3 and b[1].cop_margin == pytest.approx(
        0.2 * robot.lengths[0])
    for bad in ({"land_time": 0.0}, {"cop_margin": 0.5}, {"land_time": True}):
        with pytest.raises(InputError):
            landing_stages(robot, q, q, **bad)


def test_candidate_parameters_reach_the_program():
    c = JumpCandidate(crouch=0.32, extend=0.7, Kp=900.0, Kv=60.0, land_time=0.3,
                      cop_margin=0.2)
    p, d = candidate_program("paper", c), default_program("paper")
    assert p.controller.Kp == 900.0 and p.controller.Kv == 60.0
    t, td = np.asarray(p.stages[0].reference.times), np.asarray(d.stages[0].reference.times)
    half = len(t) // 2
    assert t[half] == pytest.approx(td[half])                      # same squat time
    assert t[-1] - t[half] == pytest.approx(0.7 * (td[-1] - td[half]))
    assert p.stages[3].reference.duration == 0.3


def test_land_stiffness_softens_the_joints_beyond_the_ankle_on_the_toe():
    """land_stiffness f: the toe-landing stage's K_p is (K_p, f K_p, ...) and its K_v
    (K_v, sqrt(f) K_v, ...), the same damping ratio; the compared controllers keep the
    ratio (PD's torque gains too), but for the hybrid law, whose stages share one setting."""
    c = JumpCandidate(crouch=0.32, Kp=900.0, Kv=60.0, land_stiffness=0.25)
    p = candidate_program("paper", c)
    toe = p.stages[3]
    assert toe.name == "toe landing"
    assert toe.controller.Kp == [900.0, 225.0] and toe.controller.Kv == [60.0, 30.0]
    assert all(st.controller is None for k, st in enumerate(p.stages) if k != 3)
    progs = controller_programs(load_robot("paper"), p)
    ct = progs["computed_torque"].stages[3].controller
    assert ct.Kp == [900.0, 225.0] and ct.Kv == [60.0, 30.0]
    pd, base = progs["pd"].stages[3].controller, progs["pd"].controller
    np.testing.assert_allclose(pd.Kp, np.asarray(base.Kp) * [1.0, 0.25])
    np.testing.assert_allclose(pd.Kv, np.asarray(base.Kv) * [1.0, 0.5])
    assert all(st.controller is None for st in progs["hybrid"].stages)
    # the file form keeps it, and 1 is the default program's toe landing
    assert type(p).from_dict(p.to_dict()).stages[3].controller.Kp == [900.0, 225.0]
    assert candidate_program("paper", JumpCandidate(crouch=0.32)).stages[3].controller is None


@pytest.mark.parametrize("t", [0.0, 1.5, -0.1, True, "0.9", float("nan")])
def test_bad_targets(t):
    with pytest.raises(InputError, match="target"):
        check_target(t)


def test_a_robot_without_actuators_is_refused():
    with pytest.raises(InputError, match="no actuator"):
        check_actuated(load_robot("humanoid4"))
    with pytest.raises(InputError, match="no actuator"):
        design_jump("humanoid4", draws=2, search_draws=2)


@pytest.mark.parametrize("kw", [{"crouch": ()}, {"crouch": (1.5,)}, {"extend": (0.0,)},
                                {"gains": ((400.0,),)}, {"gains": ((400.0, -1.0),)},
                                {"land_time": (True,)}, {"cop_margin": (0.6,)},
                                {"land_stiffness": (0.0,)}, {"land_stiffness": (1.5,)}])
def test_bad_grids(kw):
    with pytest.raises(InputError, match="search grid"):
        SearchGrid(**kw)


@pytest.mark.parametrize("kw", [{"draws": 0}, {"search_draws": 0}, {"validate": 0},
                                {"target": 0.0}, {"distribution": "mass"}])
def test_bad_design_inputs(kw):
    with pytest.raises(InputError):
        design_jump("paper", **kw)


def _rate(rate, n=10):
    k = int(round(rate * n))
    return LandingRate(rate=k / n, interval=wilson_interval(k, n), lands=k, draws=n,
                       counts={"lands": k, "tipped": n - k}, rise=np.full(n, 0.01),
                       apex=np.full(n, 0.16), table=None, wall_time_s=0.0, seed=0,
                       distribution=PlantDistribution())


def _made_up(monkeypatch, made):
    """Candidates by squat depth with made-up rates and nominal rises, ``made[crouch] =
    (rate, rise m[, nominal outcome])`` (read when each candidate runs; the outcome
    "lands" unless given); returns their grid."""
    monkeypatch.setattr(jd, "_nominal", lambda robot, program, duration: (
        None, made[program.crouch][1], 0.16, (made[program.crouch] + ("lands",))[2]))
    monkeypatch.setattr(jd, "candidate_program", lambda robot, c: type(
        "P", (), {"crouch": c.crouch})())
    monkeypatch.setattr(jd, "landing_rate", lambda robot, program, *a, **k: _rate(
        made[program.crouch][0]))
    return SearchGrid(crouch=tuple(made), extend=(1.0,), gains=((400.0, 40.0),),
                      land_time=(0.6,), cop_margin=(0.02,), land_stiffness=(1.0,),
                      lean=(0.5,), heel_down=(None,))


def test_the_choice_is_the_highest_jump_that_reaches_the_target(monkeypatch):
    # made-up rates and rises per candidate: crouch -> (rate, nominal rise m)
    made = {0.2: (1.0, 0.002), 0.32: (0.9, 0.010), 0.48: (1.0, 0.008), 0.8: (0.0, 0.02)}
    grid = _made_up(monkeypatch, made)
    d = design_jump("paper", target=0.95, draws=10, search_draws=10, validate=4, grid=grid)
    assert d.reached and d.candidate.crouch == 0.48 and d.nominal_rise == 0.008
    assert len(d.frontier) == 8 and d.frontier["validated"].sum() == 4
    # none reaches 100 % but the two at 1.0: the target 1.0 keeps them; at none, the best rate
    made[0.2] = made[0.48] = (0.5, 0.002)
    d = design_jump("paper", target=0.95, draws=10, search_draws=10, validate=4, grid=grid)
    assert not d.reached and d.candidate.crouch == 0.32 and "no candidate" in d.answer()


def test_a_hop_without_a_rise_is_not_chosen(monkeypatch):
    """min_rise: a candidate rising less on the nominal plant is screened but neither
    validated nor chosen (paper's crouch 0.2 at K_p = 900 lands in 98.4 % of the draws at a
    rise of 0.00 mm); with none rising so much, every candidate is eligible."""
    made = {0.2: (1.0, 0.0), 0.32: (0.8, 0.0047), 0.48: (0.1, 0.0087)}
    grid = _made_up(monkeypatch, made)
    kw = dict(target=0.95, draws=10, search_draws=10, validate=1, grid=grid)
    d = design_jump("paper", **kw)
    assert not d.reached and d.candidate.crouch == 0.32       # the best rate that rises
    # validate=1 and it misses the target: one more (the next rate), and no further
    assert list(d.frontier["validated"]) == [False, False, False, True, True]
    assert design_jump("paper", min_rise=0.0, **kw).candidate.crouch == 0.2
    lines = []
    d = design_jump("paper", min_rise=0.05, log=lines.append, **kw)
    assert d.candidate.crouch == 0.2 and any("all are eligible" in s for s in lines)
    for bad in (-0.001, float("nan"), True):
        with pytest.raises(InputError, match="min_rise"):
            design_jump("paper", min_rise=bad, **kw)


def test_a_tiny_real_design_and_its_comparison():
    grid = SearchGrid(crouch=(0.32,), extend=(1.0,), gains=((400.0, 40.0),),
                      land_time=(0.6,), cop_margin=(0.05, 0.2), land_stiffness=(1.0,),
                      lean=(0.5,), heel_down=(None,))
    lines = []
    d = design_jump("paper", draws=3, search_draws=2, validate=1, duration=0.6, grid=grid,
                    log=lines.append)
    assert len(lines) == 3 and d.validation.draws == 3 and d.validation.seed == 1
    assert set(d.frontier["seed"]) == {0, 1}
    c = compare_controllers("paper", d.program, draws=3, seed=1, duration=0.6)
    assert list(c["controller"]) == ["computed_torque", "hybrid", "pd"]
    assert c.loc[0, "nominal_apex_error_m"] == 0.0
    assert set(c.columns) >= {"landing_rate", "rate_low", "rate_high", "apex_error_median_m",
                              "outcomes"}


def test_pd_gets_the_push_offs_feedforward():
    from jumpbot.control.base import JointSpaceModel

    robot = load_robot("paper")
    progs = controller_programs(robot, default_program(robot))
    pd = progs["pd"]
    assert pd.settings(0).name == "pd" and progs["hybrid"].settings(4).name == "hybrid"
    ref = pd.stages[0].reference
    assert ref.tau_ff is not None
    q0 = np.asarray(ref.q_d)[0]      # at rest at the start: the feed-forward is the gravity
    assert np.asarray(ref.tau_ff)[0] == pytest.approx(
        JointSpaceModel(robot, "flat").gravity(q0), rel=1e-9)


def test_the_frontier_figure_takes_a_rate_of_zero():
    # a validated rate of 0: its interval starts at 0 exactly, the error bar is not negative
    import pandas as pd

    from jumpbot.jump_design import FRONTIER_COLUMNS, JumpDesign, frontier_figure

    rows = [dict.fromkeys(FRONTIER_COLUMNS, 0.0) for _ in range(2)]
    for r, val in zip(rows, (False, True)):
        lo, hi = wilson_interval(0, 1000)
        r.update(candidate=0, validated=val, draws=1000, landing_rate=0.0, rate_low=lo,
                 rate_high=hi, nominal_rise_m=0.01)
    d = JumpDesign(frontier=pd.DataFrame(rows), chosen=0, candidate=JumpCandidate(),
                   program=None, validation=_rate(0.0), reached=False, target=0.95,
                   nominal_rise=0.01, wall_time_s=0.0)
    frontier_figure(d).savefig(__import__("io").BytesIO(), format="png")


def test_a_jump_that_fails_on_its_own_model_is_not_chosen_while_one_lands(monkeypatch):
    """The best screening rate and the highest rise, but its nominal run leaves the friction
    cone: the candidate that lands on the nominal plant is validated and chosen instead;
    when none lands nominally, all are ranked as before."""
    made = {0.2: (1.0, 0.02, "friction"), 0.32: (0.8, 0.01), 0.48: (0.6, 0.015)}
    grid = _made_up(monkeypatch, made)
    d = design_jump("paper", draws=10, search_draws=10, validate=1, grid=grid)
    assert d.candidate.crouch == 0.32
    made = {0.2: (1.0, 0.02, "friction"), 0.32: (0.8, 0.01, "tipped")}
    d = design_jump("paper", draws=10, search_draws=10, validate=1, grid=_made_up(
        monkeypatch, made))
    assert d.candidate.crouch == 0.2


def test_a_screening_that_cannot_tell_it_from_the_target_is_validated():
    """94 of 100 screening draws (interval 87.5-97.2 %) may be a 95 % jump: it is validated
    ahead of a lower jump that screened at 97; 90 of 100 (82.6-94.5 %) is not."""
    def r(k, n=100):
        return _rate(k / n, n)

    screenings = [(r(97), 0.0667), (r(94), 0.080), (r(90), 0.090), (r(99), 0.010),
                  (r(94), float("nan"))]
    assert jd.screening_order(screenings, 0.95) == [1, 0, 3, 4, 2]
    # at a target of 0.98 only 97 and 99 of 100 may reach it
    assert jd.screening_order(screenings, 0.98) == [0, 3, 1, 4, 2]


def _screened_and_validated(monkeypatch, made):
    """Like _made_up, with ``made[crouch] = (screening rate, validated rate, rise m)``: the
    screening's 100 draws and the validation's 1,000 give the two rates."""
    monkeypatch.setattr(jd, "_nominal", lambda robot, program, duration: (
        None, made[program.crouch][2], 0.16, "lands"))
    monkeypatch.setattr(jd, "candidate_program", lambda robot, c: type(
        "P", (), {"crouch": c.crouch})())
    monkeypatch.setattr(jd, "landing_rate", lambda robot, program, distribution, n, *a, **k:
                        _rate(made[program.crouch][0 if n == 100 else 1], n))
    return SearchGrid(crouch=tuple(made), extend=(1.0,), gains=((400.0, 40.0),),
                      land_time=(0.6,), cop_margin=(0.02,), land_stiffness=(1.0,),
                      lean=(0.5,), heel_down=(None,))


def test_the_tallest_jump_that_may_reach_is_validated_first(monkeypatch):
    """humanoid4_actuated's second design run, made up: the 80 mm jump screened at 94 of 100
    and validates at 95.5 % of 1,000; the 66.7 mm one screened at 97."""
    made = {0.9: (0.94, 0.955, 0.080), 0.32: (0.97, 0.973, 0.0667), 0.64: (0.90, 0.99, 0.060)}
    kw = dict(draws=1000, search_draws=100, validate=1)
    d = design_jump("paper", grid=_screened_and_validated(monkeypatch, made), **kw)
    assert d.reached and d.candidate.crouch == 0.9 and d.frontier["validated"].sum() == 1
    # it misses at 1,000: the next that may reach is validated and chosen
    made[0.9] = (0.94, 0.93, 0.080)
    d = design_jump("paper", grid=_screened_and_validated(monkeypatch, made), **kw)
    assert d.reached and d.candidate.crouch == 0.32 and d.frontier["validated"].sum() == 2
    # both miss: validate more once, no further; the answer is the best rate, not reached
    made[0.32] = (0.97, 0.94, 0.0667)
    d = design_jump("paper", grid=_screened_and_validated(monkeypatch, made), **kw)
    assert not d.reached and d.candidate.crouch == 0.32 and d.frontier["validated"].sum() == 2

"""The landing rate over a distribution (jumpbot.landing_rate): the Wilson interval, the
draws, the outcome classifier and its criteria, the bad inputs. Quick: few draws, short runs,
fake trajectories for the classifier."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from jumpbot.errors import InputError, SimulationError
from jumpbot.landing_rate import (LANDS, PlantDistribution, Z95, draws, flight_rise,
                                  landing_outcome, landing_rate, parse_distribution,
                                  wilson_interval)
from jumpbot.program_design import default_program, landing_failure
from jumpbot.sim.trajectory import Event, Violation


def _wilson_closed_form(k, n, z=Z95):
    """The Wilson bounds in the other closed form: (2k + z^2 -+ z sqrt(z^2 + 4k(n-k)/n)) /
    (2 (n + z^2))."""
    root = z * math.sqrt(z * z + 4 * k * (n - k) / n)
    return ((2 * k + z * z - root) / (2 * (n + z * z)),
            (2 * k + z * z + root) / (2 * (n + z * z)))


@pytest.mark.parametrize("k, n", [(17, 120), (950, 1000)])
def test_wilson_interval_matches_the_closed_form(k, n):
    lo, hi = wilson_interval(k, n)
    assert (lo, hi) == pytest.approx(_wilson_closed_form(k, n), rel=1e-12)
    assert lo < k / n < hi


def test_wilson_interval_known_values_and_limits():
    # 950 of 1000: 93.47-96.19 %
    lo, hi = wilson_interval(950, 1000)
    assert round(lo, 4) == 0.9347 and round(hi, 4) == 0.9619
    z2 = Z95 ** 2
    for n in (1, 10, 1000):
        assert wilson_interval(0, n) == pytest.approx((0.0, z2 / (n + z2)), rel=1e-12)
        assert wilson_interval(n, n) == pytest.approx((n / (n + z2), 1.0), rel=1e-12)
    with pytest.raises(InputError, match="successes"):
        wilson_interval(11, 10)


def test_draws_are_reproducible_by_seed_and_inside_their_ranges():
    d = PlantDistribution.for_robot("paper")
    a, b = draws("paper", d, 40, seed=3), draws("paper", d, 40, seed=3)
    assert [x.row() for x in a] == [x.row() for x in b]
    assert [x.row() for x in draws("paper", d, 10, seed=3)] == [x.row() for x in a[:10]]
    assert [x.row() for x in draws("paper", d, 40, seed=4)] != [x.row() for x in a]
    for x in a:
        u = x.uncertainty
        assert all(0.8 <= f <= 1.2 for f in u.mass + u.inertia) and len(u.mass) == 3
        assert all(0.9 <= f <= 1.1 for f in u.stall_torque + u.no_load_speed)
        assert 0.0 <= u.payload <= 0.020 and u.payload_at == 1.0
        assert 0.0 <= x.ground.restitution <= 0.3 and 0.5 <= x.ground.mu <= 1.0
        assert len(x.start_offset) == 2 and max(map(abs, x.start_offset)) <= 0.02
    # independent per link: the links' factors differ
    assert len(set(a[0].uncertainty.mass)) == 3


def test_distribution_for_each_robot():
    assert PlantDistribution.for_robot("paper").payload == (0.0, 0.020)
    assert PlantDistribution.for_robot("humanoid4").payload == (0.0, 5.0)
    assert PlantDistribution().restitution == (0.0, 0.3)
    assert parse_distribution("mu=0.6:0.7,start_angle=0", "paper").mu == (0.6, 0.7)


@pytest.mark.parametrize("kw, words", [
    ({"mass": (1.2, 0.8)}, "mass.*empty range"),
    ({"inertia": (0.0, 1.2)}, "inertia.*> 0"),
    ({"stall_torque": (-1.0, 1.0)}, "stall_torque.*> 0"),
    ({"mu": (-0.1, 1.0)}, "mu.*>= 0"),
    ({"restitution": (0.0, 1.5)}, "restitution.*\\[0, 1\\]"),
    ({"restitution": (-0.1, 0.2)}, "restitution"),
    ({"payload": (-0.01, 0.02)}, "payload.*>= 0"),
    ({"start_angle": -0.01}, "start_angle.*>= 0"),
    ({"start_angle": True}, "start_angle"),
    ({"mass": (True, 1.2)}, "mass.*numbers"),
    ({"mass": ("a", 1.2)}, "mass.*numbers"),
    ({"mass": 1.0}, "mass.*pair"),
    ({"mu": (0.5, math.inf)}, "mu.*finite"),
])
def test_bad_distributions_are_one_line_errors(kw, words):
    with pytest.raises(InputError, match=words) as exc:
        PlantDistribution(**kw)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("text", ["mass=1", "mass=a:b", "nope=1:2", "mass=1:2,mass=1:2",
                                  "start_angle=1:2", "mu=-1:1"])
def test_bad_distribution_text(text):
    with pytest.raises(InputError):
        parse_distribution(text, "paper")


# ---- the classifier, on made-up runs --------------------------------------------------

def _ev(kind, t, **data):
    return Event(t=t, kind=kind, phase_before="", phase_after="", data=data)


FLIGHT = (_ev("liftoff", 0.1, com_y=0.15), _ev("apex", 0.12, com_y=0.16),
          _ev("touchdown", 0.2), _ev("heel_strike", 0.21))


def _fake(status="duration reached", events=FLIGHT, last_phase="flat", com_x=0.02,
          validity=()):
    return SimpleNamespace(status=status, events=events, phase=np.array(["flat", last_phase]),
                           com_pos=np.array([[0.02, 0.15], [com_x, 0.15]]),
                           foot_pos=np.zeros((2, 2)), theta=np.zeros((2, 3)),
                           validity=tuple(validity))


def _v(kind):
    return Violation(kind, 0.1, 0.0, 1e-3, "N s")


@pytest.mark.parametrize("traj, outcome", [
    (_fake(), LANDS),
    (_fake(validity=[_v("servo_saturated")]), LANDS),     # not physics
    (_fake(validity=[_v("impact_pulls"), _v("servo_saturated")]), "impact_pulls"),
    (_fake(validity=[_v("joint_limits"), _v("impact_pulls")]), "impact_pulls, joint_limits"),
    (_fake(status="ended: tipped at t = 0.5 s", events=FLIGHT + (_ev("tipped", 0.5),)),
     "tipped"),
    (_fake(status="ended: fell at t = 0.5 s", events=FLIGHT + (_ev("fell", 0.5),)), "fell"),
    (_fake(events=(_ev("roll", 0.1),)), "no flight"),
    (_fake(events=FLIGHT[:2], last_phase="flight"), "no touchdown"),
    # a landing that comes heel first: its heel strike from flight is the touchdown
    (_fake(events=FLIGHT[:2] + (Event(0.2, "heel_strike", "flight", "heel", {}),)), LANDS),
    (_fake(events=FLIGHT[:2] + (Event(0.2, "heel_strike", "stance", "heel", {}),)),
     "no touchdown"),
    (_fake(last_phase="stance"), "not flat at the end"),
    (_fake(com_x=0.5), "COM off the foot"),
    (_fake(com_x=-0.001), "COM off the foot"),
])
def test_landing_outcome_names_each_reason(traj, outcome):
    assert landing_outcome("paper", traj) == outcome


def test_the_motion_criteria_are_those_of_lands():
    # lands() is landing_failure() of a run: one definition of the motion's criteria
    assert landing_failure(SimpleNamespace(lengths=np.array([0.06])), _fake()) is None
    assert landing_failure(SimpleNamespace(lengths=np.array([0.06])),
                           _fake(last_phase="stance")) == "not flat at the end"


def test_flight_rise_is_the_apex_above_the_liftoff():
    assert flight_rise(_fake()) == pytest.approx(0.01)
    assert math.isnan(flight_rise(_fake(events=())))
    # a flight that lands before an apex rose 0
    assert flight_rise(_fake(events=(FLIGHT[0], FLIGHT[2]))) == 0.0


# ---- real runs --------------------------------------------------------------------------

def test_a_real_run_that_tips_one_that_chatters_and_one_that_never_lifts_off():
    from jumpbot.jumps import jump
    from jumpbot.options import Actuation, Ground
    from jumpbot.uncertainty import Uncertainty

    p = default_program("paper")
    # on ice the flat foot slides and tips over its heel (the run's terminal event)
    tipped = jump("paper", p, ground=Ground(mu=0.05))
    assert tipped.events[-1].kind == "tipped"
    assert landing_outcome("paper", tipped) == "tipped"
    # lighter and bouncier: the sliding flat foot rolls onto its sliding heel, whose ground
    # would then pull while in flight the heel would fall into it (no contact set holds;
    # a sliding heel does not graze). With the masses x 1.1 the heel comes to rest first,
    # grazes and the robot falls.
    chatter = jump("paper", p, ground=Ground(restitution=0.3, mu=0.7),
                   actuation=Actuation(uncertainty=Uncertainty(mass=0.9)))
    assert chatter.events[-1].kind == "chatter"
    assert landing_outcome("paper", chatter) == "chatter"
    # a run that ends in its push-off (lift-off is at 0.16 s)
    short = jump("paper", p, 0.1, require_progress=False)
    assert landing_outcome("paper", short) == "no flight"


def test_landing_rate_counts_every_draw_and_an_error_is_a_failed_draw(monkeypatch):
    import jumpbot.jumps as jumps

    p = default_program("paper")
    real = jumps.jump_many

    def some_fail(robot, runs, workers=2, **common):
        out = real(robot, runs, workers=workers, **common)
        fail = {0: "step size collapsed",
                1: "jump of 'paper' failed at t = 0.505 s: event limit reached (1000 events)",
                2: "jump of 'paper' failed at t = 0.2 s: event limit reached (1000 events)"}
        return [SimulationError(fail[k]) if k in fail else r for k, r in enumerate(out)]

    monkeypatch.setattr(jumps, "jump_many", some_fail)
    r = landing_rate("paper", p, draws=5, seed=2, workers=2, duration=0.6)
    assert r.draws == 5 and sum(r.counts.values()) == 5 and len(r.table) == 5
    assert r.table["outcome"].iloc[0].startswith("error: step size collapsed")
    # draws that fail the same way at different times count together
    assert r.counts["error: event limit reached (1000 events)"] == 2
    assert math.isnan(r.rise[0])
    assert r.rate == r.lands / 5 and r.interval == wilson_interval(r.lands, 5)
    assert set(r.table.columns) >= {"draw", "outcome", "rise_m", "mass_1", "mu"}


@pytest.mark.parametrize("kw", [{"draws": 0}, {"workers": 0}, {"seed": -1},
                                {"draws": True}, {"distribution": "x"}])
def test_landing_rate_bad_inputs(kw):
    p = default_program("paper")
    with pytest.raises(InputError):
        landing_rate("paper", p, **kw)

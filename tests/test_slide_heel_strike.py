"""The heel striking while the tip slides (issue 22): a two-point impact, no longer ``fell``.

paper's toe landing slides when the tip comes down with the flight's horizontal speed and
the ground's mu is low; the foot, nearly flat, brings its heel down while the tip still
slides. Until 0.3 that ended the run (``fell``: a heel strike was an impact only from
stance or flight); 12 % of issue 22's draws of paper ended so. Now it is the two-point
impact of ``kernels/jump.py`` ``_two_point``: both points held when neither normal impulse
is negative (the sliding tip stopped by the impact), else the heel alone and the tip
leaves.

Checked here on the quantities the kernel does not log for itself: the COM's momentum
jump equals the logged impulses, the angular momentum about the heel is conserved when the
heel alone takes the impulse (the tip leaves), and the heel's normal velocity is reversed
and scaled by e (0 below the Zeno speed).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import jumpbot
from jumpbot.options import ZENO_SPEED, Ground

# (mu, e): each of these nominal jumps of paper slides on its tip at the touchdown and
# strikes its heel while sliding (recorded: at 0.214-0.216 s)
CASES = [(0.3, 0.0), (0.4, 0.1), (0.5, 0.2), (0.6, 0.3)]


def _strikes(tr):
    return [e for e in tr.events if e.kind == "heel_strike" and e.phase_before == "slide"]


def _around(tr, t):
    """(before, after): the two samples the trajectory holds at an event's time."""
    k = int(np.searchsorted(tr.t, t, side="right")) - 1
    assert tr.t[k] == t and tr.t[k - 1] == t
    return k - 1, k


def _heel(tr, k, robot):
    th = tr.theta[k, 0]
    return tr.foot_pos[k] + robot.lengths[0] * np.array([math.cos(th), math.sin(th)])


@pytest.mark.parametrize("mu,e", CASES)
def test_a_heel_strike_while_the_tip_slides_is_an_impact(mu, e):
    robot = jumpbot.load_robot("paper")
    tr = jumpbot.jump(robot, ground=Ground(mu=mu, restitution=e))
    hs = _strikes(tr)
    assert hs, [ev.kind for ev in tr.events]
    # the strikes are impacts, not the end (a fall comes, if at all, after them: with
    # mu 0.6, e 0.3 the flat foot rolls onto its heel at 0.71 s and the robot falls over it)
    assert all(ev.t > hs[-1].t for ev in tr.events if ev.kind == "fell")
    M = robot.total_mass
    for ev in hs:
        d = ev.data
        b, a = _around(tr, ev.t)
        assert d["impulse_y"] > 0.0 and d["tip_impulse_y"] >= 0.0 and d["energy_lost"] >= 0.0
        # the COM's momentum jumps by the ground's impulses at the two points
        dp = M * (tr.com_vel[a] - tr.com_vel[b])
        J = np.array([d["heel_impulse_x"] + d["tip_impulse_x"],
                      d["impulse_y"] + d["tip_impulse_y"]])
        np.testing.assert_allclose(dp, J, rtol=0, atol=1e-9 * np.abs(J).max())
        # Newton's restitution at the heel
        vb = d["heel_vy_before"]
        ee = e if e * abs(vb) > ZENO_SPEED else 0.0
        assert vb < 0.0
        assert abs(d["heel_vy_after"] - (-ee * vb)) <= 1e-9 * abs(vb)
        if ev.phase_after in ("flight", "heel"):
            # the heel alone: the tip left, and the angular momentum about the heel (where
            # the whole impulse acts) is what it was
            assert d["tip_impulse_x"] == 0.0 and d["tip_impulse_y"] == 0.0
            L = []
            for k in (b, a):
                r = tr.com_pos[k] - _heel(tr, k, robot)
                v = tr.com_vel[k]
                L.append(tr.angular_momentum_com[k] + M * (r[0] * v[1] - r[1] * v[0]))
            assert abs(L[1] - L[0]) <= 1e-9 * max(abs(L[0]), abs(tr.angular_momentum_com[b]))
        if ev.phase_after == "flat":   # both held: the slid tip stopped
            np.testing.assert_allclose(tr.foot_vel[a], 0.0, atol=1e-12)
    # no impact of the run needs a pulling ground
    assert "impact_pulls" not in {v.kind for v in tr.validity}


@pytest.mark.parametrize("mu,e", CASES)
def test_a_sliding_touchdown_puts_the_tip_on_the_ground(mu, e):
    """The touchdown fires GROUND_SKIN (1e-10 m) below the ground; a stance's pinned tip is
    put on it, and so is a sliding one: it slid at -1e-10 m, and the flight after its
    lift-off started with the touchdown guard at 0 and missed the tip sinking 0.1-0.5 um
    into the ground (``below_ground`` in 2.8 % of paper's draws)."""
    robot = jumpbot.load_robot("paper")
    tr = jumpbot.jump(robot, ground=Ground(mu=mu, restitution=e))
    slides = [ev for ev in tr.events if ev.kind == "touchdown" and ev.phase_after == "slide"]
    assert slides
    for ev in slides:
        _, a = _around(tr, ev.t)
        assert abs(tr.foot_pos[a, 1]) <= 1e-15    # on the ground to round-off, not -1e-10
    slid = tr.phase == "slide"
    assert np.all(np.abs(tr.foot_pos[slid, 1]) <= 1e-12)


# (mu, e): nominal jumps of paper whose heel, struck while the tip slides or from flight,
# slides on under the foot (HEEL_SLIDE; recorded: 8, 13 and 5 heel slides)
HEEL_SLIDES = [(0.1, 0.2), (0.15, 0.2), (0.2, 0.2)]


@pytest.mark.parametrize("mu,e", HEEL_SLIDES)
def test_a_sliding_heel_stays_on_the_ground_with_coulomb_friction(mu, e):
    """The foot on its heel alone, the heel sliding (the heel phase's slide; until 0.3 the
    run ended ``slip`` there): the heel on the ground, F_x = -+mu F_y against its sliding,
    and the energy balance closed with the ground's sliding loss at the heel."""
    robot = jumpbot.load_robot("paper")
    tr = jumpbot.jump(robot, ground=Ground(mu=mu, restitution=e))
    assert "slip" not in [ev.kind for ev in tr.events]
    assert any(ev.kind == "slide" and ev.phase_before == "heel" for ev in tr.events)
    on_heel = tr.phase == "heel"
    th, om = tr.theta[:, 0], tr.omega[:, 0]
    l1 = robot.lengths[0]
    heel_y = tr.foot_pos[:, 1] + l1 * np.sin(th)
    heel_vx = tr.foot_vel[:, 0] - l1 * np.sin(th) * om
    # on the ground, not where its strike's guard found it (GROUND_SKIN, 1e-10 m, below)
    assert np.max(np.abs(heel_y[on_heel])) <= 1e-12
    Fx, Fy = tr.ground_force[:, 0], tr.ground_force[:, 1]
    sliding = on_heel & (np.abs(heel_vx) > 1e-6) & (Fy > 1e-9 * np.abs(Fy).max())
    assert sliding.sum() >= 3
    np.testing.assert_allclose(np.abs(Fx[sliding]), mu * Fy[sliding], rtol=1e-12)
    assert np.all(Fx[sliding] * heel_vx[sliding] < 0.0)
    assert tr.loss_sliding[-1] > 0.0
    bal = tr.energy_balance
    E = tr.energy + tr.stop_energy
    scale = float(np.max(np.abs(E)) + np.max(np.sum(np.abs(tr.work_servo), axis=1)))
    assert np.max(np.abs(bal)) <= 1e-6 * scale, (np.max(np.abs(bal)), scale)
    assert "friction" not in {v.kind for v in tr.validity}


def _humanoid_design():
    """humanoid4_actuated and its designed jump program (examples/)."""
    from pathlib import Path

    from jumpbot.programs import load_program

    root = Path(__file__).resolve().parents[1]
    return (jumpbot.load_robot(root / "examples/robots/humanoid4_actuated.toml"),
            load_program(root / "examples/programs/humanoid4_actuated_design.toml"))


def _humanoid_draw(k, seed, solver=None):
    """(robot, draw, trajectory): humanoid4_actuated's designed jump on draw ``k`` of
    ``seed`` (issue 22's distribution), 1.5 s from its start posture."""
    from jumpbot.jumps import jump
    from jumpbot.landing_rate import draws, start_posture
    from jumpbot.options import Actuation
    from jumpbot.state import FlatState

    robot, prog = _humanoid_design()
    d = draws(robot, n=k + 1, seed=seed)[k]
    tr = jump(robot, program=prog, ground=d.ground,
              actuation=Actuation(uncertainty=d.uncertainty), duration=1.5,
              start=FlatState(start_posture(robot, prog) + np.asarray(d.start_offset),
                              np.zeros(robot.n - 1), 0.0), solver=solver)
    return robot, d, tr


def test_no_flight_after_the_heel_sinks_it():
    """humanoid4_actuated's designed jump (examples/programs) over 20 draws of issue 22's
    distribution: no point goes below the ground. The heel struck at a landing was left where
    its guard fired (GROUND_SKIN, 1e-10 m, below the ground), and a lift-off from the heel
    went to flight even where the flight's torques drove the heel straight back down; that
    flight started with the heel's guard at 0 and missed the heel sinking (draw 0: 34 um for
    8 ms; 9 of 40 draws ``below_ground``). Either fix alone passes this test (the heel put on
    the ground: the coulomb test above guards it; such a lift-off grazes: the test below)."""
    from jumpbot.landing_rate import landing_rate

    robot, prog = _humanoid_design()
    res = landing_rate(robot, prog, draws=20, seed=0, workers=2)
    outcomes = list(res.table["outcome"])
    assert not [o for o in outcomes if "below_ground" in o], outcomes
    assert res.lands >= 1, outcomes


def test_the_slip_floor_lets_the_lift_off_slide_where_the_ground_still_pushes_sideways(
        monkeypatch):
    """humanoid4_actuated's lift-off: its ground still pushes the foot sideways (about 9 N)
    while F_y falls through 1 % of the weight (5.9 N). With the friction cone's guard armed
    by F_y alone, a 1 % floor switched it off there and the excess was only reported
    (``friction`` in 8 of the designed jump's first 100 draws, against 0 at 0.1 %). Armed
    by F_y or |F_x| above the floor, the slide is modelled at either floor: no draw fails at
    friction, and no fewer land at SLIP_FLOOR's 0.1 %."""
    import jumpbot.sim.jump as sim_jump
    from jumpbot.landing_rate import landing_rate

    robot, prog = _humanoid_design()
    assert sim_jump.SLIP_FLOOR == 0.001
    runs = {}
    for floor in (0.001, 0.01):
        monkeypatch.setattr(sim_jump, "SLIP_FLOOR", floor)
        runs[floor] = list(landing_rate(robot, prog, draws=100, seed=0).table["outcome"])
    friction = {k: sum("friction" in o for o in v) for k, v in runs.items()}
    lands = {k: v.count("lands") for k, v in runs.items()}
    assert friction == {0.001: 0, 0.01: 0}, friction
    assert lands[0.001] >= lands[0.01], lands


def test_a_grazing_heel_stays_on_the_ground_with_no_force_and_the_energy_balance_closes():
    """humanoid4_actuated's designed jump, draws of issue 22's distribution: where a lift-off
    from the heel would be driven straight back down by the flight law (it ended ``chatter``),
    the heel grazes (``graze``): on every sample until the grazing ends (lift-off, the heel
    pressed on again: ``graze_end``, or a tip strike) the heel is on the ground to 1e-9 m,
    the ground exerts nothing, the heel's two accelerations straddle zero (the ground law
    lifting, the flight law lowering it), and the run's energy balance closes; no run ends
    ``chatter`` from the heel. Draws are run until three have grazed (measured: draws 4, 10 and 20; 20 of the
    first 200 graze)."""
    from jumpbot.errors import InputError
    from jumpbot.jumps import jump
    from jumpbot.kinematics import joint_positions
    from jumpbot.landing_rate import draws, start_posture
    from jumpbot.options import Actuation
    from jumpbot.state import FlatState

    robot, prog = _humanoid_design()
    q0 = start_posture(robot, prog)
    grazed = 0
    for d in draws(robot, n=200, seed=0):
        if grazed == 3:
            break
        try:
            tr = jump(robot, program=prog, ground=d.ground,
                      actuation=Actuation(uncertainty=d.uncertainty), duration=1.5,
                      start=FlatState(q0 + np.asarray(d.start_offset), np.zeros(robot.n - 1),
                                      0.0))
        except InputError:   # a draw that never lifts off ("no flight" in landing_rate)
            continue
        ev = tr.events
        assert not (ev[-1].kind == "chatter" and ev[-1].phase_before == "heel")
        starts = [k for k, e in enumerate(ev) if e.kind == "graze"]
        if not starts:
            continue
        grazed += 1
        heel_y = joint_positions(robot, tr.theta, tr.foot_pos)[:, 1, 1]
        for k in starts:
            t0 = ev[k].t
            t1 = next((e.t for e in ev[k + 1:] if e.kind != "program"), tr.t[-1])
            assert ev[k].data["heel_acceleration_ground_law"] > 0.0
            assert ev[k].data["heel_acceleration_flight_law"] < 0.0
            inside = (tr.t > t0) & (tr.t < t1)
            assert np.all(tr.phase[inside] == "heel")
            assert np.max(np.abs(heel_y[inside]), initial=0.0) < 1e-9
            assert np.all(tr.ground_force[inside] == 0.0)
        bal = tr.energy_balance
        E = tr.energy + tr.stop_energy
        scale = float(np.max(np.abs(E)) + np.max(np.sum(np.abs(tr.work_servo), axis=1)))
        assert np.max(np.abs(bal)) <= 1e-6 * scale, (np.max(np.abs(bal)), scale)
        assert not {"below_ground", "pulling_ground"} & {v.kind for v in tr.validity}
    assert grazed >= 3


def test_the_heel_back_from_grazing_stays_though_its_force_is_zero_to_rounding():
    """At ``graze_end`` the ground law's heel acceleration has just crossed zero downwards:
    the heel's normal force is zero to rounding at that instant and positive after it. With
    rtol = atol = 1e-9 the event lands just before the crossing in these humanoid draws
    (seed 0; measured: F_y -3e-11 .. -3e-10 N on 5 of 19 graze_ends in 200 draws), where
    reading that force's sign would lift the heel off again at once (or end ``chatter``):
    the heel stays, and the run goes on to its tip strike or stick."""
    from jumpbot.options import Solver

    knife_edges = 0
    for i in (4, 71, 82, 105):
        _, _, tr = _humanoid_draw(i, seed=0, solver=Solver(rtol=1e-9, atol=1e-9))
        ev = [e for e in tr.events if e.kind != "program"]
        for k, e in enumerate(ev):
            if e.kind != "graze_end":
                continue
            after = np.flatnonzero(tr.t == e.t)[-1]
            knife_edges += tr.ground_force[after, 1] < 0.0
            assert e.phase_after == "heel" and tr.phase[after] == "heel", (i, e)
            nxt = ev[k + 1]
            assert nxt.t > e.t and nxt.kind in ("tip_strike", "stick"), (i, nxt)
        assert tr.status == "duration reached", (i, tr.status)
    assert knife_edges >= 3


def test_the_validity_record_exempts_the_graze_end_instant_as_a_lift_offs():
    """At ``graze_end`` the heel's normal force is zero to the event's precision (the ground
    law's heel acceleration crossed zero): draw 714 of seed 1 takes the heel up again at
    F_y = -3.3e-9 N there, which the validity record counted as a pulling ground and a
    friction excess (the draw did not land). Other samples are still checked: a pulling
    ground one sample later is reported."""
    import dataclasses

    from jumpbot.sim import validity

    robot, d, tr = _humanoid_draw(714, seed=1)
    (end,) = [e.t for e in tr.events if e.kind == "graze_end"]
    at = np.flatnonzero(tr.t == end)[-1]
    assert tr.phase[at] == "heel" and -1e-8 < tr.ground_force[at, 1] < -1e-9
    kinds = {v.kind for v in validity.check(robot, tr, mu=d.ground.mu)}
    assert not {"pulling_ground", "friction"} & kinds
    force = tr.ground_force.copy()
    force[at + 1] = force[at]                      # the same force a sample later: reported
    moved = dataclasses.replace(tr, ground_force=force)
    assert "pulling_ground" in {v.kind for v in validity.check(robot, moved, mu=d.ground.mu)}


def test_a_sideways_force_on_a_normal_force_below_the_slip_floor_slides():
    """The slip floor leaves the friction cone unchecked where a contact opens, both forces
    going to zero. Draw 285 of seed 1: after a tip strike the heel alone holds the foot with
    F_y = 0.71 N, under the floor (0.1 % of the drawn plant's weight, 0.74 N), and F_x =
    -64 N, about 150 times mu F_y. That is no opening contact: the heel slides at once (it
    stuck, and the validity record found 63.5 N beyond the cone for 5 us), and the run
    lands with no friction violation."""
    from jumpbot.jumps import SLIP_FLOOR

    robot, d, tr = _humanoid_draw(285, seed=1)
    plant = d.uncertainty.apply(robot)
    floor = SLIP_FLOOR * plant.total_mass * plant.gravity
    slides = [e for e in tr.events if e.kind == "slide" and e.phase_before == "heel"
              and e.data["normal"] < floor < abs(e.data["tangential"])]
    assert slides, "no slide on a sideways force above the floor"
    strike = [e.t for e in tr.events if e.kind == "tip_strike"]
    assert any(s.t in strike for s in slides)        # at the tip strike's instant
    assert "friction" not in {v.kind for v in tr.validity}
    assert tr.status == "duration reached"

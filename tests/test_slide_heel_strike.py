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
    assert "fell" not in [ev.kind for ev in tr.events]
    hs = _strikes(tr)
    assert hs, [ev.kind for ev in tr.events]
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

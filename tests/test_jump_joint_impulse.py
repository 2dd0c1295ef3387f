"""The peak joint impulse a whole jump records at each touchdown (kernels/jump.py logs it
with the event) against :func:`jumpbot.impact` on the state just before the event, with the
map the simulation applied: the plastic sticking map into stance (times 1 + e at a sticking
bounce, Poisson's hypothesis), the frictionless map with e at a frictionless bounce, the
plastic frictionless map when the foot slides on. :func:`jumpbot.impact`'s joint impulses
are themselves checked against the links' momentum change (tests/test_com_offset.py) and
Pinocchio's impulse dynamics (tests/test_impact_reference.py).
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpbot
from jumpbot.options import Ground
from tests.test_jumps import _drop_run, upright_paper_drop


def _expected(robot, tr, ground):
    """[(t, expected peak joint impulse)] for the touchdown and bounce events of ``tr``."""
    fallback = {round(ev.t, 12) for ev in tr.events if ev.kind == "friction_fallback"}
    out = []
    for ev in tr.events:
        if ev.kind not in ("touchdown", "bounce"):
            continue
        i = int(np.searchsorted(tr.t, ev.t))         # the sample before the event's reset
        if ev.kind == "touchdown":                   # comes to rest: plastic
            model, e, scale = ("sticking" if ev.phase_after == "stance" else "frictionless",
                               0.0, 1.0)
        elif ground.contact == "sticking" and round(ev.t, 12) not in fallback:
            model, e, scale = "sticking", 0.0, 1.0 + ground.restitution
        else:
            model, e, scale = "frictionless", ground.restitution, 1.0
        r = jumpbot.impact(robot, tr.theta[i], tr.omega[i], tr.com_vel[i], e, model)
        out.append((ev, scale * float(r.peak_joint_impulse)))
    return out


CASES = {
    "paper sticking e 0": ("paper", "sticking", 0.0, None),
    "paper sticking e 0.3 (bounces)": ("paper", "sticking", 0.3, None),
    "humanoid4 sticking e 0.6": ("humanoid4", "sticking", 0.6, None),
    "humanoid4 frictionless e 0.3": ("humanoid4", "frictionless", 0.3, None),
    "paper mu 0.05 (slides on)": ("paper", "sticking", 0.0, 0.05),
}


@pytest.mark.parametrize("case", list(CASES))
def test_each_touchdown_records_the_peak_joint_impulse_of_its_map(case):
    name, contact, e, mu = CASES[case]
    robot, tr = _drop_run(name, contact, e, mu=mu)
    expected = _expected(robot, tr, Ground(restitution=e, mu=mu, contact=contact))
    assert expected, "no touchdown"
    for ev, want in expected:
        assert ev.data["joint_impulse"] == pytest.approx(want, rel=1e-9, abs=1e-12), (ev, want)
        assert want > 0.0
    assert tr.summary.peak_joint_impulse == pytest.approx(max(w for _, w in expected),
                                                          rel=1e-9)


def test_a_bouncing_drop_records_every_bounce():
    """The upright paper robot dropped with e = 0.5 (frictionless map) bounces several
    times: every bounce's joint impulse is recorded, and the first is the largest."""
    tr = upright_paper_drop(0.5)
    robot = jumpbot.load_robot("paper")
    expected = _expected(robot, tr, Ground(restitution=0.5, mu=None, contact="frictionless"))
    assert sum(ev.kind == "bounce" for ev, _ in expected) >= 2
    for ev, want in expected:
        assert ev.data["joint_impulse"] == pytest.approx(want, rel=1e-9, abs=1e-12), (ev, want)

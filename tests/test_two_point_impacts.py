"""Two-point impacts of the foot (issue 22, item 1): unilateral over the tip and the heel.

Closed forms on a bar: link 1 of a two-link robot whose second link is negligible (a
millionth of the bar's mass), so the foot moves as one rigid bar of mass m, length l, COM
at a from the tip and inertia I about it. Struck at one end while the other end is on the
ground (:mod:`jumpbot.kernels.jump` ``_two_point``, called through the kernel's own
reset):

* both ends held (e = 0): the bar stops. About the point that stays, the struck end's
  impulse is lam = I_o |w| / l (I_o the inertia about the point that stays, at distance d
  from the COM), and the other end's normal impulse m d |w| - lam. It is >= 0 only when
  I <= m d (l - d): a bar heavy at its ends would need the ground to pull the other end.
* then the struck end alone takes the impulse, the other end leaves: lam = |v_s| / (1/m
  + r^2 / I) with r the struck end's arm from the COM and v_s its normal velocity, and
  the other end rises at (|w| - lam r / I) l - ... (its velocity from the rigid motion).
* with restitution e the struck end leaves at -e times its approach speed: (1 + e) times
  the plastic impulse (Newton), the bar bouncing on the point that stays, or flying off.

A mutation of (1 + e) into (1 - e), of the complementarity's sign test, or of the rows
fails these tests.
"""

from __future__ import annotations

import numpy as np
import pytest

from jumpbot.kernels import jump as K
from jumpbot.model import Actuator, Joint, Link, Robot
from jumpbot.options import Ground
from jumpbot.programs import JumpProgram, Stage
from jumpbot.references import StepReference
from jumpbot.sim.jump import kernel_parameters

M_BAR, L_BAR = 0.3, 0.2
TINY = 1e-6


def _bar(a, inertia):
    """A bar of mass 0.3 kg and length 0.2 m, COM a from the tip, inertia ``inertia``."""
    return Robot(name="bar", links=(
        Link("bar", L_BAR, a / L_BAR, M_BAR, inertia),
        Link("stub", 0.01, 0.5, TINY * M_BAR, TINY * inertia)),
        joints=(Joint("pin", None, None, Actuator(10.0, 100.0)),))


PROGRAM = JumpProgram((Stage(StepReference((0.0,))),))


def _strike(robot, phase, w, e):
    """The kernel's two-point impact of the bar lying along the ground (theta_1 = 0) turning
    at w (rad/s, the stub with it), on the tip (phase stance) or on the heel (phase heel):
    (the log row, the state after, P)."""
    P = kernel_parameters(robot, PROGRAM, phase, np.zeros(2),
                          ground=Ground(restitution=e, zeno_speed=1e-6))
    s0, sd0 = np.zeros(2), np.array([w, 0.0])
    if phase == K.STANCE:    # tip pinned at the origin: the base point is the tip
        X0, Xd0 = np.zeros(2), np.zeros(2)
    else:                     # heel pinned at (l, 0): the base point is the COM
        a = robot.links[0].com_ratio * L_BAR
        X0, Xd0 = np.array([a, 0.0]), np.array([0.0, -w * (L_BAR - a)])
    y = K.initial_state(P, s0, sd0, X0, Xd0)
    guard = 1 if phase == K.STANCE else 0       # the heel's height; the tip's
    K.reset(0.0, y, guard, P, K.rhs)
    rows = K.read_log(P)
    strikes = [r for r in rows if r.kind in ("heel_strike", "tip_strike")]
    assert len(strikes) == 1, rows
    return strikes[0], K.state_parts(y[None, :], P), P


def _numbers(row):
    # struck normal, loss, v before, v after, other (x, y), struck tangential
    return dict(zip(("lam", "loss", "v_before", "v_after", "other_x", "other_y", "struck_x"),
                    row.numbers[:7], strict=True))


# (COM ratio, inertia factor of m l^2): a uniform bar (the other end pushes) and one heavy
# at its ends (it would be pulled), each struck at the heel and at the tip
BARS = {"uniform": (0.5, 1 / 12), "off-centre": (0.35, 1 / 12), "end-heavy": (0.5, 0.4),
        "end-heavy off-centre": (0.4, 0.3)}


@pytest.mark.parametrize("struck", ["heel", "tip"])
@pytest.mark.parametrize("e", [0.0, 0.3])
@pytest.mark.parametrize("bar", list(BARS))
def test_bar_closed_forms(bar, e, struck):
    ratio, k = BARS[bar]
    a, inertia = ratio * L_BAR, k * M_BAR * L_BAR**2
    robot = _bar(a, inertia)
    # the struck end's distance from the COM (r) and the staying end's (d)
    if struck == "heel":
        phase, w, r, d, kind = K.STANCE, -2.0, L_BAR - a, a, "heel_strike"
    else:
        phase, w, r, d, kind = K.HEEL, 2.0, a, L_BAR - a, "tip_strike"
    row, after, _ = _strike(robot, phase, w, e)
    got = _numbers(row)
    assert row.kind == kind
    v = -abs(w) * L_BAR                # the struck end's normal velocity before
    assert got["v_before"] == pytest.approx(v, rel=1e-5)   # the stub moves the COM by 1e-6
    I_o = inertia + M_BAR * d**2       # about the end that stays
    both = inertia <= M_BAR * d * (L_BAR - d)
    tol = dict(rel=1e-5, abs=1e-12)
    if both:
        lam = (1 + e) * I_o * abs(w) / L_BAR
        other = (1 + e) * M_BAR * d * abs(w) - lam
        assert got["lam"] == pytest.approx(lam, **tol)
        assert got["other_y"] == pytest.approx(other, **tol) and other >= 0.0
        assert got["other_x"] == pytest.approx(0.0, abs=1e-9 * lam)
        assert row.phase_after == ("flat" if e == 0 else K.PHASES[phase])
        assert got["v_after"] == pytest.approx(-e * got["v_before"], rel=1e-12, abs=1e-15)
        loss = 0.5 * I_o * w**2 * (1 - e**2)
    else:
        lam = (1 + e) * abs(v) / (1 / M_BAR + r**2 / inertia)
        assert got["lam"] == pytest.approx(lam, **tol)
        assert got["other_x"] == 0.0 and got["other_y"] == 0.0
        alone = "heel" if struck == "heel" else "stance"
        assert row.phase_after == ("flight" if e > 0 else alone)
        # the other end rises: its normal velocity after, from the rigid motion
        vc = -abs(w) * d + lam / M_BAR         # the COM's (normal) velocity after
        wa = abs(w) - lam * r / inertia        # the bar's turn toward the struck end after
        v_other = vc + wa * d
        assert v_other >= 0.0
        loss = 0.5 * I_o * w**2 - 0.5 * M_BAR * vc**2 - 0.5 * inertia * wa**2
    assert got["loss"] == pytest.approx(loss, **tol)
    assert got["loss"] >= 0.0
    # the loss is booked in the energy bookkeeping's impact slot
    assert after.loss_impact[0] == pytest.approx(got["loss"], rel=1e-12)


def test_complementarity_picks_the_one_solution():
    """Across the boundary I = m d (l - d) the solution switches from both ends to one,
    continuously: the other end's impulse goes to 0 from above as its rise speed leaves 0."""
    a = 0.5 * L_BAR
    edge = M_BAR * a * (L_BAR - a)
    below = _numbers(_strike(_bar(a, 0.98 * edge), K.STANCE, -2.0, 0.0)[0])
    above_row, _, _ = _strike(_bar(a, 1.02 * edge), K.STANCE, -2.0, 0.0)
    above = _numbers(above_row)
    assert 0.0 < below["other_y"] < 0.02 * below["lam"]
    assert above_row.phase_after == "heel"
    assert above["lam"] == pytest.approx(below["lam"], rel=0.03)

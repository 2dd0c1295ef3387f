"""Joint limits as hard stops in track's plant (jumpbot.joint_stops), against the closed form
of a damped linear oscillator: a joint that reaches its stop at speed v leaves it after
pi / omega_d at speed v exp(-zeta pi / sqrt(1 - zeta^2)), and moves freely outside it."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.control import Controller
from jumpbot.errors import InputError
from jumpbot.joint_stops import STOP_DAMPING_RATIO, STOP_FREQUENCY, stop_arrays
from jumpbot.sim import validity
from jumpbot.options import Actuation
from jumpbot.sim.tracking import Case, ControllerSettings, Solver, track

UPPER = 0.5


def _arm(lower=-1.0, upper=UPPER, gravity=0.0):
    """Two links, the first held flat: the second swings freely about the ankle (no gravity,
    no servo, no friction), its joint inertia constant."""
    return jumpbot.Robot(
        name="arm", gravity=gravity,
        links=(jumpbot.Link("foot", length=0.06, com_ratio=0.5, mass=0.1, inertia=1e-4),
               jumpbot.Link("shank", length=0.1, com_ratio=0.4, mass=0.05, inertia=5e-5)),
        joints=(jumpbot.Joint("ankle", lower=lower, upper=upper),))


# PD with gains so small (track needs them > 0) that its torque, under 1e-15 N m, moves the
# joint by nothing measurable: tau = G_q(q) = 0 without gravity, the joint coasts
COAST = ControllerSettings("pd", Kp=1e-15, Kv=1e-15)


@pytest.mark.parametrize("v", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("side", [+1, -1])
def test_a_joint_rebounds_off_its_stop_as_a_damped_oscillator(v, side):
    robot = _arm(lower=-UPPER, upper=UPPER)
    t_in = UPPER / v
    T = t_in + 0.1
    solver = Solver(rtol=1e-11, atol=1e-13, t_eval=np.linspace(0.0, T, 2001))
    tr = track(robot, COAST, "paper", T, case=Case(q0=[0.0], qd0=[side * v]),
               actuation=Actuation(servo=False, joint_stops=True), solver=solver)
    Mjj = robot.links[1].inertia + robot.links[1].mass * (0.4 * 0.1) ** 2
    w_n = 2 * math.pi * STOP_FREQUENCY
    z = STOP_DAMPING_RATIO
    w_d = w_n * math.sqrt(1 - z * z)
    ratio = math.exp(-z * math.pi / math.sqrt(1 - z * z))
    t_out = t_in + math.pi / w_d
    # the stiffness and damping are those of a 50 Hz, zeta 0.5 oscillator on M_jj
    lo, hi, k, c = stop_arrays(robot, [Mjj])
    assert k[0] == pytest.approx(w_n ** 2 * Mjj, rel=1e-12)
    assert c[0] == pytest.approx(2 * z * w_n * Mjj, rel=1e-12)
    late = tr.t > t_out + 1e-3
    qd, q = tr.qd[late, 0], tr.q[late, 0]
    np.testing.assert_allclose(qd, -side * v * ratio, rtol=1e-7)
    np.testing.assert_allclose(q, side * (UPPER - v * ratio * (tr.t[late] - t_out)),
                               rtol=0, atol=1e-8)
    # before the stop: free motion at v; inside it, never deeper than v / omega_n
    early = tr.t < t_in - 1e-3
    np.testing.assert_allclose(tr.qd[early, 0], side * v, rtol=1e-9)
    assert (side * tr.q[:, 0]).max() <= UPPER + v / w_n
    assert tr.info["joint_stops"] is True


def test_without_stops_the_joint_passes_its_limit_and_the_validity_says_so():
    robot = _arm()
    tr = track(robot, COAST, "paper", 1.0, case=Case(q0=[0.0], qd0=[1.0]))
    assert tr.q[-1, 0] == pytest.approx(1.0, rel=1e-9)
    assert tr.info["joint_stops"] is False
    kinds = {v.kind for v in validity.check(robot, tr)}
    assert "joint_limits" in kinds
    tr = track(robot, COAST, "paper", 1.0, case=Case(q0=[0.0], qd0=[1.0]),
               actuation=Actuation(servo=False, joint_stops=True))
    assert tr.q[:, 0].max() < UPPER + 1.0 / (2 * math.pi * STOP_FREQUENCY)


def test_stops_need_the_compiled_path():
    class Null(Controller):
        name = "null"

        def output(self, t, q, qd, reference, state, base=None):
            return np.zeros_like(q), np.zeros(0)

    with pytest.raises(InputError, match="compiled path only"):
        track(_arm(), Null(), "paper", 0.1, actuation=Actuation(servo=False, joint_stops=True))


def test_cli_track_joint_stops(capsys):
    rc = main(["track", "--duration", "2", "--joint-stops", "--controller", "pd"])
    out, err = capsys.readouterr()
    assert rc == 0, err

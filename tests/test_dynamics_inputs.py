"""Bad input to forward_dynamics / inverse_dynamics: one-line InputErrors, never tracebacks."""

from __future__ import annotations

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError

PAPER = jumpbot.load_robot("paper")
THETA = np.array([0.3, 1.2, 2.0])
OMEGA = np.array([0.0, 0.5, -0.4])
TAU = np.array([0.2, -0.1])

BAD_PHASES = [np.array(["flight"]), ["flight"], np.array("flight"), ("flight",),
              np.array(["flight", "stance"]), np.array(["flat"] * 200), None, 3, b"flight"]


@pytest.mark.parametrize("phase", BAD_PHASES, ids=lambda p: type(p).__name__ + str(np.shape(p)))
def test_phase_that_is_not_a_string_is_a_one_line_error(phase):
    for call in (jumpbot.forward_dynamics, jumpbot.inverse_dynamics):
        with pytest.raises(InputError, match="phase") as err:
            call(PAPER, phase, THETA, OMEGA, np.zeros(3) if call is jumpbot.inverse_dynamics
                 else TAU)
        assert "\n" not in str(err.value) and len(str(err.value)) < 200


def test_phase_as_numpy_string_scalar_is_a_string():
    a = jumpbot.forward_dynamics(PAPER, np.str_("flight"), THETA, OMEGA, TAU)
    b = jumpbot.forward_dynamics(PAPER, "flight", THETA, OMEGA, TAU)
    np.testing.assert_array_equal(a.alpha, b.alpha)


@pytest.mark.parametrize("phase", ["flight", "stance", "flat"])
def test_inverse_dynamics_mismatched_batches_name_the_shapes(phase):
    theta = np.tile(THETA, (5, 1))
    omega = np.tile(OMEGA, (4, 1))
    if phase == "flat":
        theta[:, 0] = 0.0
        omega[:, 0] = 0.0
    alpha = np.zeros((5, 3))
    with pytest.raises(InputError, match=r"theta \(5, 3\), omega \(4, 3\)") as err:
        jumpbot.inverse_dynamics(PAPER, phase, theta, omega, alpha)
    assert "\n" not in str(err.value)
    with pytest.raises(InputError, match=r"alpha \(4, 3\)"):
        jumpbot.inverse_dynamics(PAPER, phase, theta, theta * 0, np.zeros((4, 3)))


def test_inverse_dynamics_flight_com_acc_batch_checked():
    with pytest.raises(InputError, match=r"com_acc \(3, 2\)"):
        jumpbot.inverse_dynamics(PAPER, "flight", np.tile(THETA, (5, 1)), OMEGA,
                                 np.zeros(3), com_acc=np.zeros((3, 2)))


def test_inverse_dynamics_broadcasting_batches_still_work():
    res = jumpbot.inverse_dynamics(PAPER, "stance", np.tile(THETA, (5, 1)), OMEGA, np.zeros(3))
    assert res.tau.shape == (5, 2) and res.base_force.shape == (5, 2)
    one = jumpbot.inverse_dynamics(PAPER, "stance", THETA, OMEGA, np.zeros(3))
    np.testing.assert_allclose(res.tau[3], one.tau, rtol=1e-14, atol=1e-14)

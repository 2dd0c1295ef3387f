"""The plant's servos scaled by the uncertainty: stall torque and no-load speed factors."""

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.options import Actuation
from jumpbot.servo import servo_limits
from jumpbot.uncertainty import Uncertainty, parse_uncertainty


def test_factors_scale_each_joint_servo():
    robot = jumpbot.load_robot("paper")
    nominal = servo_limits(robot)
    plant = servo_limits(Uncertainty(stall_torque=(0.9, 1.1), no_load_speed=1.05).apply(robot))
    np.testing.assert_allclose(plant.stall_torque, nominal.stall_torque * [0.9, 1.1], rtol=1e-15)
    np.testing.assert_allclose(plant.no_load_speed, nominal.no_load_speed * 1.05, rtol=1e-15)


def test_parse_and_describe():
    u = parse_uncertainty("stall_torque=0.9:1.1,no_load_speed=0.95")
    assert u.stall_torque == (0.9, 1.1) and u.no_load_speed == 0.95
    assert not u.is_exact
    assert "stall torque x(0.9, 1.1)" in u.describe() and "no-load speed x0.95" in u.describe()
    assert u.scaled(0.0).is_exact


@pytest.mark.parametrize("text", ["stall_torque=0", "no_load_speed=-1", "stall_torque=1:1:1"])
def test_bad_factors_refused(text):
    with pytest.raises(InputError, match="stall_torque|no_load_speed"):
        parse_uncertainty(text).apply(jumpbot.load_robot("paper"))


def test_jump_plant_uses_the_scaled_servo():
    """The whole jump clips at the plant's (scaled) stall torque, not the nominal one."""
    weak = Actuation(uncertainty=Uncertainty(stall_torque=0.5))
    tr = jumpbot.jump("paper", duration=0.3, actuation=weak, require_progress=False)
    stall = servo_limits(jumpbot.load_robot("paper")).stall_torque
    assert np.abs(tr.tau).max() <= 0.5 * stall.max() * (1 + 1e-12)
    assert np.abs(tr.tau).max() > 0.45 * stall.max()  # it does saturate there

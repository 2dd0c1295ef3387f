"""The threaded batch kernels (used above PARALLEL_MIN_BATCH states) equal the serial ones."""

import numpy as np
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.kernels import chain as _kernels


def _states(robot, B, seed=0, flat=False):
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-np.pi, np.pi, (B, robot.n))
    omega = rng.uniform(-3, 3, (B, robot.n))
    if flat:
        theta[:, 0] = 0.0
        omega[:, 0] = 0.0
    tau = rng.uniform(-1, 1, (B, robot.n - 1))
    return theta, omega, tau


def test_threaded_batch_equals_serial_and_single_in_every_phase():
    robot = jumpbot.load_robot("humanoid4")
    B = _kernels.PARALLEL_MIN_BATCH + 321  # above the threshold, not a multiple of the chunk
    for phase in ("flight", "stance", "flat"):
        theta, omega, tau = _states(robot, B, flat=phase == "flat")
        big = jumpbot.forward_dynamics(robot, phase, theta, omega, tau)
        for i in (0, 255, 256, B - 1):
            one = jumpbot.forward_dynamics(robot, phase, theta[i], omega[i], tau[i])
            assert_allclose(big.alpha[i], one.alpha, rtol=1e-13, atol=1e-12)
            assert_allclose(big.com_acc[i], one.com_acc, rtol=1e-13, atol=1e-12)
        serial = jumpbot.forward_dynamics(robot, phase, theta[:1000], omega[:1000], tau[:1000])
        assert_allclose(big.alpha[:1000], serial.alpha, rtol=1e-13, atol=1e-12)


def test_parallel_build_really_is_a_separate_function():
    # one function compiled twice with cache=True would share one disk-cache entry
    assert _kernels._flight_parallel.py_func is not _kernels._flight_serial.py_func
    assert _kernels._stance_parallel.py_func is not _kernels._stance_serial.py_func

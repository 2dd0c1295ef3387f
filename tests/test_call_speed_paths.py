"""The single-state fast paths of forward_dynamics give the checked paths' numbers.

Every documented single-state call form (flight with and without com_vel, pinned stance,
flat foot) goes straight to one compiled call; these tests check that it is taken (the
checked Python path is made to fail) and that its numbers equal the checked path's (lists
take it) to round-off. No timings here: those are in bench/.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
import jumpbot.dynamics as dyn
from jumpbot.dynamics import flat, flight, stance
from jumpbot.errors import InputError
from jumpbot.kernels import packs as packs_mod

ROBOTS = [jumpbot.load_robot(name) for name in ("paper", "humanoid4")]
ROBOTS.append(dataclasses.replace(ROBOTS[0], name="paper-actuated", stance_pivot="actuated"))
FIELDS = ("alpha", "com_acc", "ground_force", "center_of_pressure", "ground_torque")


def _state(robot, seed, phase):
    rng = np.random.default_rng(seed)
    n = robot.n
    theta = rng.uniform(-np.pi, np.pi, n)
    omega = rng.uniform(-3, 3, n)
    ntau = n if phase == "stance" and robot.stance_pivot == "actuated" else n - 1
    tau = rng.uniform(-2, 2, ntau)
    if phase == "flat":
        theta[0] = np.pi if seed % 2 else 0.0
        omega[0] = 0.0
    return theta, omega, tau


def _same(a, b):
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        if x is None or y is None:
            assert x is None and y is None, f
        else:
            assert_allclose(x, y, rtol=1e-13, atol=1e-12, err_msg=f)


@pytest.fixture
def no_checked_path(monkeypatch):
    """Make the checked Python paths fail: a call that still succeeds took the fast path."""
    def boom(*args, **kwargs):
        raise AssertionError("the checked path was taken")

    for mod, name in ((dyn, "as_vector"), (flight, "as_vector"), (stance, "as_vector"),
                      (flat, "as_vector"), (flat, "check_state"), (stance, "broadcast_batch"),
                      (flight, "broadcast_batch")):
        monkeypatch.setattr(mod, name, boom)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
@pytest.mark.parametrize("phase", ["flight", "stance", "flat"])
def test_fast_path_equals_checked_path(robot, phase):
    for seed in range(6):
        theta, omega, tau = _state(robot, seed, phase)
        fast = jumpbot.forward_dynamics(robot, phase, theta, omega, tau)
        checked = jumpbot.forward_dynamics(robot, phase, theta.tolist(), omega.tolist(),
                                           tau.tolist())
        _same(fast, checked)
        batch = jumpbot.forward_dynamics(robot, phase, theta[None], omega[None], tau[None])
        for f in FIELDS:
            if getattr(fast, f) is not None:
                assert_allclose(getattr(batch, f)[0], getattr(fast, f), rtol=1e-13, atol=1e-12)
        if phase == "flight":
            v = np.array([0.3, -1.2])
            _same(jumpbot.forward_dynamics(robot, phase, theta, omega, tau, com_vel=v), fast)
        if phase == "flat":
            assert np.isnan(fast.center_of_pressure) == (fast.ground_force[1] <= 0)
        module = {"flight": flight.accelerations, "stance": stance.accelerations,
                  "flat": flat.accelerations}[phase]
        for x, y in zip(module(robot, theta, omega, tau), (fast.alpha, fast.com_acc,
                                                           fast.ground_force,
                                                           fast.center_of_pressure,
                                                           fast.ground_torque)):
            assert_allclose(x, y, rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("phase", ["flight", "stance", "flat"])
def test_single_float64_states_take_the_fast_path(phase, no_checked_path):
    robot = ROBOTS[0]
    theta, omega, tau = _state(robot, 1, phase)
    ro = [a.copy() for a in (theta, omega, tau)]
    for a in ro:
        a.setflags(write=False)  # read-only arrays (views of results) are welcome too
    for args in ((theta, omega, tau), ro):
        res = jumpbot.forward_dynamics(robot, phase, *args)
        assert res.alpha.shape == (robot.n,)
    if phase == "flight":  # with com_vel too (it used to take the checked path)
        jumpbot.forward_dynamics(robot, phase, theta, omega, tau, com_vel=np.array([0.0, 1.0]))
        flight.accelerations(robot, theta, omega, tau)
    elif phase == "stance":
        stance.accelerations(robot, theta, omega, tau)
    else:
        flat.accelerations(robot, theta, omega, tau)


def test_packs_are_not_looked_up_again_for_the_same_robot(monkeypatch):
    robot = ROBOTS[1]
    theta, omega, tau = _state(robot, 2, "flight")
    jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)  # the latest robot now

    def boom(robot):
        raise AssertionError("packs built again")

    class NoLookUp(dict):
        def get(self, *args):
            raise AssertionError("packs looked up again")

    monkeypatch.setattr(packs_mod, "_build", boom)
    monkeypatch.setattr(packs_mod, "_TABLE", NoLookUp())
    jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
    th, om, ta = _state(robot, 2, "flat")
    jumpbot.forward_dynamics(robot, "stance", th, om, ta)
    jumpbot.forward_dynamics(robot, "flat", th, om, ta)


def test_alternating_robots_never_mix_packs():
    a = ROBOTS[0]
    b = dataclasses.replace(a, name="heavier", links=tuple(
        dataclasses.replace(link, mass=2 * link.mass) for link in a.links))
    c = dataclasses.replace(a, name="actuated", stance_pivot="actuated")
    th, om, ta = _state(a, 3, "stance")
    ref = {r.name: jumpbot.forward_dynamics(r, "stance", th.tolist(), om.tolist(),
                                            (np.r_[0.5, ta] if r is c else ta).tolist())
           for r in (a, b, c)}
    for _ in range(3):
        for r in (a, b, c, a, a, b):
            _same(jumpbot.forward_dynamics(r, "stance", th, om, np.r_[0.5, ta] if r is c
                                           else ta), ref[r.name])
    assert len({id(packs_mod.packs(r)) for r in (a, b, c)}) == 3


@pytest.mark.parametrize("case", [
    ("flight", {"com_vel": np.array([np.nan, 0.0])}, "com_vel"),
    ("flight", {"com_vel": np.array([0.0, 1.0, 2.0])}, "com_vel"),
    ("flight", {"theta": np.array([0.1, np.inf, 0.3])}, "theta"),
    ("stance", {"tau": np.array([0.1, 0.2, 0.3])}, "tau"),
    ("stance", {"omega": np.array([0.1, 0.2, np.nan])}, "omega"),
    ("flat", {"theta": np.array([0.2, 1.0, 2.0])}, "theta"),
    ("flat", {"omega": np.array([0.1, 1.0, 2.0])}, "omega"),
    ("flat", {"tau": np.array([np.inf, 0.0])}, "tau"),
], ids=lambda c: f"{c[0]}-{c[2]}")
def test_bad_values_on_the_fast_path_are_named(case):
    phase, change, name = case
    robot = ROBOTS[0]
    theta, omega, tau = _state(robot, 4, phase)
    args = {"theta": theta, "omega": omega, "tau": tau, **change}
    with pytest.raises(InputError, match=name) as err:
        jumpbot.forward_dynamics(robot, phase, **args)
    assert "\n" not in str(err.value)


def test_flat_needs_two_links_and_overflow_is_named():
    rod = jumpbot.robot_from_dict({"name": "rod", "links": [
        {"name": "rod", "length": 0.8, "com_ratio": 0.5, "mass": 2.0, "inertia": 0.1}]})
    with pytest.raises(InputError, match="single link"):
        jumpbot.forward_dynamics(rod, "flat", np.zeros(1), np.zeros(1), np.zeros(0))
    robot = ROBOTS[0]
    for phase in ("flight", "stance", "flat"):
        theta, omega, tau = _state(robot, 5, phase)
        omega[1:] = 1e200
        with pytest.raises(InputError, match="overflow"):
            jumpbot.forward_dynamics(robot, phase, theta, omega, tau)


@pytest.mark.parametrize("model", ["frictionless", "sticking"])
def test_impact_of_a_trajectory_row_takes_the_single_state_kernel(model):
    """A Trajectory's arrays are read-only: its rows must still take the single-state impact
    kernel (they fell through to the threaded batch kernel, milliseconds a call), with the
    numbers of a writable copy."""
    from jumpbot.kernels import impact as kimp

    robot = ROBOTS[0]
    theta = np.array([0.3, 1.1, -0.4])
    omega = np.array([0.5, -1.0, 2.0])
    v = np.array([0.2, -1.5])
    ro = [a.copy() for a in (theta, omega, v)]
    for a in ro:
        a.flags.writeable = False
    p = packs_mod.packs(robot)
    code = kimp.FRICTIONLESS if model == "frictionless" else kimp.STICKING
    out_ro, out_w = np.empty(p.impact_size), np.empty(p.impact_size)
    e, mu = (0.3, -1.0) if model == "frictionless" else (0.0, -1.0)
    S = p.impact_scratch
    # no TypeError: the signature takes read-only inputs
    assert kimp.impact_one(*ro, p.impact, S, code, e, mu, out_ro) == 0
    assert kimp.impact_one(theta, omega, v, p.impact, S, code, e, mu, out_w) == 0
    np.testing.assert_array_equal(out_ro, out_w)
    e = 0.3 if model == "frictionless" else 0.0
    a = jumpbot.impact(robot, *ro, e, model)
    b = jumpbot.impact(robot, list(theta), list(omega), list(v), e, model)   # checked path
    assert_allclose(a.omega_plus, b.omega_plus, rtol=1e-13, atol=1e-13)
    assert_allclose(a.impulse, b.impulse, rtol=1e-13, atol=1e-15)


def test_a_builtin_robot_is_parsed_once():
    assert jumpbot.load_robot("paper") is jumpbot.load_robot("paper")
    assert jumpbot.load_robot("humanoid4") is not jumpbot.load_robot("paper")

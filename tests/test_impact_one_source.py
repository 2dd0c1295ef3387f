"""The impact map is written once (jumpbot.kernels.impact's plain-Python source) and every
path computes it from there: the one-state kernel, the batch kernel's blocks of states, the
source itself run on floats, and the planner's CasADi version; the result row's named
layout. (The map itself is checked against Pinocchio and the paper's q_f form in
tests/test_impact_reference.py.)"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.kernels import impact as kimp
from jumpbot.kernels.packs import packs
from jumpbot.kinematics import foot_velocity

ALGEBRA = 1e-12


def touchdowns(robot, size, seed=5):
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.2, np.pi - 0.2, (size, robot.n))
    omega = rng.normal(0.0, 2.0, (size, robot.n))
    v = rng.normal(0.0, 1.0, (size, 2))
    v[:, 1] -= foot_velocity(robot, theta, omega, v)[:, 1] + rng.uniform(0.1, 3.0, size)
    return theta, omega, v


def offset_paper():
    d = jumpbot.load_robot("paper").to_dict()
    for lk, e in zip(d["links"], (0.004, -0.01, 0.02), strict=True):
        lk["com_offset"] = e
    return jumpbot.robot_from_dict(d, source="paper+offsets")


ROBOTS = [jumpbot.load_robot("paper"), jumpbot.load_robot("humanoid4"), offset_paper()]
IDS = ["paper", "humanoid4", "paper+offsets"]
MODELS = [(kimp.FRICTIONLESS, 0.4), (kimp.STICKING, 0.0)]


def _close(a, b):
    """Equal to ALGEBRA, relative to the larger of 1 and the row's largest finite entry;
    infinities (a required friction where F_n <= 0) in the same places."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    fin = np.isfinite(b)
    assert (np.isfinite(a) == fin).all() and (a[~fin] == b[~fin]).all()
    scale = max(1.0, float(np.abs(b[fin]).max())) if fin.any() else 1.0
    assert_allclose(a[fin], b[fin], rtol=ALGEBRA, atol=ALGEBRA * scale)


def _one_state(robot, code, e, th, om, v, mu=0.6):
    row = np.empty(kimp.result_size(robot.n))
    pack, S = packs(robot).impact, kimp.one_state_scratch(robot.n)
    if code == kimp.FRICTIONLESS:
        status = kimp.impact_one(th, om, v, pack, S, code, e, -1.0, row)
    else:
        status = kimp.impact_one(th, om, v, pack, S, code, 0.0, mu, row)
    assert status == kimp.OK
    return row


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
@pytest.mark.parametrize("code,e", MODELS)
def test_blocks_and_one_state_at_a_time_agree(robot, code, e):
    """203 states: 25 blocks of 8 and 3 single states; every row equals the one-state
    kernel's (the same source compiled for one lane)."""
    th, om, v = touchdowns(robot, 203)
    out = np.empty((203, kimp.result_size(robot.n)))
    status = np.zeros(203, dtype=np.int64)
    kimp.run_batch(th, om, v, packs(robot).impact, np.full(203, e), np.full(203, 0.6), code,
                   out, status)
    assert (status == kimp.OK).all()
    for i in range(203):
        _close(out[i], _one_state(robot, code, e, th[i], om[i], v[i]))


def test_a_block_with_one_bad_state_runs_state_by_state():
    """A separating state in a block sends its block to the one-state path: the others are
    still computed, and that one is reported."""
    robot = ROBOTS[0]
    th, om, v = touchdowns(robot, 16)
    v[3, 1] += 50.0   # the foot tip now leaves the ground
    out = np.empty((16, kimp.result_size(robot.n)))
    status = np.zeros(16, dtype=np.int64)
    kimp.run_batch(th, om, v, packs(robot).impact, np.full(16, 0.2), np.full(16, -1.0),
                   kimp.FRICTIONLESS, out, status)
    assert status[3] == kimp.SEPARATING
    assert (np.delete(status, 3) == kimp.OK).all()
    for i in (0, 7, 8, 15):
        _close(out[i], _one_state(robot, kimp.FRICTIONLESS, 0.2, th[i], om[i], v[i]))


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
@pytest.mark.parametrize("code,e", MODELS)
def test_the_plain_python_source_is_the_kernel(robot, code, e):
    """approach + response + friction run uncompiled on floats give the compiled row."""
    n = robot.n
    q = 4 * n + n * n
    for th, om, v in zip(*touchdowns(robot, 6), strict=True):
        want = _one_state(robot, code, e, th, om, v)
        S = np.zeros((kimp.scratch_rows(n), 1))
        S[q + kimp._E, 0] = e
        S[q + kimp._MU, 0] = 0.6
        got = np.full(kimp.result_size(n), np.nan)
        pack = kimp.build_pack(robot)
        assert kimp.lanes(th, om, v, 0, pack, S, code, got)
        _close(got, want)
        assert S[q + kimp._CHECK, 0] == 0.0


@pytest.mark.parametrize("robot", ROBOTS + [jumpbot.robot_from_dict({"name": "rod", "links": [
    {"name": "rod", "length": 0.9, "com_ratio": 0.5, "mass": 1.7, "inertia": 0.11}]})],
    ids=IDS + ["rod"])
def test_named_layout_of_the_result_row(robot):
    n = robot.n
    th, om, v = (x[0] for x in touchdowns(robot, 1))
    r = jumpbot.impact(robot, th, om, v, 0.0, "sticking", mu=0.9)
    row = r.data
    assert row.shape == (kimp.result_size(n),)
    assert_allclose(row[:n], r.omega_plus, rtol=0, atol=0)
    assert_allclose(row[n + kimp.IMPULSE:n + kimp.IMPULSE + 2], r.impulse, rtol=0, atol=0)
    assert row[n + kimp.KINETIC_ENERGY_AFTER] == r.kinetic_energy_after
    assert row[n + kimp.MODEL] == kimp.STICKING
    assert_allclose(row[n + kimp.JOINT_IMPULSES:].reshape(n - 1, 2), r.joint_impulses,
                    rtol=0, atol=0)
    assert kimp.peak_joint_impulse(row, 0, n) == pytest.approx(r.peak_joint_impulse,
                                                               rel=1e-15, abs=0.0)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_planner_impulse_on_floats_is_the_kernel(robot):
    """The planner's sticking_impulse (the same source, CasADi's solve) run on floats."""
    from jumpbot.planning.equations import sticking_impulse

    for th, om, v in zip(*touchdowns(robot, 5, seed=2), strict=True):
        Fx, Fy, omp, vcp = sticking_impulse(robot, list(th), list(om), list(v))
        ref = jumpbot.impact(robot, th, om, v, 0.0, "sticking")
        _close(np.array([float(Fx), float(Fy)]), ref.impulse)
        _close(np.array([float(x) for x in omp]), ref.omega_plus)
        _close(np.array([float(x) for x in vcp]), ref.com_vel_plus)

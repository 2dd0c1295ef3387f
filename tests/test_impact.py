"""The impact API: shapes and batches, the single-state fast path, feasibility, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.errors import InputError
from jumpbot.impact_map import Impact, impact
from jumpbot.kinematics import foot_velocity
from jumpbot.landing import best_landing_posture, landing_state

PAPER = jumpbot.load_robot("paper")
THETA = np.array([0.8, 1.2, 1.5])
OMEGA = np.array([0.3, -0.2, 0.1])
V = np.array([0.1, -1.0])


def test_single_state_fields_and_types():
    r = impact(PAPER, THETA, OMEGA, V, 0.3)
    assert isinstance(r, Impact)
    assert r.omega_plus.shape == (3,) and r.com_vel_plus.shape == (2,)
    assert r.impulse.shape == (2,) and r.joint_impulses.shape == (2, 2)
    for name in ("kinetic_energy_before", "kinetic_energy_after", "required_friction",
                 "energy_loss_fraction", "effective_mass", "peak_joint_impulse"):
        assert np.ndim(getattr(r, name)) == 0
    assert r.feasible is True or r.feasible == np.True_
    assert r.model == "frictionless"
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.data = None  # frozen
    assert set(r.as_dict()) == {"omega_plus", "com_vel_plus", "impulse", "foot_vel_minus",
                                "foot_vel_plus", "kinetic_energy_before",
                                "kinetic_energy_after", "joint_impulses",
                                "required_friction", "feasible"}


def test_lists_ints_and_arrays_agree():
    a = impact(PAPER, THETA, OMEGA, V, 0.3)
    b = impact(PAPER, THETA.tolist(), OMEGA.tolist(), V.tolist(), restitution=0.3)
    c = impact(PAPER, THETA, [0, 0, 0], [0, -1], restitution=1)
    d = impact(PAPER, THETA, np.zeros(3), np.array([0.0, -1.0]), restitution=1.0)
    # lists take the checked batch path, arrays the single-state kernel: both compile the
    # same core, in different contexts (FMA contraction may differ), so they agree to rounding
    assert_allclose(a.data, b.data, rtol=1e-14, atol=1e-15)
    assert_allclose(c.data, d.data, rtol=1e-14, atol=1e-15)


def test_batch_equals_single_states_and_broadcasts():
    rng = np.random.default_rng(0)
    theta = rng.uniform(0.2, 2.9, (4, 5, 3))
    omega = rng.normal(0, 0.3, (4, 5, 3))
    v = np.array([0.2, -2.0])  # broadcast over the batch
    e = rng.uniform(0, 1, (5,))  # broadcast along the last batch axis
    r = impact(PAPER, theta, omega, v, restitution=e)
    assert r.omega_plus.shape == (4, 5, 3) and r.joint_impulses.shape == (4, 5, 2, 2)
    assert r.kinetic_energy_after.shape == (4, 5) and r.feasible.shape == (4, 5)
    for idx in [(0, 0), (3, 4), (2, 1)]:
        s = impact(PAPER, theta[idx], omega[idx], v, float(e[idx[1]]))
        assert_allclose(r.data[idx], s.data, rtol=1e-15, atol=1e-15)


def test_sticking_feasibility_and_mu():
    r = impact(PAPER, THETA, OMEGA, V, model="sticking")
    assert r.impulse[1] > 0 and r.required_friction > 0
    assert_allclose(r.required_friction, abs(r.impulse[0]) / r.impulse[1], rtol=1e-15)
    assert impact(PAPER, THETA, OMEGA, V, model="sticking", mu=None).feasible
    above = impact(PAPER, THETA, OMEGA, V, model="sticking", mu=r.required_friction * 1.01)
    below = impact(PAPER, THETA, OMEGA, V, model="sticking", mu=r.required_friction * 0.99)
    assert above.feasible and not below.feasible
    # a batch of mu values
    mus = np.array([0.0, r.required_friction * 0.5, r.required_friction * 2])
    assert impact(PAPER, THETA, OMEGA, V, model="sticking", mu=mus).feasible.tolist() == \
        [False, False, True]
    # the frictionless model never needs friction
    f = impact(PAPER, THETA, OMEGA, V, mu=0.0)
    assert f.required_friction == 0.0 and f.feasible


def test_sticking_that_would_pull_is_infeasible():
    """A foot sliding fast along the ground while barely sinking: stopping it tangentially
    through the chain's coupling needs a negative (pulling) normal impulse somewhere."""
    rng = np.random.default_rng(5)
    theta = rng.uniform(0.1, 3.0, (4000, 3))
    v = np.stack([rng.uniform(-3, 3, 4000), np.full(4000, -0.05)], -1)
    r = impact(PAPER, theta, 0.0 * theta, v, model="sticking")
    pull = r.impulse[:, 1] < 0
    assert pull.any() and (~pull).any()
    assert not r.feasible[pull].any() and np.isinf(r.required_friction[pull]).all()
    assert r.feasible[~pull].all()
    # the numbers are still there: the foot tip is stopped all the same
    assert_allclose(r.foot_vel_plus[pull], 0.0, atol=1e-12)


def test_e_zero_frictionless_stops_normal_motion_only():
    r = impact(PAPER, THETA, OMEGA, V, 0.0)
    assert r.foot_vel_plus[1] == pytest.approx(0.0, abs=1e-15)
    assert abs(r.foot_vel_plus[0]) > 1e-3  # it slides
    assert 0 < r.energy_loss_fraction < 1


def test_joint_impulses_n1_and_top_link():
    rod = jumpbot.robot_from_dict({"name": "rod", "links": [
        {"name": "r", "length": 1.0, "com_ratio": 0.5, "mass": 1.0, "inertia": 1 / 12}]})
    r = impact(rod, [0.7], [0.0], [0.0, -1.0])
    assert r.joint_impulses.shape == (0, 2) and r.peak_joint_impulse == 0.0
    rb = impact(rod, [[0.7], [1.0]], [[0.0], [0.0]], [0.0, -1.0])
    assert rb.joint_impulses.shape == (2, 0, 2)


@pytest.mark.parametrize("kwargs,match", [
    (dict(restitution=1.5), "restitution = 1.5"),
    (dict(restitution=-0.1), "restitution = -0.1"),
    (dict(restitution=float("nan")), "restitution = nan"),
    (dict(restitution="x"), "restitution = 'x'"),
    (dict(restitution=np.array([0.2, 1.2])), "restitution = 1.2"),
    (dict(mu=-0.5, model="sticking"), "mu = -0.5"),
    (dict(mu=float("nan"), model="sticking"), "mu = nan"),
    (dict(model="plastic"), "model = 'plastic'"),
    (dict(model="sticking", restitution=0.5), "sticking model is plastic"),
])
def test_bad_options_one_line_error(kwargs, match):
    with pytest.raises(InputError, match=match) as info:
        impact(PAPER, THETA, OMEGA, V, **kwargs)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("args,match", [
    ((THETA[:2], OMEGA, V), "theta has shape"),
    ((THETA, OMEGA[:2], V), "omega has shape"),
    ((THETA, OMEGA, [0.0, -1.0, 0.0]), "com_vel has shape"),
    ((np.array([0.8, np.nan, 1.5]), OMEGA, V), "theta.* = nan"),
    ((THETA, OMEGA, [0.0, np.inf]), "com_vel.* = inf"),
    ((THETA, [0.0, "a", 0.0], V), "omega"),
    ((np.ones((2, 3)), np.ones((3, 3)), V), "batch shapes do not match"),
])
def test_bad_states_one_line_error(args, match):
    with pytest.raises(InputError, match=match) as info:
        impact(PAPER, *args)
    assert "\n" not in str(info.value)


def test_foot_moving_away_is_an_error_not_a_result():
    vf = foot_velocity(PAPER, THETA, OMEGA, V)
    v_up = V - np.array([0.0, vf[1]]) + np.array([0.0, 0.2])  # foot tip rising at 0.2 m/s
    with pytest.raises(InputError, match=r"normal velocity = 0\.2 m/s >= 0"):
        impact(PAPER, THETA, OMEGA, v_up)
    with pytest.raises(InputError, match="not moving into the ground"):
        impact(PAPER, THETA, np.zeros(3), [0.3, 0.0])  # exactly grazing
    batch = np.stack([V, v_up])
    with pytest.raises(InputError, match=r"velocity \[1\] = 0\.2"):
        impact(PAPER, np.stack([THETA, THETA]), np.stack([OMEGA, OMEGA]), batch)


def test_best_landing_posture_round_trip_and_constraints():
    v = np.array([0.3, -1.5])
    L = 0.002
    res = best_landing_posture(PAPER, v, L, foot_angle=np.pi / 4,
                               search=jumpbot.PostureSearch(popsize=15, maxiter=60))
    assert res.theta[0] == pytest.approx(np.pi / 4)
    assert np.all(res.joint_angles >= PAPER.joint_lower - 1e-12)
    assert np.all(res.joint_angles <= PAPER.joint_upper + 1e-12)
    assert_allclose(res.omega, res.angular_rate)  # joints still
    assert_allclose(jumpbot.angular_momentum_com(PAPER, res.theta, res.omega), L, rtol=1e-12)
    y = np.cumsum(PAPER.lengths * np.sin(res.theta))
    assert np.all(y >= -1e-9)  # the foot tip is the lowest point
    again = impact(PAPER, res.theta, res.omega, v)
    assert_allclose(again.impulse, res.impulse, rtol=1e-14, atol=0)
    assert res.objective_value == pytest.approx(np.hypot(*res.impulse), rel=1e-14)


def test_best_landing_posture_bad_input():
    with pytest.raises(InputError, match="objective"):
        best_landing_posture(PAPER, [0, -1], 0.0, objective="comfort")
    with pytest.raises(InputError, match="foot_angle"):
        best_landing_posture(PAPER, [0, -1], 0.0, foot_angle=-0.5)
    with pytest.raises(InputError, match="com_vel"):
        best_landing_posture(PAPER, [0, -1, 3], 0.0)
    with pytest.raises(InputError, match="restitution"):
        best_landing_posture(PAPER, [0, -1], 0.0,
                             ground=jumpbot.Ground(restitution=2.0, contact="frictionless"))
    rod = jumpbot.robot_from_dict({"name": "rod", "links": [
        {"name": "r", "length": 1.0, "com_ratio": 0.5, "mass": 1.0, "inertia": 1 / 12}]})
    with pytest.raises(InputError, match="n >= 2"):
        best_landing_posture(rod, [0, -1], 0.0, objective="joint_impulse")
    with pytest.raises(InputError, match="no touchdown posture"):
        best_landing_posture(rod, [0, 1.0], 0.0)  # rising: never a touchdown


def test_landing_state_rates():
    theta, omega = landing_state(PAPER, [[0.1, -0.2]], [0.7], 0.01)
    assert_allclose(theta, [[0.7, 0.8, 0.6]])
    M = jumpbot.dynamics.flight.mass_matrix(PAPER, theta[0])
    assert_allclose(omega[0], 0.01 / M.sum())


def test_huge_angles_and_block_fallback():
    """Huge angles give the same impact as their posture; a batch block's first state equals
    the single-state kernel's."""
    th = np.tile(THETA, (40, 1))
    th[5] += 2 * np.pi * 1e6  # same posture, a huge angle
    r = impact(PAPER, th, np.tile(OMEGA, (40, 1)), V)
    assert_allclose(r.impulse[5], r.impulse[4], rtol=1e-8)
    assert_allclose(r.data[0], impact(PAPER, THETA, OMEGA, V).data, rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("model", ["frictionless", "sticking"])
def test_overflowing_result_is_an_error_single(model):
    """Finite inputs so large that the energies overflow: a one-line error, not inf/nan."""
    for v in ([0.0, -1e300], [0.0, -1e155]):
        with pytest.raises(InputError, match="overflowed") as err:
            impact(PAPER, THETA, OMEGA, np.array(v), model=model)
        assert "\n" not in str(err.value)
    with pytest.raises(InputError, match="overflowed"):  # the checked path (lists) too
        impact(PAPER, THETA.tolist(), OMEGA.tolist(), [0.0, -1e300], model=model)
    ok = impact(PAPER, THETA, OMEGA, np.array([1e150, -1.0]), model=model)  # large, finite
    assert np.isfinite(ok.kinetic_energy_before) and np.isfinite(ok.kinetic_energy_after)


@pytest.mark.parametrize("bad", [3, 13, 39])  # before, inside and after the 8-state blocks
def test_overflowing_result_is_an_error_batch_names_first_index(bad):
    th = np.tile(THETA, (2, 40, 1))
    v = np.tile(V, (2, 40, 1))
    v[1, bad] = [0.0, -1e300]
    v[1, min(bad + 1, 39)] = [0.0, -1e300]  # a second one after it: the first is named
    with pytest.raises(InputError, match=rf"state \[1, {bad}\] overflowed") as err:
        impact(PAPER, th, OMEGA, v)
    assert "\n" not in str(err.value)


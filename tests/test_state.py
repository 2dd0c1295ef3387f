"""jumpbot.state: the state types of every phase, their one ordering, and the maps between them."""

from __future__ import annotations

import dataclasses

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import jumpbot
from jumpbot import coordinates, kinematics
from jumpbot.errors import InputError
from jumpbot.state import (
    PHASES,
    FlatState,
    FlightState,
    SlideState,
    StanceState,
    flat_to_stance,
    flight_to_slide,
    flight_to_stance,
    s_to_theta,
    slide_to_flight,
    stance_to_flat,
    stance_to_flight,
    state_class,
    theta_to_s,
    vector_size,
)

ROBOTS = {name: jumpbot.load_robot(name) for name in ("paper", "humanoid4")}
BATCHES = [(), (1,), (4,), (2, 3)]


def _floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, width=64)


@st.composite
def states(draw, phase, robot_name=None, batch=None):
    """(robot, state) of ``phase``: angles in [-pi, pi], rates in [-5, 5], positions in [-2, 2]."""
    name = robot_name or draw(st.sampled_from(sorted(ROBOTS)))
    robot = ROBOTS[name]
    batch = draw(st.sampled_from(BATCHES)) if batch is None else batch
    n = robot.n

    def arr(k, lo, hi):
        shape = batch + ((k,) if k is not None else ())
        return draw(hnp.arrays(np.float64, shape, elements=_floats(lo, hi)))

    if phase == "flight":
        state = FlightState(arr(n, -np.pi, np.pi), arr(2, -2, 2), arr(n, -5, 5), arr(2, -5, 5))
    elif phase == "stance":
        state = StanceState(arr(n, -np.pi, np.pi), arr(n, -5, 5), arr(2, -2, 2))
    elif phase == "flat":
        angle = draw(hnp.arrays(np.float64, batch, elements=st.sampled_from([0.0, np.pi])))
        state = FlatState(arr(n - 1, -np.pi, np.pi), arr(n - 1, -5, 5), angle, arr(2, -2, 2))
    else:
        state = SlideState(arr(n, -np.pi, np.pi), arr(None, -2, 2), arr(n, -5, 5),
                           arr(None, -5, 5))
    return robot, state


def _fields(state):
    return {f.name: getattr(state, f.name) for f in dataclasses.fields(state)}


def assert_states_close(a, b, atol):
    assert type(a) is type(b)
    for name, value in _fields(a).items():
        np.testing.assert_allclose(getattr(b, name), value, rtol=0, atol=atol, err_msg=name)


# --------------------------------------------------------------------------------------
# the one ordering
# --------------------------------------------------------------------------------------

def test_s_is_theta_1_then_the_joint_angles():
    theta = np.array([0.3, 0.5, -0.2, 1.0])
    s = theta_to_s(theta)
    np.testing.assert_allclose(s, [0.3, 0.2, -0.7, 1.2], rtol=0, atol=1e-15)
    np.testing.assert_allclose(s_to_theta(s), theta, rtol=0, atol=1e-15)


@given(hnp.arrays(np.float64, (3, 4), elements=_floats(-np.pi, np.pi)))
def test_s_to_theta_is_the_paper_angle_map(s):
    """theta = T q_s (jumpbot.coordinates) with q_s the reordered s."""
    q_s = np.concatenate([s[..., 1:], s[..., :1]], axis=-1)
    np.testing.assert_allclose(s_to_theta(s), q_s @ coordinates.angle_map(4).T, rtol=0,
                               atol=1e-14)


@pytest.mark.parametrize("phase,size", [("flight", 2 * 3 + 4), ("stance", 6), ("flat", 4),
                                        ("slide", 8)])
def test_vector_size(phase, size):
    assert vector_size(phase, 3) == size
    assert state_class(phase).phase == phase


def test_phases():
    assert PHASES == ("flight", "stance", "flat", "slide")
    assert [state_class(p) for p in PHASES] == [FlightState, StanceState, FlatState, SlideState]


def test_vector_layout_is_positions_then_rates():
    robot = ROBOTS["paper"]
    s, sd = np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0])
    fs = FlightState(s, [4.0, 5.0], sd, [6.0, 7.0])
    np.testing.assert_array_equal(fs.to_vector(), [0.1, 0.2, 0.3, 4, 5, 1, 2, 3, 6, 7])
    st_ = StanceState(s, sd, foot=(9.0, 0.0))
    np.testing.assert_array_equal(st_.to_vector(), np.r_[s, sd])
    fl = FlatState(s[1:], sd[1:], np.pi)
    np.testing.assert_array_equal(fl.to_vector(), np.r_[s[1:], sd[1:]])
    sl = SlideState(s, 4.0, sd, 6.0)
    np.testing.assert_array_equal(sl.to_vector(), np.r_[s, 4.0, sd, 6.0])
    assert FlightState.from_vector(robot, fs.to_vector()) == fs
    assert StanceState.from_vector(robot, st_.to_vector(), foot=(9.0, 0.0)) == st_
    assert FlatState.from_vector(robot, fl.to_vector(), foot_angle=np.pi) == fl
    assert SlideState.from_vector(robot, sl.to_vector()) == sl


@pytest.mark.parametrize("phase", PHASES)
@given(data=st.data())
def test_vector_round_trip(phase, data):
    robot, state = data.draw(states(phase))
    y = state.to_vector()
    assert y.shape == state.batch_shape + (vector_size(phase, robot.n),)
    extra = {"stance": {"foot": getattr(state, "foot", None)},
             "flat": {"foot": getattr(state, "foot", None),
                      "foot_angle": getattr(state, "foot_angle", None)}}.get(phase, {})
    assert type(state).from_vector(robot, y, **extra) == state


# --------------------------------------------------------------------------------------
# the paper's coordinates
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("phase", PHASES)
@given(data=st.data())
def test_paper_round_trip(phase, data):
    """state -> q_f / q_s -> state to 1e-15 (exactly where the map only reorders)."""
    robot, state = data.draw(states(phase))
    q, qd = state.to_paper(robot)
    size = robot.n + 2 if phase in ("flight", "slide") else robot.n
    assert q.shape == qd.shape == state.batch_shape + (size,)
    kwargs = {"foot": state.foot} if phase in ("stance", "flat") else {}
    back = type(state).from_paper(robot, q, qd, **kwargs)
    if phase == "slide":  # through the COM: rounding of the COM's size, 1e-15 relative
        scale = max(1.0, np.abs(q[..., -2:]).max(initial=0), np.abs(qd[..., -2:]).max(initial=0))
        assert_states_close(state, back, atol=1e-15 * scale)
    else:
        assert back == state


@pytest.mark.parametrize("phase", PHASES)
@given(data=st.data())
def test_paper_coordinates_agree_with_jumpbot_coordinates(phase, data):
    robot, state = data.draw(states(phase))
    theta, omega, com_pos, com_vel = state.absolute(robot)
    q, qd = state.to_paper(robot)
    if phase in ("flight", "slide"):
        q_ref, qd_ref = coordinates.to_flight_coordinates(robot, theta, omega, com_pos, com_vel)
    else:
        q_ref, qd_ref = coordinates.to_stance_coordinates(robot, theta, omega)
    np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-13)
    np.testing.assert_allclose(qd, qd_ref, rtol=0, atol=1e-13)


def test_paper_order_by_hand():
    """q_n = theta_1 is last in the paper's coordinates, first in s."""
    robot = ROBOTS["paper"]
    fs = FlightState([0.7, 0.1, 0.2], [1.0, 2.0], [7.0, 1.0, 2.0], [3.0, 4.0])
    q_f, qd_f = fs.to_paper(robot)
    np.testing.assert_array_equal(q_f, [0.1, 0.2, 0.7, 1.0, 2.0])
    np.testing.assert_array_equal(qd_f, [1.0, 2.0, 7.0, 3.0, 4.0])
    fl = FlatState([0.1, 0.2], [1.0, 2.0], np.pi)
    q_s, qd_s = fl.to_paper(robot)
    np.testing.assert_array_equal(q_s, [0.1, 0.2, np.pi])
    np.testing.assert_array_equal(qd_s, [1.0, 2.0, 0.0])


# --------------------------------------------------------------------------------------
# the absolute description and the kinematics
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("phase", PHASES)
@given(data=st.data())
def test_absolute_round_trip(phase, data):
    robot, state = data.draw(states(phase))
    theta, omega, com_pos, com_vel = state.absolute(robot)
    assert theta.shape == omega.shape == state.batch_shape + (robot.n,)
    assert com_pos.shape == com_vel.shape == state.batch_shape + (2,)
    back = type(state).from_absolute(robot, theta, omega, com_pos, com_vel)
    assert_states_close(state, back, atol=1e-13)
    if phase in ("stance", "flat"):  # the foot given: no COM needed
        back = type(state).from_absolute(robot, theta, omega, foot=state.foot)
        assert_states_close(state, back, atol=1e-13)


@pytest.mark.parametrize("phase", PHASES)
@given(data=st.data())
def test_absolute_agrees_with_kinematics(phase, data):
    robot, state = data.draw(states(phase))
    theta, omega, com_pos, com_vel = state.absolute(robot)
    foot = kinematics.foot_from_com(robot, theta, com_pos)
    foot_vel = kinematics.foot_velocity(robot, theta, omega, com_vel)
    # the COM as the mass-weighted mean of the links' COMs (an independent sum)
    links = kinematics.link_com_positions(robot, theta, foot)
    np.testing.assert_allclose(
        np.einsum("i,...id->...d", robot.masses, links) / robot.total_mass, com_pos,
        rtol=0, atol=1e-13)
    if phase in ("stance", "flat"):
        np.testing.assert_allclose(foot, state.foot, rtol=0, atol=1e-13)
        np.testing.assert_allclose(foot_vel, 0.0, rtol=0, atol=1e-13)
        np.testing.assert_allclose(com_pos, kinematics.com_position(robot, theta, state.foot),
                                   rtol=0, atol=0)
        np.testing.assert_allclose(com_vel, kinematics.com_velocity(robot, theta, omega),
                                   rtol=0, atol=0)
    if phase == "flat":
        np.testing.assert_array_equal(theta[..., 0], state.foot_angle)
        np.testing.assert_array_equal(omega[..., 0], 0.0)
    if phase == "slide":
        np.testing.assert_allclose(foot[..., 0], state.foot_x, rtol=0, atol=1e-13)
        np.testing.assert_allclose(foot[..., 1], 0.0, rtol=0, atol=1e-13)
        np.testing.assert_allclose(foot_vel[..., 0], state.foot_vx, rtol=0, atol=1e-13)
        np.testing.assert_allclose(foot_vel[..., 1], 0.0, rtol=0, atol=1e-13)


def test_standing_straight_up_by_hand():
    """All links vertical, foot at (0.5, 0): the COM is above the foot at the barycentre height."""
    robot = ROBOTS["paper"]
    st_ = StanceState([np.pi / 2, 0.0, 0.0], [0.0, 0.0, 0.0], foot=(0.5, 0.0))
    theta, omega, com_pos, com_vel = st_.absolute(robot)
    np.testing.assert_allclose(theta, np.pi / 2)
    heights = np.cumsum(np.r_[0.0, robot.lengths[:-1]]) + robot.com_ratios * robot.lengths
    y = np.dot(robot.masses, heights) / robot.total_mass
    np.testing.assert_allclose(com_pos, [0.5, y], atol=1e-14)
    np.testing.assert_allclose(com_vel, [0.0, 0.0], atol=0)
    # spinning as a rigid body about the foot: v_com = omega x r
    st2 = StanceState([np.pi / 2, 0.0, 0.0], [2.0, 0.0, 0.0], foot=(0.5, 0.0))
    np.testing.assert_allclose(st2.absolute(robot)[3], [-2.0 * y, 0.0], atol=1e-14)


# --------------------------------------------------------------------------------------
# the maps between phases
# --------------------------------------------------------------------------------------

@given(data=st.data())
def test_stance_to_flight_to_stance(data):
    robot, st_ = data.draw(states("stance"))
    fs = stance_to_flight(robot, st_)
    np.testing.assert_array_equal(fs.s, st_.s)
    np.testing.assert_array_equal(fs.sd, st_.sd)
    theta, omega, _, _ = fs.absolute(robot)
    # the foot's velocity (zero) is kept
    np.testing.assert_allclose(kinematics.foot_velocity(robot, theta, omega, fs.com_vel), 0.0,
                               atol=1e-13)
    # lift the foot to the ground level, then back
    grounded = StanceState(st_.s, st_.sd, np.stack([st_.foot[..., 0],
                                                    np.zeros(st_.batch_shape)], axis=-1))
    back = flight_to_stance(robot, stance_to_flight(robot, grounded))
    assert_states_close(grounded, back, atol=1e-13)


@given(data=st.data())
def test_flat_to_stance_to_flat(data):
    robot, fl = data.draw(states("flat"))
    st_ = flat_to_stance(robot, fl)
    np.testing.assert_array_equal(st_.s[..., 0], fl.foot_angle)
    np.testing.assert_array_equal(st_.sd[..., 0], 0.0)
    assert stance_to_flat(robot, st_) == fl


@given(data=st.data())
def test_slide_to_flight_to_slide(data):
    robot, sl = data.draw(states("slide"))
    fs = slide_to_flight(robot, sl)
    assert_states_close(sl, flight_to_slide(robot, fs), atol=1e-13)


@pytest.mark.parametrize("batch", [(5,), (2, 3)])
def test_batch_equals_one_by_one(batch):
    robot = ROBOTS["humanoid4"]
    rng = np.random.default_rng(1)
    n = robot.n
    st_ = StanceState(rng.uniform(-3, 3, batch + (n,)), rng.uniform(-3, 3, batch + (n,)),
                      np.stack([rng.uniform(-1, 1, batch), np.zeros(batch)], axis=-1))
    fs = stance_to_flight(robot, st_)
    back = flight_to_stance(robot, fs)
    for idx in np.ndindex(*batch):
        one = StanceState(st_.s[idx], st_.sd[idx], st_.foot[idx])
        assert st_[idx] == one
        f1 = stance_to_flight(robot, one)
        np.testing.assert_allclose(fs.to_vector()[idx], f1.to_vector(), rtol=0, atol=1e-15)
        np.testing.assert_allclose(back.foot[idx], flight_to_stance(robot, f1).foot, atol=1e-15)


def test_flight_to_stance_needs_foot_on_ground_and_at_rest():
    robot = ROBOTS["paper"]
    st_ = StanceState([1.0, 0.3, -0.4], [0.5, -0.2, 0.1])
    fs = stance_to_flight(robot, st_)
    moving = FlightState(fs.s, fs.com_pos, fs.sd, fs.com_vel + [0.1, 0.0])
    with pytest.raises(InputError, match="foot tip speed"):
        flight_to_stance(robot, moving)
    relaxed = flight_to_stance(robot, moving, require_rest=False)
    np.testing.assert_array_equal(relaxed.sd, st_.sd)
    high = FlightState(fs.s, fs.com_pos + [0.0, 1e-6], fs.sd, fs.com_vel)
    with pytest.raises(InputError, match="foot tip height"):
        flight_to_stance(robot, high)
    assert flight_to_stance(robot, high, tol=1e-5).foot[1] == pytest.approx(1e-6)
    # the foot position is taken from the state
    shifted = FlightState(fs.s, fs.com_pos + [2.5, 0.0], fs.sd, fs.com_vel)
    np.testing.assert_allclose(flight_to_stance(robot, shifted).foot, [2.5, 0.0], atol=1e-15)


def test_stance_to_flat_needs_a_flat_still_foot():
    robot = ROBOTS["paper"]
    with pytest.raises(InputError, match="theta_1"):
        stance_to_flat(robot, StanceState([0.1, 0.2, 0.3], [0.0, 0.0, 0.0]))
    with pytest.raises(InputError, match="omega_1"):
        stance_to_flat(robot, StanceState([np.pi, 0.2, 0.3], [0.1, 0.0, 0.0]))
    fl = stance_to_flat(robot, StanceState([np.pi - 1e-12, 0.2, 0.3], [1e-12, 0.0, 0.0]))
    assert fl.foot_angle == np.pi  # snapped
    with pytest.raises(InputError, match=r"state \(1,\)"):  # a batch names the bad state
        stance_to_flat(robot, StanceState([[0.0, 0.2, 0.3], [0.0, 0.2, 0.3]],
                                          [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]))


# --------------------------------------------------------------------------------------
# checks at construction
# --------------------------------------------------------------------------------------

PAPER = ROBOTS["paper"]
BAD = [
    (lambda: FlightState([0.1, 0.2], [0.0], [0.0, 0.0], [0.0, 0.0]), "FlightState.com_pos"),
    (lambda: FlightState([0.1, np.nan], [0, 0], [0, 0], [0, 0]), r"FlightState.s\[1\] = nan"),
    (lambda: FlightState([0.1, 0.2], [0, 0], [0, 0, 0], [0, 0]), "FlightState.sd"),
    (lambda: FlightState(0.1, [0, 0], [0], [0, 0]), "FlightState.s"),
    (lambda: StanceState([0.1, 0.2], [0.0, np.inf]), r"StanceState.sd\[1\] = inf"),
    (lambda: StanceState(["a", "b"], [0.0, 0.0]), "StanceState.s"),
    (lambda: StanceState([0.1, 0.2], [1j, 0.0]), "StanceState.sd"),
    (lambda: StanceState(np.zeros((3, 2)), np.zeros((4, 2))), "batch shapes"),
    (lambda: FlatState([0.1, 0.2], [0.0, 0.0], 0.5), "FlatState.foot_angle = 0.5"),
    (lambda: FlatState([0.1, 0.2], [0.0, 0.0], 0.0, foot=[0.0]), "FlatState.foot"),
    (lambda: SlideState([0.1], "x", [0.0], 0.0), "SlideState.foot_x"),
    (lambda: SlideState([0.1], 0.0, [0.0], np.nan), "SlideState.foot_vx"),
    (lambda: StanceState([0.1, 0.2], [0.0, 0.0]).absolute(PAPER), "n = 2 links"),
    (lambda: FlightState.from_vector(PAPER, np.zeros(9)), "FlightState vector y"),
    (lambda: StanceState.from_paper(PAPER, np.zeros(4), np.zeros(3)), "q_s"),
    (lambda: FlightState.from_absolute(PAPER, np.zeros(3), np.zeros(2), [0, 0], [0, 0]),
     "omega"),
    (lambda: StanceState.from_absolute(PAPER, np.zeros(3), np.ones(3), [0, 0], [5.0, 0.0]),
     "foot tip speed"),
    (lambda: SlideState.from_absolute(PAPER, np.zeros(3), np.zeros(3), [0, 1], [0, 0]),
     "foot tip height"),
    (lambda: FlatState.from_paper(PAPER, [0.1, 0.2, 0.3], [0, 0, 0]), "theta_1"),
    (lambda: state_class("jump"), "phase = 'jump'"),
    (lambda: vector_size("flight", 0), "n = 0"),
]


@pytest.mark.parametrize("make,match", BAD)
def test_invalid_inputs_give_one_line_input_errors(make, match):
    with pytest.raises(InputError, match=match) as info:
        make()
    assert "\n" not in str(info.value)


def test_a_huge_bad_value_gives_a_short_message():
    with pytest.raises(InputError) as info:
        StanceState(np.zeros((1000, 3)), np.full((1000, 3), np.nan))
    assert "\n" not in str(info.value) and len(str(info.value)) < 200


def test_states_are_frozen_and_own_their_arrays():
    s = np.array([0.1, 0.2, 0.3])
    st_ = StanceState(s, np.zeros(3))
    s[0] = 5.0  # the caller's array is copied
    assert st_.s[0] == 0.1
    with pytest.raises(dataclasses.FrozenInstanceError):
        st_.s = np.zeros(3)
    with pytest.raises(ValueError):
        st_.s[0] = 1.0
    assert st_ != StanceState(np.zeros(3), np.zeros(3))
    assert "StanceState" in repr(st_) and len(repr(StanceState(np.zeros((10**5, 3)),
                                                               np.zeros(3)))) < 100


def test_a_single_state_broadcasts_against_a_batch():
    st_ = StanceState(np.zeros((4, 3)), [1.0, 2.0, 3.0])
    assert st_.batch_shape == (4,) and st_.sd.shape == (4, 3) and st_.foot.shape == (4, 2)
    assert len(st_) == 4

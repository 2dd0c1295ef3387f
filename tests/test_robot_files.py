"""Robot TOML files and bad input (issue 2, items 1 and 9).

Every bad file raises :class:`jumpbot.RobotFileError` with a ONE-line message that names the
file and the field; every bad state raises :class:`jumpbot.InputError` naming the field.
The built-ins carry the paper's Table 1 and the MG995 servo as converted from its datasheet.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import jumpbot
from jumpbot import kinematics
from jumpbot.errors import InputError, JumpbotError, RobotFileError

GOOD = """\
name = "two"
gravity = 9.81

[[links]]
name = "foot"
length = 0.1
com_ratio = 0.5
mass = 0.2
inertia = 1e-4

[[links]]
name = "leg"
length = 0.3
com_ratio = 0.4
mass = 0.5
inertia = 2e-3

[[joints]]
name = "ankle"
lower = -1.0
upper = 1.0
actuator = { stall_torque = 1.0787, no_load_speed = 8.055 }
"""


def _write(tmp_path, text: str, name: str = "robot.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _replace(old: str, new: str, count: int = 1) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new, count)


def _expect_file_error(path, *fields: str) -> str:
    with pytest.raises(RobotFileError) as info:
        jumpbot.load_robot(path)
    msg = str(info.value)
    assert "\n" not in msg.strip(), msg
    assert str(path) in msg, msg
    for f in fields:
        assert f in msg, (f, msg)
    assert isinstance(info.value, JumpbotError) and isinstance(info.value, ValueError)
    return msg


def test_good_file_loads(tmp_path):
    robot = jumpbot.load_robot(_write(tmp_path, GOOD))
    assert robot.n == 2 and robot.name == "two" and robot.gravity == 9.81
    assert [lk.name for lk in robot.links] == ["foot", "leg"]
    assert robot.links[1].length == 0.3 and robot.links[1].com_ratio == 0.4
    assert robot.links[1].mass == 0.5 and robot.links[1].inertia == 2e-3
    j = robot.joints[0]
    assert (j.name, j.lower, j.upper) == ("ankle", -1.0, 1.0)
    assert j.actuator.stall_torque == 1.0787 and j.actuator.no_load_speed == 8.055
    assert robot.stance_pivot == "passive"
    # the same robot from plain data and as a path string
    assert jumpbot.robot_from_dict(robot.to_dict()) == robot
    assert jumpbot.load_robot(str(tmp_path / "robot.toml")) == robot


def test_gravity_defaults_to_9_81(tmp_path):
    robot = jumpbot.load_robot(_write(tmp_path, _replace("gravity = 9.81\n", "")))
    assert robot.gravity == 9.81


# --------------------------------------------------------------------------------------
# bad files: each names the file and the field, in one line
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("key", ["length", "com_ratio", "mass", "inertia", "name"])
def test_missing_link_key(tmp_path, key):
    text = "\n".join(line for i, line in enumerate(GOOD.splitlines())
                     if not (line.startswith(f"{key} =") and 10 < i < 20))  # the second link
    _expect_file_error(_write(tmp_path, text + "\n"), key, "links[2]")


def test_missing_top_level_keys(tmp_path):
    _expect_file_error(_write(tmp_path, _replace('name = "two"\n', "")), "name")
    no_links = "\n".join(GOOD.splitlines()[:2]) + "\n"
    _expect_file_error(_write(tmp_path, no_links, "nolinks.toml"), "links")
    _expect_file_error(_write(tmp_path, _replace('[[joints]]\nname = "ankle"\n', "[[joints]]\n"),
                              "nojointname.toml"), "name", "joints[1]")
    _expect_file_error(_write(tmp_path, _replace(", no_load_speed = 8.055", ""), "noact.toml"),
                       "no_load_speed", "joints[1]")


@pytest.mark.parametrize("field, value", [
    ("length", "0.0"), ("length", "-0.3"), ("mass", "0"), ("mass", "-0.5"),
    ("inertia", "0.0"), ("inertia", "-2e-3"),
])
def test_non_positive_link_values(tmp_path, field, value):
    old = {"length": "length = 0.3", "mass": "mass = 0.5", "inertia": "inertia = 2e-3"}[field]
    msg = _expect_file_error(_write(tmp_path, _replace(old, f"{field} = {value}")),
                             field, "links[2]")
    assert "> 0" in msg


@pytest.mark.parametrize("value", ["1.5", "-0.1", "1.0000001"])
def test_com_ratio_outside_unit_interval(tmp_path, value):
    msg = _expect_file_error(_write(tmp_path, _replace("com_ratio = 0.4", f"com_ratio = {value}")),
                             "com_ratio", "links[2]")
    assert "[0, 1]" in msg


@pytest.mark.parametrize("value", ["0.0", "1.0"])
def test_com_ratio_at_the_ends_is_allowed(tmp_path, value):
    robot = jumpbot.load_robot(_write(tmp_path, _replace("com_ratio = 0.4", f"com_ratio = {value}")))
    assert robot.links[1].com_ratio == float(value)


@pytest.mark.parametrize("old, new, field", [
    ("length = 0.3", "length = nan", "length"),
    ("mass = 0.5", "mass = inf", "mass"),
    ("inertia = 2e-3", "inertia = -inf", "inertia"),
    ("com_ratio = 0.4", "com_ratio = nan", "com_ratio"),
    ("gravity = 9.81", "gravity = inf", "gravity"),
    ("lower = -1.0", "lower = -inf", "lower"),
    ("upper = 1.0", "upper = nan", "upper"),
    ("stall_torque = 1.0787", "stall_torque = inf", "stall_torque"),
])
def test_non_finite_numbers(tmp_path, old, new, field):
    msg = _expect_file_error(_write(tmp_path, _replace(old, new)), field)
    assert "finite" in msg


def test_negative_gravity_and_bad_limits_and_actuator(tmp_path):
    _expect_file_error(_write(tmp_path, _replace("gravity = 9.81", "gravity = -9.81"), "g.toml"),
                       "gravity")
    _expect_file_error(_write(tmp_path, _replace("lower = -1.0", "lower = 2.0"), "lim.toml"),
                       "lower", "joints[1]")
    _expect_file_error(_write(tmp_path, _replace("stall_torque = 1.0787", "stall_torque = 0"),
                              "act.toml"), "stall_torque", "joints[1]")
    _expect_file_error(_write(tmp_path, _replace('gravity = 9.81', 'gravity = 9.81\n'
                                                 'stance_pivot = "springy"'), "piv.toml"),
                       "stance_pivot")


def test_wrong_number_of_joints(tmp_path):
    extra = GOOD + '\n[[joints]]\nname = "knee"\n'
    msg = _expect_file_error(_write(tmp_path, extra, "extra.toml"), "joints")
    assert "2 links" in msg and "1" in msg
    cut = GOOD.split("[[joints]]")[0]
    _expect_file_error(_write(tmp_path, cut, "missing.toml"), "joints")


@pytest.mark.parametrize("where, old, new", [
    ("top", "gravity = 9.81", "gravity = 9.81\ncolour = 1"),
    ("link", "mass = 0.5", "mass = 0.5\ncolour = 1"),
    ("joint", "lower = -1.0", "lower = -1.0\ncolour = 1"),
    ("actuator", "no_load_speed = 8.055 ", "no_load_speed = 8.055, colour = 1 "),
])
def test_unknown_keys(tmp_path, where, old, new):
    msg = _expect_file_error(_write(tmp_path, _replace(old, new)), "colour")
    want = {"top": None, "link": "links[2]", "joint": "joints[1]", "actuator": "actuator"}[where]
    if want:
        assert want in msg


def test_misspelt_key_is_unknown_not_missing(tmp_path):
    _expect_file_error(_write(tmp_path, _replace("com_ratio = 0.4", "com_ration = 0.4")),
                       "com_ration")


@pytest.mark.parametrize("old, new, field", [
    ("length = 0.3", 'length = "long"', "length"),
    ("mass = 0.5", "mass = true", "mass"),
    ('name = "leg"', "name = 3", "name"),
    ('name = "two"', "name = [1]", "name"),
    ("gravity = 9.81", 'gravity = "earth"', "gravity"),
    ("upper = 1.0", "upper = [1.0]", "upper"),
    ("actuator = { stall_torque = 1.0787, no_load_speed = 8.055 }", "actuator = 5", "actuator"),
    ("inertia = 2e-3", "inertia = { value = 2e-3 }", "inertia"),
])
def test_wrong_types(tmp_path, old, new, field):
    _expect_file_error(_write(tmp_path, _replace(old, new)), field)


def test_links_and_joints_must_be_arrays_of_tables(tmp_path):
    text = 'name = "x"\nlinks = 5\n'
    _expect_file_error(_write(tmp_path, text, "l.toml"), "links")
    text = 'name = "x"\nlinks = [5]\n'
    _expect_file_error(_write(tmp_path, text, "l2.toml"), "links[1]")
    text = GOOD.split("[[links]]")[0] + "joints = 3\n" + "[[links]]" + GOOD.split("[[links]]", 1)[1]
    _expect_file_error(_write(tmp_path, text.split("[[joints]]")[0], "j.toml"), "joints")


def test_non_existent_file(tmp_path):
    path = tmp_path / "nowhere" / "robot.toml"
    msg = _expect_file_error(path)
    assert "paper" in msg  # it also names the built-ins one could mean


def test_unknown_builtin_name():
    with pytest.raises(RobotFileError) as info:
        jumpbot.load_robot("paperr")
    msg = str(info.value)
    assert "\n" not in msg and "paperr" in msg and "humanoid4" in msg


@pytest.mark.parametrize("text", [
    "name = \n", "[[links]\nname = 'a'\n", 'name = "a"\nname = "b"\n', "length = 0.1.2\n",
])
def test_invalid_toml(tmp_path, text):
    msg = _expect_file_error(_write(tmp_path, text))
    assert "TOML" in msg


def test_directory_is_not_a_robot_file(tmp_path):
    _expect_file_error(tmp_path)


def test_undecodable_file(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00name = 1")
    _expect_file_error(path)


# --------------------------------------------------------------------------------------
# the accepted layouts
# --------------------------------------------------------------------------------------

def test_inline_actuator_and_sub_table_agree(tmp_path):
    inline = jumpbot.load_robot(_write(tmp_path, GOOD, "inline.toml"))
    sub = _replace("actuator = { stall_torque = 1.0787, no_load_speed = 8.055 }\n",
                   "\n[joints.actuator]\nstall_torque = 1.0787\nno_load_speed = 8.055\n")
    table = jumpbot.load_robot(_write(tmp_path, sub, "table.toml"))
    assert table.joints[0].actuator == inline.joints[0].actuator
    assert table.joints[0].actuator == jumpbot.Actuator(1.0787, 8.055)
    assert table == inline  # (source differs and is not compared)


def test_joint_without_actuator_or_limits(tmp_path):
    text = _replace("lower = -1.0\nupper = 1.0\nactuator = { stall_torque = 1.0787, "
                    "no_load_speed = 8.055 }\n", "")
    robot = jumpbot.load_robot(_write(tmp_path, text))
    j = robot.joints[0]
    assert j.actuator is None and j.lower is None and j.upper is None
    assert robot.joint_lower[0] == -np.inf and robot.joint_upper[0] == np.inf


ONE_LINK = """\
name = "stick"

[[links]]
name = "stick"
length = 1.0
com_ratio = 0.5
mass = 1.0
inertia = 0.0833
"""


@pytest.mark.parametrize("joints", ["", "joints = []\n"])
def test_one_link_robot(tmp_path, joints):
    text = ONE_LINK.replace('name = "stick"\n', 'name = "stick"\n' + joints, 1)
    robot = jumpbot.load_robot(_write(tmp_path, text))
    assert robot.n == 1 and robot.joints == ()
    assert robot.joint_selector.shape == (0, 1)
    assert_close(kinematics.com_position(robot, [0.0]), [0.5, 0.0])


def test_one_link_robot_with_a_joint_is_rejected(tmp_path):
    text = ONE_LINK + '\n[[joints]]\nname = "extra"\n'
    _expect_file_error(_write(tmp_path, text), "joints")


def assert_close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-15)


# --------------------------------------------------------------------------------------
# the built-ins
# --------------------------------------------------------------------------------------

def test_builtins_are_listed():
    names = jumpbot.builtin_robots()
    assert {"paper", "humanoid4"} <= set(names)
    assert all(isinstance(d, str) and d for d in names.values())


def test_paper_robot_is_table_1():
    """paper.md Table 1: l (m), alpha, m (kg), I (kg m^2); MG995 from its datasheet."""
    robot = jumpbot.load_robot("paper")
    assert robot.n == 3 and len(robot.joints) == 2
    assert robot.gravity == 9.81
    np.testing.assert_array_equal(robot.lengths, [0.06, 0.11, 0.16])
    np.testing.assert_array_equal(robot.com_ratios, [0.5, 0.4, 0.6])
    np.testing.assert_array_equal(robot.masses, [0.01, 0.08, 0.26])
    np.testing.assert_array_equal(robot.inertias, [3.75e-5, 6.67e-4, 6.67e-4])
    stall = 11 * 9.80665 * 0.01  # 11 kg cm
    speed = (math.pi / 3) / 0.13  # 0.13 s / 60 deg
    for j in robot.joints:
        assert j.actuator is not None
        assert math.isclose(j.actuator.stall_torque, stall, rel_tol=1e-4)
        assert math.isclose(j.actuator.no_load_speed, speed, rel_tol=1e-4)
        assert j.actuator.stall_torque == 1.0787 and j.actuator.no_load_speed == 8.055
        assert math.isclose(j.lower, -math.pi / 2, rel_tol=1e-15)
        assert math.isclose(j.upper, math.pi / 2, rel_tol=1e-15)
    assert robot.source == "built-in:paper"


def test_humanoid4_follows_winter_table_4_1():
    """A 70 kg, 1.75 m adult from Winter (2009) Table 4.1 (Dempster): both legs lumped.

    Per segment: mass fraction, length / height, COM from the lower end / length, radius of
    gyration about the COM / length (shank and thigh COM 0.433 from the upper joint).
    """
    M, Hgt = 70.0, 1.75
    winter = {  # name: (mass fraction, length / H, COM ratio from below, k_cg / length)
        "foot": (2 * 0.0145, 0.152, 0.500, 0.475),
        "shank": (2 * 0.0465, 0.246, 1 - 0.433, 0.302),
        "thigh": (2 * 0.100, 0.245, 1 - 0.433, 0.323),
        "torso": (0.678, 0.288, 0.626, 0.496),
    }
    robot = jumpbot.load_robot("humanoid4")
    assert [lk.name for lk in robot.links] == list(winter)
    for lk, (frac, lh, ratio, k) in zip(robot.links, winter.values()):
        assert math.isclose(lk.mass, frac * M, rel_tol=1e-3), lk
        assert math.isclose(lk.length, lh * Hgt, rel_tol=1e-3), lk
        assert math.isclose(lk.com_ratio, ratio, rel_tol=1e-3), lk
        assert math.isclose(lk.inertia, frac * M * (k * lh * Hgt) ** 2, rel_tol=1e-3), lk
    assert math.isclose(robot.total_mass, M * (2 * 0.0145 + 2 * 0.0465 + 2 * 0.1 + 0.678),
                        rel_tol=1e-9)
    assert len(robot.joints) == 3
    assert np.all(robot.joint_lower < robot.joint_upper)


# --------------------------------------------------------------------------------------
# immutability
# --------------------------------------------------------------------------------------

def test_robot_is_frozen():
    robot = jumpbot.load_robot("paper")
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.gravity = 0.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.links[0].mass = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.joints[0].actuator.stall_torque = 5.0  # type: ignore[union-attr]
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.joints[0].lower = 0.0  # type: ignore[misc]
    assert isinstance(robot.links, tuple) and isinstance(robot.joints, tuple)
    for name in ("masses", "lengths", "com_ratios", "inertias", "com_offsets",
                 "barycentric_offsets", "flight_inertia_coeffs", "stance_inertia_coeffs",
                 "joint_selector", "joint_lower", "joint_upper"):
        arr = getattr(robot, name)
        with pytest.raises(ValueError):
            arr[...] = 0.0
    assert robot == jumpbot.load_robot("paper")
    hash(robot)  # usable as a cache key


def test_replace_makes_a_validated_variant():
    robot = jumpbot.load_robot("paper")
    heavy = dataclasses.replace(robot, gravity=20.0)
    assert heavy.gravity == 20.0 and robot.gravity == 9.81
    with pytest.raises(RobotFileError, match="gravity"):
        dataclasses.replace(robot, gravity=-1.0)
    with pytest.raises(RobotFileError, match="mass"):
        dataclasses.replace(robot, links=(dataclasses.replace(robot.links[0], mass=0.0),)
                            + robot.links[1:])
    with pytest.raises(RobotFileError, match="joints"):
        dataclasses.replace(robot, joints=robot.joints[:1])


# --------------------------------------------------------------------------------------
# bad states: InputError naming the field
# --------------------------------------------------------------------------------------

PAPER = jumpbot.load_robot("paper")
GOOD_STATE = {"theta": [0.0, 1.2, 2.0], "omega": [0.0, 0.1, -0.2], "tau": [0.1, -0.1]}


def _bad_calls(field, value):
    s = dict(GOOD_STATE, **{field: value})
    th, om, ta = s["theta"], s["omega"], s["tau"]
    yield lambda: jumpbot.forward_dynamics(PAPER, "flight", th, om, ta)
    yield lambda: jumpbot.forward_dynamics(PAPER, "stance", th, om, ta)
    yield lambda: jumpbot.forward_dynamics(PAPER, "flat", th, om, ta)
    if field != "tau":
        yield lambda: jumpbot.inverse_dynamics(PAPER, "stance", th, om, [0.0, 0.0, 0.0])
        yield lambda: jumpbot.kinetic_energy(PAPER, th, om)
        yield lambda: jumpbot.angular_momentum_com(PAPER, th, om)
        yield lambda: kinematics.com_velocity(PAPER, th, om)
    if field == "theta":
        yield lambda: kinematics.joint_positions(PAPER, th)
        yield lambda: kinematics.com_position(PAPER, th)
        yield lambda: kinematics.com_jacobian(PAPER, th)
        yield lambda: jumpbot.potential_energy(PAPER, th)


@pytest.mark.parametrize("field, value", [
    ("theta", [0.0, 1.0]), ("theta", [0.0, 1.0, 2.0, 3.0]), ("theta", [0.0, np.nan, 2.0]),
    ("theta", [0.0, np.inf, 2.0]), ("theta", 1.0), ("theta", [[0.0, 1.0]]),
    ("omega", [0.0, 0.1]), ("omega", [0.0, np.nan, 0.1]), ("omega", [0.0, 0.0, -np.inf]),
    ("tau", [0.1]), ("tau", [0.1, 0.2, 0.3]), ("tau", [np.nan, 0.0]), ("tau", [0.0, np.inf]),
    ("theta", ["a", "b", "c"]),
])
def test_bad_states_raise_input_error(field, value):
    for call in _bad_calls(field, value):
        with pytest.raises(InputError) as info:
            call()
        msg = str(info.value)
        assert "\n" not in msg, msg
        assert field in msg, msg


def test_bad_batch_states_name_the_field():
    theta = np.zeros((4, 3))
    theta[2, 1] = np.nan
    with pytest.raises(InputError, match="theta"):
        jumpbot.forward_dynamics(PAPER, "flight", theta, np.zeros((4, 3)), np.zeros((4, 2)))
    with pytest.raises(InputError, match="omega"):
        jumpbot.forward_dynamics(PAPER, "stance", np.zeros((4, 3)), np.full((4, 3), np.nan),
                                 np.zeros((4, 2)))
    with pytest.raises(InputError):  # batch shapes that do not broadcast
        jumpbot.forward_dynamics(PAPER, "flight", np.zeros((4, 3)), np.zeros((5, 3)),
                                 np.zeros(2))


def test_bad_com_vel_phase_and_flat_state():
    with pytest.raises(InputError, match="com_vel"):
        jumpbot.forward_dynamics(PAPER, "flight", GOOD_STATE["theta"], GOOD_STATE["omega"],
                                 GOOD_STATE["tau"], com_vel=[0.0, np.nan])
    with pytest.raises(InputError, match="com_vel"):
        jumpbot.forward_dynamics(PAPER, "flight", GOOD_STATE["theta"], GOOD_STATE["omega"],
                                 GOOD_STATE["tau"], com_vel=[0.0, 1.0, 2.0])
    with pytest.raises(InputError, match="phase"):
        jumpbot.forward_dynamics(PAPER, "swim", *GOOD_STATE.values())
    with pytest.raises(InputError, match="phase"):
        jumpbot.inverse_dynamics(PAPER, "swim", [0, 0, 0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(InputError, match=r"theta\[0\]"):
        jumpbot.forward_dynamics(PAPER, "flat", [0.3, 1.0, 2.0], [0, 0, 0], [0, 0])
    with pytest.raises(InputError, match=r"omega\[0\]"):
        jumpbot.forward_dynamics(PAPER, "flat", [0.0, 1.0, 2.0], [0.5, 0, 0], [0, 0])
    # theta_1 = pi (foot pointing -x) is a flat foot too
    jumpbot.forward_dynamics(PAPER, "flat", [np.pi, 1.0, 2.0], [0, 0, 0], [0, 0])
    stick = jumpbot.robot_from_dict({"name": "stick", "links": [
        {"name": "s", "length": 1.0, "com_ratio": 0.5, "mass": 1.0, "inertia": 0.08}]})
    with pytest.raises(InputError, match="single link|n >= 2") as info:
        jumpbot.forward_dynamics(stick, "flat", [0.0], [0.0], [])
    assert "\n" not in str(info.value)


def test_duplicate_link_or_joint_names_are_refused():
    base = jumpbot.load_robot("paper").to_dict()
    dup = dict(base, links=[dict(lk) for lk in base["links"]])
    dup["links"][2]["name"] = dup["links"][0]["name"]
    with pytest.raises(jumpbot.RobotFileError, match=r"links\[3\]\.name.*unique") as info:
        jumpbot.robot_from_dict(dup, source="dup.toml")
    assert "\n" not in str(info.value) and "dup.toml" in str(info.value)
    dupj = dict(base, joints=[dict(j) for j in base["joints"]])
    dupj["joints"][1]["name"] = dupj["joints"][0]["name"]
    with pytest.raises(jumpbot.RobotFileError, match=r"joints\[2\]\.name.*unique"):
        jumpbot.robot_from_dict(dupj)


# --------------------------------------------------------------------------------------
# issue 12: the robot as a whole, TOML numbers beyond a float, odd files
# --------------------------------------------------------------------------------------

def _links_changed(**changes):
    base = jumpbot.load_robot("paper").to_dict()
    return dict(base, links=[dict(lk, **changes) for lk in base["links"]])


def test_total_mass_must_be_finite():
    with pytest.raises(RobotFileError, match=r"total mass = inf.*finite") as info:
        jumpbot.robot_from_dict(_links_changed(mass=1e308))
    assert "\n" not in str(info.value)


def test_subnormal_inertia_is_refused():
    with pytest.raises(RobotFileError, match=r"links\[1\] \(foot\): inertia = 1e-320.*subnormal"):
        jumpbot.robot_from_dict(_links_changed(inertia=1e-320))
    jumpbot.robot_from_dict(_links_changed(inertia=1e-300))  # tiny but normal: a point mass


def test_products_that_overflow_are_refused():
    with pytest.raises(RobotFileError, match="overflows"):
        jumpbot.robot_from_dict(_links_changed(length=1e200))


def test_near_singular_robot_names_the_link():
    d = jumpbot.load_robot("paper").to_dict()
    d["links"][0].update(inertia=1e-20, length=1e-10)
    with pytest.raises(RobotFileError, match=r"links\[1\] \(foot\).*near-singular.*1e\+12") as info:
        jumpbot.robot_from_dict(d, source="tiny.toml")
    assert "too large" not in str(info.value) and "\n" not in str(info.value)
    d = jumpbot.load_robot("paper").to_dict()
    d["links"][0].update(mass=1e-20, inertia=1e-20)  # a massless foot cannot turn in flight
    with pytest.raises(RobotFileError, match=r"links\[1\].*flight mass matrix is near-singular"):
        jumpbot.robot_from_dict(d)


@pytest.mark.parametrize("digits", [400, 5000])
def test_integers_beyond_a_float_are_one_line_errors(tmp_path, digits):
    msg = _expect_file_error(_write(tmp_path, _replace("mass = 0.5", "mass = " + "9" * digits)))
    assert ("mass" in msg) == (digits == 400)  # 5000 digits: tomllib itself refuses the number
    assert "too" in msg and len(msg) < 300


def test_deep_nesting_is_a_one_line_error(tmp_path):
    msg = _expect_file_error(_write(tmp_path, GOOD + "x = " + "[" * 100000 + "]" * 100000 + "\n"))
    assert "nested" in msg


def test_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert jumpbot.load_robot(path) == jumpbot.load_robot(_write(tmp_path, GOOD, "plain.toml"))


def test_directory_says_it_is_a_directory(tmp_path):
    msg = _expect_file_error(tmp_path)
    assert "is a directory" in msg and "no such file" not in msg


@pytest.mark.parametrize("name", [["a"], {"a": 1}, 3, None, ""])
def test_python_built_robot_names_must_be_strings(name):
    with pytest.raises(RobotFileError, match=r"links\[1\]\.name") as info:
        jumpbot.Robot(name="x", links=(jumpbot.Link(name, 1.0, 0.5, 1.0, 0.1),))
    assert "\n" not in str(info.value)
    two = (jumpbot.Link("a", 1.0, 0.5, 1.0, 0.1), jumpbot.Link("b", 1.0, 0.5, 1.0, 0.1))
    with pytest.raises(RobotFileError, match=r"joints\[1\]\.name"):
        jumpbot.Robot(name="x", links=two, joints=(jumpbot.Joint(name),))


def test_python_built_robot_parts_are_checked_and_kept_as_tuples():
    link = jumpbot.Link("a", 1.0, 0.5, 1.0, 0.1)
    robot = jumpbot.Robot(name="x", links=[link])  # a list is kept as a tuple: hashable
    assert robot.links == (link,)
    hash(robot)
    with pytest.raises(RobotFileError, match=r"links\[1\] = 5: must be a jumpbot.Link"):
        jumpbot.Robot(name="x", links=(5,))
    with pytest.raises(RobotFileError, match="links = None"):
        jumpbot.Robot(name="x", links=None)
    with pytest.raises(RobotFileError, match="mass"):
        jumpbot.Robot(name="x", links=(jumpbot.Link("a", 1.0, 0.5, 10 ** 400, 0.1),))
    # numpy numbers are numbers
    jumpbot.Robot(name="x", links=(jumpbot.Link("a", np.float32(1.0), 0.5, np.int64(1), 0.1),))


def test_builtin_robot_text_round_trips(tmp_path):
    from jumpbot.model import builtin_robot_text

    for name in jumpbot.builtin_robots():
        path = _write(tmp_path, builtin_robot_text(name), f"{name}.toml")
        assert jumpbot.load_robot(path) == jumpbot.load_robot(name)
    with pytest.raises(RobotFileError, match="built-in"):
        builtin_robot_text("nope")

"""The bad-input corpus of issue 12, kept as a test: every case with its expected outcome.

Each case is one Python call or one command line, and one of:

* a clear error: a :class:`jumpbot.JumpbotError` (``InputError`` / ``RobotFileError``, both
  ``ValueError`` subclasses) whose message is ONE line and contains the listed words (the
  field, the value, what is allowed); on the command line exit status 2, nothing on stdout
  and one line on stderr, never a traceback;
* a valid edge input that must succeed (and, where listed, give the right answer).

Cases whose fix belongs to files outside this corpus' own work carry
``xfail(strict=True, reason="fixed by the simulation-core work: <file>")``: the moment the
fix lands they XPASS, which fails the run, and the mark must go.

Everything here is cheap (no simulation beyond a few steps, no study): the file runs in
well under 30 s once the numba kernels are cached.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import JumpbotError, RobotFileError

PAPER = jumpbot.load_robot("paper")
TH, OM, TAU = [0.2, 1.2, 2.0], [0.0, 0.1, -0.2], [0.1, -0.1]


# --------------------------------------------------------------------------------------
# robot files
# --------------------------------------------------------------------------------------

from tests.test_robot_files import GOOD  # noqa: E402  (the same valid two-link file)


def _sub(old: str, new: str) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new, 1)


def _both_links(key: str, value: str) -> str:
    lines = GOOD.splitlines()
    return "\n".join(f"{key} = {value}" if ln.startswith(f"{key} =") and i > 3 else ln
                     for i, ln in enumerate(lines)) + "\n"


# name: (file content as str or bytes, words the message must contain; None: it loads)
FILES: dict[str, tuple[str | bytes, tuple[str, ...] | None]] = {
    "int400": (_sub("mass = 0.5", "mass = " + "9" * 400), ("mass", "400 digits", "float")),
    "negint400": (_sub("gravity = 9.81", "gravity = -" + "9" * 400), ("gravity", "float")),
    "int5000": (_sub("mass = 0.5", "mass = " + "9" * 5000), ("too long", "digits")),
    "nested_array": (GOOD + "x = " + "[" * 100_000 + "]" * 100_000 + "\n", ("nested",)),
    "nested_table": (GOOD + "x = " + "{a = " * 50_000 + "1" + "}" * 50_000 + "\n",
                     ("nested",)),
    "total_mass_inf": (_both_links("mass", "1e308") + '\n[[links]]\nname = "top"\n'
                       "length = 0.1\ncom_ratio = 0.5\nmass = 1e308\ninertia = 1.0\n"
                       '[[joints]]\nname = "hip"\n', ("total mass", "inf", "finite")),
    "inertia_subnormal": (_both_links("inertia", "1e-320"), ("inertia", "1e-320", "subnormal")),
    "length_overflow": (_sub("length = 0.3", "length = 1e200"), ("overflows",)),
    "near_singular": (_sub("length = 0.1", "length = 1e-10").replace("inertia = 1e-4",
                                                                       "inertia = 1e-20"),
                      ("links[1]", "near-singular", "condition number", "1e+12")),
    "massless_foot": (_sub("mass = 0.2", "mass = 1e-20").replace("inertia = 1e-4",
                                                                   "inertia = 1e-20"),
                      ("links[1]", "flight mass matrix", "near-singular")),
    "mass_nan": (_sub("mass = 0.5", "mass = nan"), ("mass", "finite")),
    "mass_inf": (_sub("mass = 0.5", "mass = inf"), ("mass", "finite")),
    "inertia_neg_inf": (_sub("inertia = 2e-3", "inertia = -inf"), ("inertia", "finite")),
    "mass_zero": (_sub("mass = 0.5", "mass = 0"), ("mass", "> 0")),
    "mass_negative": (_sub("mass = 0.5", "mass = -0.5"), ("mass", "> 0")),
    "length_zero": (_sub("length = 0.3", "length = 0.0"), ("length", "> 0")),
    "com_ratio_high": (_sub("com_ratio = 0.4", "com_ratio = 1.5"), ("com_ratio", "[0, 1]")),
    "com_ratio_low": (_sub("com_ratio = 0.4", "com_ratio = -0.1"), ("com_ratio", "[0, 1]")),
    "gravity_negative": (_sub("gravity = 9.81", "gravity = -9.81"), ("gravity", ">= 0")),
    "gravity_string": (_sub("gravity = 9.81", 'gravity = "earth"'), ("gravity", "number")),
    "pivot_unknown": (_sub("gravity = 9.81", 'gravity = 9.81\nstance_pivot = "springy"'),
                      ("stance_pivot", "passive")),
    "pivot_number": (_sub("gravity = 9.81", "gravity = 9.81\nstance_pivot = 3"),
                     ("stance_pivot",)),
    "link_name_int": (_sub('name = "leg"', "name = 3"), ("links[2]", "name")),
    "link_name_array": (_sub('name = "leg"', 'name = ["leg"]'), ("links[2]", "name")),
    "link_name_empty": (_sub('name = "leg"', 'name = ""'), ("links[2].name", "non-empty")),
    "robot_name_array": (_sub('name = "two"', "name = [1]"), ("name",)),
    "duplicate_link_names": (_sub('name = "leg"', 'name = "foot"'), ("links[2].name", "unique")),
    "unknown_key": (_sub("mass = 0.5", "mass = 0.5\ncolour = 1"), ("colour", "allowed")),
    "misspelt_key": (_sub("com_ratio = 0.4", "com_ration = 0.4"), ("com_ration",)),
    "mass_bool": (_sub("mass = 0.5", "mass = true"), ("mass", "number")),
    "mass_date": (_sub("mass = 0.5", "mass = 1979-05-27"), ("mass", "number")),
    "mass_array": (_sub("mass = 0.5", "mass = [0.5]"), ("mass", "number")),
    "mass_table": (_sub("mass = 0.5", "mass = { kg = 0.5 }"), ("mass", "number")),
    "mass_string": (_sub("mass = 0.5", 'mass = "0.5"'), ("mass", "number")),
    "missing_mass": (_sub("mass = 0.5\n", ""), ("links[2]", "mass")),
    "links_number": ('name = "x"\nlinks = 5\n', ("links",)),
    "links_empty": ('name = "x"\nlinks = []\n', ("links",)),
    "links_of_numbers": ('name = "x"\nlinks = [5]\n', ("links[1]", "table")),
    "joints_number": (GOOD.split("[[links]]")[0] + "joints = 3\n[[links]]"
                      + GOOD.split("[[links]]", 1)[1].split("[[joints]]")[0], ("joints",)),
    "too_many_joints": (GOOD + '\n[[joints]]\nname = "knee"\n', ("joints", "2 links")),
    "too_few_joints": (GOOD.split("[[joints]]")[0], ("joints", "exactly 1")),
    "limits_crossed": (_sub("lower = -1.0", "lower = 2.0"), ("lower", "below upper")),
    "stall_zero": (_sub("stall_torque = 1.0787", "stall_torque = 0"), ("stall_torque", "> 0")),
    "actuator_number": (_sub("actuator = { stall_torque = 1.0787, no_load_speed = 8.055 }",
                             "actuator = 5"), ("actuator", "table")),
    "actuator_missing_key": (_sub(", no_load_speed = 8.055", ""), ("no_load_speed",)),
    "toml_syntax": ("name = \n", ("TOML",)),
    "toml_duplicate_key": ('name = "a"\nname = "b"\n', ("TOML",)),
    "toml_unclosed_table": ("[[links]\nname = 'a'\n", ("TOML",)),
    "empty_file": ("", ("missing key", "links")),
    "latin1": (GOOD.replace('"leg"', '"l\xe9g"').encode("latin-1"), ("UTF-8",)),
    "binary": (b"\x00\xff\xfe\x00name = 1", ("cannot read",)),
    # valid edge inputs
    "good": (GOOD, None),
    "bom": (b"\xef\xbb\xbf" + GOOD.encode(), None),
    "crlf": (GOOD.replace("\n", "\r\n").encode(), None),
    "int_mass": (_sub("mass = 0.5", "mass = 1"), None),
    "com_ratio_ends": (_sub("com_ratio = 0.4", "com_ratio = 1.0").replace(
        "com_ratio = 0.5", "com_ratio = 0.0"), None),
    "point_mass_inertia": (_both_links("inertia", "1e-300"), None),
    "heavy": (_both_links("mass", "1e6"), None),
    "zero_gravity": (_sub("gravity = 9.81", "gravity = 0.0"), None),
    "no_limits_no_actuator": (_sub("lower = -1.0\nupper = 1.0\nactuator = { stall_torque = "
                                   "1.0787, no_load_speed = 8.055 }\n", ""), None),
    "actuated_pivot": (_sub("gravity = 9.81", 'gravity = 9.81\nstance_pivot = "actuated"'),
                       None),
    "unicode_names": (_sub('name = "leg"', 'name = "Unterschenkel \u00fc"'), None),
    "sub_table_actuator": (_sub("actuator = { stall_torque = 1.0787, no_load_speed = 8.055 }\n",
                                "\n[joints.actuator]\nstall_torque = 1.0787\n"
                                "no_load_speed = 8.055\n"), None),
}


def _write_files(tmp: Path) -> dict[str, str]:
    paths = {}
    for name, (content, _) in FILES.items():
        path = tmp / f"{name}.toml"
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        paths[name] = str(path)
    (tmp / "folder").mkdir()
    paths["folder"] = str(tmp / "folder")
    paths["missing"] = str(tmp / "nowhere" / "robot.toml")
    paths["tmp"] = str(tmp)
    return paths


def _expect_error(call: Callable[[], object], words, exc=JumpbotError) -> str:
    with pytest.raises(exc) as info:
        call()
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert msg and "\n" not in msg, msg
    assert len(msg) < 400, msg
    for w in words:
        assert w in msg, (w, msg)
    return msg


@pytest.mark.parametrize("name", sorted(FILES))
def test_robot_file(tmp_path, name):
    paths = _write_files(tmp_path)
    words = FILES[name][1]
    if words is None:
        robot = jumpbot.load_robot(paths[name])
        assert robot.n >= 2
        if name in ("bom", "crlf"):  # the same robot as the plain file
            assert robot == jumpbot.load_robot(paths["good"])
        return
    msg = _expect_error(lambda: jumpbot.load_robot(paths[name]), words, RobotFileError)
    assert paths[name] in msg  # names the file
    assert "too large" not in msg or "near" not in name


@pytest.mark.parametrize("which, words", [
    ("folder", ("is a directory",)),
    ("missing", ("no such file", "paper")),
])
def test_not_a_robot_file(tmp_path, which, words):
    paths = _write_files(tmp_path)
    msg = _expect_error(lambda: jumpbot.load_robot(paths[which]), words, RobotFileError)
    if which == "folder":
        assert "no such file" not in msg


# --------------------------------------------------------------------------------------
# Python calls
# --------------------------------------------------------------------------------------

def _link(name="a", **kw):
    d = dict(length=1.0, com_ratio=0.5, mass=1.0, inertia=0.1) | kw
    return jumpbot.Link(name, **d)


TWO = (_link("a"), _link("b"))


def _robot(**kw):
    return jumpbot.Robot(**({"name": "x", "links": TWO, "joints": (jumpbot.Joint("j"),)} | kw))


def _paper_links(**changes):
    return tuple(dataclasses.replace(lk, **changes) for lk in PAPER.links)


def _fd(*args, **kw):
    return lambda: jumpbot.forward_dynamics(PAPER, *args, **kw)


def _flight(**kw):
    args = dict(theta=TH, omega=OM, com_pos=[0.0, 0.5], com_vel=[0.0, 1.0], duration=0.01)
    args.update(kw)
    start = tuple(args.pop(k) for k in ("theta", "omega", "com_pos", "com_vel"))
    solver = {k: args.pop(k) for k in ("method", "rtol", "atol") if k in args}
    # the Solver is built inside the call: it refuses a bad option when it is built
    return lambda: jumpbot.simulate_flight(
        PAPER, start, solver=jumpbot.Solver(**solver) if solver else None, **args)


def _landing(**kw):
    """best_landing_posture with its search settings and ground built inside the call (they
    refuse a bad value when they are built)."""
    search = {k: kw.pop(k) for k in ("seed", "popsize", "maxiter", "tol") if k in kw}
    ground = {k: kw.pop(k) for k in ("restitution", "contact") if k in kw}

    def call():
        return jumpbot.best_landing_posture(
            PAPER, [0.0, -1.0], 0.0, search=jumpbot.PostureSearch(**search),
            ground=jumpbot.Ground(**{"contact": "frictionless", **ground}), **kw)
    return call


def _unc(text):
    from jumpbot.uncertainty import parse_uncertainty

    return lambda: parse_uncertainty(text)


def _servo(s, w):
    from jumpbot.servo import ServoLimits

    return lambda: ServoLimits(s, w)


def _study(**kw):
    from jumpbot import shock

    return lambda: shock.run_study(PAPER, quick=True, progress=None, **kw)


CPLX = np.array(TH, dtype=complex)

# (id, call, words) for errors
PY_ERRORS = [
    # a Robot built in Python
    ("robot-link-name-list", lambda: jumpbot.Robot("x", (_link(["a"]),)), ("links[1].name",)),
    ("robot-link-name-dict", lambda: jumpbot.Robot("x", (_link({"a": 1}),)), ("links[1].name",)),
    ("robot-link-name-int", lambda: jumpbot.Robot("x", (_link(3),)), ("links[1].name",)),
    ("robot-link-name-none", lambda: jumpbot.Robot("x", (_link(None),)), ("links[1].name",)),
    ("robot-joint-name-list", lambda: _robot(joints=(jumpbot.Joint(["j"]),)),
     ("joints[1].name",)),
    ("robot-duplicate-names", lambda: _robot(links=(_link("a"), _link("a"))), ("unique",)),
    ("robot-name-list", lambda: jumpbot.Robot(["x"], TWO[:1]), ("name", "string")),
    ("robot-name-empty", lambda: jumpbot.Robot("", TWO[:1]), ("name", "string")),
    ("robot-links-none", lambda: jumpbot.Robot("x", None), ("links",)),
    ("robot-links-empty", lambda: jumpbot.Robot("x", ()), ("links", "at least one")),
    ("robot-links-number", lambda: jumpbot.Robot("x", (5,)), ("links[1]", "jumpbot.Link")),
    ("robot-joints-dict", lambda: _robot(joints=({"name": "j"},)), ("joints[1]", "Joint")),
    ("robot-actuator-number", lambda: _robot(joints=(jumpbot.Joint("j", actuator=5),)),
     ("actuator", "Actuator")),
    ("robot-gravity-string", lambda: _robot(gravity="9.81"), ("gravity", "number")),
    ("robot-gravity-bool", lambda: _robot(gravity=True), ("gravity", "number")),
    ("robot-gravity-nan", lambda: _robot(gravity=float("nan")), ("gravity", "finite")),
    ("robot-pivot-list", lambda: _robot(stance_pivot=["passive"]), ("stance_pivot",)),
    ("robot-mass-int400", lambda: jumpbot.Robot("x", (_link(mass=10 ** 400 - 1),)),
     ("mass", "400 digits", "float")),
    ("robot-mass-complex", lambda: jumpbot.Robot("x", (_link(mass=1j),)), ("mass", "number")),
    ("robot-total-mass-inf", lambda: dataclasses.replace(PAPER, links=_paper_links(mass=1e308)),
     ("total mass", "inf")),
    ("robot-inertia-1e-320", lambda: dataclasses.replace(PAPER, links=_paper_links(
        inertia=1e-320)), ("inertia", "subnormal")),
    ("robot-near-singular", lambda: dataclasses.replace(PAPER, links=(dataclasses.replace(
        PAPER.links[0], length=1e-10, inertia=1e-20),) + PAPER.links[1:]),
     ("near-singular", "links[1] (foot)")),
    ("robot-from-dict-not-dict", lambda: jumpbot.robot_from_dict([1, 2]), ("table",)),
    ("load-robot-none", lambda: jumpbot.load_robot(None), ("robot", "built-in")),
    ("load-robot-unknown", lambda: jumpbot.load_robot("paperr"), ("paperr", "humanoid4")),
    # states: shapes, finiteness, complex numbers (an ndarray and a list refused alike)
    ("fd-complex-ndarray", _fd("flight", CPLX, OM, TAU), ("theta", "complex")),
    ("fd-complex-list", _fd("flight", [0.2 + 0j, 1.2, 2.0], OM, TAU), ("theta", "complex")),
    ("fd-complex-imag", _fd("flight", [0.2 + 1j, 1.2, 2.0], OM, TAU), ("theta", "complex")),
    ("fd-stance-complex-ndarray", _fd("stance", TH, np.array(OM, dtype=complex), TAU),
     ("omega", "complex")),
    ("fd-complex-tau", _fd("flight", TH, OM, np.array(TAU, dtype=np.complex64)),
     ("tau", "complex")),
    ("ke-complex-ndarray", lambda: jumpbot.kinetic_energy(PAPER, CPLX, OM), ("theta", "complex")),
    ("ke-complex-list", lambda: jumpbot.kinetic_energy(PAPER, list(CPLX), OM),
     ("theta", "complex")),
    ("com-position-complex", lambda: jumpbot.kinematics.com_position(PAPER, CPLX),
     ("theta", "complex")),
    ("com-position-complex-scalar-batch", lambda: jumpbot.kinematics.com_position(
        PAPER, np.full((4, 3), 1 + 0j)), ("theta", "complex")),
    ("fd-theta-short", _fd("flight", [0.0, 1.0], OM, TAU), ("theta", "3")),
    ("fd-theta-long", _fd("flight", [0.0, 1.0, 2.0, 3.0], OM, TAU), ("theta",)),
    ("fd-theta-nan", _fd("flight", [0.0, np.nan, 2.0], OM, TAU), ("theta[1]", "finite")),
    ("fd-theta-inf", _fd("stance", [0.0, np.inf, 2.0], OM, TAU), ("theta[1]", "finite")),
    ("fd-theta-scalar", _fd("flight", 1.0, OM, TAU), ("theta", "scalar")),
    ("fd-theta-strings", _fd("flight", ["a", "b", "c"], OM, TAU), ("theta", "numbers")),
    ("fd-theta-ragged", _fd("flight", [[0.1], [1.0, 2.0]], OM, TAU), ("theta",)),
    ("fd-theta-empty", _fd("flight", [], OM, TAU), ("theta",)),
    ("fd-theta-none", _fd("flight", None, OM, TAU), ("theta",)),
    ("fd-theta-object-none", _fd("flight", np.array([0.1, None, 2.0]), OM, TAU), ("theta",)),
    ("fd-omega-nan", _fd("stance", TH, [0.0, np.nan, 0.0], TAU), ("omega", "finite")),
    ("fd-tau-short", _fd("flight", TH, OM, [0.1]), ("tau",)),
    ("fd-tau-inf", _fd("flat", [0.0, 1.2, 2.0], [0.0, 0.0, 0.0], [0.0, np.inf]), ("tau",)),
    ("fd-com-vel-nan", _fd("flight", TH, OM, TAU, com_vel=[0.0, np.nan]), ("com_vel",)),
    ("fd-com-vel-size", _fd("flight", TH, OM, TAU, com_vel=[0.0, 1.0, 2.0]), ("com_vel",)),
    ("fd-omega-overflow", _fd("flight", TH, [1e308] * 3, TAU), ("overflow",)),
    ("fd-flat-foot-lifted", _fd("flat", [0.3, 1.0, 2.0], [0, 0, 0], TAU), ("theta[0]",)),
    ("fd-flat-foot-turning", _fd("flat", [0.0, 1.0, 2.0], [0.5, 0, 0], TAU), ("omega[0]",)),
    ("fd-batches-mismatch", _fd("flight", np.zeros((4, 3)), np.zeros((5, 3)), np.zeros(2)),
     ("batch",)),
    ("phase-unknown", _fd("swim", TH, OM, TAU), ("phase", "flight")),
    ("phase-none", _fd(None, TH, OM, TAU), ("phase",)),
    ("phase-list", _fd(["flight"], TH, OM, TAU), ("phase",)),
    ("phase-number", _fd(3, TH, OM, TAU), ("phase",)),
    pytest.param("phase-array", _fd(np.array(["flight"]), TH, OM, TAU), ("phase",)),
    pytest.param("phase-0d-array", _fd(np.array("stance"), TH, OM, TAU), ("phase",)),
    pytest.param("inverse-phase-array", lambda: jumpbot.inverse_dynamics(
        PAPER, np.array(["stance"]), TH, OM, [0.0, 0.0, 0.0]), ("phase",)),
    pytest.param("inverse-batches-mismatch-stance", lambda: jumpbot.inverse_dynamics(
        PAPER, "stance", np.zeros((4, 3)), np.zeros((5, 3)), np.zeros((3, 3))), ("batch",)),
    pytest.param("inverse-batches-mismatch-flight", lambda: jumpbot.inverse_dynamics(
        PAPER, "flight", np.zeros((4, 3)), np.zeros((5, 3)), np.zeros((3, 3))), ("batch",)),
    ("inverse-alpha-nan", lambda: jumpbot.inverse_dynamics(PAPER, "stance", TH, OM,
                                                           [0, np.nan, 0]), ("alpha",)),
    # flight simulation options
    ("flight-samples-2.5", _flight(samples=2.5), ("samples", "2.5")),
    ("flight-samples-0", _flight(samples=0), ("samples",)),
    ("flight-samples-string", _flight(samples="10"), ("samples",)),
    ("flight-method-euler", _flight(method="Euler"), ("method", "Euler")),
    ("flight-rtol-negative", _flight(rtol=-1), ("rtol",)),
    ("flight-rtol-nan", _flight(rtol=float("nan")), ("rtol",)),
    ("flight-atol-negative", _flight(atol=-1.0), ("atol",)),
    ("flight-duration-negative", _flight(duration=-1.0), ("duration",)),
    ("flight-duration-nan", _flight(duration=float("nan")), ("duration",)),
    ("flight-duration-inf", _flight(duration=float("inf")), ("duration",)),
    ("flight-com-pos-nan", _flight(com_pos=[0.0, float("nan")]), ("com_pos",)),
    ("flight-theta-complex", _flight(theta=CPLX), ("theta", "complex")),
    # the impact map
    ("impact-com-vel-1e300", lambda: jumpbot.impact(PAPER, TH, OM, [0.0, -1e300]),
     ("overflow",)),
    ("impact-omega-1e200", lambda: jumpbot.impact(PAPER, TH, [1e200] * 3, [0.0, -1.0]),
     ("overflow",)),
    ("impact-restitution-high", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], 1.5),
     ("restitution", "[0, 1]")),
    ("impact-restitution-nan", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], float("nan")),
     ("restitution",)),
    ("impact-restitution-string", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], "x"),
     ("restitution",)),
    ("impact-model-unknown", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], model="elastic"),
     ("model", "frictionless")),
    ("impact-model-list", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], model=["sticking"]),
     ("model",)),
    ("impact-mu-negative", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], model="sticking",
                                                  mu=-1), ("mu",)),
    ("impact-sticking-elastic", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], 0.5,
                                                       "sticking"), ("plastic",)),
    ("impact-moving-up", lambda: jumpbot.impact(PAPER, TH, [0, 0, 0], [0, 2.0]),
     ("not moving into the ground",)),
    ("impact-com-vel-complex", lambda: jumpbot.impact(PAPER, TH, OM, np.array([0, -1j])),
     ("com_vel", "complex")),
    ("impact-theta-short", lambda: jumpbot.impact(PAPER, TH[:2], OM, [0, -1]), ("theta",)),
    # best_landing_posture options
    ("landing-popsize-0", _landing(popsize=0), ("popsize", "0", ">= 1")),
    ("landing-popsize-2.5", _landing(popsize=2.5), ("popsize", "integer")),
    ("landing-popsize-bool", _landing(popsize=True), ("popsize",)),
    ("landing-maxiter-negative", _landing(maxiter=-1), ("maxiter", "-1", ">= 1")),
    ("landing-maxiter-string", _landing(maxiter="10"), ("maxiter",)),
    ("landing-tol-nan", _landing(tol=float("nan")), ("tol", "nan", "finite")),
    ("landing-tol-negative", _landing(tol=-1e-8), ("tol", ">= 0")),
    ("landing-tol-inf", _landing(tol=float("inf")), ("tol",)),
    ("landing-seed-string", _landing(seed="x"), ("seed",)),
    ("landing-seed-negative", _landing(seed=-1), ("seed",)),
    ("landing-objective", _landing(objective="comfort"), ("objective", "impulse")),
    ("landing-sticking-elastic", _landing(contact="sticking", restitution=0.5), ("plastic",)),
    ("landing-foot-angle", _landing(foot_angle=4.0), ("foot_angle", "[0, pi]")),
    ("landing-clearance", _landing(clearance=-1.0), ("clearance",)),
    ("landing-com-vel-batch", lambda: jumpbot.best_landing_posture(
        PAPER, np.zeros((2, 2)), 0.0), ("com_vel",)),
    ("landing-momentum-vector", lambda: jumpbot.best_landing_posture(
        PAPER, [0, -1], [0.0, 1.0]), ("angular_momentum",)),
    # the uncertainty spec (key=value starts from the exact model unless 'default,' comes first)
    ("uncertainty-default-last", _unc("mass=1.5,default"), ("default", "first")),
    ("uncertainty-none-last", _unc("payload=0.01,none"), ("none", "first")),
    ("uncertainty-key-twice", _unc("mass=1.1,mass=1.2"), ("mass", "twice")),
    ("uncertainty-unknown-key", _unc("colour=1"), ("colour", "allowed")),
    ("uncertainty-not-a-number", _unc("mass=heavy"), ("mass", "heavy", "number")),
    ("uncertainty-no-equals", _unc("mass"), ("key=value",)),
    ("uncertainty-payload-nan", _unc("payload=nan"), ("payload", "finite")),
    ("uncertainty-payload-negative", _unc("payload=-1"), ("payload", ">= 0")),
    ("uncertainty-payload-at", _unc("payload_at=2"), ("payload_at", "[0, 1]")),
    ("uncertainty-coulomb-velocity", _unc("coulomb_velocity=-0.01"), ("coulomb_velocity", ">= 0")),
    ("uncertainty-not-a-string", _unc(5), ("uncertainty", "string")),
    ("uncertainty-mass-zero", lambda: jumpbot.uncertainty.parse_uncertainty("mass=0").apply(
        PAPER), ("mass", "> 0")),
    ("uncertainty-mass-per-link", lambda: jumpbot.uncertainty.parse_uncertainty(
        "mass=1:2").apply(PAPER), ("mass", "expected 1 or 3")),
    ("uncertainty-com-outside", lambda: jumpbot.uncertainty.parse_uncertainty(
        "com=3").apply(PAPER), ("com", "[0, 1]")),
    # servo limits
    ("servo-nan", _servo([float("nan")], [1.0]), ("stall_torque", "> 0")),
    ("servo-negative", _servo([-1.0], [1.0]), ("> 0",)),
    ("servo-lengths", _servo([1.0], [1.0, 2.0]), ("equal-length",)),
    ("servo-strings", _servo(["x"], [1.0]), ("numbers",)),
    # the shock study's options
    ("study-speed-string", _study(speed="1"), ("speed",)),
    ("study-speed-none", _study(speed=None), ("speed",)),
]


@pytest.mark.parametrize("case, call, words", PY_ERRORS,
                         ids=[c.values[0] if hasattr(c, "values") else c[0] for c in PY_ERRORS])
def test_python_call_is_a_one_line_error(case, call, words):
    _expect_error(call, words)


def _same_as_exact(u):
    return u == jumpbot.uncertainty.Uncertainty(mass=1.5)


PY_VALID = [
    ("robot-links-as-list", lambda: jumpbot.Robot("x", [_link()]),
     lambda r: r.links == (_link(),) and hash(r) is not None),
    ("robot-numpy-numbers", lambda: jumpbot.Robot("x", (_link(mass=np.float32(2.0),
                                                             length=np.int64(1)),)), None),
    ("robot-point-mass-inertia", lambda: dataclasses.replace(PAPER, links=_paper_links(
        inertia=1e-300)), None),
    ("robot-one-link", lambda: jumpbot.Robot("x", (_link(),)), lambda r: r.n == 1),
    ("fd-big-angles", _fd("flight", [1e6, -1e6, 3e5], OM, TAU),
     lambda r: np.all(np.isfinite(r.alpha))),
    ("fd-fast-spin", _fd("stance", TH, [1e5, -1e5, 1e5], TAU),
     lambda r: np.all(np.isfinite(r.alpha))),
    ("fd-batch-broadcast", _fd("flight", np.zeros((4, 3)), OM, TAU),
     lambda r: r.alpha.shape == (4, 3)),
    ("fd-integer-lists", _fd("flight", [0, 1, 2], [0, 0, 0], [0, 0]), None),
    ("fd-flat-foot-at-pi", _fd("flat", [np.pi, 1.0, 2.0], [0, 0, 0], TAU), None),
    ("fd-tuple-input", _fd("stance", tuple(TH), tuple(OM), tuple(TAU)), None),
    ("fd-real-part-zero-float32", _fd("flight", np.array(TH, dtype=np.float32), OM, TAU), None),
    ("impact-elastic", lambda: jumpbot.impact(PAPER, TH, OM, [0, -1], 1.0),
     lambda r: abs(float(r.energy_loss_fraction)) < 1e-9),
    ("impact-sticking-mu-0", lambda: jumpbot.impact(PAPER, TH, OM, [0.3, -1], model="sticking",
                                                    mu=0.0), lambda r: not bool(r.feasible)),
    ("impact-tiny-speed", lambda: jumpbot.impact(PAPER, TH, [0, 0, 0], [0, -1e-300]), None),
    ("uncertainty-key-starts-from-exact", _unc("mass=1.5"), _same_as_exact),
    ("uncertainty-none-then-key", _unc("none,mass=1.5"), _same_as_exact),
    ("uncertainty-default-then-key", _unc("default,mass=1.5"),
     lambda u: u.mass == 1.5 and u.payload == jumpbot.uncertainty.DEFAULT_UNCERTAINTY.payload),
    ("uncertainty-default", _unc("default"),
     lambda u: u == jumpbot.uncertainty.DEFAULT_UNCERTAINTY),
    ("uncertainty-none", _unc("none"), lambda u: u.is_exact),
    ("uncertainty-per-link", _unc("mass=1.1:1.2:1.3"), lambda u: u.mass == (1.1, 1.2, 1.3)),
    ("uncertainty-spaces-and-alias", _unc(" com_ratio = 1.01 , payload=0.01 "),
     lambda u: u.com == 1.01 and u.payload == 0.01),
    ("servo-unlimited", _servo([np.inf], [np.inf]), None),
    ("flight-short", _flight(duration=1e-6, samples=2), lambda tr: len(tr.t) == 2),
]


@pytest.mark.parametrize("case, call, check", PY_VALID, ids=[c[0] for c in PY_VALID])
def test_valid_edge_input_succeeds(case, call, check):
    result = call()
    if check is not None:
        assert check(result), result


# --------------------------------------------------------------------------------------
# the command line
# --------------------------------------------------------------------------------------

def _cli(capsys, argv: list[str]) -> tuple[int, str, str]:
    from jumpbot.cli import main

    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    out, err = capsys.readouterr()
    return code, out, err


D = ["dynamics", "--phase", "flight", "--theta"]
I_ = ["impact", "--theta", "0.8,1.2,1.5", "--com-vel"]

# (id, argv with {placeholders} from _write_files, words of the one stderr line)
CLI_ERRORS = [
    ("robot-400-digits", D + ["0,1", "--robot", "{int400}"], ("mass", "400 digits")),
    ("robot-5000-digits", D + ["0,1", "--robot", "{int5000}"], ("too long",)),
    ("robot-nested", D + ["0,1", "--robot", "{nested_array}"], ("nested",)),
    ("robot-total-mass", D + ["0,1,2", "--robot", "{total_mass_inf}"], ("total mass",)),
    ("robot-inertia-1e-320", D + ["0,1", "--robot", "{inertia_subnormal}"], ("subnormal",)),
    ("robot-near-singular", D + ["0,1", "--robot", "{near_singular}"], ("near-singular",)),
    ("robot-directory", D + ["0,1", "--robot", "{folder}"], ("is a directory",)),
    ("robot-missing", D + ["0,1", "--robot", "{missing}"], ("no such file",)),
    ("robot-latin1", D + ["0,1", "--robot", "{latin1}"], ("UTF-8",)),
    ("robot-bad-toml", D + ["0,1", "--robot", "{toml_syntax}"], ("TOML",)),
    ("robot-unknown-builtin", D + ["0,1", "--robot", "paperr"], ("paperr",)),
    ("robots-show-unknown", ["robots", "--show", "nope"], ("nope", "built-in")),
    ("robots-show-and-name", ["robots", "paper", "--show", "paper"], ("--show",)),
    ("robots-unknown", ["robots", "{missing}"], ("no such file",)),
    ("dynamics-phase", ["dynamics", "--phase", "swim", "--theta", "0,0,0"], ("swim",)),
    ("dynamics-theta-count", D + ["0,1"], ("theta", "3")),
    ("dynamics-theta-nan", D + ["nan,0,1"], ("finite",)),
    ("dynamics-theta-inf-literal", D + ["1e400,0,1"], ("finite",)),
    ("dynamics-theta-letters", D + ["0,x,1"], ("0,x,1",)),
    ("dynamics-theta-empty-entry", D + ["0,,1,2"], ("empty entry",)),
    ("dynamics-theta-leading-comma", D + [",0,1,2"], ("empty entry",)),
    ("dynamics-theta-empty", D + [""], ("empty",)),
    ("dynamics-tau-count", ["dynamics", "--phase", "stance", "--theta", "0,1,2", "--tau",
                            "1,2,3"], ("tau",)),
    ("dynamics-omega-overflow", D + ["1,2,3", "--omega", "1e308,1e308,1e308", "--json"],
     ("overflow",)),
    ("dynamics-com-vel-stance", ["dynamics", "--phase", "stance", "--theta", "0,1,2",
                                 "--com-vel", "1,0"], ("com-vel",)),
    ("dynamics-flat-lifted", ["dynamics", "--phase", "flat", "--theta", "0.3,1,2"], ("theta",)),
    ("dynamics-missing-theta", ["dynamics", "--phase", "flight"], ("theta",)),
    ("unknown-command", ["fly"], ("fly",)),
    ("unknown-option", ["dynamics", "--phase", "flight", "--theta", "0,1,2", "--colour", "1"],
     ("--colour",)),
    ("impact-overflow-json", I_ + ["0,-1e300", "--json"], ("overflow",)),
    ("impact-overflow-table", I_ + ["1e300,-1e300"], ("overflow",)),
    ("impact-restitution", I_ + ["0,-1", "--restitution", "1.5"], ("restitution",)),
    ("impact-restitution-nan", I_ + ["0,-1", "--restitution", "nan"], ("finite",)),
    ("impact-model", I_ + ["0,-1", "--model", "elastic"], ("elastic",)),
    ("impact-mu", I_ + ["0,-1", "--model", "sticking", "--mu", "-1"], ("mu",)),
    ("impact-com-vel-count", I_ + ["0,-1,2"], ("com-vel",)),
    ("impact-moving-up", I_ + ["0,1"], ("not moving into the ground",)),
    ("impact-omega-letters", I_ + ["0,-1", "--omega", "a,b,c"], ("omega",)),
    ("track-uncertainty-default-last", ["track", "--duration", "0.01", "--uncertainty",
                                        "mass=1.5,default"], ("default", "first")),
    ("track-uncertainty-unknown", ["track", "--duration", "0.01", "--uncertainty", "colour=1"],
     ("colour",)),
    ("track-uncertainty-twice", ["track", "--duration", "0.01", "--uncertainty",
                                 "mass=1,mass=2"], ("twice",)),
    ("flight-omega-1e150", ["flight", "--omega", "1e150,0,0", "--out", "{tmp}/f1"], ()),
    ("flight-tau-1e300", ["flight", "--tau", "1e300,1e300", "--out", "{tmp}/f2"], ()),
    ("flight-theta-count", ["flight", "--theta", "0,1", "--out", "{tmp}/f3"], ("theta",)),
    ("flight-duration-negative", ["flight", "--duration", "-1", "--out", "{tmp}/f4"],
     ("duration",)),
    ("shock-speed-1e308", ["shock", "--quick", "--speed", "1e308", "--out", "{tmp}/s"],
     ("speed",)),
]

CLI_VALID = [
    ("robot-bom", D + ["0,1", "--robot", "{bom}", "--json"], None),
    ("robot-crlf", D + ["0,1", "--robot", "{crlf}"], None),
    ("robots-show", ["robots", "--show", "paper"], "[[links]]"),
    ("robots-json", ["robots", "humanoid4"], '"torso"'),
    ("robots-list", ["robots"], "paper"),
    ("dynamics-trailing-comma", D + ["0,1,2,"], "alpha"),
    ("dynamics-negative-glued", D + ["-0.5,0.2,1", "--omega=-1,-2,-3"], "alpha"),
    ("impact-energy-loss", I_ + ["0,-1", "--json"], "energy_loss_fraction"),
    ("impact-elastic", I_ + ["0,-1", "--restitution", "1"], "energy_loss_fraction"),
    ("flight-duration-1e-9", ["flight", "--duration", "1e-9", "--out", "{tmp}/g1"], None),
    ("track-duration-1e-9", ["track", "--duration", "1e-9"], None),
]


def _fill(argv, paths):
    return [a.format(**paths) for a in argv]


@pytest.mark.parametrize("case, argv, words", CLI_ERRORS,
                         ids=[c.values[0] if hasattr(c, "values") else c[0] for c in CLI_ERRORS])
def test_command_line_error_is_exit_2_and_one_line(case, argv, words, tmp_path, capsys):
    code, out, err = _cli(capsys, _fill(argv, _write_files(tmp_path)))
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("[shock] ")]
    assert code == 2, (code, out, err)
    assert "Traceback" not in err and "Warning" not in err, err
    assert len(lines) == 1, err
    assert lines[0].startswith("jumpbot") and "error" in lines[0], err
    for w in words:
        assert w in lines[0], (w, err)
    if case.startswith("flight-") or case.startswith("track-"):
        assert "t_eval" not in err  # an option the command line does not have
    if not case.startswith("shock"):
        assert out == "", out


@pytest.mark.parametrize("case, argv, want", CLI_VALID, ids=[c[0] for c in CLI_VALID])
def test_command_line_valid_edge_input(case, argv, want, tmp_path, capsys):
    code, out, err = _cli(capsys, _fill(argv, _write_files(tmp_path)))
    assert code == 0, (code, err)
    assert "Traceback" not in err and "t_eval" not in err
    if want is not None:
        assert want in out


# --------------------------------------------------------------------------------------
# as real processes: a closed stdout must not exit 0 with the output lost
# --------------------------------------------------------------------------------------

def _shell(script: str, *argv: str) -> subprocess.CompletedProcess:
    return subprocess.run(["sh", "-c", script, "sh", sys.executable, "-m", "jumpbot", *argv],
                          capture_output=True, text=True, timeout=180)


@pytest.mark.parametrize("argv", [["robots"], ["robots", "--show", "paper"],
                                  I_ + ["0,-1", "--json"]], ids=["robots", "show", "impact"])
def test_closed_stdout_is_a_one_line_error(argv):
    from jumpbot.compile_notice import PREFIX

    proc = _shell('"$@" >&-', *argv)
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith(PREFIX)]
    assert proc.returncode != 0, proc
    assert len(lines) == 1 and "standard output is closed" in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_corpus_size():
    """The corpus keeps at least the 150 cases the issue asked for."""
    n = (len(FILES) + 2 + len(PY_ERRORS) + len(PY_VALID) + len(CLI_ERRORS) + len(CLI_VALID)
         + 3)
    assert n >= 150, n

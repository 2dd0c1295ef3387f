"""Robot files on the command line: ``--robot FILE --contact-body BODY[:X,Y,Z] --ignore LIST``
re-roots a torso-down MJCF (gymnasium's hopper.xml) at the foot's toe, as
``jumpbot.load_robot(path, contact=..., ignore=...)`` does; bad values exit 2 in one line."""

from __future__ import annotations

import os
import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import jumpbot

HOPPER = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets",
                      "hopper.xml")
TOE = ["--contact-body", "foot:0.13,0,0.1", "--ignore", "armature,damping,actuators"]


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "jumpbot", *args], capture_output=True,
                          text=True, timeout=300)


def test_export_of_a_rerooted_file_is_the_library_robot(tmp_path):
    r = _cli("export", "--format", "mjcf", "--robot", HOPPER, *TOE)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "hopper_rerooted.xml"
    out.write_text(r.stdout)
    lib = jumpbot.load_robot(HOPPER, contact=("foot", (0.13, 0.0, 0.1)),
                             ignore=("armature", "damping", "actuators"))
    back = jumpbot.load_robot(out)
    assert back.n == lib.n == 4
    for f in ("masses", "lengths", "inertias", "barycentric_offsets"):
        np.testing.assert_allclose(getattr(back, f), getattr(lib, f), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("args, words", [
    ((), "armature"),                                               # refused as shipped
    (("--contact-body", "foot:0.13,0", "--ignore", "armature"), "three finite numbers"),
    (("--contact-body", "foot:0.13,0,nan", "--ignore", "armature"), "three finite numbers"),
])
def test_bad_robot_file_options_exit_2_in_one_line(args, words):
    r = _cli("export", "--format", "mjcf", "--robot", HOPPER, *args)
    assert r.returncode == 2
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_contact_body_on_a_toml_robot_is_refused():
    r = _cli("export", "--format", "mjcf", "--robot", "paper", "--contact-body", "foot")
    assert r.returncode == 2 and "MJCF and URDF files only" in r.stderr

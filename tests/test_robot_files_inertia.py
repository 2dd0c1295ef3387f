"""Robot files whose bodies have anisotropic inertia in a turned inertial frame.

jumpbot keeps one number of each body's 3x3 inertia: the moment about the plane's normal
through the COM. A file gives the tensor in a frame of its own: MJCF ``<inertial quat=..
diaginertia=..>`` (principal moments in a turned frame) or ``fullinertia=..`` (the six
entries in the body's frame), URDF ``<inertial><origin rpy=../><inertia ixx.. ixy..>``
(the six entries in a frame turned by rpy). Every fixture here turns that frame at random
and gives three different principal moments (within the triangle inequality MuJoCo asks
for), scaled so that the moment about the plane's normal is the link's inertia of a jumpbot
robot R; the file is R written from the torso down (tests/test_robot_files_reroot.py's
``torso_down``) and loaded re-rooted at the toe:

* the loaded robot is R to 1e-11 (the planar inertias included);
* MuJoCo's and Pinocchio's own compiled models of the file (tests/reference/file_model.py:
  ``mj_fullM``, Pinocchio's CRBA) give jumpbot's kinetic energy, accelerations, ground
  forces and impacts in every phase (``check_every_phase``), to 1e-9; and MuJoCo's mass
  matrix ``mj_fullM`` equals jumpbot's, mapped through the contact point's Jacobian and
  the bodies' angular rows, at random states.

Swapping two principal moments of a body (the x and z of ``diaginertia``, or reading the
inertia in the body's frame instead of the turned one) changes the moment about the normal,
and these tests fail.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import jumpbot
from tests.reference.chains import random_state
from tests.reference.file_model import FileModel, PinocchioFileModel
from tests.reference.tolerance import close
from tests.test_robot_files_export import same_robot
from tests.test_robot_files_reroot import _chain, _toe, check_every_phase, mirrored, torso_down

CHAINS = [(2, 11), (3, 12), (4, 13)]


def _fmt(x):
    return repr(float(x))


def _random_rotation(rng):
    """A uniformly random rotation matrix and its unit quaternion (w, x, y, z)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return R, q


def _principal(rng):
    """Three different principal moments (1 : 1.3-1.6 : 1.9-2.25, within A + B >= C)."""
    d = np.array([1.0, rng.uniform(1.3, 1.6), rng.uniform(1.9, 2.25)])
    return rng.permutation(d)


def _scaled(planar, R, d):
    """Principal moments ``d`` scaled so that z^T R diag(d) R^T z = ``planar``."""
    return d * planar / float(R[2] @ (d * R[2]))


def _rpy(r, p, y):
    """URDF's rotation of rpy: Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def anisotropic_mjcf(text, rng, form):
    """``text`` (torso_down's MJCF, isotropic ``diaginertia="I I I"``, hinges about the
    body's z) with each body's inertia anisotropic and turned, its moment about z still I:
    ``form`` "quat" (``quat`` + ``diaginertia``) or "full" (``fullinertia``)."""
    def one(match):
        planar = float(match.group(1))
        R, quat = _random_rotation(rng)
        d = _scaled(planar, R, _principal(rng))
        if form == "quat":
            return (f'quat="{" ".join(map(_fmt, quat))}" '
                    f'diaginertia="{" ".join(map(_fmt, d))}"')
        full = R @ np.diag(d) @ R.T
        assert full[2, 2] == pytest.approx(planar, rel=1e-12)
        six = [full[0, 0], full[1, 1], full[2, 2], full[0, 1], full[0, 2], full[1, 2]]
        return f'fullinertia="{" ".join(map(_fmt, six))}"'

    out, count = re.subn(r'diaginertia="(\S+) \1 \1"', one, text)
    assert count == text.count("<inertial")
    return out


def anisotropic_urdf(text, rng):
    """``text`` (torso_down's URDF) with each link's inertia a full tensor in an inertial
    frame turned by a random rpy, its moment about the link's z still the link's inertia."""
    pattern = (r'<origin xyz="([^"]+)"/><mass value="([^"]+)"/><inertia ixx="(\S+)" ixy="0" '
               r'ixz="0" iyy="\3" iyz="0" izz="\3"/>')

    def one(match):
        planar = float(match.group(3))
        rpy = rng.uniform(-math.pi, math.pi, 3)
        Rf = _rpy(*rpy)
        R, _ = _random_rotation(rng)  # the tensor's principal axes in the turned frame
        A = R @ np.diag(_principal(rng)) @ R.T
        A *= planar / float((Rf @ A @ Rf.T)[2, 2])
        e = dict(ixx=A[0, 0], ixy=A[0, 1], ixz=A[0, 2], iyy=A[1, 1], iyz=A[1, 2], izz=A[2, 2])
        return (f'<origin xyz="{match.group(1)}" rpy="{" ".join(map(_fmt, rpy))}"/>'
                f'<mass value="{match.group(2)}"/><inertia '
                + " ".join(f'{k}="{_fmt(v)}"' for k, v in e.items()) + "/>")

    out, count = re.subn(pattern, one, text)
    assert count == text.count("<inertial>")
    return out


def _files(n, seed, tmp_path):
    """R and its anisotropic files: [(kind, path, robot R as the file should read)]."""
    robot, rng = _chain(n, seed)
    out = []
    for form in ("quat", "full"):
        text, signs = torso_down(robot, rng, "mjcf")
        path = tmp_path / f"leg-{form}.xml"
        path.write_text(anisotropic_mjcf(text, rng, form))
        out.append((form, path, mirrored(robot) if signs[0] < 0 else robot))
    text, _ = torso_down(robot, rng, "urdf")
    path = tmp_path / "leg.urdf"
    path.write_text(anisotropic_urdf(text, rng))
    import dataclasses

    out.append(("urdf", path, dataclasses.replace(robot, gravity=9.81)))
    return robot, rng, out


def test_the_fixtures_are_anisotropic_and_turned(tmp_path):
    """MuJoCo compiles every body of the fixtures with three different principal moments
    in a frame turned away from the body's (so a loader that swaps two of them, or reads
    them in the body's frame, gets another moment about the normal)."""
    import mujoco

    _, _, files = _files(3, 12, tmp_path)
    for form, path, _ in files[:2]:
        m = mujoco.MjModel.from_xml_path(str(path))
        for b in range(1, m.nbody):
            d = np.sort(m.body_inertia[b])
            assert d[1] > 1.2 * d[0] and d[2] > 1.1 * d[1], (form, d)
            assert abs(abs(m.body_iquat[b][0]) - 1.0) > 1e-3, (form, m.body_iquat[b])


@pytest.mark.parametrize("n, seed", CHAINS)
def test_anisotropic_files_load_the_planar_inertia(n, seed, tmp_path):
    _, _, files = _files(n, seed, tmp_path)
    for form, path, want in files:
        back = jumpbot.load_robot(path, contact=_toe(want))
        same_robot(want, back, tol=1e-11)
        assert back.file_map.rerooted, form


@pytest.mark.parametrize("n, seed", CHAINS)
def test_anisotropic_files_agree_with_mujoco_and_pinocchio_in_every_phase(n, seed, tmp_path):
    robot, rng, files = _files(n, seed, tmp_path)
    for form, path, _ in files:
        back = jumpbot.load_robot(path, contact=_toe(robot))
        ref = (PinocchioFileModel if form == "urdf" else FileModel)(path, back)
        check_every_phase(back, ref, rng, states=2)


@pytest.mark.parametrize("n, seed", CHAINS)
def test_mujoco_mass_matrix_is_jumpbots(n, seed, tmp_path):
    """mj_fullM of the file, in jumpbot's coordinates (the absolute angles and the contact
    point: qvel = A^-1 (omega, v_tip) as FileModel maps them), is jumpbot's mass matrix of
    the free chain: v^T M v / 2 is jumpbot's kinetic energy for every velocity, so
    A^-T M_mujoco A^-1 = M_jumpbot with M_jumpbot from its kinetic energy's polarisation."""
    robot, rng, files = _files(n, seed, tmp_path)
    for form, path, _ in files[:2]:
        back = jumpbot.load_robot(path, contact=_toe(robot))
        ref = FileModel(path, back)
        for _ in range(2):
            theta, _, _ = random_state(rng, back)
            k = n + 2
            basis = np.eye(k)
            qv = []
            for col in basis:  # each unit (omega, v_tip) as MuJoCo's qvel
                _, v = ref.set_state(theta, col[:n], tip_vel=col[n:])
                qv.append(v)
            Ainv = np.array(qv).T
            M_mj, _ = ref.mass_bias()
            M_mj = Ainv.T @ M_mj @ Ainv

            def energy(u, theta=theta, back=back):
                v_cm = jumpbot.kinematics.com_velocity(back, theta, u[:n], u[n:])
                return jumpbot.kinetic_energy(back, theta, u[:n], v_cm)

            M_jb = np.array([[2 * energy(basis[i]) if i == j else energy(basis[i] + basis[j])
                              - energy(basis[i]) - energy(basis[j]) for j in range(k)]
                             for i in range(k)])
            close(M_jb, M_mj, floor=float(np.max(np.abs(M_mj))))

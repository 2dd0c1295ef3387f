"""MuJoCo models of a jumpbot robot, generated as MJCF from the link parameters alone.

The chain lives in MuJoCo's x-z plane: our (x, y) is MuJoCo's (x, z), gravity (0, 0, -g).
Every hinge turns about MuJoCo's -y axis, so that a positive angle is counter-clockwise in
our (x, y) plane ((-y) x x = +z). Each link is a body whose frame sits at its proximal
joint with its x axis along the link; mass, COM (``ipos = (alpha l, 0, e)``, e the com_offset: our +90 degrees is MuJoCo's +z) and
an anisotropic inertia in a turned frame (``quat`` 60 degrees about x, ``diaginertia =
(1.4 I, 0.6 I, 17/15 I)``: three different principal moments whose moment about y, the
only one that plays a part, is I; a reader that swaps two of them, or ignores the quat,
reads another); no geoms, so no contacts.

Three variants (qpos = qvel coordinates):

* :func:`build_free`   flight: slide x, slide z, hinge at the foot tip, then the joints:
  ``(x_tip, y_tip, theta_1, q_1, .., q_{n-1})``, the same layout as pinocchio_model.py;
* :func:`build_pinned` pinned stance: the foot tip on a world hinge at the origin:
  ``(theta_1, q_1, .., q_{n-1})``;
* :func:`build_fixed`  flat foot: link 1 welded to the world at angle theta_1 (0 or pi),
  links 2..n on hinges from the ankle: ``(q_1, .., q_{n-1})``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

__all__ = ["mjcf", "build_free", "build_pinned", "build_fixed", "set_state", "full_mass_matrix",
           "forward", "inverse", "kinetic_energy"]

_AXIS = "0 -1 0"  # CCW in our (x, y) = MuJoCo (x, z)
_TILT = math.pi / 3  # the inertial frame's turn about the body's x axis


def _f(x: float) -> str:
    return repr(float(x))


def _body(link, idx: int, pos, joints: str, inner: str, quat_angle: float = 0.0) -> str:
    a = link.com_ratio * link.length
    I = link.inertia  # noqa: E741
    c, s = math.cos(quat_angle / 2.0), math.sin(quat_angle / 2.0)
    # rotation about -y by quat_angle: quaternion (cos, 0, -sin, 0)
    quat = f"{_f(c)} 0 {_f(-s)} 0"
    # anisotropic principal moments (1.4 I, 0.6 I, 17/15 I) about axes turned 60 degrees
    # about the body's x: the moment about y is 0.6 I cos^2 + 17/15 I sin^2 = I
    iq = f"{_f(math.cos(_TILT / 2))} {_f(math.sin(_TILT / 2))} 0 0"
    return (
        f'<body name="link{idx}" pos="{_f(pos[0])} 0 {_f(pos[1])}" quat="{quat}">'
        f'<inertial pos="{_f(a)} 0 {_f(link.com_offset)}" mass="{_f(link.mass)}" '
        f'quat="{iq}" diaginertia="{_f(1.4 * I)} {_f(0.6 * I)} {_f(17.0 / 15.0 * I)}"/>'
        f"{joints}{inner}</body>"
    )


def _hinge(name: str) -> str:
    return f'<joint name="{name}" type="hinge" axis="{_AXIS}" pos="0 0 0"/>'


def mjcf(robot, base: str = "free", theta1: float = 0.0) -> str:
    """The MJCF text of ``robot`` with ``base`` in {"free", "pinned", "fixed"}.

    ``theta1`` is link 1's fixed angle for ``base="fixed"`` (the flat foot).
    """
    links = robot.links
    n = len(links)
    first = 1 if base == "fixed" else 0
    inner = ""
    for i in range(n - 1, first, -1):
        inner = _body(links[i], i + 1, (links[i - 1].length, 0.0), _hinge(f"joint{i}"), inner)
    if base == "fixed":
        l1 = links[0].length
        ankle = (l1 * math.cos(theta1), l1 * math.sin(theta1))
        tree = _body(links[1], 2, ankle, _hinge("joint1"), inner, quat_angle=theta1)
    else:
        joints = _hinge("foot")
        if base == "free":
            joints = ('<joint name="base_x" type="slide" axis="1 0 0"/>'
                      '<joint name="base_y" type="slide" axis="0 0 1"/>') + joints
        elif base != "pinned":
            raise ValueError(f"base = {base!r}: free, pinned or fixed")
        tree = _body(links[0], 1, (0.0, 0.0), joints, inner)
    return (
        f'<mujoco model="{robot.name}">'
        '<compiler angle="radian" inertiafromgeom="false" autolimits="true"/>'
        f'<option gravity="0 0 {_f(-robot.gravity)}" timestep="0.001" integrator="Euler">'
        '<flag energy="enable" contact="disable"/></option>'
        f"<worldbody>{tree}</worldbody></mujoco>"
    )


def _build(xml: str):
    model = mujoco.MjModel.from_xml_string(xml)
    return model, mujoco.MjData(model)


def build_free(robot):
    """(model, data) of the free planar chain (flight)."""
    return _build(mjcf(robot, "free"))


def build_pinned(robot):
    """(model, data) of the chain pinned at the foot tip (pinned stance)."""
    return _build(mjcf(robot, "pinned"))


def build_fixed(robot, theta1: float):
    """(model, data) of links 2..n with link 1 welded at angle ``theta1`` (flat foot)."""
    if robot.n < 2:
        raise ValueError("the flat-foot model needs n >= 2")
    return _build(mjcf(robot, "fixed", theta1))


def set_state(model, data, qpos, qvel, qfrc=None) -> None:
    """Write qpos, qvel and the applied generalized forces (default zero)."""
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    data.qfrc_applied[:] = 0.0 if qfrc is None else qfrc
    data.qacc[:] = 0.0


def full_mass_matrix(model, data) -> np.ndarray:
    """The dense (nv, nv) mass matrix (mj_fullM, after mj_forward)."""
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    return M


def forward(model, data, qpos, qvel, qfrc=None):
    """mj_forward: (qacc, M, qfrc_bias) copies."""
    set_state(model, data, qpos, qvel, qfrc)
    mujoco.mj_forward(model, data)
    return data.qacc.copy(), full_mass_matrix(model, data), data.qfrc_bias.copy()


def inverse(model, data, qpos, qvel, qacc) -> np.ndarray:
    """mj_inverse: the generalized forces that produce ``qacc`` (qfrc_inverse copy)."""
    set_state(model, data, qpos, qvel)
    data.qacc[:] = qacc
    mujoco.mj_inverse(model, data)
    return data.qfrc_inverse.copy()


def kinetic_energy(model, data, qpos, qvel) -> float:
    """MuJoCo's own kinetic energy (``data.energy[1]``, energy flag on)."""
    set_state(model, data, qpos, qvel)
    mujoco.mj_forward(model, data)
    return float(data.energy[1])

"""A Pinocchio model of a jumpbot robot, built independently from the link parameters.

Layout (used by every reference test and by bench/): the chain's root is the foot tip,
on a planar floating base made of Pinocchio joints PX, PY, RZ; then one RZ joint per
jumpbot joint. So ``q = v = (x_tip, y_tip, theta_1, q_1, ..., q_{n-1})`` (nq = nv = n + 2),
with q_i the relative joint angles. Gravity (0, -g, 0). Link i's inertia: mass m_i,
COM at (alpha_i l_i, e_i, 0) in its joint frame (e_i the link's com_offset), rotational inertia I_i about z (x and y
get I_i too; they play no part in planar motion).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def build_model(robot):
    """(model, data) of Pinocchio for ``robot`` (a jumpbot.Robot)."""
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "base_x")
    jid = model.addJoint(jid, pin.JointModelPY(), pin.SE3.Identity(), "base_y")
    offset = np.zeros(3)
    for i, link in enumerate(robot.links):
        placement = pin.SE3(np.eye(3), offset)
        jid = model.addJoint(jid, pin.JointModelRZ(), placement, f"rz_{i}")
        inertia = pin.Inertia(link.mass, np.array([link.com_ratio * link.length, link.com_offset, 0.0]),
                              np.diag([link.inertia] * 3))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        offset = np.array([link.length, 0.0, 0.0])
    # a frame at the foot tip for contact Jacobians (the origin of joint rz_0)
    model.addFrame(pin.Frame("foot_tip", 3, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    model.gravity.linear = np.array([0.0, -robot.gravity, 0.0])
    return model, model.createData()


def fixed_base_model(robot, theta1):
    """(model, data) of Pinocchio for links 2..n on a fixed base, link 1 welded at theta1.

    The flat foot: the foot tip at the origin, the ankle at l_1 (cos theta1, sin theta1) and
    joint 1's frame turned by theta1 about z, so its coordinate is q_1 = theta_2 - theta_1
    and the model's q = (q_1, .., q_{n-1}), as in the full model's joint block.
    """
    model = pin.Model()
    l1 = robot.links[0].length
    placement = pin.SE3(pin.utils.rotate("z", theta1),
                        np.array([l1 * np.cos(theta1), l1 * np.sin(theta1), 0.0]))
    jid = 0
    for i, link in enumerate(robot.links[1:], start=1):
        jid = model.addJoint(jid, pin.JointModelRZ(), placement, f"rz_{i}")
        model.appendBodyToJoint(jid, pin.Inertia(
            link.mass, np.array([link.com_ratio * link.length, link.com_offset, 0.0]),
            np.diag([link.inertia] * 3)), pin.SE3.Identity())
        placement = pin.SE3(np.eye(3), np.array([link.length, 0.0, 0.0]))
    model.gravity.linear = np.array([0.0, -robot.gravity, 0.0])
    return model, model.createData()


def to_pinocchio(theta, omega, foot=(0.0, 0.0), foot_vel=(0.0, 0.0)):
    """(q, v) of the Pinocchio model from absolute angles/rates and the foot tip's motion."""
    theta = np.asarray(theta, float)
    omega = np.asarray(omega, float)
    q = np.concatenate([np.asarray(foot, float), theta[:1], np.diff(theta)])
    v = np.concatenate([np.asarray(foot_vel, float), omega[:1], np.diff(omega)])
    return q, v


def absolute_rates(qdd):
    """Absolute angular accelerations (n,) from Pinocchio's (x, y, theta_1, q_1..) accelerations."""
    qdd = np.asarray(qdd, float)
    return np.cumsum(qdd[2:])

"""MuJoCo's own model of a robot file, driven in jumpbot's coordinates (the reference of the
imported-file tests).

jumpbot reads an MJCF file into its chain (re-rooted at a contact, joints renamed and with
their signs, the plane of motion as its own x-y plane); this module takes MuJoCo's model
of the very same file (compiled by ``mujoco.MjSpec``, with what jumpbot was told to ignore
removed: armature, damping, contacts) and compares coordinate-free quantities:

* the state: jumpbot's (theta, omega, contact point and its velocity) become MuJoCo's
  qpos/qvel through the robot's :class:`jumpbot.robot_files.FileMap` (joint angles) and
  MuJoCo's own Jacobians (the root slides, every rate), so nothing is assumed about the
  file's frames;
* accelerations: each link's absolute angular acceleration is the plane normal's
  component of its body's rotational Jacobian times ``qacc`` (exact for parallel axes);
* the phases: flight is MuJoCo's free model as it is; the pinned stance and the flat foot
  are MuJoCo's M, bias and contact Jacobians (``mj_jac``, ``mj_jacDot``) in the KKT system
  of the contact constraint; the impact is the impulse of the same constraint.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["FileModel"]


class FileModel:
    """MuJoCo's model of ``path`` next to jumpbot's ``robot`` read from it."""

    def __init__(self, path, robot, strip=("armature", "damping")):
        spec = mujoco.MjSpec.from_file(str(path))
        for j in spec.joints:
            for what in strip:  # scalars or (MuJoCo 4) arrays of coefficients
                setattr(j, what, np.zeros_like(np.asarray(getattr(j, what), dtype=float))
                        if np.ndim(getattr(j, what)) else 0.0)
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.robot = robot
        fm = robot.file_map
        self.map = fm
        m = self.model
        self.bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in fm.links]
        self.contact_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, fm.contact[0])
        self.contact_local = np.array(fm.contact[1])
        self.normal = np.cross(fm.ex, fm.ey)
        jid = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j): j for j in range(m.njnt)}
        self.qadr = [int(m.jnt_qposadr[jid[name]]) for name in fm.joints]
        self.vadr = [int(m.jnt_dofadr[jid[name]]) for name in fm.joints]
        self.root_q = int(m.jnt_qposadr[jid[fm.root_joint]])
        self.slides = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE]
        self.nv = m.nv

    # -- kinematics -------------------------------------------------------------------
    def _contact_world(self):
        d = self.data
        b = self.contact_body
        return d.xpos[b] + d.xmat[b].reshape(3, 3) @ self.contact_local

    def contact_jacobian(self):
        """(3, nv) translational Jacobian of the contact point (after kinematics)."""
        jp = np.zeros((3, self.nv))
        mujoco.mj_jac(self.model, self.data, jp, None, self._contact_world(), self.contact_body)
        return jp

    def contact_jacobian_dot(self):
        jp = np.zeros((3, self.nv))
        mujoco.mj_jacDot(self.model, self.data, jp, None, self._contact_world(),
                         self.contact_body)
        return jp

    def angular_rows(self):
        """(n, nv): link i's absolute angular rate about the plane normal = row i @ qvel."""
        rows = []
        for b in self.bodies:
            jr = np.zeros((3, self.nv))
            mujoco.mj_jacBody(self.model, self.data, None, jr, b)
            rows.append(self.normal @ jr)
        return np.array(rows)

    def set_state(self, theta, omega, tip=(0.0, 0.0), tip_vel=(0.0, 0.0)):
        """MuJoCo's qpos, qvel of jumpbot's state (the contact point at ``tip``)."""
        m, d, fm = self.model, self.data, self.map
        theta = np.asarray(theta, float)
        q = np.diff(theta)
        qpos = m.qpos0.copy()
        for a, v in zip(self.qadr, fm.joint_angles_to_file(q).values(), strict=True):
            qpos[a] = v
        qpos[self.root_q] = (theta[fm.root_link] - fm.root_offset) / fm.root_sign
        d.qpos[:] = qpos
        d.qvel[:] = 0.0
        mujoco.mj_kinematics(m, d)
        target = fm.to_world(np.asarray(tip, float))
        for _ in range(2):  # the slides are linear: one step lands, the second checks
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            jp = self.contact_jacobian()
            cols = [int(m.jnt_dofadr[j]) for j in self.slides]
            step = np.linalg.lstsq(jp[:, cols], target - self._contact_world(), rcond=None)[0]
            for j, s in zip(self.slides, step, strict=True):
                d.qpos[m.jnt_qposadr[j]] += s
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        # rates: the n angular rows and the contact point's in-plane velocity, nv = n + 2
        jp = self.contact_jacobian()
        A = np.vstack([self.angular_rows(), fm.ex @ jp, fm.ey @ jp])
        rhs = np.concatenate([np.asarray(omega, float), np.asarray(tip_vel, float)])
        d.qvel[:] = np.linalg.solve(A, rhs)
        mujoco.mj_forward(m, d)
        return d.qpos.copy(), d.qvel.copy()

    def joint_forces(self, tau):
        """qfrc of jumpbot's joint torques tau (n-1,)."""
        f = np.zeros(self.nv)
        for a, v in zip(self.vadr, self.map.torques_to_file(tau).values(), strict=True):
            f[a] = v
        return f

    def mass_bias(self):
        M = np.zeros((self.nv, self.nv))
        mujoco.mj_fullM(self.model, self.data, M)
        return M, self.data.qfrc_bias.copy()

    # -- the phases -------------------------------------------------------------------
    def flight(self, theta, omega, tau, com_vel_tip=(0.0, 0.0)):
        """Absolute angular accelerations (n,) of the free chain."""
        self.set_state(theta, omega, tip_vel=com_vel_tip)
        M, c = self.mass_bias()
        qacc = np.linalg.solve(M, self.joint_forces(tau) - c)
        return self.angular_rows() @ qacc

    def _constraint(self, flat):
        jp = self.contact_jacobian()
        jd = self.contact_jacobian_dot()
        fm = self.map
        J = [fm.ex @ jp, fm.ey @ jp]
        Jd = [fm.ex @ jd, fm.ey @ jd]
        if flat:
            J.append(self.angular_rows()[0])
            Jd.append(np.zeros(self.nv))
        return np.array(J), np.array(Jd)

    def contact(self, theta, omega, tau, flat=False, tau_ground=0.0):
        """(alpha (n,), ground force (2,), ground torque on link 1) with the contact point
        pinned at the origin (and link 1 held when ``flat``), from the KKT system."""
        self.set_state(theta, omega)
        M, c = self.mass_bias()
        J, Jd = self._constraint(flat)
        k = J.shape[0]
        f = self.joint_forces(tau) - c
        if tau_ground:
            f = f + tau_ground * self.angular_rows()[0]
        K = np.block([[M, -J.T], [J, np.zeros((k, k))]])
        sol = np.linalg.solve(K, np.concatenate([f, -Jd @ self.data.qvel]))
        qacc, lam = sol[:self.nv], sol[self.nv:]
        return self.angular_rows() @ qacc, lam[:2], (lam[2] if flat else tau_ground)

    def impact(self, theta, omega, tip_vel, restitution=0.0, sticking=False):
        """(omega+ (n,), impulse (2,), contact velocity after (2,)) of a touchdown at the
        contact point."""
        self.set_state(theta, omega, tip_vel=tip_vel)
        M, _ = self.mass_bias()
        J, _ = self._constraint(False)
        v = self.data.qvel.copy()
        Minv_JT = np.linalg.solve(M, J.T)
        A = J @ Minv_JT
        if sticking:
            lam = np.linalg.solve(A, -J @ v)
        else:
            lam = np.array([0.0, -(1.0 + restitution) * (J[1] @ v) / A[1, 1]])
        vp = v + Minv_JT @ lam
        return self.angular_rows() @ vp, lam, J @ vp

    def kinetic_energy(self):
        M, _ = self.mass_bias()
        v = self.data.qvel
        return 0.5 * v @ M @ v

    def link_coms(self):
        """(n, 2): each jumpbot link's COM from MuJoCo's xipos, in jumpbot's plane."""
        return self.map.from_world(self.data.xipos[self.bodies])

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


class PinocchioFileModel:
    """Pinocchio's model of the URDF ``path`` (``pin.buildModelFromUrdf``) next to jumpbot's
    ``robot`` read from it; the same interface and quantities as :class:`FileModel`.

    URDF has no gravity: Pinocchio's is set to jumpbot's, ``-g ey`` in the file's frame (the
    one thing taken from jumpbot's reading besides the FileMap). The contact point becomes an
    operational frame on its link; the state is mapped as in :class:`FileModel` (joint angles
    through the FileMap, the root's translations solved from the contact point's position,
    every rate from Pinocchio's frame Jacobians); continuous joints' (cos, sin) coordinates
    and the planar root's (x, y, cos, sin) are filled from the angles.
    """

    def __init__(self, path, robot):
        import pinocchio as pin

        self.pin = pin
        m = pin.buildModelFromUrdf(str(path))
        fm = robot.file_map
        self.robot, self.map = robot, fm
        m.gravity.linear = -robot.gravity * np.asarray(fm.ey, float)
        body, local = fm.contact
        fid = m.getFrameId(body)
        f = m.frames[fid]
        place = f.placement * pin.SE3(np.eye(3), np.asarray(local, float))
        self.contact_frame = m.addFrame(pin.Frame("jumpbot_contact", f.parentJoint, fid, place,
                                                  pin.FrameType.OP_FRAME))
        self.link_frames = [m.getFrameId(name) for name in fm.links]
        self.link_joints = [m.frames[k].parentJoint for k in self.link_frames]
        self.model, self.data = m, m.createData()
        self.jid = {m.names[j]: j for j in range(1, m.njoints)}
        self.normal = np.cross(fm.ex, fm.ey)
        self.nv = m.nv
        # the coordinates that translate the chain: the planar root's x, y and prismatic joints
        self.slides = []
        for j in range(1, m.njoints):
            kind = m.joints[j].shortname()
            if kind == "JointModelPlanar":
                self.slides += [m.joints[j].idx_q, m.joints[j].idx_q + 1]
            elif "Prismatic" in kind or kind in ("JointModelPX", "JointModelPY", "JointModelPZ"):
                self.slides.append(m.joints[j].idx_q)
        self.q = pin.neutral(m)
        self.v = np.zeros(m.nv)

    def _set_angle(self, q, name, a):
        jm = self.model.joints[self.jid[name]]
        i = jm.idx_q
        if jm.shortname() == "JointModelPlanar":
            q[i + 2:i + 4] = np.cos(a), np.sin(a)
        elif jm.nq == 2:
            q[i:i + 2] = np.cos(a), np.sin(a)
        else:
            q[i] = a

    def _kinematics(self, q, v=None):
        pin, m, d = self.pin, self.model, self.data
        if v is None:
            pin.forwardKinematics(m, d, q)
        else:
            pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
        pin.updateFramePlacements(m, d)
        pin.computeJointJacobians(m, d, q)

    def _jac(self, frame):
        pin = self.pin
        return pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL_WORLD_ALIGNED)

    def angular_rows(self):
        return np.array([self.normal @ self._jac(k)[3:] for k in self.link_frames])

    def contact_jacobian(self):
        return self._jac(self.contact_frame)[:3]

    def set_state(self, theta, omega, tip=(0.0, 0.0), tip_vel=(0.0, 0.0)):
        fm = self.map
        theta = np.asarray(theta, float)
        q = self.pin.neutral(self.model)
        for name, a in fm.joint_angles_to_file(np.diff(theta)).items():
            self._set_angle(q, name, float(a))
        self._set_angle(q, fm.root_joint, (theta[fm.root_link] - fm.root_offset) / fm.root_sign)
        target = fm.to_world(np.asarray(tip, float))

        def contact_at(qq):
            self._kinematics(qq)
            return self.data.oMf[self.contact_frame].translation.copy()

        p0 = contact_at(q)   # the contact point is affine in the translations
        cols = []
        for k in self.slides:
            qq = q.copy()
            qq[k] += 1.0
            cols.append(contact_at(qq) - p0)
        step = np.linalg.lstsq(np.array(cols).T, target - p0, rcond=None)[0]
        q[self.slides] += step
        self._kinematics(q)
        A = np.vstack([self.angular_rows(), fm.ex @ self.contact_jacobian(),
                       fm.ey @ self.contact_jacobian()])
        v = np.linalg.solve(A, np.concatenate([np.asarray(omega, float),
                                               np.asarray(tip_vel, float)]))
        self.q, self.v = q, v
        self._kinematics(q, v)
        return q.copy(), v.copy()

    def joint_forces(self, tau):
        f = np.zeros(self.nv)
        for name, val in self.map.torques_to_file(tau).items():
            f[self.model.joints[self.jid[name]].idx_v] = val
        return f

    def mass_bias(self):
        pin, m, d = self.pin, self.model, self.data
        M = pin.crba(m, d, self.q)
        M = np.triu(M) + np.triu(M, 1).T
        b = pin.rnea(m, d, self.q, self.v, np.zeros(m.nv))
        self._kinematics(self.q, self.v)  # crba/rnea leave other accelerations in data
        return M, b

    def flight(self, theta, omega, tau, com_vel_tip=(0.0, 0.0)):
        self.set_state(theta, omega, tip_vel=com_vel_tip)
        M, b = self.mass_bias()
        return self.angular_rows() @ np.linalg.solve(M, self.joint_forces(tau) - b)

    def _constraint(self, flat):
        pin, m, d, fm = self.pin, self.model, self.data, self.map
        jp = self.contact_jacobian()
        # J-dot v: the contact frame's classical acceleration at zero joint accelerations
        # (data holds forwardKinematics(q, v, 0))
        acc = pin.getFrameClassicalAcceleration(m, d, self.contact_frame,
                                                pin.LOCAL_WORLD_ALIGNED).linear
        J = [fm.ex @ jp, fm.ey @ jp]
        Jdv = [fm.ex @ acc, fm.ey @ acc]
        if flat:
            J.append(self.angular_rows()[0])
            Jdv.append(self.normal @ pin.getFrameClassicalAcceleration(
                m, d, self.link_frames[0], pin.LOCAL_WORLD_ALIGNED).angular)
        return np.array(J), np.array(Jdv)

    def contact(self, theta, omega, tau, flat=False, tau_ground=0.0):
        self.set_state(theta, omega)
        M, b = self.mass_bias()
        J, Jdv = self._constraint(flat)
        k = J.shape[0]
        f = self.joint_forces(tau) - b
        if tau_ground:
            f = f + tau_ground * self.angular_rows()[0]
        K = np.block([[M, -J.T], [J, np.zeros((k, k))]])
        sol = np.linalg.solve(K, np.concatenate([f, -Jdv]))
        qacc, lam = sol[:self.nv], sol[self.nv:]
        return self.angular_rows() @ qacc, lam[:2], (lam[2] if flat else tau_ground)

    def impact(self, theta, omega, tip_vel, restitution=0.0, sticking=False):
        self.set_state(theta, omega, tip_vel=tip_vel)
        M, _ = self.mass_bias()
        J, _ = self._constraint(False)
        v = self.v.copy()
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
        return 0.5 * self.v @ M @ self.v

    def link_coms(self):
        """(n, 2): each jumpbot link's COM from Pinocchio's inertias (each link the one
        body with mass on its joint), in jumpbot's plane."""
        d, m = self.data, self.model
        pts = [d.oMi[j].act(m.inertias[j].lever) for j in self.link_joints]
        return self.map.from_world(np.array(pts))

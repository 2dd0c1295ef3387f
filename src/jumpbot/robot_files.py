"""jumpbot robots from and to files: MJCF (MuJoCo), URDF (Pinocchio, ROS) and jumpbot's TOML.

:func:`load_robot` reads any of them (and the built-in robots); :func:`from_mjcf` and
:func:`from_urdf` read a chain from MuJoCo's and URDF files, re-rooted at its contact point
when asked; :func:`to_mjcf` and :func:`to_urdf` write one (:mod:`jumpbot.robot_export` holds
the writers and describes the files' layout). This module sits above :mod:`jumpbot.model`:
it builds Robots, the model does not import it.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

from .errors import InputError, RobotFileError, show_value
from .model import Actuator, Joint, Link, Robot, builtin_robot, builtin_robots, read_robot_toml
from .robot_export import mjcf_text, urdf_text

__all__ = ["FileMap", "load_robot", "to_mjcf", "to_urdf", "from_mjcf", "from_urdf"]


@contextlib.contextmanager
def _parser_output():
    """Capture what a C/C++ parser writes to file descriptors 1 and 2 (urdfdom's "Error:"
    block, MuJoCo's warnings) instead of letting it reach the terminal before jumpbot's
    one-line message; yields a list that holds the captured text, one line, afterwards.
    MuJoCo's warnings go through its user-warning hook while inside (so it writes no
    MUJOCO_LOG.TXT either)."""
    box: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    mj, old_hook = None, None
    if "mujoco" in sys.modules:
        mj = sys.modules["mujoco"]
        old_hook = mj.get_mju_user_warning()
        mj.set_mju_user_warning(lambda msg: box.append(str(msg)))
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)
        try:
            yield box
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            if mj is not None:
                mj.set_mju_user_warning(old_hook)
            tmp.seek(0)
            text = tmp.read().decode("utf-8", "replace")
            box[:] = [" ".join(" ".join(box + [text]).split())]


def _pass_on(source: str, *boxes: list[str]) -> None:
    """What the parser said about a file it read all the same, as one Python warning."""
    said = " ".join(b[0] for b in boxes if b and b[0])
    if said:
        warnings.warn(f"{source}: the parser said: {said[:300]}", RuntimeWarning, stacklevel=3)


def _with_parser_text(message: str, box: list[str]) -> str:
    """``message`` with the parser's own words appended (one line, at most 200 characters)."""
    said = box[0] if box else ""
    if not said:
        return message
    return f"{message} (the parser said: {said[:200]}{'...' if len(said) > 200 else ''})"


def _check(robot):
    if not isinstance(robot, Robot):
        raise RobotFileError(f"robot = {type(robot).__name__}: must be a jumpbot.Robot "
                             "(load one with jumpbot.load_robot)")
    return robot


def to_mjcf(robot) -> str:
    """The MJCF (MuJoCo XML) text of ``robot`` (:func:`jumpbot.robot_export.mjcf_text`).

    ``mujoco.MjModel.from_xml_string(to_mjcf(robot))`` gives ``qpos = qvel = (x_tip, y_tip,
    theta_1, q_1, .., q_{n-1})`` and one actuator per actuated joint (in joint order).
    """
    return mjcf_text(_check(robot))


def to_urdf(robot) -> str:
    """The URDF text of ``robot`` (:func:`jumpbot.robot_export.urdf_text`); URDF has no
    gravity: set Pinocchio's ``model.gravity.linear = (0, -g, 0)`` after loading."""
    return urdf_text(_check(robot))


def _err(source: str, what: str):
    return RobotFileError(f"{source}: {' '.join(str(what).split())}")


def _chain_to_robot(source, name, gravity, stance_pivot, links, joints, root_axis, tip,
                    refs=None, file_map=None):
    """A Robot from the chain in world coordinates, and the plane's frame and the joints'
    (sign, offset): ``q_jumpbot = sign * q_file + offset``.

    ``links``: [(name, anchor (3,), com (3,), mass, inertia (3, 3) about the COM in world
    axes)], anchor of link 1 = the foot tip; ``joints``: [(name, axis (3,), lower, upper,
    actuator)] of joint 1..n-1 in file coordinates; ``root_axis``: the root hinge's axis or
    None; ``tip``: the top link's distal end (3,) or None; ``gravity``: (3,) vector;
    ``refs``: each joint's file angle in the posture given (MuJoCo's qpos0; default 0);
    ``file_map``: a callable (signs, offsets, thetas, origin, ex, ey) -> FileMap, kept on
    the robot.
    """
    import numpy as np

    axes = ([("root", np.asarray(root_axis, float))] if root_axis is not None else []) + [
        (j[0], np.asarray(j[1], float)) for j in joints]
    if not axes:
        raise _err(source, "no hinge joint: jumpbot needs a chain of revolute joints about "
                           "parallel axes (a pinned or planar root, or at least one joint)")
    normal = axes[0][1] / np.linalg.norm(axes[0][1])
    signs = []
    for jname, a in axes:
        a = a / np.linalg.norm(a)
        if np.linalg.norm(np.cross(a, normal)) > 1e-9:
            raise _err(source, f"joint {jname!r}: axis {np.round(a, 6).tolist()} is not "
                               f"parallel to {np.round(normal, 6).tolist()}: jumpbot needs "
                               "revolute joints about one common axis (a planar chain)")
        signs.append(1.0 if a @ normal > 0 else -1.0)
    if root_axis is not None:
        signs = signs[1:]
    g = np.asarray(gravity, float)
    gn = float(np.linalg.norm(g))
    if gn > 0 and abs(g @ normal) > 1e-9 * gn:
        raise _err(source, f"gravity {g.tolist()} is not in the plane of motion (normal "
                           f"{np.round(normal, 6).tolist()}): jumpbot needs it in the plane")
    if gn > 0:
        ey = -g / gn
    else:
        e = np.eye(3)[int(np.argmin(np.abs(normal)))]
        ey = np.cross(normal, e)
        ey /= np.linalg.norm(ey)
    ex = np.cross(ey, normal)
    origin = np.asarray(links[0][1], float)
    scale = 1.0 + max(np.linalg.norm(np.asarray(lk[1]) - origin) for lk in links)
    pts = [np.asarray(lk[1], float) for lk in links]
    owners = list(links)
    if tip is not None:
        pts.append(np.asarray(tip, float))
        owners.append(links[-1])
    for (lname, _a, com, *_), p in zip(owners, pts, strict=True):
        for what, v in (("joint", p), ("centre of mass", np.asarray(com, float))):
            off = float((v - origin) @ normal)
            if abs(off) > 1e-9 * scale:
                raise _err(source, f"link {lname!r}: its {what} lies {off:.3g} m off the plane "
                                   "of motion: jumpbot needs a planar chain")

    def flat(v):
        d = np.asarray(v, float) - origin
        return np.array([d @ ex, d @ ey])

    out_links, thetas = [], []
    for i, (lname, anchor, com, mass, inertia3) in enumerate(links):
        p0, c = flat(anchor), flat(com)
        if mass is None or not mass > 0:
            raise _err(source, f"link {lname!r}: no mass: jumpbot needs each link's mass, "
                               "centre of mass and inertia (an <inertial> element)")
        if i + 1 < len(links):
            p1 = flat(links[i + 1][1])
        elif tip is not None:
            p1 = flat(tip)
        else:  # no distal end given: the link ends twice as far as its COM
            if np.linalg.norm(c - p0) == 0:
                raise _err(source, f"link {lname!r}: the top link's COM lies on its joint and "
                                   "no end point is given: add a site (MJCF) or a link on a "
                                   "fixed joint (URDF) named '<link>:tip' at its end")
            p1 = p0 + 2.0 * (c - p0)
        d = p1 - p0
        length = float(np.hypot(*d))
        if length == 0:
            raise _err(source, f"link {lname!r}: its two joints coincide: length 0")
        u = d / length
        rel = c - p0
        # the COM's distance from the joint-to-joint line, +90 degrees counter-clockwise
        # (round-off of the file's transforms, below 1e-12 of the length, is no offset)
        perp = float(u[0] * rel[1] - u[1] * rel[0])
        perp = 0.0 if abs(perp) <= 1e-12 * length else perp
        ratio = float(rel @ u) / length
        if not -1e-12 <= ratio <= 1.0 + 1e-12:
            raise _err(source, f"link {lname!r}: its centre of mass lies at {ratio:.6g} of "
                               "the way from its joint to the next, beyond the link: jumpbot "
                               "needs it between the two joints (com_ratio in [0, 1])")
        ratio = min(max(ratio, 0.0), 1.0) if abs(ratio - min(max(ratio, 0.0), 1.0)) < 1e-12 \
            else ratio
        izz = float(normal @ np.asarray(inertia3, float) @ normal)
        out_links.append(Link(name=lname, length=length, com_ratio=ratio, mass=float(mass),
                              inertia=izz, com_offset=perp))
        thetas.append(math.atan2(u[1], u[0]))
    out_joints, offsets = [], []
    for i, (jname, _axis, lo, hi, act) in enumerate(joints):
        s = signs[i]
        ref = 0.0 if refs is None else float(refs[i])
        off = math.remainder(thetas[i + 1] - thetas[i] - s * ref, 2 * math.pi)
        offsets.append(off)
        if s < 0:
            lo, hi = (None if hi is None else -hi), (None if lo is None else -lo)
        out_joints.append(Joint(name=jname, lower=None if lo is None else off + lo,
                                upper=None if hi is None else off + hi, actuator=act))
    fmap = None if file_map is None else file_map(tuple(signs), tuple(offsets),
                                                  tuple(thetas), origin, ex, ey)
    return Robot(name=name, links=tuple(out_links), joints=tuple(out_joints), gravity=gn,
                 stance_pivot=stance_pivot, source=source, file_map=fmap)

@dataclass(frozen=True, eq=False)
class FileMap:
    """How a robot read from an MJCF or URDF file maps back to the file's own coordinates
    (``robot.file_map``; None for a TOML robot).

    jumpbot's chain starts at the contact point (link 1's proximal end); a file described
    from the torso down and loaded with ``contact=`` is re-rooted (``rerooted``): its links
    in reverse order, each joint's angle and torque with the sign of the reversed joint.

    Attributes
    ----------
    links : tuple of str
        The file's body (MJCF) or link (URDF) of each jumpbot link 1..n.
    joints : tuple of str
        The file's joint of each jumpbot joint 1..n-1.
    signs, offsets : tuple of float
        ``q_jumpbot_i = signs_i * q_file + offsets_i`` (rad) and ``tau_file = signs_i *
        tau_jumpbot_i`` (N m): the sign is -1 where the file's joint turns the other way
        (its axis against the plane's normal, or a re-rooted joint).
    rerooted : bool
    contact : (str, (3,) tuple)
        The contact body and the point on it, in that body's frame (m).
    root_joint : str or None
        The file's root hinge (MJCF: the hinge of a slide-slide-hinge or hinge root; URDF:
        the planar or revolute root), which gives the absolute angle of jumpbot link
        ``root_link + 1``: ``theta = root_sign * q_root + root_offset``.
    root_link : int
        0-based index of that link (0, or n - 1 when re-rooted).
    root_sign, root_offset : float
    origin, ex, ey : (3,) arrays
        The plane of motion: the file's point ``origin + x ex + y ey`` is jumpbot's (x, y);
        ``origin`` is the contact point in the file's reference posture.
    """

    source: str
    links: tuple
    joints: tuple
    signs: tuple
    offsets: tuple
    rerooted: bool
    contact: tuple
    root_joint: object
    root_link: int
    root_sign: float
    root_offset: float
    origin: object
    ex: object
    ey: object

    def joint_angles_to_file(self, q) -> dict:
        """{file joint name: angle (rad)} from jumpbot's joint angles q (..., n-1)."""
        import numpy as np

        q = np.asarray(q, dtype=float)
        return {name: s * (q[..., i] - o) for i, (name, s, o) in
                enumerate(zip(self.joints, self.signs, self.offsets, strict=True))}

    def joint_angles_from_file(self, angles) -> "object":
        """jumpbot's joint angles q (..., n-1) from {file joint name: angle (rad)}."""
        import numpy as np

        if not self.joints:
            return np.zeros(0)
        return np.stack([s * np.asarray(angles[name], dtype=float) + o for name, s, o in
                         zip(self.joints, self.signs, self.offsets, strict=True)], axis=-1)

    def torques_to_file(self, tau) -> dict:
        """{file joint name: torque (N m)} from jumpbot's joint torques tau (..., n-1); the
        same map takes joint rates and accelerations (without the offsets)."""
        import numpy as np

        tau = np.asarray(tau, dtype=float)
        return {name: s * tau[..., i] for i, (name, s) in
                enumerate(zip(self.joints, self.signs, strict=True))}

    def torques_from_file(self, torques) -> "object":
        """jumpbot's joint torques tau (..., n-1) from {file joint name: torque (N m)}."""
        import numpy as np

        if not self.joints:
            return np.zeros(0)
        return np.stack([s * np.asarray(torques[name], dtype=float) for name, s in
                         zip(self.joints, self.signs, strict=True)], axis=-1)

    def to_world(self, point) -> "object":
        """The file's 3-D point (..., 3) of jumpbot's planar point (..., 2)."""
        import numpy as np

        p = np.asarray(point, dtype=float)
        return self.origin + p[..., :1] * self.ex + p[..., 1:2] * self.ey

    def from_world(self, point) -> "object":
        """jumpbot's planar point (..., 2) of the file's 3-D point (..., 3)."""
        import numpy as np

        d = np.asarray(point, dtype=float) - self.origin
        return np.stack([d @ self.ex, d @ self.ey], axis=-1)


def _contact_spec(source, contact):
    """(body name, point (3,) or None) of ``contact``: a name, or (name, (x, y, z))."""
    import numpy as np

    if contact is None:
        return None
    if isinstance(contact, str):
        return contact, None
    try:
        body, point = contact
        p = np.asarray(point, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise _input(f"contact = {contact!r}: must be a body name or (body name, (x, y, z)), "
                     "the point in the body's frame, m") from None
    if not isinstance(body, str) or not np.isfinite(p).all():
        raise _input(f"contact = {contact!r}: must be a body name or (body name, (x, y, z)) "
                     "with a finite point")
    return body, p


def _input(msg):
    return InputError(" ".join(msg.split()))


def _rooted(source, contact, names, frames, tips, links, joints, refs, root):
    """The chain as jumpbot reads it, for a contact at either end of the file's chain.

    ``links`` [(name, anchor, com, mass, inertia3)] and ``joints`` [(name, axis, lo, hi,
    act)] in the file's order (link 0 the root body); ``frames`` [(pos (3,), R (3, 3))] of
    the bodies; ``tips`` {body index: point (3,)} of the '<body>:tip' sites/frames;
    ``root``: (root joint name or None, its axis or None, its file angle).
    Returns (links, joints, refs, root_axis, tip, map_fields).
    """
    import numpy as np

    n = len(links)
    spec = _contact_spec(source, contact)
    rname, raxis, rref = root
    if spec is None:
        k = 0
        point_w = np.asarray(links[0][1], float)
        plocal = frames[0][1].T @ (point_w - frames[0][0])
    else:
        body, point = spec
        if body not in names:
            raise _input(f"contact = {body!r}: no such body in {source} (bodies: "
                         f"{', '.join(names)})")
        k = names.index(body)
        if k not in (0, n - 1):
            raise _input(f"contact = {body!r}: a body in the middle of the chain: the contact "
                         f"must be at an end, {names[0]!r} or {names[-1]!r}")
        pos, R = frames[k]
        if point is None:
            if k in tips:  # a '<body>:tip' site or frame
                point_w = np.asarray(tips[k], float)
            elif k == 0:
                point_w = np.asarray(links[0][1], float)
            else:  # twice as far from its joint as its COM
                a, c = np.asarray(links[k][1], float), np.asarray(links[k][2], float)
                if np.linalg.norm(c - a) == 0:
                    raise _input(f"contact = {body!r}: its COM lies on its joint, so no "
                                 "contact point follows: give (body, (x, y, z))")
                point_w = a + 2.0 * (c - a)
        else:
            point_w = pos + R @ point
        plocal = R.T @ (point_w - pos)
    contact_field = (names[k], tuple(float(v) for v in plocal))
    if k == 0 or n == 1:
        first = (links[0][0], point_w, *links[0][2:])
        tip = tips.get(n - 1)
        return ([first] + list(links[1:]), list(joints), list(refs), raxis, tip,
                dict(links=tuple(names), joints=tuple(j[0] for j in joints), rerooted=False,
                     contact=contact_field, root_joint=rname, root_link=0, root_ref=rref))
    # re-rooted: link i is the file's body n - i; its proximal anchor the file's joint n - i + 1
    rl = [(links[n - 1][0], point_w, *links[n - 1][2:])]
    for i in range(2, n + 1):
        b = n - i
        rl.append((links[b][0], np.asarray(links[b + 1][1], float), *links[b][2:]))
    rj = [(j[0], -np.asarray(j[1], float), *j[2:]) for j in reversed(joints)]
    rr = list(reversed(refs))
    normal = raxis if raxis is not None else -np.asarray(joints[-1][1], float)
    return (rl, rj, rr, normal, tips.get(0),
            dict(links=tuple(reversed(names)), joints=tuple(j[0] for j in rj), rerooted=True,
                 contact=contact_field, root_joint=rname, root_link=n - 1, root_ref=rref))


def _file_map(source, fields, root_axis_given):
    """The callable _chain_to_robot builds the FileMap with."""
    def build(signs, offsets, thetas, origin, ex, ey):
        import numpy as np

        k = fields["root_link"]
        normal = np.cross(ex, ey)
        rs = 1.0
        if root_axis_given is not None:
            rs = 1.0 if float(np.asarray(root_axis_given, float) @ normal) > 0 else -1.0
        ro = math.remainder(thetas[k] - rs * fields["root_ref"], 2 * math.pi)
        return FileMap(source=source, links=fields["links"], joints=fields["joints"],
                       signs=signs, offsets=offsets, rerooted=fields["rerooted"],
                       contact=fields["contact"], root_joint=fields["root_joint"],
                       root_link=k, root_sign=rs, root_offset=ro, origin=origin.copy(),
                       ex=ex.copy(), ey=ey.copy())
    return build


_IGNORABLE = ("armature", "damping", "frictionloss", "stiffness", "actuators")


def _ignore_set(ignore) -> frozenset:
    items = (ignore,) if isinstance(ignore, str) else tuple(ignore or ())
    for it in items:
        if it not in _IGNORABLE:
            raise _input(f"ignore = {it!r}: must be among {', '.join(_IGNORABLE)}")
    return frozenset(items)



def from_mjcf(path, source: str | None = None, contact=None, ignore=()):
    """A :class:`jumpbot.Robot` from an MJCF file, read by ``mujoco.MjSpec``.

    Accepted: a serial chain of bodies below the world body, each with one hinge about a
    common axis, the first body with a planar root (slide, slide, hinge), a free joint, or
    one hinge (the foot pivot); the foot tip is the root hinge's anchor (the body's origin
    under a free joint). Masses, COMs and inertias from the bodies; ``range`` of limited
    joints; a motor on a joint gives ``stall_torque = |gear| * min(|forcerange|,
    |gain| * |ctrlrange|)`` (the largest joint torque MuJoCo lets it exert; ``ctrlrange``
    only for a motor without bias or activation dynamics) and the no-load speed of a
    ``<numeric name="no_load_speed:JOINT">`` (rad/s); without that numeric (MuJoCo's motors
    have no torque-speed line) ``no_load_speed = inf``: the servo is the box
    |tau| <= stall_torque alone. The top link ends at a site named ``<body>:tip`` (else
    twice as far as its COM).
    """
    import mujoco
    import numpy as np

    source = str(path) if source is None else source
    try:
        with _parser_output() as said:
            spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise _err(source, _with_parser_text(f"not a valid MJCF file: {exc}", said)) from None
    for b in spec.bodies[1:]:
        if not b.explicitinertial and not b.geoms:
            raise _err(source, f"body {b.name!r}: no mass: jumpbot needs an <inertial> "
                               "element (mass, pos, diaginertia) or geoms on every body")
    try:
        with _parser_output() as compiled_said:
            model = spec.compile()
    except ValueError as exc:
        raise _err(source, _with_parser_text(f"MuJoCo cannot compile it: {exc}",
                                             said if said[0] else compiled_said)) from None
    _pass_on(source, said, compiled_said)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    T = mujoco.mjtJoint
    nb = model.nbody

    def bname(i):
        return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i) or f"body{i}"

    def jname(j):
        return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"

    if nb < 2:
        raise _err(source, "no body: jumpbot needs a chain of bodies")
    for i in range(1, nb):
        kids = [k for k in range(1, nb) if model.body_parentid[k] == i]
        if len(kids) > 1:
            raise _err(source, f"body {bname(i)!r}: {len(kids)} child bodies "
                               f"({', '.join(bname(k) for k in kids)}): jumpbot needs a serial "
                               "chain (one child per body)")
        if model.body_parentid[i] != i - 1:
            raise _err(source, f"body {bname(i)!r}: a second body on the world: jumpbot needs "
                               "a serial chain (one child per body)")
    links, joints, refs, frames = [], [], [], []
    root_axis = None
    root = (None, None, 0.0)
    ign = _ignore_set(ignore)
    for i in range(1, nb):
        jids = list(range(model.body_jntadr[i], model.body_jntadr[i] + model.body_jntnum[i]))
        types = [int(model.jnt_type[j]) for j in jids]
        for j in jids:  # what jumpbot's model has no place for
            d = model.jnt_dofadr[j]
            for what, v in (("armature", model.dof_armature[d]), ("damping",
                            model.dof_damping[d]), ("frictionloss", model.dof_frictionloss[d]),
                            ("stiffness", model.jnt_stiffness[j])):
                if v != 0 and what not in ign:
                    raise _err(source, f"joint {jname(j)!r}: {what} = {float(v):g}: jumpbot's "
                                       f"chain has no joint {what}; remove it, or load with "
                                       f"ignore=('{what}',) to drop it")
        if i == 1:
            if types == [T.mjJNT_FREE]:
                anchor = data.xpos[1].copy()
            elif types in ([T.mjJNT_HINGE], [T.mjJNT_SLIDE, T.mjJNT_SLIDE, T.mjJNT_HINGE]):
                anchor = data.xanchor[jids[-1]].copy()
                root_axis = data.xaxis[jids[-1]].copy()
                root = (jname(jids[-1]), root_axis,
                        float(model.qpos0[model.jnt_qposadr[jids[-1]]]))
            else:
                raise _err(source, f"body {bname(i)!r}: root joints "
                                   f"{[jname(j) for j in jids]}: jumpbot needs a hinge, "
                                   "slide-slide-hinge (planar) or a free joint at the foot")
        else:
            if types != [T.mjJNT_HINGE]:
                bad = jname(jids[0]) if jids else "none"
                raise _err(source, f"body {bname(i)!r}: joint {bad!r}: jumpbot needs exactly "
                                   "one hinge joint per body above the foot")
            j = jids[0]
            anchor = data.xanchor[j].copy()
            lo = hi = None
            if model.jnt_limited[j]:
                lo, hi = (float(v) for v in model.jnt_range[j])
                lo = None if math.isinf(lo) else lo
                hi = None if math.isinf(hi) else hi
            joints.append([jname(j), data.xaxis[j].copy(), lo, hi, None, j])
            refs.append(float(model.qpos0[model.jnt_qposadr[j]]))
        R = data.ximat[i].reshape(3, 3)
        inertia3 = R @ np.diag(model.body_inertia[i]) @ R.T
        links.append((bname(i), anchor, data.xipos[i].copy(), float(model.body_mass[i]),
                      inertia3))
        frames.append((data.xpos[i].copy(), data.xmat[i].reshape(3, 3).copy()))
    by_id = {jt[5]: jt for jt in joints}
    for a in range(model.nu if "actuators" not in ign else 0):
        aname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator{a}"
        j = int(model.actuator_trnid[a, 0])
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT or j not in by_id:
            raise _err(source, f"actuator {aname!r}: jumpbot needs actuators on the hinge "
                               "joints above the foot")
        # MuJoCo clamps the actuator's force (forcerange) and, for a motor (force = gain
        # ctrl), its control (ctrlrange); the joint torque is gear times the force
        gear = abs(float(model.actuator_gear[a, 0]))
        force = math.inf
        if model.actuator_forcelimited[a]:
            force = float(np.min(np.abs(model.actuator_forcerange[a])))
        motor = (model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
                 and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
                 and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE)
        if motor and model.actuator_ctrllimited[a]:
            force = min(force, abs(float(model.actuator_gainprm[a, 0]))
                        * float(np.min(np.abs(model.actuator_ctrlrange[a]))))
        if not math.isfinite(force):
            raise _err(source, f"actuator {aname!r}: no forcerange" + (
                           " or ctrlrange" if motor else " (a servo with a bias or "
                           "activation: its ctrlrange bounds no force)") + ": jumpbot needs "
                       "the stall torque (gear x the largest force)")
        stall = gear * force
        # MuJoCo's motors have no torque-speed line: without jumpbot's numeric the no-load
        # speed is unknown, and the actuator is the box |tau| <= stall alone
        key = f"no_load_speed:{by_id[j][0]}"
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, key)
        speed = math.inf
        if nid >= 0:
            if model.numeric_size[nid] != 1:
                raise _err(source, f"numeric {key!r}: {int(model.numeric_size[nid])} values: "
                                   "jumpbot needs one number, the no-load speed in rad/s")
            speed = float(model.numeric_data[model.numeric_adr[nid]])
            if not speed > 0:
                raise _err(source, f"numeric {key!r}: data = {speed:g}: the no-load speed "
                                   "must be > 0 rad/s (or inf, or leave the numeric out: no "
                                   "torque-speed line)")
        by_id[j][4] = Actuator(stall, speed)
    names = [lk[0] for lk in links]
    tips = {}
    for s_ in range(model.nsite):
        b = int(model.site_bodyid[s_]) - 1
        if 0 <= b < len(names) and (mujoco.mj_id2name(
                model, mujoco.mjtObj.mjOBJ_SITE, s_) or "") == f"{names[b]}:tip":
            tips[b] = data.site_xpos[s_].copy()
    pivot = "passive"
    tid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "jumpbot:stance_pivot")
    if tid >= 0:
        adr = model.text_adr[tid]
        pivot = bytes(model.text_data[adr:adr + model.text_size[tid] - 1]).decode()
    name = spec.modelname or _stem(source)
    cl, cj, cr, caxis, tip, fields = _rooted(source, contact, names, frames, tips, links,
                                             [tuple(jt[:5]) for jt in joints], refs, root)
    return _chain_to_robot(source, name, model.opt.gravity.copy(), pivot, cl, cj, caxis, tip,
                           refs=cr, file_map=_file_map(source, fields, root[1]))


def _stem(source: str) -> str:
    
    return Path(source).stem or "robot"


def from_urdf(path, source: str | None = None, gravity: float = 9.81, contact=None,
              ignore=()):
    """A :class:`jumpbot.Robot` from a URDF file, read by Pinocchio (``buildModelFromUrdf``).

    Accepted: a serial chain of revolute/continuous joints about a common axis, under a
    ``planar`` root joint, a prismatic-prismatic-revolute root, or a first revolute joint
    (the foot pivot). URDF has no gravity: it is taken as ``gravity`` m/s^2 along -z when z
    lies in the plane of motion, else along -y (jumpbot's own layout, normal +z). Limits
    from ``<limit lower upper>``, actuators from ``effort`` (stall torque) and ``velocity``
    (no-load speed) where the effort is finite and below 1e300 and the velocity positive (a
    velocity of 1e300 or more: no torque-speed line, the box alone); the top link ends at the frame
    of a link on a fixed joint named ``<link>:tip`` (else twice as far as its COM).
    """
    import numpy as np
    import pinocchio as pin

    source = str(path) if source is None else source
    try:
        with _parser_output() as said:
            model = pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as exc:
        raise _err(source, _with_parser_text(f"not a valid URDF file: {exc}", said)) from None
    _pass_on(source, said)
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    pin.updateFramePlacements(model, data)
    nj = model.njoints

    def link_of(j):
        for f in model.frames:
            if f.parentJoint == j and f.type == pin.FrameType.BODY:
                return f.name
        return model.names[j]

    for j in range(1, nj):
        kids = [k for k in range(1, nj) if model.parents[k] == j]
        if len(kids) > 1 or model.parents[j] != j - 1:
            raise _err(source, f"link {link_of(j)!r}: the tree branches there (joints "
                               f"{', '.join(model.names[k] for k in kids)}): jumpbot needs a "
                               "serial chain")

    def kind(j):
        return model.joints[j].shortname()

    revolute = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
                "JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
                "JointModelRevoluteUnboundedUnaligned")
    prismatic = ("JointModelPX", "JointModelPY", "JointModelPZ",
                 "JointModelPrismaticUnaligned")

    def axis(j):
        S = model.joints[j].shortname()
        if S.endswith(("RX", "RUBX")):
            a = np.array([1.0, 0, 0])
        elif S.endswith(("RY", "RUBY")):
            a = np.array([0, 1.0, 0])
        elif S.endswith(("RZ", "RUBZ")):
            a = np.array([0, 0, 1.0])
        else:
            a = np.asarray(model.joints[j].extract().axis, float)
        return data.oMi[j].rotation @ a

    first = 1
    root_axis = None
    ks = [kind(j) for j in range(1, nj)]
    if ks[:1] == ["JointModelPlanar"]:
        root_axis = data.oMi[1].rotation @ np.array([0, 0, 1.0])
    elif len(ks) >= 3 and ks[0] in prismatic and ks[1] in prismatic and ks[2] in revolute:
        first = 3
        root_axis = axis(3)
        for j in (1, 2):
            if model.inertias[j].mass != 0:
                raise _err(source, f"link {link_of(j)!r}: the links of a prismatic root must "
                                   "be massless")
    elif ks[:1] and ks[0] in revolute:
        root_axis = axis(1)
    elif ks[:1] and ks[0] == "JointModelFreeFlyer":
        pass
    else:
        raise _err(source, f"joint {model.names[1] if nj > 1 else 'none'!r}: jumpbot needs a "
                           "planar, prismatic-prismatic-revolute or revolute root joint")
    ign = _ignore_set(ignore)
    for j in range(1, nj):  # what jumpbot's model has no place for (URDF <dynamics>)
        iv, nv = model.joints[j].idx_v, model.joints[j].nv
        for what, v in (("damping", model.damping[iv:iv + nv]),
                        ("frictionloss", model.friction[iv:iv + nv]),
                        ("armature", model.armature[iv:iv + nv])):
            if np.any(v != 0) and what not in ign:
                raise _err(source, f"joint {model.names[j]!r}: {what} = "
                                   f"{float(np.max(np.abs(v))):g}: jumpbot's chain has no joint "
                                   f"{what}; remove it, or load with ignore=('{what}',)")
    links, joints, refs, frames = [], [], [], []
    for j in range(first, nj):
        if j > first:
            if kind(j) not in revolute:
                raise _err(source, f"joint {model.names[j]!r}: type {kind(j)[10:]}: jumpbot "
                                   "needs revolute or continuous joints above the root")
            iq, iv = model.joints[j].idx_q, model.joints[j].idx_v
            lo = hi = None
            if model.joints[j].nq == 1:
                lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
                lo = None if abs(lo) >= 1e300 else lo
                hi = None if abs(hi) >= 1e300 else hi
            eff, vel = float(model.effortLimit[iv]), float(model.velocityLimit[iv])
            act = (Actuator(eff, vel if vel < 1e300 else math.inf)
                   if 0 < eff < 1e300 and 0 < vel and "actuators" not in ign else None)
            joints.append((model.names[j], axis(j), lo, hi, act))
            refs.append(0.0)
        M = data.oMi[j]
        inert = model.inertias[j]
        links.append((link_of(j), M.translation.copy(),
                      M.act(inert.lever.copy()),
                      float(inert.mass), M.rotation @ inert.inertia @ M.rotation.T))
        frames.append((M.translation.copy(), M.rotation.copy()))
    names = [lk[0] for lk in links]
    tips = {}
    for f, fo in zip(model.frames, data.oMf, strict=True):
        if f.name.endswith(":tip") and f.name[:-4] in names:
            tips[names.index(f.name[:-4])] = fo.translation.copy()
    normal = root_axis if root_axis is not None else joints[0][1] if joints else None
    if normal is not None and abs(normal[2]) < 1e-9:
        g = np.array([0.0, 0.0, -gravity])
    else:
        g = np.array([0.0, -gravity, 0.0])
    rname = model.names[first] if root_axis is not None else None
    root = (rname, root_axis, 0.0)
    cl, cj, cr, caxis, tip, fields = _rooted(source, contact, names, frames, tips, links,
                                             joints, refs, root)
    return _chain_to_robot(source, model.name or _stem(source), g, "passive", cl, cj, caxis,
                           tip, refs=cr, file_map=_file_map(source, fields, root_axis))


def load_robot(name_or_path: str | Path | Robot, contact=None, ignore=()) -> Robot:
    """Load a robot: a built-in name (see :func:`jumpbot.model.builtin_robots`) or a path to a TOML file,
    an MJCF file (``.xml``/``.mjcf``, :func:`from_mjcf`) or a URDF file
    (``.urdf``, :func:`from_urdf`, gravity 9.81 m/s^2).

    MJCF and URDF only: ``contact`` names the body the chain stands on, at either end of
    the file's chain (a robot described from the torso down is re-rooted there), as a
    body name or ``(body name, (x, y, z))`` with the contact point in that body's frame;
    ``ignore`` lists joint properties jumpbot has no place for and drops instead of
    refusing (``"armature"``, ``"damping"``, ``"frictionloss"``, ``"stiffness"``,
    ``"actuators"``). The robot's ``file_map`` maps joint angles and torques back to the
    file's names and signs.

    A :class:`Robot` passed in is returned unchanged. The file is read as UTF-8; a UTF-8
    byte-order mark at its start is allowed.

    Raises
    ------
    RobotFileError
        If the name is neither a built-in nor a readable file (a directory, a missing
        file), or the file is invalid.
    """
    if isinstance(name_or_path, Robot) and contact is None and not ignore:
        return name_or_path
    if contact is not None or ignore:
        suffix = Path(str(name_or_path)).suffix.lower() if isinstance(name_or_path,
                                                                        (str, Path)) else ""
        if suffix not in (".xml", ".mjcf", ".urdf"):
            what = "contact" if contact is not None else "ignore"
            raise InputError(f"{what} = {show_value(contact if contact is not None else ignore)}: "
                             "applies to MJCF and URDF files only (a TOML robot already "
                             "starts at its contact point)")
    if not isinstance(name_or_path, (str, Path)):
        raise RobotFileError(f"robot = {show_value(name_or_path)}: must be a built-in robot name, "
                             "the path of a TOML robot file or a jumpbot.Robot")
    text = str(name_or_path)
    builtins = builtin_robots()
    if text in builtins:
        return builtin_robot(text)
    path = Path(text)
    if path.is_dir():
        raise RobotFileError(f"robot {text!r}: is a directory, not a robot file (give the "
                             "path of a TOML file or one of the built-ins: "
                             f"{', '.join(builtins)})")
    if not path.exists():
        raise RobotFileError(
            f"robot {text!r}: no such file and not a built-in robot "
            f"(built-ins: {', '.join(builtins)})"
        )
    if not path.is_file():  # a named pipe or a device would block the read, or never end
        raise RobotFileError(f"robot {text!r}: not a regular file (a pipe, socket or device); "
                             "give the path of a robot file")
    suffix = path.suffix.lower()
    if suffix in (".xml", ".mjcf", ".urdf"):  # MuJoCo's or Pinocchio's own parser
        reader = from_urdf if suffix == ".urdf" else from_mjcf
        return reader(path, str(path), contact=contact, ignore=ignore)
    return read_robot_toml(path, str(path))

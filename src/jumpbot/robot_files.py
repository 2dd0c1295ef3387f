"""jumpbot robots as MJCF (MuJoCo) and URDF (Pinocchio, ROS) text.

:func:`to_mjcf` and :func:`to_urdf` write any :class:`jumpbot.Robot` so that MuJoCo can
simulate it and Pinocchio can load it, with the same dynamics as jumpbot's (checked to 1e-9
in tests/test_robot_files_export.py).

Both files use jumpbot's own plane: the chain moves in the x-y plane, every joint turns
about +z (counter-clockwise positive), gravity acts along -y. Each link is a body (MJCF) or
link (URDF) whose frame sits at its proximal joint with its x axis along the link: the COM
at ``(com_ratio * length, 0, 0)``, the mass, and the inertia about the COM ``I`` on all
three axes (only the z entry plays a part in planar motion). Link ``i + 1``'s frame sits at
``(length_i, 0, 0)`` in link ``i``'s frame, on the joint ``joint_i``.

The root is planar, at the foot tip (link 1's proximal end):

* MJCF: three joints in link 1's body: slide x, slide y, hinge z, so that
  ``qpos = qvel = (x_tip, y_tip, theta_1, q_1, .., q_{n-1})``;
  ``<option gravity="0 -g 0">``; each limited joint has ``range`` with ``limited="true"``;
  each actuated joint a ``<motor>`` with gear 1 and ``ctrlrange`` = ``forcerange`` =
  +-stall torque (MuJoCo has no torque-speed line: the no-load speed is kept in a
  ``<custom><numeric name="no_load_speed:JOINT">``). Every link has a capsule geom along
  it that collides with the floor (a plane through the origin with normal +y) but not
  with the other links; a site ``foot_tip`` marks the contact point.
* URDF: a ``planar`` joint (normal +z) from a massless root link ``world`` to link 1 (in
  Pinocchio a ``JointModelPlanar``: ``q = (x, y, cos theta_1, sin theta_1, ..)``,
  ``v = (velocity of the foot tip in link 1's frame, omega_1, ..)``); a limited joint is
  ``revolute`` with ``<limit lower upper>`` (a missing side, and the effort and velocity of
  a joint with no actuator, written as the largest double, 1.8e308: URDF parsers refuse
  ``inf``), an unlimited
  one ``continuous`` (Pinocchio: ``JointModelRUBZ``, ``q = (cos q_i, sin q_i)``);
  ``<limit effort velocity>`` = stall torque and no-load speed where there is an actuator.
  URDF has no gravity: set Pinocchio's ``model.gravity.linear = (0, -g, 0)`` after loading
  (``model.gravity.linear[:] = [0, -robot.gravity, 0]``); the value is in a comment at the
  top of the file.

Names: the links' and joints' names are used as they are (XML-escaped); the names this
module adds (``world``, ``root``, ``root_x``/``root_y``/``root_z``, ``floor``) get a ``_``
appended while they clash with one of the robot's; in MJCF a link named ``world`` (MuJoCo's
world body) becomes the body ``world_``.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

__all__ = ["to_mjcf", "to_urdf", "from_mjcf", "from_urdf"]


def _f(x: float) -> str:
    """A float as text that reads back to the same double (repr), ``inf``/``-inf`` as such."""
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


# urdfdom (the parser of Pinocchio, ROS) refuses "inf": a missing side of a joint's limits, or
# the effort and velocity URDF requires in <limit> of a joint with no actuator, is written as
# the largest double and read back as "none".
URDF_INF = "1.7976931348623157e+308"


def _unique(base: str, taken: set[str]) -> str:
    name = base
    while name in taken:
        name += "_"
    taken.add(name)
    return name


def _check(robot):
    from .errors import RobotFileError
    from .model import Robot

    if not isinstance(robot, Robot):
        raise RobotFileError(f"robot = {type(robot).__name__}: must be a jumpbot.Robot "
                             "(load one with jumpbot.load_robot)")
    return robot


def _radius(robot) -> float:
    """Capsule radius of the links' geoms: 2 % of the shortest link (visual and floor contact)."""
    return 0.02 * min(lk.length for lk in robot.links)


def to_mjcf(robot) -> str:
    """The MJCF (MuJoCo XML) text of ``robot``; see the module docstring for the layout.

    ``mujoco.MjModel.from_xml_string(to_mjcf(robot))`` gives ``qpos = qvel = (x_tip, y_tip,
    theta_1, q_1, .., q_{n-1})`` and one actuator per actuated joint (in joint order).
    """
    robot = _check(robot)
    links, joints = robot.links, robot.joints
    jnames = {j.name for j in joints}
    root = [_unique(f"root_{a}", jnames) for a in "xyz"]
    # "world" is MuJoCo's name of the world body: a link of that name becomes "world_"
    taken = {lk.name for lk in links} | {"world"}
    bname = [lk.name if lk.name != "world" else _unique("world_", taken) for lk in links]
    floor = _unique("floor", {b + ":geom" for b in bname})
    site = "foot_tip"
    r = _radius(robot)
    q = quoteattr

    def body(i: int, inner: str) -> str:
        lk = links[i]
        a = lk.com_ratio * lk.length
        I = lk.inertia  # noqa: E741
        pos = "0 0 0" if i == 0 else f"{_f(links[i - 1].length)} 0 0"
        if i == 0:
            jx = (f'<joint name={q(root[0])} type="slide" axis="1 0 0"/>'
                  f'<joint name={q(root[1])} type="slide" axis="0 1 0"/>'
                  f'<joint name={q(root[2])} type="hinge" axis="0 0 1"/>')
            extra = f'<site name="{site}" pos="0 0 0" size="{_f(r)}"/>'
        else:
            jt = joints[i - 1]
            lim = ""
            if jt.lower is not None or jt.upper is not None:
                lo = -math.inf if jt.lower is None else jt.lower
                hi = math.inf if jt.upper is None else jt.upper
                lim = f' limited="true" range="{_f(lo)} {_f(hi)}"'
            else:
                lim = ' limited="false"'
            jx = f'<joint name={q(jt.name)} type="hinge" axis="0 0 1" pos="0 0 0"{lim}/>'
            extra = ""
        if i == len(links) - 1:  # the top link's distal end, for importers (from_mjcf)
            extra += (f'<site name={q(bname[i] + ":tip")} pos="{_f(lk.length)} 0 0" '
                      f'size="{_f(r)}"/>')
        return (f'<body name={q(bname[i])} pos="{pos}">'
                f'<inertial pos="{_f(a)} 0 0" mass="{_f(lk.mass)}" '
                f'diaginertia="{_f(I)} {_f(I)} {_f(I)}"/>'
                f"{jx}"
                f'<geom name={q(bname[i] + ":geom")} type="capsule" size="{_f(r)}" '
                f'fromto="0 0 0 {_f(lk.length)} 0 0" contype="0" conaffinity="1" '
                f'mass="0"/>'
                f"{extra}{inner}</body>")

    inner = ""
    for i in range(len(links) - 1, -1, -1):
        inner = body(i, inner)
    motors, numerics = [], []
    for jt in joints:
        if jt.actuator is None:
            continue
        s = _f(jt.actuator.stall_torque)
        motors.append(f'<motor name={q(jt.name)} joint={q(jt.name)} gear="1" '
                      f'ctrllimited="true" ctrlrange="-{s} {s}" '
                      f'forcelimited="true" forcerange="-{s} {s}"/>')
        numerics.append(f'<numeric name={q("no_load_speed:" + jt.name)} '
                        f'data="{_f(jt.actuator.no_load_speed)}"/>')
    numerics.append(f'<text name="jumpbot:stance_pivot" data={q(robot.stance_pivot)}/>')
    return (
        f"<mujoco model={q(robot.name)}>\n"
        "  <!-- written by jumpbot: the chain moves in the x-y plane, joints turn about +z, "
        "gravity along -y -->\n"
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>\n'
        f'  <option gravity="0 {_f(-robot.gravity)} 0"/>\n'
        f"  <custom>{''.join(numerics)}</custom>\n"
        "  <worldbody>\n"
        f'    <geom name={q(floor)} type="plane" size="0 0 1" zaxis="0 1 0" '
        'contype="1" conaffinity="0"/>\n'
        f"    {inner}\n"
        "  </worldbody>\n"
        + (f"  <actuator>{''.join(motors)}</actuator>\n" if motors else "")
        + "</mujoco>\n"
    )


def to_urdf(robot) -> str:
    """The URDF text of ``robot``; see the module docstring for the layout.

    Load it in Pinocchio with ``model = pin.buildModelFromXML(text)`` and then
    ``model.gravity.linear[:] = [0, -robot.gravity, 0]`` (URDF has no gravity).
    """
    robot = _check(robot)
    links, joints = robot.links, robot.joints
    lnames = {lk.name for lk in links}
    jnames = {j.name for j in joints}
    world = _unique("world", lnames)
    root = _unique("root", jnames)
    q = quoteattr
    out = [
        '<?xml version="1.0"?>',
        f"<!-- written by jumpbot: the chain moves in the x-y plane, joints turn about +z; "
        f"URDF has no gravity: set it to (0, {_f(-robot.gravity)}, 0) m/s^2 "
        f"(Pinocchio: model.gravity.linear) -->",
        f"<robot name={q(robot.name)}>",
        f"  <link name={q(world)}/>",
        f'  <joint name={q(root)} type="planar">',
        f"    <parent link={q(world)}/><child link={q(links[0].name)}/>",
        '    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>',
        "  </joint>",
    ]
    r = _radius(robot)
    for i, lk in enumerate(links):
        I = _f(lk.inertia)  # noqa: E741
        half = 0.5 * lk.length
        out += [
            f"  <link name={q(lk.name)}>",
            "    <inertial>",
            f'      <origin xyz="{_f(lk.com_ratio * lk.length)} 0 0" rpy="0 0 0"/>',
            f'      <mass value="{_f(lk.mass)}"/>',
            f'      <inertia ixx="{I}" ixy="0" ixz="0" iyy="{I}" iyz="0" izz="{I}"/>',
            "    </inertial>",
            "    <visual>",
            f'      <origin xyz="{_f(half)} 0 0" rpy="0 1.5707963267948966 0"/>',
            f'      <geometry><cylinder radius="{_f(r)}" length="{_f(lk.length)}"/></geometry>',
            "    </visual>",
            "  </link>",
        ]
        if i == 0:
            continue
        jt = joints[i - 1]
        limited = jt.lower is not None or jt.upper is not None
        attrs = []
        if limited:
            attrs += [f'lower="{"-" + URDF_INF if jt.lower is None else _f(jt.lower)}"',
                      f'upper="{URDF_INF if jt.upper is None else _f(jt.upper)}"']
        if jt.actuator is not None:
            attrs += [f'effort="{_f(jt.actuator.stall_torque)}"',
                      f'velocity="{_f(jt.actuator.no_load_speed)}"']
        elif limited:  # URDF requires effort and velocity in <limit>: none known
            attrs += [f'effort="{URDF_INF}"', f'velocity="{URDF_INF}"']
        limit = f"<limit {' '.join(attrs)}/>" if attrs else ""
        out += [
            f'  <joint name={q(jt.name)} type="{"revolute" if limited else "continuous"}">',
            f"    <parent link={q(links[i - 1].name)}/><child link={q(lk.name)}/>",
            f'    <origin xyz="{_f(links[i - 1].length)} 0 0" rpy="0 0 0"/>'
            f'<axis xyz="0 0 1"/>{limit}',
            "  </joint>",
        ]
    last = links[-1]
    tip = _unique(last.name + ":tip", set(lnames))
    out += [  # the top link's distal end, a frame for importers (from_urdf)
        f"  <link name={q(tip)}/>",
        f'  <joint name={q(_unique(tip + "_joint", jnames | {root}))} type="fixed">',
        f"    <parent link={q(last.name)}/><child link={q(tip)}/>",
        f'    <origin xyz="{_f(last.length)} 0 0" rpy="0 0 0"/>',
        "  </joint>",
    ]
    out.append("</robot>")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------------------
# Import: MJCF through mujoco.MjSpec, URDF through Pinocchio's parser
# --------------------------------------------------------------------------------------

def _err(source: str, what: str):
    from .errors import RobotFileError

    return RobotFileError(f"{source}: {' '.join(str(what).split())}")


def _chain_to_robot(source, name, gravity, stance_pivot, links, joints, root_axis, tip):
    """A Robot from the chain in world coordinates.

    ``links``: [(name, anchor (3,), com (3,), mass, inertia (3, 3) about the COM in world
    axes)], anchor of link 1 = the foot tip; ``joints``: [(name, axis (3,), lower, upper,
    actuator)] of joint 1..n-1 in file coordinates; ``root_axis``: the root hinge's axis or
    None; ``tip``: the top link's distal end (3,) or None; ``gravity``: (3,) vector.
    """
    import numpy as np

    from .model import Joint, Link, Robot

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
        perp = float(u[0] * rel[1] - u[1] * rel[0])
        if abs(perp) > 1e-9 * length:
            raise _err(source, f"link {lname!r}: its centre of mass lies {perp:.3g} m off the "
                               "line from joint to joint: jumpbot needs it on that line "
                               "(off-line COMs are not supported yet)")
        ratio = float(rel @ u) / length
        ratio = min(max(ratio, 0.0), 1.0) if abs(ratio - min(max(ratio, 0.0), 1.0)) < 1e-12 \
            else ratio
        izz = float(normal @ np.asarray(inertia3, float) @ normal)
        out_links.append(Link(name=lname, length=length, com_ratio=ratio, mass=float(mass),
                              inertia=izz))
        thetas.append(math.atan2(u[1], u[0]))
    out_joints = []
    for i, (jname, _axis, lo, hi, act) in enumerate(joints):
        off = math.remainder(thetas[i + 1] - thetas[i], 2 * math.pi)
        s = signs[i]
        if s < 0:
            lo, hi = (None if hi is None else -hi), (None if lo is None else -lo)
        out_joints.append(Joint(name=jname, lower=None if lo is None else off + lo,
                                upper=None if hi is None else off + hi, actuator=act))
    return Robot(name=name, links=tuple(out_links), joints=tuple(out_joints), gravity=gn,
                 stance_pivot=stance_pivot, source=source)


def from_mjcf(path, source: str | None = None):
    """A :class:`jumpbot.Robot` from an MJCF file, read by ``mujoco.MjSpec``.

    Accepted: a serial chain of bodies below the world body, each with one hinge about a
    common axis, the first body with a planar root (slide, slide, hinge), a free joint, or
    one hinge (the foot pivot); the foot tip is the root hinge's anchor (the body's origin
    under a free joint). Masses, COMs and inertias from the bodies; ``range`` of limited
    joints; a motor on a joint gives ``stall_torque = |gear| * min(|forcerange|)`` (or of
    ``ctrlrange``) and needs a ``<numeric name="no_load_speed:JOINT">``; the top link ends at
    a site named ``<body>:tip`` (else twice as far as its COM).
    """
    import mujoco
    import numpy as np

    from .model import Actuator

    source = str(path) if source is None else source
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise _err(source, f"not a valid MJCF file: {exc}") from None
    for b in spec.bodies[1:]:
        if not b.explicitinertial and not b.geoms:
            raise _err(source, f"body {b.name!r}: no mass: jumpbot needs an <inertial> "
                               "element (mass, pos, diaginertia) or geoms on every body")
    try:
        model = spec.compile()
    except ValueError as exc:
        raise _err(source, f"MuJoCo cannot compile it: {exc}") from None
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
    links, joints = [], []
    root_axis = None
    for i in range(1, nb):
        jids = list(range(model.body_jntadr[i], model.body_jntadr[i] + model.body_jntnum[i]))
        types = [int(model.jnt_type[j]) for j in jids]
        if i == 1:
            if types == [T.mjJNT_FREE]:
                anchor = data.xpos[1].copy()
            elif types in ([T.mjJNT_HINGE], [T.mjJNT_SLIDE, T.mjJNT_SLIDE, T.mjJNT_HINGE]):
                anchor = data.xanchor[jids[-1]].copy()
                root_axis = data.xaxis[jids[-1]].copy()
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
        R = data.ximat[i].reshape(3, 3)
        inertia3 = R @ np.diag(model.body_inertia[i]) @ R.T
        links.append((bname(i), anchor, data.xipos[i].copy(), float(model.body_mass[i]),
                      inertia3))
    by_id = {jt[5]: jt for jt in joints}
    for a in range(model.nu):
        aname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator{a}"
        j = int(model.actuator_trnid[a, 0])
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT or j not in by_id:
            raise _err(source, f"actuator {aname!r}: jumpbot needs actuators on the hinge "
                               "joints above the foot")
        gear = abs(float(model.actuator_gear[a, 0]))
        if model.actuator_forcelimited[a]:
            stall = float(np.min(np.abs(model.actuator_forcerange[a])))
        elif model.actuator_ctrllimited[a]:
            stall = gear * float(np.min(np.abs(model.actuator_ctrlrange[a])))
        else:
            raise _err(source, f"actuator {aname!r}: no forcerange or ctrlrange: jumpbot "
                               "needs the stall torque")
        key = f"no_load_speed:{by_id[j][0]}"
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, key)
        if nid < 0:
            raise _err(source, f"actuator {aname!r}: no no-load speed: add <custom><numeric "
                               f"name=\"{key}\" data=\"RAD_PER_S\"/></custom>")
        by_id[j][4] = Actuator(stall, float(model.numeric_data[model.numeric_adr[nid]]))
    tip = None
    last = nb - 1
    for s in range(model.nsite):
        if model.site_bodyid[s] == last and (mujoco.mj_id2name(
                model, mujoco.mjtObj.mjOBJ_SITE, s) or "") == f"{bname(last)}:tip":
            tip = data.site_xpos[s].copy()
    pivot = "passive"
    tid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "jumpbot:stance_pivot")
    if tid >= 0:
        adr = model.text_adr[tid]
        pivot = bytes(model.text_data[adr:adr + model.text_size[tid] - 1]).decode()
    name = spec.modelname or _stem(source)
    return _chain_to_robot(source, name, model.opt.gravity.copy(), pivot, links,
                           [tuple(jt[:5]) for jt in joints], root_axis, tip)


def _stem(source: str) -> str:
    from pathlib import Path

    return Path(source).stem or "robot"


def from_urdf(path, source: str | None = None, gravity: float = 9.81):
    """A :class:`jumpbot.Robot` from a URDF file, read by Pinocchio (``buildModelFromUrdf``).

    Accepted: a serial chain of revolute/continuous joints about a common axis, under a
    ``planar`` root joint, a prismatic-prismatic-revolute root, or a first revolute joint
    (the foot pivot). URDF has no gravity: it is taken as ``gravity`` m/s^2 along -z when z
    lies in the plane of motion, else along -y (jumpbot's own layout, normal +z). Limits
    from ``<limit lower upper>``, actuators from ``effort`` (stall torque) and ``velocity``
    (no-load speed) where both are finite and below 1e300; the top link ends at the frame
    of a link on a fixed joint named ``<link>:tip`` (else twice as far as its COM).
    """
    import numpy as np
    import pinocchio as pin

    from .model import Actuator

    source = str(path) if source is None else source
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as exc:
        raise _err(source, f"not a valid URDF file: {exc}") from None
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
    links, joints = [], []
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
            act = (Actuator(eff, vel) if 0 < eff < 1e300 and 0 < vel < 1e300 else None)
            joints.append((model.names[j], axis(j), lo, hi, act))
        M = data.oMi[j]
        inert = model.inertias[j]
        links.append((link_of(j), M.translation.copy(),
                      M.act(inert.lever.copy()),
                      float(inert.mass), M.rotation @ inert.inertia @ M.rotation.T))
    tip = None
    want = f"{links[-1][0]}:tip"
    for f, fo in zip(model.frames, data.oMf, strict=True):
        if f.name == want:
            tip = fo.translation.copy()
    normal = root_axis if root_axis is not None else joints[0][1] if joints else None
    if normal is not None and abs(normal[2]) < 1e-9:
        g = np.array([0.0, 0.0, -gravity])
    else:
        g = np.array([0.0, -gravity, 0.0])
    return _chain_to_robot(source, model.name or _stem(source), g, "passive", links,
                           joints, root_axis, tip)

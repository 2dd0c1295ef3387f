"""jumpbot robots written as MJCF (MuJoCo) and URDF (Pinocchio, ROS) text.

:func:`mjcf_text` and :func:`urdf_text` write any :class:`jumpbot.Robot` (``Robot.to_mjcf``,
``Robot.to_urdf`` and :mod:`jumpbot.robot_files` call them) so that MuJoCo can
simulate it and Pinocchio can load it, with the same dynamics as jumpbot's (checked to 1e-9
in tests/test_robot_files_export.py).

Both files use jumpbot's own plane: the chain moves in the x-y plane, every joint turns
about +z (counter-clockwise positive), gravity acts along -y. Each link is a body (MJCF) or
link (URDF) whose frame sits at its proximal joint with its x axis along the link: the COM
at ``(com_ratio * length, com_offset, 0)``, the mass, and the inertia about the COM ``I`` on all
three axes (only the z entry plays a part in planar motion). Link ``i + 1``'s frame sits at
``(length_i, 0, 0)`` in link ``i``'s frame, on the joint ``joint_i``.

The root is planar, at the foot tip (link 1's proximal end):

* MJCF: three joints in link 1's body: slide x, slide y, hinge z, so that
  ``qpos = qvel = (x_tip, y_tip, theta_1, q_1, .., q_{n-1})``;
  ``<option gravity="0 -g 0">``; each limited joint has ``range`` with ``limited="true"``;
  each actuated joint a ``<motor>`` with gear 1 and ``ctrlrange`` = ``forcerange`` =
  +-stall torque (MuJoCo has no torque-speed line: the no-load speed is kept in a
  ``<custom><numeric name="no_load_speed:JOINT">``, left out when it is inf, the box
  alone). Every link has a capsule geom along
  it that collides with the floor (a plane through the origin with normal +y) but not
  with the other links; a site ``foot_tip`` marks the contact point.
* URDF: a ``planar`` joint (normal +z) from a massless root link ``world`` to link 1 (in
  Pinocchio a ``JointModelPlanar``: ``q = (x, y, cos theta_1, sin theta_1, ..)``,
  ``v = (velocity of the foot tip in link 1's frame, omega_1, ..)``); a limited joint is
  ``revolute`` with ``<limit lower upper>`` (a missing side, and the effort and velocity of
  a joint with no actuator, written as the largest double, 1.8e308: URDF parsers refuse
  ``inf``), an unlimited
  one ``continuous`` (Pinocchio: ``JointModelRUBZ``, ``q = (cos q_i, sin q_i)``);
  ``<limit effort velocity>`` = stall torque and no-load speed where there is an actuator
  (an inf no-load speed, the box alone, as the largest double too). URDF has no gravity:
  set Pinocchio's ``model.gravity.linear = (0, -g, 0)`` after loading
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

__all__ = ["mjcf_text", "urdf_text", "URDF_INF"]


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


def _radius(robot) -> float:
    """Capsule radius of the links' geoms: 2 % of the shortest link (visual and floor contact)."""
    return 0.02 * min(lk.length for lk in robot.links)


def mjcf_text(robot) -> str:
    """The MJCF (MuJoCo XML) text of ``robot``; see the module docstring for the layout.

    ``mujoco.MjModel.from_xml_string(mjcf_text(robot))`` gives ``qpos = qvel = (x_tip, y_tip,
    theta_1, q_1, .., q_{n-1})`` and one actuator per actuated joint (in joint order).
    """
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
                f'<inertial pos="{_f(a)} {_f(lk.com_offset)} 0" mass="{_f(lk.mass)}" '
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
        if math.isfinite(jt.actuator.no_load_speed):  # inf (box only): no numeric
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


def urdf_text(robot) -> str:
    """The URDF text of ``robot``; see the module docstring for the layout.

    Load it in Pinocchio with ``model = pin.buildModelFromXML(text)`` and then
    ``model.gravity.linear[:] = [0, -robot.gravity, 0]`` (URDF has no gravity).
    """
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
            f'      <origin xyz="{_f(lk.com_ratio * lk.length)} {_f(lk.com_offset)} 0" '
            'rpy="0 0 0"/>',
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
            w0 = jt.actuator.no_load_speed   # inf (the box alone): the largest double
            attrs += [f'effort="{_f(jt.actuator.stall_torque)}"',
                      f'velocity="{_f(w0) if math.isfinite(w0) else URDF_INF}"']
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

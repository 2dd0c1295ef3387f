"""A second simulator's opinion: a jump program (or a plan) replayed in MuJoCo, the differences
measured.

jumpbot's jumps use rigid contact (impact maps, exact lift-off, a pinned or flat foot);
MuJoCo's contacts are soft. :func:`mujoco` runs the *same jump program* in both and compares
them: lift-off time, apex height, flight time, touchdown time, peak ground force, the landing
(stands, tips, falls) and the energy. :func:`sweep` repeats the MuJoCo side over its timestep
and contact stiffness and reports the settings at which lift-off time and apex agree.

The MuJoCo model
    The robot's own MJCF (:meth:`jumpbot.Robot.to_mjcf`: the chain in the x-y plane, the
    planar root at the foot tip), edited with ``mujoco.MjSpec``:

    * every link's capsule gets the contact radius ``r`` (:class:`MujocoSettings`
      ``contact_radius``, default the exporter's radius, 2 % of the shortest link) and the
      floor plane is lowered by ``r``: a capsule touches the floor exactly when its link line
      reaches jumpbot's ground, y = 0. Link 1's capsule is the foot: both its ends (the tip
      and the heel, where MuJoCo's capsule-plane collision puts its contacts) and its sole.
      The other links' capsules start ``2 r`` past their proximal joint (the ankle's point
      is the heel's), so any of them touching the floor is a fall;
    * the ground's friction ``mu`` on the floor and every capsule (``condim`` 3; ``mu = 0``:
      condim 1, frictionless; ``mu = None``, unlimited in jumpbot: 1e3), the same ``solref``
      and ``solimp`` on every geom;
    * ``opt.timestep`` and ``opt.integrator`` (and ``opt.cone``) from the settings;
    * MuJoCo's own joint limits off: jumpbot's joint stops (springs and dampers, when the
      actuation has them on) act as joint torques instead, so both runs have the same stops.

    A robot read from an MJCF file (``robot.file_map``, :func:`jumpbot.load_robot`) runs on
    that file instead (``model="auto"``; :data:`MODELS`): its own geoms, floor (the world
    body's geoms), friction, ``solref``, ``solimp``, ``condim``, margins; the settings give
    the timestep, integrator and cone, its joint limits are off as above and its actuators
    too (the law's torques act through ``qfrc_applied``). The contact body and point, and
    each joint's sign and offset, are the import's: ``theta_1 = root_sign q_root +
    root_offset``, ``q_i = sign_i q_file + offset_i``, the foot tip the contact point placed
    by the two root slides; jumpbot's ground y = 0 is where link 1, flat, touches the
    file's floor. The foot is every geom of link 1's body (a contact nearer the tip than the
    heel is the tip's), any geom of another link on the floor a fall. A file that cannot
    be mapped is refused (an :class:`InputError` naming why): a chain re-rooted at
    ``contact=`` (described from the other end), a root other than slide, slide, hinge on
    the world body (a free joint, a hinge pinning the foot), a robot whose masses differ
    from the file's (changed since it was read).

The control
    Every step, from MuJoCo's state (``qpos = (x_tip, y_tip, theta_1, q)``) and the phase its
    contacts say (no foot contact: flight; the tip alone: stance; both ends: flat, theta_1
    taken as the flat angle), the whole-jump kernel's right-hand side
    (:func:`jumpbot.kernels.jump.evaluate`, a numba function called from Python: the one
    definition of the control laws, the reference program, the centre-of-pressure limit, the
    servo envelope and the joint stops) gives the torques; they act on the joints through
    ``qfrc_applied`` for that step (zero-order hold). The hybrid law's adaptive weights and
    the servos' work are integrated alongside (explicit Euler, one step).

The events
    Detected from MuJoCo's contacts after every step (a foot end is on the ground while its
    distance to the floor is below :data:`CONTACT_SKIN`), and fired into the program as
    jumpbot's resets fire them (the next stage, if it waits for the event, starts with its
    capture of the joints' state and its gains: ``kernels.references.next_on_event`` and
    ``capture``, :func:`jumpbot.kernels.jump.restore`): ``liftoff`` (the last foot contact
    opens), ``touchdown`` and ``landing`` (a foot contact closes after a flight: the first
    closing is the landing, MuJoCo's contact has no bounce to wait for), ``flat`` (both ends
    of the foot on the ground after stance: a heel strike), ``apex`` (the COM's vertical
    velocity turns negative in flight); ``roll`` (one end lifts off a flat foot) is logged.
    The heel alone on the ground with the tip above it by more than :data:`TIP_CLEARANCE`
    of the foot's length is jumpbot's heel phase (a heel-first touchdown, logged
    ``heel_strike``, or a foot rocked onto its heel), the law run in the kernel's heel phase;
    the tip coming down again is a ``tip_strike`` (``flat`` fired when both ends are down).
    Time and joint-angle switches use the kernel's own guards and reset
    (:func:`jumpbot.kernels.jump.guard`, :func:`jumpbot.kernels.jump.reset`). As in jumpbot
    a run ends at ``fell`` (a link other than the foot on the ground).

Units: SI and radians throughout.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError

__all__ = ["MujocoSettings", "MujocoRun", "Row", "CrossCheck", "SweepRow", "Sweep",
           "mujoco", "run_mujoco", "sweep", "mujoco_model", "write_outputs", "INTEGRATORS",
           "MODELS",
           "OUTCOMES", "QUANTITIES", "FILES", "SWEEP_TIMESTEPS", "SWEEP_TIME_CONSTANTS",
           "UNLIMITED_MU", "CONTACT_SKIN", "TIP_CLEARANCE"]

INTEGRATORS = ("euler", "implicit", "implicitfast", "rk4")
"""MuJoCo's integrators a :class:`MujocoSettings` may name."""
OUTCOMES = ("stands", "tips", "falls", "slips", "airborne")
"""How a run ends: on its foot, tipped over the heel, fallen (another link on the ground),
slipped (jumpbot's terminal slip of a flat foot), or still in flight at the end."""
_ENDINGS = {"fell": "falls", "tipped": "tips", "slip": "slips"}  # terminal event -> outcome


def _outcome(final_event, last_phase) -> str:
    """A run's landing outcome from its terminal event (if any) and its last phase."""
    return _ENDINGS.get(final_event) or ("airborne" if last_phase == "flight" else "stands")


SWEEP_TIMESTEPS = (1e-3, 5e-4, 1e-4)
"""s: the timesteps of :func:`sweep`."""
SWEEP_TIME_CONSTANTS = (0.02, 0.01, 0.005, 0.002)
"""s: the solref time constants of :func:`sweep` (soft to stiff)."""
UNLIMITED_MU = 1e3
"""The friction coefficient MuJoCo gets for jumpbot's unlimited friction (mu = None)."""
CONTACT_SKIN = 1e-6
"""m: a foot end is on the ground while MuJoCo's distance to the floor is below this (the
geoms' ``margin`` and ``gap``: contacts this close are reported, not yet pushed): a contact
is seen from the instant it touches (a start at rest on the ground included) to the instant
it leaves, whatever its force."""
TIP_CLEARANCE = 0.02
"""Fraction of the foot's length: the heel alone on the ground with the tip higher than this
is the foot on its heel (jumpbot's heel phase: after a flight a heel-first touchdown, after
a flat foot a roll onto the heel); below it the foot counts as flat."""


@dataclass(frozen=True)
class MujocoSettings:
    """How MuJoCo simulates the robot's contacts.

    Attributes
    ----------
    timestep : float
        s, > 0 (MuJoCo's ``opt.timestep``; default 0.1 ms).
    solref : (float, float)
        MuJoCo's contact reference ``(time constant s, damping ratio)``: the contact behaves
        as a spring and damper of that time constant (> 0; MuJoCo stiffens nothing below 2
        timesteps) and damping ratio (> 0; 1: critically damped, no bounce; below 1 the
        contact gives back energy, a restitution). Default (0.002, 1): the stiffest of
        :func:`sweep`.
    solimp : tuple of 3 or 5 floats
        MuJoCo's impedance ``(d0, d_width, width[, midpoint, power])`` (default MuJoCo's own,
        (0.9, 0.95, 0.001, 0.5, 2)).
    condim : int
        1 (frictionless), 3 (sliding friction, default), 4 or 6.
    integrator : str
        One of :data:`INTEGRATORS` (default "implicitfast").
    cone : str
        "pyramidal" (MuJoCo's default) or "elliptic".
    contact_radius : float or None
        m, the capsules' radius (None: the exporter's, 2 % of the shortest link).
    """

    timestep: float = 1e-4
    solref: tuple = (0.002, 1.0)
    solimp: tuple = (0.9, 0.95, 0.001, 0.5, 2.0)
    condim: int = 3
    integrator: str = "implicitfast"
    cone: str = "pyramidal"
    contact_radius: float | None = None

    def __post_init__(self) -> None:
        dt = self.timestep
        if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)) \
                or not math.isfinite(dt) or dt <= 0:
            raise InputError(f"MuJoCo timestep = {dt!r}: must be a finite number > 0 (s)")
        object.__setattr__(self, "timestep", float(dt))
        sr = _floats("solref", self.solref, (2,))
        if not (sr[0] > 0 and sr[1] > 0):
            raise InputError(f"MuJoCo solref = {list(self.solref)!r}: must be (time constant "
                             "> 0 s, damping ratio > 0)")
        object.__setattr__(self, "solref", tuple(float(x) for x in sr))
        si = _floats("solimp", self.solimp, (3, 5))
        if not (0 < si[0] < 1 and 0 < si[1] < 1 and si[2] > 0):
            raise InputError(f"MuJoCo solimp = {list(self.solimp)!r}: d0 and d_width must lie "
                             "in (0, 1), width > 0 m")
        if si.size == 3:
            si = np.r_[si, 0.5, 2.0]
        object.__setattr__(self, "solimp", tuple(float(x) for x in si))
        if self.condim not in (1, 3, 4, 6) or isinstance(self.condim, bool):
            raise InputError(f"MuJoCo condim = {self.condim!r}: must be 1, 3, 4 or 6")
        if self.integrator not in INTEGRATORS:
            raise InputError(f"MuJoCo integrator = {self.integrator!r}: must be one of "
                             f"{', '.join(INTEGRATORS)}")
        if self.cone not in ("pyramidal", "elliptic"):
            raise InputError(f"MuJoCo cone = {self.cone!r}: must be pyramidal or elliptic")
        r = self.contact_radius
        if r is not None and (isinstance(r, bool) or not isinstance(
                r, (int, float, np.floating)) or not math.isfinite(r) or r <= 0):
            raise InputError(f"MuJoCo contact_radius = {r!r}: must be a distance > 0 m, or "
                             "None (the exporter's)")

    def describe(self) -> dict:
        """The settings as plain data (for a table, a manifest)."""
        return {"timestep": self.timestep, "solref": list(self.solref),
                "solimp": list(self.solimp), "condim": self.condim,
                "integrator": self.integrator, "cone": self.cone,
                "contact_radius": self.contact_radius}


def _floats(name, value, sizes):
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"MuJoCo {name} = {value!r}: must be numbers") from None
    if a.size not in sizes or not np.all(np.isfinite(a)):
        raise InputError(f"MuJoCo {name} = {value!r}: must be {' or '.join(map(str, sizes))} "
                         "finite numbers")
    return a


# --------------------------------------------------------------------------------------
# the model
# --------------------------------------------------------------------------------------

MODELS = ("auto", "file", "rebuilt")
"""Which MuJoCo model a replay runs on: "rebuilt" (jumpbot's export with the contact
geometry of the module's text), "file" (the MJCF file the robot was read from, with its own
geoms and contact settings) or "auto" (the file for a robot read from an MJCF file, else
rebuilt)."""


@dataclass(frozen=True, eq=False)
class _Model:
    model: object
    floor: frozenset     # the ground's geoms (the world body's)
    foot: frozenset      # link 1's geoms
    others: dict         # geom id -> link number (2..n) of the other links' geoms
    layout: object       # jumpbot's state <-> MuJoCo's qpos, qvel
    source: str          # "rebuilt" or the MJCF file


def mujoco_model(robot, settings: MujocoSettings | None = None, mu: float | None = 0.8,
                 model: str = "auto"):
    """The ``mujoco.MjModel`` a replay of ``robot`` runs on (``model``: one of
    :data:`MODELS`): jumpbot's export with the contact geometry and settings of the
    module's text (``mu``: the ground's friction coefficient; None: unlimited), or the MJCF
    file the robot was read from (its geoms, floor and contact settings; ``settings`` gives
    only the timestep, integrator and cone).

    Raises
    ------
    InputError
        MuJoCo cannot parse or compile the model; ``model="file"`` for a robot not read
        from an MJCF file; a file whose coordinates cannot be mapped to jumpbot's (a
        re-rooted chain, a root other than slide-slide-hinge, a robot changed since).
    """
    return _build(robot, MujocoSettings() if settings is None else settings, mu, model).model


def _mjcf_file(robot):
    """The MJCF file ``robot`` was read from, or None."""
    fm = getattr(robot, "file_map", None)
    if fm is None:
        return None
    return fm.source if Path(str(fm.source)).suffix.lower() in (".xml", ".mjcf") else None


def _build(robot, settings, mu, model="auto") -> _Model:
    if model not in MODELS:
        raise InputError(f"model = {model!r}: must be one of {', '.join(MODELS)}")
    path = _mjcf_file(robot)
    if model == "file" and path is None:
        raise InputError(f"model = 'file': robot {robot.name!r} was not read from an MJCF file "
                         f"(its source: {robot.source}); use model='rebuilt'")
    if path is not None and model != "rebuilt":
        return _build_file(robot, settings, path)
    return _build_rebuilt(robot, settings, mu)


def _options(spec, settings) -> None:
    """The settings' timestep, integrator and cone; MuJoCo's joint limits off (jumpbot's
    stops act as torques)."""
    import mujoco as mj

    for j in spec.joints:
        j.limited = mj.mjtLimited.mjLIMITED_FALSE
    spec.option.timestep = settings.timestep
    spec.option.integrator = {"euler": mj.mjtIntegrator.mjINT_EULER,
                              "implicit": mj.mjtIntegrator.mjINT_IMPLICIT,
                              "implicitfast": mj.mjtIntegrator.mjINT_IMPLICITFAST,
                              "rk4": mj.mjtIntegrator.mjINT_RK4}[settings.integrator]
    spec.option.cone = (mj.mjtCone.mjCONE_PYRAMIDAL if settings.cone == "pyramidal"
                        else mj.mjtCone.mjCONE_ELLIPTIC)


def _compile(robot, spec, what="its model"):
    try:
        return spec.compile()
    except Exception as exc:
        raise InputError(f"robot {robot.name!r}: MuJoCo cannot compile {what}: "
                         f"{_first_line(exc)}") from None


def _rebuilt_spec(robot, settings, mu):
    """(the MjSpec of jumpbot's export with the module's contact geometry, the link geoms,
    the floor geom)."""
    import mujoco as mj

    try:
        spec = mj.MjSpec.from_string(robot.to_mjcf())
    except Exception as exc:  # MuJoCo's parser raises ValueError with its message
        raise InputError(f"robot {robot.name!r}: MuJoCo cannot read its MJCF: "
                         f"{_first_line(exc)}") from None
    bodies = [spec.body(lk.name if lk.name != "world" else "world_") for lk in robot.links]
    link_geoms = [next(g for g in body.geoms) for body in bodies]
    # the exporter's capsule radius, unless the settings give one
    r = float(link_geoms[0].size[0] if settings.contact_radius is None
              else settings.contact_radius)
    friction = UNLIMITED_MU if mu is None else float(mu)
    condim = 1 if friction == 0.0 else settings.condim
    floor = next((g for g in spec.geoms if g.type == mj.mjtGeom.mjGEOM_PLANE), None)
    if floor is None:  # pragma: no cover - the exporter always writes one
        raise InputError(f"robot {robot.name!r}: its MJCF has no floor plane")
    floor.pos = [0.0, -r, 0.0]
    for i, (lk, geom) in enumerate(zip(robot.links, link_geoms, strict=True)):
        start = 0.0 if i == 0 else min(2.0 * r, 0.25 * lk.length)
        geom.fromto = [start, 0.0, 0.0, lk.length, 0.0, 0.0]
        geom.size = [r, 0.0, 0.0]
    for g in [floor, *link_geoms]:
        g.condim = condim
        g.friction = [friction, 0.0, 0.0]
        g.solref = list(settings.solref)
        g.solimp = list(settings.solimp)
        g.margin = CONTACT_SKIN
        g.gap = CONTACT_SKIN
    _options(spec, settings)
    return spec, link_geoms, floor


def _build_rebuilt(robot, settings, mu) -> _Model:
    import mujoco as mj

    spec, link_geoms, floor = _rebuilt_spec(robot, settings, mu)
    model = _compile(robot, spec)
    ids = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, g.name) for g in link_geoms]
    return _Model(model, frozenset([mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, floor.name)]),
                  frozenset(ids[:1]), {g: i + 2 for i, g in enumerate(ids[1:])},
                  _Direct(robot.n), "rebuilt")


def _build_file(robot, settings, path) -> _Model:
    """The user's MJCF file as MuJoCo's model: its geoms, floor and contact settings; the
    settings' timestep, integrator and cone; actuators off (the law's torques act through
    qfrc_applied); the contact body and point, and the joints' signs and offsets, from the
    import (``robot.file_map``)."""
    import mujoco as mj

    fm = robot.file_map
    where = f"robot {robot.name!r} (from {path})"
    if fm.rerooted:
        raise InputError(f"{where}: the file's chain was re-rooted at {fm.contact[0]!r} "
                         "(described from the other end): its root joints are not at "
                         "jumpbot's foot, so MuJoCo's state cannot be mapped to jumpbot's; "
                         "replay it with model='rebuilt'")
    try:
        spec = mj.MjSpec.from_file(str(path))
    except Exception as exc:
        raise InputError(f"{where}: MuJoCo cannot read the file: {_first_line(exc)}") from None
    _options(spec, settings)
    spec.option.disableflags |= int(mj.mjtDisableBit.mjDSBL_ACTUATION)
    model = _compile(robot, spec, f"its MJCF file {path}")
    names = fm.links
    bids = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, b) for b in names]
    if min(bids) < 0:
        raise InputError(f"{where}: the file has no body {names[bids.index(-1)]!r} of the "
                         "import: the file changed since the robot was read")
    for lk, b in zip(robot.links, bids, strict=True):
        if not math.isclose(float(model.body_mass[b]), lk.mass, rel_tol=1e-9, abs_tol=1e-15):
            raise InputError(f"{where}: link {lk.name!r} has mass {lk.mass:g} kg but the "
                             f"file's body {float(model.body_mass[b]):g} kg: the robot was "
                             "changed since it was read; replay it with model='rebuilt'")
    # the root: slide, slide, hinge (the planar root the import reads)
    jr = list(range(model.body_jntadr[bids[0]],
                    model.body_jntadr[bids[0]] + model.body_jntnum[bids[0]]))
    kinds = [int(model.jnt_type[j]) for j in jr]
    T = mj.mjtJoint
    if kinds != [T.mjJNT_SLIDE, T.mjJNT_SLIDE, T.mjJNT_HINGE] or \
            model.body_parentid[bids[0]] != 0:
        what = {(T.mjJNT_FREE,): "a free joint", (T.mjJNT_HINGE,): "a hinge to the world "
                "(the foot pinned: nothing can lift off)"}.get(tuple(kinds),
                                                             f"joints of types {kinds}")
        raise InputError(f"{where}: the file's root is {what}: the replay maps a planar root "
                         "(slide, slide, hinge about the plane's normal) on the world body; "
                         "replay it with model='rebuilt'")
    bodies_geoms = {}
    for g in range(model.ngeom):
        bodies_geoms.setdefault(int(model.geom_bodyid[g]), []).append(g)
    floor = frozenset(bodies_geoms.get(0, []))
    if not floor:
        raise InputError(f"{where}: the file has no floor (no geom on the world body)")
    foot = frozenset(bodies_geoms.get(bids[0], []))
    if not foot:
        raise InputError(f"{where}: the foot's body {names[0]!r} has no geom: nothing of it "
                         "can touch the floor")
    others = {g: i + 2 for i, b in enumerate(bids[1:]) for g in bodies_geoms.get(b, [])}
    layout = _FileLayout(robot, model, fm, bids, jr, where)
    layout.ground(floor, foot, where)
    return _Model(model, floor, foot, others, layout, str(path))


class _Direct:
    """jumpbot's export: qpos = qvel = (x_tip, y_tip, theta_1, q) already."""

    def __init__(self, n):
        self.n = n

    def set(self, model, data, P, V):
        data.qpos[:], data.qvel[:] = P, V

    def read(self, model, data):
        return data.qpos.copy(), data.qvel.copy()

    def apply(self, data, tau):
        data.qfrc_applied[3:] = tau

    def plane(self, point):
        return point[:2]


class _FileLayout:
    """An MJCF file's planar root and joints against jumpbot's (x_tip, y_tip, theta_1, q):
    ``q = sign q_file + offset``, ``theta_1 = root_sign q_root + root_offset`` (the
    import's :class:`jumpbot.robot_files.FileMap`), the foot tip the import's contact point
    on link 1's body, moved by the two slides; jumpbot's ground y = 0 lies where link 1,
    flat, touches the file's floor."""

    def __init__(self, robot, model, fm, bids, root_joints, where):
        import mujoco as mj

        self.mj, self.fm, self.n = mj, fm, robot.n
        jid = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, nm) for nm in fm.joints]
        if jid and min(jid) < 0 or fm.root_joint != mj.mj_id2name(
                model, mj.mjtObj.mjOBJ_JOINT, root_joints[2]):
            raise InputError(f"{where}: the file's joints are not the import's: the file "
                             "changed since the robot was read")
        self.slide_q = [int(model.jnt_qposadr[j]) for j in root_joints[:2]]
        self.slide_v = [int(model.jnt_dofadr[j]) for j in root_joints[:2]]
        self.hinge = root_joints[2]
        self.root_q = int(model.jnt_qposadr[self.hinge])
        self.root_v = int(model.jnt_dofadr[self.hinge])
        self.jq = np.array([model.jnt_qposadr[j] for j in jid], int)
        self.jv = np.array([model.jnt_dofadr[j] for j in jid], int)
        self.sign = np.array(fm.signs, float)
        self.off = np.array(fm.offsets, float)
        self.body = bids[0]
        self.local = np.array(fm.contact[1], float)
        self.E = np.stack([np.asarray(fm.ex, float), np.asarray(fm.ey, float)])   # (2, 3)
        self.origin = np.asarray(fm.origin, float)
        self.h = 0.0
        # the slides' axes in the plane (fixed: the root body hangs on the world)
        data = mj.MjData(model)
        mj.mj_kinematics(model, data)
        self.A = self.E @ np.stack([data.xaxis[j] for j in root_joints[:2]], axis=1)
        if abs(np.linalg.det(self.A)) < 1e-9:
            raise InputError(f"{where}: the file's root slides do not span the plane of "
                             "motion: MuJoCo's foot cannot be placed at jumpbot's")
        normal = np.cross(self.E[0], self.E[1])
        if np.linalg.norm(np.cross(data.xaxis[self.hinge], normal)) > 1e-9:
            raise InputError(f"{where}: the file's root hinge does not turn about the plane's "
                             "normal")
        self.model = model

    def plane(self, point):
        return self.E @ (np.asarray(point, float) - self.origin) - np.array([0.0, self.h])

    def _tip_and_anchor(self, data):
        R = data.xmat[self.body].reshape(3, 3)
        tip = self.plane(data.xpos[self.body] + R @ self.local)
        return tip, self.plane(data.xanchor[self.hinge])

    def set(self, model, data, P, V):
        mj = self.mj
        fs, fo = self.fm.root_sign, self.fm.root_offset
        data.qpos[:] = model.qpos0
        data.qvel[:] = 0.0
        data.qpos[self.root_q] = fs * (P[2] - fo)
        data.qpos[self.jq] = self.sign * (P[3:] - self.off)
        data.qpos[self.slide_q] = 0.0
        mj.mj_kinematics(model, data)
        tip, anchor = self._tip_and_anchor(data)
        data.qpos[self.slide_q] = np.linalg.solve(self.A, np.asarray(P[:2], float) - tip)
        w1 = V[2]
        r = tip - anchor
        v_rot = w1 * np.array([-r[1], r[0]])
        data.qvel[self.root_v] = fs * w1
        data.qvel[self.jv] = self.sign * V[3:]
        data.qvel[self.slide_v] = np.linalg.solve(self.A, np.asarray(V[:2], float) - v_rot)

    def read(self, model, data):
        self.mj.mj_kinematics(model, data)
        fs, fo = self.fm.root_sign, self.fm.root_offset
        tip, anchor = self._tip_and_anchor(data)
        w1 = fs * data.qvel[self.root_v]
        r = tip - anchor
        v = self.A @ data.qvel[self.slide_v] + w1 * np.array([-r[1], r[0]])
        P = np.r_[tip, fs * data.qpos[self.root_q] + fo,
                  self.sign * data.qpos[self.jq] + self.off]
        V = np.r_[v, w1, self.sign * data.qvel[self.jv]]
        return P, V

    def apply(self, data, tau):
        data.qfrc_applied[self.jv] = self.sign * tau

    def ground(self, floor, foot, where):
        """Put jumpbot's y = 0 where link 1, lying flat (theta_1 = 0) at x = 0, touches the
        file's floor."""
        mj, model = self.mj, self.model
        data = mj.MjData(model)
        P = np.r_[0.0, 0.0, 0.0, np.zeros(self.n - 1)]
        self.set(model, data, P, np.zeros_like(P))
        mj.mj_kinematics(model, data)
        big = 1e3
        d = min(mj.mj_geomDistance(model, data, g, f, big, None)
                for g in foot for f in floor)
        if not d < big:
            raise InputError(f"{where}: the foot's geoms never meet the file's floor (none "
                             "within 1 km)")
        self.h = -float(d)


def _first_line(exc) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


# --------------------------------------------------------------------------------------
# the MuJoCo run
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class MujocoRun:
    """One run in MuJoCo, sampled at every step (index 0: the start).

    Attributes
    ----------
    t : (N,) s
    phase : (N,) str
        "flight", "stance" (the tip alone on the ground) or "flat", from MuJoCo's contacts.
    theta, omega : (N, n) rad, rad/s
        Absolute link angles and rates.
    q, qd : (N, n - 1) rad, rad/s
    foot_pos : (N, 2) m
        The foot tip (MuJoCo's root).
    com_pos, com_vel : (N, 2) m, m/s
    ground_force : (N, 2) N
        The floor's force on the robot (the sum over MuJoCo's contacts).
    tau : (N, n - 1) N m
        The joint torques applied in the step that starts at each sample (the servo's output
        and the stops'); the last row repeats the one before.
    kinetic_energy, potential_energy : (N,) J
        jumpbot's definitions evaluated on MuJoCo's state.
    work_servo : (N,) J
        The servos' work so far, sum of the integral of tau q'.
    events : tuple of (t, kind)
        liftoff, touchdown, heel_strike, tip_strike, roll, apex, program (a stage switch),
        fell.
    outcome : str
        One of :data:`OUTCOMES`.
    settings : MujocoSettings
    wall_time_s : float
    model : str
        "rebuilt" (jumpbot's export) or the MJCF file the run's model came from.
    """

    t: np.ndarray
    phase: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    foot_pos: np.ndarray
    com_pos: np.ndarray
    com_vel: np.ndarray
    ground_force: np.ndarray
    tau: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    work_servo: np.ndarray
    events: tuple
    outcome: str
    settings: MujocoSettings
    wall_time_s: float = 0.0
    model: str = "rebuilt"

    def times(self, kind: str) -> list[float]:
        """The times of the events of ``kind``."""
        return [t for t, k in self.events if k == kind]


_FLIGHT, _STANCE, _FLAT, _HEEL = 0, 1, 2, 3
_PHASE_WORDS = np.array(["flight", "stance", "flat", "heel"])


def _start_qpos(robot, program, start):
    """(qpos, qvel, phase) of MuJoCo's root layout for jumpbot's start."""
    from .kinematics import com_velocity, foot_from_com
    from .state import FlatState, FlightState, StanceState, s_to_theta

    m = robot.n - 1
    if isinstance(start, str):
        if start not in ("flat", "stance"):
            raise InputError(f"start = {start!r}: must be flat or stance, or a FlatState, "
                             "StanceState or FlightState")
        if program is None:
            raise InputError("start: a passive run needs a start state (a FlightState, ...)")
        try:
            q0 = np.asarray(program.stages[0].reference(0.0, m)[0], float) if m else \
                np.zeros(0)
        except Exception as exc:
            raise _law_error(program, robot, exc) from None
        if q0.shape != (m,) or not np.all(np.isfinite(q0)):
            raise _law_error(program, robot, f"its first posture {q0.tolist()} is not {m} "
                             "finite angles (rad)")
        start = FlatState(q0, np.zeros(m), 0.0) if start == "flat" else \
            StanceState(np.r_[0.0, q0], np.zeros(robot.n))
    if isinstance(start, FlatState):
        s = np.r_[float(start.foot_angle), np.asarray(start.q, float)]
        sd = np.r_[0.0, np.asarray(start.qd, float)]
        foot, vfoot, ph = np.asarray(start.foot, float), np.zeros(2), _FLAT
    elif isinstance(start, StanceState):
        s, sd = np.asarray(start.s, float), np.asarray(start.sd, float)
        foot, vfoot, ph = np.asarray(start.foot, float), np.zeros(2), _STANCE
    elif isinstance(start, FlightState):
        s, sd = np.asarray(start.s, float), np.asarray(start.sd, float)
        theta, omega = s_to_theta(s), s_to_theta(sd)
        foot = foot_from_com(robot, theta, np.asarray(start.com_pos, float))
        vfoot = np.asarray(start.com_vel, float) - com_velocity(robot, theta, omega)
        ph = _FLIGHT
    else:
        raise InputError(f"start = {start!r}: must be flat or stance, or a FlatState, "
                         "StanceState or FlightState")
    return np.r_[foot, s], np.r_[vfoot, sd], ph


def _law_error(program, robot, exc) -> InputError:
    why = exc if isinstance(exc, str) else _first_line(exc)
    return InputError(f"jump program {getattr(program, 'name', program)!r} on robot "
                      f"{robot.name!r}: its law cannot run on MuJoCo's state: {why}")


class _Law:
    """The jump program's control law on MuJoCo's state: the whole-jump kernel's
    right-hand side (:func:`jumpbot.kernels.jump.evaluate`) in the phase MuJoCo's contacts
    say, and the program's switches fired into it."""

    def __init__(self, robot, program, ground, actuation, phase0, s0):
        from .kernels import jump as K
        from .kernels import references as refs
        from .sim.jump import kernel_parameters

        self.K, self.refs = K, refs
        self.program, self.robot = program, robot
        self.n = robot.n
        m = robot.n - 1
        code = {_FLIGHT: K.FLIGHT, _STANCE: K.STANCE, _FLAT: K.FLAT, _HEEL: K.HEEL}
        self.code = code
        try:
            self.P = kernel_parameters(robot, program, code[phase0], s0, ground=ground,
                                       actuation=actuation, max_events=200)
        except Exception as exc:   # the program's own checks, or a law with no compiled form
            raise _law_error(program, robot, exc) from None
        K.restore(self.P, code[phase0], 0.0, 0.0, 0.0)
        self.y = K.initial_state(self.P, s0, np.zeros(self.n), np.zeros(2), np.zeros(2))
        self.dy = np.zeros_like(self.y)
        self.parts = K.state_parts(self.y, self.P)
        self.dparts = K.state_parts(self.dy, self.P)
        self.m = m
        R = K.n_weights(self.P)
        self.oW = 2 * self.n
        self.nW = m * R
        # time and joint switches: the kernel's guards past its physical ones
        Ri = self.P.ref_ints
        kinds = [int(Ri[2 + 6 * k + 2]) for k in range(1, int(Ri[0]))]
        self.has_guards = any(k != refs.TRIGGER_EVENT for k in kinds)
        self.g0 = self.n + 6
        if self.has_guards:
            self.dirs = K.directions(self.P)
            self.g = np.zeros(K.n_guards(self.P))
            self.g_prev = None
        self.flat_angle = 0.0
        self.ph = phase0

    def set_state(self, ph, s, sd, X, Xd, flat_angle):
        K = self.K
        if ph != self.ph or flat_angle != self.flat_angle:
            K.restore(self.P, self.code[ph], float(self.P.switches[0]),
                      float(self.P.switches[1]), float(flat_angle))
            self.ph, self.flat_angle = ph, flat_angle
        p = self.parts
        p.s[:], p.sd[:], p.X[:], p.Xd[:] = s, sd, X, Xd

    def torques(self, t):
        """The joint torques (m,) N m at time t in the state set last: the servo's output and
        the stops'."""
        K, m = self.K, self.m
        K.evaluate(t, self.y, self.dy, self.P)
        aux = self.P.aux
        return aux[m:2 * m] + aux[7 * m:8 * m]

    def integrate(self, dt):
        """The adaptive weights and the servos' work over one step (explicit Euler)."""
        o, k = self.oW, self.nW
        if k:
            self.y[o:o + k] += dt * self.dy[o:o + k]
        self.parts.work_servo[:] += dt * self.dparts.work_servo

    def fire(self, event, t):
        """Fire the program's event (a name of ``kernels.references.EVENTS``) at t in the
        state set last, as the kernel's resets do: the next stage starts if it waits for it
        (its capture from the joints' state, its gains). True if a stage started."""
        K, refs, P = self.K, self.refs, self.P
        k = int(refs.next_on_event(P.ref_ints, P.switches, int(refs.EVENTS[event])))
        if k < 0:
            return False
        p = self.parts
        refs.capture(P.ref_floats, P.ref_ints, P.switches, k, float(t),
                     np.ascontiguousarray(p.s[1:]), np.ascontiguousarray(p.sd[1:]))
        K.restore(P, self.code[self.ph], float(k), float(t), float(self.flat_angle))
        return True

    def switches(self, t):
        """Fire the time and joint switches that crossed since the last call; True if one
        did."""
        if not self.has_guards:
            return False
        K = self.K
        K.guard(float(t), self.y, self.g, self.P, K.rhs)
        g = self.g[self.g0:].copy()
        fired = False
        if self.g_prev is not None:
            for i in range(g.size):
                a, b, d = self.g_prev[i], g[i], self.dirs[self.g0 + i]
                if (d >= 0 and a < 0 <= b) or (d <= 0 and a > 0 >= b):
                    K.reset(float(t), self.y, self.g0 + i, self.P, K.rhs)
                    fired = True
                    K.guard(float(t), self.y, self.g, self.P, K.rhs)
                    g = self.g[self.g0:].copy()
                    break
        self.g_prev = g
        return fired

    def work(self):
        return float(self.parts.work_servo.sum())


def run_mujoco(robot, program=None, *, duration: float = 1.5,
               settings: MujocoSettings | None = None, ground=None, actuation=None,
               start="flat", model: str = "auto") -> MujocoRun:
    """Run ``program`` (a :class:`jumpbot.JumpProgram`; None: no torques, a passive robot) on
    ``robot`` in MuJoCo (see the module's text); returns the :class:`MujocoRun`.

    ``ground`` (:class:`jumpbot.Ground`) gives the friction (its restitution is jumpbot's
    impact law: in MuJoCo a bounce comes from ``solref``'s damping ratio); ``actuation``
    (:class:`jumpbot.Actuation`) the servo limits and the stops, and with an uncertainty the
    true plant (MuJoCo's model is ``actuation.uncertainty.apply(robot)``, rebuilt; the law
    keeps the nominal model and drives the plant's servos, as in jumpbot's draws); ``start``
    as :func:`jumpbot.jump`'s ("flat", "stance" or a FlatState, StanceState, FlightState);
    ``model`` one of :data:`MODELS` (a robot read from an MJCF file runs on the file's own
    geoms and contact settings unless "rebuilt": then ``ground.mu`` and the settings'
    ``solref``, ``solimp``, ``condim`` and ``contact_radius`` do not apply).
    """
    import time

    import mujoco as mj

    from .kinematics import com_position, com_velocity
    from .options import Actuation, Ground
    from .quantities import kinetic_energy, potential_energy
    from .robot_files import load_robot

    t_wall = time.perf_counter()
    robot = load_robot(robot)
    settings = MujocoSettings() if settings is None else settings
    if not isinstance(settings, MujocoSettings):
        raise InputError(f"settings = {settings!r}: must be a jumpbot.crosscheck.MujocoSettings")
    ground = Ground() if ground is None else ground
    actuation = Actuation() if actuation is None else actuation
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise InputError(f"duration = {duration!r}: must be a finite number > 0 (s)")
    plant = robot
    if not actuation.uncertainty.is_exact:
        # a drawn plant (issue 22's distribution): MuJoCo's model is the true robot, the
        # law runs on the nominal one with the plant's servos, as jumpbot's own draws do
        if _mjcf_file(robot) is not None and model != "rebuilt":
            raise InputError("actuation: a plant with uncertainty is replayed on the model "
                             "rebuilt from it, not on the robot's MJCF file: give "
                             "model='rebuilt'")
        plant = actuation.uncertainty.apply(robot)
    built = _build(plant, settings, ground.mu, model)
    layout = built.layout
    model = built.model
    data = mj.MjData(model)
    m = robot.n - 1
    qpos0, qvel0, ph = _start_qpos(plant, program, start)
    layout.set(model, data, qpos0, qvel0)
    mj.mj_forward(model, data)
    l1 = float(plant.lengths[0])
    foot_geoms, others = built.foot, built.others
    QP_now, QV_now = layout.read(model, data)
    f6 = np.zeros(6)
    bad_qacc = int(mj.mjtWarning.mjWARN_BADQACC)

    def contacts():
        """(tip, heel, fallen link or 0, ground force (2,))."""
        tip = heel = False
        fallen = 0
        F = np.zeros(2)
        nc = data.ncon
        if nc == 0:
            return tip, heel, fallen, F
        con = data.contact
        g1, g2, dist = con.geom1, con.geom2, con.dist
        efc, pos, frame = con.efc_address, con.pos, con.frame
        qp = QP_now
        c1, s1 = math.cos(qp[2]), math.sin(qp[2])
        floor = built.floor
        for i in range(nc):
            a, b = int(g1[i]), int(g2[i])
            if a in floor:
                other, sign = b, 1.0
            elif b in floor:
                other, sign = a, -1.0
            else:
                continue
            if efc[i] >= 0:   # an active contact (not in the gap): its force
                mj.mj_contactForce(model, data, i, f6)
                fw = frame[i].reshape(3, 3).T @ f6[:3]
                F += sign * (layout.plane(fw) - layout.plane(np.zeros(3)))
            d = dist[i]
            if d >= CONTACT_SKIN:
                continue
            if other in foot_geoms:
                xy = layout.plane(pos[i])
                xi = ((xy[0] - qp[0]) * c1 + (xy[1] - qp[1]) * s1) / l1
                if xi < 0.5:
                    tip = True
                else:
                    heel = True
            elif other in others and not fallen and d < 0.0:
                fallen = others[other]
        return tip, heel, fallen, F

    def com_velocity_now():
        omega = np.cumsum(QV_now[2:])
        return QV_now[:2] + com_velocity(plant, np.cumsum(QP_now[2:]), omega)

    def base_point(ph):
        """The kernel's base point X, Xd: the COM in flight and on the heel, else the foot
        tip."""
        if ph in (_FLIGHT, _HEEL):
            theta = np.cumsum(QP_now[2:])
            return QP_now[:2] + com_position(plant, theta), com_velocity_now()
        return QP_now[:2].copy(), np.zeros(2)

    def flat_angle(ph):
        return (0.0 if math.cos(QP_now[2]) >= 0 else math.pi) if ph == _FLAT else 0.0

    tip, heel, fallen, F = contacts()   # a start on the ground: its contact closes at once
    law = None
    if program is not None:
        from .programs import JumpProgram

        if not isinstance(program, JumpProgram):
            raise InputError(f"program = {program!r}: must be a JumpProgram")
        law = _Law(robot, program, ground, actuation, ph, qpos0[2:])
    dt = settings.timestep
    nstep = int(math.ceil(duration / dt - 1e-9))
    QP, QV, PH, FF, TAU, W = ([] for _ in range(6))
    events: list[tuple[float, str]] = []
    outcome_event = None
    t = 0.0
    vy_prev = None
    landed = False
    tau_row = np.zeros(m)
    with _warnings_kept() as warned:   # no MUJOCO_LOG.TXT in the working folder
        for k in range(nstep + 1):
            QP.append(QP_now)
            QV.append(QV_now)
            PH.append(ph)
            FF.append(F)
            W.append(0.0 if law is None else law.work())
            if outcome_event is not None or k == nstep:
                TAU.append(tau_row)
                break
            if law is not None:
                X, Xd = base_point(ph)
                law.set_state(ph, QP_now[2:], QV_now[2:], X, Xd, flat_angle(ph))
                if law.switches(t):
                    events.append((t, "program"))
                tau_row = law.torques(t)
                if not math.isfinite(float(tau_row @ tau_row)):
                    raise _law_error(program, robot, f"torques {tau_row.tolist()} N m at t = "
                                     f"{t:.6g} s")
                layout.apply(data, tau_row)
                law.integrate(dt)
            TAU.append(tau_row)
            mj.mj_step(model, data)
            # MuJoCo resets a state whose accelerations went bad (and warns): a divergence too
            if not math.isfinite(float(data.qpos.sum())) or data.warning[bad_qacc].number:
                said = f" (MuJoCo: {_first_line(warned[0])})" if warned else ""
                raise InputError(f"MuJoCo's run of {robot.name!r} diverged at t = {t:.6g} s "
                                 f"(timestep {dt:g} s): take a smaller timestep{said}")
            t = (k + 1) * dt
            QP_now, QV_now = layout.read(model, data)
            tip, heel, fallen, F = contacts()
            new = _classify(tip, heel, QP_now[1], l1)
            if fallen:
                events.append((t, "fell"))
                outcome_event = "fell"
                continue
            fire = []
            if ph != _FLIGHT and new == _FLIGHT:
                events.append((t, "liftoff"))
                fire.append("liftoff")
                vy_prev = None
            elif ph == _FLIGHT and new != _FLIGHT:
                # the tip first (touchdown), both at once, or the heel first (a heel strike
                # from flight, as jumpbot logs it): a touchdown of the foot either way
                events.append((t, "heel_strike" if new == _HEEL else "touchdown"))
                fire += ["touchdown"] + ([] if landed else ["landing"])
                landed = True
                if new == _FLAT:
                    events.append((t, "heel_strike"))
                    fire.append("flat")
            elif ph == _STANCE and new == _FLAT:
                events.append((t, "heel_strike"))
                fire.append("flat")
            elif ph == _HEEL and new in (_FLAT, _STANCE):
                events.append((t, "tip_strike"))
                if new == _FLAT:
                    fire.append("flat")
            elif ph == _FLAT and new in (_STANCE, _HEEL):
                events.append((t, "roll"))
            ph = new
            if ph == _FLIGHT:
                vy = com_velocity_now()[1]
                if vy_prev is not None and vy_prev > 0 >= vy:
                    events.append((t, "apex"))
                    fire.append("apex")
                vy_prev = vy
            if law is not None and fire:
                X, Xd = base_point(ph)
                law.set_state(ph, QP_now[2:], QV_now[2:], X, Xd, flat_angle(ph))
                for name in fire:
                    if law.fire(name, t):
                        events.append((t, "program"))
    QP, QV = np.array(QP), np.array(QV)
    TH, OM = np.cumsum(QP[:, 2:], axis=1), np.cumsum(QV[:, 2:], axis=1)
    COM = QP[:, :2] + com_position(plant, TH)
    COMV = QV[:, :2] + com_velocity(plant, TH, OM)
    ke = kinetic_energy(plant, TH, OM, COMV)
    pe = potential_energy(plant, TH, COM)
    phase = _PHASE_WORDS[np.array(PH)]
    outcome = _outcome(outcome_event, str(phase[-1]))
    N = len(PH)
    return MujocoRun(t=np.arange(N) * dt, phase=phase, theta=TH, omega=OM,
                     q=QP[:, 3:].copy(), qd=QV[:, 3:].copy(), foot_pos=QP[:, :2].copy(),
                     com_pos=COM, com_vel=COMV, ground_force=np.array(FF),
                     tau=np.array(TAU).reshape(N, m),
                     kinetic_energy=np.asarray(ke, float), potential_energy=np.asarray(pe, float),
                     work_servo=np.array(W), events=tuple(events), outcome=outcome,
                     settings=settings, wall_time_s=time.perf_counter() - t_wall,
                     model=built.source)


@contextmanager
def _warnings_kept():
    """MuJoCo's warnings into a list (yielded) instead of its default handler, which prints
    them and appends them to MUJOCO_LOG.TXT in the working folder; the handler before is
    put back."""
    import mujoco as mj

    kept: list[str] = []
    before = mj.get_mju_user_warning()
    mj.set_mju_user_warning(kept.append)
    try:
        yield kept
    finally:
        mj.set_mju_user_warning(before)


def _classify(tip, heel, tip_height, l1):
    """The phase after a step, from the foot's contacts."""
    if tip and heel:
        return _FLAT
    if tip:
        return _STANCE
    if heel:
        # the tip's height above the ground (y = 0 is the ground); raised, the foot is on
        # its heel (jumpbot's heel phase: a heel-first touchdown, or the foot rocked onto
        # its heel), which ends only by a tip strike, a lift-off or a fall
        return _HEEL if tip_height > TIP_CLEARANCE * l1 else _FLAT
    return _FLIGHT


# --------------------------------------------------------------------------------------
# the comparison
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Row:
    """One quantity of the comparison: jumpbot's value, MuJoCo's, MuJoCo - jumpbot and that
    over |jumpbot| (None where either is missing or jumpbot's is 0; outcomes: text, and
    ``difference`` "same" or "differs")."""

    quantity: str
    unit: str
    jumpbot: object
    mujoco: object
    difference: object
    relative: float | None


def _row(name, unit, a, b):
    if isinstance(a, str) or isinstance(b, str):
        return Row(name, unit, a, b, "same" if a == b else "differs", None)
    if a is None or b is None:
        return Row(name, unit, a, b, None, None)
    d = float(b) - float(a)
    return Row(name, unit, float(a), float(b), d, d / abs(a) if a != 0 else None)


def _jumpbot_outcome(traj) -> str:
    return _outcome(traj.summary.final_event, str(traj.phase[-1]))


def _mujoco_numbers(run: MujocoRun) -> dict:
    lift = run.times("liftoff")
    t_lift = lift[0] if lift else None
    # the foot's first contact after the lift-off: the tip's touchdown or a heel strike
    td = sorted(t for t in run.times("touchdown") + run.times("heel_strike")
                if t_lift is not None and t > t_lift)
    t_td = td[0] if td else None
    fl = run.phase == "flight"
    apex = float(np.max(run.com_pos[fl, 1])) if fl.any() else None
    push = run.t < (t_lift if t_lift is not None else np.inf)
    return {"liftoff_time": t_lift, "touchdown_time": t_td,
            "flight_time": None if t_td is None else t_td - t_lift,
            "apex_height": apex,
            "apex_rise": None if apex is None else apex - float(run.com_pos[0, 1]),
            "peak_pushoff_force": float(np.max(run.ground_force[push, 1])) if push.any()
            else None,
            "peak_ground_force": float(np.max(np.abs(run.ground_force[:, 1]))),
            "bounces": max(0, len(td) - 1),
            "outcome": run.outcome, "end_time": float(run.t[-1]),
            "energy_end": float(run.kinetic_energy[-1] + run.potential_energy[-1]),
            "work_servo": float(run.work_servo[-1])}


def _jumpbot_numbers(traj) -> dict:
    s = traj.summary
    lift = s.liftoff_time
    push = traj.t < (lift if lift is not None else np.inf)
    return {"liftoff_time": lift, "touchdown_time": s.touchdown_time,
            "flight_time": s.flight_time, "apex_height": s.apex_height, "apex_rise": s.apex_rise,
            "peak_pushoff_force": float(np.max(traj.ground_force[push, 1])) if push.any()
            else None,
            "peak_ground_force": s.peak_ground_force, "bounces": s.bounces,
            "outcome": _jumpbot_outcome(traj), "end_time": float(traj.t[-1]),
            "energy_end": float(traj.kinetic_energy[-1] + traj.potential_energy[-1]),
            "work_servo": float(np.sum(traj.work_servo[-1]))}


QUANTITIES = (("liftoff_time", "lift-off time", "s"),
              ("apex_height", "apex height (COM)", "m"),
              ("apex_rise", "apex rise above the start (COM)", "m"),
              ("flight_time", "flight time", "s"),
              ("touchdown_time", "touchdown time", "s"),
              ("peak_pushoff_force", "peak ground force in the push-off", "N"),
              ("peak_ground_force", "peak ground force (jumpbot: impacts are impulses)", "N"),
              ("bounces", "bounces", ""),
              ("outcome", "landing outcome", ""),
              ("end_time", "end of the run", "s"),
              ("energy_end", "mechanical energy at the end", "J"),
              ("work_servo", "servo work", "J"))
"""The comparison's rows: (key, words, unit)."""


@dataclass(frozen=True, eq=False)
class CrossCheck:
    """Both runs of one program and their comparison.

    Attributes
    ----------
    robot : str
    program : str
        The program's name.
    jumpbot : jumpbot.Trajectory
        jumpbot's run.
    mujoco : MujocoRun
        MuJoCo's run (:class:`MujocoRun`: its series on its own steps).
    rows : tuple of Row
        The comparison (:data:`QUANTITIES` in order).
    settings : MujocoSettings
    """

    robot: str
    program: str
    jumpbot: object
    mujoco: MujocoRun
    rows: tuple
    settings: MujocoSettings = field(default_factory=MujocoSettings)

    def row(self, key: str) -> Row:
        """The row of ``key`` (a :data:`QUANTITIES` key, e.g. "apex_height")."""
        words = dict((k, w) for k, w, _ in QUANTITIES)
        if key not in words:
            raise InputError(f"comparison row {key!r}: must be one of "
                             f"{', '.join(k for k, _, _ in QUANTITIES)}")
        return next(r for r in self.rows if r.quantity == words[key])

    @property
    def landing_differs(self) -> bool:
        """True when the two runs end differently (stands, tips, falls, ...)."""
        return self.row("outcome").difference == "differs"

    def agrees(self, key: str, tolerance: float = 0.01) -> bool:
        """|relative difference| of ``key`` within ``tolerance`` (False where missing)."""
        r = self.row(key).relative
        return r is not None and abs(r) <= tolerance

    def summary_lines(self) -> list[str]:
        """A few lines for a terminal."""
        st = self.settings
        contact = (f"solref ({1e3 * st.solref[0]:g} ms, {st.solref[1]:g})"
                   if self.mujoco.model == "rebuilt" else f"the contacts of {self.mujoco.model}")
        out = [f"MuJoCo check ({st.integrator}, timestep {1e3 * st.timestep:g} ms, {contact}): "
               "landing "
               + (f"DIFFERS: jumpbot {self.row('outcome').jumpbot}, MuJoCo "
                  f"{self.row('outcome').mujoco}" if self.landing_differs
                  else f"the same ({self.row('outcome').jumpbot})")]
        parts = []
        for key in ("liftoff_time", "apex_height", "flight_time", "peak_pushoff_force"):
            r = self.row(key)
            parts.append(f"{key.replace('_', ' ')} " + (
                "n/a" if r.relative is None else f"{100 * r.relative:+.2f} %"))
        out.append("MuJoCo - jumpbot: " + ", ".join(parts))
        return out

    def to_csv(self) -> str:
        """The table as CSV: quantity, unit, jumpbot, mujoco, difference, relative."""
        lines = ["quantity,unit,jumpbot,mujoco,difference,relative"]
        for r in self.rows:
            lines.append(",".join(_csv_cell(x) for x in (r.quantity, r.unit, r.jumpbot,
                                                           r.mujoco, r.difference, r.relative)))
        return "\n".join(lines) + "\n"

    def to_markdown(self) -> str:
        """The table as Markdown, with the MuJoCo settings above it."""
        st = self.settings
        head = [f"# {self.robot}: jumpbot against MuJoCo ({self.program})", "",
                f"MuJoCo: timestep {st.timestep:g} s, integrator {st.integrator}, solref "
                f"{list(st.solref)}, solimp {list(st.solimp)}, condim {st.condim}, cone "
                f"{st.cone}" + ("." if self.mujoco.model == "rebuilt" else
                                 f"; the model: the robot's own MJCF file "
                                 f"{self.mujoco.model} (its geoms and contact settings)."),
                "",
                "| quantity | unit | jumpbot | MuJoCo | MuJoCo - jumpbot | relative |",
                "|---|---|---|---|---|---|"]
        for r in self.rows:
            rel = "" if r.relative is None else f"{100 * r.relative:+.2f} %"
            head.append(f"| {r.quantity} | {r.unit} | {_md(r.jumpbot)} | {_md(r.mujoco)} | "
                        f"{_md(r.difference)} | {rel} |")
        return "\n".join(head) + "\n"


def _csv_cell(x) -> str:
    if x is None:
        return ""
    if isinstance(x, str):
        return '"' + x.replace('"', '""') + '"' if ("," in x or '"' in x) else x
    return f"{x:.9g}"


def _md(x) -> str:
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    return f"{x:.6g}"


def _resolve(robot, program_or_plan, duration, ground, start):
    """(program, duration, ground, start, the jumpbot run's maker) of a program or a plan."""
    from .jumps import default_program, jump, load_program
    from .programs import JumpProgram

    p = program_or_plan
    if p is None:
        p = default_program(robot)
    elif isinstance(p, (str, Path)):
        p = load_program(p)
    if isinstance(p, JumpProgram):
        dur = 1.5 if duration is None else duration
        return p, dur, ground, start, lambda act: jump(robot, p, dur, ground=ground,
                                                        actuation=act, start=start,
                                                        require_progress=False)
    if hasattr(p, "to_program") and hasattr(p, "replay") and hasattr(p, "settings"):
        from .options import Ground
        from .state import FlatState

        prog = p.to_program()
        dur = (float(p.t[-1]) + (0.4 if p.flight_ends == "apex" else 0.3)
               if duration is None else duration)
        gr = Ground(mu=p.settings["mu"]) if ground is None else ground
        q0 = np.asarray(p.s[0, 1:], float)
        st = FlatState(q0, np.zeros(q0.shape[0])) if start == "flat" else start
        return prog, dur, gr, st, lambda act: p.replay(dur, ground=gr, actuation=act,
                                                       start=st, require_progress=False)
    raise InputError(f"program_or_plan = {p!r}: must be a JumpProgram, a program file, a "
                     "jumpbot.planning.Plan or None (the default program)")


def mujoco(robot, program_or_plan=None, *, timestep: float = 1e-4,
           solref=(0.002, 1.0), solimp=(0.9, 0.95, 0.001, 0.5, 2.0), condim: int = 3,
           integrator: str = "implicitfast", cone: str = "pyramidal",
           contact_radius: float | None = None, duration: float | None = None, ground=None,
           actuation=None, start="flat", reference=None, model: str = "auto") -> CrossCheck:
    """Run a jump program (or a plan's) in jumpbot and in MuJoCo; compare them.

    Parameters
    ----------
    robot : Robot or str
    program_or_plan : JumpProgram, a program file, a jumpbot.planning.Plan, or None
        A plan runs as its program (:meth:`jumpbot.planning.Plan.to_program`) from its start
        posture on its ground's mu, as :meth:`~jumpbot.planning.Plan.replay` runs it. None:
        :func:`jumpbot.default_program`.
    timestep, solref, solimp, condim, integrator, cone, contact_radius
        MuJoCo's settings (:class:`MujocoSettings`).
    duration : float or None
        s (None: 1.5 for a program, the plan's replay duration for a plan).
    ground, actuation, start
        As :func:`jumpbot.jump` (ground: friction for MuJoCo too; actuation: the servo
        limits and stops of both runs, and their true plant: with an uncertainty MuJoCo's
        model is the drawn robot, rebuilt, and both laws keep the nominal model).
    reference : jumpbot.Trajectory, optional
        jumpbot's run of the same program, to reuse (:func:`sweep` runs it once).
    model : str
        One of :data:`MODELS`. "auto": a robot read from an MJCF file is replayed on the
        file itself (its geoms, floor, friction, solref, solimp; the settings give only the
        timestep, integrator and cone), with the import's contact body and point and
        joint signs and offsets (``robot.file_map``); any other robot on jumpbot's export.

    Returns
    -------
    CrossCheck

    Raises
    ------
    InputError
        Bad settings (a timestep <= 0, ...), a robot MuJoCo cannot compile, a program whose
        law cannot run on MuJoCo's state, an MJCF file whose coordinates cannot be mapped
        to jumpbot's (:func:`mujoco_model`).
    """
    from .options import Actuation
    from .robot_files import load_robot

    settings = MujocoSettings(timestep=timestep, solref=solref, solimp=solimp, condim=condim,
                              integrator=integrator, cone=cone, contact_radius=contact_radius)
    robot = load_robot(robot)
    actuation = Actuation() if actuation is None else actuation
    program, dur, ground, start, run_jumpbot = _resolve(robot, program_or_plan, duration,
                                                        ground, start)
    # MuJoCo first: a robot it cannot compile, or a law that cannot run on its state, is
    # named as such before jumpbot's run
    run = run_mujoco(robot, program, duration=dur, settings=settings, ground=ground,
                     actuation=actuation, start=start, model=model)
    traj = run_jumpbot(actuation) if reference is None else reference
    return _compare(robot.name, program.name, traj, run, settings)


def _compare(robot_name, program_name, traj, run, settings) -> CrossCheck:
    a, b = _jumpbot_numbers(traj), _mujoco_numbers(run)
    rows = tuple(_row(words, unit, a[k], b[k]) for k, words, unit in QUANTITIES)
    return CrossCheck(robot_name, program_name, traj, run, rows, settings)


# --------------------------------------------------------------------------------------
# the sweep
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SweepRow:
    """One MuJoCo setting of :func:`sweep`: its relative differences (None: missing)."""

    timestep: float
    time_constant: float
    liftoff_time: float | None
    apex_height: float | None
    flight_time: float | None
    outcome: str
    agrees: bool


@dataclass(frozen=True)
class Sweep:
    """MuJoCo's timestep and contact stiffness against jumpbot's run.

    Attributes
    ----------
    rows : tuple of SweepRow
    tolerance : float
        The relative agreement asked of lift-off time and apex height.
    """

    rows: tuple
    tolerance: float

    @property
    def agreeing(self) -> tuple:
        """(timestep, time constant) of the settings where lift-off time and apex height
        both agree within the tolerance."""
        return tuple((r.timestep, r.time_constant) for r in self.rows if r.agrees)

    def to_markdown(self) -> str:
        out = [f"| timestep (ms) | solref time constant (ms) | lift-off time | apex height | "
               f"flight time | MuJoCo outcome | within {100 * self.tolerance:g} % |",
               "|---|---|---|---|---|---|---|"]

        def pc(v):
            return "-" if v is None else f"{100 * v:+.2f} %"

        for r in self.rows:
            out.append(f"| {1e3 * r.timestep:g} | {1e3 * r.time_constant:g} | "
                       f"{pc(r.liftoff_time)} | {pc(r.apex_height)} | {pc(r.flight_time)} | "
                       f"{r.outcome} | {'yes' if r.agrees else 'no'} |")
        return "\n".join(out) + "\n"


def sweep(robot, program_or_plan=None, *, timesteps=SWEEP_TIMESTEPS,
          time_constants=SWEEP_TIME_CONSTANTS, tolerance: float = 0.01, damping_ratio=1.0,
          **kwargs) -> Sweep:
    """:func:`mujoco` at every (timestep, solref time constant) pair; jumpbot runs once.

    A time constant below two timesteps is skipped (MuJoCo would stiffen it no further).
    ``kwargs``: :func:`mujoco`'s other arguments. Returns the :class:`Sweep`; its
    ``agreeing`` names the settings at which lift-off time and apex height agree within
    ``tolerance`` (relative). The sweep varies solref, so it runs on jumpbot's rebuilt
    model (``model="rebuilt"``), a robot read from an MJCF file included.
    """
    if not (isinstance(tolerance, (int, float)) and tolerance > 0):
        raise InputError(f"tolerance = {tolerance!r}: must be a number > 0")
    if kwargs.setdefault("model", "rebuilt") != "rebuilt":
        raise InputError(f"model = {kwargs['model']!r}: the sweep varies solref, which only "
                         "the rebuilt model takes; leave model out")
    kwargs.pop("reference", None)
    first = None
    rows = []
    for dt in timesteps:
        for tc in time_constants:
            if tc < 2 * dt - 1e-15:
                continue
            chk = mujoco(robot, program_or_plan, timestep=dt, solref=(tc, damping_ratio),
                         reference=None if first is None else first.jumpbot, **kwargs)
            first = first or chk
            lo, ap, ft = (chk.row(k).relative for k in ("liftoff_time", "apex_height",
                                                        "flight_time"))
            ok = all(v is not None and abs(v) <= tolerance for v in (lo, ap))
            rows.append(SweepRow(dt, tc, lo, ap, ft, chk.mujoco.outcome, ok))
    return Sweep(tuple(rows), float(tolerance))


# --------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------

FILES = ("mujoco_check.csv", "mujoco_check.md", "mujoco_check.png")
"""What :func:`write_outputs` writes into an output folder."""


def write_outputs(check: CrossCheck, folder) -> list:
    """Write the comparison (CSV and Markdown) and its figure into ``folder`` (a
    :class:`jumpbot.outputs.OutputFolder`); returns the paths."""
    return [folder.write_text(FILES[0], check.to_csv()),
            folder.write_text(FILES[1], check.to_markdown()),
            folder.write(FILES[2], lambda tmp: _figure(check, tmp))]


def _figure(check: CrossCheck, path) -> None:
    """COM height, ground force and joint angles of both runs on one time axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    jb, mj = check.jumpbot, check.mujoco
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(jb.t, jb.com_pos[:, 1], label="jumpbot")
    ax[0].plot(mj.t, mj.com_pos[:, 1], "--", label="MuJoCo")
    ax[0].set_ylabel("COM height (m)")
    ax[0].legend(loc="best")
    ax[1].plot(jb.t, jb.ground_force[:, 1], label="jumpbot F_y")
    ax[1].plot(mj.t, mj.ground_force[:, 1], "--", label="MuJoCo F_y")
    ax[1].set_ylabel("ground force (N)")
    top = max(1.0, 3.0 * float(np.max(np.abs(jb.ground_force[:, 1]))))
    ax[1].set_ylim(-0.1 * top, top)   # MuJoCo's impact spikes would flatten the rest
    ax[1].legend(loc="best")
    for i in range(jb.q.shape[1]):
        line, = ax[2].plot(jb.t, jb.q[:, i], label=f"q_{i + 1} jumpbot")
        ax[2].plot(mj.t, mj.q[:, i], "--", color=line.get_color(), label=f"q_{i + 1} MuJoCo")
    ax[2].set_ylabel("joint angle (rad)")
    ax[2].set_xlabel("t (s)")
    if jb.q.shape[1]:
        ax[2].legend(loc="best", fontsize="small", ncol=2)
    st = check.settings
    fig.suptitle(f"{check.robot}: jumpbot (solid) and MuJoCo (dashed, {1e3 * st.timestep:g} ms, "
                 f"solref {1e3 * st.solref[0]:g} ms)")
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=100)
    plt.close(fig)

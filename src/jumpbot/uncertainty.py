"""Model uncertainty as data: how the true robot (the plant) differs from the nominal model.

Convention: the robot you pass to :func:`jumpbot.track` is the *nominal* model, the one the
controller knows. The plant is ``uncertainty.apply(robot)``: every link's mass, inertia,
length and COM ratio multiplied by a scale factor, an unmodelled point payload fixed on
the top link, and joint friction (viscous plus Coulomb) that the controller's model lacks.

The paper (Section 4) does not say how large its uncertainty was. The default,
:data:`DEFAULT_UNCERTAINTY`, is small on purpose, for a reason that can be checked rather
than a fit to any result: with the paper's gains (K_p = 2 I s^-2, K_v = I s^-1) the
computed-torque loop only tolerates disturbance accelerations well below K_p x 1 rad =
2 rad/s^2, and this robot is light: 1 % of the gravity torque about the ankle is already
about 0.45 rad/s^2 there, and more about the knee (the thigh's inertia about the knee is
0.003 kg m^2). Larger errors make computed torque fold the robot over, which the paper's
Fig. 3 (computed torque still following the reference, with fluctuations) rules out. Hence:

- masses and inertias 2 % above nominal; COM ratios and lengths exact;
- an unmodelled payload of 0.005 kg (about 1.4 % of the robot's 0.35 kg) at the top of
  the thigh;
- viscous friction 0.002 N m s/rad and Coulomb friction 0.005 N m (about 0.5 % of the
  MG995's stall torque) per joint, the Coulomb term smoothed as tanh(qd / 0.01 rad/s).

``jumpbot paper`` also sweeps the size of this uncertainty and shows how both
controllers degrade. Each of these is a parameter; ``Uncertainty()`` with no arguments is
the exact model.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .model import Actuator, Link, Robot

__all__ = ["Uncertainty", "DEFAULT_UNCERTAINTY", "parse_uncertainty"]

_FIELDS_HELP = ("mass, inertia, length, com (scale factors, one number or one per link), "
                "payload (kg), payload_at (0..1 along the top link), viscous (N m s/rad), "
                "coulomb (N m), coulomb_velocity (rad/s), stall_torque, no_load_speed "
                "(servo scale factors, one number or one per joint)")


def _per(name: str, value, size: int, *, positive: bool = True) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"uncertainty {name} = {value!r}: must be a number or {size} "
                         "numbers") from None
    if a.ndim == 0:
        a = np.full(size, float(a))
    if a.shape != (size,):
        raise InputError(f"uncertainty {name} has {a.size} entries: expected 1 or {size}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"uncertainty {name} = {a.tolist()}: must be finite")
    if positive and np.any(a <= 0):
        raise InputError(f"uncertainty {name} = {a.tolist()}: scale factors must be > 0")
    if not positive and np.any(a < 0):
        raise InputError(f"uncertainty {name} = {a.tolist()}: must be >= 0")
    return a


@dataclass(frozen=True)
class Uncertainty:
    """How the plant differs from the nominal robot.

    Attributes
    ----------
    mass, inertia, length, com : float or tuple of float
        Scale factors (> 0) on each link's mass, inertia about its COM, length and COM
        ratio alpha; one number for every link or one per link.
    payload : float
        Mass of an unmodelled point payload on the top link, kg (>= 0).
    payload_at : float
        Where it sits, as a fraction of the top link's length from its proximal joint.
    viscous : float or tuple
        Joint viscous friction, N m s/rad (>= 0), per joint or one for all.
    coulomb : float or tuple
        Joint Coulomb friction, N m (>= 0), smoothed as coulomb * tanh(qd / coulomb_velocity).
    coulomb_velocity : float
        Smoothing velocity of the Coulomb term, rad/s (>= 0). 0: exact Coulomb friction
        instead, a joint sticks while holding it needs at most ``coulomb`` and slides with
        ``coulomb`` against its motion otherwise, the switches found as events
        (:func:`jumpbot.track` and studies on the compiled path; not in whole jumps). The
        smoothed law near qd = 0 is a damper of coulomb / coulomb_velocity N m s/rad: stiff,
        so the exact law is much cheaper to integrate.
    stall_torque, no_load_speed : float or tuple of float
        Scale factors (> 0) on each joint's servo: its stall torque and its no-load speed
        (:mod:`jumpbot.servo`), one number for every joint or one per joint. They act where
        the servo limits do (the plant's actuators); a joint without a servo stays
        unlimited.
    """

    mass: float | tuple[float, ...] = 1.0
    inertia: float | tuple[float, ...] = 1.0
    length: float | tuple[float, ...] = 1.0
    com: float | tuple[float, ...] = 1.0
    payload: float = 0.0
    payload_at: float = 1.0
    viscous: float | tuple[float, ...] = 0.0
    coulomb: float | tuple[float, ...] = 0.0
    coulomb_velocity: float = 0.01
    stall_torque: float | tuple[float, ...] = 1.0
    no_load_speed: float | tuple[float, ...] = 1.0

    def __post_init__(self) -> None:
        for name in ("payload", "payload_at", "coulomb_velocity"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise InputError(f"uncertainty {name} = {v!r}: must be a finite number")
        if self.payload < 0:
            raise InputError(f"uncertainty payload = {self.payload!r}: must be >= 0 kg")
        if not 0.0 <= self.payload_at <= 1.0:
            raise InputError(f"uncertainty payload_at = {self.payload_at!r}: must be in [0, 1]")
        if self.coulomb_velocity < 0:
            raise InputError(f"uncertainty coulomb_velocity = {self.coulomb_velocity!r}: "
                             "must be >= 0 rad/s (0: exact Coulomb friction)")

    @property
    def is_exact(self) -> bool:
        """True when the plant equals the nominal robot (all factors 1, no payload, no friction)."""
        return all(np.all(np.asarray(getattr(self, k)) == 1.0)
                   for k in ("mass", "inertia", "length", "com", "stall_torque",
                             "no_load_speed")) and self.payload == 0 \
            and np.all(np.asarray(self.viscous) == 0) and np.all(np.asarray(self.coulomb) == 0)

    def apply(self, robot: Robot) -> Robot:
        """The true robot (the plant) built from the nominal ``robot``."""
        n = robot.n
        ms, Is = _per("mass", self.mass, n), _per("inertia", self.inertia, n)
        ls, cs = _per("length", self.length, n), _per("com", self.com, n)
        links = []
        for i, lk in enumerate(robot.links):
            alpha = lk.com_ratio * cs[i]
            if not 0.0 <= alpha <= 1.0:
                raise InputError(f"uncertainty com = {cs[i]}: moves link {i + 1}'s COM ratio to "
                                 f"{alpha:.4g}, outside [0, 1]")
            # the perpendicular offset scales with the link, as its length does
            links.append(Link(name=lk.name, length=lk.length * ls[i], com_ratio=alpha,
                              mass=lk.mass * ms[i], inertia=lk.inertia * Is[i],
                              com_offset=lk.com_offset * ls[i]))
        if self.payload > 0:
            # a point mass on the top link's line: the COM (along a, across b') and the
            # inertia about it move by the parallel-axis theorem in the plane
            top = links[-1]
            a, b = top.com_ratio * top.length, top.com_offset
            p = self.payload_at * top.length
            M = top.mass + self.payload
            c = (top.mass * a + self.payload * p) / M
            d = top.mass * b / M
            inertia = (top.inertia + top.mass * ((a - c) ** 2 + (b - d) ** 2)
                       + self.payload * ((p - c) ** 2 + d ** 2))
            links[-1] = Link(name=top.name, length=top.length, com_ratio=c / top.length,
                             mass=M, inertia=inertia, com_offset=d)
        ts = _per("stall_torque", self.stall_torque, n - 1)
        ws = _per("no_load_speed", self.no_load_speed, n - 1)
        joints = tuple(
            j if j.actuator is None else dataclasses.replace(j, actuator=Actuator(
                j.actuator.stall_torque * ts[i], j.actuator.no_load_speed * ws[i]))
            for i, j in enumerate(robot.joints))
        return dataclasses.replace(robot, name=f"{robot.name} (true plant)", links=tuple(links),
                                   joints=joints, source=robot.source)

    def scaled(self, k: float) -> Uncertainty:
        """The same uncertainty with every deviation multiplied by ``k`` (0: exact model)."""
        def sc(v):
            a = 1.0 + k * (np.asarray(v, dtype=float) - 1.0)
            return float(a) if a.ndim == 0 else tuple(a.tolist())

        def lin(v):
            a = k * np.asarray(v, dtype=float)
            return float(a) if a.ndim == 0 else tuple(a.tolist())

        return dataclasses.replace(self, mass=sc(self.mass), inertia=sc(self.inertia),
                                   length=sc(self.length), com=sc(self.com),
                                   stall_torque=sc(self.stall_torque),
                                   no_load_speed=sc(self.no_load_speed), payload=float(k * self.payload), viscous=lin(self.viscous),
                                   coulomb=lin(self.coulomb))

    def friction(self, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
        """(viscous, coulomb), each (n_joints,): N m s/rad and N m."""
        return (_per("viscous", self.viscous, n_joints, positive=False),
                _per("coulomb", self.coulomb, n_joints, positive=False))

    def friction_torque(self, qd) -> np.ndarray:
        """Friction torque opposing the joint rates qd (..., m), N m."""
        qd = np.asarray(qd, dtype=float)
        visc, coul = self.friction(qd.shape[-1])
        if self.coulomb_velocity == 0:
            # sliding; a stuck joint's friction is its holding torque (its power is 0)
            return visc * qd + coul * np.sign(qd)
        return visc * qd + coul * np.tanh(qd / self.coulomb_velocity)

    @property
    def smoothing_width(self) -> float:
        """The tanh law's width, rad/s: ``coulomb_velocity``, or 1 where it is 0 (there the
        smoothed law only ever meets zero Coulomb terms: exact friction has its own path,
        and a width of 0 would make 0 * tanh(0 / 0) a NaN)."""
        return float(self.coulomb_velocity) or 1.0

    @property
    def exact_coulomb(self) -> bool:
        """True for exact Coulomb friction (``coulomb_velocity`` = 0) on some joint."""
        return self.coulomb_velocity == 0 and bool(np.any(np.asarray(self.coulomb) > 0))

    def describe(self) -> str:
        """One line for reports."""
        if self.is_exact:
            return "exact model (no uncertainty)"

        def f(v):
            a = np.atleast_1d(np.asarray(v, dtype=float))
            return f"{a[0]:g}" if np.all(a == a[0]) else "(" + ", ".join(f"{x:g}" for x in a) + ")"

        return (f"plant/model: mass x{f(self.mass)}, inertia x{f(self.inertia)}, "
                f"length x{f(self.length)}, COM ratio x{f(self.com)}; "
                + ("" if np.all(np.asarray(self.stall_torque) == 1.0)
                   and np.all(np.asarray(self.no_load_speed) == 1.0) else
                   f"servo stall torque x{f(self.stall_torque)}, no-load speed "
                   f"x{f(self.no_load_speed)}; ")
                + f"payload "
                f"{self.payload:g} kg at {self.payload_at:g} of the top link; friction "
                f"{f(self.viscous)} N m s/rad viscous + {f(self.coulomb)} N m Coulomb "
                + ("(exact: stick and slip)" if self.coulomb_velocity == 0 else
                   f"(tanh, {self.coulomb_velocity:g} rad/s)"))


DEFAULT_UNCERTAINTY = Uncertainty(mass=1.02, inertia=1.02, length=1.0, com=1.0, payload=0.005,
                                  payload_at=1.0, viscous=0.002, coulomb=0.005,
                                  coulomb_velocity=0.01)
"""The default uncertainty of the paper case (see the module docstring for the reasons)."""


def parse_uncertainty(text: str | None) -> Uncertainty:
    """Read an uncertainty spec: ``'default'``, ``'none'`` or ``'[default|none,]key=value,...'``.

    - ``None``, ``""`` or ``"default"``: :data:`DEFAULT_UNCERTAINTY`.
    - ``"none"`` (or ``"exact"``): the exact model, ``Uncertainty()``.
    - ``"key=value,..."``: these keys on top of the *exact* model; every key not given is
      exact (factor 1, no payload, no friction). So ``"mass=1.5"`` is masses x1.5 and
      nothing else. To change the default instead, put ``default`` first:
      ``"default,mass=1.5"`` keeps the default payload, inertia and friction.

    Keys: see :class:`Uncertainty` (``com_ratio`` is an alias of ``com``); per-link values
    are separated by ':' (``mass=1.1:1.2:1.3``). ``default`` or ``none`` may appear only
    first, and each key once.

    Raises
    ------
    InputError
        On an unknown key, a value that is not a number, a repeated key, or ``default`` /
        ``none`` after a key=value item; the one-line message names the item.
    """
    if text is None:
        return DEFAULT_UNCERTAINTY
    if not isinstance(text, str):
        raise InputError(f"uncertainty = {text!r}: must be a string such as 'default', 'none' "
                         "or 'default,mass=1.1'")
    text = text.strip()
    if text in ("", "default"):
        return DEFAULT_UNCERTAINTY
    if text in ("none", "exact"):
        return Uncertainty()
    items = [t.strip() for t in text.split(",")]
    base = Uncertainty()  # key=value items start from the exact model ...
    if items[0] == "default":  # ... unless 'default' comes first
        base, items = DEFAULT_UNCERTAINTY, items[1:]
    elif items[0] in ("none", "exact"):
        items = items[1:]
    kw: dict[str, object] = {}
    names = {f.name for f in dataclasses.fields(Uncertainty)}
    aliases = {"com_ratio": "com"}
    for item in items:
        if not item:
            continue
        if item in ("default", "none", "exact"):
            raise InputError(f"uncertainty {text!r}: {item!r} must come first (it is the base "
                             "that the key=value items change), e.g. 'default,mass=1.1'")
        if "=" not in item:
            raise InputError(f"uncertainty {item!r}: expected key=value (keys: {_FIELDS_HELP}), "
                             "'default' or 'none'")
        key, val = (s.strip() for s in item.split("=", 1))
        key = aliases.get(key, key)
        if key not in names:
            raise InputError(f"uncertainty key {key!r}: unknown; allowed: {_FIELDS_HELP}")
        if key in kw:
            raise InputError(f"uncertainty {text!r}: key {key!r} given twice")
        try:
            vals = tuple(float(v) for v in val.split(":"))
        except ValueError:
            raise InputError(f"uncertainty {key} = {val!r}: not a number (per-link values: "
                             "a:b:c)") from None
        kw[key] = vals[0] if len(vals) == 1 else vals
    return dataclasses.replace(base, **kw)

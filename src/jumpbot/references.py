"""Joint reference trajectories: presets, tabulated samples, programs switched at events.

Every reference is data: its numbers are packed for the compiled law of
:mod:`jumpbot.kernels.references` (the one definition of each law), and calling it from
Python, ``ref(t, m) -> (q_d, qd_d, qdd_d)``, evaluates that same compiled law.

* :class:`PaperReference` — q_d,i = A sin(w t + i phase), the paper's (sin(t/10), cos(t/10));
* :class:`StepReference` — a set-point switched at ``t_step``;
* :class:`SquatReference` — a fast squat, down and up every ``period``;
* :class:`CaptureReference` — from the joints' state when its segment starts to a target,
  at rest after a given time (a landing that does not jerk);
* :class:`TabulatedReference` — samples (times, q_d, qd_d, qdd_d), e.g. from a planner,
  joined by the quintic Hermite interpolant (so qd_d and qdd_d are its derivatives);
* :class:`Program` — a sequence of references, each after the first started by a
  :class:`Switch` (a time, or a joint angle crossing a value), evaluated in its own local
  time from the instant it starts. A program runs on the compiled path only.

Units: rad, rad/s, rad/s^2, s. Adding a reference law: a kind and its branch in
``kernels/references.py``, and a class here that packs its numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .kernels import references as _k

__all__ = ["PaperReference", "StepReference", "SquatReference", "TabulatedReference",
           "CaptureReference",
           "Switch", "Program", "REFERENCES", "make_reference", "is_compiled"]

REFERENCES = ("paper", "step", "squat")


class ReferenceLaw:
    """A single reference law (one segment of a :class:`Program`): the base of every preset
    and of :class:`TabulatedReference`."""

    def segment(self, m: int) -> tuple[int, np.ndarray]:  # pragma: no cover - interface
        raise NotImplementedError

    def pack(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        """(R, Ri) of the compiled reference program holding this law alone."""
        return _k.pack(m, [self.segment(m)], [])

    def __call__(self, t: float, m: int = 2):
        kind, p = self.segment(m)
        out = np.empty((3, m))
        _k.law(kind, np.ascontiguousarray(p, dtype=float), 0, float(t), m, out[0], out[1],
               out[2])
        return out[0], out[1], out[2]


def _vec(name: str, value, m: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    a = np.full(m, float(a)) if a.ndim == 0 else a
    if a.shape != (m,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name} = {np.asarray(value).tolist()!r}: expected {m} finite "
                         "numbers (one per joint, rad)")
    return a


@dataclass(frozen=True)
class PaperReference(ReferenceLaw):
    """q_d,i(t) = amplitude sin(rate t + i phase): the paper's (sin(t/10), cos(t/10)) by default."""

    amplitude: float = 1.0
    rate: float = 0.1
    phase: float = np.pi / 2

    def segment(self, m):
        p = np.array([self.amplitude, self.rate, self.phase], dtype=float)
        if not np.all(np.isfinite(p)):
            raise InputError(f"paper reference {p.tolist()}: amplitude, rate and phase must "
                             "be finite")
        return _k.PAPER, p


@dataclass(frozen=True)
class StepReference(ReferenceLaw):
    """A set-point: q_d = ``initial`` before ``t_step`` s and ``target`` after (rad)."""

    target: tuple[float, ...]
    t_step: float = 0.0
    initial: tuple[float, ...] | None = None

    def segment(self, m):
        tg = _vec("step reference target", self.target, m)
        ini = tg if self.initial is None else _vec("step reference initial", self.initial, m)
        if not np.isfinite(self.t_step):
            raise InputError(f"step reference t_step = {self.t_step!r}: must be finite (s)")
        return _k.STEP, np.concatenate([[self.t_step], ini, tg])


@dataclass(frozen=True)
class SquatReference(ReferenceLaw):
    """A fast squat: q_d = stand + (crouch - stand) (1 - cos(2 pi t / period)) / 2.

    Down into the crouch and back up every ``period`` seconds, like a jump's push-off.
    Defaults (two joints): stand (1.2, 0) rad, crouch (0.6, 1.2) rad, period 0.8 s.
    """

    stand: tuple[float, ...] | None = None
    crouch: tuple[float, ...] | None = None
    period: float = 0.8

    def segment(self, m):
        st = np.r_[1.2, np.zeros(m - 1)] if self.stand is None else \
            _vec("squat reference stand", self.stand, m)
        if self.crouch is None:
            cr = st + np.array([(-0.6 if i % 2 == 0 else 1.2) for i in range(m)])
        else:
            cr = _vec("squat reference crouch", self.crouch, m)
        if not (np.isfinite(self.period) and self.period > 0):
            raise InputError(f"squat reference period = {self.period!r}: must be > 0 s")
        return _k.SQUAT, np.concatenate([[self.period], st, cr])


@dataclass(frozen=True, eq=False)
class TabulatedReference(ReferenceLaw):
    """Samples of a reference joined by the quintic Hermite interpolant.

    Attributes
    ----------
    times : (N,) s, increasing, N >= 2
    q_d, qd_d, qdd_d : (N, m) rad, rad/s, rad/s^2
        Values, rates and accelerations at the samples; between them the reference is the
        quintic polynomial through all six numbers, so its rate and acceleration are the
        derivatives of its value (computed torque on an exact model then follows the
        error equation exactly). Outside [times[0], times[-1]] it holds the end value.
    tau_ff : (N, m) N m or None
        A feed-forward torque (a planner's), joined linearly between the samples. The
        ``pd`` law then commands tau_ff - K_p e - K_v e' in place of its gravity
        compensation while the table runs (outside its times it compensates gravity
        again); ``computed_torque`` and ``hybrid`` compute theirs from their model (on the
        exact model that is the same torque wherever the state is on the reference).
        Compiled path only (:func:`jumpbot.track` with a built-in controller,
        :func:`jumpbot.jump`).
    """

    times: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    qdd_d: np.ndarray
    tau_ff: np.ndarray | None = None

    @classmethod
    def sample(cls, reference, times, m: int) -> TabulatedReference:
        """Tabulate any reference (a preset or a callable t -> (q_d, qd_d, qdd_d))."""
        times = np.asarray(times, dtype=float)
        rows = [evaluate(reference, t, m) for t in times]
        return cls(times, *(np.array([r[k] for r in rows]) for k in range(3)))

    def segment(self, m):
        t = np.asarray(self.times, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InputError("tabulated reference times: expected >= 2 increasing finite "
                             f"times (s), got shape {t.shape}")
        arrays = []
        names = ("q_d", "qd_d", "qdd_d") + (() if self.tau_ff is None else ("tau_ff",))
        for name in names:
            a = np.asarray(getattr(self, name), dtype=float)
            if a.ndim == 1 and m == 1:
                a = a[:, None]
            if a.shape != (t.size, m) or not np.all(np.isfinite(a)):
                raise InputError(f"tabulated reference {name}: expected shape ({t.size}, {m}) "
                                 f"of finite numbers, got {a.shape}")
            arrays.append(a.ravel())
        return _k.TABLE, np.concatenate([[t.size, float(self.tau_ff is not None)], t, *arrays])

    @property
    def has_feedforward(self) -> bool:
        return self.tau_ff is not None


@dataclass(frozen=True)
class CaptureReference(ReferenceLaw):
    """From wherever the joints are when the segment starts to ``target`` (rad), at rest
    after ``duration`` s: the quintic through the joints' angles and rates at that instant
    (and the acceleration the previous segment asked for then) and the target with zero
    rate and acceleration, held afterwards.

    Meant for a :class:`Program` segment after the first (a landing, a lift-off), so the
    controller starts on its reference instead of jerking toward one it is far from. A
    target of NaN for a joint brings it back to where it was when the segment started. As
    the first segment (or called from Python) it starts from q = 0, at rest.

    ``keep_rates = False`` starts from the joints' angles at rest instead (zero rate and
    acceleration): for a segment that starts at an impact (a touchdown, a heel strike),
    where the joint rates jump. A quintic that kept the jumped rates (and the previous
    segment's acceleration) can run far past its target: after the touchdown of paper's
    distance plan (ankle rate 12 rad/s) the ankle's reference went to -7.3 rad on its way
    to 1.3 rad in 0.6 s, and the controller chased it with the servos saturated. From
    rest, the controller damps the jump instead.
    """

    target: tuple[float, ...]
    duration: float = 0.3
    keep_rates: bool = True

    def segment(self, m):
        tg = np.asarray(self.target, dtype=float)
        tg = np.full(m, float(tg)) if tg.ndim == 0 else tg
        if tg.shape != (m,) or np.any(np.isinf(tg)):
            raise InputError(f"capture reference target = {np.asarray(self.target).tolist()!r}: "
                             f"expected {m} numbers (rad; nan: hold that joint where it was)")
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise InputError(f"capture reference duration = {self.duration!r}: must be > 0 s")
        if not isinstance(self.keep_rates, (bool, np.bool_)):
            raise InputError(f"capture reference keep_rates = {self.keep_rates!r}: must be "
                             "True or False")
        return _k.CAPTURE, np.concatenate([[self.duration], tg, np.zeros(3 * m),
                                           [float(self.keep_rates)]])


_TRIGGERS = ("time", "joint", "event")
EVENTS = tuple(_k.EVENTS)
"""The events a ``Switch("event", event=...)`` waits for (whole jumps only)."""


@dataclass(frozen=True)
class Switch:
    """When the next reference of a :class:`Program` starts.

    ``Switch("time", value=T)``: T s after the current segment started.
    ``Switch("joint", joint=j, value=v, direction=d)``: when joint angle q_j (0-based)
    crosses v rad (d = -1 downwards, +1 upwards, 0 either way).
    ``Switch("event", event=name)``: at an event of a whole jump (:func:`jumpbot.jump`):
    ``"liftoff"``, ``"touchdown"`` (every touchdown of the foot: its tip, or its heel
    first), ``"landing"`` (the foot staying on the ground after a flight), ``"apex"`` (the
    COM's highest point in flight) or ``"flat"`` (the foot comes down flat: a heel or tip
    strike, or the end of its rocking).
    """

    trigger: str = "time"
    value: float = 0.0
    joint: int = 0
    direction: int = 0
    event: str | None = None

    def code(self, m: int) -> tuple[int, int, int, float]:
        if self.trigger not in _TRIGGERS:
            raise InputError(f"switch trigger = {self.trigger!r}: must be one of "
                             f"{', '.join(_TRIGGERS)}")
        if not np.isfinite(self.value):
            raise InputError(f"switch value = {self.value!r}: must be finite")
        if self.direction not in (-1, 0, 1):
            raise InputError(f"switch direction = {self.direction!r}: must be -1, 0 or +1")
        if self.trigger == "joint" and not 0 <= int(self.joint) < m:
            raise InputError(f"switch joint = {self.joint!r}: must be in 0..{m - 1}")
        if self.trigger == "event":
            if self.event not in _k.EVENTS:
                raise InputError(f"switch event = {self.event!r}: must be one of "
                                 f"{', '.join(_k.EVENTS)}")
            return _k.TRIGGER_EVENT, _k.EVENTS[self.event], 0, 0.0
        kind = _k.TRIGGER_TIME if self.trigger == "time" else _k.TRIGGER_JOINT
        return kind, int(self.joint), int(self.direction), float(self.value)


@dataclass(frozen=True)
class Program:
    """References in sequence: ``Program(first, (Switch(...), second), (Switch(...), third))``.

    Each reference after the first starts when its switch fires and is evaluated in its
    own time from then on. Runs on the compiled path (the switches are events there).
    """

    first: ReferenceLaw
    then: tuple[tuple[Switch, ReferenceLaw], ...] = ()

    def __init__(self, first, *then):
        object.__setattr__(self, "first", first)
        object.__setattr__(self, "then", tuple(then))
        for item in self.then:
            if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], Switch)
                    and isinstance(item[1], ReferenceLaw)):
                raise InputError("Program(first, (Switch(...), reference), ...): each step "
                                 "after the first is a (Switch, reference) pair")
        if not isinstance(first, ReferenceLaw):
            raise InputError(f"Program's first reference = {first!r}: must be a reference "
                             "object (PaperReference, StepReference, ...)")

    def pack(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        segs = [self.first.segment(m)] + [r.segment(m) for _, r in self.then]
        return _k.pack(m, segs, [s.code(m) for s, _ in self.then])

    def __call__(self, t: float, m: int = 2):
        """The first segment at time t (switches need a simulation's events)."""
        return self.first(t, m)


def has_feedforward(reference) -> bool:
    """True for a TabulatedReference with a feed-forward torque, or a Program holding one."""
    if isinstance(reference, Program):
        return any(has_feedforward(r) for r in (reference.first, *(r for _, r in reference.then)))
    return isinstance(reference, TabulatedReference) and reference.tau_ff is not None


def is_compiled(reference) -> bool:
    """True for references the compiled path runs (everything but a Python callable)."""
    return isinstance(reference, (ReferenceLaw, Program))


def make_reference(reference, m: int, q0: np.ndarray | None = None):
    """A reference object from a preset name, a reference object or a callable."""
    if isinstance(reference, str):
        if reference == "paper":
            return PaperReference()
        if reference == "step":
            # a 0.5 rad step of every joint from the initial posture
            base = np.zeros(m) if q0 is None else np.asarray(q0, float)
            return StepReference(target=tuple(base + 0.5), t_step=0.0)
        if reference == "squat":
            return SquatReference()
    elif is_compiled(reference) or callable(reference):
        if is_compiled(reference):
            reference.pack(m)  # check its numbers once, here
        return reference
    raise InputError(f"reference = {reference!r}: must be one of {', '.join(REFERENCES)}, a "
                     "reference object or a function t -> (q_d, qd_d, qdd_d)")


def evaluate(reference, t: float, m: int):
    """(q_d, qd_d, qdd_d) of any reference at time t, each (m,)."""
    if is_compiled(reference):
        return reference(t, m)
    try:
        out = reference(t)
        q_d, qd_d, qdd_d = (np.asarray(a, dtype=float).reshape(-1) for a in out)
    except (TypeError, ValueError) as exc:
        raise InputError(f"reference function at t = {t}: must return (q_d, qd_d, qdd_d) "
                         f"with {m} numbers each ({exc})") from None
    if not (q_d.size == qd_d.size == qdd_d.size == m):
        raise InputError(f"reference function at t = {t}: returned sizes {q_d.size}, "
                         f"{qd_d.size}, {qdd_d.size}; expected {m} each")
    return q_d, qd_d, qdd_d

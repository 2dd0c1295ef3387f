"""Jump programs as data: stages of references and controllers, and their TOML/JSON files.

A **jump program** is stages in order, each a reference (:mod:`jumpbot.references`)
tracked by a controller, the next stage starting when the current stage's ``until`` switch
fires: a time, a joint angle, or an event of the jump (``"liftoff"``, ``"touchdown"``,
``"landing"``, ``"apex"``, ``"flat"``). Programs load from TOML or JSON
(:meth:`JumpProgram.from_dict`, :func:`load_program`). :func:`jumpbot.default_program`
designs one for any robot (:mod:`jumpbot.program_design`); :func:`jumpbot.jump` runs one.

Units: SI and radians throughout.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._checks import read_utf8_text
from .errors import InputError
from .references import (
    EVENTS,
    CaptureReference,
    Program,
    SquatReference,
    StepReference,
    Switch,
    TabulatedReference,
    ReferenceLaw,
)
from .sim.tracking import ControllerSettings

__all__ = ["Stage", "JumpProgram", "load_program", "table", "LAWS"]

LAWS = ("pd", "computed_torque", "hybrid")
"""The control laws a stage may use."""


@dataclass(frozen=True)
class Stage:
    """One stage of a jump program.

    Attributes
    ----------
    reference : a reference law of :mod:`jumpbot.references` (StepReference,
        SquatReference, TabulatedReference, PaperReference), evaluated in the stage's own
        time from the instant it starts
    until : Switch or None
        What starts the next stage (None: the last stage, to the end of the run).
    controller : ControllerSettings, str or None
        "pd", "computed_torque" or "hybrid" (computed torque with the adaptive fuzzy
        compensator, paper eq. 29-36) with its gains; None: the program's controller. The
        hybrid law's adaptive weights are one state through the whole jump (they start at
        zero), so every hybrid stage of a program has the same settings.
    name : str
    cop_margin : float or None
        m. With a number, while the foot is flat on the ground the controller's ankle
        torque is limited so that the centre of pressure stays this far inside both of
        the foot's ends (computed from the robot's own model, as a foot's force sensor
        would measure it; see the centre-of-pressure limit in :mod:`jumpbot.kernels.jump`).
        Without it (None) a stiff controller can ask for an ankle torque the ground cannot
        hold: the foot rolls, or tips (a terminal event). Between 0 and half
        the foot's length.
    """

    reference: ReferenceLaw
    until: Switch | None = None
    controller: ControllerSettings | str | None = None
    name: str = ""
    cop_margin: float | None = None


@dataclass(frozen=True)
class JumpProgram:
    """Stages in order; stage k + 1 starts when stage k's ``until`` fires.

    ``controller`` is every stage's default ("computed_torque" with K_p = 400, K_v = 40:
    a 20 rad/s, critically damped error loop, stiff enough for a push-off).
    """

    stages: tuple[Stage, ...]
    name: str = "custom"
    controller: ControllerSettings | str = field(
        default_factory=lambda: ControllerSettings("computed_torque", Kp=400.0, Kv=40.0))

    def __post_init__(self) -> None:
        stages = tuple(self.stages)
        object.__setattr__(self, "stages", stages)
        if not stages:
            raise InputError("jump program: stages = (): a program needs at least one stage")
        for k, st in enumerate(stages):
            if not isinstance(st, Stage):
                raise InputError(f"jump program stage {k + 1}: a {type(st).__name__}, must be "
                                 "a jumpbot.Stage")
            cm = st.cop_margin
            if cm is not None and (isinstance(cm, bool) or not isinstance(
                    cm, (int, float, np.integer, np.floating)) or not math.isfinite(cm)
                    or cm < 0):
                raise InputError(f"jump program stage {k + 1} ({st.name or 'unnamed'}): "
                                 f"cop_margin = {cm!r}: must be a distance >= 0 m, or None "
                                 "(off)")
            if k < len(stages) - 1 and st.until is None:
                raise InputError(f"jump program stage {k + 1} ({st.name or 'unnamed'}): "
                                 "until = None, but a later stage follows: say when it starts")

    def settings(self, k: int) -> ControllerSettings:
        c = self.stages[k].controller
        c = self.controller if c is None else c
        c = ControllerSettings(c) if isinstance(c, str) else c
        if not isinstance(c, ControllerSettings) or c.name not in LAWS:
            raise InputError(f"jump program stage {k + 1}: controller = {c!r}: must be one of "
                             f"{', '.join(LAWS)} (or a ControllerSettings of one)")
        return c

    def reference_program(self) -> Program:
        st = self.stages
        return Program(st[0].reference, *[(st[k - 1].until, st[k].reference)
                                          for k in range(1, len(st))])

    # ---- as data ----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict, where: str = "program") -> JumpProgram:
        """A program from plain data (the TOML/JSON layout of :func:`load_program`)::

            name = "hop"
            [controller]            # optional: name, Kp, Kv
            name = "computed_torque"
            Kp = 400.0
            Kv = 40.0
            [[stages]]
            name = "push-off"
            reference = {kind = "table", times = [0, 0.3], q = [[1, 0], [0.5, 1]]}
            until = {trigger = "event", event = "liftoff"}
            [[stages]]
            reference = {kind = "step", target = [1.0, 0.3]}

        A stage may also give ``cop_margin`` (m; see :class:`Stage`).
        Reference kinds: ``step`` (target, initial, t_step), ``squat`` (stand, crouch,
        period), ``capture`` (target, duration, keep_rates: from the joints' state when the
        stage starts; keep_rates = false starts at rest, for a stage that starts at an
        impact), ``table`` (times, q and optionally qd, qdd: rates default to a smooth
        quintic through the points with zero end rates). Triggers: ``time`` (value, s after
        the stage started), ``joint`` (joint 0-based, value rad, direction), ``event``
        (event: liftoff, touchdown, landing, apex, flat), ``phase`` (the phase entered:
        flight = lift-off, stance = landing from flight, flat = a heel strike).
        """
        if not isinstance(d, dict):
            raise InputError(f"{where}: must be a table (dict), got {type(d).__name__}")
        unknown = set(d) - {"name", "controller", "stages"}
        if unknown:
            raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r}: allowed are name, "
                             "controller, stages")
        stages_d = d.get("stages")
        if not isinstance(stages_d, list) or not stages_d:
            raise InputError(f"{where}: stages = {stages_d!r}: a list of at least one stage")
        stages = []
        for k, sd in enumerate(stages_d):
            w = f"{where}: stages[{k + 1}]"
            if not isinstance(sd, dict):
                raise InputError(f"{w}: must be a table")
            bad = set(sd) - {"name", "reference", "until", "controller", "cop_margin"}
            if bad:
                raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}: allowed are name, "
                                 "reference, until, controller, cop_margin")
            ref = _reference_from_dict(sd.get("reference"), f"{w}.reference")
            until = _switch_from_dict(sd["until"], f"{w}.until") if "until" in sd else None
            ctrl = _controller_from_dict(sd["controller"], f"{w}.controller") \
                if "controller" in sd else None
            cm = None if "cop_margin" not in sd else float(
                _floats(f"{w}.cop_margin", sd["cop_margin"]))
            stages.append(Stage(ref, until, ctrl, str(sd.get("name", "")), cm))
        kw = {}
        if "controller" in d:
            kw["controller"] = _controller_from_dict(d["controller"], f"{where}.controller")
        return cls(tuple(stages), str(d.get("name", "custom")), **kw)


def _floats(w, value, shape=None):
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{w} = {value!r}: must be numbers") from None
    if shape is not None and a.ndim != shape:
        raise InputError(f"{w} = {value!r}: expected {'a list' if shape == 1 else 'a table'} "
                         "of numbers")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{w} = {value!r}: must be finite numbers")
    return a


def _reference_from_dict(d, w):
    if not isinstance(d, dict) or "kind" not in d:
        raise InputError(f"{w} = {d!r}: a table with a kind (step, squat, table)")
    kind = d["kind"]
    keys = {"step": {"target", "initial", "t_step"}, "squat": {"stand", "crouch", "period"},
            "table": {"times", "q", "qd", "qdd"},
            "capture": {"target", "duration", "keep_rates"}}
    if kind not in keys:
        raise InputError(f"{w}.kind = {kind!r}: must be one of step, squat, table, capture")
    bad = set(d) - keys[kind] - {"kind"}
    if bad:
        raise InputError(f"{w}: unknown key {sorted(bad)[0]!r} for kind {kind!r}: allowed are "
                         f"{', '.join(sorted(keys[kind]))}")
    if kind == "step":
        if "target" not in d:
            raise InputError(f"{w}: a step reference needs target")
        ini = d.get("initial")
        return StepReference(tuple(_floats(f"{w}.target", d["target"], 1)),
                             float(_floats(f"{w}.t_step", d.get("t_step", 0.0))),
                             None if ini is None else tuple(_floats(f"{w}.initial", ini, 1)))
    if kind == "capture":
        if "target" not in d:
            raise InputError(f"{w}: a capture reference needs target")
        keep = d.get("keep_rates", True)
        if not isinstance(keep, bool):
            raise InputError(f"{w}.keep_rates = {keep!r}: must be true or false")
        return CaptureReference(tuple(_floats(f"{w}.target", d["target"], 1)),
                                float(_floats(f"{w}.duration", d.get("duration", 0.3))), keep)
    if kind == "squat":
        return SquatReference(*(None if d.get(k) is None else tuple(_floats(f"{w}.{k}", d[k], 1))
                                for k in ("stand", "crouch")),
                              float(_floats(f"{w}.period", d.get("period", 0.8))))
    if "times" not in d or "q" not in d:
        raise InputError(f"{w}: a table reference needs times and q")
    t = _floats(f"{w}.times", d["times"], 1)
    q = _floats(f"{w}.q", d["q"], 2)
    return table(t, q, None if "qd" not in d else _floats(f"{w}.qd", d["qd"], 2),
                 None if "qdd" not in d else _floats(f"{w}.qdd", d["qdd"], 2))


def table(times, q, qd=None, qdd=None) -> TabulatedReference:
    """A tabulated reference through the postures ``q`` (N, m) at ``times``; without rates,
    each segment is a quintic with zero rate and acceleration at its ends (rest to rest)."""
    q = np.asarray(q, dtype=float)
    z = np.zeros_like(q)
    return TabulatedReference(np.asarray(times, dtype=float), q,
                              z if qd is None else np.asarray(qd, dtype=float),
                              z if qdd is None else np.asarray(qdd, dtype=float))


def _switch_from_dict(d, w):
    if not isinstance(d, dict):
        raise InputError(f"{w} = {d!r}: a table such as {{trigger = \"event\", event = "
                         "\"liftoff\"}")
    trig = d.get("trigger")
    if trig not in ("time", "joint", "event", "phase"):
        raise InputError(f"{w}.trigger = {trig!r}: must be one of time, joint, event, phase")
    bad = set(d) - {"trigger", "value", "joint", "direction", "event", "phase"}
    if bad:
        raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}")
    if trig == "phase":  # the phase entered: flight (lift-off), stance (landing), flat
        ph = d.get("phase")
        if ph not in _PHASE_EVENTS:
            raise InputError(f"{w}.phase = {ph!r}: must be one of {', '.join(_PHASE_EVENTS)}")
        return Switch("event", event=_PHASE_EVENTS[ph])
    if trig == "event":
        ev = d.get("event")
        if ev not in EVENTS:
            raise InputError(f"{w}.event = {ev!r}: must be one of {', '.join(EVENTS)}")
        return Switch("event", event=ev)
    if "value" not in d:
        raise InputError(f"{w}: a {trig} trigger needs a value")
    return Switch(trig, float(_floats(f"{w}.value", d["value"])), int(d.get("joint", 0)),
                  int(d.get("direction", 0)))


_PHASE_EVENTS = {"flight": "liftoff", "stance": "landing", "flat": "flat"}


def _controller_from_dict(d, w):
    if isinstance(d, str):
        d = {"name": d}
    if not isinstance(d, dict):
        raise InputError(f"{w} = {d!r}: a controller name or a table (name, Kp, Kv)")
    allowed = {"name", "Kp", "Kv", "Q", "Gamma", "riccati", "attenuation", "W_max", "adapt"}
    bad = set(d) - allowed
    if bad:
        raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}: allowed are "
                         f"{', '.join(sorted(allowed))}")
    name = d.get("name", "computed_torque")
    if name not in LAWS:
        raise InputError(f"{w}.name = {name!r}: must be one of {', '.join(LAWS)}")
    if name != "hybrid" and set(d) & (allowed - {"name", "Kp", "Kv"}):
        extra = sorted(set(d) & (allowed - {"name", "Kp", "Kv"}))[0]
        raise InputError(f"{w}.{extra}: only the hybrid controller takes it, not {name!r}")
    kw = {k: (_floats(f"{w}.{k}", d[k]).tolist()) for k in ("Kp", "Kv", "Q", "Gamma") if k in d}
    for k in ("Kp", "Kv"):   # as track refuses them (--kp -1): a negative gain destabilises
        if k in kw:
            a = np.asarray(kw[k], float)
            low = np.linalg.eigvalsh(a).min() if a.ndim == 2 and a.shape[0] == a.shape[1] \
                else a.min()
            if not low > 0:
                raise InputError(f"{w}.{k} = {d[k]!r}: gains must be > 0 (a matrix: positive "
                                 "definite)")
    for k in ("W_max", "attenuation"):
        if k in d:
            kw[k] = float(_floats(f"{w}.{k}", d[k]))
    if "riccati" in d:
        kw["riccati"] = str(d["riccati"])
    if "adapt" in d:
        if not isinstance(d["adapt"], bool):
            raise InputError(f"{w}.adapt = {d['adapt']!r}: must be true or false")
        kw["adapt"] = d["adapt"]
    return ControllerSettings(name, **kw)


def load_program(path) -> JumpProgram:
    """A :class:`JumpProgram` from a TOML (``.toml``) or JSON file (layout in
    :meth:`JumpProgram.from_dict`)."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"program file {str(p)!r}: is a directory, not a program file")
    if p.exists() and not p.is_file():  # a named pipe or a device would block the read
        raise InputError(f"program file {str(p)!r}: not a regular file (a pipe, socket or "
                         "device)")
    text = read_utf8_text(p, f"program file {str(p)!r}")
    try:
        d = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        kind = "JSON" if p.suffix.lower() == ".json" else "TOML"
        raise InputError(f"program file {str(p)!r}: not valid {kind}"
                         f" ({exc})") from None
    return JumpProgram.from_dict(d, where=str(p))

"""Jump programs as data: stages of references and controllers, and their TOML/JSON files.

A **jump program** is stages in order, each a reference (:mod:`jumpbot.references`)
tracked by a controller, the next stage starting when the current stage's ``until`` switch
fires: a time, a joint angle, or an event of the jump (``"liftoff"``, ``"touchdown"``,
``"landing"``, ``"apex"``, ``"flat"``). Programs load from TOML or JSON
(:meth:`JumpProgram.from_dict`, :func:`load_program`) and are written back as commented
TOML or JSON (:meth:`JumpProgram.to_dict`, :meth:`JumpProgram.to_toml`,
:func:`write_program`) that loads to an equal program. :func:`jumpbot.default_program`
designs one for any robot (:mod:`jumpbot.program_design`); :func:`jumpbot.jump` runs one.
Every key of the files, its unit and default: ``docs/programs.md``.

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
    PaperReference,
    Program,
    ReferenceLaw,
    SquatReference,
    StepReference,
    Switch,
    TabulatedReference,
)
from .sim.tracking import ControllerSettings

__all__ = ["Stage", "JumpProgram", "load_program", "write_program", "table", "LAWS",
           "PROGRAM_KEYS", "STAGE_KEYS", "REFERENCE_KEYS", "SWITCH_KEYS", "CONTROLLER_KEYS"]

LAWS = ("pd", "computed_torque", "hybrid")
"""The control laws a stage may use."""

PROGRAM_KEYS = ("name", "controller", "stages")
"""The keys of a program file's top level."""

STAGE_KEYS = ("name", "reference", "until", "controller", "cop_margin")
"""The keys of one ``[[stages]]`` table."""

REFERENCE_KEYS = {"step": ("target", "initial", "t_step"),
                  "squat": ("stand", "crouch", "period"),
                  "table": ("times", "q", "qd", "qdd", "tau_ff"),
                  "capture": ("target", "duration", "keep_rates"),
                  "paper": ("amplitude", "rate", "phase")}
"""Each reference ``kind`` and the keys it takes (besides ``kind``)."""

SWITCH_KEYS = ("trigger", "value", "joint", "direction", "event", "phase")
"""The keys of a stage's ``until`` table."""

CONTROLLER_KEYS = ("name", "Kp", "Kv", "Q", "Gamma", "riccati", "attenuation", "W_max", "adapt")
"""The keys of a ``controller`` table (all but name, Kp and Kv: hybrid only)."""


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
        m. With a number, while the foot is flat on the ground the controller's command
        is limited so that the centre of pressure stays this far inside both of the
        foot's ends (computed from the robot's own model, as a foot's force sensor would
        measure it): where the limit binds, the ankle's acceleration gives way and every
        other joint keeps the acceleration the controller asked for (see the
        centre-of-pressure limit in :mod:`jumpbot.kernels.jump`). Without it (None) a
        stiff controller can ask for an ankle torque the ground cannot hold: the foot
        rolls, or tips (a terminal event). Between 0 and half the foot's length.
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
        impact; a target of nan holds that joint where it was), ``table`` (times, q and
        optionally qd, qdd: rates default to a smooth quintic through the points with zero
        end rates; tau_ff a feed-forward torque), ``paper`` (amplitude, rate, phase).
        Triggers: ``time`` (value, s after the stage started), ``joint`` (joint 0-based,
        value rad, direction), ``event`` (event: liftoff, touchdown, landing, apex, flat),
        ``phase`` (the phase entered: flight = lift-off, stance = landing from flight, flat
        = a heel strike). Every key, its unit, default and allowed values:
        ``docs/programs.md``.
        """
        if not isinstance(d, dict):
            raise InputError(f"{where}: must be a table (dict), got {type(d).__name__}")
        unknown = set(d) - set(PROGRAM_KEYS)
        if unknown:
            raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r}: allowed are "
                             f"{', '.join(PROGRAM_KEYS)}")
        stages_d = d.get("stages")
        if not isinstance(stages_d, list) or not stages_d:
            raise InputError(f"{where}: stages = {stages_d!r}: a list of at least one stage")
        stages = []
        for k, sd in enumerate(stages_d):
            w = f"{where}: stages[{k + 1}]"
            if not isinstance(sd, dict):
                raise InputError(f"{w}: must be a table")
            bad = set(sd) - set(STAGE_KEYS)
            if bad:
                raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}: allowed are "
                                 f"{', '.join(STAGE_KEYS)}")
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

    def to_dict(self) -> dict:
        """The program as plain data, in the layout :meth:`from_dict` reads back to an equal
        program (numbers as Python floats; NaN capture targets stay NaN).

        Raises
        ------
        InputError
            A stage whose reference or controller has no file form (a reference object of
            your own, a :class:`~jumpbot.control.Controller` object, a
            ``compensator_sign`` other than +1).
        """
        stages = []
        for k, st in enumerate(self.stages):
            w = f"jump program stage {k + 1} ({st.name or 'unnamed'})"
            sd: dict = {"name": st.name}
            if st.until is not None:
                sd["until"] = _switch_to_dict(st.until, f"{w}: until")
            if st.controller is not None:
                sd["controller"] = _controller_to_dict(st.controller, f"{w}: controller")
            if st.cop_margin is not None:
                sd["cop_margin"] = float(st.cop_margin)
            sd["reference"] = _reference_to_dict(st.reference, f"{w}: reference")
            stages.append(sd)
        return {"name": self.name,
                "controller": _controller_to_dict(self.controller, "jump program controller"),
                "stages": stages}

    def to_toml(self, header: str | None = None) -> str:
        """The program as a commented TOML file that :func:`load_program` reads back to an
        equal program (every number written exactly: Python's shortest round-trip form).

        ``header``: lines put first as comments (what the program is, how it was made).
        """
        return _toml(self.to_dict(), header)


def _floats(w, value, shape=None, nan=False):
    """``value`` as a float array (``shape``: its number of dimensions); finite, or with
    ``nan`` finite or NaN."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{w} = {value!r}: must be numbers") from None
    if shape is not None and a.ndim != shape:
        raise InputError(f"{w} = {value!r}: expected {'a list' if shape == 1 else 'a table'} "
                         "of numbers")
    if nan and np.any(np.isinf(a)):
        raise InputError(f"{w} = {value!r}: must be finite numbers or nan")
    if not nan and not np.all(np.isfinite(a)):
        raise InputError(f"{w} = {value!r}: must be finite numbers")
    return a


def _reference_from_dict(d, w):
    kinds = ", ".join(REFERENCE_KEYS)
    if not isinstance(d, dict) or "kind" not in d:
        raise InputError(f"{w} = {d!r}: a table with a kind ({kinds})")
    kind = d["kind"]
    keys = REFERENCE_KEYS
    if not isinstance(kind, str) or kind not in keys:
        raise InputError(f"{w}.kind = {kind!r}: must be one of {kinds}")
    bad = set(d) - set(keys[kind]) - {"kind"}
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
        return CaptureReference(tuple(_floats(f"{w}.target", d["target"], 1, nan=True)),
                                float(_floats(f"{w}.duration", d.get("duration", 0.3))), keep)
    if kind == "squat":
        return SquatReference(*(None if d.get(k) is None else tuple(_floats(f"{w}.{k}", d[k], 1))
                                for k in ("stand", "crouch")),
                              float(_floats(f"{w}.period", d.get("period", 0.8))))
    if kind == "paper":
        return PaperReference(*(float(_floats(f"{w}.{k}", d.get(k, v))) for k, v in
                                (("amplitude", 1.0), ("rate", 0.1), ("phase", math.pi / 2))))
    if "times" not in d or "q" not in d:
        raise InputError(f"{w}: a table reference needs times and q")
    t = _floats(f"{w}.times", d["times"], 1)
    q = _floats(f"{w}.q", d["q"], 2)
    return table(t, q, *(None if k not in d else _floats(f"{w}.{k}", d[k], 2)
                         for k in ("qd", "qdd", "tau_ff")))


def table(times, q, qd=None, qdd=None, tau_ff=None) -> TabulatedReference:
    """A tabulated reference through the postures ``q`` (N, m) at ``times``; without rates,
    each segment is a quintic with zero rate and acceleration at its ends (rest to rest).
    ``tau_ff`` (N, m) N m: a feed-forward torque (see
    :class:`~jumpbot.references.TabulatedReference`)."""
    q = np.asarray(q, dtype=float)
    z = np.zeros_like(q)
    return TabulatedReference(np.asarray(times, dtype=float), q,
                              z if qd is None else np.asarray(qd, dtype=float),
                              z if qdd is None else np.asarray(qdd, dtype=float),
                              None if tau_ff is None else np.asarray(tau_ff, dtype=float))


def _switch_from_dict(d, w):
    if not isinstance(d, dict):
        raise InputError(f"{w} = {d!r}: a table such as {{trigger = \"event\", event = "
                         "\"liftoff\"}")
    trig = d.get("trigger")
    if trig not in ("time", "joint", "event", "phase"):
        raise InputError(f"{w}.trigger = {trig!r}: must be one of time, joint, event, phase")
    bad = set(d) - set(SWITCH_KEYS)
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
    allowed = set(CONTROLLER_KEYS)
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


# ---- writing ----------------------------------------------------------------------------

def _vector(a) -> list:
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def _matrix(a) -> list:
    a = np.asarray(a, dtype=float)
    return [[float(x) for x in row] for row in (a.reshape(-1, 1) if a.ndim == 1 else a)]


def _reference_to_dict(ref, w) -> dict:
    if isinstance(ref, StepReference):
        d = {"kind": "step", "target": _vector(ref.target), "t_step": float(ref.t_step)}
        if ref.initial is not None:
            d["initial"] = _vector(ref.initial)
        return d
    if isinstance(ref, SquatReference):
        d = {"kind": "squat"}
        for k in ("stand", "crouch"):
            if getattr(ref, k) is not None:
                d[k] = _vector(getattr(ref, k))
        d["period"] = float(ref.period)
        return d
    if isinstance(ref, CaptureReference):
        return {"kind": "capture", "target": _vector(ref.target),
                "duration": float(ref.duration), "keep_rates": bool(ref.keep_rates)}
    if isinstance(ref, PaperReference):
        return {"kind": "paper", "amplitude": float(ref.amplitude), "rate": float(ref.rate),
                "phase": float(ref.phase)}
    if isinstance(ref, TabulatedReference):
        d = {"kind": "table", "times": _vector(ref.times), "q": _matrix(ref.q_d),
             "qd": _matrix(ref.qd_d), "qdd": _matrix(ref.qdd_d)}
        if ref.tau_ff is not None:
            d["tau_ff"] = _matrix(ref.tau_ff)
        return d
    raise InputError(f"{w} = {type(ref).__name__}: has no file form (step, squat, table, "
                     "capture and paper references have)")


def _switch_to_dict(sw, w) -> dict:
    if not isinstance(sw, Switch):
        raise InputError(f"{w} = {sw!r}: must be a jumpbot.references.Switch")
    if sw.trigger == "event":
        return {"trigger": "event", "event": sw.event}
    if sw.trigger == "time":
        return {"trigger": "time", "value": float(sw.value)}
    return {"trigger": sw.trigger, "joint": int(sw.joint), "value": float(sw.value),
            "direction": int(sw.direction)}


def _controller_to_dict(c, w):
    if isinstance(c, str):
        return c
    if not isinstance(c, ControllerSettings):
        raise InputError(f"{w} = {type(c).__name__}: has no file form (a controller name or "
                         "a ControllerSettings has)")
    if c.compensator_sign != 1.0:
        raise InputError(f"{w}: compensator_sign = {c.compensator_sign!r} has no file form "
                         "(only +1)")

    def gain(g):
        a = np.asarray(g, dtype=float)
        return float(a) if a.ndim == 0 else a.tolist()

    d = {"name": c.name, "Kp": gain(c.Kp), "Kv": gain(c.Kv)}
    if c.name == "hybrid":
        d.update({"Q": gain(c.Q), "Gamma": gain(c.Gamma), "riccati": str(c.riccati),
                  "W_max": float(c.W_max), "adapt": bool(c.adapt)})
        if c.attenuation is not None:
            d["attenuation"] = float(c.attenuation)
    return d


_KIND_NOTES = {
    "table": "table: joint angles q (rad) at times (s from the stage's start), one row a\n"
             "sample, with their rates qd (rad/s) and accelerations qdd (rad/s^2); a quintic\n"
             "between samples",
    "capture": "capture: from the joints' state at the switch to target (rad; nan: hold that\n"
               "joint) in duration (s); keep_rates = false starts at rest",
    "step": "step: the set-point target (rad), from initial before t_step (s)",
    "squat": "squat: stand <-> crouch (rad) every period (s)",
    "paper": "paper: amplitude sin(rate t + i phase) (rad, 1/s, rad)",
}


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, str):
        out = []
        for ch in v:
            if ch in '"\\':
                out.append("\\" + ch)
            elif ord(ch) < 32 or ord(ch) == 127:
                out.append(f"\\u{ord(ch):04x}")
            else:
                out.append(ch)
        return '"' + "".join(out) + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML form for {type(v).__name__}")  # pragma: no cover


def _toml_key(k: str, v) -> str:
    if isinstance(v, list) and v and isinstance(v[0], list):  # a table: one row a line
        return f"{k} = [\n" + "".join(f"  {_toml_value(r)},\n" for r in v) + "]"
    line = f"{k} = {_toml_value(v)}"
    if isinstance(v, list) and len(line) > 90:  # a long list: four numbers a line
        return f"{k} = [\n" + "".join(
            "  " + " ".join(f"{_toml_value(x)}," for x in v[i:i + 4]) + "\n"
            for i in range(0, len(v), 4)) + "]"
    return line


def _when(until: dict | None) -> str:
    """When a stage ends, in words (the comment above it)."""
    if until is None:
        return "to the end of the run"
    if until["trigger"] == "event":
        return f"until the {until['event']} event"
    if until["trigger"] == "time":
        return f"for {until['value']:g} s"
    way = {-1: "falls through", 1: "rises through"}.get(until["direction"], "crosses")
    return f"until joint angle q_{until['joint'] + 1} {way} {until['value']:g} rad"


def _toml(d: dict, header: str | None) -> str:
    lines = [f"# {h}".rstrip() for h in (header or "").splitlines()]
    lines += ["# A jumpbot jump program: its stages run in order, each a reference tracked by "
              "a controller,",
              "# the next starting when this one's `until` fires. SI units, angles in rad.",
              "# Every key, its unit and default: docs/programs.md; run it with "
              "jumpbot jump --program.",
              f"name = {_toml_value(d['name'])}", "",
              "# The controller of every stage that names none (computed_torque and hybrid: "
              "Kp in 1/s^2,",
              "# Kv in 1/s; pd: N m/rad, N m s/rad).", "[controller]"]
    c = d["controller"]
    c = {"name": c} if isinstance(c, str) else c
    lines += [_toml_key(k, v) for k, v in c.items()]
    for k, st in enumerate(d["stages"]):
        lines += ["", f"# Stage {k + 1}: {st['name'] or 'unnamed'} ({_when(st.get('until'))})",
                  "[[stages]]"]
        lines += [_toml_key(key, v) for key, v in st.items() if key != "reference"]
        ref = st["reference"]
        lines += [f"# {note}" for note in _KIND_NOTES[ref["kind"]].splitlines()]
        lines += ["[stages.reference]"]
        lines += [_toml_key(key, v) for key, v in ref.items()]
    return "\n".join(lines) + "\n"


def write_program(program: JumpProgram, path, header: str | None = None):
    """Write ``program`` to ``path``: commented TOML (:meth:`JumpProgram.to_toml`), or JSON
    for a ``.json`` name; atomically (a temporary name, then a rename:
    :func:`jumpbot.outputs.atomic_write_text`). Returns the path."""
    from .outputs import atomic_write_text

    if not isinstance(program, JumpProgram):
        raise InputError(f"program = {program!r}: must be a jumpbot.JumpProgram")
    p = Path(path)
    if p.suffix.lower() == ".json":
        text = json.dumps(program.to_dict(), indent=2) + "\n"   # NaN as JSON's NaN
    else:
        text = program.to_toml(header)
    return atomic_write_text(p, text)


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

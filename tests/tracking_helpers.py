"""The tests' shorthand for jumpbot.track: flat keyword arguments mapped onto the grouped options.

``track(robot, "hybrid", Kp=2, rtol=1e-10, base0=(0.2, 0), q0=..., servo=True)`` here is
``jumpbot.track(robot, ControllerSettings("hybrid", Kp=2), plant=Plant(..., base0=...),
case=Case(q0=...), actuation=Actuation(servo=True, joint_stops=False),
solver=Solver(rtol=1e-10))``: the tests keep their meaning while the API groups options.
"""

from __future__ import annotations

import jumpbot
from jumpbot import ControllerSettings, Plant, Solver
from jumpbot.options import Actuation
from jumpbot.sim.tracking import Case

_CONTROLLER = ("Kp", "Kv", "Q", "Gamma", "riccati", "attenuation", "W_max", "adapt",
               "compensator_sign")
_PLANT = ("base0", "foot_angle")
_SOLVER = ("method", "rtol", "atol", "max_steps", "max_events", "t_eval", "dense_output")
_ACTUATION = ("servo", "joint_stops", "uncertainty")
_CASE = ("W_star", "case")


def track(robot, controller="computed_torque", reference="paper", duration=20.0,
          plant="flat", q0=None, qd0=None, **kw):
    ck = {k: kw.pop(k) for k in _CONTROLLER if k in kw}
    pk = {k: kw.pop(k) for k in _PLANT if k in kw}
    sk = {k: kw.pop(k) for k in _SOLVER if k in kw}
    ak = {"servo": False, "joint_stops": False, **{k: kw.pop(k) for k in _ACTUATION if k in kw}}
    ek = {k: kw.pop(k) for k in _CASE if k in kw}
    if kw:
        raise TypeError(f"unknown arguments {sorted(kw)}")
    if isinstance(controller, str):
        controller = ControllerSettings(controller, **ck)
    elif ck:
        raise TypeError("gains go with a controller name")
    if isinstance(plant, str):
        plant = Plant(plant, **pk)
    case = Case(q0=q0, qd0=qd0, name=ek.get("case"), W_star=ek.get("W_star"))
    return jumpbot.track(robot, controller, reference, duration, plant, case,
                         actuation=Actuation(**ak), solver=Solver(**sk))

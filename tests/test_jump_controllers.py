"""The controllers of a jump program: the hybrid (computed torque + adaptive fuzzy) law.

A jump runs every built-in law (``pd``, ``computed_torque``, ``hybrid``) on the
controller's own model of the phase it is in: flight, pinned stance and tip slide (link 1
free), flat foot and flat slide (link 1 held). These tests rebuild the law outside the
jump kernel, with :class:`jumpbot.control.HybridFuzzy` on a
:class:`jumpbot.control.JointSpaceModel` of that phase (the Python controller that
``jumpbot.track`` uses), from the trajectory's own states, references and adaptive
weights, and compare the commanded torques, on runs that pass through every phase; and
they check that the weights the jump integrates follow the adaptive law's rate.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import jumpbot
from jumpbot.control import JointSpaceModel
from jumpbot.errors import InputError
from jumpbot.jumps import JumpProgram, Stage, default_program
from jumpbot.references import CaptureReference, Switch
from jumpbot.sim.tracking import ControllerSettings
from jumpbot.options import Actuation

HYBRID = ControllerSettings("hybrid", Kp=400.0, Kv=40.0, Gamma=0.5)


def _run(name, controller, uncertainty="mass=1.2", **kw):
    robot = jumpbot.load_robot(name)
    # without the landing stages' CoP margin: the limit changes the law's command on the
    # flat foot (tests/test_landing_control.py checks it), and this file checks the law
    prog = default_program(robot)
    stages = tuple(dataclasses.replace(st, cop_margin=None) for st in prog.stages)
    prog = dataclasses.replace(prog, stages=stages, controller=controller)
    return robot, jumpbot.jump(robot, program=prog, duration=1.0, require_progress=False,
                               actuation=Actuation(uncertainty=uncertainty), **kw)


CASES = [("paper", None), ("paper", "mass=1.2"), ("humanoid4", "mass=0.9,inertia=1.1")]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def hybrid_run(request):
    name, unc = request.param
    return _run(name, HYBRID, unc)


_BUILT = {}


def _controller(model):
    """HYBRID on ``model`` (built once per robot, plant and foot angle: a build solves the
    Riccati equation)."""
    key = (id(model.robot), model.plant, model.foot_angle)
    if key not in _BUILT:
        _BUILT[key] = (model.robot, HYBRID.build(model))
    return _BUILT[key][1]


def _model_and_base(robot, tr, i):
    """The controller's model of sample i's phase: link 1 held (the flat foot, resting or
    sliding: omega_1 exactly 0 at theta_1 = 0 or pi) or free (flight; stance and the tip
    slide about the tip)."""
    th1, om1 = tr.theta[i, 0], tr.omega[i, 0]
    if tr.phase[i] in ("flat", "slide") and om1 == 0.0 and abs(np.sin(th1)) < 1e-12:
        return JointSpaceModel(robot, "flat", foot_angle=0.0 if np.cos(th1) > 0 else np.pi), None
    plant = "flight" if tr.phase[i] == "flight" else "stance"
    return JointSpaceModel(robot, plant), (th1, om1)


def test_hybrid_law_in_every_phase_is_the_controllers(hybrid_run):
    robot, tr = hybrid_run
    R = tr.W.shape[2]
    assert R > 0
    seen = set()
    worst = 0.0
    for i in range(0, len(tr.t), 3):
        model, base = _model_and_base(robot, tr, i)
        ctrl = _controller(model)
        ref = (tr.q_d[i], tr.qd_d[i], tr.qdd_d[i])
        tau, W_dot = ctrl.output(tr.t[i], tr.q[i], tr.qd[i], ref, tr.W[i].ravel(), base)
        scale = 1.0 + np.max(np.abs(tau))
        worst = max(worst, float(np.max(np.abs(tau - tr.tau_command[i])) / scale))
        seen.add(model.plant)
    assert worst < 1e-9, worst
    assert {"flat", "flight"} <= seen, seen


def test_adaptive_weights_follow_the_law(hybrid_run):
    """W(t) - W(t0) = integral of the law's W_dot (trapezoid on the output grid, within one
    phase, where the integrand is smooth)."""
    robot, tr = hybrid_run
    Wd = []
    for i in range(len(tr.t)):
        model, base = _model_and_base(robot, tr, i)
        _, W_dot = _controller(model).output(tr.t[i], tr.q[i], tr.qd[i],
                                             (tr.q_d[i], tr.qd_d[i], tr.qdd_d[i]),
                                             tr.W[i].ravel(), base)
        Wd.append(W_dot)
    Wd = np.asarray(Wd)
    W = tr.W.reshape(len(tr.t), -1)
    assert np.max(np.abs(W[-1] - W[0])) > 1e-6   # the weights do move
    # the stretch between events (two samples off each) where the weights move most
    ev_t = np.array([e.t for e in tr.events])
    cut = np.r_[0, np.where(np.isin(tr.t, ev_t) | (np.diff(np.r_[-1.0, tr.t]) == 0))[0],
                len(tr.t)]
    spans = [(a + 2, b - 2) for a, b in zip(cut[:-1], cut[1:]) if b - a > 30]
    a, b = max(spans, key=lambda ab: np.max(np.abs(W[ab[1]] - W[ab[0]])))
    dt = np.diff(tr.t[a:b + 1])[:, None]
    integral = np.sum(0.5 * (Wd[a:b] + Wd[a + 1:b + 1]) * dt, axis=0)
    change = W[b] - W[a]
    assert np.max(np.abs(change)) > 1e-7
    # the trapezoid rule on the 1 ms output grid: 1 % of the change
    np.testing.assert_allclose(integral, change, rtol=0, atol=1e-2 * np.max(np.abs(change)))


@pytest.mark.parametrize("name, unc", CASES[1:])
def test_hybrid_without_adaptation_is_computed_torque(name, unc):
    """With the weights frozen at zero and the CARE form (no robust term) the hybrid law is
    computed torque: the same jump, sample for sample. (humanoid4 with masses x 1.2 is a
    knife edge, a slide or a lift-off at the same instant, that the integration's other
    step sequence tips either way: not used here.)"""
    fixed = dataclasses.replace(HYBRID, adapt=False)
    _, a = _run(name, fixed, unc)
    _, b = _run(name, ControllerSettings("computed_torque", Kp=400.0, Kv=40.0), unc)
    assert [e.kind for e in a.events] == [e.kind for e in b.events]
    np.testing.assert_allclose([e.t for e in a.events], [e.t for e in b.events], atol=1e-6)
    # the two runs are not step for step the same (the hybrid's state also holds W, which
    # the step control sees): they agree to the integration tolerance
    n = min(len(a.t), len(b.t))
    scale = np.max(np.abs(b.tau_command))
    np.testing.assert_allclose(a.tau_command[:n], b.tau_command[:n], rtol=0, atol=1e-5 * scale)
    assert np.all(a.W == 0.0)


def test_energy_balance_holds_with_the_hybrid_law(hybrid_run):
    _, tr = hybrid_run
    E = tr.kinetic_energy + tr.potential_energy
    scale = np.max(np.abs(E)) + np.max(np.abs(tr.work_servo.sum(axis=1)))
    assert np.max(np.abs(tr.energy_balance)) <= 1e-6 * scale


def test_program_files_take_the_hybrid_settings():
    d = {"controller": {"name": "hybrid", "Kp": 300.0, "Kv": 35.0, "Gamma": 2.0,
                        "riccati": "hinf", "attenuation": 0.5, "W_max": 20.0,
                        "adapt": False},
         "stages": [{"reference": {"kind": "step", "target": [1.0, 0.5]}}]}
    c = JumpProgram.from_dict(d).controller
    assert (c.name, c.Kp, c.Gamma, c.riccati, c.attenuation, c.W_max, c.adapt) == \
        ("hybrid", 300.0, 2.0, "hinf", 0.5, 20.0, False)
    with pytest.raises(InputError, match="only the hybrid controller takes it"):
        JumpProgram.from_dict({"controller": {"name": "pd", "Gamma": 2.0},
                               "stages": d["stages"]})
    with pytest.raises(InputError, match="adapt"):
        JumpProgram.from_dict({"controller": {"name": "hybrid", "adapt": "yes"},
                               "stages": d["stages"]})


def test_hybrid_stages_must_share_their_settings():
    robot = jumpbot.load_robot("paper")
    q = tuple(default_program(robot).stages[0].reference.q_d[0])
    prog = JumpProgram((
        Stage(CaptureReference(q, 0.1), Switch("time", 0.1), controller=HYBRID),
        Stage(CaptureReference(q, 0.1), None,
              controller=dataclasses.replace(HYBRID, Gamma=1.0)),
    ))
    with pytest.raises(InputError, match="stage 2: its hybrid controller differs"):
        jumpbot.jump(robot, program=prog, duration=0.3)


def test_weights_rest_in_the_stages_of_other_laws():
    """A program that switches from computed torque (push-off) to the hybrid law: the
    weights stay at zero until the first hybrid stage starts, then adapt."""
    robot = jumpbot.load_robot("paper")
    prog = default_program(robot)
    stages = list(prog.stages)
    ct = ControllerSettings("computed_torque", Kp=400.0, Kv=40.0)
    stages = [dataclasses.replace(stages[0], controller=ct)] + \
        [dataclasses.replace(s, controller=HYBRID) for s in stages[1:]]
    tr = jumpbot.jump(robot, program=dataclasses.replace(prog, stages=tuple(stages)), duration=0.6,
                      require_progress=False, actuation=Actuation(uncertainty="mass=1.2"))
    t_switch = next(e.t for e in tr.events if e.kind == "program")
    W = tr.W.reshape(len(tr.t), -1)
    assert np.all(W[tr.t <= t_switch] == 0.0)
    assert np.max(np.abs(W[-1])) > 1e-6

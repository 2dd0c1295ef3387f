"""Tracking-control simulation: a controller, a reference and a plant, integrated together.

:func:`track` runs one closed loop and returns a :class:`~jumpbot.sim.trajectory.Trajectory`.
The plant is the *true* robot (the nominal one changed by an
:class:`~jumpbot.uncertainty.Uncertainty`, with joint friction and, optionally, servo
limits and joint stops); the controller uses the nominal robot. The options come grouped:
the plant (:class:`Plant`), the controller (a name, :class:`ControllerSettings` or a
:class:`~jumpbot.control.Controller`), the reference (:mod:`jumpbot.references`), the case
(:class:`Case`: start, name, ideal weights), the actuation
(:class:`~jumpbot.options.Actuation`: servo limits, joint stops, uncertainty) and the
integrator (:class:`~jumpbot.options.Solver`).

State integrated: y = (s, sd, W) with s = (theta_1, q_1..q_{n-1}) (the base-first order of
:mod:`jumpbot.state`), sd its rates and W the hybrid controller's adaptive weights
(m x R, row-major).

Integration. A built-in controller with any reference object (presets, tabulated, a
:class:`~jumpbot.references.Program` switched at events) runs on the compiled
Dormand-Prince 5(4) integrator with events (:mod:`jumpbot.kernels.closed_loop`,
:mod:`jumpbot.kernels.dopri`), which lands on every output time; a controller object of
your own or a reference function runs on :func:`scipy.integrate.solve_ivp` (DOP853 by
default), the controller's ``output`` called from Python and the plant (servo limits,
friction, the chain's accelerations) the compiled loop's own
(:func:`jumpbot.kernels.closed_loop.plant_response`), so the equations are written once;
tests compare the two paths.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .. import servo as _servo
from ..control.adaptive import HybridFuzzy
from ..control.base import PLANTS, Controller, JointSpaceModel
from ..control.computed_torque import ComputedTorque
from ..control.pd import PDGravity
from ..control.riccati import RICCATI_FORMS, as_gain_matrix, solve_riccati
from ..dynamics import forward_dynamics
from ..errors import InputError, SimulationError
from ..joint_stops import stop_arrays
from ..kernels import closed_loop as _loop
from ..kinematics import com_position, com_velocity
from ..model import Robot
from ..robot_files import load_robot
from ..options import METHODS, Actuation, Solver, check_positive
from ..quantities import angular_momentum_com, kinetic_energy, potential_energy
from ..references import Program, evaluate, has_feedforward, is_compiled, make_reference
from ..state import s_to_theta
from ..uncertainty import Uncertainty
from .stepping import RhsFailure, check_output_size, solve_ivp_stepwise
from .trajectory import Event, Trajectory

__all__ = ["track", "Plant", "ControllerSettings", "Case", "Solver", "Actuation",
           "ClosedLoop", "closed_loop_setup", "CONTROLLERS", "METHODS"]

CONTROLLERS = ("pd", "computed_torque", "hybrid")
# float64 values a tracking Trajectory keeps per output time and link beyond the
# integrated state (measured: 20 for the hybrid law, 13 for computed torque; rounded up),
# for the memory check before a run (docs/limits.md)
TRACK_VALUES_PER_LINK = 24


# --------------------------------------------------------------------------------------
# the options, grouped
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Plant:
    """What the controller drives.

    Attributes
    ----------
    kind : {"flat", "stance", "flight"}
        Link 1 held flat on the ground (paper Section 4), the foot tip pinned with link 1 a
        passive pivot, or the free chain (link 1's orientation unactuated).
    foot_angle : float, rad
        theta_1 of the flat plant: 0 (foot along +x) or pi.
    base0 : (theta_1, omega_1), rad, rad/s
        Link 1's angle and rate at t = 0 for the stance and flight plants.
    """

    kind: str = "flat"
    foot_angle: float = 0.0
    base0: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in PLANTS:
            raise InputError(f"plant = {self.kind!r}: must be one of {', '.join(PLANTS)}")
        b0 = np.asarray(self.base0, dtype=float)
        if b0.shape != (2,) or not np.all(np.isfinite(b0)):
            raise InputError(f"base0 = {self.base0!r}: expected (theta_1, omega_1), two "
                             "finite numbers")


@dataclass(frozen=True)
class ControllerSettings:
    """A built-in controller by name, with its gains.

    Attributes
    ----------
    name : {"pd", "computed_torque", "hybrid"}
    Kp, Kv : number, (m,) or (m, m)
        Acceleration gains (1/s^2, 1/s) for computed torque and hybrid, torque gains
        (N m/rad, N m s/rad) for PD. Default: the paper's K_p = 2 I, K_v = I.
    Q, Gamma : number, vector or matrix
        Hybrid: Q of eq. 35 (default 10 I) and Gamma (8 I).
    riccati : {"care", "hinf", "printed"};  attenuation : rho of the "hinf" form
    W_max : float
        Projection radius of the adaptive weights.
    adapt : bool
        Adaptation on/off.
    compensator_sign : {+1, -1}
        +1 as derived; -1 flips the compensator (the sign test).
    """

    name: str = "computed_torque"
    Kp: object = 2.0
    Kv: object = 1.0
    Q: object = 10.0
    Gamma: object = 8.0
    riccati: str = "care"
    attenuation: float | None = None
    W_max: float = 50.0
    adapt: bool = True
    compensator_sign: float = 1.0

    def build(self, model: JointSpaceModel) -> Controller:
        """The controller on ``model``."""
        m = model.n_joints
        if self.name == "pd":
            return PDGravity(model=model, Kp=self.Kp, Kv=self.Kv)
        if self.name == "computed_torque":
            return ComputedTorque(model=model, Kp=self.Kp, Kv=self.Kv)
        if self.name == "hybrid":
            if self.riccati not in RICCATI_FORMS:
                raise InputError(f"riccati = {self.riccati!r}: must be one of "
                                 f"{', '.join(RICCATI_FORMS)}")
            Kp_m = as_gain_matrix("Kp", self.Kp, m)
            Kv_m = as_gain_matrix("Kv", self.Kv, m)
            sol = solve_riccati(Kp_m, Kv_m, as_gain_matrix("Q", self.Q, 2 * m), self.riccati,
                                self.attenuation)
            return HybridFuzzy(model=model, Kp=Kp_m, Kv=Kv_m, Gamma=self.Gamma, riccati=sol,
                               W_max=self.W_max, adapt=self.adapt,
                               compensator_sign=self.compensator_sign)
        raise InputError(f"controller = {self.name!r}: must be one of {', '.join(CONTROLLERS)}, "
                         "a ControllerSettings or a jumpbot.control.Controller object")


@dataclass(frozen=True)
class Case:
    """One tracking case: where it starts, what it is called, and the ideal weights its
    Lyapunov function is measured against.

    Attributes
    ----------
    q0, qd0 : (m,) rad, rad/s, optional
        Initial joint angles and rates (default: the paper's q(0) = (1, 0, ...), qd(0) = 0).
        Link 1's start on the stance and flight plants is :attr:`Plant.base0`.
    name : str, optional
        Used in messages and as the trajectory's ``case`` (default "<controller> on the
        <plant> plant").
    W_star : (m, R), optional
        The ideal adaptive weights, for V (eq. 31); default 0 when the plant is exact (then
        rho = 0), else unknown (V = nan).
    """

    q0: object = None
    qd0: object = None
    name: str | None = None
    W_star: object = None

    def __post_init__(self) -> None:
        if self.name is not None and not isinstance(self.name, str):
            raise InputError(f"case name = {self.name!r}: must be a string")


def _as_case(case) -> Case:
    if case is None:
        return Case()
    if isinstance(case, str):
        return Case(name=case)
    if isinstance(case, Case):
        return case
    raise InputError(f"case = {case!r}: must be None, a name or a jumpbot.sim.tracking.Case")


def _as_actuation(actuation) -> Actuation:
    if not isinstance(actuation, Actuation):
        raise InputError(f"actuation = {actuation!r}: must be a jumpbot.options.Actuation")
    return actuation


def _compiled_ok(ctrl, ref, plant) -> bool:
    return (ctrl.compiled_law() is not None and is_compiled(ref)
            and getattr(ctrl, "model", None) is not None and ctrl.model.plant == plant)


# --------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ClosedLoop:
    """Everything one tracking run is made of, before it is integrated
    (:func:`closed_loop_setup`): :func:`track` and the studies' batches
    (:func:`jumpbot.studies.batch.track_batch`) build their runs here, so the two cannot
    drift apart."""

    robot: Robot               # the nominal robot (what the controller knows)
    plant: Plant
    controller: object         # the built controller (a jumpbot.control.Controller)
    settings: ControllerSettings
    reference: object          # the reference object (make_reference)
    actuation: Actuation       # servo limits, joint stops, uncertainty
    uncertainty: Uncertainty   # actuation.uncertainty
    true_robot: Robot          # the plant's robot
    plant_model: JointSpaceModel
    visc: np.ndarray           # (m,) joint friction of the plant
    coul: np.ndarray
    limits: object             # the plant's servo limits (jumpbot.servo)
    y0: np.ndarray             # the initial state (s, sd, controller state)

    def compiled_pack(self):
        """The parameters of the compiled closed loop (:func:`jumpbot.kernels.closed_loop.pack`)
        with the actuation's servo limits and joint stops (:mod:`jumpbot.joint_stops`, each on
        the joint's own inertia at the start posture). A controller without a compiled law
        (a Python one) gets a law that is never evaluated: its pack serves the plant only
        (:func:`jumpbot.kernels.closed_loop.plant_response`, the SciPy path)."""
        m = self.robot.n - 1
        stops = None
        if self.actuation.joint_stops:
            n = self.robot.n
            base = None if self.plant.kind == "flat" else \
                np.array([self.y0[0], self.y0[n]])
            Mq = self.plant_model.terms(self.y0[1:n], np.zeros(m), base)[0]
            stops = stop_arrays(self.true_robot, np.diag(Mq))
        joints = _loop.Joints(self.visc, self.coul,
                              0.0 if self.uncertainty.exact_coulomb else
                              self.uncertainty.smoothing_width,
                              self.limits.stall_torque, self.limits.no_load_speed,
                              self.actuation.servo, stops)
        law = self.controller.compiled_law()
        if law is None:
            law = _loop.Law.static(_loop.PD, np.zeros((m, m)), np.zeros((m, m)))
            model = self.plant_model
        else:
            model = self.controller.model
        return _loop.pack(self.plant_model, model, law, joints,
                          self.reference.pack(m) if is_compiled(self.reference) else
                          _loop.unused_reference(m))


def closed_loop_setup(robot: Robot, controller, reference, plant: Plant,
                      actuation: Actuation = Actuation.IDEAL, case=None,
                      ref=None) -> ClosedLoop:
    """Build and check one tracking run's parts (the arguments as in :func:`track`); ``ref``
    an already made reference object, shared by many runs, instead of ``reference``."""
    nominal = JointSpaceModel(robot, plant.kind, plant.foot_angle)
    m = nominal.n_joints
    actuation = _as_actuation(actuation)
    case = _as_case(case)
    q0, qd0 = case.q0, case.qd0
    unc = actuation.uncertainty
    true_robot = unc.apply(robot) if not unc.is_exact else robot
    plant_model = JointSpaceModel(true_robot, plant.kind, plant.foot_angle)
    visc, coul = unc.friction(m)
    limits = _servo.servo_limits(true_robot)

    if isinstance(controller, str):
        controller = ControllerSettings(controller)
    if isinstance(controller, ControllerSettings):
        ctrl = controller.build(nominal)
        settings = controller
    elif isinstance(controller, Controller):
        ctrl, settings = controller, ControllerSettings()
    else:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(CONTROLLERS)}, "
                         "a ControllerSettings or a jumpbot.control.Controller object")
    if hasattr(ctrl, "model") and ctrl.model.n_joints != m:
        raise InputError(f"controller model has {ctrl.model.n_joints} joints; the robot has {m}")
    ref = make_reference(reference, m, q0) if ref is None else ref

    q0 = np.r_[1.0, np.zeros(m - 1)] if q0 is None else np.asarray(q0, dtype=float)
    qd0 = np.zeros(m) if qd0 is None else np.asarray(qd0, dtype=float)
    for name, v in (("q0", q0), ("qd0", qd0)):
        if v.shape != (m,) or not np.all(np.isfinite(v)):
            raise InputError(f"{name} = {v.tolist()}: expected {m} finite numbers (one per joint)")
    b0 = np.array([plant.foot_angle, 0.0]) if plant.kind == "flat" else \
        np.asarray(plant.base0, dtype=float)
    y0 = np.concatenate([[b0[0]], q0, [b0[1]], qd0, ctrl.initial_state()])
    if unc.exact_coulomb:   # the joints' friction modes (kernels/closed_loop.py: pack)
        y0 = np.concatenate([y0, np.zeros(m)])
    return ClosedLoop(robot, plant, ctrl, settings, ref, actuation, unc, true_robot,
                      plant_model, visc, coul, limits, y0)


def _events(ev_t, ev_i, ev_y_after, G0, m, kind):
    """The Events of a compiled tracking run: reference switches (guards < G0) and, with
    exact Coulomb friction, a joint that sticks or starts to slide (guard G0 + j; its mode,
    the state's last m entries after the event, says which)."""
    out = []
    for t, i, ya in zip(ev_t, ev_i, ev_y_after, strict=True):
        i = int(i)
        if i < G0:
            out.append(Event(float(t), "reference switch", kind, kind,
                             {"trigger": i, "segment": i + 1}))
            continue
        j = i - G0
        mode = float(ya[len(ya) - m + j])
        out.append(Event(float(t), "stick" if mode == 0.0 else "slip", kind, kind,
                         {"joint": j} if mode == 0.0 else {"joint": j, "direction": mode}))
    return out


def track(robot: Robot | str, controller="computed_torque", reference="paper",
          duration: float = 20.0, plant: str | Plant = "flat", case=None, *,
          actuation: Actuation = Actuation.IDEAL, solver: Solver | None = None) -> Trajectory:
    """Simulate joint-space tracking control of ``robot`` and return the :class:`Trajectory`.

    Parameters
    ----------
    robot : Robot or str
        The nominal robot (what the controller knows); a built-in name or a file path.
    controller : {"pd", "computed_torque", "hybrid"}, ControllerSettings or Controller
        A name or settings build the controller on the nominal model (default gains: the
        paper's K_p = 2 I, K_v = I); an object is used as it is (with its own model).
    reference : {"paper", "step", "squat"}, a reference object of :mod:`jumpbot.references`
        (presets, :class:`~jumpbot.references.TabulatedReference`,
        :class:`~jumpbot.references.Program`) or a callable t -> (q_d, qd_d, qdd_d)
    duration : float, s (> 0)
    plant : {"flat", "stance", "flight"} or Plant
    case : Case, str or None
        The start (q0, qd0), the name used in messages and the ideal weights W* of V
        (:class:`Case`); a string is the name alone. Default: the paper's start.
    actuation : Actuation
        Servo limits, joint stops and the plant's uncertainty
        (:class:`~jumpbot.options.Actuation`). Default ``Actuation.IDEAL``: no servo limits,
        no joint stops, the exact model; the plant the paper's Section 4 derives its control
        laws for (the commanded torque is delivered). It differs from :func:`jumpbot.jump`'s
        default ``Actuation()``, a real robot's limits and stops, which a whole jump needs.
        Joint stops and exact Coulomb friction (``coulomb_velocity = 0``) run on the compiled
        path only; without stops the joint limits are only checked (the validity flags say
        when a joint passes one).
    solver : Solver, optional
        Method, tolerances, step and event caps, output times (default 100 a second) and
        dense output. ``dense_output`` None means False here: every output time is a step's
        end, as the Section 4 numbers were recorded; True takes the compiled path's samples
        inside a step from its 4th-order dense output, so the steps go their own way (far
        fewer on a dense grid; the samples' error is of the order of the tolerances).
        SciPy's path always interpolates its output times.

    Raises
    ------
    InputError
        Unknown controller, reference, plant or method; non-positive gains; Q not positive
        definite; duration <= 0; wrong sizes; output arrays over
        :data:`jumpbot.sim.stepping.MAX_OUTPUT_BYTES`.
    SimulationError
        The integration failed (step-size collapse, non-finite state, step or event cap;
        the SciPy path's cap is :data:`jumpbot.sim.stepping.SCIPY_MAX_STEPS` where
        ``max_steps`` keeps its default);
        ``partial`` holds the Trajectory up to the failure and ``t`` the time.
    """
    robot = load_robot(robot)
    plant = Plant(plant) if isinstance(plant, str) else plant
    if not isinstance(plant, Plant):
        raise InputError(f"plant = {plant!r}: must be one of {', '.join(PLANTS)} or a Plant")
    solver = Solver() if solver is None else solver
    if not isinstance(solver, Solver):
        raise InputError(f"solver = {solver!r}: must be a jumpbot.sim.tracking.Solver")
    actuation = _as_actuation(actuation)
    case = _as_case(case)
    duration = check_positive("duration", duration)
    loop = closed_loop_setup(robot, controller, reference, plant, actuation, case)
    ctrl, settings, ref, unc = loop.controller, loop.settings, loop.reference, loop.uncertainty
    true_robot, limits = loop.true_robot, loop.limits
    m, n = robot.n - 1, robot.n

    t_eval = solver.output_times(duration, 100)
    y0 = loop.y0
    check_output_size(t_eval.size, y0.size + TRACK_VALUES_PER_LINK * n,
                      f"track of {robot.name} for {duration:g} s")
    name = case.name or f"{getattr(ctrl, 'name', type(ctrl).__name__)} on the {plant.kind} plant"

    method = solver.method
    if method == "compiled" and not _compiled_ok(ctrl, ref, plant.kind):
        raise InputError("method = 'compiled' needs a built-in controller (pd, computed_torque, "
                         "hybrid) on a model of the same plant and a reference object (not a "
                         "Python function)")
    use_compiled = method == "compiled" or (method == "auto"
                                            and _compiled_ok(ctrl, ref, plant.kind))
    if has_feedforward(ref) and not use_compiled:
        raise InputError("a reference with a feed-forward torque (TabulatedReference tau_ff) "
                         "runs on the compiled path only: use a built-in controller with "
                         "method 'auto' or 'compiled'")
    if actuation.joint_stops and not use_compiled:
        raise InputError("joint_stops runs on the compiled path only: use a built-in controller "
                         "with a reference object and method 'auto' or 'compiled'")
    if isinstance(ref, Program) and not use_compiled:
        raise InputError("a reference Program (switched at events) runs on the compiled path "
                         "only: use a built-in controller and method 'auto' or 'compiled'")
    if unc.exact_coulomb and not use_compiled:
        raise InputError("uncertainty coulomb_velocity = 0 (exact Coulomb friction, stick and "
                         "slip as events) runs on the compiled path only: use a built-in "
                         "controller with a reference object and method 'auto' or 'compiled', "
                         "or a coulomb_velocity > 0")
    t_start = time.perf_counter()
    status_msg, t_fail, events = None, None, []
    P = loop.compiled_pack()
    if use_compiled:
        (Y, n_saved, status, t_last, _, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev, nacc,
         nrej) = _loop.solve(P, y0, t_eval, solver.rtol, solver.atol, solver.max_steps,
                             solver.max_events, solver.dense(False))
        Y = Y[:n_saved]
        T = t_eval[:n_saved]
        ev_t, ev_i = ev_t[:n_ev], ev_i[:n_ev]
        aux = _loop.aux_series(T, Y, P, ev_t, ev_i)
        events = _events(ev_t, ev_i, ev_y_after[:n_ev], _loop.reference_triggers(P), m,
                         plant.kind)
        info = {"method": "compiled Dormand-Prince 5(4)", "nfev": int(nfev),
                "steps": int(nacc), "rejected": int(nrej)}
        if unc.exact_coulomb:
            Y = Y[:, :-m]     # the friction modes: in the events
        if status not in (0, 4):
            from ..kernels.dopri import STATUS
            t_fail = float(t_last)
            status_msg = STATUS[int(status)] + {3: f" ({solver.max_steps} steps)",
                                                5: f" ({solver.max_events} events)"}.get(
                                                    int(status), "")
    else:
        rhs, aux_fn = _python_rhs(ctrl, ref, P, loop.plant_model.lo, n, plant.foot_angle)
        ivp_method = "DOP853" if method == "auto" else method
        T, Y, nfev, nsteps, status_msg, t_fail, _ = solve_ivp_stepwise(
            rhs, y0, t_eval, ivp_method, solver)
        info = {"method": f"scipy solve_ivp {ivp_method}", "nfev": nfev, "steps": nsteps}
        ok = np.all(np.isfinite(Y), axis=1)
        if not ok.all():
            k = int(np.argmin(ok))
            T, Y = T[:k], Y[:k]
            status_msg = status_msg or "the state became non-finite (NaN/inf)"
            t_fail = t_fail if t_fail is not None else float(T[-1]) if T.size else 0.0
        aux = _loop.stack_aux([aux_fn(t, y) for t, y in zip(T, Y)], m)
    info.update({"wall_time_s": time.perf_counter() - t_start, "rtol": solver.rtol,
                 "atol": solver.atol, "uncertainty": unc.describe(),
                 "servo_limits": actuation.servo, "joint_stops": actuation.joint_stops,
                 "status": "duration reached" if status_msg is None else status_msg})
    traj = _assemble(T, Y, aux, ctrl, robot, true_robot, limits, unc, m, n, plant, name, info,
                     case.W_star, settings.Q, events)
    if status_msg is not None:
        phase = "" if f"the {plant.kind} plant" in name else f"on the {plant.kind} plant, "
        raise SimulationError(f"tracking case {name!r} failed at t = {t_fail:.6g} s ({phase}"
                              f"after {info['steps']} steps): {status_msg}", t=t_fail,
                              partial=traj)
    return traj


def _python_rhs(ctrl, ref, P, lo, n, foot_angle):
    """The SciPy path's right-hand side and outputs: the controller's ``output`` in Python,
    the plant the compiled loop's (:func:`jumpbot.kernels.closed_loop.plant_response` on the
    pack ``P``)."""
    m = n - 1

    def parts(t, y):
        if not np.all(np.isfinite(y)):
            raise RhsFailure("the state became non-finite (NaN/inf)", t)
        s, sd = y[:n].copy(), y[n:2 * n].copy()
        if lo == 1:
            s[0], sd[0] = foot_angle, 0.0
        q, qd = s[1:], sd[1:]
        base = None if lo == 1 else np.array([s[0], sd[0]])
        r = evaluate(ref, t, m)
        z = y[2 * n:]
        tau_cmd, zdot = ctrl.output(t, q, qd, r, z, base)
        tau_cmd = np.asarray(tau_cmd, dtype=float).reshape(m)
        if not np.all(np.isfinite(tau_cmd)) or not np.all(np.isfinite(zdot)):
            raise RhsFailure("the controller returned a non-finite torque or state rate", t)
        tau, tau_net, sdd = _loop.plant_response(P, y, s, sd, tau_cmd)
        if not np.all(np.isfinite(sdd)):   # finite state and torques: the solve failed
            raise RhsFailure("the mass matrix became singular", t)
        return s, sd, q, qd, base, r, z, tau_cmd, tau, tau_net, sdd, zdot

    def rhs(t, y):
        s, sd, q, qd, base, r, z, tau_cmd, tau, tau_net, sdd, zdot = parts(t, y)
        dy = np.empty_like(y)
        dy[:n] = sd
        dy[n:2 * n] = sdd
        if lo == 1:
            dy[0] = dy[n] = 0.0
        dy[2 * n:] = np.asarray(zdot, dtype=float).reshape(-1)
        return dy

    def aux(t, y):
        s, sd, q, qd, base, r, z, tau_cmd, tau, tau_net, sdd, zdot = parts(t, y)
        d = ctrl.diagnostics(t, q, qd, r, z, base)
        return _loop.Aux(tau_command=tau_cmd, tau=tau, qdd=sdd[1:], rho_hat=d["rho_hat"],
                         a_c=d["a_c"], q_d=r[0], qd_d=r[1], qdd_d=r[2], tau_net=tau_net)

    return rhs, aux


def _assemble(T, Y, aux, ctrl, robot, true_robot, limits, unc, m, n, plant, case, info,
              W_star, Q, events) -> Trajectory:
    N = T.size
    s, sd = Y[:, :n], Y[:, n:2 * n]
    theta, omega = s_to_theta(s), s_to_theta(sd)
    q, qd = s[:, 1:], sd[:, 1:]
    tau_cmd, tau, qdd, rho_hat, a_c = aux.tau_command, aux.tau, aux.qdd, aux.rho_hat, aux.a_c
    q_d, qd_d, qdd_d = aux.q_d, aux.qd_d, aux.qdd_d
    e, ed = q - q_d, qd - qd_d
    if isinstance(ctrl, (ComputedTorque, HybridFuzzy)):
        rho = qdd - (qdd_d - ed @ ctrl.Kv.T - e @ ctrl.Kp.T) - a_c
    else:
        rho = np.full((N, m), np.nan)
    sat = limits.saturated(tau_cmd, qd) if info["servo_limits"] else np.zeros((N, m), bool)
    R = ctrl.basis.size if isinstance(ctrl, HybridFuzzy) else 0
    Wt = Y[:, 2 * n:2 * n + m * R].reshape(N, m, R)
    P = Gamma = None
    if isinstance(ctrl, HybridFuzzy):
        P, Gamma = ctrl.P, ctrl.Gamma
    elif isinstance(ctrl, ComputedTorque):  # the same P as the hybrid design would use
        try:
            P = solve_riccati(ctrl.Kp, ctrl.Kv, as_gain_matrix("Q", Q, 2 * m)).P
        except InputError:
            P = None
    x = np.concatenate([e, ed], axis=1)
    V_x = np.einsum("ni,ij,nj->n", x, P, x) if P is not None else np.full(N, np.nan)
    if W_star is None and unc.is_exact and not sat.any():  # then rho = 0, so W* = 0
        W_star = np.zeros((m, R))
    if W_star is not None and P is not None:
        Ws = np.asarray(W_star, dtype=float)
        if Ws.shape != (m, R):
            raise InputError(f"W_star has shape {Ws.shape}: expected ({m}, {R})")
        Wtil = Ws[None] - Wt
        G = Gamma if Gamma is not None else np.zeros((m, m))
        V = V_x + np.einsum("nir,ij,njr->n", Wtil, G, Wtil)
    else:
        V = np.full(N, np.nan)
    # the motion in the world: the foot tip at the origin on the ground plants; in flight
    # the COM is not integrated by the joint-space plant (nan)
    # the net joint torques on the links (a stuck joint's holding torque, the stops' torque
    # included)
    tau_net = aux.tau_net
    nan2 = np.full((N, 2), np.nan)
    if plant.kind == "flight" or N == 0:
        com_pos = com_vel = foot_pos = foot_vel = nan2
        ground = np.zeros((N, 2))
        cop = np.full(N, np.nan)
        ke = np.full(N, np.nan)
        pe = np.full(N, np.nan)
    else:
        com_pos = com_position(true_robot, theta)
        com_vel = com_velocity(true_robot, theta, omega)
        foot_pos, foot_vel = np.zeros((N, 2)), np.zeros((N, 2))
        fd = forward_dynamics(true_robot, plant.kind, theta, omega, tau_net)
        ground = fd.ground_force
        cop = fd.center_of_pressure if fd.center_of_pressure is not None else np.full(N, np.nan)
        ke = kinetic_energy(true_robot, theta, omega)
        pe = potential_energy(true_robot, theta)
    return Trajectory(
        t=T, phase=plant.kind, theta=theta, omega=omega, com_pos=com_pos, com_vel=com_vel,
        foot_pos=foot_pos, foot_vel=foot_vel, q=q, qd=qd, qdd=qdd, tau_command=tau_cmd,
        tau=tau, ground_force=ground, center_of_pressure=cop, kinetic_energy=ke,
        potential_energy=pe, angular_momentum_com=angular_momentum_com(true_robot, theta, omega),
        events=tuple(events), status=info.pop("status"), info=info, q_d=q_d, qd_d=qd_d,
        qdd_d=qdd_d, saturated=sat,
        W=Wt, V=V, V_x=V_x, rho=rho, rho_hat=rho_hat, torque_limit=limits.stall_torque.copy(),
        P=P, Gamma=Gamma, joint_lower=np.asarray(robot.joint_lower),
        joint_upper=np.asarray(robot.joint_upper),
        controller=getattr(ctrl, "name", type(ctrl).__name__), plant=plant.kind, case=case)

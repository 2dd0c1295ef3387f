"""Tracking-control simulation: a controller, a reference and a plant, integrated together.

:func:`track` runs one closed loop and returns a :class:`Trajectory` of plain arrays. The
plant is the *true* robot (the nominal one changed by an :class:`~jumpbot.uncertainty.Uncertainty`,
with joint friction and, optionally, servo limits); the controller uses the nominal robot.
The state integrated is y = (theta_1, q, omega_1, q', controller state), the controller state
being the adaptive weights W (m x R, row-major) of the hybrid controller.

Integration. Built-in controllers with a preset reference run on a compiled Dormand-Prince
5(4) integrator with step-size control (:mod:`jumpbot.kernels.closed_loop`), which lands on
every output time; anything else (a controller object of your own, a reference function)
runs on :func:`scipy.integrate.solve_ivp` (DOP853 by default) with a Python right-hand side.
Both compute the same equations; tests compare them.

References (``reference=``): ``"paper"`` q_d = (sin(t/10), cos(t/10)) (Section 4; more
joints continue the quarter-period phase shift), ``"step"`` (a set-point), ``"squat"`` (a fast
jump-like squat), a :class:`PaperReference` / :class:`StepReference` / :class:`SquatReference`
with other numbers, or any callable ``t -> (q_d, qd_d, qdd_d)``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import servo as _servo
from .kernels import closed_loop as K_
from .control.adaptive import HybridFuzzy
from .control.base import PLANTS, Controller, JointSpaceModel
from .control.computed_torque import ComputedTorque
from .control.pd import PDGravity
from .control.riccati import RICCATI_FORMS, as_gain_matrix, solve_riccati
from .errors import InputError, SimulationError
from .model import Robot, load_robot
from .uncertainty import Uncertainty

__all__ = ["track", "Trajectory", "PaperReference", "StepReference", "SquatReference",
           "REFERENCES", "CONTROLLERS", "make_reference"]

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz

CONTROLLERS = ("pd", "computed_torque", "hybrid")
REFERENCES = ("paper", "step", "squat")
METHODS = ("auto", "compiled", "RK45", "DOP853", "Radau", "LSODA", "BDF", "RK23")


# --------------------------------------------------------------------------------------
# references
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PaperReference:
    """q_d,i(t) = amplitude sin(rate t + i phase): the paper's (sin(t/10), cos(t/10)) by default."""

    amplitude: float = 1.0
    rate: float = 0.1
    phase: float = np.pi / 2

    def __call__(self, t: float, m: int = 2):
        arg = self.rate * t + self.phase * np.arange(m)
        A, w = self.amplitude, self.rate
        return A * np.sin(arg), A * w * np.cos(arg), -A * w * w * np.sin(arg)

    def code(self, m: int) -> tuple[int, np.ndarray]:
        return K_.REF_PAPER, np.array([self.amplitude, self.rate, self.phase], dtype=float)


@dataclass(frozen=True)
class StepReference:
    """A set-point: q_d = ``initial`` before ``t_step`` s and ``target`` after (rad)."""

    target: tuple[float, ...]
    t_step: float = 0.0
    initial: tuple[float, ...] | None = None

    def _arrays(self, m):
        tg = np.asarray(self.target, dtype=float)
        tg = np.full(m, float(tg)) if tg.ndim == 0 else tg
        ini = tg if self.initial is None else np.asarray(self.initial, dtype=float)
        ini = np.full(m, float(ini)) if ini.ndim == 0 else ini
        if tg.shape != (m,) or ini.shape != (m,):
            raise InputError(f"step reference: target/initial must have {m} entries")
        return ini, tg

    def __call__(self, t: float, m: int = 2):
        ini, tg = self._arrays(m)
        return (tg if t >= self.t_step else ini).copy(), np.zeros(m), np.zeros(m)

    def code(self, m: int) -> tuple[int, np.ndarray]:
        ini, tg = self._arrays(m)
        return K_.REF_STEP, np.concatenate([[self.t_step], ini, tg])


@dataclass(frozen=True)
class SquatReference:
    """A fast squat: q_d = stand + (crouch - stand) (1 - cos(2 pi t / period)) / 2.

    Down into the crouch and back up every ``period`` seconds, like a jump's push-off.
    Defaults (two joints): stand (1.2, 0) rad, crouch (0.6, 1.2) rad, period 0.8 s.
    """

    stand: tuple[float, ...] | None = None
    crouch: tuple[float, ...] | None = None
    period: float = 0.8

    def _arrays(self, m):
        st = np.r_[1.2, np.zeros(m - 1)] if self.stand is None else np.asarray(self.stand, float)
        if self.crouch is None:
            d = np.array([(-0.6 if i % 2 == 0 else 1.2) for i in range(m)])
            cr = st + d
        else:
            cr = np.asarray(self.crouch, float)
        if st.shape != (m,) or cr.shape != (m,):
            raise InputError(f"squat reference: stand/crouch must have {m} entries")
        if not self.period > 0:
            raise InputError(f"squat reference period = {self.period!r}: must be > 0 s")
        return st, cr

    def __call__(self, t: float, m: int = 2):
        st, cr = self._arrays(m)
        w = 2 * np.pi / self.period
        d = cr - st
        return (st + d * 0.5 * (1 - np.cos(w * t)), d * 0.5 * w * np.sin(w * t),
                d * 0.5 * w * w * np.cos(w * t))

    def code(self, m: int) -> tuple[int, np.ndarray]:
        st, cr = self._arrays(m)
        return K_.REF_SQUAT, np.concatenate([[self.period], st, cr])


_PRESETS = (PaperReference, StepReference, SquatReference)


def make_reference(reference, m: int, q0: np.ndarray | None = None):
    """A reference object from a preset name, a preset object or a callable."""
    if isinstance(reference, str):
        if reference == "paper":
            return PaperReference()
        if reference == "step":
            # a 0.5 rad step of every joint from the initial posture
            base = np.zeros(m) if q0 is None else np.asarray(q0, float)
            return StepReference(target=tuple(base + 0.5), t_step=0.0)
        if reference == "squat":
            return SquatReference()
        raise InputError(f"reference = {reference!r}: must be one of {', '.join(REFERENCES)} "
                         "or a function t -> (q_d, qd_d, qdd_d)")
    if isinstance(reference, _PRESETS) or callable(reference):
        return reference
    raise InputError(f"reference = {reference!r}: must be one of {', '.join(REFERENCES)} or a "
                     "function t -> (q_d, qd_d, qdd_d)")


def _ref_eval(reference, t: float, m: int):
    if isinstance(reference, _PRESETS):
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


# --------------------------------------------------------------------------------------
# the result
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Trajectory:
    """One tracking run, as plain arrays (N samples, m = n-1 joints, R fuzzy rules).

    Attributes
    ----------
    t : (N,) s
    q, qd, qdd : (N, m) rad, rad/s, rad/s^2 — joint angles, rates, accelerations
    q_d, qd_d, qdd_d : (N, m) — the reference
    error, error_rate : (N, m) — e = q - q_d and e'
    tau : (N, m) N m — the torque the servos deliver (after the limits)
    tau_command : (N, m) N m — the controller's command
    saturated : (N, m) bool — command outside the servo limits (all False without limits)
    time_saturated : (m,) s — time each joint spent saturated (on the output grid)
    W : (N, m, R) — adaptive weights (R = 0 for controllers without)
    V : (N,) — x^T P x + Tr(W_tilde^T Gamma W_tilde), nan where W* is not known (it is
        known, W* = 0, for an exact model that never saturates, or given as ``W_star``)
    V_x : (N,) — x^T P x (P of the hybrid design; for computed torque the CARE P of its
        gains and Q; nan for other controllers)
    rho : (N, m) rad/s^2 — the lumped uncertainty of eq. 28 seen by the loop,
        q'' - (qdd_d - K_v e' - K_p e) - a_c (nan for controllers other than CT/hybrid)
    rho_hat : (N, m) rad/s^2 — the compensator's estimate W zeta
    base : (N, 2) — (theta_1, omega_1) of link 1 (constant for the flat plant)
    torque_limit : (m,) N m — stall torques (inf where the robot file gives none)
    within_joint_limits : (N, m) bool — q inside the robot file's joint limits
    controller, plant, case : str
    P : (2m, 2m) or None;  Gamma : (m, m) or None
    info : dict — method, nfev, steps, wall time (s), tolerances, uncertainty
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    qdd_d: np.ndarray
    error: np.ndarray
    error_rate: np.ndarray
    tau: np.ndarray
    tau_command: np.ndarray
    saturated: np.ndarray
    time_saturated: np.ndarray
    W: np.ndarray
    V: np.ndarray
    V_x: np.ndarray
    rho: np.ndarray
    rho_hat: np.ndarray
    base: np.ndarray
    torque_limit: np.ndarray
    within_joint_limits: np.ndarray
    controller: str
    plant: str
    case: str
    P: np.ndarray | None = None
    Gamma: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def rms_error(self, t_from: float = 0.0) -> np.ndarray:
        """RMS of e over [t_from, t_end] (trapezoidal in time), (m,) rad."""
        sel = self.t >= t_from
        t, e = self.t[sel], self.error[sel]
        if t.size < 2:
            return np.abs(e[-1]) if e.size else np.full(self.error.shape[1], np.nan)
        return np.sqrt(_trapezoid(e**2, t, axis=0) / (t[-1] - t[0]))

    def final_error(self) -> np.ndarray:
        """|e| at the last sample, (m,) rad."""
        return np.abs(self.error[-1])

    def max_abs_torque(self) -> np.ndarray:
        """max |tau| (delivered), (m,) N m."""
        return np.abs(self.tau).max(axis=0)

    def time_any_saturated(self) -> float:
        """Time (s) during which at least one joint was saturated (on the output grid)."""
        if len(self.t) < 2:
            return 0.0
        any_sat = self.saturated.any(axis=1).astype(float)
        dt = np.diff(self.t)
        return float(np.sum(0.5 * (any_sat[:-1] + any_sat[1:]) * dt))

    def metrics(self) -> dict:
        """rms_error, final_error, max_abs_torque (per joint, lists); time_saturated (s).

        ``time_saturated`` is the time at least one joint was saturated (a number);
        ``time_saturated_per_joint`` gives it joint by joint.
        """
        return {"rms_error": self.rms_error().tolist(),
                "final_error": self.final_error().tolist(),
                "max_abs_torque": self.max_abs_torque().tolist(),
                "time_saturated": self.time_any_saturated(),
                "time_saturated_per_joint": self.time_saturated.tolist()}


# --------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------

_MAX_DEFAULT_SAMPLES = 10_000_000  # 100 samples/s for up to about 28 hours


def _check_positive(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not np.isfinite(value) or value <= 0:
        raise InputError(f"{name} = {value!r}: must be a finite number > 0")
    return float(value)


def _uncertainty(u) -> Uncertainty:
    if u is None:
        return Uncertainty()
    if isinstance(u, str):
        from .uncertainty import parse_uncertainty
        return parse_uncertainty(u)
    if isinstance(u, Uncertainty):
        return u
    raise InputError(f"uncertainty = {u!r}: must be None, 'default', 'none', a 'key=value,...' "
                     "string or an Uncertainty")


def _build_controller(name, model, Kp, Kv, Q, Gamma, riccati, attenuation, W_max, adapt,
                      compensator_sign) -> Controller:
    m = model.n_joints
    if name == "pd":
        return PDGravity(model=model, Kp=Kp, Kv=Kv)
    if name == "computed_torque":
        return ComputedTorque(model=model, Kp=Kp, Kv=Kv)
    if name == "hybrid":
        Kp_m = as_gain_matrix("Kp", Kp, m)
        Kv_m = as_gain_matrix("Kv", Kv, m)
        sol = solve_riccati(Kp_m, Kv_m, as_gain_matrix("Q", Q, 2 * m), riccati, attenuation)
        return HybridFuzzy(model=model, Kp=Kp_m, Kv=Kv_m, Gamma=Gamma, riccati=sol,
                           W_max=W_max, adapt=adapt, compensator_sign=compensator_sign)
    raise InputError(f"controller = {name!r}: must be one of {', '.join(CONTROLLERS)} or a "
                     "jumpbot.control.Controller object")


def _pack(plant_model, ctrl, ref, m, visc, coul, coul_eps, limits, use_servo, foot_angle):
    n = m + 1
    Kpl, Ipl, gbpl = plant_model.arrays()
    Kmo, Imo, gbmo = ctrl.model.arrays()
    Z = np.zeros((m, m))
    if isinstance(ctrl, HybridFuzzy):
        kind, P, Ginv = K_.HYBRID, ctrl.P, np.linalg.inv(ctrl.Gamma)
        R = ctrl.basis.size
        sc = [foot_angle, coul_eps, ctrl.W_max, ctrl.W_band, ctrl.compensator_sign,
              ctrl.riccati.robust_gain]
        mf = (ctrl.basis.kinds, ctrl.basis.centers, ctrl.basis.slopes)
    else:
        kind = K_.PD if isinstance(ctrl, PDGravity) else K_.COMPUTED_TORQUE
        P, Ginv, R = np.zeros((2 * m, 2 * m)), Z, 0
        sc = [foot_angle, coul_eps, 1.0, 0.0, 1.0, 0.0]
        mf = (np.zeros(1), np.zeros(1), np.ones(1))
    rk, rp = ref.code(m)
    def c(a, dtype=float):  # fresh writable C arrays: one numba signature for every case
        return np.array(a, dtype=dtype, order="C", copy=True)

    mats = tuple(c(a, dtype=float) for a in (Kpl, Kmo, ctrl.Kp, ctrl.Kv, P, Ginv))
    stall = np.where(np.isfinite(limits.stall_torque), limits.stall_torque, 1e300)
    w0 = np.where(np.isfinite(limits.no_load_speed), limits.no_load_speed, 1e300)
    vecs = tuple(c(a, dtype=float) for a in (Ipl, gbpl, Imo, gbmo, visc, coul, stall, w0, rp,
                                             np.array(sc), *mf))
    adapt = int(getattr(ctrl, "adapt", False))
    ints = np.array([n, plant_model.lo, kind, rk, int(use_servo), adapt, R], dtype=np.int64)
    return mats, vecs, ints


def _compiled_ok(ctrl, ref, plant) -> bool:
    return (type(ctrl) in (PDGravity, ComputedTorque, HybridFuzzy)
            and isinstance(ref, _PRESETS) and ctrl.model.plant == plant)


def track(robot: Robot | str, controller: str | Controller = "computed_torque",
          reference="paper", duration: float = 20.0, plant: str = "flat", q0=None, qd0=None,
          Kp=2.0, Kv=1.0, uncertainty=None, t_eval=None, *, base0=(0.0, 0.0),
          foot_angle: float = 0.0, Q=10.0, Gamma=8.0, riccati: str = "care",
          attenuation: float | None = None, W_max: float = 50.0, adapt: bool = True,
          compensator_sign: float = 1.0, servo: bool = False, W_star=None,
          method: str = "auto", rtol: float = 1e-9, atol: float = 1e-11,
          max_steps: int = 2_000_000, case: str | None = None) -> Trajectory:
    """Simulate joint-space tracking control of ``robot`` and return the :class:`Trajectory`.

    Parameters
    ----------
    robot : Robot or str
        The nominal robot (what the controller knows); a built-in name or a file path.
    controller : {"pd", "computed_torque", "hybrid"} or Controller
        A name builds the controller on the nominal model with the gains below; an object
        is used as it is (with its own model, which may differ from the plant).
    reference : {"paper", "step", "squat"}, a preset object or callable t -> (q_d, qd_d, qdd_d)
    duration : float, s (> 0)
    plant : {"flat", "stance", "flight"}
        Flat foot (paper Section 4), pinned foot tip with a passive pivot, or flight.
    q0, qd0 : (m,) rad, rad/s
        Initial joint angles and rates (default: the paper's q(0) = (1, 0, ...), qd(0) = 0).
    Kp, Kv : number, (m,) or (m, m)
        Gains: acceleration gains (1/s^2, 1/s) for computed torque and hybrid, torque gains
        (N m/rad, N m s/rad) for PD. Default: the paper's K_p = 2 I, K_v = I.
    uncertainty : None, Uncertainty, "default", "none" or "key=value,..."
        How the plant differs from ``robot`` (None: exact). See :mod:`jumpbot.uncertainty`.
    t_eval : (N,) s, optional
        Output times in [0, duration], increasing (default: 100 per second).
    base0 : (2,)
        (theta_1, omega_1) at t = 0 for the stance and flight plants.
    foot_angle : float
        theta_1 of the flat plant (0 or pi).
    Q, Gamma, riccati, attenuation, W_max, adapt, compensator_sign
        Hybrid controller: Q of eq. 35 (default 10 I), Gamma (8 I), the Riccati form
        ("care", "hinf", "printed"), rho of the hinf form, the projection radius, adaptation
        on/off, the compensator's sign (+1 derived; -1 for the sign test).
    servo : bool
        Apply the servo limits of the robot file in the plant (see :mod:`jumpbot.servo`).
    W_star : (m, R), optional
        The ideal weights, for V; default 0 when the plant is exact, else unknown (V = nan).
    method : {"auto", "compiled", "DOP853", "RK45", ...}
        "auto": the compiled integrator where possible, else solve_ivp DOP853.
    rtol, atol : float
        Integration tolerances (default 1e-9 and 1e-11).
    case : str, optional
        A name used in messages.

    Raises
    ------
    InputError
        Unknown controller, reference, plant or method; non-positive gains; Q not positive
        definite; duration <= 0; wrong sizes.
    SimulationError
        The integration failed (step-size collapse, non-finite state); ``partial`` holds the
        Trajectory up to the failure and ``t`` the time.
    """
    robot = load_robot(robot)
    if plant not in PLANTS:
        raise InputError(f"plant = {plant!r}: must be one of {', '.join(PLANTS)}")
    if method not in METHODS:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    duration = _check_positive("duration", duration)
    rtol, atol = _check_positive("rtol", rtol), _check_positive("atol", atol)
    nominal = JointSpaceModel(robot, plant, foot_angle)
    m, n = nominal.n_joints, robot.n
    unc = _uncertainty(uncertainty)
    true_robot = unc.apply(robot) if not unc.is_exact else robot
    plant_model = JointSpaceModel(true_robot, plant, foot_angle)
    visc, coul = unc.friction(m)
    limits = _servo.servo_limits(true_robot)

    if isinstance(controller, str):
        if riccati not in RICCATI_FORMS:
            raise InputError(f"riccati = {riccati!r}: must be one of {', '.join(RICCATI_FORMS)}")
        ctrl = _build_controller(controller, nominal, Kp, Kv, Q, Gamma, riccati, attenuation,
                                 W_max, adapt, compensator_sign)
    elif isinstance(controller, Controller):
        ctrl = controller
    else:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(CONTROLLERS)} "
                         "or a jumpbot.control.Controller object")
    if hasattr(ctrl, "model") and ctrl.model.n_joints != m:
        raise InputError(f"controller model has {ctrl.model.n_joints} joints; the robot has {m}")
    ref = make_reference(reference, m, q0)

    q0 = np.r_[1.0, np.zeros(m - 1)] if q0 is None else np.asarray(q0, dtype=float)
    qd0 = np.zeros(m) if qd0 is None else np.asarray(qd0, dtype=float)
    for name, v in (("q0", q0), ("qd0", qd0)):
        if v.shape != (m,) or not np.all(np.isfinite(v)):
            raise InputError(f"{name} = {v.tolist()}: expected {m} finite numbers (one per joint)")
    b0 = np.asarray(base0, dtype=float)
    if b0.shape != (2,) or not np.all(np.isfinite(b0)):
        raise InputError(f"base0 = {base0!r}: expected (theta_1, omega_1), two finite numbers")
    if plant == "flat":
        b0 = np.array([foot_angle, 0.0])

    if t_eval is None:
        samples = int(round(duration * 100)) + 1
        if samples > _MAX_DEFAULT_SAMPLES:
            raise InputError(f"duration = {duration!r} s: the default output grid (100 samples "
                             f"per second) would hold {samples:.3g} samples, more than "
                             f"{_MAX_DEFAULT_SAMPLES:,}; pass a coarser t_eval or a shorter "
                             "duration")
        t_eval = np.linspace(0.0, duration, samples)
    t_eval = np.asarray(t_eval, dtype=float)
    if (t_eval.ndim != 1 or t_eval.size < 2 or not np.all(np.isfinite(t_eval))
            or np.any(np.diff(t_eval) <= 0) or t_eval[0] < 0
            or t_eval[-1] > duration * (1 + 1e-12)):
        raise InputError("t_eval must be >= 2 increasing finite times within [0, duration]")
    if t_eval[0] > 0:
        t_eval = np.r_[0.0, t_eval]

    z0 = ctrl.initial_state()
    y0 = np.concatenate([[b0[0]], q0, [b0[1]], qd0, z0])
    case = case or f"{getattr(ctrl, 'name', type(ctrl).__name__)} on the {plant} plant"
    friction_eps = unc.coulomb_velocity

    if method == "compiled" and not _compiled_ok(ctrl, ref, plant):
        raise InputError("method = 'compiled' needs a built-in controller (pd, computed_torque, "
                         "hybrid) on a model of the same plant and a preset reference")
    use_compiled = method == "compiled" or (method == "auto" and _compiled_ok(ctrl, ref, plant))
    t_start = time.perf_counter()
    status_msg, t_fail = None, None
    if use_compiled:
        mats, vecs, ints = _pack(plant_model, ctrl, ref, m, visc, coul, friction_eps, limits,
                                 servo, foot_angle)
        Y, status, t_last, n_saved, nfev, nacc, nrej = K_.integrate(
            y0, t_eval, rtol, atol, 0.0, int(max_steps), mats, vecs, ints)
        Y = Y[:n_saved]
        T = t_eval[:n_saved]
        aux = K_.aux_series(T, Y, mats, vecs, ints)
        info = {"method": "compiled Dormand-Prince 5(4)", "nfev": int(nfev), "steps": int(nacc),
                "rejected": int(nrej)}
        if status != 0:
            t_fail = float(t_last)
            status_msg = {1: "step size collapsed", 2: "the state became non-finite (NaN/inf)",
                          3: f"more than {max_steps} steps"}[int(status)]
    else:
        rhs, aux_fn = _python_rhs(ctrl, ref, plant_model, m, n, visc, coul, friction_eps,
                                  limits, servo, foot_angle)
        ivp_method = "DOP853" if method == "auto" else method
        T, Y, nfev, nsteps, status_msg, t_fail = _solve_ivp_stepwise(
            rhs, y0, t_eval, ivp_method, rtol, atol, int(max_steps))
        info = {"method": f"scipy solve_ivp {ivp_method}", "nfev": nfev, "steps": nsteps}
        ok = np.all(np.isfinite(Y), axis=1)
        if not ok.all():
            k = int(np.argmin(ok))
            T, Y = T[:k], Y[:k]
            status_msg = status_msg or "the state became non-finite (NaN/inf)"
            t_fail = t_fail if t_fail is not None else float(T[-1]) if T.size else 0.0
        aux = np.array([aux_fn(t, y) for t, y in zip(T, Y)]).reshape(len(T), 5 * m)
    info.update({"wall_time_s": time.perf_counter() - t_start, "rtol": rtol, "atol": atol,
                 "uncertainty": unc.describe(), "servo_limits": bool(servo)})
    traj = _assemble(T, Y, aux, ctrl, ref, robot, limits, unc, m, n, plant, case, info, W_star,
                     Q)
    if status_msg is not None:
        raise SimulationError(f"tracking case {case!r} failed at t = {t_fail:.6g} s: "
                              f"{status_msg}", t=t_fail, partial=traj)
    return traj


def _solve_ivp_stepwise(rhs, y0, t_eval, method, rtol, atol, max_steps):
    """What solve_ivp does (a SciPy OdeSolver stepped, dense output at t_eval), keeping the
    part computed before a failure. Returns (T, Y, nfev, steps, message or None, t_fail)."""
    import scipy.integrate as si

    cls = getattr(si, method)
    T, Y = [float(t_eval[0])], [np.array(y0, dtype=float)]
    k, steps, solver = 1, 0, None
    try:
        solver = cls(rhs, float(t_eval[0]), y0, float(t_eval[-1]), rtol=rtol, atol=atol)
        while solver.status == "running":
            if steps >= max_steps:
                return (np.array(T), np.array(Y), solver.nfev, steps,
                        f"more than {max_steps} steps", float(solver.t))
            t_old = solver.t
            msg = solver.step()
            steps += 1
            if solver.status == "failed":
                return np.array(T), np.array(Y), solver.nfev, steps, msg, float(t_old)
            if not np.all(np.isfinite(solver.y)):
                return (np.array(T), np.array(Y), solver.nfev, steps,
                        "the state became non-finite (NaN/inf)", float(t_old))
            dense = solver.dense_output()
            while k < len(t_eval) and t_eval[k] <= solver.t:
                T.append(float(t_eval[k]))
                Y.append(dense(t_eval[k]))
                k += 1
    except _RhsFailure as exc:
        return np.array(T), np.array(Y), getattr(solver, "nfev", 0), steps, str(exc), exc.t
    return np.array(T), np.array(Y), solver.nfev, steps, None, None


class _RhsFailure(Exception):
    def __init__(self, message, t):
        super().__init__(message)
        self.t = t


def _python_rhs(ctrl, ref, plant_model, m, n, visc, coul, eps, limits, use_servo, foot_angle):
    lo = plant_model.lo

    def parts(t, y):
        if not np.all(np.isfinite(y)):
            raise _RhsFailure("the state became non-finite (NaN/inf)", t)
        s, sd = y[:n].copy(), y[n:2 * n].copy()
        if lo == 1:
            s[0], sd[0] = foot_angle, 0.0
        q, qd = s[1:], sd[1:]
        base = None if lo == 1 else np.array([s[0], sd[0]])
        r = _ref_eval(ref, t, m)
        z = y[2 * n:]
        tau_cmd, zdot = ctrl.output(t, q, qd, r, z, base)
        tau_cmd = np.asarray(tau_cmd, dtype=float).reshape(m)
        if not np.all(np.isfinite(tau_cmd)) or not np.all(np.isfinite(zdot)):
            raise _RhsFailure("the controller returned a non-finite torque or state rate", t)
        tau = limits.apply(tau_cmd, qd) if use_servo else tau_cmd
        tnet = tau - (visc * qd + coul * np.tanh(qd / eps))
        try:
            qdd, a1 = plant_model.accelerations(q, qd, tnet, base)
        except np.linalg.LinAlgError:
            raise _RhsFailure("the mass matrix became singular", t) from None
        return s, sd, q, qd, base, r, z, tau_cmd, tau, qdd, float(a1), zdot

    def rhs(t, y):
        s, sd, q, qd, base, r, z, tau_cmd, tau, qdd, a1, zdot = parts(t, y)
        dy = np.empty_like(y)
        dy[:n] = sd
        dy[n] = a1
        dy[n + 1:2 * n] = qdd
        if lo == 1:
            dy[0] = dy[n] = 0.0
        dy[2 * n:] = np.asarray(zdot, dtype=float).reshape(-1)
        return dy

    def aux(t, y):
        s, sd, q, qd, base, r, z, tau_cmd, tau, qdd, a1, zdot = parts(t, y)
        d = ctrl.diagnostics(t, q, qd, r, z, base)
        return np.concatenate([tau_cmd, tau, qdd, d["rho_hat"], d["a_c"]])

    return rhs, aux


def _assemble(T, Y, aux, ctrl, ref, robot, limits, unc, m, n, plant, case, info, W_star, Q):
    N = T.size
    q, qd = Y[:, 1:n], Y[:, n + 1:2 * n]
    base = np.stack([Y[:, 0], Y[:, n]], axis=1) if N else np.zeros((0, 2))
    refs = [_ref_eval(ref, t, m) for t in T]
    q_d = np.array([r[0] for r in refs]).reshape(N, m)
    qd_d = np.array([r[1] for r in refs]).reshape(N, m)
    qdd_d = np.array([r[2] for r in refs]).reshape(N, m)
    tau_cmd, tau, qdd = aux[:, :m], aux[:, m:2 * m], aux[:, 2 * m:3 * m]
    rho_hat, a_c = aux[:, 3 * m:4 * m], aux[:, 4 * m:5 * m]
    e, ed = q - q_d, qd - qd_d
    if isinstance(ctrl, (ComputedTorque, HybridFuzzy)):
        v = qdd_d - ed @ ctrl.Kv.T - e @ ctrl.Kp.T
        rho = qdd - v - a_c
    else:
        rho = np.full((N, m), np.nan)
    info = dict(info)
    info["servo_limits"] = bool(info.get("servo_limits"))
    sat = limits.saturated(tau_cmd, qd) if info["servo_limits"] else np.zeros((N, m), bool)
    if N >= 2:
        w = np.empty(N)
        dt = np.diff(T)
        w[0], w[-1] = dt[0] / 2, dt[-1] / 2
        w[1:-1] = (dt[:-1] + dt[1:]) / 2
        time_sat = (sat * w[:, None]).sum(axis=0)
    else:
        time_sat = np.zeros(m)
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
    lo_lim = np.asarray(robot.joint_lower)
    hi_lim = np.asarray(robot.joint_upper)
    return Trajectory(
        t=T, q=q, qd=qd, qdd=qdd, q_d=q_d, qd_d=qd_d, qdd_d=qdd_d, error=e, error_rate=ed,
        tau=tau, tau_command=tau_cmd, saturated=sat, time_saturated=time_sat, W=Wt, V=V,
        V_x=V_x, rho=rho, rho_hat=rho_hat, base=base, torque_limit=limits.stall_torque.copy(),
        within_joint_limits=(q >= lo_lim) & (q <= hi_lim),
        controller=getattr(ctrl, "name", type(ctrl).__name__), plant=plant, case=case,
        P=P, Gamma=Gamma, info=info)


"""Jump plans: :func:`plan` solves the collocation problem; :class:`Plan` holds the answer.

A :class:`Plan` carries the phase durations, the joint trajectories at the collocation
points, the torques, and the predictions (apex, jump height, distance, flight time,
landing impulse, servo work), besides the bound no plan can beat: the work the servos can
deliver in the push-off time along their torque-speed line (each servo's largest power
on the line tau = stall (1 - omega / w0) is stall w0 / 4, at half the no-load speed).
:meth:`Plan.to_program` turns it into a jump program of tabulated references (one per
stage, with the plan's torque as their feed-forward) that :func:`jumpbot.jump` tracks with
any built-in controller: computed torque on the robot's own model (the default; on an exact
model it applies the plan's torque wherever the state is on the plan), or PD about the
feed-forward torque.
:meth:`Plan.replay` runs it and :meth:`Plan.compare` sets the replay beside the plan.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from ..model import Robot
from ..robot_files import load_robot
from ..options import Ground
from ..servo import servo_limits
from . import collocation as _col
from .collocation import OBJECTIVES, PlanSolver, Target

__all__ = ["Plan", "plan", "Target", "PlanSolver", "OBJECTIVES", "InfeasibleTarget",
           "MAX_PLAN_LINKS"]

MAX_PLAN_LINKS = 5
"""The most links :func:`plan` takes: the collocation problem's size and Ipopt's time grow
fast with the link count (79 s of CPU and 1.9 GB at 5 links; at 6, 3 GB before Ipopt's first
iteration; docs/limits.md)."""


class InfeasibleTarget(InputError):
    """The target cannot be reached; ``best`` is the best reachable value (m) and
    ``best_plan`` the plan that reaches it."""

    def __init__(self, message, best=None, best_plan=None):
        super().__init__(message)
        self.best = best
        self.best_plan = best_plan


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned jump (SI units, radians; s = (theta_1, q_1..q_m) as in :mod:`jumpbot.state`).

    Attributes
    ----------
    robot : Robot
    objective : "height", "distance" or "soft"
    durations : dict phase -> s (flat, stance, flight)
    t : (K,) s, every collocation point (nodes and midpoints) of the three phases in order
        (the phase boundaries appear twice, once per phase)
    phase : (K,) phase name of each point
    s, sd : (K, n) rad, rad/s; q = s[:, 1:], qd = sd[:, 1:]
    tau : (K, m) N m, the planned joint torques
    sdd : (K, n) rad/s^2, the accelerations the dynamics give at each point
    ground_force : (K, 2) N (zero in flight); ground_torque : (K,) N m
    apex : m, COM apex height above the ground; jump_height : m, the COM's rise in flight
    liftoff_com, liftoff_com_vel : (2,) m, m/s (relative to the start foot tip)
    flight_time : s, lift-off to the end of the plan (``flight_ends``: apex or touchdown)
    distance : m or None, foot-tip travel to touchdown toward the toe (-x: the foot lies
        flat at theta_1 = 0 with its tip at the origin); landing_impulse : (2,) N s or None
    landing_joint_impulses : (m, 2) N s or None: row j the touchdown impulse link j exerts
        on link j + 1 through joint j (world frame, as :mod:`jumpbot.impact_map` reports)
    effort : N^2 m^2 s; servo_work : J (the servos' work in the push-off)
    work_bound : J, sum_i stall_i w0_i / 4 times the push-off time
    apex_bound : m, the start COM height plus work_bound / (m g)
    solver : dict (status, iterations, solve time, objective, max violation, sizes)
    settings : dict (mu, margin, targets, mesh ...)
    """

    robot: Robot
    objective: str
    durations: dict
    t: np.ndarray
    phase: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    tau: np.ndarray
    sdd: np.ndarray
    ground_force: np.ndarray
    ground_torque: np.ndarray
    apex: float
    jump_height: float
    liftoff_com: np.ndarray
    liftoff_com_vel: np.ndarray
    flight_time: float
    flight_ends: str
    distance: float | None
    landing_impulse: np.ndarray | None
    landing_joint_impulses: np.ndarray | None
    effort: float
    servo_work: float
    work_bound: float
    apex_bound: float
    start_com_height: float
    solver: dict
    settings: dict
    x: np.ndarray = field(repr=False, default=None)

    # -- derived ------------------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        return self.s[:, 1:]

    @property
    def qd(self) -> np.ndarray:
        return self.sd[:, 1:]

    @property
    def push_time(self) -> float:
        return self.durations["flat"] + self.durations["stance"]

    @property
    def bound_fraction(self) -> float:
        """The COM's rise from the start to the apex over what the work bound allows."""
        return (self.apex - self.start_com_height) / (self.apex_bound - self.start_com_height)

    def dense(self, per_interval: int = 10, phases=_col.PHASES, positions: str = "hermite"):
        """The plan on ``per_interval`` points per collocation interval, through the
        Hermite-Simpson interpolants (cubic state, quadratic torque): (t, phase, s, sd,
        sdd, tau). ``positions="integrated"``: s is instead the integral of the cubic
        velocity (:func:`~jumpbot.planning.collocation.integrated_position`), so that s,
        sd and sdd are one function and its derivatives (what a reference table needs)."""
        if positions not in ("hermite", "integrated"):
            raise InputError(f"positions = {positions!r}: must be 'hermite' or 'integrated'")
        n = self.robot.n
        T, PH, S, SD, SDD, U = [], [], [], [], [], []
        t0 = 0.0
        for p in _col.PHASES:
            idx = np.flatnonzero(self.phase == p)
            x = np.hstack([self.s[idx], self.sd[idx]])
            f = np.hstack([self.sd[idx], self.sdd[idx]])
            u = self.tau[idx]
            N = (len(idx) - 1) // 2
            h = self.durations[p] / N
            if p in phases:
                for k in range(N):
                    a, b, c = 2 * k, 2 * k + 1, 2 * k + 2
                    last = k == N - 1
                    sig = np.linspace(0.0, 1.0, per_interval + 1)
                    sig = sig[:per_interval + (1 if last else 0)]
                    for sg in sig:
                        xx, xd, uu = _col.interpolate(x[a], x[b], x[c], f[a], f[b], f[c], u[a],
                                                      u[b], u[c], h, sg)
                        if positions == "integrated":
                            xx = xx.copy()
                            xx[:n] = _col.integrated_position(x[a, :n], *x[[a, b, c], n:],
                                                              *f[[a, b, c], n:], h, sg)
                        T.append(t0 + (k + sg) * h)
                        PH.append(p)
                        S.append(xx[:n])
                        SD.append(xx[n:])
                        SDD.append(xd[n:])
                        U.append(uu)
            t0 += self.durations[p]
        return (np.array(T), np.array(PH), np.array(S), np.array(SD), np.array(SDD),
                np.array(U))

    def envelope_excess(self, per_interval: int = 10) -> float:
        """The largest excess (N m) of the interpolated torque over the servo envelope of
        :mod:`jumpbot.servo`, at ``per_interval`` points per interval (<= 0: inside)."""
        _, _, _, SD, _, U = self.dense(per_interval)
        lo, hi = servo_limits(self.robot).bounds(SD[:, 1:])
        return float(np.max(np.r_[U.ravel() - hi.ravel(), lo.ravel() - U.ravel()]))

    # -- as a jump program --------------------------------------------------------------
    def to_program(self, per_interval: int = 6, controller=None):
        """A :class:`jumpbot.JumpProgram` that tracks this plan.

        Stages: ``push-off`` (the flat and stance phases as one table, and on into the
        flight's first interval, until lift-off),
        ``flight`` (the planned flight, from the lift-off the simulation finds; until the
        apex for a height plan, the landing otherwise), then capture stages that hold the
        landing posture (toe pointed for a height plan), absorb on the toe and stand
        (:func:`jumpbot.jumps.landing_stages`: from rest after each impact, the centre of
        pressure kept inside the flat foot). The
        tables are the plan's interpolants sampled ``per_interval`` times per interval:
        qd the cubic velocity, qdd its rate (the quadratic through the dynamics'
        accelerations) and q its integral (``dense(positions="integrated")``), so that the
        quintic tables reproduce the interpolant itself at any density; they carry the
        plan's torque as their feed-forward (``tau_ff``), which the ``pd`` law commands in
        place of its gravity compensation. The default controller is the program default
        (computed torque, K_p = 400, K_v = 40, which computes the same torque from the
        model wherever the state is on the plan).
        """
        from ..jumps import TOE_POINT, JumpProgram, Stage, landing_stages
        from ..references import CaptureReference, Switch, TabulatedReference

        m = self.robot.n - 1
        t, ph, S, SD, SDD, U = self.dense(per_interval, positions="integrated")
        # the push-off's table runs on into the planned flight's first interval: the normal
        # force reaches 0 at the planned lift-off only in the limit, and a replay that has
        # not lifted off by the table's end would otherwise meet a reference at rest there
        # (computed torque brakes, the normal force rises again, and it never lifts off)
        fl_idx = np.flatnonzero(ph == "flight")
        push = ph != "flight"
        push[fl_idx[:per_interval + 1]] = True
        push_ref = TabulatedReference(*_split(t[push], S[push][:, 1:], SD[push][:, 1:],
                                              SDD[push][:, 1:], U[push]))
        fl = ph == "flight"
        tf = t[fl] - self.push_time
        flight_ref = TabulatedReference(tf, S[fl, 1:], SD[fl, 1:], SDD[fl, 1:], U[fl])
        q_start = self.s[0, 1:]
        q_end = self.s[-1, 1:]
        kw = {} if controller is None else {"controller": controller}
        if self.flight_ends == "apex":
            q_land = q_end - np.r_[TOE_POINT, np.zeros(m - 1)]
            stages = (Stage(push_ref, Switch("event", event="liftoff"), name="push-off"),
                      Stage(flight_ref, Switch("event", event="apex"), name="flight"),
                      Stage(CaptureReference(tuple(q_land), 0.1),
                            Switch("event", event="landing"), name="fall"))
        else:
            stages = (Stage(push_ref, Switch("event", event="liftoff"), name="push-off"),
                      Stage(flight_ref, Switch("event", event="landing"), name="flight"))
        stages += landing_stages(self.robot, q_start, q_start)
        return JumpProgram(stages, name=f"plan ({self.objective})", **kw)

    def replay(self, duration: float | None = None, controller=None, **jump_kwargs):
        """Run :meth:`to_program` (with ``controller``, default the program's) in
        :func:`jumpbot.jump` (exact model, servo limits on, mu of the plan): the
        :class:`~jumpbot.Trajectory`."""
        from ..jumps import jump
        from ..options import Actuation, Ground
        from ..state import FlatState

        if duration is None:
            duration = float(self.t[-1]) + (0.4 if self.flight_ends == "apex" else 0.3)
        q0 = self.s[0, 1:]
        kw = dict(ground=Ground(mu=self.settings["mu"]), actuation=Actuation(servo=True),
                  start=FlatState(q0, np.zeros(q0.shape[0])))
        kw.update(jump_kwargs)
        return jump(self.robot, self.to_program(controller=controller), duration, **kw)

    def compare(self, traj) -> dict:
        """Planned against replayed: apex, jump height, lift-off time, distance and the
        joint angles at touchdown; relative errors where a planned value is not zero."""
        ev = traj.events
        lift = next((e for e in ev if e.kind == "liftoff"), None)
        fl = traj.phase == "flight"
        rep = {"apex": float(np.max(traj.com_pos[fl, 1])) if fl.any() else None,
               "liftoff_time": None if lift is None else lift.t}
        if lift is not None:
            i = int(np.searchsorted(traj.t, lift.t))
            rep["jump_height"] = rep["apex"] - float(traj.com_pos[i, 1])
        td = next((e for e in ev if e.kind == "touchdown" and lift is not None
                   and e.t > lift.t), None)
        if td is not None:
            i = int(np.searchsorted(traj.t, td.t))
            rep["distance"] = -float(traj.foot_pos[i, 0] - traj.foot_pos[0, 0])  # toward -x
            rep["touchdown_q"] = traj.q[i].tolist()
            rep["flight_time"] = td.t - lift.t
            rep["landing_impulse"] = [td.data.get("impulse_x"), td.data.get("impulse_y")]
        planned = {"apex": self.apex, "jump_height": self.jump_height,
                   "liftoff_time": self.push_time, "distance": self.distance,
                   "touchdown_q": None if self.flight_ends == "apex" else self.s[-1, 1:].tolist(),
                   "flight_time": self.flight_time if self.flight_ends != "apex" else None}
        err = {}
        for k in ("apex", "jump_height", "distance", "liftoff_time", "flight_time"):
            a, b = rep.get(k), planned.get(k)
            if a is not None and b is not None and b != 0:
                err[k] = (a - b) / abs(b)
        if rep.get("touchdown_q") is not None and planned["touchdown_q"] is not None:
            err["touchdown_q_max_abs"] = float(np.max(np.abs(np.subtract(rep["touchdown_q"],
                                                                         planned["touchdown_q"]))))
        return {"planned": planned, "replayed": rep, "relative_error": err,
                "status": traj.status}

    def summary(self) -> dict:
        """The plan's numbers as plain data (what ``jumpbot plan`` writes in plan.json)."""
        return {"robot": self.robot.name, "objective": self.objective,
                "durations_s": dict(self.durations), "push_time_s": self.push_time,
                "apex_m": self.apex, "jump_height_m": self.jump_height,
                "start_com_height_m": self.start_com_height,
                "liftoff_com_m": self.liftoff_com.tolist(),
                "liftoff_com_vel_m_s": self.liftoff_com_vel.tolist(),
                "flight_time_s": self.flight_time, "flight_ends": self.flight_ends,
                "distance_m": self.distance,
                "landing_impulse_N_s": None if self.landing_impulse is None
                else self.landing_impulse.tolist(),
                "landing_joint_impulses_N_s": None if self.landing_joint_impulses is None
                else self.landing_joint_impulses.tolist(),
                "effort_N2m2s": self.effort, "servo_work_J": self.servo_work,
                "work_bound_J": self.work_bound, "apex_bound_m": self.apex_bound,
                "bound_fraction": self.bound_fraction,
                "start_q_rad": self.s[0, 1:].tolist(), "end_q_rad": self.s[-1, 1:].tolist(),
                "solver": {k: v for k, v in self.solver.items() if not k.startswith("lam")},
                "settings": self.settings}

    def plot(self, replayed=None, which=None):
        """The figures ``jumpbot plan`` writes, for a notebook: motion, torques, replay.

        Parameters
        ----------
        replayed : Trajectory, optional
            The plan's replay (:meth:`replay`), drawn over the plan in ``replay.png``;
            None draws the plan alone (no simulation is run here).
        which : str or list of str, optional
            ``"motion"``, ``"torques"``, ``"replay"`` (with or without ``.png``); None: all.

        Returns
        -------
        jumpbot.viz.figures.Figures
            ``{file name: matplotlib Figure}`` (a dict; a notebook shows every figure),
            built by the functions of :mod:`jumpbot.viz.plan_plots` that write the CLI's
            PNG files.
        """
        from ..viz.plan_plots import figures

        return figures(self, replayed, which)


SPLIT = 1e-7
"""s: where two phases meet (a time the table holds twice) the second sample is put this
much later. At lift-off the planned torque, and so the reference's acceleration, jumps: the
quintic between the two samples makes that jump within SPLIT, so the replay lifts off at
the planned instant (with one of the two samples dropped the acceleration would ramp over a
whole sample interval and the replay lift off late). The second sample's angles and rates
are carried on from the first's over SPLIT (the two phases' agree only to the solver's
tolerance, and a difference e over SPLIT would ask for an acceleration of order
e / SPLIT^2)."""


def _split(t, q, qd, qdd, tau):
    """(t, q, qd, qdd, tau) with every repeated time moved SPLIT later, its angles and rates
    continued from the sample before (the mean of the two accelerations over SPLIT); a
    repeated sample whose accelerations agree with the one before is dropped instead (where
    the flat foot rolls onto its tip, the torque continuous: a split there would put the
    roll's event inside the SPLIT, its sample showing the centre of pressure past the tip)."""
    t, q, qd, qdd, tau = (np.array(a, dtype=float) for a in (t, q, qd, qdd, tau))
    rep = np.flatnonzero(np.diff(t) <= 1e-12)
    same = np.all(np.abs(qdd[rep + 1] - qdd[rep]) <= 1e-6 * (1.0 + np.abs(qdd[rep])), axis=1)
    keep = np.ones(t.size, dtype=bool)
    keep[rep[same] + 1] = False         # the flat foot's roll: the accelerations agree
    for i in rep[~same]:
        a = 0.5 * (qdd[i] + qdd[i + 1])
        t[i + 1] = t[i] + SPLIT
        q[i + 1] = q[i] + SPLIT * qd[i] + 0.5 * SPLIT**2 * a
        qd[i + 1] = qd[i] + SPLIT * a
    return t[keep], q[keep], qd[keep], qdd[keep], tau[keep]


def _make_plan(prob, x, info, robot: Robot) -> Plan:
    out = dict(zip(prob.names, (np.array(v, float) for v in prob.unpack(x)), strict=True))
    P = _col.phase_functions(robot)
    T, PH, S, SD, U, SDD, F, TG = [], [], [], [], [], [], [], []
    t0 = 0.0
    dur = {}
    for p in _col.PHASES:
        Tp = float(out[f"T_{p}"].ravel()[0])
        dur[p] = Tp
        Sp, SDp, Up = out[f"s_{p}"], out[f"sd_{p}"], out[f"tau_{p}"]
        K = Sp.shape[1]
        T.append(t0 + np.linspace(0.0, Tp, K))
        PH += [p] * K
        for j in range(K):
            if p == "flight":
                sdd = np.array(P.flight(Sp[:, j], SDp[:, j], Up[:, j])).ravel()
                f, tg = np.zeros(2), 0.0
            else:
                r = getattr(P, p)(Sp[:, j], SDp[:, j], Up[:, j])
                sdd, f, tg = (np.array(v).ravel() for v in r)
                tg = float(tg[0])
            SDD.append(sdd)
            F.append(f)
            TG.append(tg)
        S.append(Sp.T)
        SD.append(SDp.T)
        U.append(Up.T)
        t0 += Tp
    lim = servo_limits(robot)
    pmax = np.where(np.isfinite(lim.stall_torque * lim.no_load_speed),
                    lim.stall_torque * lim.no_load_speed / 4.0, np.inf)
    push = dur["flat"] + dur["stance"]
    wb = float(np.sum(pmax)) * push
    s0 = np.vstack(S)[0]
    from ..kinematics import com_position
    from ..state import s_to_theta
    y0 = float(com_position(robot, s_to_theta(s0))[1])
    mg = robot.total_mass * robot.gravity
    flight_ends = prob.settings["flight_end"]
    return Plan(
        robot=robot, objective=prob.objective, durations=dur, t=np.concatenate(T),
        phase=np.array(PH), s=np.vstack(S), sd=np.vstack(SD), tau=np.vstack(U),
        sdd=np.array(SDD), ground_force=np.array(F), ground_torque=np.array(TG),
        apex=float(out["apex"].ravel()[0]), jump_height=float(out["jump_height"].ravel()[0]),
        liftoff_com=out["liftoff_com"].ravel(), liftoff_com_vel=out["liftoff_com_vel"].ravel(),
        flight_time=dur["flight"], flight_ends=flight_ends,
        distance=float(out["distance"].ravel()[0]) if "distance" in out else None,
        landing_impulse=out["impulse"].ravel() if "impulse" in out else None,
        landing_joint_impulses=out["joint_impulses"].T.copy() if "joint_impulses" in out
        else None,
        effort=float(out["effort"].ravel()[0]), servo_work=float(out["work"].ravel()[0]),
        work_bound=wb, apex_bound=y0 + wb / mg, start_com_height=y0,
        solver={k: v for k, v in info.items()},
        settings={**prob.settings, "mesh": [prob.mesh.flat, prob.mesh.stance, prob.mesh.flight]},
        x=x)


def plan(robot: Robot | str = "paper", target: Target | str = "height", *, q_start=None,
         q_land=None, margin: float = 0.0, ground: Ground | None = None,
         solver: PlanSolver | None = None) -> Plan:
    """Plan a jump of ``robot`` within its servo limits (Hermite-Simpson collocation, Ipopt).

    Parameters
    ----------
    robot : Robot or str (a built-in name or a robot file)
    target : Target or str
        What the jump must do (:class:`~jumpbot.planning.Target`: the objective, apex and
        distance targets, weights, the landing's capture point); a string is the objective
        alone, ``"height"`` (default), ``"distance"``, ``"soft"`` (needs an apex: use a
        Target) or ``"weighted"`` (needs weights).
    q_start : (m,) rad or None
        The start posture (at rest, foot flat); None: free.
    q_land : (m,) rad or None
        The joint angles at touchdown of a distance plan or a landing height plan
        (``target.land_capture``); default the start posture. Soft and weighted plans land
        free.
    margin : float in [0, 0.5)
        Fraction of the servo envelope kept in reserve for the tracking controller.
    ground : Ground, optional
        Its friction coefficient ``mu`` (default :data:`jumpbot.options.DEFAULT_MU`). The
        planner needs mu > 0 (a whole jump takes mu >= 0, or None: unlimited): its contact
        forces and landing impulse keep strictly inside the cone, (1 - friction_margin) mu
        (:class:`~jumpbot.planning.Transcription`). It plans the sticking touchdown with
        restitution 0 only (another ``restitution`` or ``contact`` is refused).
    solver : PlanSolver, optional
        The mesh, the warm start (a plan of a robot with as many links), Ipopt's iteration
        cap and tolerance, and the progress lines (default :class:`PlanSolver`'s: the
        default mesh, 3000 iterations, tol 1e-8, a line per iteration on stderr).

    Raises
    ------
    InputError
        Bad arguments (one line naming the field).
    InfeasibleTarget
        A target ``apex`` or ``distance`` the robot cannot reach; the message and the
        ``best`` attribute give the best reachable value.
    """
    robot = load_robot(robot)
    if robot.n > MAX_PLAN_LINKS:
        raise InputError(f"robot {robot.name!r}: {robot.n} links, more than the "
                         f"{MAX_PLAN_LINKS} the planner solves in reasonable time and memory "
                         "(jumpbot.planning.plan.MAX_PLAN_LINKS; see docs/limits.md)")
    target = Target(target) if isinstance(target, str) or target is None else target
    if not isinstance(target, Target):
        raise InputError(f"target = {target!r}: must be a jumpbot.planning.Target or an "
                         f"objective ({', '.join(OBJECTIVES)})")
    ground = Ground() if ground is None else ground
    solver = PlanSolver() if solver is None else solver
    if not isinstance(solver, PlanSolver):
        raise InputError(f"solver = {solver!r}: must be a jumpbot.planning.PlanSolver")
    objective = target.objective
    if robot.n < 2:
        raise InputError(f"robot {robot.name!r}: one link; a jump plan needs n >= 2 links")
    if robot.has_com_offset:
        raise InputError(f"robot {robot.name!r}: off-line centres of mass (com_offset != 0) "
                         "are not planned (the whole-jump simulator does not replay them)")
    if robot.stance_pivot != "passive":
        raise InputError(f"robot {robot.name!r}: stance_pivot = {robot.stance_pivot!r}; the "
                         "planner models a passive foot-tip pivot")
    lim = servo_limits(robot)
    if not np.all(np.isfinite(lim.stall_torque)):
        k = int(np.flatnonzero(~np.isfinite(lim.stall_torque))[0])
        raise InputError(f"robot {robot.name!r}: joint {k + 1} ({robot.joints[k].name}) has no "
                         "actuator (stall_torque, no_load_speed): a jump plan needs servo "
                         "limits on every joint")
    _col.ground_mu(ground)
    if not isinstance(margin, (int, float)) or not 0.0 <= margin < 0.5:
        raise InputError(f"margin = {margin!r}: must be a number in [0, 0.5)")
    m = robot.n - 1
    lo, hi = robot.joint_lower, robot.joint_upper
    for name, q in (("q_start", q_start), ("q_land", q_land)):
        if q is not None:
            a = np.asarray(q, dtype=float)
            if a.shape != (m,) or not np.all(np.isfinite(a)) or np.any(a < lo) or np.any(a > hi):
                raise InputError(f"{name} = {np.asarray(q).tolist()}: expected {m} finite joint "
                                 f"angles within the joint limits {lo.tolist()} .. "
                                 f"{hi.tolist()} rad")
    q_start = None if q_start is None else np.asarray(q_start, dtype=float)
    q_land = None if q_land is None else np.asarray(q_land, dtype=float)
    warm = solver.warm
    if warm is not None and (not isinstance(warm, Plan) or warm.robot.n != robot.n):
        raise InputError("warm: must be a Plan of a robot with the same number of links")
    if q_land is None and (objective == "distance"
                           or (objective == "height" and target.land_capture is not None)):
        q_land = "start"
    prob = _col.build(robot, target, solver, ground, q_start=q_start, q_land=q_land,
                      margin=float(margin))
    x, info = _col.solve(prob, solver, label=f"plan {objective}")
    if not info["success"] or info["max_violation"] > 1e-6:
        goal = target.apex if objective == "height" else target.distance
        if goal is not None or objective == "soft":
            raise _infeasible(robot, target, ground, solver, q_start, margin, info)
        raise InputError(f"jump plan of {robot.name!r} ({objective}): Ipopt did not converge "
                         f"({info['status']}, {info['iterations']} iterations, constraint "
                         f"violation {info['max_violation']:.2g}); try another mesh or q_start")
    return _make_plan(prob, x, info, robot)


def _infeasible(robot, target, ground, solver, q_start, margin, info):
    """The best reachable value of the quantity a target asked for, as an InfeasibleTarget
    (solved on the same mesh, from the first guess, at the default iteration cap).

    For an apex the best is the highest the COM can get at the top of a flight, whatever the
    rise: a robot that stretches up onto its toe and barely leaves the ground can top the
    highest jump's apex, so the message says how the best apex is reached and gives the
    highest jump's apex (the height objective's plan, solved too) beside it."""
    fresh = PlanSolver(mesh=solver.mesh, progress=solver.progress)
    objective, apex, distance = target.objective, target.apex, target.distance
    if objective == "height" or (objective == "soft" and distance is None):
        prob = _col.build(robot, Target("height"), fresh, ground, q_start=q_start,
                          margin=float(margin),
                          transcription=replace(_col.TRANSCRIPTION, measure="apex"))
        x, inf2 = _col.solve(prob, fresh, label="plan best apex")
        best = _make_plan(prob, x, inf2, robot)
        what, asked, value = "apex", apex, best.apex
        how = (f" (the COM's height at the top of the flight: it lifts off at "
               f"{best.liftoff_com[1]:.4g} m and rises {1e3 * best.jump_height:.3g} mm)")
        try:
            high = plan(robot, "height", q_start=q_start, margin=margin, ground=ground,
                        solver=fresh)
            how += (f"; the highest jump (the largest rise in flight: the height objective "
                    f"without an apex) rises {1e3 * high.jump_height:.3g} mm, to an apex of "
                    f"{high.apex:.4g} m")
        except InputError as exc:
            how += f"; the highest jump's plan did not converge on this mesh ({exc})"
    else:
        best = plan(robot, Target("distance", land_capture=target.land_capture),
                    q_start=q_start, margin=margin, ground=ground, solver=fresh)
        what, asked, value = "distance", distance, best.distance
        how = ""
    raise InfeasibleTarget(
        f"{what} = {asked:g} m: not reachable by {robot.name!r} within its servo limits "
        f"(Ipopt: {info['status']}); the best reachable {what} is {value:.4g} m{how}",
        best=value, best_plan=best)

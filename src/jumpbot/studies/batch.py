"""Many tracking runs of one scenario in one call, shared among threads.

:func:`track_batch` builds, for every sample, the same closed-loop parameter pack that
:func:`jumpbot.track` builds (:func:`jumpbot.kernels.closed_loop.pack`) and integrates them
with the compiled Dormand-Prince integrator of :mod:`jumpbot.kernels.dopri` (each sample
with its own step-size control and event location), the samples shared among threads: the
compiled solver releases the GIL, so the threads run on separate cores. What comes back is
not a :class:`~jumpbot.sim.trajectory.Trajectory` (assembling one costs a good part of a
short run: energies, ground forces, Lyapunov function) but the arrays the study metrics
read: the output times, joint angles and rates, the reference, the commanded and delivered
torques and the solver's status of every sample.

Why threads and not one ``prange`` kernel over the samples: such a kernel has to take the
closed loop's compiled functions as first-class function values, which numba cannot cache
on disk, so it would compile anew in every process (every Dask worker); the per-sample
solver is cached.

Each run is built by :func:`jumpbot.sim.tracking.closed_loop_setup`, as in
:func:`jumpbot.track` (tests compare the two to 1e-9 on every metric); only built-in
controllers (``ControllerSettings``) with a reference object are accepted, the cases
``track`` runs on its compiled path.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kernels import closed_loop as _loop
from ..kernels import dopri
from ..model import Robot
from ..robot_files import load_robot
from ..options import Actuation, Solver
from ..references import is_compiled, make_reference
from ..sim.tracking import Case, ControllerSettings, Plant, closed_loop_setup
from ..uncertainty import Uncertainty

__all__ = ["TrackRun", "BatchResult", "track_batch", "prepare_run"]


@dataclass(frozen=True)
class TrackRun:
    """One tracking run of a batch: what differs between the samples.

    Attributes
    ----------
    controller : ControllerSettings
        Built-in controller and its gains (on the nominal robot).
    uncertainty : Uncertainty
        How the plant differs from the nominal robot.
    q0, qd0 : (m,) rad, rad/s, optional
        Initial joint angles and rates (default: the paper's q(0) = (1, 0, ...), 0).
    """

    controller: ControllerSettings
    uncertainty: Uncertainty = Uncertainty()
    q0: tuple | None = None
    qd0: tuple | None = None


@dataclass(frozen=True)
class BatchResult:
    """Outputs of :func:`track_batch` for B samples on N output times, m joints.

    Attributes
    ----------
    t : (N,) s
    q, qd : (B, N, m) rad, rad/s  (rows past ``n_saved[b]`` are NaN)
    q_d : (B, N, m) rad, the reference
    tau_command, tau : (B, N, m) N m, commanded and delivered (after the servo limits)
    n_saved : (B,) int, output samples reached
    status : (B,) int, :data:`jumpbot.kernels.dopri.STATUS` codes (0 and 4 are success)
    t_end : (B,) s, where each run stopped
    steps, rejected, nfev : (B,) int
    stall, no_load_speed : (B, m) servo limits of each sample's plant
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_d: np.ndarray
    tau_command: np.ndarray
    tau: np.ndarray
    n_saved: np.ndarray
    status: np.ndarray
    t_end: np.ndarray
    steps: np.ndarray
    rejected: np.ndarray
    nfev: np.ndarray
    stall: np.ndarray
    no_load_speed: np.ndarray

    def message(self, b: int) -> str | None:
        """None when run ``b`` reached its end, else the failure as a sentence."""
        s = int(self.status[b])
        if s in (dopri.OK, dopri.TERMINAL):
            return None
        return f"{dopri.STATUS[s]} at t = {float(self.t_end[b]):.6g} s"


def prepare_run(robot: Robot, run: TrackRun, ref, plant: Plant, servo: bool):
    """(P, y0, servo limits) of one run: what :func:`jumpbot.track` builds for it
    (:func:`jumpbot.sim.tracking.closed_loop_setup`, shared with ``track``)."""
    if not isinstance(run.controller, ControllerSettings):
        raise InputError(f"controller = {run.controller!r}: a batch takes ControllerSettings")
    actuation = Actuation(servo=servo, joint_stops=False, uncertainty=run.uncertainty)
    loop = closed_loop_setup(robot, run.controller, None, plant, actuation,
                             Case(run.q0, run.qd0), ref=ref)
    if loop.controller.compiled_law() is None:
        raise InputError(f"controller {run.controller.name!r} has no compiled law")
    return loop.compiled_pack(), loop.y0, loop.limits


def _one(P, y0, t_eval, solver, dense_output=False):
    """Integrate one pack (the compiled solver releases the GIL) and its output series."""
    (Y, n_saved, status, t_last, _, ev_t, ev_i, _, _, n_ev, nfev, nacc,
     nrej) = _loop.solve(P, y0, t_eval, solver.rtol, solver.atol, solver.max_steps,
                         solver.max_events, dense_output)
    aux = _loop.aux_series(t_eval[:n_saved], Y[:n_saved], P, ev_t[:n_ev], ev_i[:n_ev])
    return Y, int(n_saved), int(status), float(t_last), aux, (int(nfev), int(nacc), int(nrej))


def track_batch(robot: Robot | str, runs, reference="paper", duration: float = 20.0,
                plant: str | Plant = "flat", *, servo: bool = False,
                solver: Solver | None = None, threads: int = 1) -> BatchResult:
    """Integrate many tracking runs of one scenario in one compiled, threaded call.

    Parameters
    ----------
    robot : Robot or str
        The nominal robot (what every controller knows).
    runs : sequence of TrackRun
        What differs per sample: controller settings (gains), uncertainty, initial state.
    reference, duration, plant, solver
        As in :func:`jumpbot.track`, the same for every sample (``solver.method`` must be
        "auto" or "compiled"; ``solver.dense_output`` None means False, as in ``track``).
    servo : bool
        The servo limits in every sample's plant (``Actuation.servo``; the joint stops are
        off and each run's uncertainty is its own).
    threads : int
        Threads sharing the samples (the compiled integrator releases the GIL, so each
        thread runs on its own core).

    Returns
    -------
    BatchResult
        Every sample's output series, status and step counts. A sample whose integration
        failed (step size collapsed, step cap) has ``status`` not in (0, 4); its series
        stop at ``n_saved``. Packing errors (bad gains for one sample) raise InputError.
    """
    robot = load_robot(robot)
    plant = Plant(plant) if isinstance(plant, str) else plant
    solver = Solver() if solver is None else solver
    if solver.method not in ("auto", "compiled"):
        raise InputError(f"method = {solver.method!r}: a batch runs on the compiled path only")
    m = robot.n - 1
    ref = make_reference(reference, m, None)
    if not is_compiled(ref):
        raise InputError("a batch needs a reference object (not a Python function)")
    t_eval = solver.output_times(float(duration), 100)
    runs = list(runs)
    B, N, n = len(runs), t_eval.size, robot.n
    packs = [prepare_run(robot, r, ref, plant, servo) for r in runs]
    work = lambda p: _one(p[0], p[1], t_eval, solver, solver.dense(False))  # noqa: E731
    threads = max(1, min(int(threads), B))
    if threads == 1:
        outs = [work(p) for p in packs]
    else:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            outs = list(pool.map(work, packs))
    q, qd, q_d, tau_c, tau = (np.full((B, N, m), np.nan) for _ in range(5))
    for b, (Y, ns, _, _, aux, _) in enumerate(outs):
        q[b, :ns], qd[b, :ns] = Y[:ns, 1:n], Y[:ns, n + 1:2 * n]
        tau_c[b, :ns], tau[b, :ns], q_d[b, :ns] = aux.tau_command, aux.tau, aux.q_d
    stats = np.array([o[5] for o in outs], dtype=np.int64).reshape(B, 3)
    return BatchResult(
        t=t_eval, q=q, qd=qd, q_d=q_d, tau_command=tau_c, tau=tau,
        n_saved=np.array([o[1] for o in outs], dtype=np.int64),
        status=np.array([o[2] for o in outs], dtype=np.int64),
        t_end=np.array([o[3] for o in outs], dtype=float),
        nfev=stats[:, 0], steps=stats[:, 1], rejected=stats[:, 2],
        stall=np.array([p[2].stall_torque for p in packs]).reshape(B, m),
        no_load_speed=np.array([p[2].no_load_speed for p in packs]).reshape(B, m))

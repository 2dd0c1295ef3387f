"""paper.md Section 4 reproduced: the four tracking runs, their figures, metrics and a report.

Cases (flat-foot plant, q_d = (sin(t/10), cos(t/10)), q(0) = (1, 0), q'(0) = 0, K_p = 2 I,
K_v = I, Q = 10 I, Gamma = 8 I, servo limits of the MG995 applied in the plant):

- ``ct_exact``          computed torque, controller model = plant            (Fig. 2)
- ``ct_uncertain``      computed torque, plant = the model + uncertainty      (Fig. 3)
- ``hybrid_uncertain``  computed torque + adaptive fuzzy compensator         (Fig. 4)
- Fig. 5: the torques of ``hybrid_uncertain`` against the servo limits; the fourth run,
  ``hybrid_unlimited``, is the same controller without the limits, to show whether they bind.

:func:`run_paper_case` runs the cases and returns a :class:`PaperCaseResult` (metrics,
trajectories, the paper's claims checked); it writes nothing.
:func:`jumpbot.viz.paper_report.write_paper_case` writes it into a folder through
:class:`jumpbot.outputs.OutputFolder` (built aside, swapped in, with ``manifest.json``):
``fig2_ct_exact``, ``fig3_ct_uncertain``, ``fig4_hybrid_uncertain``, ``fig5_torques``,
``fig_errors`` (the three tracking errors on a log scale) and ``fig_sweep`` (RMS error
against the size of the uncertainty), each as PNG and SVG; ``metrics.json``;
``report.html`` (self-contained: images embedded as base64).

``metrics.json`` = {"P": 4x4, "torque_limit": N m, "cases": {"ct_exact": C, "ct_uncertain": C,
"hybrid_uncertain": C, ...}} with C = {"rms_error": [per joint, rad], "final_error": [rad],
"max_abs_torque": [N m], "time_saturated": s, "time_saturated_per_joint": [s], ...}; further
keys are extras. ``servo_limits_bind`` says whether the servo limits changed the hybrid run;
when they do not, ``hybrid_unlimited`` is the same run as ``hybrid_uncertain`` and is not
listed under ``cases`` (``notes`` says so).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .control.riccati import solve_riccati
from .errors import InputError, SimulationError
from .model import Robot, load_robot
from .servo import servo_limits
from .sim.tracking import ControllerSettings, track
from .sim.trajectory import Trajectory
from .uncertainty import DEFAULT_UNCERTAINTY, Uncertainty, parse_uncertainty

__all__ = ["run_paper_case", "PaperCaseResult", "PRINTED_P", "CASES", "analytic_error"]

PRINTED_P = np.array([[12.2396, 0.0, 1.7417, 0.0],
                      [0.0, 12.2396, 0.0, 1.7417],
                      [1.7417, 0.0, 2.8057, 0.0],
                      [0.0, 1.7417, 0.0, 2.8057]])
"""P as printed in paper.md Section 4."""

CASES = ("ct_exact", "ct_uncertain", "hybrid_uncertain", "hybrid_unlimited")
SWEEP = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0)
KP, KV, Q, GAMMA = 2.0, 1.0, 10.0, 8.0
JOINT_NAMES = ("ankle", "knee")


@dataclass(frozen=True)
class PaperCaseResult:
    """What :func:`run_paper_case` found (nothing is written; see
    :func:`jumpbot.viz.paper_report.write_paper_case`).

    Attributes
    ----------
    robot : Robot
    duration : float, s per run
    uncertainty : Uncertainty
    metrics : dict
        The content of ``metrics.json``.
    trajectories : dict of str -> Trajectory
        Every run, ``hybrid_unlimited`` included.
    claims : list of (claim, result, met, verdict)
        The paper's claims beside the results.
    printed_riccati : str
        What the printed (plus-sign) Riccati equation gives.
    options : dict
        The options of the run.
    """

    robot: Robot
    duration: float
    uncertainty: Uncertainty
    metrics: dict
    trajectories: dict
    claims: list = field(default_factory=list)
    printed_riccati: str = ""
    options: dict = field(default_factory=dict)

    @property
    def sweep(self) -> list:
        """The rows of the sweep over the size of the uncertainty (empty without it)."""
        return self.metrics.get("sweep", [])


def analytic_error(t, e0, ed0, Kp=KP, Kv=KV) -> np.ndarray:
    """Solution e(t) (N, m) of e'' + K_v e' + K_p e = 0 (eq. 27) with diagonal scalar gains."""
    A = np.array([[0.0, 1.0], [-Kp, -Kv]])
    out = np.empty((len(t), len(e0)))
    for i, tt in enumerate(t):
        E = scipy.linalg.expm(A * tt)
        out[i] = E[0, 0] * np.asarray(e0) + E[0, 1] * np.asarray(ed0)
    return out


def _log(msg: str, progress) -> None:
    if progress:
        print(f"[jumpbot paper] {msg}", file=sys.stderr, flush=True)


def _run(robot, controller, duration, unc, servo, case, progress):
    """One tracking run of the paper's setup (the only call of ``track`` in this module)."""
    t0 = time.perf_counter()
    try:
        settings = ControllerSettings(controller, Kp=KP, Kv=KV, Q=Q, Gamma=GAMMA)
        tr = track(robot, settings, "paper", duration, "flat", q0=[1.0, 0.0], qd0=[0.0, 0.0],
                   uncertainty=unc, servo=servo, case=case)
    except SimulationError as exc:
        _log(f"{case}: FAILED: {exc}", progress)
        raise
    _log(f"{case}: done in {time.perf_counter() - t0:.2f} s "
         f"(RMS error {np.round(tr.rms_error(), 4).tolist()} rad)", progress)
    return tr


def run_paper_case(robot: Robot | str = "paper", *, duration: float = 20.0,
                   uncertainty: Uncertainty | str | None = None,
                   progress: bool = True, sweep: bool = True) -> PaperCaseResult:
    """Run Section 4's cases and return their metrics and trajectories (it writes nothing).

    Write the result with :func:`jumpbot.viz.paper_report.write_paper_case`.

    Parameters
    ----------
    robot : the nominal robot (default: the paper's three-link hopper)
    duration : s, > 0 (the paper does not say; 20 s by default)
    uncertainty : default :data:`~jumpbot.uncertainty.DEFAULT_UNCERTAINTY`
    progress : print one line per step on stderr
    sweep : also run computed torque and hybrid at several sizes of the uncertainty
    """
    robot = load_robot(robot)
    if robot.n != 3:
        raise InputError(f"robot {robot.name!r} has {robot.n} links: paper Section 4 is a "
                         "three-link (two-joint) robot")
    if isinstance(duration, bool) or not (isinstance(duration, (int, float, np.integer,
                                                                 np.floating))
                                          and np.isfinite(duration) and duration > 0):
        raise InputError(f"duration = {duration!r}: must be > 0 s")
    unc = DEFAULT_UNCERTAINTY if uncertainty is None else (
        parse_uncertainty(uncertainty) if isinstance(uncertainty, str) else uncertainty)
    duration = float(duration)
    _log(f"robot {robot.name}, {duration:g} s per run", progress)
    _log(f"uncertainty: {unc.describe()}", progress)

    sol = solve_riccati(np.diag([KP, KP]), np.diag([KV, KV]), Q)
    P = sol.P
    try:
        solve_riccati(np.diag([KP, KP]), np.diag([KV, KV]), Q, "printed")
        printed_msg = "the printed plus-sign form unexpectedly has a solution"
    except InputError as exc:
        printed_msg = str(exc)
    _log(f"P from the standard Riccati equation; max |P - printed P| = "
         f"{np.abs(P - PRINTED_P).max():.2e}", progress)

    trs: dict[str, Trajectory] = {}
    trs["ct_exact"] = _run(robot, "computed_torque", duration, None, True, "ct_exact", progress)
    trs["ct_uncertain"] = _run(robot, "computed_torque", duration, unc, True, "ct_uncertain",
                               progress)
    trs["hybrid_uncertain"] = _run(robot, "hybrid", duration, unc, True, "hybrid_uncertain",
                                   progress)
    trs["hybrid_unlimited"] = _run(robot, "hybrid", duration, unc, False, "hybrid_unlimited",
                                   progress)

    sweep_rows = []
    if sweep:
        for k in SWEEP:
            u = unc.scaled(k)
            row = {"scale": k}
            for c in ("computed_torque", "hybrid"):
                try:
                    tr = _run(robot, c, duration, u, True, f"sweep {c} x{k:g}", False)
                    row[c] = float(np.linalg.norm(tr.rms_error()))
                    row[c + "_late"] = float(np.linalg.norm(tr.rms_error(duration / 2)))
                except SimulationError:
                    row[c] = row[c + "_late"] = float("nan")
            sweep_rows.append(row)
            _log(f"sweep: uncertainty x{k:g}: RMS error |e| computed torque "
                 f"{row['computed_torque']:.4f}, hybrid {row['hybrid']:.4f} rad", progress)

    limit = float(servo_limits(robot).stall_torque.max())
    tr = trs["ct_exact"]
    e_an = analytic_error(tr.t, tr.error[0], tr.error_rate[0])
    dev = float(np.abs(tr.error - e_an).max())
    metrics = {
        "P": P.tolist(),
        "torque_limit": limit,
        "cases": {},
        "printed_P": PRINTED_P.tolist(),
        "max_abs_P_minus_printed": float(np.abs(P - PRINTED_P).max()),
        "ct_exact_max_deviation_from_analytic": dev,
        "uncertainty": unc.describe(),
        "duration": float(duration),
        "sweep": sweep_rows,
    }
    hu, hl = trs["hybrid_uncertain"], trs["hybrid_unlimited"]
    same_grid = hu.q.shape == hl.q.shape
    diff = float(np.abs(hu.q - hl.q).max()) if same_grid else float("inf")
    binds = bool(hu.time_any_saturated() > 0 or diff > 1e-12)
    metrics["servo_limits_bind"] = binds
    metrics["hybrid_unlimited_max_abs_q_difference"] = diff
    metrics["notes"] = [] if binds else [
        "hybrid_unlimited (the hybrid controller without the servo limits) is the same run as "
        "hybrid_uncertain: the limits never bind (max |q difference| "
        f"{diff:.1e} rad), so it is not listed under cases"]
    for name, tr in trs.items():
        if name == "hybrid_unlimited" and not binds:
            continue
        c = tr.metrics()
        c["rms_error_second_half"] = tr.rms_error(duration / 2).tolist()
        c["max_abs_torque_command"] = np.abs(tr.tau_command).max(axis=0).tolist()
        c["servo_limits_applied"] = bool(tr.info.get("servo_limits"))
        c["wall_time_s"] = tr.info.get("wall_time_s")
        metrics["cases"][name] = c
    claims = _claims(trs, metrics, duration)
    options = {"robot": robot.name, "duration": duration, "uncertainty": unc.describe(),
               "sweep": bool(sweep)}
    return PaperCaseResult(robot=robot, duration=duration, uncertainty=unc, metrics=metrics,
                           trajectories=trs, claims=claims, printed_riccati=printed_msg,
                           options=options)


# --------------------------------------------------------------------------------------
# claims
# --------------------------------------------------------------------------------------

def _claims(trs, metrics, duration) -> list[tuple[str, str, bool, str]]:
    c = metrics["cases"]
    half = duration / 2
    ct_e = np.linalg.norm(trs["ct_exact"].rms_error(half))
    ct_u = np.linalg.norm(trs["ct_uncertain"].rms_error(half))
    hy_u = np.linalg.norm(trs["hybrid_uncertain"].rms_error(half))
    full_ct = np.linalg.norm(c["ct_uncertain"]["rms_error"])
    full_hy = np.linalg.norm(c["hybrid_uncertain"]["rms_error"])
    dev = metrics["ct_exact_max_deviation_from_analytic"]
    dP = metrics["max_abs_P_minus_printed"]
    torque = max(c["hybrid_uncertain"]["max_abs_torque_command"])
    tsat = c["hybrid_uncertain"]["time_saturated"]
    limit = metrics["torque_limit"]
    fe = max(c["ct_exact"]["final_error"])
    tr_u = trs["ct_uncertain"]
    off = tr_u.error[tr_u.t >= half].mean(axis=0)
    offset = bool(np.linalg.norm(off) > 0.5 * ct_u)
    per_joint = np.divide(c["ct_uncertain"]["rms_error"], c["hybrid_uncertain"]["rms_error"])
    return [
        ("Eq. 35 / Section 4: the printed P solves the Riccati equation",
         f"standard CARE gives max |P - printed| = {dP:.1e}; the printed plus-sign form has "
         "no solution (see errata)", dP < 1e-4, "reproduced to 1e-4 with the minus sign"),
        ("Fig. 2: computed torque on the exact model tracks the reference very well",
         f"error follows e'' + K_v e' + K_p e = 0 to {dev:.1e} rad; final error {fe:.1e} rad; "
         f"RMS over the second half {ct_e:.1e} rad (it decays as exp(-t/2), the paper's gains)",
         dev < 1e-6 and fe < 1e-3, "reproduced"),
        ("Fig. 3: with model uncertainty computed torque does not track well, the actual "
         "values keep fluctuating around the reference",
         f"RMS |e| over the second half {ct_u:.3g} rad vs {ct_e:.1e} rad with the exact model "
         f"({ct_u / max(ct_e, 1e-300):.3g} x larger); mean error over the second half "
         f"{np.round(off, 3).tolist()} rad", ct_u > 10 * ct_e and not offset,
         "does not track well: reproduced; but the error is mostly a persistent offset (the "
         "robot sags under the unmodelled weight), not a fluctuation around the reference"
         if offset else "reproduced (qualitatively; the paper gives no numbers)"),
        ("Fig. 4: the hybrid controller tracks the reference very well and quickly under the "
         "same uncertainty",
         f"RMS |e| over the run {full_hy:.3g} rad vs computed torque {full_ct:.3g} rad "
         f"(factor {full_ct / full_hy:.2f}; per joint "
         f"{np.round(per_joint, 2).tolist()}); "
         f"second half {hy_u:.3g} vs {ct_u:.3g} rad (factor {ct_u / hy_u:.2f})",
         hy_u < 0.05,
         "very well (say < 0.05 rad over the second half): reproduced" if hy_u < 0.05 else
         f"improves on computed torque, but 'very well' (say < 0.05 rad) is not reproduced: "
         f"{hy_u:.3g} rad remains over the second half"),
        ("Fig. 5: the torques satisfy the motor's limits (MG995, 1.0787 N m)",
         f"max |commanded torque| {torque:.4f} N m = {100 * torque / limit:.1f} % of the stall "
         f"torque; time saturated {tsat:.3g} s", torque <= limit and tsat == 0,
         "reproduced: the limits never bind" if (torque <= limit and tsat == 0) else
         f"NOT met: the command exceeds the limit ({torque:.4f} N m, {tsat:.3g} s saturated)"),
    ]

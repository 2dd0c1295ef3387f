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

Physical validity. Every run is checked with :func:`jumpbot.sim.validity.check` (the chain
below the floor, a ground that would have to pull, the centre of pressure off the foot,
friction at ``mu`` = :data:`DEFAULT_MU` unless given, joint limits, servo saturation), under
both readings of the paper's angles (:data:`ANGLE_ZEROS`):

- ``"foot"`` (the default, the figures' reading so far): q = 0 puts the shank along the foot.
  With the foot flat (theta_1 = 0, foot tip at the origin, ankle at x = l_1), theta_2 = q_1
  and theta_3 = q_1 + q_2: jumpbot's joint angles are the paper's numbers as printed.
- ``"upright"``: q = 0 puts the shank upright, theta_2 = pi/2 + q_1, theta_3 = theta_2 + q_2:
  jumpbot's q = the paper's q + (pi/2, 0). The initial posture is (1 + pi/2, 0), the
  reference (pi/2 + sin(t/10), cos(t/10)) (a :class:`~jumpbot.references.TabulatedReference`
  of its exact values, rates and accelerations every :data:`REFERENCE_STEP` s), and the
  robot file's joint limits (the servo's travel) are taken about the paper's zero, so they
  move with it.

``angle_zero`` picks the reading of the figures and metrics; the other reading's four runs are
computed for the validity table only (``compare_readings``). ``metrics["validity"]`` holds
both: {"mu", "tolerance", "figures_reading", "readings": {reading: {"description",
"cases": {run: [violation, ...]}, "rms_error": {run: [rad]}, "servo_limits_bind"}}}, each
violation {"kind", "fraction", "time" (s), "worst", "unit", ...} with extras: ``where`` (the
lowest chain point) for ``below_ground``, ``joint`` for ``joint_limits``, ``foot_length``
(m) and ``side`` for ``cop_outside_foot``. :func:`validity_lines` gives the command line's lines.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .control.riccati import solve_riccati
from .errors import InputError, SimulationError
from .model import Robot
from .robot_files import load_robot
from .references import PaperReference, TabulatedReference
from .servo import servo_limits
from .sim import validity
from .options import Actuation
from .sim.tracking import Case, ControllerSettings, track
from .sim.trajectory import Trajectory
from .uncertainty import DEFAULT_UNCERTAINTY, Uncertainty, parse_uncertainty

__all__ = ["run_paper_case", "PaperCaseResult", "PRINTED_P", "CASES", "analytic_error",
           "ANGLE_ZEROS", "DEFAULT_ANGLE_ZERO", "DEFAULT_MU", "angle_offset", "validity_lines"]

PRINTED_P = np.array([[12.2396, 0.0, 1.7417, 0.0],
                      [0.0, 12.2396, 0.0, 1.7417],
                      [1.7417, 0.0, 2.8057, 0.0],
                      [0.0, 1.7417, 0.0, 2.8057]])
"""P as printed in paper.md Section 4."""

CASES = ("ct_exact", "ct_uncertain", "hybrid_uncertain", "hybrid_unlimited")
SWEEP = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0)
KP, KV, Q, GAMMA = 2.0, 1.0, 10.0, 8.0
JOINT_NAMES = ("ankle", "knee")

ANGLE_ZEROS = {
    "foot": "q = 0 puts the shank along the foot (theta_2 = theta_1 + q_1 = q_1 with the foot "
            "flat): jumpbot's joint angles are the paper's numbers as printed",
    "upright": "q = 0 puts the shank upright (theta_2 = pi/2 + q_1): jumpbot's q = the paper's "
               "q + (pi/2, 0), the joint limits moved with it",
}
"""The two readings of the zero of the paper's Section 4 angles (theta counter-clockwise from
+x, the foot flat along +x from its tip at the origin)."""

DEFAULT_ANGLE_ZERO = "foot"
"""The reading of the figures and metrics unless ``angle_zero`` says otherwise."""

DEFAULT_MU = 0.8
"""Friction coefficient of the validity check (the paper gives none): a dry rubber sole on a
hard floor; the foot slips where |F_t| > mu F_n."""

REFERENCE_STEP = 0.05
"""s between the samples of the shifted reference of the ``"upright"`` reading (exact values,
rates and accelerations joined by the quintic Hermite interpolant: error far below 1e-9 rad)."""


def angle_offset(angle_zero: str, m: int = 2) -> np.ndarray:
    """jumpbot's q minus the paper's q under a reading of :data:`ANGLE_ZEROS`, (m,) rad."""
    if angle_zero not in ANGLE_ZEROS:
        raise InputError(f"angle_zero = {angle_zero!r}: must be one of "
                         f"{', '.join(map(repr, ANGLE_ZEROS))}")
    off = np.zeros(m)
    if angle_zero == "upright":
        off[0] = np.pi / 2
    return off


@dataclass(frozen=True)
class _Reading:
    """What one reading of the paper's angles hands to ``track``."""

    name: str
    robot: Robot          # the nominal robot, its joint limits about the paper's zero
    reference: object     # "paper" or the shifted TabulatedReference
    q0: np.ndarray        # jumpbot's q(0)
    offset: np.ndarray    # jumpbot's q - the paper's q


def _reading(robot: Robot, angle_zero: str, duration: float) -> _Reading:
    off = angle_offset(angle_zero, robot.n - 1)
    q0 = np.array([1.0, 0.0]) + off
    if not off.any():
        return _Reading(angle_zero, robot, "paper", q0, off)
    joints = tuple(dataclasses.replace(
        j, lower=None if j.lower is None else j.lower + o,
        upper=None if j.upper is None else j.upper + o)
        for j, o in zip(robot.joints, off, strict=True))
    shifted = dataclasses.replace(robot, joints=joints, source=robot.source)
    times = np.linspace(0.0, duration, max(int(np.ceil(duration / REFERENCE_STEP)), 1) + 1)
    base = TabulatedReference.sample(PaperReference(), times, robot.n - 1)
    ref = TabulatedReference(base.times, base.q_d + off, base.qd_d, base.qdd_d)
    return _Reading(angle_zero, shifted, ref, q0, off)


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
    angle_zero : str
        The reading of the paper's angles (:data:`ANGLE_ZEROS`) of ``trajectories``, the
        figures and the metrics.
    mu : float
        The friction coefficient of the validity check.
    validity : dict of reading -> {run: list of jumpbot.sim.validity.Violation}
        Every run of ``trajectories`` (``hybrid_unlimited`` included) under ``angle_zero`` and,
        with ``compare_readings``, under the other reading.
    reading_trajectories : dict of reading -> {run: Trajectory}
        The runs behind ``validity`` (``reading_trajectories[angle_zero] is trajectories``).
    """

    robot: Robot
    duration: float
    uncertainty: Uncertainty
    metrics: dict
    trajectories: dict
    claims: list = field(default_factory=list)
    printed_riccati: str = ""
    options: dict = field(default_factory=dict)
    angle_zero: str = DEFAULT_ANGLE_ZERO
    mu: float = DEFAULT_MU
    validity: dict = field(default_factory=dict)
    reading_trajectories: dict = field(default_factory=dict)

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


def _run(reading, controller, duration, unc, servo, case, progress):
    """One tracking run of the paper's setup (the only call of ``track`` in this module)."""
    t0 = time.perf_counter()
    try:
        settings = ControllerSettings(controller, Kp=KP, Kv=KV, Q=Q, Gamma=GAMMA)
        tr = track(reading.robot, settings, reading.reference, duration, "flat",
                   Case(q0=reading.q0, qd0=[0.0, 0.0], name=case),
                   actuation=Actuation(servo=servo, joint_stops=False, uncertainty=unc))
    except SimulationError as exc:
        _log(f"{case}: FAILED: {exc}", progress)
        raise
    _log(f"{case}: done in {time.perf_counter() - t0:.2f} s "
         f"(RMS error {np.round(tr.rms_error(), 4).tolist()} rad)", progress)
    return tr


def _four_runs(reading, duration, unc, progress, tag=""):
    """The four runs of Section 4 under one reading of the angles."""
    specs = (("ct_exact", "computed_torque", None, True),
             ("ct_uncertain", "computed_torque", unc, True),
             ("hybrid_uncertain", "hybrid", unc, True),
             ("hybrid_unlimited", "hybrid", unc, False))
    return {name: _run(reading, c, duration, u, servo, name + tag, progress)
            for name, c, u, servo in specs}


def _binds(trs) -> tuple[bool, float]:
    hu, hl = trs["hybrid_uncertain"], trs["hybrid_unlimited"]
    diff = float(np.abs(hu.q - hl.q).max()) if hu.q.shape == hl.q.shape else float("inf")
    return bool(hu.time_any_saturated() > 0 or diff > 1e-12), diff


def _check_runs(reading, trs, unc, mu):
    """{run: violations}: each run checked on the geometry of its own plant."""
    true_robot = reading.robot if unc.is_exact else unc.apply(reading.robot)
    return {name: validity.check(reading.robot if name == "ct_exact" else true_robot, tr,
                                 mu=mu) for name, tr in trs.items()}


def _record(v, robot, tr) -> dict:
    """A Violation as JSON-able data, with where and which side for the ground and the foot."""
    rec = {"kind": v.kind, "fraction": v.fraction, "time": v.time, "worst": v.worst,
           "unit": v.unit}
    if v.kind == "below_ground":
        from .kinematics import joint_positions

        y = joint_positions(robot, tr.theta, np.where(np.isfinite(tr.foot_pos), tr.foot_pos,
                                                      0.0))[..., 1]
        k = int(np.unravel_index(np.argmin(y), y.shape)[1])
        rec["where"] = ("the foot tip" if k == 0 else
                        f"the {robot.joints[k - 1].name} (the upper end of the "
                        f"{robot.links[k - 1].name})" if k < robot.n else
                        f"the upper end of the {robot.links[-1].name}")
    elif v.kind == "joint_limits":
        over = np.maximum(np.asarray(tr.joint_lower) - tr.q, tr.q - np.asarray(tr.joint_upper))
        j = int(np.unravel_index(np.argmax(over), over.shape)[1])
        rec["joint"] = robot.joints[j].name
    elif v.kind == "cop_outside_foot":
        l1 = float(robot.lengths[0])
        x = tr.center_of_pressure * np.cos(tr.theta[:, 0])
        tip, heel = bool(np.any(x < 0)), bool(np.any(x > l1))
        rec["foot_length"] = l1
        rec["side"] = ("beyond both ends" if tip and heel else "beyond the foot tip" if tip
                       else "beyond the ankle end" if heel else "undefined (no positive "
                       "normal force)")
    return rec


def run_paper_case(robot: Robot | str = "paper", *, duration: float = 20.0,
                   uncertainty: Uncertainty | str | None = None,
                   progress: bool = True, sweep: bool = True,
                   angle_zero: str = DEFAULT_ANGLE_ZERO, mu: float = DEFAULT_MU,
                   compare_readings: bool = True) -> PaperCaseResult:
    """Run Section 4's cases and return their metrics and trajectories (it writes nothing).

    Write the result with :func:`jumpbot.viz.paper_report.write_paper_case`.

    Parameters
    ----------
    robot : the nominal robot (default: the paper's three-link hopper)
    duration : s, > 0 (the paper does not say; 20 s by default)
    uncertainty : default :data:`~jumpbot.uncertainty.DEFAULT_UNCERTAINTY`
    progress : print one line per step on stderr
    sweep : also run computed torque and hybrid at several sizes of the uncertainty
    angle_zero : {"foot", "upright"}, the reading of the paper's angles (:data:`ANGLE_ZEROS`)
        of the runs, figures and metrics; default "foot" (the numbers as printed are
        jumpbot's joint angles)
    mu : friction coefficient of the validity check (> 0; :data:`DEFAULT_MU`)
    compare_readings : also run the four cases under the other reading, for the validity
        table only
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
    if isinstance(mu, bool) or not (isinstance(mu, (int, float, np.integer, np.floating))
                                    and np.isfinite(mu) and mu > 0):
        raise InputError(f"mu = {mu!r}: the friction coefficient must be a number > 0")
    mu = float(mu)
    reading = _reading(robot, angle_zero, duration)
    _log(f"robot {robot.name}, {duration:g} s per run", progress)
    _log(f"angles read as {angle_zero!r}: {ANGLE_ZEROS[angle_zero]}", progress)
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

    trs: dict[str, Trajectory] = _four_runs(reading, duration, unc, progress)
    readings = {angle_zero: (reading, trs)}
    if compare_readings:
        for other in ANGLE_ZEROS:
            if other != angle_zero:
                r = _reading(robot, other, duration)
                readings[other] = (r, _four_runs(r, duration, unc, progress,
                                                 f" (angles read as {other!r})"))

    sweep_rows = []
    if sweep:
        for k in SWEEP:
            u = unc.scaled(k)
            row = {"scale": k}
            for c in ("computed_torque", "hybrid"):
                try:
                    tr = _run(reading, c, duration, u, True, f"sweep {c} x{k:g}", False)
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
    binds, diff = _binds(trs)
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
    found, vmetrics = {}, {}
    for name, (r, rtrs) in readings.items():
        found[name] = _check_runs(r, rtrs, unc, mu)
        true_robot = r.robot if unc.is_exact else unc.apply(r.robot)
        vmetrics[name] = {
            "description": ANGLE_ZEROS[name],
            "angle_offset": r.offset.tolist(),
            "cases": {case: [_record(v, r.robot if case == "ct_exact" else true_robot,
                                     rtrs[case]) for v in vs]
                      for case, vs in found[name].items()},
            "rms_error": {case: tr.rms_error().tolist() for case, tr in rtrs.items()},
            "servo_limits_bind": _binds(rtrs)[0]}
    metrics["validity"] = {
        "mu": mu, "tolerance": validity.TOL, "figures_reading": angle_zero,
        "readings": vmetrics,
        "note": "servo_saturated is not a violation of physics: the servo limits clipped the "
                "command"}
    claims = _claims(trs, metrics, duration)
    options = {"robot": robot.name, "duration": duration, "uncertainty": unc.describe(),
               "sweep": bool(sweep), "angle_zero": angle_zero, "mu": mu,
               "compare_readings": bool(compare_readings)}
    return PaperCaseResult(robot=robot, duration=duration, uncertainty=unc, metrics=metrics,
                           trajectories=trs, claims=claims, printed_riccati=printed_msg,
                           options=options, angle_zero=angle_zero, mu=mu, validity=found,
                           reading_trajectories={k: v[1] for k, v in readings.items()})


# --------------------------------------------------------------------------------------
# validity lines
# --------------------------------------------------------------------------------------

PHYSICS = ("below_ground", "pulling_ground", "cop_outside_foot", "friction", "joint_limits")
"""The kinds of :func:`jumpbot.sim.validity.check` that make a motion physically impossible
(``servo_saturated`` only says that the servo limits clipped the command)."""


def validity_lines(validity_by_reading, angle_zero: str = DEFAULT_ANGLE_ZERO,
                   mu: float = DEFAULT_MU) -> list[str]:
    """One line per run under ``angle_zero``, then one line over all readings.

    ``validity_by_reading`` is :attr:`PaperCaseResult.validity` (or the result itself).
    """
    if isinstance(validity_by_reading, PaperCaseResult):
        res = validity_by_reading
        validity_by_reading, angle_zero, mu = res.validity, res.angle_zero, res.mu
    lines = []
    for case, vs in validity_by_reading[angle_zero].items():
        text = validity.summary_line(vs)
        text = text[len("validity: "):] if text.startswith("validity: ") else text
        lines.append(f"validity {case} (angles read as {angle_zero!r}): {text}")
    parts = []
    for name, runs in validity_by_reading.items():
        bad = {case: sorted({v.kind for v in vs} & set(PHYSICS)) for case, vs in runs.items()}
        n_bad = sum(1 for k in bad.values() if k)
        kinds = sorted({k for ks in bad.values() for k in ks}, key=PHYSICS.index)
        counts = ", ".join(f"{k} in {sum(k in ks for ks in bad.values())}" for k in kinds)
        tag = "the figures' reading" if name == angle_zero else "for comparison"
        parts.append(f"angles read as {name!r} ({tag}): {n_bad} of {len(runs)} runs "
                     f"physically impossible" + (f" ({counts})" if counts else ""))
    lines.append(f"validity overall (mu = {mu:g}): " + "; ".join(parts))
    return lines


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

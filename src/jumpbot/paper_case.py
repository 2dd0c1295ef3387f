"""paper.md Section 4 reproduced: the four tracking runs, their figures, metrics and a report.

Cases (flat-foot plant, q_d = (sin(t/10), cos(t/10)), q(0) = (1, 0), q'(0) = 0, K_p = 2 I,
K_v = I, Q = 10 I, Gamma = 8 I, servo limits of the MG995 applied in the plant):

- ``ct_exact``          computed torque, controller model = plant            (Fig. 2)
- ``ct_uncertain``      computed torque, plant = the model + uncertainty      (Fig. 3)
- ``hybrid_uncertain``  computed torque + adaptive fuzzy compensator         (Fig. 4)
- Fig. 5: the torques of ``hybrid_uncertain`` against the servo limits; the fourth run,
  ``hybrid_unlimited``, is the same controller without the limits, to show whether they bind.

Outputs in ``out``: ``fig2_ct_exact``, ``fig3_ct_uncertain``, ``fig4_hybrid_uncertain``,
``fig5_torques``, ``fig_errors`` (the three tracking errors on a log scale) and
``fig_sweep`` (RMS error against the size of the uncertainty), each as PNG and SVG;
``metrics.json``; ``report.html`` (self-contained: images embedded as base64).

``metrics.json`` = {"P": 4x4, "torque_limit": N m, "cases": {"ct_exact": C, "ct_uncertain": C,
"hybrid_uncertain": C, ...}} with C = {"rms_error": [per joint, rad], "final_error": [rad],
"max_abs_torque": [N m], "time_saturated": s, "time_saturated_per_joint": [s], ...}; further keys are extras.
"""

from __future__ import annotations

import base64
import html
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg

from ._json import to_jsonable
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
    """Where the outputs went and what they say."""

    out: Path
    report: Path
    metrics: dict
    trajectories: dict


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


def run_paper_case(robot: Robot | str = "paper", out: str | Path = "out/paper",
                   duration: float = 20.0, uncertainty: Uncertainty | str | None = None,
                   progress: bool = True, sweep: bool = True) -> PaperCaseResult:
    """Run Section 4's cases and write figures, ``metrics.json`` and ``report.html`` to ``out``.

    Parameters
    ----------
    robot : the nominal robot (default: the paper's three-link hopper)
    out : output folder (created)
    duration : s, > 0 (the paper does not say; 20 s by default)
    uncertainty : default :data:`~jumpbot.uncertainty.DEFAULT_UNCERTAINTY`
    progress : print one line per step on stderr
    sweep : also run computed torque and hybrid at several sizes of the uncertainty
    """
    robot = load_robot(robot)
    if robot.n != 3:
        raise InputError(f"robot {robot.name!r} has {robot.n} links: paper Section 4 is a "
                         "three-link (two-joint) robot")
    if not (isinstance(duration, (int, float)) and np.isfinite(duration) and duration > 0):
        raise InputError(f"duration = {duration!r}: must be > 0 s")
    unc = DEFAULT_UNCERTAINTY if uncertainty is None else (
        parse_uncertainty(uncertainty) if isinstance(uncertainty, str) else uncertainty)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _log(f"robot {robot.name}, {duration:g} s per run, output in {out}", progress)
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
                    tr = track(robot, ControllerSettings(c, Kp=KP, Kv=KV, Q=Q, Gamma=GAMMA),
                               "paper", duration, "flat", q0=[1.0, 0.0], uncertainty=u,
                               servo=True, case=f"sweep {c} x{k:g}")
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
    for name, tr in trs.items():
        c = tr.metrics()
        c["rms_error_second_half"] = tr.rms_error(duration / 2).tolist()
        c["max_abs_torque_command"] = np.abs(tr.tau_command).max(axis=0).tolist()
        c["servo_limits_applied"] = bool(tr.info.get("servo_limits"))
        c["wall_time_s"] = tr.info.get("wall_time_s")
        metrics["cases"][name] = c
    # strict JSON: an unlimited servo's torque_limit (inf) is written as null
    (out / "metrics.json").write_text(json.dumps(to_jsonable(metrics), indent=2,
                                                 allow_nan=False))
    _log("metrics.json written", progress)

    figs = _figures(trs, sweep_rows, robot, out, limit)
    _log(f"figures written: {', '.join(figs)}", progress)
    claims = _claims(trs, metrics, duration)
    report = out / "report.html"
    report.write_text(_report(metrics, claims, figs, out, unc, printed_msg, robot, duration))
    _log(f"report: {report}", progress)
    return PaperCaseResult(out=out, report=report, metrics=metrics, trajectories=trs)


# --------------------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------------------

def _figures(trs, sweep_rows, robot, out: Path, limit: float) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    made = {}

    def save(fig, stem):
        fig.tight_layout()
        for ext in ("png", "svg"):
            fig.savefig(out / f"{stem}.{ext}", dpi=110)
        plt.close(fig)
        made[stem] = out / f"{stem}.png"

    titles = {"ct_exact": ("fig2_ct_exact", "Fig. 2: computed torque, exact model"),
              "ct_uncertain": ("fig3_ct_uncertain",
                               "Fig. 3: computed torque, model with uncertainty"),
              "hybrid_uncertain": ("fig4_hybrid_uncertain",
                                   "Fig. 4: hybrid (computed torque + adaptive fuzzy), "
                                   "uncertainty")}
    for name, (stem, title) in titles.items():
        tr = trs[name]
        fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
        for j in range(2):
            ax[0, j].plot(tr.t, tr.q[:, j], "-", lw=1.8, label="actual")
            ax[0, j].plot(tr.t, tr.q_d[:, j], "--", lw=1.4, label="reference")
            ax[0, j].set_ylabel(f"{JOINT_NAMES[j]} angle q{j + 1} (rad)")
            ax[0, j].set_title(f"({'ab'[j]}) {JOINT_NAMES[j]} joint")
            ax[0, j].legend(loc="best", fontsize=8)
            ax[0, j].grid(alpha=0.3)
            ax[1, j].semilogy(tr.t, np.maximum(np.abs(tr.error[:, j]), 1e-16), lw=1.2)
            ax[1, j].set_ylabel(f"|e{j + 1}| (rad)")
            ax[1, j].set_xlabel("t (s)")
            ax[1, j].grid(alpha=0.3, which="both")
        fig.suptitle(title)
        save(fig, stem)

    tr = trs["hybrid_uncertain"]
    lim = servo_limits(robot)
    lower, upper = lim.bounds(tr.qd)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
    for j in range(2):
        ax[j].plot(tr.t, tr.tau_command[:, j], lw=1.6, label="commanded")
        ax[j].plot(tr.t, tr.tau[:, j], "--", lw=1.0, label="delivered")
        ax[j].plot(tr.t, upper[:, j], ":", color="k", lw=1.0,
                   label="servo limit (torque-speed line)")
        ax[j].plot(tr.t, lower[:, j], ":", color="k", lw=1.0)
        ax[j].axhline(limit, color="r", lw=0.8, label=f"stall torque {limit:.4f} N m")
        ax[j].axhline(-limit, color="r", lw=0.8)
        ax[j].set_title(f"({'ab'[j]}) {JOINT_NAMES[j]} torque")
        ax[j].set_xlabel("t (s)")
        ax[j].set_ylabel("tau (N m)")
        ax[j].grid(alpha=0.3)
    ax[0].legend(fontsize=7, loc="lower right")
    fig.suptitle("Fig. 5: torques under the hybrid controller (uncertain model)")
    save(fig, "fig5_torques")

    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
    for name, lab in (("ct_exact", "CT, exact"), ("ct_uncertain", "CT, uncertain"),
                      ("hybrid_uncertain", "hybrid, uncertain")):
        for j in range(2):
            ax[j].semilogy(trs[name].t, np.maximum(np.abs(trs[name].error[:, j]), 1e-16),
                           lw=1.2, label=lab)
    for j in range(2):
        ax[j].set_title(f"tracking error |e{j + 1}|, {JOINT_NAMES[j]}")
        ax[j].set_xlabel("t (s)")
        ax[j].set_ylabel("rad")
        ax[j].grid(alpha=0.3, which="both")
    ax[0].legend(fontsize=8)
    save(fig, "fig_errors")

    if sweep_rows:
        fig, ax = plt.subplots(figsize=(6, 3.8))
        k = [r["scale"] for r in sweep_rows]
        ax.plot(k, [r["computed_torque"] for r in sweep_rows], "o-", label="computed torque")
        ax.plot(k, [r["hybrid"] for r in sweep_rows], "s-", label="hybrid")
        ax.set_xlabel("size of the uncertainty (x default)")
        ax.set_ylabel("RMS tracking error |e| over the run (rad)")
        ax.grid(alpha=0.3)
        ax.legend()
        save(fig, "fig_sweep")
    return made


# --------------------------------------------------------------------------------------
# claims and report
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


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}" />'


def _report(metrics, claims, figs, out, unc, printed_msg, robot, duration) -> str:
    esc = html.escape
    rows = []
    for name, c in metrics["cases"].items():
        f = lambda v: ", ".join(f"{x:.4g}" for x in v)  # noqa: E731
        rows.append(f"<tr><td>{esc(name)}</td><td>{f(c['rms_error'])}</td>"
                    f"<td>{f(c['rms_error_second_half'])}</td><td>{f(c['final_error'])}</td>"
                    f"<td>{f(c['max_abs_torque'])}</td><td>{f(c['max_abs_torque_command'])}</td>"
                    f"<td>{c['time_saturated']:.4g}</td>"
                    f"<td>{'yes' if c['servo_limits_applied'] else 'no'}</td></tr>")
    claim_rows = "".join(
        f"<tr class='{'met' if ok else 'notmet'}'><td>{esc(a)}</td><td>{esc(b)}</td>"
        f"<td><b>{'met' if ok else 'not met'}</b> &mdash; {esc(d)}</td></tr>"
        for a, b, ok, d in claims)
    P = np.asarray(metrics["P"])
    Ptxt = "\n".join("  ".join(f"{x:8.4f}" for x in row) for row in P)
    sweep = ""
    if metrics["sweep"]:
        srows = "".join(
            f"<tr><td>{r['scale']:g}</td><td>{r['computed_torque']:.4f}</td>"
            f"<td>{r['hybrid']:.4f}</td><td>{r['computed_torque_late']:.4f}</td>"
            f"<td>{r['hybrid_late']:.4f}</td></tr>" for r in metrics["sweep"])
        sweep = (
            "<h2>How the result depends on the size of the uncertainty</h2>"
            "<p>The paper does not say how large its uncertainty was. Every deviation of the "
            "default (mass and inertia factors minus 1, payload, friction) multiplied by the "
            "factor below; |e| is the norm over both joints of the per-joint RMS error.</p>"
            "<table><tr><th>factor</th><th>CT RMS |e| (rad)</th><th>hybrid RMS |e|</th>"
            "<th>CT, second half</th><th>hybrid, second half</th></tr>"
            f"{srows}</table>{_img(figs['fig_sweep']) if 'fig_sweep' in figs else ''}")
    figs_html = "".join(
        f"<figure>{_img(figs[k])}<figcaption>{esc(k)}</figcaption></figure>"
        for k in ("fig2_ct_exact", "fig3_ct_uncertain", "fig4_hybrid_uncertain", "fig5_torques",
                  "fig_errors") if k in figs)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>jumpbot: paper Section 4 reproduced</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #bbb; padding: 4px 8px; vertical-align: top; font-size: 0.9em; }}
tr.met td:last-child {{ background: #e6f6e6; }} tr.notmet td:last-child {{ background: #fbe3e3; }}
img {{ max-width: 100%; }} figure {{ margin: 1em 0; }}
pre {{ background: #f4f4f4; padding: 0.5em; }}
</style></head><body>
<h1>Trajectory tracking of the jumping robot: paper Section 4 reproduced</h1>
<p>Robot <code>{esc(robot.name)}</code> (Table 1), foot held flat, joints ankle and knee.
Reference q_d = (sin(t/10), cos(t/10)), q(0) = (1, 0), q'(0) = 0, K_p = 2 I, K_v = I,
Q = 10 I, &Gamma; = 8 I, {duration:g} s per run (the paper does not give the time span),
MG995 servo limits applied in the plant (box |&tau;| &le; {metrics['torque_limit']:.4f} N m and
the torque-speed line to 8.055 rad/s). Uncertainty (plant vs the controller's model):
{esc(unc.describe())}.</p>
<h2>The paper's claims beside the results</h2>
<table><tr><th>claim (paper)</th><th>result here</th><th>verdict</th></tr>{claim_rows}</table>
<h2>Metrics</h2>
<table><tr><th>case</th><th>RMS error (rad)</th><th>RMS, second half</th><th>final error</th>
<th>max |&tau;| delivered (N m)</th><th>max |&tau;| commanded</th><th>time saturated (s)</th>
<th>servo limits</th></tr>{''.join(rows)}</table>
<p>P (standard Riccati equation):</p><pre>{Ptxt}</pre>
<h2>Figures</h2>{figs_html}
{sweep}
<h2>Errata and choices that matter</h2>
<ul>
<li><b>Riccati sign (eq. 35).</b> The printed P solves the standard equation
A<sup>T</sup>P + PA + Q &minus; PBB<sup>T</sup>P = 0 (max deviation
{metrics['max_abs_P_minus_printed']:.1e}). As printed, with a plus sign: {esc(printed_msg)}.
Consequence: with the standard P, A<sup>T</sup>P + PA = &minus;Q + PBB<sup>T</sup>P is not
negative definite for these numbers, so the paper's proof does not cover its own design;
the H-infinity form (riccati="hinf", robust term &minus;(1/r)B<sup>T</sup>Px) restores the bound
dV/dt &le; &minus;x<sup>T</sup>Qx + &rho;<sup>2</sup>|&epsilon;|<sup>2</sup>.</li>
<li><b>Missing adaptive law.</b> The text says "Selected an adaptive control law" and gives none.
Used: dW/dt = &Gamma;<sup>&minus;1</sup>B<sup>T</sup>Px &zeta;(x)<sup>T</sup>, which cancels the
cross term of dV/dt for V = x<sup>T</sup>Px + Tr(W&#771;<sup>T</sup>&Gamma;W&#771;), with a smooth
projection keeping ||W|| &le; 50.</li>
<li><b>Signs of eq. 27-33.</b> Closed loop e'' + K_v e' + K_p e = &rho; (not minus signs),
&rho; = M_a<sup>&minus;1</sup>[(M_a &minus; M)q'' + (H_a &minus; H)], compensator
&tau;_c = &minus;M_a W&zeta;; a flipped sign makes tracking worse than computed torque alone
(tested).</li>
<li><b>Membership functions.</b> Gaussians read with their squares, sigmoids with F1 covering
large negative and F7 large positive inputs; 7 rules over the 4 inputs (e1, e2, e1', e2'),
rule j uses set j on every input; W is 2 x 7.</li>
<li><b>Size of the uncertainty</b> is not given in the paper; the default is chosen and
explained in jumpbot.uncertainty (small, because with K_p = 2 computed torque cannot hold this
light robot against a gravity error of more than a few percent), and the sweep above shows the
dependence.</li>
<li><b>Adaptation speed.</b> &Gamma;<sup>&minus;1</sup> = 1/8 makes the compensator learn on a
time scale of tens of seconds, comparable with the run; its basis depends on the error only,
so it acts much like a slow integral term.</li>
</ul>
<p>Generated by <code>jumpbot paper</code>; files in {esc(str(out))}.</p>
</body></html>
"""

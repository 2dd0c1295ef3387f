"""The files of ``jumpbot paper``: figures, ``metrics.json`` and a self-contained report.

:func:`write_paper_case` writes a :class:`jumpbot.paper_case.PaperCaseResult` into a folder
through :class:`jumpbot.outputs.OutputFolder` (built aside and swapped in, with
``manifest.json``). :func:`paper_figures` returns the matplotlib figures and
:func:`report_html` the report's text; neither writes. Every figure and the report carry
the jumpbot version and git commit (:func:`jumpbot.viz.stamp.provenance`); the report gives
each figure a caption (:data:`CAPTIONS`). The report's "Physical validity" section says, per
run, what :func:`jumpbot.sim.validity.check` finds (how long, how badly) under the figures'
reading of the paper's angles and, side by side, under the other reading
(``metrics["validity"]``, see :mod:`jumpbot.paper_case`).
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import io
from pathlib import Path

import numpy as np

from ..outputs import OutputFolder
from ..paper_case import ANGLE_ZEROS, JOINT_NAMES, PaperCaseResult, angle_offset
from ..servo import servo_limits
from .stamp import provenance, stamp_figure

__all__ = ["write_paper_case", "paper_figures", "report_html", "CAPTIONS", "OLD_FILES"]

OLD_FILES = ("fig*.png", "fig*.svg", "metrics.json", "report.html")
"""What jumpbot 0.1 wrote (before manifests): such a folder may be replaced."""

CAPTIONS = {
    "fig_design":
        "Gain design (jumpbot design): the distribution of the second-half RMS tracking error "
        "over fresh uncertainty draws with each controller's designed gains, the 'tracks "
        "well' threshold marked.",
    "fig2_ct_exact":
        "Fig. 2 (paper): computed torque with the controller's model equal to the plant. Top: "
        "ankle and knee angles against the reference q_d = (sin(t/10), cos(t/10)); bottom: "
        "the tracking error |e| on a log scale, which follows e'' + K_v e' + K_p e = 0 and "
        "decays as exp(-t/2).",
    "fig3_ct_uncertain":
        "Fig. 3 (paper): computed torque on the plant with model uncertainty (the controller "
        "keeps the nominal model). Top: angles against the reference; bottom: |e| on a log "
        "scale, to compare with Fig. 2 (the claims table says whether it is an offset or a "
        "fluctuation).",
    "fig4_hybrid_uncertain":
        "Fig. 4 (paper): the hybrid controller (computed torque plus the adaptive fuzzy "
        "compensator) on the same uncertain plant. Top: angles against the reference; "
        "bottom: |e| on a log scale, to compare with Fig. 3.",
    "fig5_torques":
        "Fig. 5 (paper): joint torques of the hybrid run, commanded (solid) and delivered "
        "(dashed), against the MG995 servo limits: the torque-speed line (dotted) and the "
        "stall torque (red).",
    "fig_errors":
        "The tracking errors |e1| (ankle) and |e2| (knee) of the three runs on one log "
        "scale: computed torque on the exact and on the uncertain model, and the hybrid "
        "controller on the uncertain model.",
    "fig_sweep":
        "RMS tracking error |e| over the run against the size of the uncertainty (every "
        "deviation of the default multiplied by the factor), for computed torque and the "
        "hybrid controller.",
}
"""The report's caption of each figure."""

ORDER = ("fig2_ct_exact", "fig3_ct_uncertain", "fig4_hybrid_uncertain", "fig5_torques",
         "fig_errors")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_paper_case(result: PaperCaseResult, out=None, *, folder: OutputFolder | None = None,
                     command: str = "paper", design: dict | None = None) -> dict[str, Path]:
    """Write figures (PNG and SVG), ``metrics.json`` and ``report.html``; returns {key: path}.

    ``design``: a gain design's result (:func:`jumpbot.studies.design.load_design`), which
    answers the paper's robustness claim in the report (its numbers also go into
    metrics.json under ``"design"`` and its figure into ``fig_design.png``).

    Give either ``out`` (a folder path, built aside and swapped in, see
    :mod:`jumpbot.outputs`) or ``folder``, an :class:`~jumpbot.outputs.OutputFolder`
    already entered (its files are swapped in when its ``with`` block ends). The key
    ``"report"`` is the report.
    """
    if folder is None:
        if out is None:
            raise TypeError("write_paper_case: give out (a folder) or folder (an OutputFolder)")
        with OutputFolder(out, command=command, options=result.options,
                          replaces=OLD_FILES) as f:
            return write_paper_case(result, folder=f, design=design)
    plt = _pyplot()
    files: dict[str, Path] = {}
    answer = None
    metrics = result.metrics
    if design is not None:
        from ..studies.design import design_answer
        answer = design_answer(design)
        metrics = {**metrics, "design": answer}
    # strict JSON: an unlimited servo's torque_limit (inf) is written as null
    files["metrics"] = folder.write_json("metrics.json", metrics)
    pngs = {}
    if design is not None and design.get("figure"):
        pngs["fig_design"] = design["figure"]
        files["fig_design_png"] = folder.write_bytes("fig_design.png", design["figure"])
    for stem, fig in paper_figures(result).items():
        for ext in ("png", "svg"):
            buf = io.BytesIO()
            fig.savefig(buf, format=ext, dpi=110)
            if ext == "png":
                pngs[stem] = buf.getvalue()
            files[f"{stem}_{ext}"] = folder.write_bytes(f"{stem}.{ext}", buf.getvalue())
        plt.close(fig)
    files["report"] = folder.write_text("report.html", report_html(result, pngs,
                                                                   folder.final(""), answer))
    return files


def paper_figures(result: PaperCaseResult) -> dict:
    """{stem: matplotlib Figure} of Figs. 2-5, the errors and (with the sweep) the sweep."""
    plt = _pyplot()
    trs, robot = result.trajectories, result.robot
    limit = result.metrics["torque_limit"]
    limit = float("inf") if limit is None else limit
    made = {}
    stamp = f"robot {robot.name}, {result.duration:g} s per run"

    def save(fig, stem):
        stamp_figure(fig, stamp)
        fig.tight_layout(rect=(0, 0.03, 1, 1))
        made[stem] = fig

    titles = {"ct_exact": ("fig2_ct_exact", "Fig. 2: computed torque, exact model"),
              "ct_uncertain": ("fig3_ct_uncertain",
                               "Fig. 3: computed torque, model with uncertainty"),
              "hybrid_uncertain": ("fig4_hybrid_uncertain",
                                   "Fig. 4: hybrid (computed torque + adaptive fuzzy), "
                                   "uncertainty")}
    # the paper's angles: jumpbot's q less the offset of the reading (zero for "foot")
    off = angle_offset(result.angle_zero, 2)
    for name, (stem, title) in titles.items():
        tr = trs[name]
        fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
        for j in range(2):
            ax[0, j].plot(tr.t, tr.q[:, j] - off[j], "-", lw=1.8, label="actual")
            ax[0, j].plot(tr.t, tr.q_d[:, j] - off[j], "--", lw=1.4, label="reference")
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
    fig.suptitle("Tracking errors of the three runs (log scale)")
    save(fig, "fig_errors")

    sweep_rows = result.sweep
    if sweep_rows:
        fig, ax = plt.subplots(figsize=(6, 3.8))
        k = [r["scale"] for r in sweep_rows]
        ax.plot(k, [r["computed_torque"] for r in sweep_rows], "o-", label="computed torque")
        ax.plot(k, [r["hybrid"] for r in sweep_rows], "s-", label="hybrid")
        ax.set_xlabel("size of the uncertainty (x default)")
        ax.set_ylabel("RMS tracking error |e| over the run (rad)")
        ax.grid(alpha=0.3)
        ax.legend()
        ax.set_title("RMS tracking error against the size of the uncertainty", fontsize=10)
        save(fig, "fig_sweep")
    return made


def _img(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}" />'


def _figure(stem: str, pngs: dict) -> str:
    if stem not in pngs:
        return ""
    caption = CAPTIONS.get(stem, stem)
    return (f"<figure>{_img(pngs[stem], caption)}<figcaption>{html.escape(caption)} "
            f"<small>({html.escape(stem)}.png, .svg)</small></figcaption></figure>")


_LABELS = {"below_ground": "below the floor", "pulling_ground": "ground pulls",
           "cop_outside_foot": "CoP off the foot", "friction": "foot slips",
           "joint_limits": "joint limit passed", "servo_saturated": "servo clips (not physics)"}


def _worst(rec) -> str:
    w, k = rec["worst"], rec["kind"]
    if w is None or not np.isfinite(w):
        return "undefined"
    if k == "below_ground":
        return f"{1000 * w:.3g} mm"
    if k == "cop_outside_foot":
        return f"{100 * w:.3g} cm"
    if k == "pulling_ground":
        return f"F_n down to {-w:.3g} N"
    if k == "joint_limits":
        return f"{w:.3g} rad ({np.degrees(w):.3g}&deg;)"
    return f"{w:.3g} {rec['unit'].replace(' ', '&nbsp;')}"


def _how_long(rec, what="of the run") -> str:
    return f"{100 * rec['fraction']:.3g} % {what} ({rec['time']:.3g} s)"


def _sentence(rec, mu: float) -> str:
    """One violation in plain words (HTML-escaped)."""
    esc = html.escape
    k, w = rec["kind"], rec["worst"]
    finite = w is not None and np.isfinite(w)
    if k == "below_ground":
        return (f"{esc(rec.get('where', 'a point of the chain'))} passes up to "
                f"{1000 * w:.3g} mm through the floor, {_how_long(rec)}")
    if k == "pulling_ground":
        return (f"the ground would have to pull (normal force down to {-w:.3g} N), "
                f"{_how_long(rec)}")
    if k == "cop_outside_foot":
        far = (f"up to {100 * w:.3g} cm {esc(rec.get('side', 'beyond it'))}" if finite else
               "where the normal force is not positive it is undefined")
        return (f"the centre of pressure leaves the {100 * rec.get('foot_length', 0):g} cm "
                f"foot {_how_long(rec, 'of the time')}, {far}")
    if k == "friction":
        return (f"the foot would slip at &mu; = {mu:g}: |F_t| exceeds &mu;F_n by up to "
                f"{w:.3g} N, {_how_long(rec)}")
    if k == "joint_limits":
        return (f"the {esc(rec.get('joint', 'joint'))} passes its limit by up to {w:.3g} rad "
                f"({np.degrees(w):.3g}&deg;), {_how_long(rec)}")
    if k == "servo_saturated":
        return (f"the servo limits clip the command (by up to {w:.3g} N m), {_how_long(rec)} "
                "&mdash; not a violation of physics")
    return f"{esc(k)}: worst {w!r} {esc(rec['unit'])}, {_how_long(rec)}"


def _validity_html(result: PaperCaseResult) -> str:
    """The "Physical validity" section: plain sentences per run, a run x reading table."""
    v = result.metrics.get("validity")
    if not v:
        return ""
    esc = html.escape
    mu, fig_reading = v["mu"], v["figures_reading"]
    readings = [fig_reading] + [r for r in v["readings"] if r != fig_reading]

    def same_run_note(r, case):
        if case == "hybrid_unlimited" and not v["readings"][r]["servo_limits_bind"]:
            return " (the same run as hybrid_uncertain: the servo limits never bind)"
        return ""

    lists = []
    for r in readings:
        rd = v["readings"][r]
        items = []
        for case, recs in rd["cases"].items():
            body = ("nothing: the motion is physically possible (chain above the floor, "
                    "ground pushing, centre of pressure on the foot, no slip, joint limits "
                    "kept)" if not recs else "; ".join(_sentence(x, mu) for x in recs))
            items.append(f"<li><code>{esc(case)}</code>{esc(same_run_note(r, case))}: "
                         f"{body}.</li>")
        tag = ("the reading of the figures and metrics above" if r == fig_reading else
               "for comparison; the four runs repeated, for this table only")
        lists.append(f"<p>Angles read as <b>{esc(r)}</b> ({esc(tag)}): "
                     f"{esc(rd['description'])}.</p><ul>{''.join(items)}</ul>")
    head = "".join(f"<th>angles read as <b>{esc(r)}</b>"
                   f"{' (figures)' if r == fig_reading else ''}</th>" for r in readings)
    rows = []
    for case in v["readings"][fig_reading]["cases"]:
        cells = []
        for r in readings:
            rd = v["readings"][r]
            recs = rd["cases"].get(case, [])
            inner = "<br>".join(f"{_LABELS.get(x['kind'], esc(x['kind']))}: {_worst(x)}, "
                                f"{100 * x['fraction']:.3g} % ({x['time']:.3g} s)"
                                for x in recs) or "none"
            rms = rd["rms_error"].get(case)
            rms_txt = (f"<br><small>RMS error {', '.join(f'{e:.3g}' for e in rms)} rad"
                       "</small>") if rms else ""
            cls = "met" if not any(x["kind"] != "servo_saturated" for x in recs) else "notmet"
            cells.append(f"<td class='{cls}'>{inner}{rms_txt}</td>")
        rows.append(f"<tr><td><code>{esc(case)}</code></td>{''.join(cells)}</tr>")
    return f"""<h2>Physical validity: is each motion possible?</h2>
<p>Every run checked with <code>jumpbot.sim.validity.check</code>: a point of the chain below
the floor, a ground that would have to pull (negative normal force), the centre of pressure
off the {100 * float(result.robot.lengths[0]):g} cm foot, friction with &mu; = {mu:g} (the
paper gives no friction coefficient; {mu:g} is the default of <code>run_paper_case</code>,
a dry sole on a hard floor), the robot file's joint limits, and servo saturation (reported,
not a violation of physics). Tolerance {v['tolerance']:g} m or N. Percentages are of the
samples, times in s of the {result.duration:g} s run; the worst value of each is given.</p>
<p><b>The paper's angles have an ambiguous zero.</b> Section 4 gives q(0) = (1, 0) and
q_d = (sin(t/10), cos(t/10)) without saying where q = 0 is. jumpbot's angles: &theta;
counter-clockwise from +x, the foot held flat (&theta;<sub>1</sub> = 0, tip at the origin,
ankle at x = {float(result.robot.lengths[0]):g} m), q<sub>i</sub> =
&theta;<sub>i+1</sub> &minus; &theta;<sub>i</sub>. The figures and metrics of this report read
them as <b>{esc(fig_reading)}</b>: {esc(ANGLE_ZEROS[fig_reading])}.</p>
{''.join(lists)}
<table><tr><th>run</th>{head}</tr>{''.join(rows)}</table>
"""


def _design_html(answer: dict | None, pngs: dict) -> str:
    """The robustness claim answered by a gain design (or how to get the answer)."""
    head = ("<h2>Is there a choice of gains for which the hybrid controller tracks well under "
            "the uncertainty, within the MG995 limits?</h2>")
    if answer is None:
        return (head + "<p>Not answered in this report: one uncertainty case says nothing "
                "about a distribution. Run <code>jumpbot design --out DIR</code> (gains searched "
                "over draws of masses and inertias within &plusmn;20 %, payload and friction, "
                "servo limits on) and then <code>jumpbot paper --design DIR</code>.</p>")
    esc = html.escape
    names = {"computed_torque": "computed torque", "hybrid": "hybrid (CT + adaptive fuzzy)"}
    rows = []
    for name, c in answer["controllers"].items():
        gains = ", ".join(f"{esc(g)} {x:.4g}" for g, x in c["gains"].items())
        edge = (f"; at the grid's edge: {', '.join(c['at_grid_edge'])}"
                if c["at_grid_edge"] else "")
        rows.append(
            f"<tr><td>{esc(names.get(name, name))}</td><td>{gains}{esc(edge)}</td>"
            f"<td>{c['validation_samples']} ({c['failed']} failed)</td>"
            f"<td>{c['percentile_error']:.3g}</td><td>{c['median_error']:.3g}</td>"
            f"<td>{c['worst_error']:.3g}</td>"
            f"<td class='{'met' if c['tracks_well'] else 'notmet'}'>"
            f"{100 * c['fraction_below_threshold']:.0f} %</td>"
            f"<td>{100 * c['saturated_fraction_max']:.0f} %</td></tr>")
    c0 = next(iter(answer["controllers"].values()))
    p, thr = c0["percentile"], c0["threshold"]
    verdict = []
    h = answer["controllers"].get("hybrid")
    if h is not None:
        verdict.append(f"The hybrid controller with its designed gains tracks with an RMS error "
                       f"below {thr:g} rad over the second half in "
                       f"{100 * h['fraction_below_threshold']:.0f} % of {h['validation_samples']} "
                       f"fresh draws: the claim, read as 'in {p:g} % of the samples', "
                       f"{'holds' if h['tracks_well'] else 'does not hold'}.")
    if "hybrid_beats_computed_torque" in answer:
        within = answer["difference_within_sampling_error"]
        verdict.append(
            f"Against computed torque with its own designed gains the hybrid controller has "
            f"{'the smaller' if answer['hybrid_beats_computed_torque'] else 'no smaller'} "
            f"p{p:g} error; the fractions below {thr:g} rad differ by "
            f"{100 * answer['fraction_difference']:+.0f} points, "
            f"{'within' if within else 'beyond'} twice the sampling error "
            f"({100 * answer['fraction_difference_standard_error']:.1f} points).")
    if any(c["at_grid_edge"] for c in answer["controllers"].values()):
        verdict.append("Gains at the edge of the search grid: the search had not converged "
                       "there, so better gains may exist outside its box.")
    if any(c["saturated_fraction_max"] > 0.05 for c in answer["controllers"].values()):
        verdict.append("The designed gains ride the servo limits: the commands are clipped a "
                       "large part of the time in some draws (last column).")
    return (head + f"<p>From the gain design in <code>{esc(answer['folder'])}</code>: gains "
            f"searched for the smallest p{p:g} of the second-half RMS error over draws of the "
            "uncertainty, servo limits on in the plant, then checked on fresh draws.</p>"
            "<table><tr><th>controller</th><th>designed gains</th><th>fresh draws</th>"
            f"<th>p{p:g} RMS (rad)</th><th>median</th><th>worst</th>"
            f"<th>samples &lt; {thr:g} rad</th><th>max time saturated</th></tr>"
            + "".join(rows) + "</table><p>" + " ".join(esc(v) for v in verdict) + "</p>"
            + _figure("fig_design", pngs))


def report_html(result: PaperCaseResult, pngs: dict, out: Path | str = "",
                design: dict | None = None) -> str:
    """The self-contained report: claims, metrics, captioned figures (``pngs``: stem -> PNG);
    ``design`` the gain design's answer (:func:`jumpbot.studies.design.design_answer`)."""
    metrics, claims, robot = result.metrics, result.claims, result.robot
    unc, printed_msg, duration = result.uncertainty, result.printed_riccati, result.duration
    esc = html.escape
    stamp = esc(provenance())
    when = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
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
            f"{srows}</table>{_figure('fig_sweep', pngs)}")
    figs_html = "".join(_figure(k, pngs) for k in ORDER)
    if metrics.get("servo_limits_bind", True):
        unlimited = ("<p>The servo limits bind in the hybrid run: <code>hybrid_unlimited</code> "
                     "(the same controller without them) shows what they change.</p>")
    else:
        unlimited = (
            "<p><code>hybrid_unlimited</code>, the hybrid controller without the servo "
            "limits, is the same run as <code>hybrid_uncertain</code>: the limits never bind "
            f"(max |q difference| {metrics['hybrid_unlimited_max_abs_q_difference']:.1e} rad), "
            "so it has no row of its own.</p>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>jumpbot: paper Section 4 reproduced</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #bbb; padding: 4px 8px; vertical-align: top; font-size: 0.9em; }}
tr.met td:last-child {{ background: #e6f6e6; }} tr.notmet td:last-child {{ background: #fbe3e3; }}
td.met {{ background: #e6f6e6; }} td.notmet {{ background: #fbe3e3; }}
img {{ max-width: 100%; }} figure {{ margin: 1em 0; }}
pre {{ background: #f4f4f4; padding: 0.5em; }}
figcaption {{ font-size: 0.9em; color: #333; }} p.stamp {{ color: #666; font-size: 0.85em; }}
</style></head><body>
<h1>Trajectory tracking of the jumping robot: paper Section 4 reproduced</h1>
<p class="stamp">{stamp}; {when}</p>
<p>Robot <code>{esc(robot.name)}</code> (Table 1), foot held flat, joints ankle and knee.
Reference q_d = (sin(t/10), cos(t/10)), q(0) = (1, 0), q'(0) = 0, K_p = 2 I, K_v = I,
Q = 10 I, &Gamma; = 8 I, {duration:g} s per run (the paper does not give the time span),
MG995 servo limits applied in the plant (box |&tau;| &le; {metrics['torque_limit']:.4f} N m and
the torque-speed line to 8.055 rad/s). Uncertainty (plant vs the controller's model):
{esc(unc.describe())}. Angles read as <b>{esc(result.angle_zero)}</b>:
{esc(ANGLE_ZEROS[result.angle_zero])} (see "Physical validity" for the other reading).</p>
<h2>The paper's claims beside the results</h2>
<table><tr><th>claim (paper)</th><th>result here</th><th>verdict</th></tr>{claim_rows}</table>
{_design_html(design, pngs)}
{_validity_html(result)}
<h2>Metrics</h2>
<table><tr><th>case</th><th>RMS error (rad)</th><th>RMS, second half</th><th>final error</th>
<th>max |&tau;| delivered (N m)</th><th>max |&tau;| commanded</th><th>time saturated (s)</th>
<th>servo limits</th></tr>{''.join(rows)}</table>
{unlimited}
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
<li><b>Zero of the angles.</b> Section 4 does not say where q = 0 is. Read as
<b>{esc(result.angle_zero)}</b> here ({esc(ANGLE_ZEROS[result.angle_zero])}); the
"Physical validity" section shows what each reading makes physically impossible. Nothing is
fitted to the paper.</li>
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
<p>Generated by <code>jumpbot paper</code> ({stamp}) on {when}; files in
{esc(str(out))}; <code>manifest.json</code> lists them with their sha256.</p>
</body></html>
"""

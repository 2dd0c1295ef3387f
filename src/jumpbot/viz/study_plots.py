"""Figures of a study, from its results table: distributions, importance, failure map.

Reads the table (:meth:`jumpbot.studies.StudyFolder.results`) and the summary of
:func:`jumpbot.studies.summary.summarize` only; computes no simulation. :func:`write_show`
writes ``DIR/show`` through :class:`jumpbot.outputs.OutputFolder` (built aside, swapped in
whole, with its manifest).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..outputs import OutputFolder
from . import figures as _figure
from .stamp import stamp_figure

__all__ = ["METRIC_UNITS", "metric_label", "png_bytes", "distributions_figure",
           "importance_figure", "failure_map_figure",
           "write_show", "design_figure"]


def _plt():
    """Figure making outside pyplot (:mod:`jumpbot.viz.figures`): Agg, no global state."""
    return _figure.shim


METRIC_UNITS: dict[str, str] = {
    # track (jumpbot.studies.scenarios.TrackScenario)
    "rms": "rad", "rms_second_half": "rad", "rms_second_half_worst_joint": "rad",
    "max_error": "rad", "final_error": "rad", "peak_torque": "N m",
    "peak_torque_ratio": "1", "saturated_fraction": "1", "joint_limit_violation": "rad",
    "steps": "count",
    # impact (ImpactScenario)
    "impulse_normal": "N s", "impulse_tangential": "N s", "peak_joint_impulse": "N s",
    "energy_loss_fraction": "1", "effective_mass": "kg", "required_friction": "1",
    "feasible": "0 or 1",
    # jump (JumpScenario)
    "apex_height": "m", "apex_rise": "m", "jump_distance": "m", "flight_time": "s",
    "peak_ground_impulse": "N s", "bounces": "count", "violations": "count",
    # plan (PlanScenario)
    "jump_height": "m", "apex": "m", "push_off_time": "s", "servo_work": "J",
    "work_bound": "J", "bound_fraction": "1", "iterations": "count", "solve_time": "s",
    "replayed_apex": "m", "replay_apex_error": "1",
}
"""Unit of every study metric (the scenarios' ``metrics``), SI; ``"1"`` a ratio or
fraction, ``"count"`` a whole number. A metric name means the same in every scenario."""


def metric_label(name: str) -> str:
    """``"apex_height (m)"``: the metric and its unit (:data:`METRIC_UNITS`); the name
    alone for a metric without a known unit."""
    unit = METRIC_UNITS.get(name)
    return f"{name} ({unit})" if unit else name


def png_bytes(fig) -> bytes:
    """A matplotlib figure as PNG bytes (110 dpi); the figure is closed."""
    data = _figure.png_bytes(fig, 110)
    _plt().close(fig)
    return data




def distributions_figure(df: pd.DataFrame, metrics, title: str = ""):
    """One histogram per metric over the samples that ran (median and p95 marked), its x
    axis the metric with its unit (:func:`metric_label`)."""
    plt = _plt()
    k = len(metrics)
    cols = min(3, k)
    rows = math.ceil(k / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False,
                             layout="constrained")
    for ax, m in zip(axes.flat, metrics, strict=False):
        v = pd.to_numeric(df[m], errors="coerce").dropna().to_numpy(float)
        if v.size:
            ax.hist(v, bins=min(40, max(5, int(np.sqrt(v.size)) * 2)), color="C0", alpha=0.8)
            for q, ls in ((50, "-"), (95, "--")):
                ax.axvline(np.percentile(v, q), color="k", ls=ls, lw=1, label=f"p{q}")
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "no value", ha="center", transform=ax.transAxes)
        ax.set_title(m, fontsize=9)
        ax.set_xlabel(metric_label(m), fontsize=8)
        ax.set_ylabel("samples")
    for ax in list(axes.flat)[k:]:
        ax.set_visible(False)
    fig.suptitle(title or "metric distributions")
    stamp_figure(fig)
    return fig


def importance_figure(imp: pd.DataFrame, title: str = ""):
    """Spearman rank correlation of each parameter (rows) with each metric (columns)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(1.2 + 1.0 * max(1, imp.shape[1]),
                                    1.4 + 0.5 * max(1, imp.shape[0])), layout="constrained")
    a = imp.to_numpy(dtype=float) if imp.size else np.zeros((1, 1))
    im = ax.imshow(a, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
    ax.set_xticks(range(imp.shape[1]), [metric_label(c) for c in imp.columns], rotation=35,
                  ha="right", fontsize=8)
    ax.set_yticks(range(imp.shape[0]), imp.index, fontsize=8)
    for (i, j), v in np.ndenumerate(a):
        if np.isfinite(v):
            ax.text(j, i, f"{v:+.2f}", ha="center", va="center", fontsize=7)
    fig.colorbar(im, ax=ax, label="rank correlation")
    ax.set_title(title or "which parameters matter")
    stamp_figure(fig)
    return fig


def failure_map_figure(df: pd.DataFrame, params, title: str = ""):
    """Samples over the two first numeric parameters: ok, invalid (validity) or failed."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    num = [p for p in params if pd.api.types.is_numeric_dtype(df[p])]
    failed = df["error"].notna().to_numpy()
    invalid = ~df["valid"].astype(bool).to_numpy() & ~failed
    ok = ~failed & ~invalid
    if len(num) >= 2:
        x, y = df[num[0]].to_numpy(float), df[num[1]].to_numpy(float)
        ax.set_xlabel(num[0])
        ax.set_ylabel(num[1])
    elif len(num) == 1:
        x, y = df[num[0]].to_numpy(float), df["sample"].to_numpy(float)
        ax.set_xlabel(num[0])
        ax.set_ylabel("sample")
    else:
        x = y = df["sample"].to_numpy(float)
        ax.set_xlabel("sample")
    for sel, lab, c, mk in ((ok, "ok", "C2", "o"), (invalid, "invalid (validity)", "C1", "s"),
                            (failed, "failed", "C3", "x")):
        if sel.any():
            ax.scatter(x[sel], y[sel], s=14, c=c, marker=mk, label=f"{lab} ({sel.sum()})")
    ax.legend(fontsize=8)
    ax.set_title(title or "where runs failed or violated validity")
    stamp_figure(fig)
    return fig


def write_show(folder_path, df: pd.DataFrame, summary: dict, text: str, study) -> dict:
    """``DIR/show``: summary.md, summary.json and three figures; returns {name: path}."""
    from ..studies.summary import importance
    params = [a.name for a in study.axes]
    num = [p for p in params if pd.api.types.is_numeric_dtype(df[p])]
    imp = importance(df, num, list(study.metrics))
    files = {}
    out_dir = Path(folder_path) / "show"
    with OutputFolder(out_dir, command="study show", options={"study": str(folder_path)}) as f:
        files["summary_md"] = f.write_text("summary.md", "```text\n" + text + "\n```\n")
        files["summary_json"] = f.write_json("summary.json", summary)
        files["distributions"] = f.write_bytes(
            "distributions.png", png_bytes(distributions_figure(df, study.metrics, study.name)))
        files["importance"] = f.write_bytes("importance.png", png_bytes(importance_figure(imp)))
        files["failures"] = f.write_bytes("failures.png", png_bytes(failure_map_figure(df, params)))
    return files


def design_figure(results, threshold: float = 0.05, metric: str = "rms_second_half"):
    """Out-of-sample distribution (ECDF) of ``metric`` for each designed controller."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    for k, r in enumerate(results):
        df = r.validation_table
        if df is None:
            continue
        v = np.sort(df[metric].where(df["error"].isna(), np.inf).astype(float).to_numpy())
        y = np.arange(1, v.size + 1) / v.size
        gains = ", ".join(f"{g} = {x:.3g}" for g, x in r.gains.items())
        frac = r.validation.get("fraction_below_threshold", float("nan"))
        ax.step(np.where(np.isfinite(v), v, np.nan), y, where="post", color=f"C{k}",
                label=f"{r.controller} ({gains}): {100 * frac:.0f} % < {threshold:g} rad")
    ax.axvline(threshold, color="k", ls="--", lw=1)
    ax.axhline(0.95, color="0.5", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel(f"{metric} (rad), fresh uncertainty draws")
    ax.set_ylabel("fraction of samples")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("best gains of each controller over the uncertainty distribution")
    stamp_figure(fig)
    return fig

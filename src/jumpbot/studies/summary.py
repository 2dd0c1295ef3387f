"""What a study found: per-metric statistics, parameter importance, failures.

Reads the results table only (:meth:`StudyFolder.results`). Importance is the Spearman
rank correlation of each varied numeric parameter with each metric over the samples that
ran (a monotone dependence scores near +-1, none near 0); it says which levers matter, not
how they interact.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["summarize", "summary_text", "importance"]


def importance(df: pd.DataFrame, params: list[str], metrics: list[str]) -> pd.DataFrame:
    """Spearman rank correlation, rows = parameters, columns = metrics (nan if constant)."""
    from scipy.stats import spearmanr
    ok = df[df["error"].isna()]
    out = pd.DataFrame(index=params, columns=metrics, dtype=float)
    for p in params:
        x = pd.to_numeric(ok[p], errors="coerce")
        for m in metrics:
            y = pd.to_numeric(ok[m], errors="coerce")
            sel = x.notna() & y.notna()
            if sel.sum() < 3 or x[sel].nunique() < 2 or y[sel].nunique() < 2:
                out.loc[p, m] = math.nan
            else:
                out.loc[p, m] = float(spearmanr(x[sel], y[sel]).statistic)
    return out


def summarize(df: pd.DataFrame, study) -> dict:
    """Counts, per-metric statistics (mean, percentiles), importance and the failures."""
    params = [a.name for a in study.axes]
    numeric = [p for p in params if pd.api.types.is_numeric_dtype(df[p])]
    stats = {}
    for m in study.metrics:
        v = pd.to_numeric(df[m], errors="coerce").dropna().to_numpy(dtype=float)
        if v.size == 0:
            stats[m] = {"n": 0}
            continue
        stats[m] = {"n": int(v.size), "mean": float(v.mean()), "std": float(v.std()),
                    "min": float(v.min()), "p05": float(np.percentile(v, 5)),
                    "median": float(np.median(v)), "p95": float(np.percentile(v, 95)),
                    "max": float(v.max())}
    errors = df["error"].dropna()
    kinds = errors.str.split(" at t =").str[0].value_counts().to_dict() if len(errors) else {}
    imp = importance(df, numeric, list(study.metrics))
    return {"name": study.name, "scenario": study.scenario, "samples": int(len(df)),
            "expected_samples": study.n_samples, "failed": int(errors.size),
            "invalid": int((~df["valid"].astype(bool)).sum()), "failure_kinds": kinds,
            "metrics": stats, "importance": imp.to_dict(orient="index"),
            "parameters": [a.describe() for a in study.axes], "fixed": study.fixed}


def summary_text(s: dict) -> str:
    """The summary as lines for the terminal (and summary.md)."""
    lines = [f"study {s['name']!r} ({s['scenario']}): {s['samples']} of "
             f"{s['expected_samples']} samples, {s['failed']} failed, {s['invalid']} invalid "
             "(failed or violating validity)"]
    for p in s["parameters"]:
        lines.append(f"  varied: {p}")
    if s["failure_kinds"]:
        lines.append("  failures: " + "; ".join(f"{k} ({v})" for k, v in
                                                s["failure_kinds"].items()))
    lines.append(f"  {'metric':<28} {'n':>6} {'mean':>10} {'p05':>10} {'median':>10} "
                 f"{'p95':>10} {'max':>10}")
    for m, st in s["metrics"].items():
        if not st.get("n"):
            lines.append(f"  {m:<28} {0:>6}")
            continue
        lines.append(f"  {m:<28} {st['n']:>6} {st['mean']:>10.4g} {st['p05']:>10.4g} "
                     f"{st['median']:>10.4g} {st['p95']:>10.4g} {st['max']:>10.4g}")
    if s["importance"]:
        lines.append("  importance (Spearman rank correlation, parameter x metric):")
        for p, row in s["importance"].items():
            cells = ", ".join(f"{m} {v:+.2f}" for m, v in row.items()
                              if v is not None and v == v)
            lines.append(f"    {p}: {cells or '-'}")
    return "\n".join(lines)

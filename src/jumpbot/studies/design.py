"""Gain design over an uncertainty distribution, with the study machinery for every evaluation.

:func:`design` searches the gains of one controller (computed torque: K_p, K_v; hybrid:
K_p, K_v, Gamma, with the Riccati form and rho given) for the smallest ``percentile`` (95 by
default; 100 = the worst case) of a tracking metric (``rms_second_half`` by default) over
``samples`` draws of an uncertainty distribution, the servo limits on in the plant (the
commands are clipped to what the MG995s deliver, so every design is within their limits).

Search: ``rounds`` rounds of a log-spaced grid of ``points`` values per gain (one study per
round, every gain point run on the *same* uncertainty draws, so two gains are compared on
the same plants); each round centres a finer grid (half the log step) on the best point of
the one before. A sample that fails counts as an infinite error. The chosen gains are then
run on ``validate`` *fresh* draws (another seed): the fraction of those samples below
``threshold`` and their percentile are the out-of-sample answer (the search's own numbers
are optimistic: the gains were chosen on those draws).

Everything goes into one folder: ``round-<k>/`` (study folders, resumable), ``validate/``,
``design.json`` and ``design.png`` (written atomically).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..outputs import atomic_write, atomic_write_text
from .runner import connect, run_study
from .spec import parse_study, study_toml

__all__ = ["design", "DesignResult", "CLAIM_UNCERTAINTY", "GAINS", "load_design", "design_answer"]

CLAIM_UNCERTAINTY = {
    **{f"mass_{i}": {"range": [0.8, 1.2]} for i in (1, 2, 3)},
    **{f"inertia_{i}": {"range": [0.8, 1.2]} for i in (1, 2, 3)},
    "payload": {"range": [0.0, 0.02]},
    "viscous": {"range": [0.0, 0.004]},
    "coulomb": {"range": [0.0, 0.01]},
}
"""The documented distribution of the paper-claim check: every link's mass and inertia
independently x U(0.8, 1.2); an unmodelled payload U(0, 0.02) kg (up to 5.7 % of the
0.35 kg robot) on top of the thigh; joint viscous friction U(0, 0.004) N m s/rad and
Coulomb friction U(0, 0.01) N m (up to 0.9 % of stall), Latin hypercube draws."""

GAINS = {"computed_torque": ("Kp", "Kv"), "hybrid": ("Kp", "Kv", "Gamma")}
DEFAULT_BOX = {"Kp": (1.0, 100.0), "Kv": (0.5, 30.0), "Gamma": (0.5, 50.0)}


@dataclass
class DesignResult:
    """The chosen gains, the search history and the out-of-sample answer."""

    controller: str
    gains: dict
    objective: float
    history: list = field(default_factory=list)
    validation: dict = field(default_factory=dict)
    validation_table: pd.DataFrame | None = None


def _objective(values: np.ndarray, percentile: float) -> float:
    v = np.where(np.isfinite(values), values, np.inf)
    if v.size == 0:
        return math.inf
    return float(np.percentile(v, percentile, method="higher"))


def design(controller: str = "hybrid", out=None, *, robot: str = "paper",
           duration: float = 20.0, samples: int = 16, seed: int = 0, uncertainty=None,
           box: dict | None = None, points: int = 3, rounds: int = 2,
           percentile: float = 95.0, metric: str = "rms_second_half",
           riccati: str = "care", attenuation: float | None = None, validate: int = 100,
           threshold: float = 0.05, chunk_size: int = 8, scheduler: str | None = None,
           workers: int | None = None, progress: bool = False, log=None) -> DesignResult:
    """Search ``controller``'s gains (see the module docstring); results under ``out``.

    Parameters
    ----------
    controller : {"hybrid", "computed_torque"}
    out : path
        Folder of the rounds, the validation study, design.json and design.png.
    samples, seed : draws of the uncertainty per gain point during the search
    uncertainty : dict, optional
        ``[vary]`` tables of uncertainty parameters (default :data:`CLAIM_UNCERTAINTY`).
    box : dict, optional
        {gain: (low, high)} of the first grid (default :data:`DEFAULT_BOX`).
    points, rounds : grid points per gain and per round, number of rounds
    percentile : float in (0, 100]
        The objective: this percentile of ``metric`` over the draws (100: the worst).
    riccati, attenuation : the hybrid controller's Riccati form and rho ("hinf")
    validate : int
        Fresh draws (seed + 1000) the chosen gains are checked on (0: none).
    threshold : float, rad
        "Tracks well": ``metric`` below it.
    """
    if controller not in GAINS:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(GAINS)}")
    if not 0 < percentile <= 100:
        raise InputError(f"percentile = {percentile!r}: must be in (0, 100]")
    for name, v, lo in (("points", points, 2), ("rounds", rounds, 1), ("samples", samples, 1),
                        ("validate", validate, 0)):
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise InputError(f"{name} = {v!r}: must be a whole number >= {lo}")
    if out is None:
        raise InputError("design needs an output folder (out=...)")
    out = Path(out)
    box = {**DEFAULT_BOX, **(box or {})}
    for g in GAINS[controller]:
        lo, hi = box[g]
        if not 0 < lo < hi:
            raise InputError(f"{g} range ({lo}, {hi}): must be 0 < low < high")
    unc = CLAIM_UNCERTAINTY if uncertainty is None else uncertainty
    fixed = {"robot": robot, "controller": controller, "duration": float(duration),
             "servo": True, "riccati": riccati}
    if attenuation is not None:
        fixed["attenuation"] = float(attenuation)
    names = GAINS[controller]
    bounds = {g: tuple(map(float, box[g])) for g in names}
    out.mkdir(parents=True, exist_ok=True)
    # one cluster for every round and the validation (a LocalCluster starts in seconds)
    client, cluster = connect(scheduler, workers)
    address = scheduler or cluster.scheduler_address
    try:
        return _design(controller, out, fixed, unc, names, bounds, samples, seed, points,
                       rounds, percentile, metric, riccati, attenuation, validate, threshold,
                       chunk_size, duration, address, progress, log)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _design(controller, out, fixed, unc, names, bounds, samples, seed, points, rounds,
            percentile, metric, riccati, attenuation, validate, threshold, chunk_size,
            duration, scheduler, progress, log) -> DesignResult:
    workers = None
    history = []
    best, best_val = None, math.inf
    for k in range(rounds):
        vary = {g: {"grid": list(bounds[g]), "count": points, "scale": "log"} for g in names}
        data = {"scenario": "track", "samples": samples, "seed": seed, "sampling": "lhs",
                "chunk_size": chunk_size, "metrics": [metric, "peak_torque_ratio",
                                                       "saturated_fraction"],
                "fixed": fixed, "vary": {**vary, **unc}}
        study = parse_study(data, source=f"design round {k + 1}")
        if log:
            log(f"design {controller}: round {k + 1}/{rounds}: "
                + ", ".join(f"{g} in [{bounds[g][0]:.4g}, {bounds[g][1]:.4g}]" for g in names)
                + f", {study.n_samples} runs")
        res = run_study(study, out / f"round-{k + 1}", scheduler=scheduler, workers=workers,
                        progress=progress, source_text=study_toml(data))
        df = res.results
        vals = df[metric].where(df["error"].isna(), np.inf).astype(float)
        scores = vals.groupby([df[g] for g in names]).apply(
            lambda v: _objective(v.to_numpy(), percentile))
        for key, sc in scores.items():
            key = key if isinstance(key, tuple) else (key,)
            history.append({"round": k + 1, **dict(zip(names, map(float, key), strict=True)),
                            "objective": float(sc)})
        key = scores.idxmin()
        key = key if isinstance(key, tuple) else (key,)
        if scores.min() < best_val:
            best, best_val = dict(zip(names, map(float, key), strict=True)), float(scores.min())
        # the next grid: centred on the best, half the log step
        for g in names:
            step = (math.log(bounds[g][1]) - math.log(bounds[g][0])) / (points - 1)
            c = math.log(best[g])
            bounds[g] = (math.exp(c - step / 2), math.exp(c + step / 2))
    result = DesignResult(controller, best, best_val, history)
    if validate:
        data = {"scenario": "track", "samples": validate, "seed": seed + 1000,
                "sampling": "lhs", "chunk_size": chunk_size,
                "metrics": [metric, "rms", "peak_torque_ratio", "saturated_fraction"],
                "fixed": {**fixed, **best}, "vary": dict(unc)}
        study = parse_study(data, source="design validation")
        if log:
            log(f"design {controller}: validating "
                + ", ".join(f"{g} = {v:.4g}" for g, v in best.items())
                + f" on {validate} fresh draws")
        res = run_study(study, out / "validate", scheduler=scheduler, workers=workers,
                        progress=progress, source_text=study_toml(data))
        df = res.results
        v = df[metric].where(df["error"].isna(), np.inf).astype(float).to_numpy()
        result.validation = {
            "samples": int(v.size), "failed": int(df["error"].notna().sum()),
            "fraction_below_threshold": float(np.mean(v < threshold)),
            "threshold": threshold, "percentile": percentile,
            "objective": _objective(v, percentile), "median": float(np.median(v)),
            "worst": float(np.max(v)),
            "peak_torque_ratio_max": float(df["peak_torque_ratio"].max()),
            "saturated_fraction_max": float(df["saturated_fraction"].max())}
        result.validation_table = df
    doc = {"controller": controller, "gains": best, "search_objective": best_val,
           "metric": metric, "percentile": percentile, "riccati": riccati,
           "attenuation": attenuation, "samples": samples, "seed": seed, "points": points,
           "rounds": rounds, "duration": duration, "uncertainty": unc,
           "validation": result.validation, "history": history}
    atomic_write_text(out / "design.json", json.dumps(doc, indent=2, default=str) + "\n")
    return result


def write_comparison(results: list[DesignResult], path, threshold: float = 0.05,
                     metric: str = "rms_second_half") -> Path:
    """design.png: the validation ECDF of ``metric`` per controller, threshold marked."""
    from ..viz.study_plots import _png, design_figure
    fig = design_figure(results, threshold, metric)
    data = _png(fig)
    return atomic_write(Path(path), lambda p: Path(p).write_bytes(data))


_VALIDATION_KEYS = ("samples", "failed", "fraction_below_threshold", "threshold", "percentile",
                    "objective", "median", "worst", "peak_torque_ratio_max",
                    "saturated_fraction_max")


def load_design(folder) -> dict:
    """What a ``jumpbot design --out FOLDER`` run found: ``{"folder": str, "controllers":
    {name: design.json}, "figure": design.png bytes or None}``, for the Section 4 report.

    Raises InputError (one line) when the folder holds no design.json, or one without the
    out-of-sample check (``--validate 0``) or of another kind.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"design folder {str(folder)!r}: no such folder (make one with "
                         "`jumpbot design --out DIR`)")
    docs = {}
    for name in GAINS:
        path = folder / name / "design.json"
        if not path.is_file():
            continue
        try:
            doc = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise InputError(f"{path}: not a readable design.json ({e})") from None
        v = doc.get("validation") if isinstance(doc, dict) else None
        if (not isinstance(v, dict) or any(k not in v for k in _VALIDATION_KEYS)
                or doc.get("controller") != name or not isinstance(doc.get("gains"), dict)):
            raise InputError(f"{path}: holds no out-of-sample check of the chosen gains (run "
                             "`jumpbot design` with --validate N, N > 0)")
        docs[name] = doc
    if not docs:
        raise InputError(f"design folder {str(folder)!r}: holds no <controller>/design.json "
                         "(make one with `jumpbot design --out DIR`)")
    png = folder / "design.png"
    return {"folder": str(folder), "controllers": docs,
            "figure": png.read_bytes() if png.is_file() else None}


def design_answer(design: dict) -> dict:
    """The paper's claim answered from :func:`load_design`'s result, for metrics.json and the
    report: per controller its gains and out-of-sample numbers, whether it tracks well
    (RMS below the threshold) in at least ``percentile`` % of the fresh draws, and, with
    both controllers, whether the hybrid beats computed torque (a smaller percentile of the
    error) and whether the difference of their fractions below the threshold exceeds twice
    its binomial standard error (else it is within sampling error). ``at_grid_edge`` names
    the gains the search left at an end of its last grid (not converged there)."""
    out = {"folder": design["folder"], "controllers": {}}
    for name, doc in design["controllers"].items():
        v = doc["validation"]
        need = v["percentile"] / 100.0
        out["controllers"][name] = {
            "gains": doc["gains"], "riccati": doc.get("riccati"),
            "search_samples": doc.get("samples"), "duration": doc.get("duration"),
            "validation_samples": v["samples"], "failed": v["failed"],
            "threshold": v["threshold"], "percentile": v["percentile"],
            "fraction_below_threshold": v["fraction_below_threshold"],
            "percentile_error": v["objective"], "median_error": v["median"],
            "worst_error": v["worst"], "peak_torque_ratio_max": v["peak_torque_ratio_max"],
            "saturated_fraction_max": v["saturated_fraction_max"],
            "tracks_well": bool(v["fraction_below_threshold"] >= need),
            "at_grid_edge": _at_grid_edge(doc)}
    c = out["controllers"]
    if "hybrid" in c and "computed_torque" in c:
        h, ct = c["hybrid"], c["computed_torque"]
        se = math.sqrt(sum(x["fraction_below_threshold"] * (1 - x["fraction_below_threshold"])
                           / max(x["validation_samples"], 1) for x in (h, ct)))
        diff = h["fraction_below_threshold"] - ct["fraction_below_threshold"]
        out["hybrid_beats_computed_torque"] = bool(h["percentile_error"]
                                                   < ct["percentile_error"])
        out["fraction_difference"] = diff
        out["fraction_difference_standard_error"] = se
        out["difference_within_sampling_error"] = bool(abs(diff) <= 2 * se)
    return out


def _at_grid_edge(doc: dict) -> list:
    """The gains whose chosen value is an end of the last round's grid: there the search
    has not bracketed its optimum (a wider box might do better)."""
    hist = [h for h in doc.get("history", []) if isinstance(h, dict) and "round" in h]
    if not hist:
        return []
    last = max(h["round"] for h in hist)
    edge = []
    for g, x in doc["gains"].items():
        vals = [h[g] for h in hist if h["round"] == last and g in h]
        if vals and len(set(vals)) > 1 and (math.isclose(x, min(vals), rel_tol=1e-9)
                                            or math.isclose(x, max(vals), rel_tol=1e-9)):
            edge.append(g)
    return edge

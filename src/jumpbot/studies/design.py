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
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..outputs import atomic_write, atomic_write_text
from .runner import connect, run_study
from .spec import parse_study, study_toml

__all__ = ["design", "Search", "Validation", "Execution", "DesignResult", "CLAIM_UNCERTAINTY",
           "GAINS", "DEFAULT_BOX", "load_design", "design_answer", "write_comparison"]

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


@dataclass(frozen=True)
class Search:
    """How the gains are searched and scored.

    Attributes
    ----------
    samples : int >= 1
        Draws of the uncertainty per gain point (default 16), the same draws for every
        point of a round (seed ``seed``).
    seed : int
        Seed of the search's draws (default 0; the validation draws with seed + 1000).
    uncertainty : dict, optional
        ``[vary]`` tables of uncertainty parameters (default :data:`CLAIM_UNCERTAINTY`).
    box : dict, optional
        {gain: (low, high)} of the first grid (default :data:`DEFAULT_BOX`, per gain).
    points : int >= 2
        Grid points per gain and round (default 3), log-spaced.
    rounds : int >= 1
        Rounds (default 2); each centres a grid of half the log step on the best point so
        far.
    percentile : float in (0, 100]
        The objective: this percentile of ``metric`` over the draws (default 95; 100: the
        worst case; a failed sample counts as infinite).
    metric : str
        The tracking metric (default ``rms_second_half``, rad).
    """

    samples: int = 16
    seed: int = 0
    uncertainty: dict | None = None
    box: dict | None = None
    points: int = 3
    rounds: int = 2
    percentile: float = 95.0
    metric: str = "rms_second_half"

    def __post_init__(self) -> None:
        if not 0 < self.percentile <= 100:
            raise InputError(f"percentile = {self.percentile!r}: must be in (0, 100]")
        for name, lo in (("points", 2), ("rounds", 1), ("samples", 1)):
            _whole(name, getattr(self, name), lo)


@dataclass(frozen=True)
class Validation:
    """The out-of-sample check of the chosen gains.

    Attributes
    ----------
    samples : int >= 0
        Fresh draws (seed + 1000) the chosen gains are run on (default 100; 0: none).
    threshold : float, rad
        "Tracks well": the metric below it (default 0.05).
    """

    samples: int = 100
    threshold: float = 0.05

    def __post_init__(self) -> None:
        _whole("validate", self.samples, 0)


@dataclass(frozen=True)
class Execution:
    """Where and how the studies of a design run.

    Attributes
    ----------
    chunk_size : int
        Samples per study chunk, one Dask task each (default 8).
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a running Dask scheduler; default a LocalCluster, one for
        every round and the validation.
    workers : int, optional
        LocalCluster worker processes (default: the cores).
    progress : bool
        A progress bar per study on stderr.
    log : callable ``(str) -> None``, optional
        Receives a line per round and one for the validation.
    """

    chunk_size: int = 8
    scheduler: str | None = None
    workers: int | None = None
    progress: bool = False
    log: Callable[[str], None] | None = None


def _whole(name, v, lo):
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise InputError(f"{name} = {v!r}: must be a whole number >= {lo}")


def _same(a, b) -> bool:
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return a == b


def _controller(controller) -> tuple[str, str, float | None]:
    """(name, riccati, attenuation) of ``controller``: a name, or a ControllerSettings of
    which only these three may differ from the defaults (the search sets the gains)."""
    from ..sim.tracking import ControllerSettings

    if not isinstance(controller, ControllerSettings):
        name, riccati, attenuation = controller, "care", None
    else:
        default = ControllerSettings(controller.name)
        changed = [f.name for f in fields(ControllerSettings)
                   if f.name not in ("name", "riccati", "attenuation")
                   and not _same(getattr(controller, f.name), getattr(default, f.name))]
        if changed:
            raise InputError(f"controller: {', '.join(changed)} set; a design takes a "
                             "ControllerSettings' name, riccati and attenuation only (the "
                             "search sets Kp, Kv and Gamma, the rest stay at their defaults)")
        name, riccati, attenuation = controller.name, controller.riccati, controller.attenuation
    if name not in GAINS:
        raise InputError(f"controller = {name!r}: must be one of {', '.join(GAINS)}")
    return name, riccati, attenuation


def design(controller="hybrid", out=None, *, robot: str = "paper", duration: float = 20.0,
           search: Search | None = None, validation: Validation | None = None,
           execution: Execution | None = None) -> DesignResult:
    """Search ``controller``'s gains (see the module docstring); results under ``out``.

    Parameters
    ----------
    controller : {"hybrid", "computed_torque"} or ControllerSettings
        The controller whose gains are searched; a
        :class:`~jumpbot.sim.tracking.ControllerSettings` gives the hybrid's Riccati form
        and rho (``riccati``, ``attenuation``; default "care"), its other fields left at
        their defaults.
    out : path
        Folder of the rounds, the validation study, design.json and design.png.
    robot : str
        The robot of every tracking run (default "paper").
    duration : float, s
        Length of every tracking run (default 20; the default metric is over its second
        half).
    search : Search, optional
        Draws, grid and objective (default :class:`Search`'s).
    validation : Validation, optional
        The out-of-sample check (default 100 fresh draws, threshold 0.05 rad).
    execution : Execution, optional
        Chunks, scheduler, workers, progress bar and log (default a LocalCluster on every
        core, 8 samples a chunk, quiet).
    """
    name, riccati, attenuation = _controller(controller)
    search = Search() if search is None else search
    validation = Validation() if validation is None else validation
    execution = Execution() if execution is None else execution
    for label, obj, cls in (("search", search, Search), ("validation", validation, Validation),
                            ("execution", execution, Execution)):
        if not isinstance(obj, cls):
            raise InputError(f"{label} = {obj!r}: must be a jumpbot.studies.design.{cls.__name__}")
    if out is None:
        raise InputError("design needs an output folder (out=...)")
    out = Path(out)
    box = {**DEFAULT_BOX, **(search.box or {})}
    for g in GAINS[name]:
        lo, hi = box[g]
        if not 0 < lo < hi:
            raise InputError(f"{g} range ({lo}, {hi}): must be 0 < low < high")
    unc = CLAIM_UNCERTAINTY if search.uncertainty is None else search.uncertainty
    fixed = {"robot": robot, "controller": name, "duration": float(duration),
             "servo": True, "riccati": riccati}
    if attenuation is not None:
        fixed["attenuation"] = float(attenuation)
    names = GAINS[name]
    bounds = {g: tuple(map(float, box[g])) for g in names}
    out.mkdir(parents=True, exist_ok=True)
    # one cluster for every round and the validation (a LocalCluster starts in seconds)
    client, cluster = connect(execution.scheduler, execution.workers)
    address = execution.scheduler or cluster.scheduler_address
    run = replace(execution, scheduler=address, workers=None)
    try:
        history, best, best_val = _search(name, out, fixed, unc, names, bounds, search, run)
        result = DesignResult(name, best, best_val, history)
        if validation.samples:
            _validate(result, out, fixed, unc, search, validation, run)
        doc = {"controller": name, "gains": best, "search_objective": best_val,
               "metric": search.metric, "percentile": search.percentile, "riccati": riccati,
               "attenuation": attenuation, "samples": search.samples, "seed": search.seed,
               "points": search.points, "rounds": search.rounds, "duration": duration,
               "uncertainty": unc, "validation": result.validation, "history": history}
        atomic_write_text(out / "design.json", json.dumps(doc, indent=2, default=str) + "\n")
        return result
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _search(name, out, fixed, unc, names, bounds, search: Search, run: Execution):
    """The search's rounds (one study each, in ``out / round-<k>``): (history, best gains,
    best objective). ``bounds`` is updated round by round."""
    history = []
    best, best_val = None, math.inf
    metric, points = search.metric, search.points
    for k in range(search.rounds):
        vary = {g: {"grid": list(bounds[g]), "count": points, "scale": "log"} for g in names}
        data = {"scenario": "track", "samples": search.samples, "seed": search.seed,
                "sampling": "lhs", "chunk_size": run.chunk_size,
                "metrics": [metric, "peak_torque_ratio", "saturated_fraction"],
                "fixed": fixed, "vary": {**vary, **unc}}
        study = parse_study(data, source=f"design round {k + 1}")
        if run.log:
            run.log(f"design {name}: round {k + 1}/{search.rounds}: "
                    + ", ".join(f"{g} in [{bounds[g][0]:.4g}, {bounds[g][1]:.4g}]"
                                for g in names)
                    + f", {study.n_samples} runs")
        res = run_study(study, out / f"round-{k + 1}", scheduler=run.scheduler,
                        workers=run.workers, progress=run.progress,
                        source_text=study_toml(data))
        df = res.results
        vals = df[metric].where(df["error"].isna(), np.inf).astype(float)
        scores = vals.groupby([df[g] for g in names]).apply(
            lambda v: _objective(v.to_numpy(), search.percentile))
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
    return history, best, best_val


def _validate(result: DesignResult, out, fixed, unc, search: Search, validation: Validation,
              run: Execution) -> None:
    """The chosen gains on fresh draws (``out / validate``): ``result.validation`` and
    ``result.validation_table``."""
    metric, best = search.metric, result.gains
    data = {"scenario": "track", "samples": validation.samples, "seed": search.seed + 1000,
            "sampling": "lhs", "chunk_size": run.chunk_size,
            "metrics": [metric, "rms", "peak_torque_ratio", "saturated_fraction"],
            "fixed": {**fixed, **best}, "vary": dict(unc)}
    study = parse_study(data, source="design validation")
    if run.log:
        run.log(f"design {result.controller}: validating "
                + ", ".join(f"{g} = {v:.4g}" for g, v in best.items())
                + f" on {validation.samples} fresh draws")
    res = run_study(study, out / "validate", scheduler=run.scheduler, workers=run.workers,
                    progress=run.progress, source_text=study_toml(data))
    df = res.results
    v = df[metric].where(df["error"].isna(), np.inf).astype(float).to_numpy()
    threshold = validation.threshold
    result.validation = {
        "samples": int(v.size), "failed": int(df["error"].notna().sum()),
        "fraction_below_threshold": float(np.mean(v < threshold)),
        "threshold": threshold, "percentile": search.percentile,
        "objective": _objective(v, search.percentile), "median": float(np.median(v)),
        "worst": float(np.max(v)),
        "peak_torque_ratio_max": float(df["peak_torque_ratio"].max()),
        "saturated_fraction_max": float(df["saturated_fraction"].max())}
    result.validation_table = df


def write_comparison(results: list[DesignResult], path, threshold: float = 0.05,
                     metric: str = "rms_second_half") -> Path:
    """design.png: the validation ECDF of ``metric`` per controller, threshold marked."""
    from ..viz.study_plots import design_figure, png_bytes
    fig = design_figure(results, threshold, metric)
    data = png_bytes(fig)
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

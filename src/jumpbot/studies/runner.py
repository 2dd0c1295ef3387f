"""Running a study on Dask (``dask.distributed``): chunks as tasks, results as Parquet files.

:func:`run_study` checks the study folder, connects to a scheduler (``scheduler=
"tcp://HOST:PORT"``: an existing cluster, used unchanged) or starts a ``LocalCluster`` of
``workers`` processes with one thread each (default: the machine's cores), submits one
task per *missing* chunk (:func:`run_chunk`: the scenario's batch runner on the chunk's
samples) and writes each finished chunk on arrival, from the client, as its own Parquet
file (:class:`~jumpbot.studies.store.StudyFolder`). A task whose worker dies is re-run by
the scheduler on another worker; its result is written once (a chunk file already there is
never rewritten). When every chunk is there the results table is assembled, checked to hold
every sample exactly once, and written with the folder's manifest.

Killed at any moment and run again, it finishes the missing chunks only. The numba kernels
are compiled once per worker process and loaded from numba's disk cache after that.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..errors import InputError
from ..outputs import FolderLock
from .spec import Study
from .store import StudyFolder

__all__ = ["run_study", "run_chunk", "StudyRun", "connect", "DELAY_ENV"]

DELAY_ENV = "JUMPBOT_STUDY_CHUNK_DELAY"
"""Test hook: seconds each chunk task sleeps before it runs (to kill a run mid-way)."""


@dataclass
class StudyRun:
    """What :func:`run_study` did: the folder, the table and the counts."""

    folder: Path
    results: pd.DataFrame
    chunks_total: int
    chunks_run: int
    samples_run: int
    wall_time_s: float
    failed: int


def run_chunk(study: Study, index: int, threads: int = 1) -> pd.DataFrame:
    """The rows of chunk ``index``: sample id, varied parameters, metrics, valid, error."""
    delay = float(os.environ.get(DELAY_ENV, "0") or 0)
    if delay > 0:
        time.sleep(delay)
    from .scenarios import SCENARIOS
    scen = SCENARIOS[study.scenario]
    start, stop = study.chunk_rows(index)
    table = study.table().iloc[start:stop]
    names = [a.name for a in study.axes]
    rows = [{k: (v.item() if hasattr(v, "item") else v) for k, v in zip(names, r, strict=True)}
            for r in table[names].itertuples(index=False, name=None)] if names else \
        [{} for _ in range(stop - start)]
    t0 = time.perf_counter()
    try:
        out = scen.run(study.fixed, rows, study.metrics, threads)
    except Exception as exc:  # a whole-chunk failure: every sample a row with the error
        msg = f"{exc.__class__.__name__}: {exc}".splitlines()[0]
        out = [{**{m: float("nan") for m in study.metrics}, "valid": False, "error": msg}
               for _ in rows]
    wall = time.perf_counter() - t0
    df = table.reset_index(drop=True).copy()
    res = pd.DataFrame(out, columns=[*study.metrics, "valid", "error"])
    for c in res.columns:
        df[c] = res[c].to_numpy()
    df["error"] = df["error"].astype(object).where(df["error"].notna(), None)
    df["chunk"] = index
    df["chunk_wall_time_s"] = wall
    return df


def connect(scheduler: str | None, workers: int | None):
    """(client, cluster or None): a running scheduler, checked now, or a new LocalCluster."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - a dependency
        raise InputError("studies need dask.distributed: pip install 'dask[distributed]'") \
            from None
    if scheduler is not None:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise InputError(f"--scheduler {scheduler!r}: expected an address such as "
                             "tcp://127.0.0.1:8786")
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot reach it "
                             f"({exc.__class__.__name__}); start one with 'dask scheduler' "
                             "or leave --scheduler out for a local cluster") from None
        except ValueError as exc:
            raise InputError(f"--scheduler {scheduler!r}: {str(exc).splitlines()[0]}") from None
    n = workers or os.cpu_count() or 1
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"--workers {workers!r}: must be a whole number >= 1")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


class _Progress:
    """A one-line progress bar on stderr: chunks, samples, rate, time left."""

    def __init__(self, total_samples: int, total_chunks: int, done_chunks: int,
                 stream=None, width: int = 28):
        self.total, self.chunks, self.done_chunks = total_samples, total_chunks, done_chunks
        self.samples = 0
        self.t0 = time.perf_counter()
        self.stream, self.width = stream or sys.stderr, width
        self.todo = None

    def update(self, done_chunks: int, new_samples: int, todo_samples: int) -> None:
        self.done_chunks = done_chunks
        self.samples += new_samples
        dt = max(time.perf_counter() - self.t0, 1e-9)
        rate = self.samples / dt
        left = (todo_samples - self.samples) / rate if rate > 0 else float("nan")
        frac = done_chunks / self.chunks if self.chunks else 1.0
        bar = "#" * int(round(frac * self.width))
        eta = "--:--" if left != left else f"{int(left) // 60:d}:{int(left) % 60:02d}"
        self.stream.write(f"\r[{bar:<{self.width}}] {done_chunks}/{self.chunks} chunks  "
                          f"{rate:.3g} samples/s  {eta} left ")
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


def run_study(study: Study, out, *, scheduler: str | None = None, workers: int | None = None,
              progress: bool = False, source_text: str | None = None,
              log: Callable[[str], None] | None = None) -> StudyRun:
    """Run ``study`` into the folder ``out`` (resuming it), on Dask; returns :class:`StudyRun`.

    Parameters
    ----------
    study : Study
        From :func:`jumpbot.studies.load_study`.
    out : path
        The study folder (created; a folder of another study or of other files is refused;
        one being written by another run is refused).
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a running Dask scheduler (checked before anything is
        written); default a LocalCluster on this machine.
    workers : int, optional
        LocalCluster worker processes (default: the number of cores).
    progress : bool
        A progress bar on stderr.
    source_text : str, optional
        The study file's text, kept in ``study.json`` (so ``study show`` can re-read it).
    """
    t0 = time.perf_counter()
    folder = StudyFolder(out, study)
    folder.check()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    lock = FolderLock(Path(os.path.abspath(out)), Path(out))
    lock.acquire()
    client = cluster = None
    try:
        pending = folder.missing() if (Path(out) / "chunks").is_dir() else [0]
        if pending or scheduler is not None:  # a finished study needs no local cluster
            client, cluster = connect(scheduler, workers)
        if source_text is None and Path(study.source).is_file():
            source_text = Path(study.source).read_text(encoding="utf-8-sig")
        if source_text is None:
            raise InputError("run_study needs the study's source text (source_text=...) when "
                             "the study was not read from a file")
        folder.start(source_text)
        missing = folder.missing()
        if missing and client is None:
            client, cluster = connect(scheduler, workers)
        total = study.n_chunks
        todo_samples = sum(study.chunk_rows(i)[1] - study.chunk_rows(i)[0] for i in missing)
        if log:
            log(f"study {study.name!r}: {study.n_samples} samples in {total} chunks; "
                f"{total - len(missing)} already done, {len(missing)} to run on "
                + (f"{len(client.scheduler_info().get('workers', {}))} workers" if client
                   else "no workers (nothing to run)"))
        bar = _Progress(study.n_samples, total, total - len(missing)) if progress else None
        samples_run = 0
        if missing:
            from dask.distributed import as_completed
            futs = {client.submit(run_chunk, study, i, key=f"jumpbot-study-{study.chunk_key(i)}",
                                  pure=False): i for i in missing}
            done = total - len(missing)
            for fut in as_completed(futs):
                i = futs[fut]
                df = fut.result()
                folder.write_chunk(i, df)
                done += 1
                samples_run += len(df)
                if bar:
                    bar.update(done, len(df), todo_samples)
            if bar:
                bar.close()
        table = folder.assemble()
        folder.finish(table, "study run", {"study": study.source, "scheduler": scheduler,
                                            "workers": workers, "digest": study.digest()})
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        lock.release()
    failed = int(table["error"].notna().sum())
    return StudyRun(Path(out), table, study.n_chunks, len(missing), samples_run,
                    time.perf_counter() - t0, failed)

"""The study folder: one Parquet file per finished chunk, resumable, nothing twice.

Layout of ``DIR`` (``jumpbot study run study.toml --out DIR``)::

    study.json         the study as run (canonical form, digest, source text)
    samples.parquet    every sample's id and varied parameters
    chunks/chunk-<index>-<hash>.parquet   one per finished chunk; <hash> is
                       sha256(study digest, index): a chunk of another study never matches
    results.parquet    every sample exactly once (written when all chunks are there)
    manifest.json      command, options, versions, every file with its sha256
    show/              figures and summary of ``jumpbot study show DIR`` (swapped in whole)

Every file is written to a temporary name in its folder and renamed
(:func:`jumpbot.outputs.atomic_write`), so a kill at any moment leaves whole files only
(and at most a stray ``.NAME.tmp-*``, ignored here). A folder holds one study: a run of a
different study on it is refused. A second writer is refused by the folder's lock.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from ..errors import InputError
from ..outputs import manifest_record, atomic_write, atomic_write_text
from .spec import Study

__all__ = ["StudyFolder"]

STUDY_FILE, SAMPLES, RESULTS, MANIFEST = "study.json", "samples.parquet", "results.parquet", \
    "manifest.json"
CHUNKS = "chunks"


class StudyFolder:
    """Paths and reads/writes of one study folder (see the module docstring)."""

    def __init__(self, path, study: Study | None = None):
        self.path = Path(path)
        self.study = study

    # -- paths ---------------------------------------------------------------------
    def chunk_path(self, index: int) -> Path:
        return self.path / CHUNKS / f"chunk-{index:06d}-{self.study.chunk_key(index)}.parquet"

    def done(self) -> set[int]:
        """Indices of the chunks whose file is there (and named for this study)."""
        return {i for i in range(self.study.n_chunks) if self.chunk_path(i).is_file()}

    def missing(self) -> list[int]:
        done = self.done()
        return [i for i in range(self.study.n_chunks) if i not in done]

    # -- checks --------------------------------------------------------------------
    def check(self) -> None:
        """Refuse a folder that holds another study or files no study run wrote."""
        p = self.path
        if p.exists() and not p.is_dir():
            raise InputError(f"--out {p}: is a file, not a folder")
        if not p.is_dir():
            return
        sj = p / STUDY_FILE
        if sj.is_file():
            try:
                old = json.loads(sj.read_text())
            except (OSError, ValueError):
                raise InputError(f"{sj}: unreadable; remove the folder or choose another "
                                 "--out") from None
            if old.get("digest") != self.study.digest():
                raise InputError(f"--out {p}: holds another study ({old.get('name')!r}, digest "
                                 f"{str(old.get('digest'))[:12]}); choose another folder or "
                                 "remove it")
            return
        others = [x.name for x in p.iterdir() if not x.name.startswith(".")]
        if others:
            raise InputError(f"--out {p}: the folder exists and holds files that are not a "
                             f"jumpbot study ({', '.join(sorted(others)[:3])}); choose another "
                             "folder")

    # -- writing -------------------------------------------------------------------
    def start(self, source_text: str | None) -> None:
        """Create the folder, ``study.json`` and ``samples.parquet`` (once)."""
        (self.path / CHUNKS).mkdir(parents=True, exist_ok=True)
        s = self.study
        if not (self.path / STUDY_FILE).is_file():
            doc = {"name": s.name, "digest": s.digest(), "n_samples": s.n_samples,
                   "n_chunks": s.n_chunks, "study": s.canonical(), "source": s.source,
                   "source_text": source_text}
            atomic_write_text(self.path / STUDY_FILE, json.dumps(doc, indent=2, default=str)
                              + "\n")
        if not (self.path / SAMPLES).is_file():
            table = s.table()
            atomic_write(self.path / SAMPLES, lambda p: table.to_parquet(p, index=False))

    def write_chunk(self, index: int, df: pd.DataFrame) -> Path:
        """Chunk ``index``'s rows, atomically; a chunk already there is left as it is."""
        p = self.chunk_path(index)
        if p.is_file():
            return p
        return atomic_write(p, lambda t: df.to_parquet(t, index=False))

    def assemble(self) -> pd.DataFrame:
        """Every chunk read back; checks that each sample is there exactly once."""
        s = self.study
        parts = [pd.read_parquet(self.chunk_path(i)) for i in range(s.n_chunks)]
        df = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
        ids = df["sample"].to_numpy()
        if len(ids) != s.n_samples or len(set(ids.tolist())) != s.n_samples:
            raise InputError(f"{self.path}: the chunks hold {len(ids)} rows for "
                             f"{s.n_samples} samples ({len(set(ids.tolist()))} distinct): "
                             "remove the chunks folder and run again")
        return df.sort_values("sample", kind="stable").reset_index(drop=True)

    def finish(self, df: pd.DataFrame, command: str, options: dict) -> None:
        """``results.parquet`` and ``manifest.json``, each atomically."""
        atomic_write(self.path / RESULTS, lambda p: df.to_parquet(p, index=False))
        man = manifest_record(self.path, command, options)
        atomic_write_text(self.path / MANIFEST, json.dumps(man, indent=2, default=str) + "\n")

    # -- reading -------------------------------------------------------------------
    @classmethod
    def open(cls, path) -> StudyFolder:
        """A finished or partial study folder, for :func:`jumpbot.studies.summarize`."""
        p = Path(path)
        sj = p / STUDY_FILE
        if not sj.is_file():
            raise InputError(f"{p}: not a study folder (no {STUDY_FILE}); run "
                             "'jumpbot study run STUDY --out DIR' first")
        from .spec import parse_study
        doc = json.loads(sj.read_text())
        text = doc.get("source_text")
        if text is None:
            raise InputError(f"{sj}: has no source_text")
        import tomllib
        study = parse_study(tomllib.loads(text), source=doc.get("source", str(p)))
        return cls(p, study)

    def results(self) -> pd.DataFrame:
        """The results table: ``results.parquet``, or the chunks there so far."""
        r = self.path / RESULTS
        if r.is_file():
            return pd.read_parquet(r)
        parts = [pd.read_parquet(self.chunk_path(i)) for i in sorted(self.done())]
        if not parts:
            raise InputError(f"{self.path}: no finished chunk yet")
        return pd.concat(parts, ignore_index=True).sort_values("sample").reset_index(drop=True)

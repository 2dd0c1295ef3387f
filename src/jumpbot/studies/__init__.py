"""Studies at scale: Monte Carlo robustness, sweeps and gain design, on Dask, resumable.

A study is a TOML file (:mod:`.spec`): a scenario (``track``, ``impact``, ``jump``,
:mod:`.scenarios`), fixed settings, varied parameters (grids, lists, ranges drawn at random
or by Latin hypercube with a seed) and metrics. :func:`run_study` (:mod:`.runner`) runs it
in chunks on ``dask.distributed`` into a resumable folder of Parquet chunk files
(:mod:`.store`); :func:`summarize` (:mod:`.summary`) reads the table back. Tracking chunks
run through :func:`track_batch` (:mod:`.batch`); :func:`design` (:mod:`.design`) searches
controller gains with the same machinery.
"""

from .batch import BatchResult, TrackRun, track_batch
from .design import DesignResult, design
from .runner import StudyRun, run_chunk, run_study
from .spec import Axis, Study, load_study, parse_study
from .store import StudyFolder

__all__ = ["Axis", "BatchResult", "DesignResult", "Study", "StudyFolder", "StudyRun", "TrackRun",
           "design", "load_study", "parse_study", "run_chunk", "run_study", "track_batch"]

"""``jumpbot study run|show``: studies at scale on Dask, resumable (jumpbot.studies)."""

from __future__ import annotations

import sys

from ..errors import InputError


def register(sub) -> None:
    p = sub.add_parser(
        "study", help="run a study file on Dask (resumable) or show its results",
        description="Studies: Monte Carlo robustness and sweeps of tracking, impacts and "
        "jumps, from a study.toml (see examples/studies/). 'run' splits the samples into "
        "chunks, runs them on dask.distributed (a LocalCluster here, or --scheduler) and "
        "writes each finished chunk as its own Parquet file: run it again after a kill "
        "and only the missing chunks run. 'show' prints the summary and writes figures "
        "into DIR/show.")
    s = p.add_subparsers(dest="study_command", metavar="ACTION")
    s.required = True
    r = s.add_parser("run", help="run (or finish) a study into a folder",
                     description="Run STUDY into --out DIR; every sample ends up in "
                     "DIR/results.parquet exactly once; a failed sample is a row with its "
                     "error. A bad study file or an unreachable scheduler is refused (exit 2) "
                     "before any work starts.")
    r.add_argument("study", metavar="STUDY", help="study file (TOML)")
    r.add_argument("--out", required=True, metavar="DIR", help="study folder (resumed if it "
                   "holds this study; refused if it holds another)")
    r.add_argument("--scheduler", metavar="ADDR", default=None,
                   help="tcp://HOST:PORT of a running Dask scheduler (default: a LocalCluster "
                        "on this machine)")
    r.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                   help="LocalCluster worker processes (default: the number of cores)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    r.set_defaults(func=run)
    sh = s.add_parser("show", help="print a study's summary and write its figures",
                      description="Print the summary of DIR (metric statistics, the "
                      "parameters that matter most, the failures) and write DIR/show/ "
                      "(summary.md, summary.json, distributions.png, importance.png, "
                      "failures.png, manifest.json), swapped in whole.")
    sh.add_argument("dir", metavar="DIR", help="a study folder of 'jumpbot study run'")
    sh.set_defaults(func=show)


def _positive_int(text: str) -> int:
    import argparse
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be >= 1")
    return v


def run(args) -> int:
    from ..studies import load_study, run_study
    study = load_study(args.study)
    if args.scheduler is not None and args.workers is not None:
        raise InputError("--workers sizes the local cluster; with --scheduler the cluster's "
                         "own workers run the study: give one of the two")
    res = run_study(study, args.out, scheduler=args.scheduler, workers=args.workers,
                    progress=not args.no_progress,
                    log=lambda s: print(s, file=sys.stderr, flush=True))
    print(f"study {study.name!r}: {len(res.results)} samples ({res.samples_run} run now, "
          f"{res.chunks_total - res.chunks_run} of {res.chunks_total} chunks were already "
          f"done), {res.failed} failed, in {res.wall_time_s:.1f} s; table: "
          f"{res.folder / 'results.parquet'}")
    return 0


def show(args) -> int:
    from ..studies.store import StudyFolder
    from ..studies.summary import summarize, summary_text
    from ..viz.study_plots import write_show
    folder = StudyFolder.open(args.dir)
    df = folder.results()
    s = summarize(df, folder.study)
    text = summary_text(s)
    print(text)
    files = write_show(args.dir, df, s, text, folder.study)
    print(f"wrote {len(files)} files to {folder.path / 'show'} (with manifest.json)")
    return 0

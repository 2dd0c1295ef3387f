"""Studies on a real dask.distributed LocalCluster: every sample exactly once, through a
worker killed mid-study and a client killed with SIGKILL and run again."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

distributed = pytest.importorskip("distributed")

from jumpbot.errors import InputError  # noqa: E402
from jumpbot.studies import load_study, run_chunk, run_study  # noqa: E402
from jumpbot.studies.runner import DELAY_ENV  # noqa: E402
from jumpbot.studies.store import StudyFolder  # noqa: E402

STUDY = """\
scenario = "track"
samples = {samples}
seed = 5
chunk_size = 1
metrics = ["rms", "rms_second_half", "peak_torque", "steps"]

[fixed]
controller = "hybrid"
duration = 0.5
uncertainty = "default"

[vary]
mass = {{ range = [0.8, 1.2] }}
payload = {{ range = [0.0, 0.01] }}
"""
DELAY = 0.25  # s each chunk sleeps on the workers: long enough to kill the run mid-way
JUMPBOT = [sys.executable, "-m", "jumpbot"]
VOLATILE = ["chunk_wall_time_s"]


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes (one thread each) whose chunks sleep DELAY s first."""
    old = os.environ.get(DELAY_ENV)
    os.environ[DELAY_ENV] = str(DELAY)  # the spawned workers inherit it
    from dask.distributed import LocalCluster
    try:
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=50) as c:
            yield c
    finally:
        if old is None:
            os.environ.pop(DELAY_ENV, None)
        else:
            os.environ[DELAY_ENV] = old


def _study(tmp_path, samples=12):
    f = tmp_path / "study.toml"
    f.write_text(STUDY.format(samples=samples))
    return f


def _reference(study):
    """The table of an uninterrupted run, chunk by chunk in this process (no Dask)."""
    return pd.concat([run_chunk(study, i) for i in range(study.n_chunks)], ignore_index=True)


def _same(a: pd.DataFrame, b: pd.DataFrame):
    pd.testing.assert_frame_equal(a.drop(columns=VOLATILE).reset_index(drop=True),
                                  b.drop(columns=VOLATILE).reset_index(drop=True))


def _wait_for_chunks(folder: Path, k: int, proc=None, timeout=120.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        n = len(list((folder / "chunks").glob("chunk-*.parquet"))) \
            if (folder / "chunks").is_dir() else 0
        if n >= k:
            return n
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run ended early: {proc.communicate()}")
        time.sleep(0.02)
    raise AssertionError(f"no {k} chunks within {timeout} s")


def test_study_on_the_cluster_equals_the_chunks_run_here(cluster, tmp_path):
    f = _study(tmp_path, samples=4)
    study = load_study(f)
    res = run_study(study, tmp_path / "out", scheduler=cluster.scheduler_address)
    assert res.chunks_run == study.n_chunks == 4 and res.failed == 0
    _same(res.results, _reference(study))
    # nothing to do the second time; the table is the same
    again = run_study(study, tmp_path / "out", scheduler=cluster.scheduler_address)
    assert again.chunks_run == 0
    _same(again.results, res.results)
    assert (tmp_path / "out" / "manifest.json").is_file()


def test_worker_killed_mid_study_every_sample_once(cluster, tmp_path):
    study = load_study(_study(tmp_path, samples=8))
    out = tmp_path / "out"
    from dask.distributed import Client
    with Client(cluster.scheduler_address) as c:
        pids = list(c.run(os.getpid).values())
    box = {}
    th = threading.Thread(target=lambda: box.setdefault(
        "res", run_study(study, out, scheduler=cluster.scheduler_address)))
    th.start()
    _wait_for_chunks(out, 2)
    os.kill(pids[0], signal.SIGKILL)  # the nanny starts a new worker; its task runs again
    th.join(timeout=180)
    assert not th.is_alive()
    res = box["res"]
    ids = res.results["sample"].tolist()
    assert sorted(ids) == list(range(8)) and len(set(ids)) == 8
    _same(res.results, _reference(study))
    with Client(cluster.scheduler_address) as c:  # the killed worker was replaced
        c.wait_for_workers(2, timeout=60)
        assert pids[0] not in c.run(os.getpid).values()


def test_client_sigkilled_and_rerun_runs_only_the_missing_chunks(cluster, tmp_path):
    f = _study(tmp_path, samples=8)
    study = load_study(f)
    out = tmp_path / "out"
    cmd = JUMPBOT + ["study", "run", str(f), "--out", str(out), "--scheduler",
                     cluster.scheduler_address]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        _wait_for_chunks(out, 2, proc)
        # a second writer on the folder meanwhile is refused at once
        with pytest.raises(InputError, match="being written by another jumpbot run"):
            run_study(study, out, scheduler=cluster.scheduler_address)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    folder = StudyFolder(out, study)
    before = {p.name: p.stat().st_mtime_ns for p in (out / "chunks").glob("chunk-*.parquet")}
    assert 2 <= len(before) < study.n_chunks, "killed too late to test a resume"
    assert not (out / "results.parquet").exists()
    # the kill left whole files only: every chunk there reads back
    for i in folder.done():
        assert len(pd.read_parquet(folder.chunk_path(i))) == 1
    # run it again: only the missing chunks run, the ones there are not rewritten
    r = subprocess.run(cmd + ["--no-progress"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"{len(before)} of {study.n_chunks} chunks were already done" in r.stdout
    after = {p.name: p.stat().st_mtime_ns for p in (out / "chunks").glob("chunk-*.parquet")}
    assert len(after) == study.n_chunks
    assert all(after[k] == v for k, v in before.items())
    table = pd.read_parquet(out / "results.parquet")
    assert table["sample"].tolist() == list(range(8))
    _same(table, _reference(study))


def test_cli_local_cluster_progress_show_and_refusals(tmp_path, capsys):
    """The default LocalCluster (two workers), the progress bar, study show, refusals."""
    from jumpbot.cli import main
    f = _study(tmp_path, samples=4)
    out = tmp_path / "out"
    assert main(["study", "run", str(f), "--out", str(out), "--workers", "2"]) == 0
    cap = capsys.readouterr()
    assert "on 2 workers" in cap.err and "samples/s" in cap.err and "left" in cap.err
    assert "4 samples (4 run now" in cap.out
    assert main(["study", "show", str(out)]) == 0
    cap = capsys.readouterr()
    assert "4 of 4 samples, 0 failed" in cap.out and "importance" in cap.out
    for name in ("summary.md", "summary.json", "distributions.png", "importance.png",
                 "failures.png", "manifest.json"):
        assert (out / "show" / name).is_file()
    # another study on the same folder is refused, as is a folder of other files
    other = tmp_path / "other.toml"
    other.write_text(STUDY.format(samples=5))
    assert main(["study", "run", str(other), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds another study" in err[0]
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    assert main(["study", "run", str(f), "--out", str(tmp_path / "mine")]) == 2
    assert "not a jumpbot study" in capsys.readouterr().err
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"
    assert main(["study", "show", str(tmp_path / "mine")]) == 2

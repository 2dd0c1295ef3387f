"""Output folders survive a kill, a full disk and a second writer, and never mix two runs.

Real runs of ``python -m jumpbot shock --quick`` are killed with SIGKILL at named points of
the writer (``JUMPBOT_OUTPUTS_HOOK``, see :mod:`jumpbot.outputs`); the folder must then
hold the complete previous result or the complete new one (manifest, sizes and sha256).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.outputs import (
    HOOK_ENV,
    OutputFolder,
    atomic_write_text,
    git_commit,
    read_manifest,
    recover,
    verify,
)

QUICK = ["shock", "--quick"]


def _siblings(d: Path) -> list[str]:
    """Stage, old and lock entries left beside the folder ``d``."""
    return sorted(p.name for p in d.parent.iterdir() if p.name.startswith(f".{d.name}."))


def _speed(d: Path) -> float:
    return json.loads((d / "manifest.json").read_text())["options"]["speed"]


def _jumpbot(*argv, hook: str | None = None, **kw) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop(HOOK_ENV, None)
    if hook:
        env[HOOK_ENV] = hook
    return subprocess.Popen([sys.executable, "-m", "jumpbot", *argv], env=env,
                            stdout=subprocess.DEVNULL, **kw)


@pytest.fixture(scope="module")
def previous(tmp_path_factory):
    """A finished shock folder of an earlier run (speed 2), copied by each test."""
    d = tmp_path_factory.mktemp("prev") / "shock"
    assert main([*QUICK, "--out", str(d), "--speed", "2"]) == 0
    assert verify(d) == [] and _speed(d) == 2.0
    return d


@pytest.fixture
def folder(tmp_path, previous):
    d = tmp_path / "shock"
    shutil.copytree(previous, d)
    return d


# (where the run is killed, what the folder must hold afterwards); "two renames:" takes
# the swap's fallback path (a file system without an atomic exchange)
KILLS = [("file3", "old"),         # half the files written into the stage
         ("built", "old"),         # the stage complete with its manifest, not yet swapped
         ("exchange", "old"),      # just before the exchange
         ("swapped", "new"),       # new folder in place, old one not yet deleted
         ("two renames:renamed_old", "new"),  # between the renames: no folder until recovered
         ("two renames:swapped", "new")]


@pytest.mark.parametrize("point,expect", KILLS)
def test_a_killed_run_leaves_the_old_or_the_new_folder_complete(folder, point, expect):
    before = (folder / "manifest.json").read_text()
    fallback, _, point = point.rpartition(":")
    hook = ("exchange:fail," if fallback else "") + f"{point}:kill"
    p = _jumpbot(*QUICK, "--out", str(folder), "--speed", "1", hook=hook,
                 stderr=subprocess.DEVNULL)
    assert p.wait(timeout=120) == -signal.SIGKILL
    if fallback and point == "renamed_old":
        assert not folder.exists()  # killed between the two renames...
    else:
        assert verify(folder) == []  # ...anywhere else the folder is complete as it is
        assert _speed(folder) == (2.0 if expect == "old" else 1.0), point
    # the next reader (or writer) repairs what a kill between the renames left
    man = read_manifest(folder)
    assert verify(folder) == [], point
    assert man["options"]["speed"] == (2.0 if expect == "old" else 1.0), point
    if expect == "old":
        assert (folder / "manifest.json").read_text() == before
    assert _siblings(folder) == []  # no stage, old folder or lock left over


def test_recovery_finishes_a_complete_swap_or_restores_the_old_folder(folder, tmp_path):
    """The two states a kill between the renames can leave, as the next run finds them."""
    new = tmp_path / "new"
    with OutputFolder(new, command="shock", options={"speed": 1.0}) as f:
        f.write_text("summary.md", "new run")
    # the old folder renamed aside and a complete stage: the next writer finishes the swap
    os.rename(folder, folder.parent / ".shock.old-1-aa")
    shutil.copytree(new, folder.parent / ".shock.tmp-1-bb")
    shutil.copytree(new, folder.parent / ".shock.tmp-1-cc")
    os.remove(folder.parent / ".shock.tmp-1-cc" / "manifest.json")  # an unfinished stage
    with OutputFolder(folder, command="shock", options={"speed": 3.0}) as f:  # next writer
        assert _speed(folder) == 1.0 and (folder / "summary.md").read_text() == "new run"
        assert _siblings(folder) == [".shock.lock", f.stage.name]  # the rest cleaned up
    assert verify(folder) == [] and _speed(folder) == 3.0
    # only the old folder aside (the stage was not complete): a reader puts it back
    shutil.rmtree(folder)
    shutil.copytree(new, folder.parent / ".shock.old-2-dd")
    shutil.copytree(new, folder.parent / ".shock.tmp-2-ee")
    os.remove(folder.parent / ".shock.tmp-2-ee" / "summary.md")  # manifest lists a lost file
    assert "restored" in recover(folder)
    assert verify(folder) == [] and _speed(folder) == 1.0 and _siblings(folder) == []


def test_a_second_writer_is_refused_and_a_dead_writers_lock_does_not_block(folder, capsys):
    first = _jumpbot(*QUICK, "--out", str(folder), "--speed", "1", hook="locked:sleep=60",
                     stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        for line in first.stderr:  # wait until the first run holds the lock
            if "paused at locked" in line:
                break
            assert time.monotonic() - t0 < 60
        with pytest.raises(SystemExit) as info:
            raise SystemExit(main([*QUICK, "--out", str(folder), "--speed", "3"]))
        assert info.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "is being written by another jumpbot run" in err
        assert f"(pid {first.pid})" in err and str(folder) in err
        assert verify(folder) == [] and _speed(folder) == 2.0  # untouched
    finally:
        first.send_signal(signal.SIGKILL)  # dies holding the lock
        first.wait(timeout=30)
        first.stderr.close()
    assert main([*QUICK, "--out", str(folder), "--speed", "3"]) == 0  # a dead lock is no lock
    assert verify(folder) == [] and _speed(folder) == 3.0 and _siblings(folder) == []


def test_a_stale_lock_file_without_a_live_holder_does_not_block(tmp_path):
    d = tmp_path / "x"
    (tmp_path / ".x.lock").write_text("999999999\n")  # a pid that is not running
    with OutputFolder(d, command="test") as f:
        f.write_text("a.txt", "a")
    assert verify(d) == [] and _siblings(d) == []


def _enospc(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("target", ["parquet", "png"])
def test_a_full_disk_leaves_the_old_folder_intact_with_a_one_line_error(
        folder, monkeypatch, capsys, target):
    import pandas as pd

    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    if target == "parquet":  # the second file: the CSV is written, the Parquet half
        def half_parquet(self, path, **kw):
            Path(path).write_bytes(b"PAR1" + b"\0" * 1000)
            _enospc()
        monkeypatch.setattr(pd.DataFrame, "to_parquet", half_parquet)
    else:  # a figure half written
        real = Path.write_bytes

        def half(self, data):
            if self.suffix == ".png":
                real(self, data[: len(data) // 2])
                _enospc()
            return real(self, data)
        monkeypatch.setattr(Path, "write_bytes", half)
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main([*QUICK, "--out", str(folder), "--speed", "1"]))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err and "unchanged" in err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before
    assert verify(folder) == [] and _speed(folder) == 2.0 and _siblings(folder) == []


def test_stale_files_of_an_older_run_are_gone(tmp_path, capsys):
    # a folder as jumpbot 0.1 left it: an optimum.json and a truncated CSV
    d = tmp_path / "shock"
    d.mkdir()
    (d / "optimum.json").write_text("{}")
    (d / "shock_cases.csv").write_text("sweep,model\nposture,fri")
    assert main([*QUICK, "--out", str(d)]) == 0
    assert verify(d) == [] and not (d / "optimum.json").exists()
    names = {f["name"] for f in json.loads((d / "manifest.json").read_text())["files"]}
    assert names == {p.name for p in d.iterdir()} - {"manifest.json"}


def test_paper_without_the_sweep_drops_the_sweep_figure(tmp_path):
    # a finished paper folder of a run with the sweep (files as that run wrote them)
    d = tmp_path / "paper"
    with OutputFolder(d, command="paper", options={"duration": 20.0, "sweep": True}) as f:
        for name in ("fig_sweep.png", "fig_sweep.svg", "fig2_ct_exact.png"):
            f.write_bytes(name, b"old figure")
        f.write_json("metrics.json", {"duration": 20.0})
        f.write_text("report.html", "20 s per run")
    assert main(["paper", "--duration", "0.5", "--no-sweep", "--quiet", "--out", str(d)]) == 0
    assert not (d / "fig_sweep.png").exists() and not (d / "fig_sweep.svg").exists()
    assert verify(d) == [] and _siblings(d) == []
    m = json.loads((d / "metrics.json").read_text())
    assert m["duration"] == 0.5 and m["sweep"] == []
    assert "0.5 s per run" in (d / "report.html").read_text()  # report and metrics agree
    assert json.loads((d / "manifest.json").read_text())["options"]["duration"] == 0.5


def test_a_folder_of_other_files_is_refused_not_replaced(tmp_path, capsys):
    d = tmp_path / "thesis"
    d.mkdir()
    (d / "thesis.tex").write_text("years of work")
    assert main([*QUICK, "--out", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not jumpbot shock outputs" in err
    assert (d / "thesis.tex").read_text() == "years of work" and _siblings(d) == []


def test_an_error_inside_the_block_leaves_the_folder_as_it_was(tmp_path):
    d = tmp_path / "x"
    with OutputFolder(d, command="test", options={"run": 1}) as f:
        f.write_text("a.txt", "first")
    with pytest.raises(RuntimeError), OutputFolder(d, command="test") as f:
        f.write_text("a.txt", "second")
        f.write_text("b.txt", "second")
        raise RuntimeError("the study failed")
    assert (d / "a.txt").read_text() == "first" and not (d / "b.txt").exists()
    assert verify(d) == [] and _siblings(d) == []
    assert recover(d) is None  # nothing to repair


def test_manifest_lists_command_options_version_time_and_checksums(tmp_path):
    d = tmp_path / "x"
    with OutputFolder(d, command="test", options={"n": 3, "f": 0.5}) as f:
        f.write_json("m.json", {"v": float("inf")})
        f.write_bytes("sub/b.bin", b"\x00\x01")
    man = read_manifest(d)
    assert man["command"] == "test" and man["options"] == {"n": 3, "f": 0.5}
    assert man["jumpbot_version"] == jumpbot.__version__ and man["created_utc"].endswith("Z")
    assert [f["name"] for f in man["files"]] == ["m.json", "sub/b.bin"]
    assert json.loads((d / "m.json").read_text()) == {"v": None}  # strict JSON
    (d / "sub" / "b.bin").write_bytes(b"\x00\x02")
    assert verify(d) == ["sub/b.bin: sha256 differs from the manifest"]
    (d / "extra").write_text("")
    assert "extra: not in the manifest" in verify(d)


def test_atomic_write_keeps_the_old_file_on_a_kill_and_a_full_disk(tmp_path):
    f = tmp_path / "run.npz"
    f.write_text("old")
    code = ("import sys; from jumpbot.outputs import atomic_write_text; "
            "atomic_write_text(sys.argv[1], 'new')")
    env = dict(os.environ, **{HOOK_ENV: "before_replace:kill"})
    p = subprocess.run([sys.executable, "-c", code, str(f)], env=env, timeout=120)
    assert p.returncode == -signal.SIGKILL and f.read_text() == "old"
    for leftover in tmp_path.glob(".run.tmp-*"):
        leftover.unlink()
    with pytest.raises(jumpbot.InputError, match="No space left on device.*unchanged") as info:
        from jumpbot.outputs import atomic_write

        atomic_write(f, lambda p: (Path(p).write_text("ne"), _enospc()))
    assert "\n" not in str(info.value)
    assert f.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]
    assert atomic_write_text(f, "new") == f and f.read_text() == "new"


def test_git_commit_is_read_from_the_git_folder(tmp_path):
    sha = "0123456789abcdef0123456789abcdef01234567"
    git = tmp_path / "repo" / ".git"
    (git / "refs" / "heads").mkdir(parents=True)
    (tmp_path / "repo" / "src").mkdir()
    (git / "HEAD").write_text("ref: refs/heads/main\n")
    (git / "packed-refs").write_text(f"# pack-refs\n{sha} refs/heads/main\n")
    assert git_commit(tmp_path / "repo" / "src") == sha  # packed
    (git / "refs" / "heads" / "main").write_text(sha[::-1] + "\n")
    assert git_commit(tmp_path / "repo" / "src") == sha[::-1]  # loose
    (git / "HEAD").write_text(sha + "\n")
    assert git_commit(tmp_path / "repo") == sha  # detached
    assert git_commit(tmp_path) is None

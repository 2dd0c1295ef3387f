"""An output folder is at every instant a complete result: the old one or the new one.

A writer process is crashed (``os._exit``, no clean-up) after each file-system step of
building and swapping in a folder (every rename, replace, exchange and deletion); after
each crash the folder must hold, as it is and before any recovery, a complete result of the
old run or of the new one: every file readable, sizes and sha256 as its manifest says, no
file of the other run.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from jumpbot import outputs
from jumpbot.outputs import HOOK_ENV, OutputFolder, read_manifest, recover, verify

# The writer: counts the file-system steps and exits hard after step CRASH_AT (0: never).
WRITER = textwrap.dedent("""
    import os, sys
    from jumpbot import outputs

    target, run, crash_at = sys.argv[1], sys.argv[2], int(sys.argv[3])
    steps = []

    def counted(name, fn):
        def step(*args, **kwargs):
            out = fn(*args, **kwargs)
            steps.append(name)
            if len(steps) == crash_at:
                os._exit(17)
            return out
        return step

    os.replace = counted("replace", os.replace)
    os.rename = counted("rename", os.rename)
    if hasattr(outputs, "exchange"):
        outputs.exchange = counted("exchange", outputs.exchange)
    outputs._rmtree = counted("rmtree", outputs._rmtree)
    with outputs.OutputFolder(target, command="swap-test", options={"run": run}) as f:
        f.write_text("summary.md", f"summary of run {run}\\n")
        f.write_bytes("data/table.bin", run.encode() * 1000)
        f.write_json("numbers.json", {"run": run})
    print(" ".join(steps))
""")


def _write(target: Path, run: str, crash_at: int = 0, hook: str | None = None):
    env = dict(os.environ)
    env.pop(HOOK_ENV, None)
    if hook:
        env[HOOK_ENV] = hook
    return subprocess.run([sys.executable, "-c", WRITER, str(target), run, str(crash_at)],
                          env=env, capture_output=True, text=True, timeout=120)


def _run_of(target: Path) -> str:
    """Which run the folder holds, after checking it is complete and readable."""
    assert target.is_dir() and not target.is_symlink(), f"{target} is not a folder"
    assert verify(target) == [], verify(target)
    man = json.loads((target / "manifest.json").read_text())
    run = man["options"]["run"]
    assert (target / "summary.md").read_text() == f"summary of run {run}\n"
    assert (target / "data" / "table.bin").read_bytes() == run.encode() * 1000
    assert json.loads((target / "numbers.json").read_text()) == {"run": run}
    assert sorted(f["name"] for f in man["files"]) == [
        "data/table.bin", "numbers.json", "summary.md"]
    return run


def _exchange_works(where: Path) -> bool:
    a, b = where / "probe-a", where / "probe-b"
    a.mkdir()
    b.mkdir()
    try:
        return outputs.exchange(a, b)
    finally:
        a.rmdir()
        b.rmdir()


def _leftovers(target: Path) -> list[str]:
    return sorted(p.name for p in target.parent.iterdir() if p.name.startswith(f".{target.name}."))


@pytest.mark.parametrize("hook", [None, "exchange:fail"], ids=["exchange", "two-renames"])
def test_a_crash_at_any_step_of_the_swap_leaves_a_complete_result(tmp_path, hook):
    if hook is None and not _exchange_works(tmp_path):
        pytest.skip("no atomic exchange on this system or file system (the two renames run)")
    old = tmp_path / "old"  # a finished folder of the old run, copied before each crash
    with OutputFolder(old, command="swap-test", options={"run": "old"}) as f:
        f.write_text("summary.md", "summary of run old\n")
        f.write_bytes("data/table.bin", b"old" * 1000)
        f.write_json("numbers.json", {"run": "old"})
    target = tmp_path / "out"
    shutil.copytree(old, target)
    assert _run_of(target) == "old"
    done = _write(target, "new", hook=hook)  # a run without a crash: its steps
    assert done.returncode == 0, done.stderr
    steps = done.stdout.split()
    assert _run_of(target) == "new" and _leftovers(target) == []
    seen = []
    for k in range(1, len(steps) + 1):
        shutil.rmtree(target)
        shutil.copytree(old, target)
        r = _write(target, "new", crash_at=k, hook=hook)
        assert r.returncode == 17, (k, r.stderr)
        if hook and steps[k - 1] == "rename" and not target.exists():
            # the fallback's one gap (a file system without the exchange): documented,
            # and the next reader or writer repairs it
            assert steps[k - 1:k + 1] == ["rename", "rename"], steps
            assert "finished the swap" in recover(target)
        seen.append(_run_of(target))
        assert read_manifest(target)["options"]["run"] == seen[-1]  # recovery agrees
        assert _leftovers(target) == []
    # old until the manifest is in the stage and swapped, new from the swap on
    assert seen[0] == "old" and seen[-1] == "new"
    assert seen == sorted(seen, key=["old", "new"].index), (steps, seen)
    if hook is None:  # one exchange, no rename of the folder
        assert "exchange" in steps and "rename" not in steps, steps


def test_the_exchange_swaps_two_folders_atomically(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "x").write_text("a")
    (b / "y").write_text("b")
    if not outputs.exchange(a, b):
        pytest.skip("no atomic exchange on this system or file system")
    assert [p.name for p in a.iterdir()] == ["y"] and [p.name for p in b.iterdir()] == ["x"]
    with pytest.raises(FileNotFoundError):
        outputs.exchange(a, tmp_path / "missing")


def test_a_writer_through_a_symlink_replaces_the_link_and_keeps_its_target(tmp_path):
    real = tmp_path / "real"
    with OutputFolder(real, command="swap-test", options={"run": "old"}) as f:
        f.write_text("a.txt", "old")
    link = tmp_path / "link"
    os.symlink(real, link)
    with OutputFolder(link, command="swap-test", options={"run": "new"}) as f:
        f.write_text("a.txt", "new")
    assert link.is_dir() and not link.is_symlink() and verify(link) == []
    assert (link / "a.txt").read_text() == "new" and (real / "a.txt").read_text() == "old"
    assert _leftovers(link) == []

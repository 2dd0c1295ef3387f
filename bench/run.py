"""Run every benchmark script bench/bench_*.py in turn and print their tables (``make bench``).

Usage: ``python bench/run.py [--report-only] [NAME ...]``. NAME filters the scripts by
substring (``dynamics`` runs bench_dynamics.py only). Each script runs in its own
interpreter from the repository root, so one script's warm caches or threads do not flatter
another.

A missed speed or accuracy target fails the run: the scripts run in strict mode
(environment ``JUMPBOT_BENCH_STRICT=1``), their output is also read for ``FAIL`` verdicts,
and the summary says ``target missed`` beside each script that printed one; the exit
status is then 1. A script that crashes shows as ``FAILED (exit N)``. With
``--report-only`` missed targets are reported in the summary but only a crash fails the
run. (``--strict``, the old way to ask for strict mode, is still accepted; it is the
default now.)
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
_FAIL = re.compile(r"\bFAIL\b")


def run_script(script: Path, env: dict[str, str]) -> tuple[int, list[str]]:
    """Run one script, echoing its stdout line by line; (exit status, its FAIL lines)."""
    fails: list[str] = []
    with subprocess.Popen([sys.executable, str(script)], cwd=ROOT, env=env,
                          stdout=subprocess.PIPE, text=True, bufsize=1) as proc:
        assert proc.stdout is not None
        for line in proc.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            if _FAIL.search(line):
                fails.append(line.strip())
    return proc.returncode, fails


def status_of(rc: int, fails: list[str], strict: bool) -> tuple[str, bool]:
    """(the summary's word for one script, whether it fails the run)."""
    if fails:  # (a script may exit 1 on a missed target even when not strict)
        return f"target missed ({len(fails)} FAIL line{'s' if len(fails) > 1 else ''})", strict
    if rc != 0:
        return f"FAILED (exit {rc})", True
    return "ok", False


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*",
                        help="run only scripts whose name contains one of these")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--report-only", action="store_true",
                      help="report missed targets but exit 0 unless a script crashes")
    mode.add_argument("--strict", action="store_true",
                      help="exit 1 when a target is missed (the default)")
    args = parser.parse_args(argv)
    strict = not args.report_only
    scripts = sorted(HERE.glob("bench_*.py"))
    if args.names:
        scripts = [s for s in scripts if any(n in s.stem for n in args.names)]
    if not scripts:
        print("no benchmark scripts matched", file=sys.stderr)
        return 2
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"  # the tables appear as they are printed
    if strict:
        env["JUMPBOT_BENCH_STRICT"] = "1"
    else:
        env.pop("JUMPBOT_BENCH_STRICT", None)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    results = []
    for script in scripts:
        print(f"=== {script.name} " + "=" * max(0, 70 - len(script.name)), flush=True)
        t0 = time.perf_counter()
        rc, fails = run_script(script, env)
        results.append((script.name, rc, fails, time.perf_counter() - t0))
        print(flush=True)
    print("=== summary " + "=" * 64)
    failed = False
    for name, rc, fails, dt in results:
        word, bad = status_of(rc, fails, strict)
        failed |= bad
        print(f"  {name:<28} {word:<30} {dt:7.1f} s")
        for line in fails:
            print(f"      {line}")
    if failed:
        print("  some benchmark targets were missed or a script failed: exit status 1"
              if strict else "  a script failed: exit status 1")
    elif any(fails for _, _, fails, _ in results):
        print("  targets missed (--report-only: exit status 0)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

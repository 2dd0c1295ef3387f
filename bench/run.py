"""Run every benchmark script bench/bench_*.py in turn and print their tables (``make bench``).

Usage: ``python bench/run.py [--strict] [NAME ...]``. NAME filters the scripts by substring
(``dynamics`` runs bench_dynamics.py only). Each script runs in its own interpreter from the
repository root, so one script's warm caches or threads do not flatter another. With
``--strict`` (environment ``JUMPBOT_BENCH_STRICT=1`` for the scripts) a missed speed target
makes a script, and so this runner, exit with status 1; by default targets are reported,
and only a script that crashes fails the run.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*",
                        help="run only scripts whose name contains one of these")
    parser.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    scripts = sorted(HERE.glob("bench_*.py"))
    if args.names:
        scripts = [s for s in scripts if any(n in s.stem for n in args.names)]
    if not scripts:
        print("no benchmark scripts matched", file=sys.stderr)
        return 2
    env = dict(os.environ)
    if args.strict:
        env["JUMPBOT_BENCH_STRICT"] = "1"
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    results = []
    for script in scripts:
        print(f"=== {script.name} " + "=" * max(0, 70 - len(script.name)), flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call([sys.executable, str(script)], cwd=ROOT, env=env)
        results.append((script.name, rc, time.perf_counter() - t0))
        print(flush=True)
    print("=== summary " + "=" * 64)
    for name, rc, dt in results:
        status = "ok" if rc == 0 else f"FAILED (exit {rc})"
        print(f"  {name:<28} {status:<18} {dt:7.1f} s")
    return 0 if all(rc == 0 for _, rc, _ in results) else 1


if __name__ == "__main__":
    sys.exit(main())

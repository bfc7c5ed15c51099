#!/usr/bin/env python3
"""The full stochastic five-mass CWC through the command line: wall time, CPU, evaluations per search.

Runs ``run_cwc.py --wind stochastic --aq 0 --jobs 2 --quiet`` on the shipped default vehicle and scenario
(15 train speeds x 20 realisations) in a temporary folder, then reads ``realisations.csv``: runs per
realisation search (mean, median, range), how many searches ended on a secant root without a run of their
own (``search.accept_secant_root``), and the curve's mean critical wind speeds. ``--repo`` times the
``run_cwc.py`` of another checkout (an older commit, for a ratio measured in one session); ``--speeds-kmh``
runs a subset.

Prints JSON. Run: ``python bench/bench_stochastic_cwc.py [--repo PATH] [--speeds-kmh 120,260,400] [--jobs 2]``.
"""
import argparse
import csv
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repo", default=str(ROOT), help="checkout whose run_cwc.py is timed")
    parser.add_argument("--speeds-kmh", default=None, help="subset of train speeds (default: the scenario's 15)")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_stochastic_") as tmp:
        out = Path(tmp) / "run"
        cmd = [sys.executable, str(Path(args.repo) / "run_cwc.py"), "--wind", "stochastic", "--aq", "0",
               "--jobs", str(args.jobs), "--quiet", "--out", str(out)]
        if args.speeds_kmh:
            cmd += ["--speeds-kmh", args.speeds_kmh]
        env = {**os.environ, "EXUDYN_SUPPRESS_UI_WINDOW_OPEN": "1", "MPLBACKEND": "Agg"}
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        proc = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode not in (0, 3):     # 3: a FAIL verdict is a result, not an error
            sys.exit(f"run_cwc.py exited with {proc.returncode}: {proc.stderr[-2000:]}")
        with open(out / "realisations.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        with open(out / "cwc.csv", newline="") as fh:
            curve = list(csv.DictReader(fh))
    evals = [int(r["evaluations"]) for r in rows]
    report = {
        "benchmark": "stochastic five-mass CWC through run_cwc.py",
        "repo": args.repo,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "date": time.strftime("%Y-%m-%d"),
        "command": " ".join(cmd[1:]),
        "exit_code": proc.returncode,
        "wall_s": round(wall, 1),
        "cpu_s_children": round((after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime), 1),
        "searches": len(rows),
        "failed_searches": sum(r["status"] != "ok" for r in rows),
        "evaluations_per_search": {"mean": round(statistics.mean(evals), 3), "median": statistics.median(evals),
                                   "min": min(evals), "max": max(evals)},
        "secant_roots_not_run": sum("secant root" in r.get("reason", "") for r in rows),
        "mean_critical_wind_speed_ms": {r["train_speed_kmh"]: float(r["critical_wind_speed_ms"]) for r in curve},
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Benchmark: parallel speed-up of a 16-point transient five-mass sweep through the CLI
(``--jobs 1`` in-process vs ``--jobs 2`` worker processes), and the store + progress overhead.

Prints JSON with medians over ``--repeats`` alternating runs. Run: ``python bench/bench_transient_sweep.py``.
"""
import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

import run_cwc

SPEEDS = ",".join(f"{120 + 18 * i}" for i in range(16))  # 120 ... 390 km/h


def _run(jobs, folder):
    t = time.perf_counter()
    code = run_cwc.main(["--method", "transient", "--speeds-kmh", SPEEDS, "--aq", "0.5", "--jobs", str(jobs),
                         "--no-plot", "--quiet", "--out", str(folder)])
    wall = time.perf_counter() - t
    assert code == 0, code
    info = json.loads((folder / "run.json").read_text())
    return wall, info["sweep"]["store_and_progress_overhead_s"], (folder / "cwc.csv").read_bytes()


CEILING = """
import os, sys, time, dataclasses
sys.path.insert(0, {root!r})
os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
from wind.records import load_record
from assessment.settings.scenario import Scenario
from vehicles.records import load_vehicle
from assessment.search.evaluation import evaluate_point
v = load_vehicle({root!r} + "/vehicles/data/vehicles/ice3_intermediate.yaml")
s = load_record(Scenario, {root!r} + "/assessment/data/scenarios/default.yaml")
s = dataclasses.replace(s, solver=dataclasses.replace(s.solver, method="transient"))
t = time.perf_counter()
for v_kmh in {speeds}:
    evaluate_point(v, s, v_kmh, 0.5)
print(time.perf_counter() - t)
"""


def _ceiling():
    """Machine ceiling without the engine: 8 points in one process alone, then two such processes at once."""
    import subprocess
    code = CEILING.format(root=str(Path(__file__).resolve().parents[1]), speeds=[120 + 36 * i for i in range(8)])
    env = {**os.environ, "EXUDYN_MODULE": "fast"}

    def start():
        return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                env=env, text=True)
    alone = float(start().communicate()[0].split()[-1])
    pair = [start(), start()]
    together = [float(p.communicate()[0].split()[-1]) for p in pair]
    return alone, together


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    walls = {1: [], 2: []}
    overhead = {1: [], 2: []}
    csvs = set()
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for jobs in (1, 2):
                wall, over, text = _run(jobs, Path(tmp) / f"j{jobs}_{r}")
                walls[jobs].append(wall)
                overhead[jobs].append(over / wall)
                csvs.add(text)
    med = {j: statistics.median(w) for j, w in walls.items()}
    alone, together = _ceiling()
    print(json.dumps({
        "benchmark": "issue-5 16-point transient sweep (CLI)",
        "exudyn_module": os.environ.get("EXUDYN_MODULE", "fast (CLI default)"),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                    "loadavg_1min_at_end": os.getloadavg()[0]},
        "points": 16, "train_speeds_kmh": SPEEDS, "a_q_ms2": 0.5,
        "wall_s_jobs1_median": round(med[1], 2), "wall_s_jobs2_median": round(med[2], 2),
        "wall_s_all": {str(j): [round(x, 2) for x in w] for j, w in walls.items()},
        "speedup_median": round(med[1] / med[2], 3),
        "store_and_progress_overhead_fraction_median": {str(j): round(statistics.median(o), 5)
                                                        for j, o in overhead.items()},
        "identical_csv_for_all_runs": len(csvs) == 1,
        "machine_ceiling": {"one_process_8_points_s": round(alone, 2),
                            "two_concurrent_processes_8_points_each_s": [round(x, 2) for x in together],
                            "throughput_ratio": round(2 * alone / max(together), 3)},
    }, indent=2))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Benchmark: the full default CWC by the static path, and one 110 s transient five-mass run.

Prints JSON: medians of ``--repeats`` runs (wall seconds), model evaluations per CWC point, and the
machine. Run: ``python bench/bench_cwc.py [--repeats 3]``; set ``EXUDYN_MODULE=fast`` to measure the
module without range checks that run_cwc.py uses for production runs.
"""
import argparse
import dataclasses
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

import numpy as np

from assessment.runs.cwc import characteristic_wind_curve
from assessment.search.evaluation import open_point_case
from assessment.io.inputs import load_inputs
from wind.histories import time_grid
from wind.loads import LoadHistory, load_ramp, steady_loads

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    inputs = load_inputs()
    vehicle, scenario = inputs.vehicle, inputs.scenario
    cwc_times, evals = [], None
    for _ in range(args.repeats):
        t = time.perf_counter()
        result = characteristic_wind_curve(inputs, jobs=1)
        cwc_times.append(time.perf_counter() - t)
        evals = [p.evaluations for p in result.points]
    long = dataclasses.replace(scenario, solver=dataclasses.replace(scenario.solver, end_time_s=110.0))
    track = steady_loads(vehicle.aerodynamics, 300 / 3.6, 31.0, np.pi / 2)
    run_times, steps = [], None
    for _ in range(args.repeats):
        with open_point_case(vehicle, long, 300 / 3.6, 0.5) as case:
            grid = time_grid(110.0, case.time_step_s)
            history = LoadHistory.from_uniform(grid, np.outer(load_ramp(grid, long.solver.ramp_time_constant_s),
                                                              track))
            t = time.perf_counter()
            case.transient(history, 110.0)
            run_times.append(time.perf_counter() - t)
            it = case.mbs.sys["dynamicSolver"].it
            steps = {"steps": int(it.currentStepIndex), "newton_iterations": int(it.newtonStepsCount)}
    print(json.dumps({
        "benchmark": "five-mass CWC",
        "exudyn_module": os.environ.get("EXUDYN_MODULE", "normal"),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "cwc_static_points": len(evals),
        "cwc_static_wall_s_median": round(statistics.median(cwc_times), 3),
        "cwc_static_wall_s_all": [round(x, 3) for x in cwc_times],
        "evaluations_per_point": {"median": statistics.median(evals), "min": min(evals), "max": max(evals),
                                  "total": sum(evals)},
        "transient_110s_wall_s_median": round(statistics.median(run_times), 3),
        "transient_110s_wall_s_all": [round(x, 3) for x in run_times],
        "transient_time_step_s": case.time_step_s,
        "transient_solver": steps,
    }, indent=2))


if __name__ == "__main__":
    main()

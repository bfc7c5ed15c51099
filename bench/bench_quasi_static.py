#!/usr/bin/env python3
"""Benchmark: the quasi-static CWC (15 train speeds, one a_q) and the same points of the five-mass model.

Times the computation only (inputs loaded once, no files written): the critical wind speed of every
point by ``assessment.search.evaluation.evaluate_point``, as the sweep engine's in-process worker calls it.
Prints JSON: medians of ``--repeats`` runs (wall seconds), model evaluations per point, the largest
difference of the two models' critical wind speeds, and the machine. Run:
``python bench/bench_quasi_static.py [--repeats 5] [--aq 0.5]``.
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

from assessment.search.evaluation import evaluate_point
from assessment.io.inputs import load_inputs


def curve(inputs, model):
    scenario = dataclasses.replace(inputs.scenario, model=model)
    return [evaluate_point(inputs.vehicle, scenario, v, scenario.a_q_ms2[0]) for v in scenario.train_speeds_kmh]


def timed(inputs, model, repeats):
    times, points = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        points = curve(inputs, model)
        times.append(time.perf_counter() - t)
    return statistics.median(times), points


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--aq", type=float, default=0.0, help="a_q [m/s^2]")
    args = parser.parse_args()
    inputs = load_inputs()
    inputs = dataclasses.replace(inputs, scenario=dataclasses.replace(inputs.scenario, a_q_ms2=(args.aq,)))
    curve(inputs, "quasi_static")   # imports and caches warm
    qs_time, qs = timed(inputs, "quasi_static", args.repeats)
    fm_time, fm = timed(inputs, "five_mass", max(1, args.repeats // 2))
    print(json.dumps({
        "benchmark": "quasi-static CWC",
        "points": len(qs), "a_q_ms2": args.aq,
        "quasi_static_s": round(qs_time, 4), "target_s": 0.05,
        "five_mass_s": round(fm_time, 3),
        "evaluations_per_point": {"quasi_static": [p.evaluations for p in qs],
                                  "five_mass": [p.evaluations for p in fm]},
        "largest_difference_ms": round(max(abs(a.critical_wind_speed_ms - b.critical_wind_speed_ms)
                                           for a, b in zip(qs, fm, strict=True)), 4),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
    }, indent=1))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Benchmark: a sensitivity study of 10 parameters at 15 train speeds (one a_q), five-mass static path.

2 x 10 x 15 perturbed points plus 15 base points, one sweep of the sweep engine with a store in a
temporary folder, ``--jobs`` worker processes (default 2). Prints JSON: wall seconds of the study
(inputs loaded, the sweep, the result table; no figure), the CPU seconds of this process and its workers
(divided by the jobs: the wall time on an otherwise idle machine), the load average, points, the machine. Run:
``python bench/bench_sensitivity.py [--jobs 2] [--model five_mass]``.
"""
import argparse
import json
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(name, "1")

from assessment.io.inputs import Overrides, load_inputs
from assessment.runs.store import prepare
from assessment.studies.sensitivity import sensitivity_study

PARAMETERS = ("mechanics.car_body.mass", "mechanics.car_body.height_cog", "mechanics.bogie.mass",
              "mechanics.primary.vertical.stiffness", "mechanics.primary.lateral.stiffness",
              "mechanics.secondary.vertical.stiffness", "mechanics.secondary.lateral.stiffness",
              "mechanics.secondary.height", "mechanics.anti_roll_bar.torsional_stiffness", "aerodynamics.c_mx")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--model", default="five_mass")
    args = parser.parse_args()
    t0 = time.perf_counter()
    inputs = load_inputs(overrides=Overrides(model=args.model, a_q_ms2=(0.0,)))
    with tempfile.TemporaryDirectory() as tmp:
        store = prepare(Path(tmp) / "study")
        try:
            result = sensitivity_study(inputs, PARAMETERS, store=store, jobs=args.jobs)
        finally:
            store.release()
    wall = time.perf_counter() - t0
    cpu = sum(getattr(resource.getrusage(who), f) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
              for f in ("ru_utime", "ru_stime"))
    print(json.dumps({
        "benchmark": "sensitivity study", "model": args.model, "jobs": args.jobs,
        "parameters": len(PARAMETERS), "train_speeds": len(inputs.scenario.train_speeds_kmh),
        "points": len(result.sweep.records), "wall_s": round(wall, 2), "sweep_s": round(result.sweep.wall_time_s, 2),
        "cpu_s": round(cpu, 2), "idle_estimate_s": round(cpu / max(1, args.jobs), 2),
        "load_average_1min": os.getloadavg()[0],
        "target_s": 30.0, "failed_rows": len(result.failures),
        "largest_noise_bound": max(r.noise_bound for r in result.rows),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
    }, indent=1))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Benchmark: the Dask executor against local worker processes on this machine, and a projection.

Every comparison is made within one run, the configurations interleaved in each repeat, medians
reported (the machine is shared; docs/benchmarks.md). Printed: JSON on stdout.

1. **Overhead per task** of Dask against local processes (``--jobs 2``, forked, modules preloaded)
   on the 16-point transient sweeps that exist: the Exudyn workload of bench/bench_sweep.py
   (``bench/sweep_points_exudyn16.json`` through ``run_sweep``) and the five-mass CLI sweep of
   bench/bench_transient_sweep.py (16 speeds, ``--method transient``), on a warm 2-worker
   LocalCluster (``--scheduler``) and on one started by the run (``--dask-workers 2``); plus empty
   points (the engine's own cost per task). Overhead per task = (median Dask wall - median local
   wall) x 2 workers / tasks: worker-seconds lost per task.
2. **Throughput on a stochastic sweep** (one train speed, ``--realisations R``): Dask on the warm
   cluster and with ``--dask-workers 2`` against ``--jobs 2``; efficiency = local wall / Dask wall.
   The per-realisation wall times and evaluation counts of the records are kept for part 3.
3. **Projection** of a full stochastic CWC (15 speeds x 3 a_q x 20 realisations = 900 tasks) to N
   workers: list scheduling of the measured task times (bootstrap, fixed seed) plus the measured
   overhead per task and the first-point import of every worker, bounded by the submitting
   process's record writes (measured) and by the central throughput measured with empty points;
   for the five-mass model (measured task times) and the multibody car (an estimate: the measured
   evaluations per realisation x 10 or 20 s per 110 s run, docs/benchmarks.md, contact element).
   Orders compared: the tasks in the random order of the draw, and longest first with perfect
   knowledge of every task's time (the most any ordering could give).

Run: ``python bench/bench_dask.py [--repeats 3] [--realisations 8]`` (a long run, by the machine's load:
docs/benchmarks.md, "Dask executor against local processes").
"""
import argparse
import datetime
import heapq
import json
import os
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))
os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("EXUDYN_MODULE", "fast")   # the production module, before anything imports exudyn
if "--blas-default" not in sys.argv:
    # Dask's nannies start workers with one BLAS/OpenMP thread (distributed.nanny.pre-spawn-environ); set
    # the same here, before numpy is imported, so that the forked local workers match and the comparison
    # is of the engines (with --blas-default local workers keep numpy's default, as runs do today)
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_name] = "1"

import run_cwc
from assessment.runs.dask_executor import DaskExecutor, local_cluster
from assessment.runs.sweep import run_sweep
from bench.bench_sweep import _empty_point, machine
from bench.bench_transient_sweep import SPEEDS
from bench.sweep_workloads import exudyn_bodies

WORKERS = 2
FULL_CWC_TASKS = 15 * 3 * 20
MULTIBODY_RUN_S = (10.0, 20.0)   # estimate per 110 s run (docs/benchmarks.md, contact element)
PROJECTED_WORKERS = (8, 64, 512)


def _median(values):
    return statistics.median(values) if values else None


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _cli(args, out):
    code = run_cwc.main(args + ["--no-plot", "--quiet", "--out", str(out)])
    if code != 0:
        raise SystemExit(f"run_cwc.py {' '.join(args)} exited {code}")
    run = json.loads((out / "run.json").read_text())
    records = [json.loads(p.read_text()) for p in sorted((out / "points").glob("*.json"))]
    return {"overhead_s": run["sweep"]["store_and_progress_overhead_s"],
            "task_wall_s": [r["wall_time_s"] for r in records],
            "evaluations": [r["result"]["evaluations"] for r in records],
            "files": {name: (out / name).read_bytes() for name in ("cwc.csv", "realisations.csv")
                      if (out / name).exists()}}


def _interleaved(configs, repeats):
    """{name: [wall, ...]}, {name: [extra, ...]} of ``configs`` {name: fn() -> extra}, interleaved."""
    walls = {name: [] for name in configs}
    extras = {name: [] for name in configs}
    for _ in range(repeats):
        for name, fn in configs.items():
            wall, extra = _timed(fn)
            walls[name].append(wall)
            extras[name].append(extra)
    return walls, extras


def _per_task_overhead(walls, local, dask, n_tasks):
    return (_median(walls[dask]) - _median(walls[local])) * WORKERS / n_tasks


def part_exudyn16(address, repeats):
    points = json.loads((REPO / "bench" / "sweep_points_exudyn16.json").read_text())
    dask = DaskExecutor(scheduler=address)
    run_sweep(points[:WORKERS], exudyn_bodies, executor=dask)   # warm-up: imports in the workers
    walls, results = _interleaved({
        "local_jobs2": lambda: run_sweep(points, exudyn_bodies, jobs=WORKERS),
        "dask_warm_cluster": lambda: run_sweep(points, exudyn_bodies, executor=dask),
    }, repeats)
    same = all(r.records == results["local_jobs2"][0].records for rs in results.values() for r in rs)
    tasks = [r.wall_time_s for r in results["local_jobs2"][0].records]
    return {"points": len(points), "median_wall_s": {k: _median(v) for k, v in walls.items()},
            "samples_wall_s": walls, "median_task_s": _median(tasks),
            "overhead_per_task_s": _per_task_overhead(walls, "local_jobs2", "dask_warm_cluster", len(points)),
            "identical_records": same}


def part_empty(address, repeats, n=200):
    points = [{"point_id": f"z{i:04d}"} for i in range(n)]
    dask = DaskExecutor(scheduler=address)
    walls, _ = _interleaved({
        "local_jobs2": lambda: run_sweep(points, _empty_point, jobs=WORKERS),
        "dask_warm_cluster": lambda: run_sweep(points, _empty_point, executor=dask),
    }, repeats)
    med = {k: _median(v) for k, v in walls.items()}
    return {"points": n, "median_wall_s": med, "samples_wall_s": walls,
            "wall_per_task_ms": {k: 1e3 * v / n for k, v in med.items()},
            "dask_tasks_per_s": n / med["dask_warm_cluster"]}


def part_cli(address, repeats, tmp, label, args, n_tasks, cold=True):
    counter = iter(range(10 ** 6))
    configs = {
        "local_jobs2": lambda: _cli(args + ["--jobs", str(WORKERS)], tmp / f"{label}{next(counter)}"),
        "dask_warm_cluster": lambda: _cli(args + ["--executor", "dask", "--scheduler", address],
                                          tmp / f"{label}{next(counter)}"),
        "dask_cluster_of_the_run": lambda: _cli(args + ["--executor", "dask", "--dask-workers", str(WORKERS)],
                                                tmp / f"{label}{next(counter)}"),
    }
    if not cold:
        del configs["dask_cluster_of_the_run"]
    configs["dask_warm_cluster"]()               # warm-up of the shared cluster's workers
    walls, extras = _interleaved(configs, repeats)
    identical = all(len({e["files"][f] for es in extras.values() for e in es}) == 1
                    for f in extras["local_jobs2"][0]["files"])
    med = {k: _median(v) for k, v in walls.items()}
    local_tasks = [t for e in extras["local_jobs2"] for t in e["task_wall_s"]]
    dask_tasks = [t for e in extras["dask_warm_cluster"] for t in e["task_wall_s"]]
    return {
        "tasks": n_tasks, "median_wall_s": med, "samples_wall_s": walls,
        "efficiency_vs_local": {k: med["local_jobs2"] / v for k, v in med.items()},
        "overhead_per_task_s": {k: _per_task_overhead(walls, "local_jobs2", k, n_tasks)
                                for k in configs if k != "local_jobs2"},
        "task_wall_s": {"local_median": _median(local_tasks), "dask_median": _median(dask_tasks),
                        "local_min": min(local_tasks), "local_max": max(local_tasks),
                        "local_samples": local_tasks},
        "evaluations_per_task": extras["local_jobs2"][0]["evaluations"],
        "record_and_progress_s_per_task": {
            k: _median([e["overhead_s"] for e in es]) / n_tasks for k, es in extras.items()},
        "identical_result_files": identical,
    }


def part_cluster_start(repeats):
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cluster = local_cluster(WORKERS)
        cluster.close()
        walls.append(time.perf_counter() - t0)
    return {"median_start_and_stop_s": _median(walls), "samples_s": walls}


def _makespan(durations, n_workers, per_task_s):
    free = [0.0] * n_workers
    for d in durations:
        heapq.heapreplace(free, free[0] + d + per_task_s)
    return max(free)


def project(task_samples, per_task_s, first_point_s, record_s, central_tasks_per_s, seed=2015):
    """Projected wall time and efficiency of FULL_CWC_TASKS tasks on N workers (see the docstring)."""
    rng = random.Random(seed)
    tasks = [rng.choice(task_samples) for _ in range(FULL_CWC_TASKS)]
    work = sum(tasks)
    rows = {}
    for n in PROJECTED_WORKERS:
        row = {}
        for order, seq in (("random_order", tasks), ("longest_first", sorted(tasks, reverse=True))):
            makespan = first_point_s + _makespan(seq, n, per_task_s)
            central = FULL_CWC_TASKS * max(record_s, 1.0 / central_tasks_per_s)  # serial parts
            wall = max(makespan, central)
            row[order] = {"wall_s": wall, "efficiency": work / (n * wall),
                          "waves": FULL_CWC_TASKS / n, "limited_by": "central" if central > makespan else "workers"}
        rows[str(n)] = row
    return {"tasks": FULL_CWC_TASKS, "work_s": work, "median_task_s": statistics.median(tasks), "by_workers": rows}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cli-repeats", type=int, default=None, help="repeats of the CLI parts (default --repeats)")
    parser.add_argument("--realisations", type=int, default=8, help="stochastic part: realisations")
    parser.add_argument("--blas-default", action="store_true",
                        help="leave the BLAS threads of local workers at numpy's default (see the code)")
    parser.add_argument("--skip-small", action="store_true", help="skip the empty-point and Exudyn16 parts")
    parser.add_argument("--central-tasks-per-s", type=float, default=30.0,
                        help="with --skip-small: the central throughput for the projection (from an earlier run)")
    args = parser.parse_args(argv)
    cli_repeats = args.cli_repeats or args.repeats
    report = {"benchmark": "Dask executor vs local processes", "repeats": args.repeats,
              "cli_repeats": cli_repeats, "date": datetime.date.today().isoformat(),
              "machine": machine(), "loadavg_at_start": os.getloadavg(), "workers": WORKERS,
              "exudyn_module_env": os.environ.get("EXUDYN_MODULE"),
              "blas_threads_env": os.environ.get("OPENBLAS_NUM_THREADS", "numpy default")}
    import distributed
    report["distributed"] = distributed.__version__
    report["cluster_start_and_stop"] = part_cluster_start(args.repeats)
    cluster = local_cluster(WORKERS)
    try:
        address = cluster.scheduler_address
        if not args.skip_small:
            report["empty_points"] = part_empty(address, args.repeats)
            report["exudyn16"] = part_exudyn16(address, args.repeats)
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            report["five_mass_transient16"] = part_cli(
                address, cli_repeats, tmp, "t", ["--method", "transient", "--speeds-kmh", SPEEDS, "--aq", "0.5"], 16,
                cold=False)
            report["stochastic"] = part_cli(
                address, cli_repeats, tmp, "s", ["--wind", "stochastic", "--realisations", str(args.realisations),
                                                  "--speeds-kmh", "300", "--aq", "0"], args.realisations)
    finally:
        cluster.close()
    stoch = report["stochastic"]
    per_task = max(0.0, stoch["overhead_per_task_s"]["dask_warm_cluster"])
    cold_extra = max(0.0, stoch["median_wall_s"]["dask_cluster_of_the_run"] - stoch["median_wall_s"][
        "dask_warm_cluster"] - report["cluster_start_and_stop"]["median_start_and_stop_s"])
    record_s = max(stoch["record_and_progress_s_per_task"].values())
    central = report["empty_points"]["dask_tasks_per_s"] if "empty_points" in report else args.central_tasks_per_s
    evaluations = stoch["evaluations_per_task"]
    task_s = stoch["task_wall_s"]["local_samples"]
    report["projection"] = {
        "inputs": {"overhead_per_task_s": per_task, "first_point_import_s": cold_extra,
                   "record_and_progress_s_per_task": record_s, "central_tasks_per_s": central,
                   "five_mass_task_s_median": statistics.median(task_s),
                   "evaluations_per_realisation": evaluations, "multibody_run_s_estimate": MULTIBODY_RUN_S},
        "five_mass": project(task_s, per_task, cold_extra, record_s, central),
        **{f"multibody_{int(r)}s_per_run_estimate": project([e * r for e in evaluations], per_task, cold_extra,
                                                              record_s, central) for r in MULTIBODY_RUN_S},
    }
    report["loadavg_at_end"] = os.getloadavg()
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark of the sweep engine: parallel speed-up and the overhead of the store and progress.

Usage::

    python bench/bench_sweep.py                      # 16 CPU-bound numpy points of ~0.5 s each
    python bench/bench_sweep.py --repeats 5 --target-s 1.0
    python bench/bench_sweep.py --evaluate mypkg.mod:evaluate_point --points-json points.json

Per repeat the configurations run interleaved (so slow drifts of a shared machine hit all alike):
``jobs=1`` and ``jobs=N`` without store or progress, and both again with a result store in a
temporary folder and a progress reporter writing to os.devnull, and, as the machine's own limit,
a warm bare ``multiprocessing.Pool(N)`` mapping the same points without the engine. Because the
machine is shared, the CPU load of other processes during each run is recorded from /proc/stat
(machine busy time minus this process tree's CPU time). Printed JSON: the median wall times,
the speed-up ``median(jobs=1) / median(jobs=N)`` measured in this run, and the store+progress overhead,
both as measured inside the engine (time the parent spent writing records and lines, divided by the
run's wall time) and as the difference of the medians (noisier, by the machine's spread:
docs/benchmarks.md, "Variability of this machine").

``--evaluate module:function`` and ``--points-json`` (a JSON list of point dicts with ``point_id``)
make it reusable for real workloads, e.g. a 16-point transient five-mass sweep.
"""
import argparse
import datetime
import importlib
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from assessment.runs.progress import Progress
from assessment.runs.store import prepare
from assessment.runs.sweep import run_sweep


def numpy_work(point):
    """CPU-bound dummy point: ``n_iter`` real FFTs of a seeded random signal (pocketfft, one thread)."""
    import numpy as np

    rng = np.random.default_rng(point["seed"])
    signal = rng.standard_normal(point["n_samples"])
    acc = 0.0
    for _ in range(point["n_iter"]):
        spectrum = np.fft.rfft(signal)
        signal = np.fft.irfft(spectrum * 0.999, n=signal.size)
        acc += float(np.abs(spectrum[1:8]).sum())
    return {"checksum": acc, "rms": float(np.sqrt(np.mean(signal ** 2)))}


def calibrated_points(n_points, target_s, n_samples=1 << 14):
    """``n_points`` points of ``numpy_work`` sized to take about ``target_s`` each on this machine. [s]"""
    probe = {"point_id": "probe", "seed": 0, "n_samples": n_samples, "n_iter": 200}
    numpy_work(dict(probe, n_iter=20))  # warm up (imports, FFT plan cache)
    t0 = time.perf_counter()
    numpy_work(probe)
    per_iter = (time.perf_counter() - t0) / probe["n_iter"]
    n_iter = max(1, round(target_s / per_iter))
    return [{"point_id": f"b{i:03d}", "seed": i, "n_samples": n_samples, "n_iter": n_iter}
            for i in range(n_points)]


def resolve(spec):
    """``"module:function"`` -> the function."""
    module, _, name = spec.partition(":")
    if not name:
        raise SystemExit(f"--evaluate {spec!r}: expected module:function")
    return getattr(importlib.import_module(module), name)


def _busy_cpu_s():
    """CPU time used by the whole machine so far, from /proc/stat (None elsewhere). [s]"""
    try:
        fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    except (OSError, ValueError):
        return None
    idle = fields[3] + fields[4]  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _own_cpu_s():
    """CPU time of this process and its reaped children (the workers). [s]"""
    import resource
    return sum(getattr(resource.getrusage(who), f) for who in (resource.RUSAGE_SELF,
               resource.RUSAGE_CHILDREN) for f in ("ru_utime", "ru_stime"))


class Meter:
    """Wall time of a block and the CPU load of other processes on the machine meanwhile. [s], [-]"""

    def __enter__(self):
        self.t0, self.busy0, self.own0 = time.perf_counter(), _busy_cpu_s(), _own_cpu_s()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.t0
        busy1 = _busy_cpu_s()
        foreign = None if busy1 is None else (busy1 - self.busy0) - (_own_cpu_s() - self.own0)
        self.foreign_cpus = None if foreign is None else max(foreign, 0.0) / self.wall
        return False


def timed_run(points, evaluate, jobs, with_store):
    """One sweep: (wall time [s], engine's store+progress time / wall [-], foreign load [CPUs])."""
    with tempfile.TemporaryDirectory() as tmp, open(os.devnull, "w") as devnull:
        store = prepare(Path(tmp) / "out") if with_store else None
        progress = Progress(stream=devnull, delay_s=0.0, interval_s=1.0, tty=True) if with_store else None
        with Meter() as meter:
            result = run_sweep(points, evaluate, jobs=jobs, store=store, progress=progress)
    if result.n_failed:
        raise SystemExit(f"benchmark points failed:\n{result.summary()}")
    return meter.wall, result.overhead_s / meter.wall, meter.foreign_cpus


def timed_bare_pool(points, evaluate, jobs):
    """Reference without the engine: a warm multiprocessing.Pool (spawn) mapping the same points."""
    import multiprocessing
    with multiprocessing.get_context("spawn").Pool(jobs, initializer=_stdout_to_stderr) as pool:
        pool.map(_noop, range(jobs))  # start the workers before the clock runs
        t0 = time.perf_counter()
        pool.map(evaluate, points, chunksize=1)
        wall = time.perf_counter() - t0
    return wall, 0.0, None  # foreign load not measured: unreaped workers hide their CPU time


def _noop(_):
    return None


def _stdout_to_stderr():
    os.dup2(2, 1)  # keep worker chatter (Exudyn's import note) out of the JSON on stdout


def unit_costs(n_records=200, n_updates=100_000):
    """Cost of one atomic record write (incl. fsyncs) [ms] and of one progress update [us]."""
    from assessment.runs.store import PointRecord
    with tempfile.TemporaryDirectory() as tmp, open(os.devnull, "w") as devnull:
        store = prepare(Path(tmp) / "out")
        records = [PointRecord(point_id=f"u{i:04d}", inputs_sha256="0" * 64, status="ok",
                               result={"u_cr_ms": 30.0 + i / 7.0, "dq_q0": [0.9] * 20})
                   for i in range(n_records)]
        t0 = time.perf_counter()
        for record in records:
            store.write(record)
        write_ms = (time.perf_counter() - t0) / n_records * 1e3
        progress = Progress(stream=devnull, delay_s=0.0, interval_s=1.0, tty=True)
        progress.start(n_updates)
        t0 = time.perf_counter()
        for _ in range(n_updates):
            progress.update(True)
        update_us = (time.perf_counter() - t0) / n_updates * 1e6
    return {"store_write_ms_per_record": write_ms, "progress_update_us_per_call": update_us}


def _empty_point(point):
    return {}


def engine_startup_s(jobs, repeats=3):
    """Median wall time of a sweep of ``jobs`` empty points: worker start and stop. [s]"""
    points = [{"point_id": f"s{i}"} for i in range(jobs)]
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_sweep(points, _empty_point, jobs=jobs)
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls)


QUIET_FOREIGN_CPUS = 0.1  # a sample counts as quiet when other processes used < 0.1 CPU meanwhile


def quiet_speedup(walls, foreign, serial, parallel):
    """Speed-up from the medians of the quiet samples only; None when a side has none. [-]"""
    quiet = {k: [w for w, f in zip(walls[k], foreign[k], strict=True) if f is not None and f < QUIET_FOREIGN_CPUS]
             for k in (serial, parallel)}
    if not (quiet[serial] and quiet[parallel]):
        return {"value": None, "n_quiet": {k: len(v) for k, v in quiet.items()}}
    return {"value": statistics.median(quiet[serial]) / statistics.median(quiet[parallel]),
            "n_quiet": {k: len(v) for k, v in quiet.items()}}


def machine():
    """A short description of the machine."""
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy
    return {"cpu": model or platform.processor(), "cpus": os.cpu_count(),
            "python": platform.python_version(), "numpy": numpy.__version__,
            "platform": platform.platform()}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluate", default=None, help="module:function (default: numpy FFT work)")
    parser.add_argument("--points-json", default=None, help="JSON list of points with point_id")
    parser.add_argument("--n-points", type=int, default=16)
    parser.add_argument("--target-s", type=float, default=0.5, help="work per default point [s]")
    parser.add_argument("--jobs", type=int, default=2, help="parallel jobs compared with jobs=1")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)

    evaluate = resolve(args.evaluate) if args.evaluate else numpy_work
    if args.points_json:
        points = json.loads(Path(args.points_json).read_text())
    else:
        points = calibrated_points(args.n_points, args.target_s)
    par = f"jobs{args.jobs}"
    configs = {"jobs1": (1, False), par: (args.jobs, False), "jobs1_store_progress": (1, True),
               f"{par}_store_progress": (args.jobs, True)}
    walls = {k: [] for k in [*configs, f"bare_pool_{par}"]}
    overhead = {k: [] for k in walls}
    foreign = {k: [] for k in walls}
    for _ in range(args.repeats):
        runs = [(name, lambda j=j, w=w: timed_run(points, evaluate, j, w))
                for name, (j, w) in configs.items()]
        runs.append((f"bare_pool_{par}", lambda: timed_bare_pool(points, evaluate, args.jobs)))
        for name, job in runs:
            wall, over, load = job()
            walls[name].append(wall)
            overhead[name].append(over)
            foreign[name].append(load)
    med = {k: statistics.median(v) for k, v in walls.items()}
    best = {k: min(v) for k, v in walls.items()}  # least disturbed by other load on a shared machine
    report = {
        "benchmark": "sweep engine", "date": datetime.date.today().isoformat(), "machine": machine(),
        "workload": {"evaluate": args.evaluate or "bench_sweep:numpy_work", "n_points": len(points),
                     "points_json": args.points_json, "repeats": args.repeats,
                     "target_s_per_point": None if args.points_json else args.target_s},
        "median_wall_s": med, "samples_wall_s": walls,
        "foreign_cpu_load_samples": foreign,
        "engine_startup_s": {"jobs1": engine_startup_s(1), par: engine_startup_s(args.jobs)},
        "unit_costs": unit_costs(),
        f"speedup_{par}_vs_jobs1": med["jobs1"] / med[par],
        f"speedup_bare_pool_{par}_vs_jobs1": med["jobs1"] / med[f"bare_pool_{par}"],
        "min_wall_s": best,
        f"speedup_{par}_vs_jobs1_from_min": best["jobs1"] / best[par],
        f"speedup_bare_pool_{par}_vs_jobs1_from_min": best["jobs1"] / best[f"bare_pool_{par}"],
        f"speedup_{par}_vs_jobs1_quiet": quiet_speedup(walls, foreign, "jobs1", par),
        f"speedup_{par}_store_progress_vs_jobs1_quiet": quiet_speedup(
            walls, foreign, "jobs1", f"{par}_store_progress"),
        "foreign_cpu_load_median": statistics.median(
            v for vals in foreign.values() for v in vals if v is not None) if any(
            v is not None for vals in foreign.values() for v in vals) else None,
        "store_progress_overhead": {
            "engine_measured_fraction": {k: statistics.median(overhead[k]) for k in configs
                                         if configs[k][1]},
            "median_difference_fraction": {
                "jobs1": med["jobs1_store_progress"] / med["jobs1"] - 1.0,
                par: med[f"{par}_store_progress"] / med[par] - 1.0},
        },
    }
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

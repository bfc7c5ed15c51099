"""Driver of a stored sweep in its own process, for the kill and Ctrl-C tests.

Usage: ``python -m tests.assessment.sweep_driver OUT N SLEEP_S JOBS [--resume] [--dask-workers K |
--scheduler ADDRESS]`` (the last two: on Dask, JOBS is then ignored). Exit codes as proposed in
docs/production-runs.md: 0 ok, 2 input error, 3 some points failed, 130 interrupted.
"""
import sys

from assessment.runs.store import SweepInputError, prepare
from assessment.runs.sweep import EXIT_INPUT_ERROR, EXIT_INTERRUPTED, SweepInterrupted, run_sweep
from tests.assessment.sweep_dummies import make_points, polynomial


def main(argv):
    out, n, sleep_s, jobs = argv[0], int(argv[1]), float(argv[2]), int(argv[3])
    resume = "--resume" in argv
    options = {"jobs": jobs}
    if "--dask-workers" in argv or "--scheduler" in argv:
        from assessment.runs.dask_executor import DaskExecutor
        workers = int(argv[argv.index("--dask-workers") + 1]) if "--dask-workers" in argv else None
        scheduler = argv[argv.index("--scheduler") + 1] if "--scheduler" in argv else None
        options = {"executor": DaskExecutor(scheduler=scheduler, n_workers=workers)}
    try:
        store = prepare(out, resume=resume)
        result = run_sweep(make_points(n, sleep_s), polynomial, store=store, resume=resume, **options)
    except SweepInputError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return EXIT_INPUT_ERROR
    except SweepInterrupted as exc:
        sys.stderr.write(f"{exc}\n")
        return EXIT_INTERRUPTED
    sys.stderr.write(result.summary() + "\n")
    return result.exit_code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

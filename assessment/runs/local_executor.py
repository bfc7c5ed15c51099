"""The local executor of the sweep engine (the default): worker processes on this machine.

:class:`LocalProcesses` computes the points in a :class:`concurrent.futures.ProcessPoolExecutor`; this module
holds it with everything that only worker processes need, so that the engine (``assessment.runs.sweep``) and
the other executors do not carry it:

* **Processes, not threads** (Exudyn's own threads gain nothing on these models, processes scale with the
  cores: docs/benchmarks.md, "Sweep engine"); ``jobs`` of them, by default the CPUs available to this
  process (:func:`available_cpus`), never more than points to compute.
* **Start method** (:data:`DEFAULT_START_METHOD`, the one default of the tool): ``fork`` on Linux, so
  that workers start with the caller's modules already imported (no worker imports numpy, scipy and
  Exudyn anew); ``spawn`` elsewhere, where fork is unavailable or
  unsafe. A spawned worker is a fresh interpreter, like a new CLI run, so its result cannot depend on
  state of the parent; a forked one inherits it (the callers here build no Exudyn system before the
  sweep, and results are identical for any start method, tested). With spawn, ``evaluate`` must live
  in an importable module (or in a script guarded by ``if __name__ == "__main__":``); workers import
  the functions of this module by their module path.
* **Worker start-up** (:func:`_init_worker`): a worker ignores Ctrl-C (the parent's), sends its stdout to
  stderr (the caller's stdout stays machine readable) and dies with its parent: on Linux the kernel kills
  it (``PR_SET_PDEATHSIG``), elsewhere a watchdog thread polls the parent's pid every 0.5 s.
* **Failure isolation.** At most ``jobs`` points are in flight, so when a worker dies (the pool is then
  broken) only those points are suspects; each suspect is re-run alone in a fresh process
  (:func:`_run_isolated`) to find the one that kills its worker (with one suspect there is nothing to find).
* **Per-point timeout.** A pool cannot stop one worker, so a point overdue stops the pool and the other
  points in flight are queued again in a new one (they lose their partial work, nothing else).
* **Stop path** (:func:`_stop_executor`): on a timeout, Ctrl-C or SIGTERM the pending points are
  cancelled and the worker processes terminated, taken from the pool before its ``shutdown`` (which on
  Python 3.9-3.13 forgets them); the ``KeyboardInterrupt`` then goes on to the engine.
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import pickle
import signal
import sys
import threading
import time
import traceback
from collections import deque
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.connection import wait as wait_connections
from typing import Any, Callable

from assessment.runs.errors import SweepInputError
from assessment.runs.executor import (EXCEPTION_KIND, WORKER_DIED_KIND, Outcome, SweepExecutor, SweepRun,
                                      evaluate_outcome, failed_outcome, timeout_outcome)

log = logging.getLogger("assessment.runs.sweep")   # the name the CLI's log lines have always shown

START_METHODS = ("spawn", "forkserver", "fork")
DEFAULT_START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"
"""How worker processes start unless the caller says otherwise (see the module docstring)."""
_WORKER_DIED_REASON = ("WorkerDied: the worker process ended abruptly while evaluating this point "
                       "(os._exit, a crash in compiled code or a kill signal)")


# --------------------------------------------------------------------------------------------------
# worker side


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != parent_pid:
            os._exit(1)  # parent gone (e.g. SIGKILL): do not linger as an orphan


def _die_with_parent() -> bool:
    """Ask the kernel to kill this process when its parent dies (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``,
    through ctypes; False elsewhere). Unlike the watcher thread, it also ends a worker whose thread holds the GIL
    in compiled code for long stretches."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(1, int(signal.SIGKILL), 0, 0, 0) == 0      # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return False


def _init_worker(parent_pid: int) -> None:
    """Worker initializer: leave Ctrl-C to the parent; exit when the parent dies; stdout to stderr.

    Whatever a worker prints (Exudyn's import note, solver chatter) goes to stderr, so that the
    parent's stdout carries only the caller's machine-readable output. ``parent_pid`` is the caller's pid; the
    worker watches its actual parent, which is multiprocessing's forkserver with ``start_method="forkserver"``
    (it ends with the caller).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)     # the engine ends its workers with SIGTERM
    # the process that started this one: the caller (fork, spawn) or multiprocessing's forkserver, which ends
    # when the caller does; a worker dies with it
    parent = os.getppid()
    if _die_with_parent() and os.getppid() != parent:
        os._exit(1)                                   # the parent died before the request took effect
    try:
        sys.stdout.flush()
        os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    except (AttributeError, OSError, ValueError):  # no real file descriptors (e.g. captured)
        sys.stdout = sys.stderr
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _isolated_target(conn, evaluate: Callable, point: dict, parent_pid: int) -> None:
    _init_worker(parent_pid)
    conn.send(evaluate_outcome(evaluate, point))
    conn.close()


# --------------------------------------------------------------------------------------------------
# parent side


def _describe_exit(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


def _run_isolated(ctx, evaluate: Callable, point: dict, timeout_s: float | None = None) -> Outcome:
    """Evaluate one point alone in a fresh process; a death of that process is this point's fault."""
    t0 = time.perf_counter()
    deadline = None if timeout_s is None else time.monotonic() + timeout_s
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_isolated_target, args=(send, evaluate, point, os.getpid()),
                       daemon=True)
    proc.start()
    send.close()
    try:
        outcome = None
        while outcome is None:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0.0:
                outcome = timeout_outcome(timeout_s, time.perf_counter() - t0)
                proc.kill()                  # before the join below, which would wait for it
                break
            ready = wait_connections([recv, proc.sentinel], timeout=remaining)
            if recv in ready:
                try:
                    outcome = recv.recv()
                except EOFError:
                    break
            elif not proc.is_alive():
                break
        proc.join()
    finally:
        if proc.is_alive():
            proc.kill()
            proc.join()
        recv.close()
    if outcome is None:
        return failed_outcome(_WORKER_DIED_REASON, WORKER_DIED_KIND,
                              f"isolated re-run: worker {_describe_exit(proc.exitcode)}", t0)
    return outcome


def _context(start_method: str):
    valid = [m for m in START_METHODS if m in multiprocessing.get_all_start_methods()]
    if start_method not in valid:
        raise SweepInputError(f"start_method {start_method!r} is not available; valid: {valid}")
    return multiprocessing.get_context(start_method)


def _stop_executor(executor: ProcessPoolExecutor) -> None:
    """Cancel pending work and end the worker processes now (a point timeout, Ctrl-C, SIGTERM).

    The processes are taken before ``shutdown``: on Python 3.9-3.13 ``shutdown(wait=False)`` drops the
    executor's process table (``_processes = None``), so terminating after it ended nothing and the workers
    ran on. Python 3.14 has ``terminate_workers`` for this."""
    procs = list((getattr(executor, "_processes", None) or {}).values())  # private
    terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14: SIGTERM, then shutdown
    if callable(terminate):
        terminate()
    executor.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=5.0)
        if proc.is_alive():
            proc.kill()


def available_cpus() -> int:
    """CPUs available to this process (the affinity mask where the platform has one)."""
    counter = getattr(os, "process_cpu_count", None)  # Python >= 3.13, respects affinity
    if counter is not None:
        return counter() or 1
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:
        return os.cpu_count() or 1


def check_jobs(jobs: Any) -> int:
    """Return ``jobs`` if it is an integer >= 1, else raise :class:`SweepInputError`."""
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise SweepInputError(f"jobs={jobs!r}: expected an integer >= 1")
    return jobs


def _check_evaluate(evaluate: Callable, start_method: str, in_process: bool) -> None:
    if not callable(evaluate):
        raise SweepInputError(f"evaluate must be callable, got {type(evaluate).__name__}")
    if in_process:
        return
    try:
        pickle.dumps(evaluate)
    except Exception as exc:
        raise SweepInputError(
            f"evaluate {evaluate!r} cannot be sent to worker processes ({type(exc).__name__}: {exc}); "
            "use a top-level function of an importable module") from exc
    main_file = getattr(sys.modules.get("__main__"), "__file__", None)
    if start_method != "fork" and main_file and not os.path.isfile(main_file):
        raise SweepInputError(
            f"the main program {main_file!r} is not a file, so {start_method!r} workers cannot "
            "start; run a script file or choose start_method='fork'")
    if (getattr(evaluate, "__module__", None) == "__main__" and start_method != "fork"
            and not main_file):
        raise SweepInputError(
            f"evaluate {evaluate.__qualname__!r} is defined in an interactive __main__ that "
            f"{start_method!r} workers cannot import; put it in a module")


def _drain_pool(run: SweepRun, pending: deque, evaluate, jobs: int, ctx) -> list:
    """Run pending points in one pool until done or the pool breaks; return the suspects.

    With a point timeout, a point overdue ends this pool too: it is recorded as timed out, the other
    points in flight go back to the front of ``pending``, and the caller starts a new pool."""
    inflight, suspects, started = {}, [], {}
    limit = run.point_timeout_s
    executor = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker,
                                   initargs=(os.getpid(),))
    try:
        broken = _submit(executor, run, pending, inflight, jobs, evaluate, started)
        while inflight and not broken:
            timeout = run.progress_interval
            if limit is not None:
                first_deadline = min(started[f] for f in inflight) + limit
                timeout = max(0.0, min(timeout, first_deadline - time.monotonic()))
            done, _ = wait(list(inflight), timeout=timeout, return_when=FIRST_COMPLETED)
            run.progress.tick()
            finished = []
            for fut in sorted(done, key=inflight.get):
                index = inflight.pop(fut)
                outcome = _outcome(fut)
                if outcome is None:
                    suspects.append(index)
                    broken = True
                else:
                    finished.append((index, outcome))
            overdue = [] if limit is None or broken else sorted(
                (f for f in inflight if time.monotonic() - started[f] >= limit), key=inflight.get)
            if overdue:
                timed_out = [(inflight.pop(f), time.monotonic() - started[f]) for f in overdue]
                for fut in sorted(inflight, key=inflight.get, reverse=True):
                    pending.appendleft(inflight.pop(fut))      # innocent: run again in a new pool
                _stop_executor(executor)
                for index, outcome in finished:
                    run.finish(index, outcome)
                for index, wall in timed_out:
                    log.warning("point %s timed out after %.1f s; restarting the workers",
                                run.points[index]["point_id"], wall)
                    run.finish(index, timeout_outcome(limit, wall))
                return suspects
            if not broken:  # refill first, so that no worker waits for the record to reach the disk
                broken = _submit(executor, run, pending, inflight, jobs, evaluate, started)
            for index, outcome in finished:
                run.finish(index, outcome)
        if broken:  # the other in-flight futures are being failed by the executor right now
            wait(list(inflight))
            for fut in sorted(inflight, key=inflight.get):
                outcome = _outcome(fut)
                if outcome is None:
                    suspects.append(inflight[fut])
                else:
                    run.finish(inflight[fut], outcome)
        executor.shutdown(wait=True)
    except BaseException:
        _stop_executor(executor)
        raise
    return suspects


def _submit(executor, run: SweepRun, pending: deque, inflight: dict, jobs: int, evaluate,
            started: dict) -> bool:
    """Keep ``jobs`` points in flight; return True when the pool turns out to be broken."""
    while pending and len(inflight) < jobs:
        index = pending.popleft()
        try:
            fut = executor.submit(evaluate_outcome, evaluate, run.points[index])
        except BrokenProcessPool:
            pending.appendleft(index)
            return True
        inflight[fut] = index
        started[fut] = time.monotonic()
    return False


def _outcome(fut) -> Outcome | None:
    """Outcome of a finished future; None when it reports a broken pool (a worker died)."""
    try:
        return fut.result()
    except BrokenProcessPool:
        return None
    except Exception as exc:  # e.g. the call could not be pickled or unpickled
        return failed_outcome(f"{type(exc).__name__}: {exc}", EXCEPTION_KIND,
                              "".join(traceback.format_exception(exc)), time.perf_counter())


def _run_pool(run: SweepRun, todo: list, evaluate: Callable, jobs: int, ctx) -> None:
    pending = deque(todo)
    while pending:
        n_before = len(pending)
        suspects = _drain_pool(run, pending, evaluate, jobs, ctx)
        if not suspects and len(pending) == n_before:
            raise RuntimeError("the worker pool broke before it ran any point")
        if len(suspects) == 1:
            log.warning("a worker died while point %s was the only one running",
                        run.points[suspects[0]]["point_id"])
            run.finish(suspects[0], failed_outcome(_WORKER_DIED_REASON, WORKER_DIED_KIND,
                                                   "the pool broke with this point alone in flight",
                                                   time.perf_counter()))
        elif suspects:
            log.warning("a worker died; re-running the %d points in flight one at a time to find "
                        "the one that kills its worker", len(suspects))
            for index in suspects:
                run.finish(index, _run_isolated(ctx, evaluate, run.points[index], run.point_timeout_s))


class LocalProcesses(SweepExecutor):
    """Worker processes on this machine (:class:`concurrent.futures.ProcessPoolExecutor`).

    Parameters
    ----------
    jobs : int or None
        Worker processes; None: the CPUs available to this process. Never more than points. [-]
    start_method : str
        ``"spawn"``, ``"forkserver"`` or ``"fork"`` (see the module docstring). [-]

    Raises
    ------
    SweepInputError
        ``jobs`` is not an integer >= 1, or the start method is not available here.
    """

    name = "local"

    def __init__(self, jobs: int | None = None, start_method: str = DEFAULT_START_METHOD):
        self.jobs = check_jobs(available_cpus() if jobs is None else jobs)
        self.start_method = start_method
        self.context = _context(start_method)

    def validate(self, evaluate: Callable) -> None:
        """``evaluate`` must be picklable and importable by the workers of the start method."""
        _check_evaluate(evaluate, self.start_method, in_process=False)

    def describe(self, n_todo: int) -> str:
        """``jobs=N`` (the workers actually started)."""
        return f"jobs={min(self.jobs, max(n_todo, 1))}"

    def run(self, run: SweepRun, todo: list[int], evaluate: Callable) -> None:
        """Run the points in a pool of ``min(jobs, len(todo))`` processes."""
        if todo:
            _run_pool(run, todo, evaluate, min(self.jobs, len(todo)), self.context)

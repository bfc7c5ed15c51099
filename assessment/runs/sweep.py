"""Sweep engine: independent points in parallel worker processes, stored, resumable, fault tolerant.

``run_sweep(points, evaluate)`` knows nothing about the physics. A point is a plain-data dict with a
stable ``point_id``; ``evaluate(point) -> dict`` is a top-level (picklable, importable) function.

* **Executors.** Planning (store, resume), records and order belong to the engine; where the points
  are computed is an executor (:class:`SweepExecutor`): :class:`LocalProcesses` (the default,
  described below), :class:`InProcess`, or Dask (:mod:`assessment.runs.dask_executor`, imported only when
  chosen). Every executor runs :func:`evaluate_outcome` and hands the outcomes back to this process,
  which writes the records, so a run means the same whichever executor computed it.
* **Processes, not threads** (Exudyn's own threads gain nothing on these models, processes scale with the
  cores: docs/benchmarks.md, "Sweep engine"), through :class:`concurrent.futures.ProcessPoolExecutor`.
* **Start method** (:data:`DEFAULT_START_METHOD`, the one default of the tool): ``fork`` on Linux, so
  that workers start with the caller's modules already imported (no worker imports numpy, scipy and
  Exudyn anew); ``spawn`` elsewhere, where fork is unavailable or
  unsafe. A spawned worker is a fresh interpreter, like a new CLI run, so its result cannot depend on
  state of the parent; a forked one inherits it (the callers here build no Exudyn system before the
  sweep, and results are identical for any start method, tested). With spawn, ``evaluate`` must live
  in an importable module (or in a script guarded by ``if __name__ == "__main__":``).
* **Order and identity.** Every point is handed to ``evaluate`` as canonical JSON read back (tuples
  become lists), and every result passes through canonical JSON (floats by repr round-trip bit for
  bit); the records come back in point order whatever ``jobs`` is, so files written from them are
  identical for any ``jobs``.
* **Failure isolation.** An exception, a NaN/inf anywhere in the result, a result that is not a
  dict of JSON data, or a worker process that dies is recorded for that point (``status="failed"``,
  ``reason``); the other points complete. At most ``jobs`` points are in flight, so when a worker
  dies (the pool is then broken) only those points are suspects; each suspect is re-run alone in a
  fresh process to find the one that kills its worker (with one suspect there is nothing to find).
* **Per-point timeout** (``point_timeout_s``). A point still running after that many seconds (counted
  from its submission, a worker's start-up included) is recorded as failed with
  ``failure_kind="timeout"``. A process pool cannot stop one worker, so the pool is stopped and the
  other points in flight are queued again (they lose their partial work, nothing else). A resumed
  run recomputes timed-out points (the limit belongs to the run, not to the point). Needs worker
  processes (not ``in_process``).
* **Store and resume.** With a :class:`~assessment.runs.store.ResultStore`, each finished point is written
  atomically by this (parent) process as soon as it finishes. ``resume=True`` reuses valid records;
  damaged records are reported and recomputed, stale ones (other inputs) recomputed.
* **Output.** Worker stdout is redirected to stderr, so the caller's stdout stays machine readable.
* **Ctrl-C.** Workers ignore SIGINT; the parent cancels the pending points, terminates the workers
  and raises :class:`SweepInterrupted` (a ``KeyboardInterrupt``; exit code 130) whose message says
  how to resume. Workers also exit by themselves when the parent dies (SIGKILL).
"""
from __future__ import annotations

import json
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
from dataclasses import dataclass, field
from multiprocessing.connection import wait as wait_connections
from typing import Any, Callable, Mapping, Sequence

from assessment.settings.exit_codes import ENVIRONMENT_ERRNOS, ExitCode
from assessment.runs.store import (STATUS_FAILED, STATUS_OK, CanonicalJSONError, NonFiniteValueError,
                              PointRecord, ResultStore, SweepInputError, canonical_json,
                              check_point_id, inputs_hash)

log = logging.getLogger(__name__)

EXIT_OK = ExitCode.OK
EXIT_INPUT_ERROR = ExitCode.INPUT
EXIT_POINTS_FAILED = ExitCode.POINTS_FAILED
EXIT_INTERRUPTED = ExitCode.INTERRUPTED

START_METHODS = ("spawn", "forkserver", "fork")
DEFAULT_START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"
"""How worker processes start unless the caller says otherwise (see the module docstring)."""
_MAX_REASON_CHARS = 2000
_WORKER_DIED_REASON = ("WorkerDied: the worker process ended abruptly while evaluating this point "
                       "(os._exit, a crash in compiled code or a kill signal)")
TIMEOUT_KIND = "timeout"
EXCEPTION_KIND = "exception"
WORKER_DIED_KIND = "worker_died"
ENVIRONMENT_KIND = "environment"
"""A point whose worker could not write a file (``exit_codes.ENVIRONMENT_ERRNOS``: disk full, ...)."""
RECOMPUTED_FAILURES = (TIMEOUT_KIND, EXCEPTION_KIND, ENVIRONMENT_KIND)
"""Failures a resumed run computes again: a timeout belongs to the run's limit, an exception in
``evaluate`` to the code (a programming error, fixed before resuming), not to the point."""

Outcome = tuple
"""What a worker sends back for one point: ``(status, result_json, reason, failure_kind, traceback,
wall_s)``, plain data that every executor carries unchanged to :meth:`SweepRun.finish`."""


class SweepInterrupted(KeyboardInterrupt):
    """The sweep was interrupted (Ctrl-C); finished points are stored. The CLI maps it to exit 130.

    Attributes
    ----------
    n_done : int
        Points finished (computed or reused) before the interruption. [-]
    n_total : int
        Points of the sweep. [-]
    folder : str or None
        Output folder holding the store, None without a store. [-]
    """

    def __init__(self, n_done: int, n_total: int, folder: str | None):
        self.n_done, self.n_total, self.folder = n_done, n_total, folder
        if folder is None:
            msg = (f"interrupted: {n_done} of {n_total} points had finished; without a result store "
                   "they are lost (give an output folder to make a run resumable)")
        else:
            msg = (f"interrupted: {n_done} of {n_total} points finished and stored in "
                   f"{folder!r}; resume with --resume")
        super().__init__(msg)
        self.message = msg

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class SweepResult:
    """Records of a sweep in point order, with counts.

    Attributes
    ----------
    records : tuple of PointRecord
        One record per point, in the order of the points. [-]
    n_reused : int
        Records taken from the store (resume). [-]
    n_damaged : int
        Damaged store records found and recomputed. [-]
    n_stale : int
        Stale store records (other inputs) recomputed. [-]
    wall_time_s : float
        Wall time of the sweep. [s]
    overhead_s : float
        Time the parent spent writing records and progress lines. [s]
    """

    records: tuple
    n_reused: int = 0
    n_damaged: int = 0
    n_stale: int = 0
    wall_time_s: float = field(default=0.0, compare=False)
    overhead_s: float = field(default=0.0, compare=False)

    @property
    def n_total(self) -> int:
        """Number of points."""
        return len(self.records)

    @property
    def n_ok(self) -> int:
        """Points with a result."""
        return sum(r.ok for r in self.records)

    @property
    def n_failed(self) -> int:
        """Failed points."""
        return self.n_total - self.n_ok

    @property
    def failures(self) -> list:
        """Records of the failed points, in point order."""
        return [r for r in self.records if not r.ok]

    @property
    def exit_code(self) -> int:
        """Proposed CLI exit code: 0 all ok, 3 some points failed."""
        return EXIT_POINTS_FAILED if self.n_failed else EXIT_OK

    def summary(self) -> str:
        """Human-readable summary with one line per failed point."""
        head = (f"{self.n_total} points: {self.n_ok} ok, {self.n_failed} failed"
                f" ({self.n_reused} reused from the store, {self.n_damaged} damaged and "
                f"{self.n_stale} stale records recomputed)")
        lines = [head] + [f"  failed {r.point_id}: {r.reason}" for r in self.failures]
        return "\n".join(lines)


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


def failed_outcome(reason: str, kind: str, tb: str | None, t0: float) -> Outcome:
    """Outcome of a failed point: ``reason`` (cut to a readable length), ``kind``, traceback text, and
    the wall time since ``t0`` (a :func:`time.perf_counter` reading). [s]"""
    if len(reason) > _MAX_REASON_CHARS:
        reason = reason[:_MAX_REASON_CHARS] + " ... (truncated)"
    return (STATUS_FAILED, None, reason, kind, tb, time.perf_counter() - t0)


def timeout_outcome(limit_s: float, wall_s: float) -> Outcome:
    """Outcome of a point stopped after ``limit_s`` (``--point-timeout``) that ran ``wall_s``. [s]"""
    return failed_outcome(f"Timeout: the point was still running after {limit_s:g} s (--point-timeout); "
                          "its worker was stopped", TIMEOUT_KIND, None, time.perf_counter() - wall_s)


def evaluate_outcome(evaluate: Callable, point: dict) -> Outcome:
    """Run ``evaluate(point)`` and turn every outcome into plain data (runs in the worker).

    Every executor runs points through this one function, so a result passes the same canonical
    JSON wherever it was computed.
    """
    t0 = time.perf_counter()
    try:
        result = evaluate(point)
    except OSError as exc:
        kind = ENVIRONMENT_KIND if exc.errno in ENVIRONMENT_ERRNOS else EXCEPTION_KIND
        return failed_outcome(f"{type(exc).__name__}: {exc}", kind, traceback.format_exc(), t0)
    except (Exception, SystemExit) as exc:
        return failed_outcome(f"{type(exc).__name__}: {exc}", EXCEPTION_KIND, traceback.format_exc(), t0)
    if not isinstance(result, Mapping):
        return failed_outcome(f"InvalidResult: evaluate returned a {type(result).__name__}, expected a dict",
                              "invalid_result", None, t0)
    try:
        text = canonical_json(result)
    except NonFiniteValueError as exc:
        return failed_outcome(f"NonFiniteResult: {exc}", "non_finite", None, t0)
    except CanonicalJSONError as exc:
        return failed_outcome(f"InvalidResult: {exc}", "invalid_result", None, t0)
    return (STATUS_OK, text, None, None, None, time.perf_counter() - t0)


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


def _check_jobs(jobs: Any) -> int:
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


def _normalise_points(points: Sequence[Mapping]) -> tuple[list, list]:
    """Return (plain points, inputs hashes); raise SweepInputError naming the bad point."""
    plain, hashes, seen = [], [], {}
    for index, point in enumerate(points):
        where = f"point #{index}"
        if not isinstance(point, Mapping):
            raise SweepInputError(f"{where}: a {type(point).__name__}, expected a dict")
        if "point_id" not in point:
            raise SweepInputError(f"{where}: key 'point_id' is missing")
        pid = check_point_id(point["point_id"])
        if pid in seen:
            raise SweepInputError(f"{where}: point_id {pid!r} repeats point #{seen[pid]}")
        seen[pid] = index
        try:
            text = canonical_json(point)
        except CanonicalJSONError as exc:
            raise SweepInputError(f"{where} ({pid!r}): {exc}") from exc
        plain.append(json.loads(text))
        hashes.append(inputs_hash(point))
    return plain, hashes


class _NullProgress:
    def start(self, total, reused=0, reused_failed=0):
        pass

    def update(self, ok):
        pass

    def tick(self):
        pass

    def close(self):
        pass


class SweepRun:
    """State of one run_sweep call: the records, the store writes, progress, timing.

    What an executor uses (:class:`SweepExecutor`): ``points`` (plain points, indexed as in ``todo``),
    ``point_timeout_s`` (None or seconds), ``progress.tick()`` (call while waiting),
    ``progress_interval`` (how often, seconds) and :meth:`finish` (call in this process, once per
    point, as soon as its outcome is known: it writes the record).
    """

    def __init__(self, points, hashes, store, progress, point_timeout_s=None):
        self.points, self.hashes, self.store = points, hashes, store
        self.point_timeout_s = point_timeout_s
        self.progress = progress if progress is not None else _NullProgress()
        self.progress_interval = getattr(progress, "interval_s", 1.0)
        self.records = [None] * len(points)
        self.overhead_s = 0.0
        self.n_damaged = self.n_stale = self.n_reused = 0

    def plan(self, resume: bool, retry_failed: bool) -> list:
        """Take valid records from the store (resume); return the indices still to compute."""
        todo = []
        for i, point in enumerate(self.points):
            outcome = self.store.load(point["point_id"], self.hashes[i]) if (
                resume and self.store is not None) else None
            if outcome is None or outcome.state == "missing":
                todo.append(i)
            elif outcome.state == "valid" and (outcome.record.ok or not (
                    retry_failed or outcome.record.failure_kind in RECOMPUTED_FAILURES)):
                self.records[i] = outcome.record
                self.n_reused += 1
            else:
                if outcome.state == "damaged":
                    self.n_damaged += 1
                    log.warning("damaged record, recomputing point %s: %s", point["point_id"],
                                outcome.detail)
                elif outcome.state == "stale":
                    self.n_stale += 1
                    log.info("stale record, recomputing point %s: %s", point["point_id"],
                             outcome.detail)
                todo.append(i)
        return todo

    def finish(self, index: int, outcome: Outcome) -> None:
        """Record the outcome of point ``index``: store write, progress, the record in point order."""
        status, text, reason, kind, tb, wall = outcome
        record = PointRecord(point_id=self.points[index]["point_id"], inputs_sha256=self.hashes[index],
                             status=status, result=None if text is None else json.loads(text),
                             reason=reason, failure_kind=kind, traceback=tb, wall_time_s=wall)
        if not record.ok:
            log.warning("point %s failed: %s", record.point_id, reason)
        t0 = time.perf_counter()
        if self.store is not None:
            self.store.write(record)
        self.records[index] = record
        self.progress.update(record.ok)
        self.overhead_s += time.perf_counter() - t0

    def n_done(self) -> int:
        """Points with a record (computed in this run or reused)."""
        return sum(r is not None for r in self.records)


def _run_in_process(run: SweepRun, todo: list, evaluate: Callable) -> None:
    for index in todo:
        run.finish(index, evaluate_outcome(evaluate, run.points[index]))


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


class SweepExecutor:
    """Where the points of a sweep are computed: the seam between the engine and a way to run tasks.

    The engine plans (store, resume), an executor computes the points still to do, and the engine
    assembles the records in point order. An executor must

    * compute each point with :func:`evaluate_outcome` (so results pass through canonical JSON the
      same way everywhere) and hand every outcome to :meth:`SweepRun.finish` in the calling process,
      as soon as it is known (that writes the record: the store and resume do not depend on the
      executor);
    * turn a point that kills its worker into a failed outcome of kind :data:`WORKER_DIED_KIND`,
      and a point still running after ``run.point_timeout_s`` into :func:`timeout_outcome`;
    * on ``KeyboardInterrupt``, stop or cancel its work and let the exception propagate.

    Subclasses: :class:`LocalProcesses` (the default), :class:`InProcess`, and
    :class:`assessment.runs.dask_executor.DaskExecutor`.
    """

    name = "executor"
    supports_timeout = True
    """Whether the executor can stop a point that runs too long."""

    def validate(self, evaluate: Callable) -> None:
        """Raise :class:`SweepInputError` if ``evaluate`` cannot be run by this executor."""
        if not callable(evaluate):
            raise SweepInputError(f"evaluate must be callable, got {type(evaluate).__name__}")

    def describe(self, n_todo: int) -> str:
        """A short description for the log, e.g. ``jobs=2``."""
        return self.name

    def run(self, run: SweepRun, todo: list[int], evaluate: Callable) -> None:
        """Compute the points ``run.points[i]`` for ``i`` in ``todo`` (see the class docstring)."""
        raise NotImplementedError


class InProcess(SweepExecutor):
    """Points evaluated one after another in the calling process (debugger, profiler).

    A point that kills its process ends the run; there is no timeout.
    """

    name = "in-process"
    supports_timeout = False

    def run(self, run: SweepRun, todo: list[int], evaluate: Callable) -> None:
        """Evaluate the points serially here."""
        _run_in_process(run, todo, evaluate)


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
        self.jobs = _check_jobs(available_cpus() if jobs is None else jobs)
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


def run_sweep(points: Sequence[Mapping[str, Any]], evaluate: Callable[[dict], dict], *,
              jobs: int | None = None, store: ResultStore | None = None, resume: bool = False,
              progress=None, start_method: str = DEFAULT_START_METHOD, in_process: bool = False,
              retry_failed: bool = False, point_timeout_s: float | None = None,
              executor: SweepExecutor | None = None) -> SweepResult:
    """Evaluate independent points in parallel processes, store each result, return them in order.

    Parameters
    ----------
    points : sequence of dict
        Plain-data points (JSON-able), each with a unique ``point_id`` (safe file name). Everything
        that influences a result must be in its point: the inputs hash covers the whole dict. [-]
    evaluate : callable
        Top-level function ``evaluate(point) -> dict`` of JSON data; it receives the point as plain
        JSON data (lists, not tuples). [-]
    jobs : int or None
        Worker processes; None means the CPUs available to this process (``os.cpu_count()`` reduced
        to the affinity mask). Never more workers than points to compute. [-]
    store : ResultStore or None
        Where each finished point is written atomically (see :func:`assessment.runs.store.prepare`). [-]
    resume : bool
        Reuse the valid records of ``store``; compute only missing, damaged and stale points. [-]
    progress : Progress or None
        Reporter (:class:`assessment.runs.progress.Progress`); None is silent. [-]
    start_method : str
        ``"spawn"``, ``"forkserver"`` or ``"fork"``; default :data:`DEFAULT_START_METHOD`, see the
        module docstring. [-]
    in_process : bool
        Evaluate serially in this process (debugging, profiling). A point that kills its process
        then ends the run; results are otherwise identical. [-]
    retry_failed : bool
        On resume, recompute points whose stored record is a failure. [-]
    point_timeout_s : float or None
        Fail a point still running after this time with ``failure_kind="timeout"``; None: no limit.
        Local processes count from the submission, Dask from the start on a worker (see
        docs/production-runs.md). Not with ``in_process``. [s]
    executor : SweepExecutor or None
        Where the points are computed, e.g. :class:`assessment.runs.dask_executor.DaskExecutor`; None:
        :class:`LocalProcesses` with ``jobs`` and ``start_method`` (or :class:`InProcess` with
        ``in_process``). Given, it replaces those three arguments. [-]

    Returns
    -------
    SweepResult
        Records in point order, counts, failures and the proposed exit code.

    Raises
    ------
    SweepInputError
        Bad points (missing/duplicate/unsafe ``point_id``, non-JSON or non-finite values), bad
        ``jobs`` or ``point_timeout_s``, an ``evaluate`` that workers cannot import, an executor that
        cannot run (exit code 2).
    SweepInterrupted
        On Ctrl-C, after stopping the workers; finished points are in the store (exit code 130).
    """
    t_start = time.perf_counter()
    if executor is None:
        executor = InProcess() if in_process else LocalProcesses(jobs, start_method)
        if in_process:
            _check_jobs(available_cpus() if jobs is None else jobs)
    elif jobs is not None or in_process or start_method != DEFAULT_START_METHOD:
        raise SweepInputError("executor= replaces jobs, start_method and in_process: give one or the other")
    if point_timeout_s is not None:
        if isinstance(point_timeout_s, bool) or not isinstance(point_timeout_s, (int, float)) \
                or not point_timeout_s > 0 or point_timeout_s == float("inf"):
            raise SweepInputError(f"point_timeout_s={point_timeout_s!r}: expected a finite number of "
                                  "seconds > 0 (or None)")
        if not executor.supports_timeout:
            raise SweepInputError(f"a point timeout needs worker processes: the {executor.name} "
                                  "executor cannot stop a point that hangs")
    executor.validate(evaluate)
    plain, hashes = _normalise_points(points)
    run = SweepRun(plain, hashes, store, progress, point_timeout_s)
    todo = run.plan(resume, retry_failed)
    n_reused_failed = sum(1 for r in run.records if r is not None and not r.ok)
    run.progress.start(len(plain), run.n_reused, n_reused_failed)
    log.info("sweep: %d points, %d to compute, %d from the store, %s", len(plain), len(todo),
             run.n_reused, executor.describe(len(todo)))
    try:
        if todo:
            executor.run(run, todo, evaluate)
    except KeyboardInterrupt:
        folder = None if store is None else str(store.folder)
        raise SweepInterrupted(run.n_done(), len(plain), folder) from None
    run.progress.close()
    return SweepResult(records=tuple(run.records), n_reused=run.n_reused, n_damaged=run.n_damaged,
                       n_stale=run.n_stale, wall_time_s=time.perf_counter() - t_start,
                       overhead_s=run.overhead_s)

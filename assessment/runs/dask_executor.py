"""Dask executor of the sweep engine: the same points and records, computed on a Dask cluster.

Imported only when a run asks for it (``--executor dask``). It needs the optional extra
``pip install ".[dask]"`` (Dask's ``distributed``), which is imported inside the functions, so that
this module imports without it and :func:`require_distributed` can say what to install.

What a run means does not change (docs/production-runs.md, "Dask"):

* **Same computation.** Every point runs through :func:`assessment.runs.executor.evaluate_outcome` on a
  worker; its outcome comes back to the submitting process, which writes the record as the future
  completes. Store, resume, point order and the files written from the records are those of a local
  run, so a run started on a cluster can be resumed locally and the other way round.
* **Version guard.** Before any point is submitted, every worker reports its environment
  (:func:`worker_environment`: tool version and a digest of its sources, Python, numpy, scipy,
  Exudyn and the Exudyn module it loads); each task checks it again (workers may join later) and
  after its point checks the Exudyn module actually loaded. A worker that differs from the
  submitting process is refused with :class:`WorkerEnvironmentError` (exit code 2), naming the
  worker and both versions; its outcome is never recorded.
* **Worker deaths.** A worker that dies while running a point (crash, kill, out of memory) is
  replaced by its nanny and the point runs again on another worker, up to the scheduler's
  ``allowed-failures`` (:data:`DEFAULT_WORKER_RETRIES` on a cluster that the run starts); then the
  point fails as ``worker_died`` with a reason naming the retries and the last worker.
* **Timeout** (``point_timeout_s``): counted from the start of the point on a worker (each task
  reports its start; time waiting in the scheduler's queue does not count; a retry after a worker
  death starts the clock again). A point over the limit is recorded as ``timeout``, its future
  cancelled and its worker restarted through its nanny (a running task cannot be stopped otherwise).
* **Ctrl-C** cancels every future; a cluster the run started is closed (its workers end), on an
  existing cluster points already running finish on their workers and their results are dropped.
* **Dask's own log** (:func:`dask_log_level`): warnings and errors of the scheduler, nannies and
  workers, not their INFO lines about connections and start-up; only errors with ``quiet``, everything
  with ``debug``.
"""
from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import platform
import queue
import signal
import sys
import threading
import time
import traceback
import uuid
from pathlib import Path
from typing import Any, Callable, Iterator

from assessment.runs.errors import SweepInputError
from assessment.runs.executor import (EXCEPTION_KIND, WORKER_DIED_KIND, Outcome, SweepExecutor, SweepRun,
                                      evaluate_outcome, failed_outcome, timeout_outcome)
from assessment.runs.local_executor import available_cpus

log = logging.getLogger(__name__)

DEFAULT_WORKER_RETRIES = 3
"""Runs of a point on further workers after the worker running it died, on a cluster that the run
starts itself (Dask's own default of ``distributed.scheduler.allowed-failures``)."""
ENVIRONMENT_KEYS = ("tool_version", "tool_sources_sha256", "python", "numpy", "scipy", "exudyn",
                    "exudyn_module")
"""What a worker must share with the submitting process (see :func:`worker_environment`)."""
_LABELS = {"tool_version": "tool version", "tool_sources_sha256": "tool sources (sha256)",
           "python": "Python", "numpy": "numpy", "scipy": "scipy", "exudyn": "Exudyn",
           "exudyn_module": "Exudyn module"}
_TOOL_PACKAGES = ("assessment", "vehicles", "wind")
_REFUSED = "refused"
_PLUGIN_NAME = "crosswind-cwc-local-worker"
_RESTART_TIMEOUT_S = 60.0
_DASK_LOGGER = "distributed"
_environment: dict | None = None


def require_distributed():
    """Return the ``distributed`` module, or raise an input error saying how to install it.

    Raises
    ------
    SweepInputError
        Dask's distributed scheduler is not installed (exit code 2).
    """
    try:
        import distributed
    except ImportError as exc:
        raise SweepInputError(
            f"--executor dask needs Dask's distributed scheduler, which is not installed ({exc}); "
            "install the optional extra: pip install \".[dask]\" in a checkout, or "
            "pip install \"crosswind-cwc[dask]\"") from exc
    return distributed


# --------------------------------------------------------------------------------------------------
# what a worker must share with the submitting process


def _tool_sources_sha256() -> str:
    """sha256 over the tool's Python sources (relative path and bytes of every module, sorted)."""
    import assessment
    root = Path(assessment.__file__).resolve().parent.parent
    files = sorted((path.relative_to(root).as_posix(), path) for package in _TOOL_PACKAGES
                   for path in (root / package).rglob("*.py") if "__pycache__" not in path.parts)
    digest = hashlib.sha256()
    for name, path in files:
        data = path.read_bytes()
        digest.update(f"{name}\0{len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()


def _cpu_has_avx2() -> bool:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("flags"):
                    return "avx2" in line.split()
    except OSError:
        pass
    return False


def exudyn_module() -> str:
    """The compiled Exudyn module this process uses: ``"exudynCPPfast"`` or ``"exudynCPP"``.

    Once exudyn is imported, the module loaded. Before (this layer does not import Exudyn), the one
    Exudyn's own rule will load: the fast module when it is asked for (``sys.exudynFast`` or
    ``EXUDYN_MODULE=fast``) and the CPU reports AVX2 (Linux), else the regular one.
    """
    if "exudyn" in sys.modules:
        return "exudynCPPfast" if "exudyn.exudynCPPfast" in sys.modules else "exudynCPP"
    asked = getattr(sys, "exudynFast", os.environ.get("EXUDYN_MODULE", "").strip().lower() == "fast")
    return "exudynCPPfast" if asked and _cpu_has_avx2() else "exudynCPP"


def _distribution_version(name: str) -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def worker_environment(refresh: bool = False) -> dict:
    """What decides the numbers a process computes: versions, sources, the Exudyn module.

    Parameters
    ----------
    refresh : bool
        Read everything again instead of the values cached by the first call in this process. [-]

    Returns
    -------
    dict
        ``tool_version``, ``tool_sources_sha256``, ``python``, ``numpy``, ``scipy``, ``exudyn``
        (installed versions) and ``exudyn_module`` (:func:`exudyn_module`).
    """
    global _environment
    if _environment is None or refresh:
        import numpy
        from assessment.settings import version
        _environment = {"tool_version": version.TOOL_VERSION, "tool_sources_sha256": _tool_sources_sha256(),
                        "python": platform.python_version(), "numpy": numpy.__version__,
                        "scipy": _distribution_version("scipy"), "exudyn": _distribution_version("exudyn")}
    _environment["exudyn_module"] = exudyn_module()
    return dict(_environment)


def environment_differences(expected: dict, found: dict) -> list[str]:
    """Human-readable differences of a worker's environment from the submitting process's."""
    out = []
    for key in ENVIRONMENT_KEYS:
        mine, theirs = expected.get(key), found.get(key)
        if mine != theirs:
            if key == "tool_sources_sha256":
                mine, theirs = str(mine)[:12] + "...", str(theirs)[:12] + "..."
            out.append(f"{_LABELS[key]} {theirs} (this run: {mine})")
    return out


class WorkerEnvironmentError(SweepInputError):
    """A Dask worker would not compute what a local run computes (exit code 2).

    Attributes
    ----------
    worker : str
        Address of the worker. [-]
    differences : list of str
        What differs, each ``"<what> <worker's> (this run: <ours>)"``. [-]
    """

    def __init__(self, worker: str, differences: list[str]):
        self.worker, self.differences = worker, list(differences)
        super().__init__(
            f"Dask worker {worker} refused, it does not match this run: {'; '.join(differences)}. "
            "Every worker must have the same install as the submitting process (same tool, Python, "
            "numpy, scipy, Exudyn and Exudyn module: docs/production-runs.md, 'Running on a real cluster'); "
            "points already finished are stored, continue with --resume once the workers match")


class DaskClusterError(RuntimeError):
    """The cluster lost the run's work (e.g. the scheduler went away); finished points are stored."""


# --------------------------------------------------------------------------------------------------
# worker side


def _task(evaluate: Callable, point: dict, expected: dict, topic: str | None, key: str) -> tuple:
    """One point on a worker: the environment guard, the start event, the point, the Exudyn check."""
    from distributed import get_worker
    worker = get_worker()
    found = worker_environment()
    if environment_differences(expected, found):
        return (_REFUSED, worker.address, found)
    os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
    if topic is not None:
        worker.log_event(topic, {"key": key, "worker": worker.address})
    outcome = evaluate_outcome(evaluate, point)
    found = worker_environment()             # exudyn is imported now: the module actually loaded
    if found["exudyn_module"] != expected["exudyn_module"]:
        return (_REFUSED, worker.address, found)
    return outcome


def _local_worker_setup() -> None:
    """In a worker of a cluster started by the run: Ctrl-C is the client's, stdout goes to stderr."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: nothing to do, the client stops the cluster anyway
        pass
    try:
        sys.stdout.flush()
        os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    except (AttributeError, OSError, ValueError):
        sys.stdout = sys.stderr


def _worker_plugin():
    """A worker plugin running :func:`_local_worker_setup` in every worker, restarted ones too."""
    from distributed import WorkerPlugin

    class LocalWorkerSetup(WorkerPlugin):
        idempotent = True

        def setup(self, worker):
            _local_worker_setup()

    return LocalWorkerSetup()


# --------------------------------------------------------------------------------------------------
# submitting side


def dask_log_level(quiet: bool = False, debug: bool = False) -> int:
    """Level of Dask's ``distributed`` loggers during a run: ``logging.INFO`` with ``debug`` (Dask's own
    default, which reports every connection, worker start and plugin), ``logging.ERROR`` with ``quiet``,
    else ``logging.WARNING``."""
    return logging.INFO if debug else logging.ERROR if quiet else logging.WARNING


@contextlib.contextmanager
def _dask_logging(level: int) -> Iterator[None]:
    """The ``distributed`` logger of this process at ``level`` (the scheduler and the nannies of a
    LocalCluster log here); on exit its previous level again, unless it was set meanwhile."""
    logger = logging.getLogger(_DASK_LOGGER)
    before = logger.level
    logger.setLevel(level)
    try:
        yield
    finally:
        if logger.level == level:
            logger.setLevel(before)


def local_cluster(n_workers: int, worker_retries: int = DEFAULT_WORKER_RETRIES, log_level: int = logging.ERROR):
    """A Dask ``LocalCluster`` set up the way the sweep needs it, on 127.0.0.1 only.

    One single-threaded worker process per point in flight (Exudyn gains nothing from threads),
    each under a nanny that replaces it when it dies; the scheduler hands a worker its next point
    only when it is free (``worker-saturation`` 1.0, so a worker's death concerns one point only)
    and gives a point ``worker_retries`` further runs after worker deaths. The workers ignore
    Ctrl-C and write their stdout to stderr, like local worker processes. The scheduler's web
    server (the dashboard when bokeh is installed) listens on a free port of 127.0.0.1
    (``cluster.dashboard_link``), never on a fixed port that another run may hold.

    Parameters
    ----------
    n_workers : int
        Worker processes. [-]
    worker_retries : int
        Scheduler's ``allowed-failures``. [-]
    log_level : int
        Least level of the worker processes' Dask log lines (Dask's ``silence_logs``; the scheduler and
        nannies log in this process: :class:`DaskExecutor` sets that level). [-]

    Returns
    -------
    distributed.LocalCluster
        The running cluster; close it with ``cluster.close()``.
    """
    distributed = require_distributed()
    import dask
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                           scheduler_kwargs={"allowed_failures": worker_retries},
                                           silence_logs=log_level)
    try:
        with distributed.Client(cluster, set_as_default=False) as client:
            client.register_plugin(_worker_plugin(), name=_PLUGIN_NAME)
    except BaseException:
        cluster.close()
        raise
    return cluster


class DaskExecutor(SweepExecutor):
    """Points as futures on a Dask cluster: an existing one (``scheduler``) or a LocalCluster.

    Parameters
    ----------
    scheduler : str or None
        Address of a running scheduler (``tcp://host:8786``, ``tls://...``); the cluster is used as
        it is (its ``allowed-failures`` bounds the retries). None: the run starts a
        :func:`local_cluster` of ``n_workers`` and stops it at the end. [-]
    n_workers : int or None
        Workers of the LocalCluster; None: the CPUs available to this process. [-]
    worker_retries : int
        Retries after worker deaths on the LocalCluster (:data:`DEFAULT_WORKER_RETRIES`). [-]
    connect_timeout_s : float
        How long to try to reach ``scheduler``. [s]
    quiet : bool
        Dask logs errors only (the run's ``--quiet``). [-]
    debug : bool
        Dask logs everything, its INFO lines too (the run's ``--debug``); else warnings and errors
        (:func:`dask_log_level`). [-]

    Raises
    ------
    SweepInputError
        Dask is not installed, both ``scheduler`` and ``n_workers`` are given, or a count is not an
        integer >= 1 (>= 0 for the retries).
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, n_workers: int | None = None, *,
                 worker_retries: int = DEFAULT_WORKER_RETRIES, connect_timeout_s: float = 30.0,
                 quiet: bool = False, debug: bool = False):
        require_distributed()
        if scheduler is not None and n_workers is not None:
            raise SweepInputError("--scheduler (an existing Dask cluster) and --dask-workers (a local "
                                  "cluster started by the run) exclude each other")
        for what, value, least in (("--dask-workers", n_workers, 1), ("worker_retries", worker_retries, 0)):
            if value is not None and (not isinstance(value, int) or isinstance(value, bool) or value < least):
                raise SweepInputError(f"{what} {value!r}: expected an integer >= {least}")
        self.scheduler, self.n_workers = scheduler, n_workers
        self.worker_retries, self.connect_timeout_s = worker_retries, connect_timeout_s
        self.log_level = dask_log_level(quiet, debug)

    def describe(self, n_todo: int) -> str:
        """Which cluster, for the log."""
        if self.scheduler is not None:
            return f"dask scheduler {self.scheduler}"
        return f"dask LocalCluster of {self.n_workers or available_cpus()} workers"

    def validate(self, evaluate: Callable) -> None:
        """``evaluate`` must be callable and serialisable for the workers."""
        super().validate(evaluate)
        from distributed.protocol.pickle import dumps
        try:
            dumps(evaluate)
        except Exception as exc:
            raise SweepInputError(f"evaluate {evaluate!r} cannot be sent to Dask workers "
                                  f"({type(exc).__name__}: {exc})") from exc

    @contextlib.contextmanager
    def client(self) -> Iterator[Any]:
        """A ``distributed.Client`` of the cluster, closed on exit (with the LocalCluster if started).

        Raises
        ------
        SweepInputError
            The scheduler cannot be reached (exit code 2).
        """
        distributed = require_distributed()
        cluster = None
        with contextlib.ExitStack() as stack:
            stack.enter_context(_dask_logging(self.log_level))
            if self.scheduler is None:
                cluster = local_cluster(self.n_workers or available_cpus(), self.worker_retries, self.log_level)
                stack.callback(cluster.close)
                log.info("Dask LocalCluster of the run: scheduler %s, dashboard %s",
                         cluster.scheduler_address, cluster.dashboard_link)
            try:
                client = distributed.Client(cluster if cluster is not None else self.scheduler,
                                            timeout=self.connect_timeout_s, set_as_default=False)
            except (OSError, TimeoutError) as exc:
                raise SweepInputError(f"--scheduler {self.scheduler}: cannot reach the Dask scheduler "
                                      f"({type(exc).__name__}: {exc})") from exc
            try:
                yield client
            except KeyboardInterrupt:
                # the teardown of an interrupted run's cluster logs the comms it cuts (with tracebacks): the run
                # has said what it stopped, so Dask's own loggers stay quiet from here (not restored on exit)
                for name in ("distributed", "tornado"):
                    logging.getLogger(name).setLevel(logging.CRITICAL)
                raise
            finally:
                client.close()

    def run(self, run: SweepRun, todo: list[int], evaluate: Callable) -> None:
        """Check the workers, submit every point, record each outcome as its future completes."""
        with self.client() as client:
            expected = worker_environment(refresh=True)
            check_workers(client, expected)
            sweep = _DaskSweep(client, run, expected)
            try:
                sweep.submit(todo, evaluate)
                sweep.drain()
            finally:
                sweep.close()


def check_workers(client, expected: dict) -> dict:
    """Ask every worker of ``client``'s cluster for its environment; refuse one that differs.

    Returns
    -------
    dict
        ``{worker address: environment}`` of the workers present now.

    Raises
    ------
    WorkerEnvironmentError
        For the first worker (by address) whose environment differs from ``expected``.
    """
    reports = client.run(worker_environment, True)
    for address in sorted(reports):
        differences = environment_differences(expected, reports[address])
        if differences:
            raise WorkerEnvironmentError(address, differences)
    if not reports:
        log.warning("the Dask cluster has no workers yet: the points wait until workers join")
    return reports


class _DaskSweep:
    """The futures of one run: submitted in point order, each recorded here as it completes."""

    def __init__(self, client, run: SweepRun, expected: dict):
        self.client, self.run, self.expected = client, run, expected
        self.events: queue.Queue = queue.Queue()
        self.futures: dict = {}     # key -> (future, point index)
        self.started: dict = {}     # key -> (monotonic time the start event arrived, worker address)
        self.restarts: list = []
        self.topic = None

    def submit(self, todo: list[int], evaluate: Callable) -> None:
        """Submit the points (in the order of ``todo``, which the scheduler keeps)."""
        token = uuid.uuid4().hex[:12]
        if self.run.point_timeout_s is not None:
            self.topic = f"crosswind-cwc-start-{token}"
            self.client.subscribe_topic(self.topic, lambda event: self.events.put(("start", event[1])))
        for index in todo:
            point = self.run.points[index]
            key = f"cwc-{point['point_id']}-{token}"
            future = self.client.submit(_task, evaluate, point, self.expected, self.topic, key, key=key,
                                        pure=False)
            self.futures[key] = (future, index)
            future.add_done_callback(lambda fut: self.events.put(("done", fut.key)))

    def drain(self) -> None:
        """Record outcomes as futures complete; tick the progress; stop overdue points."""
        limit = self.run.point_timeout_s
        while self.futures:
            wait_s = self.run.progress_interval
            if limit is not None and self.started:
                first_deadline = min(t for t, _ in self.started.values()) + limit
                wait_s = max(0.0, min(wait_s, first_deadline - time.monotonic()))
            try:
                kind, payload = self.events.get(timeout=wait_s)
            except queue.Empty:
                kind, payload = None, None
            self.run.progress.tick()
            if kind == "done":
                self._finished(payload)
            elif kind == "start" and payload.get("key") in self.futures:
                self.started[payload["key"]] = (time.monotonic(), payload.get("worker"))
            if limit is not None:
                self._stop_overdue(limit)

    def _finished(self, key: str) -> None:
        entry = self.futures.pop(key, None)
        if entry is None:          # stopped by this run (timeout) before its end arrived
            return
        future, index = entry
        self.started.pop(key, None)
        outcome = self._outcome(future, index)
        future.release()
        self.run.finish(index, outcome)

    def _outcome(self, future, index: int) -> Outcome:
        point_id = self.run.points[index]["point_id"]
        if future.status == "finished":
            outcome = future.result()
            if outcome[0] == _REFUSED:
                raise WorkerEnvironmentError(outcome[1], environment_differences(self.expected, outcome[2]))
            return tuple(outcome)
        if future.status == "cancelled":
            raise DaskClusterError(f"Dask cancelled point {point_id} (was the scheduler lost or "
                                   "restarted?); the finished points are stored, continue with --resume")
        exc = future.exception()
        from distributed.scheduler import KilledWorker
        if isinstance(exc, KilledWorker):
            last = getattr(exc.last_worker, "address", exc.last_worker)
            return failed_outcome(
                f"WorkerDied: {exc.allowed_failures + 1} Dask workers died while evaluating this point "
                f"(a crash in compiled code, a kill signal, out of memory); it was retried "
                f"{exc.allowed_failures} times (the scheduler's allowed-failures); last worker {last}",
                WORKER_DIED_KIND, str(exc), time.perf_counter())
        return failed_outcome(f"{type(exc).__name__}: {exc}", EXCEPTION_KIND,
                              "".join(traceback.format_exception(exc)), time.perf_counter())

    def _stop_overdue(self, limit: float) -> None:
        now = time.monotonic()
        for key, (t0, worker) in sorted(self.started.items(), key=lambda kv: self.futures[kv[0]][1]):
            if now - t0 < limit:
                continue
            future, index = self.futures[key]
            if future.done():      # it ended meanwhile: its own outcome counts
                self._finished(key)
                continue
            del self.futures[key], self.started[key]
            future.cancel()
            log.warning("point %s timed out after %.1f s on %s; restarting that worker",
                        self.run.points[index]["point_id"], now - t0, worker)
            self.run.finish(index, timeout_outcome(limit, now - t0))
            self._restart(worker)

    def _restart(self, worker: str | None) -> None:
        """Restart a worker through its nanny, in the background (the records go on meanwhile)."""
        if worker is None:
            return

        def restart():
            try:
                self.client.restart_workers([worker], timeout=_RESTART_TIMEOUT_S, raise_for_error=False)
            except Exception as exc:  # a worker without a nanny, a closing client: say so, go on
                log.warning("could not restart Dask worker %s after a timeout: %s", worker, exc)

        thread = threading.Thread(target=restart, name=f"restart {worker}", daemon=True)
        thread.start()
        self.restarts.append(thread)

    def close(self) -> None:
        """Cancel what is left (Ctrl-C, an error), stop listening, wait for worker restarts."""
        left = [future for future, _ in self.futures.values()]
        self.futures.clear()
        if left:
            with contextlib.suppress(Exception):
                self.client.cancel(left)
        if self.topic is not None:
            with contextlib.suppress(Exception):
                self.client.unsubscribe_topic(self.topic)
        for thread in self.restarts:
            thread.join(timeout=_RESTART_TIMEOUT_S)

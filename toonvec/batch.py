"""Many exports at once: each clip is one task on an executor, its result yielded as it completes.

A task carries only what was asked for (:class:`ExportJob`: paths, names, numbers), so it
pickles to any ``concurrent.futures.Executor``; the worker checks it with ``make_job`` and
runs it, so a bad clip fails alone, as a result, with the error a single export raises.
Workers keep dlib's models between clips (the predictor is a 99 MB file): the default
process pool's initializer, or the Dask worker plugin (``toonvec.cluster``), loads them once
into the worker's state, and every clip the worker runs borrows them. A worker started any
other way tracks each clip like a single export does, loading the models itself.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Generator, Iterable, Iterator, Mapping
from concurrent.futures import Executor, Future, as_completed
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from .contracts import ExportReport
from .errors import ToonvecError, UsageError
from .model import FaceModel

if TYPE_CHECKING:  # the tracker loads OpenCV; importing toonvec must not
    from .tracker.dlib import DlibModels

#: Environment variables that cap a numeric library's own thread pool (OpenMP, OpenBLAS, MKL).
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
#: The attribute of a worker process that holds its :class:`WorkerState`.
_STATE = "toonvec_worker_state"
_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


@dataclass(frozen=True, slots=True)
class ExportJob:
    """One export as :func:`toonvec.export` takes it: ``source``, ``output`` (None: beside the
    source), ``format``, ``model`` and the other options by their Python names.

    Everything in it crosses to a worker process, so ``model`` is a name or a file there (a
    :class:`FaceModel` object only with a thread pool); relative paths are read where the
    worker runs.
    """

    source: str | os.PathLike[str]
    output: str | os.PathLike[str] | None = None
    format: str | None = None
    model: str | os.PathLike[str] | FaceModel = "male"
    options: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class ExportResult:
    """How one job of a batch ended: its ``report``, or the ``error`` that stopped it."""

    job: ExportJob
    report: ExportReport | None = None
    error: ToonvecError | None = None
    #: Wall time the worker spent on the job, checks included, and the CPU time of its process meanwhile.
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    #: The worker process's peak resident memory so far, in bytes (0 where it cannot be known).
    peak_memory: int = 0
    #: The reports of what the run wrote beside ``report``'s output (the sound, with ``audio=True``).
    beside: tuple[ExportReport, ...] = ()

    @property
    def ok(self) -> bool:
        return self.error is None


class WorkerState:
    """What a worker process keeps between clips: loaded sets of dlib's models.

    A clip borrows a set for its run; clips running at once in one process (a Dask worker with
    several threads) each get their own, so a set is never used by two threads at a time.
    """

    def __init__(self) -> None:
        self._free: list[DlibModels] = []
        self._lock = threading.Lock()
        #: Sets loaded so far: one per clip running at a time, however many clips ran.
        self.loads = 0
        #: Clips that tracked with a set of this state's.
        self.clips = 0

    @contextlib.contextmanager
    def models(self) -> Iterator[DlibModels]:
        from .tracker.dlib import load_models

        with self._lock:
            models = self._free.pop() if self._free else None
            self.clips += 1
        if models is None:
            models = load_models()
            with self._lock:
                self.loads += 1
        try:
            yield models
        finally:
            with self._lock:
                self._free.append(models)

    def preload(self) -> None:
        """Load one set now, so the first clip does not pay for it (and a worker without dlib says so at once)."""
        if not self.loads:
            from .tracker.dlib import load_models

            with self._lock:
                self._free.append(load_models())
                self.loads += 1


def start_worker() -> WorkerState:
    """Make this process a batch worker: one thread per numeric library, the models loaded once.

    The thread caps matter for N workers to use N cores, not N squared: OpenCV's own pool is
    set to one thread, and the variables cover libraries loaded after this (numpy's OpenBLAS is
    already loaded with toonvec; it only works on a few dozen points per frame here).
    """
    for name in THREAD_VARIABLES:
        os.environ[name] = "1"
    import cv2

    cv2.setNumThreads(1)
    process = multiprocessing.current_process()
    state = getattr(process, _STATE, None)
    if state is None:
        state = WorkerState()
        setattr(process, _STATE, state)
    state.preload()
    return state


def worker_counts() -> tuple[int, int]:
    """(sets of dlib's models loaded, clips tracked with them) by this process as a batch worker."""
    state = getattr(multiprocessing.current_process(), _STATE, None)
    return (0, 0) if state is None else (state.loads, state.clips)


def _pool_worker(pids: Any) -> None:
    """The default pool's initializer: a worker (see :func:`start_worker`) that says its pid, so
    an interrupted batch can stop it, and that stops on SIGTERM, SIGINT or SIGHUP."""
    for number in _SIGNALS:
        signal.signal(number, _stop)
    pids.put(os.getpid())
    start_worker()


def _stop(number: int, frame: object) -> None:
    """A worker told to stop: once, quietly (SystemExit), through every ``finally`` of the clip it
    runs, so its temporary files go with it."""
    for other in _SIGNALS:
        signal.signal(other, signal.SIG_IGN)
    raise SystemExit(128 + number)


def export_one(job: ExportJob) -> ExportResult:
    """Check and run one job where this is called (a worker); a ToonvecError becomes the result."""
    from .job import make_job
    from .pipeline import run

    began, cpu = time.perf_counter(), time.process_time()
    state = getattr(multiprocessing.current_process(), _STATE, None)
    try:
        checked = make_job(job.source, job.output, format=job.format, model=job.model, **job.options)
        with contextlib.ExitStack() as borrowed:
            if state is not None and checked.source.track is None and checked.tracker is None:
                from .tracker.dlib import DlibTracker

                models = borrowed.enter_context(state.models())
                tracker = DlibTracker.for_clip(checked.source.clip.frame_count, face=checked.face, models=models)
                checked = replace(checked, tracker=tracker)
            report, *beside = run(checked, progress=False)  # the output asked for, then the sound beside it
    except ToonvecError as error:
        return ExportResult(job, error=error, **_costs(began, cpu))
    return ExportResult(job, report=report, beside=tuple(beside), **_costs(began, cpu))


def _costs(began: float, cpu: float) -> dict[str, Any]:
    return {"seconds": time.perf_counter() - began, "cpu_seconds": time.process_time() - cpu,
            "peak_memory": _peak_memory()}


def _peak_memory() -> int:
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return 0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024  # macOS counts bytes, Linux kilobytes


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def export_many(jobs: Iterable[ExportJob | str | os.PathLike[str]], *, executor: Executor | None = None,
                workers: int | None = None) -> Generator[ExportResult, None, None]:
    """Run every job (an :class:`ExportJob`, or a source exported with the defaults) and yield each
    result as it completes, a failed one with its error.

    ``executor`` is any ``concurrent.futures.Executor`` (a Dask cluster's
    ``Client.get_executor()``, a thread pool); by default a process pool of ``workers``
    processes (one per core), each loading dlib's models once. Stopping early (closing the
    generator, Ctrl-C) cancels the jobs not started, and in the default pool stops the running
    ones too, leaving no partial output. Arguments that cannot work raise here, at the call, not
    at the first result.
    """
    todo = [job if isinstance(job, ExportJob) else ExportJob(job) for job in jobs]
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise UsageError(f"workers must be a whole number, 1 or more, not {workers!r}")
    if workers is not None and executor is not None:
        raise UsageError("workers sizes the default process pool; an executor given has its own workers")
    if executor is None and any(isinstance(job.model, FaceModel) for job in todo):
        raise UsageError("a FaceModel object does not cross to worker processes: give the model's name or "
                         "file, or pass a thread pool as the executor")
    return _stream(todo, executor, workers)


def _stream(todo: list[ExportJob], executor: Executor | None,
            workers: int | None) -> Generator[ExportResult, None, None]:
    """:func:`export_many`'s results, on ``executor`` or a process pool of its own."""
    if not todo:
        return
    if executor is not None:
        yield from _run(todo, executor)
        return
    from concurrent.futures import ProcessPoolExecutor

    # Workers start from a clean process, never a fork of this one: a fork copies the locks other
    # threads held (OpenCV's pool, a decoder's), and a worker could wait on one for ever.
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    pids = context.SimpleQueue()
    pool = ProcessPoolExecutor(min(workers or default_workers(), len(todo)), mp_context=context,
                               initializer=_pool_worker, initargs=(pids,))
    finished = False
    try:
        yield from _run(todo, pool)
        finished = True
    finally:
        if not finished:  # interrupted: the running clips stop too, each removing its temporary files
            pool.shutdown(wait=False, cancel_futures=True)
            while not pids.empty():
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pids.get(), signal.SIGTERM)
        pool.shutdown(wait=True)
        pids.close()


def _run(todo: list[ExportJob], executor: Executor) -> Iterator[ExportResult]:
    futures: dict[Future[ExportResult], ExportJob] = {}
    try:
        for job in todo:
            futures[executor.submit(export_one, job)] = job
        for future in as_completed(futures):
            job = futures[future]
            yield replace(_result(future, job), job=job)  # the caller's own job, not a worker's copy
    finally:
        for future in futures:
            future.cancel()


def _result(future: Future[ExportResult], job: ExportJob) -> ExportResult:
    """The job's result; an executor's own failure (a worker that died, a job that would not
    pickle, a bug) is that job's error, so one clip's crash does not end the batch."""
    try:
        return future.result()
    except Exception as exc:  # noqa: BLE001 - reported as the job's failure, with its type
        error = ToonvecError(f"{type(exc).__name__}: {exc}", path=job.source)
        error.__cause__ = exc
        return ExportResult(job, error=error)


__all__ = ["ExportJob", "ExportResult", "WorkerState", "export_many", "export_one", "start_worker", "worker_counts"]

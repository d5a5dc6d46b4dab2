"""Running many independent points on dask.distributed: ``run_points(function, points, ...)``.

The one executor of the project: parameter sweeps, the diagnosis benchmark of
hidden-effect cases and Monte-Carlo coverage checks all call it.

- With no ``scheduler`` a ``LocalCluster`` of ``workers`` single-threaded
  processes starts (default: one per core) and stops afterwards; ``scheduler``
  may name a running scheduler (``"tcp://host:8786"``), or be a
  ``distributed.Client`` or cluster object.  ``workers=0`` runs the points in
  this process without Dask (the reference for the distributed runs).
- ``function(point: dict) -> dict`` must be importable by the workers (a
  top-level function of a module on their ``sys.path``).  LocalCluster workers
  are spawned with this process' ``sys.path``, so an uninstalled checkout works;
  the workers of an existing cluster need the package installed, and are asked
  up front whether they can import the function's module.
- A point that raises is recorded as failed with ``"ExceptionType: message"``;
  a point whose result says ``converged = False`` is recorded as failed with
  the result's ``reason``.  The run goes on.
- A worker that dies loses nothing: the scheduler reruns its points on the
  other workers (a point that kills ``allowed-failures`` workers in a row is
  recorded as failed with Dask's ``KilledWorker`` reason).
- With a ``folder`` every finished point is stored at once
  (:class:`~analysis.studies.store.RunStore`); running the same points into the
  same folder again computes only the missing ones.
- Results do not depend on the number of workers or on the order in which
  points finish: records are returned sorted by point index.  A function that
  draws random numbers must take its seed from the point
  (:func:`analysis.studies.design.spawn_seeds`).
"""
from __future__ import annotations

import importlib
import logging
import os
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial
from typing import Any, Callable, Iterator, Mapping, Sequence

from .store import PointRecord, RunStore, fingerprint, plain, point_key


class ExecutorError(ValueError):
    """The cluster cannot run these points (e.g. its workers cannot import the function)."""


@dataclass
class RunResult:
    """Every point's record in index order, and how many were computed now or found stored."""

    records: list[PointRecord]
    computed: int
    resumed: int
    seconds: float
    folder: Any = None
    fingerprint: str = ""

    @property
    def n_failed(self) -> int:
        return sum(not r.ok for r in self.records)

    def summary(self) -> str:
        text = (f"{len(self.records)} points: {len(self.records) - self.n_failed} ok, {self.n_failed} failed; "
                f"{self.computed} computed in {self.seconds:.1f} s, {self.resumed} already stored")
        kinds: dict[str, list[str]] = {}
        for r in self.records:
            if not r.ok:
                kinds.setdefault((r.reason or "?").split(":")[0], []).append(r.reason or "?")
        if kinds:
            common = sorted(kinds.items(), key=lambda kv: -len(kv[1]))
            text += "; failures: " + "; ".join(f"{len(reasons)} x {kind} (e.g. {reasons[0]})"
                                              for kind, reasons in common)
        return text


def function_name(function: Callable) -> str:
    """``module:qualname`` of ``function`` (of the wrapped function for a ``functools.partial``)."""
    inner = function.func if isinstance(function, partial) else function
    name = f"{getattr(inner, '__module__', '?')}:{getattr(inner, '__qualname__', repr(inner))}"
    if isinstance(function, partial):
        name += "(" + ",".join([repr(a) for a in function.args]
                               + [f"{k}={v!r}" for k, v in sorted(function.keywords.items())]) + ")"
    return name


def evaluate_point(function: Callable, index: int, key: str, point: Mapping[str, Any]) -> PointRecord:
    """Run one point; never raises for the point's own failures."""
    start = time.perf_counter()
    try:
        result = function(dict(point))
        if not isinstance(result, Mapping):
            raise TypeError(f"the point function returned a {type(result).__name__}, not a dict")
        result = plain(result)
    except Exception as exc:  # the point failed; the run goes on
        return PointRecord(index, key, "failed", None, _reason(exc), time.perf_counter() - start)
    seconds = time.perf_counter() - start
    if result.get("converged") is False:
        reason = result.get("reason") or "the model reported that it did not converge"
        return PointRecord(index, key, "failed", None, f"not converged: {reason}", seconds)
    return PointRecord(index, key, "ok", result, None, seconds)


def evaluate_batch(function: Callable, batch: Sequence[tuple[int, str, Mapping]]) -> list[PointRecord]:
    """The task a worker runs: a few points, one after the other."""
    return [evaluate_point(function, index, key, point) for index, key, point in batch]


def run_points(function: Callable[[dict], dict], points: Sequence[Mapping[str, Any]], *,
               folder=None, scheduler=None, workers: int | None = None, batch_size: int = 1,
               progress: bool = True, label: str | None = None, identity: str | None = None,
               manifest: Mapping[str, Any] | None = None, retry_failed: bool = False,
               on_record: Callable[[PointRecord], None] | None = None) -> RunResult:
    """Evaluate ``function`` at every point; return the records in point order.

    ``folder`` stores records as they finish and resumes an interrupted run;
    ``identity`` (default ``module:qualname`` of the function) and the points
    make the run's fingerprint: another fingerprint in the same folder is an
    error.  ``manifest`` adds information to the folder's ``run.json``.
    ``batch_size`` points go to a worker per task (fewer, larger tasks for
    cheap points).  ``retry_failed`` computes the stored failed points again
    (after a cluster trouble, or a fixed model bug of the same version); their
    new records replace the old.  ``on_record`` is called in this process for
    every newly finished point.
    """
    if batch_size < 1:
        raise ValueError(f"batch_size must be >= 1, got {batch_size}")
    if workers is not None and workers < 0:
        raise ValueError(f"workers must be >= 0, got {workers}")
    if workers is not None and scheduler is not None:
        raise ValueError("give either workers (a local cluster of that size) or scheduler, not both")
    points = [plain(dict(p)) for p in points]
    keys = [point_key(p) for p in points]
    identity = identity or function_name(function)
    fp = fingerprint(identity, keys)
    label = label or identity

    store = None
    done: dict[int, PointRecord] = {}
    if folder is not None:
        info = {"fingerprint": fp, "function": identity, "label": label, "n_points": len(points),
                "versions": library_versions()}
        info.update(manifest or {})
        store = RunStore.open(folder, info)
        try:
            done = store.finished(keys)
        except Exception:
            store.close()
            raise
    if retry_failed:
        done = {i: r for i, r in done.items() if r.ok}
    todo = [i for i in range(len(points)) if i not in done]
    batches = [[(i, keys[i], points[i]) for i in todo[s:s + batch_size]]
               for s in range(0, len(todo), batch_size)]

    start = time.perf_counter()
    new: list[PointRecord] = []
    bar = _progress(len(points), len(done), label, progress)

    def record(records: list[PointRecord]) -> None:
        if store is not None:
            store.append(records)
        new.extend(records)
        bar.update(len(records))
        if on_record is not None:
            for r in records:
                on_record(r)

    try:
        if not batches:
            pass
        elif workers == 0 and scheduler is None:
            for batch in batches:
                record(evaluate_batch(function, batch))
        else:
            with connect(scheduler, workers) as client:
                check_workers_import(client, function)
                _run_on_cluster(client, function, batches, record)
    finally:
        bar.close()
        if store is not None:
            store.close()

    records = sorted([*done.values(), *new], key=lambda r: r.index)
    return RunResult(records=records, computed=len(new), resumed=len(done),
                     seconds=time.perf_counter() - start, folder=folder, fingerprint=fp)


def _run_on_cluster(client, function, batches, record) -> None:
    from distributed import as_completed

    submitted = client.map(evaluate_batch, [function] * len(batches), batches, pure=False)
    futures = dict(zip(submitted, batches))
    try:
        for future in as_completed(futures):
            batch = futures.pop(future)
            try:
                records = future.result()
            except Exception as exc:  # KilledWorker, or the task could not even start
                records = [PointRecord(i, k, "failed", None, _reason(exc)) for i, k, _ in batch]
            future.release()
            record(records)
    finally:
        if futures:  # interrupted: do not leave work queued on a shared cluster
            client.cancel(list(futures))


@contextmanager
def connect(scheduler=None, workers: int | None = None, *, timeout: str = "10s") -> Iterator[Any]:
    """A ``distributed.Client``: to ``scheduler`` if given, else to a fresh LocalCluster.

    The LocalCluster has ``workers`` single-threaded worker processes (default:
    one per core), no dashboard and its HTTP endpoint on a free port.
    """
    from distributed import Client, LocalCluster

    if isinstance(scheduler, Client):
        yield scheduler
        return
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=timeout)
        except OSError as exc:
            raise ExecutorError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        yield client


def check_workers_import(client, function: Callable) -> None:
    """Raise :class:`ExecutorError` if some worker cannot import the module of ``function``."""
    modules = []
    for f in _callables(function):
        module = getattr(f, "__module__", None)
        if module and module != "__main__" and module not in modules:  # __main__: pickled by value
            modules.append(module)
    if not modules:
        return
    answers = client.run(_import_problem, modules)
    bad = {worker: problem for worker, problem in answers.items() if problem}
    if bad:
        worker, problem = next(iter(bad.items()))
        raise ExecutorError(f"{len(bad)} of {len(answers)} Dask worker(s) cannot import the point function "
                            f"(e.g. {worker}: {problem}); install skisnow where the workers run or put "
                            f"its folder on their PYTHONPATH")


def _callables(function: Callable) -> list[Callable]:
    if isinstance(function, partial):
        found = [function.func]
        for arg in [*function.args, *function.keywords.values()]:
            if callable(arg):
                found += _callables(arg)
        return found
    return [function]


def _import_problem(modules: list[str]) -> str | None:
    for module in modules:
        try:
            importlib.import_module(module)
        except Exception as exc:
            return f"'{module}': {type(exc).__name__}: {exc}"
    return None


def _reason(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def library_versions() -> dict[str, str]:
    """Versions that can change a design drawn from a seed (stored with each run)."""
    from importlib import metadata

    versions = {"python": ".".join(map(str, sys.version_info[:3]))}
    for name in ("numpy", "scipy", "SALib", "dask", "distributed"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return versions


def _progress(total: int, initial: int, label: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=label, unit="pt", file=sys.stderr,
                disable=not enabled, dynamic_ncols=True, mininterval=0.5)


class ClusterMap:
    """``map(function, items)`` on the sweep's Dask executor, results in item order.

    For studies whose items are not sweep points (e.g. the Monte-Carlo coverage of
    the friction intervals, ``analysis.pointmass.coverage``): the same cluster
    (``connect``: a LocalCluster that starts by itself, or ``scheduler``) and the
    same worker-import check as :func:`run_points`.  Use it as a context manager::

        with ClusterMap(workers=2) as cmap:
            coverage(..., map=cmap)
    """

    def __init__(self, scheduler=None, workers: int | None = None):
        self.scheduler, self.workers = scheduler, workers
        self._context = None
        self.client = None

    def __enter__(self) -> "ClusterMap":
        self._context = connect(self.scheduler, self.workers)
        self.client = self._context.__enter__()
        return self

    def __exit__(self, *exc):
        return self._context.__exit__(*exc)

    def __call__(self, function: Callable, items) -> list:
        if self.client is None:
            raise ExecutorError("ClusterMap must be used inside 'with ClusterMap(...) as cmap:'")
        check_workers_import(self.client, function)
        items = list(items)
        futures = self.client.map(function, items, pure=False)
        return self.client.gather(futures)

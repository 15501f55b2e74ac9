"""Running a study: designs → table, in-process or on a Dask cluster, chunked, resumable.

Designs travel to the workers as plain dicts (with the base parameter set and the pose sample);
each worker builds its robots itself. Work is submitted in chunks of a few designs, with a
bounded window of chunks in flight, so a 10⁵-design study never holds more than a few dozen
futures. A worker that dies has its chunks rescheduled by Dask's scheduler; a chunk that kills
workers repeatedly (Dask's ``KilledWorker``) is split and retried design by design, and a design
that still kills its worker gets a ``"failed"`` row.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path

import pandas as pd
from tqdm.auto import tqdm

from ..parameters import PaminsaParameters
from . import design as _design
from .metrics import DEFAULT_POSES, METRICS, PoseSample, evaluate_chunk
from .space import Designs
from .store import ResultStore, to_frame


def run(designs, *, base: PaminsaParameters | None = None, scheduler=None, workers: int | None = None,
        out: str | Path | None = None, progress: bool = True, poses: PoseSample = DEFAULT_POSES,
        chunk_size: int | None = None, max_in_flight: int | None = None,
        checkpoint_s: float = 10.0) -> pd.DataFrame:
    """Evaluate designs (:func:`~paminsa_pin.study.evaluate` each) into one table, in input order.

    Parameters
    ----------
    designs : Designs or list of dict
        The designs (``DesignSpace.sample`` / ``.grid`` give :class:`Designs`, which carry their
        base parameter set).
    base : PaminsaParameters, optional
        The base of plain lists of designs (default: the paper's set); must agree with a
        :class:`Designs`' own base if both are given.
    scheduler : None, "serial", str or dask.distributed.Client
        ``None``: an embedded ``LocalCluster`` on 127.0.0.1, ``workers`` single-threaded worker
        processes (default: one per core), no dashboard, the settings of
        :func:`embedded_cluster`, shut down afterwards; ``"serial"``: an
        in-process loop, no Dask; ``"tcp://host:port"``: the scheduler of an existing cluster;
        a ``Client``: used as is (not closed).
    workers : int, optional
        Worker processes of the embedded cluster (only with ``scheduler=None``).
    out : str or Path, optional
        Parquet file of the table, written as results arrive (``<out>.parts/``) and resumed
        from: designs whose ``design_id`` is already there are not evaluated again.
    progress : bool
        A tqdm progress bar (designs).
    poses : PoseSample
        The fixed sample of the regular test region (stored with the results).
    chunk_size : int, optional
        Designs per task (default: 1 to 8, at least four tasks per worker thread; serial: 1).
    max_in_flight : int, optional
        Tasks submitted but not yet collected (default: 4 per worker thread, at least 16).
    checkpoint_s : float
        With ``out``, results are written at least this often, s (0: after every task).

    Returns
    -------
    pandas.DataFrame
        One row per design (columns: ``design_id``, ``status``, ``error``, the design variables,
        the metrics of :data:`~paminsa_pin.study.metrics.METRICS`). ``attrs["pose_sample"]`` is
        the pose sample, ``attrs["evaluated"]`` the number of designs evaluated by this call.
        Whatever the scheduler, the table is identical bit for bit but for ``evaluation_s``
        (wall time).

    Raises
    ------
    ParameterError
        If a design is malformed (see :func:`~paminsa_pin.study.design.check_design`), before
        anything is evaluated.
    ValueError
        For a bad argument, or an ``out`` computed with another pose sample.
    """
    base = _base(designs, base)
    designs = list(designs)
    for d in designs:
        _design.check_design(d)
    if not designs:
        raise ValueError("no designs to evaluate")
    for name, value in (("workers", workers), ("chunk_size", chunk_size), ("max_in_flight", max_in_flight)):
        _check_count(name, value)
    check_scheduler(scheduler)
    if workers is not None and scheduler is not None:
        raise ValueError(f"workers= sizes the embedded cluster (scheduler=None), got scheduler={scheduler!r}")
    if not (math.isfinite(checkpoint_s) and checkpoint_s >= 0):
        raise ValueError(f"checkpoint_s must be a finite number of seconds ≥ 0, got {checkpoint_s!r}")
    ids = [_design.design_id(d, base) for d in designs]
    variables = tuple(dict.fromkeys(name for d in designs for name in d))
    fill = {name: _design.base_value(name, base) for name in variables}  # a variable a design leaves out
    store = ResultStore(out, poses.metadata()) if out is not None else None
    results = store.done() if store is not None else {}
    todo = list({i: d for i, d in zip(ids, designs) if i not in results}.values())
    bar = tqdm(total=len(designs), initial=len(designs) - len(todo), unit="design", desc="study",
               disable=not progress)
    try:
        if todo and scheduler == "serial":
            evaluate_missing(todo, base, poses, results, None, store=store, fill=fill, variables=variables,
                             bar=bar, chunk_size=chunk_size, checkpoint_s=checkpoint_s)
        elif todo:
            with client_for(scheduler, workers) as client:
                evaluate_missing(todo, base, poses, results, client, store=store, fill=fill, variables=variables,
                                 bar=bar, chunk_size=chunk_size, max_in_flight=max_in_flight,
                                 checkpoint_s=checkpoint_s)
    finally:
        bar.close()
    rows = [{**results[i], **fill, **d} for i, d in zip(ids, designs)]
    table = to_frame(rows, variables)
    table.attrs.update(pose_sample=poses.metadata(), evaluated=len(todo))
    if store is not None:
        store.consolidate(table)
    return table


def evaluate_missing(todo: list[dict], base: PaminsaParameters, poses: PoseSample, results: dict[str, dict],
                     client, *, store: ResultStore | None = None, fill: dict | None = None,
                     variables: tuple[str, ...] = (), bar=None, chunk_size: int | None = None,
                     max_in_flight: int | None = None, checkpoint_s: float = 10.0) -> None:
    """Evaluate the designs ``todo`` (distinct, none in ``results``) into ``results`` (design_id → row).

    The submission of :func:`run`, shared with :func:`~paminsa_pin.study.optimizer.optimize`:
    ``client`` ``None`` is the in-process loop, a ``dask.distributed.Client`` the chunked
    submission with its bounded window and retries. With ``store``, rows are appended as part
    files (every ``checkpoint_s`` seconds, and at the end even if interrupted), ``fill`` giving
    the values of ``variables`` a design leaves out. ``bar`` (a tqdm bar) counts designs.
    """
    pending: list[dict] = []
    last_write = time.monotonic()
    fill = fill or {}

    def collect(rows: list[dict]) -> None:
        for row in rows:
            results[row["design_id"]] = row
        pending.extend(rows)
        if bar is not None:
            bar.update(len(rows))
        if store is not None and time.monotonic() - last_write >= checkpoint_s:
            flush(store)

    def flush(store: ResultStore) -> None:
        nonlocal last_write
        if pending:
            store.append(to_frame([{**fill, **row} for row in pending], variables))
            pending.clear()
        last_write = time.monotonic()

    try:
        if client is None:
            for chunk in _chunks(todo, chunk_size or 1):
                collect(evaluate_chunk(chunk, base, poses))
        else:
            _on_dask(client, todo, base, poses, collect, chunk_size, max_in_flight)
    finally:
        if store is not None:
            flush(store)


def _base(designs, base: PaminsaParameters | None) -> PaminsaParameters:
    own = designs.base if isinstance(designs, Designs) else None
    if base is not None and not isinstance(base, PaminsaParameters):
        raise ValueError(f"base must be a PaminsaParameters, got {type(base).__name__}")
    if own is not None and base is not None and own != base:
        raise ValueError("base= differs from the base parameter set the designs were sampled from")
    return own or base or PaminsaParameters.paper()


def _chunks(todo: list[dict], chunk_size: int) -> Iterator[list[dict]]:
    return (todo[i : i + chunk_size] for i in range(0, len(todo), chunk_size))


def _check_count(name: str, value) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise ValueError(f"{name} must be an int ≥ 1, got {value!r}")


def check_scheduler(scheduler) -> None:
    """Raise ``ValueError`` unless ``scheduler`` is one :func:`run` takes (Dask imported only for a Client)."""
    if scheduler is None or scheduler == "serial" or (isinstance(scheduler, str) and "://" in scheduler):
        return
    from dask.distributed import Client

    if not isinstance(scheduler, Client):
        raise ValueError(f"scheduler must be None, 'serial', an address 'tcp://host:port' or a "
                         f"dask.distributed.Client, got {scheduler!r}")


@contextlib.contextmanager
def client_for(scheduler, workers: int | None = None):
    """A ``dask.distributed.Client`` for ``scheduler`` as :func:`run` reads it (``None``: the embedded
    LocalCluster of ``workers`` processes; an address; a Client), closed afterwards if made here."""
    from dask.distributed import Client

    check_scheduler(scheduler)
    if isinstance(scheduler, Client):
        yield scheduler
    elif scheduler is None:
        check_not_rerun_main()
        with (_main_module_not_rerun(), embedded_cluster(workers or os.cpu_count() or 1) as cluster,
              Client(cluster) as client):
            yield client
    else:
        with Client(scheduler) as client:
            yield client


class MainModuleRerun(RuntimeError):
    """The embedded cluster was asked for by a main module re-run in a spawned worker process."""


#: the one line said where a spawned process re-runs a script that starts the embedded cluster
GUARD_HINT = ("the embedded Dask cluster was asked for by a spawned process re-running the main script: "
              "put the script's work under `if __name__ == \"__main__\":`")


def check_not_rerun_main() -> None:
    """Raise :class:`MainModuleRerun` (one line naming the guard) in a process started by
    ``multiprocessing``'s spawn/forkserver that is re-running its parent's main module.

    :func:`client_for` keeps the embedded cluster's own workers from re-running the main module
    (:func:`_main_module_not_rerun`); this catches the other ways a script's unguarded top level
    can be run again in a child (its own ``multiprocessing`` pool, a Dask cluster it made).
    """
    import multiprocessing

    # a spawned child runs its parent's main module (as "__mp_main__") while it is still inheriting
    # its parent's state, when it cannot start processes (multiprocessing's own check reads this flag)
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise MainModuleRerun(GUARD_HINT)


@contextlib.contextmanager
def _main_module_not_rerun():
    """While the embedded cluster lives, its workers (spawned by the nannies, also when restarted)
    do not run the main module again.

    ``multiprocessing``'s spawn start method runs the parent's main script (``__main__.__file__``,
    or the module of ``python -m``: ``__main__.__spec__``) in every child before its target, so a
    script that calls :func:`run` at its top level without an ``if __name__ == "__main__":``
    guard would start a cluster again in each worker (Python refuses: "Nanny failed to start"),
    and a script read from standard input (``__file__`` = ``"<stdin>"``) cannot be found. The
    workers run only the package's functions (designs travel as dicts), so they need nothing from
    the main module: both attributes are hidden from ``multiprocessing`` meanwhile and put back
    afterwards.
    """
    main = sys.modules.get("__main__")
    saved: dict[str, object] = {name: main.__dict__[name] for name in ("__file__", "__spec__")
             if main is not None and name in main.__dict__}
    try:
        if main is not None:
            main.__dict__.pop("__file__", None)
            if "__spec__" in saved:
                main.__spec__ = None
        yield
    finally:
        if main is not None:
            main.__dict__.update(saved)


#: Dask's settings that differ in the embedded cluster (its scheduler, nannies and workers), and why.
#: Dask's defaults serve long-lived workers that hold data and a dashboard that shows them; a
#: study's workers hold a few MB, run CPU-bound tasks of 0.1–1 s, and there is no dashboard. On two
#: cores the defaults cost 10 % of a core with the cluster idle, and a design took 15–25 % longer
#: on a worker than in the calling process.
EMBEDDED_SETTINGS: dict[str, object] = {
    # the statistical profiler samples each worker's Python stack every 10 ms from its event loop
    # thread, taking the GIL from the evaluation (half of which is pure-Python xacro expansion)
    "worker.profile.enabled": False,
    # the event loop's health check (a warning when it was blocked for `tick.limit`, 3 s) ran every
    # 20 ms in every process; it still catches a 3-s block
    "admin.tick.interval": "1s",
    # the nanny's check of its worker's memory against the limit (pause, spill, restart)
    "worker.memory.monitor-interval": "1s",
    # CPU, memory and network samples for the dashboard's plots
    "admin.system-monitor.interval": "5s",
}


def embedded_cluster(workers: int):
    """The embedded ``LocalCluster``: ``workers`` single-threaded worker processes on 127.0.0.1.

    No dashboard; the scheduler's HTTP routes (health, metrics) listen on a free port of
    127.0.0.1. The settings of :data:`EMBEDDED_SETTINGS` apply, and Dask's
    ``MALLOC_TRIM_THRESHOLD_`` is not set in the workers: set so that freed memory goes back to
    the OS at once, it also switches off glibc's adaptive mmap threshold, so that every large
    numpy array is mapped and unmapped afresh (8–15 % of a design's evaluation, measured
    serially); the workers allocate as the calling process does. Only here: an existing cluster
    keeps its own settings, and the caller's Dask configuration is left as it was. A worker
    restarted by its nanny (after its process died) has the same settings.
    """
    import dask
    from dask.distributed import LocalCluster

    # a copy of the "distributed" section, which later changes to the global configuration cannot
    # reach: a nanny merges its config= over the global one key by key at the top level only
    settings = dask.config.merge(dask.config.get("distributed"), _nested(EMBEDDED_SETTINGS))
    settings["nanny"]["pre-spawn-environ"].pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed": settings}):  # the scheduler and nannies read it as they start
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                            config={"distributed": settings})


def _nested(dotted: dict[str, object]) -> dict:
    out: dict = {}
    for key, value in dotted.items():
        *path, last = key.split(".")
        node = out
        for part in path:
            node = node.setdefault(part, {})
        node[last] = value
    return out


def _on_dask(client, todo: list[dict], base: PaminsaParameters, poses: PoseSample,
             collect: Callable[[list[dict]], None], chunk_size: int | None, max_in_flight: int | None) -> None:
    """Submit chunks with at most ``max_in_flight`` in flight; collect their rows as tasks finish."""
    from dask.distributed import as_completed
    from distributed.scheduler import KilledWorker

    threads = max(1, sum(client.nthreads().values()))
    # small chunks keep both the tail (the last worker still busy) and the per-task overhead (~1 ms) small
    chunks = _chunks(todo, chunk_size or max(1, min(8, len(todo) // (16 * threads))))
    max_in_flight = max_in_flight or max(16, 4 * threads)
    retry: deque[list[dict]] = deque()
    flying: dict = {}
    done = as_completed()

    def refill() -> None:
        while len(flying) < max_in_flight:
            chunk = retry.popleft() if retry else next(chunks, None)
            if chunk is None:
                return
            future = client.submit(evaluate_chunk, chunk, base, poses, pure=False)
            flying[future] = chunk
            done.add(future)

    refill()
    for future in done:
        chunk = flying.pop(future)
        if future.status == "error" and isinstance(future.exception(), KilledWorker):
            if len(chunk) > 1:  # find the design that kills its workers: retry one by one
                retry.extend([d] for d in chunk)
            else:
                collect([_killed(chunk[0], base, future.exception())])
        else:
            collect(future.result())  # any other task error stops the study (the parts are kept)
        future.release()
        refill()


def _killed(design: dict, base: PaminsaParameters, exc: Exception) -> dict:
    row = {"design_id": _design.design_id(design, base), "status": "failed", **design, **dict.fromkeys(METRICS)}
    row["error"] = f"KilledWorker: the design's evaluation ended its worker process repeatedly ({exc})"
    return row

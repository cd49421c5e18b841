"""Run many independent tasks on one compiled model: serially, on local processes, or on
a Dask cluster.

A *task* is a picklable callable ``task(model, item) -> result``. The model is never
compiled per run:

* ``serial``: the caller's model.
* ``processes``: a ``multiprocessing`` pool whose initializer gives each worker its
  model once. ``transport`` says how: ``"fork"`` (POSIX default) hands the caller's
  compiled model to the forked workers as it is (no pickling, no compile);
  ``"path"`` loads and compiles the netlist file once per worker (spawned processes);
  ``"pickle"`` sends the pickled :class:`~sepp_net.Netlist` and compiles it once per
  worker (netlists built in Python; their component classes must be importable).
* ``dask``: ``dask.distributed`` (a ``LocalCluster`` of ``jobs`` single-threaded worker
  processes, or the scheduler at ``scheduler``). Each worker process compiles the model
  at its first task and keeps it (``path`` or ``pickle`` transport).
"""
from __future__ import annotations

import contextlib
import hashlib
import multiprocessing as mp
import os
import pickle
import sys
import time as _time
from pathlib import Path
from typing import Any, Callable

from ._common import Progress

BACKENDS = ("serial", "processes", "dask")
TRANSPORTS = ("auto", "fork", "path", "pickle")

_WORKER: dict[str, Any] = {"model": None, "task": None, "compiles": 0}
_DASK_CACHE: dict[str, Any] = {}
_DASK_COMPILES = {"n": 0}


def _compile_payload(mode: str, payload):
    from ..netlist import load
    from ..simulate import compile as compile_model
    if mode == "path":
        return compile_model(load(payload))
    if mode == "pickle":
        return compile_model(pickle.loads(payload))
    raise ValueError(mode)


def _build(recipe: bytes):
    """The worker state of a pickled ``(function, args)`` recipe: ``function(*args)``."""
    fn, args = pickle.loads(recipe)
    return fn(*args)


def _init_worker(state, recipe, task):
    # an initializer that raises makes multiprocessing.Pool respawn workers for ever:
    # keep the error and report it with the first task instead
    try:
        if recipe is None:
            _WORKER["model"] = state
        else:
            _WORKER["model"] = _build(recipe)
            _WORKER["compiles"] += 1
        _WORKER["task"] = task if not isinstance(task, bytes) else pickle.loads(task)
        _WORKER["error"] = None
    except BaseException as exc:  # noqa: BLE001 - reported to the parent
        _WORKER["error"] = f"{type(exc).__name__}: {exc}"


def _worker_run(indexed):
    if _WORKER.get("error"):
        raise _WorkerInitError(_WORKER["error"])
    i, item = indexed
    return i, _WORKER["task"](_WORKER["model"], item), os.getpid(), _WORKER["compiles"]


class _WorkerInitError(RuntimeError):
    """A worker process could not build its model."""


def _unimportable_classes(net) -> list[str]:
    """Component classes that a fresh process cannot import by name (defined in a file
    that a netlist's ``imports:`` loaded)."""
    bad = []
    for spec in net.components.values():
        mod = spec.cls.__module__
        if mod.startswith("sepp_net_user_") or mod not in sys.modules:
            bad.append(f"{spec.type} ({mod})")
    return sorted(set(bad))


def _dask_run(token, recipe, task, i, item):
    state = _DASK_CACHE.get(token)
    if state is None:
        state = _build(recipe)
        _DASK_CACHE[token] = state
        _DASK_COMPILES["n"] += 1
    return i, task(state, item), os.getpid(), _DASK_COMPILES["n"]


def resolve_transport(model, transport: str, backend: str) -> str:
    if transport not in TRANSPORTS:
        raise ValueError(f"transport must be one of {', '.join(TRANSPORTS)}, got {transport!r}")
    if transport != "auto":
        return transport
    if backend == "processes" and "fork" in mp.get_all_start_methods():
        return "fork"
    file = model.netlist.file
    if file and Path(file).is_file() and (_unimportable_classes(model.netlist)
                                          or backend == "processes"):
        return "path"
    return "pickle"


def _payload(model, mode):
    if mode == "fork":
        return model
    if mode == "path":
        file = model.netlist.file
        if not file or not Path(file).is_file():
            raise ValueError("transport 'path' needs a netlist loaded from a file")
        return str(Path(file).resolve())
    bad = _unimportable_classes(model.netlist)
    if bad:
        raise ValueError("transport 'pickle' cannot send component classes that other "
                         f"processes cannot import: {', '.join(bad)}; use transport "
                         "'path' (a netlist file) or 'fork'")
    return pickle.dumps(model.netlist)


def run_tasks(model, task: Callable, items: list, *, jobs: int = 1, backend: str | None = None,
              progress: bool | None = None, desc: str = "runs", transport: str = "auto",
              scheduler: str | None = None) -> tuple[list, dict]:
    """``[task(model, item) for item in items]`` on the chosen backend, in order.

    Returns ``(results, info)``; ``info`` has ``backend``, ``jobs``, ``transport``,
    ``wall_time``, ``pids`` (worker process of each item) and ``compiles`` (compiles per
    worker process: 0 for the caller's model or forked workers, 1 otherwise).
    """
    backend = _backend(backend, jobs)
    mode = recipe = None
    if backend != "serial" and items:
        mode = resolve_transport(model, transport, backend)
        if mode == "fork" and backend == "dask":
            raise ValueError("the dask backend cannot use transport 'fork'")
        if mode != "fork":
            recipe = (_compile_payload, (mode, _payload(model, mode)))
    results, info = run_with(model, task, items, jobs=jobs, backend=backend,
                             scheduler=scheduler, rebuild=recipe, progress=progress,
                             desc=desc, file=model.netlist.file)
    info["transport"] = mode
    return results, info


def _backend(backend: str | None, jobs: int) -> str:
    backend = backend or ("serial" if jobs <= 1 else "processes")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    return backend


def run_with(state, task: Callable, items: list, *, jobs: int = 1, backend: str | None = None,
             scheduler: str | None = None, rebuild: tuple | None = None,
             progress: bool | None = None, desc: str = "runs", done: Callable | None = None,
             file: str | None = None) -> tuple[list, dict]:
    """``[task(state, item) for item in items]`` on a backend, in order: the engine of
    :func:`run_tasks`, for any worker state (a compiled model, the fit context of a
    diagnosis).

    ``serial`` uses ``state``; ``processes`` forks workers that inherit ``state`` (or,
    with ``rebuild``, spawns them); ``dask`` needs ``rebuild = (function, args)``,
    picklable: each worker process builds its state as ``function(*args)`` once, at its
    first task. ``done(n)`` is called after each finished item (n so far); ``progress``
    and ``desc`` as in :func:`run_tasks`. ``file``: named in errors.
    """
    backend = _backend(backend, jobs)
    jobs = max(1, int(jobs))
    n = len(items)
    start = _time.perf_counter()
    results: list = [None] * n
    pids: list = [os.getpid()] * n
    compiles: dict[int, int] = {}
    info = {"backend": backend, "jobs": jobs, "transport": None}
    bar = Progress(n, desc, progress)
    count = {"n": 0}

    def finished(i, res, pid=os.getpid(), nc=0):
        results[i], pids[i] = res, pid
        compiles[pid] = nc
        bar.update()
        count["n"] += 1
        if done is not None:
            done(count["n"])

    try:
        if backend == "serial" or n == 0:
            info["backend"], info["jobs"] = "serial", 1
            for i, item in enumerate(items):
                results[i] = task(state, item)
                bar.update()
                count["n"] += 1
                if done is not None:
                    done(count["n"])
        elif backend == "processes":
            _run_processes(state, task, items, jobs, rebuild, finished, file)
        else:
            if rebuild is None:
                raise ValueError("the dask backend needs rebuild=(function, args): how a "
                                 "worker process builds its state")
            _run_dask(task, items, jobs, scheduler, pickle.dumps(rebuild), finished)
    finally:
        bar.close()
    info.update(wall_time=_time.perf_counter() - start, pids=pids, compiles=compiles)
    return results, info


def _run_processes(state, task, items, jobs, rebuild, finished, file):
    forked = rebuild is None
    if forked and "fork" not in mp.get_all_start_methods():
        raise ValueError("processes without fork need rebuild=(function, args)")
    ctx = mp.get_context("fork" if forked else "spawn")
    if forked:
        init = (state, None, task)
    else:
        try:
            init = (None, pickle.dumps(rebuild), pickle.dumps(task))
        except Exception as exc:
            raise ValueError(f"the task cannot be sent to spawned processes "
                             f"({exc}); define metrics at module level, or use "
                             "transport='fork'") from None
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    with ProcessPoolExecutor(min(jobs, len(items)), mp_context=ctx,
                             initializer=_init_worker, initargs=init) as pool:
        futures = [pool.submit(_worker_run, (i, item)) for i, item in enumerate(items)]
        try:
            for fut in as_completed(futures):
                finished(*fut.result())
        except (_WorkerInitError, BrokenProcessPool) as exc:
            for fut in futures:
                fut.cancel()
            from ..errors import NetlistError
            raise NetlistError(f"the worker processes could not build the model: "
                               f"{exc}", file=file,
                               hint="component classes and metrics must be "
                                    "importable by name in a new process; try "
                                    "transport='fork' or 'path'") from None


def _distributed():
    try:
        import dask.distributed as dd
    except ImportError:
        raise ImportError("the dask backend needs dask.distributed: "
                          "pip install 'sepp-net[dask]' (or use --backend processes)") from None
    return dd


@contextlib.contextmanager
def dask_cluster(jobs: int, scheduler: str | None = None):
    """The address of a Dask scheduler for several :func:`run_with` calls: ``scheduler``
    itself, or a ``LocalCluster`` of ``jobs`` single-threaded worker processes started
    here and closed on exit (its workers keep what they built between the calls)."""
    if scheduler:
        yield scheduler
        return
    dd = _distributed()
    cluster = dd.LocalCluster(n_workers=max(1, int(jobs)), threads_per_worker=1,
                              processes=True, dashboard_address=None)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def _run_dask(task, items, jobs, scheduler, recipe: bytes, finished):
    dd = _distributed()
    token = hashlib.sha1(recipe).hexdigest()
    with dask_cluster(jobs, scheduler) as address:
        client = dd.Client(address)
        try:
            [recipe_f] = client.scatter([recipe], broadcast=True)
            [task_f] = client.scatter([task], broadcast=True)
            futures = [client.submit(_dask_run, token, recipe_f, task_f, i, item,
                                     pure=False) for i, item in enumerate(items)]
            for fut in dd.as_completed(futures):
                finished(*fut.result())
        finally:
            client.close()

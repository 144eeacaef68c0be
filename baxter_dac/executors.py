"""Where the bench's cells run: a local process pool (default) or a dask.distributed cluster.

:func:`map_tasks` applies a top-level function to a list of argument tuples and returns the
results in the tasks' order, whatever order they finish in. ``scheduler=None`` runs them in a
local :class:`~concurrent.futures.ProcessPoolExecutor` (``spawn`` start method: safe with
MuJoCo/Pinocchio), or in this process for ``jobs = 1``; ``scheduler="tcp://host:8786"`` submits
them to that dask.distributed scheduler (``dask scheduler`` + ``dask worker tcp://host:8786`` on
each machine; every worker needs this package installed, same version). The scheduling itself
is dask's; this module only chooses the executor and reports progress.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

from baxter_model.errors import ConfigError


def _call(fn: Callable, args: tuple) -> object:
    return fn(*args)


def map_tasks(fn: Callable, tasks: Sequence[tuple], jobs: int = 1, scheduler: str | None = None,
              on_done: Callable[[int, tuple], None] | None = None) -> list:
    """``[fn(*t) for t in tasks]``, computed by the chosen executor; ``on_done(i, task)`` after each.

    Args:
        fn: a module-level function (it is pickled by reference for the workers).
        tasks: argument tuples.
        jobs: local worker processes (ignored with ``scheduler``).
        scheduler: address of a dask.distributed scheduler (``tcp://host:port``), or None.
        on_done: progress callback, called in this process.

    Raises:
        ConfigError: ``jobs`` < 1, or a scheduler address that is not ``scheme://host:port``.

    """
    results: list = [None] * len(tasks)
    if scheduler:
        if "://" not in scheduler:
            raise ConfigError(f"--scheduler: expected an address like tcp://host:8786, got {scheduler!r}")
        from distributed import Client
        from distributed import as_completed as dask_completed

        with Client(scheduler, timeout="30s") as client:
            futs = client.map(_call, [fn] * len(tasks), list(tasks), pure=False)
            index = {f.key: i for i, f in enumerate(futs)}
            for fut in dask_completed(futs):
                i = index[fut.key]
                results[i] = fut.result()
                if on_done:
                    on_done(i, tasks[i])
        return results
    if jobs < 1:
        raise ConfigError(f"jobs: expected >= 1, got {jobs}")
    if jobs == 1 or len(tasks) <= 1:
        for i, t in enumerate(tasks):
            results[i] = fn(*t)
            if on_done:
                on_done(i, t)
        return results
    with ProcessPoolExecutor(min(jobs, len(tasks)), mp_context=get_context("spawn")) as ex:
        futures = {ex.submit(_call, fn, t): i for i, t in enumerate(tasks)}
        for fut in as_completed(futures):
            i = futures[fut]
            results[i] = fut.result()
            if on_done:
                on_done(i, tasks[i])
    return results

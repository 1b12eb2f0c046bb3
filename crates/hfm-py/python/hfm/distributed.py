"""A study's shards on a distributed engine, merged into the whole study.

The work of a Monte-Carlo study splits into shards (shard ``i`` of ``n``
computes the runs ``k`` with ``k % n == i``, each seeded from ``(seed, k)``):
this module turns one study into ``n`` work items, maps them over a backend
chosen by one argument, and merges the parts. The result is the dict that
``hfm.montecarlo`` returns for the whole study, every number bit for bit,
whatever the backend and the number of shards.

Work items and parts are plain data (dicts of numbers, lists and strings,
JSON-able): what travels to a worker is the chain's keyword arguments, the
study's keyword arguments and the shard; what comes back is the part, the
dict of an ``hfm ... --shard`` part file. No Rust object is pickled.

Backends:

- ``"local"``: processes on this machine (``concurrent.futures``), ``workers``
  of them (default: one per core).
- ``"dask"``: ``dask.distributed``. ``client`` is a ``Client``, or a scheduler
  address (``"tcp://host:8786"``); without it a ``LocalCluster`` of
  ``workers`` processes is started and closed again. On Slurm, give a client of
  a ``dask_jobqueue.SLURMCluster``.
- ``"ray"`` (optional extra, ``pip install ray``): ``ray.init()`` unless Ray is
  running already (or ``client`` is an address for ``ray.init``).

Example::

    import hfm.distributed as hd
    study = hd.montecarlo({"links": 3}, shards=8, backend="dask", runs=400, seed=1)
    study["max_spread"]
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any, Callable

from . import Chain, design as _design, montecarlo as _montecarlo, reach_batch as _reach_batch

__all__ = ["BACKENDS", "montecarlo", "design", "reach_batch", "items", "run_item", "map_items"]

#: The backends ``map_items`` knows.
BACKENDS = ("local", "dask", "ray")

# The functions whose work shards: name -> the hfm function.
_FUNCTIONS: dict[str, Callable[..., Any]] = {"montecarlo": _montecarlo, "reach_batch": _reach_batch}


def items(function: str, chain: dict, shards: int, **kwargs: Any) -> list[dict]:
    """The ``shards`` work items of ``function(Chain(**chain), **kwargs)``."""
    if function not in _FUNCTIONS:
        raise ValueError(f"function: {function!r} does not shard (one of {sorted(_FUNCTIONS)})")
    if not isinstance(shards, int) or isinstance(shards, bool) or shards < 1:
        raise ValueError(f"shards = {shards!r}: must be a whole number of at least 1")
    if not isinstance(chain, dict):
        raise ValueError("chain: the keyword arguments of hfm.Chain, as a dict (work items are plain data)")
    return [
        {"function": function, "chain": dict(chain), "kwargs": dict(kwargs), "shard": [i, shards]}
        for i in range(shards)
    ]


def run_item(item: dict) -> dict:
    """Compute one work item (on a worker): its part, as plain data."""
    i, n = item["shard"]
    if item["function"] == "design":
        return _design(item["grid"], shard=(i, n))
    function = _FUNCTIONS[item["function"]]
    return function(Chain(**item["chain"]), **item["kwargs"], shard=(i, n))


def map_items(
    work: list[dict], backend: str = "local", *, client: Any = None, workers: int | None = None
) -> list[dict]:
    """The parts of the work items ``work``, computed on ``backend``, in order."""
    if backend == "local":
        # spawn: a fresh interpreter per worker, never a fork of a process
        # whose Rust threads hold locks.
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count(), mp_context=get_context("spawn")) as pool:
            return list(pool.map(run_item, work))
    if backend == "dask":
        return _dask(work, client, workers)
    if backend == "ray":
        return _ray(work, client)
    raise ValueError(f"backend = {backend!r}: one of {', '.join(BACKENDS)}")


def _dask(work: list[dict], client: Any, workers: int | None) -> list[dict]:
    from dask.distributed import Client, LocalCluster

    if client is not None and not isinstance(client, str):
        return client.gather(client.map(run_item, work, pure=False))
    if isinstance(client, str):
        with Client(client) as c:
            return c.gather(c.map(run_item, work, pure=False))
    n = workers or os.cpu_count() or 1
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            return c.gather(c.map(run_item, work, pure=False))


def _ray(work: list[dict], address: Any) -> list[dict]:
    try:
        import ray
    except ImportError as e:  # an optional extra
        raise ImportError("backend 'ray' needs Ray: pip install ray") from e
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(run_item)
        return ray.get([remote.remote(item) for item in work])
    finally:
        if started:
            ray.shutdown()


def montecarlo(
    chain: dict,
    shards: int,
    backend: str = "local",
    *,
    client: Any = None,
    workers: int | None = None,
    **kwargs: Any,
) -> dict:
    """``hfm.montecarlo(hfm.Chain(**chain), **kwargs)`` computed in ``shards``
    parts on ``backend`` and merged here: the same dict, bit for bit.

    ``chain`` is the keyword arguments of :class:`hfm.Chain` (a dict, so that
    it travels as plain data); ``kwargs`` those of :func:`hfm.montecarlo`.
    """
    parts = map_items(items("montecarlo", chain, shards, **kwargs), backend, client=client, workers=workers)
    return _montecarlo(Chain(**chain), **kwargs, parts=parts)


def design(
    grid: dict | None,
    shards: int,
    backend: str = "local",
    *,
    client: Any = None,
    workers: int | None = None,
) -> dict:
    """``hfm.design(grid)`` computed in ``shards`` parts (designs ``k`` with
    ``k % shards == i``) on ``backend`` and merged here: the same dict, bit
    for bit. ``grid`` is the plain dict :func:`hfm.design` takes."""
    if not isinstance(shards, int) or isinstance(shards, bool) or shards < 1:
        raise ValueError(f"shards = {shards!r}: must be a whole number of at least 1")
    grid = dict(grid or {})
    work = [{"function": "design", "grid": grid, "shard": [i, shards]} for i in range(shards)]
    parts = map_items(work, backend, client=client, workers=workers)
    return _design(grid, parts=parts)


def reach_batch(
    chain: dict,
    targets: list,
    shards: int,
    backend: str = "local",
    *,
    client: Any = None,
    workers: int | None = None,
    **kwargs: Any,
) -> dict:
    """``hfm.reach_batch(hfm.Chain(**chain), targets, **kwargs)`` computed in
    ``shards`` parts (targets ``k`` with ``k % shards == i``) on ``backend``
    and merged here: the same dict, bit for bit. ``targets`` are (x, y) in m."""
    targets = [[float(x), float(y)] for x, y in targets]
    work = items("reach_batch", chain, shards, targets=targets, **kwargs)
    parts = map_items(work, backend, client=client, workers=workers)
    return _reach_batch(Chain(**chain), targets, **kwargs, parts=parts)

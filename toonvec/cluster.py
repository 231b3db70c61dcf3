"""Batches on a Dask cluster: the same per-clip jobs as the local pool, on ``distributed``'s workers.

Imported only for ``--dask`` (the ``toonvec[dask]`` extra). Workers read the clips and
write the outputs themselves, at the paths the client gives (absolute, on storage every
worker and the client share): a clip is read from a path anyway, so the outputs follow the
same rule, the usual checks (nothing overwritten without ``--force``, no output over an
input) run where the files are, and no clip or animation travels through the scheduler.
Each worker needs toonvec installed (with dlib and the landmark model), like the client.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from concurrent.futures import Executor
from typing import Any

from distributed import Client, WorkerPlugin

from .batch import start_worker
from .errors import UsageError


class TrackerPlugin(WorkerPlugin):
    """Makes every worker, present and future, a batch worker: one thread per numeric library,
    dlib's models loaded once (see :func:`toonvec.batch.start_worker`)."""

    name = "toonvec-tracker"

    def setup(self, worker: Any) -> None:
        start_worker()


@contextlib.contextmanager
def dask_executor(address: str) -> Iterator[Executor]:
    """A ``concurrent.futures`` executor on the cluster whose scheduler is at ``address``."""
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise UsageError(f"cannot reach a Dask scheduler there: {exc}", path=address) from None
    try:
        client.register_plugin(TrackerPlugin())
        executor = client.get_executor()
        try:
            yield executor
        finally:
            executor.shutdown(wait=False)  # what has not run is cancelled; running clips finish whole
    finally:
        client.close()


__all__ = ["TrackerPlugin", "dask_executor"]

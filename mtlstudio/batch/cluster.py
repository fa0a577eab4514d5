"""Batches on a Dask distributed cluster: ``--scheduler ADDRESS`` (or ``MTLSTUDIO_SCHEDULER``).

One Dask task per asset (an input file); results stream back as they finish.  ``local:N`` starts a
local cluster of N worker processes; any other address is a running scheduler
(``tcp://host:8786``).  Workers read the inputs and write the outputs themselves, through a file
system every worker shares: ``check_shared`` asks each worker before the batch starts.  Dask runs a
dead worker's tasks again elsewhere; every output is written atomically, so none is left half
written.  Only this module imports dask (from the ``distributed`` extra)."""

from __future__ import annotations

import contextlib
import os

from mtlstudio.options import DISTRIBUTED_HINT as INSTALL_HINT
from mtlstudio.options import SCHEDULER_ENV as ENVIRONMENT

#: how often a task whose worker raised runs again (a worker that dies is Dask's own business:
#: its tasks are run elsewhere, up to distributed.scheduler.allowed-failures times)
RETRIES = 2


#: the longest wait for a scheduler that MTLSTUDIO_SCHEDULER_TIMEOUT may ask for (an hour)
MAX_TIMEOUT_S = 3600.0


def _connect_timeout() -> str:
    """How long to wait for a scheduler (``MTLSTUDIO_SCHEDULER_TIMEOUT`` seconds, default 20,
    within 0.1 s .. an hour: ``inf`` was a KeyError inside dask and ``1e308`` a wait for ever;
    what is not a number is the default)."""
    import math

    try:
        value = float(os.environ.get("MTLSTUDIO_SCHEDULER_TIMEOUT", "20"))
    except ValueError:
        value = 20.0
    if not math.isfinite(value):
        value = 20.0 if math.isnan(value) else MAX_TIMEOUT_S
    return f"{min(MAX_TIMEOUT_S, max(0.1, value))}s"


class ClusterError(Exception):
    """The cluster cannot run the batch (no dask, no scheduler, a worker without the files)."""


def scheduler_address(arg: str | None) -> str | None:
    """The scheduler to use: the option, else ``MTLSTUDIO_SCHEDULER``, else None (local processes)."""
    value = arg if arg is not None else os.environ.get(ENVIRONMENT, "")
    return value.strip() or None


def local_workers(address: str, items: int | None = None, cores: int | None = None) -> int | None:
    """The worker processes ``local:N`` starts: N, but never more than the cores or the items
    (``local:1000`` for three files starts three, not a thousand processes); None for an address."""
    if not address.startswith("local:"):
        return None
    try:
        n = int(address[len("local:"):])
    except ValueError:
        n = 0
    if n < 1:
        raise ClusterError(f"--scheduler {address}: local:N needs a number of workers of 1 or more")
    return max(1, min(n, cores or os.cpu_count() or 1, items if items else n))


def _client_within(Client, address: str, timeout: str):
    """``Client(address)``, or ``TimeoutError`` when it has not connected within ``timeout`` (a
    port that accepts and never answers, an HTTP server: dask's own timeout does not cover its
    handshake, which waited for good).  The attempt left behind runs in a daemon thread."""
    import threading

    seconds = float(timeout.rstrip("s"))
    box: list = []

    def attempt():
        try:
            box.append(Client(address, timeout=timeout))
        except BaseException as e:  # (handed to the caller)
            box.append(e)

    t = threading.Thread(target=attempt, name="mtlstudio-scheduler-connect", daemon=True)
    t.start()
    t.join(seconds + 5.0)
    if not box:
        raise TimeoutError(f"no answer within {seconds:g} s (MTLSTUDIO_SCHEDULER_TIMEOUT); is it a Dask scheduler?")
    if isinstance(box[0], BaseException):
        raise box[0]
    return box[0]


@contextlib.contextmanager
def connect(address: str, items: int | None = None):
    """A ``distributed.Client`` for the address (``local:N`` starts the cluster, of at most the cores
    and ``items`` workers, and stops it after)."""
    n = local_workers(address, items)
    scheme = address.split("://", 1)[0].lower() if "://" in address else "tcp"
    if n is None and scheme != "tcp":
        raise ClusterError(f"--scheduler {address}: {scheme}:// addresses are not supported (tcp://host:port, "
                           "host:port or local:N)")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ClusterError(f"--scheduler needs Dask, which is not installed: {INSTALL_HINT}") from None
    import logging  # (not at start-up: convert without --scheduler never needs it)

    cluster = None
    try:
        if n is not None:
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.ERROR)
            client = Client(cluster)
        else:
            client = _client_within(Client, address, _connect_timeout())
    except Exception as e:  # (OSError, a timeout; an SSH banner read as a frame length: MemoryError...)
        if cluster is not None:
            cluster.close()
        said = str(e).strip().splitlines()[0][:200] if str(e).strip() else type(e).__name__
        if not isinstance(e, (OSError, TimeoutError, ValueError)):
            said = f"it does not answer as a Dask scheduler: {type(e).__name__}: {said}"
        raise ClusterError(f"--scheduler {address}: cannot reach the scheduler ({said})") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _probe(inputs: list[str], outdir: str) -> tuple[list[str], bool]:
    """On a worker: the inputs it cannot see, and whether it can write the output folder."""
    return [p for p in inputs if not os.path.exists(p)], os.path.isdir(outdir) and os.access(outdir, os.W_OK)


def check_shared(client, inputs: list[str], outdir: str) -> None:
    """Every worker sees the inputs and can write ``outdir`` (a shared file system), or
    ``ClusterError`` naming the first worker that does not."""
    paths = [os.path.abspath(p) for p in inputs]
    out = os.path.abspath(outdir)
    if not client.scheduler_info().get("workers"):
        raise ClusterError("the scheduler has no workers (start some: dask worker ADDRESS)")
    for worker, (missing, writable) in sorted(client.run(_probe, paths, out).items()):
        if missing:
            raise ClusterError(f"worker {worker} does not see {missing[0]}"
                               + (f" (and {len(missing) - 1} more inputs)" if len(missing) > 1 else "")
                               + ": inputs and outputs must be on a file system every worker shares "
                               "(see docs/distributed.md)")
        if not writable:
            raise ClusterError(f"worker {worker} cannot write {out}: the output folder must be on a file "
                               "system every worker shares (see docs/distributed.md)")


def run_tasks(client, fn, items: list, *, failed, on_result=None) -> list:
    """``fn(item)`` for every item on the cluster, one task each; the results in the items' order.
    A task that raises (after its retries) gives ``failed(item, message)``; ``on_result(result)``
    is called as each one arrives (a progress bar)."""
    from distributed import as_completed

    if not items:
        return []
    futures = client.map(fn, items, pure=False, retries=RETRIES)
    where = {f.key: i for i, f in enumerate(futures)}
    results: list = [None] * len(items)
    for fut in as_completed(futures):
        i = where[fut.key]
        try:
            res = fut.result()
        except Exception as e:  # the task raised on every try, or its workers kept dying
            res = failed(items[i], f"{type(e).__name__}: {e}".strip() if str(e) else type(e).__name__)
        results[i] = res
        if on_result is not None:
            on_result(res)
    return results


def run_batch(address: str, fn, items: list, *, inputs: list[str], outdir: str, outputs, failed,
              on_result=None) -> list:
    """A whole batch on the cluster at ``address``: connect, check that every worker sees the
    ``inputs`` and can write ``outdir``, run ``fn`` on every item (``run_tasks``), then remove what
    a worker that died mid-write left beside the ``outputs``."""
    from mtlstudio.fileio import remove_leftovers

    if not items:
        return []
    with connect(address, len(items)) as client:
        check_shared(client, inputs, outdir)
        results = run_tasks(client, fn, items, failed=failed, on_result=on_result)
    remove_leftovers(outputs)
    return results

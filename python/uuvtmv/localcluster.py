"""The LocalCluster of a sweep, started in a background thread (`LocalStart`) while the
client loads the rest of its code, plans the sweep and prepares its folder, so that the
workers' start-up (an interpreter and its imports each) overlaps that work. Standard
library only at import: `uuvtmv sweep` starts it before importing pyarrow and the rest,
and it imports Dask first, in the caller's thread (see LocalStart).

Its processes are told to skip the monitoring a batch sweep does not use: the
statistical profiler of the workers (for the dashboard: on with --dashboard), the event
loops' 20-ms health tick (once a second instead), the system monitor's samples (every
2 s) and work stealing (the tasks wait on the scheduler), which cost each worker about
3 % and the client about 4 % of a core at rest (0.4 % and 1 % without them), taken from
the cases on 2 cores. And each worker runs `dask_setup` as it starts, which keeps the
shutdown's race of a heartbeat against the closed scheduler out of the sweep's output.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from typing import Any

from .errors import SweepError

PKG_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def wants_local_cluster(out: str, workers: int, scheduler: str | None) -> bool:
    """Whether a sweep into `out` starts a LocalCluster before planning: a fresh sweep (no
    DIR/manifest.json yet) without a scheduler of its own, on 1 or more workers. A resumed
    sweep may have nothing left to run: it starts one only if it needs one."""
    return scheduler is None and workers >= 1 and not os.path.exists(os.path.join(out, "manifest.json"))


def cluster_config(dashboard: bool) -> dict[str, Any]:
    """The Dask settings of a LocalCluster's scheduler and workers (see the module's doc)."""
    return {
        # a worker's death is reported at once (and retried here once), and a worker holds
        # only the task it runs (saturation 1.0 with one thread): a death is held against
        # that batch alone
        "distributed.scheduler.allowed-failures": 0,
        "distributed.scheduler.worker-saturation": 1.0,
        # monitoring for the dashboard only: the profiler samples every worker's stack
        # 100 times a second, the tick measures each event loop 50 times a second, the
        # system monitor samples each process twice a second
        "distributed.worker.profile.enabled": dashboard,
        "distributed.admin.tick.interval": "20ms" if dashboard else "1s",
        "distributed.admin.system-monitor.interval": "500ms" if dashboard else "2s",
        # the tasks wait on the scheduler until a worker is free (saturation 1.0): there
        # is nothing to steal, and the balancing runs 10 times a second
        "distributed.scheduler.work-stealing": False,
        # each worker runs this module's dask_setup as it starts
        "distributed.worker.preload": [__name__],
    }


#: What a worker logs, with a traceback, when its heartbeat finds the scheduler's end of
#: the connection closed (distributed.worker.Worker.heartbeat).
HEARTBEAT_FAILED = "Failed to communicate with scheduler during heartbeat."


class ClosedSchedulerHeartbeat(logging.Filter):
    """Drops a LocalCluster worker's HEARTBEAT_FAILED record. The scheduler lives in the
    client's process and closes with it: a heartbeat that meets it closed is the cluster's
    shutdown racing the heartbeat (seen once in some 50 sweeps, a traceback printed after
    the sweep's results), not a failure; a batch the client is waiting for and loses is
    reported by the client itself."""

    def filter(self, record: logging.LogRecord) -> bool:
        """Whether `record` is kept: every record but HEARTBEAT_FAILED's."""
        return record.msg != HEARTBEAT_FAILED


def dask_setup(worker: Any) -> None:
    """Run in each LocalCluster worker as it starts (`distributed.worker.preload`)."""
    logging.getLogger("distributed.worker").addFilter(ClosedSchedulerHeartbeat())


def local_cluster(workers: int, dashboard: bool) -> Any:
    """A LocalCluster of `workers` processes with one thread each, no memory limit.

    Ctrl-C is the client's: the workers start with SIGINT ignored (inherited) and are shut
    down by the client, instead of each printing a KeyboardInterrupt traceback. Called
    from another thread, the caller does that (see LocalStart)."""
    import dask
    from distributed import LocalCluster

    # spawned workers import uuvtmv too: make sure they find it even when not installed
    pp = os.environ.get("PYTHONPATH", "")
    if PKG_PARENT not in pp.split(os.pathsep):
        os.environ["PYTHONPATH"] = PKG_PARENT + (os.pathsep + pp if pp else "")
    on_main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if on_main else None
    try:
        with dask.config.set(cluster_config(dashboard)):
            return LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":8787" if dashboard else None,
                # with no dashboard the scheduler still serves its HTTP routes (health,
                # metrics), by default on 8787: on a port of its own, so that another Dask
                # cluster or a second sweep holding 8787 prints no warning into the output
                scheduler_kwargs=None if dashboard else {"dashboard_address": ":0"},
                silence_logs=logging.ERROR,
                memory_limit=0,
            )
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)


class LocalStart:
    """A LocalCluster of `workers` and its Client, started in a background thread once Dask
    is imported (in the caller's thread): `get()` waits for it (and re-raises what its
    start raised), `close()` ends it.

    The workers must start with SIGINT ignored (see local_cluster), and SIGINT is
    process-wide: it stays ignored from `LocalStart()` until `get()` (or `close()`)
    returns, the workers' start-up, which the main thread spends planning the sweep."""

    def __init__(self, workers: int, dashboard: bool):
        if workers < 1:
            raise SweepError("--workers must be >= 1 (0 runs without Dask)")
        # Dask is imported here, in the caller's thread, before the caller loads the rest
        # of a sweep: imported in the background beside the client's own imports (pyarrow,
        # pandas, the plan), it took 2.5 times as long (the two threads take turns at the
        # GIL: 0.9-1.1 s against 0.4 s), and the workers it starts came up that much later
        import dask  # noqa: F401
        import distributed  # noqa: F401

        self.workers = workers
        self.dashboard = dashboard
        self.t0 = time.perf_counter()
        self.ready_s: float | None = None  # the start's own duration
        self._cluster: Any = None
        self._client: Any = None
        self._error: BaseException | None = None
        on_main = threading.current_thread() is threading.main_thread()
        self._old_sigint = signal.signal(signal.SIGINT, signal.SIG_IGN) if on_main else None
        self._thread = threading.Thread(target=self._start, name="uuvtmv-local-cluster", daemon=True)
        self._thread.start()

    def _start(self) -> None:
        try:
            from distributed import Client

            self._cluster = local_cluster(self.workers, self.dashboard)
            self._client = Client(self._cluster)
            self._client.wait_for_workers(self.workers)
        except BaseException as e:  # handed to get()
            self._error = e
        self.ready_s = time.perf_counter() - self.t0

    def _join(self) -> None:
        self._thread.join()
        if self._old_sigint is not None:
            signal.signal(signal.SIGINT, self._old_sigint)
            self._old_sigint = None

    def get(self) -> tuple[Any, Any]:
        """(cluster, client), once the workers are up; the caller closes them from then on."""
        self._join()
        if self._error is not None:
            self.close()
            raise self._error
        cluster, client = self._cluster, self._client
        self._cluster = self._client = None
        return cluster, client

    def close(self) -> None:
        """End the client and the cluster (waits for the start first), unless `get()`
        handed them over."""
        self._join()
        close_quietly(self._client, self._cluster)
        self._client = self._cluster = None


def close_quietly(client: Any, cluster: Any) -> None:
    """Close `client`, then `cluster` (either may be None); a failure to close is no error."""
    for x in (client, cluster):
        if x is not None:
            try:
                x.close()
            except Exception:
                pass

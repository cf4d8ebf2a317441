"""The Dask side of a sweep: a LocalCluster (or a running scheduler), batches submitted
with a bounded number in flight, each finished batch written as a part as it arrives.

A batch whose task fails — its worker died (a crash of the FMU or the runner), or the
runner raised — is submitted once more; if that fails too its cases are written as
failed, with the reason, and the sweep goes on. A LocalCluster's scheduler is made with
`allowed-failures` 0, so that a worker death is reported at once (and retried here once),
and `worker-saturation` 1.0, so that a worker holds only the batch it runs and a death
is held against that batch alone. An external scheduler applies its own settings
(defaults: 3 reschedules, saturation 1.1) before the client's one retry.

A LocalCluster is started in a background thread (`LocalStart`) while the client plans
the sweep and prepares its folder, so that the workers' start-up (an interpreter and its
imports each) overlaps that work. Its processes are told to skip the monitoring a batch
sweep does not use: the statistical profiler of the workers (for the dashboard: on with
--dashboard), the event loops' 20-ms health tick (once a second instead), the system
monitor's samples (every 2 s) and work stealing (the tasks wait on the scheduler), which
cost each worker about 3 % and the client about 4 % of a core at rest (0.4 % and 1 %
without them), taken from the cases on 2 cores.
"""

from __future__ import annotations

import itertools
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import pyarrow as pa

from .errors import SweepError
from .plan import Plan
from .runner import Cases, FmuSource, run_batch
from .store import write_part

if TYPE_CHECKING:
    from dask.typing import Key

    from .report import Figure

RUNNERS = ("compiled", "fmpy")

PKG_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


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
    }


def local_cluster(workers: int, dashboard: bool) -> Any:
    """A LocalCluster of `workers` processes with one thread each, no memory limit.

    Ctrl-C is the client's: the workers start with SIGINT ignored (inherited) and are shut
    down by the client, instead of each printing a KeyboardInterrupt traceback. Called
    from another thread, the caller does that (see LocalStart)."""
    import logging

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
                silence_logs=logging.ERROR,
                memory_limit=0,
            )
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)


class LocalStart:
    """A LocalCluster of `workers` and its Client, started in a background thread: `get()`
    waits for it (and re-raises what its start raised), `close()` ends it.

    The workers must start with SIGINT ignored (see local_cluster), and SIGINT is
    process-wide: it stays ignored from `LocalStart()` until `get()` (or `close()`)
    returns, the workers' start-up, which the main thread spends planning the sweep."""

    def __init__(self, workers: int, dashboard: bool):
        if workers < 1:
            raise SweepError("--workers must be >= 1 (0 runs without Dask)")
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


@dataclass
class DaskRun:
    """What `run_dask` did: the cases written and the tables of the parts it wrote (path ->
    table). With `keep_open`, the client and the LocalCluster stay up for drawing the
    report on the workers (`drawing`) until `close()`, which ends them in the background;
    `join()` waits for that (call it before exiting)."""

    ran: int
    tables: dict[str, pa.Table] = field(default_factory=dict)
    client: Any = None
    cluster: Any = None
    closing: threading.Thread | None = None
    warm: list[Any] = field(default_factory=list)  # the workers' matplotlib imports, held until close

    def drawing(self) -> Drawing | None:
        """Figures drawn on the workers (None without a LocalCluster kept open)."""
        if self.client is None or self.cluster is None:
            return None
        return Drawing(self.client)

    def close(self) -> None:
        """Close the client and the cluster in the background (once)."""
        for f in self.warm:
            f.release()
        self.warm.clear()
        if self.closing is None and (self.client is not None or self.cluster is not None):
            self.closing = threading.Thread(
                target=close_quietly, args=(self.client, self.cluster), name="uuvtmv-cluster-close", daemon=True
            )
            self.closing.start()
        self.client = self.cluster = None

    def join(self) -> None:
        """Close, and wait for the client and the cluster to be closed."""
        self.close()
        if self.closing is not None:
            self.closing.join()


class Drawing:
    """Figures drawn on a LocalCluster's workers, each handed out as soon as its numbers
    are done (`add`); `result()` gives their PNGs in the order they were added, each
    figure a worker failed to draw drawn here instead. The workers have the same
    installation and fonts as this process, so a figure's PNG is the same wherever it is
    drawn."""

    def __init__(self, client: Any):
        self.client = client
        self.figs: list[Figure] = []
        self.futures: list[Any] = []

    def add(self, fig: Figure) -> None:
        """Start drawing `fig`."""
        from .report import draw

        self.figs.append(fig)
        self.futures.append(self.client.submit(draw, fig, pure=False))

    def result(self) -> list[bytes]:
        """The PNGs."""
        from .report import draw

        pngs = []
        for fig, fut in zip(self.figs, self.futures):
            try:
                pngs.append(fut.result())
            except Exception:  # the worker died or failed: the figure is drawn here
                pngs.append(draw(fig))
            finally:
                fut.release()
        return pngs


def run_dask(
    plan: Plan,
    src: FmuSource,
    out: str,
    batches: Sequence[Sequence[int]],
    workers: int,
    scheduler: str | None,
    dashboard: bool,
    progress: Callable[[int], None] | None,
    timing: dict[str, Any],
    failures: list[str],
    runner: str = "fmpy",
    started: LocalStart | None = None,
    keep_open: bool = False,
) -> DaskRun:
    """Run `batches` (lists of case indices) with `runner` ("compiled" or "fmpy") on a
    LocalCluster of `workers` (the one `started`, if given) or on the scheduler at
    `scheduler`, writing each finished batch to DIR/parts. A batch that fails twice is
    written as failed cases and its reason appended to `failures`. Records startup_s
    (the cluster's start), startup_wait_s (what of it the sweep waited for) and run_s in
    `timing`. When all went well the client and the cluster are kept open (`keep_open`,
    a LocalCluster only: the workers import matplotlib once the last batch is handed out,
    and the report is drawn on them) or closed in the background (DaskRun.close), else
    closed before returning."""
    from distributed import Client, as_completed

    ts = time.perf_counter()
    cluster = None
    if scheduler is None:
        if started is None:
            started = LocalStart(workers, dashboard)
        cluster, client = started.get()
        timing["startup_s"] = started.ready_s
    else:
        client = Client(scheduler)
        timing["startup_s"] = time.perf_counter() - ts
    timing["startup_wait_s"] = time.perf_counter() - ts
    result = DaskRun(0)
    ok = False
    try:
        if dashboard and client.dashboard_link:
            print(f"sweep: dashboard at {client.dashboard_link}", file=sys.stderr)
        t_run = time.perf_counter()
        # the FMU's bytes go to the workers once (they need not share this file system)
        blob = None
        if scheduler:
            with open(src.path, "rb") as f:
                blob = client.scatter(f.read(), broadcast=True)
        st = plan.study

        attempt: dict[Key, tuple[Sequence[int], int]] = {}  # future key -> (its cases, attempt)

        def submit(cases: Sequence[int], n: int = 0) -> Any:
            if runner == "compiled":
                from .compiled import run_batch_compiled

                fut = client.submit(
                    run_batch_compiled,
                    src,
                    blob,
                    st.step,
                    st.end,
                    plan.metric_vars,
                    plan.case_arrays(cases),
                    pure=False,
                )
            else:
                fut = client.submit(
                    run_batch,
                    src,
                    blob,
                    st.step,
                    st.end,
                    plan.metric_vars,
                    Cases(plan.case(i) for i in cases),
                    pure=False,
                )
            attempt[fut.key] = (cases, n)
            return fut

        # a bounded number of batches in flight: the client holds no more than that many
        # batches' cases (a million-case study does not sit in memory), the workers stay fed
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        keep_open = keep_open and cluster is not None
        warm: list[Any] = []

        def warm_up() -> None:
            # once every batch is handed out: a task per worker that imports matplotlib,
            # queued behind the batches (lower priority), for the report's figures
            if keep_open and not warm:
                from .report import warm_drawing

                warm.extend(client.submit(warm_drawing, pure=False, priority=-1) for _ in range(n_workers))

        pending = iter(batches)
        ac = as_completed([submit(c) for c in itertools.islice(pending, 3 * n_workers + 1)])
        if len(batches) <= 3 * n_workers + 1:
            warm_up()
        for fut in ac:
            nxt = next(pending, None)
            if nxt is not None:
                ac.add(submit(nxt))
            else:
                warm_up()
            cases, k = attempt.pop(fut.key)
            try:
                cols = fut.result()
                table = plan.table(cols)
            except Exception as e:  # the task failed: its worker died, or the runner raised
                reason = f"{type(e).__name__}: {e}"
                if k == 0:
                    ac.add(submit(cases, 1))
                    continue
                failures.append(reason)
                table = plan.failed_table(cases, f"BatchLost: the batch failed twice ({reason})")
            finally:
                fut.release()
            n = table.num_rows
            result.tables[write_part(out, table)] = table
            result.ran += n
            if progress:
                progress(n)
        timing["run_s"] = time.perf_counter() - t_run
        ok = True
    finally:
        if ok:
            result.client, result.cluster, result.warm = client, cluster, warm
            if not keep_open:  # nothing waits for the workers' shutdown: the results are in
                result.close()
        else:
            close_quietly(client, cluster)
    return result

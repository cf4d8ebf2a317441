"""The Dask side of a sweep: a LocalCluster (or a running scheduler), batches submitted
with a bounded number in flight, each finished batch written as a part as it arrives.

A batch whose task fails — its worker died (a crash of the FMU or the runner), or the
runner raised — is submitted once more; if that fails too its cases are written as
failed, with the reason, and the sweep goes on. A LocalCluster's scheduler is made with
`allowed-failures` 0, so that a worker death is reported at once (and retried here once),
and `worker-saturation` 1.0, so that a worker holds only the batch it runs and a death
is held against that batch alone. An external scheduler applies its own settings
(defaults: 3 reschedules, saturation 1.1) before the client's one retry.
"""

from __future__ import annotations

import itertools
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from .errors import SweepError
from .plan import Plan
from .runner import Cases, FmuSource, run_batch
from .store import write_part

if TYPE_CHECKING:
    from dask.typing import Key

RUNNERS = ("compiled", "fmpy")

PKG_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def local_cluster(workers: int, dashboard: bool) -> Any:
    """A LocalCluster of `workers` processes with one thread each, no memory limit."""
    import logging

    import dask
    from distributed import LocalCluster

    # spawned workers import uuvtmv too: make sure they find it even when not installed
    pp = os.environ.get("PYTHONPATH", "")
    if PKG_PARENT not in pp.split(os.pathsep):
        os.environ["PYTHONPATH"] = PKG_PARENT + (os.pathsep + pp if pp else "")
    # Ctrl-C is the client's: the workers start with SIGINT ignored (inherited) and are
    # shut down by the client, instead of each printing a KeyboardInterrupt traceback
    on_main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if on_main else None
    try:
        # a worker holds only the task it runs (worker-saturation 1.0 with one thread), so a
        # worker's death is held against that batch alone, and reported at once
        with dask.config.set(
            {"distributed.scheduler.allowed-failures": 0, "distributed.scheduler.worker-saturation": 1.0}
        ):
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
) -> int:
    """Run `batches` (lists of case indices) with `runner` ("compiled" or "fmpy") on a
    LocalCluster of `workers` or on the scheduler at `scheduler`, writing each finished
    batch to DIR/parts. A batch that fails twice is written as failed cases and its reason
    appended to `failures`. Records startup_s and run_s in `timing`; returns the number
    of cases written."""
    from distributed import Client, as_completed

    ts = time.perf_counter()
    cluster = None
    if scheduler is None:
        if workers < 1:
            raise SweepError("--workers must be >= 1 (0 runs without Dask)")
        cluster = local_cluster(workers, dashboard)
        client = Client(cluster)
        client.wait_for_workers(workers)
    else:
        client = Client(scheduler)
    ran = 0
    try:
        timing["startup_s"] = time.perf_counter() - ts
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
        pending = iter(batches)
        ac = as_completed([submit(c) for c in itertools.islice(pending, 3 * n_workers + 1)])
        for fut in ac:
            nxt = next(pending, None)
            if nxt is not None:
                ac.add(submit(nxt))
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
            write_part(out, table)
            ran += n
            if progress:
                progress(n)
        timing["run_s"] = time.perf_counter() - t_run
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return ran

"""The Dask side of a sweep: a LocalCluster (or a running scheduler), batches submitted
with a bounded number in flight, each finished batch written as a part as it arrives.

A batch whose task fails — its worker died (a crash of the FMU or the runner), or the
runner raised — is submitted once more; if that fails too its cases are written as
failed, with the reason, and the sweep goes on. A LocalCluster's scheduler is made with
`allowed-failures` 0, so that a worker death is reported at once (and retried here once),
and `worker-saturation` 1.0, so that a worker holds only the batch it runs and a death
is held against that batch alone. An external scheduler applies its own settings
(defaults: 3 reschedules, saturation 1.1) before the client's one retry.

The LocalCluster itself (started in the background while the client plans) is
localcluster.py's.
"""

from __future__ import annotations

import itertools
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import pyarrow as pa

from .localcluster import LocalStart, close_quietly
from .plan import Plan
from .runner import Cases, FmuSource, run_batch
from .store import write_part

if TYPE_CHECKING:
    from dask.typing import Key

    from .report import Figure

RUNNERS = ("compiled", "fmpy")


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
    # each worker's matplotlib import (worker -> its task), held until close
    warm: dict[str, Any] = field(default_factory=dict)

    def drawing(self) -> Drawing | None:
        """Figures drawn on the workers (None without a LocalCluster kept open)."""
        if self.client is None or self.cluster is None:
            return None
        return Drawing(self.client, self.warm)

    def close(self) -> None:
        """Close the client and the cluster in the background (once)."""
        for f in self.warm.values():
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


def least_given(given: dict[str, float], ready: Callable[[str], bool]) -> str | None:
    """The worker of `given` (worker -> the drawing handed to it, in CPU seconds) with the
    least; of those, a `ready` one first, then the first in `given`'s order."""
    if not given:
        return None
    order = {w: k for k, w in enumerate(given)}
    return min(given, key=lambda w: (given[w], not ready(w), order[w]))


class Drawing:
    """Figures drawn on a LocalCluster's workers, each handed out as soon as its numbers
    are done (`add`); `result()` gives their PNGs in the order they were added, each
    figure a worker failed to draw drawn here instead. The workers have the same
    installation and fonts as this process, so a figure's PNG is the same wherever it is
    drawn. `warm`: each worker's matplotlib import (worker -> its task), if any."""

    def __init__(self, client: Any, warm: dict[str, Any] | None = None):
        self.client = client
        self.figs: list[Figure] = []
        self.futures: list[Any] = []
        self.warm = warm or {}
        # Each figure goes to the worker with the least drawing given so far (the figures'
        # estimated cost, report.draw_cost), of those one whose import is done first. Left
        # to the scheduler, a figure goes to the worker with the least work it knows of,
        # and a worker still importing matplotlib after the last batch looks busier than
        # one just given a figure of unknown cost: two figures were seen queued on one
        # worker while the other idled. Handed out in turn, the histograms (the costliest)
        # could go to the worker still importing, and the sensitivity after them.
        self.given = dict.fromkeys(client.scheduler_info().get("workers", {}), 0.0)

    def _ready(self, worker: str) -> bool:
        f = self.warm.get(worker)
        return f is None or f.done()

    def add(self, fig: Figure) -> None:
        """Start drawing `fig` on the worker with the least drawing given (another if that
        one is gone)."""
        from .report import draw, draw_cost

        self.figs.append(fig)
        w = least_given(self.given, self._ready)
        if w is not None:
            self.given[w] += draw_cost(fig)
        where = [w] if w is not None else None
        self.futures.append(self.client.submit(draw, fig, pure=False, workers=where, allow_other_workers=True))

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
    (the cluster's start), startup_wait_s (what of it the sweep waited for), run_s and
    run_client_cpu_s (this process's CPU time over the cases) in `timing`. When all went
    well the client and the cluster are kept open (`keep_open`, a LocalCluster only: the
    workers import matplotlib once the last batch is handed out, and the report is drawn
    on them) or closed in the background (DaskRun.close), else closed before returning."""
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
        t_run, c_run = time.perf_counter(), time.process_time()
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
        warm: dict[str, Any] = {}
        pending = iter(batches)
        handed_out = False  # every batch submitted

        def warm_up() -> None:
            # a task on each worker that imports matplotlib for the report's figures, once
            # fewer batches are left than workers: a worker takes it instead of idling while
            # the others end their last batches (not before them: it was seen to run ahead
            # of queued batches despite a lower priority, 0.4 s on every worker)
            if keep_open and not warm and handed_out and len(attempt) < n_workers:
                from .report import warm_drawing

                now = list(client.scheduler_info().get("workers", {}))  # a restarted worker has a new address
                warm.update(
                    (w, client.submit(warm_drawing, pure=False, workers=[w], allow_other_workers=False)) for w in now
                )

        ac = as_completed([submit(c) for c in itertools.islice(pending, 3 * n_workers + 1)])
        handed_out = len(batches) <= 3 * n_workers + 1
        warm_up()
        for fut in ac:
            nxt = next(pending, None)
            if nxt is not None:
                ac.add(submit(nxt))
            else:
                handed_out = True
            cases, k = attempt.pop(fut.key)
            warm_up()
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
        # this process's CPU time over the cases (every thread: the scheduler of a
        # LocalCluster, the client, the parts): what the client spends to keep workers fed
        timing["run_client_cpu_s"] = time.process_time() - c_run
        ok = True
    finally:
        if ok:
            result.client, result.cluster, result.warm = client, cluster, warm
            if not keep_open:  # nothing waits for the workers' shutdown: the results are in
                result.close()
        else:
            close_quietly(client, cluster)
    return result

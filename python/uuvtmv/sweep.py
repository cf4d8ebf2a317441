"""A sweep: the study's cases in batches on dask.distributed (or in-process), results as
Parquet part files that make an interrupted sweep resumable, then one combined table and
a summary. This module only orchestrates; the parts live in

    plan.py     the study turned into cases and the results' schema
    store.py    the output folder (manifest, parts, results.parquet)
    stats.py    summary statistics (summary.json, summary.txt)
    cluster.py  the Dask client and the batches in flight
    runner.py   one batch of cases through the FMU (FMPy, the reference runner)
    compiled.py one batch of cases through the FMU's C API in compiled code (the default)
    report.py   plots and the sensitivity ranking
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import pyarrow as pa

from .cluster import RUNNERS, DaskRun, run_dask
from .errors import SweepError
from .localcluster import LocalStart, wants_local_cluster
from .plan import Plan, make_plan
from .report import draw_all, figures, write_plots, write_sensitivity
from .runner import FmuSource, run_batch
from .stats import summary_of, write_summary
from .store import ResultsWriter, combine, prepare_dir, write_part
from .study import FmuInfo, Study, load_study, read_study


def serial_results(plan: Plan, src: FmuSource, order: Sequence[int] | None = None) -> pa.Table:
    """Every case in one process, in `order` (default 0..n-1): the reference for Dask runs."""
    order = range(plan.n) if order is None else order
    cols = run_batch(src, None, plan.study.step, plan.study.end, plan.metric_vars, [plan.case(i) for i in order])
    return plan.table(cols).sort_by("case")


def default_runner() -> str:
    """ "compiled" when its extension is installed, else "fmpy"."""
    from .compiled import available

    return "compiled" if available() else "fmpy"


def run_serial_batch(plan: Plan, src: FmuSource, cases: Sequence[int], runner: str) -> pa.Table:
    """One batch in this process with `runner`, as a table in the plan's schema."""
    st = plan.study
    if runner == "compiled":
        from .compiled import run_batch_compiled

        cols = run_batch_compiled(src, None, st.step, st.end, plan.metric_vars, plan.case_arrays(cases))
    else:
        cols = run_batch(src, None, st.step, st.end, plan.metric_vars, [plan.case(i) for i in cases])
    return plan.table(cols)


#: The largest default batch per runner: about a second of work on one worker.
MAX_BATCH = {"fmpy": 1000, "compiled": 20000}


def default_batch(n: int, workers: int, runner: str = "fmpy") -> int:
    """About 8 batches per worker, 20..MAX_BATCH[runner] cases each, and as many batches
    for every worker (a multiple of `workers`), so that no worker runs a last batch alone."""
    w = max(1, workers)
    k = max(8 * w, math.ceil(n / MAX_BATCH[runner]))  # batches
    return max(20, math.ceil(n / (math.ceil(k / w) * w)))


#: The last round of default batches (one per worker) is cut in this many pieces each.
TAIL_SPLIT = 4


def make_batches(todo: Sequence[int], b: int, workers: int, split_tail: bool) -> list[list[int]]:
    """`todo` in batches of `b` cases. With `split_tail` (and more than one worker), the
    last `workers` batches are cut in TAIL_SPLIT pieces each: the worker that finishes
    first takes the next piece, and the workers end within a small batch of each other."""
    batches = [list(todo[k : k + b]) for k in range(0, len(todo), b)]
    if split_tail and workers > 1 and len(batches) > workers:
        tail = [c for bt in batches[-workers:] for c in bt]
        s = max(1, math.ceil(b / TAIL_SPLIT))
        batches = batches[:-workers] + [tail[k : k + s] for k in range(0, len(tail), s)]
    return batches


@dataclass
class SweepResult:
    """What a call of `sweep` did, and the combined table and summary when it completed."""

    out: str
    n_cases: int
    ran: int  # cases run in this call
    skipped: int  # already in DIR
    batches: int
    complete: bool
    table: pa.Table | None
    summary: dict[str, Any] | None
    timing: dict[str, Any]


def sweep(
    study_path: str | None,
    out: str,
    workers: int = 2,
    scheduler: str | None = None,
    fmu: str | None = None,
    batch: int | None = None,
    dashboard: bool = False,
    progress: bool = True,
    stop_after: int | None = None,
    order: Sequence[int] | None = None,
    report: bool = True,
    study: Study | None = None,
    study_text: str | None = None,
    runner: str | None = None,
    started: LocalStart | None = None,
) -> SweepResult:
    """Run (or resume) a sweep into `out`. `workers` = 0 runs in this process without Dask.
    `stop_after` batches: stop early (an interruption, for tests). `order`: the order
    cases are handed out (a permutation of 0..n-1). `runner`: "compiled" or "fmpy"
    (default: compiled when installed); both give the same results. `started`: the
    LocalCluster of `workers` for this sweep, already starting (`uuvtmv sweep` starts it
    before it loads this module); the sweep ends it."""
    try:
        from .driver import DEFAULT_FMU

        fmu = os.path.abspath(fmu or DEFAULT_FMU)
        if not os.path.exists(fmu):
            raise SweepError(f"{fmu} is missing: build it with `cargo run --release -p fmu-build`")
        if dashboard:
            import importlib.util

            if importlib.util.find_spec("bokeh") is None:
                raise SweepError(
                    "--dashboard needs bokeh (pip install 'bokeh>=3.1'), which requirements.txt does not pin"
                )
        runner = runner or default_runner()
        if runner not in RUNNERS:
            raise SweepError(f"unknown runner {runner!r} (one of {', '.join(RUNNERS)})")
        if runner == "compiled":
            from .compiled import available

            if not available():
                raise SweepError(
                    "the compiled runner (uuvtmv_sweep_runner) is not installed: run scripts/setup.sh,"
                    " or use --runner fmpy"
                )
        t_start = time.perf_counter()
        if study is None:
            if study_path is None:
                raise SweepError("give a study file or a Study")
            study, study_text = read_study(study_path, fmu)
        # A fresh sweep on a LocalCluster: the cluster starts now (if it has not yet), in the
        # background, and the workers boot while this process plans the cases and prepares DIR
        if started is None and wants_local_cluster(out, workers, scheduler):
            started = LocalStart(workers, dashboard)
        return _sweep(
            study,
            study_text,
            out,
            workers=workers,
            scheduler=scheduler,
            fmu=fmu,
            batch=batch,
            dashboard=dashboard,
            progress=progress,
            stop_after=stop_after,
            order=order,
            report=report,
            runner=runner,
            started=started,
            t_start=t_start,
        )
    finally:
        if started is not None:
            started.close()  # unless run_dask took it over (then this is a no-op)


def _sweep(
    study: Study,
    study_text: str | None,
    out: str,
    *,
    workers: int,
    scheduler: str | None,
    fmu: str,
    batch: int | None,
    dashboard: bool,
    progress: bool,
    stop_after: int | None,
    order: Sequence[int] | None,
    report: bool,
    runner: str,
    started: LocalStart | None,
    t_start: float,
) -> SweepResult:
    """`sweep` once the study is loaded (and the LocalCluster, if any, `started`)."""
    plan = make_plan(study)
    src = FmuSource.of(fmu)
    done = prepare_dir(out, plan, src.sha256, study_text)
    if order is None:  # 0..n-1: no list of n Python ints to build and check (0.09 s at 5e5 cases)
        order = range(plan.n)
    else:
        order = [int(i) for i in order]
        if sorted(order) != list(range(plan.n)):
            raise SweepError("order must be a permutation of the case indices")
    todo = [i for i in order if i not in done] if done else order
    nw = workers if scheduler is None else max(1, workers)
    b = batch or default_batch(plan.n, nw, runner)
    on_dask = scheduler is not None or workers > 0
    batches = make_batches(todo, b, nw, split_tail=batch is None and on_dask)
    if stop_after is not None:
        batches = batches[:stop_after]
    timing: dict[str, Any] = {"workers": workers if scheduler is None else "external", "batch": b, "runner": runner}
    if batches and len(batches[-1]) < b and len(batches) > 1 and len(batches[-2]) < b:
        timing["tail_batch"] = len(batches[-2])  # the last round, split
    t0 = time.perf_counter()
    timing["prepare_s"] = t0 - t_start
    ran = 0
    bar = None
    if progress and batches:
        from tqdm import tqdm

        bar = tqdm(
            total=plan.n,
            initial=len(done),
            unit="case",
            desc="sweep",
            smoothing=0.05,
            file=sys.stderr,
            dynamic_ncols=True,
        )
    failures: list[str] = []
    known: dict[str, pa.Table] = {}  # the parts written here: path -> table
    dask_run: DaskRun | None = None
    try:
        try:
            if not batches:
                pass
            elif workers == 0 and scheduler is None:
                timing["startup_s"] = 0.0
                t_run = time.perf_counter()
                for cases in batches:
                    table = run_serial_batch(plan, src, cases, runner)
                    known[write_part(out, table)] = table
                    ran += len(cases)
                    if bar:
                        bar.update(len(cases))
                timing["run_s"] = time.perf_counter() - t_run
            else:
                # a complete sweep's report is drawn on the LocalCluster's workers
                complete = stop_after is None
                dask_run = run_dask(
                    plan,
                    src,
                    out,
                    batches,
                    workers,
                    scheduler,
                    dashboard,
                    bar.update if bar else None,
                    timing,
                    failures,
                    runner,
                    started,
                    keep_open=report and complete,
                )
                ran, known = dask_run.ran, dask_run.tables
        finally:
            if bar:
                bar.close()
        timing["total_s"] = time.perf_counter() - t0
        if ran and "run_s" in timing:
            timing["cases_per_min"] = 60.0 * ran / timing["run_s"]
        left = plan.n - len(done) - ran
        if failures:
            print(
                f"sweep: {len(failures)} batches failed twice, their cases recorded as failed ({failures[0]})",
                file=sys.stderr,
            )
        result = SweepResult(out, plan.n, ran, len(done), len(batches), left == 0, None, None, timing)
        if left == 0:
            result.table, result.summary = _finish(out, plan.n, known, timing, report, dask_run)
        return result
    finally:
        if dask_run is not None:
            dask_run.join()


def _finish(
    out: str, n: int, known: dict[str, pa.Table], timing: dict[str, Any], report: bool, dask_run: DaskRun | None
) -> tuple[pa.Table, dict[str, Any]]:
    """A complete sweep's results.parquet, report and summary: the file is written in a
    thread, the figures' numbers are computed here while the workers (if any) import
    matplotlib, then drawn on them while the summary's numbers are computed here."""
    t_c = time.perf_counter()
    table = combine(out, n, known, write=False)
    known.clear()
    writer = ResultsWriter(out, table)  # beside the summary and the plots
    try:
        timing["combine_s"] = time.perf_counter() - t_c
        with open(os.path.join(out, "manifest.json")) as f:
            manifest = json.load(f)
        extra: dict[str, Any] = {"timing": timing}
        ok_columns = None
        if report:
            t_r = time.perf_counter()
            drawing = dask_run.drawing() if dask_run is not None else None
            figs, rep = figures(table, manifest, drawing.add if drawing is not None else None)
            ok_columns = rep["ok_columns"]
            write_sensitivity(out, rep)
            extra.update({"plots": [f.file for f in figs], **rep})
        if dask_run is not None and not report:
            dask_run.close()
        s = summary_of(table, manifest, extra, ok_columns)
        if report:
            pngs = drawing.result() if drawing is not None else draw_all(figs)
            if dask_run is not None:
                dask_run.close()  # in the background, while the files are written
            write_plots(out, figs, pngs)
            timing["report_s"] = time.perf_counter() - t_r
        if dask_run is not None:  # the workers' shutdown, if it has not ended yet
            t_x = time.perf_counter()
            dask_run.join()
            timing["close_wait_s"] = time.perf_counter() - t_x
        write_summary(out, s, manifest)  # s["timing"] is `timing`
    finally:
        writer.join()
    return table, s


def load_any(study_path: str, fmu: str) -> Study:
    """The study file at `study_path`, checked against the FMU at `fmu`."""
    return load_study(study_path, FmuInfo.from_fmu(fmu))


__all__ = ["sweep", "serial_results", "SweepResult", "default_batch", "load_any"]

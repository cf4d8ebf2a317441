"""`uuvtmv` command line: sweeps of the UuvTmvSeparation FMU on Dask, and their reports.

uuvtmv sweep STUDY.toml --workers N [--scheduler ADDRESS] --out DIR [--fmu PATH] [--batch N] [--dashboard]
            [--runner compiled|fmpy]
uuvtmv report DIR
uuvtmv check STUDY.toml [--fmu PATH]     (validate a study file, print its design size)
uuvtmv bench BENCH.toml --out DIR [--controller FMU] [--workers N] [--libcosim] [--parquet] [--no-plots] [--check]
                                          (a controller FMU against the plant: docs/bench.md)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import NoReturn


def _sweep(a):
    from .errors import SweepError
    from .study import StudyError

    started = None
    try:
        # a fresh sweep's LocalCluster starts as soon as the study is known to be good,
        # before the rest (pyarrow, the plan, the report) is loaded: the workers boot
        # meanwhile (sweep() starts it itself otherwise)
        study = text = None
        from .driver import DEFAULT_FMU

        fmu = os.path.abspath(a.fmu or DEFAULT_FMU)
        if os.path.exists(fmu) and not a.dashboard:
            from .localcluster import LocalStart, wants_local_cluster
            from .study import read_study

            study, text = read_study(a.study, fmu)
            if wants_local_cluster(a.out, a.workers, a.scheduler):
                started = LocalStart(a.workers, a.dashboard)
        from .sweep import sweep

        r = sweep(
            a.study,
            a.out,
            workers=a.workers,
            scheduler=a.scheduler,
            fmu=a.fmu,
            batch=a.batch,
            dashboard=a.dashboard,
            progress=not a.quiet,
            report=not a.no_report,
            runner=a.runner,
            study=study,
            study_text=text,
            started=started,
        )
        started = None  # sweep() ended it
    except (StudyError, SweepError) as e:
        print(f"uuvtmv: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"\nuuvtmv: interrupted; finished batches are in {a.out}/parts, run the same command to resume",
            file=sys.stderr,
        )
        return 130
    finally:
        if started is not None:  # not handed to sweep()
            started.close()
    t = r.timing
    print(
        f"{r.n_cases} cases: {r.skipped} already in {a.out}, {r.ran} run in {r.batches} batches of {t['batch']}"
        + (f" (the last round in batches of {t['tail_batch']})" if "tail_batch" in t else "")
        + (f", {t['cases_per_min']:.0f} cases/min" if "cases_per_min" in t else "")
        + (f", Dask start-up {t['startup_s']:.2f} s" if t.get("startup_s") else "")
    )
    if not r.complete:
        print("uuvtmv: incomplete: run the same command again to finish", file=sys.stderr)
        return 1
    s = r.summary
    assert s is not None  # a complete sweep has its summary
    print(f"{s['ok']} ok, {s['failed']} failed -> {os.path.join(a.out, 'results.parquet')}, summary.txt, plots/")
    return 0


def _report(a):
    from .errors import SweepError
    from .report import report_dir

    try:
        s = report_dir(a.dir)
    except SweepError as e:
        print(f"uuvtmv: {e}", file=sys.stderr)
        return 2
    print(open(os.path.join(a.dir, "summary.txt")).read(), end="")
    print("plots: " + ", ".join(s.get("plots", [])))
    return 0


def _check(a):
    from .driver import DEFAULT_FMU
    from .study import FmuInfo, StudyError, load_study

    try:
        st = load_study(a.study, FmuInfo.from_fmu(a.fmu or DEFAULT_FMU))
    except StudyError as e:
        print(f"uuvtmv: {e}", file=sys.stderr)
        return 2
    print(
        json.dumps(
            {
                "kind": st.kind,
                "cases": st.n_cases(),
                "factors": st.factor_names,
                "derived": st.derived_names(),
                "metrics": st.metric_names(),
            }
        )
    )
    return 0


def _bench(a):
    from .bench import run_bench
    from .bench_report import summary_table, write_outputs
    from .bench_spec import BenchError, load_bench

    try:
        b = load_bench(a.bench, controller_fmu=a.controller)
    except BenchError as e:
        print(f"uuvtmv bench: {e}", file=sys.stderr)
        return 2
    if a.check:
        print(f"{a.bench}: ok, {len(b.scenarios)} scenarios x {len(b.criteria)} criteria")
        return 0
    results = run_bench(b, workers=a.workers)
    if a.libcosim:
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

        from .bench_libcosim import cross_check

        log_output_level(CosimLogLevel.WARNING)  # libcosim logs every FMU call otherwise
        for line in cross_check(b, results, a.out):
            print(line)
    write_outputs(b, results, a.out, parquet=a.parquet, plots=not a.no_plots)
    print(summary_table(b, results), end="")
    for r in results:
        if r.error:
            print(f"uuvtmv bench: {r.name}: {r.error}", file=sys.stderr)
    print(
        f"wrote {os.path.join(a.out, 'junit.xml')}, summary.txt and one CSV"
        + ("" if a.no_plots else " and one figure")
        + " per scenario"
    )
    return 0 if all(r.passed for r in results) else 1


def main(argv=None) -> int:
    """The `uuvtmv` command: parse `argv` (default sys.argv), run the subcommand, return its exit status."""
    ap = argparse.ArgumentParser(
        prog="uuvtmv", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sweep", help="run or resume a study")
    s.add_argument("study")
    s.add_argument("--out", required=True, help="results folder (resumes when it holds the same study)")
    s.add_argument("--workers", type=int, default=2, help="local worker processes (1 thread each); 0: no Dask")
    s.add_argument("--scheduler", help="address of a running dask scheduler (instead of a LocalCluster)")
    s.add_argument("--fmu", help="the FMU (default target/fmu/UuvTmvSeparation.fmu)")
    s.add_argument("--batch", type=int, help="cases per task (default: about 8 tasks per worker, 20..1000)")
    s.add_argument("--dashboard", action="store_true", help="serve the dask dashboard (needs bokeh)")
    s.add_argument(
        "--runner",
        choices=("compiled", "fmpy"),
        help="case runner: compiled (the FMU's C API from Rust; default when installed) or fmpy "
        "(the pure-Python reference); the same results",
    )
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.add_argument("--no-report", action="store_true", help="summary only, no plots")
    s.set_defaults(fn=_sweep)
    r = sub.add_parser("report", help="plots and summary of a finished sweep")
    r.add_argument("dir")
    r.set_defaults(fn=_report)
    c = sub.add_parser("check", help="validate a study file")
    c.add_argument("study")
    c.add_argument("--fmu")
    c.set_defaults(fn=_check)
    b = sub.add_parser("bench", help="run a controller FMU against the plant: scenarios, criteria, JUnit")
    b.add_argument("bench", help="the bench file (TOML, docs/bench.md)")
    b.add_argument("--out", help="results folder (junit.xml, summary.txt, SCENARIO.csv, SCENARIO.png)")
    b.add_argument("--controller", help="the controller FMU (instead of the file's [controller] fmu)")
    b.add_argument("--workers", type=int, default=1, help="Dask worker processes for the scenarios (1: in-process)")
    b.add_argument("--parquet", action="store_true", help="also write SCENARIO.parquet")
    b.add_argument("--no-plots", action="store_true", help="no figures")
    b.add_argument("--check", action="store_true", help="only check the file against the FMUs")
    b.add_argument(
        "--libcosim",
        action="store_true",
        help="also run each scenario libcosim can express from a generated OSP structure, and compare",
    )
    b.set_defaults(fn=_bench)
    a = ap.parse_args(argv)
    if a.cmd == "bench" and not a.check and not a.out:
        ap.error("bench: --out DIR is required (unless --check)")
    if getattr(a, "batch", None) is not None and a.batch < 1:
        ap.error("--batch must be >= 1")
    rc = a.fn(a)
    if argv is None and a.cmd == "sweep":  # the command itself, not a caller in Python
        exit_now(rc)
    return rc


def exit_now(rc: int) -> NoReturn:
    """End the `uuvtmv sweep` process with status `rc`: the other threads are joined, the
    atexit handlers run and the output is flushed as at any exit, and then the process
    ends (os._exit) without the interpreter's teardown of the ~1000 modules a sweep loads
    (pyarrow, Dask, NumPy), which takes 0.3-0.5 s and leaves nothing behind."""
    import atexit
    import threading

    try:
        for t in threading.enumerate():
            if t is not threading.current_thread() and not t.daemon:
                t.join()
        atexit._run_exitfuncs()
    finally:
        for f in (sys.stdout, sys.stderr):
            try:
                f.flush()
            except Exception:
                pass
        os._exit(rc)


if __name__ == "__main__":
    sys.exit(main())

"""`uuvtmv` command line: sweeps of the UuvTmvSeparation FMU on Dask, and their reports.

    uuvtmv sweep STUDY.toml --workers N [--scheduler ADDRESS] --out DIR [--fmu PATH] [--batch N] [--dashboard]
                [--runner compiled|fmpy]
    uuvtmv report DIR
    uuvtmv check STUDY.toml [--fmu PATH]     (validate a study file, print its design size)
"""

from __future__ import annotations

import argparse
import json
import os
import sys


def _sweep(a):
    from .errors import SweepError
    from .study import StudyError
    from .sweep import sweep
    try:
        r = sweep(a.study, a.out, workers=a.workers, scheduler=a.scheduler, fmu=a.fmu, batch=a.batch,
                  dashboard=a.dashboard, progress=not a.quiet, report=not a.no_report,
                  runner=a.runner)
    except (StudyError, SweepError) as e:
        print(f"uuvtmv: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nuuvtmv: interrupted; finished batches are in {a.out}/parts, run the same command to resume",
              file=sys.stderr)
        return 130
    t = r.timing
    print(f"{r.n_cases} cases: {r.skipped} already in {a.out}, {r.ran} run in {r.batches} batches of {t['batch']}"
          + (f", {t['cases_per_min']:.0f} cases/min" if "cases_per_min" in t else "")
          + (f", Dask start-up {t['startup_s']:.2f} s" if t.get("startup_s") else ""))
    if not r.complete:
        print(f"uuvtmv: incomplete: run the same command again to finish", file=sys.stderr)
        return 1
    s = r.summary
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
    print(json.dumps({"kind": st.kind, "cases": st.n_cases(), "factors": st.factor_names,
                      "derived": st.derived_names(), "metrics": st.metric_names()}))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="uuvtmv", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sweep", help="run or resume a study")
    s.add_argument("study")
    s.add_argument("--out", required=True, help="results folder (resumes when it holds the same study)")
    s.add_argument("--workers", type=int, default=2, help="local worker processes (1 thread each); 0: no Dask")
    s.add_argument("--scheduler", help="address of a running dask scheduler (instead of a LocalCluster)")
    s.add_argument("--fmu", help="the FMU (default target/fmu/UuvTmvSeparation.fmu)")
    s.add_argument("--batch", type=int, help="cases per task (default: about 8 tasks per worker, 20..1000)")
    s.add_argument("--dashboard", action="store_true", help="serve the dask dashboard (needs bokeh)")
    s.add_argument("--runner", choices=("compiled", "fmpy"),
                   help="case runner: compiled (the FMU's C API from Rust; default when installed) or fmpy "
                        "(the pure-Python reference); the same results")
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
    a = ap.parse_args(argv)
    if getattr(a, "batch", None) is not None and a.batch < 1:
        ap.error("--batch must be >= 1")
    return a.fn(a)


if __name__ == "__main__":
    sys.exit(main())

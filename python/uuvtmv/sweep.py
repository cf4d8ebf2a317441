"""A sweep: the study's cases in batches on dask.distributed (or in-process), results as
Parquet part files that make an interrupted sweep resumable, then one combined table and
a summary.

    DIR/manifest.json          the study's fingerprint, FMU sha256, case count, units
    DIR/study.toml             a copy of the study file
    DIR/design.parquet         case -> factor values
    DIR/parts/part-FIRST-LAST.parquet   one per finished batch (written temp, then renamed)
    DIR/results.parquet        every case exactly once, sorted by case
    DIR/summary.json, summary.txt
"""

from __future__ import annotations

import glob
import itertools
import json
import math
import os
import re
import sys
import threading
import time
from dataclasses import dataclass, field

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from .runner import RESULT_FIELDS, Cases, FmuSource, run_batch
from .study import TRAJECTORY_METRICS, FmuInfo, Study, StudyError, load_study

PKG_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class SweepError(RuntimeError):
    pass


# ---------------------------------------------------------------- schema and cases

def _arrow_type(typ: str):
    return {"Real": pa.float64(), "Integer": pa.int64(), "Enumeration": pa.int64(), "Boolean": pa.bool_()}[typ]


def _column_type(arr: np.ndarray):
    if arr.dtype == bool:
        return pa.bool_()
    if arr.dtype.kind in "iu":
        return pa.int64()
    if arr.dtype.kind == "f":
        return pa.float64()
    return pa.string()


@dataclass
class Plan:
    """The study turned into cases: the design columns and what each case sets."""
    study: Study
    design: dict                  # factor name -> array
    derived: dict                 # target set via `sets` -> array
    n: int
    metric_vars: list             # [(name, type)] from the modelDescription
    schema: pa.Schema = field(init=False)

    def __post_init__(self):
        fields = [pa.field("case", pa.int64()), pa.field("status", pa.string()), pa.field("message", pa.string()),
                  pa.field("wall_time", pa.float64())]
        for name, arr in list(self.design.items()) + list(self.derived.items()):
            fields.append(pa.field(name, _column_type(arr)))
        for name in ("T_trim", "M_elev_trim"):
            fields.append(pa.field(name, pa.float64()))
        for name, typ in self.metric_vars:
            fields.append(pa.field(name, _arrow_type(typ)))
        for name in TRAJECTORY_METRICS:
            fields.append(pa.field(name, pa.float64()))
        self.schema = pa.schema(fields)

    def case(self, i: int):
        """(i, FMU parameters, scenario values) for case i."""
        st = self.study
        if not hasattr(self, "_py"):
            self._py = {k: v.tolist() for k, v in self.design.items()}  # Python scalars, indexed fast
        values = dict(st.defaults)
        values.update(st.parameters)
        for f in st.factors:
            values.update(f.assignments(self._py[f.name][i]))
        fmu, scen = {}, {}
        for name, v in values.items():
            t = st.targets.by_name[name]
            if t.component == "scenario":
                scen[t.key] = float(v)
            elif t.component == "fmu":
                fmu[t.key] = v
            else:  # another component's parameter: not wired into the case runner yet
                raise SweepError(f"{name}: component {t.component!r} is not run by this master")
        return i, fmu, scen

    def table(self, cols: dict) -> pa.Table:
        """Worker columns + the design values -> a table in the plan's schema."""
        idx = np.asarray(cols["case"], dtype=np.int64)
        data = {"case": idx}
        for k in ("status", "message", "wall_time"):
            data[k] = cols[k]
        for name, arr in list(self.design.items()) + list(self.derived.items()):
            data[name] = arr[idx]
        for name in ("T_trim", "M_elev_trim"):
            data[name] = cols[name]
        for name, _ in self.metric_vars:
            data[name] = cols[name]
        for name in TRAJECTORY_METRICS:
            data[name] = cols[name]
        arrays = []
        for f in self.schema:
            v = data[f.name]
            if isinstance(v, np.ndarray) and v.dtype == object:
                v = v.tolist()
            arrays.append(pa.array(v, type=f.type))
        return pa.Table.from_arrays(arrays, schema=self.schema)


def make_plan(study: Study) -> Plan:
    design = study.design()
    n = study.n_cases()
    derived = {}
    for t in study.derived_names():
        vals = []
        for i in range(n):
            a = {}
            for f in study.factors:
                if t in f.sets:
                    v = design[f.name][i]
                    a = f.assignments(v.item() if hasattr(v, "item") else v)
            vals.append(a[t])
        tgt = study.targets.by_name[t]
        derived[t] = np.array(vals, dtype={"Real": np.float64, "Integer": np.int64, "Boolean": bool}.get(tgt.type))
    mv = [(m.name, m.type) for m in study.info.metrics]
    return Plan(study, design, derived, n, mv)


def serial_results(plan: Plan, src: FmuSource, order=None) -> pa.Table:
    """Every case in one process, in `order` (default 0..n-1): the reference for Dask runs."""
    order = range(plan.n) if order is None else order
    cols = run_batch(src, None, plan.study.step, plan.study.end, plan.metric_vars, [plan.case(i) for i in order])
    return plan.table(cols).sort_by("case")


# ---------------------------------------------------------------- the output folder

def _atomic_write_table(table: pa.Table, path: str):
    tmp = f"{path}.{os.getpid()}.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def _atomic_write_text(text: str, path: str):
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _units(study: Study):
    return {m.name: {"unit": m.unit, "display_unit": m.display_unit} for m in study.info.metrics}


def prepare_dir(out: str, plan: Plan, src: FmuSource, study_text: str | None):
    """Create or check DIR; returns the set of cases already written."""
    os.makedirs(os.path.join(out, "parts"), exist_ok=True)
    st = plan.study
    manifest = {"fingerprint": st.fingerprint(), "fmu_sha256": src.sha256, "fmu_guid": st.info.guid,
                "n_cases": plan.n, "kind": st.kind, "factors": st.factor_names, "derived": list(plan.derived),
                "metrics": [n for n, _ in plan.metric_vars], "trajectory_metrics": list(TRAJECTORY_METRICS),
                "units": _units(st), "limits": st.limits, "surface": st.surface, "step": st.step, "end": st.end}
    mpath = os.path.join(out, "manifest.json")
    if os.path.exists(mpath):
        with open(mpath) as f:
            old = json.load(f)
        for k, what in (("fingerprint", "study"), ("fmu_sha256", "FMU")):
            if old.get(k) != manifest[k]:
                raise SweepError(f"{out} holds results of another {what} ({k} differs): use another --out, "
                                 "or delete it to start over")
        if (old.get("limits"), old.get("surface")) != (manifest["limits"], manifest["surface"]):
            # the same cases with other limits or another surface metric: report with the new ones
            _atomic_write_text(json.dumps(manifest, indent=1), mpath)
            if study_text is not None:
                _atomic_write_text(study_text, os.path.join(out, "study.toml"))
    else:
        _atomic_write_text(json.dumps(manifest, indent=1), mpath)
        if study_text is not None:
            _atomic_write_text(study_text, os.path.join(out, "study.toml"))
        dt = pa.table({"case": np.arange(plan.n, dtype=np.int64),
                       **{k: (v.tolist() if v.dtype == object else v) for k, v in plan.design.items()}})
        _atomic_write_table(dt, os.path.join(out, "design.parquet"))
    for tmp in glob.glob(os.path.join(out, "parts", "*.tmp")):
        os.remove(tmp)
    return done_cases(out)


def part_files(out: str):
    return sorted(glob.glob(os.path.join(out, "parts", "part-*.parquet")))


def done_cases(out: str) -> set:
    done = set()
    for p in part_files(out):
        try:
            done.update(pq.read_table(p, columns=["case"]).column("case").to_pylist())
        except Exception as e:  # unreadable: set it aside, its cases run again
            os.replace(p, p + ".corrupt")
            print(f"sweep: {os.path.basename(p)} unreadable ({e}); its cases run again", file=sys.stderr)
    return done


def write_part(out: str, table: pa.Table) -> str:
    c = table.column("case").to_pylist()
    path = os.path.join(out, "parts", f"part-{min(c):08d}-{max(c):08d}.parquet")
    _atomic_write_table(table, path)
    return path


def combine(out: str, n: int) -> pa.Table:
    """All parts -> results.parquet, each case exactly once (a repeat is dropped; they are
    identical). Raises SweepError listing missing cases."""
    tables = [pq.read_table(p) for p in part_files(out)]
    if not tables:
        raise SweepError(f"{out}: no results")
    t = pa.concat_tables(tables).sort_by("case")
    cases = t.column("case").to_numpy()
    keep = np.ones(len(cases), dtype=bool)
    keep[1:] = cases[1:] != cases[:-1]
    if not keep.all():
        t = t.filter(pa.array(keep))
        cases = cases[keep]
    missing = np.setdiff1d(np.arange(n), cases)
    if missing.size:
        raise SweepError(f"{missing.size} of {n} cases have no result (first: {missing[:10].tolist()}); "
                         "run the same command again to finish them")
    _atomic_write_table(t, os.path.join(out, "results.parquet"))
    return t


# ---------------------------------------------------------------- summary

PCTS = (1, 5, 50, 95, 99)


def wilson(k: int, n: int, z: float = 1.959963984540054):
    """Wilson score interval for k successes in n trials (95% by default)."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    # at k = 0 (k = n) the lower (upper) end is 0 (1) exactly, not a rounding residue
    return (0.0 if k == 0 else max(0.0, c - h), 1.0 if k == n else min(1.0, c + h))


def exceedance(values: np.ndarray, lim: dict):
    """Cases beyond a limit (value > max or value < min) among those with a finite value."""
    v = values[np.isfinite(values)]
    bad = np.zeros(v.shape, dtype=bool)
    if "max" in lim:
        bad |= v > lim["max"]
    if "min" in lim:
        bad |= v < lim["min"]
    k, n = int(bad.sum()), int(v.size)
    lo, hi = wilson(k, n)
    return {"limit": lim, "exceed": k, "n": n, "p": k / n if n else float("nan"), "wilson95": [lo, hi],
            "not_finite": int(values.size - v.size)}


def _stats(x: np.ndarray):
    f = x[np.isfinite(x)]
    if f.size == 0:
        return {"n": 0, "not_finite": int(x.size)}
    d = {"n": int(f.size), "not_finite": int(x.size - f.size), "mean": float(f.mean()),
         "sd": float(f.std(ddof=1)) if f.size > 1 else 0.0, "min": float(f.min()), "max": float(f.max())}
    for p, q in zip(PCTS, np.percentile(f, PCTS)):
        d[f"p{p:02d}"] = float(q)
    return d


def numeric(t: pa.Table, name: str) -> np.ndarray:
    col = t.column(name)
    if pa.types.is_boolean(col.type):
        col = col.cast(pa.int64())
    if not (pa.types.is_integer(col.type) or pa.types.is_floating(col.type)):
        raise TypeError(name)
    return col.cast(pa.float64()).fill_null(float("nan")).to_numpy(zero_copy_only=False)


def summarize(out: str, t: pa.Table, manifest: dict, extra: dict | None = None) -> dict:
    status = t.column("status").to_pylist()
    ok_mask = np.array([s == "ok" for s in status])
    ok = t.filter(pa.array(ok_mask))
    errors = {}
    for m in t.filter(pa.array(~ok_mask)).column("message").to_pylist():
        key = re.sub(r"(?<![\w.])-?\d+(\.\d+)?([eE][-+]?\d+)?(?!\w)", "#", m.split(" | ")[-1])[:160]  # one line per kind
        errors[key] = errors.get(key, 0) + 1
    s = {"cases": t.num_rows, "ok": int(ok_mask.sum()), "failed": int((~ok_mask).sum()),
         "errors": dict(sorted(errors.items(), key=lambda kv: -kv[1])[:20]),
         "wall_time_per_case_s": _stats(numeric(t, "wall_time")),
         "factors": {}, "metrics": {}, "exceedance": {}}
    for name in manifest["factors"] + manifest["derived"]:
        try:
            s["factors"][name] = _stats(numeric(t, name))
        except TypeError:
            vals = t.column(name).to_pylist()
            s["factors"][name] = {str(v): vals.count(v) for v in sorted(set(vals), key=str)}
    names = ["T_trim", "M_elev_trim"] + manifest["metrics"] + manifest["trajectory_metrics"]
    for name in names:
        s["metrics"][name] = _stats(numeric(ok, name))
    for name, lim in manifest.get("limits", {}).items():
        s["exceedance"][name] = exceedance(numeric(ok, name), lim)
    if extra:
        s.update(extra)
    _atomic_write_text(json.dumps(_json_safe(s), indent=1, allow_nan=False), os.path.join(out, "summary.json"))
    _atomic_write_text(summary_text(s, manifest), os.path.join(out, "summary.txt"))
    return s


def _json_safe(x):
    """NaN/inf -> null, so summary.json is strict JSON."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def summary_text(s: dict, manifest: dict) -> str:
    lines = [f"{s['cases']} cases: {s['ok']} ok, {s['failed']} failed"]
    for msg, k in s["errors"].items():
        lines.append(f"  {k:6d} x {msg}")
    lines.append("")
    hdr = f"{'metric':<16}{'n':>7}{'mean':>13}{'sd':>12}{'min':>13}{'p05':>13}{'p50':>13}{'p95':>13}{'max':>13}"
    lines.append(hdr)
    for name, d in s["metrics"].items():
        if d["n"] == 0:
            lines.append(f"{name:<16}{0:>7}   (no finite value)")
            continue
        lines.append(f"{name:<16}{d['n']:>7}" + "".join(f"{d[k]:>13.5g}" if k != "sd" else f"{d[k]:>12.4g}"
                                                         for k in ("mean", "sd", "min", "p05", "p50", "p95", "max")))
    if s["exceedance"]:
        lines.append("")
        for name, e in s["exceedance"].items():
            lim = " and ".join(f"{'>' if k == 'max' else '<'} {v:g}" for k, v in e["limit"].items())
            lines.append(f"P({name} {lim}) = {e['exceed']}/{e['n']} = {e['p']:.4g}, "
                         f"95% Wilson [{e['wilson95'][0]:.4g}, {e['wilson95'][1]:.4g}]"
                         + (f"; {e['not_finite']} ok cases without a finite {name} left out" if e["not_finite"] else ""))
    for k in ("sensitivity_ranking",):
        if k in s:
            lines.append("")
            lines.append("sensitivity (|standardised regression coefficient|, by metric):")
            for metric, ranks in s[k].items():
                lines.append(f"  {metric}: " + ", ".join(f"{f} {v:+.3f}" for f, v in ranks))
    if "timing" in s:
        lines.append("")
        lines.append("timing: " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                            for k, v in s["timing"].items()))
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- running

def default_batch(n: int, workers: int) -> int:
    """About 8 batches per worker, 20..1000 cases each."""
    return max(20, min(1000, math.ceil(n / max(1, workers) / 8)))


@dataclass
class SweepResult:
    out: str
    n_cases: int
    ran: int                 # cases run in this call
    skipped: int             # already in DIR
    batches: int
    complete: bool
    table: pa.Table | None
    summary: dict | None
    timing: dict


def sweep(study_path: str | None, out: str, workers: int = 2, scheduler: str | None = None,
          fmu: str | None = None, batch: int | None = None, dashboard: bool = False, progress: bool = True,
          stop_after: int | None = None, order=None, report: bool = True, study: Study | None = None,
          study_text: str | None = None) -> SweepResult:
    """Run (or resume) a sweep into `out`. `workers` = 0 runs in this process without Dask.
    `stop_after` batches: stop early (an interruption, for tests). `order`: the order
    cases are handed out (a permutation of 0..n-1)."""
    from .driver import DEFAULT_FMU
    fmu = os.path.abspath(fmu or DEFAULT_FMU)
    if not os.path.exists(fmu):
        raise SweepError(f"{fmu} is missing: build it with `cargo run --release -p fmu-build`")
    if dashboard:
        import importlib.util
        if importlib.util.find_spec("bokeh") is None:
            raise SweepError("--dashboard needs bokeh (pip install 'bokeh>=3.1'), which requirements.txt "
                             "does not pin")
    if study is None:
        try:
            with open(study_path, "rb") as f:
                study_text = f.read().decode()
        except OSError as e:
            raise StudyError("study", f"cannot read {study_path}: {e.strerror}") from None
        study = load_study(study_text, FmuInfo.from_fmu(fmu), text=True)
    plan = make_plan(study)
    src = FmuSource.of(fmu)
    done = prepare_dir(out, plan, src, study_text)
    order = list(range(plan.n)) if order is None else [int(i) for i in order]
    if sorted(order) != list(range(plan.n)):
        raise SweepError("order must be a permutation of the case indices")
    todo = [i for i in order if i not in done]
    nw = workers if scheduler is None else max(1, workers)
    b = batch or default_batch(plan.n, nw)
    batches = [todo[k:k + b] for k in range(0, len(todo), b)]
    if stop_after is not None:
        batches = batches[:stop_after]
    timing = {"workers": workers if scheduler is None else "external", "batch": b}
    t0 = time.perf_counter()
    ran = 0
    bar = None
    if progress and batches:
        from tqdm import tqdm
        bar = tqdm(total=plan.n, initial=len(done), unit="case", desc="sweep", smoothing=0.05,
                   file=sys.stderr, dynamic_ncols=True)
    failures = []
    try:
        if not batches:
            pass
        elif workers == 0 and scheduler is None:
            timing["startup_s"] = 0.0
            t_run = time.perf_counter()
            for cases in batches:
                cols = run_batch(src, None, study.step, study.end, plan.metric_vars, [plan.case(i) for i in cases])
                write_part(out, plan.table(cols))
                ran += len(cases)
                if bar:
                    bar.update(len(cases))
            timing["run_s"] = time.perf_counter() - t_run
        else:
            ran = _run_dask(plan, src, out, batches, workers, scheduler, dashboard, bar, timing, failures)
    finally:
        if bar:
            bar.close()
    timing["total_s"] = time.perf_counter() - t0
    if ran and "run_s" in timing:
        timing["cases_per_min"] = 60.0 * ran / timing["run_s"]
    left = plan.n - len(done) - ran
    if failures:
        print(f"sweep: {len(failures)} batches lost ({failures[0]}); run again to finish them", file=sys.stderr)
    result = SweepResult(out, plan.n, ran, len(done), len(batches), left == 0, None, None, timing)
    if left == 0:
        result.table = combine(out, plan.n)
        with open(os.path.join(out, "manifest.json")) as f:
            manifest = json.load(f)
        extra = {"timing": timing}
        if report:
            from .report import make_report
            extra.update(make_report(out, result.table, manifest))
        result.summary = summarize(out, result.table, manifest, extra)
    return result


def _local_cluster(workers: int, dashboard: bool):
    import logging

    from distributed import LocalCluster
    # spawned workers import uuvtmv too: make sure they find it even when not installed
    pp = os.environ.get("PYTHONPATH", "")
    if PKG_PARENT not in pp.split(os.pathsep):
        os.environ["PYTHONPATH"] = PKG_PARENT + (os.pathsep + pp if pp else "")
    # Ctrl-C is the client's: the workers start with SIGINT ignored (inherited) and are
    # shut down by the client, instead of each printing a KeyboardInterrupt traceback
    import signal
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if threading.current_thread() is threading.main_thread() else None
    try:
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=":8787" if dashboard else None, silence_logs=logging.ERROR,
                            memory_limit=0)
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)


def _run_dask(plan, src, out, batches, workers, scheduler, dashboard, bar, timing, failures) -> int:
    from distributed import Client, as_completed
    ts = time.perf_counter()
    cluster = None
    if scheduler is None:
        if workers < 1:
            raise SweepError("--workers must be >= 1 (0 runs without Dask)")
        cluster = _local_cluster(workers, dashboard)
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
        blob = client.scatter(open(src.path, "rb").read(), broadcast=True) if scheduler else None
        st = plan.study

        def submit(cases):
            return client.submit(run_batch, src, blob, st.step, st.end, plan.metric_vars,
                                 Cases(plan.case(i) for i in cases), pure=False, retries=1)

        # a bounded number of batches in flight: the client holds no more than that many
        # batches' cases (a million-case study does not sit in memory), the workers stay fed
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        pending = iter(batches)
        ac = as_completed([submit(c) for c in itertools.islice(pending, 3 * n_workers + 1)])
        for fut in ac:
            nxt = next(pending, None)
            if nxt is not None:
                ac.add(submit(nxt))
            try:
                cols = fut.result()
            except Exception as e:  # the batch itself was lost (a worker died): resumable
                failures.append(f"{type(e).__name__}: {e}")
                continue
            finally:
                fut.release()
            n = len(cols["case"])
            write_part(out, plan.table(cols))
            ran += n
            if bar:
                bar.update(n)
        timing["run_s"] = time.perf_counter() - t_run
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return ran


def load_any(study_path, fmu):
    return load_study(study_path, FmuInfo.from_fmu(fmu))


__all__ = ["sweep", "make_plan", "serial_results", "SweepError", "StudyError", "combine", "wilson"]

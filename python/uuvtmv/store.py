"""A sweep's output folder: resumable Parquet parts, then one results table.

    DIR/manifest.json          the study's fingerprint, FMU sha256, case count, units
    DIR/study.toml             a copy of the study file
    DIR/design.parquet         case -> factor values
    DIR/parts/part-FIRST-LAST.parquet   one per finished batch (written temp, then renamed)
    DIR/results.parquet        every case exactly once, sorted by case

Every file is written to a temporary name and renamed, so a reader (or a resumed sweep)
never sees half a file.
"""

from __future__ import annotations

import glob
import json
import os
import sys
import threading
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from .errors import SweepError
from .plan import Plan
from .study import TRAJECTORY_METRICS, Study


def atomic_write_table(table: pa.Table, path: str, **options: Any) -> None:
    """Write `table` to `path` as Parquet (pyarrow's `write_table` `options`) through a
    temporary file and a rename."""
    tmp = f"{path}.{os.getpid()}.tmp"
    pq.write_table(table, tmp, **options)
    os.replace(tmp, path)


def atomic_write_text(text: str, path: str) -> None:
    """Write `text` to `path` through a temporary file and a rename."""
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _units(study: Study) -> dict[str, dict[str, str]]:
    return {m.name: {"unit": m.unit, "display_unit": m.display_unit} for m in study.info.metrics}


def manifest_of(plan: Plan, fmu_sha256: str) -> dict[str, Any]:
    """What DIR/manifest.json records of a sweep of `plan` on the FMU with this SHA-256."""
    st = plan.study
    return {
        "fingerprint": st.fingerprint(),
        "fmu_sha256": fmu_sha256,
        "fmu_guid": st.info.guid,
        "n_cases": plan.n,
        "kind": st.kind,
        "factors": st.factor_names,
        "derived": list(plan.derived),
        "metrics": [n for n, _ in plan.metric_vars],
        "trajectory_metrics": list(TRAJECTORY_METRICS),
        "units": _units(st),
        "limits": st.limits,
        "surface": st.surface,
        "step": st.step,
        "end": st.end,
    }


def prepare_dir(out: str, plan: Plan, fmu_sha256: str, study_text: str | None) -> set[int]:
    """Create or check DIR; returns the set of cases already written."""
    os.makedirs(os.path.join(out, "parts"), exist_ok=True)
    manifest = manifest_of(plan, fmu_sha256)
    mpath = os.path.join(out, "manifest.json")
    if os.path.exists(mpath):
        with open(mpath) as f:
            old = json.load(f)
        for k, what in (("fingerprint", "study"), ("fmu_sha256", "FMU")):
            if old.get(k) != manifest[k]:
                raise SweepError(
                    f"{out} holds results of another {what} ({k} differs): use another --out, "
                    "or delete it to start over"
                )
        if (old.get("limits"), old.get("surface")) != (manifest["limits"], manifest["surface"]):
            # the same cases with other limits or another surface metric: report with the new ones
            atomic_write_text(json.dumps(manifest, indent=1), mpath)
            if study_text is not None:
                atomic_write_text(study_text, os.path.join(out, "study.toml"))
    else:
        atomic_write_text(json.dumps(manifest, indent=1), mpath)
        if study_text is not None:
            atomic_write_text(study_text, os.path.join(out, "study.toml"))
        dt = pa.table(
            {
                "case": np.arange(plan.n, dtype=np.int64),
                **{k: (v.tolist() if v.dtype == object else v) for k, v in plan.design.items()},
            }
        )
        atomic_write_table(dt, os.path.join(out, "design.parquet"), **PARQUET_OPTIONS)
    for tmp in glob.glob(os.path.join(out, "parts", "*.tmp")):
        os.remove(tmp)
    return done_cases(out)


def read_manifest(out: str) -> dict[str, Any]:
    """DIR/manifest.json; SweepError if DIR is not a sweep's folder."""
    mpath = os.path.join(out, "manifest.json")
    if not os.path.exists(mpath):
        raise SweepError(f"{out} is not a sweep's folder (no manifest.json)")
    with open(mpath) as f:
        return json.load(f)


def part_files(out: str) -> list[str]:
    """The finished batches' part files of DIR, sorted by name (first case)."""
    return sorted(glob.glob(os.path.join(out, "parts", "part-*.parquet")))


def done_cases(out: str) -> set[int]:
    """The cases DIR's parts hold; an unreadable part is renamed *.corrupt (its cases run again)."""
    done: set[int] = set()
    for p in part_files(out):
        try:
            done.update(pq.read_table(p, columns=["case"]).column("case").to_pylist())
        except Exception as e:  # unreadable: set it aside, its cases run again
            os.replace(p, p + ".corrupt")
            print(f"sweep: {os.path.basename(p)} unreadable ({e}); its cases run again", file=sys.stderr)
    return done


#: The Parquet encoding of the parts and of results.parquet: a dictionary for the status
#: and message strings only (the metrics' floats are nearly all distinct: trying a
#: dictionary for them cost two thirds of the writing, 20 of 30 ms a 20 000-case part and
#: 0.15 of 0.32 s for results.parquet at 5e5 cases, for a larger file).
PARQUET_OPTIONS: dict[str, Any] = {"use_dictionary": ["status", "message"]}


def write_part(out: str, table: pa.Table) -> str:
    """One finished batch -> DIR/parts/part-FIRST-LAST.parquet; returns its path."""
    c = table.column("case")
    first, last = pc.min_max(c).values()
    path = os.path.join(out, "parts", f"part-{first.as_py():08d}-{last.as_py():08d}.parquet")
    atomic_write_table(table, path, **PARQUET_OPTIONS)
    return path


def combine(out: str, n: int, known: dict[str, pa.Table] | None = None, write: bool = True) -> pa.Table:
    """All parts -> results.parquet, each case exactly once (a repeat is dropped; they are
    identical). Raises SweepError listing missing cases. `known`: the tables of parts
    this process wrote (path -> table), not read back. `write` False: only the table
    (the caller writes it, e.g. with `ResultsWriter`)."""
    known = known or {}
    tables = [known[p] if p in known else pq.read_table(p) for p in part_files(out)]
    if not tables:
        raise SweepError(f"{out}: no results")
    # the parts in name order are in the order of their first cases: batches of
    # consecutive cases (the default order) come out sorted, with nothing to reorder
    t = pa.concat_tables(tables)
    cases = t.column("case").to_numpy()
    if not (cases[1:] > cases[:-1]).all():
        t = t.sort_by("case")
        cases = t.column("case").to_numpy()
        keep = np.ones(len(cases), dtype=bool)
        keep[1:] = cases[1:] != cases[:-1]
        if not keep.all():
            t = t.filter(pa.array(keep))
            cases = cases[keep]
    # the cases are strictly increasing here: those of 0..n-1 not among them (a mask, not
    # np.setdiff1d, whose hashing unique took 0.45 s at 5e5 cases)
    present = np.zeros(n, dtype=bool)
    present[cases[(cases >= 0) & (cases < n)]] = True
    missing = np.flatnonzero(~present)
    if missing.size:
        raise SweepError(
            f"{missing.size} of {n} cases have no result (first: {missing[:10].tolist()}); "
            "run the same command again to finish them"
        )
    if write:
        atomic_write_table(t, os.path.join(out, "results.parquet"), **PARQUET_OPTIONS)
    return t


class ResultsWriter:
    """DIR/results.parquet written from `table` in a background thread (Parquet's encoding
    runs without the GIL, beside the summary and the plots); `join()` waits for it and
    re-raises what the write raised."""

    def __init__(self, out: str, table: pa.Table):
        self._error: BaseException | None = None
        self._thread = threading.Thread(
            target=self._write, args=(table, os.path.join(out, "results.parquet")), name="uuvtmv-results"
        )
        self._thread.start()

    def _write(self, table: pa.Table, path: str) -> None:
        try:
            atomic_write_table(table, path, **PARQUET_OPTIONS)
        except BaseException as e:  # handed to join()
            self._error = e

    def join(self) -> None:
        """Wait for the file; raise what writing it raised."""
        self._thread.join()
        if self._error is not None:
            raise self._error

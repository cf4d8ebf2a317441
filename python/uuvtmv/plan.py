"""A study turned into cases: the design columns, what each case sets, and the results'
Arrow schema. Pure data: no FMU calls, no files, no Dask."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa

from .errors import SweepError
from .study import TRAJECTORY_METRICS, Study

#: A case as the runners take it: (case index, FMU parameters by name, scenario values by key).
CaseSpec = tuple[int, dict[str, Any], dict[str, float]]


def _arrow_type(typ: str) -> pa.DataType:
    return {"Real": pa.float64(), "Integer": pa.int64(), "Enumeration": pa.int64(), "Boolean": pa.bool_()}[typ]


def _column_type(arr: np.ndarray) -> pa.DataType:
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
    design: dict[str, np.ndarray]  # factor name -> array
    derived: dict[str, np.ndarray]  # target set via `sets` -> array
    n: int
    metric_vars: list[tuple[str, str]]  # [(name, type)] from the modelDescription
    schema: pa.Schema = field(init=False)

    def __post_init__(self) -> None:
        fields = [
            pa.field("case", pa.int64()),
            pa.field("status", pa.string()),
            pa.field("message", pa.string()),
            pa.field("wall_time", pa.float64()),
        ]
        for name, arr in list(self.design.items()) + list(self.derived.items()):
            fields.append(pa.field(name, _column_type(arr)))
        for name in ("T_trim", "M_elev_trim"):
            fields.append(pa.field(name, pa.float64()))
        for name, typ in self.metric_vars:
            fields.append(pa.field(name, _arrow_type(typ)))
        for name in TRAJECTORY_METRICS:
            fields.append(pa.field(name, pa.float64()))
        self.schema = pa.schema(fields)

    def case(self, i: int) -> CaseSpec:
        """(i, FMU parameters, scenario values) for case i."""
        st = self.study
        if not hasattr(self, "_py"):
            self._py = {k: v.tolist() for k, v in self.design.items()}  # Python scalars, indexed fast
        values = dict(st.defaults)
        values.update(st.parameters)
        for f in st.factors:
            values.update(f.assignments(self._py[f.name][i]))
        fmu: dict[str, Any] = {}
        scen: dict[str, float] = {}
        for name, v in values.items():
            t = st.targets.by_name[name]
            if t.component == "scenario":
                scen[t.key] = float(v)
            elif t.component == "fmu":
                fmu[t.key] = v
            else:  # another component's parameter: not wired into the case runner yet
                raise SweepError(f"{name}: component {t.component!r} is not run by this master")
        return i, fmu, scen

    def table(self, cols: dict[str, Any]) -> pa.Table:
        """Worker columns + the design values -> a table in the plan's schema."""
        idx = np.asarray(cols["case"], dtype=np.int64)
        data: dict[str, Any] = {"case": idx}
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
            if isinstance(v, pa.Array):  # a runner's column with its nulls already
                arrays.append(v if v.type == f.type else v.cast(f.type))
                continue
            if isinstance(v, np.ndarray) and v.dtype == object:
                v = v.tolist()
            arrays.append(pa.array(v, type=f.type))
        return pa.Table.from_arrays(arrays, schema=self.schema)

    def failed_table(self, cases: Sequence[int], message: str) -> pa.Table:
        """`cases` as failed cases with `message` (no metrics), in the plan's schema."""
        n = len(cases)
        cols: dict[str, Any] = {
            "case": np.asarray(cases, dtype=np.int64),
            "status": ["error"] * n,
            "message": [message] * n,
            "wall_time": [None] * n,
        }
        for name in ["T_trim", "M_elev_trim"] + [m for m, _ in self.metric_vars] + list(TRAJECTORY_METRICS):
            cols[name] = [None] * n
        return self.table(cols)

    def _target_columns(self) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Every case's FMU parameters and scenario values as whole columns (what `case`
        gives row by row, in the same order and with the same conversions)."""
        if not hasattr(self, "_cols"):
            st = self.study
            n = self.n
            values: dict[str, Any] = dict(st.defaults)
            values.update(st.parameters)
            for f in st.factors:
                if f.target is not None:
                    values[f.target.name] = self.design[f.name]
                for t in f.sets:
                    values[t] = self.derived[t]
            fmu: dict[str, np.ndarray] = {}
            scen: dict[str, np.ndarray] = {}
            for name, v in values.items():
                t = st.targets.by_name[name]
                col = np.asarray(v)
                if col.ndim == 0:
                    col = np.full(n, v, dtype=object if isinstance(v, str) else None)
                if t.component == "scenario":
                    scen[t.key] = col.astype(np.float64)
                elif t.component == "fmu":
                    fmu[t.key] = col
                else:
                    raise SweepError(f"{name}: component {t.component!r} is not run by this master")
            self._cols = (fmu, scen)
        return self._cols

    def case_arrays(self, cases: Sequence[int]) -> CaseArrays:
        """The cases `cases` as columns, for a runner that takes a batch as arrays."""
        idx = np.asarray(cases, dtype=np.int64)
        fmu, scen = self._target_columns()
        return CaseArrays(idx, {k: v[idx] for k, v in fmu.items()}, {k: v[idx] for k, v in scen.items()})


class CaseArrays:
    """A batch as columns: the case indices, FMU parameter columns by name (in the order
    `Plan.case` sets them) and scenario columns (pulse_force, fire_time, pulse_duration).
    One object with no list or dict at its top, so Dask ships it without walking it."""

    __slots__ = ("case", "fmu", "scenario")

    def __init__(self, case: np.ndarray, fmu: dict[str, np.ndarray], scenario: dict[str, np.ndarray]):
        self.case = case
        self.fmu = fmu
        self.scenario = scenario

    def __len__(self) -> int:
        return len(self.case)

    def __getstate__(self) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
        return self.case, self.fmu, self.scenario

    def __setstate__(self, state: tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]) -> None:
        self.case, self.fmu, self.scenario = state


def make_plan(study: Study) -> Plan:
    """The plan of `study`: its design, the values its factors set through `sets`, and the
    FMU's metric variables."""
    design = study.design()
    n = study.n_cases()
    derived = {}
    for t in study.derived_names():
        vals = []
        for i in range(n):
            a: dict[str, Any] = {}
            for f in study.factors:
                if t in f.sets:
                    v = design[f.name][i]
                    a = f.assignments(v.item() if hasattr(v, "item") else v)
            vals.append(a[t])
        tgt = study.targets.by_name[t]
        derived[t] = np.array(vals, dtype={"Real": np.float64, "Integer": np.int64, "Boolean": bool}.get(tgt.type))
    mv = [(m.name, m.type) for m in study.info.metrics]
    return Plan(study, design, derived, n, mv)

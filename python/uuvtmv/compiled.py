"""The compiled case runner: a batch of cases through the FMU's C API in the
`uuvtmv_sweep_runner` extension (crate `sweep-runner/`), with the same calls, values and
result columns as the FMPy runner (`runner.run_case`), and no Python per case or per call.

Python's part is per batch: the parameter columns by type, the pulse checks (an invalid
pulse is a failed case, with the FMPy runner's message), the output arrays allocated
once and handed to the extension to fill, and the columns with nulls for failed cases.
A worker keeps one extension runner (one FMU instance) per thread, FMU and parameter
layout for its life, as the FMPy runner keeps its instance.

The columns go back as NumPy arrays (masked where a case failed), not Arrow arrays: the
client builds the table (`Plan.table`), and a worker never imports pyarrow's pandas
integration, which pyarrow loads on its first `pa.array` (about 0.3 s of a worker's
first batch).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .runner import FmuSource, crash_hook, unpacked

if TYPE_CHECKING:
    from .plan import CaseArrays

try:
    import uuvtmv_sweep_runner as _ext
except ImportError:  # not built (scripts/setup.sh builds it): the FMPy runner is the one there is
    _ext = None

_local = threading.local()

KINDS = {"Real": 0, "Integer": 1, "Enumeration": 1, "Boolean": 2}


def available() -> bool:
    """Whether the compiled runner's extension is installed."""
    return _ext is not None


class CompiledRunner:
    """One extension runner (FMU instance) of a worker thread, and the layout of the
    batches it takes: which parameter goes to which typed column, which metric comes out
    of which."""

    def __init__(
        self, src: FmuSource, blob: bytes | None, metric_vars: Sequence[tuple[str, str]], fmu_names: Sequence[str]
    ):
        if _ext is None:
            raise RuntimeError(
                "the compiled runner (uuvtmv_sweep_runner) is not installed: run scripts/setup.sh, or use --runner fmpy"
            )
        from fmpy import platform, read_model_description, sharedLibraryExtension

        path, unzipdir = unpacked(src, blob)
        md = read_model_description(path)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        types = {v.name: v.type for v in md.modelVariables}
        ident = md.coSimulation.modelIdentifier
        lib = os.path.join(unzipdir, "binaries", platform, ident + sharedLibraryExtension)
        uri = __import__("pathlib").Path(unzipdir, "resources").as_uri()
        self.params: dict[int, list[str]] = {0: [], 1: [], 2: []}
        for name in fmu_names:
            kind = KINDS.get(types[name])
            if kind is None:
                raise RuntimeError(f"{name}: parameters of type {types[name]} are not set by the sweep")
            self.params[kind].append(name)
        # the metric reads grouped by type in first-occurrence order, as Instance.metrics
        groups: dict[str, list[int]] = {}
        for i, (_, typ) in enumerate(metric_vars):
            groups.setdefault(typ, []).append(i)
        self.metric_vars = list(metric_vars)
        self.where: list[tuple[int, int]] = [(0, 0)] * len(metric_vars)  # metric -> (kind, column)
        counts = [0, 0, 0]
        spec = []
        for typ, idx in groups.items():
            kind = KINDS[typ]
            for i in idx:
                self.where[i] = (kind, counts[kind])
                counts[kind] += 1
            spec.append((typ, kind, [vr[metric_vars[i][0]] for i in idx]))
        self.counts = counts
        io = [vr[n] for n in ("T_trim", "M_elev_trim", "T_thrust", "M_elev", "f_sep", "etad_min", "sink_max")]
        self.ext = _ext.Runner(
            lib,
            md.guid,
            uri,
            io,
            [vr[n] for n in self.params[0]],
            [vr[n] for n in self.params[1]],
            [vr[n] for n in self.params[2]],
            spec,
        )

    @property
    def instantiations(self) -> int:
        """FMU instances made so far (1 + one per failed Reset)."""
        return int(self.ext.instantiations)

    @property
    def resets(self) -> int:
        """Successful fmi2Reset calls so far."""
        return int(self.ext.resets)

    def run(self, step: float, end: float, cases: CaseArrays) -> dict[str, Any]:
        """The batch's result columns: case, status, message, wall_time, T_trim,
        M_elev_trim, the trajectory extrema and one per metric (NumPy masked arrays, masked
        where a case failed)."""
        n = len(cases)
        force = cases.scenario["pulse_force"]
        start = cases.scenario["fire_time"]
        duration = cases.scenario["pulse_duration"]
        pulse = np.ascontiguousarray(np.column_stack([force, start, duration]), dtype=np.float64)
        # the FMPy runner's CaseError checks, in its order, vectorized; a message per bad case
        bad_f = ~np.isfinite(force)
        bad_d = ~bad_f & ~(duration >= 1e-6)
        bad_s = ~bad_f & ~bad_d & ~((start >= 0) & (start < end))
        skip = (bad_f | bad_d | bad_s).astype(np.uint8)
        messages = np.full(n, "", dtype=object)
        for i in np.flatnonzero(skip):
            if bad_f[i]:
                m = f"pulse_force = {float(force[i])!r} is not finite"
            elif bad_d[i]:
                m = f"pulse_duration = {float(duration[i])!r} must be >= 1e-6 s"
            else:
                m = f"fire_time = {float(start[i])!r} must be in [0, end = {end!r})"
            messages[i] = f"CaseError: {m}"

        def matrix(kind: int, dtype: type) -> np.ndarray:
            names = self.params[kind]
            if not names:
                return np.zeros((n, 0), dtype=dtype)
            return np.ascontiguousarray(np.column_stack([np.asarray(cases.fmu[k]).astype(dtype) for k in names]))

        real, ints, bools = matrix(0, np.float64), matrix(1, np.int32), matrix(2, np.int32)
        trim = np.empty((n, 2))
        traj = np.empty((n, 2))
        m_real = np.empty((n, self.counts[0]))
        m_int = np.empty((n, self.counts[1]), dtype=np.int32)
        m_bool = np.empty((n, self.counts[2]), dtype=np.int32)
        ok = np.empty(n, dtype=np.uint8)
        wall = np.empty(n)
        failed = self.ext.run(step, end, pulse, skip, real, ints, bools, trim, traj, m_real, m_int, m_bool, ok, wall)
        for i, msg in failed:
            messages[i] = msg
        okb = ok.astype(bool)
        null = ~okb
        cols: dict[str, Any] = {
            "case": cases.case,
            "status": np.where(okb, "ok", "error").tolist(),
            "message": messages.tolist(),
            "wall_time": wall,
            "T_trim": np.ma.MaskedArray(trim[:, 0], mask=null),
            "M_elev_trim": np.ma.MaskedArray(trim[:, 1], mask=null),
            "traj_etad_min": np.ma.MaskedArray(traj[:, 0], mask=null),
            "traj_d_depth_max": np.ma.MaskedArray(traj[:, 1], mask=null),
        }
        outs = (m_real, m_int, m_bool)
        for (name, _), (kind, j) in zip(self.metric_vars, self.where):
            col = outs[kind][:, j]
            if kind == 1:
                cols[name] = np.ma.MaskedArray(col.astype(np.int64), mask=null)
            elif kind == 2:
                cols[name] = np.ma.MaskedArray(col != 0, mask=null)
            else:
                cols[name] = np.ma.MaskedArray(np.ascontiguousarray(col), mask=null)
        return cols


def runner(
    src: FmuSource, blob: bytes | None, metric_vars: Sequence[tuple[str, str]], fmu_names: Sequence[str]
) -> CompiledRunner:
    """This thread's compiled runner for the FMU `src` and this parameter layout."""
    cache = getattr(_local, "runners", None)
    if cache is None:
        cache = _local.runners = {}
    key = (src.sha256, tuple(map(tuple, metric_vars)), tuple(fmu_names))
    r = cache.get(key)
    if r is None:
        r = cache[key] = CompiledRunner(src, blob, metric_vars, fmu_names)
    return r


def run_batch_compiled(
    src: FmuSource,
    blob: bytes | None,
    step: float,
    end: float,
    metric_vars: Sequence[tuple[str, str]],
    cases: CaseArrays,
) -> dict[str, Any]:
    """The compiled counterpart of `runner.run_batch`: the same columns for the same cases."""
    crash_hook(cases.case)
    metric_vars = [(str(a), str(b)) for a, b in metric_vars]
    r = runner(src, blob, metric_vars, list(cases.fmu))
    cols = r.run(step, end, cases)
    cols["_worker"] = {"pid": os.getpid(), "instantiations": r.instantiations, "resets": r.resets}
    return cols

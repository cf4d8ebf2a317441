"""One case of a sweep through the FMU, and a batch of cases on one worker.

Runs in the worker processes (and in-process for `--workers 0` and the tests). A worker
keeps one FMU instance per thread and FMU (keyed by the FMU's SHA-256) for its whole life
and calls fmi2Reset between cases, as FMPy's parameter-variation example does; if a case
leaves the instance unusable (Reset fails) it is freed and instantiated anew.

A case is the paper's scenario: setupExperiment, set the parameters, initialize, read the
calculated trim `T_trim`, `M_elev_trim` and feed it as `T_thrust`, `M_elev`, hold `f_sep`
at `pulse_force` from `fire_time` for `pulse_duration`, coast to `end`. Communication
points are the grid k*step with the two pulse edges put in exactly (the FMU takes any step
size), so the FMU's event metrics do not depend on the step. Inputs are set only when
they change. The trajectory's least pitch rate and deepest sinking since the release are
the FMU's `etad_min` and `sink_max`, which the plant locates inside its own steps: they
do not depend on the step either, and nothing is read between communication points.
"""

from __future__ import annotations

import atexit
import hashlib
import math
import os
import shutil
import tempfile
import threading
import time
from bisect import bisect_left
from dataclasses import dataclass
from typing import Any

from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

from .driver import Plant

_local = threading.local()
_extract_lock = threading.Lock()
_extracted: dict = {}  # sha -> (fmu path, unzipdir), per process


@dataclass(frozen=True)
class FmuSource:
    """Where a worker finds the FMU: a path, or the bytes when the path is not shared."""

    sha256: str
    path: str

    @classmethod
    def of(cls, path: str) -> FmuSource:
        """The FMU at `path` (made absolute) with its SHA-256."""
        path = os.path.abspath(path)
        with open(path, "rb") as f:
            return cls(hashlib.sha256(f.read()).hexdigest(), path)


def unpacked(src: FmuSource, blob: bytes | None) -> tuple[str, str]:
    """(FMU path, unzip folder) of `src` in this process: unpacked once, from the path if it
    holds the FMU with that SHA-256, else from `blob` (its bytes)."""
    with _extract_lock:
        if src.sha256 in _extracted:
            return _extracted[src.sha256]
        from fmpy import extract

        tmp = tempfile.mkdtemp(prefix="uuvtmv-fmu-")
        atexit.register(shutil.rmtree, tmp, True)
        path = src.path
        ok = False
        if blob is None and os.path.exists(path):
            with open(path, "rb") as f:
                ok = hashlib.sha256(f.read()).hexdigest() == src.sha256
        if not ok:
            if blob is None:
                raise RuntimeError(
                    f"{path} is missing or not the FMU the sweep started with "
                    f"(sha256 {src.sha256[:12]}), and no copy was sent"
                )
            if hashlib.sha256(blob).hexdigest() != src.sha256:
                raise RuntimeError("the FMU bytes received do not match their sha256")
            path = os.path.join(tmp, "model.fmu")
            with open(path, "wb") as f:
                f.write(blob)
        unzipdir = extract(path, unzipdir=os.path.join(tmp, "unzipped"))
        _extracted[src.sha256] = (path, unzipdir)
        return path, unzipdir


class Instance:
    """One FMU instance of a worker thread, its log, and the hot-path C calls."""

    def __init__(self, src: FmuSource, blob: bytes | None = None):
        self.path, self.unzipdir = unpacked(src, blob)
        self.log: list = []
        self.instantiations = 0
        self.resets = 0
        self._new()

    def _logger(self, status, category, message):
        self.log.append((status, category, message))

    def _new(self):
        self.plant = Plant(self.path, instance_name="sweep", unzipdir=self.unzipdir, logger=self._logger)
        self.instantiations += 1
        self.used = False
        fmu = self.plant.fmu
        self.component = fmu.component
        f = fmu._functions  # the raw ctypes functions (FMPy's wrappers build arrays per call)
        self._doStep, self._getReal, self._setReal = f["fmi2DoStep"], f["fmi2GetReal"], f["fmi2SetReal"]
        self._getInteger, self._getBoolean = f["fmi2GetInteger"], f["fmi2GetBoolean"]
        vr = self.plant.vr
        self._vr_f = (fmi2ValueReference * 1)(vr["f_sep"])
        self._f = (fmi2Real * 1)()
        self._vr_traj = (fmi2ValueReference * 2)(vr["etad_min"], vr["sink_max"])
        self._traj = (fmi2Real * 2)()
        self._metric_bufs = {}

    def reset_or_renew(self):
        """Back to Instantiated for the next case: Reset, or a new instance if that fails."""
        self.log.clear()
        if not self.used:
            return
        try:
            self.plant.fmu.reset()
            self.resets += 1
            self.used = False
        except Exception:
            try:
                self.plant.fmu.freeInstance()
            except Exception:
                pass
            self._new()
        self.log.clear()

    # -- hot path
    def _check(self, status, what):
        if status > 1:  # fmi2OK = 0, fmi2Warning = 1
            raise FmuError(f"{what} returned status {status}")

    def set_f(self, value: float) -> None:
        """Set the input `f_sep` (N) with one fmi2SetReal on a preallocated buffer."""
        self._f[0] = value
        self._check(self._setReal(self.component, self._vr_f, 1, self._f), "fmi2SetReal(f_sep)")

    def metrics(self, variables) -> list:
        """Values of `variables` ([(name, type)]) in their order, one call per type."""
        key = tuple(variables)
        if key not in self._metric_bufs:
            groups: dict[str, list[tuple[int, int]]] = {}  # FMI type -> [(position, value reference)]
            for i, (name, typ) in enumerate(variables):
                groups.setdefault(typ, []).append((i, self.plant.vr[name]))
            bufs = []
            for typ, items in groups.items():
                ctype, fn = {
                    "Real": (fmi2Real, self._getReal),
                    "Integer": (fmi2Integer, self._getInteger),
                    "Enumeration": (fmi2Integer, self._getInteger),
                    "Boolean": (fmi2Boolean, self._getBoolean),
                }[typ]
                vrs = (fmi2ValueReference * len(items))(*[v for _, v in items])
                bufs.append((typ, fn, vrs, (ctype * len(items))(), [i for i, _ in items]))
            self._metric_bufs[key] = bufs
        out: list[float | int | bool | None] = [None] * len(variables)
        for typ, fn, vrs, vals, idx in self._metric_bufs[key]:
            self._check(fn(self.component, vrs, len(vrs), vals), f"fmi2Get{typ}")
            for j, i in enumerate(idx):
                v = vals[j]
                out[i] = bool(v) if typ == "Boolean" else v
        return out

    def error_log(self) -> list[str]:
        """The FMU's logged messages of status error or worse; all of them when there is none."""
        return [m for s, _, m in self.log if s >= 2] or [m for _, _, m in self.log]


class FmuError(RuntimeError):
    """An FMI call returned fmi2Error or worse."""


class CaseError(ValueError):
    """A case's scenario values cannot be run (the case fails, the sweep goes on)."""


def instance(src: FmuSource, blob: bytes | None = None) -> Instance:
    """This thread's instance of the FMU `src` (created on first use)."""
    cache = getattr(_local, "instances", None)
    if cache is None:
        cache = _local.instances = {}
    inst = cache.get(src.sha256)
    if inst is None:
        inst = cache[src.sha256] = Instance(src, blob)
    return inst


_grids: dict = {}


def communication_points(step: float, end: float, edges=()) -> list:
    """0, step, 2 step, ... end, with each edge in (0, end) put in exactly (a grid point
    within 1e-9 relative of an edge gives way to it)."""
    key = (step, end)
    base = _grids.get(key)
    if base is None:
        n = int(math.floor(end / step + 1e-9))
        base = [k * step for k in range(n + 1)]
        if end - base[-1] > 1e-9 * max(1.0, end):
            base.append(end)
        else:
            base[-1] = end
        _grids[key] = base
    pts = base
    for e in edges:
        if not 0.0 < e < end:
            continue
        if pts is base:
            pts = list(base)
        i = bisect_left(pts, e)
        tol = 1e-9 * max(1.0, abs(e))
        if i < len(pts) and abs(pts[i] - e) <= tol:
            pts[i] = e
        elif i > 0 and abs(pts[i - 1] - e) <= tol:
            pts[i - 1] = e
        else:
            pts.insert(i, e)
    return pts


#: Debug only: a worker that is handed this case index dies (SIGKILL) before running its
#: batch, as a crash of the FMU or the runner would kill it. For testing that a lost batch
#: is retried once and then recorded as failed; unset in normal use.
CRASH_ENV = "UUVTMV_DEBUG_CRASH_CASE"


def crash_hook(cases) -> None:
    """Kill this process if CRASH_ENV names one of `cases` (see CRASH_ENV)."""
    v = os.environ.get(CRASH_ENV)
    if v is not None and int(v) in {int(c) for c in cases}:
        import signal

        os.kill(os.getpid(), signal.SIGKILL)


RESULT_FIELDS = ("status", "message", "wall_time", "T_trim", "M_elev_trim", "traj_etad_min", "traj_d_depth_max")


def run_case(inst: Instance, step: float, end: float, fmu_params: dict, scenario: dict, metric_vars) -> dict:
    """One case on `inst`; never raises for a case's own failure (status "error")."""
    t_wall = time.perf_counter()
    inst.reset_or_renew()
    out: dict[str, Any] = {
        "status": "ok",
        "message": "",
        "T_trim": None,
        "M_elev_trim": None,
        "traj_etad_min": None,
        "traj_d_depth_max": None,
        "metrics": [None] * len(metric_vars),
    }
    try:
        force = scenario["pulse_force"]
        start = scenario["fire_time"]
        duration = scenario["pulse_duration"]
        if not math.isfinite(force):
            raise CaseError(f"pulse_force = {force!r} is not finite")
        if not duration >= 1e-6:
            raise CaseError(f"pulse_duration = {duration!r} must be >= 1e-6 s")
        if not 0 <= start < end:
            raise CaseError(f"fire_time = {start!r} must be in [0, end = {end!r})")
        stop = start + duration
        pts = communication_points(step, end, (start, stop))
        i0 = pts.index(start) if start > 0 else 0
        i1 = pts.index(stop) if stop < end else len(pts)

        p = inst.plant
        inst.used = True
        p.fmu.setupExperiment(startTime=0.0, stopTime=end)
        p.set(**fmu_params)
        p.fmu.enterInitializationMode()
        p.fmu.exitInitializationMode()
        T, M = p.get("T_trim", "M_elev_trim")
        out["T_trim"], out["M_elev_trim"] = T, M
        p.set(T_thrust=T, M_elev=M)

        # the hot loop: the raw C calls with their arrays made once per instance. The
        # trajectory extrema come from the FMU (etad_min, sink_max: located inside its
        # steps), so nothing is read between the communication points.
        do_step, comp = inst._doStep, inst.component
        n = len(pts)
        f_now = 0.0  # f_sep's start value
        for j in range(n - 1):
            if j == i0 and force != f_now:
                inst.set_f(force)
                f_now = force
            elif j == i1 and f_now != 0.0:
                inst.set_f(0.0)
                f_now = 0.0
            if do_step(comp, pts[j], pts[j + 1] - pts[j], 1) > 1:
                raise FmuError(f"fmi2DoStep(t={pts[j]!r}) failed")
        if inst._getReal(comp, inst._vr_traj, 2, inst._traj) > 1:
            raise FmuError("fmi2GetReal failed")
        etad_min, d_depth_max = inst._traj[0], inst._traj[1]
        out["traj_etad_min"], out["traj_d_depth_max"] = etad_min, d_depth_max
        out["metrics"] = inst.metrics(metric_vars)
    except Exception as e:  # the case failed: record why, recover the instance on the next case
        log = inst.error_log()
        msg = f"{type(e).__name__}: {e}"
        if log:
            msg += " | " + " | ".join(log)
        out.update(
            status="error",
            message=msg,
            T_trim=None,
            M_elev_trim=None,
            traj_etad_min=None,
            traj_d_depth_max=None,
            metrics=[None] * len(metric_vars),
        )
    out["wall_time"] = time.perf_counter() - t_wall
    return out


class Cases:
    """A batch's cases, [(index, FMU parameters, scenario values)], as one object Dask
    ships without walking it (it looks for futures inside lists, tuples and dicts, which
    cost the client ~80 µs per case)."""

    __slots__ = ("items",)

    def __init__(self, items):
        self.items = list(items)

    def __iter__(self):
        return iter(self.items)

    def __len__(self):
        return len(self.items)

    def __getstate__(self):
        return self.items

    def __setstate__(self, items):
        self.items = items


def run_batch(src: FmuSource, blob, step: float, end: float, metric_vars, cases) -> dict:
    """`cases`: [(case index, fmu parameters, scenario values)]. Returns columns:
    case, the RESULT_FIELDS, and one per metric."""
    metric_vars = [tuple(m) for m in metric_vars]
    cases = list(cases)
    crash_hook(c[0] for c in cases)
    inst = instance(src, blob)
    cols: dict[str, Any] = {"case": []}  # column name -> values; "_worker": the worker's counters
    for k in RESULT_FIELDS:
        cols[k] = []
    for name, _ in metric_vars:
        cols[name] = []
    for idx, fmu_params, scenario in cases:
        r = run_case(inst, step, end, fmu_params, scenario, metric_vars)
        cols["case"].append(idx)
        for k in RESULT_FIELDS:
            cols[k].append(r[k])
        for (name, _), v in zip(metric_vars, r["metrics"]):
            cols[name].append(v)
    cols["_worker"] = {"pid": os.getpid(), "instantiations": inst.instantiations, "resets": inst.resets}
    return cols

#!/usr/bin/env python3
"""Soak test: many DoSteps and instantiate/free cycles in one process, watching its
resident memory (VmRSS from /proc/self/status). Fails when memory grows by more than a
bound after warm-up, or when any call of the (legal) sequence does not return fmi2OK.

    scripts/soak.py                           # long: 10^6 DoSteps, 10^3 instantiate/free
    scripts/soak.py --steps 100000 --cycles 200   # the short version CI runs

The FMU is driven through ctypes, as FMPy does it, with Python's standard library only
(no venv needed). Steps run in episodes of the paper's reference scenario (trimmed
cruise, the separation pulse at 0.3 s, the TMV leaving the tube), each ended by
fmi2Reset and a new initialization, so that the phases, events and Reset are all soaked;
every step sets the inputs and reads every Real output as a master would.

What is soaked (environment, as for scripts/memcheck.sh):
  FMU=path.fmu        an FMU archive (binary, modelDescription.xml, resources/), else
  FMU_LIB             the library (default target/release/libuuv_tmv_fmu.so; build it first:
                      cargo build --release -p uuv-tmv --lib),
  MODEL_DESCRIPTION   default modelDescription/UuvTmvSeparation.xml,
  FMU_RESOURCES       default resources/.
"""

from __future__ import annotations

import argparse
import ctypes as C
import os
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# FMI 2.0 types
fmi2Component = C.c_void_p
fmi2Status = C.c_int
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)
ALLOC = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)


class Callbacks(C.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", ALLOC),
        ("freeMemory", FREE),
        ("stepFinished", STEP_FINISHED),
        ("componentEnvironment", C.c_void_p),
    ]


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


class Fmu:
    def __init__(self, lib: Path, md: Path, resources: Path):
        root = ET.parse(md).getroot()
        self.guid = root.get("guid").encode()
        self.vr = {}
        self.outputs = []
        for sv in root.iter("ScalarVariable"):
            vr = int(sv.get("valueReference"))
            self.vr[sv.get("name")] = vr
            if sv.get("causality") == "output" and sv.find("Real") is not None:
                self.outputs.append(vr)
        self.uri = resources.resolve().as_uri().encode()
        self.lib = C.CDLL(str(lib))
        L = self.lib
        L.fmi2Instantiate.restype = fmi2Component
        L.fmi2Instantiate.argtypes = [
            C.c_char_p,
            C.c_int,
            C.c_char_p,
            C.c_char_p,
            C.POINTER(Callbacks),
            C.c_int,
            C.c_int,
        ]
        L.fmi2FreeInstance.argtypes = [fmi2Component]
        L.fmi2FreeInstance.restype = None
        for name in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset"):
            getattr(L, name).argtypes = [fmi2Component]
        L.fmi2SetupExperiment.argtypes = [fmi2Component, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]
        L.fmi2SetReal.argtypes = [fmi2Component, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double)]
        L.fmi2GetReal.argtypes = L.fmi2SetReal.argtypes
        L.fmi2DoStep.argtypes = [fmi2Component, C.c_double, C.c_double, C.c_int]
        L.fmi2GetFMUstate.argtypes = [fmi2Component, C.POINTER(C.c_void_p)]
        L.fmi2FreeFMUstate.argtypes = [fmi2Component, C.POINTER(C.c_void_p)]
        self.errors: list[str] = []
        self._logger = LOGGER(self._log)
        self.callbacks = Callbacks(self._logger, ALLOC(0), FREE(0), STEP_FINISHED(0), None)
        n = len(self.outputs)
        self.out_vr = (C.c_uint * n)(*self.outputs)
        self.out_val = (C.c_double * n)()
        self.in_vr = (C.c_uint * 3)(self.vr["f_sep"], self.vr["T_thrust"], self.vr["M_elev"])
        self.in_val = (C.c_double * 3)()
        self.trim_vr = (C.c_uint * 2)(self.vr["T_trim"], self.vr["M_elev_trim"])
        self.trim_val = (C.c_double * 2)()
        self.t_l_vr = (C.c_uint * 1)(self.vr["t_L"])
        self.t_l_val = (C.c_double * 1)()

    def _log(self, env, name, status, category, message):
        if status >= 3:  # the soak makes legal calls only: an error message is a failure
            self.errors.append((message or b"").decode(errors="replace"))

    def ok(self, status: int, what: str) -> None:
        if status != 0:
            sys.exit(f"soak: FAIL: {what} returned {status}: {self.errors[-3:]}")

    def instantiate(self, name: bytes = b"soak") -> int:
        c = self.lib.fmi2Instantiate(name, 1, self.guid, self.uri, C.byref(self.callbacks), 0, 0)
        if not c:
            sys.exit(f"soak: FAIL: fmi2Instantiate returned NULL: {self.errors[-3:]}")
        return c

    def initialize(self, c: int) -> tuple[float, float]:
        L = self.lib
        self.ok(L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")
        self.ok(L.fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode")
        self.ok(L.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")
        self.ok(L.fmi2GetReal(c, self.trim_vr, 2, self.trim_val), "fmi2GetReal(trim)")
        return self.trim_val[0], self.trim_val[1]

    def episode(self, c: int, steps: int, h: float, trim: tuple[float, float]) -> None:
        """The reference scenario: the pulse from 0.3 s to 0.36 s, then coasting."""
        L = self.lib
        k0, k1 = round(0.3 / h), round(0.36 / h)
        self.in_val[1], self.in_val[2] = trim
        for k in range(steps):
            self.in_val[0] = 145600.0 if k0 <= k < k1 else 0.0
            self.ok(L.fmi2SetReal(c, self.in_vr, 3, self.in_val), "fmi2SetReal")
            self.ok(L.fmi2DoStep(c, k * h, h, 1), f"fmi2DoStep at t = {k * h}")
            self.ok(L.fmi2GetReal(c, self.out_vr, len(self.outputs), self.out_val), "fmi2GetReal")
        if steps * h >= 0.6:  # the TMV has left the tube: the run really simulated something
            self.ok(L.fmi2GetReal(c, self.t_l_vr, 1, self.t_l_val), "fmi2GetReal(t_L)")
            if not 0.2 < self.t_l_val[0] < 0.3:
                sys.exit(f"soak: FAIL: the episode's launch time t_L = {self.t_l_val[0]} s, not ~0.232 s")


def locate(args) -> tuple[Path, Path, Path]:
    if args.fmu:
        d = Path(tempfile.mkdtemp(prefix="soak-fmu-"))
        zipfile.ZipFile(args.fmu).extractall(d)
        lib = next((d / "binaries" / "linux64").glob("*.so"))
        return lib, d / "modelDescription.xml", d / "resources"
    return Path(args.lib), Path(args.md), Path(args.resources)


def main() -> int:
    env = os.environ.get
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=1_000_000, help="DoSteps in all (default 10^6)")
    p.add_argument("--cycles", type=int, default=1000, help="instantiate/free cycles (default 10^3)")
    p.add_argument("--step-size", type=float, default=1e-3, help="communication step, s")
    p.add_argument("--episode", type=float, default=1.0, help="simulated seconds between Resets")
    p.add_argument(
        "--max-growth-kib",
        type=int,
        default=2048,
        help="fail if VmRSS grows by more than this after warm-up over the DoSteps (KiB)",
    )
    p.add_argument(
        "--max-cycle-growth-kib", type=int, default=256, help="the same bound over the instantiate/free cycles (KiB)"
    )
    p.add_argument(
        "--inject-leak",
        type=int,
        default=0,
        metavar="BYTES",
        help="self-test: leak BYTES (libc malloc) per DoStep and per cycle, to see the check fail",
    )
    p.add_argument("--fmu", default=env("FMU"))
    p.add_argument("--lib", default=env("FMU_LIB", str(ROOT / "target/release/libuuv_tmv_fmu.so")))
    p.add_argument("--md", default=env("MODEL_DESCRIPTION", str(ROOT / "modelDescription/UuvTmvSeparation.xml")))
    p.add_argument("--resources", default=env("FMU_RESOURCES", str(ROOT / "resources")))
    a = p.parse_args()
    lib, md, res = locate(a)
    if not lib.exists():
        sys.exit(f"soak: no library at {lib} (cargo build --release -p uuv-tmv --lib)")
    fmu = Fmu(lib, md, res)
    L = fmu.lib
    if a.inject_leak:
        libc = C.CDLL(None)
        libc.malloc.restype = C.c_void_p
        libc.memset.argtypes = [C.c_void_p, C.c_int, C.c_size_t]
        inner = fmu.episode

        def leaky(c, steps, h, trim):
            inner(c, steps, h, trim)
            for _ in range(steps):
                libc.memset(libc.malloc(a.inject_leak), 1, a.inject_leak)

        fmu.episode = leaky
    failed = []
    print(
        f"soak: {lib}, {a.steps} DoSteps of {a.step_size} s in episodes of {a.episode} s, "
        f"{a.cycles} instantiate/free cycles; VmRSS growth bounds {a.max_growth_kib} KiB (steps), "
        f"{a.max_cycle_growth_kib} KiB (cycles)"
    )

    # Phase 1: DoSteps.
    per_episode = max(1, round(a.episode / a.step_size))
    warm = min(a.steps // 10, 20 * per_episode)  # warm-up: allocator pools, lazy statics
    c = fmu.instantiate()
    trim = fmu.initialize(c)
    done = 0
    base = None
    report_every = max(per_episode, a.steps // 10)
    next_report = 0
    t0 = time.monotonic()
    print(f"{'DoSteps':>10} {'VmRSS KiB':>10} {'growth':>8} {'steps/s':>10}")
    while done < a.steps:
        if base is None and done >= warm:
            base = rss_kib()
        if done >= next_report:
            r = rss_kib()
            rate = done / max(time.monotonic() - t0, 1e-9)
            print(f"{done:>10} {r:>10} {('' if base is None else f'{r - base:+d}'):>8} {rate:>10.0f}")
            next_report += report_every
        n = min(per_episode, a.steps - done)
        fmu.episode(c, n, a.step_size, trim)
        done += n
        fmu.ok(L.fmi2Reset(c), "fmi2Reset")
        trim = fmu.initialize(c)
    L.fmi2Terminate(c)
    L.fmi2FreeInstance(c)
    end = rss_kib()
    base = base if base is not None else end
    elapsed = time.monotonic() - t0
    growth = end - base
    print(f"{done:>10} {end:>10} {growth:>+8d} {done / elapsed:>10.0f}")
    verdict = "ok" if growth <= a.max_growth_kib else "FAILED"
    print(
        f"soak: DoSteps: {done} in {elapsed:.1f} s; VmRSS {base} -> {end} KiB after warm-up "
        f"({growth:+d} KiB, bound {a.max_growth_kib}): {verdict}"
    )
    if verdict != "ok":
        failed.append("DoSteps")

    # Phase 2: instantiate / initialize / a few steps / FMU state / free.
    warm = min(a.cycles // 10, 50)
    base = None
    report_every = max(1, a.cycles // 10)
    t0 = time.monotonic()
    print(f"{'cycles':>10} {'VmRSS KiB':>10} {'growth':>8}")
    for k in range(a.cycles):
        if k == warm:
            base = rss_kib()
        if k % report_every == 0:
            r = rss_kib()
            print(f"{k:>10} {r:>10} {('' if base is None else f'{r - base:+d}'):>8}")
        c = fmu.instantiate(b"cycle%d" % k)
        trim = fmu.initialize(c)
        fmu.episode(c, 5, a.step_size, trim)
        st = C.c_void_p()
        fmu.ok(L.fmi2GetFMUstate(c, C.byref(st)), "fmi2GetFMUstate")
        if k % 2:  # every other instance is freed with its state still allocated
            fmu.ok(L.fmi2FreeFMUstate(c, C.byref(st)), "fmi2FreeFMUstate")
        fmu.ok(L.fmi2Terminate(c), "fmi2Terminate")
        L.fmi2FreeInstance(c)
    end = rss_kib()
    base = base if base is not None else end
    growth = end - base
    print(f"{a.cycles:>10} {end:>10} {growth:>+8d}")
    verdict = "ok" if growth <= a.max_cycle_growth_kib else "FAILED"
    print(
        f"soak: cycles: {a.cycles} in {time.monotonic() - t0:.1f} s; VmRSS {base} -> {end} KiB "
        f"after warm-up ({growth:+d} KiB, bound {a.max_cycle_growth_kib}): {verdict}"
    )
    if verdict != "ok":
        failed.append("cycles")
    print(f"soak: {2 - len(failed)} passed, {len(failed)} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

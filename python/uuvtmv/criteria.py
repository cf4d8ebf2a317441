"""The bench's pass/fail criteria, evaluated on one scenario's trace (docs/bench.md
"Criteria"). Each gives an `Outcome`: passed or not, the measured value and the bound as
text, and a message that says both.

Kinds (`bench_spec.Criterion`), over the window [after, before] of the run (the whole run
unless given; `settle` counts from `after`, default the pulse start):

* peak             max |x − ref| <= max (ref: `ref`, default x at t = 0)
* band             min <= x <= max at every sample
* settle           the time after `after` from which |x − ref| <= band for good <= max
* saturation_time  the time a Boolean x is true (or |x| >= limit) <= max, s
* validity         the plant's sticky validity flags (validity_ever) raise none outside `allow`
* no_fmu_error     every FMI call of the run succeeded

Values are compared in the criterion's `unit` (x converted from SI); times in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bench_spec import Criterion
from .metrics import VALIDITY_FLAGS, settling_time


@dataclass(frozen=True)
class Outcome:
    """One criterion on one scenario."""

    scenario: str
    criterion: str
    kind: str
    passed: bool
    measured: str
    bound: str
    message: str


@dataclass(frozen=True)
class RunFacts:
    """What the criteria need beyond the trace: the pulse start (s), the FMU error if the
    run stopped on one, and the plant's validity_ever at the end (-1: unknown)."""

    fire: float
    error: str | None
    validity_ever: int


def _window(c: Criterion, t: np.ndarray) -> np.ndarray:
    lo = c.after if c.after is not None else -math.inf
    hi = c.before if c.before is not None else math.inf
    return (t >= lo - 1e-12) & (t <= hi + 1e-12)


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def evaluate(c: Criterion, scenario: str, trace: dict, facts: RunFacts) -> Outcome:
    """`c` on one scenario's `trace` (column -> array, with "time")."""
    unit = f" {c.shown_unit()}" if c.shown_unit() else ""

    def out(passed: bool, measured: str, bound: str, what: str) -> Outcome:
        verdict = "within" if passed else "violates"
        msg = f"{c.name}: {what} {measured} {verdict} {bound}"
        return Outcome(scenario, c.name, c.kind, passed, measured, bound, msg)

    if c.kind == "no_fmu_error":
        if facts.error is None:
            return Outcome(scenario, c.name, c.kind, True, "no error", "no FMU error", f"{c.name}: no FMU error")
        return Outcome(scenario, c.name, c.kind, False, facts.error, "no FMU error", f"{c.name}: {facts.error}")
    if facts.error is not None:
        msg = f"{c.name}: not evaluated, the run stopped: {facts.error}"
        return Outcome(scenario, c.name, c.kind, False, "run stopped", "a complete run", msg)
    if c.kind == "validity":
        v = facts.validity_ever
        raised = [n for i, (n, _) in enumerate(VALIDITY_FLAGS) if v >= 0 and v >> i & 1]
        bad = [n for n in raised if n not in c.allow]
        allowed = ", ".join(c.allow) if c.allow else "none"
        return out(not bad, ", ".join(raised) or "none", f"allowed: {allowed}", "validity flags raised:")
    t = trace["time"]
    x = np.asarray(trace[c.signal], dtype=float)
    f = c.factor()
    w = _window(c, t)
    if c.kind == "peak":
        assert c.max is not None  # bench_spec requires it
        ref = c.ref / f if c.ref is not None else x[0]
        dev = np.abs(x - ref)[w] * f
        i = int(np.argmax(dev))
        measured = f"{_fmt(dev[i])}{unit} at t = {t[w][i]:.4g} s"
        return out(bool(dev[i] <= c.max), measured, f"<= {_fmt(c.max)}{unit}", f"peak |{c.signal} − ref|")
    if c.kind == "band":
        xs, ts = x[w] * f, t[w]
        lo = c.min if c.min is not None else -math.inf
        hi = c.max if c.max is not None else math.inf
        outside = np.nonzero((xs < lo) | (xs > hi))[0]
        bound = f"[{_fmt(lo)}, {_fmt(hi)}]{unit}"
        if len(outside) == 0:
            return out(True, f"{_fmt(xs.min())} .. {_fmt(xs.max())}{unit}", bound, f"{c.signal} ranges")
        i = outside[np.argmax(np.maximum(lo - xs[outside], xs[outside] - hi))]
        first = ts[outside[0]]
        measured = f"{_fmt(xs[i])}{unit} at t = {ts[i]:.4g} s (first outside at {first:.4g} s)"
        return out(False, measured, bound, f"{c.signal} reaches")
    if c.kind == "settle":
        assert c.max is not None and c.band is not None  # bench_spec requires them
        after = c.after if c.after is not None else facts.fire
        ref = c.ref / f if c.ref is not None else x[0]
        ts = settling_time(t, x - ref, c.band / f, after)
        bound = f"<= {_fmt(c.max)} s (band ±{_fmt(c.band)}{unit})"
        if math.isnan(ts):
            measured = "never (outside at the end)"
            msg = f"{c.name}: {c.signal} still outside the band at the end, violates {bound}"
            return Outcome(scenario, c.name, c.kind, False, measured, bound, msg)
        return out(ts <= c.max, f"{_fmt(ts)} s", bound, f"{c.signal} back inside the band after")
    if c.kind == "saturation_time":
        assert c.max is not None  # bench_spec requires it
        h = np.diff(t)
        if c.limit is not None:
            at = np.abs(x[1:]) * f >= c.limit * (1.0 - 1e-12)
        else:
            at = x[1:] != 0.0
        secs = float(np.sum(h[at & w[1:]]))
        return out(secs <= c.max, f"{_fmt(secs)} s", f"<= {_fmt(c.max)} s", f"{c.signal} saturated for")
    raise ValueError(c.kind)

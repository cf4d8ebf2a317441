"""Figures of a closed-loop trace that the control study and the bench share: the time a
signal is back inside a band for good, and the plant's validity flags."""

from __future__ import annotations

import math

import numpy as np

# The plant's validity flags, bit by bit (docs/physics.md), with the letters the tables use.
VALIDITY_FLAGS = [
    ("surface_proximity", "p"),
    ("surface_breach", "S"),
    ("alpha_out_of_range", "a"),
    ("tmv_broached", "b"),
]


def settling_time(t: np.ndarray, err: np.ndarray, band: float, t0: float) -> float:
    """How long after t0 |err| is back inside `band` for good: the time of the first
    sample after the last one outside, minus t0 (0 if none is outside; NaN when the last
    sample is still outside)."""
    out = np.nonzero((np.abs(err) > band) & (t >= t0))[0]
    if len(out) == 0:
        return 0.0
    if out[-1] == len(t) - 1:
        return math.nan
    return float(t[out[-1] + 1] - t0)


def flags(validity: int) -> str:
    """The letters of the flags raised in `validity`, '-' for none."""
    return "".join(c for i, (_, c) in enumerate(VALIDITY_FLAGS) if validity >> i & 1) or "-"

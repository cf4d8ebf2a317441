"""Sensor models a bench puts between a plant output and a controller input: what the
controller reads instead of the true value, at each communication point t_k.

Applied in this order to the true value x(t_k) (each stage optional): first what the
sensor measures, then what reaches the controller.

1. transport delay τ: x(t_k − τ), the latest sample at or before t_k − τ (the first
   sample before any);
2. bias b: + b;
3. white noise σ: + σ n_k, n_k standard normal from a generator seeded with `seed`
   (one draw per communication point, held samples included);
4. quantisation q: q round(x / q);
5. sample-and-hold at period T_s: the measured value taken at t = 0, T_s, 2 T_s, … and
   held;
6. dropout window [t_a, t_b): the last value before t_a held through the window;
7. stuck from t_s on: the value at t_s held for ever after.

Values are in the plant's unit (SI) before any unit conversion of the port map. A model
is a pure function of the samples it is given and its seed: the same bench gives the
same bits.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, fields

import numpy as np

EPS_T = 1e-9  # s: times closer than this are the same communication point


@dataclass(frozen=True)
class SensorSpec:
    """One signal's sensor (see the module's doc); 0 / None: the stage is off. Units: the
    signal's SI unit for `noise`, `bias`, `quantum`; s for the times."""

    noise: float = 0.0
    seed: int = 0
    bias: float = 0.0
    delay: float = 0.0
    quantum: float = 0.0
    sample: float = 0.0
    dropout: tuple[float, float] | None = None
    stuck: float | None = None

    @classmethod
    def names(cls) -> list[str]:
        """The keys a bench file may give a sensor."""
        return [f.name for f in fields(cls)]

    def is_ideal(self) -> bool:
        """True when every stage is off (the controller reads the true value)."""
        return self == SensorSpec(seed=self.seed)


class Sensor:
    """The state of one `SensorSpec` over a run: call it as `sensor(t, x)` at each
    communication point; calling it again at the same t returns the same value."""

    def __init__(self, spec: SensorSpec):
        self.spec = spec
        self.rng = np.random.default_rng(spec.seed)
        self.history: deque[tuple[float, float]] = deque()
        self.held: float | None = None
        self.next_sample = 0.0
        self.before_dropout: float | None = None
        self.stuck_value: float | None = None
        self.last: tuple[float, float] | None = None

    def _delayed(self, t: float, x: float) -> float:
        """x(t − τ) from the samples seen so far."""
        tau = self.spec.delay
        self.history.append((t, x))
        if tau <= 0.0:
            return x
        while len(self.history) > 1 and self.history[1][0] <= t - tau + EPS_T:
            self.history.popleft()
        return self.history[0][1]

    def __call__(self, t: float, x: float) -> float:
        """The value read at t for the true value x (see the module's doc)."""
        if self.last is not None and abs(self.last[0] - t) < EPS_T:
            return self.last[1]
        s = self.spec
        v = self._delayed(t, float(x)) + s.bias
        if s.noise > 0.0:
            v += s.noise * float(self.rng.standard_normal())
        if s.quantum > 0.0:
            v = s.quantum * round(v / s.quantum)
        if s.sample > 0.0:
            if self.held is None or t >= self.next_sample - EPS_T:
                self.held = v
                self.next_sample = (math.floor((t + EPS_T) / s.sample) + 1) * s.sample
            v = self.held
        if s.dropout is not None:
            t_a, t_b = s.dropout
            if t < t_a - EPS_T:
                self.before_dropout = v
            elif t < t_b - EPS_T and self.before_dropout is not None:
                v = self.before_dropout
        if s.stuck is not None and t >= s.stuck - EPS_T:
            if self.stuck_value is None:
                self.stuck_value = v
            v = self.stuck_value
        self.last = (t, v)
        return v

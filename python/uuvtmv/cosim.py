"""The co-simulation master: FMI 2.0 co-simulation FMUs (`driver.Plant` instances) wired
output -> input, stepped on one fixed communication grid.

Two orderings of a communication step [t_k, t_k+1):

* Gauss-Seidel (`order` a list of component names): each component in turn takes its
  inputs from its sources' outputs as they are when its turn comes (a component earlier
  in the order has already stepped to t_k+1), then steps.
* Jacobi (`order="jacobi"`): every input is set from the outputs at t_k, then every
  component steps from t_k, as libcosim's fixed-step algorithm does.

A connection may carry a `transform(t, value) -> value` (a unit conversion, a sensor
model); the master calls it with the communication point t_k at which the value is
handed over. Times come from a `Grid`: `FloatGrid` (t_k = k h, step h) or `NsGrid`
(integer nanoseconds as libcosim keeps them, t_k = k h_ns / 1e9, step t_k+1 - t_k).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol


class Grid(Protocol):
    """A fixed communication grid."""

    def t(self, k: int) -> float:
        """The communication point t_k, s."""
        ...

    def h(self, k: int) -> float:
        """The step size of step k, [t_k, t_k+1), s."""
        ...


@dataclass(frozen=True)
class FloatGrid:
    """t_k = k h and the step size h (floating point)."""

    step: float

    def t(self, k: int) -> float:
        """t_k = k h."""
        return k * self.step

    def h(self, k: int) -> float:
        """h, the same for every step."""
        return self.step


def step_ns(step: float) -> int:
    """`step` in integer nanoseconds; ValueError if it is not a whole number of them."""
    ns = int(round(step * 1e9))
    if ns <= 0 or abs(ns - step * 1e9) > 1e-6 * step * 1e9:
        raise ValueError(f"step {step} s is not a whole number of nanoseconds")
    return ns


@dataclass(frozen=True)
class NsGrid:
    """libcosim's grid: t_k = k h_ns / 1e9 with h_ns the step in integer nanoseconds, and
    the step size t_k+1 - t_k."""

    step: float

    def t(self, k: int) -> float:
        """t_k = k h_ns / 1e9."""
        return k * step_ns(self.step) / 1e9

    def h(self, k: int) -> float:
        """t_k+1 - t_k."""
        return self.t(k + 1) - self.t(k)


Transform = Callable[[float, Any], Any]


@dataclass(frozen=True)
class Connection:
    """`src`.`output` -> `dst`.`input`, through `transform(t, value)` when given."""

    src: str
    output: str
    dst: str
    input: str
    transform: Transform | None = None


class Source:
    """A component without an FMU: each output a function of time, read at the time the
    component has stepped to (`t`)."""

    def __init__(self, outputs: Mapping[str, Callable[[float], float]], t0: float = 0.0):
        self.outputs = dict(outputs)
        self.t = t0

    def value(self, name: str) -> float:
        """Output `name` at the current time."""
        return self.outputs[name](self.t)

    def do_step(self, t: float, h: float) -> None:
        """Advance from t to t + h."""
        self.t = t + h

    def close(self) -> None:
        """Nothing to free."""


def do_step(comp: Any, t: float, h: float) -> None:
    """Step a `driver.Plant` (fmi2DoStep) or a `Source` over [t, t + h)."""
    if isinstance(comp, Source):
        comp.do_step(t, h)
    else:
        comp.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)


def get_value(comp: Any, name: str) -> Any:
    """One variable of a `driver.Plant` by name, read with the getter of its type (or a
    `Source`'s output)."""
    if isinstance(comp, Source):
        return comp.value(name)
    vr, typ = comp.vr[name], comp.types[name]
    if typ == "Real":
        return comp.fmu.getReal([vr])[0]
    if typ == "Integer" or typ == "Enumeration":
        return comp.fmu.getInteger([vr])[0]
    if typ == "Boolean":
        return bool(comp.fmu.getBoolean([vr])[0])
    raise ValueError(f"{name}: type {typ} is not exchanged by the master")


def set_value(comp: Any, name: str, value: Any) -> None:
    """One variable of a `driver.Plant` by name, written with the setter of its type."""
    vr, typ = comp.vr[name], comp.types[name]
    if typ == "Real":
        comp.fmu.setReal([vr], [float(value)])
    elif typ == "Integer" or typ == "Enumeration":
        comp.fmu.setInteger([vr], [int(value)])
    elif typ == "Boolean":
        comp.fmu.setBoolean([vr], [bool(value)])
    else:
        raise ValueError(f"{name}: type {typ} is not exchanged by the master")


class StepError(RuntimeError):
    """A component's doStep failed: `component`, the communication point `t`, and the FMI
    status the FMU returned (`status`: 3 error, 4 fatal; None if unknown)."""

    def __init__(self, component: str, t: float, cause: Exception):
        self.component, self.t, self.cause = component, t, cause
        self.status: int | None = getattr(cause, "status", None)
        super().__init__(f"{component}: doStep from t = {t:.6g} s failed: {cause}")


class Master:
    """Components stepped together on `grid` (see the module's doc).

    `before_step[name](master)` runs after that component's inputs are set and before it
    steps (Gauss-Seidel only): a controller computed in the master, as the control study's
    LQR is. `t` and `k` are the current communication point and its index."""

    def __init__(
        self,
        components: Mapping[str, Any],
        connections: Sequence[Connection],
        grid: Grid,
        order: Sequence[str] | str = "jacobi",
        before_step: Mapping[str, Callable[[Master], None]] | None = None,
        k0: int = 0,
    ):
        self.components = dict(components)
        self.connections = list(connections)
        self.grid = grid
        self.jacobi = isinstance(order, str)
        if self.jacobi and order != "jacobi":
            raise ValueError(f"order {order!r}: 'jacobi' or a list of components")
        self.order = list(self.components) if self.jacobi else list(order)
        unknown = [c for c in self.order if c not in self.components]
        if unknown:
            raise ValueError(f"order names unknown components {unknown}")
        self.before_step = dict(before_step or {})
        self.k = k0
        self._held: dict[int, Any] = {}  # Jacobi: connection index -> output at t_k

    @property
    def t(self) -> float:
        """The current communication point t_k, s."""
        return self.grid.t(self.k)

    def _inputs_of(self, dst: str, values: Mapping[int, Any] | None = None) -> None:
        """Set the inputs of `dst` from its sources (now, or from `values` if given)."""
        t = self.t
        for i, c in enumerate(self.connections):
            if c.dst != dst:
                continue
            v = values[i] if values is not None else get_value(self.components[c.src], c.output)
            if c.transform is not None:
                v = c.transform(t, v)
            set_value(self.components[dst], c.input, v)

    def transfer(self) -> None:
        """Jacobi: take every connected output as it is now (to be set at the next step)."""
        self._held = {i: get_value(self.components[c.src], c.output) for i, c in enumerate(self.connections)}

    def exchange(self, iterations: int) -> None:
        """Initialization (Jacobi, in initialization mode): `iterations` times set the
        held outputs on the inputs, then take the outputs again, as libcosim does."""
        if not self._held:
            self.transfer()
        for _ in range(iterations):
            for name in self.components:
                self._inputs_of(name, self._held)
            self.transfer()

    def _do_step(self, name: str, t: float, h: float) -> None:
        try:
            do_step(self.components[name], t, h)
        except Exception as e:
            raise StepError(name, t, e) from e

    def step(self) -> None:
        """One communication step [t_k, t_k+1) in the master's ordering."""
        t, h = self.grid.t(self.k), self.grid.h(self.k)
        if self.jacobi:
            if not self._held:
                self.transfer()
            for name in self.order:
                self._inputs_of(name, self._held)
            for name in self.order:
                self._do_step(name, t, h)
            self.k += 1
            self.transfer()
            return
        for name in self.order:
            self._inputs_of(name)
            hook = self.before_step.get(name)
            if hook is not None:
                hook(self)
            self._do_step(name, t, h)
        self.k += 1

    def close(self) -> None:
        """Terminate and free every component."""
        for comp in self.components.values():
            comp.close()

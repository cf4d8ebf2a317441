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


def do_step(comp: Any, t: float, h: float) -> float:
    """Step a component (`driver.Plant`, `driver.Plant3`, `Source`) over [t, t + h); the
    time it reached (before t + h only for an FMI 3.0 FMU that returned early)."""
    reached = comp.do_step(t, h)
    return t + h if reached is None else reached


def get_value(comp: Any, name: str) -> Any:
    """One variable of a component by name (an FMU's, read with the getter of its type, or
    a `Source`'s output)."""
    return comp.value(name)


def set_value(comp: Any, name: str, value: Any) -> None:
    """One variable of an FMU component by name, written with the setter of its type."""
    comp.set_value(name, value)


class StepError(RuntimeError):
    """A component's doStep failed: `component`, the communication point `t`, and the FMI
    status the FMU returned (`status`: 3 error, 4 fatal; None if unknown)."""

    def __init__(self, component: str, t: float, cause: Exception):
        self.component, self.t, self.cause = component, t, cause
        self.status: int | None = getattr(cause, "status", None)
        super().__init__(f"{component}: doStep from t = {t:.6g} s failed: {cause}")


# Event iterations in Event Mode before the master gives up (each is one Gauss-Seidel sweep
# of set inputs + fmi3UpdateDiscreteStates over the components).
MAX_EVENT_ITERATIONS = 20


@dataclass(frozen=True)
class Event:
    """An event the master stopped at: its time (s) and the component that returned early
    at it (or asked for event handling at the end of its step)."""

    t: float
    component: str


class Master:
    """Components stepped together on `grid` (see the module's doc).

    `before_step[name](master)` runs after that component's inputs are set and before it
    steps (Gauss-Seidel only): a controller computed in the master, as the control study's
    LQR is. `t` and `k` are the current communication point and its index.

    With `events` (Gauss-Seidel only; FMI 3.0 components made with event mode, at least
    one with early return), a step that a component ends early at an event t_e
    (lastSuccessfulTime < t + h, eventHandlingNeeded) is cut there: the components before
    it in the order, already at t + h, are set back to their state at t (fmi3SetFMUState,
    saved before they stepped) and stepped to t_e; those after it step to t_e. All then
    enter Event Mode; the master sets every input from its source and calls
    fmi3UpdateDiscreteStates on each in the order (`before_step` hooks too), until none
    asks for another sweep; `on_event(master, event)` then sees the post-event values;
    then all enter Step Mode and the step goes on from t_e to t + h. `events_seen` lists
    the events. Without events the step is the plain one."""

    def __init__(
        self,
        components: Mapping[str, Any],
        connections: Sequence[Connection],
        grid: Grid,
        order: Sequence[str] | str = "jacobi",
        before_step: Mapping[str, Callable[[Master], None]] | None = None,
        k0: int = 0,
        events: bool = False,
        on_event: Callable[[Master, Event], None] | None = None,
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
        if events and self.jacobi:
            raise ValueError("events need a Gauss-Seidel order")
        self.events = events
        self.events_seen: list[Event] = []
        self.on_event = on_event
        # The components that may end a step early, and those before the first of them
        # (whose state is saved before each step, to set them back to it).
        early = [i for i, n in enumerate(self.order) if getattr(self.components[n], "early_return", False)]
        self._rewound = self.order[: early[0]] if events and early else []

    @property
    def t(self) -> float:
        """The current communication point t_k, s."""
        return self.grid.t(self.k)

    def _inputs_of(self, dst: str, values: Mapping[int, Any] | None = None, t: float | None = None) -> None:
        """Set the inputs of `dst` from its sources (now, or from `values` if given), handed
        over at `t` (default: the current communication point)."""
        t = self.t if t is None else t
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

    def _do_step(self, name: str, t: float, h: float) -> float:
        try:
            return do_step(self.components[name], t, h)
        except Exception as e:
            raise StepError(name, t, e) from e

    def _sweep(self, t: float, h: float) -> tuple[int, float] | None:
        """Events: one Gauss-Seidel sweep from t over h; (index in the order, t_e) of the
        first component that stopped at an event, after every component is brought to t_e;
        None when all reached t + h without one."""
        saved = {n: self.components[n].save() for n in self._rewound}
        try:
            for i, name in enumerate(self.order):
                self._inputs_of(name, t=t)
                hook = self.before_step.get(name)
                if hook is not None:
                    hook(self)
                comp = self.components[name]
                reached = self._do_step(name, t, h)
                if reached < t + h or getattr(comp, "event_pending", False):
                    t_e = reached
                    for prev in self.order[:i]:
                        self.components[prev].restore(saved[prev])
                        self._do_step(prev, t, t_e - t)
                    for nxt in self.order[i + 1 :]:
                        self._inputs_of(nxt, t=t_e)
                        self._do_step(nxt, t, t_e - t)
                    return i, t_e
            return None
        finally:
            for n, st in saved.items():
                self.components[n].free(st)

    def _handle_event(self, event: Event) -> None:
        """Event Mode at the event for every component: inputs set and discrete states
        updated in the order until none asks for more, `on_event(master, event)` (the
        values read there are the post-event ones), then Step Mode."""
        t_e = event.t
        comps = [self.components[n] for n in self.order]
        for c in comps:
            c.enter_event_mode()
        for _ in range(MAX_EVENT_ITERATIONS):
            again = False
            for name in self.order:
                self._inputs_of(name, t=t_e)
                hook = self.before_step.get(name)
                if hook is not None:
                    hook(self)
                again |= self.components[name].update_discrete_states()
            if not again:
                break
        else:
            raise RuntimeError(f"event iteration at t = {t_e} s did not settle in {MAX_EVENT_ITERATIONS} sweeps")
        if self.on_event is not None:
            self.on_event(self, event)
        for c in comps:
            c.enter_step_mode()

    def _step_events(self) -> None:
        t, t_end = self.grid.t(self.k), self.grid.t(self.k + 1)
        h = self.grid.h(self.k)
        while True:
            stop = self._sweep(t, h)
            if stop is None:
                break
            i, t_e = stop
            event = Event(t_e, self.order[i])
            self.events_seen.append(event)
            self._handle_event(event)
            if t_e >= t + h:
                break
            t, h = t_e, t_end - t_e
        self.k += 1

    def step(self) -> None:
        """One communication step [t_k, t_k+1) in the master's ordering."""
        if self.events:
            self._step_events()
            return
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

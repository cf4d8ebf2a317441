"""Identification of a linear discrete-time model from an FMU: small random input
excitations restarted from one saved FMU state (fmi2GetFMUstate / fmi2SetFMUstate), fitted
by least squares, and the step check that measures how well the fit reproduces the FMU.

The model (`LinearModel`) is the one-step map about the nominal run x*_k from the saved
state with the inputs u* held: x_{k+1} − x*_{k+1} = Φ (x_k − x*_k) + Γ (u_k − u*).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .driver import Plant

# The plant's states that the linear model carries, in this order (A frame, SI units).
LIN_STATES = ["vx_u", "vy_u", "etad", "eta", "y_u"]
LIN_INPUTS = ["M_elev", "T_thrust"]


@dataclass
class LinearModel:
    """x_{k+1} − x*_{k+1} = Φ (x_k − x*_k) + Γ (u_k − u*): the one-step map of the FMU about
    the nominal run x*_k from a saved FMU state with the inputs u* held (states
    `LIN_STATES`, inputs `LIN_INPUTS`, step `step` s)."""

    phi: np.ndarray
    gamma: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    fit_residual: float
    step: float

    def response(self, du: np.ndarray) -> np.ndarray:
        """Deviations Δx_k, k = 0..len(du), for the input deviations du[k] from Δx_0 = 0."""
        dx = [np.zeros(len(self.x0))]
        for u in du:
            dx.append(self.phi @ dx[-1] + self.gamma @ u)
        return np.array(dx)


def run_inputs(plant: Plant, t0: float, inputs: np.ndarray, step: float) -> np.ndarray:
    """States `LIN_STATES` at t0 + k step, k = 0..len(inputs), with inputs[k]
    (`LIN_INPUTS`) held over step k."""
    xs = [plant.get(*LIN_STATES)]
    for k, u in enumerate(inputs):
        plant.set(**dict(zip(LIN_INPUTS, u)))
        plant.fmu.doStep(currentCommunicationPoint=t0 + k * step, communicationStepSize=step)
        xs.append(plant.get(*LIN_STATES))
    return np.array(xs)


def identify(
    plant: Plant,
    t0: float,
    u0: Sequence[float] | np.ndarray,
    step: float,
    n_steps: int = 300,
    runs: int = 4,
    amplitude: Sequence[float] = (20.0, 2.0),
    seed: int = 1,
) -> LinearModel:
    """Least squares on small random excitations restarted from one saved FMU state.

    From the state at t0 (fmi2GetFMUstate) the nominal run holds u0; each excitation run
    (fmi2SetFMUstate back to t0) holds u0 + a random ±`amplitude` input, changed every
    0.1 s. With D = [Δx_k; Δu_k] over all runs and steps, [Φ Γ] = ΔX_{k+1} D⁺, the
    least-squares fit; `fit_residual` is its relative residual. The plant is left in
    the state at t0."""
    u = np.asarray(u0, dtype=float)
    rng = np.random.default_rng(seed)
    state = plant.fmu.getFMUstate()
    try:
        nominal = run_inputs(plant, t0, np.tile(u, (n_steps, 1)), step)
        lhs, rhs = [], []
        hold = int(round(0.1 / step))
        for _ in range(runs):
            plant.fmu.setFMUstate(state)
            levels = rng.choice([-1.0, 1.0], size=(n_steps // hold + 1, len(u))) * np.asarray(amplitude)
            du = np.repeat(levels, hold, axis=0)[:n_steps]
            dx = run_inputs(plant, t0, u + du, step) - nominal
            lhs.append(dx[1:])
            rhs.append(np.hstack([dx[:-1], du]))
        plant.fmu.setFMUstate(state)
    finally:
        plant.fmu.freeFMUstate(state)
    a, b = np.vstack(rhs), np.vstack(lhs)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    resid = float(np.linalg.norm(a @ sol - b) / np.linalg.norm(b))
    n = len(LIN_STATES)
    return LinearModel(phi=sol[:n].T, gamma=sol[n:].T, x0=nominal[0], u0=u, fit_residual=resid, step=step)


def step_check(plant: Plant, model: LinearModel, t0: float, du: Sequence[float], seconds: float = 2.0) -> np.ndarray:
    """Per state, the largest |FMU − linear| deviation over `seconds` of a step `du` in the
    inputs from the saved state at t0, relative to the largest |FMU deviation|."""
    step = model.step
    n = int(round(seconds / step))
    state = plant.fmu.getFMUstate()
    try:
        nominal = run_inputs(plant, t0, np.tile(model.u0, (n, 1)), step)
        plant.fmu.setFMUstate(state)
        stepped = run_inputs(plant, t0, np.tile(model.u0 + np.asarray(du), (n, 1)), step)
        plant.fmu.setFMUstate(state)
    finally:
        plant.fmu.freeFMUstate(state)
    fmu = stepped - nominal
    lin = model.response(np.tile(np.asarray(du, dtype=float), (n, 1)))
    return np.max(np.abs(fmu - lin), axis=0) / np.max(np.abs(fmu), axis=0)

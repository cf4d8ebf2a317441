"""A discrete LQR on the elevator, designed with python-control's `dlqr` on linear models
identified from the FMU (`identification`), and its loop closed on the identified model.

The controller (`Lqr`) runs inside the co-simulation master (`cosim.Master`, as a hook
before the Autopilot steps): it reads the plant's pitch rate and pitch and the
Autopilot's actuator, and commands a deflection the Autopilot then rate- and
position-limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .identification import LIN_STATES, LinearModel

DEG = math.pi / 180.0

# The LQR's states: pitch rate and pitch, with the integral of the pitch error and the
# actuator appended (`Lqr`). Depth is left to the tank loop: an LQR that also feeds back
# vy_u and y_u (tried) leans on the pitch-heave coupling of the linear model, which at the
# separation's large angles of attack no longer holds, and loses the pitch.
LQR_STATES = ["etad", "eta"]
# Bryson's rule: the largest acceptable excursion of each state (rad/s, rad; the
# integral in rad s). A tighter pitch (0.5°, tried) settles faster at 10 and 20 m but
# loses the pitch at 30 m, where the actuator's rate limit binds for seconds.
LQR_MAX_EXCURSION = dict(etad=0.5 * DEG, eta=1.0 * DEG, integral=2.0 * DEG)

# The identified states the LQR's loop is closed on in `closed_loop_eigenvalues`: all
# but y_u, which no loop here feeds back (its eigenvalue stays at 1).
CLOSED_LOOP_STATES = ["vx_u", "vy_u", "etad", "eta"]


@dataclass
class Lqr:
    """A discrete LQR on the elevator, one gain for the stowed phases and one after the
    separation, designed on the linear model augmented with the integral of the pitch
    error and with the actuator: the state z_k = [x_k − x_ref; I_k; M_{k−1}], I_{k+1} =
    I_k + T (η_k − η_ref), M the elevator moment held over a step, and the input its
    increment u_k = M_k − M_{k−1}, so the rate limit enters the design through u's
    weight. The command δ_c = (M_{k−1} + u_k) / k_δ, u_k = −K z_k, with k_δ the
    Autopilot's authority (`k_delta`) and M_{k−1} = k_δ δ_{k−1}; the Autopilot's actuator
    limits apply to it as to the PID. `integral` is the controller's state (`reset`); it
    holds while the actuator is saturated. `step` is the sample period T, s."""

    k_pre: np.ndarray
    k_post: np.ndarray
    x_ref: np.ndarray
    models: dict
    step: float
    # u*_M − M_trim of each model: the moment the model was identified about, from the
    # trim the Autopilot adds (0 before the separation).
    m_offset_post: float = 0.0
    integral: float = 0.0

    def reset(self) -> None:
        """Zero the integral of the pitch error (a new run)."""
        self.integral = 0.0

    def deflection(self, cs: Any, phase: int) -> float:
        """The deflection δ_k to command at this sample, rad, from `cs.plant` (pitch rate,
        pitch) and `cs.ap` (the Autopilot: `k_delta`, `delta`, `saturated`) in `phase`."""
        x = np.array(cs.plant.get(*LQR_STATES))
        k = self.k_post if phase == 2 else self.k_pre
        offset = self.m_offset_post if phase == 2 else 0.0
        k_delta, delta_prev = cs.ap.get("k_delta", "delta")
        dx = x - self.x_ref
        # the actuator state as the model has it: M_{k−1} − u*_M = k_δ δ_{k−1} − offset
        z = np.append(dx, [self.integral, k_delta * delta_prev - offset])
        # Anti-windup: the integral holds while the actuator was at a limit.
        if not cs.ap.fmu.getBoolean([cs.ap.vr["saturated"]])[0]:
            self.integral += self.step * dx[LQR_STATES.index("eta")]
        if k_delta == 0.0:
            return 0.0
        delta = delta_prev - float(k @ z) / k_delta  # δ_k = (M_{k−1} + u_k − M_trim) / k_δ
        # The actuator clamps at ±delta_max; ±90° keeps eta_cmd in its range and lets the
        # Autopilot's delta_cmd report what the LQR asked for.
        return min(max(delta, -math.pi / 2), math.pi / 2)


def augmented(model: LinearModel, states: list[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The LQR's design model (`Lqr`): z = [x over `states` (LQR_STATES); I; M_{k−1}],
    u = ΔM."""
    idx = [LIN_STATES.index(n) for n in (states or LQR_STATES)]
    n = len(idx)
    phi = np.zeros((n + 2, n + 2))
    phi[:n, :n] = model.phi[np.ix_(idx, idx)]
    phi[n, [LIN_STATES[i] for i in idx].index("eta")] = model.step
    phi[n, n] = 1.0
    phi[:n, n + 1] = model.gamma[idx, 0]
    phi[n + 1, n + 1] = 1.0
    gamma = np.zeros((n + 2, 1))
    gamma[:n, 0] = model.gamma[idx, 0]
    gamma[n + 1, 0] = 1.0
    return phi, gamma


def dlqr_gain(model: LinearModel, k_delta: float, delta_max: float, rate_max: float) -> np.ndarray:
    """The gain K of `Lqr` by `control.dlqr` with Bryson's weights: 1/x_max² on the states
    and the integral, 1/(k_δ δ_max)² on the moment and 1/(k_δ δ̇_max T)² on its increment
    per step."""
    import control

    phi, gamma = augmented(model)
    weights = [LQR_MAX_EXCURSION[nm] for nm in LQR_STATES] + [LQR_MAX_EXCURSION["integral"], k_delta * delta_max]
    q = np.diag([1.0 / w**2 for w in weights])
    r = np.array([[1.0 / (k_delta * rate_max * model.step) ** 2]])
    k, _, _ = control.dlqr(phi, gamma, q, r)
    return np.asarray(k).ravel()


def design(models: dict) -> Lqr:
    """Both gains of `Lqr` from identified `models`: the dict with the models "pre" and
    "post", the Autopilot's authority "k_delta_pre"/"k_delta_post", its limits
    "delta_max", "rate_max", and the trim "eta0", "y0", "M_trim"."""
    m = models
    trim = dict(vx_u=0.0, vy_u=0.0, etad=0.0, eta=m["eta0"], y_u=m["y0"])
    return Lqr(
        k_pre=dlqr_gain(m["pre"], m["k_delta_pre"], m["delta_max"], m["rate_max"]),
        k_post=dlqr_gain(m["post"], m["k_delta_post"], m["delta_max"], m["rate_max"]),
        x_ref=np.array([trim[n] for n in LQR_STATES]),
        models=m,
        step=m["pre"].step,
        m_offset_post=float(m["post"].u0[0] - m["M_trim"]),
    )


def closed_loop_eigenvalues(model: LinearModel, k: np.ndarray) -> np.ndarray:
    """Eigenvalues of the LQR's loop closed on the identified model (vx_u, vy_u, η̇, η, with
    the integral and the actuator), not on its reduced design model: the gain acts on
    LQR_STATES and gives vx_u, vy_u nothing."""
    phi, gamma = augmented(model, CLOSED_LOOP_STATES)
    full = np.zeros(phi.shape[0])
    for j, name in enumerate(LQR_STATES):
        full[CLOSED_LOOP_STATES.index(name)] = k[j]
    full[-2:] = k[-2:]
    return np.linalg.eigvals(phi - gamma @ full[None, :])

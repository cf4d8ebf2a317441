"""Closed-loop control through the separation: the plant, the Autopilot and the Launcher
FMUs co-simulated through FMPy, for several controllers, mass ratios, depths, with and
without the compensating tank.

    python -m uuvtmv.control_study [--out out/control] [--recovery 60] [--quick]

Controllers (`CONTROLLERS`): open loop (trim inputs held), pitch hold (PID), cascaded
depth + pitch (PID), each with and without the ejection feedforward, and a discrete LQR
designed with python-control's `dlqr` on a linear model identified from the FMU itself
(`identify`). With the tank, the Autopilot's tank loop floods the TMV's mass once the
launcher fires and then holds depth with the tank; without it the plant's tank stays
empty. The master is the Gauss-Seidel loop of `CoSim.step` on the Autopilot's sample
grid: read the plant at t_k, sample the Autopilot at t_k, apply its outputs and the
launcher's force to the plant over [t_k, t_k+1).

Reported per run (`metrics`): peak |Δη| and |Δdepth| from the trim, settling times
to ±0.1° and ±0.1 m (the last time outside the band, from the fire time), peak
deflection, time in saturation, RMS deflection rate, peak tank flow, the time the UUV
reaches the surface if it does, and the plant's validity flags (`validity_ever`, its
sticky bitmask; docs/physics.md "Validity envelope").
"""

from __future__ import annotations

import argparse
import csv
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .driver import DEFAULT_FMU, MASS_CASES, PAPER, ROOT, SCENARIO, Plant, case_params

FMU_DIR = os.path.dirname(DEFAULT_FMU)
AUTOPILOT_FMU = os.path.join(FMU_DIR, "Autopilot.fmu")
LAUNCHER_FMU = os.path.join(FMU_DIR, "Launcher.fmu")

DEG = math.pi / 180.0
STEP = 0.01  # s: the Autopilot's sample period and the communication step
FIRE = SCENARIO["cruise_s"]  # s: the launcher fires at the end of the trimmed cruise

# The plant's states that the linear model carries, in this order (A frame, SI units).
LIN_STATES = ["vx_u", "vy_u", "etad", "eta", "y_u"]
LIN_INPUTS = ["M_elev", "T_thrust"]

# Tank settings of the study. The tank's water sits where the stowed TMV's centre of mass
# was (`tank_position`), so the water replaces the TMV's weight at the same place.
TANK_Q_MAX = 1000.0  # kg/s, assumed: flooding of the order of the tube volume per second

# Autopilot gains (rad of deflection per rad, per rad s, per rad/s; depth loop rad/m,
# rad s/m; tank loop kg of water wanted per m, per m s, per m/s). Tuned on the k_m = 5,
# 10 m case (docs/control-study.md).
PID_GAINS = dict(kp_pitch_pre=3.0, ki_pitch_pre=0.3, kd_pitch_pre=6.0,
                 kp_pitch_post=9.0, ki_pitch_post=0.9, kd_pitch_post=23.0, td_filter=0.05)
DEPTH_GAINS = dict(kp_depth=0.02, kd_depth=0.1, pitch_cmd_max=5.0 * DEG)
TANK_GAINS = dict(kp_tank=183.0, ki_tank=15.0, kd_tank=585.0, tank_time_constant=0.5)


@dataclass(frozen=True)
class Controller:
    """One controller of the study."""
    name: str
    kind: str  # "open" | "pid" | "cascade" | "lqr"
    feedforward: bool = False


CONTROLLERS = [
    Controller("open loop", "open"),
    Controller("pitch PID", "pid"),
    Controller("pitch PID + ff", "pid", True),
    Controller("cascade", "cascade"),
    Controller("cascade + ff", "cascade", True),
    Controller("LQR", "lqr"),
    Controller("LQR + ff", "lqr", True),
]


def start_values(md_path_or_plant, params: dict | None = None) -> dict:
    """The plant's Real parameter values before initialization: `params` over the model
    description's start values (`md_path_or_plant`: a Plant or a modelDescription path)."""
    if isinstance(md_path_or_plant, Plant):
        variables = md_path_or_plant.md.modelVariables
    else:
        from fmpy import read_model_description
        variables = read_model_description(md_path_or_plant).modelVariables
    values = {v.name: float(v.start) for v in variables if v.type == "Real" and v.start is not None}
    values.update(params or {})
    return values


def tank_position(values: dict) -> tuple[float, float]:
    """The stowed TMV's centre of mass in the UUV body frame B, m:
    o_C + s0 e_C with e_C = (cos σ, sin σ), from the plant's parameter `values`."""
    x_sp, y_sp, s0, sigma = (values[n] for n in ("x_sp", "y_sp", "s0", "sigma"))
    return x_sp + s0 * math.cos(sigma), y_sp + s0 * math.sin(sigma)


def ejection_moment_arm(values: dict) -> float:
    """The moment the ejection exerts on the UUV per N of f_sep, m (nose-up +): the
    reaction −f e_C acts on the tube's axis through o_C, so about the UUV's centre of mass
    M = o_C × (−f e_C) = −f (x_sp sin σ − y_sp cos σ)."""
    x_sp, y_sp, sigma = (values[n] for n in ("x_sp", "y_sp", "sigma"))
    return -(x_sp * math.sin(sigma) - y_sp * math.cos(sigma))


@dataclass
class Case:
    """A scenario: mass case, depth, tank, controller."""
    k_m: int = 5
    depth: float = 10.0
    tank: bool = True
    controller: Controller = CONTROLLERS[3]
    recovery: float = 60.0  # s after the fire time
    q_max: float = TANK_Q_MAX


@dataclass
class Result:
    case: Case
    series: dict
    metrics: dict = field(default_factory=dict)


class CoSim:
    """The plant, the Autopilot and the Launcher, on one communication grid."""

    def __init__(self, case: Case, lqr=None, fmu=DEFAULT_FMU, autopilot=AUTOPILOT_FMU,
                 launcher=LAUNCHER_FMU, start_params=None):
        self.case = case
        c = case.controller
        self.plant = Plant(fmu, "uuv")
        params = case_params(case.k_m, case.depth)
        params.update(start_params or {})
        values = start_values(self.plant, params)
        tx, ty = tank_position(values)
        params = dict(tank_x=tx, tank_y=ty, q_max=case.q_max, **params)
        self.plant.initialize(**params)
        self.T, self.M_trim, self.eta0, self.y0 = self.plant.get("T_trim", "M_elev_trim", "eta0", "y_u")
        self.arm = ejection_moment_arm(values)
        self.launcher = Plant(launcher, "launcher")
        f = MASS_CASES[case.k_m]["f"]
        self.launcher.initialize(pulse_force=f, pulse_duration=SCENARIO["pulse_duration_s"], fire_time=FIRE)
        self.ap = Plant(autopilot, "autopilot")
        ap = dict(sample_period=STEP, q_max=case.q_max)
        if c.kind in ("pid", "cascade"):
            ap.update(PID_GAINS)
        if c.kind == "cascade":
            ap.update(DEPTH_GAINS, depth_loop_enabled=True)
        if c.kind == "lqr":
            # The Autopilot as the actuator alone: with kp = 1 and eta_cmd = η + δ_c its
            # pitch error is the commanded deflection δ_c, which it rate- and
            # position-limits and turns into M_elev.
            ap.update(kp_pitch_pre=1.0, ki_pitch_pre=0.0, kd_pitch_pre=0.0,
                      kp_pitch_post=1.0, ki_pitch_post=0.0, kd_pitch_post=0.0)
        if c.feedforward:
            ap.update(ff_moment_arm=self.arm)
        if case.tank:
            # The open loop keeps the feedforward alone: it floods the TMV's mass at the
            # fire and does not look at the depth.
            gains = TANK_GAINS if c.kind != "open" else dict(TANK_GAINS, kp_tank=0.0, ki_tank=0.0, kd_tank=0.0)
            ap.update(gains, tank_loop_enabled=True, tank_ff_mass=MASS_CASES[case.k_m]["m_t"])
        self.ap.initialize(**ap)
        vx, vy = self.plant.get("vx_u", "vy_u")
        self.ap.set(M_trim=self.M_trim, depth_cmd=case.depth, eta_cmd=self.eta0, vx_u=vx, vy_u=vy)
        self.plant.set(T_thrust=self.T, M_elev=self.M_trim)
        self.lqr = lqr
        if lqr is not None:
            lqr.reset()
        self.t = 0.0
        self.k = 0

    def step(self):
        """One communication step [t_k, t_k+1) (Gauss-Seidel: launcher output at t_k,
        the Autopilot sampled at t_k, then the plant)."""
        p, ap, c = self.plant, self.ap, self.case.controller
        eta, etad, y, vx, vy = p.get("eta", "etad", "y_u", "vx_u", "vy_u")
        phase = p.phase()
        f_sep, m_b = self.launcher.get("f_sep")[0], p.get("m_ballast")[0]
        ap.set(eta=eta, etad=etad, y_u=y, vx_u=vx, vy_u=vy, phase=phase, f_sep=f_sep, m_ballast=m_b)
        if self.lqr is not None:
            ap.set(eta_cmd=eta + self.lqr.deflection(self, phase))
        h = STEP
        ap.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        m, q = ap.get("M_elev", "q_ballast")
        if c.kind == "open":
            m = self.M_trim
        p.set(f_sep=f_sep, M_elev=m, q_ballast=q)
        p.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.launcher.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.k += 1
        self.t = self.k * STEP

    def close(self):
        for f in (self.plant, self.ap, self.launcher):
            f.close()


SERIES = ["eta", "etad", "y_u", "vx_u", "vy_u", "alpha", "m_ballast", "q_ballast_eff"]
AUTOPILOT_SERIES = ["delta", "delta_cmd", "q_ballast", "k_delta"]


def simulate(case: Case, lqr=None, **kw) -> Result:
    """Run one case from t = 0 to the fire time + `case.recovery`; the series hold the
    plant's and the Autopilot's outputs at every communication point (the deflection is
    zero for the open loop, which does not use the elevator)."""
    cs = CoSim(case, lqr=lqr, **kw)
    n = int(round((FIRE + case.recovery) / STEP))
    rows = []
    try:
        for k in range(n + 1):
            if k:
                cs.step()
            ap = cs.ap.get(*AUTOPILOT_SERIES)
            sat = bool(cs.ap.fmu.getBoolean([cs.ap.vr["saturated"]])[0])
            if case.controller.kind == "open":  # the elevator is not used
                ap[AUTOPILOT_SERIES.index("delta")] = ap[AUTOPILOT_SERIES.index("delta_cmd")] = 0.0
                sat = False
            rows.append([cs.t, *cs.plant.get(*SERIES), cs.plant.phase(), *ap, float(sat)])
        validity = cs.plant.fmu.getInteger([cs.plant.vr["validity_ever"]])[0]
        arr = np.array(rows)
        names = ["t", *SERIES, "phase", *AUTOPILOT_SERIES, "saturated"]
        series = {nm: arr[:, i] for i, nm in enumerate(names)}
        res = Result(case, series)
        res.metrics = metrics(series, cs.eta0, cs.y0, *cs.ap.get("delta_max", "delta_rate_max"), validity)
        res.metrics["t_exit"] = cs.plant.get("t_exit")[0]
        return res
    finally:
        cs.close()


def settling_time(t, err, band, t0):
    """How long after t0 |err| is back inside `band` for good: the time of the first
    sample after the last one outside, minus t0 (0 if none is outside; NaN when the last
    sample is still outside)."""
    out = np.nonzero((np.abs(err) > band) & (t >= t0))[0]
    if len(out) == 0:
        return 0.0
    if out[-1] == len(t) - 1:
        return math.nan
    return float(t[out[-1] + 1] - t0)


# The plant's validity flags, bit by bit (docs/physics.md), with the letters the table uses.
VALIDITY_FLAGS = [("surface_proximity", "p"), ("surface_breach", "S"), ("alpha_out_of_range", "a"),
                  ("tmv_broached", "b")]


def flags(validity: int) -> str:
    """The letters of the flags raised in `validity`, '-' for none."""
    return "".join(c for i, (_, c) in enumerate(VALIDITY_FLAGS) if validity >> i & 1) or "-"


def metrics(s, eta0, y0, delta_max, delta_rate_max, validity) -> dict:
    """The figures of one run (see the module's doc); angles in degrees."""
    t = s["t"]
    d_eta = s["eta"] - eta0
    d_depth = -(s["y_u"] - y0)
    rate = np.diff(s["delta"]) / STEP
    surf = np.nonzero(s["y_u"] >= 0.0)[0]
    return dict(
        peak_deta_deg=float(np.max(np.abs(d_eta)) / DEG),
        peak_ddepth_m=float(np.max(np.abs(d_depth))),
        settle_eta_s=settling_time(t, d_eta, 0.1 * DEG, FIRE),
        settle_depth_s=settling_time(t, d_depth, 0.1, FIRE),
        peak_delta_deg=float(np.max(np.abs(s["delta"])) / DEG),
        peak_delta_cmd_deg=float(np.max(np.abs(s["delta_cmd"])) / DEG),
        delta_max_deg=delta_max / DEG,
        delta_rate_max_deg_s=delta_rate_max / DEG,
        time_saturated_s=float(np.sum(s["saturated"][1:]) * STEP),
        rms_delta_rate_deg_s=float(np.sqrt(np.mean(rate ** 2)) / DEG),
        peak_q_kg_s=float(np.max(np.abs(s["q_ballast"]))),
        rise_m=float(np.max(s["y_u"] - y0)),
        t_surface_s=float(t[surf[0]]) if len(surf) else math.nan,
        alpha_peak_deg=float(np.max(np.abs(s["alpha"])) / DEG),
        validity=validity,
    )


@dataclass
class LinearModel:
    """x_{k+1} − x*_{k+1} = Φ (x_k − x*_k) + Γ (u_k − u*): the one-step map of the FMU about
    the nominal run x*_k from a saved FMU state with the inputs u* held (states
    `LIN_STATES`, inputs `LIN_INPUTS`, step `STEP`)."""
    phi: np.ndarray
    gamma: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    fit_residual: float

    def response(self, du: np.ndarray) -> np.ndarray:
        """Deviations Δx_k, k = 0..len(du), for the input deviations du[k] from Δx_0 = 0."""
        dx = [np.zeros(len(self.x0))]
        for u in du:
            dx.append(self.phi @ dx[-1] + self.gamma @ u)
        return np.array(dx)


def _run_inputs(plant: Plant, t0: float, inputs: np.ndarray) -> np.ndarray:
    """States at t0 + k STEP, k = 0..len(inputs), with inputs[k] held over step k."""
    xs = [plant.get(*LIN_STATES)]
    for k, u in enumerate(inputs):
        plant.set(**dict(zip(LIN_INPUTS, u)))
        plant.fmu.doStep(currentCommunicationPoint=t0 + k * STEP, communicationStepSize=STEP)
        xs.append(plant.get(*LIN_STATES))
    return np.array(xs)


def identify(plant: Plant, t0: float, u0, n_steps: int = 300, runs: int = 4,
             amplitude=(20.0, 2.0), seed: int = 1) -> LinearModel:
    """Least squares on small random excitations restarted from one saved FMU state.

    From the state at t0 (fmi2GetFMUstate) the nominal run holds u0; each excitation run
    (fmi2SetFMUstate back to t0) holds u0 + a random ±`amplitude` input, changed every
    0.1 s. With D = [Δx_k; Δu_k] over all runs and steps, [Φ Γ] = ΔX_{k+1} D⁺, the
    least-squares fit; `fit_residual` is its relative residual."""
    u0 = np.asarray(u0, dtype=float)
    rng = np.random.default_rng(seed)
    state = plant.fmu.getFMUstate()
    try:
        nominal = _run_inputs(plant, t0, np.tile(u0, (n_steps, 1)))
        lhs, rhs = [], []
        hold = int(round(0.1 / STEP))
        for _ in range(runs):
            plant.fmu.setFMUstate(state)
            levels = rng.choice([-1.0, 1.0], size=(n_steps // hold + 1, len(u0))) * np.asarray(amplitude)
            du = np.repeat(levels, hold, axis=0)[:n_steps]
            dx = _run_inputs(plant, t0, u0 + du) - nominal
            lhs.append(dx[1:])
            rhs.append(np.hstack([dx[:-1], du]))
        plant.fmu.setFMUstate(state)
    finally:
        plant.fmu.freeFMUstate(state)
    a, b = np.vstack(rhs), np.vstack(lhs)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    resid = float(np.linalg.norm(a @ sol - b) / np.linalg.norm(b))
    n = len(LIN_STATES)
    return LinearModel(phi=sol[:n].T, gamma=sol[n:].T, x0=nominal[0], u0=u0, fit_residual=resid)


def step_check(plant: Plant, model: LinearModel, t0: float, du, seconds: float = 2.0) -> np.ndarray:
    """Per state, the largest |FMU − linear| deviation over `seconds` of a step `du` in the
    inputs from the saved state at t0, relative to the largest |FMU deviation|."""
    n = int(round(seconds / STEP))
    state = plant.fmu.getFMUstate()
    try:
        nominal = _run_inputs(plant, t0, np.tile(model.u0, (n, 1)))
        plant.fmu.setFMUstate(state)
        stepped = _run_inputs(plant, t0, np.tile(model.u0 + np.asarray(du), (n, 1)))
        plant.fmu.setFMUstate(state)
    finally:
        plant.fmu.freeFMUstate(state)
    fmu = stepped - nominal
    lin = model.response(np.tile(np.asarray(du, dtype=float), (n, 1)))
    return np.max(np.abs(fmu - lin), axis=0) / np.max(np.abs(fmu), axis=0)


# The LQR's states: pitch rate and pitch, with the integral of the pitch error and the
# actuator appended (`Lqr`). Depth is left to the tank loop: an LQR that also feeds back
# vy_u and y_u (tried) leans on the pitch-heave coupling of the linear model, which at the
# separation's large angles of attack no longer holds, and loses the pitch.
LQR_STATES = ["etad", "eta"]
# Bryson's rule: the largest acceptable excursion of each state (rad/s, rad; the
# integral in rad s). A tighter pitch (0.5°, tried) settles faster at 10 and 20 m but
# loses the pitch at 30 m, where the actuator's rate limit binds for seconds.
LQR_MAX_EXCURSION = dict(etad=0.5 * DEG, eta=1.0 * DEG, integral=2.0 * DEG)
T_IDENTIFY_POST = 20.0  # s after the fire: the post-separation model is identified here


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
    holds while the actuator is saturated."""
    k_pre: np.ndarray
    k_post: np.ndarray
    x_ref: np.ndarray
    models: dict
    # u*_M − M_trim of each model: the moment the model was identified about, from the
    # trim the Autopilot adds (0 before the separation).
    m_offset_post: float = 0.0
    integral: float = 0.0

    def reset(self):
        self.integral = 0.0

    def deflection(self, cs: "CoSim", phase: int) -> float:
        x = np.array(cs.plant.get(*LQR_STATES))
        k = self.k_post if phase == 2 else self.k_pre
        offset = self.m_offset_post if phase == 2 else 0.0
        k_delta, delta_prev = cs.ap.get("k_delta", "delta")
        dx = x - self.x_ref
        # the actuator state as the model has it: M_{k−1} − u*_M = k_δ δ_{k−1} − offset
        z = np.append(dx, [self.integral, k_delta * delta_prev - offset])
        # Anti-windup: the integral holds while the actuator was at a limit.
        if not cs.ap.fmu.getBoolean([cs.ap.vr["saturated"]])[0]:
            self.integral += STEP * dx[LQR_STATES.index("eta")]
        if k_delta == 0.0:
            return 0.0
        delta = delta_prev - float(k @ z) / k_delta  # δ_k = (M_{k−1} + u_k − M_trim) / k_δ
        # The actuator clamps at ±delta_max; ±90° keeps eta_cmd in its range and lets the
        # Autopilot's delta_cmd report what the LQR asked for.
        return min(max(delta, -math.pi / 2), math.pi / 2)


def _augmented(model: LinearModel, states=None) -> tuple[np.ndarray, np.ndarray]:
    """The LQR's design model (`Lqr`): z = [x over `states` (LQR_STATES); I; M_{k−1}],
    u = ΔM."""
    idx = [LIN_STATES.index(n) for n in (states or LQR_STATES)]
    n = len(idx)
    phi = np.zeros((n + 2, n + 2))
    phi[:n, :n] = model.phi[np.ix_(idx, idx)]
    phi[n, [LIN_STATES[i] for i in idx].index("eta")] = STEP
    phi[n, n] = 1.0
    phi[:n, n + 1] = model.gamma[idx, 0]
    phi[n + 1, n + 1] = 1.0
    gamma = np.zeros((n + 2, 1))
    gamma[:n, 0] = model.gamma[idx, 0]
    gamma[n + 1, 0] = 1.0
    return phi, gamma


def _dlqr(model: LinearModel, k_delta: float, delta_max: float, rate_max: float) -> np.ndarray:
    """Bryson's weights: 1/x_max² on the states and the integral, 1/(k_δ δ_max)² on the
    moment and 1/(k_δ δ̇_max T)² on its increment per step."""
    import control
    phi, gamma = _augmented(model)
    weights = [LQR_MAX_EXCURSION[nm] for nm in LQR_STATES] + [LQR_MAX_EXCURSION["integral"], k_delta * delta_max]
    q = np.diag([1.0 / w ** 2 for w in weights])
    r = np.array([[1.0 / (k_delta * rate_max * STEP) ** 2]])
    k, _, _ = control.dlqr(phi, gamma, q, r)
    return np.asarray(k).ravel()


# Small steps of the step checks: elevator moment N m, thrust N.
CHECK_STEPS = dict(elevator=(10.0, 0.0), thrust=(0.0, 1.0))


def identify_both(k_m: int = 5, depth: float = 10.0, check: bool = False) -> dict:
    """The linear models about the trim (before the fire) and T_IDENTIFY_POST s after the
    fire, where the cascaded autopilot with the tank has brought the UUV (the tank's flow
    then held at 0), with the Autopilot's authority k_δ at each, its limits, and with
    `check` the step checks (`step_check`, CHECK_STEPS) of both models."""
    ref = Case(k_m=k_m, depth=depth, tank=True, controller=CONTROLLERS[3], recovery=T_IDENTIFY_POST)
    cs = CoSim(ref)
    out = {}
    try:
        p = cs.plant
        out["delta_max"], out["rate_max"] = cs.ap.get("delta_max", "delta_rate_max")
        out["eta0"], out["y0"], out["M_trim"] = cs.eta0, cs.y0, cs.M_trim
        for phase in ("pre", "post"):
            if phase == "post":
                while cs.t < FIRE + T_IDENTIFY_POST - 1e-9:
                    cs.step()
                cs.ap.set(vx_u=p.get("vx_u")[0], vy_u=p.get("vy_u")[0])
                p.set(q_ballast=0.0)
            u0 = [cs.M_trim if phase == "pre" else cs.ap.get("M_elev")[0], cs.T]
            out[phase] = identify(p, cs.t, u0)
            out[f"k_delta_{phase}"] = cs.ap.get("k_delta")[0]
            if check:
                out[f"check_{phase}"] = {name: step_check(p, out[phase], cs.t, du)
                                         for name, du in CHECK_STEPS.items()}
    finally:
        cs.close()
    return out


def design_lqr(k_m: int = 5, depth: float = 10.0, models: dict | None = None) -> Lqr:
    """Both LQR gains, on the models of `identify_both` (identified here unless given)."""
    m = models or identify_both(k_m, depth)
    trim = dict(vx_u=0.0, vy_u=0.0, etad=0.0, eta=m["eta0"], y_u=m["y0"])
    return Lqr(k_pre=_dlqr(m["pre"], m["k_delta_pre"], m["delta_max"], m["rate_max"]),
               k_post=_dlqr(m["post"], m["k_delta_post"], m["delta_max"], m["rate_max"]),
               x_ref=np.array([trim[n] for n in LQR_STATES]), models=m,
               m_offset_post=float(m["post"].u0[0] - m["M_trim"]))


# The identified states the LQR's loop is closed on in `closed_loop_eigenvalues`: all
# but y_u, which no loop here feeds back (its eigenvalue stays at 1).
CLOSED_LOOP_STATES = ["vx_u", "vy_u", "etad", "eta"]


def closed_loop_eigenvalues(model: LinearModel, k: np.ndarray) -> np.ndarray:
    """Eigenvalues of the LQR's loop closed on the identified model (vx_u, vy_u, η̇, η, with
    the integral and the actuator), not on its reduced design model: the gain acts on
    LQR_STATES and gives vx_u, vy_u nothing."""
    phi, gamma = _augmented(model, CLOSED_LOOP_STATES)
    full = np.zeros(phi.shape[0])
    for j, name in enumerate(LQR_STATES):
        full[CLOSED_LOOP_STATES.index(name)] = k[j]
    full[-2:] = k[-2:]
    return np.linalg.eigvals(phi - gamma @ full[None, :])


TABLE = [  # (metric, header, format)
    ("peak_deta_deg", "peak|Δη|°", "{:9.3f}"),
    ("peak_ddepth_m", "peak|Δd| m", "{:10.3f}"),
    ("settle_eta_s", "t±0.1° s", "{:8.2f}"),
    ("settle_depth_s", "t±0.1m s", "{:8.2f}"),
    ("peak_delta_deg", "peak δ°", "{:7.2f}"),
    ("peak_delta_cmd_deg", "asked δ°", "{:8.1f}"),
    ("time_saturated_s", "t_sat s", "{:7.2f}"),
    ("rms_delta_rate_deg_s", "rms δ̇°/s", "{:8.2f}"),
    ("peak_q_kg_s", "peak q kg/s", "{:11.0f}"),
    ("rise_m", "rise m", "{:8.2f}"),
    ("t_surface_s", "t_surf s", "{:8.2f}"),
    ("alpha_peak_deg", "peak|α|°", "{:8.1f}"),
    ("validity", "flags", "{}"),
]


def format_table(results: list[Result], controller: Controller) -> str:
    rows = [r for r in results if r.case.controller == controller]
    head = f"{'k_m':>4} {'depth':>5} {'tank':>4}  " + " ".join(h for _, h, _ in TABLE)
    lines = [f"{controller.name}", head]
    for r in rows:
        c = r.case
        cells = [(flags(r.metrics[m]) if m == "validity" else f.format(r.metrics[m])).rjust(len(h))
                 for m, h, f in TABLE]
        lines.append(f"{c.k_m:>4} {c.depth:>5.0f} {'yes' if c.tank else 'no':>4}  " + " ".join(cells))
    return "\n".join(lines)


# The paper's cases: the mass ratios at 10 m and the depths at k_m = 5.
PAPER_CASES = [(5, 10.0), (5, 20.0), (5, 30.0), (50, 10.0), (300, 10.0)]


def run_study(cases=PAPER_CASES, recovery=60.0, controllers=CONTROLLERS, tanks=(True, False)) -> list[Result]:
    """Every controller and tank setting for each (k_m, depth) of `cases`; the LQR is
    designed per case (with the tank, see `design_lqr`)."""
    results = []
    for k_m, depth in cases:
        lqr = design_lqr(k_m, depth) if any(c.kind == "lqr" for c in controllers) else None
        for c in controllers:
            for tank in tanks:
                case = Case(k_m=k_m, depth=depth, tank=tank, controller=c, recovery=recovery)
                results.append(simulate(case, lqr=lqr if c.kind == "lqr" else None))
    return results


def write_outputs(results: list[Result], out: str) -> list[str]:
    """metrics.csv (one row per run), trajectories of the k_m = 5, 10 m runs with the tank
    (CSV) and a figure of them (PNG). Returns the paths written."""
    os.makedirs(out, exist_ok=True)
    paths = []
    keys = list(results[0].metrics)
    path = os.path.join(out, "metrics.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["controller", "k_m", "depth_m", "tank", *keys])
        for r in results:
            w.writerow([r.case.controller.name, r.case.k_m, r.case.depth, int(r.case.tank),
                        *[r.metrics[k] for k in keys]])
    paths.append(path)
    ref = [r for r in results if r.case.k_m == 5 and r.case.depth == 10.0 and r.case.tank]
    if not ref:
        return paths
    path = os.path.join(out, "trajectories_km5_10m.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        names = list(ref[0].series)
        w.writerow(["controller", *names])
        for r in ref:
            for row in zip(*(r.series[n] for n in names)):
                w.writerow([r.case.controller.name, *row])
    paths.append(path)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for r in ref:
        s = r.series
        if r.case.controller.kind == "open":
            continue  # tumbles: its pitch leaves the axes
        ax[0].plot(s["t"], np.degrees(s["eta"]), label=r.case.controller.name)
        ax[1].plot(s["t"], -s["y_u"])
        ax[2].plot(s["t"], np.degrees(s["delta"]))
        ax[3].plot(s["t"], s["m_ballast"])
    ax[0].set_ylabel("η [deg]")
    ax[0].legend(fontsize=8, ncol=2)
    ax[1].set_ylabel("depth [m]")
    ax[2].set_ylabel("δ [deg]")
    ax[3].set_ylabel("tank water [kg]")
    ax[3].set_xlabel("t [s]")
    ax[0].set_title("k_m = 5, 10 m, with the compensating tank")
    fig.tight_layout()
    path = os.path.join(out, "control_km5_10m.png")
    fig.savefig(path, dpi=100)
    paths.append(path)
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "control"))
    ap.add_argument("--recovery", type=float, default=60.0, help="s simulated after the fire")
    ap.add_argument("--quick", action="store_true", help="k_m = 5, 10 m only")
    args = ap.parse_args(argv)
    kw = dict(cases=[(5, 10.0)]) if args.quick else {}
    results = run_study(recovery=args.recovery, **kw)
    for c in CONTROLLERS:
        print(format_table(results, c))
        print()
    ref = {(r.case.controller.name, r.case.tank): r for r in results if r.case.k_m == 5 and r.case.depth == 10.0}
    for base in ("pitch PID", "cascade", "LQR"):
        a, b = ref[(base, True)].metrics["peak_deta_deg"], ref[(base + " + ff", True)].metrics["peak_deta_deg"]
        print(f"ejection feedforward, {base}: peak |Δη| {a:.4f}° → {b:.4f}° ({100 * (b - a) / a:+.2f} %)")
    print("flags (the plant's validity_ever): " + ", ".join(f"{c} {n}" for n, c in VALIDITY_FLAGS))
    for i, (name, _) in enumerate(VALIDITY_FLAGS):
        n = sum(r.metrics["validity"] >> i & 1 for r in results)
        print(f"  runs that raised {name}: {n} of {len(results)}")
    for path in write_outputs(results, args.out):
        print(f"wrote {path}")
    return results


if __name__ == "__main__":
    main()

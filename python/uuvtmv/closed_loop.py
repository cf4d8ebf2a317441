"""The control study's closed loop: the plant, the Autopilot and the Launcher FMUs on the
co-simulation master (`cosim.Master`), for several controllers, mass ratios, depths, with
and without the compensating tank; its runs, their figures, and the LQR designed on models
identified from the FMU.

Controllers (`CONTROLLERS`): open loop (trim inputs held), pitch hold (PID), cascaded
depth + pitch (PID), each with and without the ejection feedforward, and a discrete LQR
(`lqr.Lqr`) designed with python-control's `dlqr` on a linear model identified from the
FMU itself (`identification.identify`). With the tank, the Autopilot's tank loop floods
the TMV's mass once the launcher fires and then holds depth with the tank; without it the
plant's tank stays empty. The master is Gauss-Seidel on the Autopilot's sample grid in the
order Autopilot, plant, Launcher: read the plant at t_k, sample the Autopilot at t_k,
apply its outputs and the launcher's force to the plant over [t_k, t_k+1).

Reported per run (`metrics`): peak |Δη| and |Δdepth| from the trim, settling times
to ±0.1° and ±0.1 m (the last time outside the band, from the fire time), peak
deflection, time in saturation, RMS deflection rate, peak tank flow, the time the UUV
reaches the surface if it does, and the plant's validity flags (`validity_ever`, its
sticky bitmask; docs/physics.md "Validity envelope").
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import lqr as lqr_design
from .cosim import Connection, Event, FloatGrid, Master
from .driver import DEFAULT_FMU, FIRE_TIME, MASS_CASES, SCENARIO, Plant, Plant3, case_params, fmi3_path
from .identification import LIN_STATES, identify, step_check  # noqa: F401 (LIN_STATES: the tests read it here)
from .lqr import Lqr
from .metrics import flags, settling_time  # noqa: F401 (flags: the tests read it here)

FMU_DIR = os.path.dirname(DEFAULT_FMU)
AUTOPILOT_FMU = os.path.join(FMU_DIR, "Autopilot.fmu")
LAUNCHER_FMU = os.path.join(FMU_DIR, "Launcher.fmu")

DEG = math.pi / 180.0
STEP = 0.01  # s: the Autopilot's sample period and the communication step

# Tank settings of the study. The tank's water sits where the stowed TMV's centre of mass
# was (`tank_position`), so the water replaces the TMV's weight at the same place.
TANK_Q_MAX = 1000.0  # kg/s, assumed: flooding of the order of the tube volume per second

# Autopilot gains (rad of deflection per rad, per rad s, per rad/s; depth loop rad/m,
# rad s/m; tank loop kg of water wanted per m, per m s, per m/s). Tuned on the k_m = 5,
# 10 m case (docs/control-study.md).
PID_GAINS = dict(
    kp_pitch_pre=3.0,
    ki_pitch_pre=0.3,
    kd_pitch_pre=6.0,
    kp_pitch_post=9.0,
    ki_pitch_post=0.9,
    kd_pitch_post=23.0,
    td_filter=0.05,
)
DEPTH_GAINS = dict(kp_depth=0.02, kd_depth=0.1, pitch_cmd_max=5.0 * DEG)
TANK_GAINS = dict(kp_tank=183.0, ki_tank=15.0, kd_tank=585.0, tank_time_constant=0.5)

T_IDENTIFY_POST = 20.0  # s after the fire: the post-separation model is identified here
# Small steps of the step checks: elevator moment N m, thrust N.
CHECK_STEPS = dict(elevator=(10.0, 0.0), thrust=(0.0, 1.0))


@dataclass(frozen=True)
class Controller:
    """One controller of the study: `kind` is "open", "pid", "cascade" or "lqr"."""

    name: str
    kind: str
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


def start_values(md_path_or_plant: Plant | str, params: dict | None = None) -> dict:
    """The plant's Real parameter values before initialization: `params` over the model
    description's start values (`md_path_or_plant`: a Plant or a modelDescription path)."""
    if isinstance(md_path_or_plant, Plant):
        variables = md_path_or_plant.md.modelVariables
    else:
        from fmpy import read_model_description

        variables = read_model_description(md_path_or_plant).modelVariables
    real = ("Real", "Float64")  # FMI 2.0, FMI 3.0
    values = {v.name: float(v.start) for v in variables if v.type in real and v.start is not None}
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
    """A scenario: mass case, depth, tank, controller, the time simulated after the fire
    (`recovery`, s) and the tank's flow limit (`q_max`, kg/s)."""

    k_m: int = 5
    depth: float = 10.0
    tank: bool = True
    controller: Controller = CONTROLLERS[3]
    recovery: float = 60.0
    q_max: float = TANK_Q_MAX


@dataclass
class Result:
    """One run: its case, the series at every communication point, and its figures."""

    case: Case
    series: dict
    metrics: dict = field(default_factory=dict)


# Plant outputs the Autopilot reads, by the same name on both sides.
PLANT_TO_AUTOPILOT = ["eta", "etad", "y_u", "vx_u", "vy_u", "phase", "m_ballast"]


class CoSim:
    """The plant, the Autopilot and the Launcher of one `Case` on the master (Gauss-Seidel,
    order Autopilot, plant, Launcher; grid k `step`, the Autopilot sampling at `step`).
    `lqr` commands the deflection through the Autopilot (as its actuator) when the
    controller is the LQR.

    `fmi=3` runs the FMI 3.0 archives of the same FMUs (target/fmu/fmi3/); with
    `event_mode` all three are made with Event Mode and the plant with early return, so
    the master stops at the plant's events (the tube exit) and the Autopilot switches to
    its post-separation gains there (`cosim.Master`'s events, `sampled.rs`'s event
    sample), not at the next sample."""

    def __init__(
        self,
        case: Case,
        lqr: Lqr | None = None,
        fmu: str = DEFAULT_FMU,
        autopilot: str = AUTOPILOT_FMU,
        launcher: str = LAUNCHER_FMU,
        start_params: dict | None = None,
        step: float = STEP,
        fmi: int = 2,
        event_mode: bool = False,
        on_event: Callable[[Master, Event], None] | None = None,
    ):
        self.case = case
        self.step_size = step
        c = case.controller
        if fmi not in (2, 3) or (event_mode and fmi != 3):
            raise ValueError(f"fmi={fmi}, event_mode={event_mode}: FMI 2 or 3, event mode with FMI 3 only")

        def make(path: str, name: str, early: bool = False) -> Plant:
            if fmi == 2:
                return Plant(path, name)
            return Plant3(fmi3_path(path), name, event_mode=event_mode, early_return=early)

        self.plant = make(fmu, "uuv", early=True)
        params = case_params(case.k_m, case.depth)
        params.update(start_params or {})
        values = start_values(self.plant, params)
        tx, ty = tank_position(values)
        params = dict(tank_x=tx, tank_y=ty, q_max=case.q_max, **params)
        self.plant.initialize(**params)
        self.T, self.M_trim, self.eta0, self.y0 = self.plant.get("T_trim", "M_elev_trim", "eta0", "y_u")
        self.arm = ejection_moment_arm(values)
        self.launcher = make(launcher, "launcher")
        f = MASS_CASES[case.k_m]["f"]
        self.launcher.initialize(pulse_force=f, pulse_duration=SCENARIO["pulse_duration_s"], fire_time=FIRE_TIME)
        self.ap = make(autopilot, "autopilot")
        ap = dict(sample_period=step, q_max=case.q_max)
        if c.kind in ("pid", "cascade"):
            ap.update(PID_GAINS)
        if c.kind == "cascade":
            ap.update(DEPTH_GAINS, depth_loop_enabled=True)
        if c.kind == "lqr":
            # The Autopilot as the actuator alone: with kp = 1 and eta_cmd = η + δ_c its
            # pitch error is the commanded deflection δ_c, which it rate- and
            # position-limits and turns into M_elev.
            ap.update(
                kp_pitch_pre=1.0,
                ki_pitch_pre=0.0,
                kd_pitch_pre=0.0,
                kp_pitch_post=1.0,
                ki_pitch_post=0.0,
                kd_pitch_post=0.0,
            )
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
        conns = [Connection("plant", n, "autopilot", n) for n in PLANT_TO_AUTOPILOT]
        conns += [
            Connection("launcher", "f_sep", "autopilot", "f_sep"),
            Connection("launcher", "f_sep", "plant", "f_sep"),
            Connection("autopilot", "q_ballast", "plant", "q_ballast"),
        ]
        if c.kind != "open":  # the open loop holds M_elev at the trim set above
            conns.append(Connection("autopilot", "M_elev", "plant", "M_elev"))
        self.lqr = lqr
        hooks = {}
        if lqr is not None:
            lqr.reset()
            hooks["autopilot"] = self._lqr_command
        self.master = Master(
            {"autopilot": self.ap, "plant": self.plant, "launcher": self.launcher},
            conns,
            FloatGrid(step),
            order=["autopilot", "plant", "launcher"],
            before_step=hooks,
            events=event_mode,
            on_event=on_event,
        )

    def _lqr_command(self, master: Master) -> None:
        """The LQR's deflection δ_c through the Autopilot: eta_cmd = η + δ_c."""
        assert self.lqr is not None
        eta = self.plant.get("eta")[0]
        self.ap.set(eta_cmd=eta + self.lqr.deflection(self, self.plant.phase()))

    @property
    def t(self) -> float:
        """The current communication point, s."""
        return self.master.t

    @property
    def k(self) -> int:
        """The index of the current communication point."""
        return self.master.k

    def step(self) -> None:
        """One communication step [t_k, t_k+1) (Gauss-Seidel: launcher output at t_k,
        the Autopilot sampled at t_k, then the plant)."""
        self.master.step()

    def close(self) -> None:
        """Free the three FMU instances."""
        self.master.close()


SERIES = ["eta", "etad", "y_u", "vx_u", "vy_u", "alpha", "m_ballast", "q_ballast_eff"]
AUTOPILOT_SERIES = ["delta", "delta_cmd", "q_ballast", "k_delta"]


def simulate(case: Case, lqr: Lqr | None = None, **kw: Any) -> Result:
    """Run one case from t = 0 to the fire time + `case.recovery`; the series hold the
    plant's and the Autopilot's outputs at every communication point (the deflection is
    zero for the open loop, which does not use the elevator). `kw` go to `CoSim` (the
    step, FMI 3.0, event mode); the events the master stopped at are in
    `metrics["events"]` as (t, component)."""
    cs = CoSim(case, lqr=lqr, **kw)
    step = cs.step_size
    n = int(round((FIRE_TIME + case.recovery) / step))
    rows = []
    try:
        for k in range(n + 1):
            if k:
                cs.step()
            ap = cs.ap.get(*AUTOPILOT_SERIES)
            sat = bool(cs.ap.value("saturated"))
            if case.controller.kind == "open":  # the elevator is not used
                ap[AUTOPILOT_SERIES.index("delta")] = ap[AUTOPILOT_SERIES.index("delta_cmd")] = 0.0
                sat = False
            rows.append([cs.t, *cs.plant.get(*SERIES), cs.plant.phase(), *ap, float(sat)])
        validity = int(cs.plant.value("validity_ever"))
        arr = np.array(rows)
        names = ["t", *SERIES, "phase", *AUTOPILOT_SERIES, "saturated"]
        series = {nm: arr[:, i] for i, nm in enumerate(names)}
        res = Result(case, series)
        delta_max, rate_max = cs.ap.get("delta_max", "delta_rate_max")
        res.metrics = metrics(series, cs.eta0, cs.y0, delta_max, rate_max, validity, step)
        res.metrics["t_exit"] = cs.plant.get("t_exit")[0]
        res.metrics["events"] = [(e.t, e.component) for e in cs.master.events_seen]
        return res
    finally:
        cs.close()


def metrics(
    s: dict, eta0: float, y0: float, delta_max: float, delta_rate_max: float, validity: int, step: float = STEP
) -> dict:
    """The figures of one run on the grid k `step` (see the module's doc); angles in degrees."""
    t = s["t"]
    d_eta = s["eta"] - eta0
    d_depth = -(s["y_u"] - y0)
    rate = np.diff(s["delta"]) / step
    surf = np.nonzero(s["y_u"] >= 0.0)[0]
    return dict(
        peak_deta_deg=float(np.max(np.abs(d_eta)) / DEG),
        peak_ddepth_m=float(np.max(np.abs(d_depth))),
        settle_eta_s=settling_time(t, d_eta, 0.1 * DEG, FIRE_TIME),
        settle_depth_s=settling_time(t, d_depth, 0.1, FIRE_TIME),
        peak_delta_deg=float(np.max(np.abs(s["delta"])) / DEG),
        peak_delta_cmd_deg=float(np.max(np.abs(s["delta_cmd"])) / DEG),
        delta_max_deg=delta_max / DEG,
        delta_rate_max_deg_s=delta_rate_max / DEG,
        time_saturated_s=float(np.sum(s["saturated"][1:]) * step),
        rms_delta_rate_deg_s=float(np.sqrt(np.mean(rate**2)) / DEG),
        peak_q_kg_s=float(np.max(np.abs(s["q_ballast"]))),
        rise_m=float(np.max(s["y_u"] - y0)),
        t_surface_s=float(t[surf[0]]) if len(surf) else math.nan,
        alpha_peak_deg=float(np.max(np.abs(s["alpha"])) / DEG),
        validity=validity,
    )


def identify_both(k_m: int = 5, depth: float = 10.0, check: bool = False) -> dict:
    """The linear models about the trim (before the fire) and T_IDENTIFY_POST s after the
    fire, where the cascaded autopilot with the tank has brought the UUV (the tank's flow
    then held at 0), with the Autopilot's authority k_δ at each, its limits, and with
    `check` the step checks (`identification.step_check`, CHECK_STEPS) of both models."""
    ref = Case(k_m=k_m, depth=depth, tank=True, controller=CONTROLLERS[3], recovery=T_IDENTIFY_POST)
    cs = CoSim(ref)
    out: dict = {}
    try:
        p = cs.plant
        out["delta_max"], out["rate_max"] = cs.ap.get("delta_max", "delta_rate_max")
        out["eta0"], out["y0"], out["M_trim"] = cs.eta0, cs.y0, cs.M_trim
        for phase in ("pre", "post"):
            if phase == "post":
                while cs.t < FIRE_TIME + T_IDENTIFY_POST - 1e-9:
                    cs.step()
                cs.ap.set(vx_u=p.get("vx_u")[0], vy_u=p.get("vy_u")[0])
                p.set(q_ballast=0.0)
            u0 = [cs.M_trim if phase == "pre" else cs.ap.get("M_elev")[0], cs.T]
            out[phase] = identify(p, cs.t, u0, STEP)
            out[f"k_delta_{phase}"] = cs.ap.get("k_delta")[0]
            if check:
                out[f"check_{phase}"] = {name: step_check(p, out[phase], cs.t, du) for name, du in CHECK_STEPS.items()}
    finally:
        cs.close()
    return out


def design_lqr(k_m: int = 5, depth: float = 10.0, models: dict | None = None) -> Lqr:
    """Both LQR gains, on the models of `identify_both` (identified here unless given)."""
    return lqr_design.design(models or identify_both(k_m, depth))


# The paper's cases: the mass ratios at 10 m and the depths at k_m = 5.
PAPER_CASES = [(5, 10.0), (5, 20.0), (5, 30.0), (50, 10.0), (300, 10.0)]


def run_study(
    cases: Iterable[tuple[int, float]] = PAPER_CASES,
    recovery: float = 60.0,
    controllers: Sequence[Controller] = CONTROLLERS,
    tanks: Sequence[bool] = (True, False),
) -> list[Result]:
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

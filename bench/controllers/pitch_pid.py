"""A pitch PID controller as a user would bring it: written with pythonfmu, with its own
port names and its angles in degrees, knowing nothing of this project's FMUs; a
proportional-derivative depth loop on the ballast flow beside it.

    pythonfmu build -f bench/controllers/pitch_pid.py --dest target/fmu    # -> PitchPid.fmu

    e = pitch_deg − pitch_ref_deg                                  (deg)
    moment_Nm = moment_trim_Nm − kp e − ki ∫e dt − kd pitch_rate_dps, clamped to ±moment_max_Nm
    flow_kg_s = kq (depth_ref_m − depth_m) − kqd depth_rate_m_s,    clamped to ±flow_max_kg_s

sampled at every communication point (the integral by the forward Euler rule, held while
the moment is at its clamp).
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class PitchPid(Fmi2Slave):
    """Pitch hold on the elevator moment (see the module's doc)."""

    author = "uuvtmv bench example"
    description = "Pitch PID: degrees in, elevator moment out"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.kp = 700.0  # N m / deg
        self.ki = 70.0  # N m / (deg s)
        self.kd = 1050.0  # N m / (deg/s)
        self.moment_max_Nm = 5000.0
        self.kq = 500.0  # kg/s per m of depth error (+ floods)
        self.kqd = 3000.0  # kg/s per m/s of depth rate
        self.flow_max_kg_s = 1000.0
        self.depth_m = 0.0
        self.depth_rate_m_s = 0.0
        self.depth_ref_m = 0.0
        self.flow_kg_s = 0.0
        self.pitch_deg = 0.0
        self.pitch_rate_dps = 0.0
        self.pitch_ref_deg = 0.0
        self.moment_trim_Nm = 0.0
        self.moment_Nm = 0.0
        self.integral = 0.0
        for name in ("kp", "ki", "kd", "moment_max_Nm", "kq", "kqd", "flow_max_kg_s"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        for name in (
            "pitch_deg",
            "pitch_rate_dps",
            "pitch_ref_deg",
            "moment_trim_Nm",
            "depth_m",
            "depth_rate_m_s",
            "depth_ref_m",
        ):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("moment_Nm", "flow_kg_s"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        """One sample: the PID law on the inputs, the output held over the step."""
        e = self.pitch_deg - self.pitch_ref_deg
        m = self.moment_trim_Nm - self.kp * e - self.ki * self.integral - self.kd * self.pitch_rate_dps
        clamped = max(-self.moment_max_Nm, min(self.moment_max_Nm, m))
        if clamped == m:
            self.integral += e * step_size
        self.moment_Nm = clamped
        q = self.kq * (self.depth_ref_m - self.depth_m) - self.kqd * self.depth_rate_m_s
        self.flow_kg_s = max(-self.flow_max_kg_s, min(self.flow_max_kg_s, q))
        return True

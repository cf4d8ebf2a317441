//! The sampled pitch/depth controller and its elevator actuator, free of FFI.
//!
//! At each sample (inputs held since the last communication point, period T):
//!
//! ```text
//! depth error  e_d = depth_cmd − depth,   depth = −y_u,   ė_d = vy_u
//! depth loop   θ_c = eta_cmd + clamp(−kp_depth e_d − kd_depth ė_d, ±pitch_cmd_max)
//!              (θ_c = eta_cmd when depth_loop_enabled is false)
//! pitch PID    e = θ_c − η
//!              q_f ← q_f + T/(td_filter + T) (η̇ − q_f)        (derivative on measurement)
//!              δ_c = kp e + ki I − kd q_f + δ_ff
//! feedforward  δ_ff = −ff_moment_arm f_sep / k_δ,   k_δ = ½ ρ U² S_ref l_ref C_Mdelta
//! actuator     δ = clamp(clamp(δ_c, δ_prev ± delta_rate_max T), ±delta_max)
//! anti-windup  I ← I + e T unless saturated and e pushes further into the limit
//! moment       M_elev = M_trim + k_δ δ,   U² = vx_u² + vy_u²
//! tank loop    m_c = m_b0 + m_ff + kp_tank e_d + ki_tank I_d + kd_tank ė_d   (water wanted, kg)
//!              m_b0 = m_ballast at the loop's first sample (bumpless start)
//!              m_ff = tank_ff_mass from the first sample with f_sep > 0 (0 before)
//!              q = clamp((m_c − m_ballast) / tank_time_constant, ±q_max)
//! ```
//!
//! T is the time since the last sample: the sample period for the periodic samples, and
//! the time since the last sample for a sample taken at an event between two of them
//! (FMI 3.0 Event Mode: the gains switch at the tube exit itself; [`crate::sampled`]).
//! The gains kp, ki, kd are `*_pre` while `phase` is 0 or 1 and `*_post` when it is 2.
//! The tank loop runs only with `tank_loop_enabled` (else q = 0). Every parameter,
//! input and output is declared once below, with its unit, range, default and meaning
//! [assumed: the project's choices, documented in docs/autopilot-launcher.md].

// Field names are the FMU variable names, written as the field's symbol (S_ref, C_Mdelta).
#![allow(non_snake_case)]

use records::Range;
use serde::{Deserialize, Serialize};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Bounds of a PID gain: either sign (a negative C_Mdelta needs negative gains).
const GAIN: Range = Range::closed(-1e3, 1e3);
/// Bounds of a tank-loop gain, kg per unit of the depth signal.
const TANK_GAIN: Range = Range::closed(-1e6, 1e6);

records::record! {
    /// Controller and actuator parameters, SI (angles in rad).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Params {
        /// Controller sample period T [assumed].
        sample_period: f64 = 0.01, unit "s", range Range::open_closed(0.0, 10.0);
        /// Pitch P gain before separation (phase 0, 1), rad of deflection per rad of
        /// pitch error [assumed].
        kp_pitch_pre: f64 = 2.0, unit "1", range GAIN;
        /// Pitch I gain before separation, rad per (rad s) [assumed].
        ki_pitch_pre: f64 = 0.5, unit "1/s", range GAIN;
        /// Pitch D gain before separation, rad per (rad/s) [assumed].
        kd_pitch_pre: f64 = 1.0, unit "s", range GAIN;
        /// Pitch P gain after separation (phase 2) [assumed: as before].
        kp_pitch_post: f64 = 2.0, unit "1", range GAIN;
        /// Pitch I gain after separation (phase 2) [assumed: as before].
        ki_pitch_post: f64 = 0.5, unit "1/s", range GAIN;
        /// Pitch D gain after separation (phase 2) [assumed: as before].
        kd_pitch_post: f64 = 1.0, unit "s", range GAIN;
        /// Time constant of the pitch-rate filter of the derivative term [assumed].
        td_filter: f64 = 0.05, unit "s", range Range::closed(0.0, 10.0);
        /// Depth loop P gain: pitch command per m of depth error [assumed].
        kp_depth: f64 = 0.1, unit "rad/m", range Range::closed(-10.0, 10.0);
        /// Limit of the depth loop's pitch correction [assumed: 20 deg].
        pitch_cmd_max: f64 = 20.0 * DEG, unit "rad", display "deg", range Range::closed(0.0, std::f64::consts::FRAC_PI_2);
        /// Depth loop adds its correction to eta_cmd (false: eta_cmd alone).
        depth_loop_enabled: bool = false;
        /// Elevator deflection limit [assumed: 25 deg].
        delta_max: f64 = 25.0 * DEG, unit "rad", display "deg", range Range::open_closed(0.0, std::f64::consts::FRAC_PI_2);
        /// Elevator deflection rate limit [assumed: 10 deg/s].
        delta_rate_max: f64 = 10.0 * DEG, unit "rad/s", display "deg/s", range Range::open_closed(0.0, 1e3);
        /// Water density ρ of the elevator moment [as the plant's rho].
        rho: f64 = 1000.0, unit "kg/m3", range Range::open_closed(0.0, 2e4);
        /// Reference area S of the elevator moment [paper Table 4, as the plant's S_ref].
        S_ref: f64 = 1.7671, unit "m2", range Range::open_closed(0.0, 1e3);
        /// Reference length l of the elevator moment [paper Table 4, as the plant's l_ref].
        l_ref: f64 = 5.0, unit "m", range Range::open_closed(0.0, 1e3);
        /// Elevator pitch-moment coefficient per rad of deflection: M = ½ρU²S l C_Mdelta δ
        /// [assumed].
        C_Mdelta: f64 = 0.5, unit "1/rad", range Range::closed(-10.0, 10.0);
        /// Ejection feedforward: the moment the separation force exerts on the UUV per N
        /// of `f_sep`, nose-up positive (0: off).
        ff_moment_arm: f64 = 0.0, unit "m", range Range::closed(-1e2, 1e2);
        /// Depth loop D gain: pitch command per m/s of depth-error rate [assumed: off].
        kd_depth: f64 = 0.0, unit "s.rad/m", range Range::closed(-1e2, 1e2);
        /// The tank loop commands q_ballast (false: q_ballast = 0).
        tank_loop_enabled: bool = false;
        /// Tank loop P gain: water wanted per m of depth error (+ floods when too shallow).
        kp_tank: f64 = 0.0, unit "kg/m", range TANK_GAIN;
        /// Tank loop I gain: water wanted per m s of integrated depth error.
        ki_tank: f64 = 0.0, unit "kg/(m.s)", range TANK_GAIN;
        /// Tank loop D gain: water wanted per m/s of depth-error rate.
        kd_tank: f64 = 0.0, unit "kg.s/m", range TANK_GAIN;
        /// Time constant from the water wanted to the flow (at least sample_period).
        tank_time_constant: f64 = 0.5, unit "s", range Range::open_closed(0.0, 1e3);
        /// Largest tank flow commanded (set it to the plant's q_max).
        q_max: f64 = 200.0, unit "kg/s", range Range::closed(0.0, 1e6);
        /// Tank feedforward: water wanted once f_sep > 0, e.g. the TMV's mass (0: off).
        tank_ff_mass: f64 = 0.0, unit "kg", range Range::closed(0.0, 1e8);
    }
}

/// Pitch PID gains of one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Proportional gain, rad of deflection per rad of pitch error.
    pub kp: f64,
    /// Integral gain, rad per (rad s).
    pub ki: f64,
    /// Derivative gain, rad per (rad/s).
    pub kd: f64,
}

impl Params {
    /// Check every field against its declared range, then the fields against each
    /// other; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        self.check_fields()
            .map_err(|(name, v, why)| format!("{name} = {v} {why}"))?;
        if self.tank_time_constant < self.sample_period {
            return Err(format!(
                "tank_time_constant = {} s must be >= sample_period = {} s (the sampled inner loop m += T/tau (m_c - m) oscillates for a shorter one)",
                self.tank_time_constant, self.sample_period
            ));
        }
        Ok(())
    }

    /// The pitch gains of a phase: `*_pre` in phases 0 and 1, `*_post` in phase 2.
    pub fn gains(&self, phase: u32) -> Gains {
        if phase == 2 {
            Gains {
                kp: self.kp_pitch_post,
                ki: self.ki_pitch_post,
                kd: self.kd_pitch_post,
            }
        } else {
            Gains {
                kp: self.kp_pitch_pre,
                ki: self.ki_pitch_pre,
                kd: self.kd_pitch_pre,
            }
        }
    }

    /// The elevator moment per rad of deflection at speed² `u2`,
    /// k_δ = ½ ρ U² S_ref l_ref C_Mdelta, N m/rad.
    pub fn moment_per_rad(&self, u2: f64) -> f64 {
        0.5 * self.rho * u2 * self.S_ref * self.l_ref * self.C_Mdelta
    }
}

records::record! {
    /// What the controller reads (held between communication points).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Inputs {
        /// Depth command (depth below the surface, positive down).
        depth_cmd: f64 = 0.0, unit "m", range Range::closed(-1e3, 1.2e4);
        /// Pitch command; with the depth loop on, the pitch (e.g. the trim) its
        /// correction is added to.
        eta_cmd: f64 = 0.0, unit "rad", display "deg", range Range::closed(-std::f64::consts::PI, std::f64::consts::PI);
        /// UUV pitch η (the plant's eta; unwrapped, so any finite angle).
        eta: f64 = 0.0, unit "rad", display "deg", range Range::closed(-1e3, 1e3);
        /// UUV pitch rate η̇ (the plant's etad).
        etad: f64 = 0.0, unit "rad/s", display "deg/s", range Range::closed(-1e3, 1e3);
        /// UUV vertical position in A, up positive (depth = −y_u; the plant's y_u).
        y_u: f64 = 0.0, unit "m", range Range::closed(-1e5, 1e5);
        /// UUV horizontal velocity in A (the plant's vx_u).
        vx_u: f64 = 0.0, unit "m/s", range Range::closed(-1e3, 1e3);
        /// UUV vertical velocity in A, up positive (the depth rate is −vy_u).
        vy_u: f64 = 0.0, unit "m/s", range Range::closed(-1e3, 1e3);
        /// Trim moment feedforward (the plant's M_elev_trim).
        M_trim: f64 = 0.0, unit "N.m", range Range::closed(-1e8, 1e8);
        /// Phase: 0, 1 before separation (gains *_pre), 2 after (gains *_post).
        phase: u32 = 0, range Range::closed(0.0, 2.0);
        /// Separation force from the launcher (ejection and tank feedforwards).
        f_sep: f64 = 0.0, unit "N", range Range::closed(-1e8, 1e8);
        /// Water in the plant's compensating tank (the plant's m_ballast).
        m_ballast: f64 = 0.0, unit "kg", range Range::closed(0.0, 1e8);
    }
}

impl Inputs {
    /// Depth error e_d = depth_cmd − depth, m (positive: too shallow, flood or nose down).
    pub fn depth_error(&self) -> f64 {
        self.depth_cmd + self.y_u
    }

    /// Speed squared U² = vx_u² + vy_u², m²/s².
    pub fn speed2(&self) -> f64 {
        self.vx_u * self.vx_u + self.vy_u * self.vy_u
    }
}

records::record! {
    /// What the controller gives at a sample (held until the next).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Outputs {
        /// Elevator deflection δ (held between samples).
        delta: f64 = 0.0, unit "rad", display "deg";
        /// Deflection the control law asked for at the last sample, before the limits.
        delta_cmd: f64 = 0.0, unit "rad", display "deg";
        /// Deflection or rate limit active at the last sample.
        saturated: bool = false;
        /// Pitch command in effect at the last sample (eta_cmd plus the depth loop's
        /// correction).
        eta_cmd_out: f64 = 0.0, unit "rad", display "deg";
        /// Commanded tank flow, + floods (the plant's q_ballast input).
        q_ballast: f64 = 0.0, unit "kg/s";
        /// Tank command at ±q_max at the last sample with the loop asking for more.
        tank_saturated: bool = false;
    }
}

/// The sampled controller and actuator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Parameters.
    pub params: Params,
    /// Integral of the pitch error, rad s.
    pub integral: f64,
    /// Filtered pitch rate, rad/s.
    pub rate_filtered: f64,
    /// Integral of the depth error (tank loop), m s.
    pub depth_integral: f64,
    /// Whether the launcher has fired (`f_sep` > 0 seen at a sample).
    pub fired: bool,
    /// Water in the tank at the tank loop's first sample, kg: the loop's zero (NaN before).
    pub m_ballast0: f64,
    /// Outputs of the last sample.
    pub out: Outputs,
}

/// Conditional-integration anti-windup: whether to hold the integral of the error `e`
/// because the limited output `out` differs from the command `cmd` and the error,
/// through the integral gain `ki`, would push the command further past it.
fn winds_up(cmd: f64, out: f64, ki: f64, e: f64) -> bool {
    out != cmd && (cmd - out) * ki * e > 0.0
}

impl Controller {
    /// A controller at rest (δ = 0, no flow).
    pub fn new(params: Params) -> Self {
        Self {
            params,
            integral: 0.0,
            rate_filtered: 0.0,
            depth_integral: 0.0,
            fired: false,
            m_ballast0: f64::NAN,
            out: Outputs::default(),
        }
    }

    /// One periodic sample, a sample period T after the last one: depth loop → pitch PID
    /// (+ ejection feedforward) → actuator; tank loop. [`Controller::sample_after`] with
    /// Δt = T.
    pub fn sample(&mut self, i: &Inputs) -> Outputs {
        self.sample_after(i, self.params.sample_period)
    }

    /// One sample `dt` (s, > 0) after the last: the periodic one (Δt = T), or one taken
    /// at an event between two periodic samples (FMI 3.0 Event Mode, [`crate::sampled`]).
    /// Every term that integrates over the interval uses Δt: the pitch and depth
    /// integrals ∫e += e Δt, the rate filter r += Δt/(T_d + Δt) (η̇ − r), and the
    /// rate limit |δ − δ_prev| ≤ δ̇_max Δt.
    pub fn sample_after(&mut self, i: &Inputs, dt: f64) -> Outputs {
        let p = self.params;
        let t = dt;
        let g = p.gains(i.phase);
        let e_d = i.depth_error();
        // The depth loop adds its correction to the pitch command (e.g. the trim pitch);
        // ė_d = −d(depth)/dt = vy_u for a constant depth command.
        let eta_cmd = if p.depth_loop_enabled {
            i.eta_cmd
                + (-p.kp_depth * e_d - p.kd_depth * i.vy_u).clamp(-p.pitch_cmd_max, p.pitch_cmd_max)
        } else {
            i.eta_cmd
        };
        let e = eta_cmd - i.eta;
        self.rate_filtered += t / (p.td_filter + t) * (i.etad - self.rate_filtered);
        // Ejection feedforward: the deflection whose moment cancels ff_moment_arm · f_sep.
        let k_delta = p.moment_per_rad(i.speed2());
        let delta_ff = if p.ff_moment_arm != 0.0 && k_delta != 0.0 {
            -p.ff_moment_arm * i.f_sep / k_delta
        } else {
            0.0
        };
        let cmd = g.kp * e + g.ki * self.integral - g.kd * self.rate_filtered + delta_ff;
        let prev = self.out.delta;
        let step = p.delta_rate_max * t;
        // The position clamp after the rate clamp keeps both: prev is inside ±delta_max.
        let rate_limited = cmd.clamp(prev - step, prev + step);
        let delta = rate_limited.clamp(-p.delta_max, p.delta_max);
        let saturated = delta != cmd;
        if !winds_up(cmd, delta, g.ki, e) {
            self.integral += e * t;
        }
        let (q_ballast, tank_saturated) = self.tank(i, e_d, t);
        self.out = Outputs {
            delta,
            delta_cmd: cmd,
            saturated,
            eta_cmd_out: eta_cmd,
            q_ballast,
            tank_saturated,
        };
        self.out
    }

    /// The tank loop, a cascade: the water wanted
    /// m_c = m_b0 + m_ff + kp_tank e_d + ki_tank ∫e_d + kd_tank ė_d (m_b0 the water at the
    /// loop's first sample, m_ff = `tank_ff_mass` once fired), then the flow that brings
    /// the tank there, q = clamp((m_c − m_ballast)/τ, ±q_max). Commanding the water mass, the
    /// vertical force, rather than the flow keeps depth a double integrator of the command
    /// (a flow command would make it a triple one, which PD cannot stabilise).
    fn tank(&mut self, i: &Inputs, e_d: f64, t: f64) -> (f64, bool) {
        let p = self.params;
        if !p.tank_loop_enabled {
            return (0.0, false);
        }
        self.fired |= i.f_sep > 0.0;
        if self.m_ballast0.is_nan() {
            self.m_ballast0 = i.m_ballast;
        }
        let m_ff = if self.fired { p.tank_ff_mass } else { 0.0 };
        let m_c = self.m_ballast0
            + m_ff
            + p.kp_tank * e_d
            + p.ki_tank * self.depth_integral
            + p.kd_tank * i.vy_u;
        let cmd = (m_c - i.m_ballast) / p.tank_time_constant;
        let q = cmd.clamp(-p.q_max, p.q_max);
        if !winds_up(cmd, q, p.ki_tank, e_d) {
            self.depth_integral += e_d * t;
        }
        (q, q != cmd)
    }

    /// Check a restored controller: parameters valid, internal values finite (the tank
    /// loop's zero may still be NaN), the outputs inside the limits they obey.
    pub fn validate(&self) -> Result<(), String> {
        self.params.validate()?;
        let internal = [
            ("integral", self.integral),
            ("rate_filtered", self.rate_filtered),
            ("depth_integral", self.depth_integral),
        ];
        for (name, v) in internal {
            if !v.is_finite() {
                return Err(format!("controller state `{name}` = {v} must be finite"));
            }
        }
        if !(self.m_ballast0.is_nan() || self.m_ballast0.is_finite()) {
            return Err(format!(
                "controller state `m_ballast0` = {} must be finite (or NaN before the tank loop's first sample)",
                self.m_ballast0
            ));
        }
        for f in Outputs::FIELDS {
            let v = (f.get)(&self.out);
            f.check(v)
                .map_err(|why| format!("output `{}` = {v} {why}", f.name))?;
        }
        if self.out.delta.abs() > self.params.delta_max {
            return Err(format!(
                "output `delta` = {} exceeds delta_max = {}",
                self.out.delta, self.params.delta_max
            ));
        }
        if self.out.q_ballast.abs() > self.params.q_max {
            return Err(format!(
                "output `q_ballast` = {} exceeds q_max = {}",
                self.out.q_ballast, self.params.q_max
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn large_error_run(steps: usize) -> (Controller, Vec<Outputs>) {
        let mut c = Controller::new(Params::default());
        let i = Inputs {
            eta_cmd: 1.0,
            eta: -1.0,
            ..Inputs::default()
        };
        let outs = (0..steps).map(|_| c.sample(&i)).collect();
        (c, outs)
    }

    #[test]
    fn deflection_and_rate_limits_hold_at_every_sample() {
        let p = Params::default();
        let (_, outs) = large_error_run(2000);
        let mut prev = 0.0;
        for o in &outs {
            assert!(o.delta.abs() <= p.delta_max);
            assert!((o.delta - prev).abs() <= p.delta_rate_max * p.sample_period * (1.0 + 1e-12));
            prev = o.delta;
        }
        assert_eq!(outs.last().unwrap().delta, p.delta_max);
        assert!(outs.iter().all(|o| o.saturated));
    }

    #[test]
    fn anti_windup_bounds_the_integral() {
        let (c, _) = large_error_run(100_000);
        // Saturated from the first sample: the error never enters the integral.
        assert_eq!(c.integral, 0.0);
    }

    #[test]
    fn pitch_step_on_a_double_integrator_converges() {
        // η̈ = b δ, stepped exactly over each sample (zero-order hold).
        let b = 2.0;
        let mut c = Controller::new(Params::default());
        let t = c.params.sample_period;
        let (mut eta, mut rate) = (0.0, 0.0);
        let mut max_delta: f64 = 0.0;
        for _ in 0..(60.0 / t) as usize {
            let o = c.sample(&Inputs {
                eta_cmd: 0.05,
                eta,
                etad: rate,
                ..Inputs::default()
            });
            max_delta = max_delta.max(o.delta.abs());
            eta += rate * t + 0.5 * b * o.delta * t * t;
            rate += b * o.delta * t;
        }
        assert!((eta - 0.05).abs() < 1e-4, "eta = {eta}");
        assert!(rate.abs() < 1e-4);
        assert!(max_delta <= c.params.delta_max);
    }

    #[test]
    fn depth_loop_commands_nose_down_to_go_deeper_within_its_limit() {
        let mut c = Controller::new(Params {
            depth_loop_enabled: true,
            ..Params::default()
        });
        let o = c.sample(&Inputs {
            depth_cmd: 100.0,
            y_u: -10.0,
            ..Inputs::default()
        });
        assert_eq!(o.eta_cmd_out, -c.params.pitch_cmd_max);
    }

    #[test]
    fn ejection_feedforward_opposes_the_reaction_moment() {
        let p = Params {
            ff_moment_arm: 0.01,
            delta_rate_max: 1e3,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let i = Inputs {
            vx_u: 0.8,
            f_sep: 1e4,
            ..Inputs::default()
        };
        let o = c.sample(&i);
        // k_δ δ = −arm f: the elevator cancels the reaction moment while within its limit.
        let k = p.moment_per_rad(i.speed2());
        assert!((k * o.delta + 0.01 * 1e4).abs() < 1e-9, "{}", k * o.delta);
        assert!(!o.saturated);
    }

    #[test]
    fn tank_feedforward_floods_its_mass_once_fired_and_flow_stays_within_q_max() {
        let p = Params {
            tank_loop_enabled: true,
            tank_ff_mass: 1195.0,
            q_max: 1000.0,
            kp_tank: 500.0,
            ki_tank: 50.0,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let mut i = Inputs::default();
        for k in 0..1000 {
            i.f_sep = if (10..16).contains(&k) { 1e5 } else { 0.0 };
            let o = c.sample(&i);
            assert!(o.q_ballast.abs() <= p.q_max);
            if k <= 10 {
                // Nothing before the fire; at q_max from the first sample that sees it.
                assert_eq!(o.q_ballast, if k == 10 { p.q_max } else { 0.0 });
            }
            i.m_ballast += o.q_ballast * p.sample_period; // the tank, ṁ = q
        }
        // On depth (e_d = 0) the tank settles on the feedforward's mass: the flood at q_max
        // ends near 0.8 s, and the remaining 9 s close the gap by e^(−9/0.5).
        assert!((i.m_ballast - 1195.0).abs() < 1e-3, "{}", i.m_ballast);
        // Far too shallow: the loop saturates at +q_max and its integral is held.
        i.y_u = 0.0;
        i.depth_cmd = 100.0;
        let before = c.depth_integral;
        let o = c.sample(&i);
        assert_eq!(o.q_ballast, p.q_max);
        assert!(o.tank_saturated);
        assert_eq!(c.depth_integral, before);
    }

    #[test]
    fn a_tank_that_starts_with_water_keeps_it() {
        // Bumpless start: the loop's zero is the water at its first sample.
        let p = Params {
            tank_loop_enabled: true,
            kp_tank: 500.0,
            ki_tank: 50.0,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let i = Inputs {
            m_ballast: 300.0,
            ..Inputs::default()
        };
        for _ in 0..100 {
            assert_eq!(c.sample(&i).q_ballast, 0.0);
        }
    }

    #[test]
    fn a_tank_time_constant_below_the_sample_period_is_refused() {
        let p = Params {
            tank_time_constant: 0.005,
            ..Params::default()
        };
        let e = p.validate().unwrap_err();
        assert!(e.contains("tank_time_constant"), "{e}");
    }

    #[test]
    fn depth_loop_adds_to_the_pitch_command() {
        let p = Params {
            depth_loop_enabled: true,
            kp_depth: 0.1,
            kd_depth: 0.2,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let o = c.sample(&Inputs {
            eta_cmd: 0.1,
            depth_cmd: 10.0,
            y_u: -9.9,
            vy_u: 0.05,
            ..Inputs::default()
        });
        // e_d = 0.1 m, ė_d = 0.05 m/s: θ_c = 0.1 − 0.01 − 0.01.
        assert!((o.eta_cmd_out - 0.08).abs() < 1e-12, "{}", o.eta_cmd_out);
    }
}

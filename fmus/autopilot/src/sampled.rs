//! The controller on its sample clock: samples t_k = t0 + k T taken inside each
//! communication step with the inputs of its start, and the elevator moment from the
//! held deflection. Free of FFI; this is also the FMU state.
//!
//! **A sample at an event.** Under FMI 3.0 with Event Mode a master stops every FMU at an
//! event of the plant (the tube exit) and sets the inputs there. When the `phase` input
//! then selects another gain set than at the last sample, [`Autopilot::event_sample`] takes a
//! sample at that instant t_e, Δt = t_e − (the last sample's time) after the last one, so
//! the post-separation gains act from the exit itself and not from the next periodic
//! sample. The periodic clock goes on: the next sample is t_k+1, Δt = t_k+1 − t_e after
//! the event's. Without events (FMI 2.0, or FMI 3.0 without Event Mode) every sample is
//! periodic, Δt = T, as before.

use serde::{Deserialize, Serialize};

use crate::controller::{Controller, Inputs, Params};

/// At most this many samples per communication step (a step that would need more is
/// refused, the state untouched).
pub const MAX_SAMPLES_PER_STEP: u64 = 1_000_000;

/// The sampled autopilot: controller, held inputs and its sample clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    /// Controller (with its parameters).
    pub ctl: Controller,
    /// Controller inputs.
    pub inputs: Inputs,
    /// Start time t0, s.
    pub start_time: f64,
    /// Index of the next sample.
    pub next_sample: u64,
    /// Time of the last sample when it was taken at an event, s (None when the last
    /// sample was a periodic one): the next periodic sample is Δt after it.
    pub event_sample_time: Option<f64>,
    /// The `phase` input the last sample saw (None before the first sample).
    pub sampled_phase: Option<u32>,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self {
            ctl: Controller::new(Params::default()),
            inputs: Inputs::default(),
            start_time: 0.0,
            next_sample: 0,
            event_sample_time: None,
            sampled_phase: None,
        }
    }
}

impl Autopilot {
    /// The elevator moment M_elev = M_trim + k_δ(U²) δ, N m, at the current inputs'
    /// speed.
    pub fn m_elev(&self) -> f64 {
        self.inputs.M_trim + self.k_delta() * self.ctl.out.delta
    }

    /// The elevator authority k_δ = ½ ρ U² S_ref l_ref C_Mdelta at the current inputs'
    /// speed, N m/rad.
    pub fn k_delta(&self) -> f64 {
        self.ctl.params.moment_per_rad(self.inputs.speed2())
    }

    fn sample_time(&self, k: u64) -> f64 {
        self.start_time + k as f64 * self.ctl.params.sample_period
    }

    /// The tolerance within which a time counts as a sample instant, s.
    fn tol(&self, t: f64) -> f64 {
        (1e-9 * self.ctl.params.sample_period).max(4.0 * f64::EPSILON * t.abs())
    }

    /// Start the sample clock at `t0`: the first sample is t0, none taken yet.
    pub fn start(&mut self, t0: f64) {
        self.start_time = t0;
        self.next_sample = 0;
        self.event_sample_time = None;
        self.sampled_phase = None;
    }

    /// The first periodic sample instant after `t` (beyond the tolerance), s: the time
    /// event announced to an FMI 3.0 master (`nextEventTime`), so that a master stepping
    /// longer than T can put a communication point on every sample.
    pub fn next_sample_time_after(&self, t: f64) -> f64 {
        let mut k = self.next_sample;
        while self.sample_time(k) <= t + self.tol(t) {
            k += 1;
        }
        self.sample_time(k)
    }

    /// At an event at `t` (s; FMI 3.0 Event Mode, the inputs as the master set them
    /// there): take a sample now if the `phase` input selects another gain set than at
    /// the last sample (it crossed to or from 2) and no periodic sample falls on `t` (that one is taken by the next step, with these
    /// inputs). Returns whether a sample was taken.
    pub fn event_sample(&mut self, t: f64) -> bool {
        let Some(seen) = self.sampled_phase else {
            return false; // the first periodic sample has not been taken: it will see them
        };
        // Phases 0 and 1 share the pre-separation gains: only a change of gain set counts.
        if (seen == 2) == (self.inputs.phase == 2) || self.next_sample == 0 {
            return false;
        }
        let tol = self.tol(t);
        if self.sample_time(self.next_sample) <= t + tol {
            return false;
        }
        let last = self
            .event_sample_time
            .unwrap_or_else(|| self.sample_time(self.next_sample - 1));
        let dt = t - last;
        if dt <= tol {
            return false;
        }
        self.ctl.sample_after(&self.inputs, dt);
        self.event_sample_time = Some(t);
        self.sampled_phase = Some(self.inputs.phase);
        true
    }

    /// Take every sample t_k with t ≤ t_k < t + h (within a tolerance; a sample on
    /// t + h is taken by the next step, with the inputs of that communication point).
    /// More than [`MAX_SAMPLES_PER_STEP`] samples is refused with the state unchanged.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let t_end = t + h;
        let tol = self.tol(t_end);
        let mut k = self.next_sample;
        while self.sample_time(k) < t_end - tol {
            k += 1;
            if k - self.next_sample > MAX_SAMPLES_PER_STEP {
                return Err(format!(
                    "the step would take more than {MAX_SAMPLES_PER_STEP} samples; take shorter steps"
                ));
            }
        }
        for j in self.next_sample..k {
            match self.event_sample_time.take() {
                None => self.ctl.sample(&self.inputs),
                Some(te) => self
                    .ctl
                    .sample_after(&self.inputs, self.sample_time(j) - te),
            };
            self.sampled_phase = Some(self.inputs.phase);
        }
        self.next_sample = k;
        Ok(())
    }

    /// Check a restored autopilot: the controller, the inputs against their
    /// declaration, a finite start time.
    pub fn validate(&self) -> Result<(), String> {
        self.ctl.validate()?;
        self.inputs
            .check_fields()
            .map_err(|(name, v, why)| format!("input `{name}` = {v} {why}"))?;
        if !self.start_time.is_finite() {
            return Err(format!("start_time = {} must be finite", self.start_time));
        }
        if let Some(te) = self.event_sample_time {
            let (prev, next) = (
                self.sample_time(self.next_sample.saturating_sub(1)),
                self.sample_time(self.next_sample),
            );
            if !(te.is_finite() && self.next_sample > 0 && te > prev && te < next) {
                return Err(format!(
                    "event_sample_time = {te} s must lie between the last periodic sample ({prev} s) and the next ({next} s)"
                ));
            }
        }
        if self.sampled_phase.is_some_and(|p| p > 2) {
            return Err("sampled_phase must be 0, 1 or 2".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_land_on_multiples_of_the_period() {
        let mut a = Autopilot::default();
        a.inputs.eta_cmd = 1.0;
        a.step(0.0, 0.025).unwrap(); // samples at 0, 0.01, 0.02
        assert_eq!(a.next_sample, 3);
        a.step(0.025, 0.005).unwrap(); // 0.03 is on the end: next step
        assert_eq!(a.next_sample, 3);
        a.step(0.03, 0.01).unwrap();
        assert_eq!(a.next_sample, 4);
    }

    fn pitching() -> Autopilot {
        let mut a = Autopilot::default();
        a.ctl.params.kp_pitch_post = 6.0; // another gain set after the separation
        a.ctl.params.delta_rate_max = 10.0; // the rate limit out of the way
        a.start(0.0);
        a.inputs.eta_cmd = 0.01;
        a.inputs.eta = -0.02;
        a.inputs.etad = 0.05;
        a.inputs.vx_u = 5.0;
        a
    }

    /// A sample at the exit: the post-separation gains act at t_e with Δt = t_e − t_k,
    /// and the next periodic sample is Δt = t_k+1 − t_e after it; the same sequence of
    /// controller samples taken by hand gives the same bits.
    #[test]
    fn a_switch_of_gain_set_in_event_mode_samples_at_the_event() {
        let mut a = pitching();
        a.step(0.0, 0.01).unwrap(); // the sample at 0
        a.step(0.01, 0.0042).unwrap(); // the sample at 0.01; the plant stopped at 0.0142
        let before = a.ctl.out;
        a.inputs.phase = 2;
        a.inputs.eta = -0.021;
        assert!(a.event_sample(0.0142));
        assert_eq!(a.event_sample_time, Some(0.0142));
        assert_ne!(a.ctl.out.delta, before.delta);
        assert!(!a.event_sample(0.0142), "one sample per switch");
        a.step(0.0142, 0.02 - 0.0142).unwrap(); // 0.02 is on the end: next step
        a.step(0.02, 0.01).unwrap(); // the sample at 0.02
        assert_eq!(a.event_sample_time, None);

        let mut c = pitching();
        let mut i = c.inputs;
        c.ctl.sample(&i);
        c.ctl.sample(&i);
        i.phase = 2;
        i.eta = -0.021;
        c.ctl.sample_after(&i, 0.0142 - 0.01);
        c.ctl.sample_after(&i, 0.02 - 0.0142);
        // Debug text: the tank loop's zero is NaN (no tank), and NaN != NaN.
        assert_eq!(format!("{:?}", a.ctl), format!("{:?}", c.ctl));
    }

    /// Without a change of gain set (phase unchanged, or 0 → 1), before the first
    /// sample, or on a periodic sample instant, Event Mode takes no sample: the run is
    /// the periodic one, bit for bit.
    #[test]
    fn event_mode_without_a_switch_changes_nothing() {
        let mut a = pitching();
        assert!(!a.event_sample(0.0), "before the first sample");
        a.step(0.0, 0.0042).unwrap();
        assert!(!a.event_sample(0.0042), "phase unchanged");
        a.inputs.phase = 1;
        assert!(!a.event_sample(0.0042), "0 -> 1 keeps the gains");
        a.step(0.0042, 0.01 - 0.0042).unwrap();
        a.inputs.phase = 2;
        assert!(
            !a.event_sample(0.01),
            "the periodic sample at 0.01 takes the switch"
        );
        a.step(0.01, 0.01).unwrap();
        let mut b = pitching();
        b.step(0.0, 0.01).unwrap();
        b.inputs.phase = 2;
        b.step(0.01, 0.01).unwrap();
        assert_eq!(format!("{:?}", a.ctl), format!("{:?}", b.ctl));
    }

    #[test]
    fn the_next_time_event_is_the_next_sample_after_now() {
        let mut a = Autopilot::default();
        a.start(1.0);
        assert_eq!(a.next_sample_time_after(1.0), 1.01);
        a.step(1.0, 0.005).unwrap();
        assert_eq!(a.next_sample_time_after(1.005), 1.01);
        assert_eq!(a.next_sample_time_after(1.01), 1.02);
    }

    #[test]
    fn a_restored_event_sample_time_must_lie_between_samples() {
        let mut a = pitching();
        a.step(0.0, 0.015).unwrap();
        a.event_sample_time = Some(0.012);
        assert!(a.validate().is_ok());
        for bad in [0.005, 0.02, f64::NAN] {
            a.event_sample_time = Some(bad);
            assert!(
                a.validate().unwrap_err().contains("event_sample_time"),
                "{bad}"
            );
        }
    }
}

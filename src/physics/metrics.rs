//! The separation metrics (the paper's Table 5 quantities and the trajectory extrema),
//! latched at the events by [`super::hybrid`] and read by [`super::validity`].

use serde::{Deserialize, Serialize};

/// Separation metrics, NaN until latched (the paper's Table 5 quantities).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Release time, s.
    pub t_release: f64,
    /// Exit time, s.
    pub t_exit: f64,
    /// Separation duration t_exit − t_release, s.
    pub t_L: f64,
    /// Pitch change η_exit − η_release, rad.
    pub d_eta: f64,
    /// ṡ at exit (the paper's v_s), m/s.
    pub v_s: f64,
    /// |v_t| of the TMV CoM at exit, m/s.
    pub tmv_speed_exit: f64,
    /// ∫ f dt while the TMV was in the tube, N s.
    pub impulse: f64,
    /// Time the free TMV's CoM reached the surface, s.
    pub t_broach: f64,
    /// TMV CoM velocity in A at broach, m/s.
    pub tmv_velocity_broach: [f64; 2],
    /// Pitch angle of the UUV at release, rad (for d_eta).
    pub eta_release: f64,
    /// Height y_u of the UUV at release, m (for sink_max).
    pub y_release: f64,
    /// Least UUV pitch rate η̇ since the release, rad/s (wherever it falls inside a step).
    pub etad_min: f64,
    /// Deepest sinking since the release, max(y_release − y_u) ≥ 0, m.
    pub sink_max: f64,
}

impl Default for Metrics {
    fn default() -> Self {
        Self {
            t_release: f64::NAN,
            t_exit: f64::NAN,
            t_L: f64::NAN,
            d_eta: f64::NAN,
            v_s: f64::NAN,
            tmv_speed_exit: f64::NAN,
            impulse: f64::NAN,
            t_broach: f64::NAN,
            tmv_velocity_broach: [f64::NAN; 2],
            eta_release: f64::NAN,
            y_release: f64::NAN,
            etad_min: f64::NAN,
            sink_max: f64::NAN,
        }
    }
}

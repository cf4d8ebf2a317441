//! The paper's numbers (Chen et al., Drones 2024, 8, 533: Tables 2 to 5 and the
//! scenario of its §4.1), read from `data/paper.json`, the one file that both the Rust
//! code and the Python study kit read.

use serde::Deserialize;

/// The text of `data/paper.json`, compiled in.
pub const JSON: &str = include_str!("../../data/paper.json");

/// One mass-ratio case of Table 2 with its pulse (Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct MassCase {
    /// k_m = m_u / m_t as labelled.
    pub k_m: u32,
    /// UUV mass, kg.
    pub m_u: f64,
    /// TMV mass, kg.
    pub m_t: f64,
    /// UUV pitch inertia, kg m².
    pub J_u: f64,
    /// TMV pitch inertia, kg m².
    pub J_t: f64,
    /// Separation pulse magnitude for the scenario's duration, N.
    pub pulse_force: f64,
    /// Published trim elevator moment M_δe0, N m (inconsistent across cases; unused).
    pub published_trim_moment: f64,
}

/// The timeline of §4.1.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PaperScenario {
    /// The pulse starts (the launcher fires) at this time, after the trimmed cruise, s.
    pub fire_time_s: f64,
    /// Pulse duration t_h, s.
    pub pulse_duration_s: f64,
    /// Simulated time after the exit, s.
    pub after_exit_s: f64,
    /// Depths of the depth series, m.
    pub depths_m: Vec<f64>,
}

/// Table 4: the initial state and the UUV's reference geometry.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Table4 {
    /// UUV CoM x in A at t = 0, m.
    pub x0_m: f64,
    /// UUV CoM y in A at t = 0, m (the depth is set apart, by the depth series).
    pub y0_m: f64,
    /// Initial pitch η0, deg.
    pub eta0_deg: f64,
    /// Stowed TMV CoM distance from the tube bottom, m.
    pub s0_m: f64,
    /// Initial UUV velocity x in A, m/s.
    pub vx0_mps: f64,
    /// Initial UUV velocity y in A, m/s.
    pub vy0_mps: f64,
    /// Initial pitch rate, rad/s.
    pub etad0_radps: f64,
    /// Initial slide rate, m/s.
    pub sd0_mps: f64,
    /// Hydrodynamic reference area S, m².
    pub S_ref_m2: f64,
    /// Hydrodynamic reference length l, m.
    pub l_ref_m: f64,
    /// UUV displaced volume V_u, m³.
    pub V_u_m3: f64,
    /// Tube mounting angle σ, deg.
    pub sigma_deg: f64,
}

/// Table 5: the k_m = 5, 10 m results.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Table5 {
    /// Mass-ratio case.
    pub k_m: u32,
    /// Depth, m.
    pub depth_m: f64,
    /// Pitch change Δη, deg.
    pub d_eta_deg: f64,
    /// Slide rate at exit, m/s.
    pub v_s: f64,
    /// Separation duration, s.
    pub t_L: f64,
    /// Most negative pitch rate, deg/s.
    pub min_pitch_rate_degps: f64,
}

/// Everything in `data/paper.json`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PaperData {
    /// The citation.
    pub source: String,
    /// The timeline.
    pub scenario: PaperScenario,
    /// Table 2 and the pulses of Table 3.
    pub mass_cases: Vec<MassCase>,
    /// Table 4.
    pub table4: Table4,
    /// Table 5.
    pub table5: Table5,
    /// Published trim thrust T0, N (Table 3).
    pub published_trim_thrust: f64,
}

impl PaperData {
    /// The case labelled `k_m`.
    pub fn mass_case(&self, k_m: u32) -> Option<MassCase> {
        self.mass_cases.iter().find(|c| c.k_m == k_m).copied()
    }
}

/// The paper's data, parsed from the compiled-in file (a test holds it parseable).
pub fn data() -> PaperData {
    serde_json::from_str(JSON).unwrap_or_else(|e| unreachable!("data/paper.json: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_data_parses_and_has_the_three_cases() {
        let d = data();
        for k in [300, 50, 5] {
            assert!(d.mass_case(k).is_some(), "k_m {k}");
        }
        assert_eq!(d.table5.k_m, 5);
    }
}

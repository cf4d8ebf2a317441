//! The paper's three mass-ratio cases (Table 2), read from `data/paper.json`.

use super::Params;

/// The three mass-ratio cases of the paper's Table 2 (same geometry, same total mass).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassRatioCase {
    /// k_m = 300.
    K300,
    /// k_m = 50.
    K50,
    /// k_m = 5 (the defaults).
    K5,
}

impl MassRatioCase {
    /// All three, in the paper's order.
    pub const ALL: [MassRatioCase; 3] = [Self::K300, Self::K50, Self::K5];
    /// k_m = m_u / m_t as labelled in the paper.
    pub fn label(self) -> u32 {
        match self {
            Self::K300 => 300,
            Self::K50 => 50,
            Self::K5 => 5,
        }
    }
    /// The case's row of the paper's data (masses, pulse, published trim).
    pub fn data(self) -> crate::physics::paper::MassCase {
        crate::physics::paper::data()
            .mass_case(self.label())
            .unwrap_or_else(|| unreachable!("data/paper.json holds every case of MassRatioCase"))
    }
    /// (m_u kg, m_t kg, J_u kg m², J_t kg m²) from Table 2.
    pub fn masses(self) -> (f64, f64, f64, f64) {
        let c = self.data();
        (c.m_u, c.m_t, c.J_u, c.J_t)
    }
    /// Separation pulse magnitude f, N, for t_h = 0.06 s (Table 3).
    pub fn pulse_force(self) -> f64 {
        self.data().pulse_force
    }
    /// The paper's published trim elevator moment M_δe0, N m (Table 3); not used by the
    /// model, which computes its own trim (the three published values are inconsistent).
    pub fn published_trim_moment(self) -> f64 {
        self.data().published_trim_moment
    }
}

impl Params {
    /// Defaults with the masses of one of the paper's mass-ratio cases.
    pub fn for_mass_ratio(case: MassRatioCase) -> Self {
        let c = case.data();
        Self {
            m_u: c.m_u,
            m_t: c.m_t,
            J_u: c.J_u,
            J_t: c.J_t,
            ..Self::default()
        }
    }
}

//! Geometry derived from the parameters: TMV section and volume, slide coordinates of
//! the bottom stop and the exit, the tube mouth, and the hull envelope.

use super::Params;

impl Params {
    /// TMV cross-section area S_t = π d_t² / 4, m².
    pub fn tmv_area(&self) -> f64 {
        std::f64::consts::PI * self.tmv_diameter * self.tmv_diameter / 4.0
    }
    /// TMV volume V_t = S_t L_t (a cylinder), m³.
    pub fn tmv_volume(&self) -> f64 {
        self.tmv_area() * self.tmv_length
    }
    /// Distance b from the TMV CoM to its nose, m.
    pub fn tmv_nose(&self) -> f64 {
        self.tmv_length - self.tmv_cg
    }
    /// Slide coordinate at which the TMV tail passes the mouth (separation), m.
    pub fn s_exit(&self) -> f64 {
        self.tube_length + self.tmv_cg
    }
    /// Slide coordinate with the TMV tail on the tube bottom (the bottom stop), m.
    pub fn s_stop(&self) -> f64 {
        self.tmv_cg
    }

    /// UUV hull diameter D = 2 √(S_ref / π), m: the reference area S_ref is the hull's
    /// frontal area π D² / 4 (paper Table 4: 1.7671 m², D = 1.5 m).
    pub fn hull_diameter(&self) -> f64 {
        2.0 * (self.S_ref / std::f64::consts::PI).sqrt()
    }

    /// UUV hull half-length l_ref / 2, m: the reference length is the hull length
    /// (paper Table 4: 5 m).
    pub fn hull_half_length(&self) -> f64 {
        0.5 * self.l_ref
    }

    /// Whether the point (x, y) of the UUV body frame B lies inside the hull envelope,
    /// the rectangle |x| ≤ l_ref / 2, |y| ≤ D / 2 about the UUV CoM (the side view of a
    /// cylinder of length l_ref and diameter D centred on the CoM).
    pub fn inside_hull(&self, x: f64, y: f64) -> bool {
        let slack = 1e-9 * self.l_ref.max(1.0);
        x.abs() <= self.hull_half_length() + slack && y.abs() <= 0.5 * self.hull_diameter() + slack
    }

    /// The tube mouth o_C + tube_length (cos σ, sin σ) in B, m.
    pub fn tube_mouth(&self) -> [f64; 2] {
        let (ss, cs) = self.sigma.sin_cos();
        [
            self.x_sp + self.tube_length * cs,
            self.y_sp + self.tube_length * ss,
        ]
    }

    /// The hull envelope as text, for messages.
    pub(super) fn hull_text(&self) -> String {
        format!(
            "the hull envelope |x_B| <= l_ref/2 = {:.4} m, |y_B| <= D/2 = {:.4} m (D = 2 sqrt(S_ref/pi) from `S_ref`, length `l_ref`)",
            self.hull_half_length(),
            0.5 * self.hull_diameter()
        )
    }
}

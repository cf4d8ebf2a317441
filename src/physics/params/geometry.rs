//! Geometry derived from the parameters: TMV section and volume, slide coordinates of
//! the bottom stop and the exit, the tube mouth, and the hull envelope.

use super::Params;
use crate::physics::math;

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

    /// UUV hull half-length `hull_length` / 2, m.
    pub fn hull_half_length(&self) -> f64 {
        0.5 * self.hull_length
    }

    /// Whether the point (x, y) of the UUV body frame B lies inside the hull envelope,
    /// the rectangle |x| ≤ hull_length / 2, |y| ≤ hull_diameter / 2 about the UUV CoM (the
    /// side view of a cylinder of that length and diameter centred on the CoM).
    pub fn inside_hull(&self, x: f64, y: f64) -> bool {
        let slack = 1e-9 * self.hull_length.max(1.0);
        x.abs() <= self.hull_half_length() + slack && y.abs() <= 0.5 * self.hull_diameter + slack
    }

    /// (sin σ, cos σ) of the tube angle σ: the tube axis in B. Every evaluation of the
    /// coupled kinematics needs it; the last angle's pair is kept per thread, so a
    /// plant pays σ's sincos once, not at every right-hand side (the same bits as
    /// `math::sin_cos(sigma)`).
    pub fn sigma_sin_cos(&self) -> (f64, f64) {
        thread_local! {
            /// (σ's bits, sin σ, cos σ) of the last call.
            static LAST: std::cell::Cell<(u64, f64, f64)> =
                const { std::cell::Cell::new((0, 0.0, 1.0)) };
        }
        let bits = self.sigma.to_bits();
        LAST.with(|last| {
            let (b, s, c) = last.get();
            if b == bits {
                return (s, c);
            }
            let (s, c) = math::sin_cos(self.sigma);
            last.set((bits, s, c));
            (s, c)
        })
    }

    /// The tube mouth o_C + tube_length (cos σ, sin σ) in B, m.
    pub fn tube_mouth(&self) -> [f64; 2] {
        let (ss, cs) = self.sigma_sin_cos();
        [
            self.x_sp + self.tube_length * cs,
            self.y_sp + self.tube_length * ss,
        ]
    }

    /// The hull envelope as text, for messages.
    pub(super) fn hull_text(&self) -> String {
        format!(
            "the hull envelope |x_B| <= `hull_length`/2 = {:.4} m, |y_B| <= `hull_diameter`/2 = {:.4} m",
            self.hull_half_length(),
            0.5 * self.hull_diameter
        )
    }
}

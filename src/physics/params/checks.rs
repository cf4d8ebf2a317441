//! The parameters checked against each other: the TMV inside the tube and under
//! water, the tube and the tank inside the hull, masses and inertias plausible.

use super::{ParamError, Params};
use crate::physics::math;

impl Params {
    /// Check every field against its declared range, then the fields against each
    /// other; the error names the offending field or relation and the reason.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.check_fields()
            .map_err(|(field, value, requirement)| ParamError::OutOfRange {
                field,
                value,
                requirement,
            })?;
        if self.tmv_cg >= self.tmv_length {
            return Err(ParamError::Inconsistent(format!(
                "`tmv_cg` = {} m must lie inside the TMV (< `tmv_length` = {} m)",
                self.tmv_cg, self.tmv_length
            )));
        }
        if self.tank_m0 > self.tank_capacity {
            return Err(ParamError::Inconsistent(format!(
                "`tank_m0` = {} kg exceeds `tank_capacity` = {} kg",
                self.tank_m0, self.tank_capacity
            )));
        }
        if self.tube_length < self.tmv_length {
            return Err(ParamError::Inconsistent(format!(
                "`tube_length` = {} m is shorter than `tmv_length` = {} m: the TMV cannot be stowed",
                self.tube_length, self.tmv_length
            )));
        }
        let (lo, hi) = (self.s_stop(), self.tube_length - self.tmv_nose());
        if self.s0 < lo - 1e-12 || self.s0 > hi + 1e-12 {
            return Err(ParamError::Inconsistent(format!(
                "`s0` = {} m puts the stowed TMV outside the tube (allowed {lo} ..= {hi} m: tail above the bottom, nose inside the mouth)",
                self.s0
            )));
        }
        // The stowed TMV's nose, in A at the initial pose: it must start under water.
        let nose = self.s0 + self.tmv_nose();
        let (se, ce) = math::sin_cos(self.eta0);
        let (ss, cs) = math::sin_cos(self.sigma);
        let (bx, by) = (self.x_sp + nose * cs, self.y_sp + nose * ss);
        let nose_y = -self.depth0 + se * bx + ce * by;
        if nose_y >= 0.0 {
            return Err(ParamError::Inconsistent(format!(
                "`depth0` = {} m puts the stowed TMV's nose {nose_y:.3} m above the free surface at the start: the plant has no free surface for the stowed vehicle",
                self.depth0
            )));
        }
        self.check_hull()?;
        self.check_masses()
    }

    /// The TMV narrower than the hull; the tube (bottom and mouth) and the tank inside the
    /// hull envelope.
    fn check_hull(&self) -> Result<(), ParamError> {
        if self.tmv_diameter >= self.hull_diameter {
            return Err(ParamError::Inconsistent(format!(
                "`tmv_diameter` = {} m is not less than `hull_diameter` = {} m: the TMV is carried in a tube inside the hull",
                self.tmv_diameter, self.hull_diameter
            )));
        }
        if !self.inside_hull(self.x_sp, self.y_sp) {
            return Err(ParamError::Inconsistent(format!(
                "the tube bottom (`x_sp`, `y_sp`) = ({}, {}) m lies outside {}: the tube must be inside the UUV",
                self.x_sp,
                self.y_sp,
                self.hull_text()
            )));
        }
        let [mx, my] = self.tube_mouth();
        if !self.inside_hull(mx, my) {
            return Err(ParamError::Inconsistent(format!(
                "the tube mouth o_C + `tube_length` (cos `sigma`, sin `sigma`) = ({mx:.4}, {my:.4}) m lies outside {}: the tube must be inside the UUV, its mouth at most on the hull",
                self.hull_text()
            )));
        }
        if !self.inside_hull(self.tank_x, self.tank_y) {
            return Err(ParamError::Inconsistent(format!(
                "the compensating tank (`tank_x`, `tank_y`) = ({}, {}) m lies outside {}: the tank's water is carried inside the UUV",
                self.tank_x,
                self.tank_y,
                self.hull_text()
            )));
        }
        Ok(())
    }

    /// Masses and inertias plausible relative to each other and to the displacement.
    fn check_masses(&self) -> Result<(), ParamError> {
        if self.m_t >= self.m_u {
            return Err(ParamError::Inconsistent(format!(
                "`m_t` = {} kg is not less than `m_u` = {} kg: the TMV is a payload carried in a tube inside the UUV (the paper's k_m = m_u/m_t is 5 to 300)",
                self.m_t, self.m_u
            )));
        }
        // J = k m L²: k = 1/12 for a uniform rod, 1/4 with all the mass at its ends.
        let (lo, hi) = (INERTIA_RATIO_MIN, INERTIA_RATIO_MAX);
        for (name, j, m, l, what) in [
            (
                "J_u",
                self.J_u,
                self.m_u,
                self.hull_length,
                "m_u hull_length²",
            ),
            (
                "J_t",
                self.J_t,
                self.m_t,
                self.tmv_length,
                "m_t tmv_length²",
            ),
        ] {
            let k = j / (m * l * l);
            if !(lo..=hi).contains(&k) {
                return Err(ParamError::Inconsistent(format!(
                    "`{name}` = {j} kg.m2 is {k:.3e} {what}, outside {lo:e} ..= {hi} {what}: a body's pitch inertia about its CoM is about 1/12 of m L² (a uniform rod) and at most 1/4 (all the mass at its ends); the bounds are wide, for a length that is only a reference"
                )));
            }
        }
        if self.hydrostatics_enabled && self.rho * self.g > 0.0 {
            let mass = self.m_u + self.m_t + self.tank_m0;
            let ratio = self.rho * self.V_u / mass;
            let (lo, hi) = (BUOYANCY_RATIO_MIN, BUOYANCY_RATIO_MAX);
            if !(lo..=hi).contains(&ratio) {
                return Err(ParamError::Inconsistent(format!(
                    "`V_u` = {} m3 displaces rho V_u = {:.1} kg of water against the system mass m_u + m_t + tank_m0 = {mass:.1} kg: the ratio {ratio:.3} is outside {lo} ..= {hi}; a UUV is built close to neutral buoyancy (the paper's 7169 kg against 7170 kg); with hydrostatics_enabled = false the check is skipped",
                    self.V_u,
                    self.rho * self.V_u
                )));
            }
        }
        Ok(())
    }
}

/// Bounds of J / (m L²) that [`Params::validate`] accepts for both bodies (L = l_ref for
/// the UUV, tmv_length for the TMV). Physical values lie between about 1/12 (a uniform
/// rod) and 1/4 (all the mass at the ends); the bounds are wider because the lengths
/// are reference values. The paper's cases: UUV 0.064, TMV 0.70–1.00 for the assumed
/// tmv_length (docs/physics.md).
pub const INERTIA_RATIO_MIN: f64 = 1e-3;
/// Upper bound of J / (m L²); see [`INERTIA_RATIO_MIN`].
pub const INERTIA_RATIO_MAX: f64 = 10.0;
/// Bounds of ρ V_u / (m_u + m_t + tank_m0), buoyancy over weight, that
/// [`Params::validate`] accepts with hydrostatics on: a UUV floats or sinks only a
/// little (the paper: 7169 / 7170).
pub const BUOYANCY_RATIO_MIN: f64 = 0.5;
/// Upper bound of the buoyancy ratio; see [`BUOYANCY_RATIO_MIN`].
pub const BUOYANCY_RATIO_MAX: f64 = 2.0;

#[cfg(test)]
mod tests {
    use super::super::{MassRatioCase, Params};

    #[test]
    fn defaults_are_valid() {
        Params::default().validate().unwrap();
        for c in MassRatioCase::ALL {
            Params::for_mass_ratio(c).validate().unwrap();
        }
    }

    #[test]
    fn stowed_nose_is_flush_with_the_mouth() {
        let p = Params::default();
        assert!((p.s0 + p.tmv_nose() - p.tube_length).abs() < 1e-12);
    }

    #[test]
    fn the_stowed_tmv_must_start_under_water() {
        let shallow = Params {
            depth0: 0.05,
            ..Params::default()
        };
        let e = shallow.validate().unwrap_err().to_string();
        assert!(
            e.contains("depth0") && e.contains("above the free surface"),
            "{e}"
        );
        let deep_enough = Params {
            depth0: 2.0,
            ..Params::default()
        };
        deep_enough.validate().unwrap();
    }

    fn rejection(p: Params) -> String {
        p.validate().unwrap_err().to_string()
    }

    #[test]
    fn the_hull_envelope_is_the_explicit_hull() {
        let p = Params::default();
        assert_eq!((p.hull_length, p.hull_diameter), (5.0, 1.5));
        assert_eq!(p.hull_half_length(), 2.5);
        // S_ref (1.7671 m², the paper's π D²/4 of D = 1.5 m) no longer sizes the hull.
        let q = Params {
            S_ref: 0.5,
            ..Params::default()
        };
        assert!(q.validate().is_ok() && q.inside_hull(p.tube_mouth()[0], p.tube_mouth()[1]));
        let [mx, my] = p.tube_mouth();
        assert!(
            (mx - 0.42577).abs() < 1e-4 && (my - 0.71598).abs() < 1e-4,
            "{mx} {my}"
        );
        assert!(p.inside_hull(mx, my) && p.inside_hull(p.x_sp, p.y_sp));
    }

    #[test]
    fn the_tube_bottom_must_be_inside_the_hull() {
        let e = rejection(Params {
            y_sp: -0.9,
            ..Params::default()
        });
        assert!(
            e.contains("tube bottom") && e.contains("y_sp") && e.contains("hull envelope"),
            "{e}"
        );
        let e = rejection(Params {
            x_sp: -2.7,
            ..Params::default()
        });
        assert!(e.contains("tube bottom"), "{e}");
    }

    #[test]
    fn the_tube_mouth_must_be_inside_the_hull() {
        // σ = 80°: the mouth at y_B = −0.681 + 1.6131 sin 80° = 0.908 m > D/2 = 0.75 m.
        let e = rejection(Params {
            sigma: 80f64.to_radians(),
            ..Params::default()
        });
        assert!(e.contains("tube mouth") && e.contains("sigma"), "{e}");
        // A smaller hull (D = 1.4 m) no longer holds the default tube.
        let e = rejection(Params {
            hull_diameter: 1.4,
            ..Params::default()
        });
        assert!(
            e.contains("tube mouth") && e.contains("hull_diameter"),
            "{e}"
        );
    }

    #[test]
    fn the_tmv_must_be_narrower_than_the_hull() {
        let e = rejection(Params {
            tmv_diameter: 2.0,
            ..Params::default()
        });
        assert!(
            e.contains("tmv_diameter") && e.contains("hull_diameter"),
            "{e}"
        );
    }

    #[test]
    fn the_tank_must_be_inside_the_hull() {
        let e = rejection(Params {
            tank_y: 1.0,
            ..Params::default()
        });
        assert!(e.contains("tank_x") && e.contains("hull envelope"), "{e}");
        let e = rejection(Params {
            tank_x: 3.0,
            ..Params::default()
        });
        assert!(e.contains("compensating tank"), "{e}");
    }

    #[test]
    fn the_tmv_must_be_lighter_than_the_uuv() {
        let e = rejection(Params {
            m_t: 6000.0,
            ..Params::default()
        });
        assert!(e.contains("`m_t`") && e.contains("payload"), "{e}");
    }

    #[test]
    fn inertias_must_be_plausible_for_the_masses_and_lengths() {
        for (j_u, j_t, name) in [
            (1e7, 2050.0, "J_u"),
            (100.0, 2050.0, "J_u"),
            (9497.4, 1e6, "J_t"),
            (9497.4, 1.0, "J_t"),
        ] {
            let e = rejection(Params {
                J_u: j_u,
                J_t: j_t,
                ..Params::default()
            });
            assert!(
                e.contains(&format!("`{name}`")) && e.contains("pitch inertia"),
                "{e}"
            );
        }
    }

    #[test]
    fn the_displacement_must_be_close_to_neutral_buoyancy() {
        // Issue #11 case 5: V_u = 0 is an error at initialization naming the cause.
        let e = rejection(Params {
            V_u: 0.0,
            ..Params::default()
        });
        assert!(e.contains("`V_u`") && e.contains("neutral buoyancy"), "{e}");
        let e = rejection(Params {
            V_u: 20.0,
            ..Params::default()
        });
        assert!(e.contains("`V_u`"), "{e}");
        // Without hydrostatics the displacement plays no part.
        Params {
            V_u: 0.0,
            hydrostatics_enabled: false,
            ..Params::default()
        }
        .validate()
        .unwrap();
    }

    /// Every mass case of data/paper.json passes the cross-checks at every depth the
    /// studies in studies/*.toml sample (they vary depth0, eta0, vx0 and the pulse only).
    #[test]
    fn every_paper_case_and_study_range_passes_the_cross_checks() {
        for c in MassRatioCase::ALL {
            for depth0 in [2.0, 5.0, 10.0, 30.0, 40.0, 60.0] {
                for eta0 in [0.05f64, 0.1745, 0.3] {
                    Params {
                        depth0,
                        eta0,
                        ..Params::for_mass_ratio(c)
                    }
                    .validate()
                    .unwrap_or_else(|e| panic!("k_m {} at {depth0} m: {e}", c.label()));
                }
            }
            // With a full compensating tank, too.
            Params {
                tank_m0: 1500.0,
                ..Params::for_mass_ratio(c)
            }
            .validate()
            .unwrap();
        }
    }
}

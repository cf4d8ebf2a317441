//! Plant parameters: masses, geometry, hydrodynamic coefficients, environment,
//! initial conditions and solver settings, all SI (angles in rad), declared once in
//! [`Params`].
//!
//! Defaults are the k_m = 5, 10 m case of Chen et al. (2024); the bracket after each
//! field's description gives its provenance (published in the paper's Tables 2–4, or
//! assumed and calibrated to its Table 5), and `docs/physics.md` explains them. The
//! derived geometry is in [`geometry`], the cross-checks in [`checks`], the paper's
//! mass-ratio cases in [`mass_cases`].

use records::Range;
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub mod checks;
pub mod geometry;
pub mod mass_cases;

pub use checks::{BUOYANCY_RATIO_MAX, BUOYANCY_RATIO_MIN, INERTIA_RATIO_MAX, INERTIA_RATIO_MIN};
pub use mass_cases::MassRatioCase;

/// Which model of the hydrostatic load on the exited part of the TMV is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WaterPressureModel {
    /// The paper's Eqs. 74–82: one vertical force ρ g (V2 − h2 S2), S2 = S_t sin(σ+η).
    #[default]
    Paper,
    /// Buoyancy ρ g V2 of the exited part plus the mouth pressure ρ g h2 S_t along −e.
    Exact,
}

records::choice_enum!(
    WaterPressureModel,
    "water_pressure_model",
    [Paper = "paper", Exact = "exact"]
);

/// What the plant does when its state leaves the validity envelope
/// ([`super::validity`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ValidityAction {
    /// Record the flag (and the FMU logs one warning per flag) and go on.
    #[default]
    Warn,
    /// End the advance that raises a flag with an error naming the flag and the time.
    Stop,
}

records::choice_enum!(
    ValidityAction,
    "validity_action",
    [Warn = "warn", Stop = "stop"]
);

records::record! {
    /// All parameters of the coupled plant, SI (angles in rad). Field names are the
    /// serde keys of `resources/parameters.json` and the FMU's parameter names; each
    /// field's unit, range and meaning are declared here once ([`Params::FIELDS`]).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct Params {
        /// UUV mass m_u [paper Table 2].
        m_u: f64 = 5975.0, unit "kg", range Range::open_closed(0.0, 1e8);
        /// TMV mass m_t [paper Table 2].
        m_t: f64 = 1195.0, unit "kg", range Range::open_closed(0.0, 1e8);
        /// UUV pitch moment of inertia J_u about its CoM [paper Table 2].
        J_u: f64 = 9497.4, unit "kg.m2", range Range::open_closed(0.0, 1e10);
        /// TMV pitch moment of inertia J_t about its CoM [paper Table 2].
        J_t: f64 = 2050.0, unit "kg.m2", range Range::open_closed(0.0, 1e10);
        /// Tube mounting angle σ between x_B and the tube axis e; in (0, π): the tube
        /// points out of the upper hull [paper Table 4].
        sigma: f64 = 60f64.to_radians(), unit "rad", display "deg", range Range::open(0.0, std::f64::consts::PI);
        /// Tube bottom o_C in the UUV body frame B, x [assumed, calibrated to Table 5].
        x_sp: f64 = -0.38078, unit "m", range Range::closed(-1e3, 1e3);
        /// Tube bottom o_C in the UUV body frame B, y [assumed, calibrated to Table 5].
        y_sp: f64 = -0.681, unit "m", range Range::closed(-1e3, 1e3);
        /// Stowed TMV CoM distance s0 from the tube bottom along the tube axis [paper Table 4].
        s0: f64 = 0.8866, unit "m", range Range::open_closed(0.0, 1e3);
        /// Tube length, bottom to mouth [assumed: nose flush with the mouth at s0].
        tube_length: f64 = 1.6131, unit "m", range Range::open_closed(0.0, 1e3);
        /// TMV length L_t [assumed].
        tmv_length: f64 = 1.453, unit "m", range Range::open_closed(0.0, 1e3);
        /// TMV CoM measured from its tail along its axis [assumed: mid-length].
        tmv_cg: f64 = 0.7265, unit "m", range Range::open_closed(0.0, 1e3);
        /// TMV diameter d_t [assumed].
        tmv_diameter: f64 = 0.1131, unit "m", range Range::open_closed(0.0, 1e2);
        /// UUV hydrodynamic reference area S [paper Table 4].
        S_ref: f64 = 1.7671, unit "m2", range Range::open_closed(0.0, 1e4);
        /// UUV hull length, the envelope the tube, its mouth and the tank must lie in and
        /// the validity checks use (a cylinder centred on the CoM); `l_ref` is only the
        /// coefficients' reference length [paper Table 4: l = 5 m].
        hull_length: f64 = 5.0, unit "m", range Range::open_closed(0.0, 1e3);
        /// UUV hull diameter D of that envelope; `S_ref` is only the coefficients'
        /// reference area [paper Table 4: S = 1.7671 m² is the frontal area π D²/4 of
        /// D = 1.5 m].
        hull_diameter: f64 = 1.5, unit "m", range Range::open_closed(0.0, 1e2);
        /// UUV hydrodynamic reference length l [paper Table 4].
        l_ref: f64 = 5.0, unit "m", range Range::open_closed(0.0, 1e3);
        /// UUV displaced volume V_u [paper Table 4].
        V_u: f64 = 7.169, unit "m3", range Range::closed(0.0, 1e6);
        /// UUV drag coefficient C_Q0 of C_Q(α) = C_Q0 + C_Qa α + C_Qa2 α²; drag opposes
        /// the motion, so ≥ 0 [calibrated]. The upper bound only keeps the drag finite
        /// (a hull's C_Q0 is below 1; the reliability tests drive the step's work bound
        /// with an absurd 2.7e12).
        C_Q0: f64 = 0.07, unit "1", range Range::closed(0.0, 1e13);
        /// UUV drag coefficient C_Qa (per rad) [calibrated].
        C_Qa: f64 = 0.0, unit "1/rad", range Range::closed(-1e3, 1e3);
        /// UUV drag coefficient C_Qa2 (per rad²) [calibrated].
        C_Qa2: f64 = 0.42627, unit "1/rad2", range Range::closed(-1e3, 1e3);
        /// UUV lift coefficient C_Ya of C_Y(α) = C_Ya α + C_Ya2 α² + C_Ya3 α³ [calibrated].
        C_Ya: f64 = 0.015561, unit "1/rad", range Range::closed(-1e3, 1e3);
        /// UUV lift coefficient C_Ya2 [calibrated].
        C_Ya2: f64 = 0.0, unit "1/rad2", range Range::closed(-1e3, 1e3);
        /// UUV lift coefficient C_Ya3 [calibrated].
        C_Ya3: f64 = 0.0, unit "1/rad3", range Range::closed(-1e3, 1e3);
        /// UUV pitch-moment coefficient C_M0 of C_M(α) = C_M0 + C_Ma α, nose up
        /// positive [calibrated].
        C_M0: f64 = -0.0025174, unit "1", range Range::closed(-1e3, 1e3);
        /// UUV pitch-moment coefficient C_Ma (per rad) [calibrated].
        C_Ma: f64 = 0.0462, unit "1/rad", range Range::closed(-1e3, 1e3);
        /// UUV surge added-mass derivative X_udot (SNAME, ≤ 0; 0: none, as in the paper).
        X_udot: f64 = 0.0, unit "kg", range Range::closed(-1e8, 0.0);
        /// UUV heave added-mass derivative Z_wdot, along y_B (≤ 0).
        Z_wdot: f64 = 0.0, unit "kg", range Range::closed(-1e8, 0.0);
        /// UUV pitch added-mass derivative M_qdot (≤ 0).
        M_qdot: f64 = 0.0, unit "kg.m2", range Range::closed(-1e10, 0.0);
        /// UUV heave–pitch added-mass coupling Z_qdot = M_wdot (force along y_B per unit
        /// pitch acceleration; symmetric in potential flow; 0: none, as in the paper;
        /// `hydro-fit --apply` fills it from a PMM test; bounded like `X_udot`, `Z_wdot`:
        /// up to 1e8 kg at a metre's lever).
        Z_qdot: f64 = 0.0, unit "kg.m", range Range::closed(-1e8, 1e8);
        /// The UUV's fitted C_M(α) already holds the steady Munk moment (steady CFD): the
        /// added mass's velocity wrench leaves out −(a22 − a11) u w while the hydrodynamics
        /// are on (off: the full Kirchhoff wrench, which counts it twice with steady-CFD
        /// coefficients; docs/physics.md).
        munk_in_fit: bool = false;
        /// TMV added mass on: cross-flow strip theory on its exited length while it leaves
        /// the tube, and its free-body added mass after the exit (off: none, as in the paper).
        tmv_added_mass: bool = false;
        /// TMV cross-flow added-mass coefficient C_a of a = C_a ρ π d_t²/4 per metre
        /// [slender-body theory: 1 for a circular section; used when `tmv_added_mass`].
        tmv_Ca: f64 = 1.0, unit "1", range Range::closed(0.0, 10.0);
        /// TMV axial added-mass coefficient k₁ of ρ ∇_t [Lamb's k₁ of a prolate spheroid of
        /// the default TMV's slenderness L_t/d_t = 12.85; used when `tmv_added_mass`].
        tmv_k1: f64 = 0.013935, unit "1", range Range::closed(0.0, 1.0);
        /// TMV axial drag coefficient on its cross-section [assumed].
        C_Dt: f64 = 0.3, unit "1", range Range::closed(0.0, 1e2);
        /// TMV cross-flow drag coefficient per unit length on its diameter [assumed].
        C_Nt: f64 = 1.2, unit "1", range Range::closed(0.0, 1e2);
        /// Hydrostatic load on the exited TMV part: paper (Eqs. 74-82) or exact.
        water_pressure_model: WaterPressureModel = WaterPressureModel::Paper;
        /// Water density ρ [our analysis: ρ V_u equals the system mass at 1000].
        rho: f64 = 1000.0, unit "kg/m3", range Range::closed(0.0, 2e4);
        /// Gravitational acceleration g.
        g: f64 = 9.81, unit "m/s2", range Range::closed(0.0, 1e2);
        /// Initial depth of the UUV CoM below the free surface (y0 = −depth0) [paper §4.1].
        depth0: f64 = 10.0, unit "m", range Range::open_closed(0.0, 1.2e4);
        /// Initial UUV CoM x in the inertial frame A.
        x0: f64 = 0.0, unit "m", range Range::closed(-1e7, 1e7);
        /// Initial UUV CoM velocity x in A [paper Table 3].
        vx0: f64 = 0.8, unit "m/s", range Range::closed(-1e2, 1e2);
        /// Initial UUV CoM velocity y in A.
        vy0: f64 = 0.0, unit "m/s", range Range::closed(-1e2, 1e2);
        /// Initial UUV pitch angle η0 [paper Table 3].
        eta0: f64 = 10f64.to_radians(), unit "rad", display "deg", range Range::open(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        /// Initial UUV pitch rate.
        etad0: f64 = 0.0, unit "rad/s", display "deg/s", range Range::closed(-1e2, 1e2);
        /// Compensating tank: water CoM x_b in the UUV body frame B [assumed: at the
        /// tube bottom o_C, so the water taken in replaces the ejected TMV's weight close
        /// to where it was carried and the trim moment stays small].
        tank_x: f64 = -0.38078, unit "m", range Range::closed(-1e3, 1e3);
        /// Compensating tank: water CoM y_b in B [assumed: at the tube bottom o_C].
        tank_y: f64 = -0.681, unit "m", range Range::closed(-1e3, 1e3);
        /// Compensating tank capacity [assumed: more than the k_m = 5 TMV's 1195 kg].
        tank_capacity: f64 = 1500.0, unit "kg", range Range::closed(0.0, 1e8);
        /// Water in the compensating tank at t = 0 [assumed: empty, so the paper's
        /// Table 5 is unchanged].
        tank_m0: f64 = 0.0, unit "kg", range Range::closed(0.0, 1e8);
        /// Largest flooding or blowing rate of the compensating tank [assumed].
        q_max: f64 = 200.0, unit "kg/s", range Range::closed(0.0, 1e6);
        /// Hydrodynamic loads on (UUV polynomials, TMV drag).
        hydrodynamics_enabled: bool = true;
        /// Hydrostatic loads on (gravity, buoyancy, water pressure).
        hydrostatics_enabled: bool = true;
        /// Integrator relative tolerance (a master's fmi2SetupExperiment tolerance
        /// replaces it).
        rtol: f64 = 1e-9, unit "1", range Range::open(0.0, 0.1);
        /// Integrator absolute tolerance.
        atol: f64 = 1e-12, unit "1", range Range::closed(0.0, 1.0);
        /// Work bound of one advance (one FMU DoStep): the most right-hand-side
        /// evaluations it may take before it gives up and leaves the plant where it was
        /// (the FMU returns fmi2Discard). A bound on work, not on the clock; the whole
        /// reference scenario takes a few hundred (docs/performance.md).
        max_rhs_per_advance: u32 = 1_000_000, range Range::closed(100.0, 1e9);
        /// Largest |α| of the UUV's hydrodynamic polynomials: beyond it the loads blend
        /// into the cross-flow model (`alpha_blend`, `C_dc`) and the flag
        /// `alpha_out_of_range` is raised (beyond the fitted data) [paper: the CFD
        /// α-sweep that C_Q, C_Y, C_M were fitted to spans ±15°; docs/physics.md].
        alpha_fit_max: f64 = 15f64.to_radians(), unit "rad", display "deg", range Range::open_closed(0.0, std::f64::consts::PI);
        /// Loads beyond the fitted α range from the slender-body cross-flow model (blended
        /// in over `alpha_blend`, valid to ±180°); off: the polynomials extrapolated, as in
        /// the paper (its Table 5 separation reaches |α| = 85°, so the default keeps them).
        alpha_crossflow: bool = false;
        /// Width of the band beyond `alpha_fit_max` over which the UUV's polynomials blend
        /// (value and slope continuous) into the slender-body cross-flow model valid to
        /// ±180° [assumed: a short extrapolation of the fit; docs/physics.md].
        alpha_blend: f64 = 5f64.to_radians(), unit "rad", display "deg", range Range::open_closed(0.0, std::f64::consts::PI);
        /// Cross-flow drag coefficient C_dc of the UUV's hull section (on its diameter,
        /// per metre of `hull_length`) in the large-α model [Hoerner, Fluid-Dynamic Drag
        /// (1965), circular cylinder, subcritical: 1.2; assumed].
        C_dc: f64 = 1.2, unit "1", range Range::closed(0.0, 1e2);
        /// What the plant does when a validity flag is first raised: warn (record it,
        /// log one warning, go on) or stop (the step ends with an error naming the flag).
        validity_action: ValidityAction = ValidityAction::Warn;
    }
}

/// A parameter set that cannot describe a physical plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// A field outside its declared range.
    #[error("parameter `{field}` = {value} {requirement}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: String,
    },
    /// Fields that contradict each other.
    #[error("inconsistent parameters: {0}")]
    Inconsistent(String),
    /// A parameter file that cannot be read.
    #[error("cannot read parameters: {0}")]
    Parse(String),
}

impl Params {
    /// Parse a JSON object of parameters (a UTF-8 byte-order mark is skipped): absent
    /// fields take their defaults, an unknown key or a value of the wrong kind is an
    /// error naming the key, and the result is validated.
    pub fn from_json(text: &str) -> Result<Self, ParamError> {
        let p: Params = records::from_json(text, "parameter").map_err(ParamError::Parse)?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as the JSON of `resources/parameters.json` (every field, in
    /// declaration order).
    pub fn to_json(&self) -> String {
        records::to_json(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defaults marked [paper …] are data/paper.json's numbers (the k_m = 5 case at
    /// the first depth of the depth series), not copies that could drift.
    #[test]
    fn published_defaults_are_the_papers() {
        let d = crate::physics::paper::data();
        let p = Params::default();
        let k5 = d.mass_case(5).unwrap();
        let t4 = d.table4;
        let pairs = [
            ("m_u", p.m_u, k5.m_u),
            ("m_t", p.m_t, k5.m_t),
            ("J_u", p.J_u, k5.J_u),
            ("J_t", p.J_t, k5.J_t),
            ("sigma", p.sigma, t4.sigma_deg.to_radians()),
            ("s0", p.s0, t4.s0_m),
            ("S_ref", p.S_ref, t4.S_ref_m2),
            ("l_ref", p.l_ref, t4.l_ref_m),
            ("V_u", p.V_u, t4.V_u_m3),
            ("x0", p.x0, t4.x0_m),
            ("vx0", p.vx0, t4.vx0_mps),
            ("vy0", p.vy0, t4.vy0_mps),
            ("eta0", p.eta0, t4.eta0_deg.to_radians()),
            ("etad0", p.etad0, t4.etad0_radps),
            ("depth0", p.depth0, d.scenario.depths_m[0]),
        ];
        for (name, ours, paper) in pairs {
            assert_eq!(ours, paper, "{name}");
        }
    }

    #[test]
    fn json_is_an_object_by_name_with_clear_messages() {
        let err = |t: &str| Params::from_json(t).unwrap_err().to_string();
        assert!(
            err("[1, 2, 3]").contains("expected a JSON object"),
            "{}",
            err("[1,2,3]")
        );
        assert!(err(r#"{"m_uu": 1}"#).contains("unknown parameter `m_uu`"));
        assert!(err(r#"{"m_u": "heavy"}"#).contains("parameter `m_u`: expected a number"));
        assert!(err(r#"{"m_u": -1}"#).contains("`m_u` = -1 must be"));
        assert!(err(r#"{"water_pressure_model": 2}"#).contains("water_pressure_model"));
        assert!(err(r#"{"hydrostatics_enabled": 1}"#).contains("true or false"));
        let by_index = Params::from_json(r#"{"water_pressure_model": 1}"#).unwrap();
        let by_name = Params::from_json("\u{feff}{\"water_pressure_model\": \"exact\"}").unwrap();
        assert_eq!(by_index.water_pressure_model, WaterPressureModel::Exact);
        assert_eq!(by_index, by_name);
        let round = Params::from_json(&Params::default().to_json()).unwrap();
        assert_eq!(round, Params::default());
    }

    #[test]
    fn binary_round_trip_keeps_every_field() {
        let p = Params {
            water_pressure_model: WaterPressureModel::Exact,
            ..Params::default()
        };
        let b = bincode::serialize(&p).unwrap();
        assert_eq!(bincode::deserialize::<Params>(&b).unwrap(), p);
    }

    #[test]
    fn every_field_has_a_description_and_a_range_holding_its_default() {
        let p = Params::default();
        for f in Params::FIELDS {
            assert!(!f.description.trim().is_empty(), "{}", f.name);
            f.check((f.get)(&p))
                .unwrap_or_else(|e| panic!("{}: {e}", f.name));
        }
    }
    #[test]
    fn validity_action_is_a_choice_by_name_or_index() {
        let by_index = Params::from_json(r#"{"validity_action": 1}"#).unwrap();
        let by_name = Params::from_json(r#"{"validity_action": "stop"}"#).unwrap();
        assert_eq!(by_index.validity_action, ValidityAction::Stop);
        assert_eq!(by_index, by_name);
        let e = Params::from_json(r#"{"validity_action": 2}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("validity_action"), "{e}");
        let b = bincode::serialize(&by_name).unwrap();
        assert_eq!(bincode::deserialize::<Params>(&b).unwrap(), by_name);
    }
}

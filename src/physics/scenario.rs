//! The paper's separation study (§4.1): 0.3 s stowed cruise at trim, a 0.06 s
//! rectangular separation pulse, coast to the exit, then 0.3 s of the UUV alone.

use super::hybrid::{Event, Phase};
use super::loads::Inputs;
use super::params::{MassRatioCase, Params};
use super::plant::{Plant, PlantError};
use super::report::Report;
use super::trim::{trim_at, Trim, TrimError};

/// Timeline and pulse of one separation run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Plant parameters (initial depth, velocity and pitch included).
    pub params: Params,
    /// Stowed cruise before the pulse, s.
    pub cruise: f64,
    /// Separation pulse magnitude f, N.
    pub pulse_force: f64,
    /// Separation pulse duration t_h, s.
    pub pulse_duration: f64,
    /// How long to go on after the exit, s.
    pub after_exit: f64,
    /// Output sampling interval, s (also the advance chunk).
    pub sample_dt: f64,
    /// Give up if the TMV has not left the tube this long after release, s.
    pub max_in_tube: f64,
}

impl Scenario {
    /// The paper's run for a mass-ratio case at a depth (other parameters default).
    pub fn paper(case: MassRatioCase, depth: f64) -> Self {
        let mut params = Params::for_mass_ratio(case);
        params.depth0 = depth;
        let sc = super::paper::data().scenario;
        Self {
            params,
            cruise: sc.fire_time_s,
            pulse_force: case.pulse_force(),
            pulse_duration: sc.pulse_duration_s,
            after_exit: sc.after_exit_s,
            sample_dt: 1e-3,
            max_in_tube: 20.0,
        }
    }
}

/// What a scenario run produced.
#[derive(Debug, Clone)]
pub struct ScenarioResult {
    /// The cruise trim at η0; its T and M_δe are held throughout the run.
    pub trim: Trim,
    /// The plant's report at t = 0 and after every chunk (of at most `sample_dt`).
    pub samples: Vec<Report>,
    /// Events located during the run (release, bottom stop, nose at mouth, exit, ...), in
    /// time order.
    pub events: Vec<Event>,
    /// The plant at the end of the run (metrics, integrator counters).
    pub final_plant: Plant,
    /// Most negative pitch rate seen from release to the end, rad/s.
    pub min_pitch_rate: f64,
}

/// Why a scenario run failed.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// No cruise trim at the initial pitch η0.
    #[error(transparent)]
    Trim(#[from] TrimError),
    /// The plant rejected its parameters or inputs, or failed to advance.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The TMV had not left the tube `max_in_tube` (s, the payload) after release.
    #[error("the TMV did not leave the tube within {0} s of release")]
    NoExit(f64),
}

/// Run a scenario, advancing in chunks of `sample_dt` (the pulse edges and the end are
/// chunk boundaries) and sampling the outputs after every chunk.
pub fn run(sc: &Scenario) -> Result<ScenarioResult, ScenarioError> {
    let trim = trim_at(&sc.params, sc.params.eta0)?;
    let mut plant = Plant::new(sc.params.clone())?;
    let base = trim.inputs();
    let mut samples = vec![plant.report()];
    let mut events = Vec::new();
    let mut min_rate = f64::INFINITY;
    let mut go =
        |plant: &mut Plant, t_end: f64, u: Inputs, until_exit: bool| -> Result<(), ScenarioError> {
            plant.set_inputs(u)?;
            while plant.time() < t_end {
                let t_next = (plant.time() + sc.sample_dt).min(t_end);
                events.extend(plant.advance(t_next)?);
                let o = plant.report();
                if plant.phase() != Phase::Stowed {
                    min_rate = min_rate.min(o.uuv.pitch_rate);
                }
                samples.push(o);
                if until_exit && plant.phase() == Phase::Separated {
                    break;
                }
            }
            Ok(())
        };
    let t_pulse_end = sc.cruise + sc.pulse_duration;
    go(&mut plant, sc.cruise, base, false)?;
    go(
        &mut plant,
        t_pulse_end,
        Inputs {
            f_sep: sc.pulse_force,
            ..base
        },
        false,
    )?;
    if plant.phase() != Phase::Separated {
        go(&mut plant, sc.cruise + sc.max_in_tube, base, true)?;
    }
    let t_exit = plant.metrics().t_exit;
    if !t_exit.is_finite() {
        return Err(ScenarioError::NoExit(sc.max_in_tube));
    }
    go(&mut plant, t_exit + sc.after_exit, base, false)?;
    Ok(ScenarioResult {
        trim,
        samples,
        events,
        final_plant: plant,
        min_pitch_rate: min_rate,
    })
}

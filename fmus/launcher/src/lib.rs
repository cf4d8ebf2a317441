//! The launch tube's separation force f_sep(t), exported as the `Launcher` FMU: the
//! pulse arithmetic of [`pulse`] and the state of [`launcher`], adapted to the
//! `fmi-export` layer. This file is the only one that knows FMI: value references
//! (pinned) and the life cycle.
//!
//! One pulse of peak force F and duration T starting at t_s; the table of shape 3
//! ([`Table`]) is read from the FMU's resources at instantiation (its times are τ in s,
//! its forces N; `pulse_force`, `pulse_duration` and `rise_time` do not apply to it).

pub mod launcher;
pub mod pulse;

use fmi_export::{
    record_variables, Causality, DefaultExperiment, DiscreteStates, Experiment, InstantiateContext,
    Logger, Model, ModelError, ModelInfo, StepError, VarType, Variability, Variable,
};

pub use launcher::{Inputs, Launcher, Params};
pub use pulse::{Pulse, Shape, Table, TABLE_FILE};

/// Value references of the parameters ([`Params`] fields), by name.
pub const PARAMETER_VRS: &[(u32, &str)] = &[
    (0, "shape"),
    (1, "pulse_force"),
    (2, "pulse_duration"),
    (3, "rise_time"),
    (4, "fire_time"),
];

/// Value references of the inputs ([`Inputs`] fields), by name.
pub const INPUT_VRS: &[(u32, &str)] = &[(5, "fire"), (6, "f_ext")];

fn edit_params(m: &mut Launcher, f: &dyn Fn(&mut Params)) {
    f(&mut m.params)
}

fn edit_inputs(m: &mut Launcher, f: &dyn Fn(&mut Inputs)) {
    f(&mut m.inputs)
}

/// An output computed from the launcher's state (no input enters it directly; `f_sep`
/// adds `f_ext`).
fn output(
    vr: u32,
    name: &'static str,
    ty: VarType,
    unit: &'static str,
    description: &'static str,
    get: fn(&Launcher) -> f64,
) -> Variable<Launcher> {
    Variable::new(vr, name, ty, Causality::Output, get)
        .unit(unit, "")
        .describe(description)
        .depends_on(&[])
}

/// The variable table, in value-reference order.
pub fn variables() -> Vec<Variable<Launcher>> {
    let mut v = record_variables(
        PARAMETER_VRS,
        Causality::Parameter,
        |m: &Launcher| &m.params,
        edit_params,
    );
    v.extend(record_variables(
        INPUT_VRS,
        Causality::Input,
        |m: &Launcher| &m.inputs,
        edit_inputs,
    ));
    v.extend([
        output(
            7,
            "f_sep",
            VarType::Real,
            "N",
            "Separation force at the end of the step (right-continuous at the pulse edges)",
            Launcher::f_sep,
        )
        .depends_on(&["f_ext"]),
        output(
            8,
            "impulse",
            VarType::Real,
            "N.s",
            "Impulse delivered so far: the exact integral of f_sep",
            Launcher::impulse,
        ),
        output(
            9,
            "fired",
            VarType::Boolean,
            "",
            "Whether the pulse has fired",
            |m| f64::from(u8::from(m.t_fired.is_some())),
        ),
        output(
            10,
            "pulse_start_time",
            VarType::Real,
            "s",
            "Start of the pulse (fire_time until it fires); land a communication point here",
            Launcher::pulse_start_time,
        )
        .variability(Variability::Discrete),
        output(
            11,
            "pulse_end_time",
            VarType::Real,
            "s",
            "End of the pulse (pulse_start_time + its duration); land a communication point here",
            Launcher::pulse_end_time,
        )
        .variability(Variability::Discrete),
    ]);
    v.sort_by_key(|x| x.value_reference);
    v
}

impl Model for Launcher {
    type State = Launcher;
    // 3: parameters and inputs as declared records; the shape an enum.
    const STATE_VERSION: u32 = 3;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.001,
            }),
            ..ModelInfo::new(
                "Launcher",
                "Separation force f_sep(t) of the launch tube: one rectangular, half-sine, trapezoid or tabulated pulse",
                format!("fmu-launcher {}", env!("CARGO_PKG_VERSION")),
            )
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        variables()
    }

    fn instantiate(ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        let table = match &ctx.resource_dir {
            Some(dir) => load_table(&dir.join(TABLE_FILE))?,
            None => None,
        };
        Ok(Launcher {
            table,
            ..Launcher::default()
        })
    }

    fn enter_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.validate()?;
        self.start(experiment.start_time);
        Ok(())
    }

    fn exit_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.validate()?;
        self.start(experiment.start_time);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Logger<'_>) -> Result<(), StepError> {
        self.step(t, h);
        Ok(())
    }

    /// FMI 3.0 Event Mode: nothing to settle; the pulse's next edge is the time event.
    fn update_discrete_states(
        &mut self,
        t: f64,
        _log: &Logger<'_>,
    ) -> Result<DiscreteStates, ModelError> {
        Ok(DiscreteStates {
            next_event_time: self.next_edge_after(t),
            ..DiscreteStates::default()
        })
    }

    fn reset(&mut self) {
        // The table stays: it was read at instantiation.
        let table = self.table.take();
        *self = Launcher {
            table,
            ..Launcher::default()
        };
    }

    fn save_state(&self) -> Launcher {
        self.clone()
    }

    fn validate_state(s: &Launcher) -> Result<(), String> {
        s.validate_state()
    }

    fn restore_state(&mut self, s: &Launcher) {
        *self = s.clone();
    }
}

/// The table in `path`, None if there is no such file; an unreadable or invalid file
/// is an error naming it (the FMU was shipped broken).
fn load_table(path: &std::path::Path) -> Result<Option<Table>, ModelError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Table::parse(&text)
            .map(Some)
            .map_err(|e| ModelError(format!("{}: {e}", path.display()))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(ModelError(format!("cannot read {}: {e}", path.display()))),
    }
}

fmi_export::export_fmu!(Launcher);

#[cfg(test)]
mod tests {
    use super::*;

    fn pulse(shape: Shape) -> Pulse<'static> {
        Pulse {
            shape,
            force: 145_600.0,
            duration: 0.06,
            rise_time: 0.005,
            table: None,
        }
    }

    #[test]
    fn total_impulses_are_exact() {
        let (f, t) = (145_600.0, 0.06);
        assert_eq!(pulse(Shape::Rectangular).total_impulse(), f * t);
        let hs = pulse(Shape::HalfSine).total_impulse();
        assert!((hs - 2.0 / std::f64::consts::PI * f * t).abs() <= 1e-12 * hs);
        let tr = pulse(Shape::Trapezoid).total_impulse();
        assert!((tr - f * (t - 0.005)).abs() <= 1e-12 * tr);
    }

    #[test]
    fn impulse_is_the_integral_of_the_force() {
        for shape in [Shape::Rectangular, Shape::HalfSine, Shape::Trapezoid] {
            let p = pulse(shape);
            let n = 60_000;
            let dt = 0.08 / n as f64;
            let mut sum = 0.0;
            for k in 0..n {
                let tau = (k as f64 + 0.5) * dt - 0.01;
                sum += p.force_at(tau, 0.0) * dt;
                let exact = p.impulse_at(tau + dt / 2.0, 0.0);
                assert!(
                    (sum - exact).abs() <= 1e-3 * p.total_impulse() + 1e-9,
                    "{shape:?} {tau}"
                );
            }
        }
    }

    #[test]
    fn edges_are_right_continuous() {
        let p = pulse(Shape::Rectangular);
        assert_eq!(p.force_at(0.0, 0.0), 145_600.0);
        assert_eq!(p.force_at(0.06, 0.0), 0.0);
        assert_eq!(p.force_at(-1e-18, 1e-12), 145_600.0);
        assert_eq!(p.force_at(0.06 - 1e-17, 1e-12), 0.0);
    }

    #[test]
    fn validation_names_the_field() {
        let mut p = pulse(Shape::Trapezoid);
        p.rise_time = 0.031;
        assert!(p.validate().unwrap_err().contains("rise_time"));
        p.shape = Shape::Rectangular;
        assert!(p.validate().is_ok());
        let mut l = Launcher::default();
        l.params.pulse_duration = 0.0;
        assert!(l.validate().unwrap_err().contains("pulse_duration"));
        l.params.pulse_duration = 0.06;
        l.params.pulse_force = -1.0;
        assert!(l.validate().unwrap_err().contains("pulse_force"));
    }

    #[test]
    fn fires_once_on_the_timer_or_a_rising_edge() {
        let mut l = Launcher::default();
        l.start(0.0);
        let h = 1e-3;
        let mut fired_at = None;
        for k in 0..400 {
            l.step(k as f64 * h, h);
            if fired_at.is_none() && l.t_fired.is_some() {
                fired_at = Some(k);
            }
        }
        assert_eq!(l.t_fired, Some(0.3));
        assert_eq!(l.impulse(), 145_600.0 * 0.06);
        // A rising edge before the timer fires at that communication point, once.
        let mut l = Launcher::default();
        l.start(0.0);
        l.step(0.0, 0.1);
        l.inputs.fire = true;
        l.step(0.1, 0.1);
        assert_eq!(l.t_fired, Some(0.1));
        l.inputs.fire = false;
        l.step(0.2, 0.1);
        l.inputs.fire = true;
        l.step(0.3, 0.1);
        assert_eq!(l.t_fired, Some(0.1));
        assert_eq!(l.f_sep(), 0.0);
    }

    /// The time events announced in FMI 3.0 Event Mode: the pulse's start, then its end,
    /// then none; none for a launcher that fires only on its input.
    #[test]
    fn the_next_time_event_is_the_next_pulse_edge() {
        let mut l = Launcher::default();
        l.start(0.0);
        assert_eq!(l.next_edge_after(0.0), Some(0.3));
        l.step(0.0, 0.3);
        assert_eq!(l.t_fired, Some(0.3));
        assert_eq!(l.next_edge_after(0.3), Some(0.3 + 0.06));
        l.step(0.3, 0.06);
        assert_eq!(l.next_edge_after(0.36), None);
        let mut l = Launcher::default();
        l.params.fire_time = -1.0; // the timer is off
        l.start(0.0);
        assert_eq!(l.next_edge_after(0.0), None);
    }

    fn table(text: &str) -> Table {
        Table::parse(text).unwrap()
    }

    #[test]
    fn table_parses_header_comments_and_names_bad_lines() {
        let t = table("# c\n\ntime, force\n0, 0\n0.01, 10\n");
        assert_eq!(t.points, vec![(0.0, 0.0), (0.01, 10.0)]);
        let e = Table::parse("time,force\n0,0\n0.1,x\n").unwrap_err();
        assert!(e.contains("line 3"), "{e}");
        let e = Table::parse("0,0\n0.1,1,2\n").unwrap_err();
        assert!(e.contains("line 2"), "{e}");
        for (bad, what) in [
            ("0,0\n", "at least 2"),
            ("0.2,0\n0.1,1\n", "before the previous"),
            ("-0.1,0\n0.1,1\n", ">= 0"),
            ("0,0\n0.1,-1\n", "force"),
            ("0,0\n0.1,1\n0.1,2\n0.1,3\n", "more than twice"),
            ("0.1,0\n0.1,1\n", "positive duration"),
            ("0,0\n0.1,inf\n", "finite"),
        ] {
            let e = Table::parse(bad).unwrap_err();
            assert!(e.contains(what), "{bad:?}: {e}");
        }
    }

    #[test]
    fn table_is_piecewise_linear_with_jumps_and_its_impulse_exact() {
        // A step up at 0.01 (a time given twice), a ramp down to 0.03, a tail.
        let t = table("0,0\n0.01,100\n0.01,300\n0.03,100\n0.05,100\n");
        assert_eq!(t.duration(), 0.05);
        assert_eq!(t.force_at(-0.001, 0.0), 0.0);
        assert_eq!(t.force_at(0.005, 0.0), 50.0);
        assert_eq!(t.force_at(0.01, 0.0), 300.0); // right-continuous at the jump
        assert_eq!(t.force_at(0.01 - 1e-15, 1e-12), 300.0);
        assert!((t.force_at(0.02, 0.0) - 200.0).abs() < 1e-9);
        assert_eq!(t.force_at(0.05, 0.0), 0.0); // 0 from the last time on
        let total = 0.01 * 100.0 / 2.0 + 0.02 * (300.0 + 100.0) / 2.0 + 0.02 * 100.0;
        assert!((t.impulse_at(1.0, 0.0) - total).abs() <= 1e-12 * total);
        assert!((t.impulse_at(0.02, 0.0) - (0.5 + 0.01 * (300.0 + 200.0) / 2.0)).abs() < 1e-12);
        assert_eq!(t.impulse_at(-1.0, 0.0), 0.0);
        // The integral of the force, by a fine midpoint sum.
        let n = 50_000;
        let dt = 0.06 / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            sum += t.force_at((k as f64 + 0.5) * dt, 0.0) * dt;
            let exact = t.impulse_at((k + 1) as f64 * dt, 0.0);
            assert!((sum - exact).abs() <= 1e-3 * total, "{k}");
        }
    }

    #[test]
    fn the_shipped_table_is_the_default_trapezoid() {
        let t = table(include_str!("../resources/pulse_table.csv"));
        let mut l = Launcher {
            table: Some(t),
            ..Launcher::default()
        };
        l.params.shape = Shape::Table;
        let p = l.pulse();
        assert_eq!(p.duration, 0.06);
        assert!(p.validate().is_ok());
        let trap = pulse(Shape::Trapezoid);
        assert!((p.total_impulse() - trap.total_impulse()).abs() <= 1e-12 * trap.total_impulse());
        for k in 0..=700 {
            let tau = k as f64 * 1e-4 - 0.005;
            assert!(
                (p.force_at(tau, 0.0) - trap.force_at(tau, 0.0)).abs() <= 1e-9,
                "{tau}"
            );
        }
        // Without a table, shape 3 is refused naming the file.
        let mut l = Launcher::default();
        l.params.shape = Shape::Table;
        assert!(l.pulse().validate().unwrap_err().contains(TABLE_FILE));
    }

    /// The defaults marked [paper …] are data/paper.json's (the k_m = 5 pulse of the
    /// paper's scenario).
    #[test]
    fn published_defaults_are_the_papers() {
        let paper: serde_json::Value = serde_json::from_str(include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/paper.json"
        )))
        .unwrap();
        let k5 = paper["mass_cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["k_m"] == 5)
            .unwrap();
        let d = Params::default();
        assert_eq!(Some(d.pulse_force), k5["pulse_force"].as_f64());
        assert_eq!(
            Some(d.pulse_duration),
            paper["scenario"]["pulse_duration_s"].as_f64()
        );
        assert_eq!(Some(d.fire_time), paper["scenario"]["fire_time_s"].as_f64());
    }

    #[test]
    fn every_declared_field_has_one_value_reference() {
        fmi_export::check_record_map::<Params>(PARAMETER_VRS).unwrap();
        fmi_export::check_record_map::<Inputs>(INPUT_VRS).unwrap();
    }

    #[test]
    fn variables_have_distinct_references_from_zero() {
        let vars = variables();
        for (i, v) in vars.iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}

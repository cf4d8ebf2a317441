//! The FMI 3.0 archive of the plant loaded and stepped by a second, independent master,
//! the Rust `fmi` crate's FMI 3.0 importer (its own modelDescription parser and
//! loader), with event mode and early return (issue #15): the reference scenario
//! stops at the plant's events, at the native core's event times, and ends on the
//! native core's state.
//!
//! Needs `target/fmu/fmi3/UuvTmvSeparation.fmu` (`cargo run --release -p fmu-build`,
//! which `scripts/test.sh` runs first), or the path in UUVTMV_FMU3.

use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
use fmi::EventFlags;
use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::{EventKind, Inputs, Params, Phase, Plant};

fn vr(name: &str) -> u32 {
    uuv_tmv_fmu::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

fn fmu_path() -> String {
    std::env::var("UUVTMV_FMU3").unwrap_or_else(|_| {
        format!(
            "{}/../../target/fmu/fmi3/UuvTmvSeparation.fmu",
            env!("CARGO_MANIFEST_DIR")
        )
    })
}

const STEP: f64 = 1e-2;
const STOP: f64 = 0.8;

fn pulse(t: f64) -> f64 {
    if (0.3 - 1e-12..0.36 - 1e-12).contains(&t) {
        145_600.0
    } else {
        0.0
    }
}

#[test]
fn rust_fmi3_importer_stops_at_the_plants_events_and_ends_like_the_native_core() {
    let path = fmu_path();
    assert!(
        std::path::Path::new(&path).exists(),
        "{path} is missing: run `cargo run --release -p fmu-build` first"
    );
    let import: Fmi3Import = fmi::import::from_path(&path).expect("import the FMU");
    let mut inst = import
        .instantiate_cs("rust-fmi3-importer", false, false, true, true, &[])
        .expect("instantiate");
    assert_eq!(inst.get_version(), "3.0");
    inst.enter_initialization_mode(None, 0.0, None)
        .expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut flags = EventFlags::default();
    inst.update_discrete_states(&mut flags).expect("update");
    assert!(!flags.discrete_states_need_update);
    inst.enter_step_mode().expect("step mode");
    let mut trim = [0.0; 2];
    inst.get_float64(&[vr("T_trim"), vr("M_elev_trim")], &mut trim)
        .expect("trim");
    inst.set_float64(&[vr("T_thrust"), vr("M_elev")], &trim)
        .expect("set trim");

    // The native core over the same communication points, with its events.
    let p = Params::default();
    let t = trim_at(&p, p.eta0).unwrap();
    assert_eq!(trim, [t.thrust, t.elevator_moment]);
    let mut plant = Plant::new(p).unwrap();
    let mut native_events = Vec::new();
    let mut k = 1;
    let mut now = 0.0;
    while now < STOP - 1e-12 {
        plant
            .set_inputs(Inputs {
                f_sep: pulse(now),
                ..t.inputs()
            })
            .unwrap();
        let events = plant.advance(k as f64 * STEP).unwrap();
        native_events.extend(
            events
                .into_iter()
                .filter(|e| !matches!(e.kind, EventKind::Release | EventKind::LeaveStop)),
        );
        now = k as f64 * STEP;
        k += 1;
    }
    assert_eq!(plant.phase(), Phase::Separated);

    // The FMU, stopping where it says.
    let mut stops = Vec::new();
    let (mut now, mut k) = (0.0, 1);
    while now < STOP - 1e-12 {
        inst.set_float64(&[vr("f_sep")], &[pulse(now)])
            .expect("set f_sep");
        let target = k as f64 * STEP;
        let (mut need, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        inst.do_step(
            now,
            target - now,
            true,
            &mut need,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .expect("do_step");
        assert!(!terminate);
        if need {
            inst.enter_event_mode().expect("event mode");
            inst.update_discrete_states(&mut flags).expect("update");
            assert!(!flags.discrete_states_need_update);
            inst.enter_step_mode().expect("step mode");
        }
        if early {
            assert!(need && now < last && last < target, "{now} {last} {target}");
            stops.push(last);
            now = last;
        } else {
            assert_eq!(last, target);
            now = target;
            k += 1;
        }
    }
    let native_times: Vec<f64> = native_events
        .iter()
        .filter(|e| e.t < k as f64 * STEP)
        .map(|e| e.t)
        .collect();
    assert!(!stops.is_empty(), "no early return");
    // Every stop is a native event (events on a communication point need no early return).
    for s in &stops {
        assert!(
            native_times.iter().any(|t| (t - s).abs() <= 1e-9),
            "stop at {s} s is no native event: {native_events:?}"
        );
    }
    let exit = native_events
        .iter()
        .find(|e| e.kind == EventKind::Exit)
        .expect("an exit");
    assert!(stops.iter().any(|s| (s - exit.t).abs() <= 1e-9));
    let names = [
        "x_u", "y_u", "eta", "vx_u", "vy_u", "etad", "t_exit", "d_eta",
    ];
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let mut got = vec![0.0; names.len()];
    inst.get_float64(&vrs, &mut got).expect("outputs");
    let o = plant.report();
    let want = [
        o.uuv.position[0],
        o.uuv.position[1],
        o.uuv.pitch,
        o.uuv.velocity[0],
        o.uuv.velocity[1],
        o.uuv.pitch_rate,
        o.metrics.t_exit,
        o.metrics.d_eta,
    ];
    for ((n, g), w) in names.iter().zip(&got).zip(want) {
        assert!(
            (g - w).abs() <= 1e-12 * w.abs().max(1.0),
            "{n}: FMU {g} vs native {w}"
        );
    }
    let mut phase = [0];
    inst.get_int32(&[vr("phase")], &mut phase).expect("phase");
    assert_eq!(phase[0], 2);
}

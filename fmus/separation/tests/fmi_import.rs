//! The packaged FMU loaded and stepped by the Rust `fmi` crate's importer: the reference
//! scenario agrees with the native core to 1e-9 (issue #3).
//!
//! Needs `target/fmu/UuvTmvSeparation.fmu` (`cargo run --release -p fmu-build`, which
//! `scripts/test.sh` runs first), or the path in UUVTMV_FMU.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::{Inputs, Params, Phase, Plant};

fn vr(name: &str) -> u32 {
    uuv_tmv_fmu::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

fn fmu_path() -> String {
    std::env::var("UUVTMV_FMU").unwrap_or_else(|_| {
        format!(
            "{}/../../target/fmu/UuvTmvSeparation.fmu",
            env!("CARGO_MANIFEST_DIR")
        )
    })
}

const STEP: f64 = 1e-3;
const STOP_STEPS: usize = 800;

fn pulse(k: usize) -> f64 {
    if (300..360).contains(&k) {
        145_600.0
    } else {
        0.0
    }
}

#[test]
fn rust_fmi_importer_runs_the_reference_scenario_like_the_native_core() {
    let path = fmu_path();
    assert!(
        std::path::Path::new(&path).exists(),
        "{path} is missing: run `cargo run --release -p fmu-build` first"
    );
    let import: Fmi2Import = fmi::import::from_path(&path).expect("import the FMU");
    let mut inst = import
        .instantiate_cs("rust-importer", false, false)
        .expect("instantiate");
    assert_eq!(inst.get_version(), "2.0");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut trim = [0.0; 2];
    inst.get_real(&[vr("T_trim"), vr("M_elev_trim")], &mut trim)
        .expect("trim");
    inst.set_real(&[vr("T_thrust"), vr("M_elev")], &trim)
        .expect("set trim");

    // The native core, stepped the same way.
    let p = Params::default();
    let t = trim_at(&p, p.eta0).unwrap();
    assert_eq!(trim, [t.thrust, t.elevator_moment]);
    let mut plant = Plant::new(p).unwrap();
    for k in 0..STOP_STEPS {
        let f = pulse(k);
        inst.set_real(&[vr("f_sep")], &[f]).expect("set f_sep");
        inst.do_step(k as f64 * STEP, STEP, true).expect("do_step");
        plant
            .set_inputs(Inputs {
                f_sep: f,
                ..t.inputs()
            })
            .unwrap();
        plant.advance(k as f64 * STEP + STEP).unwrap();
    }
    assert_eq!(plant.phase(), Phase::Separated);
    let names = [
        "x_u",
        "y_u",
        "eta",
        "vx_u",
        "vy_u",
        "etad",
        "s",
        "sd",
        "x_t",
        "y_t",
        "vx_t",
        "vy_t",
        "t_exit",
        "d_eta",
        "v_s",
        "impulse_sep",
    ];
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let mut got = vec![0.0; names.len()];
    inst.get_real(&vrs, &mut got).expect("outputs");
    let o = plant.report();
    let want = [
        o.uuv.position[0],
        o.uuv.position[1],
        o.uuv.pitch,
        o.uuv.velocity[0],
        o.uuv.velocity[1],
        o.uuv.pitch_rate,
        o.slide.0,
        o.slide.1,
        o.tmv.position[0],
        o.tmv.position[1],
        o.tmv.velocity[0],
        o.tmv.velocity[1],
        o.metrics.t_exit,
        o.metrics.d_eta,
        o.metrics.v_s,
        o.impulse,
    ];
    for ((n, g), w) in names.iter().zip(&got).zip(want) {
        assert!(
            (g - w).abs() <= 1e-9 * w.abs().max(1.0),
            "{n}: FMU {g} vs native {w}"
        );
    }
    let mut phase = [0];
    inst.get_integer(&[vr("phase")], &mut phase).expect("phase");
    assert_eq!(phase[0], 2);
}

//! The FMI call sequence on a UuvTmvSeparation instance, driven by the layer's Rust
//! API (the same code the exported C functions call, without their panic guard, so a
//! panic anywhere is a finding): any sequence of any calls with any values returns a
//! status and leaves the instance answering. Each DoStep is short (h ≤ 0.05 s) and has
//! its work bound, so no input can hang the target.
#![no_main]

use fmi_export::{guid, Instance, Model, VarType};
use libfuzzer_sys::fuzz_target;
use uuv_tmv_fmu::Separation;

fn f64_from(b: &[u8]) -> f64 {
    let mut a = [0u8; 8];
    a[..b.len().min(8)].copy_from_slice(&b[..b.len().min(8)]);
    f64::from_le_bytes(a)
}

fuzz_target!(|data: &[u8]| {
    let vars = Separation::variables();
    let n_vars = vars.len() as u32 + 3;
    let model = match <Separation as Model>::instantiate(
        &fmi_export::InstantiateContext {
            instance_name: "fuzz",
            resource_dir: None,
            logging_on: false,
        },
        &fmi_export::Logger::new(&|_, _, _| {}, &fmi_export::logging::LogFilter::new(&[], false)),
    ) {
        Ok(m) => m,
        Err(_) => return,
    };
    let Ok(mut inst) = Instance::new("fuzz".into(), guid::<Separation>(), vars, model, false, Box::new(|_, _, _| {})) else {
        return;
    };
    let mut states = Vec::new();
    let mut t = 0.0;
    for chunk in data.chunks(10) {
        let op = chunk[0] % 14;
        let vr = u32::from(*chunk.get(1).unwrap_or(&0)) % n_vars;
        let x = f64_from(chunk.get(2..).unwrap_or(&[]));
        let _ = match op {
            0 => inst.setup_experiment(None, if x.is_finite() { x.clamp(-10.0, 10.0) } else { x }, None),
            1 => inst.enter_initialization_mode(),
            2 => inst.exit_initialization_mode(),
            3 | 4 => {
                let h = if x.is_finite() { x.abs().min(0.05) } else { x };
                let r = inst.do_step(t, h);
                if r.is_ok() {
                    t = inst.time();
                }
                r
            }
            5 => inst.set("fmi2SetReal", VarType::Real, &[vr], &[x]),
            6 => inst.set("fmi2SetInteger", VarType::Integer, &[vr], &[x.trunc()]),
            7 => inst.set("fmi2SetBoolean", VarType::Boolean, &[vr], &[(x != 0.0) as u8 as f64]),
            8 => inst.get("fmi2GetReal", VarType::Real, &[vr], |_, _| {}),
            9 => inst.reset().map(|_| t = 0.0),
            10 => inst.terminate(),
            11 => inst.get_fmu_state(None).map(|s| states.push(s)),
            12 => match states.last() {
                Some(&s) => inst.set_fmu_state(s).map(|_| t = inst.time()),
                None => Ok(()),
            },
            _ => match states.first() {
                Some(&s) => inst.serialize_fmu_state("fmi2SerializeFMUstate", s).and_then(|b| {
                    inst.deserialize_fmu_state(&b).map(|p| states.push(p))
                }),
                None => Ok(()),
            },
        };
    }
    // Still answering: Reset and a fresh step.
    inst.reset().expect("Reset is always legal");
    inst.enter_initialization_mode().expect("the defaults initialize");
    inst.exit_initialization_mode().expect("the defaults initialize");
    inst.do_step(0.0, 1e-3).expect("a fresh step succeeds");
});

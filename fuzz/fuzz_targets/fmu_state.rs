//! Serialized FMU states of UuvTmvSeparation: arbitrary bytes, and a valid blob with
//! arbitrary bytes written over its payload (with the checksum recomputed, as a hostile
//! host would), never panic; what fmi2DeSerializeFMUstate accepts can be set and
//! stepped, and stepping it never yields a non-finite output.
#![no_main]

use fmi_export::{guid, Instance, Model, VarType};
use libfuzzer_sys::fuzz_target;
use uuv_tmv_fmu::Separation;

fn instance() -> Option<Instance<Separation>> {
    let model = <Separation as Model>::instantiate(
        &fmi_export::InstantiateContext {
            instance_name: "fuzz",
            resource_dir: None,
            logging_on: false,
        },
        &fmi_export::Logger::new(&|_, _, _| {}, &fmi_export::logging::LogFilter::new(&[], false)),
    )
    .ok()?;
    Instance::new("fuzz".into(), guid::<Separation>(), Separation::variables(), model, false, Box::new(|_, _, _| {})).ok()
}

fuzz_target!(|data: &[u8]| {
    let Some(mut inst) = instance() else { return };
    inst.enter_initialization_mode().expect("defaults initialize");
    inst.exit_initialization_mode().expect("defaults initialize");
    inst.do_step(0.0, 1e-3).expect("a step");
    let s = inst.get_fmu_state(None).expect("get state");
    let mut blob = inst.serialize_fmu_state("fuzz", s).expect("serialize");
    // Either the bytes themselves, or the valid blob with its payload overwritten.
    let candidate = if data.first().is_some_and(|b| b & 1 == 1) && blob.len() > 66 {
        let payload = &mut blob[66..];
        for (i, b) in data[1..].iter().enumerate() {
            let k = (i * 7919) % payload.len();
            payload[k] = *b;
        }
        let crc = crc32fast::hash(&blob[66..]);
        blob[62..66].copy_from_slice(&crc.to_le_bytes());
        blob
    } else {
        data.to_vec()
    };
    let Ok(p) = inst.deserialize_fmu_state(&candidate) else { return };
    inst.set_fmu_state(p).expect("an accepted state can be set");
    if inst.state() == fmi_export::ModelState::StepComplete {
        let t = inst.time();
        if inst.do_step(t, 1e-3).is_ok() {
            let mut out = Vec::new();
            let vrs: Vec<u32> = (46..70).collect();
            inst.get("fmi2GetReal", VarType::Real, &vrs, |_, v| out.push(v)).expect("get outputs");
            assert!(out.iter().all(|v| v.is_finite()), "a restored state stepped to non-finite outputs: {out:?}");
        }
    }
});

//! The fmu_state target on the FMI 3.0 ABI: serialized FMU states of an FMI 3.0
//! UuvTmvSeparation instance with Event Mode and early return (arbitrary bytes, and a
//! valid blob with its payload overwritten and the checksum recomputed) never panic;
//! what fmi3DeserializeFMUState accepts can be set and stepped in Step Mode, and
//! stepping it never yields a non-finite output.
#![no_main]

use fmi_export::fmi3::model_description::instantiation_token;
use fmi_export::instance::Fmi3Options;
use fmi_export::{Instance, Model, ModelState, VarType};
use libfuzzer_sys::fuzz_target;
use uuv_tmv_fmu::Separation;

fn instance() -> Option<Instance<Separation>> {
    let model = <Separation as Model>::instantiate(
        &fmi_export::InstantiateContext {
            instance_name: "fuzz3",
            resource_dir: None,
            logging_on: false,
        },
        &fmi_export::Logger::new(&|_, _, _| {}, &fmi_export::logging::LogFilter::new(&[], false)),
    )
    .ok()?;
    let inst = Instance::new(
        "fuzz3".into(),
        instantiation_token::<Separation>(),
        Separation::variables(),
        model,
        false,
        Box::new(|_, _, _| {}),
    )
    .ok()?;
    Some(inst.with_fmi3(Fmi3Options { event_mode_used: true, early_return_allowed: true }))
}

fuzz_target!(|data: &[u8]| {
    let Some(mut inst) = instance() else { return };
    inst.enter_initialization_mode3(None, 0.0, None).expect("defaults initialize");
    inst.exit_initialization_mode().expect("defaults initialize");
    inst.update_discrete_states().expect("nothing pending");
    inst.enter_step_mode().expect("step mode");
    inst.do_step3(0.0, 1e-3).expect("a step");
    let s = inst.get_fmu_state(None).expect("get state");
    let mut blob = inst.serialize_fmu_state("fuzz", s).expect("serialize");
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
    if inst.state() == ModelState::EventMode {
        inst.enter_step_mode().expect("step mode from event mode");
    }
    if inst.state() == ModelState::StepComplete {
        let t = inst.time();
        if let Ok(r) = inst.do_step3(t, 1e-3) {
            assert!(r.last_successful_time > t && r.last_successful_time <= t + 1e-3);
            let mut out = Vec::new();
            let vrs: Vec<u32> = (46..70).collect();
            inst.get("fmi3GetFloat64", VarType::Real, &vrs, |_, v| out.push(v)).expect("get outputs");
            assert!(out.iter().all(|v| v.is_finite()), "a restored state stepped to non-finite outputs: {out:?}");
        }
    }
});

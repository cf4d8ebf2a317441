//! The committed model description, its value references and the shipped parameter
//! file agree with the code.

use std::collections::BTreeSet;

use fmi_export::{guid, model_description, Causality, VarType};
use uuv_tmv::physics::Params;
use uuv_tmv_fmu::{variables, Separation};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

#[test]
fn committed_model_description_is_current() {
    let path = format!("{ROOT}/modelDescription/UuvTmvSeparation.xml");
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == model_description::<Separation>(),
        "{path} is stale: run `cargo run -p fmu-build -- --update`"
    );
    assert!(committed.contains(&guid::<Separation>()));
}

/// Every value reference of the pinned list keeps its number, name, type and causality.
#[test]
fn pinned_value_references_hold() {
    let pinned = include_str!("pinned_value_references.txt");
    let vars = variables();
    let mut n = 0;
    for line in pinned
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let f: Vec<&str> = line.split_whitespace().collect();
        let (vr, name, ty, causality) = (f[0].parse::<u32>().unwrap(), f[1], f[2], f[3]);
        let v = vars
            .iter()
            .find(|v| v.value_reference == vr)
            .unwrap_or_else(|| panic!("value reference {vr} ({name}) is gone"));
        assert_eq!(v.name, name, "value reference {vr}");
        // The FMI 2.0 type: an enumeration is declared as an Integer there.
        let fmi2_ty = match v.ty {
            VarType::Enumeration => "Integer".to_string(),
            t => format!("{t:?}"),
        };
        assert_eq!(fmi2_ty, ty, "{name}");
        let c = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        assert_eq!(c, causality, "{name}");
        n += 1;
    }
    assert_eq!(n, 85, "the pinned list has every variable of 0.1.0");
}

/// The compensating tank's variables (issue #8) keep their value references.
#[test]
fn tank_value_references_hold() {
    let vars = variables();
    let expect = [
        (86, "tank_x", Causality::Parameter),
        (87, "tank_y", Causality::Parameter),
        (88, "tank_capacity", Causality::Parameter),
        (89, "tank_m0", Causality::Parameter),
        (90, "q_max", Causality::Parameter),
        (91, "q_ballast", Causality::Input),
        (92, "m_ballast", Causality::Output),
        (93, "q_ballast_eff", Causality::Output),
    ];
    for (vr, name, causality) in expect {
        let v = vars
            .iter()
            .find(|v| v.value_reference == vr)
            .unwrap_or_else(|| panic!("value reference {vr} ({name}) is gone"));
        assert_eq!(v.name, name, "value reference {vr}");
        assert!(v.causality == causality, "{name}");
    }
}

/// The added-mass, hull and checking variables (issue #20) keep their value references,
/// all in 110–129.
#[test]
fn added_mass_value_references_hold() {
    let vars = variables();
    let expect = [
        (110, "Z_qdot", Causality::Parameter),
        (111, "tmv_added_mass", Causality::Parameter),
        (112, "tmv_Ca", Causality::Parameter),
        (113, "tmv_k1", Causality::Parameter),
        (114, "hull_length", Causality::Parameter),
        (115, "hull_diameter", Causality::Parameter),
        (116, "alpha_blend", Causality::Parameter),
        (117, "C_dc", Causality::Parameter),
        (118, "alpha_crossflow", Causality::Parameter),
        (119, "munk_in_fit", Causality::Parameter),
        (120, "P_x", Causality::Output),
        (121, "P_y", Causality::Output),
        (122, "L_z", Causality::Output),
        (123, "E_kin", Causality::Output),
    ];
    for (vr, name, causality) in expect {
        let v = vars
            .iter()
            .find(|v| v.value_reference == vr)
            .unwrap_or_else(|| panic!("value reference {vr} ({name}) is gone"));
        assert_eq!(v.name, name, "value reference {vr}");
        assert!(v.causality == causality, "{name}");
    }
}

/// The serde keys of the parameters are exactly the FMU's parameter names.
#[test]
fn serde_keys_equal_the_fmu_parameter_names_both_ways() {
    let json: serde_json::Value = serde_json::to_value(Params::default()).unwrap();
    let keys: BTreeSet<String> = json.as_object().unwrap().keys().cloned().collect();
    let fmu: BTreeSet<String> = variables()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .map(|v| v.name.to_string())
        .collect();
    assert_eq!(
        keys.difference(&fmu).collect::<Vec<_>>(),
        Vec::<&String>::new(),
        "keys not in the FMU"
    );
    assert_eq!(
        fmu.difference(&keys).collect::<Vec<_>>(),
        Vec::<&String>::new(),
        "FMU parameters not in serde"
    );
}

#[test]
fn every_plant_input_is_an_fmu_input() {
    let fmu: BTreeSet<&str> = variables()
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.name)
        .collect();
    let plant: BTreeSet<&str> = uuv_tmv::physics::Inputs::FIELDS
        .iter()
        .map(|f| f.name)
        .collect();
    assert_eq!(fmu, plant);
}

#[test]
fn shipped_parameter_file_is_generated_from_the_defaults() {
    let text = std::fs::read_to_string(format!("{ROOT}/resources/parameters.json")).unwrap();
    assert_eq!(
        text,
        Params::default().to_json(),
        "run `cargo run -p fmu-build -- --update`"
    );
    assert_eq!(Params::from_json(&text).unwrap(), Params::default());
}

#[test]
fn guid_is_a_braced_uuid_shape() {
    let g = guid::<Separation>();
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
}

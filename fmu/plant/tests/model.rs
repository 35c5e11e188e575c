//! The plant's model description: committed XML = generated XML; dependencies = derivatives;
//! value-reference constants = table positions; GUID changes whenever the XML does.

use faultpid_plant::*;
use fmi2_layer::{Model, defaults, describe, structure, xml};

#[test]
fn committed_model_description_is_what_the_code_generates() {
    let committed = include_str!("../../../modelDescription/faultpid_plant.xml");
    let generated = describe::default_model_description::<Plant>();
    assert!(
        committed == generated,
        "modelDescription/faultpid_plant.xml is stale: run scripts/update-model-descriptions.sh"
    );
}

#[test]
fn value_reference_constants_match_the_table() {
    let info = Plant::info();
    assert_eq!(info.variables.len(), N_VARIABLES);
    for (vr, name) in [
        (L2, "L2"),
        (L3, "L3"),
        (LA, "LA"),
        (M2, "m2"),
        (M3, "m3"),
        (I1, "I1"),
        (G, "g"),
        (FP, "Fp[1,1]"),
        (FV, "Fv[1,1]"),
        (FA, "Fa[1,1]"),
        (FA + 8, "Fa[3,3]"),
        (Q0, "q0[1]"),
        (QDOT0, "qdot0[1]"),
        (H, "h"),
        (U, "u[1]"),
        (PHI_P, "phi_p[1]"),
        (PHI_V, "phi_v[1]"),
        (PHI_A, "phi_a[1]"),
        (Q, "q[1]"),
        (QDOT, "qdot[1]"),
        (Q_MEAS, "q_meas[1]"),
        (QDOT_MEAS, "qdot_meas[1]"),
        (DER_Q, "der(q[1])"),
        (DER_QDOT, "der(qdot[1])"),
        (DER_QDOT + 2, "der(qdot[3])"),
    ] {
        assert_eq!(info.variables[vr].name, name, "vr {vr}");
    }
}

#[test]
fn declared_dependencies_match_dual_number_derivatives() {
    structure::verify_with_duals::<Plant>(&Plant::info(), 5, 0.3).unwrap();
}

#[test]
fn guid_changes_with_any_start_value_and_defaults_file_round_trips() {
    let info = Plant::info();
    let (_, guid) = xml::model_description::<Plant>(&info);
    let mut tuned = info.clone();
    defaults::apply(&mut tuned, "m3 = 1.25\n", "test").unwrap();
    let (xml2, guid2) = xml::model_description::<Plant>(&tuned);
    assert_ne!(guid, guid2);
    assert!(xml2.contains(&format!("guid=\"{guid2}\"")));
    assert!(xml2.contains("start=\"1.25\""));
    // Rendering the defaults and reading them back reproduces the same start values exactly.
    let mut back = Plant::info();
    defaults::apply(&mut back, &defaults::render(&tuned), "rendered").unwrap();
    assert_eq!(back, tuned);
    // Bad defaults files are rejected with the line.
    for (text, what) in [
        ("nope = 1\n", "unknown variable"),
        ("q[1] = 1\n", "no start value"),
        ("m2 = abc\n", "not a number"),
        ("m2 = inf\n", "finite"),
        ("m2 = 1\nm2 = 2\n", "twice"),
        ("m2 1\n", "expected"),
    ] {
        let mut i = Plant::info();
        let e = defaults::apply(&mut i, text, "f").unwrap_err();
        assert!(e.contains(what) && e.contains("line"), "{text:?}: {e}");
    }
}

#[test]
fn defaults_are_the_core_default_case() {
    let config = faultpid::config::Config::default();
    let info = Plant::info();
    let start = |name: &str| {
        info.variables[info.vr(name).unwrap() as usize]
            .start
            .unwrap()
    };
    assert_eq!(start("L2"), 0.5);
    assert_eq!(start("m2"), config.robot.cylindrical.m2);
    assert_eq!(start("Fp[2,2]"), 1.0);
    assert_eq!(start("Fp[1,2]"), 0.0);
    assert_eq!(start("Fa[3,3]"), 0.0);
    assert_eq!(start("h"), 1e-3);
    assert_eq!(info.default_experiment.stop, 2.0);
    // Units follow the joint kinds: rotary joint 1, prismatic 2 and 3.
    let unit = |name: &str| {
        info.variables[info.vr(name).unwrap() as usize]
            .unit
            .clone()
            .unwrap()
    };
    assert_eq!(unit("q[1]"), "rad");
    assert_eq!(unit("q[2]"), "m");
    assert_eq!(unit("u[1]"), "N.m");
    assert_eq!(unit("u[3]"), "N");
    assert_eq!(unit("Fp[1,2]"), "rad/m");
    assert_eq!(unit("Fa[1,3]"), "m");
    assert_eq!(unit("der(qdot[1])"), "rad/s2");
}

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
        (INTEGRATOR, "integrator"),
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
    assert_eq!(start("integrator"), 1.0);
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

#[test]
fn integrator_is_an_integer_parameter_with_bounds_in_xml_defaults_and_configure() {
    use fmi2_layer::{Causality, Variability, VariableType};
    let info = Plant::info();
    let v = &info.variables[INTEGRATOR];
    assert_eq!(
        v.value_type,
        VariableType::Integer {
            min: Some(1),
            max: Some(2)
        }
    );
    assert_eq!(
        (v.causality, v.variability, v.unit.clone()),
        (Causality::Parameter, Variability::Fixed, None)
    );
    let (xml, _) = xml::model_description::<Plant>(&info);
    let element = xml
        .split("<ScalarVariable name=\"integrator\"")
        .nth(1)
        .and_then(|rest| rest.split("</ScalarVariable>").next())
        .expect("integrator in the XML");
    assert!(
        element.contains("causality=\"parameter\" variability=\"fixed\" initial=\"exact\"")
            && element.contains("<Integer start=\"1\" min=\"1\" max=\"2\"/>")
            && !element.contains("unit="),
        "{element}"
    );
    assert!(defaults::render(&info).contains("\nintegrator = 1\n"));
    // The defaults file may choose 2, but nothing outside 1..=2 or non-integral.
    let mut two = Plant::info();
    defaults::apply(&mut two, "integrator = 2\n", "f").unwrap();
    assert_eq!(two.variables[INTEGRATOR].start, Some(2.0));
    for bad in ["integrator = 3\n", "integrator = 0\n", "integrator = 1.5\n"] {
        let e = defaults::apply(&mut Plant::info(), bad, "f").unwrap_err();
        assert!(
            e.contains("`integrator`") && e.contains("line 1"),
            "{bad}: {e}"
        );
    }
    // configure reads it as f64 and names it.
    let mut values = info.start_values();
    assert_eq!(
        Plant::configure(&values).unwrap().integrator,
        cosim::Integrator::Ab4
    );
    values[INTEGRATOR] = 2.0;
    assert_eq!(
        Plant::configure(&values).unwrap().integrator,
        cosim::Integrator::Rk4
    );
    for bad in [0.0, 3.0, 1.5, f64::NAN] {
        values[INTEGRATOR] = bad;
        let e = Plant::configure(&values).unwrap_err();
        assert!(e.contains("`integrator`"), "{e}");
    }
}

/// `integrator = 2`: every internal step is the core's `rk4::step` with the inputs held — bit for
/// bit, for multiples of h and with the remainder rule — and the solver memory stays zero.
#[test]
fn rk4_mode_is_the_core_rk4_bit_for_bit() {
    use faultpid::integrators::rk4;
    let mut values = Plant::info().start_values();
    values[INTEGRATOR] = 2.0;
    values[FA + 8] = 1.0;
    let plant = Plant::configure(&values).unwrap();
    let input = cosim::HeldInput {
        u: nalgebra::Vector3::new(2.0, 9.81 * 3.5 + 1.0, 1.5),
        phi: faultpid::faults::FaultVector::<f64, 3>::from_columns(&[
            nalgebra::Vector3::zeros(),
            nalgebra::Vector3::zeros(),
            nalgebra::Vector3::new(0.0, 0.0, 0.3),
        ]),
    };
    let mut memory = vec![0.0; cosim::MEMORY_LEN];
    let x0 = cosim::PlantState::zeros();
    // H = 3h: three RK4 steps of h.
    let fmu = cosim::advance(&plant, &mut memory, x0, &input, 3e-3).unwrap();
    let mut core = x0;
    for _ in 0..3 {
        core = rk4::step(&plant, &core, &input, 1e-3, None);
    }
    assert_eq!(fmu, core);
    // H = 2.5h: two steps of h, then one of the remainder.
    let fmu = cosim::advance(&plant, &mut memory, core, &input, 2.5e-3).unwrap();
    let mut expected = core;
    for _ in 0..2 {
        expected = rk4::step(&plant, &expected, &input, 1e-3, None);
    }
    expected = rk4::step(&plant, &expected, &input, 2.5e-3 - 2.0 * 1e-3, None);
    assert_eq!(fmu, expected);
    assert!(memory.iter().all(|&m| m == 0.0), "memory unused in mode 2");
    // AB4 (mode 1) differs after its start-up.
    let ab4 = Plant::configure(&{
        let mut v = values.clone();
        v[INTEGRATOR] = 1.0;
        v
    })
    .unwrap();
    let mut memory = vec![0.0; cosim::MEMORY_LEN];
    let a = cosim::advance(&ab4, &mut memory, x0, &input, 10e-3).unwrap();
    let mut memory = vec![0.0; cosim::MEMORY_LEN];
    let r = cosim::advance(&plant, &mut memory, x0, &input, 10e-3).unwrap();
    assert_ne!(a, r);
}

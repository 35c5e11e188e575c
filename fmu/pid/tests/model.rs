//! The PID's model description: committed = generated; dependencies = derivatives; equations =
//! the core controller; CS integration exact under held inputs.

use faultpid_pid::*;
use fmi2_layer::{Model, describe, structure};

#[test]
fn committed_model_description_is_what_the_code_generates() {
    let committed = include_str!("../../../modelDescription/faultpid_pid.xml");
    let generated = describe::default_model_description::<Pid>();
    assert!(
        committed == generated,
        "modelDescription/faultpid_pid.xml is stale: run scripts/update-model-descriptions.sh"
    );
}

#[test]
fn value_reference_constants_match_the_table() {
    let info = Pid::info();
    assert_eq!(info.variables.len(), N_VARIABLES);
    for (vr, name) in [
        (KP, "KP[1]"),
        (KD, "KD[1]"),
        (KI, "KI[1]"),
        (Q_REF, "q_ref[1]"),
        (M2, "m2"),
        (M3, "m3"),
        (G, "g"),
        (Q_MEAS, "q_meas[1]"),
        (QDOT_MEAS, "qdot_meas[1]"),
        (U, "u[1]"),
        (UPS, "ups[1]"),
        (DER_UPS, "der(ups[1])"),
        (DER_UPS + 2, "der(ups[3])"),
    ] {
        assert_eq!(info.variables[vr].name, name, "vr {vr}");
    }
}

#[test]
fn declared_dependencies_match_dual_number_derivatives() {
    structure::verify_with_duals::<Pid>(&Pid::info(), 5, 0.3).unwrap();
}

#[test]
fn output_is_the_paper_law_and_cs_integrates_exactly() {
    let mut v = Pid::info().start_values();
    // q_meas, qdot_meas, ups
    let inputs = [0.3, 0.05, 0.2, -0.1, 0.4, 0.02];
    v[Q_MEAS..Q_MEAS + 6].copy_from_slice(&inputs);
    v[UPS..UPS + 3].copy_from_slice(&[0.01, -0.02, 0.03]);
    let pid = Pid::configure(&v).unwrap();
    pid.calculate(&mut v);
    let (kp, kd, ki) = (
        [120.0, 100.0, 50.0],
        [110.0, 50.0, 30.0],
        [50.0, 50.0, 20.0],
    );
    let q_ref = [std::f64::consts::FRAC_PI_2, 0.2, 0.1];
    let gravity = [0.0, 9.81 * 3.5, 0.0];
    for j in 0..3 {
        let expected = -kp[j] * (inputs[j] - q_ref[j]) - kd[j] * inputs[3 + j] - ki[j] * v[UPS + j]
            + gravity[j];
        assert!(
            (v[U + j] - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "u[{}]",
            j + 1
        );
        assert_eq!(v[DER_UPS + j], inputs[j] - q_ref[j]);
    }
    // One CS step of 0.37 s equals ups + H·(q_meas − q_ref), whatever H.
    let before: Vec<f64> = v[UPS..UPS + 3].to_vec();
    pid.cs_step(&mut [], &mut v, 0.0, 0.37).unwrap();
    for j in 0..3 {
        assert_eq!(v[UPS + j], before[j] + 0.37 * (inputs[j] - q_ref[j]));
    }
    // Invalid parameters are rejected with the field.
    let mut bad = Pid::info().start_values();
    bad[KP + 1] = -5.0;
    let e = Pid::configure(&bad).unwrap_err();
    assert!(e.contains("kp"), "{e}");
}

//! The PID's model description: committed = generated; dependencies = derivatives; equations =
//! the core controller; CS integration exact under held inputs.

use faultpid_pid::*;
use fmi2_layer::{Model, ModelInfo, describe, structure};

const L: Layout = Layout::cylindrical();
const Q_MEAS: usize = L.q_meas();
const U: usize = L.u();
const UPS: usize = L.ups();
const DER_UPS: usize = L.der_ups();

fn paper() -> (PidSetup, ModelInfo) {
    let setup = PidSetup::paper();
    let info = Pid::info(&setup);
    (setup, info)
}

#[test]
fn committed_model_description_is_what_the_code_generates() {
    let committed = include_str!("../../../modelDescription/faultpid_pid.xml");
    let generated = describe::default_model_description::<Pid>().unwrap();
    assert!(
        committed == generated,
        "modelDescription/faultpid_pid.xml is stale: run scripts/update-model-descriptions.sh"
    );
}

#[test]
fn layout_matches_the_table_and_keeps_the_paper_robots_value_references() {
    let (_, info) = paper();
    assert_eq!(info.variables.len(), L.len());
    // The value references of the 3-joint FMU before the table became a function of n.
    for (vr, expected, name) in [
        (L.kp(), 1, "KP[1]"),
        (L.kd(), 4, "KD[1]"),
        (L.ki(), 7, "KI[1]"),
        (L.q_ref(), 10, "q_ref[1]"),
        (L.robot(), 13, "m2"),
        (L.robot() + 1, 14, "m3"),
        (L.robot() + 2, 15, "g"),
        (L.q_meas(), 16, "q_meas[1]"),
        (L.qdot_meas(), 19, "qdot_meas[1]"),
        (L.u(), 22, "u[1]"),
        (L.ups(), 25, "ups[1]"),
        (L.der_ups(), 28, "der(ups[1])"),
        (L.der_ups() + 2, 30, "der(ups[3])"),
    ] {
        assert_eq!(vr, expected, "{name}");
        assert_eq!(info.variables[vr].name, name, "vr {vr}");
    }
    assert_eq!(L.len(), 31);
    assert_eq!(Layout::new(6, 0).len(), 1 + 4 * 6 + 5 * 6);
}

#[test]
fn declared_dependencies_match_dual_number_derivatives() {
    let (setup, info) = paper();
    structure::verify_with_duals::<Pid>(&setup, &info, 5, 0.3).unwrap();
}

#[test]
fn output_is_the_paper_law_and_cs_integrates_exactly() {
    let (setup, info) = paper();
    let mut v = info.start_values();
    // q_meas, qdot_meas, ups
    let inputs = [0.3, 0.05, 0.2, -0.1, 0.4, 0.02];
    v[Q_MEAS..Q_MEAS + 6].copy_from_slice(&inputs);
    v[UPS..UPS + 3].copy_from_slice(&[0.01, -0.02, 0.03]);
    let pid = Pid::configure(&setup, &v).unwrap();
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
    let mut bad = info.start_values();
    bad[L.kp() + 1] = -5.0;
    let e = Pid::configure(&setup, &bad).unwrap_err();
    assert!(e.contains("`KP[2]` must be > 0"), "{e}");
}

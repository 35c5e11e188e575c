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

/// For a URDF robot the PID compensates the gravity of the same robot description
/// (`resources/robot.json`): with `q_ref = q_meas` and no velocity or integral, `u = g(q_meas)`
/// of the core's chain model, for the 6-DOF UR5-class example.
#[test]
fn ur5like_gravity_compensation_is_the_descriptions_gravity() {
    use faultpid::robot::{ChainModel, ChainSelection, Manipulator, RobotDescription};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ur5like.urdf");
    let robot = RobotDescription::Urdf(std::sync::Arc::new(
        ChainModel::from_urdf_file(&path, &ChainSelection::default()).unwrap(),
    ));
    let setup = PidSetup::new(robot.clone());
    let info = Pid::info(&setup);
    let l = setup.layout;
    assert_eq!((l.n, l.robot_parameters, info.states.len()), (6, 0, 6));
    assert!(info.vr("m2").is_none());
    assert!(
        info.variables[l.kp()]
            .description
            .contains("'shoulder_pan_joint'")
    );
    let mut v = info.start_values();
    let q = [0.3, -1.1, 0.7, 0.2, -0.4, 0.9];
    v[l.q_meas()..l.q_meas() + 6].copy_from_slice(&q);
    v[l.q_ref()..l.q_ref() + 6].copy_from_slice(&q);
    v[l.qdot_meas()..l.qdot_meas() + 6].fill(0.0);
    v[l.ups()..l.ups() + 6].fill(0.0);
    let pid = Pid::configure(&setup, &v).unwrap();
    pid.calculate(&mut v);
    let g = robot
        .build::<6>()
        .unwrap()
        .gravity(&nalgebra::SVector::<f64, 6>::from_column_slice(&q));
    for j in 0..6 {
        assert_eq!(v[l.u() + j], g[j], "u[{}]", j + 1);
    }
    assert!(g.norm() > 1.0, "gravity acts on the UR5-class arm: {g}");
    // Known limit (left to do; the detection: docs/fmus.md, "Variables"): the ModelStructure is
    // detected at one probe point, where roundoff-level partials of the chain's gravity (joint 1's
    // axis is vertical, so its torque is zero up to rounding) do not change any bit; they show up
    // at other points. Any undeclared partial must be at rounding level.
    if let Err(e) = structure::verify_with_duals::<Pid>(&setup, &info, 3, 0.3) {
        println!("ur5like PID dependency check: {e}");
        let size: f64 = e
            .split(" = ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or(f64::INFINITY);
        assert!(size.abs() < 1e-12, "{e}");
    }
}

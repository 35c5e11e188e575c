//! The plant for a robot other than the paper's: the 6-DOF UR5-class chain of
//! `examples/ur5like.urdf` as `resources/robot.json`. The same binary sizes its table to n = 6
//! (joint names in the descriptions, units by kind), its dependencies match dual-number
//! derivatives, the packaged files instantiate through the C interface and a co-simulation step
//! is the core's AB4/RK4 on the core's chain dynamics.

use faultpid::robot::{ChainModel, ChainSelection, Manipulator, RobotDescription};
use faultpid_plant::fmi2_exports::*;
use faultpid_plant::*;
use fmi2_layer::types::*;
use fmi2_layer::{Model, Resources, describe, structure, xml};
use std::ffi::{CString, c_char, c_void};
use std::sync::Arc;

fn ur5like() -> RobotDescription {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ur5like.urdf");
    RobotDescription::Urdf(Arc::new(
        ChainModel::from_urdf_file(&path, &ChainSelection::default()).unwrap(),
    ))
}

#[test]
fn ur5like_table_is_sized_named_and_structured() {
    let setup = PlantSetup::new(ur5like());
    let info = Plant::info(&setup);
    let l = setup.layout;
    assert_eq!((l.n, l.robot_parameters), (6, 0));
    assert_eq!(info.variables.len(), l.len());
    assert_eq!(info.states.len(), 12);
    assert_eq!(info.variables[l.q()].name, "q[1]");
    assert_eq!(info.variables[l.der_qdot() + 5].name, "der(qdot[6])");
    assert!(
        info.variables[l.q()]
            .description
            .contains("joint 1 'shoulder_pan_joint' (revolute)"),
        "{}",
        info.variables[l.q()].description
    );
    assert_eq!(info.variables[l.u() + 5].unit.as_deref(), Some("N.m"));
    assert!(info.vr("L2").is_none() && info.vr("m2").is_none());
    // Every nonzero partial derivative is declared. (The converse can fail legitimately for a
    // chain: the wrist's last joint enters the arithmetic, so it is a structural dependency,
    // but an axisymmetric end link makes its derivative exactly zero — declared conservatively.)
    if let Err(e) = structure::verify_with_duals::<Plant>(&setup, &info, 3, 0.3) {
        println!("ur5like dependency check: {e}");
        assert!(
            e.contains("whose derivative was zero at every point"),
            "{e}"
        );
    }
    // The packaged robot.json gives the same setup back.
    let files = Plant::resource_files(&setup);
    let dir = std::env::temp_dir().join(format!("faultpid-ur5like-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("robot.json"), &files[0].1).unwrap();
    let back = Plant::setup(&Resources::at(&dir)).unwrap();
    assert_eq!(Plant::info(&back), info);
    std::fs::remove_dir_all(&dir).unwrap();
}

unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: fmi2Status,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
}

#[test]
fn ur5like_fmu_instantiates_from_its_resources_and_steps_like_the_core() {
    let setup = PlantSetup::new(ur5like());
    let info = Plant::info(&setup);
    let package = describe::package::<Plant>(&setup, &info);
    let dir = std::env::temp_dir().join(format!("faultpid-ur5like-ffi-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    describe::write_files(&dir, &package).unwrap();
    let guid = CString::new(xml::model_description::<Plant>(&setup, &info).1).unwrap();
    let uri = CString::new(format!("file://{}/resources", dir.display())).unwrap();
    #[allow(clippy::missing_transmute_annotations)]
    let logger: fmi2CallbackLogger = unsafe { std::mem::transmute(quiet as *const c_void) };
    let functions = fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("ur5").unwrap();
    let l = setup.layout;
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            &functions,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let u: Vec<f64> = (0..6).map(|j| 0.5 - 0.2 * j as f64).collect();
        let vrs: Vec<u32> = (l.u()..l.u() + 6).map(|v| v as u32).collect();
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 6, u.as_ptr()), fmi2OK);
        for k in 0..10 {
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), fmi2OK);
        }
        let svr: Vec<u32> = (l.q()..l.q() + 12).map(|v| v as u32).collect();
        let mut x = vec![0.0; 12];
        assert_eq!(fmi2GetReal(c, svr.as_ptr(), 12, x.as_mut_ptr()), fmi2OK);
        fmi2FreeInstance(c);
        // The same ten AB4 steps with the core: the FMU's core on the core's chain robot.
        let values = info.start_values();
        let plant = match Plant::configure(&setup, &values).unwrap() {
            Plant::D6(p) => p,
            other => panic!("6 joints expected, got {other:?}"),
        };
        let input = cosim::HeldInput::<6> {
            u: nalgebra::SVector::<f64, 6>::from_column_slice(&u),
            phi: faultpid::faults::FaultVector::<f64, 6>::zeros(),
        };
        let mut memory = vec![0.0; cosim::memory_len(6)];
        let mut core = cosim::PlantState::<6>::zeros();
        for _ in 0..10 {
            core = cosim::advance(&plant, &mut memory, core, &input, 1e-3).unwrap();
        }
        let diff = x
            .iter()
            .zip(core.as_slice())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("ur5like: 10 FMU steps vs the core: max |diff| = {diff:e}");
        assert_eq!(diff, 0.0);
        // And the acceleration is the robot's forward dynamics (gravity moves the arm).
        let a =
            plant
                .robot
                .forward_dynamics(&input.u.map(|_| 0.0), &input.u.map(|_| 0.0), &input.u);
        assert!(a.iter().all(|v| v.is_finite()));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

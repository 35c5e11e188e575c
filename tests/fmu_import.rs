//! The packaged FMUs (plant, PID, faults) through a second importer and validator, CATIA-Systems' `fmi-rs`: each
//! `.fmu` is unpacked and loaded by fmi-rs, its model description passes `validate()`, and it
//! runs in both interfaces against the core library's own equations.
//!
//! The FMUs come from `FAULTPID_FMU_DIR` (scripts/test.sh builds them once with
//! `faultpid fmu build`); without it the test builds them itself with a separate target
//! directory (`target/fmu-build`), so a plain `cargo test` works too.

use faultpid::integrators::reference::{ContinuousSystem, Tolerances, integrate_between};
use faultpid::integrators::{StepSystem, rk4};
use faultpid::robot::{CylindricalRobot, Manipulator};
use fmi_rs::fmi2::builder::FMU2Builder;
use fmi_rs::fmi2::types::fmi2Status;
use fmi_rs::model_description::fmi2::ModelDescription;
use nalgebra::{SMatrix, Vector3};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn fmu_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Some(dir) = std::env::var_os("FAULTPID_FMU_DIR") {
            return PathBuf::from(dir);
        }
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let out = root.join("target").join("fmu-tests");
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_faultpid"))
            .args(["fmu", "build", "--out"])
            .arg(&out)
            .env("CARGO_TARGET_DIR", root.join("target").join("fmu-build"))
            .status()
            .expect("run faultpid fmu build");
        assert!(status.success(), "faultpid fmu build failed");
        out
    })
}

fn builder(model: &str) -> FMU2Builder {
    FMU2Builder::new(&fmu_dir().join(format!("{model}.fmu"))).expect("fmi-rs opens the FMU")
}

fn vr(md: &ModelDescription, name: &str) -> u32 {
    md.variable_by_name(name).expect("variable").valueReference
}

macro_rules! ok {
    ($e:expr) => {
        assert_eq!($e, fmi2Status::Ok, stringify!($e))
    };
}

#[test]
fn fmi_rs_validates_every_model_description() {
    for model in ["faultpid_plant", "faultpid_pid", "faultpid_faults"] {
        let b = builder(model);
        let problems = b.model_description.validate();
        assert!(problems.is_empty(), "{model}: {problems:?}");
        let md = &b.model_description;
        let cs = md.coSimulation.as_ref().expect("CS");
        let me = md.modelExchange.as_ref().expect("ME");
        assert!(
            cs.canGetAndSetFMUstate && cs.canSerializeFMUstate && cs.providesDirectionalDerivative
        );
        assert!(cs.canHandleVariableCommunicationStepSize && me.providesDirectionalDerivative);
        println!(
            "{model}: fmi-rs validate() found {} problems",
            problems.len()
        );
    }
}

/// Gravity compensation plus 1 N on joint 2: q2 = t²/(2·3.5), exactly quadratic, so AB4/RK4 are exact.
#[test]
fn plant_cosimulation_through_fmi_rs() {
    let b = builder("faultpid_plant");
    let md = &b.model_description;
    let fmu = b.instantiate_cs("plant").expect("instantiate CS");
    ok!(fmu.setupExperiment(None, 0.0, Some(1.0)));
    ok!(fmu.enterInitializationMode());
    ok!(fmu.exitInitializationMode());
    ok!(fmu.setReal(&[vr(md, "u[2]")], &[9.81 * 3.5 + 1.0]));
    for k in 0..1000 {
        ok!(fmu.doStep(k as f64 * 1e-3, 1e-3, 1));
    }
    let mut q = [0.0; 2];
    ok!(fmu.getReal(&[vr(md, "q[2]"), vr(md, "qdot[2]")], &mut q));
    assert!((q[0] - 1.0 / 7.0).abs() < 1e-13, "{q:?}");
    assert!((q[1] - 1.0 / 3.5).abs() < 1e-13, "{q:?}");
    ok!(fmu.terminate());
}

struct HeldForce {
    robot: CylindricalRobot,
}

impl StepSystem<3, 2> for HeldForce {
    type Input = Vector3<f64>;
    fn derivative(&self, x: &SMatrix<f64, 3, 2>, u: &Vector3<f64>) -> SMatrix<f64, 3, 2> {
        let q = x.column(0).into_owned();
        let qdot = x.column(1).into_owned();
        let qddot = self.robot.forward_dynamics(&q, &qdot, u);
        SMatrix::<f64, 3, 2>::from_columns(&[qdot, qddot])
    }
}

/// The Integer parameter `integrator` through fmi-rs: declared as an `<Integer>` with bounds,
/// `fmi2SetInteger(2)` before initialization selects RK4 with held inputs, which then equals the
/// core's `rk4::step` (two steps of h per communication step of 2h); out of bounds is an error.
#[test]
fn plant_rk4_integrator_through_fmi_rs_set_integer() {
    use fmi_rs::model_description::fmi2::VariableType;
    let b = builder("faultpid_plant");
    let md = &b.model_description;
    let variable = md.variable_by_name("integrator").expect("integrator");
    match &variable.variableType {
        VariableType::Integer {
            min, max, start, ..
        } => assert_eq!(
            (start.as_deref(), min.as_deref(), max.as_deref()),
            (Some("1"), Some("1"), Some("2"))
        ),
        other => panic!("integrator is {}", other.name()),
    }
    let integrator = variable.valueReference;
    let fmu = b.instantiate_cs("plant").expect("instantiate CS");
    ok!(fmu.setupExperiment(None, 0.0, Some(1.0)));
    assert_eq!(fmu.setInteger(&[integrator], &[3]), fmi2Status::Error);
    let fmu = b.instantiate_cs("plant").expect("instantiate CS");
    ok!(fmu.setupExperiment(None, 0.0, Some(1.0)));
    ok!(fmu.setInteger(&[integrator], &[2]));
    ok!(fmu.enterInitializationMode());
    ok!(fmu.exitInitializationMode());
    let mut value = [0];
    ok!(fmu.getInteger(&[integrator], &mut value));
    assert_eq!(value, [2]);
    let core = HeldForce {
        robot: CylindricalRobot::default(),
    };
    let mut x = SMatrix::<f64, 3, 2>::zeros();
    let inputs = ["u[1]", "u[2]", "u[3]"].map(|n| vr(md, n));
    for k in 0..250 {
        let t = k as f64 * 2e-3;
        let u = Vector3::new(2.0 * (5.0 * t).sin(), 9.81 * 3.5 + 1.0, 1.5 - t);
        ok!(fmu.setReal(&inputs, u.as_slice()));
        ok!(fmu.doStep(t, 2e-3, 1));
        for _ in 0..2 {
            x = rk4::step(&core, &x, &u, 1e-3, None);
        }
    }
    let mut state = [0.0; 6];
    let names = ["q[1]", "q[2]", "q[3]", "qdot[1]", "qdot[2]", "qdot[3]"].map(|n| vr(md, n));
    ok!(fmu.getReal(&names, &mut state));
    let err = x
        .as_slice()
        .iter()
        .zip(&state)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("CS integrator = 2 through fmi-rs (H = 2h) vs core rk4::step: max |diff| = {err:.3e}");
    assert!(err <= 1e-13, "{err}");
    assert!(state[0].abs() > 0.01, "{state:?}");
    ok!(fmu.terminate());
}

/// The faults FMU's documented drift, `rate·(t − onset)` from the onset on, set by parameter.
#[test]
fn faults_cosimulation_through_fmi_rs_plays_a_drift() {
    let b = builder("faultpid_faults");
    let md = &b.model_description;
    let fmu = b.instantiate_cs("faults").expect("instantiate CS");
    ok!(fmu.setupExperiment(None, 0.0, None));
    ok!(fmu.setReal(
        &[vr(md, "phi_v_drift[2]"), vr(md, "phi_v_drift_onset[2]")],
        &[2.0, 0.1]
    ));
    ok!(fmu.enterInitializationMode());
    ok!(fmu.exitInitializationMode());
    let outputs: Vec<u32> = ["phi_p[1]", "phi_v[2]", "phi_a[3]"]
        .iter()
        .map(|n| vr(md, n))
        .collect();
    let mut phi = [1.0; 3];
    ok!(fmu.getReal(&outputs, &mut phi));
    assert_eq!(phi, [0.0; 3]);
    ok!(fmu.doStep(0.0, 0.25, 1));
    ok!(fmu.getReal(&outputs, &mut phi));
    assert!((phi[1] - 2.0 * (0.25 - 0.1)).abs() < 1e-15, "{phi:?}");
    assert_eq!([phi[0], phi[2]], [0.0, 0.0]);
}

#[test]
fn pid_cosimulation_through_fmi_rs_has_direct_feedthrough() {
    let b = builder("faultpid_pid");
    let md = &b.model_description;
    let fmu = b.instantiate_cs("pid").expect("instantiate CS");
    ok!(fmu.setupExperiment(None, 0.0, None));
    ok!(fmu.enterInitializationMode());
    ok!(fmu.exitInitializationMode());
    let inputs = [vr(md, "q_meas[1]"), vr(md, "qdot_meas[1]")];
    ok!(fmu.setReal(&inputs, &[1.0, 0.5]));
    let mut u = [0.0];
    ok!(fmu.getReal(&[vr(md, "u[1]")], &mut u));
    let expected = -120.0 * (1.0 - std::f64::consts::FRAC_PI_2) - 110.0 * 0.5;
    assert!((u[0] - expected).abs() < 1e-12, "{u:?} vs {expected}");
    ok!(fmu.doStep(0.0, 0.25, 1));
    ok!(fmu.getReal(&[vr(md, "u[1]")], &mut u));
    let ups = 0.25 * (1.0 - std::f64::consts::FRAC_PI_2);
    assert!((u[0] - (expected - 50.0 * ups)).abs() < 1e-12);
}

#[test]
fn pid_model_exchange_through_fmi_rs() {
    let b = builder("faultpid_pid");
    let md = &b.model_description;
    let fmu = b.instantiate_me("pid").expect("instantiate ME");
    ok!(fmu.setupExperiment(None, 0.0, None));
    ok!(fmu.enterInitializationMode());
    ok!(fmu.setReal(&[vr(md, "ups[2]")], &[0.4]));
    ok!(fmu.exitInitializationMode());
    let (mut more, mut stop, mut nominals, mut values, mut next) =
        (true, false, false, false, None);
    while more {
        ok!(fmu.newDiscreteStates(&mut more, &mut stop, &mut nominals, &mut values, &mut next));
    }
    ok!(fmu.enterContinuousTimeMode());
    let inputs = ["q_meas[1]", "q_meas[2]", "q_meas[3]", "qdot_meas[2]"].map(|n| vr(md, n));
    ok!(fmu.setReal(&inputs, &[1.0, 0.25, 0.05, -0.1]));
    let mut x = [0.0; 3];
    ok!(fmu.getContinuousStates(&mut x));
    assert_eq!(x, [0.0, 0.4, 0.0]);
    let mut dx = [0.0; 3];
    ok!(fmu.getDerivatives(&mut dx));
    assert_eq!(
        dx,
        [1.0 - std::f64::consts::FRAC_PI_2, 0.25 - 0.2, 0.05 - 0.1]
    );
    let mut u = [0.0];
    ok!(fmu.getReal(&[vr(md, "u[2]")], &mut u));
    let expected = -100.0 * (0.25 - 0.2) - 50.0 * (-0.1) - 50.0 * 0.4 + 9.81 * 3.5;
    assert!((u[0] - expected).abs() < 1e-12, "{} vs {expected}", u[0]);
}

struct Held {
    robot: CylindricalRobot,
    u: Vector3<f64>,
}

impl ContinuousSystem<3, 2> for Held {
    fn derivative(&self, _t: f64, x: &SMatrix<f64, 3, 2>) -> SMatrix<f64, 3, 2> {
        let q = x.column(0).into_owned();
        let qdot = x.column(1).into_owned();
        let qddot = self.robot.forward_dynamics(&q, &qdot, &self.u);
        SMatrix::<f64, 3, 2>::from_columns(&[qdot, qddot])
    }
}

/// Model exchange driven by a hand-written RK4 loop over fmi-rs calls (setTime,
/// setContinuousStates, getDerivatives) against the core's DOP853 on the same equations.
#[test]
fn plant_model_exchange_through_fmi_rs() {
    let b = builder("faultpid_plant");
    let md = &b.model_description;
    let fmu = b.instantiate_me("plant").expect("instantiate ME");
    ok!(fmu.setupExperiment(None, 0.0, None));
    ok!(fmu.enterInitializationMode());
    ok!(fmu.exitInitializationMode());
    let (mut more, mut stop, mut nominals, mut values, mut next) =
        (true, false, false, false, None);
    while more {
        ok!(fmu.newDiscreteStates(&mut more, &mut stop, &mut nominals, &mut values, &mut next));
    }
    ok!(fmu.enterContinuousTimeMode());
    let u = Vector3::new(2.0, 9.81 * 3.5 + 1.0, 1.5);
    ok!(fmu.setReal(
        &[vr(md, "u[1]"), vr(md, "u[2]"), vr(md, "u[3]")],
        u.as_slice()
    ));
    let mut x = [0.0; 6];
    ok!(fmu.getContinuousStates(&mut x));
    let f = |t: f64, x: &[f64; 6]| {
        ok!(fmu.setTime(t));
        ok!(fmu.setContinuousStates(x));
        let mut dx = [0.0; 6];
        ok!(fmu.getDerivatives(&mut dx));
        dx
    };
    let dt = 1e-3;
    for k in 0..1000 {
        let t = k as f64 * dt;
        let add = |a: &[f64; 6], b: &[f64; 6], s: f64| {
            std::array::from_fn::<f64, 6, _>(|i| a[i] + s * b[i])
        };
        let k1 = f(t, &x);
        let k2 = f(t + dt / 2.0, &add(&x, &k1, dt / 2.0));
        let k3 = f(t + dt / 2.0, &add(&x, &k2, dt / 2.0));
        let k4 = f(t + dt, &add(&x, &k3, dt));
        x = std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        let (mut event, mut terminate) = (0, 0);
        ok!(fmu.completedIntegratorStep(1, &mut event, &mut terminate));
        assert_eq!((event, terminate), (0, 0));
    }
    let system = Held {
        robot: CylindricalRobot::default(),
        u,
    };
    let exact =
        integrate_between(&system, 0.0, 1.0, &SMatrix::zeros(), Tolerances::default()).unwrap();
    let err = exact
        .as_slice()
        .iter()
        .zip(&x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("ME through fmi-rs, RK4 dt = 1 ms vs core DOP853: max |diff| = {err:.3e}");
    assert!(err < 1e-9, "{err}");
    // Exact directional derivative of der(qdot[1]) with respect to u[1]: 1/M11(q3).
    ok!(fmu.setContinuousStates(&x));
    let mut d = [0.0];
    ok!(fmu.getDirectionalDerivative(&[vr(md, "der(qdot[1])")], &[vr(md, "u[1]")], &[1.0], &mut d));
    let m11 = CylindricalRobot::default().inertia(&Vector3::new(x[0], x[1], x[2]))[(0, 0)];
    assert!(
        (d[0] - 1.0 / m11).abs() < 1e-14,
        "{} vs {}",
        d[0],
        1.0 / m11
    );
}

#[test]
fn fmi_rs_cannot_instantiate_with_a_wrong_guid() {
    let b = builder("faultpid_plant");
    let md = &b.model_description;
    let logger = std::sync::Arc::new(fmi_rs::fmi2::log::DefaultLogger::default());
    let result = fmi_rs::fmi2::FMU2::<fmi_rs::fmi2::CS>::new(
        b.unzipdir.path(),
        &md.coSimulation.as_ref().unwrap().modelIdentifier,
        "wrong",
        "{00000000-0000-0000-0000-000000000000}",
        false,
        false,
        false,
        logger,
        false,
    );
    assert!(result.is_err(), "instantiation with a wrong GUID must fail");
}

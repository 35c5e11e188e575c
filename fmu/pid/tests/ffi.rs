//! The PID's C interface called directly (the exports are ordinary Rust functions of the rlib),
//! after `fmu/plant/tests/ffi.rs`: every class of bad call returns the right status and logs;
//! state round trips are bit-exact; reset and independent instances; and the PID's own
//! semantics checked against its documented law (docs/fmus.md, "Variables"; `fmu/pid/src/lib.rs` docs):
//! `u = −KP(q_meas − q_ref) − KD·qdot_meas − KI·ups + g(q_meas)` with, for the paper's
//! cylindrical robot, `g = [0, g·(m2 + m3), 0]`; `der(ups) = q_meas − q_ref`; in co-simulation
//! `ups(t + H) = ups(t) + H·(q_meas − q_ref)` under held inputs. Expected values are computed here
//! from gains and inputs the test chooses, never read back from the FMU.
//!
//! The harness (log capture, instance wrapper, state save/load) is `fmi2_testing`, shared
//! with the plant's tests.

use faultpid_pid::fmi2_exports::*;
use faultpid_pid::*;
use fmi2_layer::types::*;
use fmi2_layer::{Model, xml};
use fmi2_testing::{self as testing, Log, callbacks, load, save};
use std::ffi::{CString, c_char};
use std::sync::Mutex;

/// Value references of the paper's 3-joint PID (the layout every test here uses).
const L: Layout = Layout::cylindrical();
const KP: usize = L.kp();
const KD: usize = L.kd();
const KI: usize = L.ki();
const Q_REF: usize = L.q_ref();
const M2: usize = L.robot();
const M3: usize = L.robot() + 1;
const G: usize = L.robot() + 2;
const Q_MEAS: usize = L.q_meas();
const QDOT_MEAS: usize = L.qdot_meas();
const U: usize = L.u();
const UPS: usize = L.ups();
const DER_UPS: usize = L.der_ups();

/// The PID under the shared FFI harness (`fmi2_testing`): its exports and GUID.
struct PidFmu;

impl testing::Target for PidFmu {
    const EXPORTS: testing::Exports = fmi2_testing::test_exports!(faultpid_pid::fmi2_exports);
    fn guid() -> String {
        guid()
    }
}

type Fmu = testing::Fmu<PidFmu>;

fn guid() -> String {
    let setup = PidSetup::paper();
    xml::model_description::<Pid>(&setup, &Pid::info(&setup)).1
}

/// Drive a CS run with time-varying measured inputs; returns the bits of `u` and `ups` after
/// every step.
fn run(fmu: &Fmu, from_step: usize, steps: usize, amplitude: f64) -> Vec<u64> {
    let mut bits = Vec::new();
    for k in from_step..from_step + steps {
        let t = k as f64 * 1e-3;
        fmu.set_all(
            Q_MEAS,
            &[
                amplitude * (3.0 * t).sin(),
                0.1 + amplitude * t,
                0.05 * amplitude,
            ],
        );
        fmu.set_all(
            QDOT_MEAS,
            &[amplitude * (2.0 * t).cos(), -0.3 * t, 0.1 * amplitude],
        );
        assert_eq!(fmu.step(t, 1e-3), fmi2OK);
        bits.extend(
            fmu.get(&[U, U + 1, U + 2, UPS, UPS + 1, UPS + 2])
                .iter()
                .map(|v| v.to_bits()),
        );
    }
    bits
}

/// `fmi2Instantiate` returns NULL with a logged reason for a wrong GUID, an fmuType outside
/// {0, 1}, a NULL or empty instance name, a NULL GUID and a non-`file:` resource URI; NULL
/// callbacks or no logger give NULL without a crash; calls on a NULL instance return fmi2Error and
/// freeing NULL is a no-op. (Status codes and message substrings: no tolerance.)
#[test]
fn instantiate_rejects_bad_arguments_with_a_message() {
    let (c, log, _f) = Fmu::try_new(fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}");
    assert!(c.is_null());
    assert!(log.lock().unwrap()[0].2.contains("GUID mismatch"));
    for kind in [2, -1, 7] {
        let (c, log, _f) = Fmu::try_new(kind, &guid());
        assert!(c.is_null());
        let log = log.lock().unwrap();
        assert_eq!(log[0].0, fmi2Error);
        assert!(log[0].2.contains(&format!("fmuType {kind}")), "{log:?}");
    }
    let g = CString::new(guid()).unwrap();
    let name = CString::new("x").unwrap();
    let empty = CString::new("").unwrap();
    unsafe {
        let null: *const c_char = std::ptr::null();
        assert!(
            fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), null, std::ptr::null(), 0, 0).is_null()
        );
        let no_logger = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        assert!(fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), null, &no_logger, 0, 0).is_null());
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let f = callbacks(&log);
        assert!(fmi2Instantiate(null, 1, g.as_ptr(), null, &*f, 0, 0).is_null());
        assert!(fmi2Instantiate(empty.as_ptr(), 1, g.as_ptr(), null, &*f, 0, 0).is_null());
        assert!(fmi2Instantiate(name.as_ptr(), 0, null, null, &*f, 0, 0).is_null());
        let bad_uri = CString::new("http://example.invalid/resources").unwrap();
        assert!(
            fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), bad_uri.as_ptr(), &*f, 0, 0).is_null()
        );
        let log = log.lock().unwrap();
        let needles = [
            "instanceName is NULL",
            "instanceName is empty",
            "fmuGUID is NULL",
            "not a file: URI",
        ];
        assert_eq!(log.len(), needles.len(), "{log:?}");
        for ((status, category, message), needle) in log.iter().zip(needles) {
            assert_eq!(*status, fmi2Error);
            assert_eq!(category, "logStatusError");
            assert!(
                message.starts_with("fmi2Instantiate: ") && message.contains(needle),
                "expected `{needle}` in {message:?}"
            );
        }
        let n = std::ptr::null_mut();
        assert_eq!(fmi2DoStep(n, 0.0, 1e-3, 0), fmi2Error);
        assert_eq!(fmi2Reset(n), fmi2Error);
        assert_eq!(fmi2SetDebugLogging(n, 1, 0, std::ptr::null()), fmi2Error);
        let mut x = [0.0; 3];
        assert_eq!(fmi2GetDerivatives(n, x.as_mut_ptr(), 3), fmi2Error);
        let mut s = 0;
        assert_eq!(fmi2GetStatus(n, fmi2DoStepStatus, &mut s), fmi2Error);
        fmi2FreeInstance(n);
    }
}

/// Calls outside the FMI 2.0 state machine return fmi2Error with "illegal call sequence" (or the
/// reason) logged; afterwards the instance is in the Error state (only getters, reset, state
/// restore and free), and fmi2Reset recovers. Parameters, outputs and time cannot be set after
/// initialization.
#[test]
fn wrong_call_order_is_an_error_and_reset_recovers() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    fmu.logged(
        fmi2Error,
        "illegal call sequence (not allowed in mode Instantiated)",
    );
    assert_eq!(unsafe { fmi2EnterInitializationMode(fmu.c) }, fmi2Error);
    fmu.logged(fmi2Error, "not allowed in mode Error");
    fmu.reset();
    assert_eq!(unsafe { fmi2ExitInitializationMode(fmu.c) }, fmi2Error);
    fmu.logged(fmi2Error, "illegal call sequence");
    fmu.reset();
    let mut v = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &(U as u32), 1, &mut v) },
        fmi2Error
    );
    fmu.logged(fmi2Error, "illegal call sequence");
    fmu.reset();
    fmu.init(None);
    assert_eq!(unsafe { fmi2SetTime(fmu.c, 0.5) }, fmi2Error);
    fmu.logged(fmi2Error, "only available for ModelExchange");
    for (vr, needle) in [
        (
            KP,
            "`KP[1]` (vr 1) cannot be set now: it can only be set before fmi2ExitInitializationMode",
        ),
        (M2, "`m2`"),
        (UPS + 1, "`ups[2]` (vr 26) cannot be set now"),
        (
            U,
            "`u[1]` (vr 22) cannot be set now: it is calculated by the model",
        ),
        (DER_UPS, "calculated"),
        (0, "time is set by"),
    ] {
        fmu.reset();
        fmu.init(None);
        assert_eq!(fmu.set(vr, 2.0), fmi2Error, "vr {vr}");
        fmu.logged(fmi2Error, needle);
    }
    fmu.reset();
    fmu.init(None);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    fmu.logged(fmi2Error, "not allowed in mode Terminated");
    // Terminated → getters still work (the error made it Error, where they work too).
    assert_eq!(fmu.get(&[0]), vec![0.0]);
    let me = Fmu::me();
    me.init(None);
    assert_eq!(
        unsafe { fmi2SetContinuousStates(me.c, [0.0; 3].as_ptr(), 3) },
        fmi2Error
    );
    me.logged(
        fmi2Error,
        "illegal call sequence (not allowed in mode EventMode)",
    );
    me.reset();
    me.init(None);
    assert_eq!(me.step(0.0, 1e-3), fmi2Error);
    me.logged(fmi2Error, "only available for CoSimulation");
}

/// Unknown value references, NULL arrays with a positive count, wrong state counts and accessors
/// of types the PID does not have (it has only Real variables) are fmi2Error with a message; NULL
/// arrays with count 0 are fine.
#[test]
fn unknown_references_null_arrays_and_wrong_counts() {
    let fmu = Fmu::cs();
    fmu.init(None);
    let n_vars = L.len() as u32;
    let mut out = [0.0; 2];
    unsafe {
        assert_eq!(
            fmi2GetReal(fmu.c, [U as u32, n_vars].as_ptr(), 2, out.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            &format!(
                "unknown value reference {n_vars} (this FMU has 0..{})",
                n_vars - 1
            ),
        );
        fmu.reset();
        fmu.init(None);
        assert_eq!(
            fmi2GetReal(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            fmi2SetReal(fmu.c, std::ptr::null(), 0, std::ptr::null()),
            fmi2OK
        );
        assert_eq!(
            fmi2GetReal(fmu.c, std::ptr::null(), 2, out.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetReal: vr is NULL but its count is 2");
        fmu.reset();
        fmu.init(None);
        assert_eq!(
            fmi2SetReal(fmu.c, [Q_MEAS as u32].as_ptr(), 1, std::ptr::null()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2SetReal: value is NULL but its count is 1");
        fmu.reset();
        fmu.init(None);
        let mut i = 0;
        assert_eq!(
            fmi2GetInteger(fmu.c, [KP as u32].as_ptr(), 1, &mut i),
            fmi2Error
        );
        fmu.logged(fmi2Error, "`KP[1]` (vr 1) is a Real variable");
        fmu.reset();
        assert_eq!(
            fmi2SetInteger(fmu.c, [KP as u32].as_ptr(), 1, &5),
            fmi2Error
        );
        fmu.logged(fmi2Error, "is a Real variable");
        fmu.reset();
        fmu.init(None);
        let mut b = 0;
        assert_eq!(
            fmi2GetBoolean(fmu.c, [U as u32].as_ptr(), 1, &mut b),
            fmi2Error
        );
        fmu.logged(fmi2Error, "no Boolean or String variables (only Real)");
    }
    let me = Fmu::me();
    me.init(None);
    unsafe {
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let mut x = [0.0; 4];
        assert_eq!(fmi2GetContinuousStates(me.c, x.as_mut_ptr(), 2), fmi2Error);
        me.logged(fmi2Error, "nx = 2, but this FMU has 3 continuous states");
        me.reset();
        me.init(None);
        assert_eq!(fmi2GetDerivatives(me.c, x.as_mut_ptr(), 4), fmi2Error);
        me.logged(fmi2Error, "fmi2GetDerivatives: nx = 4");
        me.reset();
        me.init(None);
        assert_eq!(fmi2GetDerivatives(me.c, std::ptr::null_mut(), 3), fmi2Error);
        me.logged(fmi2Error, "derivatives is NULL but its count is 3");
        me.reset();
        me.init(None);
        assert_eq!(
            fmi2GetEventIndicators(me.c, std::ptr::null_mut(), 0),
            fmi2OK
        );
        assert_eq!(fmi2GetEventIndicators(me.c, x.as_mut_ptr(), 1), fmi2Error);
        me.logged(fmi2Error, "no event indicators");
    }
}

/// NaN/Inf values are refused at set time; gains ≤ 0 and invalid gravity constants at
/// fmi2ExitInitializationMode, naming the parameter; H ≤ 0 or NaN, a wrong communication point and
/// a step past stopTime are refused; in ME, non-finite time and states.
#[test]
fn non_finite_values_bad_gains_and_bad_steps() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.set(KP, f64::NAN), fmi2Error);
    fmu.logged(fmi2Error, "must be finite");
    for (vr, value, needle) in [
        (KP + 1, -5.0, "`KP[2]` must be > 0"),
        (KD, 0.0, "`KD[1]` must be > 0"),
        (KI + 2, -1e-300, "`KI[3]` must be > 0"),
        (M2, -1.0, "cylindrical.m2"),
        (M3, 0.0, "cylindrical.m3"),
    ] {
        fmu.reset();
        assert_eq!(
            fmu.set(vr, value),
            fmi2OK,
            "vr {vr} is settable before init"
        );
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
        }
        fmu.logged(fmi2Error, needle);
    }
    fmu.reset();
    fmu.init(Some(0.0105));
    assert_eq!(fmu.set(Q_MEAS, f64::INFINITY), fmi2Error);
    fmu.logged(fmi2Error, "must be finite");
    fmu.reset();
    fmu.init(Some(0.0105));
    assert_eq!(fmu.set(QDOT_MEAS + 2, f64::NEG_INFINITY), fmi2Error);
    fmu.logged(fmi2Error, "must be finite");
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        fmu.reset();
        fmu.init(Some(0.0105));
        assert_eq!(fmu.step(0.0, h), fmi2Error);
        fmu.logged(fmi2Error, "communicationStepSize must be finite and > 0");
    }
    fmu.reset();
    fmu.init(Some(0.0105));
    assert_eq!(fmu.step(0.5, 1e-3), fmi2Error);
    fmu.logged(fmi2Error, "currentCommunicationPoint = 0.5");
    fmu.reset();
    fmu.init(Some(0.0105));
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    assert_eq!(fmu.step(0.01, 0.001), fmi2Error);
    fmu.logged(fmi2Error, "stop time");
    let me = Fmu::me();
    me.init(None);
    unsafe {
        assert_eq!(fmi2SetTime(me.c, f64::NAN), fmi2Error);
        me.logged(fmi2Error, "time must be finite");
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let x = [0.0, f64::NAN, 0.0];
        assert_eq!(fmi2SetContinuousStates(me.c, x.as_ptr(), 3), fmi2Error);
        me.logged(fmi2Error, "states must be finite");
    }
}

/// Gains, set-point and gravity constants chosen by the test.
struct Chosen {
    kp: [f64; 3],
    kd: [f64; 3],
    ki: [f64; 3],
    q_ref: [f64; 3],
    m2: f64,
    m3: f64,
    g: f64,
}

const CHOSEN: Chosen = Chosen {
    kp: [7.0, 11.5, 13.25],
    kd: [2.5, 0.75, 3.0],
    ki: [0.5, 1.5, 4.0],
    q_ref: [0.3, -0.2, 0.45],
    m2: 2.5,
    m3: 1.25,
    g: 9.5,
};

impl Chosen {
    fn apply(&self, fmu: &Fmu) {
        fmu.set_all(KP, &self.kp);
        fmu.set_all(KD, &self.kd);
        fmu.set_all(KI, &self.ki);
        fmu.set_all(Q_REF, &self.q_ref);
        fmu.set_all(M2, &[self.m2, self.m3]);
        fmu.set_all(G, &[self.g]);
    }
    /// The documented law, by hand: `u = −KP(q_meas − q_ref) − KD·qdot_meas − KI·ups + g(q)`,
    /// `g = [0, g·(m2 + m3), 0]` for the cylindrical robot.
    fn u(&self, q: [f64; 3], qd: [f64; 3], ups: [f64; 3]) -> [f64; 3] {
        let gravity = [0.0, self.g * (self.m2 + self.m3), 0.0];
        std::array::from_fn(|j| {
            -self.kp[j] * (q[j] - self.q_ref[j]) - self.kd[j] * qd[j] - self.ki[j] * ups[j]
                + gravity[j]
        })
    }
}

/// Largest |a − b| / max(|b|, 1) over the entries.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// Through fmi2SetReal/fmi2DoStep/fmi2GetReal with gains chosen here: the output equals the
/// documented PID law computed by hand (including gravity compensation g·(m2 + m3) on joint 2),
/// reflects new inputs without a step (direct feedthrough), and each co-simulation step of any size
/// advances `ups` by `H·(q_meas − q_ref)`; `der(ups) = q_meas − q_ref`. Tolerance 1e-14 relative:
/// each value is a sum of at most four products of exactly chosen numbers, so the FMU and the
/// hand computation can differ only by the rounding of a few operations (≈ 1e-16 each).
#[test]
fn output_is_the_documented_pid_law_and_cs_integrates_exactly() {
    let c = &CHOSEN;
    let fmu = Fmu::cs();
    c.apply(&fmu);
    let mut ups = [0.02, -0.01, 0.005];
    fmu.set_all(UPS, &ups); // `ups` is settable before initialization
    fmu.init(None);
    let mut worst: f64 = 0.0;
    // Inputs at their defaults (0): u = KP·q_ref − KI·ups + g.
    let u = fmu.get3(U);
    worst = worst.max(rel(&u, &c.u([0.0; 3], [0.0; 3], ups)));
    assert!(rel(&u, &c.u([0.0; 3], [0.0; 3], ups)) <= 1e-14, "{u:?}");
    let mut t = 0.0;
    for (k, h) in [0.37, 1e-3, 0.25, 2.0e-3, 0.125].into_iter().enumerate() {
        let kf = k as f64;
        let q = [0.1 * kf - 0.05, 0.3 - 0.07 * kf, 0.2 + 0.01 * kf];
        let qd = [-0.4 + 0.1 * kf, 0.25, 0.6 - 0.2 * kf];
        fmu.set_all(Q_MEAS, &q);
        fmu.set_all(QDOT_MEAS, &qd);
        // Direct feedthrough: the new inputs show before any step.
        let u = fmu.get3(U);
        let expected = c.u(q, qd, ups);
        worst = worst.max(rel(&u, &expected));
        assert!(
            rel(&u, &expected) <= 1e-14,
            "before step {k}: {u:?} vs {expected:?}"
        );
        let der = fmu.get3(DER_UPS);
        let rate: [f64; 3] = std::array::from_fn(|j| q[j] - c.q_ref[j]);
        assert_eq!(der, rate, "der(ups) before step {k}");
        assert_eq!(fmu.step(t, h), fmi2OK);
        t += h;
        for j in 0..3 {
            ups[j] += h * rate[j];
        }
        let got = fmu.get3(UPS);
        worst = worst.max(rel(&got, &ups));
        assert!(
            rel(&got, &ups) <= 1e-14,
            "ups after step {k}: {got:?} vs {ups:?}"
        );
        let u = fmu.get3(U);
        let expected = c.u(q, qd, ups);
        worst = worst.max(rel(&u, &expected));
        assert!(
            rel(&u, &expected) <= 1e-14,
            "after step {k}: {u:?} vs {expected:?}"
        );
        assert_eq!(fmu.get(&[0]), vec![t], "time after step {k}");
    }
    let mut last = f64::NAN;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut last),
            fmi2OK
        );
    }
    assert_eq!(last, t);
    println!(
        "PID law and exact CS integration: worst relative deviation {worst:.2e} (bound 1e-14)"
    );
}

/// Model exchange: derivatives `q_meas − q_ref` (allowed in Event Mode by the FMI 2.0 table),
/// states set/get round trip, `u` follows the states set with fmi2SetContinuousStates, nominals
/// are 1 for each of the 3 states (no `nominal` declared, the standard's default), and the exact
/// directional derivatives are the law's coefficients: ∂u/∂q_meas = −KP, ∂u/∂qdot_meas = −KD,
/// ∂u/∂ups = −KI (diagonal), ∂der(ups)/∂q_meas = I. The Jacobian is asserted exactly (the law is
/// linear with constant gravity, so dual numbers carry only products by ±1 and the gains); the law
/// itself to 1e-14 relative as in the CS test.
#[test]
fn model_exchange_derivatives_states_nominals_and_exact_jacobian() {
    let c = &CHOSEN;
    let me = Fmu::me();
    c.apply(&me);
    me.init(None);
    let q = [0.7, -0.15, 0.05];
    let qd = [0.2, -0.1, 0.35];
    me.set_all(Q_MEAS, &q);
    me.set_all(QDOT_MEAS, &qd);
    let rate: [f64; 3] = std::array::from_fn(|j| q[j] - c.q_ref[j]);
    let mut dx = [f64::NAN; 3];
    unsafe {
        assert_eq!(
            fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 3),
            fmi2OK,
            "in Event Mode"
        );
        assert_eq!(dx, rate);
        let mut nominal = [0.0; 3];
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 3),
            fmi2OK
        );
        assert_eq!(nominal, [1.0; 3]);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let x = [0.125, -0.5, 0.75];
        assert_eq!(fmi2SetContinuousStates(me.c, x.as_ptr(), 3), fmi2OK);
        let mut back = [f64::NAN; 3];
        assert_eq!(fmi2GetContinuousStates(me.c, back.as_mut_ptr(), 3), fmi2OK);
        assert_eq!(back, x);
        assert_eq!(me.get3(UPS), x);
        let u = me.get3(U);
        let expected = c.u(q, qd, x);
        assert!(rel(&u, &expected) <= 1e-14, "{u:?} vs {expected:?}");
        println!(
            "ME law: relative deviation {:.2e} (bound 1e-14)",
            rel(&u, &expected)
        );
        assert_eq!(fmi2SetTime(me.c, 0.25), fmi2OK);
        assert_eq!(me.get(&[0]), vec![0.25]);
        let (mut event, mut stop) = (7, 7);
        assert_eq!(
            fmi2CompletedIntegratorStep(me.c, 1, &mut event, &mut stop),
            fmi2OK
        );
        assert_eq!((event, stop), (fmi2False, fmi2False));
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, back.as_mut_ptr(), 3),
            fmi2OK
        );
        assert_eq!(back, [1.0; 3]);
    }
    let unknowns: Vec<u32> = (U..U + 3)
        .chain(DER_UPS..DER_UPS + 3)
        .map(|v| v as u32)
        .collect();
    for (block, coefficient) in [
        (Q_MEAS, c.kp.map(|k| -k)),
        (QDOT_MEAS, c.kd.map(|k| -k)),
        (UPS, c.ki.map(|k| -k)),
    ] {
        for j in 0..3 {
            let known = (block + j) as u32;
            let mut du = [f64::NAN; 6];
            let st = unsafe {
                fmi2GetDirectionalDerivative(
                    me.c,
                    unknowns.as_ptr(),
                    6,
                    &known,
                    1,
                    &1.0,
                    du.as_mut_ptr(),
                )
            };
            assert_eq!(st, fmi2OK);
            let mut expected = [0.0; 6];
            expected[j] = coefficient[j];
            if block == Q_MEAS {
                expected[3 + j] = 1.0;
            }
            assert_eq!(du, expected, "d(u, der(ups))/d vr {known}");
        }
    }
    // Seeds scale linearly: seed 2.5 on q_meas[2] gives −2.5·KP[2].
    let mut du = [0.0];
    let st = unsafe {
        fmi2GetDirectionalDerivative(
            me.c,
            &(U as u32 + 1),
            1,
            &(Q_MEAS as u32 + 1),
            1,
            &2.5,
            du.as_mut_ptr(),
        )
    };
    assert_eq!((st, du[0]), (fmi2OK, -2.5 * c.kp[1]));
    // A gain is a parameter: not a known.
    let st = unsafe {
        fmi2GetDirectionalDerivative(me.c, &(U as u32), 1, &(KP as u32), 1, &1.0, du.as_mut_ptr())
    };
    assert_eq!(st, fmi2Error);
    me.logged(fmi2Error, "parameters are not provided");
}

/// Bad model-exchange call sequences, each against the FMI 2.0 state table (as the Reference FMUs
/// encode it, `fmu/fmi2-layer/src/mode.rs`): fmi2GetDerivatives in Instantiated or Initialization
/// Mode, fmi2SetTime in Initialization Mode, fmi2NewDiscreteStates in Continuous-Time Mode,
/// fmi2CompletedIntegratorStep and fmi2SetContinuousStates in Event Mode,
/// fmi2EnterContinuousTimeMode twice, fmi2DoStep on an ME instance, fmi2EnterEventMode /
/// fmi2SetTime / fmi2NewDiscreteStates after fmi2Terminate: each is fmi2Error with a logged
/// message. Afterwards the instance is in the Error state: getters (fmi2GetReal, fmi2GetDerivatives,
/// fmi2GetContinuousStates) still answer, setters and mode changes are refused, fmi2SetFMUstate of
/// a state saved before the error resumes in Continuous-Time Mode, fmi2Reset returns to
/// Instantiated. The calls allowed by the table (fmi2GetDerivatives in Event Mode and after
/// fmi2Terminate, fmi2EnterEventMode from Event Mode) succeed.
#[test]
fn model_exchange_bad_call_sequences_and_the_error_state() {
    let me = Fmu::me();
    let mut x = [0.0; 3];
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 7,
        terminateSimulation: 7,
        nominalsOfContinuousStatesChanged: 7,
        valuesOfContinuousStatesChanged: 7,
        nextEventTimeDefined: 7,
        nextEventTime: -1.0,
    };
    let (mut e, mut s) = (0, 0);
    unsafe {
        // Instantiated.
        assert_eq!(fmi2GetDerivatives(me.c, x.as_mut_ptr(), 3), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2GetDerivatives: illegal call sequence (not allowed in mode Instantiated)",
        );
        me.reset();
        assert_eq!(fmi2EnterEventMode(me.c), fmi2Error);
        me.logged(fmi2Error, "fmi2EnterEventMode: illegal call sequence");
        me.reset();
        // Initialization Mode.
        assert_eq!(fmi2EnterInitializationMode(me.c), fmi2OK);
        assert_eq!(fmi2GetDerivatives(me.c, x.as_mut_ptr(), 3), fmi2Error);
        me.logged(fmi2Error, "not allowed in mode InitializationMode");
        me.reset();
        assert_eq!(fmi2EnterInitializationMode(me.c), fmi2OK);
        assert_eq!(fmi2SetTime(me.c, 0.1), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2SetTime: illegal call sequence (not allowed in mode InitializationMode)",
        );
        me.reset();
        assert_eq!(fmi2EnterInitializationMode(me.c), fmi2OK);
        assert_eq!(
            fmi2GetContinuousStates(me.c, x.as_mut_ptr(), 3),
            fmi2OK,
            "allowed in Initialization Mode"
        );
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2Error);
        me.logged(fmi2Error, "fmi2NewDiscreteStates: illegal call sequence");
        // Event Mode.
        me.reset();
        me.init(None);
        assert_eq!(
            fmi2GetDerivatives(me.c, x.as_mut_ptr(), 3),
            fmi2OK,
            "allowed in Event Mode"
        );
        assert_eq!(fmi2EnterEventMode(me.c), fmi2OK, "allowed in Event Mode");
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2OK);
        assert_eq!(
            (
                info.newDiscreteStatesNeeded,
                info.terminateSimulation,
                info.nominalsOfContinuousStatesChanged,
                info.valuesOfContinuousStatesChanged,
                info.nextEventTimeDefined
            ),
            (0, 0, 0, 0, 0),
            "no events, no discrete states"
        );
        assert_eq!(
            fmi2CompletedIntegratorStep(me.c, 1, &mut e, &mut s),
            fmi2Error
        );
        me.logged(
            fmi2Error,
            "fmi2CompletedIntegratorStep: illegal call sequence (not allowed in mode EventMode)",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2NewDiscreteStates(me.c, std::ptr::null_mut()), fmi2Error);
        me.logged(fmi2Error, "fmi2eventInfo is NULL");
        // Continuous-Time Mode.
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2NewDiscreteStates: illegal call sequence (not allowed in mode ContinuousTimeMode)",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2EnterContinuousTimeMode: illegal call sequence",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(
            fmi2CompletedIntegratorStep(me.c, 1, std::ptr::null_mut(), &mut s),
            fmi2Error
        );
        me.logged(fmi2Error, "enterEventMode is NULL");
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(fmi2SetContinuousStates(me.c, x.as_ptr(), 2), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2SetContinuousStates: nx = 2, but this FMU has 3 continuous states",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(
            fmi2SetContinuousStates(me.c, std::ptr::null(), 3),
            fmi2Error
        );
        me.logged(fmi2Error, "x is NULL but its count is 3");
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(fmi2DoStep(me.c, 0.0, 1e-3, 1), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2DoStep: only available for CoSimulation, this instance is ModelExchange",
        );
        // Terminated.
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(fmi2Terminate(me.c), fmi2OK);
        assert_eq!(
            fmi2GetDerivatives(me.c, x.as_mut_ptr(), 3),
            fmi2OK,
            "allowed after terminate"
        );
        assert_eq!(fmi2EnterEventMode(me.c), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2EnterEventMode: illegal call sequence (not allowed in mode Terminated)",
        );
        let after_terminate: [fn(fmi2Component) -> fmi2Status; 3] = [
            |c| fmi2SetTime(c, 1.0),
            |c| {
                let mut info = fmi2EventInfo {
                    newDiscreteStatesNeeded: 0,
                    terminateSimulation: 0,
                    nominalsOfContinuousStatesChanged: 0,
                    valuesOfContinuousStatesChanged: 0,
                    nextEventTimeDefined: 0,
                    nextEventTime: 0.0,
                };
                fmi2NewDiscreteStates(c, &mut info)
            },
            |c| fmi2Terminate(c),
        ];
        for f in after_terminate {
            me.reset();
            me.init(None);
            assert_eq!(fmi2Terminate(me.c), fmi2OK);
            assert_eq!(f(me.c), fmi2Error);
            me.logged(fmi2Error, "not allowed in mode Terminated");
        }
    }

    // The Error state after a bad call in Continuous-Time Mode, and the ways out of it.
    let c = &CHOSEN;
    me.reset();
    c.apply(&me);
    me.init(None);
    let q = [0.4, 0.1, -0.3];
    me.set_all(Q_MEAS, &q);
    unsafe {
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let ups = [0.01, 0.02, 0.03];
        assert_eq!(fmi2SetContinuousStates(me.c, ups.as_ptr(), 3), fmi2OK);
        let mut saved: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(me.c, &mut saved), fmi2OK);
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2Error);
        me.logged(fmi2Error, "illegal call sequence");
        // Getters answer in the Error state, with the values at the error.
        let mut dx = [f64::NAN; 3];
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 3), fmi2OK);
        assert_eq!(dx, std::array::from_fn(|j| q[j] - c.q_ref[j]));
        assert_eq!(fmi2GetContinuousStates(me.c, x.as_mut_ptr(), 3), fmi2OK);
        assert_eq!(x, ups);
        assert_eq!(me.get3(UPS), ups);
        // Setters and mode changes do not.
        assert_eq!(me.set(Q_MEAS, 0.0), fmi2Error);
        me.logged(fmi2Error, "not allowed in mode Error");
        assert_eq!(fmi2SetContinuousStates(me.c, ups.as_ptr(), 3), fmi2Error);
        assert_eq!(fmi2EnterEventMode(me.c), fmi2Error);
        assert_eq!(
            fmi2CompletedIntegratorStep(me.c, 1, &mut e, &mut s),
            fmi2Error
        );
        assert_eq!(fmi2Terminate(me.c), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2Terminate: illegal call sequence (not allowed in mode Error)",
        );
        // fmi2SetFMUstate of the earlier state: back in Continuous-Time Mode, integration goes on.
        assert_eq!(fmi2SetFMUstate(me.c, saved), fmi2OK);
        let later = [0.5, 0.25, 0.125];
        assert_eq!(fmi2SetContinuousStates(me.c, later.as_ptr(), 3), fmi2OK);
        assert_eq!(fmi2CompletedIntegratorStep(me.c, 1, &mut e, &mut s), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(me.c, &mut saved), fmi2OK);
        // And fmi2Reset: Instantiated again (fmi2GetDerivatives refused there, init works).
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2Error);
        me.reset();
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 3), fmi2Error);
        me.logged(fmi2Error, "not allowed in mode Instantiated");
        me.reset();
        me.init(None);
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 3), fmi2OK);
    }
}

/// The optional CS functions the PID declares unsupported (no `canInterpolateInputs`, no
/// `maxOutputDerivativeOrder` in modelDescription.xml, so false and 0): fmi2GetRealOutputDerivatives
/// and fmi2SetRealInputDerivatives are fmi2Error with "not supported" and never write the output;
/// fmi2CancelStep is an error (no asynchronous step). Status inquiries follow FMI 2.0 §4.2.3 ("If
/// a status is required which cannot be retrieved by the slave it returns fmi2Discard"):
/// LastSuccessfulTime and Terminated answer, every other valid kind of every status function is
/// fmi2Discard with a `logStatusDiscard` message in debug mode (state unchanged: a step still
/// works), a kind outside 0..3 or a NULL value pointer
/// is fmi2Error. Get/SetString: no String variables, so a known vr, an unknown vr and NULL arrays
/// with n > 0 are errors, n = 0 is fine. Nominals: 3 ones, in Instantiated too; wrong nx, NULL or
/// a CS instance are errors.
#[test]
fn optional_functions_status_inquiries_strings_and_nominals() {
    let fmu = Fmu::cs();
    let refresh = |fmu: &Fmu| {
        fmu.reset();
        fmu.init(None);
    };
    fmu.init(None);
    unsafe {
        let vr = [U as u32];
        let order = [1];
        let mut value = [42.0];
        assert_eq!(
            fmi2GetRealOutputDerivatives(fmu.c, vr.as_ptr(), 1, order.as_ptr(), value.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder is 0)",
        );
        assert_eq!(value, [42.0], "nothing written");
        refresh(&fmu);
        assert_eq!(
            fmi2GetRealOutputDerivatives(
                fmu.c,
                std::ptr::null(),
                3,
                std::ptr::null(),
                std::ptr::null_mut()
            ),
            fmi2Error
        );
        fmu.logged(fmi2Error, "not supported");
        refresh(&fmu);
        assert_eq!(
            fmi2SetRealInputDerivatives(
                fmu.c,
                [Q_MEAS as u32].as_ptr(),
                1,
                order.as_ptr(),
                [1.0].as_ptr()
            ),
            fmi2Error
        );
        fmu.logged(fmi2Error, "not supported (canInterpolateInputs is false");
        refresh(&fmu);
        assert_eq!(fmi2CancelStep(fmu.c), fmi2Error);
        fmu.logged(fmi2Error, "fmi2CancelStep: illegal call sequence");
        fmu.reset();
        let mut d = 0.0;
        assert_eq!(
            fmi2GetRealOutputDerivatives(fmu.c, vr.as_ptr(), 1, order.as_ptr(), &mut d),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            "illegal call sequence (not allowed in mode Instantiated)",
        );

        // Status inquiries.
        refresh(&fmu);
        assert_eq!(fmu.step(0.0, 0.004), fmi2OK);
        // Debug logging on: FMI 2.0 §2.1.3 expects a Discard's message to be shown in debug mode
        // (and says the logger "should not show a message" otherwise; the layer logs discards
        // always, as docs/fmus.md ("Assumptions and choices (named)") documents; not asserted either way here).
        assert_eq!(fmi2SetDebugLogging(fmu.c, 1, 0, std::ptr::null()), fmi2OK);
        let mut r = f64::NAN;
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut r),
            fmi2OK
        );
        assert_eq!(r, 0.004);
        let mut b = 7;
        assert_eq!(fmi2GetBooleanStatus(fmu.c, fmi2Terminated, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
        let mut status = -1;
        let mut int = -1;
        let mut string: fmi2String = std::ptr::null();
        let mut discarded = 0;
        for kind in [
            fmi2DoStepStatus,
            fmi2PendingStatus,
            fmi2LastSuccessfulTime,
            fmi2Terminated,
        ] {
            let calls: [(&str, fmi2Status); 5] = [
                ("fmi2GetStatus", fmi2GetStatus(fmu.c, kind, &mut status)),
                (
                    "fmi2GetIntegerStatus",
                    fmi2GetIntegerStatus(fmu.c, kind, &mut int),
                ),
                (
                    "fmi2GetStringStatus",
                    fmi2GetStringStatus(fmu.c, kind, &mut string),
                ),
                ("fmi2GetRealStatus", fmi2GetRealStatus(fmu.c, kind, &mut r)),
                (
                    "fmi2GetBooleanStatus",
                    fmi2GetBooleanStatus(fmu.c, kind, &mut b),
                ),
            ];
            for (name, st) in calls {
                let answers = (name == "fmi2GetRealStatus" && kind == fmi2LastSuccessfulTime)
                    || (name == "fmi2GetBooleanStatus" && kind == fmi2Terminated);
                if answers {
                    assert_eq!(st, fmi2OK, "{name}({kind})");
                } else {
                    assert_eq!(st, fmi2Discard, "{name}({kind})");
                    discarded += 1;
                }
            }
            fmu.logged(
                fmi2Discard,
                "not available from this function (no asynchronous steps)",
            );
            assert_eq!(
                fmu.log.lock().unwrap().last().unwrap().1,
                "logStatusDiscard"
            );
        }
        assert_eq!(discarded, 18);
        assert!(string.is_null(), "fmi2GetStringStatus wrote no string");
        // A discard leaves the instance where it was: the next step works.
        assert_eq!(fmu.step(0.004, 0.001), fmi2OK);
        for kind in [-1, 4, 9, i32::MIN, i32::MAX] {
            refresh(&fmu);
            assert_eq!(fmi2GetIntegerStatus(fmu.c, kind, &mut int), fmi2Error);
            fmu.logged(
                fmi2Error,
                &format!("fmi2GetIntegerStatus: {kind} is not an fmi2StatusKind (0..3)"),
            );
            refresh(&fmu);
            assert_eq!(fmi2GetStringStatus(fmu.c, kind, &mut string), fmi2Error);
            fmu.logged(fmi2Error, "is not an fmi2StatusKind");
            refresh(&fmu);
            assert_eq!(fmi2GetBooleanStatus(fmu.c, kind, &mut b), fmi2Error);
            fmu.logged(fmi2Error, "is not an fmi2StatusKind");
        }
        refresh(&fmu);
        assert_eq!(
            fmi2GetIntegerStatus(fmu.c, fmi2DoStepStatus, std::ptr::null_mut()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetIntegerStatus: value is NULL");
        refresh(&fmu);
        assert_eq!(
            fmi2GetStringStatus(fmu.c, fmi2PendingStatus, std::ptr::null_mut()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetStringStatus: value is NULL");
        fmu.reset();
        assert_eq!(
            fmi2GetStatus(fmu.c, fmi2DoStepStatus, &mut status),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            "illegal call sequence (not allowed in mode Instantiated)",
        );

        // Strings.
        refresh(&fmu);
        let mut strings: [fmi2String; 2] = [std::ptr::null(); 2];
        assert_eq!(
            fmi2GetString(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            fmi2SetString(fmu.c, std::ptr::null(), 0, std::ptr::null()),
            fmi2OK
        );
        assert_eq!(
            fmi2GetString(fmu.c, [U as u32].as_ptr(), 1, strings.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetString: `u[1]` (vr 22) is a Real variable; this FMU has no Boolean or String variables (only Real)");
        assert!(strings.iter().all(|s| s.is_null()), "nothing written");
        refresh(&fmu);
        assert_eq!(
            fmi2GetString(fmu.c, [9999].as_ptr(), 1, strings.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetString: unknown value reference 9999");
        refresh(&fmu);
        assert_eq!(
            fmi2GetString(fmu.c, std::ptr::null(), 2, strings.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetString: vr is NULL but its count is 2");
        refresh(&fmu);
        assert_eq!(
            fmi2GetString(fmu.c, [U as u32].as_ptr(), 1, std::ptr::null_mut()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetString: value is NULL but its count is 1");
        fmu.reset();
        let text = CString::new("hello").unwrap();
        assert_eq!(
            fmi2SetString(fmu.c, [KP as u32].as_ptr(), 1, &text.as_ptr()),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            "fmi2SetString: `KP[1]` (vr 1) is a Real variable",
        );
        fmu.reset();
        assert_eq!(
            fmi2SetString(fmu.c, [4242].as_ptr(), 1, &text.as_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2SetString: unknown value reference 4242");
        fmu.reset();
        assert_eq!(
            fmi2SetString(fmu.c, [KP as u32].as_ptr(), 1, std::ptr::null()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2SetString: value is NULL but its count is 1");

        // Nominals.
        let mut nominal = [0.0; 3];
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(fmu.c, nominal.as_mut_ptr(), 3),
            fmi2Error
        );
        fmu.logged(fmi2Error, "only available for ModelExchange");
        let me = Fmu::me();
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 3),
            fmi2OK,
            "in Instantiated"
        );
        assert_eq!(nominal, [1.0; 3]);
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 2),
            fmi2Error
        );
        me.logged(fmi2Error, "nx = 2, but this FMU has 3 continuous states");
        me.reset();
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, std::ptr::null_mut(), 3),
            fmi2Error
        );
        me.logged(fmi2Error, "x_nominal is NULL but its count is 3");
        me.reset();
        assert_eq!(fmi2EnterInitializationMode(me.c), fmi2OK);
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 3),
            fmi2Error
        );
        me.logged(fmi2Error, "not allowed in mode InitializationMode");
    }
}

/// fmi2SetDebugLogging with the log categories of the model description: each category is
/// accepted; with debug logging on, mode changes are logged under `logEvents` and errors under
/// `logStatusError`; restricting to `logStatusError` or switching logging off silences the event
/// messages (errors are always logged, as documented); an unknown category is fmi2Error naming it;
/// a NULL category array with n > 0 or a NULL entry is fmi2Error; fmi2Reset restores the logging
/// state given to fmi2Instantiate.
#[test]
fn debug_logging_and_log_categories() {
    let setup = PidSetup::paper();
    let (xml, _) = xml::model_description::<Pid>(&setup, &Pid::info(&setup));
    let declared: Vec<String> = xml
        .split("<Category name=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_string())
        .collect();
    assert_eq!(
        declared,
        [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll"
        ]
    );
    let fmu = Fmu::cs();
    let events = |fmu: &Fmu| {
        fmu.log.lock().unwrap().clear();
        fmu.init(None);
        fmu.reset();
        let log = fmu.log.lock().unwrap();
        log.iter()
            .filter(|m| m.0 == fmi2OK)
            .cloned()
            .collect::<Vec<_>>()
    };
    assert!(
        events(&fmu).is_empty(),
        "instantiated with loggingOn = false"
    );
    let set = |fmu: &Fmu, on: bool, names: &[&str]| fmu.debug(on, names);
    for name in &declared {
        assert_eq!(set(&fmu, true, &[name]), fmi2OK, "{name}");
    }
    assert_eq!(
        set(
            &fmu,
            true,
            &declared.iter().map(|s| s.as_str()).collect::<Vec<_>>()
        ),
        fmi2OK
    );
    // All debug messages (n = 0), then only logEvents.
    for names in [&[][..], &["logEvents"][..], &["logAll"][..]] {
        assert_eq!(set(&fmu, true, names), fmi2OK);
        fmu.log.lock().unwrap().clear();
        fmu.init(None);
        let log = fmu.log.lock().unwrap().clone();
        assert!(log.len() >= 2, "{names:?}: {log:?}");
        assert!(
            log.iter().all(|m| m.0 == fmi2OK && m.1 == "logEvents"),
            "{log:?}"
        );
        assert!(
            log.iter()
                .any(|m| m.2.contains("entered initialization mode")),
            "{log:?}"
        );
        // An error goes out under logStatusError.
        assert_eq!(fmu.step(1.0, 1e-3), fmi2Error);
        let last = fmu.log.lock().unwrap().last().cloned().unwrap();
        assert_eq!((last.0, last.1.as_str()), (fmi2Error, "logStatusError"));
        // fmi2Reset restores loggingOn = false of fmi2Instantiate; its own event is not logged.
        fmu.log.lock().unwrap().clear();
        fmu.reset();
        assert!(fmu.log.lock().unwrap().is_empty());
        assert!(events(&fmu).is_empty(), "after reset, {names:?}");
    }
    // Only errors requested, or logging off: no event messages, errors still logged.
    for (on, names) in [
        (true, &["logStatusError"][..]),
        (true, &["logStatusWarning"][..]),
        (false, &[][..]),
        (false, &["logEvents"][..]),
    ] {
        assert_eq!(set(&fmu, on, names), fmi2OK);
        fmu.log.lock().unwrap().clear();
        fmu.init(None);
        assert!(
            fmu.log.lock().unwrap().is_empty(),
            "{on} {names:?}: {:?}",
            fmu.log.lock().unwrap()
        );
        assert_eq!(fmu.step(1.0, 1e-3), fmi2Error);
        assert_eq!(fmu.log.lock().unwrap().len(), 1);
        fmu.logged(fmi2Error, "currentCommunicationPoint");
        fmu.reset();
    }
    // Unknown category: an error naming it (and the instance is in the Error state).
    assert_eq!(set(&fmu, true, &["logEvents", "logNoSuchThing"]), fmi2Error);
    fmu.logged(fmi2Error, "fmi2SetDebugLogging: unknown log category `logNoSuchThing` (known: logEvents, logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal, logAll)");
    assert_eq!(unsafe { fmi2EnterInitializationMode(fmu.c) }, fmi2Error);
    fmu.logged(fmi2Error, "not allowed in mode Error");
    fmu.reset();
    // NULL pointers.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, 1, 2, std::ptr::null()),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            "fmi2SetDebugLogging: categories is NULL but its count is 2",
        );
        fmu.reset();
        let entries = [c"logEvents".as_ptr(), std::ptr::null()];
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, 1, 2, entries.as_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2SetDebugLogging: a category is NULL");
        fmu.reset();
        assert_eq!(fmi2SetDebugLogging(fmu.c, 1, 0, std::ptr::null()), fmi2OK);
    }
}

/// FMU state: get/set and serialize/deserialize round trips are bit-exact and resume identically
/// (same instance and a fresh one); serializing twice gives the same bytes; a state of another
/// instance, corrupted bytes, a truncated buffer and a CS state given to an ME instance are refused
/// with a message.
#[test]
fn state_round_trips_bit_exactly_and_resumes_identically() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.set(KI + 1, 3.5), fmi2OK);
    fmu.init(None);
    run(&fmu, 0, 20, 2.0);
    let bytes = save(&fmu);
    let continued = run(&fmu, 20, 300, 2.0);
    load(&fmu, &bytes);
    assert_eq!(run(&fmu, 20, 300, 2.0), continued);
    // A fresh instance (default KI[2]) restored from the bytes has the saved gain and state.
    let other = Fmu::cs();
    load(&other, &bytes);
    assert_eq!(other.get(&[KI + 1]), vec![3.5]);
    assert_eq!(run(&other, 20, 300, 2.0), continued);
    unsafe {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(fmu.c, &mut s), fmi2OK);
        let a = run(&fmu, 320, 50, 2.0);
        assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK);
        assert_eq!(run(&fmu, 320, 50, 2.0), a);
        assert_eq!(save(&fmu), save(&fmu));
        assert_eq!(fmi2SetFMUstate(other.c, s), fmi2Error);
        other.logged(fmi2Error, "not a state of this instance");
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
    }
    let other = Fmu::cs();
    let mut garbage = bytes.clone();
    garbage[3] ^= 0xff;
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(
                other.c,
                garbage.as_ptr() as *const fmi2Byte,
                garbage.len(),
                &mut s
            ),
            fmi2Error
        );
        other.logged(fmi2Error, "magic");
        other.reset();
        assert_eq!(
            fmi2DeSerializeFMUstate(
                other.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len() - 1,
                &mut s
            ),
            fmi2Error
        );
        other.logged(fmi2Error, "truncated");
        let me = Fmu::me();
        assert_eq!(
            fmi2DeSerializeFMUstate(me.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut s),
            fmi2Error
        );
        me.logged(fmi2Error, "other interface type");
    }
}

/// fmi2Reset returns to the state right after fmi2Instantiate: a parameter set before reset is
/// back at its default, `ups` restarts at 0 and time at the start, so the same settings give the
/// same run bit for bit; without them the run differs.
#[test]
fn reset_restores_the_instantiated_state() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.set(KD + 2, 0.25), fmi2OK);
    fmu.init(None);
    let first = run(&fmu, 0, 100, 3.0);
    fmu.reset();
    assert_eq!(fmu.set(KD + 2, 0.25), fmi2OK);
    fmu.init(None);
    assert_eq!(fmu.get3(UPS), [0.0; 3]);
    assert_eq!(fmu.get(&[0]), vec![0.0]);
    assert_eq!(run(&fmu, 0, 100, 3.0), first);
    fmu.reset();
    fmu.init(None);
    assert_ne!(run(&fmu, 0, 100, 3.0), first);
    assert_eq!(fmu.get(&[0]), vec![0.1], "time");
}

/// Two instances (one ME, two CS) with different gains, driven interleaved, give the same bits as
/// each alone; 8 threads, each with its own instance, agree with sequential runs.
#[test]
fn instances_are_independent_and_threads_agree_with_sequential_runs() {
    let a = Fmu::cs();
    let b = Fmu::cs();
    let me = Fmu::me();
    assert_eq!(b.set(KP, 40.0), fmi2OK);
    a.init(None);
    b.init(None);
    me.init(None);
    let (mut ia, mut ib) = (Vec::new(), Vec::new());
    for k in 0..200 {
        ia.extend(run(&a, k, 1, 1.0));
        ib.extend(run(&b, k, 1, 2.0));
        me.set_all(Q_MEAS, &[k as f64, 0.0, 0.0]);
    }
    let alone = Fmu::cs();
    alone.init(None);
    assert_eq!(run(&alone, 0, 200, 1.0), ia);
    assert_ne!(ia, ib);
    let sequential: Vec<Vec<u64>> = (0..8)
        .map(|i| {
            let f = Fmu::cs();
            f.init(None);
            run(&f, 0, 300, 1.0 + i as f64)
        })
        .collect();
    let threaded: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|i| {
                s.spawn(move || {
                    let f = Fmu::cs();
                    f.init(None);
                    run(&f, 0, 300, 1.0 + i as f64)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(threaded, sequential);
}

/// In the Error state the FMI 2.0 tables allow the getters (fmi2GetReal, fmi2GetDerivatives, …);
/// after an error before initialization (a call out of order in Instantiated) they answer with
/// the values at the error: the parameters as set, the output by the documented law at the start
/// inputs; after a failed fmi2ExitInitializationMode they fail naming the invalid parameter.
/// (Regression: they used to fail with "internal: the model is not configured".) Law to 1e-14
/// relative as in the CS test.
#[test]
fn getters_answer_in_the_error_state_entered_before_initialization() {
    let c = &CHOSEN;
    let fmu = Fmu::cs();
    c.apply(&fmu);
    let ups = [0.5, -0.25, 0.125];
    fmu.set_all(UPS, &ups);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    fmu.logged(
        fmi2Error,
        "illegal call sequence (not allowed in mode Instantiated)",
    );
    assert_eq!(
        fmu.get(&[KP, KD + 1, KI + 2]),
        vec![c.kp[0], c.kd[1], c.ki[2]]
    );
    let u = fmu.get3(U);
    let expected = c.u([0.0; 3], [0.0; 3], ups);
    assert!(rel(&u, &expected) <= 1e-14, "{u:?} vs {expected:?}");
    println!(
        "Error-state getter: u vs law, relative deviation {:.2e} (bound 1e-14)",
        rel(&u, &expected)
    );
    assert_eq!(fmu.set(KP, 1.0), fmi2Error, "still the Error state");
    fmu.reset();
    assert_eq!(fmu.set(KP + 1, -5.0), fmi2OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
    }
    let mut v = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &(U as u32), 1, &mut v) },
        fmi2Error
    );
    fmu.logged(fmi2Error, "`KP[2]` must be > 0");
    let me = Fmu::me();
    c.apply(&me);
    let mut dx = [f64::NAN; 3];
    unsafe {
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 3), fmi2Error);
        me.logged(fmi2Error, "not allowed in mode Instantiated");
        assert_eq!(
            fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 3),
            fmi2OK,
            "in the Error state"
        );
    }
    assert_eq!(dx, c.q_ref.map(|r| 0.0 - r));
}

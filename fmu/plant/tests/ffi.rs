//! The plant's C interface called directly (the exports are ordinary Rust functions of the rlib):
//! every class of bad call returns the right status and logs; state round trips are bit-exact;
//! reset, independent instances and 32 threads.
//!
//! The harness (log capture, instance wrapper, state save/load) is `fmi2_testing`, shared
//! with the PID's tests.

use faultpid_plant::fmi2_exports::*;
use faultpid_plant::*;
use fmi2_layer::types::*;
use fmi2_layer::{Model, xml};
use fmi2_testing::{self as testing, Log, callbacks, load, save};
use std::ffi::{CStr, CString, c_char, c_void};
use std::sync::Mutex;

/// Value references of the paper's robot (the layout every test here uses).
const L: Layout = Layout::cylindrical();
const M2: usize = L.robot() + 3;
const M3: usize = L.robot() + 4;
const FA: usize = L.fa();
const H: usize = L.h();
const INTEGRATOR: usize = L.integrator();
const U: usize = L.u();
const PHI_P: usize = L.phi_p();
const PHI_A: usize = L.phi_a();
const Q: usize = L.q();
const QDOT: usize = L.qdot();
const Q_MEAS: usize = L.q_meas();
const DER_Q: usize = L.der_q();
const DER_QDOT: usize = L.der_qdot();

/// The plant under the shared FFI harness (`fmi2_testing`): its exports and GUID.
struct PlantFmu;

impl testing::Target for PlantFmu {
    const EXPORTS: testing::Exports = fmi2_testing::test_exports!(faultpid_plant::fmi2_exports);
    fn guid() -> String {
        guid()
    }
}

type Fmu = testing::Fmu<PlantFmu>;

fn guid() -> String {
    let setup = PlantSetup::paper();
    xml::model_description::<Plant>(&setup, &Plant::info(&setup)).1
}

/// Drive a CS run with time-varying inputs; returns every state after every step.
fn run(fmu: &Fmu, from_step: usize, steps: usize, amplitude: f64) -> Vec<u64> {
    let mut bits = Vec::new();
    for k in from_step..from_step + steps {
        let t = k as f64 * 1e-3;
        assert_eq!(fmu.set(U, amplitude * (3.0 * t).sin()), fmi2OK);
        assert_eq!(fmu.set(U + 1, 9.81 * 3.5 + amplitude * t), fmi2OK);
        assert_eq!(fmu.set(PHI_P, 0.01 * amplitude), fmi2OK);
        assert_eq!(fmu.step(t, 1e-3), fmi2OK);
        bits.extend(
            fmu.get(&[Q, Q + 1, Q + 2, QDOT, QDOT + 1, QDOT + 2, Q_MEAS])
                .iter()
                .map(|v| v.to_bits()),
        );
    }
    bits
}

/// The FMI 2.0 function set (fmi2FunctionTypes.h: 25 common, 10 model-exchange, 9
/// co-simulation functions): each export assigned to the standard's function-pointer type (a
/// wrong signature does not compile), then every one of the 44 names looked up with `dlsym` in
/// the built cdylib (`libfaultpid_plant.so`, next to this test binary in `target/<profile>/deps`)
/// and found defined in that file (`dladdr`); a non-standard name is not found (the lookup can
/// fail). `fmi2GetVersion`/`fmi2GetTypesPlatform` return "2.0"/"default", both called directly
/// and through the cdylib's symbols. dlopen/dlsym/dladdr are glibc's (no extra crate).
#[test]
fn version_platform_and_44_exports_with_standard_signatures() {
    use std::ffi::c_int;
    #[repr(C)]
    struct DlInfo {
        dli_fname: *const c_char,
        dli_fbase: *mut c_void,
        dli_sname: *const c_char,
        dli_saddr: *mut c_void,
    }
    unsafe extern "C" {
        fn dlopen(filename: *const c_char, flag: c_int) -> *mut c_void;
        fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
        fn dlerror() -> *const c_char;
        fn dladdr(addr: *const c_void, info: *mut DlInfo) -> c_int;
    }
    const RTLD_NOW: c_int = 2;

    // Compile time: each exported function has the standard's signature.
    macro_rules! standard {
        ($($f:ident: $t:ident),* $(,)?) => {
            [$({
                let f: $t = $f;
                let _ = f;
                stringify!($f)
            }),*]
        };
    }
    let names = standard![
        fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
        fmi2GetVersion: fmi2GetVersionTYPE,
        fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
        fmi2Instantiate: fmi2InstantiateTYPE,
        fmi2FreeInstance: fmi2FreeInstanceTYPE,
        fmi2SetupExperiment: fmi2SetupExperimentTYPE,
        fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
        fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
        fmi2Terminate: fmi2TerminateTYPE,
        fmi2Reset: fmi2ResetTYPE,
        fmi2GetReal: fmi2GetRealTYPE,
        fmi2GetInteger: fmi2GetIntegerTYPE,
        fmi2GetBoolean: fmi2GetBooleanTYPE,
        fmi2GetString: fmi2GetStringTYPE,
        fmi2SetReal: fmi2SetRealTYPE,
        fmi2SetInteger: fmi2SetIntegerTYPE,
        fmi2SetBoolean: fmi2SetBooleanTYPE,
        fmi2SetString: fmi2SetStringTYPE,
        fmi2GetFMUstate: fmi2GetFMUstateTYPE,
        fmi2SetFMUstate: fmi2SetFMUstateTYPE,
        fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
        fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
        fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
        fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
        fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
        // Model exchange.
        fmi2EnterEventMode: fmi2EnterEventModeTYPE,
        fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE,
        fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE,
        fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
        fmi2SetTime: fmi2SetTimeTYPE,
        fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE,
        fmi2GetDerivatives: fmi2GetDerivativesTYPE,
        fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE,
        fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE,
        fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE,
        // Co-simulation.
        fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
        fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
        fmi2DoStep: fmi2DoStepTYPE,
        fmi2CancelStep: fmi2CancelStepTYPE,
        fmi2GetStatus: fmi2GetStatusTYPE,
        fmi2GetRealStatus: fmi2GetRealStatusTYPE,
        fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
        fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
        fmi2GetStringStatus: fmi2GetStringStatusTYPE,
    ];
    assert_eq!(names.len(), 44);
    let unique: std::collections::BTreeSet<&str> = names.iter().copied().collect();
    assert_eq!(unique.len(), 44, "no name twice");

    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }

    // Run time: the cdylib cargo built for this test exports all 44.
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap();
    let lib = [
        dir.join("libfaultpid_plant.so"),
        dir.join("../libfaultpid_plant.so"),
    ]
    .into_iter()
    .find(|p| p.exists())
    .unwrap_or_else(|| panic!("no libfaultpid_plant.so next to {}", exe.display()));
    let lib = lib.canonicalize().unwrap();
    let path = CString::new(lib.to_str().unwrap()).unwrap();
    // Never closed: unloading a Rust cdylib is not guaranteed safe, and the process ends anyway.
    let handle = unsafe { dlopen(path.as_ptr(), RTLD_NOW) };
    assert!(
        !handle.is_null(),
        "dlopen {}: {:?}",
        lib.display(),
        unsafe { CStr::from_ptr(dlerror()) }
    );
    let lookup = |name: &str| -> *mut c_void {
        let c = CString::new(name).unwrap();
        unsafe { dlsym(handle, c.as_ptr()) }
    };
    let mut missing = Vec::new();
    for name in names {
        let address = lookup(name);
        if address.is_null() {
            missing.push(name);
            continue;
        }
        let mut info = DlInfo {
            dli_fname: std::ptr::null(),
            dli_fbase: std::ptr::null_mut(),
            dli_sname: std::ptr::null(),
            dli_saddr: std::ptr::null_mut(),
        };
        assert_ne!(unsafe { dladdr(address, &mut info) }, 0, "{name}");
        let file = unsafe { CStr::from_ptr(info.dli_fname) }.to_str().unwrap();
        let file = std::path::Path::new(file).canonicalize().unwrap();
        assert_eq!(file, lib, "{name} resolves into {}", file.display());
        let symbol = unsafe { CStr::from_ptr(info.dli_sname) }.to_str().unwrap();
        assert_eq!(symbol, name, "the address is {name}'s own symbol");
    }
    assert!(
        missing.is_empty(),
        "not exported by {}: {missing:?}",
        lib.display()
    );
    assert!(
        lookup("fmi2GetVersionX").is_null(),
        "a non-standard name is not found"
    );
    #[allow(clippy::missing_transmute_annotations)]
    let (version, platform): (fmi2GetVersionTYPE, fmi2GetTypesPlatformTYPE) = unsafe {
        (
            std::mem::transmute(lookup("fmi2GetVersion")),
            std::mem::transmute(lookup("fmi2GetTypesPlatform")),
        )
    };
    unsafe {
        assert_eq!(CStr::from_ptr(version()).to_str().unwrap(), "2.0");
        assert_eq!(CStr::from_ptr(platform()).to_str().unwrap(), "default");
    }
    println!(
        "{}: all {} FMI 2.0 functions exported with their standard signatures",
        lib.display(),
        names.len()
    );
}

#[test]
fn instantiate_rejects_bad_arguments_with_a_message() {
    let (c, log, _f) = Fmu::try_new(fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}");
    assert!(c.is_null());
    assert!(log.lock().unwrap()[0].2.contains("GUID mismatch"));
    let (c, log, _f) = Fmu::try_new(7, &guid());
    assert!(c.is_null());
    assert!(log.lock().unwrap()[0].2.contains("fmuType 7"));
    let g = CString::new(guid()).unwrap();
    let name = CString::new("x").unwrap();
    unsafe {
        assert!(
            fmi2Instantiate(
                name.as_ptr(),
                1,
                g.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0
            )
            .is_null()
        );
        let no_logger = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        assert!(
            fmi2Instantiate(
                name.as_ptr(),
                1,
                g.as_ptr(),
                std::ptr::null(),
                &no_logger,
                0,
                0
            )
            .is_null()
        );
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let f = callbacks(&log);
        assert!(
            fmi2Instantiate(std::ptr::null(), 1, g.as_ptr(), std::ptr::null(), &*f, 0, 0).is_null()
        );
        assert!(log.lock().unwrap()[0].2.contains("instanceName is NULL"));
        assert!(
            fmi2Instantiate(
                name.as_ptr(),
                1,
                std::ptr::null(),
                std::ptr::null(),
                &*f,
                0,
                0
            )
            .is_null()
        );
        assert!(log.lock().unwrap()[1].2.contains("fmuGUID is NULL"));
        let bad_uri = CString::new("http://example.invalid/resources").unwrap();
        assert!(
            fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), bad_uri.as_ptr(), &*f, 0, 0).is_null()
        );
        assert!(log.lock().unwrap()[2].2.contains("not a file: URI"));
        // NULL instances: an error status, never a crash; freeing NULL is a no-op.
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 1e-3, 0), fmi2Error);
        assert_eq!(fmi2Reset(std::ptr::null_mut()), fmi2Error);
        fmi2FreeInstance(std::ptr::null_mut());
    }
}

#[test]
fn wrong_call_order_is_an_error_and_reset_recovers() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    fmu.logged(fmi2Error, "illegal call sequence");
    // After an error only getters, state restore, reset and free are allowed.
    assert_eq!(unsafe { fmi2EnterInitializationMode(fmu.c) }, fmi2Error);
    fmu.reset();
    assert_eq!(unsafe { fmi2ExitInitializationMode(fmu.c) }, fmi2Error);
    fmu.logged(fmi2Error, "illegal call sequence");
    fmu.reset();
    let mut v = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &(Q as u32), 1, &mut v) },
        fmi2Error
    );
    fmu.reset();
    fmu.init(None);
    assert_eq!(unsafe { fmi2SetTime(fmu.c, 0.5) }, fmi2Error);
    fmu.logged(fmi2Error, "only available for ModelExchange");
    fmu.reset();
    fmu.init(None);
    assert_eq!(fmu.set(M2, 2.0), fmi2Error);
    fmu.logged(fmi2Error, "before fmi2ExitInitializationMode");
    fmu.reset();
    fmu.init(None);
    assert_eq!(fmu.set(Q_MEAS, 2.0), fmi2Error);
    fmu.logged(fmi2Error, "calculated");
    fmu.reset();
    fmu.init(None);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, fmi2OK);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    let me = Fmu::me();
    me.init(None);
    assert_eq!(
        unsafe { fmi2SetContinuousStates(me.c, [0.0; 6].as_ptr(), 6) },
        fmi2Error
    );
    me.logged(fmi2Error, "illegal call sequence");
    assert_eq!(me.step(0.0, 1e-3), fmi2Error);
}

#[test]
fn unknown_references_null_arrays_and_wrong_counts() {
    let fmu = Fmu::cs();
    fmu.init(None);
    let mut out = [0.0; 2];
    unsafe {
        assert_eq!(
            fmi2GetReal(fmu.c, [Q as u32, 999].as_ptr(), 2, out.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "unknown value reference 999");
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
        fmu.logged(fmi2Error, "vr is NULL but its count is 2");
        fmu.reset();
        fmu.init(None);
        assert_eq!(
            fmi2GetReal(fmu.c, [Q as u32].as_ptr(), 1, std::ptr::null_mut()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "value is NULL");
        fmu.reset();
        fmu.init(None);
        let mut i = 0;
        assert_eq!(fmi2GetInteger(fmu.c, [0u32].as_ptr(), 1, &mut i), fmi2Error);
        fmu.logged(fmi2Error, "`time` (vr 0) is a Real variable");
        fmu.reset();
        fmu.init(None);
        let mut b = 0;
        assert_eq!(fmi2GetBoolean(fmu.c, [0u32].as_ptr(), 1, &mut b), fmi2Error);
        fmu.logged(fmi2Error, "no Boolean or String variables");
        fmu.reset();
        fmu.init(None);
        let mut r = 0.0;
        assert_eq!(fmi2GetRealStatus(fmu.c, 9, &mut r), fmi2Error);
        fmu.logged(fmi2Error, "not an fmi2StatusKind");
        fmu.reset();
        fmu.init(None);
        let mut s = 0;
        assert_eq!(fmi2GetStatus(fmu.c, fmi2DoStepStatus, &mut s), fmi2Discard);
        fmu.logged(fmi2Discard, "no asynchronous steps");
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut r),
            fmi2OK
        );
        assert_eq!(fmi2CancelStep(fmu.c), fmi2Error);
        assert_eq!(
            fmi2SetRealInputDerivatives(
                fmu.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null()
            ),
            fmi2Error
        );
    }
    let me = Fmu::me();
    me.init(None);
    unsafe {
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let mut x = [0.0; 5];
        assert_eq!(fmi2GetContinuousStates(me.c, x.as_mut_ptr(), 5), fmi2Error);
        me.logged(fmi2Error, "nx = 5, but this FMU has 6");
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

#[test]
fn non_finite_values_bad_steps_and_bad_parameters() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.set(M2, f64::NAN), fmi2Error);
    fmu.logged(fmi2Error, "must be finite");
    fmu.reset();
    assert_eq!(fmu.set(M2, -1.0), fmi2OK);
    unsafe {
        assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
    }
    fmu.logged(fmi2Error, "m2");
    fmu.reset();
    assert_eq!(fmu.set(H, 0.0), fmi2OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
    }
    fmu.logged(fmi2Error, "`h` must be > 0");
    fmu.reset();
    fmu.init(Some(0.0105));
    assert_eq!(fmu.set(U, f64::INFINITY), fmi2Error);
    fmu.logged(fmi2Error, "must be finite");
    fmu.reset();
    fmu.init(Some(0.0105));
    for h in [0.0, -1e-3, f64::NAN] {
        assert_eq!(fmu.step(0.0, h), fmi2Error);
        fmu.logged(fmi2Error, "communicationStepSize must be finite and > 0");
        fmu.reset();
        fmu.init(Some(0.0105));
    }
    assert_eq!(fmu.step(0.5, 1e-3), fmi2Error);
    fmu.logged(fmi2Error, "currentCommunicationPoint = 0.5");
    fmu.reset();
    fmu.init(Some(0.0105));
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    assert_eq!(fmu.step(0.01, 0.001), fmi2Error);
    fmu.logged(fmi2Error, "stop time");
    // ME: non-finite time and states.
    let me = Fmu::me();
    me.init(None);
    unsafe {
        assert_eq!(fmi2SetTime(me.c, f64::NAN), fmi2Error);
        me.logged(fmi2Error, "finite");
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let x = [0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0];
        assert_eq!(fmi2SetContinuousStates(me.c, x.as_ptr(), 6), fmi2Error);
        me.logged(fmi2Error, "states must be finite");
    }
}

#[test]
fn diverging_step_is_discarded_and_the_instance_stays_put() {
    let fmu = Fmu::cs();
    // A force so large the state overflows within one step.
    fmu.init(None);
    assert_eq!(fmu.set(U + 2, 1e308), fmi2OK);
    assert_eq!(fmu.step(0.0, 1.0), fmi2Discard);
    fmu.logged(fmi2Discard, "not completed");
    let mut t = f64::NAN;
    let mut terminated = 1;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
        assert_eq!(
            fmi2GetBooleanStatus(fmu.c, fmi2Terminated, &mut terminated),
            fmi2OK
        );
    }
    assert_eq!((t, terminated), (0.0, 0));
    assert_eq!(fmu.get(&[Q + 2]), vec![0.0]);
    assert_eq!(
        fmu.step(0.0, 1e-3),
        fmi2Error,
        "no further steps after a discard"
    );
}

#[test]
fn state_round_trips_bit_exactly_and_resumes_identically() {
    let fmu = Fmu::cs();
    fmu.init(None);
    run(&fmu, 0, 2, 5.0); // inside the RK4 start-up: the history is part of the state
    let bytes = save(&fmu);
    let continued = run(&fmu, 2, 300, 5.0);
    // Same instance, restored from bytes.
    load(&fmu, &bytes);
    assert_eq!(run(&fmu, 2, 300, 5.0), continued);
    // A second, fresh instance restored from the same bytes.
    let other = Fmu::cs();
    load(&other, &bytes);
    assert_eq!(run(&other, 2, 300, 5.0), continued);
    // In-memory get/set without serialization.
    unsafe {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(fmu.c, &mut s), fmi2OK);
        let a = run(&fmu, 302, 50, 5.0);
        assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK);
        assert_eq!(run(&fmu, 302, 50, 5.0), a);
        // Serializing twice gives the same bytes.
        assert_eq!(save(&fmu), save(&fmu));
        // A state of another instance, garbage bytes, a wrong-size buffer: errors, no crash.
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
        other.reset();
        let me = Fmu::me();
        assert_eq!(
            fmi2DeSerializeFMUstate(me.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut s),
            fmi2Error
        );
        me.logged(fmi2Error, "other interface type");
    }
}

#[test]
fn reset_restores_the_instantiated_state() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.set(M3, 1.7), fmi2OK);
    fmu.init(None);
    let first = run(&fmu, 0, 100, 3.0);
    fmu.reset();
    assert_eq!(fmu.set(M3, 1.7), fmi2OK);
    fmu.init(None);
    assert_eq!(run(&fmu, 0, 100, 3.0), first);
    // Without setting m3 again the default applies: the run differs.
    fmu.reset();
    fmu.init(None);
    assert_ne!(run(&fmu, 0, 100, 3.0), first);
    assert_eq!(fmu.get(&[0]), vec![0.1], "time");
}

#[test]
fn two_instances_are_independent_and_32_threads_agree_with_sequential_runs() {
    let a = Fmu::cs();
    let b = Fmu::cs();
    assert_eq!(b.set(M2, 4.0), fmi2OK);
    a.init(None);
    b.init(None);
    let mut interleaved_a = Vec::new();
    let mut interleaved_b = Vec::new();
    for k in 0..200 {
        interleaved_a.extend(run(&a, k, 1, 1.0));
        interleaved_b.extend(run(&b, k, 1, 2.0));
    }
    let alone = Fmu::cs();
    alone.init(None);
    assert_eq!(run(&alone, 0, 200, 1.0), interleaved_a);
    assert_ne!(interleaved_a, interleaved_b);

    let (mut setup, mut stepping) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
    let sequential: Vec<Vec<u64>> = (0..32)
        .map(|i| {
            let t0 = std::time::Instant::now();
            let f = Fmu::cs();
            f.init(None);
            let t1 = std::time::Instant::now();
            let bits = run(&f, 0, 500, 1.0 + i as f64);
            setup += t1 - t0;
            stepping += t1.elapsed();
            bits
        })
        .collect();
    println!(
        "sequential: instantiate + initialize {:.0} us per instance; {:.0} ns per step (3 fmi2SetReal + fmi2DoStep + fmi2GetReal of 7 values)",
        setup.as_secs_f64() * 1e6 / 32.0,
        stepping.as_nanos() as f64 / (32.0 * 500.0)
    );
    let threaded: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..32)
            .map(|i| {
                s.spawn(move || {
                    let f = Fmu::cs();
                    f.init(None);
                    run(&f, 0, 500, 1.0 + i as f64)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(threaded, sequential);
}

#[test]
fn directional_derivatives_match_central_differences_of_the_fmu() {
    let me = Fmu::me();
    assert_eq!(me.set(FA + 4, 0.7), fmi2OK);
    me.init(None);
    unsafe {
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let x = [0.3, 0.1, 0.25, 1.5, -0.4, 0.8];
        assert_eq!(fmi2SetContinuousStates(me.c, x.as_ptr(), 6), fmi2OK);
    }
    let knowns: Vec<u32> = (Q..Q + 6)
        .chain(U..U + 3)
        .chain(PHI_A..PHI_A + 3)
        .map(|v| v as u32)
        .collect();
    let unknowns: Vec<u32> = (DER_Q..DER_Q + 6)
        .chain(Q_MEAS..Q_MEAS + 6)
        .map(|v| v as u32)
        .collect();
    for &k in &knowns {
        let mut du = vec![0.0; unknowns.len()];
        let st = unsafe {
            fmi2GetDirectionalDerivative(
                me.c,
                unknowns.as_ptr(),
                unknowns.len(),
                &k,
                1,
                &1.0,
                du.as_mut_ptr(),
            )
        };
        assert_eq!(st, fmi2OK);
        let x0 = me.get(&[k as usize])[0];
        let eps = 1e-6 * x0.abs().max(1.0);
        let at = |v: f64| {
            let is_state = (Q..Q + 6).contains(&(k as usize));
            if is_state {
                let mut x = me.get(&(Q..Q + 6).collect::<Vec<_>>());
                x[k as usize - Q] = v;
                assert_eq!(
                    unsafe { fmi2SetContinuousStates(me.c, x.as_ptr(), 6) },
                    fmi2OK
                );
            } else {
                assert_eq!(me.set(k as usize, v), fmi2OK);
            }
            me.get(&unknowns.iter().map(|&u| u as usize).collect::<Vec<_>>())
        };
        let plus = at(x0 + eps);
        let minus = at(x0 - eps);
        at(x0);
        for (i, d) in du.iter().enumerate() {
            let fd = (plus[i] - minus[i]) / (2.0 * eps);
            assert!(
                (d - fd).abs() <= 1e-6 * d.abs().max(1.0),
                "d{}/d{}: {d} vs {fd}",
                unknowns[i],
                k
            );
        }
    }
    // Knowns that are parameters are refused with a message.
    let mut du = [0.0];
    let st = unsafe {
        fmi2GetDirectionalDerivative(
            me.c,
            &(DER_QDOT as u32),
            1,
            &(M2 as u32),
            1,
            &1.0,
            du.as_mut_ptr(),
        )
    };
    assert_eq!(st, fmi2Error);
    me.logged(fmi2Error, "parameters are not provided");
}

#[test]
fn integer_parameter_set_get_types_bounds_and_call_sequence() {
    let fmu = Fmu::cs();
    // Before/during initialization; the value reads back.
    assert_eq!(fmu.set_int(INTEGRATOR, 2), fmi2OK);
    unsafe {
        assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
    }
    assert_eq!(fmu.get_int(INTEGRATOR), (fmi2OK, 2));
    assert_eq!(fmu.set_int(INTEGRATOR, 1), fmi2OK);
    assert_eq!(fmu.get_int(INTEGRATOR), (fmi2OK, 1));
    unsafe { assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2OK) };
    assert_eq!(fmu.get_int(INTEGRATOR), (fmi2OK, 1));
    // Fixed: not after initialization.
    assert_eq!(fmu.set_int(INTEGRATOR, 2), fmi2Error);
    fmu.logged(fmi2Error, "before fmi2ExitInitializationMode");
    // Out of bounds: refused at set time, naming the variable.
    for bad in [0, 3, -1, i32::MAX] {
        fmu.reset();
        assert_eq!(fmu.set_int(INTEGRATOR, bad), fmi2Error);
        fmu.logged(fmi2Error, "`integrator` must be in [1, 2]");
    }
    // Wrong type in either direction.
    fmu.reset();
    assert_eq!(fmu.set(INTEGRATOR, 2.0), fmi2Error);
    fmu.logged(fmi2Error, "`integrator` (vr 42) is an Integer variable");
    fmu.reset();
    fmu.init(None);
    let mut x = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &(INTEGRATOR as u32), 1, &mut x) },
        fmi2Error
    );
    fmu.logged(fmi2Error, "use fmi2GetInteger/fmi2SetInteger");
    fmu.reset();
    assert_eq!(fmu.set_int(M2, 3), fmi2Error);
    fmu.logged(fmi2Error, "`m2` (vr 4) is a Real variable");
    fmu.reset();
    fmu.init(None);
    assert_eq!(fmu.get_int(Q).0, fmi2Error);
    fmu.logged(fmi2Error, "is a Real variable");
    // A mixed request is refused as a whole (nothing stored).
    fmu.reset();
    let vrs = [INTEGRATOR as u32, INTEGRATOR as u32];
    assert_eq!(
        unsafe { fmi2SetInteger(fmu.c, vrs.as_ptr(), 2, [2, 5].as_ptr()) },
        fmi2Error
    );
    fmu.reset();
    fmu.init(None);
    assert_eq!(fmu.get_int(INTEGRATOR), (fmi2OK, 1));
    // Directional derivatives do not involve Integers.
    let mut d = 0.0;
    let st = unsafe {
        fmi2GetDirectionalDerivative(fmu.c, &(INTEGRATOR as u32), 1, &(U as u32), 1, &1.0, &mut d)
    };
    assert_eq!(st, fmi2Error);
    fmu.logged(fmi2Error, "is an Integer variable");
}

#[test]
fn rk4_mode_state_round_trips_bit_exactly_and_differs_from_ab4() {
    let fmu = Fmu::cs();
    assert_eq!(fmu.set_int(INTEGRATOR, 2), fmi2OK);
    fmu.init(None);
    run(&fmu, 0, 5, 5.0);
    let bytes = save(&fmu);
    let continued = run(&fmu, 5, 300, 5.0);
    load(&fmu, &bytes);
    assert_eq!(run(&fmu, 5, 300, 5.0), continued);
    // A fresh instance (default integrator = 1) restored from the bytes runs RK4 too.
    let other = Fmu::cs();
    load(&other, &bytes);
    assert_eq!(other.get_int(INTEGRATOR), (fmi2OK, 2));
    assert_eq!(run(&other, 5, 300, 5.0), continued);
    // The AB4 default gives other numbers.
    let ab4 = Fmu::cs();
    ab4.init(None);
    run(&ab4, 0, 5, 5.0);
    assert_ne!(run(&ab4, 5, 300, 5.0), continued);
    // A serialized state whose integer slot is out of range is refused.
    let mut bad = bytes.clone();
    let guid_len = u32::from_le_bytes(bad[12..16].try_into().unwrap()) as usize;
    let values_at = 16 + guid_len + 2 + 8 + 8 + 1 + 8 + 4;
    let slot = values_at + 8 * INTEGRATOR;
    assert_eq!(
        f64::from_le_bytes(bad[slot..slot + 8].try_into().unwrap()),
        2.0
    );
    bad[slot..slot + 8].copy_from_slice(&3.0f64.to_le_bytes());
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe {
            fmi2DeSerializeFMUstate(other.c, bad.as_ptr() as *const fmi2Byte, bad.len(), &mut s)
        },
        fmi2Error
    );
    other.logged(fmi2Error, "`integrator`");
}

/// An unpacked FMU directory: the packaged files of the paper's plant (XML, resources/robot.json,
/// resources/defaults.txt) under a fresh temporary directory; returns it and its resource URI.
fn unpacked(tag: &str) -> (std::path::PathBuf, CString) {
    let setup = PlantSetup::paper();
    let package = fmi2_layer::describe::package::<Plant>(&setup, &Plant::info(&setup));
    let dir = std::env::temp_dir().join(format!("faultpid-plant-ffi-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    fmi2_layer::describe::write_files(&dir, &package).unwrap();
    let uri = CString::new(format!("file://{}/resources", dir.display())).unwrap();
    (dir, uri)
}

fn instantiate_at(uri: &CString) -> testing::Raw {
    Fmu::instantiate(fmi2CoSimulation, &guid(), Some(uri), false)
}

/// `resources/robot.json` is read at fmi2Instantiate: the packaged file instantiates; a missing,
/// corrupt or invalid one makes fmi2Instantiate return NULL with a logged error (no panic, no
/// crash), as does a robot file whose content differs from what the GUID covers.
#[test]
fn missing_or_corrupt_robot_description_fails_instantiation_with_a_message() {
    let (dir, uri) = unpacked("robot");
    let (c, log, _f) = instantiate_at(&uri);
    assert!(!c.is_null(), "{:?}", log.lock().unwrap());
    unsafe { fmi2FreeInstance(c) };
    let robot = dir.join("resources/robot.json");
    let good = std::fs::read_to_string(&robot).unwrap();
    for (content, needle) in [
        (None, "resources/robot.json is missing"),
        (
            Some("{ not json"),
            "resources/robot.json is not a valid description",
        ),
        (Some(""), "resources/robot.json is not a valid description"),
        (Some("{\"model\": \"delta\"}"), "unknown variant `delta`"),
        (Some("[1, 2, 3]"), "not a valid description"),
        (
            Some("{\"model\": \"cylindrical\", \"I1\": 0}"),
            "cylindrical.I1",
        ),
        // Valid, but another robot than the one this FMU's GUID and XML were made for.
        (
            Some(good.replace("\"m3\": 1.0", "\"m3\": 1.25").leak()),
            "GUID mismatch",
        ),
    ] {
        match content {
            None => std::fs::remove_file(&robot).unwrap(),
            Some(text) => std::fs::write(&robot, text).unwrap(),
        }
        let (c, log, _f) = instantiate_at(&uri);
        assert!(c.is_null(), "{content:?} instantiated");
        let log = log.lock().unwrap();
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!(log[0].0, fmi2Error, "{log:?}");
        assert!(
            log[0].2.starts_with("fmi2Instantiate: ") && log[0].2.contains(needle),
            "{content:?}: expected `{needle}` in {:?}",
            log[0].2
        );
        println!("{content:?} -> {}", log[0].2);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- log categories, optional functions and model-exchange call sequences (issue 12) -------

/// fmi2SetDebugLogging and the `<LogCategories>` of the plant's model description, through the
/// logger callback: every declared category is accepted (alone and all together); with loggingOn
/// at fmi2Instantiate the mode changes are logged under `logEvents`; restricting to
/// `logStatusError`/`logStatusWarning` or switching logging off silences them while errors
/// (`logStatusError`) still go out, as documented; discards of a diverging step carry
/// `logStatusDiscard`; an unknown category is fmi2Error naming it and the known ones; a NULL
/// category array with n > 0 or a NULL entry is fmi2Error; fmi2Reset restores loggingOn of
/// fmi2Instantiate. (Categories, statuses and substrings: no tolerance.)
#[test]
fn debug_logging_categories_reach_the_callback_with_their_names() {
    let setup = PlantSetup::paper();
    let (xml, _) = xml::model_description::<Plant>(&setup, &Plant::info(&setup));
    let section = xml
        .split("<LogCategories>")
        .nth(1)
        .and_then(|s| s.split("</LogCategories>").next())
        .expect("a LogCategories element");
    let declared: Vec<&str> = section
        .split("<Category name=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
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
    // loggingOn = true at instantiation: events under logEvents, from the start.
    let on = Fmu::with_logging(fmi2CoSimulation, true);
    on.init(None);
    let log = on.take();
    assert!(log.iter().any(|m| m.2 == "instantiated"), "{log:?}");
    assert!(
        log.iter()
            .any(|m| m.2.contains("entered initialization mode"))
    );
    assert!(
        log.iter()
            .all(|m| (m.0, m.1.as_str()) == (fmi2OK, "logEvents")),
        "{log:?}"
    );
    // Every declared category is accepted; after a reset, loggingOn is true again.
    for name in &declared {
        assert_eq!(on.debug(true, &[name]), fmi2OK, "{name}");
    }
    assert_eq!(on.debug(true, &declared), fmi2OK);
    on.reset();
    on.take();
    on.init(None);
    assert!(!on.take().is_empty(), "reset restores loggingOn = true");

    let fmu = Fmu::with_logging(fmi2CoSimulation, false);
    fmu.init(None);
    assert!(
        fmu.take().is_empty(),
        "loggingOn = false: no debug messages"
    );
    for (on, names, events_expected) in [
        (true, &[][..], true),
        (true, &["logEvents"][..], true),
        (true, &["logAll"][..], true),
        (true, &["logStatusError"][..], false),
        (true, &["logStatusWarning", "logStatusFatal"][..], false),
        (false, &[][..], false),
        (false, &["logEvents"][..], false),
    ] {
        fmu.reset();
        assert_eq!(fmu.debug(on, names), fmi2OK);
        fmu.take();
        fmu.init(None);
        let events = fmu.take();
        if events_expected {
            assert!(
                events.len() >= 2
                    && events
                        .iter()
                        .all(|m| (m.0, m.1.as_str()) == (fmi2OK, "logEvents")),
                "{on} {names:?}: {events:?}"
            );
        } else {
            assert!(events.is_empty(), "{on} {names:?}: {events:?}");
        }
        // Errors always go out, under logStatusError.
        assert_eq!(unsafe { fmi2DoStep(fmu.c, 5.0, 1e-3, 1) }, fmi2Error);
        let log = fmu.take();
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!((log[0].0, log[0].1.as_str()), (fmi2Error, "logStatusError"));
        assert!(
            log[0].2.contains("currentCommunicationPoint = 5"),
            "{log:?}"
        );
    }
    // A discarded step in debug mode: logStatusDiscard.
    fmu.reset();
    assert_eq!(fmu.debug(true, &["logStatusDiscard"]), fmi2OK);
    fmu.init(None);
    assert_eq!(
        unsafe { fmi2SetReal(fmu.c, &(U as u32 + 2), 1, &1e308) },
        fmi2OK
    );
    fmu.take();
    assert_eq!(unsafe { fmi2DoStep(fmu.c, 0.0, 1.0, 1) }, fmi2Discard);
    let log = fmu.take();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(
        (log[0].0, log[0].1.as_str()),
        (fmi2Discard, "logStatusDiscard")
    );
    // Unknown names, NULL arrays, NULL entries.
    fmu.reset();
    assert_eq!(fmu.debug(true, &["logEvents", "logVerbose"]), fmi2Error);
    let log = fmu.take();
    assert_eq!(log.last().unwrap().1, "logStatusError");
    assert!(
        log.last().unwrap().2
            == "fmi2SetDebugLogging: unknown log category `logVerbose` (known: logEvents, logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal, logAll)",
        "{log:?}"
    );
    assert_eq!(
        unsafe { fmi2EnterInitializationMode(fmu.c) },
        fmi2Error,
        "Error state"
    );
    fmu.reset();
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, 1, 1, std::ptr::null()),
            fmi2Error
        );
        assert!(
            fmu.take()
                .last()
                .unwrap()
                .2
                .contains("categories is NULL but its count is 1")
        );
        fmu.reset();
        let entries = [std::ptr::null(), c"logEvents".as_ptr()];
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, 1, 2, entries.as_ptr()),
            fmi2Error
        );
        assert!(fmu.take().last().unwrap().2.contains("a category is NULL"));
        fmu.reset();
        assert_eq!(fmi2SetDebugLogging(fmu.c, 0, 0, std::ptr::null()), fmi2OK);
    }
}

/// The optional functions and inquiries of the plant beyond "exported": it declares neither
/// `canInterpolateInputs` nor `maxOutputDerivativeOrder` (defaults false and 0), and
/// fmi2GetRealOutputDerivatives / fmi2SetRealInputDerivatives are fmi2Error "not supported"
/// without writing the output; every status kind that no function of the plant provides is
/// fmi2Discard ("If a status is required which cannot be retrieved by the slave it returns
/// fmi2Discard", FMI 2.0 §4.2.3), LastSuccessfulTime/Terminated answer, kinds outside 0..3 are
/// fmi2Error; Get/SetString refuse any vr (no String variables; the message lists Real and
/// Integer) and NULL arrays with n > 0; fmi2GetNominalsOfContinuousStates gives 6 ones (no
/// `nominal` declared: the standard's 1.0), in Instantiated too, errors for a wrong nx, NULL or a
/// CS instance. (Status codes and messages: no tolerance.)
#[test]
fn optional_functions_status_inquiries_strings_and_nominals() {
    let setup = PlantSetup::paper();
    let (xml, _) = xml::model_description::<Plant>(&setup, &Plant::info(&setup));
    let cs = xml
        .split("<CoSimulation ")
        .nth(1)
        .and_then(|s| s.split("/>").next())
        .unwrap();
    assert!(
        !cs.contains("canInterpolateInputs") && !cs.contains("maxOutputDerivativeOrder"),
        "{cs}"
    );
    assert!(!xml.contains("nominal="), "no nominal attribute declared");
    let fmu = Fmu::cs();
    fmu.init(None);
    unsafe {
        let mut value = [42.0; 2];
        let vr = [Q as u32, QDOT as u32];
        assert_eq!(
            fmi2GetRealOutputDerivatives(
                fmu.c,
                vr.as_ptr(),
                2,
                [1, 1].as_ptr(),
                value.as_mut_ptr()
            ),
            fmi2Error
        );
        fmu.logged(fmi2Error, "not supported (maxOutputDerivativeOrder is 0)");
        assert_eq!(value, [42.0; 2]);
        fmu.reset();
        fmu.init(None);
        assert_eq!(fmu.step(0.0, 2e-3), fmi2OK);
        let mut r = f64::NAN;
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut r),
            fmi2OK
        );
        assert_eq!(r, 2e-3);
        let (mut status, mut int, mut b) = (-1, -1, -1);
        let mut string: fmi2String = std::ptr::null();
        for kind in [
            fmi2DoStepStatus,
            fmi2PendingStatus,
            fmi2LastSuccessfulTime,
            fmi2Terminated,
        ] {
            assert_eq!(fmi2GetStatus(fmu.c, kind, &mut status), fmi2Discard);
            assert_eq!(fmi2GetIntegerStatus(fmu.c, kind, &mut int), fmi2Discard);
            fmu.logged(fmi2Discard, "fmi2GetIntegerStatus: status kind");
            assert_eq!(fmi2GetStringStatus(fmu.c, kind, &mut string), fmi2Discard);
            fmu.logged(fmi2Discard, "fmi2GetStringStatus: status kind");
            let real = fmi2GetRealStatus(fmu.c, kind, &mut r);
            let boolean = fmi2GetBooleanStatus(fmu.c, kind, &mut b);
            assert_eq!(real == fmi2OK, kind == fmi2LastSuccessfulTime, "{kind}");
            assert_eq!(boolean == fmi2OK, kind == fmi2Terminated, "{kind}");
            assert!(real == fmi2OK || real == fmi2Discard);
            assert!(boolean == fmi2OK || boolean == fmi2Discard);
        }
        assert_eq!((int, string.is_null(), b), (-1, true, fmi2False));
        assert_eq!(
            fmu.step(2e-3, 1e-3),
            fmi2OK,
            "discards left the instance stepping"
        );
        assert_eq!(fmi2GetIntegerStatus(fmu.c, 4, &mut int), fmi2Error);
        fmu.logged(fmi2Error, "4 is not an fmi2StatusKind (0..3)");
        fmu.reset();
        fmu.init(None);
        assert_eq!(fmi2GetStringStatus(fmu.c, -3, &mut string), fmi2Error);
        fmu.logged(fmi2Error, "-3 is not an fmi2StatusKind");
        // Strings.
        fmu.reset();
        fmu.init(None);
        let mut strings: [fmi2String; 1] = [std::ptr::null()];
        assert_eq!(
            fmi2GetString(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            fmi2GetString(fmu.c, [INTEGRATOR as u32].as_ptr(), 1, strings.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(
            fmi2Error,
            "fmi2GetString: `integrator` (vr 42) is an Integer variable; this FMU has no Boolean or String variables (only Real and Integer)",
        );
        assert!(strings[0].is_null());
        fmu.reset();
        fmu.init(None);
        assert_eq!(
            fmi2GetString(fmu.c, [100_000].as_ptr(), 1, strings.as_mut_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2GetString: unknown value reference 100000");
        fmu.reset();
        let text = CString::new("x").unwrap();
        assert_eq!(
            fmi2SetString(fmu.c, [M2 as u32].as_ptr(), 1, &text.as_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2SetString: `m2` (vr 4) is a Real variable");
        fmu.reset();
        assert_eq!(
            fmi2SetString(fmu.c, std::ptr::null(), 1, &text.as_ptr()),
            fmi2Error
        );
        fmu.logged(fmi2Error, "fmi2SetString: vr is NULL but its count is 1");
        // Nominals.
        let mut nominal = [0.0; 6];
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(fmu.c, nominal.as_mut_ptr(), 6),
            fmi2Error
        );
        fmu.logged(fmi2Error, "only available for ModelExchange");
        let me = Fmu::me();
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 6),
            fmi2OK
        );
        assert_eq!(nominal, [1.0; 6]);
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        nominal = [0.0; 6];
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 6),
            fmi2OK
        );
        assert_eq!(nominal, [1.0; 6]);
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, nominal.as_mut_ptr(), 3),
            fmi2Error
        );
        me.logged(fmi2Error, "nx = 3, but this FMU has 6 continuous states");
        me.reset();
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(me.c, std::ptr::null_mut(), 6),
            fmi2Error
        );
        me.logged(fmi2Error, "x_nominal is NULL but its count is 6");
    }
}

/// Model-exchange call sequences beyond the basic two, against the FMI 2.0 state table (as the
/// Reference FMUs encode it): fmi2GetDerivatives in Instantiated and Initialization Mode,
/// fmi2SetTime in Initialization Mode, fmi2NewDiscreteStates in Continuous-Time Mode,
/// fmi2CompletedIntegratorStep in Event Mode, fmi2SetContinuousStates with nx = 5,
/// fmi2EnterEventMode after fmi2Terminate, fmi2DoStep on an ME instance are fmi2Error with a
/// logged message; fmi2GetDerivatives in Event Mode and after fmi2Terminate is allowed. After the
/// error the getters answer (der(q) = qdot, the state set before the error), setters are refused,
/// fmi2SetFMUstate of an earlier state resumes Continuous-Time Mode and fmi2Reset returns to
/// Instantiated. An error before initialization leaves getters answering from the values set
/// (q = q0, der(q) = qdot0). (Statuses, messages and exact copies of set values: no tolerance.)
#[test]
fn model_exchange_bad_call_sequences_and_the_error_state() {
    let me = Fmu::me();
    let mut dx = [f64::NAN; 6];
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let (mut e, mut s) = (0, 0);
    unsafe {
        assert_eq!(me.set(L.q0() + 1, 0.3), fmi2OK);
        assert_eq!(me.set(L.qdot0(), -0.5), fmi2OK);
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 6), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2GetDerivatives: illegal call sequence (not allowed in mode Instantiated)",
        );
        // Getters in the Error state entered before initialization: the values as set.
        assert_eq!(me.get(&[Q + 1, QDOT, Q_MEAS + 1]), vec![0.3, -0.5, 0.3]);
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 6), fmi2OK);
        assert_eq!(dx[..3], [-0.5, 0.0, 0.0]);
        me.reset();
        assert_eq!(fmi2EnterInitializationMode(me.c), fmi2OK);
        assert_eq!(fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 6), fmi2Error);
        me.logged(fmi2Error, "not allowed in mode InitializationMode");
        me.reset();
        assert_eq!(fmi2EnterInitializationMode(me.c), fmi2OK);
        assert_eq!(fmi2SetTime(me.c, 0.2), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2SetTime: illegal call sequence (not allowed in mode InitializationMode)",
        );
        me.reset();
        me.init(None);
        assert_eq!(
            fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 6),
            fmi2OK,
            "Event Mode"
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
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2NewDiscreteStates: illegal call sequence (not allowed in mode ContinuousTimeMode)",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        assert_eq!(
            fmi2SetContinuousStates(me.c, [0.0; 6].as_ptr(), 5),
            fmi2Error
        );
        me.logged(
            fmi2Error,
            "fmi2SetContinuousStates: nx = 5, but this FMU has 6 continuous states",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2Terminate(me.c), fmi2OK);
        assert_eq!(
            fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 6),
            fmi2OK,
            "after terminate"
        );
        assert_eq!(fmi2EnterEventMode(me.c), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2EnterEventMode: illegal call sequence (not allowed in mode Terminated)",
        );
        me.reset();
        me.init(None);
        assert_eq!(fmi2DoStep(me.c, 0.0, 1e-3, 1), fmi2Error);
        me.logged(fmi2Error, "only available for CoSimulation");
        // The Error state entered in Continuous-Time Mode.
        me.reset();
        me.init(None);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2OK);
        let x = [0.3, 0.1, 0.25, 1.5, -0.4, 0.8];
        assert_eq!(fmi2SetContinuousStates(me.c, x.as_ptr(), 6), fmi2OK);
        let mut saved: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(me.c, &mut saved), fmi2OK);
        assert_eq!(fmi2NewDiscreteStates(me.c, &mut info), fmi2Error);
        assert_eq!(
            fmi2GetDerivatives(me.c, dx.as_mut_ptr(), 6),
            fmi2OK,
            "Error state"
        );
        assert_eq!(dx[..3], x[3..], "der(q) = qdot");
        let mut back = [f64::NAN; 6];
        assert_eq!(fmi2GetContinuousStates(me.c, back.as_mut_ptr(), 6), fmi2OK);
        assert_eq!(back, x);
        assert_eq!(me.set(U, 1.0), fmi2Error);
        me.logged(
            fmi2Error,
            "fmi2SetReal: illegal call sequence (not allowed in mode Error)",
        );
        assert_eq!(fmi2SetTime(me.c, 0.1), fmi2Error);
        assert_eq!(fmi2SetFMUstate(me.c, saved), fmi2OK);
        assert_eq!(fmi2SetTime(me.c, 0.1), fmi2OK, "Continuous-Time Mode again");
        assert_eq!(fmi2CompletedIntegratorStep(me.c, 1, &mut e, &mut s), fmi2OK);
        assert_eq!((e, s), (fmi2False, fmi2False));
        assert_eq!(fmi2FreeFMUstate(me.c, &mut saved), fmi2OK);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), fmi2Error);
        me.reset();
        assert_eq!(fmi2EnterEventMode(me.c), fmi2Error);
        me.logged(fmi2Error, "not allowed in mode Instantiated");
    }
}

//! A panic inside a model never unwinds into the importer: the call returns fmi2Fatal, logs the
//! panic, and afterwards only fmi2FreeInstance is accepted.

use fmi2_layer::model::{Causality, Initial, Variability};
use fmi2_layer::types::*;
use fmi2_layer::{
    DefaultExperiment, Model, ModelInfo, Resources, Scalar, Variable, VariableType, ffi, units, xml,
};
use std::ffi::{CStr, CString, c_char, c_void};
use std::sync::Mutex;

/// y = 2·x, except that x = 42 panics (a stand-in for a bug in a model).
struct Fragile;

fn var(name: &str, c: Causality, i: Option<Initial>, start: Option<f64>) -> Variable {
    Variable {
        name: name.into(),
        description: String::new(),
        causality: c,
        variability: Variability::Continuous,
        initial: i,
        value_type: VariableType::Real,
        unit: Some("1".into()),
        start,
        derivative_of: None,
    }
}

impl Model for Fragile {
    type Setup = ();
    fn setup(resources: &Resources) -> Result<(), String> {
        // A stand-in for a bug in reading the model's description: `fragile.txt` = "panic".
        match resources.read_optional("fragile.txt")?.as_deref() {
            Some("panic") => panic!("cannot parse fragile.txt"),
            Some("error") => Err("resources/fragile.txt says error".into()),
            _ => Ok(()),
        }
    }
    fn resource_files(_: &()) -> Vec<(String, String)> {
        Vec::new()
    }
    fn info(_: &()) -> ModelInfo {
        ModelInfo {
            model_name: "fragile".into(),
            model_identifier: "fragile".into(),
            description: String::new(),
            variables: vec![
                var("time", Causality::Independent, None, None),
                var("x", Causality::Input, None, Some(0.0)),
                var("y", Causality::Output, Some(Initial::Calculated), None),
            ],
            units: units::table(["1"]),
            default_experiment: DefaultExperiment {
                start: 0.0,
                stop: 1.0,
                step: 0.1,
            },
            states: vec![],
            equations_html: String::new(),
            usage_html: String::new(),
            fingerprint: String::new(),
        }
    }
    fn configure(_: &(), _: &[f64]) -> Result<Self, String> {
        Ok(Fragile)
    }
    fn initialize(&self, _: &mut [f64]) {}
    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        assert!(v[1].re() != 42.0, "x = 42 is not supported");
        v[2] = v[1] * 2.0;
    }
    fn cs_memory_len(_: &()) -> usize {
        0
    }
    fn cs_reset(&self, _: &mut [f64]) {}
    fn cs_step(&self, _: &mut [f64], _: &mut [f64], _: f64, _: f64) -> Result<(), String> {
        Ok(())
    }
}

type Log = Mutex<Vec<(i32, String)>>;

unsafe extern "C" fn capture(
    env: *mut c_void,
    _: *const c_char,
    status: fmi2Status,
    _: *const c_char,
    _: *const c_char,
    message: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push((status, text));
}

#[test]
fn a_panic_becomes_fmi2fatal_and_a_log_message() {
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    // Non-variadic callee behind the variadic logger type: ABI-compatible on x86-64 System V for
    // the fixed `(…, "%s", message)` call the layer makes (stable Rust cannot define C variadics).
    #[allow(clippy::missing_transmute_annotations)]
    let logger: fmi2CallbackLogger = unsafe { std::mem::transmute(capture as *const c_void) };
    let functions = fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*log as *const Log as *mut c_void,
    };
    let guid = CString::new(xml::model_description::<Fragile>(&(), &Fragile::info(&())).1).unwrap();
    let name = CString::new("fragile").unwrap();
    unsafe {
        let c = ffi::instantiate::<Fragile>(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &functions,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            ffi::setup_experiment::<Fragile>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(ffi::enter_initialization_mode::<Fragile>(c), fmi2OK);
        assert_eq!(ffi::exit_initialization_mode::<Fragile>(c), fmi2OK);
        let mut y = 0.0;
        assert_eq!(ffi::set_real::<Fragile>(c, &1, 1, &3.0), fmi2OK);
        assert_eq!(ffi::get_real::<Fragile>(c, &2, 1, &mut y), fmi2OK);
        assert_eq!(y, 6.0);
        assert_eq!(ffi::set_real::<Fragile>(c, &1, 1, &42.0), fmi2OK);
        assert_eq!(ffi::get_real::<Fragile>(c, &2, 1, &mut y), fmi2Fatal);
        let last = log.lock().unwrap().last().cloned().unwrap();
        assert_eq!(last.0, fmi2Fatal);
        assert!(
            last.1.contains("panic") && last.1.contains("x = 42"),
            "{last:?}"
        );
        // Fatal: nothing but fmi2FreeInstance.
        assert_eq!(ffi::reset::<Fragile>(c), fmi2Fatal);
        assert_eq!(ffi::do_step::<Fragile>(c, 0.0, 0.1, 0), fmi2Fatal);
        ffi::free_instance::<Fragile>(c);
    }
}

/// Reading the model's description at fmi2Instantiate: an error is logged and NULL returned; a
/// panic while reading it is caught (logged as fatal, NULL), never unwound into the importer.
#[test]
fn a_failing_or_panicking_setup_fails_instantiation_with_a_message() {
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    #[allow(clippy::missing_transmute_annotations)]
    let logger: fmi2CallbackLogger = unsafe { std::mem::transmute(capture as *const c_void) };
    let functions = fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*log as *const Log as *mut c_void,
    };
    let guid = CString::new(xml::model_description::<Fragile>(&(), &Fragile::info(&())).1).unwrap();
    let name = CString::new("fragile").unwrap();
    let dir = std::env::temp_dir().join(format!("fmi2-layer-fragile-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    let uri = CString::new(format!("file://{}/resources", dir.display())).unwrap();
    for (content, status, needle) in [
        (
            "error",
            fmi2Error,
            "fmi2Instantiate: resources/fragile.txt says error",
        ),
        (
            "panic",
            fmi2Fatal,
            "internal error (panic: cannot parse fragile.txt)",
        ),
    ] {
        std::fs::write(dir.join("resources/fragile.txt"), content).unwrap();
        let c = unsafe {
            ffi::instantiate::<Fragile>(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ptr(),
                &functions,
                0,
                0,
            )
        };
        assert!(c.is_null(), "{content}");
        let last = log.lock().unwrap().last().cloned().unwrap();
        assert_eq!(last.0, status, "{last:?}");
        assert!(last.1.contains(needle), "{last:?}");
    }
    // Without the file it instantiates.
    std::fs::remove_file(dir.join("resources/fragile.txt")).unwrap();
    let c = unsafe {
        ffi::instantiate::<Fragile>(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            &functions,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe { ffi::free_instance::<Fragile>(c) };
    std::fs::remove_dir_all(&dir).unwrap();
}

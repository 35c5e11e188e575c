//! The FFI test harness of the FMU crates: a logger that records every message, and an instance
//! wrapper that drives an FMU's exports as ordinary Rust functions. A crate of its own, used only
//! as a `[dev-dependency]`, so the cdylibs under test are built exactly as they ship (no feature
//! of the layer changes between `cargo build` and `cargo test`).
//!
//! Each FMU crate re-exports the same 44 functions (`<crate>::fmi2_exports`); a test file names its
//! crate once, in a [`Target`] built with [`test_exports!`], and writes
//! `type Fmu = fmi2_testing::Fmu<ThatTarget>;`. The harness itself asserts nothing about the model:
//! setup calls that must succeed (`init`, `get`, `reset`, state save/load) assert `fmi2OK`, all
//! else returns the status for the test to check.
//!
//! The logger is a non-variadic `extern "C"` function cast to the variadic logger type: the layer
//! always calls it as `(env, name, status, category, "%s", message)`, which on x86-64 System V
//! passes the message as the sixth integer argument either way (stable Rust cannot define C
//! variadics).

use fmi2_layer::types::*;
use std::ffi::{CStr, CString, c_char, c_void};
use std::marker::PhantomData;
use std::sync::Mutex;

/// (status, category, message) of every logged message, in order: what the tests check the
/// layer's logging against.
pub type Log = Mutex<Vec<(fmi2Status, String, String)>>;

/// The logger callback: appends `(status, category, message)` to the [`Log`] that
/// `componentEnvironment` points to.
///
/// # Safety
/// `env` must point to a live [`Log`]; `category` and `message` must be NUL-terminated strings
/// (the layer's calls guarantee both for instances made by [`callbacks`]).
pub unsafe extern "C" fn capture(
    env: *mut c_void,
    _name: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

/// Callback functions whose logger is [`capture`] into `log` (no memory callbacks: FMI 2.0 lets
/// the FMU allocate itself). Boxed so that its address stays put while an instance holds it;
/// `log` must outlive every instance made with it.
pub fn callbacks(log: &Log) -> Box<fmi2CallbackFunctions> {
    #[allow(clippy::missing_transmute_annotations)]
    let logger: fmi2CallbackLogger = unsafe { std::mem::transmute(capture as *const c_void) };
    Box::new(fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    })
}

/// The FMI 2.0 functions the harness calls, as the standard's function-pointer types (so a crate
/// whose export has another signature does not compile). Build it with [`test_exports!`].
#[derive(Clone, Copy)]
pub struct Exports {
    /// `fmi2Instantiate`.
    pub instantiate: fmi2InstantiateTYPE,
    /// `fmi2FreeInstance`.
    pub free_instance: fmi2FreeInstanceTYPE,
    /// `fmi2SetupExperiment`.
    pub setup_experiment: fmi2SetupExperimentTYPE,
    /// `fmi2EnterInitializationMode`.
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    /// `fmi2ExitInitializationMode`.
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    /// `fmi2Reset`.
    pub reset: fmi2ResetTYPE,
    /// `fmi2SetDebugLogging`.
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    /// `fmi2SetReal`.
    pub set_real: fmi2SetRealTYPE,
    /// `fmi2GetReal`.
    pub get_real: fmi2GetRealTYPE,
    /// `fmi2SetInteger`.
    pub set_integer: fmi2SetIntegerTYPE,
    /// `fmi2GetInteger`.
    pub get_integer: fmi2GetIntegerTYPE,
    /// `fmi2DoStep`.
    pub do_step: fmi2DoStepTYPE,
    /// `fmi2GetFMUstate`.
    pub get_fmu_state: fmi2GetFMUstateTYPE,
    /// `fmi2SetFMUstate`.
    pub set_fmu_state: fmi2SetFMUstateTYPE,
    /// `fmi2FreeFMUstate`.
    pub free_fmu_state: fmi2FreeFMUstateTYPE,
    /// `fmi2SerializedFMUstateSize`.
    pub serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE,
    /// `fmi2SerializeFMUstate`.
    pub serialize_fmu_state: fmi2SerializeFMUstateTYPE,
    /// `fmi2DeSerializeFMUstate`.
    pub de_serialize_fmu_state: fmi2DeSerializeFMUstateTYPE,
}

/// [`Exports`] of an FMU crate's re-exported functions, e.g.
/// `test_exports!(faultpid_plant::fmi2_exports)`: one line per test file instead of a list.
#[macro_export]
macro_rules! test_exports {
    ($($module:ident)::+) => {
        $crate::Exports {
            instantiate: $($module)::+::fmi2Instantiate,
            free_instance: $($module)::+::fmi2FreeInstance,
            setup_experiment: $($module)::+::fmi2SetupExperiment,
            enter_initialization_mode: $($module)::+::fmi2EnterInitializationMode,
            exit_initialization_mode: $($module)::+::fmi2ExitInitializationMode,
            reset: $($module)::+::fmi2Reset,
            set_debug_logging: $($module)::+::fmi2SetDebugLogging,
            set_real: $($module)::+::fmi2SetReal,
            get_real: $($module)::+::fmi2GetReal,
            set_integer: $($module)::+::fmi2SetInteger,
            get_integer: $($module)::+::fmi2GetInteger,
            do_step: $($module)::+::fmi2DoStep,
            get_fmu_state: $($module)::+::fmi2GetFMUstate,
            set_fmu_state: $($module)::+::fmi2SetFMUstate,
            free_fmu_state: $($module)::+::fmi2FreeFMUstate,
            serialized_fmu_state_size: $($module)::+::fmi2SerializedFMUstateSize,
            serialize_fmu_state: $($module)::+::fmi2SerializeFMUstate,
            de_serialize_fmu_state: $($module)::+::fmi2DeSerializeFMUstate,
        }
    };
}

/// The FMU under test: its exports and the GUID of the model description its tests instantiate
/// (a type, so that `Fmu::<T>::cs()` needs no arguments and test bodies read as before).
pub trait Target {
    /// The crate's functions ([`test_exports!`]).
    const EXPORTS: Exports;
    /// The GUID `fmi2Instantiate` is given by [`Fmu::new`].
    fn guid() -> String;
}

/// What [`Fmu::try_new`] returns: the instance (NULL if instantiation failed), its log and the
/// callbacks it holds (both must outlive it).
pub type Raw = (fmi2Component, Box<Log>, Box<fmi2CallbackFunctions>);

/// One instance of the FMU `T` with its own [`Log`]; freed on drop.
pub struct Fmu<T: Target> {
    /// The instance, for direct calls of the exports.
    pub c: fmi2Component,
    /// Every message the instance logged.
    pub log: Box<Log>,
    _functions: Box<fmi2CallbackFunctions>,
    _target: PhantomData<T>,
}

impl<T: Target> Fmu<T> {
    const X: Exports = T::EXPORTS;

    /// `fmi2Instantiate(kind, guid, uri, visible = false, logging_on)` with a fresh log; `uri`
    /// `None` passes NULL (no resources). Returns the raw result, for tests of failing instantiation.
    pub fn instantiate(kind: fmi2TypeRaw, guid: &str, uri: Option<&CStr>, logging_on: bool) -> Raw {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let functions = callbacks(&log);
        let name = CString::new("test").unwrap();
        let g = CString::new(guid).unwrap();
        let c = unsafe {
            (Self::X.instantiate)(
                name.as_ptr(),
                kind,
                g.as_ptr(),
                uri.map_or(std::ptr::null(), CStr::as_ptr),
                &*functions,
                0,
                logging_on as fmi2Boolean,
            )
        };
        (c, log, functions)
    }
    /// [`Fmu::instantiate`] without resources and with logging off.
    pub fn try_new(kind: fmi2TypeRaw, guid: &str) -> Raw {
        Self::instantiate(kind, guid, None, false)
    }
    /// An instance of `kind` with loggingOn = `logging_on`; panics (with the log) if
    /// instantiation fails.
    pub fn with_logging(kind: fmi2TypeRaw, logging_on: bool) -> Self {
        Self::from_raw(Self::instantiate(kind, &T::guid(), None, logging_on))
    }
    /// The instance of a successful [`Fmu::instantiate`] (e.g. with resources), freed on drop;
    /// panics (with the log) if instantiation failed.
    pub fn from_raw((c, log, functions): Raw) -> Self {
        assert!(
            !c.is_null(),
            "instantiate failed: {:?}",
            log.lock().unwrap()
        );
        Fmu {
            c,
            log,
            _functions: functions,
            _target: PhantomData,
        }
    }
    /// An instance of `kind` with logging off.
    pub fn new(kind: fmi2TypeRaw) -> Self {
        Self::with_logging(kind, false)
    }
    /// A co-simulation instance.
    pub fn cs() -> Self {
        Self::new(fmi2CoSimulation)
    }
    /// A model-exchange instance.
    pub fn me() -> Self {
        Self::new(fmi2ModelExchange)
    }
    /// Setup experiment (start 0, no tolerance, the given stop time), enter and exit
    /// initialization, each asserted fmi2OK.
    pub fn init(&self, stop: Option<f64>) {
        unsafe {
            assert_eq!(
                (Self::X.setup_experiment)(
                    self.c,
                    0,
                    0.0,
                    0.0,
                    stop.is_some() as i32,
                    stop.unwrap_or(0.0)
                ),
                fmi2OK
            );
            assert_eq!((Self::X.enter_initialization_mode)(self.c), fmi2OK);
            assert_eq!((Self::X.exit_initialization_mode)(self.c), fmi2OK);
        }
    }
    /// `fmi2SetReal` of one variable.
    pub fn set(&self, vr: usize, v: f64) -> fmi2Status {
        unsafe { (Self::X.set_real)(self.c, &(vr as u32), 1, &v) }
    }
    /// `fmi2SetReal` of the consecutive variables from `at`, asserted fmi2OK.
    pub fn set_all(&self, at: usize, v: &[f64]) {
        let vrs: Vec<u32> = (at..at + v.len()).map(|i| i as u32).collect();
        assert_eq!(
            unsafe { (Self::X.set_real)(self.c, vrs.as_ptr(), v.len(), v.as_ptr()) },
            fmi2OK,
            "{:?}",
            self.log.lock().unwrap().last()
        );
    }
    /// `fmi2GetReal` of `vrs`, asserted fmi2OK.
    pub fn get(&self, vrs: &[usize]) -> Vec<f64> {
        let vrs: Vec<u32> = vrs.iter().map(|&v| v as u32).collect();
        let mut out = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { (Self::X.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
            fmi2OK,
            "{:?}",
            self.log.lock().unwrap().last()
        );
        out
    }
    /// The three consecutive Reals from `at` (a joint vector of a 3-DOF robot).
    pub fn get3(&self, at: usize) -> [f64; 3] {
        let v = self.get(&[at, at + 1, at + 2]);
        [v[0], v[1], v[2]]
    }
    /// `fmi2SetInteger` of one variable.
    pub fn set_int(&self, vr: usize, v: i32) -> fmi2Status {
        unsafe { (Self::X.set_integer)(self.c, &(vr as u32), 1, &v) }
    }
    /// `fmi2GetInteger` of one variable: the status and the value (−7 if none was written).
    pub fn get_int(&self, vr: usize) -> (fmi2Status, i32) {
        let mut v = -7;
        let st = unsafe { (Self::X.get_integer)(self.c, &(vr as u32), 1, &mut v) };
        (st, v)
    }
    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`.
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (Self::X.do_step)(self.c, t, h, 1) }
    }
    /// `fmi2SetDebugLogging(on, names)`.
    pub fn debug(&self, on: bool, names: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = names.iter().map(|n| CString::new(*n).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe { (Self::X.set_debug_logging)(self.c, on as fmi2Boolean, ptrs.len(), ptrs.as_ptr()) }
    }
    /// The last message logged, which must have `status` and contain `needle`.
    pub fn logged(&self, status: fmi2Status, needle: &str) {
        let log = self.log.lock().unwrap();
        let last = log
            .last()
            .unwrap_or_else(|| panic!("nothing logged, expected `{needle}`"));
        assert_eq!(last.0, status, "{last:?}");
        assert!(
            last.2.contains(needle),
            "expected `{needle}` in {:?}",
            last.2
        );
    }
    /// Every message logged so far, emptying the log.
    pub fn take(&self) -> Vec<(fmi2Status, String, String)> {
        std::mem::take(&mut *self.log.lock().unwrap())
    }
    /// `fmi2Reset`, asserted fmi2OK.
    pub fn reset(&self) {
        assert_eq!(unsafe { (Self::X.reset)(self.c) }, fmi2OK);
    }
}

impl<T: Target> Drop for Fmu<T> {
    fn drop(&mut self) {
        unsafe { (Self::X.free_instance)(self.c) };
    }
}

/// The instance's state, serialized (get, size, serialize, free; each asserted fmi2OK, and the
/// freed state pointer NULL).
pub fn save<T: Target>(fmu: &Fmu<T>) -> Vec<u8> {
    let x = T::EXPORTS;
    unsafe {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!((x.get_fmu_state)(fmu.c, &mut s), fmi2OK);
        let mut n = 0usize;
        assert_eq!((x.serialized_fmu_state_size)(fmu.c, s, &mut n), fmi2OK);
        let mut bytes = vec![0u8; n];
        assert_eq!(
            (x.serialize_fmu_state)(fmu.c, s, bytes.as_mut_ptr() as *mut fmi2Byte, n),
            fmi2OK
        );
        assert_eq!((x.free_fmu_state)(fmu.c, &mut s), fmi2OK);
        assert!(s.is_null());
        bytes
    }
}

/// Restores a state [`save`]d from any instance of the same FMU (deserialize, set, free; each
/// asserted fmi2OK).
pub fn load<T: Target>(fmu: &Fmu<T>, bytes: &[u8]) {
    let x = T::EXPORTS;
    unsafe {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            (x.de_serialize_fmu_state)(
                fmu.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s
            ),
            fmi2OK
        );
        assert_eq!((x.set_fmu_state)(fmu.c, s), fmi2OK);
        assert_eq!((x.free_fmu_state)(fmu.c, &mut s), fmi2OK);
    }
}

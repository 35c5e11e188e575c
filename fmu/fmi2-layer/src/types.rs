//! The FMI 2.0 C types and function-pointer types, transcribed from the standard's headers
//! `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h` (FMI 2.0.4).
//!
//! Caller-supplied enumerations (`fmi2Type`, `fmi2StatusKind`) are plain `c_int` here: an
//! out-of-range integer must be rejected, never turned into a Rust enum (that would be undefined
//! behaviour). The `*TYPE` aliases are the signatures of the standard's typedefs; the export macro
//! binds every exported function to its alias, so a wrong signature does not compile.

#![allow(non_camel_case_types, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_void};

/// `fmi2Real`.
pub type fmi2Real = f64;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (an `int` in FMI 2.0).
pub type fmi2Boolean = c_int;
/// `fmi2Char`.
pub type fmi2Char = c_char;
/// `fmi2String`.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = u32;
/// `fmi2Component`: the instance pointer.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer, passed back to the logger unchanged.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque snapshot pointer.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2Status` (an enum in C; returned as its integer value).
pub type fmi2Status = c_int;
/// `fmi2Type` as received from the caller (validated before use).
pub type fmi2TypeRaw = c_int;
/// `fmi2StatusKind` as received from the caller (validated before use).
pub type fmi2StatusKindRaw = c_int;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2OK`.
pub const fmi2OK: fmi2Status = 0;
/// `fmi2Warning`.
pub const fmi2Warning: fmi2Status = 1;
/// `fmi2Discard`.
pub const fmi2Discard: fmi2Status = 2;
/// `fmi2Error`.
pub const fmi2Error: fmi2Status = 3;
/// `fmi2Fatal`.
pub const fmi2Fatal: fmi2Status = 4;
/// `fmi2Pending`.
pub const fmi2Pending: fmi2Status = 5;

/// `fmi2ModelExchange`.
pub const fmi2ModelExchange: fmi2TypeRaw = 0;
/// `fmi2CoSimulation`.
pub const fmi2CoSimulation: fmi2TypeRaw = 1;

/// `fmi2DoStepStatus`.
pub const fmi2DoStepStatus: fmi2StatusKindRaw = 0;
/// `fmi2PendingStatus`.
pub const fmi2PendingStatus: fmi2StatusKindRaw = 1;
/// `fmi2LastSuccessfulTime`.
pub const fmi2LastSuccessfulTime: fmi2StatusKindRaw = 2;
/// `fmi2Terminated`.
pub const fmi2Terminated: fmi2StatusKindRaw = 3;

/// `fmi2CallbackLogger`: a C variadic (printf-style) function.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory`.
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`.
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

/// `fmi2CallbackFunctions`. Every pointer may be NULL as far as the layout goes; the layer checks.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// The logger (required).
    pub logger: Option<fmi2CallbackLogger>,
    /// Memory allocation (never used: the FMU uses Rust's allocator).
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    /// Memory release (never used).
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    /// Asynchronous step notification (never used: no asynchronous doStep).
    pub stepFinished: Option<fmi2StepFinished>,
    /// The importer's environment pointer.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2EventInfo` (model exchange).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2EventInfo {
    /// More event iterations needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model asks to stop.
    pub terminateSimulation: fmi2Boolean,
    /// Nominal values of the states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// State values changed at the event.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` is valid.
    pub nextEventTimeDefined: fmi2Boolean,
    /// Next time event.
    pub nextEventTime: fmi2Real,
}

macro_rules! fn_types {
    ($($name:ident = fn($($arg:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        $(
            #[doc = concat!("Signature of `", stringify!($name), "` (fmi2FunctionTypes.h).")]
            pub type $name = unsafe extern "C" fn($($arg),*) $(-> $ret)?;
        )*
    };
}

fn_types! {
    fmi2GetTypesPlatformTYPE = fn() -> *const c_char;
    fmi2GetVersionTYPE = fn() -> *const c_char;
    fmi2SetDebugLoggingTYPE = fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2InstantiateTYPE = fn(fmi2String, fmi2TypeRaw, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstanceTYPE = fn(fmi2Component);
    fmi2SetupExperimentTYPE = fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationModeTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationModeTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2TerminateTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2ResetTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2GetRealTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetRealTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
    fmi2SetIntegerTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBooleanTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetStringTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstateTYPE = fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstateTYPE = fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstateTYPE = fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSizeTYPE = fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstateTYPE = fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstateTYPE = fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivativeTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
    fmi2EnterEventModeTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2NewDiscreteStatesTYPE = fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
    fmi2EnterContinuousTimeModeTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2CompletedIntegratorStepTYPE = fn(fmi2Component, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status;
    fmi2SetTimeTYPE = fn(fmi2Component, fmi2Real) -> fmi2Status;
    fmi2SetContinuousStatesTYPE = fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status;
    fmi2GetDerivativesTYPE = fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2GetEventIndicatorsTYPE = fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2GetContinuousStatesTYPE = fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2GetNominalsOfContinuousStatesTYPE = fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2SetRealInputDerivativesTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
    fmi2GetRealOutputDerivativesTYPE = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
    fmi2DoStepTYPE = fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStepTYPE = fn(fmi2Component) -> fmi2Status;
    fmi2GetStatusTYPE = fn(fmi2Component, fmi2StatusKindRaw, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatusTYPE = fn(fmi2Component, fmi2StatusKindRaw, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatusTYPE = fn(fmi2Component, fmi2StatusKindRaw, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatusTYPE = fn(fmi2Component, fmi2StatusKindRaw, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatusTYPE = fn(fmi2Component, fmi2StatusKindRaw, *mut fmi2String) -> fmi2Status;
}

/// Human-readable name of a status, for log messages.
pub fn status_name(status: fmi2Status) -> &'static str {
    match status {
        fmi2OK => "fmi2OK",
        fmi2Warning => "fmi2Warning",
        fmi2Discard => "fmi2Discard",
        fmi2Error => "fmi2Error",
        fmi2Fatal => "fmi2Fatal",
        fmi2Pending => "fmi2Pending",
        _ => "unknown status",
    }
}

//! The C boundary: every FMI 2.0 function as a generic `unsafe fn` over the model type.
//!
//! Each one checks its pointers and counts (a NULL array is accepted only with count 0), runs the
//! operation inside `catch_unwind` (a panic becomes `fmi2Fatal` plus a log message, never an
//! unwind into the importer), logs every failure through the importer's callback, and moves the
//! instance to the Error or Fatal mode the standard prescribes. [`crate::export_fmi2!`] wraps
//! these in the 44 `extern "C"` symbols.

use crate::defaults;
use crate::instance::{Failure, FmiResult, Instance, Interface};
use crate::logger::Logger;
use crate::mode;
use crate::model::Model;
use crate::resources::Resources;
use crate::types::*;
use crate::xml;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// An input array of `n` elements (`NULL` allowed only when `n == 0`).
///
/// # Safety
/// If non-null, `ptr` must point to `n` readable elements.
unsafe fn slice_in<'a, T>(ptr: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Failure::error(format!(
            "{what} is NULL but its count is {n}"
        )));
    }
    // SAFETY: non-null, and the caller guarantees n readable elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// An output array of `n` elements (`NULL` allowed only when `n == 0`).
///
/// # Safety
/// If non-null, `ptr` must point to `n` writable elements.
unsafe fn slice_out<'a, T>(ptr: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Failure::error(format!(
            "{what} is NULL but its count is {n}"
        )));
    }
    // SAFETY: non-null, and the caller guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A single output value.
///
/// # Safety
/// If non-null, `ptr` must be writable.
unsafe fn out_ref<'a, T>(ptr: *mut T, what: &str) -> FmiResult<&'a mut T> {
    // SAFETY: checked for NULL; the caller guarantees validity otherwise.
    unsafe { ptr.as_mut() }.ok_or_else(|| Failure::error(format!("{what} is NULL")))
}

/// A C string argument.
///
/// # Safety
/// If non-null, `ptr` must be a NUL-terminated string.
unsafe fn c_str<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, String> {
    if ptr.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|_| format!("{what} is not valid UTF-8"))
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run `op` on the instance behind `c`: NULL/foreign pointers, failures and panics are mapped
/// to statuses and logged.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2Instantiate` of this model and not yet freed.
pub unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: &str,
    op: impl FnOnce(&mut Instance<M>) -> FmiResult,
) -> fmi2Status {
    let ptr = c as *mut Instance<M>;
    // SAFETY: per the contract, a non-null c is a live instance of this model.
    let Some(inst) = (unsafe { ptr.as_mut() }) else {
        return fmi2Error;
    };
    if !inst.magic_ok() {
        return fmi2Error;
    }
    match catch_unwind(AssertUnwindSafe(|| op(&mut *inst))) {
        Ok(Ok(())) => fmi2OK,
        Ok(Err(failure)) => {
            // SAFETY: as above; the closure has returned, so no other borrow is live.
            let inst = unsafe { &mut *ptr };
            inst.logger.log(failure.status, &failure.message);
            inst.enter_failure_mode(failure.status);
            failure.status
        }
        Err(panic) => {
            // SAFETY: as above.
            let inst = unsafe { &mut *ptr };
            let message = format!(
                "{function}: internal error (panic: {})",
                panic_message(&*panic)
            );
            let _ = catch_unwind(AssertUnwindSafe(|| inst.logger.log(fmi2Fatal, &message)));
            inst.enter_failure_mode(fmi2Fatal);
            fmi2Fatal
        }
    }
}

/// `fmi2GetTypesPlatform`.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

fn build_instance<M: Model>(
    logger: Logger,
    fmu_type: fmi2TypeRaw,
    guid: Result<&str, String>,
    resource_location: *const c_char,
) -> Result<Instance<M>, String> {
    let interface = match fmu_type {
        fmi2ModelExchange => Interface::ModelExchange,
        fmi2CoSimulation => Interface::CoSimulation,
        other => {
            return Err(format!(
                "fmi2Instantiate: fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            ));
        }
    };
    let guid = guid.map_err(|e| format!("fmi2Instantiate: {e}"))?;
    let resources = if resource_location.is_null() {
        Resources::none()
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        let uri = unsafe { c_str(resource_location, "fmuResourceLocation") }
            .map_err(|e| format!("fmi2Instantiate: {e}"))?;
        Resources::at(defaults::resource_dir(uri).map_err(|e| format!("fmi2Instantiate: {e}"))?)
    };
    // The model's own description first (e.g. the robot in resources/robot.json): it decides
    // the variable table; then the shipped start values.
    let setup = M::setup(&resources).map_err(|e| format!("fmi2Instantiate: {e}"))?;
    let mut info = M::info(&setup);
    if let Some(text) = resources
        .read_optional(defaults::DEFAULTS_FILE)
        .map_err(|e| format!("fmi2Instantiate: {e}"))?
    {
        let file = format!("resources/{}", defaults::DEFAULTS_FILE);
        defaults::apply(&mut info, &text, &file).map_err(|e| format!("fmi2Instantiate: {e}"))?;
    }
    let (description, expected) = xml::model_description::<M>(&setup, &info);
    if guid != expected {
        return Err(format!(
            "fmi2Instantiate: GUID mismatch: the importer passed {guid}, but the resources and start values this binary loaded give {expected} (modelDescription.xml and resources/ must come from the same packaging)"
        ));
    }
    // Importers unpack the whole FMU, so the model description normally sits next to resources/:
    // if it does, it must be exactly the one these start values generate (catches an XML whose
    // start values were edited by hand while its GUID was left alone).
    if let Some(xml_file) = resources
        .dir()
        .and_then(std::path::Path::parent)
        .map(|root| root.join("modelDescription.xml"))
        .filter(|f| f.is_file())
    {
        let shipped = std::fs::read_to_string(&xml_file)
            .map_err(|e| format!("fmi2Instantiate: cannot read {}: {e}", xml_file.display()))?;
        if shipped != description {
            return Err(format!(
                "fmi2Instantiate: {} differs from the model description this binary generates from resources/ (edited by hand?); re-package the FMU with faultpid",
                xml_file.display()
            ));
        }
    }
    Ok(Instance::new(logger, interface, setup, info, expected))
}

/// `fmi2Instantiate`: NULL (with a log message where a logger exists) on any invalid argument.
///
/// # Safety
/// Pointer arguments must be NULL or valid per the FMI 2.0 standard.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2TypeRaw,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: checked for NULL; otherwise a valid struct by the caller's contract.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let Some(callback) = functions.logger else {
        return std::ptr::null_mut();
    };
    // SAFETY: NULL-checked; NUL-terminated by contract.
    let name = unsafe { c_str(instance_name, "instanceName") };
    let display_name = name.clone().unwrap_or("?").to_string();
    let logger = Logger::new(
        callback,
        functions.componentEnvironment,
        CString::new(display_name).unwrap_or_default(),
        logging_on != 0,
    );
    let result = catch_unwind(AssertUnwindSafe(|| {
        if let Err(e) = &name {
            return Err(format!("fmi2Instantiate: {e}"));
        }
        if name.as_deref() == Ok("") {
            return Err("fmi2Instantiate: instanceName is empty".to_string());
        }
        // SAFETY: NULL-checked; NUL-terminated by contract.
        let guid = unsafe { c_str(guid, "fmuGUID") };
        build_instance::<M>(logger.clone(), fmu_type, guid, resource_location)
    }));
    match result {
        Ok(Ok(instance)) => {
            instance.logger.event("instantiated");
            Box::into_raw(Box::new(instance)) as fmi2Component
        }
        Ok(Err(message)) => {
            logger.log(fmi2Error, &message);
            std::ptr::null_mut()
        }
        Err(panic) => {
            logger.log(
                fmi2Fatal,
                &format!(
                    "fmi2Instantiate: internal error (panic: {})",
                    panic_message(&*panic)
                ),
            );
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance` (`NULL` is a no-op).
///
/// # Safety
/// `c` must be NULL or a live instance of this model.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let ptr = c as *mut Instance<M>;
    if ptr.is_null() {
        return;
    }
    // SAFETY: a live instance per the contract.
    if !unsafe { &*ptr }.magic_ok() {
        return;
    }
    // SAFETY: created by Box::into_raw in instantiate and not freed before (contract).
    let boxed = unsafe { Box::from_raw(ptr) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetDebugLogging", |inst| {
            let raw = slice_in(categories, n, "fmi2SetDebugLogging: categories")?;
            let mut names = Vec::with_capacity(raw.len());
            for &p in raw {
                names.push(
                    c_str(p, "fmi2SetDebugLogging: a category")
                        .map_err(Failure::error)?
                        .to_string(),
                );
            }
            inst.set_debug_logging(on != 0, &names)
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start,
                (stop_defined != 0).then_some(stop),
            )
        })
    }
}

macro_rules! simple {
    ($(#[$doc:meta] $name:ident => $method:ident;)*) => {
        $(
            #[$doc]
            ///
            /// # Safety
            /// Standard FMI pointer contract.
            pub unsafe fn $name<M: Model>(c: fmi2Component) -> fmi2Status {
                unsafe { with_instance::<M>(c, stringify!($method), |inst| inst.$method()) }
            }
        )*
    };
}

simple! {
    /// `fmi2EnterInitializationMode`.
    enter_initialization_mode => enter_initialization_mode;
    /// `fmi2ExitInitializationMode`.
    exit_initialization_mode => exit_initialization_mode;
    /// `fmi2Terminate`.
    terminate => terminate;
    /// `fmi2Reset`.
    reset => reset;
    /// `fmi2EnterEventMode`.
    enter_event_mode => enter_event_mode;
    /// `fmi2EnterContinuousTimeMode`.
    enter_continuous_time_mode => enter_continuous_time_mode;
}

/// `fmi2GetReal`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetReal", |inst| {
            let vrs = slice_in(vr, nvr, "fmi2GetReal: vr")?;
            let out = slice_out(value, nvr, "fmi2GetReal: value")?;
            inst.get_real(vrs, out)
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetReal", |inst| {
            let vrs = slice_in(vr, nvr, "fmi2SetReal: vr")?;
            let values = slice_in(value, nvr, "fmi2SetReal: value")?;
            inst.set_real(vrs, values)
        })
    }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetInteger", |inst| {
            let vrs = slice_in(vr, nvr, "fmi2GetInteger: vr")?;
            let out = slice_out(value, nvr, "fmi2GetInteger: value")?;
            inst.get_integer(vrs, out)
        })
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetInteger", |inst| {
            let vrs = slice_in(vr, nvr, "fmi2SetInteger: vr")?;
            let values = slice_in(value, nvr, "fmi2SetInteger: value")?;
            inst.set_integer(vrs, values)
        })
    }
}

/// `fmi2GetBoolean`, `fmi2GetString` and their setters: the layer has no such variables.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn unsupported_type<M: Model, T>(
    c: fmi2Component,
    function: &'static str,
    setter: bool,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, function, |inst| {
            let vrs = slice_in(vr, nvr, &format!("{function}: vr"))?;
            slice_in(value, nvr, &format!("{function}: value"))?;
            inst.unsupported_type(function, if setter { mode::SET } else { mode::GET }, vrs)
        })
    }
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetFMUstate", |inst| {
            let slot = out_ref(state, "fmi2GetFMUstate: FMUstate")?;
            *slot = inst.get_fmu_state(*slot)?;
            Ok(())
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2SetFMUstate", |inst| inst.set_fmu_state(state)) }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2FreeFMUstate", |inst| {
            let slot = out_ref(state, "fmi2FreeFMUstate: FMUstate")?;
            inst.free_fmu_state(*slot)?;
            *slot = std::ptr::null_mut();
            Ok(())
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SerializedFMUstateSize", |inst| {
            let out = out_ref(size, "fmi2SerializedFMUstateSize: size")?;
            *out = inst.serialized_size(state)?;
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SerializeFMUstate", |inst| {
            let out = slice_out(
                bytes as *mut u8,
                size,
                "fmi2SerializeFMUstate: serializedState",
            )?;
            inst.serialize(state, out)
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
            let input = slice_in(
                bytes as *const u8,
                size,
                "fmi2DeSerializeFMUstate: serializedState",
            )?;
            let slot = out_ref(state, "fmi2DeSerializeFMUstate: FMUstate")?;
            *slot = inst.deserialize(input, *slot)?;
            Ok(())
        })
    }
}

/// `fmi2GetDirectionalDerivative`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknowns: *const fmi2ValueReference,
    n_unknown: usize,
    knowns: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetDirectionalDerivative", |inst| {
            let u = slice_in(
                unknowns,
                n_unknown,
                "fmi2GetDirectionalDerivative: vUnknown_ref",
            )?;
            let k = slice_in(knowns, n_known, "fmi2GetDirectionalDerivative: vKnown_ref")?;
            let dk = slice_in(dv_known, n_known, "fmi2GetDirectionalDerivative: dvKnown")?;
            let du = slice_out(
                dv_unknown,
                n_unknown,
                "fmi2GetDirectionalDerivative: dvUnknown",
            )?;
            inst.directional_derivative(u, k, dk, du)
        })
    }
}

/// `fmi2NewDiscreteStates`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2NewDiscreteStates", |inst| {
            let info = out_ref(info, "fmi2NewDiscreteStates: fmi2eventInfo")?;
            inst.new_discrete_states(info)
        })
    }
}

/// `fmi2CompletedIntegratorStep`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2CompletedIntegratorStep", |inst| {
            let e = out_ref(
                enter_event_mode,
                "fmi2CompletedIntegratorStep: enterEventMode",
            )?;
            let t = out_ref(
                terminate,
                "fmi2CompletedIntegratorStep: terminateSimulation",
            )?;
            let (event, stop) = inst.completed_integrator_step()?;
            *e = event as fmi2Boolean;
            *t = stop as fmi2Boolean;
            Ok(())
        })
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_time<M: Model>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2SetTime", |inst| inst.set_time(t)) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetContinuousStates", |inst| {
            let x = slice_in(x, nx, "fmi2SetContinuousStates: x")?;
            inst.set_continuous_states(x)
        })
    }
}

/// `fmi2GetDerivatives`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetDerivatives", |inst| {
            let dx = slice_out(dx, nx, "fmi2GetDerivatives: derivatives")?;
            inst.get_derivatives(dx)
        })
    }
}

/// `fmi2GetEventIndicators`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetEventIndicators", |inst| {
            slice_out(z, ni, "fmi2GetEventIndicators: eventIndicators")?;
            inst.get_event_indicators(ni)
        })
    }
}

/// `fmi2GetContinuousStates`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetContinuousStates", |inst| {
            let x = slice_out(x, nx, "fmi2GetContinuousStates: x")?;
            inst.get_continuous_states(x)
        })
    }
}

/// `fmi2GetNominalsOfContinuousStates`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_nominals<M: Model>(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetNominalsOfContinuousStates", |inst| {
            let x = slice_out(x, nx, "fmi2GetNominalsOfContinuousStates: x_nominal")?;
            inst.get_nominals(x)
        })
    }
}

/// `fmi2SetRealInputDerivatives` (not supported: `canInterpolateInputs` is false).
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetRealInputDerivatives", |inst| {
            inst.unsupported(
                "fmi2SetRealInputDerivatives",
                mode::SET_INPUT_DERIVATIVES,
                "canInterpolateInputs is false: inputs are held over a communication step",
            )
        })
    }
}

/// `fmi2GetRealOutputDerivatives` (not supported: `maxOutputDerivativeOrder` is 0).
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetRealOutputDerivatives", |inst| {
            inst.unsupported(
                "fmi2GetRealOutputDerivatives",
                mode::GET_OUTPUT_DERIVATIVES,
                "maxOutputDerivativeOrder is 0",
            )
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2DoStep", |inst| inst.do_step(t, h)) }
}

/// `fmi2CancelStep` (there is never an asynchronous step to cancel).
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2CancelStep", |inst| {
            inst.unsupported(
                "fmi2CancelStep",
                mode::CANCEL_STEP,
                "steps are never asynchronous",
            )
        })
    }
}

/// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_other_status<M: Model, T>(
    c: fmi2Component,
    function: &'static str,
    kind: fmi2StatusKindRaw,
    value: *mut T,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, function, |inst| {
            out_ref(value, &format!("{function}: value"))?;
            inst.get_other_status(function, kind)
        })
    }
}

/// `fmi2GetRealStatus`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKindRaw,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetRealStatus", |inst| {
            let out = out_ref(value, "fmi2GetRealStatus: value")?;
            *out = inst.get_real_status(kind)?;
            Ok(())
        })
    }
}

/// `fmi2GetBooleanStatus`.
///
/// # Safety
/// Standard FMI pointer contract.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKindRaw,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetBooleanStatus", |inst| {
            let out = out_ref(value, "fmi2GetBooleanStatus: value")?;
            *out = inst.get_boolean_status(kind)? as fmi2Boolean;
            Ok(())
        })
    }
}

//! [`export_fmi2!`](crate::export_fmi2): the 44 `extern "C"` symbols of FMI 2.0 (common, model
//! exchange and co-simulation functions) for one model type, each bound to its standard signature.

/// Export every FMI 2.0 function for the model type `$model`.
///
/// Invoke once, at the root of the model's `cdylib` crate. Each symbol forwards to
/// [`crate::ffi`]; a `const` of the standard's function-pointer type (see [`crate::types`]) is
/// initialised with every export, so a signature that deviates from the standard fails to compile.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// FMI 2.0 exports of this model (see the fmi2-layer crate).
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_exports {
            use super::*;
            use $crate::ffi;
            use $crate::types::*;
            use ::std::ffi::c_char;

            type M = $model;

            macro_rules! check {
                ($f:ident : $t:ident) => {
                    const _: $t = $f;
                };
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::get_types_platform()
            }
            check!(fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::get_version()
            }
            check!(fmi2GetVersion: fmi2GetVersionTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, categories) }
            }
            check!(fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                kind: fmi2TypeRaw,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    ffi::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on)
                }
            }
            check!(fmi2Instantiate: fmi2InstantiateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            check!(fmi2FreeInstance: fmi2FreeInstanceTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::setup_experiment::<M>(c, tolerance_defined, tolerance, start, stop_defined, stop)
                }
            }
            check!(fmi2SetupExperiment: fmi2SetupExperimentTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_initialization_mode::<M>(c) }
            }
            check!(fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::exit_initialization_mode::<M>(c) }
            }
            check!(fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::terminate::<M>(c) }
            }
            check!(fmi2Terminate: fmi2TerminateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::reset::<M>(c) }
            }
            check!(fmi2Reset: fmi2ResetTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_real::<M>(c, vr, nvr, value) }
            }
            check!(fmi2GetReal: fmi2GetRealTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::get_integer::<M>(c, vr, nvr, value) }
            }
            check!(fmi2GetInteger: fmi2GetIntegerTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::unsupported_type::<M, _>(c, "fmi2GetBoolean", false, vr, nvr, value as *const fmi2Boolean) }
            }
            check!(fmi2GetBoolean: fmi2GetBooleanTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::unsupported_type::<M, _>(c, "fmi2GetString", false, vr, nvr, value as *const fmi2String) }
            }
            check!(fmi2GetString: fmi2GetStringTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::set_real::<M>(c, vr, nvr, value) }
            }
            check!(fmi2SetReal: fmi2SetRealTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::set_integer::<M>(c, vr, nvr, value) }
            }
            check!(fmi2SetInteger: fmi2SetIntegerTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::unsupported_type::<M, _>(c, "fmi2SetBoolean", true, vr, nvr, value) }
            }
            check!(fmi2SetBoolean: fmi2SetBooleanTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::unsupported_type::<M, _>(c, "fmi2SetString", true, vr, nvr, value) }
            }
            check!(fmi2SetString: fmi2SetStringTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::get_fmu_state::<M>(c, state) }
            }
            check!(fmi2GetFMUstate: fmi2GetFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::set_fmu_state::<M>(c, state) }
            }
            check!(fmi2SetFMUstate: fmi2SetFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::free_fmu_state::<M>(c, state) }
            }
            check!(fmi2FreeFMUstate: fmi2FreeFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { ffi::serialized_fmu_state_size::<M>(c, state, size) }
            }
            check!(fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { ffi::serialize_fmu_state::<M>(c, state, bytes, size) }
            }
            check!(fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { ffi::deserialize_fmu_state::<M>(c, bytes, size, state) }
            }
            check!(fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                unknowns: *const fmi2ValueReference,
                n_unknown: usize,
                knowns: *const fmi2ValueReference,
                n_known: usize,
                dv_known: *const fmi2Real,
                dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::get_directional_derivative::<M>(c, unknowns, n_unknown, knowns, n_known, dv_known, dv_unknown)
                }
            }
            check!(fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_event_mode::<M>(c) }
            }
            check!(fmi2EnterEventMode: fmi2EnterEventModeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { ffi::new_discrete_states::<M>(c, info) }
            }
            check!(fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_continuous_time_mode::<M>(c) }
            }
            check!(fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_set_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::completed_integrator_step::<M>(c, no_set_prior, enter_event_mode, terminate) }
            }
            check!(fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { ffi::set_time::<M>(c, t) }
            }
            check!(fmi2SetTime: fmi2SetTimeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
                unsafe { ffi::set_continuous_states::<M>(c, x, nx) }
            }
            check!(fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { ffi::get_derivatives::<M>(c, dx, nx) }
            }
            check!(fmi2GetDerivatives: fmi2GetDerivativesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, ni: usize) -> fmi2Status {
                unsafe { ffi::get_event_indicators::<M>(c, z, ni) }
            }
            check!(fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { ffi::get_continuous_states::<M>(c, x, nx) }
            }
            check!(fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { ffi::get_nominals::<M>(c, x, nx) }
            }
            check!(fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::set_real_input_derivatives::<M>(c) }
            }
            check!(fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_real_output_derivatives::<M>(c) }
            }
            check!(fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_set_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::do_step::<M>(c, t, h, no_set_prior) }
            }
            check!(fmi2DoStep: fmi2DoStepTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::cancel_step::<M>(c) }
            }
            check!(fmi2CancelStep: fmi2CancelStepTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKindRaw,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { ffi::get_other_status::<M, _>(c, "fmi2GetStatus", kind, value) }
            }
            check!(fmi2GetStatus: fmi2GetStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKindRaw,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_real_status::<M>(c, kind, value) }
            }
            check!(fmi2GetRealStatus: fmi2GetRealStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKindRaw,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::get_other_status::<M, _>(c, "fmi2GetIntegerStatus", kind, value) }
            }
            check!(fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKindRaw,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::get_boolean_status::<M>(c, kind, value) }
            }
            check!(fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKindRaw,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::get_other_status::<M, _>(c, "fmi2GetStringStatus", kind, value) }
            }
            check!(fmi2GetStringStatus: fmi2GetStringStatusTYPE);
        }
    };
}

//! The FMI 2.0 call-sequence state machine: which function may be called in which mode.
//!
//! The masks follow the state tables of the standard (sections 3.2.3 and 4.2.4), as the Reference
//! FMUs encode them. A call outside its mask returns `fmi2Error` with "illegal call sequence".

/// Mode of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Mode {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1,
    /// Model exchange: event mode.
    EventMode = 2,
    /// Model exchange: continuous-time mode.
    ContinuousTimeMode = 3,
    /// Co-simulation: ready for `fmi2DoStep`.
    StepComplete = 4,
    /// Co-simulation: the last step returned `fmi2Discard`.
    StepFailed = 5,
    /// After `fmi2Terminate`.
    Terminated = 6,
    /// After a call returned `fmi2Error`.
    Error = 7,
    /// After a call returned `fmi2Fatal`.
    Fatal = 8,
}

impl Mode {
    /// The mode encoded as a byte in a serialized FMU state.
    pub fn from_byte(b: u8) -> Option<Mode> {
        Some(match b {
            0 => Mode::Instantiated,
            1 => Mode::InitializationMode,
            2 => Mode::EventMode,
            3 => Mode::ContinuousTimeMode,
            4 => Mode::StepComplete,
            5 => Mode::StepFailed,
            6 => Mode::Terminated,
            7 => Mode::Error,
            _ => return None,
        })
    }

    /// The bit of this mode in a mask.
    pub const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// Whether initialization has ended (parameters are frozen, the model is configured).
    pub fn initialized(self) -> bool {
        !matches!(self, Mode::Instantiated | Mode::InitializationMode)
    }
}

const INST: u16 = Mode::Instantiated.bit();
const INIT: u16 = Mode::InitializationMode.bit();
const EVENT: u16 = Mode::EventMode.bit();
const CONT: u16 = Mode::ContinuousTimeMode.bit();
const STEP: u16 = Mode::StepComplete.bit();
const FAILED: u16 = Mode::StepFailed.bit();
const TERM: u16 = Mode::Terminated.bit();
const ERR: u16 = Mode::Error.bit();

/// Modes in which `fmi2Reset`, `fmi2FreeInstance` and the FMU-state functions are allowed.
pub const ANY_BUT_FATAL: u16 = INST | INIT | EVENT | CONT | STEP | FAILED | TERM | ERR;
/// `fmi2SetDebugLogging`.
pub const SET_DEBUG_LOGGING: u16 = ANY_BUT_FATAL;
/// `fmi2SetupExperiment`, `fmi2EnterInitializationMode`.
pub const INSTANTIATED: u16 = INST;
/// `fmi2ExitInitializationMode`.
pub const INITIALIZATION: u16 = INIT;
/// `fmi2Terminate`.
pub const TERMINATE: u16 = EVENT | CONT | STEP | FAILED;
/// `fmi2GetReal` and friends.
pub const GET: u16 = INIT | EVENT | CONT | STEP | FAILED | TERM | ERR;
/// `fmi2SetReal` and friends (which variables depends on the mode).
pub const SET: u16 = INST | INIT | EVENT | CONT | STEP;
/// `fmi2GetDirectionalDerivative`.
pub const DIRECTIONAL: u16 = INIT | EVENT | CONT | STEP | FAILED | TERM | ERR;
/// `fmi2EnterEventMode`, `fmi2SetTime`.
pub const EVENT_OR_CONT: u16 = EVENT | CONT;
/// `fmi2NewDiscreteStates`, `fmi2EnterContinuousTimeMode`.
pub const EVENT_ONLY: u16 = EVENT;
/// `fmi2CompletedIntegratorStep`, `fmi2SetContinuousStates`.
pub const CONT_ONLY: u16 = CONT;
/// `fmi2GetEventIndicators`, `fmi2GetContinuousStates`.
pub const GET_STATES: u16 = INIT | EVENT | CONT | TERM | ERR;
/// `fmi2GetDerivatives`.
pub const GET_DERIVATIVES: u16 = EVENT | CONT | TERM | ERR;
/// `fmi2GetNominalsOfContinuousStates`.
pub const GET_NOMINALS: u16 = INST | EVENT | CONT | TERM | ERR;
/// `fmi2DoStep`.
pub const DO_STEP: u16 = STEP;
/// `fmi2GetStatus` and friends.
pub const GET_STATUS: u16 = STEP | FAILED | TERM;
/// `fmi2SetRealInputDerivatives`.
pub const SET_INPUT_DERIVATIVES: u16 = INST | INIT | STEP;
/// `fmi2GetRealOutputDerivatives`.
pub const GET_OUTPUT_DERIVATIVES: u16 = STEP | FAILED | TERM | ERR;
/// `fmi2CancelStep` (only while an asynchronous step is pending, which never happens here).
pub const CANCEL_STEP: u16 = 0;

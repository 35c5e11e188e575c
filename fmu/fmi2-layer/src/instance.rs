//! One FMU instance: values, mode, time, solver memory, snapshots — and every FMI operation as a
//! safe method. The C boundary ([`crate::ffi`]) only converts pointers into slices and calls these.

use crate::logger::Logger;
use crate::mode::{self, Mode};
use crate::model::{Causality, Initial, Model, ModelInfo, Variability, VariableType};
use crate::state::Snapshot;
use crate::types::*;
use num_dual::Dual64;

/// A failed call: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// `fmi2Error`, `fmi2Discard` or `fmi2Fatal`.
    pub status: fmi2Status,
    /// What went wrong (logged through the callback).
    pub message: String,
}

impl Failure {
    /// An `fmi2Error`.
    pub fn error(message: impl Into<String>) -> Self {
        Failure {
            status: fmi2Error,
            message: message.into(),
        }
    }
    /// An `fmi2Discard`.
    pub fn discard(message: impl Into<String>) -> Self {
        Failure {
            status: fmi2Discard,
            message: message.into(),
        }
    }
}

/// Result of an FMI operation.
pub type FmiResult<T = ()> = Result<T, Failure>;

/// Interface type of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Model exchange.
    ModelExchange,
    /// Co-simulation.
    CoSimulation,
}

/// The magic number at the start of every instance (guards against foreign pointers).
pub const INSTANCE_MAGIC: u64 = 0x4650_4944_464d_5532; // "FPIDFMU2"

/// Relative tolerance when comparing a communication point with the instance's time.
const TIME_TOLERANCE: f64 = 1e-9;

/// An FMU instance of model `M`.
#[repr(C)]
pub struct Instance<M: Model> {
    magic: u64,
    /// The logger.
    pub logger: Logger,
    logging_on_at_start: bool,
    interface: Interface,
    setup: M::Setup,
    info: ModelInfo,
    /// Value references of the state derivatives, in state order (looked up once).
    derivatives: Vec<u32>,
    guid: String,
    defaults: Vec<f64>,
    values: Vec<f64>,
    memory: Vec<f64>,
    backup_values: Vec<f64>,
    backup_memory: Vec<f64>,
    duals: Vec<Dual64>,
    model: Option<M>,
    mode: Mode,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    dirty: bool,
    /// Snapshots handed out as `fmi2FMUstate`; boxed so each address stays valid while the
    /// vector grows, and owned here so they are freed with the instance.
    #[allow(clippy::vec_box)]
    snapshots: Vec<Box<Snapshot>>,
}

impl<M: Model> Instance<M> {
    /// A new instance in mode Instantiated of the model set up as `setup`; `info` (its table)
    /// carries the effective start values.
    pub fn new(
        logger: Logger,
        interface: Interface,
        setup: M::Setup,
        info: ModelInfo,
        guid: String,
    ) -> Self {
        let defaults = info.start_values();
        let n = defaults.len();
        let m = M::cs_memory_len(&setup);
        let logging_on_at_start = logger_on(&logger);
        Instance {
            magic: INSTANCE_MAGIC,
            logger,
            logging_on_at_start,
            interface,
            setup,
            derivatives: info.derivatives(),
            info,
            guid,
            values: defaults.clone(),
            defaults,
            memory: vec![0.0; m],
            backup_values: vec![0.0; n],
            backup_memory: vec![0.0; m],
            duals: vec![Dual64::from(0.0); n],
            model: None,
            mode: Mode::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
            snapshots: Vec::new(),
        }
    }

    /// Whether the magic number is intact.
    pub fn magic_ok(&self) -> bool {
        self.magic == INSTANCE_MAGIC
    }

    /// Current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Put the instance in a mode after a failed call: `fmi2Error` → Error (FMI 2.0 §2.1.3:
    /// afterwards only getters, fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance), `fmi2Fatal` →
    /// Fatal (only fmi2FreeInstance). A discarded step has already moved to StepFailed.
    pub fn enter_failure_mode(&mut self, status: fmi2Status) {
        self.mode = match status {
            fmi2Fatal => Mode::Fatal,
            fmi2Error => Mode::Error,
            _ => self.mode,
        };
    }

    /// Check that `function` may be called now.
    pub fn require(&self, function: &str, mask: u16) -> FmiResult {
        if self.mode == Mode::Fatal {
            return Err(Failure {
                status: fmi2Fatal,
                message: format!(
                    "{function}: the instance had a fatal error; only fmi2FreeInstance is allowed"
                ),
            });
        }
        if mask & self.mode.bit() == 0 {
            return Err(Failure::error(format!(
                "{function}: illegal call sequence (not allowed in mode {:?})",
                self.mode
            )));
        }
        Ok(())
    }

    fn require_interface(&self, function: &str, interface: Interface) -> FmiResult {
        if self.interface != interface {
            return Err(Failure::error(format!(
                "{function}: only available for {interface:?}, this instance is {:?}",
                self.interface
            )));
        }
        Ok(())
    }

    fn var_index(&self, function: &str, vr: fmi2ValueReference) -> FmiResult<usize> {
        let i = vr as usize;
        if i >= self.values.len() {
            return Err(Failure::error(format!(
                "{function}: unknown value reference {vr} (this FMU has 0..{})",
                self.values.len() - 1
            )));
        }
        Ok(i)
    }

    /// The index of `vr`, which must be a variable of the type that `function` accesses
    /// (`integer`: fmi2Get/SetInteger, else fmi2Get/SetReal).
    fn typed_index(
        &self,
        function: &str,
        vr: fmi2ValueReference,
        integer: bool,
    ) -> FmiResult<usize> {
        let i = self.var_index(function, vr)?;
        let v = &self.info.variables[i];
        if v.is_integer() != integer {
            let (is, use_) = if v.is_integer() {
                ("an Integer", "fmi2GetInteger/fmi2SetInteger")
            } else {
                ("a Real", "fmi2GetReal/fmi2SetReal")
            };
            return Err(Failure::error(format!(
                "{function}: `{}` (vr {vr}) is {is} variable; use {use_}",
                v.name
            )));
        }
        Ok(i)
    }

    /// Recompute the calculated variables if anything they depend on changed. Before
    /// initialization, and in the Error state entered before the model was ever configured (a
    /// bad call in Instantiated, a failed fmi2ExitInitializationMode), the model is configured
    /// from the current values first, so the getters the Error state allows answer (or name the
    /// invalid parameter) instead of failing on a missing model.
    fn update(&mut self) -> FmiResult {
        if !self.dirty {
            return Ok(());
        }
        if !self.mode.initialized() || self.model.is_none() {
            self.info
                .check_integer_values(&self.values)
                .map_err(|e| Failure::error(format!("invalid parameter: {e}")))?;
            let model = M::configure(&self.setup, &self.values).map_err(Failure::error)?;
            model.initialize(&mut self.values);
            self.model = Some(model);
        }
        let model = self
            .model
            .as_ref()
            .ok_or_else(|| Failure::error("internal: the model is not configured"))?;
        // Time first: a model whose outputs depend on time reads it from `values[0]`.
        self.values[0] = self.time;
        model.calculate(&mut self.values);
        self.values[0] = self.time;
        self.dirty = false;
        Ok(())
    }

    // ---- common functions ------------------------------------------------------------------

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> FmiResult {
        self.require("fmi2SetDebugLogging", mode::SET_DEBUG_LOGGING)?;
        self.logger
            .set_debug_logging(on, categories)
            .map_err(Failure::error)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> FmiResult {
        self.require("fmi2SetupExperiment", mode::INSTANTIATED)?;
        if !start.is_finite() {
            return Err(Failure::error(format!(
                "fmi2SetupExperiment: startTime must be finite, got {start}"
            )));
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return Err(Failure::error(format!(
                "fmi2SetupExperiment: stopTime must be finite and ≥ startTime {start}, got {stop}"
            )));
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        self.dirty = true;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.require("fmi2EnterInitializationMode", mode::INSTANTIATED)?;
        self.mode = Mode::InitializationMode;
        self.dirty = true;
        self.logger.event("entered initialization mode");
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: check the parameters, compute the initial states and outputs.
    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        self.require("fmi2ExitInitializationMode", mode::INITIALIZATION)?;
        self.dirty = true;
        self.update()?;
        let model = self.model.as_ref().expect("configured by update");
        model.cs_reset(&mut self.memory);
        self.mode = match self.interface {
            Interface::ModelExchange => Mode::EventMode,
            Interface::CoSimulation => Mode::StepComplete,
        };
        self.logger.event(&format!(
            "initialization done at t = {}, now in mode {:?}",
            self.time, self.mode
        ));
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> FmiResult {
        self.require("fmi2Terminate", mode::TERMINATE)?;
        self.mode = Mode::Terminated;
        self.logger.event("terminated");
        Ok(())
    }

    /// `fmi2Reset`: back to the state right after `fmi2Instantiate` (start values, time, logging).
    pub fn reset(&mut self) -> FmiResult {
        self.require("fmi2Reset", mode::ANY_BUT_FATAL)?;
        self.values.copy_from_slice(&self.defaults);
        self.memory.fill(0.0);
        self.model = None;
        self.mode = Mode::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.dirty = true;
        let _ = self.logger.set_debug_logging(self.logging_on_at_start, &[]);
        self.logger.event("reset to the instantiated state");
        Ok(())
    }

    /// `fmi2GetReal` (Real variables only).
    pub fn get_real(&mut self, vrs: &[fmi2ValueReference], out: &mut [f64]) -> FmiResult {
        self.require("fmi2GetReal", mode::GET)?;
        for &vr in vrs {
            self.typed_index("fmi2GetReal", vr, false)?;
        }
        self.update()?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values[vr as usize];
        }
        Ok(())
    }

    /// `fmi2GetInteger` (Integer variables only; stored exactly as `f64`).
    pub fn get_integer(
        &mut self,
        vrs: &[fmi2ValueReference],
        out: &mut [fmi2Integer],
    ) -> FmiResult {
        self.require("fmi2GetInteger", mode::GET)?;
        for &vr in vrs {
            self.typed_index("fmi2GetInteger", vr, true)?;
        }
        self.update()?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values[vr as usize] as fmi2Integer;
        }
        Ok(())
    }

    fn settable(&self, i: usize) -> bool {
        let v = &self.info.variables[i];
        match self.mode {
            Mode::Instantiated | Mode::InitializationMode => {
                v.causality == Causality::Parameter
                    || v.causality == Causality::Input
                    || (v.initial == Some(Initial::Exact) && v.causality != Causality::Independent)
            }
            Mode::EventMode | Mode::ContinuousTimeMode | Mode::StepComplete => {
                v.causality == Causality::Input
            }
            _ => false,
        }
    }

    /// Check that variable `i` may be set now and that `x` is a legal value of it.
    fn check_set(&self, function: &str, vr: fmi2ValueReference, i: usize, x: f64) -> FmiResult {
        let v = &self.info.variables[i];
        if !self.settable(i) {
            let why = match (v.causality, v.variability) {
                (Causality::Output | Causality::Local, _) if v.initial != Some(Initial::Exact) => {
                    "it is calculated by the model".to_string()
                }
                (Causality::Independent, _) => {
                    "time is set by fmi2SetupExperiment/fmi2SetTime/fmi2DoStep".to_string()
                }
                (_, Variability::Fixed) | (Causality::Local, _) => {
                    "it can only be set before fmi2ExitInitializationMode".to_string()
                }
                _ => format!("not in mode {:?}", self.mode),
            };
            return Err(Failure::error(format!(
                "{function}: `{}` (vr {vr}) cannot be set now: {why}",
                v.name
            )));
        }
        v.check_value(x)
            .map_err(|e| Failure::error(format!("{function}: {e} (vr {vr})")))
    }

    /// `fmi2SetReal`: every value is checked (known, Real, settable now, finite) before any is
    /// stored.
    pub fn set_real(&mut self, vrs: &[fmi2ValueReference], values: &[f64]) -> FmiResult {
        self.require("fmi2SetReal", mode::SET)?;
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.typed_index("fmi2SetReal", vr, false)?;
            self.check_set("fmi2SetReal", vr, i, x)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.values[vr as usize] = x;
        }
        self.dirty = true;
        Ok(())
    }

    /// `fmi2SetInteger`: every value is checked (known, Integer, settable now, within the
    /// variable's min/max) before any is stored; stored as `f64` (exact).
    pub fn set_integer(&mut self, vrs: &[fmi2ValueReference], values: &[fmi2Integer]) -> FmiResult {
        self.require("fmi2SetInteger", mode::SET)?;
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.typed_index("fmi2SetInteger", vr, true)?;
            self.check_set("fmi2SetInteger", vr, i, x as f64)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.values[vr as usize] = x as f64;
        }
        self.dirty = true;
        Ok(())
    }

    /// `fmi2GetBoolean`/`fmi2GetString`/their setters: the layer has no Boolean or String
    /// variables, so any value reference is an error; an empty request succeeds.
    pub fn unsupported_type(
        &mut self,
        function: &str,
        mask: u16,
        vrs: &[fmi2ValueReference],
    ) -> FmiResult {
        self.require(function, mask)?;
        let Some(&vr) = vrs.first() else {
            return Ok(());
        };
        let i = self.var_index(function, vr)?;
        let v = &self.info.variables[i];
        let types = if self.info.variables.iter().any(|v| v.is_integer()) {
            "Real and Integer"
        } else {
            "Real"
        };
        Err(Failure::error(format!(
            "{function}: `{}` (vr {vr}) is {} {} variable; this FMU has no Boolean or String variables (only {types})",
            v.name,
            if v.is_integer() { "an" } else { "a" },
            v.value_type.as_str(),
        )))
    }

    // ---- FMU state -------------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            fmu_type: self.interface as u8,
            mode: self.mode,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            memory: self.memory.clone(),
        }
    }

    fn find_snapshot(&self, ptr: fmi2FMUstate) -> Option<usize> {
        self.snapshots
            .iter()
            .position(|s| std::ptr::eq(&**s as *const Snapshot, ptr as *const Snapshot))
    }

    fn store_snapshot(
        &mut self,
        s: Snapshot,
        slot: fmi2FMUstate,
        function: &str,
    ) -> FmiResult<fmi2FMUstate> {
        if slot.is_null() {
            self.snapshots.push(Box::new(s));
            let last = self.snapshots.last().expect("just pushed");
            return Ok(&**last as *const Snapshot as fmi2FMUstate);
        }
        let i = self.find_snapshot(slot).ok_or_else(|| {
            Failure::error(format!(
                "{function}: *FMUstate is neither NULL nor a state of this instance"
            ))
        })?;
        *self.snapshots[i] = s;
        Ok(slot)
    }

    /// `fmi2GetFMUstate`: a new snapshot, or overwrite `slot` if it is one of ours.
    pub fn get_fmu_state(&mut self, slot: fmi2FMUstate) -> FmiResult<fmi2FMUstate> {
        self.require("fmi2GetFMUstate", mode::ANY_BUT_FATAL)?;
        let s = self.snapshot();
        self.store_snapshot(s, slot, "fmi2GetFMUstate")
    }

    fn restore(&mut self, s: &Snapshot) -> FmiResult {
        self.info
            .check_integer_values(&s.values)
            .map_err(|e| Failure::error(format!("the saved state has invalid parameters: {e}")))?;
        let model = if s.mode.initialized() {
            Some(M::configure(&self.setup, &s.values).map_err(|e| {
                Failure::error(format!("the saved state has invalid parameters: {e}"))
            })?)
        } else {
            None
        };
        self.values.copy_from_slice(&s.values);
        self.memory.copy_from_slice(&s.memory);
        self.model = model;
        self.mode = s.mode;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.dirty = true;
        Ok(())
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&mut self, state: fmi2FMUstate) -> FmiResult {
        self.require("fmi2SetFMUstate", mode::ANY_BUT_FATAL)?;
        let i = self.find_snapshot(state).ok_or_else(|| {
            Failure::error("fmi2SetFMUstate: FMUstate is not a state of this instance")
        })?;
        let s = (*self.snapshots[i]).clone();
        self.restore(&s)
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_fmu_state(&mut self, state: fmi2FMUstate) -> FmiResult {
        self.require("fmi2FreeFMUstate", mode::ANY_BUT_FATAL)?;
        if state.is_null() {
            return Ok(());
        }
        let i = self.find_snapshot(state).ok_or_else(|| {
            Failure::error("fmi2FreeFMUstate: FMUstate is not a state of this instance")
        })?;
        self.snapshots.swap_remove(i);
        Ok(())
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_size(&self, state: fmi2FMUstate) -> FmiResult<usize> {
        self.require("fmi2SerializedFMUstateSize", mode::ANY_BUT_FATAL)?;
        let i = self.find_snapshot(state).ok_or_else(|| {
            Failure::error("fmi2SerializedFMUstateSize: FMUstate is not a state of this instance")
        })?;
        Ok(self.snapshots[i].serialized_len(&self.guid))
    }

    /// `fmi2SerializeFMUstate`.
    pub fn serialize(&self, state: fmi2FMUstate, out: &mut [u8]) -> FmiResult {
        self.require("fmi2SerializeFMUstate", mode::ANY_BUT_FATAL)?;
        let i = self.find_snapshot(state).ok_or_else(|| {
            Failure::error("fmi2SerializeFMUstate: FMUstate is not a state of this instance")
        })?;
        self.snapshots[i]
            .serialize_into(&self.guid, out)
            .map_err(|e| Failure::error(format!("fmi2SerializeFMUstate: {e}")))
    }

    /// `fmi2DeSerializeFMUstate`.
    pub fn deserialize(&mut self, bytes: &[u8], slot: fmi2FMUstate) -> FmiResult<fmi2FMUstate> {
        self.require("fmi2DeSerializeFMUstate", mode::ANY_BUT_FATAL)?;
        let s = Snapshot::deserialize(
            bytes,
            &self.guid,
            self.interface as u8,
            self.values.len(),
            self.memory.len(),
        )
        .map_err(|e| Failure::error(format!("fmi2DeSerializeFMUstate: {e}")))?;
        self.info.check_integer_values(&s.values).map_err(|e| {
            Failure::error(format!("fmi2DeSerializeFMUstate: invalid parameters: {e}"))
        })?;
        if s.mode.initialized() {
            M::configure(&self.setup, &s.values).map_err(|e| {
                Failure::error(format!("fmi2DeSerializeFMUstate: invalid parameters: {e}"))
            })?;
        }
        self.store_snapshot(s, slot, "fmi2DeSerializeFMUstate")
    }

    // ---- directional derivatives -----------------------------------------------------------

    /// `fmi2GetDirectionalDerivative`: `dvUnknown = (∂unknown/∂known)·dvKnown`, exactly, from one
    /// evaluation of the model with dual numbers. Knowns: states and inputs.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[fmi2ValueReference],
        knowns: &[fmi2ValueReference],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> FmiResult {
        const F: &str = "fmi2GetDirectionalDerivative";
        self.require(F, mode::DIRECTIONAL)?;
        let real = |inst: &Self, vr: fmi2ValueReference, role: &str| -> FmiResult<usize> {
            let i = inst.var_index(F, vr)?;
            let v = &inst.info.variables[i];
            if let VariableType::Integer { .. } = v.value_type {
                return Err(Failure::error(format!(
                    "{F}: {role} `{}` (vr {vr}) is an Integer variable (directional derivatives are defined for Real variables only)",
                    v.name
                )));
            }
            Ok(i)
        };
        for &vr in knowns {
            let i = real(self, vr, "known")?;
            let v = &self.info.variables[i];
            if !(v.causality == Causality::Input || self.info.states.contains(&vr)) {
                return Err(Failure::error(format!(
                    "{F}: known `{}` (vr {vr}) must be an input or a continuous state (derivatives with respect to parameters are not provided)",
                    v.name
                )));
            }
        }
        for &vr in unknowns {
            real(self, vr, "unknown")?;
        }
        if let Some(x) = dv_known.iter().find(|x| !x.is_finite()) {
            return Err(Failure::error(format!(
                "{F}: dvKnown must be finite, got {x}"
            )));
        }
        self.update()?;
        for (d, &v) in self.duals.iter_mut().zip(&self.values) {
            *d = Dual64::from(v);
        }
        for (&vr, &dv) in knowns.iter().zip(dv_known) {
            self.duals[vr as usize].eps += dv;
        }
        let model = self.model.as_ref().expect("configured by update");
        model.calculate(&mut self.duals);
        for (o, &vr) in dv_unknown.iter_mut().zip(unknowns) {
            *o = self.duals[vr as usize].eps;
        }
        Ok(())
    }

    // ---- model exchange --------------------------------------------------------------------

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.require_interface("fmi2EnterEventMode", Interface::ModelExchange)?;
        self.require("fmi2EnterEventMode", mode::EVENT_OR_CONT)?;
        self.mode = Mode::EventMode;
        Ok(())
    }

    /// `fmi2NewDiscreteStates`: the models have no discrete states; the next time event is the
    /// model's ([`Model::next_event_time`], none for most models).
    pub fn new_discrete_states(&mut self, info: &mut fmi2EventInfo) -> FmiResult {
        self.require_interface("fmi2NewDiscreteStates", Interface::ModelExchange)?;
        self.require("fmi2NewDiscreteStates", mode::EVENT_ONLY)?;
        self.update()?;
        let next = self
            .model
            .as_ref()
            .and_then(|m| m.next_event_time(self.time));
        *info = fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2False,
            terminateSimulation: fmi2False,
            nominalsOfContinuousStatesChanged: fmi2False,
            valuesOfContinuousStatesChanged: fmi2False,
            nextEventTimeDefined: if next.is_some() { fmi2True } else { fmi2False },
            nextEventTime: next.unwrap_or(0.0),
        };
        Ok(())
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> FmiResult {
        self.require_interface("fmi2EnterContinuousTimeMode", Interface::ModelExchange)?;
        self.require("fmi2EnterContinuousTimeMode", mode::EVENT_ONLY)?;
        self.mode = Mode::ContinuousTimeMode;
        Ok(())
    }

    /// `fmi2CompletedIntegratorStep`: never asks for an event or for termination.
    pub fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        self.require_interface("fmi2CompletedIntegratorStep", Interface::ModelExchange)?;
        self.require("fmi2CompletedIntegratorStep", mode::CONT_ONLY)?;
        Ok((false, false))
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> FmiResult {
        self.require_interface("fmi2SetTime", Interface::ModelExchange)?;
        self.require("fmi2SetTime", mode::EVENT_OR_CONT)?;
        if !t.is_finite() {
            return Err(Failure::error(format!(
                "fmi2SetTime: time must be finite, got {t}"
            )));
        }
        self.time = t;
        self.values[0] = t;
        self.dirty = true;
        Ok(())
    }

    fn check_nx(&self, function: &str, n: usize) -> FmiResult {
        if n != self.info.states.len() {
            return Err(Failure::error(format!(
                "{function}: nx = {n}, but this FMU has {} continuous states",
                self.info.states.len()
            )));
        }
        Ok(())
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult {
        const F: &str = "fmi2SetContinuousStates";
        self.require_interface(F, Interface::ModelExchange)?;
        self.require(F, mode::CONT_ONLY)?;
        self.check_nx(F, x.len())?;
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(Failure::error(format!(
                "{F}: states must be finite, got {v}"
            )));
        }
        for (&vr, &v) in self.info.states.iter().zip(x) {
            self.values[vr as usize] = v;
        }
        self.dirty = true;
        Ok(())
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> FmiResult {
        const F: &str = "fmi2GetContinuousStates";
        self.require_interface(F, Interface::ModelExchange)?;
        self.require(F, mode::GET_STATES)?;
        self.check_nx(F, x.len())?;
        self.update()?;
        for (o, &vr) in x.iter_mut().zip(&self.info.states) {
            *o = self.values[vr as usize];
        }
        Ok(())
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> FmiResult {
        const F: &str = "fmi2GetDerivatives";
        self.require_interface(F, Interface::ModelExchange)?;
        self.require(F, mode::GET_DERIVATIVES)?;
        self.check_nx(F, dx.len())?;
        self.update()?;
        for (o, &d) in dx.iter_mut().zip(&self.derivatives) {
            *o = self.values[d as usize];
        }
        if let Some(v) = dx.iter().find(|v| !v.is_finite()) {
            return Err(Failure::error(format!(
                "{F}: a state derivative is not finite ({v}) at t = {}",
                self.time
            )));
        }
        Ok(())
    }

    /// `fmi2GetEventIndicators`: there are none, so only `ni = 0` is valid.
    pub fn get_event_indicators(&mut self, ni: usize) -> FmiResult {
        const F: &str = "fmi2GetEventIndicators";
        self.require_interface(F, Interface::ModelExchange)?;
        self.require(F, mode::GET_STATES)?;
        if ni != 0 {
            return Err(Failure::error(format!(
                "{F}: ni = {ni}, but this FMU has no event indicators"
            )));
        }
        Ok(())
    }

    /// `fmi2GetNominalsOfContinuousStates`: all 1.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> FmiResult {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        self.require_interface(F, Interface::ModelExchange)?;
        self.require(F, mode::GET_NOMINALS)?;
        self.check_nx(F, out.len())?;
        out.fill(1.0);
        Ok(())
    }

    // ---- co-simulation ---------------------------------------------------------------------

    /// `fmi2DoStep`: advance from `t` (which must be the current time) by `h > 0` with the inputs
    /// held. A step the solver cannot complete leaves the instance at `t` and returns Discard.
    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        const F: &str = "fmi2DoStep";
        self.require_interface(F, Interface::CoSimulation)?;
        self.require(F, mode::DO_STEP)?;
        if !t.is_finite() || (t - self.time).abs() > TIME_TOLERANCE * self.time.abs().max(1.0) {
            return Err(Failure::error(format!(
                "{F}: currentCommunicationPoint = {t}, but the instance is at t = {}",
                self.time
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Failure::error(format!(
                "{F}: communicationStepSize must be finite and > 0, got {h}"
            )));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0)
        {
            return Err(Failure::error(format!(
                "{F}: the step to t = {} would pass the stop time {stop} set by fmi2SetupExperiment",
                t + h
            )));
        }
        self.update()?;
        self.backup_values.copy_from_slice(&self.values);
        self.backup_memory.copy_from_slice(&self.memory);
        let model = self.model.as_ref().expect("configured at initialization");
        let outcome = model.cs_step(&mut self.memory, &mut self.values, t, h);
        let finite = self
            .info
            .states
            .iter()
            .all(|&s| self.values[s as usize].is_finite());
        if outcome.is_err() || !finite {
            self.values.copy_from_slice(&self.backup_values);
            self.memory.copy_from_slice(&self.backup_memory);
            let why = outcome
                .err()
                .unwrap_or_else(|| "the state became non-finite".into());
            self.mode = Mode::StepFailed;
            return Err(Failure::discard(format!(
                "{F}: step from t = {t} by {h} not completed ({why}); the instance stays at t = {t}"
            )));
        }
        self.time = t + h;
        self.dirty = true;
        self.update()
    }

    /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the current time.
    pub fn get_real_status(&self, kind: fmi2StatusKindRaw) -> FmiResult<f64> {
        self.require_interface("fmi2GetRealStatus", Interface::CoSimulation)?;
        self.require("fmi2GetRealStatus", mode::GET_STATUS)?;
        match kind {
            fmi2LastSuccessfulTime => Ok(self.time),
            _ => Err(status_kind_failure("fmi2GetRealStatus", kind)),
        }
    }

    /// `fmi2GetBooleanStatus`: `fmi2Terminated` is false (the models never ask to stop).
    pub fn get_boolean_status(&self, kind: fmi2StatusKindRaw) -> FmiResult<bool> {
        self.require_interface("fmi2GetBooleanStatus", Interface::CoSimulation)?;
        self.require("fmi2GetBooleanStatus", mode::GET_STATUS)?;
        match kind {
            fmi2Terminated => Ok(false),
            _ => Err(status_kind_failure("fmi2GetBooleanStatus", kind)),
        }
    }

    /// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`: no such status exists
    /// here (steps are never asynchronous).
    pub fn get_other_status(&self, function: &str, kind: fmi2StatusKindRaw) -> FmiResult {
        self.require_interface(function, Interface::CoSimulation)?;
        self.require(function, mode::GET_STATUS)?;
        Err(status_kind_failure(function, kind))
    }

    /// A CS-only function that this FMU does not support (`canInterpolateInputs`,
    /// `maxOutputDerivativeOrder`, asynchronous steps are all off).
    pub fn unsupported(&self, function: &str, mask: u16, why: &str) -> FmiResult {
        self.require_interface(function, Interface::CoSimulation)?;
        self.require(function, mask)?;
        Err(Failure::error(format!("{function}: not supported ({why})")))
    }
}

fn status_kind_failure(function: &str, kind: fmi2StatusKindRaw) -> Failure {
    match kind {
        fmi2DoStepStatus | fmi2PendingStatus | fmi2LastSuccessfulTime | fmi2Terminated => {
            Failure::discard(format!(
                "{function}: status kind {kind} is not available from this function (no asynchronous steps)"
            ))
        }
        _ => Failure::error(format!(
            "{function}: {kind} is not an fmi2StatusKind (0..3)"
        )),
    }
}

fn logger_on(logger: &Logger) -> bool {
    logger.logging_on()
}

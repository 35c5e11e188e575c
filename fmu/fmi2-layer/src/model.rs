//! What a model core provides: its variable table and its equations. Everything FMI-specific
//! (call sequence, argument checks, logging, state, both interfaces) lives in the layer.

use num_dual::DualNum;

pub use crate::resources::Resources;

/// A real number or a dual number over `f64`: the model's equations are generic over it so the
/// layer gets exact directional derivatives by evaluating them once with `num_dual::Dual64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// The independent variable (time).
    Independent,
    /// A parameter set before initialization ends.
    Parameter,
    /// An input set by the environment.
    Input,
    /// An output computed by the model.
    Output,
    /// A model-internal variable (states that are not outputs, derivatives).
    Local,
}

impl Causality {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Independent => "independent",
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// Changes continuously in time.
    Continuous,
}

impl Variability {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is used as is (parameters, states given directly).
    Exact,
    /// Computed during initialization (outputs, derivatives, states from parameters).
    Calculated,
}

impl Initial {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// The FMI 2.0 type of a variable. Every value lives in the instance's one `f64` value array
/// (indexed by value reference): an Integer is stored as the `f64` of its `i32`, which is exact,
/// so FMU state snapshots and their serialization hold Integers unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VariableType {
    /// `<Real>`: continuous or fixed real numbers (units, derivatives, directional derivatives).
    #[default]
    Real,
    /// `<Integer>`: an `fmi2Integer` (i32) with optional bounds. The layer accepts Integer
    /// variables of variability `fixed` only (structural parameters); they have no unit, are never
    /// states, derivatives, inputs or outputs, and take no part in directional derivatives.
    Integer {
        /// Smallest allowed value (`min` attribute).
        min: Option<i32>,
        /// Largest allowed value (`max` attribute).
        max: Option<i32>,
    },
}

impl VariableType {
    /// The XML element name (`Real`, `Integer`), also used in messages.
    pub fn as_str(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer { .. } => "Integer",
        }
    }

    /// Whether this is [`VariableType::Integer`].
    pub fn is_integer(self) -> bool {
        matches!(self, VariableType::Integer { .. })
    }
}

/// One model variable. Its value reference is its position in the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Structured name, e.g. `q[1]`, `Fp[1,2]`, `der(qdot[3])`.
    pub name: String,
    /// What it means.
    pub description: String,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial` (None for the independent variable and for inputs).
    pub initial: Option<Initial>,
    /// FMI type (Real or Integer).
    pub value_type: VariableType,
    /// Unit name (must be in the model's unit list), if any; Real variables only.
    pub unit: Option<String>,
    /// Default start value (required for parameters, inputs and `exact` variables).
    pub start: Option<f64>,
    /// For a derivative: the value reference of its state.
    pub derivative_of: Option<u32>,
}

impl Variable {
    /// A Real variable with a unit (the common case of a model's table).
    pub fn real(
        name: impl Into<String>,
        description: impl Into<String>,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        unit: &str,
        start: Option<f64>,
    ) -> Variable {
        Variable {
            name: name.into(),
            description: description.into(),
            causality,
            variability,
            initial,
            value_type: VariableType::Real,
            unit: Some(unit.to_string()),
            start,
            derivative_of: None,
        }
    }

    /// A fixed Real parameter with an exact start value.
    pub fn real_parameter(
        name: impl Into<String>,
        description: impl Into<String>,
        unit: &str,
        start: f64,
    ) -> Variable {
        Variable::real(
            name,
            description,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            unit,
            Some(start),
        )
    }

    /// The independent variable `time` \[s\].
    pub fn time() -> Variable {
        Variable::real(
            "time",
            "Simulation time",
            Causality::Independent,
            Variability::Continuous,
            None,
            "s",
            None,
        )
    }

    /// Whether importers may give it a start value (parameters, inputs, exact states).
    pub fn has_start(&self) -> bool {
        self.start.is_some()
    }

    /// Whether it is an Integer variable.
    pub fn is_integer(&self) -> bool {
        self.value_type.is_integer()
    }

    /// Check that `x` is a legal value of this variable: finite, and for an Integer an integral
    /// `i32` within `min..=max`. The error names the variable.
    pub fn check_value(&self, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("`{}` must be finite, got {x}", self.name));
        }
        if let VariableType::Integer { min, max } = self.value_type {
            if x.fract() != 0.0 || x < i32::MIN as f64 || x > i32::MAX as f64 {
                return Err(format!(
                    "`{}` is an Integer variable, got {x} (not an integer in the i32 range)",
                    self.name
                ));
            }
            let below = min.is_some_and(|m| x < m as f64);
            let above = max.is_some_and(|m| x > m as f64);
            if below || above {
                let bound = |b: Option<i32>| b.map_or("-".to_string(), |b| b.to_string());
                return Err(format!(
                    "`{}` must be in [{}, {}] (its min/max), got {x}",
                    self.name,
                    bound(min),
                    bound(max)
                ));
            }
        }
        Ok(())
    }
}

/// A unit with its SI base-unit exponents (`kg, m, s, A, K, mol, cd, rad`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Name, e.g. `N.m`.
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub exponents: [i32; 8],
}

/// Names of the exponents of [`Unit::exponents`], in the XSD's attribute order.
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// The `DefaultExperiment` of a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// Start time \[s\].
    pub start: f64,
    /// Stop time \[s\].
    pub stop: f64,
    /// Step size \[s\] (fmpy's output interval).
    pub step: f64,
}

/// Everything static about a model: names, variables, units, documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: String,
    /// `modelIdentifier` (the shared library's name).
    pub model_identifier: String,
    /// One-line description.
    pub description: String,
    /// The variables, value reference = index. Index 0 must be `time`.
    pub variables: Vec<Variable>,
    /// Every unit a variable uses.
    pub units: Vec<Unit>,
    /// Default experiment.
    pub default_experiment: DefaultExperiment,
    /// Value references of the continuous states, in state order.
    pub states: Vec<u32>,
    /// Documentation HTML fragment for the equations section (`documentation/index.html`).
    pub equations_html: String,
    /// Documentation HTML fragment on usage.
    pub usage_html: String,
    /// What the GUID covers besides the XML: the model's description as read from its
    /// resources, canonically serialised (for faultpid's FMUs the robot, `resources/robot.json`;
    /// it holds masses and inertias the XML does not show). Empty when there is none.
    pub fingerprint: String,
}

impl ModelInfo {
    /// Value reference of a variable by name.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }

    /// Value references of the state derivatives, in state order.
    pub fn derivatives(&self) -> Vec<u32> {
        self.states
            .iter()
            .map(|s| {
                self.variables
                    .iter()
                    .position(|v| v.derivative_of == Some(*s))
                    .expect("every state has a derivative variable") as u32
            })
            .collect()
    }

    /// Check the values of all Integer variables (`values` indexed by value reference), e.g.
    /// before the model is configured from them. The error names the first offending variable.
    pub fn check_integer_values(&self, values: &[f64]) -> Result<(), String> {
        for (v, &x) in self.variables.iter().zip(values) {
            if v.is_integer() {
                v.check_value(x)?;
            }
        }
        Ok(())
    }

    /// Check the type rules the layer relies on: Integer variables are `fixed` parameters or
    /// locals without unit (never states, derivatives, inputs, outputs or time), with a start
    /// value inside their bounds; states and derivatives are Real. Describes the first violation.
    pub fn check_types(&self) -> Result<(), String> {
        for (vr, v) in self.variables.iter().enumerate() {
            if !v.is_integer() {
                continue;
            }
            let vr = vr as u32;
            if v.variability != Variability::Fixed
                || !matches!(v.causality, Causality::Parameter | Causality::Local)
            {
                return Err(format!(
                    "Integer variable `{}` must be a fixed parameter (or local)",
                    v.name
                ));
            }
            if v.unit.is_some() || v.derivative_of.is_some() || self.states.contains(&vr) {
                return Err(format!(
                    "Integer variable `{}` cannot have a unit, be a state or a derivative",
                    v.name
                ));
            }
            if let Some(s) = v.start {
                v.check_value(s)?;
            }
        }
        for vr in self.states.iter().chain(&self.derivatives()) {
            if self.variables[*vr as usize].is_integer() {
                return Err(format!(
                    "state/derivative `{}` must be Real",
                    self.variables[*vr as usize].name
                ));
            }
        }
        Ok(())
    }

    /// The start values of all variables (NaN where there is none).
    pub fn start_values(&self) -> Vec<f64> {
        self.variables
            .iter()
            .map(|v| v.start.unwrap_or(f64::NAN))
            .collect()
    }
}

/// A model core: variables and equations. Both FMI interfaces come from this one description.
///
/// The variable table is a property of the *instance*, not of the type (as in the Reference
/// FMUs, sizes are known at run time): at `fmi2Instantiate` the layer calls [`Model::setup`] with
/// the FMU's resource directory, and everything else — [`Model::info`], [`Model::configure`],
/// [`Model::cs_memory_len`] — derives from the [`Model::Setup`] it returns. The XML generator
/// (`describe --resources DIR`) goes the same way, so binary and XML cannot disagree.
///
/// All values live in one array indexed by value reference; the model reads parameters, inputs
/// and states from it and writes the calculated variables (outputs, derivatives) into it.
/// Integer variables ([`VariableType::Integer`]) are in the same array as exact `f64`s; the
/// layer has checked them against their min/max before [`Model::configure`] sees them.
pub trait Model: Sized + Send + 'static {
    /// What the model read from its resources (e.g. the robot): fixes the variable table.
    type Setup: Clone + Send + 'static;

    /// Read the model's description from `resources` (its compiled default when there is no
    /// resource directory). A missing or corrupt file is an error naming it; `fmi2Instantiate`
    /// then logs it and returns NULL.
    fn setup(resources: &Resources) -> Result<Self::Setup, String>;

    /// The variable table and metadata of this setup, with its default start values (called
    /// once per instantiation and by the XML generator).
    fn info(setup: &Self::Setup) -> ModelInfo;

    /// Files the model's resource directory must hold for this setup, `(name, content)`, written
    /// by the generator into `resources/` (e.g. the canonical `robot.json`); [`Model::setup`] of
    /// a directory holding them gives this setup back.
    fn resource_files(setup: &Self::Setup) -> Vec<(String, String)>;

    /// Build the model from the parameter values in `values` (indexed by value reference),
    /// checking them; the error names the offending parameter.
    fn configure(setup: &Self::Setup, values: &[f64]) -> Result<Self, String>;

    /// Set the states that initialization computes from parameters (e.g. `q := q0`).
    fn initialize(&self, values: &mut [f64]);

    /// Compute every calculated variable (outputs, derivatives) from parameters, inputs and
    /// states. Generic so the layer can evaluate it with dual numbers.
    fn calculate<D: Scalar>(&self, values: &mut [D]);

    /// Number of `f64` slots of the co-simulation solver memory (part of the FMU state).
    fn cs_memory_len(setup: &Self::Setup) -> usize;

    /// Reset the co-simulation solver memory at the end of initialization.
    fn cs_reset(&self, memory: &mut [f64]);

    /// The first time after `time` at which the model's outputs jump (a time event for model
    /// exchange, reported by `fmi2NewDiscreteStates`); `None`, the default, for models without
    /// time events. Outputs that depend on time read it from `values[0]` in [`Model::calculate`].
    fn next_event_time(&self, _time: f64) -> Option<f64> {
        None
    }

    /// Advance the continuous states in `values` from `time` by `step` with the inputs held,
    /// updating the solver memory. Calculated variables are recomputed by the layer afterwards.
    fn cs_step(
        &self,
        memory: &mut [f64],
        values: &mut [f64],
        time: f64,
        step: f64,
    ) -> Result<(), String>;
}

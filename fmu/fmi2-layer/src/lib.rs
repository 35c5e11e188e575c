//! # fmi2-layer
//!
//! A thin FMI 2.0 layer shared by faultpid's FMUs, after the architecture of the Reference FMUs:
//! the layer owns everything FMI-specific — the 44 exported functions ([`export_fmi2!`]), the
//! call-sequence state machine ([`mode`]), argument validation and logging ([`ffi`],
//! [`logger`]), FMU state snapshots and their byte format ([`state`]), exact directional
//! derivatives by dual numbers, the model description and GUID ([`xml`], [`structure`]), the
//! shipped start values ([`defaults`]) and documentation ([`docs`], [`describe`]). A model core
//! only implements [`model::Model`]: its variable table and its equations, from which both model
//! exchange and co-simulation are served. No global state: everything hangs off the instance.
//!
//! The variable table is an instance property (as in the Reference FMUs, sizes are known at run
//! time): at `fmi2Instantiate` the layer hands the model its [`Resources`] (the directory of
//! `fmuResourceLocation`), [`model::Model::setup`] reads the model's description from it (for
//! faultpid's FMUs the robot, `resources/robot.json`), and the table, the parameters' meaning and
//! the solver memory follow from that setup. A missing or corrupt description fails
//! instantiation with a logged message; the GUID covers it ([`model::ModelInfo::fingerprint`]).
//!
//! Variables are Real or Integer ([`model::VariableType`]; Integers are `fixed` parameters, e.g.
//! a structural choice): both live in the instance's one `f64` value array, so FMU state and its
//! serialization need nothing type-specific. `fmi2Get/SetReal` and `fmi2Get/SetInteger` accept
//! only their own type (an error names the variable otherwise); Integers are checked against
//! their min/max at set time, take no part in directional derivatives or the continuous-time
//! structure, and are written as `<Integer>` elements. Boolean and String are not supported.

// The FMI names (fmi2OK, componentEnvironment, ...) are kept exactly as the standard spells them.
#![allow(non_upper_case_globals, non_snake_case)]

pub mod defaults;
pub mod describe;
pub mod docs;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod mode;
pub mod model;
pub mod resources;
pub mod state;
pub mod structure;
pub mod types;
pub mod units;
pub mod xml;

pub use model::{
    Causality, DefaultExperiment, Initial, Model, ModelInfo, Scalar, Unit, Variability, Variable,
    VariableType,
};
pub use resources::Resources;

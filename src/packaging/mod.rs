//! Packaging: FMU archives for a robot and a case, and the tuned bundle of a synthesis.
//!
//! The FMU binaries never change here: an FMU's text files are rendered by its crate's
//! `describe` binary from the model's own variable table ([`describe`]), so start values, GUID
//! and the defaults the `.so` loads cannot drift apart. On top of that:
//!
//! | module | job |
//! |---|---|
//! | [`archive`] | read and write zip archives reproducibly |
//! | [`model_description`] | the GUID, model identifier and variable names of a `modelDescription.xml` |
//! | [`describe`] | the FMU crates, running their describe binaries |
//! | [`embedded`] | the FMU binaries built into `faultpid` (by `build.rs`): no source tree or cargo at run time |
//! | [`parameters`] | a case's parameters as the FMUs name them |
//! | [`package`] | `fmu build`: `.fmu` archives for a robot and case |
//! | [`tuning`] | what a synthesis result (`result.json`) gives the packaging |
//! | [`retarget`] | new defaults (gains, case, robot) for a packaged FMU, new GUID, same `.so` |
//! | [`ssp`] | the SSP 1.0 system structure and parameter sets |
//! | [`coupling`] | the table the faults FMU plays, for the coupling the gains were tuned for |
//! | [`bundle`] | the self-contained bundle of `synthesize --fmu-out` |
//!
//! Errors are `anyhow` chains that name the file, the entry or field, and the problem: this is
//! the layer the command line reports from directly.

pub mod archive;
pub mod bundle;
pub mod coupling;
pub mod describe;
pub mod embedded;
pub mod model_description;
pub mod package;
pub mod parameters;
pub mod retarget;
pub mod ssp;
pub mod tuning;

//! `faultpid fmu build`: package `faultpid_plant.fmu`, `faultpid_pid.fmu` and
//! `faultpid_faults.fmu` ([`faultpid::packaging::package`]);
//! `faultpid fmu reference`: the Rust simulations the FMUs are checked against.
//!
//! The FMU binaries are built into this executable ([`faultpid::packaging::embedded`]): for each
//! FMU its `describe` binary generates `modelDescription.xml`, `resources/robot.json`,
//! `resources/defaults.txt` and `documentation/index.html` from the model's own variable table,
//! and those files are zipped with the cdylib as `binaries/linux64/<modelIdentifier>.so` (no
//! `lib` prefix). No source tree or cargo is needed. Each `.fmu` is written atomically.
//!
//! `--config F` packages the FMUs for the configured robot: its description goes to
//! `resources/robot.json` of both FMUs (the one `.so` per FMU reads it at `fmi2Instantiate` and
//! sizes its variables to it), the case's start values (fault channels, initial state, internal
//! step `h = τ`, set-point and gains) to `resources/defaults.txt` and the XML; the GUID covers
//! both. Without `--config`, the paper's robot and default case. `--faults F.csv` gives the
//! faults FMU a table to play (checked here: a bad table fails the build, naming line and
//! column).

use super::fmu_reference::{self, ReferenceArgs};
use super::fmu_score::{self, ScoreArgs};
use super::fmu_tune::{self, TuneArgs};
use anyhow::Result;
use clap::{Args, Subcommand};
use faultpid::packaging::package::{Packaging, build_into};
use std::path::PathBuf;

/// Arguments of `faultpid fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    #[command(subcommand)]
    command: FmuCommand,
}

#[derive(Debug, Subcommand)]
enum FmuCommand {
    /// Package the three FMUs (plant, PID, faults) into DIR.
    Build(BuildArgs),
    /// Simulate with the core library what an FMU experiment should produce (CSV).
    Reference(ReferenceArgs),
    /// Write the gains of a synthesis result (result.json) into a PID FMU: start values, the
    /// binary's defaults and a new GUID, atomically.
    Tune(TuneArgs),
    /// Score a run (co-simulation CSV or trajectory CSV): J_μ, final error, settling, peak torque.
    Score(ScoreArgs),
}

/// Arguments of `faultpid fmu build`.
#[derive(Debug, Args)]
pub struct BuildArgs {
    /// Output directory for the .fmu files (created if needed).
    #[arg(long, value_name = "DIR", default_value = "out/fmu")]
    out: PathBuf,
    /// Package the FMUs for this configuration's robot and case (default: the paper's).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// A fault table (CSV: `time, phi_p[j], phi_v[j], phi_a[j]`, fmpy's input-file format) for
    /// the faults FMU to play, held from sample to sample (default: none, zeros).
    #[arg(long, value_name = "CSV")]
    faults: Option<PathBuf>,
}

/// Run `faultpid fmu …`.
pub fn run(args: FmuArgs) -> Result<()> {
    match args.command {
        FmuCommand::Build(a) => build(a),
        FmuCommand::Reference(a) => fmu_reference::run(a),
        FmuCommand::Tune(a) => fmu_tune::run(a),
        FmuCommand::Score(a) => fmu_score::run(a),
    }
}

fn build(args: BuildArgs) -> Result<()> {
    let (mut packaging, dof) = match &args.config {
        None => (
            Packaging::default(),
            faultpid::config::Config::default().dof(),
        ),
        Some(path) => {
            let config = faultpid::config::Config::from_file(path)?;
            (
                Packaging::of(&config, &path.display().to_string()),
                config.dof(),
            )
        }
    };
    if let Some(table) = &args.faults {
        packaging = packaging.with_faults_table(table, dof)?;
    }
    for (path, guid) in build_into(&args.out, &packaging)? {
        println!("wrote {} (GUID {guid})", path.display());
    }
    Ok(())
}

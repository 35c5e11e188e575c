//! `faultpid fmu tune --gains RESULT.json FMU`: the synthesised gains k* written into a PID FMU
//! (start values, the defaults its binary loads, a new GUID; the `.so` unchanged), atomically.
//! The work is [`faultpid::packaging`]'s; this is the command line over it.

use anyhow::{Context, Result};
use clap::Args;
use faultpid::output::write_atomically;
use faultpid::packaging::bundle::tune_pid;
use faultpid::packaging::tuning::Tuning;
use std::path::PathBuf;

/// Arguments of `faultpid fmu tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The synthesis result (`result.json` of `faultpid synthesize`) whose `gains` to write.
    #[arg(long, value_name = "RESULT.json")]
    gains: PathBuf,
    /// The PID FMU to tune (`faultpid_pid.fmu`; untuned or tuned before).
    #[arg(value_name = "FMU")]
    fmu: PathBuf,
    /// Where to write the tuned FMU (default: replace FMU in place, atomically).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

/// Run `faultpid fmu tune`.
pub fn run(args: TuneArgs) -> Result<()> {
    let tuning = Tuning::read(&args.gains)?;
    let origin = args.fmu.display().to_string();
    let source = std::fs::read(&args.fmu).with_context(|| format!("cannot read {origin}"))?;
    let tuned = tune_pid(&source, &origin, &tuning)?;
    let target = args.out.as_ref().unwrap_or(&args.fmu);
    write_atomically(target, &tuned.bytes)
        .with_context(|| format!("cannot write {}", target.display()))?;
    warn_if_not_attained(&tuning);
    println!(
        "wrote {} (GUID {}, was {}): KP = {:?}, KD = {:?}, KI = {:?} from {} (status {})",
        target.display(),
        tuned.guid,
        tuned.untuned_guid,
        tuning.gains[0],
        tuning.gains[1],
        tuning.gains[2],
        tuning.origin,
        tuning.status
    );
    Ok(())
}

/// Warn when the gains come from a synthesis that attained no bound.
pub fn warn_if_not_attained(tuning: &Tuning) {
    if tuning.bound_not_attained() {
        eprintln!(
            "warning: these gains come from a synthesis whose bound was not attained (no finite μ_min; \
             gains on the box); the FMU records status `bound_not_attained` in resources/tuning.json"
        );
    }
}

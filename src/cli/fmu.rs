//! `faultpid fmu build`: build the FMU crates and package `faultpid_plant.fmu` and
//! `faultpid_pid.fmu`; `faultpid fmu reference`: the Rust simulations the FMUs are checked against.
//!
//! Building drives `cargo build --release --locked -p faultpid-plant -p faultpid-pid` in the
//! workspace this binary was built from (or `--workspace`), then for each FMU runs its `describe`
//! binary (which generates `modelDescription.xml`, `resources/robot.json`,
//! `resources/defaults.txt` and `documentation/index.html` from the model's own variable table)
//! and zips those files with the cdylib, renamed to `binaries/linux64/<modelIdentifier>.so` (no
//! `lib` prefix). Each `.fmu` is written atomically.
//!
//! `--config F` packages the FMUs for the configured robot: its description goes to
//! `resources/robot.json` of both FMUs (the one `.so` per FMU reads it at `fmi2Instantiate` and
//! sizes its variables to it), the case's start values (fault channels, initial state, internal
//! step `h = τ`, set-point and gains) to `resources/defaults.txt` and the XML; the GUID covers
//! both. Without `--config`, the paper's robot and default case.

use super::fmu_reference::{self, ReferenceArgs};
use super::fmu_score::{self, ScoreArgs};
use super::fmu_tune::{self, TuneArgs};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use faultpid::output::write_atomically;
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Arguments of `faultpid fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    #[command(subcommand)]
    command: FmuCommand,
}

#[derive(Debug, Subcommand)]
enum FmuCommand {
    /// Build and package both FMUs (plant and PID) into DIR.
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
    /// Workspace root holding fmu/ (default: the one this binary was built from).
    #[arg(long, value_name = "DIR")]
    workspace: Option<PathBuf>,
    /// Package the FMUs for this configuration's robot and case (default: the paper's).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
}

/// The FMU packages of the workspace: (cargo package, describe binary, modelIdentifier).
pub(super) const FMUS: [(&str, &str, &str); 2] = [
    (
        "faultpid-plant",
        "faultpid_plant-describe",
        "faultpid_plant",
    ),
    ("faultpid-pid", "faultpid_pid-describe", "faultpid_pid"),
];

/// Run `faultpid fmu …`.
pub fn run(args: FmuArgs) -> Result<()> {
    match args.command {
        FmuCommand::Build(a) => build(a),
        FmuCommand::Reference(a) => fmu_reference::run(a),
        FmuCommand::Tune(a) => fmu_tune::run(a),
        FmuCommand::Score(a) => fmu_score::run(a),
    }
}

/// What cargo built for one package.
#[derive(Debug, Default)]
pub(super) struct Artifacts {
    /// The cdylib (`lib<id>.so`).
    pub(super) cdylib: Option<PathBuf>,
    /// The `<id>-describe` binary.
    pub(super) describe: Option<PathBuf>,
}

/// Build the FMU crates of `workspace` with cargo; what was built, in the order of [`FMUS`].
pub(super) fn cargo_build(workspace: &Path) -> Result<Vec<Artifacts>> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.arg("build")
        .arg("--release")
        .arg("--locked")
        .arg("--message-format=json-render-diagnostics")
        .arg("--manifest-path")
        .arg(workspace.join("Cargo.toml"));
    for (package, _, _) in FMUS {
        cmd.arg("-p").arg(package);
    }
    eprintln!(
        "faultpid fmu build: cargo build --release -p {}",
        FMUS.map(|f| f.0).join(" -p ")
    );
    let output = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("cannot run {}", cargo.to_string_lossy()))?;
    if !output.status.success() {
        bail!("cargo build of the FMU crates failed ({})", output.status);
    }
    let mut found: Vec<Artifacts> = FMUS.iter().map(|_| Artifacts::default()).collect();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if msg["reason"] != "compiler-artifact" {
            continue;
        }
        let name = msg["target"]["name"].as_str().unwrap_or_default();
        let kinds: Vec<&str> = msg["target"]["kind"]
            .as_array()
            .map(|a| a.iter().filter_map(|k| k.as_str()).collect())
            .unwrap_or_default();
        for (i, (_, describe, id)) in FMUS.iter().enumerate() {
            if name == *id && kinds.contains(&"cdylib") {
                found[i].cdylib = msg["filenames"]
                    .as_array()
                    .and_then(|f| {
                        f.iter()
                            .filter_map(|p| p.as_str())
                            .find(|p| p.ends_with(".so"))
                    })
                    .map(PathBuf::from);
            }
            if name == *describe && kinds.contains(&"bin") {
                found[i].describe = msg["executable"].as_str().map(PathBuf::from);
            }
        }
    }
    Ok(found)
}

/// Zip the files of `dir` (relative paths, forward slashes, sorted, fixed time stamps).
pub(super) fn zip_dir(dir: &Path, files: &[String]) -> Result<Vec<u8>> {
    let mut entries = Vec::with_capacity(files.len());
    for rel in files {
        let bytes = std::fs::read(dir.join(rel)).with_context(|| format!("cannot read {rel}"))?;
        entries.push((rel.clone(), bytes));
    }
    zip_entries(&entries)
}

/// Zip `(relative path, bytes)` entries in the given order (deflate, fixed time stamps; `.so`
/// files executable), so identical inputs give identical archives.
pub(super) fn zip_entries(entries: &[(String, Vec<u8>)]) -> Result<Vec<u8>> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    for (rel, bytes) in entries {
        let mode = if rel.ends_with(".so") { 0o755 } else { 0o644 };
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(mode)
            .last_modified_time(zip::DateTime::default());
        zip.start_file(rel.as_str(), options)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish()?.into_inner())
}

/// Run an FMU's describe binary: it renders modelDescription.xml, documentation/index.html,
/// resources/robot.json and resources/defaults.txt into `out` (for the robot description in
/// `resources`, a directory holding `robot.json`, else the paper's robot; start values from the
/// model's defaults, then each `--defaults` file in order) and prints the GUID, which is
/// returned.
pub(super) fn run_describe(
    describe: &Path,
    out: &Path,
    resources: Option<&Path>,
    defaults: &[&Path],
) -> Result<String> {
    let mut cmd = Command::new(describe);
    cmd.arg("--out").arg(out);
    if let Some(r) = resources {
        cmd.arg("--resources").arg(r);
    }
    for d in defaults {
        cmd.arg("--defaults").arg(d);
    }
    let output = cmd
        .output()
        .with_context(|| format!("cannot run {}", describe.display()))?;
    if !output.status.success() {
        bail!(
            "{} failed: {}",
            describe.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    String::from_utf8_lossy(&output.stdout)
        .split_whitespace()
        .nth(1)
        .map(str::to_string)
        .ok_or_else(|| anyhow!("{} printed no GUID", describe.display()))
}

/// What `fmu build` packages for: the robot description (`robot.json`) and the start values of
/// each FMU (`name = value` lines, by modelIdentifier); `None` for the paper's defaults.
#[derive(Debug, Clone)]
pub(super) struct Packaging {
    /// `resources/robot.json` of both FMUs.
    pub(super) robot_json: String,
    /// The plant's start values.
    pub(super) plant_defaults: String,
    /// The PID's start values.
    pub(super) pid_defaults: String,
}

impl Packaging {
    /// The packaging of a configuration: its robot and its case's start values (the parameters
    /// an SSP parameter set of the case would carry, see [`fmu_tune::case_parameters`]).
    pub(super) fn of(config: &faultpid::config::Config, origin: &str) -> Packaging {
        let c = &config.controller;
        let gains = [c.kp.to_vec(), c.kd.to_vec(), c.ki.to_vec()];
        let parameters = fmu_tune::case_parameters(config, &gains);
        let text = |prefix: &str| {
            let mut out = format!("# start values of {origin}\n");
            for (name, value) in &parameters {
                if let Some(var) = name.strip_prefix(prefix) {
                    out.push_str(&format!("{var} = {value}\n"));
                }
            }
            out
        };
        Packaging {
            robot_json: fmu_tune::robot_json(config),
            plant_defaults: text("plant."),
            pid_defaults: text("pid."),
        }
    }
}

fn package(
    describe: &Path,
    cdylib: &Path,
    id: &str,
    out_dir: &Path,
    packaging: Option<&Packaging>,
) -> Result<(PathBuf, String)> {
    let staging = tempfile::tempdir()?;
    let inputs = tempfile::tempdir()?;
    let guid = match packaging {
        None => run_describe(describe, staging.path(), None, &[])?,
        Some(p) => {
            std::fs::write(inputs.path().join("robot.json"), &p.robot_json)?;
            let defaults = inputs.path().join("defaults.txt");
            let text = if id == "faultpid_plant" {
                &p.plant_defaults
            } else {
                &p.pid_defaults
            };
            std::fs::write(&defaults, text)?;
            run_describe(describe, staging.path(), Some(inputs.path()), &[&defaults])?
        }
    };
    let binary = format!("binaries/linux64/{id}.so");
    std::fs::create_dir_all(staging.path().join("binaries/linux64"))?;
    std::fs::copy(cdylib, staging.path().join(&binary))
        .with_context(|| format!("cannot copy {}", cdylib.display()))?;
    let mut files = vec![
        "modelDescription.xml".to_string(),
        binary,
        "documentation/index.html".to_string(),
        "resources/defaults.txt".to_string(),
        "resources/robot.json".to_string(),
    ];
    files.sort();
    let bytes = zip_dir(staging.path(), &files)?;
    let target = out_dir.join(format!("{id}.fmu"));
    write_atomically(&target, &bytes)
        .with_context(|| format!("cannot write {}", target.display()))?;
    Ok((target, guid))
}

/// The workspace this binary was built from (holds `fmu/`).
pub(super) fn default_workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn build(args: BuildArgs) -> Result<()> {
    let workspace = args.workspace.unwrap_or_else(default_workspace);
    let packaging = match &args.config {
        None => None,
        Some(path) => {
            let config = faultpid::config::Config::from_file(path)?;
            Some(Packaging::of(&config, &path.display().to_string()))
        }
    };
    for (path, guid) in build_into(&workspace, &args.out, packaging.as_ref())? {
        println!("wrote {} (GUID {guid})", path.display());
    }
    Ok(())
}

/// Build and package both FMUs of `workspace` into `out` (for `packaging`, else the paper's
/// robot and case); the paths written and their GUIDs.
pub(super) fn build_into(
    workspace: &Path,
    out: &Path,
    packaging: Option<&Packaging>,
) -> Result<Vec<(PathBuf, String)>> {
    if !workspace.join("fmu").is_dir() {
        bail!(
            "{} is not the faultpid workspace (no fmu/ directory); pass --workspace",
            workspace.display()
        );
    }
    let artifacts = cargo_build(workspace)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut written = Vec::new();
    // Each .fmu is written atomically; the error says which one failed.
    for ((package_name, _, id), a) in FMUS.iter().zip(&artifacts) {
        let cdylib = a
            .cdylib
            .as_ref()
            .ok_or_else(|| anyhow!("cargo reported no cdylib for {package_name}"))?;
        let describe = a
            .describe
            .as_ref()
            .ok_or_else(|| anyhow!("cargo reported no describe binary for {package_name}"))?;
        written.push(
            package(describe, cdylib, id, out, packaging)
                .with_context(|| format!("packaging {id}.fmu"))?,
        );
    }
    Ok(written)
}

//! The FMU crates of the workspace and their `describe` binaries: building them with cargo, and
//! rendering an FMU's text files (`modelDescription.xml`, `documentation/index.html`,
//! `resources/robot.json`, `resources/defaults.txt`) from the model's own variable table.
//!
//! Every FMU crate has one `describe` binary built from the same model core as its `.so`, so the
//! XML and the defaults the binary loads at `fmi2Instantiate` cannot drift apart: the packaging
//! never writes an FMU's XML itself.

use anyhow::{Context, Result, anyhow, bail};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One FMU crate of the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FmuCrate {
    /// The cargo package.
    pub package: &'static str,
    /// Its describe binary.
    pub describe: &'static str,
    /// The FMU's `modelIdentifier` (and the `.so`'s name inside the archive).
    pub id: &'static str,
    /// What it is, in messages (`PID`, `plant`, `faults`).
    pub label: &'static str,
}

/// The robot plant FMU.
pub const PLANT: FmuCrate = FmuCrate {
    package: "faultpid-plant",
    describe: "faultpid_plant-describe",
    id: "faultpid_plant",
    label: "plant",
};

/// The fault-aware PID FMU.
pub const PID: FmuCrate = FmuCrate {
    package: "faultpid-pid",
    describe: "faultpid_pid-describe",
    id: "faultpid_pid",
    label: "PID",
};

/// The fault-injection FMU.
pub const FAULTS: FmuCrate = FmuCrate {
    package: "faultpid-faults",
    describe: "faultpid_faults-describe",
    id: "faultpid_faults",
    label: "faults",
};

/// Every FMU crate, in packaging order.
pub const FMUS: [FmuCrate; 3] = [PLANT, PID, FAULTS];

/// What cargo built for one FMU crate.
#[derive(Debug, Default)]
pub struct Artifacts {
    /// The cdylib (`lib<id>.so`).
    pub cdylib: Option<PathBuf>,
    /// The `<id>-describe` binary.
    pub describe: Option<PathBuf>,
}

/// The workspace this binary was built from (the one holding `fmu/`).
pub fn default_workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Build the FMU crates of `workspace` with cargo (release, locked); what was built, in the order
/// of [`FMUS`].
pub fn cargo_build(workspace: &Path) -> Result<Vec<Artifacts>> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.arg("build")
        .arg("--release")
        .arg("--locked")
        .arg("--message-format=json-render-diagnostics")
        .arg("--manifest-path")
        .arg(workspace.join("Cargo.toml"));
    for fmu in FMUS {
        cmd.arg("-p").arg(fmu.package);
    }
    eprintln!(
        "faultpid fmu build: cargo build --release -p {}",
        FMUS.map(|f| f.package).join(" -p ")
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
        for (slot, fmu) in found.iter_mut().zip(FMUS) {
            if name == fmu.id && kinds.contains(&"cdylib") {
                slot.cdylib = msg["filenames"]
                    .as_array()
                    .and_then(|f| {
                        f.iter()
                            .filter_map(|p| p.as_str())
                            .find(|p| p.ends_with(".so"))
                    })
                    .map(PathBuf::from);
            }
            if name == fmu.describe && kinds.contains(&"bin") {
                slot.describe = msg["executable"].as_str().map(PathBuf::from);
            }
        }
    }
    Ok(found)
}

/// The describe binary of `fmu`: next to this executable (where `cargo build --release
/// --workspace` and `faultpid fmu build` put it), else built with cargo in the workspace.
pub fn describe_binary(fmu: FmuCrate) -> Result<PathBuf> {
    let exe = std::env::current_exe().context("cannot locate the faultpid executable")?;
    let beside = exe.with_file_name(fmu.describe);
    if beside.is_file() {
        return Ok(beside);
    }
    let workspace = default_workspace();
    if !workspace.join("fmu").is_dir() {
        bail!(
            "{} is not next to {} and the workspace {} is gone: run `cargo build --release --workspace`",
            fmu.describe,
            exe.display(),
            workspace.display()
        );
    }
    let artifacts = cargo_build(&workspace)?;
    let index = FMUS.iter().position(|f| *f == fmu).expect("a known FMU");
    artifacts[index]
        .describe
        .clone()
        .ok_or_else(|| anyhow!("cargo reported no {} binary", fmu.describe))
}

/// Run a describe binary: it renders `modelDescription.xml`, `documentation/index.html`,
/// `resources/robot.json` and `resources/defaults.txt` into `out` — for the robot description
/// in `resources` (a directory holding `robot.json`; else the paper's robot), with the start
/// values of the model's defaults and then of each `defaults` file in order — and prints the
/// GUID, which is returned.
pub fn run_describe(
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

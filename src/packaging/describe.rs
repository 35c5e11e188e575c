//! The FMU crates and their `describe` binaries: rendering an FMU's text files
//! (`modelDescription.xml`, `documentation/index.html`, `resources/robot.json`,
//! `resources/defaults.txt`) from the model's own variable table.
//!
//! Every FMU crate has one `describe` binary built from the same model core as its `.so`, so the
//! XML and the defaults the binary loads at `fmi2Instantiate` cannot drift apart: the packaging
//! never writes an FMU's XML itself. Both binaries of each crate are built into `faultpid`
//! ([`super::embedded`]).

use anyhow::{Result, anyhow, bail};
use std::path::Path;
use std::process::Command;

/// One FMU crate of the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FmuCrate {
    /// Its describe binary.
    pub describe: &'static str,
    /// The FMU's `modelIdentifier` (and the `.so`'s name inside the archive).
    pub id: &'static str,
    /// What it is, in messages (`PID`, `plant`, `faults`).
    pub label: &'static str,
}

/// The robot plant FMU.
pub const PLANT: FmuCrate = FmuCrate {
    describe: "faultpid_plant-describe",
    id: "faultpid_plant",
    label: "plant",
};

/// The fault-aware PID FMU.
pub const PID: FmuCrate = FmuCrate {
    describe: "faultpid_pid-describe",
    id: "faultpid_pid",
    label: "PID",
};

/// The fault-injection FMU.
pub const FAULTS: FmuCrate = FmuCrate {
    describe: "faultpid_faults-describe",
    id: "faultpid_faults",
    label: "faults",
};

/// Every FMU crate, in packaging order.
pub const FMUS: [FmuCrate; 3] = [PLANT, PID, FAULTS];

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
    let output = cmd.output().map_err(|e| {
        let hint = if e.kind() == std::io::ErrorKind::PermissionDenied {
            " (the describe binaries run from $TMPDIR: is it mounted noexec? point TMPDIR elsewhere)"
        } else {
            ""
        };
        anyhow!("cannot run {}: {e}{hint}", describe.display())
    })?;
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

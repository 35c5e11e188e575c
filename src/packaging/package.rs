//! `fmu build`: package the FMU binaries built into this `faultpid` ([`super::embedded`]) as
//! `.fmu` archives — the files the describe binary renders and the cdylib, named
//! `binaries/linux64/<modelIdentifier>.so` — optionally for a configured robot and case (its
//! `robot.json` in every FMU, its start values in each) and with a fault table for the faults
//! FMU to play. Neither cargo nor the source tree is needed.

use super::archive::zip_dir;
use super::describe::{FAULTS, FMUS, FmuCrate, PID, PLANT, run_describe};
use super::embedded::{Toolkit, embedded};
use super::parameters::{Component, case_parameters, defaults_text, robot_json};
use crate::config::Config;
use crate::faults::FaultTable;
use crate::output::write_atomically;
use anyhow::{Context, Result, anyhow};
use std::path::{Path, PathBuf};

/// What the FMUs are packaged for: a robot description, the start values of each FMU, and the
/// table the faults FMU plays.
#[derive(Debug, Clone, Default)]
pub struct Packaging {
    /// `resources/robot.json` of every FMU (`None`: the paper's robot).
    pub robot_json: Option<String>,
    /// The plant's start values (`name = value` lines).
    pub plant_defaults: String,
    /// The PID's start values.
    pub pid_defaults: String,
    /// The faults FMU's `resources/faults.csv` (`None`: it carries no table and plays zeros
    /// until its scenario parameters are set).
    pub faults_table: Option<String>,
}

impl Packaging {
    /// The packaging of a configuration: its robot and its case's start values, with the gains
    /// `gains` (`[KP, KD, KI]`); `origin` is written as the defaults' comment.
    pub fn with_gains(config: &Config, gains: &[Vec<f64>], origin: &str) -> Packaging {
        let parameters = case_parameters(config, gains);
        Packaging {
            robot_json: Some(robot_json(config)),
            plant_defaults: defaults_text(&parameters, Component::Plant, origin),
            pid_defaults: defaults_text(&parameters, Component::Pid, origin),
            faults_table: None,
        }
    }

    /// The packaging of a configuration with its own gains (`[controller]`).
    pub fn of(config: &Config, origin: &str) -> Packaging {
        let c = &config.controller;
        Self::with_gains(
            config,
            &[c.kp.to_vec(), c.kd.to_vec(), c.ki.to_vec()],
            origin,
        )
    }

    /// Add the fault table of the CSV file `path` for the faults FMU, checked here (columns
    /// `time, phi_…` of a robot of `dof` joints, times finite and non-decreasing, values
    /// finite) so that a bad table fails the packaging, naming the file, line and column.
    pub fn with_faults_table(mut self, path: &Path, dof: usize) -> Result<Packaging> {
        let table = FaultTable::read(path, dof).map_err(|e| anyhow!("--faults: {e}"))?;
        let mut csv = Vec::new();
        table.write_csv(&mut csv)?;
        self.faults_table = Some(String::from_utf8(csv)?);
        // The faults FMU sizes its outputs by the robot: it needs one beside the table.
        self.robot_json
            .get_or_insert_with(|| robot_json(&Config::default()));
        Ok(self)
    }

    /// The start values of `fmu` (none for the faults FMU: its defaults follow its table).
    fn defaults_for(&self, fmu: FmuCrate) -> &str {
        match fmu.id {
            id if id == PLANT.id => &self.plant_defaults,
            id if id == PID.id => &self.pid_defaults,
            _ => "",
        }
    }

    /// The resource files `fmu` is rendered from.
    fn resources_for(&self, fmu: FmuCrate) -> Vec<(&'static str, &str)> {
        let mut files = Vec::new();
        if let Some(robot) = &self.robot_json {
            files.push(("robot.json", robot.as_str()));
        }
        if let (true, Some(table)) = (fmu == FAULTS, &self.faults_table) {
            files.push(("faults.csv", table.as_str()));
        }
        files
    }
}

/// Every file under `dir`, as sorted relative paths with forward slashes.
pub fn files_under(dir: &Path) -> Result<Vec<String>> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) -> Result<()> {
        for entry in
            std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                walk(root, &path, out)?;
            } else {
                let rel = path.strip_prefix(root).expect("under the root");
                out.push(
                    rel.components()
                        .map(|c| c.as_os_str().to_string_lossy().into_owned())
                        .collect::<Vec<_>>()
                        .join("/"),
                );
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

/// Package one FMU (its describe binary and cdylib) into `out_dir/<id>.fmu` (atomically); its
/// path and GUID.
fn package(
    describe: &Path,
    cdylib: &[u8],
    fmu: FmuCrate,
    out_dir: &Path,
    packaging: &Packaging,
) -> Result<(PathBuf, String)> {
    let staging = tempfile::tempdir()?;
    let inputs = tempfile::tempdir()?;
    let resources = packaging.resources_for(fmu);
    for (name, content) in &resources {
        std::fs::write(inputs.path().join(name), content)?;
    }
    let defaults = inputs.path().join("defaults.txt");
    std::fs::write(&defaults, packaging.defaults_for(fmu))?;
    let guid = run_describe(
        describe,
        staging.path(),
        (!resources.is_empty()).then_some(inputs.path()),
        &[&defaults],
    )?;
    let binary = staging
        .path()
        .join(format!("binaries/linux64/{}.so", fmu.id));
    std::fs::create_dir_all(binary.parent().expect("a nested path"))?;
    std::fs::write(&binary, cdylib)
        .with_context(|| format!("cannot write {}", binary.display()))?;
    let bytes = zip_dir(staging.path(), &files_under(staging.path())?)?;
    let target = out_dir.join(format!("{}.fmu", fmu.id));
    write_atomically(&target, &bytes)
        .with_context(|| format!("cannot write {}", target.display()))?;
    Ok((target, guid))
}

/// Package every FMU into `out` (for `packaging`; the default is the paper's robot and case);
/// the paths written and their GUIDs.
pub fn build_into(out: &Path, packaging: &Packaging) -> Result<Vec<(PathBuf, String)>> {
    let toolkit = Toolkit::unpack()?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut written = Vec::new();
    // Each .fmu is written atomically; the error says which one failed.
    for fmu in FMUS {
        written.push(
            package(
                &toolkit.describe(fmu),
                embedded(fmu)?.cdylib,
                fmu,
                out,
                packaging,
            )
            .with_context(|| format!("packaging {}.fmu", fmu.id))?,
        );
    }
    Ok(written)
}

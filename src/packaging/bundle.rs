//! The bundle of `synthesize --fmu-out DIR`: self-contained FMUs of the synthesised case and the
//! SSP that wires them.
//!
//! - `faultpid_plant.fmu` and `faultpid_pid.fmu` carry the case as their own defaults — k*, the
//!   set-point, the robot (`resources/robot.json`, constants), fault channels `Fp`, `Fv`, `Fa`,
//!   initial state, the internal step `h = τ` and the plant's integrator — each with a new GUID
//!   and its `.so` unchanged ([`super::retarget`]): loaded with no parameter applied, they are
//!   the synthesised loop.
//! - `faultpid_faults.fmu` carries φ* (`resources/faults.csv`) and plays it, held from sample to
//!   sample, by default (`table = 1`; `table = 0` is the nominal loop); for gains tuned for a
//!   Jacobi master, re-timed so that it reaches the loop where the game put it
//!   ([`super::coupling`]).
//! - `faultpid_loop.ssp`: `SystemStructure.ssd` wiring faults → plant ↔ PID, a parameter set per
//!   component (`resources/<component>.ssv`), the three FMUs and φ* under `resources/`. Run
//!   with no parameter and no input, it is the worst-case experiment.
//! - `faultpid_loop.ssv` (the same parameters at system level, `plant.X`/`pid.X`),
//!   `phi_star.csv` (the worst-case faults, an fmpy input file for the plant) and `tuning.json`
//!   (the PID's provenance record).
//!
//! Everything is built in memory first; each file is written atomically, the PID FMU last, and
//! nothing is written unless the synthesis succeeded.

use super::archive::{read_entries, text_entry, zip_entries};
use super::coupling::faults_fmu_table;
use super::describe::{FAULTS, FmuCrate, PID, PLANT};
use super::embedded::Toolkit;
use super::model_description::ModelDescription;
use super::package::{Packaging, build_into};
use super::parameters::{
    Component, Parameter, ParameterValue, case_parameters, defaults_text, robot_json,
};
use super::retarget::{RetargetedFmu, Target, retarget};
use super::ssp::{Sources, component_ssv, component_ssv_path, ssd_xml, system_ssv};
use super::tuning::Tuning;
use crate::output::write_atomically;
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// File name of the plant FMU.
pub const PLANT_FMU: &str = "faultpid_plant.fmu";
/// File name of the PID FMU.
pub const PID_FMU: &str = "faultpid_pid.fmu";
/// File name of the faults FMU.
pub const FAULTS_FMU: &str = "faultpid_faults.fmu";
/// File name of the system-level SSP parameter set.
pub const SSV: &str = "faultpid_loop.ssv";
/// File name of the SSP.
pub const SSP: &str = "faultpid_loop.ssp";

/// One untuned FMU the bundle starts from.
#[derive(Debug)]
struct Source {
    fmu: FmuCrate,
    bytes: Vec<u8>,
    origin: String,
}

/// Everything the bundle needs, gathered before the synthesis runs (so a bad set-up fails fast).
#[derive(Debug)]
pub struct BundlePlan {
    out: PathBuf,
    plant: Source,
    pid: Source,
    faults: Source,
    /// The describe binaries that render the FMUs' new defaults.
    toolkit: Toolkit,
}

/// What [`write_bundle`] wrote.
#[derive(Debug, Clone)]
pub struct Bundle {
    /// The files, in the order written.
    pub files: Vec<PathBuf>,
    /// The PID FMU (GUIDs and `tuning.json`).
    pub pid: RetargetedFmu,
    /// The plant FMU.
    pub plant: RetargetedFmu,
    /// The faults FMU.
    pub faults: RetargetedFmu,
    /// The SSP's path.
    pub ssp: PathBuf,
}

/// Find the untuned FMUs (`from`, else those already in `out`, else package the embedded ones
/// into a temporary directory) and unpack the describe binaries.
pub fn plan(out: &Path, from: Option<&Path>) -> Result<BundlePlan> {
    let source_dir = from.unwrap_or(out);
    let files = [PLANT_FMU, PID_FMU, FAULTS_FMU];
    // The directory the untuned FMUs are read from, and how their origin reads in records.
    let fresh;
    let (dir, label) = if files.iter().all(|f| source_dir.join(f).is_file()) {
        (source_dir, None)
    } else if from.is_some() {
        bail!(
            "--fmu-from {}: needs {PLANT_FMU}, {PID_FMU} and {FAULTS_FMU} (faultpid fmu build --out {0})",
            source_dir.display()
        );
    } else {
        eprintln!(
            "no FMUs in {}: packaging them (faultpid fmu build) into a temporary directory",
            out.display()
        );
        fresh = tempfile::tempdir()?;
        build_into(fresh.path(), &Packaging::default())?;
        (fresh.path(), Some("(freshly built)"))
    };
    let source = |fmu: FmuCrate, file: &str| -> Result<Source> {
        let path = dir.join(file);
        Ok(Source {
            fmu,
            bytes: std::fs::read(&path)
                .with_context(|| format!("cannot read {}", path.display()))?,
            origin: match label {
                Some(l) => format!("{file} {l}"),
                None => path.display().to_string(),
            },
        })
    };
    Ok(BundlePlan {
        out: out.to_path_buf(),
        plant: source(PLANT, PLANT_FMU)?,
        pid: source(PID, PID_FMU)?,
        faults: source(FAULTS, FAULTS_FMU)?,
        toolkit: Toolkit::unpack()?,
    })
}

/// Render one FMU of the bundle with the case's resources and its parameters.
fn case_fmu(
    toolkit: &Toolkit,
    source: &Source,
    component: Component,
    parameters: &[Parameter],
    resources: &[(&str, &[u8])],
    tuning: &Tuning,
) -> Result<RetargetedFmu> {
    let defaults = defaults_text(parameters, component, &tuning.origin);
    retarget(
        &source.bytes,
        &source.origin,
        &Target {
            fmu: source.fmu,
            describe: &toolkit.describe(source.fmu),
            resources,
            defaults: &defaults,
            tuning,
        },
    )
}

/// Check that every parameter names a variable of its FMU (`fmus`: each component's archive).
fn check_parameters(parameters: &[Parameter], fmus: &[(Component, &[u8])]) -> Result<()> {
    let mut descriptions = Vec::new();
    for (component, bytes) in fmus {
        let origin = format!("the bundle's {} FMU", component.name());
        let entries = read_entries(bytes, &origin)?;
        let xml = text_entry(&entries, "modelDescription.xml", &origin)?;
        descriptions.push((*component, ModelDescription::parse(&xml, &origin)?));
    }
    for p in parameters {
        let (_, md) = descriptions
            .iter()
            .find(|(c, _)| *c == p.component)
            .expect("every component is checked");
        if !md.has_variable(&p.name) {
            bail!(
                "parameter `{}`: the {} FMU has no variable `{}`",
                p.name,
                p.component.name(),
                p.name
            );
        }
    }
    Ok(())
}

/// Write the bundle (module docs) for the synthesis result `tuning`; `phi_star` is the content of
/// its `phi_star.csv`.
pub fn write_bundle(plan: &BundlePlan, tuning: &Tuning, phi_star: &[u8]) -> Result<Bundle> {
    let mut parameters = case_parameters(&tuning.config, &tuning.gains);
    parameters.push(Parameter {
        component: Component::Faults,
        name: "table".into(),
        value: ParameterValue::Integer(1),
    });
    let robot = robot_json(&tuning.config);
    let robot_only: [(&str, &[u8]); 1] = [("robot.json", robot.as_bytes())];
    let played = faults_fmu_table(phi_star, tuning.coupling(), tuning.config.dof())?;
    let with_table: [(&str, &[u8]); 2] =
        [("robot.json", robot.as_bytes()), ("faults.csv", &played)];
    let plant = case_fmu(
        &plan.toolkit,
        &plan.plant,
        Component::Plant,
        &parameters,
        &robot_only,
        tuning,
    )?;
    let pid = case_fmu(
        &plan.toolkit,
        &plan.pid,
        Component::Pid,
        &parameters,
        &robot_only,
        tuning,
    )?;
    let faults = case_fmu(
        &plan.toolkit,
        &plan.faults,
        Component::Faults,
        &parameters,
        &with_table,
        tuning,
    )?;
    check_parameters(
        &parameters,
        &[
            (Component::Plant, &plant.bytes),
            (Component::Pid, &pid.bytes),
            (Component::Faults, &faults.bytes),
        ],
    )?;
    let comment = format!(
        "k* of {} (case {}, status {}, mu {:?}) and the parameters of that case",
        tuning.origin, tuning.case, tuning.status, tuning.mu
    );
    let inside = |file: &str| format!("resources/{file}");
    let sources = (inside(PLANT_FMU), inside(PID_FMU), inside(FAULTS_FMU));
    let ssd = ssd_xml(
        tuning.config.dof(),
        Sources {
            plant: &sources.0,
            pid: &sources.1,
            faults: &sources.2,
        },
        tuning.config.horizon.tf,
    );
    let mut ssp_entries = vec![("SystemStructure.ssd".to_string(), ssd.into_bytes())];
    for c in [Component::Faults, Component::Plant, Component::Pid] {
        ssp_entries.push((
            component_ssv_path(c),
            component_ssv(&parameters, c, &comment).into_bytes(),
        ));
    }
    ssp_entries.extend([
        (sources.0.clone(), plant.bytes.clone()),
        (sources.1.clone(), pid.bytes.clone()),
        (sources.2.clone(), faults.bytes.clone()),
        (inside("phi_star.csv"), phi_star.to_vec()),
    ]);
    let ssp = zip_entries(&ssp_entries)?;
    let ssv = system_ssv(&parameters, &comment);
    let record = serde_json::to_vec_pretty(&pid.record)?;
    let out = &plan.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let files: [(&str, &[u8]); 7] = [
        (SSV, ssv.as_bytes()),
        ("phi_star.csv", phi_star),
        (PLANT_FMU, &plant.bytes),
        (FAULTS_FMU, &faults.bytes),
        (SSP, &ssp),
        ("tuning.json", &record),
        (PID_FMU, &pid.bytes),
    ];
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = out.join(name);
        write_atomically(&path, bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        written.push(path);
    }
    Ok(Bundle {
        files: written,
        pid,
        plant,
        faults,
        ssp: out.join(SSP),
    })
}

/// Retarget a PID FMU to the gains of `tuning` alone (`faultpid fmu tune`): its robot and every
/// other default stay.
pub fn tune_pid(source: &[u8], origin: &str, tuning: &Tuning) -> Result<RetargetedFmu> {
    let toolkit = Toolkit::unpack()?;
    retarget(
        source,
        origin,
        &Target {
            fmu: PID,
            describe: &toolkit.describe(PID),
            resources: &[],
            defaults: &tuning.gains_text(),
            tuning,
        },
    )
}

//! `faultpid fmu tune --gains RESULT.json FMU` and the FMU half of `faultpid synthesize --fmu-out`:
//! the synthesised gains k* written into the PID FMU so that every importer sees them.
//!
//! **How** (the one-source-of-defaults design of the FMU issue, no recompilation): the PID FMU's
//! own `resources/defaults.txt` is applied, then the nine gains, by the PID crate's `describe`
//! binary, which re-renders `modelDescription.xml` (start values, and the GUID: a hash of that
//! XML), `resources/defaults.txt` (what the binary loads at `fmi2Instantiate`) and
//! `documentation/index.html`. Every other entry of the archive — the `.so` above all — is copied
//! byte for byte, and `resources/tuning.json` records where the gains came from (case, synthesis
//! `status`, μ, `J_star`, μ*(k*) with its Lanczos state `mu_star_lanczos`, the untuned GUID).
//! Before tuning, the describe binary must reproduce the FMU's shipped XML from the FMU's own
//! defaults exactly: a describe binary of another build is refused rather than allowed to produce
//! an FMU whose binary would reject it.
//!
//! **Atomicity**: the new archive is built in memory and written with
//! [`faultpid::output::write_atomically`] (temporary file in the target's directory, then a rename),
//! so an existing FMU is either untouched or completely replaced. `synthesize --fmu-out` prepares
//! its sources before solving and writes nothing unless the synthesis succeeded.
//!
//! **The bundle** of `synthesize --fmu-out DIR`: `faultpid_pid.fmu` (tuned), `faultpid_plant.fmu`
//! (the untuned plant, byte for byte), `faultpid_loop.ssv` (SSP 1.0 parameter set: k* and every
//! parameter of the synthesised case the two FMUs have — robot constants, fault channels `Fp`,
//! `Fv`, `Fa`, initial state, set-point, the internal step `h = τ`), `faultpid_loop.ssp`
//! (`SystemStructure.ssd` wiring plant and PID, with system inputs `phi_*[j]` for fault injection,
//! the parameter set bound at system level, both FMUs and φ* under `resources/`), `phi_star.csv`
//! (the worst-case faults, an fmpy input file for the plant) and `tuning.json`.

use super::fmu::{FMUS, cargo_build, default_workspace, run_describe, zip_entries};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use faultpid::config::Config;
use faultpid::integrators::Method;
use faultpid::output::write_atomically;
use faultpid::synthesis::lanczos::LanczosState;
use serde_json::{Value, json};
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};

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

/// What the tuner takes from a synthesis result.
#[derive(Debug, Clone)]
pub struct Tuning {
    /// `[KP, KD, KI]`, each with one gain per joint of the case's robot.
    pub gains: Vec<Vec<f64>>,
    /// `attained`, `bound_not_attained` or `game_at_mu`.
    pub status: String,
    /// The result's sentence on what the numbers mean.
    pub message: String,
    /// The case (built-in name or config file).
    pub case: String,
    /// μ of the reported point.
    pub mu: f64,
    /// μ_min when attained.
    pub mu_min: Option<f64>,
    /// `J_μ(k*, φ*)`.
    pub j_star: Option<f64>,
    /// μ*(k*).
    pub mu_star: Option<f64>,
    /// Its Lanczos state (`mu_star_lanczos` of `result.json`; absent in results written before
    /// it existed): not converged ⇒ `mu_star` is a lower bound.
    pub mu_star_lanczos: Option<LanczosState>,
    /// The synthesis' effective configuration.
    pub config: Config,
    /// Where it came from (a path, or `faultpid synthesize`).
    pub origin: String,
}

const GAIN_KEYS: [(&str, &str); 3] = [("kp", "KP"), ("kd", "KD"), ("ki", "KI")];
const STATUSES: [&str; 3] = ["attained", "bound_not_attained", "game_at_mu"];

impl Tuning {
    /// Read `result.json`; errors name the file and the field.
    pub fn read(path: &Path) -> Result<Tuning> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let value: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not valid JSON", path.display()))?;
        Tuning::from_json(&value, &path.display().to_string())
    }

    /// From the JSON of a synthesis result; `origin` names it in errors.
    pub fn from_json(v: &Value, origin: &str) -> Result<Tuning> {
        let err = |field: &str, what: String| anyhow!("{origin}: `{field}`: {what}");
        let status = v
            .get("status")
            .and_then(Value::as_str)
            .ok_or_else(|| err("status", "missing (not a faultpid synthesis result)".into()))?;
        if status == "failed" {
            bail!(
                "{origin}: a failed synthesis (status `failed`, as in failure.json) has no gains to write"
            );
        }
        if !STATUSES.contains(&status) {
            return Err(err(
                "status",
                format!("`{status}` is not one of {}", STATUSES.join(", ")),
            ));
        }
        let gains_v = v
            .get("gains")
            .ok_or_else(|| err("gains", "missing".into()))?;
        let config_v = v
            .get("config")
            .ok_or_else(|| err("config", "missing".into()))?;
        let mut config: Config =
            serde_json::from_value(config_v.clone()).map_err(|e| err("config", e.to_string()))?;
        // A URDF robot's file is named in the config (absolute once resolved): load it.
        config
            .resolve(Path::new(origin).parent())
            .map_err(|e| err("config", e.to_string()))?;
        config
            .validate()
            .map_err(|e| err("config", e.to_string()))?;
        let n = dof(&config);
        let mut gains = vec![vec![0.0; n]; 3];
        for (g, (key, _)) in GAIN_KEYS.iter().enumerate() {
            let arr = gains_v
                .get(key)
                .and_then(Value::as_array)
                .ok_or_else(|| err(&format!("gains.{key}"), "missing or not an array".into()))?;
            if arr.len() != n {
                return Err(err(
                    &format!("gains.{key}"),
                    format!("expected {n} numbers (one per joint), got {}", arr.len()),
                ));
            }
            for (j, x) in arr.iter().enumerate() {
                let x = x
                    .as_f64()
                    .filter(|x| x.is_finite() && *x > 0.0)
                    .ok_or_else(|| {
                        err(
                            &format!("gains.{key}[{j}]"),
                            format!("must be a finite number > 0, got {x}"),
                        )
                    })?;
                gains[g][j] = x;
            }
        }
        let mu = v
            .get("mu")
            .and_then(Value::as_f64)
            .ok_or_else(|| err("mu", "missing or not a number".into()))?;
        Ok(Tuning {
            gains,
            status: status.to_string(),
            message: v
                .get("message")
                .and_then(Value::as_str)
                .unwrap_or_default()
                .to_string(),
            case: v
                .get("case")
                .and_then(Value::as_str)
                .unwrap_or_default()
                .to_string(),
            mu,
            mu_min: v.get("mu_min").and_then(Value::as_f64),
            j_star: v.get("J_star").and_then(Value::as_f64),
            mu_star: v.get("mu_star").and_then(Value::as_f64),
            mu_star_lanczos: v
                .get("mu_star_lanczos")
                .and_then(|s| serde_json::from_value(s.clone()).ok()),
            config,
            origin: origin.to_string(),
        })
    }

    /// The gains as `name = value` lines (`KP[1] = …`), the format of `resources/defaults.txt`.
    fn defaults_text(&self) -> String {
        let mut out = format!("# gains from {} (status {})\n", self.origin, self.status);
        for (row, (_, name)) in self.gains.iter().zip(GAIN_KEYS) {
            for (j, k) in row.iter().enumerate() {
                out.push_str(&format!("{name}[{}] = {k}\n", j + 1));
            }
        }
        out
    }

    /// `resources/tuning.json`: the provenance of the gains.
    fn record(&self, untuned_guid: &str, guid: &str) -> Value {
        let triple = |g: usize| self.gains[g].clone();
        json!({
            "tool": format!("faultpid {}", env!("CARGO_PKG_VERSION")),
            "source": self.origin,
            "case": self.case,
            "status": self.status,
            "bound_attained": self.status == "attained",
            "message": self.message,
            "mu": self.mu,
            "mu_min": self.mu_min,
            "J_star": self.j_star,
            "mu_star": self.mu_star,
            "mu_star_lanczos": self.mu_star_lanczos,
            "gains": {"kp": triple(0), "kd": triple(1), "ki": triple(2)},
            "untuned_guid": untuned_guid,
            "guid": guid,
        })
    }
}

/// The PID crate's describe binary: next to this executable (where `cargo build --release
/// --workspace` and `faultpid fmu build` put it), else built with cargo in the workspace.
fn describe_binary() -> Result<PathBuf> {
    let (_, name, id) = FMUS[1];
    debug_assert_eq!(id, "faultpid_pid");
    let exe = std::env::current_exe().context("cannot locate the faultpid executable")?;
    let beside = exe.with_file_name(name);
    if beside.is_file() {
        return Ok(beside);
    }
    let workspace = default_workspace();
    if !workspace.join("fmu").is_dir() {
        bail!(
            "{name} is not next to {} and the workspace {} is gone: run `cargo build --release --workspace`",
            exe.display(),
            workspace.display()
        );
    }
    let artifacts = cargo_build(&workspace)?;
    artifacts[1]
        .describe
        .clone()
        .ok_or_else(|| anyhow!("cargo reported no {name} binary"))
}

/// The entries of an FMU (zip) archive, in archive order.
fn read_entries(bytes: &[u8], origin: &str) -> Result<Vec<(String, Vec<u8>)>> {
    let mut archive = zip::ZipArchive::new(Cursor::new(bytes))
        .with_context(|| format!("{origin}: not a zip archive (an FMU is one)"))?;
    let mut entries = Vec::with_capacity(archive.len());
    for i in 0..archive.len() {
        let mut file = archive.by_index(i)?;
        if file.is_dir() {
            continue;
        }
        let name = file
            .name()
            .with_context(|| format!("{origin}: entry {i} has an unreadable name"))?
            .to_string();
        if file.enclosed_name().is_none() {
            bail!("{origin}: entry `{name}` escapes the archive");
        }
        let mut content = Vec::new();
        file.read_to_end(&mut content)
            .with_context(|| format!("{origin}: cannot read entry `{name}`"))?;
        entries.push((name, content));
    }
    Ok(entries)
}

fn entry<'a>(entries: &'a [(String, Vec<u8>)], name: &str, origin: &str) -> Result<&'a [u8]> {
    entries
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, b)| b.as_slice())
        .ok_or_else(|| anyhow!("{origin}: no `{name}` in the archive"))
}

/// The `guid` attribute of a model description.
fn guid_of(xml: &str) -> Option<&str> {
    let at = xml.find("guid=\"")? + 6;
    let len = xml[at..].find('"')?;
    Some(&xml[at..at + len])
}

/// A tuned PID FMU, in memory.
#[derive(Debug, Clone)]
pub struct TunedFmu {
    /// The archive.
    pub bytes: Vec<u8>,
    /// GUID of the FMU it was made from.
    pub untuned_guid: String,
    /// Its GUID.
    pub guid: String,
    /// `resources/tuning.json`.
    pub record: Value,
}

/// Tune a PID FMU given as bytes (see the module docs); nothing is written.
pub fn tune_pid(source: &[u8], origin: &str, tuning: &Tuning, describe: &Path) -> Result<TunedFmu> {
    let mut entries = read_entries(source, origin)?;
    let xml = String::from_utf8(entry(&entries, "modelDescription.xml", origin)?.to_vec())
        .with_context(|| format!("{origin}: modelDescription.xml is not UTF-8"))?;
    if !xml.contains("modelIdentifier=\"faultpid_pid\"") {
        bail!("{origin}: not the faultpid PID FMU (no modelIdentifier=\"faultpid_pid\")");
    }
    let untuned_guid = guid_of(&xml)
        .ok_or_else(|| anyhow!("{origin}: modelDescription.xml has no guid"))?
        .to_string();
    let defaults = entry(&entries, "resources/defaults.txt", origin)?;
    let work = tempfile::tempdir()?;
    let old = work.path().join("old-defaults.txt");
    std::fs::write(&old, defaults)?;
    // The robot the FMU was packaged for (resources/robot.json) stays; it sizes the gains.
    let resources = work.path().join("resources");
    std::fs::create_dir_all(&resources)?;
    std::fs::write(
        resources.join("robot.json"),
        entry(&entries, "resources/robot.json", origin)?,
    )?;
    // The describe binary must be the one that packaged this FMU's binary.
    let check = work.path().join("check");
    run_describe(describe, &check, Some(&resources), &[&old])?;
    if std::fs::read(check.join("modelDescription.xml"))? != xml.as_bytes() {
        bail!(
            "{origin}: its modelDescription.xml differs from what {} renders from its own resources/defaults.txt: \
             the FMU was packaged by another build of faultpid; rebuild it with `faultpid fmu build`",
            describe.display()
        );
    }
    let gains = work.path().join("gains.txt");
    std::fs::write(&gains, tuning.defaults_text())?;
    let staged = work.path().join("tuned");
    let guid = run_describe(describe, &staged, Some(&resources), &[&old, &gains])?;
    let record = tuning.record(&untuned_guid, &guid);
    let mut replaced: Vec<(String, Vec<u8>)> = Vec::new();
    for rel in [
        "modelDescription.xml",
        "resources/defaults.txt",
        "documentation/index.html",
    ] {
        replaced.push((rel.to_string(), std::fs::read(staged.join(rel))?));
    }
    replaced.push((
        "resources/tuning.json".to_string(),
        serde_json::to_vec_pretty(&record)?,
    ));
    entries.retain(|(n, _)| !replaced.iter().any(|(r, _)| r == n));
    entries.extend(replaced);
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(TunedFmu {
        bytes: zip_entries(&entries)?,
        untuned_guid,
        guid,
        record,
    })
}

/// Run `faultpid fmu tune`.
pub fn run(args: TuneArgs) -> Result<()> {
    let tuning = Tuning::read(&args.gains)?;
    let origin = args.fmu.display().to_string();
    let source = std::fs::read(&args.fmu).with_context(|| format!("cannot read {origin}"))?;
    let describe = describe_binary()?;
    let tuned = tune_pid(&source, &origin, &tuning, &describe)?;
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

fn warn_if_not_attained(tuning: &Tuning) {
    if tuning.status == "bound_not_attained" {
        eprintln!(
            "warning: these gains come from a synthesis whose bound was not attained (no finite μ_min; \
             gains on the box); the FMU records status `bound_not_attained` in resources/tuning.json"
        );
    }
}

/// Everything `synthesize --fmu-out` needs, gathered before the synthesis runs.
#[derive(Debug)]
pub struct FmuPlan {
    out: PathBuf,
    plant: Vec<u8>,
    pid: Vec<u8>,
    pid_origin: String,
    describe: PathBuf,
}

/// File names of the bundle.
pub const PLANT_FMU: &str = "faultpid_plant.fmu";
/// The tuned PID FMU.
pub const PID_FMU: &str = "faultpid_pid.fmu";
/// The SSP parameter set.
pub const SSV: &str = "faultpid_loop.ssv";
/// The SSP.
pub const SSP: &str = "faultpid_loop.ssp";

/// Find the untuned FMUs (`from`, else those already in `out`, else build them) and the describe
/// binary, and check the PID FMU against it — before any solving, so a bad set-up fails fast.
pub fn plan(out: &Path, from: Option<&Path>) -> Result<FmuPlan> {
    let source_dir = from.unwrap_or(out);
    let have = |f: &str| source_dir.join(f).is_file();
    let (plant, pid, pid_origin) = if have(PLANT_FMU) && have(PID_FMU) {
        let read = |f: &str| {
            std::fs::read(source_dir.join(f))
                .with_context(|| format!("cannot read {}", source_dir.join(f).display()))
        };
        (
            read(PLANT_FMU)?,
            read(PID_FMU)?,
            source_dir.join(PID_FMU).display().to_string(),
        )
    } else if from.is_some() {
        bail!(
            "--fmu-from {}: needs {PLANT_FMU} and {PID_FMU} (faultpid fmu build --out {0})",
            source_dir.display()
        );
    } else {
        eprintln!(
            "no FMUs in {}: building them (faultpid fmu build) into a temporary directory",
            out.display()
        );
        let tmp = tempfile::tempdir()?;
        super::fmu::build_into(&default_workspace(), tmp.path(), None)?;
        (
            std::fs::read(tmp.path().join(PLANT_FMU))?,
            std::fs::read(tmp.path().join(PID_FMU))?,
            format!("{PID_FMU} (freshly built)"),
        )
    };
    let describe = describe_binary()?;
    Ok(FmuPlan {
        out: out.to_path_buf(),
        plant,
        pid,
        pid_origin,
        describe,
    })
}

/// A parameter value of the SSP parameter set (and of a packaged FMU's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ParameterValue {
    /// A Real parameter.
    Real(f64),
    /// An Integer parameter.
    Integer(i32),
}

impl std::fmt::Display for ParameterValue {
    /// The value as `resources/defaults.txt` writes it (exact: shortest round-trip form).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParameterValue::Real(v) => write!(f, "{v:?}"),
            ParameterValue::Integer(v) => write!(f, "{v}"),
        }
    }
}

/// `resources/robot.json` of a configuration's robot: what both FMUs read at `fmi2Instantiate`.
pub(super) fn robot_json(config: &Config) -> String {
    serde_json::to_string_pretty(&config.robot_description())
        .expect("a robot description serialises to JSON")
        + "\n"
}

impl From<f64> for ParameterValue {
    fn from(v: f64) -> Self {
        ParameterValue::Real(v)
    }
}

/// The plant FMU's `integrator` for a synthesis discretisation: RK4 with held inputs (2) for the
/// one-step schemes — for `sampled` the co-simulation at step τ is then the synthesis' game to
/// rounding — and the FMU's default AB4 (1) for `ab4`, whose start-up no co-simulation can
/// reproduce (README, "The FMUs and the game").
pub fn plant_integrator(method: Method) -> i32 {
    match method {
        Method::Ab4 | Method::Reference => 1,
        Method::Rk4 | Method::Sampled => 2,
    }
}

/// The parameters of a case with the gains `gains` (`[KP, KD, KI]`) as the two FMUs name them
/// (`plant.…`, `pid.…`): the SSP parameter set of a synthesis, and the start values
/// `faultpid fmu build --config` ships.
pub(super) fn case_parameters(c: &Config, gains: &[Vec<f64>]) -> Vec<(String, ParameterValue)> {
    let r = c.robot.cylindrical;
    let mut p: Vec<(String, ParameterValue)> = Vec::new();
    for (row, (_, name)) in gains.iter().zip(GAIN_KEYS) {
        for (j, k) in row.iter().enumerate() {
            p.push((format!("pid.{name}[{}]", j + 1), (*k).into()));
        }
    }
    for (j, v) in c.controller.q_ref.iter().enumerate() {
        p.push((format!("pid.q_ref[{}]", j + 1), (*v).into()));
    }
    // Robot constants are FMU parameters only for the closed-form robot; a URDF robot's stay in
    // resources/robot.json.
    if c.robot.model == faultpid::config::RobotModel::Cylindrical {
        p.push(("pid.m2".into(), r.m2.into()));
        p.push(("pid.m3".into(), r.m3.into()));
        p.push(("pid.g".into(), r.g.into()));
        for (name, v) in [
            ("L2", r.l2),
            ("L3", r.l3),
            ("LA", r.la),
            ("m2", r.m2),
            ("m3", r.m3),
            ("I1", r.i1),
            ("g", r.g),
        ] {
            p.push((format!("plant.{name}"), v.into()));
        }
    }
    for (name, m) in [
        ("Fp", c.channels.fp.clone()),
        ("Fv", c.channels.fv.clone()),
        ("Fa", c.channels.fa.clone()),
    ] {
        for (i, row) in m.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                p.push((format!("plant.{name}[{},{}]", i + 1, j + 1), (*v).into()));
            }
        }
    }
    for (j, v) in c.initial.q0.iter().enumerate() {
        p.push((format!("plant.q0[{}]", j + 1), (*v).into()));
    }
    for (j, v) in c.initial.qdot0.iter().enumerate() {
        p.push((format!("plant.qdot0[{}]", j + 1), (*v).into()));
    }
    p.push((
        "plant.h".into(),
        (c.horizon.tf / c.horizon.steps as f64).into(),
    ));
    p.push((
        "plant.integrator".into(),
        ParameterValue::Integer(plant_integrator(c.integrator.method)),
    ));
    p
}

const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The SSP 1.0 parameter set (`.ssv`) of the case with k*.
fn ssv_xml(tuning: &Tuning, parameters: &[(String, ParameterValue)]) -> String {
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssv:ParameterSet version=\"1.0\" name=\"kstar\" xmlns:ssv=\"{SSV_NS}\">\n\
         <!-- k* of {} (case {}, status {}, mu {}) and the parameters of that case -->\n  <ssv:Parameters>\n",
        xml_escape(&tuning.origin),
        xml_escape(&tuning.case),
        tuning.status,
        tuning.mu
    );
    for (name, v) in parameters {
        let value = match v {
            ParameterValue::Real(v) => format!("<ssv:Real value=\"{v}\"/>"),
            ParameterValue::Integer(v) => format!("<ssv:Integer value=\"{v}\"/>"),
        };
        out.push_str(&format!(
            "    <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>\n",
            xml_escape(name)
        ));
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The joint count of a configuration's robot.
fn dof(config: &Config) -> usize {
    config.dof()
}

fn names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|j| format!("{prefix}[{j}]")).collect()
}

/// `SystemStructure.ssd` for `n` joints: plant and PID wired by name, fault inputs at system
/// level.
fn ssd_xml(n: usize) -> String {
    let names = |prefix: &str| names(prefix, n);
    let connectors = |kind: &str, vars: &[String]| -> String {
        vars.iter()
            .map(|n| {
                format!("        <ssd:Connector name=\"{n}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>\n")
            })
            .collect()
    };
    let faults: Vec<String> = ["phi_p", "phi_v", "phi_a"]
        .iter()
        .flat_map(|p| names(p))
        .collect();
    let readings: Vec<String> = [names("q_meas"), names("qdot_meas")].concat();
    let plant_out: Vec<String> = [readings.clone(), names("q"), names("qdot")].concat();
    let link = |a: Option<&str>, b: &str, v: &str| -> String {
        match a {
            Some(a) => format!(
                "      <ssd:Connection startElement=\"{a}\" startConnector=\"{v}\" endElement=\"{b}\" endConnector=\"{v}\"/>\n"
            ),
            None => format!(
                "      <ssd:Connection startConnector=\"{v}\" endElement=\"{b}\" endConnector=\"{v}\"/>\n"
            ),
        }
    };
    let mut connections = String::new();
    for v in &faults {
        connections.push_str(&link(None, "plant", v));
    }
    for v in &readings {
        connections.push_str(&link(Some("plant"), "pid", v));
    }
    for v in names("u") {
        connections.push_str(&link(Some("pid"), "plant", &v));
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
<ssd:SystemStructureDescription version=\"1.0\" name=\"faultpid_loop\" xmlns:ssc=\"{SSC}\" xmlns:ssd=\"{SSD_NS}\">\n\
  <ssd:System name=\"faultpid_loop\" description=\"faultpid robot plant + tuned fault-aware PID; fault signals phi_* enter at system level\">\n\
    <ssd:Connectors>\n{sys}    </ssd:Connectors>\n\
    <ssd:ParameterBindings>\n      <ssd:ParameterBinding source=\"resources/{SSV}\"/>\n    </ssd:ParameterBindings>\n\
    <ssd:Elements>\n\
      <ssd:Component name=\"plant\" source=\"resources/{PLANT_FMU}\" type=\"application/x-fmu-sharedlibrary\">\n\
        <ssd:Connectors>\n{plant_in}{plant_f}{plant_out}        </ssd:Connectors>\n      </ssd:Component>\n\
      <ssd:Component name=\"pid\" source=\"resources/{PID_FMU}\" type=\"application/x-fmu-sharedlibrary\">\n\
        <ssd:Connectors>\n{pid_in}{pid_out}        </ssd:Connectors>\n      </ssd:Component>\n\
    </ssd:Elements>\n\
    <ssd:Connections>\n{connections}    </ssd:Connections>\n\
  </ssd:System>\n</ssd:SystemStructureDescription>\n",
        sys = connectors("input", &faults).replace("        <", "      <"),
        plant_in = connectors("input", &names("u")),
        plant_f = connectors("input", &faults),
        plant_out = connectors("output", &plant_out),
        pid_in = connectors("input", &readings),
        pid_out = connectors("output", &names("u")),
    )
}

/// Check that every parameter names a variable of its FMU.
fn check_parameters(
    parameters: &[(String, ParameterValue)],
    plant: &[u8],
    pid: &[u8],
) -> Result<()> {
    let xml = |bytes: &[u8], origin: &str| -> Result<String> {
        let entries = read_entries(bytes, origin)?;
        Ok(String::from_utf8_lossy(entry(&entries, "modelDescription.xml", origin)?).into_owned())
    };
    let plant_xml = xml(plant, PLANT_FMU)?;
    let pid_xml = xml(pid, PID_FMU)?;
    for (name, _) in parameters {
        let (component, var) = name.split_once('.').expect("prefixed");
        let text = if component == "plant" {
            &plant_xml
        } else {
            &pid_xml
        };
        if !text.contains(&format!("name=\"{var}\"")) {
            bail!("parameter `{name}`: the {component} FMU has no variable `{var}`");
        }
    }
    Ok(())
}

/// Write the bundle of `synthesize --fmu-out` (module docs) after a successful synthesis;
/// `phi_star` is the content of its `phi_star.csv`. Everything is built in memory first; each
/// file is written atomically, the tuned PID FMU last. Returns the paths written.
pub fn write_bundle(plan: &FmuPlan, tuning: &Tuning, phi_star: &[u8]) -> Result<Vec<PathBuf>> {
    let tuned = tune_pid(&plan.pid, &plan.pid_origin, tuning, &plan.describe)?;
    let parameters = case_parameters(&tuning.config, &tuning.gains);
    check_parameters(&parameters, &plan.plant, &tuned.bytes)?;
    let ssv = ssv_xml(tuning, &parameters);
    let ssp = zip_entries(&[
        (
            "SystemStructure.ssd".to_string(),
            ssd_xml(dof(&tuning.config)).into_bytes(),
        ),
        (format!("resources/{SSV}"), ssv.clone().into_bytes()),
        (format!("resources/{PLANT_FMU}"), plan.plant.clone()),
        (format!("resources/{PID_FMU}"), tuned.bytes.clone()),
        ("resources/phi_star.csv".to_string(), phi_star.to_vec()),
    ])?;
    let record = serde_json::to_vec_pretty(&tuned.record)?;
    let out = &plan.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let files: [(&str, &[u8]); 6] = [
        (SSV, ssv.as_bytes()),
        ("phi_star.csv", phi_star),
        (PLANT_FMU, &plan.plant),
        (SSP, &ssp),
        ("tuning.json", &record),
        (PID_FMU, &tuned.bytes),
    ];
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = out.join(name);
        write_atomically(&path, bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        written.push(path);
    }
    warn_if_not_attained(tuning);
    println!(
        "tuned {} (GUID {}, untuned {}); SSP {}",
        out.join(PID_FMU).display(),
        tuned.guid,
        tuned.untuned_guid,
        out.join(SSP).display()
    );
    Ok(written)
}

//! New start values (and resources: a robot, a fault table) for a packaged FMU without
//! recompiling it: the FMU's describe binary re-renders `modelDescription.xml` (start values and
//! the GUID, a hash of that XML and of the resources), `resources/defaults.txt` (what the `.so`
//! loads at `fmi2Instantiate`), the model's resource files and `documentation/index.html`; every
//! other entry — the `.so` above all — is copied byte for byte, and `resources/tuning.json`
//! records where the new defaults came from.
//!
//! Before rendering, the describe binary must reproduce the FMU's shipped XML from the FMU's own
//! defaults and robot exactly: a describe binary of another build is refused rather than allowed
//! to produce an FMU whose binary would reject it.

use super::archive::{Entry, read_entries, replace_entries, text_entry, zip_entries};
use super::describe::{FmuCrate, run_describe};
use super::model_description::ModelDescription;
use super::package::files_under;
use super::tuning::Tuning;
use anyhow::{Result, bail};
use serde_json::Value;
use std::path::Path;

/// The resource entries that are not the model's own description: rendered defaults and the
/// provenance record.
const NOT_MODEL_RESOURCES: [&str; 2] = ["resources/defaults.txt", "resources/tuning.json"];

/// An FMU with new defaults, in memory.
#[derive(Debug, Clone)]
pub struct RetargetedFmu {
    /// The archive.
    pub bytes: Vec<u8>,
    /// GUID of the FMU it was made from.
    pub untuned_guid: String,
    /// Its GUID.
    pub guid: String,
    /// Its `resources/tuning.json`.
    pub record: Value,
}

/// What to render a packaged FMU for.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    /// The FMU crate the archive must come from.
    pub fmu: FmuCrate,
    /// Its describe binary.
    pub describe: &'a Path,
    /// Resource files to ship instead of (or beside) the FMU's own, `(name in resources/,
    /// content)`: e.g. `robot.json`, `faults.csv`. Empty: keep the FMU's own.
    pub resources: &'a [(&'a str, &'a [u8])],
    /// Start values (`name = value` lines) applied over the FMU's own defaults.
    pub defaults: &'a str,
    /// The synthesis result the defaults come from (recorded in `resources/tuning.json`).
    pub tuning: &'a Tuning,
}

/// Render the FMU archive `source` (`origin` names it in errors) for `target`; nothing is
/// written.
pub fn retarget(source: &[u8], origin: &str, target: &Target<'_>) -> Result<RetargetedFmu> {
    let mut entries: Vec<Entry> = read_entries(source, origin)?;
    let xml = text_entry(&entries, "modelDescription.xml", origin)?;
    let description = ModelDescription::parse(&xml, &format!("{origin}: modelDescription.xml"))?;
    if description.model_identifier != target.fmu.id {
        bail!(
            "{origin}: not the faultpid {} FMU (modelIdentifier `{}`, expected `{}`)",
            target.fmu.label,
            description.model_identifier,
            target.fmu.id
        );
    }
    let work = tempfile::tempdir()?;
    let own_defaults = work.path().join("own-defaults.txt");
    std::fs::write(
        &own_defaults,
        text_entry(&entries, "resources/defaults.txt", origin)?,
    )?;
    // The FMU's own model resources (robot.json, a fault table, …) as its describe binary reads
    // them.
    let own = work.path().join("own");
    std::fs::create_dir_all(&own)?;
    let mut model_resources: Vec<(String, Vec<u8>)> = Vec::new();
    for (name, bytes) in &entries {
        if let Some(file) = name.strip_prefix("resources/")
            && !NOT_MODEL_RESOURCES.contains(&name.as_str())
            && !file.contains('/')
        {
            std::fs::write(own.join(file), bytes)?;
            model_resources.push((file.to_string(), bytes.clone()));
        }
    }
    // The describe binary must be the one that packaged this FMU's binary.
    let check = work.path().join("check");
    run_describe(target.describe, &check, Some(&own), &[&own_defaults])?;
    if std::fs::read(check.join("modelDescription.xml"))? != xml.as_bytes() {
        bail!(
            "{origin}: its modelDescription.xml differs from what {} renders from its own resources/defaults.txt: \
             the FMU was packaged by another build of faultpid; rebuild it with `faultpid fmu build`",
            target.describe.display()
        );
    }
    let resources = work.path().join("resources");
    std::fs::create_dir_all(&resources)?;
    for (file, bytes) in &model_resources {
        std::fs::write(resources.join(file), bytes)?;
    }
    for (file, bytes) in target.resources {
        std::fs::write(resources.join(file), bytes)?;
    }
    let new_defaults = work.path().join("new-defaults.txt");
    std::fs::write(&new_defaults, target.defaults)?;
    let staged = work.path().join("rendered");
    let guid = run_describe(
        target.describe,
        &staged,
        Some(&resources),
        &[&own_defaults, &new_defaults],
    )?;
    let record = target.tuning.record(&description.guid, &guid);
    // Everything the describe binary rendered replaces its namesake; model resources the new
    // rendering no longer has are dropped.
    entries.retain(|(name, _)| {
        !name.starts_with("resources/") || NOT_MODEL_RESOURCES.contains(&name.as_str())
    });
    let mut replaced: Vec<Entry> = Vec::new();
    for rel in files_under(&staged)? {
        let bytes = std::fs::read(staged.join(&rel))?;
        replaced.push((rel, bytes));
    }
    replaced.push((
        "resources/tuning.json".to_string(),
        serde_json::to_vec_pretty(&record)?,
    ));
    replace_entries(&mut entries, replaced);
    Ok(RetargetedFmu {
        bytes: zip_entries(&entries)?,
        untuned_guid: description.guid,
        guid,
        record,
    })
}

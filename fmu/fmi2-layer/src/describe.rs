//! The packaging inputs of an FMU, generated from the model: `modelDescription.xml`,
//! `resources/defaults.txt` and `documentation/index.html` — plus a tiny command-line entry point
//! that each FMU crate ships as its `describe` binary (used by `faultpid fmu build`).

use crate::defaults;
use crate::docs;
use crate::model::{Model, ModelInfo};
use crate::xml;
use std::path::{Path, PathBuf};

/// The generated files of an FMU (paths relative to the FMU root) and its GUID.
#[derive(Debug, Clone)]
pub struct Package {
    /// `modelIdentifier`.
    pub model_identifier: String,
    /// GUID of the XML.
    pub guid: String,
    /// `(relative path, content)`.
    pub files: Vec<(String, String)>,
}

/// The package files of `M` with the start values in `info` (compiled defaults or overridden).
pub fn package<M: Model>(info: &ModelInfo) -> Package {
    let (xml, guid) = xml::model_description::<M>(info);
    Package {
        model_identifier: info.model_identifier.clone(),
        files: vec![
            ("modelDescription.xml".into(), xml),
            (
                format!("resources/{}", defaults::DEFAULTS_FILE),
                defaults::render(info),
            ),
            (
                "documentation/index.html".into(),
                docs::index_html(info, &guid),
            ),
        ],
        guid,
    }
}

/// The model description of `M` with its compiled defaults.
pub fn default_model_description<M: Model>() -> String {
    xml::model_description::<M>(&M::info()).0
}

fn usage() -> String {
    "usage: describe --out DIR [--defaults FILE]...\n  writes modelDescription.xml, resources/defaults.txt and documentation/index.html into DIR\n  (--defaults: start values `name = value` that override the compiled defaults; several files\n  apply in order, e.g. an FMU's resources/defaults.txt and then new gains)".into()
}

/// Entry point of an FMU crate's `describe` binary. Returns the process exit code.
pub fn main<M: Model>() -> i32 {
    match run::<M>(std::env::args().skip(1).collect()) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn run<M: Model>(args: Vec<String>) -> Result<(), String> {
    let mut out: Option<PathBuf> = None;
    let mut overrides: Vec<PathBuf> = Vec::new();
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = Some(it.next().ok_or_else(usage)?.into()),
            "--defaults" => overrides.push(it.next().ok_or_else(usage)?.into()),
            "-h" | "--help" => {
                println!("{}", usage());
                return Ok(());
            }
            other => return Err(format!("unknown argument `{other}`\n{}", usage())),
        }
    }
    let out = out.ok_or_else(usage)?;
    let mut info = M::info();
    for path in &overrides {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        defaults::apply(&mut info, &text, &path.display().to_string())?;
    }
    let package = package::<M>(&info);
    write_files(&out, &package)?;
    println!("{} {}", package.model_identifier, package.guid);
    Ok(())
}

/// Write the package files under `dir`.
pub fn write_files(dir: &Path, package: &Package) -> Result<(), String> {
    for (rel, content) in &package.files {
        let path = dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        }
        std::fs::write(&path, content)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

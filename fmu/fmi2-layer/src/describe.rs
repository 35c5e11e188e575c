//! The packaging inputs of an FMU, generated from the model: `modelDescription.xml`,
//! `resources/defaults.txt`, the model's own resource files ([`Model::resource_files`], e.g.
//! `resources/robot.json`) and `documentation/index.html` — plus a tiny command-line entry point
//! that each FMU crate ships as its `describe` binary (used by `faultpid fmu build`).

use crate::defaults;
use crate::docs;
use crate::model::{Model, ModelInfo};
use crate::resources::Resources;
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

/// The package files of `M` set up as `setup`, with the start values in `info` (its defaults
/// or overridden).
pub fn package<M: Model>(setup: &M::Setup, info: &ModelInfo) -> Package {
    let (xml, guid) = xml::model_description::<M>(setup, info);
    let mut files = vec![
        ("modelDescription.xml".into(), xml),
        (
            format!("resources/{}", defaults::DEFAULTS_FILE),
            defaults::render(info),
        ),
        (
            "documentation/index.html".into(),
            docs::index_html(info, &guid),
        ),
    ];
    for (name, content) in M::resource_files(setup) {
        files.push((format!("resources/{name}"), content));
    }
    Package {
        model_identifier: info.model_identifier.clone(),
        files,
        guid,
    }
}

/// The model description of `M` with its compiled defaults (no resource directory).
pub fn default_model_description<M: Model>() -> Result<String, String> {
    let setup = M::setup(&Resources::none())?;
    Ok(xml::model_description::<M>(&setup, &M::info(&setup)).0)
}

fn usage() -> String {
    "usage: describe --out DIR [--resources RES] [--defaults FILE]...\n  writes modelDescription.xml, resources/defaults.txt, the model's resource files (robot.json)\n  and documentation/index.html into DIR\n  (--resources: the directory holding the model's description, e.g. robot.json, as an FMU's\n  resources/ would; without it the compiled default (the paper's robot);\n  --defaults: start values `name = value` that override the model's defaults; several files\n  apply in order, e.g. an FMU's resources/defaults.txt and then new gains)".into()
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
    let mut resources = Resources::none();
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = Some(it.next().ok_or_else(usage)?.into()),
            "--defaults" => overrides.push(it.next().ok_or_else(usage)?.into()),
            "--resources" => resources = Resources::at(it.next().ok_or_else(usage)?),
            "-h" | "--help" => {
                println!("{}", usage());
                return Ok(());
            }
            other => return Err(format!("unknown argument `{other}`\n{}", usage())),
        }
    }
    let out = out.ok_or_else(usage)?;
    let setup = M::setup(&resources)?;
    let mut info = M::info(&setup);
    for path in &overrides {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        defaults::apply(&mut info, &text, &path.display().to_string())?;
    }
    let package = package::<M>(&setup, &info);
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

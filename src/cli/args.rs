//! Shared argument parsing: configs, gain triples, fault specs.

use anyhow::{Context, Result, anyhow};
use faultpid::config::Config;
use faultpid::faults::FaultSpec;
use std::path::Path;

/// Load the config file, or the built-in default case when none is given.
pub fn load_config(path: Option<&Path>) -> Result<Config> {
    match path {
        Some(p) => Ok(Config::from_file(p)?),
        None => Ok(Config::default()),
    }
}

/// Parse `a,b,…` into one number per joint of an `n`-joint robot; `flag` names the option in
/// errors.
pub fn parse_joint_values(text: &str, flag: &str, n: usize) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(anyhow!(
            "{flag}: expected {n} comma-separated numbers (one per joint of the robot), got `{text}`"
        ));
    }
    parts
        .iter()
        .map(|part| {
            part.parse()
                .with_context(|| format!("{flag}: `{part}` is not a number"))
        })
        .collect()
}

/// The unsupported joint count as an error (the dispatch's `else`).
pub fn unsupported_dof(n: usize) -> anyhow::Error {
    anyhow!(
        "the robot has {n} joints; faultpid supports 1 to {}",
        faultpid::robot::MAX_DOF
    )
}

/// Parse a `--fault` argument `kind:key=value,key=value` (or `none`) into a fault spec.
///
/// The keys are those of a `[[faults]]` table in the config file; values are numbers, booleans,
/// or else strings. The spec goes through the same deserialiser as the file, so errors match.
pub fn parse_fault(text: &str, index: usize) -> Result<FaultSpec> {
    let (kind, rest) = text.split_once(':').unwrap_or((text, ""));
    let mut table = toml::Table::new();
    table.insert("kind".into(), toml::Value::String(kind.trim().to_string()));
    for pair in rest.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, value) = pair
            .split_once('=')
            .ok_or_else(|| anyhow!("--fault[{index}]: `{pair}` is not key=value (in `{text}`)"))?;
        table.insert(key.trim().to_string(), literal(value.trim()));
    }
    let value = toml::Value::Table(table);
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let at = if path == "." {
            String::new()
        } else {
            format!(".{path}")
        };
        anyhow!("--fault[{index}]{at}: {} (in `{text}`)", e.into_inner())
    })
}

fn literal(text: &str) -> toml::Value {
    if let Ok(i) = text.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = text.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = text.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(text.to_string())
    }
}

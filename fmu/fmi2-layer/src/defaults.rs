//! The FMU's start values as shipped in `resources/defaults.txt`, and the resource location URI.
//!
//! Single source of defaults: the binary starts from the model's compiled table, then applies
//! `resources/defaults.txt` if the FMU has one; the XML generator renders the same numbers, and
//! the GUID is a hash of that XML. A packaging step (e.g. a tuner) can therefore rewrite the
//! defaults file and the XML together without recompiling, and an FMU whose XML and defaults file
//! disagree fails `fmi2Instantiate` with a GUID mismatch instead of running with other values.

use crate::model::ModelInfo;
use std::path::PathBuf;

/// Name of the defaults file inside `resources/`.
pub const DEFAULTS_FILE: &str = "defaults.txt";

/// Format a start value exactly (shortest representation that reads back to the same bits).
pub fn format_value(v: f64) -> String {
    if v == 0.0 && v.is_sign_negative() {
        return "-0".into();
    }
    format!("{v}")
}

/// Render the defaults file for the start values in `info`.
pub fn render(info: &ModelInfo) -> String {
    let mut out = format!(
        "# Start values of {} (read by the binary at fmi2Instantiate).\n\
         # modelDescription.xml carries the same numbers, and its GUID is a hash of that XML:\n\
         # change both together (faultpid's packaging does), or fmi2Instantiate reports a GUID mismatch.\n",
        info.model_identifier
    );
    for v in &info.variables {
        if let Some(s) = v.start {
            out.push_str(&format!("{} = {}\n", v.name, format_value(s)));
        }
    }
    out
}

/// Apply a defaults file to the start values of `info`; errors name the line.
pub fn apply(info: &mut ModelInfo, text: &str, origin: &str) -> Result<(), String> {
    let mut seen = vec![false; info.variables.len()];
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |m: String| format!("{origin}, line {}: {m}", n + 1);
        let (name, value) = line
            .split_once('=')
            .ok_or_else(|| err(format!("expected `name = value`, got `{line}`")))?;
        let (name, value) = (name.trim(), value.trim());
        let vr = info
            .vr(name)
            .ok_or_else(|| err(format!("unknown variable `{name}`")))? as usize;
        if info.variables[vr].start.is_none() {
            return Err(err(format!(
                "`{name}` has no start value (it is calculated)"
            )));
        }
        if std::mem::replace(&mut seen[vr], true) {
            return Err(err(format!("`{name}` appears twice")));
        }
        let v: f64 = value
            .parse()
            .map_err(|_| err(format!("`{value}` is not a number")))?;
        if !v.is_finite() {
            return Err(err(format!("`{name}` must be finite, got {value}")));
        }
        info.variables[vr].check_value(v).map_err(err)?;
        info.variables[vr].start = Some(v);
    }
    Ok(())
}

/// Decode `%XX` escapes of a URI path.
fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape in `{s}`"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("`{s}` is not UTF-8 after percent-decoding"))
}

/// The directory of an `fmuResourceLocation` URI: `file:///abs`, `file:/abs`,
/// `file://localhost/abs`, with or without a trailing slash, percent-encoded or not.
pub fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("fmuResourceLocation `{uri}` is not a file: URI"))?;
    let path = if let Some(authority_and_path) = rest.strip_prefix("//") {
        let (host, path) = match authority_and_path.find('/') {
            Some(i) => authority_and_path.split_at(i),
            None => (authority_and_path, ""),
        };
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "fmuResourceLocation `{uri}` names host `{host}`: only local files are supported"
            ));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "fmuResourceLocation `{uri}` is not an absolute path"
        ));
    }
    Ok(PathBuf::from(percent_decode(path)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_uri_form_importers_send_is_understood() {
        for uri in [
            "file:///tmp/x%20y/resources",
            "file:///tmp/x%20y/resources/",
            "file:/tmp/x y/resources",
            "file://localhost/tmp/x%20y/resources",
        ] {
            let dir = resource_dir(uri).unwrap();
            assert_eq!(
                dir.components().collect::<Vec<_>>(),
                PathBuf::from("/tmp/x y/resources")
                    .components()
                    .collect::<Vec<_>>(),
                "{uri}"
            );
        }
        assert!(resource_dir("http://example.invalid/r").is_err());
        assert!(resource_dir("file://server/share").is_err());
        assert!(resource_dir("file:relative").is_err());
        assert!(resource_dir("file:///bad%zz").is_err());
    }

    #[test]
    fn values_round_trip_exactly() {
        for v in [
            0.1,
            -0.0,
            1.0 / 3.0,
            1e-300,
            6.02e23,
            std::f64::consts::FRAC_PI_2,
        ] {
            let back: f64 = format_value(v).parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits());
        }
    }
}

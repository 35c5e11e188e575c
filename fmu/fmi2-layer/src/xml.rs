//! `modelDescription.xml` generated from the model's variable table, and its GUID.
//!
//! The output is deterministic (no time stamp): the same table and start values give the same
//! bytes. The GUID is a 128-bit FNV-1a hash of the document rendered with an empty GUID, so any
//! change of the XML — a start value, a unit, a description — changes the GUID, and the binary,
//! which renders the same document from the start values it loaded, can check the GUID it is
//! instantiated with. A model's resource-borne description (`ModelInfo::fingerprint`, e.g. the
//! robot of `resources/robot.json`) is hashed with it, so the GUID covers it too. (FNV-1a is not cryptographic; it detects mismatches, not forgeries.)

use crate::defaults::format_value;
use crate::logger::CATEGORIES;
use crate::model::{BASE_UNITS, Causality, Model, ModelInfo, VariableType};
use crate::structure::{self, Structure};
use std::fmt::Write;

/// Escape text for an XML attribute value.
fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

/// 128-bit FNV-1a.
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h = OFFSET;
    for b in bytes {
        h ^= *b as u128;
        h = h.wrapping_mul(PRIME);
    }
    h
}

/// A hash formatted as a GUID `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn guid_string(h: u128) -> String {
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

const GUID_PLACEHOLDER: &str = "guid=\"\"";

fn deps(list: &[u32]) -> String {
    list.iter()
        .map(|vr| (vr + 1).to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

fn render(info: &ModelInfo, structure: &Structure, guid: &str) -> String {
    let mut x = String::with_capacity(32 * 1024);
    let flags = "canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
                 canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"";
    let id = esc(&info.model_identifier);
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" {guid} description=\"{}\" \
         version=\"{}\" generationTool=\"faultpid {} (fmi2-layer)\" \
         variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">",
        esc(&info.model_name),
        esc(&info.description),
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(x, "  <ModelExchange modelIdentifier=\"{id}\" {flags}/>");
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" {flags}/>"
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &info.units {
        let mut base = String::new();
        for (name, e) in BASE_UNITS.iter().zip(u.exponents) {
            if e != 0 {
                let _ = write!(base, " {name}=\"{e}\"");
            }
        }
        let _ = writeln!(
            x,
            "    <Unit name=\"{}\">\n      <BaseUnit{base}/>\n    </Unit>",
            esc(u.name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    for (name, description) in CATEGORIES {
        let _ = writeln!(
            x,
            "    <Category name=\"{name}\" description=\"{}\"/>",
            esc(description)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let e = info.default_experiment;
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        format_value(e.start),
        format_value(e.stop),
        format_value(e.step)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in info.variables.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let _ = write!(
            x,
            "    <ScalarVariable name=\"{}\" valueReference=\"{i}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            esc(&v.name),
            esc(&v.description),
            v.causality.as_str(),
            v.variability.as_str()
        );
        if let Some(initial) = v.initial {
            let _ = write!(x, " initial=\"{}\"", initial.as_str());
        }
        let _ = write!(x, ">\n      <{}", v.value_type.as_str());
        match v.value_type {
            VariableType::Real => {
                if let Some(unit) = &v.unit {
                    let _ = write!(x, " unit=\"{}\"", esc(unit));
                }
                if let Some(start) = v.start {
                    let _ = write!(x, " start=\"{}\"", format_value(start));
                }
                if let Some(state) = v.derivative_of {
                    let _ = write!(x, " derivative=\"{}\"", state + 1);
                }
            }
            VariableType::Integer { min, max } => {
                // Start values of Integers are integral (checked by ModelInfo::check_types).
                if let Some(start) = v.start {
                    let _ = write!(x, " start=\"{}\"", start as i32);
                }
                if let Some(min) = min {
                    let _ = write!(x, " min=\"{min}\"");
                }
                if let Some(max) = max {
                    let _ = write!(x, " max=\"{max}\"");
                }
            }
        }
        let _ = writeln!(x, "/>\n    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for (tag, list) in [
        ("Outputs", &structure.outputs),
        ("Derivatives", &structure.derivatives),
        ("InitialUnknowns", &structure.initial_unknowns),
    ] {
        // The schema wants at least one Unknown in each list that is present.
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(x, "    <{tag}>");
        for (u, d) in list {
            let _ = writeln!(
                x,
                "      <Unknown index=\"{}\" dependencies=\"{}\"/>",
                u + 1,
                deps(d)
            );
        }
        let _ = writeln!(x, "    </{tag}>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// The model description of `M` (set up as `setup`) with the start values in `info`, and its
/// GUID: the hash of the document with an empty GUID followed by `info.fingerprint` (what the
/// model read from its resources), so a change of either changes the GUID.
pub fn model_description<M: Model>(setup: &M::Setup, info: &ModelInfo) -> (String, String) {
    debug_assert!(info.variables[0].causality == Causality::Independent);
    if let Err(e) = info.check_types() {
        panic!("model {}: {e}", info.model_identifier);
    }
    let structure = structure::detect::<M>(setup, info);
    let blank = render(info, &structure, GUID_PLACEHOLDER);
    let guid = guid_string(if info.fingerprint.is_empty() {
        fnv1a_128(blank.as_bytes())
    } else {
        fnv1a_128(format!("{blank}\0{}", info.fingerprint).as_bytes())
    });
    let xml = blank.replacen(GUID_PLACEHOLDER, &format!("guid=\"{guid}\""), 1);
    (xml, guid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_the_published_test_vectors() {
        // FNV-1a 128 of "" is the offset basis; of "a" the published value.
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
        assert_eq!(
            guid_string(0x0123456789abcdef0011223344556677),
            "{01234567-89ab-cdef-0011-223344556677}"
        );
    }
}

//! What the packaging reads from an FMU's `modelDescription.xml`: its GUID, its model identifier
//! and the names of its variables, parsed with quick-xml (not by string search: attribute order,
//! quoting and escapes are the XML's business).

use anyhow::{Context, Result, anyhow, bail};
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};

/// The parts of an FMI 2.0 model description the packaging checks against.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiModelDescription/@guid`.
    pub guid: String,
    /// `CoSimulation/@modelIdentifier` (the same as `ModelExchange`'s for faultpid's FMUs).
    pub model_identifier: String,
    /// `ScalarVariable/@name`, in value-reference order of the file.
    pub variables: Vec<String>,
}

/// The value of attribute `name` of `element`, unescaped.
fn attribute(element: &BytesStart<'_>, name: &str, origin: &str) -> Result<Option<String>> {
    for a in element.attributes() {
        let a = a.with_context(|| format!("{origin}: malformed attribute"))?;
        if a.key.as_ref() == name {
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .with_context(|| format!("{origin}: attribute `{name}` cannot be unescaped"))?;
            return Ok(Some(value.into_owned()));
        }
    }
    Ok(None)
}

impl ModelDescription {
    /// Parse `xml`; `origin` names the file in errors.
    pub fn parse(xml: &str, origin: &str) -> Result<ModelDescription> {
        let mut reader = quick_xml::Reader::from_str(xml);
        let (mut guid, mut model_identifier) = (None, None);
        let mut variables = Vec::new();
        loop {
            let event = reader
                .read_event()
                .with_context(|| format!("{origin}: not well-formed XML"))?;
            let element = match &event {
                Event::Start(e) | Event::Empty(e) => e,
                Event::Eof => break,
                _ => continue,
            };
            match element.name().as_ref() {
                "fmiModelDescription" => guid = attribute(element, "guid", origin)?,
                "CoSimulation" => model_identifier = attribute(element, "modelIdentifier", origin)?,
                "ScalarVariable" => variables.push(
                    attribute(element, "name", origin)?
                        .ok_or_else(|| anyhow!("{origin}: a ScalarVariable without a name"))?,
                ),
                _ => {}
            }
        }
        let Some(guid) = guid else {
            bail!("{origin}: no fmiModelDescription element with a guid");
        };
        Ok(ModelDescription {
            guid,
            model_identifier: model_identifier.ok_or_else(|| {
                anyhow!("{origin}: no CoSimulation element with a modelIdentifier")
            })?,
            variables,
        })
    }

    /// Whether the FMU has a variable called `name`.
    pub fn has_variable(&self, name: &str) -> bool {
        self.variables.iter().any(|v| v == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_guid_identifier_and_names_whatever_the_attribute_order() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{abc&amp;1}">
  <CoSimulation canHandleVariableCommunicationStepSize="true" modelIdentifier="faultpid_pid"/>
  <ModelVariables>
    <ScalarVariable valueReference="0" name="time" causality="independent"><Real/></ScalarVariable>
    <ScalarVariable name="KP[1]" valueReference="1"><Real start="1"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let md = ModelDescription::parse(xml, "test.xml").unwrap();
        assert_eq!(md.guid, "{abc&1}");
        assert_eq!(md.model_identifier, "faultpid_pid");
        assert_eq!(md.variables, ["time", "KP[1]"]);
        assert!(md.has_variable("KP[1]") && !md.has_variable("KP"));
    }

    #[test]
    fn a_description_without_guid_is_refused_by_name() {
        let err = ModelDescription::parse("<fmiModelDescription/>", "x/modelDescription.xml")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x/modelDescription.xml") && err.contains("guid"),
            "{err}"
        );
    }
}

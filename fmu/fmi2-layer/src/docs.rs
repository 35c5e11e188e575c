//! `documentation/index.html`: variables, equations, units and usage, generated from the table.

use crate::defaults::format_value;
use crate::model::{ModelInfo, VariableType};

fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

/// `Real`, or `Integer` with its bounds (`Integer 1..2`).
fn type_cell(t: VariableType) -> String {
    match t {
        VariableType::Real => "Real".into(),
        VariableType::Integer { min, max } => {
            let b = |x: Option<i32>| x.map(|x| x.to_string()).unwrap_or_default();
            match (min, max) {
                (None, None) => "Integer".into(),
                _ => format!("Integer {}..{}", b(min), b(max)),
            }
        }
    }
}

/// The documentation page of a model (self-contained HTML, no external resources).
pub fn index_html(info: &ModelInfo, guid: &str) -> String {
    let mut rows = String::new();
    for (vr, v) in info.variables.iter().enumerate() {
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&v.name),
            type_cell(v.value_type),
            v.causality.as_str(),
            v.variability.as_str(),
            v.unit.as_deref().map(esc).unwrap_or_default(),
            v.start.map(format_value).unwrap_or_default(),
            esc(&v.description)
        ));
    }
    let e = info.default_experiment;
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n\
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}\
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left}}\
code{{white-space:nowrap}}</style>\n</head>\n<body>\n\
<h1>{name}</h1>\n<p>{description}</p>\n\
<p>FMI 2.0, model exchange and co-simulation from one binary (<code>binaries/linux64/{id}.so</code>).\
 GUID <code>{guid}</code>. Default experiment: {start} s to {stop} s, step {step} s.</p>\n\
<h2>Equations</h2>\n{equations}\n\
<h2>Using it</h2>\n{usage}\n\
<h2>Start values and the GUID</h2>\n<p>The start values below are also in <code>resources/defaults.txt</code>, which the \
binary reads at <code>fmi2Instantiate</code>; the GUID is a hash of <code>modelDescription.xml</code>, and the binary \
recomputes it from the values it loaded. Editing one file without the other makes instantiation fail with a GUID \
mismatch instead of silently running other values.</p>\n\
<h2>Capabilities</h2>\n<ul><li>canGetAndSetFMUstate, canSerializeFMUstate (versioned byte format, no pointers)</li>\
<li>providesDirectionalDerivative (exact, dual numbers)</li><li>canHandleVariableCommunicationStepSize</li>\
<li>canNotUseMemoryManagementFunctions (the callbacks are never used)</li>\
<li>not supported: input interpolation, output derivatives, asynchronous steps, events</li></ul>\n\
<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th>\
<th>start</th><th>description</th></tr>\n{rows}</table>\n</body>\n</html>\n",
        name = esc(&info.model_name),
        description = esc(&info.description),
        id = esc(&info.model_identifier),
        start = format_value(e.start),
        stop = format_value(e.stop),
        step = format_value(e.step),
        equations = info.equations_html,
        usage = info.usage_html,
    )
}

//! The bundle's SSP 1.0 files: the system structure (`SystemStructure.ssd`: faults → plant ↔
//! PID) and the parameter sets (`.ssv`) of a case.
//!
//! Portable by construction: every connection names both its start and its end element (no
//! system-level connectors, which several SSP engines do not support), and parameters are bound
//! **per component** (`ssd:Component/ssd:ParameterBindings`, names as the FMU spells them),
//! which engines apply where some ignore a system-level binding. The bundle also writes one
//! system-level set (names `plant.X`, `pid.X`) beside the SSP for masters that take a parameter
//! set as an argument (fmpy's `simulate_ssp(parameter_set=…)`).

use super::parameters::{Component, Parameter, ParameterValue};
use quick_xml::escape::escape;

const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// Where a component's parameter set lives inside the SSP.
pub fn component_ssv_path(component: Component) -> String {
    format!("resources/{}.ssv", component.name())
}

/// An SSP 1.0 parameter set named `name` with `parameters` under the names `names` gives them;
/// `comment` says where they came from.
fn parameter_set(
    name: &str,
    comment: &str,
    parameters: &[&Parameter],
    names: impl Fn(&Parameter) -> String,
) -> String {
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssv:ParameterSet version=\"1.0\" name=\"{}\" xmlns:ssv=\"{SSV_NS}\">\n\
         <!-- {} -->\n  <ssv:Parameters>\n",
        escape(name),
        comment.replace("--", "- -")
    );
    for p in parameters {
        let value = match p.value {
            ParameterValue::Real(v) => format!("<ssv:Real value=\"{v:?}\"/>"),
            ParameterValue::Integer(v) => format!("<ssv:Integer value=\"{v}\"/>"),
        };
        out.push_str(&format!(
            "    <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>\n",
            escape(names(p))
        ));
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

/// The parameter set of one component (names as its FMU spells them).
pub fn component_ssv(parameters: &[Parameter], component: Component, comment: &str) -> String {
    let own: Vec<&Parameter> = parameters
        .iter()
        .filter(|p| p.component == component)
        .collect();
    parameter_set(component.name(), comment, &own, |p| p.name.clone())
}

/// The system-level parameter set of the plant's and the PID's parameters (names `plant.X`,
/// `pid.X`).
pub fn system_ssv(parameters: &[Parameter], comment: &str) -> String {
    let loop_parameters: Vec<&Parameter> = parameters
        .iter()
        .filter(|p| p.component != Component::Faults)
        .collect();
    parameter_set("kstar", comment, &loop_parameters, |p| {
        format!("{}.{}", p.component.name(), p.name)
    })
}

fn names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|j| format!("{prefix}[{j}]")).collect()
}

/// The FMU file of each component inside the SSP.
#[derive(Debug, Clone, Copy)]
pub struct Sources<'a> {
    /// The plant FMU.
    pub plant: &'a str,
    /// The PID FMU.
    pub pid: &'a str,
    /// The faults FMU.
    pub faults: &'a str,
}

/// `SystemStructure.ssd` for `n` joints: the faults FMU's outputs `phi_*[j]` to the plant, the
/// plant's readings `q_meas`, `qdot_meas` to the PID, the PID's `u` to the plant; each component
/// with its own parameter set ([`component_ssv_path`]); the default experiment runs from 0 to
/// `stop_time`.
pub fn ssd_xml(n: usize, sources: Sources<'_>, stop_time: f64) -> String {
    let faults: Vec<String> = ["phi_p", "phi_v", "phi_a"]
        .iter()
        .flat_map(|p| names(p, n))
        .collect();
    let readings: Vec<String> = [names("q_meas", n), names("qdot_meas", n)].concat();
    let plant_out: Vec<String> = [readings.clone(), names("q", n), names("qdot", n)].concat();
    let u = names("u", n);
    let connectors = |kind: &str, vars: &[String]| -> String {
        vars.iter()
            .map(|v| {
                format!(
                    "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>\n",
                    escape(v.as_str())
                )
            })
            .collect()
    };
    let component = |c: Component, source: &str, ports: String| {
        format!(
            "      <ssd:Component name=\"{name}\" source=\"{source}\" type=\"application/x-fmu-sharedlibrary\">\n\
        <ssd:Connectors>\n{ports}        </ssd:Connectors>\n\
        <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"{ssv}\"/>\n        </ssd:ParameterBindings>\n\
      </ssd:Component>\n",
            name = c.name(),
            source = escape(source),
            ssv = component_ssv_path(c),
        )
    };
    let mut elements = String::new();
    elements.push_str(&component(
        Component::Faults,
        sources.faults,
        connectors("output", &faults),
    ));
    elements.push_str(&component(
        Component::Plant,
        sources.plant,
        connectors("input", &u) + &connectors("input", &faults) + &connectors("output", &plant_out),
    ));
    elements.push_str(&component(
        Component::Pid,
        sources.pid,
        connectors("input", &readings) + &connectors("output", &u),
    ));
    let mut wiring = String::new();
    let mut link = |from: Component, to: Component, vars: &[String]| {
        for v in vars {
            wiring.push_str(&format!(
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{v}\" endElement=\"{}\" endConnector=\"{v}\"/>\n",
                from.name(),
                to.name()
            ));
        }
    };
    link(Component::Faults, Component::Plant, &faults);
    link(Component::Plant, Component::Pid, &readings);
    link(Component::Pid, Component::Plant, &u);
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
<ssd:SystemStructureDescription version=\"1.0\" name=\"faultpid_loop\" xmlns:ssc=\"{SSC}\" xmlns:ssd=\"{SSD_NS}\">\n\
  <ssd:System name=\"faultpid_loop\" description=\"faultpid: fault signals (faults) into the robot plant (plant), driven by the tuned fault-aware PID (pid)\">\n\
    <ssd:Elements>\n{elements}    </ssd:Elements>\n\
    <ssd:Connections>\n{wiring}    </ssd:Connections>\n\
  </ssd:System>\n  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{stop_time:?}\"/>\n</ssd:SystemStructureDescription>\n"
    )
}

//! A case's parameters as the FMUs name them: the start values `fmu build --config` ships, the
//! defaults a bundle's FMUs carry, and the SSP parameter sets.

use crate::config::{Config, RobotModel};
use crate::integrators::Method;

/// The gain rows of a synthesis result and of the PID FMU: `(result.json key, FMU name)`.
pub const GAIN_KEYS: [(&str, &str); 3] = [("kp", "KP"), ("kd", "KD"), ("ki", "KI")];

/// Which FMU a parameter belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// The robot plant.
    Plant,
    /// The fault-aware PID.
    Pid,
    /// The fault-injection FMU.
    Faults,
}

impl Component {
    /// Its component name in the bundle's SSP (`plant`, `pid`).
    pub fn name(self) -> &'static str {
        match self {
            Component::Plant => "plant",
            Component::Pid => "pid",
            Component::Faults => "faults",
        }
    }
}

/// A parameter value (Real or Integer, the two types the FMUs' parameters have).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParameterValue {
    /// A Real parameter.
    Real(f64),
    /// An Integer parameter.
    Integer(i32),
}

impl std::fmt::Display for ParameterValue {
    /// The value as `resources/defaults.txt` and the SSV write it (exact: the shortest form that
    /// round-trips).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParameterValue::Real(v) => write!(f, "{v:?}"),
            ParameterValue::Integer(v) => write!(f, "{v}"),
        }
    }
}

impl From<f64> for ParameterValue {
    fn from(v: f64) -> Self {
        ParameterValue::Real(v)
    }
}

/// One parameter of a case: the FMU it belongs to, its name there (`KP[1]`, `Fp[2,3]`) and its
/// value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The FMU.
    pub component: Component,
    /// The variable name, as the FMU spells it.
    pub name: String,
    /// The value.
    pub value: ParameterValue,
}

/// The plant FMU's `integrator` for a synthesis discretisation: RK4 with held inputs (2) for the
/// one-step schemes — for `sampled` the co-simulation at step τ is then the synthesis' game to
/// rounding — and the FMU's default AB4 (1) for `ab4`, whose start-up no co-simulation can
/// reproduce (docs/fmus.md, "The FMUs and the game").
pub fn plant_integrator(method: Method) -> i32 {
    match method {
        Method::Ab4 | Method::Reference => 1,
        Method::Rk4 | Method::Sampled | Method::SampledDelay => 2,
    }
}

/// `resources/robot.json` of a configuration's robot: what both FMUs read at `fmi2Instantiate`.
pub fn robot_json(config: &Config) -> String {
    serde_json::to_string_pretty(&config.robot_description())
        .expect("a robot description serialises to JSON")
        + "\n"
}

/// The parameters of case `c` with the gains `gains` (`[KP, KD, KI]`, one entry per joint each).
pub fn case_parameters(c: &Config, gains: &[Vec<f64>]) -> Vec<Parameter> {
    use Component::{Pid, Plant};
    let mut p = Vec::new();
    let mut push = |component, name: String, value: ParameterValue| {
        p.push(Parameter {
            component,
            name,
            value,
        })
    };
    for (row, (_, name)) in gains.iter().zip(GAIN_KEYS) {
        for (j, k) in row.iter().enumerate() {
            push(Pid, format!("{name}[{}]", j + 1), (*k).into());
        }
    }
    for (j, v) in c.controller.q_ref.iter().enumerate() {
        push(Pid, format!("q_ref[{}]", j + 1), (*v).into());
    }
    // Robot constants are FMU parameters only for the closed-form robot; a URDF robot's stay in
    // resources/robot.json.
    if c.robot.model == RobotModel::Cylindrical {
        let r = c.robot.cylindrical;
        for (name, v) in [("m2", r.m2), ("m3", r.m3), ("g", r.g)] {
            push(Pid, name.into(), v.into());
        }
        for (name, v) in [
            ("L2", r.l2),
            ("L3", r.l3),
            ("LA", r.la),
            ("m2", r.m2),
            ("m3", r.m3),
            ("I1", r.i1),
            ("g", r.g),
        ] {
            push(Plant, name.into(), v.into());
        }
    }
    for (name, m) in [
        ("Fp", &c.channels.fp),
        ("Fv", &c.channels.fv),
        ("Fa", &c.channels.fa),
    ] {
        for (i, row) in m.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                push(Plant, format!("{name}[{},{}]", i + 1, j + 1), (*v).into());
            }
        }
    }
    for (j, v) in c.initial.q0.iter().enumerate() {
        push(Plant, format!("q0[{}]", j + 1), (*v).into());
    }
    for (j, v) in c.initial.qdot0.iter().enumerate() {
        push(Plant, format!("qdot0[{}]", j + 1), (*v).into());
    }
    push(
        Plant,
        "h".into(),
        (c.horizon.tf / c.horizon.steps as f64).into(),
    );
    push(
        Plant,
        "integrator".into(),
        ParameterValue::Integer(plant_integrator(c.integrator.method)),
    );
    p
}

/// The parameters of one FMU as `name = value` lines, the format of `resources/defaults.txt`
/// (and of the describe binaries' `--defaults`), under a comment naming where they came from.
pub fn defaults_text(parameters: &[Parameter], component: Component, origin: &str) -> String {
    let mut out = format!("# start values of {origin}\n");
    for p in parameters.iter().filter(|p| p.component == component) {
        out.push_str(&format!("{} = {}\n", p.name, p.value));
    }
    out
}

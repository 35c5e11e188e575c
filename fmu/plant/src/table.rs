//! The plant's variable table as a function of the robot: `n` joints with their kinds and names
//! (from `resources/robot.json`), value references computed from `n` ([`Layout`]), units by
//! joint kind, descriptions naming the joint. The robot constants are parameters only for the
//! closed-form cylindrical robot (`L2 … g`, Table 2); a URDF robot's constants stay in
//! `resources/robot.json`. Defaults for the paper's robot come from the core library's default
//! case (`faultpid::config::Config::default()`), so the FMU and `faultpid simulate` start from
//! the same numbers; `faultpid fmu build --config` ships a configuration's values in
//! `resources/defaults.txt`.

// Loops run over joint numbers and index several per-joint arrays (units, defaults) at once.
#![allow(clippy::needless_range_loop)]
use crate::cosim::Integrator;
use crate::robot_resource::{self, Joints, RobotDescription};
use faultpid::config::Config;
use faultpid::robot::CylindricalParams;
use fmi2_layer::model::{Causality as C, Initial as I, Variability as V};
use fmi2_layer::{DefaultExperiment, ModelInfo, Variable, VariableType, units};

/// The cylindrical robot's constants as parameters: name, description, unit (value-reference
/// order, right after `time`).
pub const CYLINDRICAL_PARAMETERS: [(&str, &str, &str); 7] = [
    ("L2", "Length of link 2", "m"),
    ("L3", "Length of link 3", "m"),
    ("LA", "Length of the vertical column carrying link 2", "m"),
    ("m2", "Mass of link 2", "kg"),
    ("m3", "Mass of link 3", "kg"),
    (
        "I1",
        "Moment of inertia of link 1 about the vertical axis",
        "kg.m2",
    ),
    ("g", "Gravitational acceleration", "m/s2"),
];

/// The constants in the order of [`CYLINDRICAL_PARAMETERS`].
pub fn cylindrical_values(p: &CylindricalParams) -> [f64; 7] {
    [p.l2, p.l3, p.la, p.m2, p.m3, p.i1, p.g]
}

/// The constants from values in the order of [`CYLINDRICAL_PARAMETERS`].
pub fn cylindrical_from(v: &[f64]) -> CylindricalParams {
    CylindricalParams {
        l2: v[0],
        l3: v[1],
        la: v[2],
        m2: v[3],
        m3: v[4],
        i1: v[5],
        g: v[6],
    }
}

/// Value references of the plant's variables for `n` joints (`time` is 0): the robot constants
/// (if parameters), `Fp`, `Fv`, `Fa` (n×n, row-major), `q0`, `qdot0`, `h`, `integrator`, the
/// inputs `u`, `phi_p`, `phi_v`, `phi_a`, the outputs `q`, `qdot`, `q_meas`, `qdot_meas`, the
/// derivatives `der(q)`, `der(qdot)`; each per-joint block holds joints 1..n in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of joints.
    pub n: usize,
    /// Number of robot-constant parameters (7 for the cylindrical robot, else 0).
    pub robot_parameters: usize,
}

impl Layout {
    /// The layout of `n` joints with `robot_parameters` robot constants.
    pub const fn new(n: usize, robot_parameters: usize) -> Self {
        Layout {
            n,
            robot_parameters,
        }
    }
    /// The layout of the paper's cylindrical robot (3 joints, 7 constants).
    pub const fn cylindrical() -> Self {
        Layout::new(3, CYLINDRICAL_PARAMETERS.len())
    }
    /// First robot constant (`L2`).
    pub const fn robot(&self) -> usize {
        1
    }
    /// `Fp[1,1]`.
    pub const fn fp(&self) -> usize {
        1 + self.robot_parameters
    }
    /// `Fv[1,1]`.
    pub const fn fv(&self) -> usize {
        self.fp() + self.n * self.n
    }
    /// `Fa[1,1]`.
    pub const fn fa(&self) -> usize {
        self.fv() + self.n * self.n
    }
    /// `q0[1]`.
    pub const fn q0(&self) -> usize {
        self.fa() + self.n * self.n
    }
    /// `qdot0[1]`.
    pub const fn qdot0(&self) -> usize {
        self.q0() + self.n
    }
    /// `h`: internal co-simulation step.
    pub const fn h(&self) -> usize {
        self.qdot0() + self.n
    }
    /// `integrator` (Integer parameter).
    pub const fn integrator(&self) -> usize {
        self.h() + 1
    }
    /// `u[1]` (input).
    pub const fn u(&self) -> usize {
        self.integrator() + 1
    }
    /// `phi_p[1]` (input).
    pub const fn phi_p(&self) -> usize {
        self.u() + self.n
    }
    /// `phi_v[1]` (input).
    pub const fn phi_v(&self) -> usize {
        self.phi_p() + self.n
    }
    /// `phi_a[1]` (input).
    pub const fn phi_a(&self) -> usize {
        self.phi_v() + self.n
    }
    /// `q[1]` (state, output).
    pub const fn q(&self) -> usize {
        self.phi_a() + self.n
    }
    /// `qdot[1]` (state, output).
    pub const fn qdot(&self) -> usize {
        self.q() + self.n
    }
    /// `q_meas[1]` (output).
    pub const fn q_meas(&self) -> usize {
        self.qdot() + self.n
    }
    /// `qdot_meas[1]` (output).
    pub const fn qdot_meas(&self) -> usize {
        self.q_meas() + self.n
    }
    /// `der(q[1])`.
    pub const fn der_q(&self) -> usize {
        self.qdot_meas() + self.n
    }
    /// `der(qdot[1])`.
    pub const fn der_qdot(&self) -> usize {
        self.der_q() + self.n
    }
    /// Number of variables.
    pub const fn len(&self) -> usize {
        self.der_qdot() + self.n
    }
    /// Never empty (`time` at least); for clippy's `len_without_is_empty`.
    pub const fn is_empty(&self) -> bool {
        false
    }
}

/// What a plant instance is set up from: the robot of `resources/robot.json`, its joints and the
/// value references they imply.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantSetup {
    /// The robot.
    pub robot: RobotDescription,
    /// Its joints (kinds, names).
    pub joints: Joints,
    /// The value references.
    pub layout: Layout,
}

impl PlantSetup {
    /// The setup of `robot`.
    pub fn new(robot: RobotDescription) -> PlantSetup {
        let joints = Joints::of(&robot);
        let robot_parameters = match robot {
            RobotDescription::Cylindrical(_) => CYLINDRICAL_PARAMETERS.len(),
            RobotDescription::Urdf(_) => 0,
        };
        PlantSetup {
            layout: Layout::new(joints.n(), robot_parameters),
            joints,
            robot,
        }
    }

    /// The paper's robot (no resource directory).
    pub fn paper() -> PlantSetup {
        PlantSetup::new(robot_resource::default_robot())
    }
}

/// Start values the table is built with: the core's default case for the paper's robot, neutral
/// values (`Fp = Fv = I`, `Fa = 0`, `q0 = qdot0 = 0`) otherwise.
struct Starts {
    fp: Vec<Vec<f64>>,
    fv: Vec<Vec<f64>>,
    fa: Vec<Vec<f64>>,
    q0: Vec<f64>,
    qdot0: Vec<f64>,
    tau: f64,
    tf: f64,
}

fn identity(n: usize, scale: f64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { scale } else { 0.0 }).collect())
        .collect()
}

fn starts(setup: &PlantSetup) -> Starts {
    let config = Config::default();
    let n = setup.layout.n;
    let default = Starts {
        fp: identity(n, 1.0),
        fv: identity(n, 1.0),
        fa: identity(n, 0.0),
        q0: vec![0.0; n],
        qdot0: vec![0.0; n],
        tau: config.horizon.tf / config.horizon.steps as f64,
        tf: config.horizon.tf,
    };
    match setup.robot {
        RobotDescription::Cylindrical(_) => Starts {
            fp: config.channels.fp.clone(),
            fv: config.channels.fv.clone(),
            fa: config.channels.fa.clone(),
            q0: config.initial.q0.to_vec(),
            qdot0: config.initial.qdot0.to_vec(),
            ..default
        },
        RobotDescription::Urdf(_) => default,
    }
}

/// The variable table of a setup with its default start values.
pub fn info(setup: &PlantSetup) -> ModelInfo {
    let s = starts(setup);
    let l = setup.layout;
    let joints = &setup.joints;
    let n = l.n;
    let pos = joints.position_units();
    let vel = joints.velocity_units();
    let eff = joints.effort_units();
    let label = |j: usize| joints.label(j);

    let mut vars = vec![Variable::time()];
    match &setup.robot {
        RobotDescription::Cylindrical(p) => {
            for ((name, description, unit), value) in
                CYLINDRICAL_PARAMETERS.iter().zip(cylindrical_values(p))
            {
                vars.push(Variable::real_parameter(*name, *description, unit, value));
            }
        }
        RobotDescription::Urdf(_) => {}
    }
    for (name, rows, what, units_of) in [
        (
            "Fp",
            &s.fp,
            "position sensor fault channel: q_meas = q + Fp*phi_p",
            &pos,
        ),
        (
            "Fv",
            &s.fv,
            "velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v",
            &vel,
        ),
        (
            "Fa",
            &s.fa,
            "actuator fault channel: applied force = u + Fa*phi_a",
            &eff,
        ),
    ] {
        for i in 0..n {
            for j in 0..n {
                vars.push(Variable::real_parameter(
                    format!("{name}[{},{}]", i + 1, j + 1),
                    format!("Entry ({},{}) of the {what}", i + 1, j + 1),
                    units::ratio(units_of[i], units_of[j]),
                    rows[i][j],
                ));
            }
        }
    }
    for j in 0..n {
        vars.push(Variable::real_parameter(
            format!("q0[{}]", j + 1),
            format!("Initial position of {}", label(j)),
            pos[j],
            s.q0[j],
        ));
    }
    for j in 0..n {
        vars.push(Variable::real_parameter(
            format!("qdot0[{}]", j + 1),
            format!("Initial velocity of {}", label(j)),
            vel[j],
            s.qdot0[j],
        ));
    }
    vars.push(Variable::real_parameter(
        "h",
        "Internal co-simulation step of the integrator selected by the parameter integrator; any communication step works",
        "s",
        s.tau,
    ));
    vars.push(Variable {
        name: "integrator".into(),
        description: Integrator::DESCRIPTION.into(),
        causality: C::Parameter,
        variability: V::Fixed,
        initial: Some(I::Exact),
        value_type: VariableType::Integer {
            min: Some(Integrator::MIN as i32),
            max: Some(Integrator::MAX as i32),
        },
        unit: None,
        start: Some(Integrator::default() as i32 as f64),
        derivative_of: None,
    });
    let input = |name: String, description: String, unit: &str| {
        Variable::real(
            name,
            description,
            C::Input,
            V::Continuous,
            None,
            unit,
            Some(0.0),
        )
    };
    for j in 0..n {
        vars.push(input(
            format!("u[{}]", j + 1),
            format!(
                "Commanded {} on {}",
                if eff[j] == "N.m" { "torque" } else { "force" },
                label(j)
            ),
            eff[j],
        ));
    }
    for (group, what, unit_of) in [
        ("p", "position sensor", &pos),
        ("v", "velocity sensor", &vel),
        ("a", "actuator", &eff),
    ] {
        for j in 0..n {
            vars.push(input(
                format!("phi_{group}[{}]", j + 1),
                format!("Fault signal {} of the {what} channel", j + 1),
                unit_of[j],
            ));
        }
    }
    let output = |name: String, description: String, unit: &str| {
        Variable::real(
            name,
            description,
            C::Output,
            V::Continuous,
            Some(I::Calculated),
            unit,
            None,
        )
    };
    for j in 0..n {
        vars.push(output(
            format!("q[{}]", j + 1),
            format!("True position of {}; a state, starting at q0", label(j)),
            pos[j],
        ));
    }
    for j in 0..n {
        vars.push(output(
            format!("qdot[{}]", j + 1),
            format!("True velocity of {}; a state, starting at qdot0", label(j)),
            vel[j],
        ));
    }
    for j in 0..n {
        vars.push(output(
            format!("q_meas[{}]", j + 1),
            format!("Position sensor reading of {}: q + Fp*phi_p", label(j)),
            pos[j],
        ));
    }
    for j in 0..n {
        vars.push(output(
            format!("qdot_meas[{}]", j + 1),
            format!("Velocity sensor reading of {}: qdot + Fv*phi_v", label(j)),
            vel[j],
        ));
    }
    let derivative = |name: String, description: String, unit: &str, of: usize| {
        let mut v = Variable::real(
            name,
            description,
            C::Local,
            V::Continuous,
            Some(I::Calculated),
            unit,
            None,
        );
        v.derivative_of = Some(of as u32);
        v
    };
    for j in 0..n {
        vars.push(derivative(
            format!("der(q[{}])", j + 1),
            format!("Derivative of q[{}]", j + 1),
            vel[j],
            l.q() + j,
        ));
    }
    for j in 0..n {
        vars.push(derivative(
            format!("der(qdot[{}])", j + 1),
            format!("Acceleration of {}", label(j)),
            units::acceleration(pos[j]),
            l.qdot() + j,
        ));
    }
    debug_assert_eq!(vars.len(), l.len());

    let units = units::table(vars.iter().filter_map(|v| v.unit.as_deref()));
    let (model_name, description, equations) = match &setup.robot {
        RobotDescription::Cylindrical(_) => (
            "faultpid robot plant (3-DOF cylindrical manipulator with fault channels)".to_string(),
            "3-DOF cylindrical robot (rotary, vertical prismatic, horizontal prismatic) of Milic, Kasac, Lukas (Sensors 2023) with position/velocity sensor and actuator fault channels".to_string(),
            CYLINDRICAL_EQUATIONS.to_string(),
        ),
        RobotDescription::Urdf(_) => (
            format!("faultpid robot plant ({n}-DOF serial chain from a URDF, with fault channels)"),
            format!(
                "{n}-DOF serial manipulator (joints {}) read from resources/robot.json, with position/velocity sensor and actuator fault channels",
                joints.names.join(", ")
            ),
            CHAIN_EQUATIONS.to_string(),
        ),
    };
    ModelInfo {
        model_name,
        model_identifier: "faultpid_plant".into(),
        description,
        variables: vars,
        units,
        default_experiment: DefaultExperiment {
            start: 0.0,
            stop: s.tf,
            step: s.tau,
        },
        states: (l.q()..l.q() + 2 * n).map(|v| v as u32).collect(),
        equations_html: equations,
        usage_html: usage(n),
        fingerprint: robot_resource::canonical_json(&setup.robot),
    }
}

const CHAIN_EQUATIONS: &str =
    "<p>The serial chain of <code>resources/robot.json</code> (reduced from a URDF to its
movable joints; masses, inertias, axes and joint damping are in that file, covered by the GUID).
M, C and g are computed by the core library's recursive Newton-Euler / composite-rigid-body
algorithms.</p>
<pre>
M(q)*der(qdot) + C(q,qdot)*qdot + g(q) + D*qdot = u + Fa*phi_a,   der(q) = qdot
q_meas    = q    + Fp*phi_p
qdot_meas = qdot + Fv*phi_v
</pre>";

const CYLINDRICAL_EQUATIONS: &str =
    "<p>Joints: q[1] rotary [rad], q[2] vertical prismatic [m], q[3] horizontal prismatic [m].</p>
<pre>
p     = I1 + L2*L3*m3 + L2^2*m3 + (LA^2*m2 + L3^2*m3)/3
M(q)  = diag( p + (L3*m3 + 2*L2*m3)*q3 + m3*q3^2 ,  m2 + m3 ,  m3 )
h(q3) = L3*m3 + 2*L2*m3 + 2*m3*q3
C(q,qdot)*qdot = [ h*qdot1*qdot3 ; 0 ; -h*qdot1^2/2 ]
g(q)  = [ 0 ; g*(m2 + m3) ; 0 ]

M(q)*der(qdot) + C(q,qdot)*qdot + g(q) = u + Fa*phi_a,   der(q) = qdot
q_meas    = q    + Fp*phi_p
qdot_meas = qdot + Fv*phi_v
</pre>
<p>Defaults: Table 2 of the paper (L2 = 0.5 m, L3 = 0.3 m, LA = 0.4 m, m2 = 2.5 kg, m3 = 1 kg,
I1 = 0.1 kg.m2, g = 9.81 m/s2), Fp = Fv = I, Fa = 0, q0 = qdot0 = 0. Units of Fp/Fv/Fa entries are
the ratio of the joint units they connect (1 on the diagonal).</p>";

fn usage(n: usize) -> String {
    format!("<p>Inputs u, phi_p, phi_v, phi_a default to 0. Connect u to a controller's output and
the controller's inputs to q_meas and qdot_meas (the PID FMU faultpid_pid uses exactly these names).</p>
<p><b>Co-simulation</b>: an internal fixed-step integrator with step h (default 1e-3 s), chosen by the
Integer parameter <code>integrator</code> (set it with fmi2SetInteger, or as a start value, before
initialization ends); inputs are held over a communication step. <code>integrator = 1</code> (default):
AB4 with RK4 start-up. A communication step that is a multiple of h takes that many AB4 steps and keeps the
AB4 history across fmi2DoStep calls (the history is part of the FMU state); any other step takes the full
internal steps, then one RK4 step to the communication point, and restarts the start-up from there.
<code>integrator = 2</code>: classical RK4 with the inputs held, one RK4 step per internal step (the same
rule for communication steps that are not multiples of h, nothing to restart): a one-step method, so a
co-simulation with it is exactly the sampled-data loop the master forms. <b>Model exchange</b>: states
q[1..{n}], qdot[1..{n}] with der(q[i]) and der(qdot[i]); no events; h and integrator do not apply. fmpy: <code>fmpy simulate faultpid_plant.fmu --interface-type ModelExchange --solver CVode
--relative-tolerance 1e-9</code>, or co-simulation with <code>--input-file</code> (columns time, u[1], ...,
phi_p[1], ...) and e.g. <code>--start-values integrator 2</code>.</p>")
}

//! The PID's variable table as a function of the robot (`resources/robot.json`): `n` joints with
//! their kinds and names, value references computed from `n` ([`Layout`]), units by joint kind.
//! For the paper's cylindrical robot the gravity-compensation constants `m2`, `m3`, `g` are
//! parameters (start values from the robot description); for a URDF robot the compensation
//! `g(q_meas)` comes from the description itself. Defaults for the paper's robot come from the
//! core's default case: the paper's set-point and initial gains K0.

// Loops run over joint numbers and index several per-joint arrays (units, defaults) at once.
#![allow(clippy::needless_range_loop)]
use crate::robot_resource::{self, Joints, RobotDescription};
use faultpid::config::Config;
use fmi2_layer::model::{Causality as C, Initial as I, Variability as V};
use fmi2_layer::{DefaultExperiment, ModelInfo, Variable, units};

/// The cylindrical robot's gravity-compensation constants as parameters: name, description, unit.
pub const CYLINDRICAL_PARAMETERS: [(&str, &str, &str); 3] = [
    (
        "m2",
        "Mass of link 2 (gravity compensation g(q) = [0, g*(m2 + m3), 0])",
        "kg",
    ),
    ("m3", "Mass of link 3 (gravity compensation)", "kg"),
    (
        "g",
        "Gravitational acceleration (gravity compensation)",
        "m/s2",
    ),
];

/// Value references of the PID's variables for `n` joints (`time` is 0): `KP`, `KD`, `KI`,
/// `q_ref`, the robot constants (if parameters), the inputs `q_meas`, `qdot_meas`, the output
/// `u`, the state `ups` and `der(ups)`; each per-joint block holds joints 1..n in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of joints.
    pub n: usize,
    /// Number of robot-constant parameters (3 for the cylindrical robot, else 0).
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
    /// The layout of the paper's cylindrical robot.
    pub const fn cylindrical() -> Self {
        Layout::new(3, CYLINDRICAL_PARAMETERS.len())
    }
    /// `KP[1]`.
    pub const fn kp(&self) -> usize {
        1
    }
    /// `KD[1]`.
    pub const fn kd(&self) -> usize {
        self.kp() + self.n
    }
    /// `KI[1]`.
    pub const fn ki(&self) -> usize {
        self.kd() + self.n
    }
    /// `q_ref[1]`.
    pub const fn q_ref(&self) -> usize {
        self.ki() + self.n
    }
    /// First robot constant (`m2`).
    pub const fn robot(&self) -> usize {
        self.q_ref() + self.n
    }
    /// `q_meas[1]` (input).
    pub const fn q_meas(&self) -> usize {
        self.robot() + self.robot_parameters
    }
    /// `qdot_meas[1]` (input).
    pub const fn qdot_meas(&self) -> usize {
        self.q_meas() + self.n
    }
    /// `u[1]` (output).
    pub const fn u(&self) -> usize {
        self.qdot_meas() + self.n
    }
    /// `ups[1]` (integral state).
    pub const fn ups(&self) -> usize {
        self.u() + self.n
    }
    /// `der(ups[1])`.
    pub const fn der_ups(&self) -> usize {
        self.ups() + self.n
    }
    /// Number of variables.
    pub const fn len(&self) -> usize {
        self.der_ups() + self.n
    }
    /// Never empty (`time` at least); for clippy's `len_without_is_empty`.
    pub const fn is_empty(&self) -> bool {
        false
    }
}

/// What a PID instance is set up from: the robot whose gravity it compensates, its joints and
/// the value references they imply.
#[derive(Debug, Clone, PartialEq)]
pub struct PidSetup {
    /// The robot.
    pub robot: RobotDescription,
    /// Its joints.
    pub joints: Joints,
    /// The value references.
    pub layout: Layout,
}

impl PidSetup {
    /// The setup of `robot`.
    pub fn new(robot: RobotDescription) -> PidSetup {
        let joints = Joints::of(&robot);
        let robot_parameters = match robot {
            RobotDescription::Cylindrical(_) => CYLINDRICAL_PARAMETERS.len(),
            RobotDescription::Urdf(_) => 0,
        };
        PidSetup {
            layout: Layout::new(joints.n(), robot_parameters),
            joints,
            robot,
        }
    }

    /// The paper's robot (no resource directory).
    pub fn paper() -> PidSetup {
        PidSetup::new(robot_resource::default_robot())
    }
}

/// The variable table of a setup with its default start values.
pub fn info(setup: &PidSetup) -> ModelInfo {
    let config = Config::default();
    let tau = config.horizon.tf / config.horizon.steps as f64;
    let l = setup.layout;
    let n = l.n;
    let joints = &setup.joints;
    let label = |j: usize| joints.label(j);
    let c = &config.controller;
    let (kp, kd, ki, q_ref) = match &setup.robot {
        RobotDescription::Cylindrical(_) => (
            c.kp.to_vec(),
            c.kd.to_vec(),
            c.ki.to_vec(),
            c.q_ref.to_vec(),
        ),
        // Neutral defaults; `faultpid fmu build --config` ships the configured case.
        RobotDescription::Urdf(_) => (vec![1.0; n], vec![1.0; n], vec![1.0; n], vec![0.0; n]),
    };
    let pos = joints.position_units();
    let vel = joints.velocity_units();
    let eff = joints.effort_units();

    let mut vars = vec![Variable::time()];
    for (k, (name, values, what)) in [
        ("KP", &kp, "Proportional gain"),
        ("KD", &kd, "Derivative gain"),
        ("KI", &ki, "Integral gain"),
    ]
    .into_iter()
    .enumerate()
    {
        for j in 0..n {
            vars.push(Variable::real_parameter(
                format!("{name}[{}]", j + 1),
                format!("{what} of {} (diagonal entry)", label(j)),
                units::gains(pos[j])[k],
                values[j],
            ));
        }
    }
    for j in 0..n {
        vars.push(Variable::real_parameter(
            format!("q_ref[{}]", j + 1),
            format!("Set-point of {}", label(j)),
            pos[j],
            q_ref[j],
        ));
    }
    match &setup.robot {
        RobotDescription::Cylindrical(p) => {
            for ((name, description, unit), value) in
                CYLINDRICAL_PARAMETERS.iter().zip([p.m2, p.m3, p.g])
            {
                vars.push(Variable::real_parameter(*name, *description, unit, value));
            }
        }
        RobotDescription::Urdf(_) => {}
    }
    for j in 0..n {
        vars.push(Variable::real(
            format!("q_meas[{}]", j + 1),
            format!("Measured position of {}", label(j)),
            C::Input,
            V::Continuous,
            None,
            pos[j],
            Some(0.0),
        ));
    }
    for j in 0..n {
        vars.push(Variable::real(
            format!("qdot_meas[{}]", j + 1),
            format!("Measured velocity of {}", label(j)),
            C::Input,
            V::Continuous,
            None,
            vel[j],
            Some(0.0),
        ));
    }
    for j in 0..n {
        vars.push(Variable::real(
            format!("u[{}]", j + 1),
            format!(
                "Control {} of {}: -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)",
                if eff[j] == "N.m" { "torque" } else { "force" },
                label(j)
            ),
            C::Output,
            V::Continuous,
            Some(I::Calculated),
            eff[j],
            None,
        ));
    }
    for j in 0..n {
        vars.push(Variable::real(
            format!("ups[{}]", j + 1),
            format!(
                "Integral of the measured position error of {}; a state",
                label(j)
            ),
            C::Local,
            V::Continuous,
            Some(I::Exact),
            units::integral(pos[j]),
            Some(0.0),
        ));
    }
    for j in 0..n {
        let mut v = Variable::real(
            format!("der(ups[{}])", j + 1),
            format!("q_meas[{0}] - q_ref[{0}]", j + 1),
            C::Local,
            V::Continuous,
            Some(I::Calculated),
            pos[j],
            None,
        );
        v.derivative_of = Some((l.ups() + j) as u32);
        vars.push(v);
    }
    debug_assert_eq!(vars.len(), l.len());
    let units = units::table(vars.iter().filter_map(|v| v.unit.as_deref()));
    let (description, equations) = match &setup.robot {
        RobotDescription::Cylindrical(_) => (
            "Decentralised PID with gravity compensation for the 3-DOF cylindrical robot, computed from the (possibly faulty) sensor readings".to_string(),
            CYLINDRICAL_EQUATIONS.to_string(),
        ),
        RobotDescription::Urdf(_) => (
            format!(
                "Decentralised PID with gravity compensation for the {n}-DOF serial chain of resources/robot.json (joints {}), computed from the (possibly faulty) sensor readings",
                joints.names.join(", ")
            ),
            "<pre>
u         = -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)
der(ups)  = q_meas - q_ref,        ups(0) = 0
</pre>
<p>g(q) is the gravity vector of the robot in resources/robot.json (the plant FMU's robot),
evaluated at the measured position.</p>"
                .to_string(),
        ),
    };
    ModelInfo {
        model_name: "faultpid fault-aware PID (gravity-compensated, driven by sensor readings)"
            .into(),
        model_identifier: "faultpid_pid".into(),
        description,
        variables: vars,
        units,
        default_experiment: DefaultExperiment {
            start: 0.0,
            stop: config.horizon.tf,
            step: tau,
        },
        states: (l.ups()..l.ups() + n).map(|v| v as u32).collect(),
        equations_html: equations,
        usage_html: usage(n),
        fingerprint: robot_resource::canonical_json(&setup.robot),
    }
}

const CYLINDRICAL_EQUATIONS: &str = "<pre>
u         = -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)
der(ups)  = q_meas - q_ref,        ups(0) = 0 (start value, settable before initialization)
g(q)      = [ 0 ; g*(m2 + m3) ; 0 ]   (the cylindrical robot's gravity vector)
</pre>
<p>KP, KD, KI are the diagonals of the gain matrices. Compiled defaults: the paper's initial gains
K0 = KP (120, 100, 50), KD (110, 50, 30), KI (50, 50, 20) and set-point q_ref = (pi/2, 0.2, 0.1).
An FMU tuned by faultpid (<code>faultpid fmu tune</code>, <code>faultpid synthesize --fmu-out</code>)
carries other gains: the start values in the table below, which are also the binary's defaults;
<code>resources/tuning.json</code> records the synthesis they come from and its status.
Gravity is compensated with the measured position q_meas, the only position the controller has;
for this robot g does not depend on q, so this equals the paper's g(q).</p>";

fn usage(n: usize) -> String {
    format!(
        "<p>Inputs q_meas, qdot_meas: connect them to the plant FMU's q_meas, qdot_meas;
connect u to the plant's u. u has direct feedthrough from the inputs. <b>Co-simulation</b>: the
integral state advances exactly under the held inputs, ups(t+H) = ups(t) + H*(q_meas - q_ref), for
any communication step H. <b>Model exchange</b>: state ups[1..{n}] with der(ups[i]); no events.</p>"
    )
}

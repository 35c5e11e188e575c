//! The plant's variable table: names, value references, units, defaults, descriptions.
//!
//! Value references are the positions below (stable; `time` is 0). Defaults come from the core
//! library's default case (`faultpid::config::Config::default()`, the paper's robot), so the FMU
//! and `faultpid simulate` start from the same numbers.

// Loops run over joint numbers and index several per-joint arrays (units, defaults) at once.
#![allow(clippy::needless_range_loop)]
use crate::cosim::Integrator;
use faultpid::config::Config;
use faultpid::robot::{CylindricalRobot, JointKind, Manipulator};
use fmi2_layer::model::{Causality as C, Initial as I, Variability as V};
use fmi2_layer::{DefaultExperiment, ModelInfo, Variable, VariableType, units};

/// `L2` [m].
pub const L2: usize = 1;
/// `L3` [m].
pub const L3: usize = 2;
/// `LA` [m].
pub const LA: usize = 3;
/// `m2` [kg].
pub const M2: usize = 4;
/// `m3` [kg].
pub const M3: usize = 5;
/// `I1` [kg.m2].
pub const I1: usize = 6;
/// `g` [m/s2].
pub const G: usize = 7;
/// `Fp[1,1]`, row-major 3×3.
pub const FP: usize = 8;
/// `Fv[1,1]`.
pub const FV: usize = 17;
/// `Fa[1,1]`.
pub const FA: usize = 26;
/// `q0[1]`.
pub const Q0: usize = 35;
/// `qdot0[1]`.
pub const QDOT0: usize = 38;
/// `h`: internal co-simulation step [s].
pub const H: usize = 41;
/// `integrator`: the co-simulation integrator (Integer parameter, see [`crate::cosim::Integrator`]).
pub const INTEGRATOR: usize = 42;
/// `u[1]` (input).
pub const U: usize = 43;
/// `phi_p[1]` (input).
pub const PHI_P: usize = 46;
/// `phi_v[1]` (input).
pub const PHI_V: usize = 49;
/// `phi_a[1]` (input).
pub const PHI_A: usize = 52;
/// `q[1]` (state, output).
pub const Q: usize = 55;
/// `qdot[1]` (state, output).
pub const QDOT: usize = 58;
/// `q_meas[1]` (output).
pub const Q_MEAS: usize = 61;
/// `qdot_meas[1]` (output).
pub const QDOT_MEAS: usize = 64;
/// `der(q[1])`.
pub const DER_Q: usize = 67;
/// `der(qdot[1])`.
pub const DER_QDOT: usize = 70;
/// Number of variables.
pub const N_VARIABLES: usize = 73;

/// The variable table with the compiled defaults.
pub fn info() -> ModelInfo {
    let config = Config::default();
    let case = config.case::<3>();
    let p = config.robot.cylindrical;
    let kinds = CylindricalRobot::new(p).joint_kinds();
    let pos: Vec<&str> = kinds.iter().map(|k| k.position_unit()).collect();
    let vel: Vec<&str> = kinds.iter().map(|k| k.velocity_unit()).collect();
    let eff: Vec<&str> = kinds.iter().map(|k| k.effort_unit()).collect();
    let joint = |k: JointKind| match k {
        JointKind::Revolute => "rotary joint",
        JointKind::Prismatic => "prismatic joint",
    };

    let mut vars = vec![Variable::time()];
    vars.push(Variable::real_parameter(
        "L2",
        "Length of link 2",
        "m",
        p.l2,
    ));
    vars.push(Variable::real_parameter(
        "L3",
        "Length of link 3",
        "m",
        p.l3,
    ));
    vars.push(Variable::real_parameter(
        "LA",
        "Length of the vertical column carrying link 2",
        "m",
        p.la,
    ));
    vars.push(Variable::real_parameter("m2", "Mass of link 2", "kg", p.m2));
    vars.push(Variable::real_parameter("m3", "Mass of link 3", "kg", p.m3));
    vars.push(Variable::real_parameter(
        "I1",
        "Moment of inertia of link 1 about the vertical axis",
        "kg.m2",
        p.i1,
    ));
    vars.push(Variable::real_parameter(
        "g",
        "Gravitational acceleration",
        "m/s2",
        p.g,
    ));
    for (name, rows, what, units_of) in [
        (
            "Fp",
            config.channels.fp,
            "position sensor fault channel: q_meas = q + Fp*phi_p",
            &pos,
        ),
        (
            "Fv",
            config.channels.fv,
            "velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v",
            &vel,
        ),
        (
            "Fa",
            config.channels.fa,
            "actuator fault channel: applied force = u + Fa*phi_a",
            &eff,
        ),
    ] {
        for i in 0..3 {
            for j in 0..3 {
                vars.push(Variable::real_parameter(
                    format!("{name}[{},{}]", i + 1, j + 1),
                    format!("Entry ({},{}) of the {what}", i + 1, j + 1),
                    units::ratio(units_of[i], units_of[j]),
                    rows[i][j],
                ));
            }
        }
    }
    for j in 0..3 {
        vars.push(Variable::real_parameter(
            format!("q0[{}]", j + 1),
            format!("Initial position of joint {} ({})", j + 1, joint(kinds[j])),
            pos[j],
            config.initial.q0[j],
        ));
    }
    for j in 0..3 {
        vars.push(Variable::real_parameter(
            format!("qdot0[{}]", j + 1),
            format!("Initial velocity of joint {}", j + 1),
            vel[j],
            config.initial.qdot0[j],
        ));
    }
    vars.push(Variable::real_parameter(
        "h",
        "Internal co-simulation step of the integrator selected by the parameter integrator; any communication step works",
        "s",
        case.grid.tau(),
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
    for j in 0..3 {
        vars.push(input(
            format!("u[{}]", j + 1),
            format!(
                "Commanded generalised force on joint {} (torque for the rotary joint)",
                j + 1
            ),
            eff[j],
        ));
    }
    for (group, what, unit_of) in [
        ("p", "position sensor", &pos),
        ("v", "velocity sensor", &vel),
        ("a", "actuator", &eff),
    ] {
        for j in 0..3 {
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
    for j in 0..3 {
        vars.push(output(
            format!("q[{}]", j + 1),
            format!("True position of joint {} (state; starts at q0)", j + 1),
            pos[j],
        ));
    }
    for j in 0..3 {
        vars.push(output(
            format!("qdot[{}]", j + 1),
            format!("True velocity of joint {} (state; starts at qdot0)", j + 1),
            vel[j],
        ));
    }
    for j in 0..3 {
        vars.push(output(
            format!("q_meas[{}]", j + 1),
            format!("Position sensor reading of joint {}: q + Fp*phi_p", j + 1),
            pos[j],
        ));
    }
    for j in 0..3 {
        vars.push(output(
            format!("qdot_meas[{}]", j + 1),
            format!(
                "Velocity sensor reading of joint {}: qdot + Fv*phi_v",
                j + 1
            ),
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
    for j in 0..3 {
        vars.push(derivative(
            format!("der(q[{}])", j + 1),
            format!("Derivative of q[{}]", j + 1),
            vel[j],
            Q + j,
        ));
    }
    for j in 0..3 {
        vars.push(derivative(
            format!("der(qdot[{}])", j + 1),
            format!("Acceleration of joint {}", j + 1),
            units::acceleration(pos[j]),
            QDOT + j,
        ));
    }
    debug_assert_eq!(vars.len(), N_VARIABLES);

    let units = units::table(vars.iter().filter_map(|v| v.unit.as_deref()));
    ModelInfo {
        model_name: "faultpid robot plant (3-DOF cylindrical manipulator with fault channels)".into(),
        model_identifier: "faultpid_plant".into(),
        description: "3-DOF cylindrical robot (rotary, vertical prismatic, horizontal prismatic) of Milic, Kasac, Lukas (Sensors 2023) with position/velocity sensor and actuator fault channels".into(),
        variables: vars,
        units,
        default_experiment: DefaultExperiment { start: 0.0, stop: config.horizon.tf, step: case.grid.tau() },
        states: (Q..Q + 6).map(|v| v as u32).collect(),
        equations_html: EQUATIONS.into(),
        usage_html: USAGE.into(),
    }
}

const EQUATIONS: &str =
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

const USAGE: &str = "<p>Inputs u, phi_p, phi_v, phi_a default to 0. Connect u to a controller's output and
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
q[1..3], qdot[1..3] with der(q[i]) and der(qdot[i]); no events; h and integrator do not apply. fmpy: <code>fmpy simulate faultpid_plant.fmu --interface-type ModelExchange --solver CVode
--relative-tolerance 1e-9</code>, or co-simulation with <code>--input-file</code> (columns time, u[1], ...,
phi_p[1], ...) and e.g. <code>--start-values integrator 2</code>.</p>";

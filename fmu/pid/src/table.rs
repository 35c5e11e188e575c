//! The PID's variable table (value references = positions; `time` is 0). Defaults come from the
//! core's default case: the paper's set-point and initial gains K0, Table 2's masses and g.

// Loops run over joint numbers and index several per-joint arrays (units, defaults) at once.
#![allow(clippy::needless_range_loop)]
use faultpid::config::Config;
use faultpid::robot::{CylindricalRobot, Manipulator};
use fmi2_layer::model::{Causality as C, Initial as I, Variability as V};
use fmi2_layer::{DefaultExperiment, ModelInfo, Variable, units};

/// `KP[1]`.
pub const KP: usize = 1;
/// `KD[1]`.
pub const KD: usize = 4;
/// `KI[1]`.
pub const KI: usize = 7;
/// `q_ref[1]`.
pub const Q_REF: usize = 10;
/// `m2` (gravity compensation).
pub const M2: usize = 13;
/// `m3` (gravity compensation).
pub const M3: usize = 14;
/// `g` (gravity compensation).
pub const G: usize = 15;
/// `q_meas[1]` (input).
pub const Q_MEAS: usize = 16;
/// `qdot_meas[1]` (input).
pub const QDOT_MEAS: usize = 19;
/// `u[1]` (output).
pub const U: usize = 22;
/// `ups[1]` (integral state).
pub const UPS: usize = 25;
/// `der(ups[1])`.
pub const DER_UPS: usize = 28;
/// Number of variables.
pub const N_VARIABLES: usize = 31;

/// The variable table with the compiled defaults.
pub fn info() -> ModelInfo {
    let config = Config::default();
    let case = config.case::<3>();
    let c = &config.controller;
    let p = config.robot.cylindrical;
    let kinds = CylindricalRobot::new(p).joint_kinds();
    let pos: Vec<&str> = kinds.iter().map(|k| k.position_unit()).collect();
    let vel: Vec<&str> = kinds.iter().map(|k| k.velocity_unit()).collect();
    let eff: Vec<&str> = kinds.iter().map(|k| k.effort_unit()).collect();
    let parameter = |name: String, description: String, unit: &str, start: f64| {
        Variable::real_parameter(name, description, unit, start)
    };

    let mut vars = vec![Variable::time()];
    for (k, (name, values, what)) in [
        ("KP", c.kp.clone(), "Proportional gain"),
        ("KD", c.kd.clone(), "Derivative gain"),
        ("KI", c.ki.clone(), "Integral gain"),
    ]
    .into_iter()
    .enumerate()
    {
        for j in 0..3 {
            vars.push(parameter(
                format!("{name}[{}]", j + 1),
                format!("{what} of joint {} (diagonal entry)", j + 1),
                units::gains(pos[j])[k],
                values[j],
            ));
        }
    }
    for j in 0..3 {
        vars.push(parameter(
            format!("q_ref[{}]", j + 1),
            format!("Set-point of joint {}", j + 1),
            pos[j],
            c.q_ref[j],
        ));
    }
    vars.push(parameter(
        "m2".into(),
        "Mass of link 2 (gravity compensation g(q) = [0, g*(m2 + m3), 0])".into(),
        "kg",
        p.m2,
    ));
    vars.push(parameter(
        "m3".into(),
        "Mass of link 3 (gravity compensation)".into(),
        "kg",
        p.m3,
    ));
    vars.push(parameter(
        "g".into(),
        "Gravitational acceleration (gravity compensation)".into(),
        "m/s2",
        p.g,
    ));
    for j in 0..3 {
        vars.push(Variable::real(
            format!("q_meas[{}]", j + 1),
            format!("Measured position of joint {}", j + 1),
            C::Input,
            V::Continuous,
            None,
            pos[j],
            Some(0.0),
        ));
    }
    for j in 0..3 {
        vars.push(Variable::real(
            format!("qdot_meas[{}]", j + 1),
            format!("Measured velocity of joint {}", j + 1),
            C::Input,
            V::Continuous,
            None,
            vel[j],
            Some(0.0),
        ));
    }
    for j in 0..3 {
        vars.push(Variable::real(format!("u[{}]", j + 1), format!("Control force of joint {}: -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)", j + 1), C::Output, V::Continuous, Some(I::Calculated), eff[j], None));
    }
    for j in 0..3 {
        vars.push(Variable::real(
            format!("ups[{}]", j + 1),
            format!(
                "Integral of the measured position error of joint {} (state)",
                j + 1
            ),
            C::Local,
            V::Continuous,
            Some(I::Exact),
            units::integral(pos[j]),
            Some(0.0),
        ));
    }
    for j in 0..3 {
        let mut v = Variable::real(
            format!("der(ups[{}])", j + 1),
            format!("q_meas[{0}] - q_ref[{0}]", j + 1),
            C::Local,
            V::Continuous,
            Some(I::Calculated),
            pos[j],
            None,
        );
        v.derivative_of = Some((UPS + j) as u32);
        vars.push(v);
    }
    debug_assert_eq!(vars.len(), N_VARIABLES);
    let units = units::table(vars.iter().filter_map(|v| v.unit.as_deref()));
    ModelInfo {
        model_name: "faultpid fault-aware PID (gravity-compensated, driven by sensor readings)".into(),
        model_identifier: "faultpid_pid".into(),
        description: "Decentralised PID with gravity compensation for the 3-DOF cylindrical robot, computed from the (possibly faulty) sensor readings".into(),
        variables: vars,
        units,
        default_experiment: DefaultExperiment { start: 0.0, stop: config.horizon.tf, step: case.grid.tau() },
        states: (UPS..UPS + 3).map(|v| v as u32).collect(),
        equations_html: EQUATIONS.into(),
        usage_html: USAGE.into(),
    }
}

const EQUATIONS: &str = "<pre>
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

const USAGE: &str =
    "<p>Inputs q_meas, qdot_meas: connect them to the plant FMU's q_meas, qdot_meas;
connect u to the plant's u. u has direct feedthrough from the inputs. <b>Co-simulation</b>: the
integral state advances exactly under the held inputs, ups(t+H) = ups(t) + H*(q_meas - q_ref), for
any communication step H. <b>Model exchange</b>: state ups[1..3] with der(ups[i]); no events.</p>";

//! The defaults of every per-joint config entry the file leaves out, per robot.
//!
//! * The cylindrical robot: the paper's case (its set-point, its initial gains K0, `Fp = Fv = I`,
//!   `Fa = 0`, `Q = R = I`, `Qf = 0`).
//! * A URDF robot: the *engineering formulation* generalised to `n` joints of either type, so that
//!   a user who gives only the URDF, `q0` and `q_ref` gets a sensible game (the user guide,
//!   "Your own robot", states the rule):
//!   - `q0 = q0' = 0`, `q_ref = q0`;
//!   - K0 places the three poles of each joint's PID loop on the unit inertia `Mⱼⱼ(q0)` at
//!     `−ω₀` (`ω₀ = 2π rad/s`): `KP = 3ω₀²Mⱼⱼ`, `KD = 3ω₀Mⱼⱼ`, `KI = ω₀³Mⱼⱼ`;
//!   - `Fa = I` (actuator faults in N·m or N enter unscaled), `Fp = 0.01·I` (a unit of φ is 10 mrad
//!     or 1 cm of position-sensor error), `Fv = 0.1·I` (0.1 rad/s or m/s);
//!   - `Qⱼⱼ = 2000 / sⱼ²` with the joint's step `sⱼ = max(|q_refⱼ − q0ⱼ|, s_min)`, `s_min` = 0.1 rad
//!     (revolute) or 0.02 m (prismatic): a 1 % error on any joint costs about as much as 0.45 N·m
//!     (N) of effort, as in the built-in engineering case (whose `Q·s²` is 2000–4935);
//!   - `R = I`, `Qf = 0`.

use super::{Config, DOF, RobotModel, diagonal, identity, zeros};
use crate::robot::{JointKind, Manipulator};
use nalgebra::SVector;

/// Natural frequency of the default gains' triple pole [rad/s].
pub const K0_OMEGA: f64 = 2.0 * std::f64::consts::PI;

/// `Qⱼⱼ·sⱼ²` of the default state weight.
pub const Q_TIMES_STEP_SQUARED: f64 = 2000.0;

/// Smallest step of a revolute joint in the `Q` rule \[rad\].
pub const MIN_STEP_REVOLUTE: f64 = 0.1;

/// Smallest step of a prismatic joint in the `Q` rule \[m\].
pub const MIN_STEP_PRISMATIC: f64 = 0.02;

/// Fill every empty per-joint entry of `config` with its robot's default (see the module doc).
/// Entries already given are left as they are (their sizes are checked by validation).
pub fn fill(config: &mut Config) {
    let n = config.dof();
    if n == 0 {
        return;
    }
    match config.robot.model {
        RobotModel::Cylindrical => fill_paper(config),
        RobotModel::Urdf => fill_engineering(config, n),
    }
}

fn set_if_empty<T: Clone>(v: &mut Vec<T>, default: impl FnOnce() -> Vec<T>) {
    if v.is_empty() {
        *v = default();
    }
}

/// The paper's set-point `q_d` (π/2 rad, 0.2 m, 0.1 m).
pub const PAPER_Q_REF: [f64; DOF] = [std::f64::consts::FRAC_PI_2, 0.2, 0.1];
/// The paper's initial gains K0: KP.
pub const PAPER_KP: [f64; DOF] = [120.0, 100.0, 50.0];
/// K0: KD.
pub const PAPER_KD: [f64; DOF] = [110.0, 50.0, 30.0];
/// K0: KI.
pub const PAPER_KI: [f64; DOF] = [50.0, 50.0, 20.0];

fn fill_paper(c: &mut Config) {
    set_if_empty(&mut c.initial.q0, || vec![0.0; DOF]);
    set_if_empty(&mut c.initial.qdot0, || vec![0.0; DOF]);
    let k = &mut c.controller;
    set_if_empty(&mut k.q_ref, || PAPER_Q_REF.to_vec());
    set_if_empty(&mut k.kp, || PAPER_KP.to_vec());
    set_if_empty(&mut k.kd, || PAPER_KD.to_vec());
    set_if_empty(&mut k.ki, || PAPER_KI.to_vec());
    set_if_empty(&mut c.channels.fp, || identity(DOF));
    set_if_empty(&mut c.channels.fv, || identity(DOF));
    set_if_empty(&mut c.channels.fa, || zeros(DOF));
    set_if_empty(&mut c.objective.q, || identity(DOF));
    set_if_empty(&mut c.objective.r, || identity(DOF));
    set_if_empty(&mut c.objective.qf, || zeros(DOF));
}

fn fill_engineering(c: &mut Config, n: usize) {
    set_if_empty(&mut c.initial.q0, || vec![0.0; n]);
    set_if_empty(&mut c.initial.qdot0, || vec![0.0; n]);
    let q0 = c.initial.q0.clone();
    set_if_empty(&mut c.controller.q_ref, || q0.clone());
    if c.controller.kp.is_empty() || c.controller.kd.is_empty() || c.controller.ki.is_empty() {
        // Only with a q0 of the right size; validation reports a wrong one.
        let inertia = if q0.len() == n {
            diagonal_inertia(c, &q0)
        } else {
            vec![1.0; n]
        };
        let w = K0_OMEGA;
        let k = &mut c.controller;
        set_if_empty(&mut k.kp, || {
            inertia.iter().map(|m| 3.0 * w * w * m).collect()
        });
        set_if_empty(&mut k.kd, || inertia.iter().map(|m| 3.0 * w * m).collect());
        set_if_empty(&mut k.ki, || {
            inertia.iter().map(|m| w * w * w * m).collect()
        });
    }
    set_if_empty(&mut c.channels.fp, || diagonal(&vec![0.01; n]));
    set_if_empty(&mut c.channels.fv, || diagonal(&vec![0.1; n]));
    set_if_empty(&mut c.channels.fa, || identity(n));
    if c.objective.q.is_empty() {
        let kinds = c.robot_description().joint_kinds();
        let (q_ref, q0) = (&c.controller.q_ref, &c.initial.q0);
        let weights: Vec<f64> = (0..n)
            .map(|j| {
                let step = match (q_ref.get(j), q0.get(j)) {
                    (Some(r), Some(s)) => (r - s).abs(),
                    _ => 0.0,
                };
                let floor = match kinds[j] {
                    JointKind::Revolute => MIN_STEP_REVOLUTE,
                    JointKind::Prismatic => MIN_STEP_PRISMATIC,
                };
                let s = step.max(floor);
                Q_TIMES_STEP_SQUARED / (s * s)
            })
            .collect();
        c.objective.q = diagonal(&weights);
    }
    set_if_empty(&mut c.objective.r, || identity(n));
    set_if_empty(&mut c.objective.qf, || zeros(n));
}

/// The diagonal of `M(q0)`.
fn diagonal_inertia(c: &Config, q0: &[f64]) -> Vec<f64> {
    crate::with_dof!(c.dof(), N => {
        let m = c.robot::<N>().inertia(&SVector::<f64, N>::from_column_slice(q0));
        (0..N).map(|j| m[(j, j)]).collect()
    }, else vec![1.0; q0.len()])
}

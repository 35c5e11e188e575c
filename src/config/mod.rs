//! The one configuration file (TOML): robot, faults, controller, horizon, integrator, weights.
//!
//! Every section and key is optional; what is left out takes the paper's default case (SPEC §2–4),
//! so `faultpid` runs without any file and a config only states what differs. Unknown keys are
//! rejected. [`Config::from_toml`] parses *and* validates, and every error names the field.

mod validate;

pub use validate::ConfigError;

use crate::closed_loop::ClosedLoop;
use crate::controller::Gains;
use crate::faults::{FaultChannels, FaultProcess, FaultSpec};
use crate::integrators::reference::Tolerances;
use crate::integrators::{Grid, Method, Startup};
use crate::objective::Weights;
use crate::robot::{CylindricalParams, CylindricalRobot};
use crate::simulation::Case;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// Number of joints of the robots the config format describes.
pub const DOF: usize = 3;

/// A 3-vector as written in the file.
pub type Vec3 = [f64; DOF];
/// A 3×3 matrix as written in the file (list of rows).
pub type Mat3 = [[f64; DOF]; DOF];

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The plant.
    pub robot: RobotConfig,
    /// Initial state of the robot.
    pub initial: InitialConfig,
    /// Set-point and gains.
    pub controller: ControllerConfig,
    /// Fault channel matrices.
    pub channels: ChannelConfig,
    /// Time horizon and grid.
    pub horizon: HorizonConfig,
    /// Integration method.
    pub integrator: IntegratorConfig,
    /// Objective weights.
    pub objective: ObjectiveConfig,
    /// Settings of the min–max synthesis (`faultpid synthesize`, `faultpid evaluate`).
    pub synthesis: SynthesisConfig,
    /// Faults injected in `simulate` (none by default).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultSpec>,
}

/// A gain bound: one number for every gain, or nine (`[KP; KD; KI]`, joint order).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a number, or a list of 9 numbers [KP1, KP2, KP3, KD1, KD2, KD3, KI1, KI2, KI3]"
)]
pub enum GainBound {
    /// The same bound for all gains.
    All(f64),
    /// One bound per gain, `[KP1, KP2, KP3, KD1, …, KI3]`.
    PerGain([f64; 3 * DOF]),
}

impl GainBound {
    /// The bound of every gain, flat `[KP; KD; KI]`.
    pub fn values(&self) -> Vec<f64> {
        match self {
            GainBound::All(v) => vec![*v; 3 * DOF],
            GainBound::PerGain(v) => v.to_vec(),
        }
    }
}

/// The `[synthesis]` section (SPEC §5–7 defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SynthesisConfig {
    /// Lower gain bound(s) of the box (default 1e-3).
    pub k_min: GainBound,
    /// Upper gain bound(s) of the box (default 1e4).
    pub k_max: GainBound,
    /// ε_N: Newton tolerance on `‖∇_φ J‖_{L²}` (inner) and the projected gradient (outer).
    pub eps_newton: f64,
    /// ε_bis: relative width at which the bisection stops.
    pub eps_bisection: f64,
    /// Initial bracket `[μ_l, μ_u]`; empty: found by doubling/halving from the initial gains.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bracket: Vec<f64>,
    /// Where the bracket search starts, as a multiple of μ*(K0) (default 2).
    pub start_factor: f64,
    /// Halving floor as a fraction of the first feasible μ (default 1e-6).
    pub floor_fraction: f64,
    /// Inner Newton iteration limit.
    pub max_inner_iterations: usize,
    /// Outer Newton iteration limit.
    pub max_outer_iterations: usize,
    /// Limit on feasibility tests (bracket search + bisection).
    pub max_bisection_steps: usize,
    /// Synthesise even when the AB4 stability guard fires (`τ·KD/M ≥ integrator.stability_limit`).
    pub force: bool,
    /// Make the actuator faults φa decision variables (when `channels.Fa ≠ 0`).
    pub actuator_faults: bool,
    /// Lanczos iteration limit for μ*(k).
    pub lanczos_iterations: usize,
    /// Lanczos relative residual tolerance.
    pub lanczos_tolerance: f64,
}

impl Default for SynthesisConfig {
    fn default() -> Self {
        SynthesisConfig {
            k_min: GainBound::All(1e-3),
            k_max: GainBound::All(1e4),
            eps_newton: 1e-4,
            eps_bisection: 1e-3,
            bracket: Vec::new(),
            start_factor: 2.0,
            floor_fraction: 1e-6,
            max_inner_iterations: 30,
            max_outer_iterations: 30,
            max_bisection_steps: 80,
            force: false,
            actuator_faults: true,
            lanczos_iterations: 200,
            lanczos_tolerance: 1e-8,
        }
    }
}

/// Which robot, and its constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// The robot model.
    pub model: RobotModel,
    /// Constants of the cylindrical robot (Table 2 by default).
    pub cylindrical: CylindricalParams,
}

/// The robot models the project implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RobotModel {
    /// The paper's 3-DOF cylindrical manipulator.
    #[default]
    Cylindrical,
}

/// Initial joint state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct InitialConfig {
    /// `q0` [rad, m, m].
    pub q0: Vec3,
    /// `q0'` [rad/s, m/s, m/s].
    pub qdot0: Vec3,
}

/// Set-point and PID gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Set-point `q_d` [rad, m, m].
    pub q_ref: Vec3,
    /// Diagonal of KP.
    pub kp: Vec3,
    /// Diagonal of KD.
    pub kd: Vec3,
    /// Diagonal of KI.
    pub ki: Vec3,
}

impl Default for ControllerConfig {
    /// The paper's set-point and initial gains K0.
    fn default() -> Self {
        ControllerConfig {
            q_ref: [std::f64::consts::FRAC_PI_2, 0.2, 0.1],
            kp: [120.0, 100.0, 50.0],
            kd: [110.0, 50.0, 30.0],
            ki: [50.0, 50.0, 20.0],
        }
    }
}

/// Fault channel matrices (rows).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelConfig {
    /// Position sensor channel `Fp` (default `I`).
    #[serde(rename = "Fp")]
    pub fp: Mat3,
    /// Velocity sensor channel `Fv` (default `I`).
    #[serde(rename = "Fv")]
    pub fv: Mat3,
    /// Actuator channel `Fa` (default `0`: the paper's problem).
    #[serde(rename = "Fa")]
    pub fa: Mat3,
}

impl Default for ChannelConfig {
    fn default() -> Self {
        ChannelConfig {
            fp: identity(),
            fv: identity(),
            fa: [[0.0; DOF]; DOF],
        }
    }
}

/// Horizon and grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HorizonConfig {
    /// Final time [s].
    pub tf: f64,
    /// Number of steps; `τ = tf/N`.
    #[serde(rename = "N")]
    pub steps: usize,
}

impl Default for HorizonConfig {
    /// `tf = 2 s`, `N = 2000`, so `τ = 1 ms` (SPEC §3).
    fn default() -> Self {
        HorizonConfig {
            tf: 2.0,
            steps: 2000,
        }
    }
}

/// Integration method and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntegratorConfig {
    /// `ab4`, `rk4`, `sampled` (the PID's command held over each step, the plant by RK4: the FMU
    /// co-simulation) or `reference`.
    pub method: Method,
    /// AB4 start-up: `rk4`, `ramp` or `const`.
    pub startup: Startup,
    /// Stability guard limit on `τ·KDⱼ/Mⱼⱼ` (AB4's real stability interval is (−0.3, 0)).
    pub stability_limit: f64,
    /// Relative tolerance of the reference method.
    pub rtol: f64,
    /// Absolute tolerance of the reference method.
    pub atol: f64,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        let tol = Tolerances::default();
        IntegratorConfig {
            method: Method::Ab4,
            startup: Startup::Rk4,
            stability_limit: 0.3,
            rtol: tol.rtol,
            atol: tol.atol,
        }
    }
}

/// Objective weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectiveConfig {
    /// Position error weight `Q` (default `I`).
    #[serde(rename = "Q")]
    pub q: Mat3,
    /// Effort weight `R` (default `I`).
    #[serde(rename = "R")]
    pub r: Mat3,
    /// Terminal weight `Qf` (default `0`).
    #[serde(rename = "Qf")]
    pub qf: Mat3,
    /// Fault penalty μ used when `simulate` reports `J_μ` (default 0: `J` is then the performance).
    pub mu: f64,
}

impl Default for ObjectiveConfig {
    fn default() -> Self {
        ObjectiveConfig {
            q: identity(),
            r: identity(),
            qf: [[0.0; DOF]; DOF],
            mu: 0.0,
        }
    }
}

fn identity() -> Mat3 {
    let mut m = [[0.0; DOF]; DOF];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// A file matrix (rows) as an nalgebra matrix.
pub fn matrix(rows: &Mat3) -> SMatrix<f64, DOF, DOF> {
    SMatrix::<f64, DOF, DOF>::from_fn(|i, j| rows[i][j])
}

/// A file vector as an nalgebra vector.
pub fn vector(v: &Vec3) -> SVector<f64, DOF> {
    SVector::<f64, DOF>::from_column_slice(v)
}

/// The built-in cases (`--case`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BuiltInCase {
    /// The paper's case: Fa = 0, Q = R = I (the default).
    #[default]
    Paper,
    /// The actuator-fault case with engineering weights (see [`Config::engineering`]).
    Engineering,
}

impl Config {
    /// A built-in case.
    pub fn built_in(case: BuiltInCase) -> Config {
        match case {
            BuiltInCase::Paper => Config::default(),
            BuiltInCase::Engineering => Config::engineering(),
        }
    }

    /// The `engineering` case: the paper's robot and set-point with the actuator channel active and
    /// weights under which the synthesised controller settles within the horizon.
    ///
    /// * `Fa = I`: actuator faults (N.m, N) enter unscaled, so the trade-off between performance
    ///   and fault sensitivity has an interior optimum (sensor faults alone reward weak gains).
    /// * `Fp = 0.01·I`, `Fv = 0.1·I`: a unit of φ is 1 cm (10 mrad) of position-sensor error and
    ///   0.1 m/s (rad/s) of velocity-sensor error — the scale of the fault library's scenarios.
    /// * `Q = diag(2000, 50000, 200000)`, `R = I`: each joint's weight ≈ 5000/(step)² for its step
    ///   |q_d − q0| = (π/2 rad, 0.2 m, 0.1 m), so that a 1 % error on any joint costs about as much
    ///   as 0.7 N·m (N) of effort — fast settling is worth its torque on every joint.
    /// * `integrator.method = "sampled"`: the game (and `simulate`) is the sampled-data loop — the
    ///   PID samples at 1 kHz and holds its command, the plant moves by RK4 — which is what the
    ///   FMUs compute under co-simulation, so the tuned FMUs reproduce the synthesis' `J`.
    ///
    /// The choice and the resulting design are documented (with measured numbers) in the README.
    pub fn engineering() -> Config {
        let mut c = Config::default();
        let diag = |d: [f64; DOF]| {
            let mut m = [[0.0; DOF]; DOF];
            for i in 0..DOF {
                m[i][i] = d[i];
            }
            m
        };
        c.channels.fa = diag([1.0, 1.0, 1.0]);
        c.channels.fp = diag([0.01, 0.01, 0.01]);
        c.channels.fv = diag([0.1, 0.1, 0.1]);
        c.objective.q = diag([2000.0, 50000.0, 200000.0]);
        // The game is the sampled-data loop (PID command held per step, plant by RK4): AB4's
        // worst case for these channels is a step-to-step alternating fault that AB4
        // over-weights by up to 160/24 and the continuous loop barely feels (README, "What the
        // AB4 worst case exploits"), and no co-simulation reproduces AB4's start-up. The sampled
        // game is the loop the tuned FMUs run.
        c.integrator.method = Method::Sampled;
        c
    }

    /// Parse and validate a TOML document; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Config, ConfigError> {
        let config = validate::parse(text, origin)?;
        config.validate()?;
        Ok(config)
    }

    /// Read, parse and validate a TOML file.
    pub fn from_file(path: &std::path::Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            field: String::new(),
            message: format!("cannot read {}: {e}", path.display()),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The configuration as TOML (what `faultpid config --print-default` writes).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the config types serialise to TOML")
    }

    /// Check every value; the error names the first offending field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::check(self)
    }

    /// The robot model.
    pub fn robot(&self) -> CylindricalRobot {
        match self.robot.model {
            RobotModel::Cylindrical => CylindricalRobot::new(self.robot.cylindrical),
        }
    }

    /// The fault channel matrices.
    pub fn fault_channels(&self) -> FaultChannels<DOF> {
        FaultChannels::new(
            matrix(&self.channels.fp),
            matrix(&self.channels.fv),
            matrix(&self.channels.fa),
        )
    }

    /// The configured gains.
    pub fn gains(&self) -> Gains<f64, DOF> {
        let c = &self.controller;
        Gains::new(vector(&c.kp), vector(&c.kd), vector(&c.ki))
    }

    /// The objective weights.
    pub fn weights(&self) -> Weights<DOF> {
        let o = &self.objective;
        Weights {
            q: matrix(&o.q),
            r: matrix(&o.r),
            qf: matrix(&o.qf),
            mu: o.mu,
        }
    }

    /// The simulation case described by the config.
    pub fn case(&self) -> Case<CylindricalRobot, DOF> {
        Case {
            closed_loop: ClosedLoop::new(
                self.robot(),
                self.fault_channels(),
                vector(&self.controller.q_ref),
            ),
            gains: self.gains(),
            q0: vector(&self.initial.q0),
            qdot0: vector(&self.initial.qdot0),
            grid: Grid::new(self.horizon.tf, self.horizon.steps),
            method: self.integrator.method,
            startup: self.integrator.startup,
            tolerances: Tolerances {
                rtol: self.integrator.rtol,
                atol: self.integrator.atol,
            },
            weights: self.weights(),
        }
    }

    /// The configured faults, built and checked.
    pub fn fault_process(&self) -> Result<FaultProcess<DOF>, ConfigError> {
        FaultProcess::from_specs(&self.faults, &self.fault_channels(), "faults").map_err(|e| {
            ConfigError {
                field: e.field,
                message: e.message,
            }
        })
    }
}

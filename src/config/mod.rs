//! The one configuration file (TOML): robot, faults, controller, horizon, integrator, weights.
//!
//! Every section and key is optional; what is left out takes the paper's default case (SPEC §2–4),
//! so `faultpid` runs without any file and a config only states what differs. Unknown keys are
//! rejected. [`Config::from_toml`] parses *and* validates, and every error names the field.

pub mod defaults;
mod validate;

pub use validate::ConfigError;

use crate::closed_loop::ClosedLoop;
use crate::controller::Gains;
use crate::faults::{FaultChannels, FaultProcess, FaultSpec};
use crate::integrators::reference::Tolerances;
use crate::integrators::{Grid, Method, Startup};
use crate::objective::Weights;
use crate::robot::{ChainModel, ChainSelection, CylindricalParams, Robot, RobotDescription};
use crate::simulation::Case;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Number of joints of the paper's cylindrical robot (the default case).
pub const DOF: usize = 3;

/// A per-joint vector as written in the file (`n` entries; empty = the robot's default).
pub type Vector = Vec<f64>;
/// An `n×n` matrix as written in the file (list of rows; empty = the robot's default).
pub type Matrix = Vec<Vec<f64>>;

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The plant.
    #[serde(default)]
    pub robot: RobotConfig,
    /// Initial state of the robot.
    #[serde(default)]
    pub initial: InitialConfig,
    /// Set-point and gains.
    #[serde(default)]
    pub controller: ControllerConfig,
    /// Fault channel matrices.
    #[serde(default)]
    pub channels: ChannelConfig,
    /// Time horizon and grid.
    #[serde(default)]
    pub horizon: HorizonConfig,
    /// Integration method.
    #[serde(default)]
    pub integrator: IntegratorConfig,
    /// Objective weights.
    #[serde(default)]
    pub objective: ObjectiveConfig,
    /// Settings of the min–max synthesis (`faultpid synthesize`, `faultpid evaluate`).
    #[serde(default)]
    pub synthesis: SynthesisConfig,
    /// Faults injected in `simulate` (none by default).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultSpec>,
}

impl Default for Config {
    /// The paper's case: the cylindrical robot, its set-point, K0, `Fp = Fv = I`, `Fa = 0`,
    /// `Q = R = I`, no faults. (In a file, a left-out entry takes its robot's default; see
    /// [`defaults`].)
    fn default() -> Self {
        let mut c = Config {
            robot: RobotConfig::default(),
            initial: InitialConfig::default(),
            controller: ControllerConfig::default(),
            channels: ChannelConfig::default(),
            horizon: HorizonConfig::default(),
            integrator: IntegratorConfig::default(),
            objective: ObjectiveConfig::default(),
            synthesis: SynthesisConfig::default(),
            faults: Vec::new(),
        };
        defaults::fill(&mut c);
        c
    }
}

/// A gain bound: one number for every gain, or `3n` (`[KP; KD; KI]`, joint order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a number, or a list of 3n numbers [KP1, …, KPn, KD1, …, KDn, KI1, …, KIn]"
)]
pub enum GainBound {
    /// The same bound for all gains.
    All(f64),
    /// One bound per gain, `[KP1, …, KPn, KD1, …, KIn]` (`3n` numbers).
    PerGain(Vec<f64>),
}

impl GainBound {
    /// The bound of every gain of an `n`-joint robot, flat `[KP; KD; KI]` (a `PerGain` list is
    /// returned as written; its length is checked by validation).
    pub fn values(&self, n: usize) -> Vec<f64> {
        match self {
            GainBound::All(v) => vec![*v; 3 * n],
            GainBound::PerGain(v) => v.clone(),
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
    /// Initial bracket `[μ_l, μ_u]`; empty: found by doubling, then the descent, from the initial gains.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bracket: Vec<f64>,
    /// Where the bracket search starts, as a multiple of μ*(K0) (default 2); the descent, when
    /// re-based, starts at the same multiple of the first feasible gains' μ*(k₁).
    pub start_factor: f64,
    /// Descent floor as a fraction of the first feasible μ, or of the re-based descent's start
    /// (default 1e-6).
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
    /// Constants of the cylindrical robot (Table 2 by default; `model = "cylindrical"` only).
    pub cylindrical: CylindricalParams,
    /// The URDF file (`model = "urdf"`), relative to the config file; after loading, the
    /// resolved path (so an effective config written elsewhere still finds it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// First link of the serial chain (default: the URDF's root link).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Last link of the serial chain (default: the only leaf of the tree).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip: Option<String>,
    /// Joints held at a fixed position `{ joint = value }` (rad or m); every other movable joint
    /// outside the chain is held at 0. Their bodies are merged into the chain: their mass counts.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub locked: BTreeMap<String, f64>,
    /// Gravitational acceleration in the base frame [m/s²] (URDF robots; default `[0, 0, −9.81]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
    /// The chain read from `urdf` (filled by [`Config::from_file`] / [`Config::resolve`]).
    #[serde(skip)]
    pub loaded: Option<Arc<ChainModel>>,
}

/// The robot models the project implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RobotModel {
    /// The paper's 3-DOF cylindrical manipulator (closed form).
    #[default]
    Cylindrical,
    /// A serial chain read from a URDF file (`urdf`, `base`, `tip`, `locked`).
    Urdf,
}

/// Initial joint state. Every vector is optional (empty: the robot's default, filled in by
/// [`Config::resolve`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct InitialConfig {
    /// `q0` [rad or m per joint] (default 0).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub q0: Vector,
    /// `q0'` [rad/s or m/s per joint] (default 0).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub qdot0: Vector,
}

/// Set-point and PID gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Set-point `q_d` [rad or m per joint].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub q_ref: Vector,
    /// Diagonal of KP.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub kp: Vector,
    /// Diagonal of KD.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub kd: Vector,
    /// Diagonal of KI.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ki: Vector,
}

/// Fault channel matrices (rows).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelConfig {
    /// Position sensor channel `Fp` (default `I`).
    #[serde(rename = "Fp", default, skip_serializing_if = "Vec::is_empty")]
    pub fp: Matrix,
    /// Velocity sensor channel `Fv` (default `I`).
    #[serde(rename = "Fv", default, skip_serializing_if = "Vec::is_empty")]
    pub fv: Matrix,
    /// Actuator channel `Fa` (default `0`: the paper's problem).
    #[serde(rename = "Fa", default, skip_serializing_if = "Vec::is_empty")]
    pub fa: Matrix,
}

/// Horizon and grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HorizonConfig {
    /// Final time \[s\].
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectiveConfig {
    /// Position error weight `Q` (default `I`).
    #[serde(rename = "Q", default, skip_serializing_if = "Vec::is_empty")]
    pub q: Matrix,
    /// Effort weight `R` (default `I`).
    #[serde(rename = "R", default, skip_serializing_if = "Vec::is_empty")]
    pub r: Matrix,
    /// Terminal weight `Qf` (default `0`).
    #[serde(rename = "Qf", default, skip_serializing_if = "Vec::is_empty")]
    pub qf: Matrix,
    /// Fault penalty μ used when `simulate` reports `J_μ` (default 0: `J` is then the performance).
    pub mu: f64,
}

/// The `n×n` identity as file rows.
pub fn identity(n: usize) -> Matrix {
    diagonal(&vec![1.0; n])
}

/// The `n×n` zero matrix as file rows.
pub fn zeros(n: usize) -> Matrix {
    vec![vec![0.0; n]; n]
}

/// A diagonal matrix as file rows.
pub fn diagonal(d: &[f64]) -> Matrix {
    let n = d.len();
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { d[i] } else { 0.0 }).collect())
        .collect()
}

/// A file matrix (rows, sizes already validated) as an nalgebra matrix.
pub fn matrix<const N: usize>(rows: &Matrix) -> SMatrix<f64, N, N> {
    SMatrix::<f64, N, N>::from_fn(|i, j| rows[i][j])
}

/// A file vector (size already validated) as an nalgebra vector.
pub fn vector<const N: usize>(v: &[f64]) -> SVector<f64, N> {
    SVector::<f64, N>::from_column_slice(v)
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
    /// The choice and the resulting design are documented (with measured numbers) in docs/method.md
    /// ("The two built-in cases", "What the AB4 worst case exploits").
    pub fn engineering() -> Config {
        let mut c = Config::default();
        c.channels.fa = identity(DOF);
        c.channels.fp = diagonal(&[0.01; DOF]);
        c.channels.fv = diagonal(&[0.1; DOF]);
        c.objective.q = diagonal(&[2000.0, 50000.0, 200000.0]);
        // The game is the sampled-data loop (PID command held per step, plant by RK4): AB4's
        // worst case for these channels is a step-to-step alternating fault that AB4
        // over-weights by up to 160/24 and the continuous loop barely feels (docs/method.md,
        // "What the AB4 worst case exploits"), and no co-simulation reproduces AB4's start-up.
        // The sampled game is the loop the tuned FMUs run.
        c.integrator.method = Method::Sampled;
        c
    }

    /// Parse, resolve and validate a TOML document; `origin` names it in errors. A relative
    /// `robot.urdf` is taken relative to the current directory (see [`Config::from_file`]).
    pub fn from_toml(text: &str, origin: &str) -> Result<Config, ConfigError> {
        Self::from_toml_in(text, origin, None)
    }

    /// Parse, resolve and validate a TOML document whose relative paths (`robot.urdf`) are
    /// relative to `base_dir`.
    pub fn from_toml_in(
        text: &str,
        origin: &str,
        base_dir: Option<&Path>,
    ) -> Result<Config, ConfigError> {
        let mut config = validate::parse(text, origin)?;
        config.resolve(base_dir)?;
        config.validate()?;
        Ok(config)
    }

    /// Read, parse, resolve and validate a TOML file (`robot.urdf` relative to its folder).
    pub fn from_file(path: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            field: String::new(),
            message: format!("cannot read {}: {e}", path.display()),
        })?;
        Self::from_toml_in(&text, &path.display().to_string(), path.parent())
    }

    /// Load the robot (`model = "urdf"`: read and reduce the URDF chain) and fill every per-joint
    /// vector or matrix the file left out with the robot's default ([`defaults`]). Idempotent.
    pub fn resolve(&mut self, base_dir: Option<&Path>) -> Result<(), ConfigError> {
        let r = &mut self.robot;
        match r.model {
            RobotModel::Cylindrical => {
                let urdf_only = [
                    ("urdf", r.urdf.is_some()),
                    ("base", r.base.is_some()),
                    ("tip", r.tip.is_some()),
                    ("locked", !r.locked.is_empty()),
                    ("gravity", r.gravity.is_some()),
                ];
                if let Some((key, _)) = urdf_only.iter().find(|(_, set)| *set) {
                    return Err(ConfigError {
                        field: format!("robot.{key}"),
                        message: "applies to `model = \"urdf\"` only (the robot is the \
                                  closed-form cylindrical one)"
                            .into(),
                    });
                }
            }
            RobotModel::Urdf => {
                if r.loaded.is_none() {
                    let file = r.urdf.as_ref().ok_or_else(|| ConfigError {
                        field: "robot.urdf".into(),
                        message: "required with `model = \"urdf\"`: the URDF file of the robot \
                                  (relative to the config file)"
                            .into(),
                    })?;
                    let path = match base_dir {
                        Some(dir) if file.is_relative() => dir.join(file),
                        _ => file.clone(),
                    };
                    let selection = ChainSelection {
                        base: r.base.clone(),
                        tip: r.tip.clone(),
                        locked: r.locked.clone(),
                    };
                    let mut model =
                        ChainModel::from_urdf_file(&path, &selection).map_err(|e| ConfigError {
                            field: "robot.urdf".into(),
                            message: e.to_string(),
                        })?;
                    if let Some(g) = r.gravity {
                        if g.iter().any(|x| !x.is_finite()) {
                            return Err(ConfigError {
                                field: "robot.gravity".into(),
                                message: format!("must be 3 finite numbers, got {g:?}"),
                            });
                        }
                        model.set_gravity(g);
                    }
                    r.urdf = Some(std::path::absolute(&path).unwrap_or(path));
                    r.loaded = Some(Arc::new(model));
                }
            }
        }
        defaults::fill(self);
        Ok(())
    }

    /// The configuration as TOML (what `faultpid config --print-default` writes).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the config types serialise to TOML")
    }

    /// Check every value; the error names the first offending field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::check(self)
    }

    /// The robot as data. Panics if a URDF robot was not loaded ([`Config::resolve`] does it;
    /// every constructor of a `Config` from a file calls it).
    pub fn robot_description(&self) -> RobotDescription {
        match self.robot.model {
            RobotModel::Cylindrical => RobotDescription::Cylindrical(self.robot.cylindrical),
            RobotModel::Urdf => RobotDescription::Urdf(
                self.robot
                    .loaded
                    .clone()
                    .expect("Config::resolve loads the URDF robot before it is used"),
            ),
        }
    }

    /// Number of joints of the configured robot.
    pub fn dof(&self) -> usize {
        match (self.robot.model, &self.robot.loaded) {
            (RobotModel::Cylindrical, _) => DOF,
            (RobotModel::Urdf, Some(m)) => m.dof(),
            (RobotModel::Urdf, None) => 0,
        }
    }

    /// The robot model with `N = self.dof()` joints (as selected by [`crate::with_dof`]).
    pub fn robot<const N: usize>(&self) -> Robot<N> {
        self.robot_description()
            .build::<N>()
            .expect("the caller dispatches on Config::dof")
    }

    /// The fault channel matrices.
    pub fn fault_channels<const N: usize>(&self) -> FaultChannels<N> {
        FaultChannels::new(
            matrix(&self.channels.fp),
            matrix(&self.channels.fv),
            matrix(&self.channels.fa),
        )
    }

    /// The configured gains.
    pub fn gains<const N: usize>(&self) -> Gains<f64, N> {
        let c = &self.controller;
        Gains::new(vector(&c.kp), vector(&c.kd), vector(&c.ki))
    }

    /// The objective weights.
    pub fn weights<const N: usize>(&self) -> Weights<N> {
        let o = &self.objective;
        Weights {
            q: matrix(&o.q),
            r: matrix(&o.r),
            qf: matrix(&o.qf),
            mu: o.mu,
        }
    }

    /// The simulation case described by the config, for `N = self.dof()`.
    pub fn case<const N: usize>(&self) -> Case<Robot<N>, N> {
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
    pub fn fault_process<const N: usize>(&self) -> Result<FaultProcess<N>, ConfigError> {
        FaultProcess::from_specs(&self.faults, &self.fault_channels(), "faults").map_err(|e| {
            ConfigError {
                field: e.field,
                message: e.message,
            }
        })
    }
}

//! # faultpid_faults — the fault-injection FMU
//!
//! Outputs the fault signals `phi_p[j]`, `phi_v[j]`, `phi_a[j]` of an `n`-joint robot (the robot
//! of `resources/robot.json`, the one the plant FMU carries), to be connected to the plant FMU's
//! inputs of the same names. Two sources, summed:
//!
//! - **a table** `resources/faults.csv` (fmpy input-file format, columns `time, phi_…`; a
//!   bundle of `faultpid synthesize --fmu-out` ships φ* of the synthesis), played with the
//!   sampled-data game's **hold**: at time `t` the row of the last sample time `≤ t` (the
//!   core's [`faultpid::faults::FaultTable::held_value`]); switched by the Integer parameter
//!   `table` (1 = play, 0 = zeros: the nominal loop with one parameter);
//! - **the core's signal scenarios** that need no sensor reading, one set of parameters per
//!   channel — `*_bias` from `*_bias_onset`, `*_drift` (rate) from `*_drift_onset`, band-limited
//!   `*_noise` (RMS) with `*_noise_cutoff` \[Hz\], `*_noise_seed` from `*_noise_onset` — built
//!   as [`faultpid::faults::FaultSpec`]s and evaluated by [`faultpid::faults::FaultProcess`]:
//!   no second implementation of any signal. The reading-defined scenarios (gain drop, dropout)
//!   are not offered: they are functions of the true `q`, `q'`, which this FMU does not see.
//!
//! No states. Model exchange: a time event at every table sample and scenario onset
//! ([`fmi2_layer::Model::next_event_time`]). Co-simulation: after a step to `t + H` the outputs
//! are the signals at `t + H`. A table with unknown columns, more joints than the robot,
//! non-monotonic or non-finite times is refused at `fmi2Instantiate` (logged, NULL).

#[path = "../../shared/robot_resource.rs"]
pub mod robot_resource;
mod table;

use faultpid::faults::{Channel, FaultChannels, FaultProcess, FaultSpec, FaultTable};
use fmi2_layer::{Model, ModelInfo, Resources, Scalar};
use nalgebra::SVector;
pub use table::*;

/// The file of the played table inside `resources/`.
pub const TABLE_FILE: &str = "faults.csv";

/// What an instance is set up from: the robot (its joint count and kinds) and the table.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultsSetup {
    /// The robot of `resources/robot.json`.
    pub robot: robot_resource::RobotDescription,
    /// Its joints.
    pub joints: robot_resource::Joints,
    /// The table of `resources/faults.csv`, if the FMU carries one.
    pub table: Option<FaultTable>,
    /// The value references.
    pub layout: Layout,
}

impl FaultsSetup {
    /// The setup of `robot` with `table`.
    pub fn new(robot: robot_resource::RobotDescription, table: Option<FaultTable>) -> Self {
        let joints = robot_resource::Joints::of(&robot);
        FaultsSetup {
            layout: Layout::new(joints.n()),
            joints,
            robot,
            table,
        }
    }

    /// The canonical text of the table (what `resources/faults.csv` holds and the GUID covers).
    pub fn table_csv(&self) -> Option<String> {
        self.table.as_ref().map(|t| {
            let mut out = Vec::new();
            t.write_csv(&mut out).expect("writing to memory");
            String::from_utf8(out).expect("the CSV writer writes UTF-8")
        })
    }
}

/// The scenario signals of one instance (the core's fault process for its joint count).
trait Signals: Send + 'static {
    /// The flat φ (`Channel::all` order) at `t`.
    fn at(&self, t: f64, out: &mut [f64]);
    /// The onsets, sorted.
    fn breakpoints(&self) -> Vec<f64>;
}

impl<const N: usize> Signals for FaultProcess<N> {
    fn at(&self, t: f64, out: &mut [f64]) {
        // Bias, drift and noise read no sensor: the true state is irrelevant.
        let zero = SVector::<f64, N>::zeros();
        let phi = self.value(t, &zero, &zero);
        for (slot, c) in out.iter_mut().zip(Channel::all(N)) {
            *slot = phi[(c.joint, c.group.column())];
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        FaultProcess::breakpoints(self)
    }
}

/// A configured faults FMU.
pub struct Faults {
    layout: Layout,
    /// The table, when `table = 1`, with each channel's column in it (`None`: zero).
    table: Option<(FaultTable, Vec<Option<usize>>)>,
    signals: Box<dyn Signals>,
    /// The scenarios' onsets (times their signals jump), sorted.
    onsets: Vec<f64>,
}

impl std::fmt::Debug for Faults {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Faults")
            .field("layout", &self.layout)
            .field("table", &self.table.is_some())
            .field("onsets", &self.onsets)
            .finish()
    }
}

/// The core's fault specs of the scenario parameters in `v` (zero amplitude = absent).
fn scenario_specs(l: &Layout, v: &[f64]) -> Vec<FaultSpec> {
    let mut specs = Vec::new();
    for (slot, c) in Channel::all(l.n).enumerate() {
        let channel = c.to_string();
        let at = |block: Block| v[l.block(block) + slot];
        if at(Block::Bias) != 0.0 {
            specs.push(FaultSpec::Bias {
                channel: channel.clone(),
                value: at(Block::Bias),
                onset: at(Block::BiasOnset),
            });
        }
        if at(Block::Drift) != 0.0 {
            specs.push(FaultSpec::Drift {
                channel: channel.clone(),
                rate: at(Block::Drift),
                onset: at(Block::DriftOnset),
            });
        }
        if at(Block::Noise) != 0.0 {
            specs.push(FaultSpec::Noise {
                channel,
                sigma: at(Block::Noise),
                cutoff: at(Block::NoiseCutoff),
                seed: at(Block::NoiseSeed) as u64,
                components: 64,
                onset: at(Block::NoiseOnset),
            });
        }
    }
    specs
}

fn process<const N: usize>(specs: &[FaultSpec]) -> Result<Box<dyn Signals>, String> {
    let identity = nalgebra::SMatrix::<f64, N, N>::identity();
    let channels = FaultChannels::new(identity, identity, identity);
    let process = FaultProcess::<N>::from_specs(specs, &channels, "scenario")
        .map_err(|e| format!("invalid parameter: {e}"))?;
    Ok(Box::new(process))
}

impl Model for Faults {
    type Setup = FaultsSetup;

    fn setup(resources: &Resources) -> Result<FaultsSetup, String> {
        let robot = robot_resource::load(resources)?;
        let n = robot.dof();
        let table = match resources.read_optional(TABLE_FILE)? {
            None => None,
            Some(text) => Some(
                FaultTable::parse(text.as_bytes(), &format!("resources/{TABLE_FILE}"), n).map_err(
                    |e| format!("{e} (the robot of resources/robot.json has {n} joints)"),
                )?,
            ),
        };
        Ok(FaultsSetup::new(robot, table))
    }

    fn info(setup: &FaultsSetup) -> ModelInfo {
        table::info(setup)
    }

    fn resource_files(setup: &FaultsSetup) -> Vec<(String, String)> {
        let mut files = vec![(
            robot_resource::ROBOT_FILE.to_string(),
            robot_resource::canonical_json(&setup.robot),
        )];
        if let Some(csv) = setup.table_csv() {
            files.push((TABLE_FILE.to_string(), csv));
        }
        files
    }

    fn configure(setup: &FaultsSetup, v: &[f64]) -> Result<Self, String> {
        let l = setup.layout;
        let table = match (v[l.table()] as i32, &setup.table) {
            (0, _) => None,
            (_, None) => {
                return Err(format!(
                    "invalid parameter: `table` = 1 but the FMU carries no resources/{TABLE_FILE}"
                ));
            }
            (_, Some(t)) => {
                let columns = Channel::all(l.n)
                    .map(|c| t.channels().iter().position(|&d| d == c))
                    .collect();
                Some((t.clone(), columns))
            }
        };
        for (slot, c) in Channel::all(l.n).enumerate() {
            let (sigma, cutoff) = (
                v[l.block(Block::Noise) + slot],
                v[l.block(Block::NoiseCutoff) + slot],
            );
            if sigma < 0.0 {
                return Err(format!(
                    "invalid parameter: `{}` (an RMS value) must be >= 0, got {sigma}",
                    l.name(Block::Noise, c)
                ));
            }
            // Values are finite here (the layer checks every value it is given).
            if sigma != 0.0 && cutoff <= 0.0 {
                return Err(format!(
                    "invalid parameter: `{}` must be > 0 when `{}` is set, got {cutoff}",
                    l.name(Block::NoiseCutoff, c),
                    l.name(Block::Noise, c)
                ));
            }
        }
        let specs = scenario_specs(&l, v);
        let signals = faultpid::with_dof!(l.n, N => process::<N>(&specs)?, else return Err(format!(
            "the robot has {} joints; the FMU serves 1 to {}", l.n, robot_resource::MAX_DOF)));
        let onsets = signals.breakpoints();
        Ok(Faults {
            layout: l,
            table,
            signals,
            onsets,
        })
    }

    fn initialize(&self, _v: &mut [f64]) {}

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        let l = self.layout;
        let t = v[0].re();
        // Every evaluation (each directional derivative, each ME call) passes here: no heap.
        let mut buffer = [0.0; 3 * robot_resource::MAX_DOF];
        let phi = &mut buffer[..3 * l.n];
        self.signals.at(t, phi);
        if let Some((table, columns)) = &self.table {
            for (slot, column) in phi.iter_mut().zip(columns) {
                if let Some(c) = column {
                    *slot += table.held_value(*c, t);
                }
            }
        }
        for (k, &x) in phi.iter().enumerate() {
            v[l.phi() + k] = D::from(x);
        }
    }

    fn next_event_time(&self, time: f64) -> Option<f64> {
        // The table's own rule (with its slack) for its samples, the onsets exactly.
        let sample = self
            .table
            .as_ref()
            .and_then(|(t, _)| t.next_sample_after(time));
        let onset = self.onsets.iter().copied().find(|&e| e > time);
        match (sample, onset) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    fn cs_memory_len(_setup: &FaultsSetup) -> usize {
        0
    }

    fn cs_reset(&self, _memory: &mut [f64]) {}

    fn cs_step(
        &self,
        _memory: &mut [f64],
        _v: &mut [f64],
        _time: f64,
        _step: f64,
    ) -> Result<(), String> {
        // No states: the layer recomputes the outputs at the new time.
        Ok(())
    }
}

fmi2_layer::export_fmi2!(crate::Faults);

//! The faults FMU's variable table for `n` joints: the Integer parameter `table`, eight blocks
//! of per-channel scenario parameters, and the outputs `phi_p[1..n]`, `phi_v[1..n]`,
//! `phi_a[1..n]`; value references computed from `n` ([`Layout`]), units by joint kind (a
//! position fault in the joint's position unit, and so on).

use crate::FaultsSetup;
use crate::robot_resource;
use faultpid::faults::{Channel, ChannelGroup};
use fmi2_layer::model::{Causality as C, Initial as I, Variability as V, VariableType};
use fmi2_layer::{DefaultExperiment, ModelInfo, Variable, units};

/// One block of per-channel scenario parameters (3n entries each, in `Channel::all` order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// Bias value.
    Bias,
    /// Bias onset \[s\].
    BiasOnset,
    /// Drift rate (per second).
    Drift,
    /// Drift onset \[s\].
    DriftOnset,
    /// Noise RMS.
    Noise,
    /// Noise cut-off \[Hz\].
    NoiseCutoff,
    /// Noise seed (Integer).
    NoiseSeed,
    /// Noise onset \[s\].
    NoiseOnset,
}

impl Block {
    /// Every block, in value-reference order.
    pub const ALL: [Block; 8] = [
        Block::Bias,
        Block::BiasOnset,
        Block::Drift,
        Block::DriftOnset,
        Block::Noise,
        Block::NoiseCutoff,
        Block::NoiseSeed,
        Block::NoiseOnset,
    ];

    /// The suffix of the parameter names (`phi_p_bias[1]`).
    pub fn suffix(self) -> &'static str {
        match self {
            Block::Bias => "bias",
            Block::BiasOnset => "bias_onset",
            Block::Drift => "drift",
            Block::DriftOnset => "drift_onset",
            Block::Noise => "noise",
            Block::NoiseCutoff => "noise_cutoff",
            Block::NoiseSeed => "noise_seed",
            Block::NoiseOnset => "noise_onset",
        }
    }
}

/// Value references for `n` joints: `time` 0, `table` 1, the eight scenario blocks, then the
/// outputs `phi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of joints.
    pub n: usize,
}

impl Layout {
    /// The layout of `n` joints.
    pub const fn new(n: usize) -> Self {
        Layout { n }
    }
    /// The Integer parameter `table`.
    pub const fn table(&self) -> usize {
        1
    }
    /// First entry of a scenario block.
    pub const fn block(&self, block: Block) -> usize {
        2 + (block as usize) * 3 * self.n
    }
    /// `phi_p[1]`, the first output (then `phi_v`, `phi_a`).
    pub const fn phi(&self) -> usize {
        2 + Block::ALL.len() * 3 * self.n
    }
    /// Number of variables.
    pub const fn len(&self) -> usize {
        self.phi() + 3 * self.n
    }
    /// Never empty; for clippy's `len_without_is_empty`.
    pub const fn is_empty(&self) -> bool {
        false
    }
    /// The name of a scenario parameter of channel `c`, e.g. `phi_v_drift[2]`.
    pub fn name(&self, block: Block, c: Channel) -> String {
        format!(
            "phi_{}_{}[{}]",
            c.group.letter(),
            block.suffix(),
            c.joint + 1
        )
    }
}

/// The variable table of a setup with its default start values (`table` = 1 when the FMU
/// carries a table, every scenario off).
pub fn info(setup: &FaultsSetup) -> ModelInfo {
    let l = setup.layout;
    let n = l.n;
    let joints = &setup.joints;
    let (pos, vel, eff) = (
        joints.position_units(),
        joints.velocity_units(),
        joints.effort_units(),
    );
    let unit_of = |c: Channel| -> &'static str {
        match c.group {
            ChannelGroup::Position => pos[c.joint],
            ChannelGroup::Velocity => vel[c.joint],
            ChannelGroup::Actuator => eff[c.joint],
        }
    };
    let rate_of = |c: Channel| units::per_second(unit_of(c));
    let what = |c: Channel| {
        let kind = match c.group {
            ChannelGroup::Position => "position sensor",
            ChannelGroup::Velocity => "velocity sensor",
            ChannelGroup::Actuator => "actuator",
        };
        format!("{kind} fault {} of {}", c.csv_name(), joints.label(c.joint))
    };
    let mut vars = vec![Variable::time()];
    let has_table = setup.table.is_some();
    vars.push(Variable {
        name: "table".into(),
        description: if has_table {
            "1: play resources/faults.csv (held: the row of the last sample time <= t); 0: no table (zeros)".into()
        } else {
            "0: no table (this FMU carries no resources/faults.csv; package one with faultpid fmu build --faults)".into()
        },
        causality: C::Parameter,
        variability: V::Fixed,
        initial: Some(I::Exact),
        // Without a table, 0 is the only legal value.
        value_type: VariableType::Integer {
            min: Some(0),
            max: Some(i32::from(has_table)),
        },
        unit: None,
        start: Some(if has_table { 1.0 } else { 0.0 }),
        derivative_of: None,
    });
    for block in Block::ALL {
        for c in Channel::all(n) {
            let name = l.name(block, c);
            let v = match block {
                Block::Bias => Variable::real_parameter(
                    name,
                    format!("Bias of the {} (0: off)", what(c)),
                    unit_of(c),
                    0.0,
                ),
                Block::Drift => Variable::real_parameter(
                    name,
                    format!("Drift rate of the {}: rate*(t - onset) (0: off)", what(c)),
                    rate_of(c),
                    0.0,
                ),
                Block::Noise => Variable::real_parameter(
                    name,
                    format!(
                        "RMS of band-limited noise on the {} (0: off; 64 sinusoids up to the cut-off)",
                        what(c)
                    ),
                    unit_of(c),
                    0.0,
                ),
                Block::NoiseCutoff => Variable::real_parameter(
                    name,
                    format!("Cut-off frequency of the noise on the {}", what(c)),
                    "Hz",
                    10.0,
                ),
                Block::NoiseSeed => Variable {
                    name,
                    description: format!("Seed of the noise's phases on the {}", what(c)),
                    causality: C::Parameter,
                    variability: V::Fixed,
                    initial: Some(I::Exact),
                    value_type: VariableType::Integer {
                        min: Some(0),
                        max: None,
                    },
                    unit: None,
                    start: Some(0.0),
                    derivative_of: None,
                },
                Block::BiasOnset | Block::DriftOnset | Block::NoiseOnset => {
                    Variable::real_parameter(
                        name,
                        format!(
                            "Onset time of the {} of the {}",
                            block.suffix().trim_end_matches("_onset"),
                            what(c)
                        ),
                        "s",
                        0.0,
                    )
                }
            };
            vars.push(v);
        }
    }
    for c in Channel::all(n) {
        vars.push(Variable::real(
            c.csv_name(),
            format!(
                "The {}: table (held) + bias + drift + noise; connect to the plant's {}",
                what(c),
                c.csv_name()
            ),
            C::Output,
            V::Continuous,
            Some(I::Calculated),
            unit_of(c),
            None,
        ));
    }
    debug_assert_eq!(vars.len(), l.len());
    let units = units::table(vars.iter().filter_map(|v| v.unit.as_deref()));
    // The default experiment spans the table at its mean sample interval.
    let (stop, step) = match &setup.table {
        Some(t) => {
            let times = t.times();
            let (first, last) = (times[0], times[times.len() - 1]);
            if last > first {
                (last, (last - first) / (times.len() - 1) as f64)
            } else {
                (2.0, 1e-3)
            }
        }
        None => (2.0, 1e-3),
    };
    let mut fingerprint = robot_resource::canonical_json(&setup.robot);
    if let Some(csv) = setup.table_csv() {
        fingerprint.push_str(&csv);
    }
    ModelInfo {
        model_name: "faultpid fault injection (phi_p, phi_v, phi_a for the plant's fault inputs)"
            .into(),
        model_identifier: "faultpid_faults".into(),
        description: format!(
            "Fault signals for the {n}-joint robot of resources/robot.json (joints {}): a held table and bias, drift and noise scenarios",
            joints.names.join(", ")
        ),
        variables: vars,
        units,
        default_experiment: DefaultExperiment {
            start: 0.0,
            stop,
            step,
        },
        states: Vec::new(),
        equations_html: EQUATIONS.to_string(),
        usage_html: USAGE.to_string(),
        fingerprint,
    }
}

const EQUATIONS: &str = "<pre>
phi_c(t) = table * T_c(t_i)                      t_i = the last sample time of resources/faults.csv with t_i <= t
         + bias_c               (t >= bias_onset_c)
         + drift_c*(t - drift_onset_c)  (t >= drift_onset_c)
         + noise_c * n_c(t)     (t >= noise_onset_c; n_c: 64 sinusoids up to noise_cutoff_c, phases from noise_seed_c)
</pre>
<p>The table is held, not interpolated: over [t_i, t_(i+1)) every output is the row of t_i, the
hold of the sampled-data game faultpid synthesises (its phi_star.csv). A channel the table does
not list is zero; before the first sample the first row applies. A communication point within
1e-6 of the smallest sample interval before a sample time counts as that time (masters that add
up t += H arrive a few ulps early). Gain-drop and dropout faults, which depend on the true
position or velocity, cannot be expressed here: this FMU does not see the plant's state.</p>";

const USAGE: &str = "<p>Connect phi_p[j], phi_v[j], phi_a[j] to the plant FMU's inputs of the same
names. <b>Co-simulation</b>: after fmi2DoStep to t + H the outputs are the signals at t + H, for
any communication step. <b>Model exchange</b>: no states; fmi2NewDiscreteStates announces the
next time event (the next table sample or scenario onset). Set table = 0 for the nominal loop.</p>";

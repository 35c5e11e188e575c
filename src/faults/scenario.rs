//! The fault scenarios a user can simulate, each producing φ(t).
//!
//! Two families:
//! * **signal faults** define φ on one channel directly: `bias`, `drift`, `noise`, and `table` (a CSV);
//! * **reading faults** define what the *sensor reading* of one joint does — `gain-drop` (reading
//!   scaled by 1−ρ) and `dropout` (reading frozen or zero in windows) — and φ is the signal that
//!   produces it: the desired reading deviation `d` is mapped through the channel, `φ = F⁻¹·d`
//!   (with the default `F = I`, `φ = d`). They exist for the sensor groups only and need `F` invertible.
//!
//! Several faults may be active at once; their φ add up. Times are right-continuous: a fault whose
//! onset is `t0` is active at `t0`; a dropout window `[s, s + duration)` is inactive at its end.

use super::noise::BandLimitedNoise;
use super::{Channel, ChannelGroup, FaultChannels, FaultTable, FaultVector};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One fault as written in a config file (`[[faults]]`) or on the command line (`--fault`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FaultSpec {
    /// No fault (useful on the command line: `--fault none`).
    None,
    /// Constant bias `φ = value` from `onset` on.
    Bias {
        /// Channel such as `p1`, `v2`, `a3`.
        channel: String,
        /// Bias in the channel's unit.
        value: f64,
        /// Start time \[s\].
        #[serde(default)]
        onset: f64,
    },
    /// Ramp `φ = rate·(t − onset)` from `onset` on.
    Drift {
        /// Channel such as `p1`.
        channel: String,
        /// Slope per second.
        rate: f64,
        /// Start time \[s\].
        #[serde(default)]
        onset: f64,
    },
    /// Sensor gain drop: the reading becomes `(1 − rho)·true value` from `onset` on.
    GainDrop {
        /// Sensor channel (`p…` or `v…`).
        channel: String,
        /// Fraction lost, in [0, 1] (1 = reading stuck at zero).
        rho: f64,
        /// Start time \[s\].
        #[serde(default)]
        onset: f64,
    },
    /// Intermittent dropout: in each window the reading is frozen at its value at the window's
    /// start (`mode = "freeze"`) or reads zero (`mode = "zero"`).
    Dropout {
        /// Sensor channel (`p…` or `v…`).
        channel: String,
        /// `freeze` or `zero`.
        #[serde(default)]
        mode: DropoutMode,
        /// Start of the first window \[s\].
        start: f64,
        /// Length of each window \[s\].
        duration: f64,
        /// Distance between window starts \[s\] (needed when `count > 1`).
        #[serde(default)]
        period: Option<f64>,
        /// Number of windows.
        #[serde(default = "one")]
        count: usize,
    },
    /// Band-limited noise of RMS `sigma` and cut-off `cutoff` Hz, reproducible from `seed`.
    Noise {
        /// Channel such as `p1`.
        channel: String,
        /// RMS value.
        sigma: f64,
        /// Cut-off frequency \[Hz\].
        cutoff: f64,
        /// Seed of the phase generator.
        #[serde(default)]
        seed: u64,
        /// Number of sinusoids.
        #[serde(default = "default_components")]
        components: usize,
        /// Start time \[s\].
        #[serde(default)]
        onset: f64,
    },
    /// A CSV table φ(t) in fmpy's input-file format (see [`FaultTable`]).
    Table {
        /// Path of the CSV file (relative to the working directory).
        path: PathBuf,
    },
}

fn one() -> usize {
    1
}

fn default_components() -> usize {
    64
}

/// What a dropped-out sensor reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DropoutMode {
    /// The last good reading is held.
    #[default]
    Freeze,
    /// The reading is zero.
    Zero,
}

/// A fault ready to evaluate.
#[derive(Debug, Clone)]
enum Elementary {
    Bias {
        channel: Channel,
        value: f64,
        onset: f64,
    },
    Drift {
        channel: Channel,
        rate: f64,
        onset: f64,
    },
    Noise {
        channel: Channel,
        noise: BandLimitedNoise,
        onset: f64,
    },
    Table(FaultTable),
    GainDrop {
        channel: Channel,
        rho: f64,
        onset: f64,
    },
    Dropout {
        channel: Channel,
        mode: DropoutMode,
        windows: Vec<(f64, f64)>,
        /// `(window index, reading at the window's start)` once captured.
        held: Option<(usize, f64)>,
    },
}

/// A set of faults evaluated as φ(t, q, q'), with the memory a frozen sensor needs.
///
/// Call [`FaultProcess::sample`] in time order at the grid points (it captures frozen readings);
/// [`FaultProcess::value`] evaluates without changing the memory (for adaptive integrators, which
/// must call `sample` at every [`FaultProcess::breakpoints`] time).
#[derive(Debug, Clone)]
pub struct FaultProcess<const N: usize> {
    faults: Vec<Elementary>,
    /// `F⁻¹` per sensor group, present when a reading fault needs it.
    inverse: [Option<SMatrix<f64, N, N>>; 2],
}

/// A fault spec that cannot be built; `field` names the offending entry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct FaultError {
    /// Dotted path of the offending field, e.g. `faults[1].rho`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl<const N: usize> FaultProcess<N> {
    /// A process with no faults (φ ≡ 0).
    pub fn none() -> Self {
        FaultProcess {
            faults: Vec::new(),
            inverse: [None, None],
        }
    }

    /// Build from specs; `prefix` names the list in errors (e.g. `faults` or `--fault`).
    pub fn from_specs(
        specs: &[FaultSpec],
        channels: &FaultChannels<N>,
        prefix: &str,
    ) -> Result<Self, FaultError> {
        let mut process = FaultProcess::none();
        for (i, spec) in specs.iter().enumerate() {
            let at = |field: &str| format!("{prefix}[{i}].{field}");
            let err = |field: &str, message: String| FaultError {
                field: at(field),
                message,
            };
            let channel_of = |name: &str| {
                Channel::parse_short(name, N).map_err(|message| err("channel", message))
            };
            let finite = |field: &str, value: f64| {
                if value.is_finite() {
                    Ok(value)
                } else {
                    Err(err(field, format!("must be a finite number, got {value}")))
                }
            };
            let time = |field: &str, value: f64| {
                let v = finite(field, value)?;
                if v < 0.0 {
                    return Err(err(field, format!("must be a time ≥ 0, got {v}")));
                }
                Ok(v)
            };
            let elementary = match spec {
                FaultSpec::None => continue,
                FaultSpec::Bias {
                    channel,
                    value,
                    onset,
                } => Elementary::Bias {
                    channel: channel_of(channel)?,
                    value: finite("value", *value)?,
                    onset: time("onset", *onset)?,
                },
                FaultSpec::Drift {
                    channel,
                    rate,
                    onset,
                } => Elementary::Drift {
                    channel: channel_of(channel)?,
                    rate: finite("rate", *rate)?,
                    onset: time("onset", *onset)?,
                },
                FaultSpec::Noise {
                    channel,
                    sigma,
                    cutoff,
                    seed,
                    components,
                    onset,
                } => {
                    let sigma = finite("sigma", *sigma)?;
                    if sigma < 0.0 {
                        return Err(err("sigma", format!("must be ≥ 0, got {sigma}")));
                    }
                    let cutoff = finite("cutoff", *cutoff)?;
                    if cutoff <= 0.0 {
                        return Err(err(
                            "cutoff",
                            format!("must be a frequency > 0 Hz, got {cutoff}"),
                        ));
                    }
                    if *components == 0 {
                        return Err(err("components", "must be at least 1".into()));
                    }
                    Elementary::Noise {
                        channel: channel_of(channel)?,
                        noise: BandLimitedNoise::new(sigma, cutoff, *components, *seed),
                        onset: time("onset", *onset)?,
                    }
                }
                FaultSpec::Table { path } => Elementary::Table(
                    FaultTable::read(path, N).map_err(|e| err("path", e.to_string()))?,
                ),
                FaultSpec::GainDrop {
                    channel,
                    rho,
                    onset,
                } => {
                    let channel = channel_of(channel)?;
                    process.require_sensor(channel, channels, &at("channel"))?;
                    let rho = finite("rho", *rho)?;
                    if !(0.0..=1.0).contains(&rho) {
                        return Err(err("rho", format!("must lie in [0, 1], got {rho}")));
                    }
                    Elementary::GainDrop {
                        channel,
                        rho,
                        onset: time("onset", *onset)?,
                    }
                }
                FaultSpec::Dropout {
                    channel,
                    mode,
                    start,
                    duration,
                    period,
                    count,
                } => {
                    let channel = channel_of(channel)?;
                    process.require_sensor(channel, channels, &at("channel"))?;
                    let start = time("start", *start)?;
                    let duration = finite("duration", *duration)?;
                    if duration <= 0.0 {
                        return Err(err("duration", format!("must be > 0, got {duration}")));
                    }
                    if *count == 0 {
                        return Err(err("count", "must be at least 1".into()));
                    }
                    let period = match (period, *count) {
                        (_, 1) => duration,
                        (None, _) => {
                            return Err(err("period", "is required when count > 1".into()));
                        }
                        (Some(p), _) => {
                            let p = finite("period", *p)?;
                            if p < duration {
                                return Err(err(
                                    "period",
                                    format!("must be ≥ duration ({duration}), got {p}"),
                                ));
                            }
                            p
                        }
                    };
                    let windows = (0..*count)
                        .map(|k| {
                            let s = start + k as f64 * period;
                            (s, s + duration)
                        })
                        .collect();
                    Elementary::Dropout {
                        channel,
                        mode: *mode,
                        windows,
                        held: None,
                    }
                }
            };
            process.faults.push(elementary);
        }
        Ok(process)
    }

    /// Check that a reading fault targets a sensor group whose channel matrix is invertible.
    fn require_sensor(
        &mut self,
        channel: Channel,
        channels: &FaultChannels<N>,
        field: &str,
    ) -> Result<(), FaultError> {
        let slot = match channel.group {
            ChannelGroup::Position => 0,
            ChannelGroup::Velocity => 1,
            ChannelGroup::Actuator => {
                return Err(FaultError {
                    field: field.to_string(),
                    message: "gain-drop and dropout act on sensor readings: use a p… or v… channel"
                        .into(),
                });
            }
        };
        if self.inverse[slot].is_none() {
            let inverse = channels
                .matrix(channel.group)
                .try_inverse()
                .filter(|m| m.iter().all(|v| v.is_finite()))
                .ok_or_else(|| FaultError {
                    field: field.to_string(),
                    message: format!(
                        "a reading fault on channel {channel} needs an invertible F{} matrix",
                        channel.group.letter()
                    ),
                })?;
            self.inverse[slot] = Some(inverse);
        }
        Ok(())
    }

    /// Whether no fault is configured.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// Times where φ or its slope may jump (onsets, window edges, table samples), sorted.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for fault in &self.faults {
            match fault {
                Elementary::Bias { onset, .. }
                | Elementary::Drift { onset, .. }
                | Elementary::Noise { onset, .. }
                | Elementary::GainDrop { onset, .. } => out.push(*onset),
                Elementary::Table(table) => out.extend_from_slice(table.times()),
                Elementary::Dropout { windows, .. } => {
                    for (s, e) in windows {
                        out.push(*s);
                        out.push(*e);
                    }
                }
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// φ at time `t` for true positions `q` and velocities `qdot`, capturing frozen readings.
    pub fn sample(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
    ) -> FaultVector<f64, N> {
        if self.faults.is_empty() {
            return FaultVector::zeros();
        }
        for fault in &mut self.faults {
            if let Elementary::Dropout {
                channel,
                windows,
                held,
                ..
            } = fault
                && let Some(w) = window_index(windows, t)
                && held.map(|(k, _)| k) != Some(w)
            {
                *held = Some((w, reading(*channel, q, qdot)));
            }
        }
        self.value(t, q, qdot)
    }

    /// φ at time `t` without touching the memory of frozen readings.
    pub fn value(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
    ) -> FaultVector<f64, N> {
        let mut phi = FaultVector::<f64, N>::zeros();
        if self.faults.is_empty() {
            return phi;
        }
        // Desired reading deviations of the sensor groups, mapped through F⁻¹ at the end.
        let mut deviation = [SVector::<f64, N>::zeros(); 2];
        for fault in &self.faults {
            match fault {
                Elementary::Bias {
                    channel,
                    value,
                    onset,
                } => {
                    if t >= *onset {
                        add(&mut phi, *channel, *value);
                    }
                }
                Elementary::Drift {
                    channel,
                    rate,
                    onset,
                } => {
                    if t >= *onset {
                        add(&mut phi, *channel, rate * (t - onset));
                    }
                }
                Elementary::Noise {
                    channel,
                    noise,
                    onset,
                } => {
                    if t >= *onset {
                        add(&mut phi, *channel, noise.value(t));
                    }
                }
                Elementary::Table(table) => {
                    for (c, channel) in table.channels().iter().enumerate() {
                        add(&mut phi, *channel, table.value(c, t));
                    }
                }
                Elementary::GainDrop {
                    channel,
                    rho,
                    onset,
                } => {
                    if t >= *onset {
                        deviation[channel.group.column()][channel.joint] +=
                            -rho * reading(*channel, q, qdot);
                    }
                }
                Elementary::Dropout {
                    channel,
                    mode,
                    windows,
                    held,
                } => {
                    if let Some(w) = window_index(windows, t) {
                        let now = reading(*channel, q, qdot);
                        let target = match mode {
                            DropoutMode::Zero => 0.0,
                            DropoutMode::Freeze => match held {
                                Some((k, value)) if *k == w => *value,
                                _ => now,
                            },
                        };
                        deviation[channel.group.column()][channel.joint] += target - now;
                    }
                }
            }
        }
        for (slot, d) in deviation.iter().enumerate() {
            if let Some(inverse) = &self.inverse[slot] {
                let mapped = inverse * d;
                let mut column = phi.column_mut(slot);
                column += mapped;
            }
        }
        phi
    }
}

fn add<const N: usize>(phi: &mut FaultVector<f64, N>, channel: Channel, value: f64) {
    phi[(channel.joint, channel.group.column())] += value;
}

/// The true value the sensor of `channel` measures.
fn reading<const N: usize>(channel: Channel, q: &SVector<f64, N>, qdot: &SVector<f64, N>) -> f64 {
    match channel.group {
        ChannelGroup::Position => q[channel.joint],
        ChannelGroup::Velocity => qdot[channel.joint],
        ChannelGroup::Actuator => unreachable!("reading faults are validated to be sensor faults"),
    }
}

fn window_index(windows: &[(f64, f64)], t: f64) -> Option<usize> {
    windows.iter().position(|&(s, e)| t >= s && t < e)
}

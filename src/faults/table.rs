//! Fault signals as a table φ(t) in fmpy's input-file format.
//!
//! The format is the one `fmpy.util.read_csv` reads and `fmpy simulate --input-file` applies: a
//! header `time,<name>,…` followed by one row per sample, names being the plant FMU's inputs
//! (`phi_p[1]` … `phi_a[3]`). Between samples the value is interpolated linearly; before the first
//! and after the last sample it is held; two rows with the same time are a step, and at that time
//! the value after the step applies (what fmpy's co-simulation master applies at events).
//!
//! A table can also be read with **sample-and-hold** semantics ([`FaultTable::held_value`]): the
//! value of the last sample at or before `t`, held until the next. That is how the sampled-data
//! game holds φ over each step, and what the fault-injection FMU plays.

use super::Channel;
use crate::output::format_f64;
use std::io::{Read, Write};
use std::path::Path;

/// The value at `t` of samples `values` at non-decreasing `times`, with fmpy's input-file
/// semantics: linear between samples, held before the first and after the last, and at a repeated
/// time (a step) the value after the step (right-continuous, like fmpy's co-simulation master).
/// Shared by fault tables and by any other input table (e.g. the FMU cross-checks' force inputs).
pub fn interpolate(times: &[f64], values: &[f64], t: f64) -> f64 {
    let n = times.len();
    // Rightmost sample at or before t: right-continuous at steps.
    let after = times.partition_point(|&ti| ti <= t);
    if after == 0 {
        return values[0];
    }
    if after == n {
        return values[n - 1];
    }
    let i = after - 1;
    let (t0, t1) = (times[i], times[i + 1]);
    let w = (t - t0) / (t1 - t0);
    values[i] + w * (values[i + 1] - values[i])
}

/// A communication point this fraction of the table's smallest sample interval before a sample
/// time counts as that time in [`FaultTable::held_value`]: masters that accumulate `t += H`
/// arrive ulps early, and a hold must not fall back a whole sample for that.
pub const HOLD_SLACK: f64 = 1e-6;

/// A fault table: sample times and, per listed channel, its samples. Unlisted channels are zero.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultTable {
    times: Vec<f64>,
    channels: Vec<Channel>,
    /// `values[c][i]`: channel `c` at `times[i]`.
    values: Vec<Vec<f64>>,
    /// [`HOLD_SLACK`] × the smallest positive sample interval (0 for a single time).
    slack: f64,
}

/// Why a fault table could not be used.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be read.
    #[error("cannot read fault table {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The content is not a valid table.
    #[error("fault table {origin}: {message}")]
    Invalid {
        /// File name or description of the source.
        origin: String,
        /// What is wrong, naming the row or column.
        message: String,
    },
}

impl FaultTable {
    /// Build a table from columns, checking times and values.
    pub fn new(
        times: Vec<f64>,
        channels: Vec<Channel>,
        values: Vec<Vec<f64>>,
    ) -> Result<Self, String> {
        if times.is_empty() {
            return Err("the table has no rows".into());
        }
        if values.len() != channels.len() || values.iter().any(|v| v.len() != times.len()) {
            return Err("every channel needs one value per time".into());
        }
        for (i, w) in times.windows(2).enumerate() {
            if w[1] < w[0] {
                return Err(format!(
                    "time must not decrease: row {} has t = {} after t = {}",
                    i + 2,
                    w[1],
                    w[0]
                ));
            }
        }
        for (c, v) in channels.iter().zip(&values) {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!(
                    "column `{}` row {}: value is not finite",
                    c.csv_name(),
                    i + 1
                ));
            }
        }
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(format!("row {}: time is not finite", i + 1));
        }
        for (k, a) in channels.iter().enumerate() {
            if channels[..k].contains(a) {
                return Err(format!("column `{}` appears twice", a.csv_name()));
            }
        }
        let smallest = times
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min);
        let slack = if smallest.is_finite() {
            HOLD_SLACK * smallest
        } else {
            0.0
        };
        Ok(FaultTable {
            times,
            channels,
            values,
            slack,
        })
    }

    /// Index of the sample a hold plays at `t`: the last sample at or before `t` (within the
    /// slack of [`HOLD_SLACK`]); `None` before the first sample.
    fn held_index(&self, t: f64) -> Option<usize> {
        self.times
            .partition_point(|&ti| ti <= t + self.slack)
            .checked_sub(1)
    }

    /// Value of channel index `c` at `t` under sample-and-hold: the last sample at or before `t`
    /// (of a repeated time, the last row), the first sample before the table starts.
    pub fn held_value(&self, c: usize, t: f64) -> f64 {
        self.values[c][self.held_index(t).unwrap_or(0)]
    }

    /// The first sample time after `t` at which [`FaultTable::held_value`] moves on (beyond the
    /// slack), if any: the next time event of a hold.
    pub fn next_sample_after(&self, t: f64) -> Option<f64> {
        let next = self.held_index(t).map_or(0, |i| i + 1);
        self.times.get(next).copied()
    }

    /// Sample times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The channels the table defines.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// The samples of channel index `c` (into [`FaultTable::channels`]), one per time.
    pub fn samples(&self, c: usize) -> &[f64] {
        &self.values[c]
    }

    /// Value of channel index `c` (into [`FaultTable::channels`]) at time `t`.
    pub fn value(&self, c: usize, t: f64) -> f64 {
        interpolate(&self.times, &self.values[c], t)
    }

    /// Parse a table from CSV text; `origin` names the source in error messages.
    pub fn parse(text: impl Read, origin: &str, dof: usize) -> Result<Self, TableError> {
        let invalid = |message: String| TableError::Invalid {
            origin: origin.to_string(),
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(text);
        let header = reader
            .headers()
            .map_err(|e| invalid(format!("cannot read the header: {e}")))?
            .clone();
        let names: Vec<String> = header
            .iter()
            .map(|h| h.trim_matches('"').to_string())
            .collect();
        if names.first().map(String::as_str) != Some("time") {
            return Err(invalid(
                "the first column must be `time` (fmpy input-file format)".into(),
            ));
        }
        let mut channels = Vec::new();
        for name in &names[1..] {
            let channel = Channel::parse_csv_name(name, dof).ok_or_else(|| {
                invalid(format!(
                    "unknown column `{name}`: expected fault inputs phi_p[1..{dof}], phi_v[1..{dof}] or phi_a[1..{dof}]"
                ))
            })?;
            channels.push(channel);
        }
        let mut times = Vec::new();
        let mut values = vec![Vec::new(); channels.len()];
        for (row, record) in reader.records().enumerate() {
            let line = row + 2;
            let record = record.map_err(|e| invalid(format!("line {line}: {e}")))?;
            if record.len() != names.len() {
                return Err(invalid(format!(
                    "line {line}: {} fields, the header has {}",
                    record.len(),
                    names.len()
                )));
            }
            for (col, field) in record.iter().enumerate() {
                let x: f64 = field.parse().map_err(|_| {
                    invalid(format!(
                        "line {line}, column `{}`: `{field}` is not a number",
                        names[col]
                    ))
                })?;
                if col == 0 {
                    times.push(x);
                } else {
                    values[col - 1].push(x);
                }
            }
        }
        FaultTable::new(times, channels, values).map_err(invalid)
    }

    /// Read a table from a CSV file.
    pub fn read(path: &Path, dof: usize) -> Result<Self, TableError> {
        let file = std::fs::File::open(path).map_err(|source| TableError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(file, &path.display().to_string(), dof)
    }

    /// Write the table as CSV (header `time,phi_…`), values in shortest round-trip form.
    pub fn write_csv(&self, mut out: impl Write) -> std::io::Result<()> {
        let mut header = String::from("time");
        for c in &self.channels {
            header.push(',');
            header.push_str(&c.csv_name());
        }
        writeln!(out, "{header}")?;
        for (i, t) in self.times.iter().enumerate() {
            let mut line = format_f64(*t);
            for v in &self.values {
                line.push(',');
                line.push_str(&format_f64(v[i]));
            }
            writeln!(out, "{line}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::faults::ChannelGroup;

    fn table() -> FaultTable {
        let p1 = Channel {
            group: ChannelGroup::Position,
            joint: 0,
        };
        FaultTable::new(
            vec![0.0, 0.001, 0.002, 0.002, 0.004],
            vec![p1],
            vec![vec![1.0, 2.0, 3.0, 4.0, 5.0]],
        )
        .unwrap()
    }

    #[test]
    fn hold_plays_the_last_sample_at_or_before_t() {
        let t = table();
        // At the samples, between them, before the first and after the last.
        for (at, want) in [
            (-1.0, 1.0),
            (0.0, 1.0),
            (0.0005, 1.0),
            (0.001, 2.0),
            (0.0019, 2.0),
            (0.002, 4.0), // a repeated time: the last row (right-continuous step)
            (0.003, 4.0),
            (0.004, 5.0),
            (9.0, 5.0),
        ] {
            assert_eq!(t.held_value(0, at), want, "t = {at}");
        }
        // A communication point a few ulps early (0.1 + 0.2 style accumulation) is that sample.
        let early = 0.001 - 4.0 * f64::EPSILON * 0.001;
        assert_eq!(t.held_value(0, early), 2.0);
        // But a real fraction of a step before is not (1e-6 of the 1 ms interval is the slack).
        assert_eq!(t.held_value(0, 0.001 - 1e-8), 1.0);
    }

    #[test]
    fn next_sample_is_the_next_time_the_hold_moves() {
        let t = table();
        assert_eq!(t.next_sample_after(-1.0), Some(0.0));
        assert_eq!(t.next_sample_after(0.0), Some(0.001));
        assert_eq!(t.next_sample_after(0.0015), Some(0.002));
        assert_eq!(t.next_sample_after(0.002), Some(0.004));
        assert_eq!(t.next_sample_after(0.004), None);
    }
}

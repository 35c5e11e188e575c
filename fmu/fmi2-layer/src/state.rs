//! FMU state snapshots and their byte format.
//!
//! A snapshot holds values, never pointers: the mode, the times, every variable value and the
//! co-simulation solver memory (Integer variables are in the value array as exact `f64`s, so the
//! format is type-agnostic). Its serialized form is self-describing and versioned:
//!
//! ```text
//! magic "FPIDFMUS" | u32 format version (1) | u32 len + GUID bytes | u8 fmuType | u8 mode
//! | f64 time | f64 start time | u8 stop defined | f64 stop time
//! | u32 n + n × f64 values | u32 m + m × f64 solver memory          (all little-endian)
//! ```
//!
//! Deserialization checks every field (magic, version, GUID, interface type, mode, lengths, no
//! trailing bytes), so a state from another FMU, another version or a truncated buffer is rejected.

use crate::mode::Mode;

/// Magic bytes that start a serialized state.
pub const MAGIC: &[u8; 8] = b"FPIDFMUS";
/// Version of the byte format.
pub const FORMAT_VERSION: u32 = 1;

/// A saved FMU state.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Interface type the state belongs to (0 = ME, 1 = CS).
    pub fmu_type: u8,
    /// Mode.
    pub mode: Mode,
    /// Current time.
    pub time: f64,
    /// Start time of the experiment.
    pub start_time: f64,
    /// Stop time, if defined.
    pub stop_time: Option<f64>,
    /// All variable values (by value reference).
    pub values: Vec<f64>,
    /// Co-simulation solver memory.
    pub memory: Vec<f64>,
}

impl Snapshot {
    /// Serialized size in bytes for a given GUID.
    pub fn serialized_len(&self, guid: &str) -> usize {
        8 + 4
            + 4
            + guid.len()
            + 1
            + 1
            + 8
            + 8
            + 1
            + 8
            + 4
            + 8 * self.values.len()
            + 4
            + 8 * self.memory.len()
    }

    /// Write the byte form into `out` (which must have exactly [`Snapshot::serialized_len`] bytes).
    pub fn serialize_into(&self, guid: &str, out: &mut [u8]) -> Result<(), String> {
        let need = self.serialized_len(guid);
        if out.len() != need {
            return Err(format!(
                "the buffer has {} bytes, the serialized state needs exactly {need} (ask fmi2SerializedFMUstateSize)",
                out.len()
            ));
        }
        let mut w = Writer { out, at: 0 };
        w.bytes(MAGIC);
        w.u32(FORMAT_VERSION);
        w.u32(guid.len() as u32);
        w.bytes(guid.as_bytes());
        w.bytes(&[self.fmu_type, self.mode as u8]);
        w.f64(self.time);
        w.f64(self.start_time);
        w.bytes(&[self.stop_time.is_some() as u8]);
        w.f64(self.stop_time.unwrap_or(0.0));
        w.u32(self.values.len() as u32);
        for v in &self.values {
            w.f64(*v);
        }
        w.u32(self.memory.len() as u32);
        for v in &self.memory {
            w.f64(*v);
        }
        Ok(())
    }

    /// Parse a serialized state, checking it belongs to this FMU (GUID, interface, sizes).
    pub fn deserialize(
        bytes: &[u8],
        guid: &str,
        fmu_type: u8,
        n_values: usize,
        n_memory: usize,
    ) -> Result<Snapshot, String> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(8)? != MAGIC {
            return Err("not a serialized state of this FMU (wrong magic bytes)".into());
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized state format version {version}, this FMU reads version {FORMAT_VERSION}"
            ));
        }
        let len = r.u32()? as usize;
        let theirs = r.take(len)?;
        if theirs != guid.as_bytes() {
            return Err(format!(
                "the serialized state belongs to GUID {}, this FMU is {guid}",
                String::from_utf8_lossy(theirs)
            ));
        }
        let kind = r.take(2)?;
        if kind[0] != fmu_type {
            return Err(
                "the serialized state belongs to the other interface type (ME vs CS)".into(),
            );
        }
        let mode = Mode::from_byte(kind[1]).ok_or("invalid mode byte in the serialized state")?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let stop_defined = r.take(1)?[0];
        let stop = r.f64()?;
        if stop_defined > 1 {
            return Err("invalid stop-time flag in the serialized state".into());
        }
        let values = r.f64_vec(n_values, "variable values")?;
        let memory = r.f64_vec(n_memory, "solver memory")?;
        if r.at != bytes.len() {
            return Err(format!(
                "{} trailing bytes after the serialized state",
                bytes.len() - r.at
            ));
        }
        if !time.is_finite() || !start_time.is_finite() {
            return Err("non-finite time in the serialized state".into());
        }
        Ok(Snapshot {
            fmu_type,
            mode,
            time,
            start_time,
            stop_time: (stop_defined == 1).then_some(stop),
            values,
            memory,
        })
    }
}

struct Writer<'a> {
    out: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn bytes(&mut self, b: &[u8]) {
        self.out[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
    }
    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or("the serialized state is truncated")?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64_vec(&mut self, expected: usize, what: &str) -> Result<Vec<f64>, String> {
        let n = self.u32()? as usize;
        if n != expected {
            return Err(format!(
                "the serialized state has {n} {what}, this FMU has {expected}"
            ));
        }
        (0..n).map(|_| self.f64()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Snapshot {
        Snapshot {
            fmu_type: 1,
            mode: Mode::StepComplete,
            time: 0.25,
            start_time: 0.0,
            stop_time: Some(2.0),
            values: vec![1.0, -0.0, f64::MIN_POSITIVE, 3.5e300],
            memory: vec![7.0, 8.0],
        }
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let s = sample();
        let mut buf = vec![0u8; s.serialized_len("{g}")];
        s.serialize_into("{g}", &mut buf).unwrap();
        let back = Snapshot::deserialize(&buf, "{g}", 1, 4, 2).unwrap();
        assert_eq!(
            back.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            s.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(back, s);
    }

    #[test]
    fn foreign_truncated_and_padded_states_are_rejected() {
        let s = sample();
        let mut buf = vec![0u8; s.serialized_len("{g}")];
        s.serialize_into("{g}", &mut buf).unwrap();
        assert!(
            Snapshot::deserialize(&buf, "{other}", 1, 4, 2)
                .unwrap_err()
                .contains("GUID")
        );
        assert!(
            Snapshot::deserialize(&buf, "{g}", 0, 4, 2)
                .unwrap_err()
                .contains("interface")
        );
        assert!(
            Snapshot::deserialize(&buf[..buf.len() - 1], "{g}", 1, 4, 2)
                .unwrap_err()
                .contains("truncated")
        );
        let mut padded = buf.clone();
        padded.push(0);
        assert!(
            Snapshot::deserialize(&padded, "{g}", 1, 4, 2)
                .unwrap_err()
                .contains("trailing")
        );
        let mut bad = buf.clone();
        bad[0] = b'X';
        assert!(
            Snapshot::deserialize(&bad, "{g}", 1, 4, 2)
                .unwrap_err()
                .contains("magic")
        );
        let mut wrong_version = buf.clone();
        wrong_version[8] = 9;
        assert!(
            Snapshot::deserialize(&wrong_version, "{g}", 1, 4, 2)
                .unwrap_err()
                .contains("version")
        );
        assert!(s.serialize_into("{g}", &mut [0u8; 3]).is_err());
    }
}

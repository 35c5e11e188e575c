//! The table a bundle's faults FMU plays, for the co-simulation coupling the gains were tuned for.
//!
//! `phi_star.csv` holds the game's worst case at the loop's own grid points: row `i` has the
//! sensor faults of the readings at `tᵢ` and the actuator fault over step `i`. A feedthrough
//! master (the PID reads the plant at `tᵢ`, the plant steps under that command) delivers the
//! faults FMU's row `i` to the plant at `tᵢ`, so the FMU plays φ* as it is.
//!
//! A Jacobi master delivers every output one communication step late. The plant steps from `tₖ`
//! with the faults FMU's output of `tₖ` (row `k`), and the readings it returns at `tₖ₊₁` carry
//! the sensor faults it stepped with. So for the one-sample-delay game's φ* to reach the loop at
//! the grid points the game put it, the FMU plays row `k` = (sensor faults of φ* row `k + 1`,
//! actuator faults of φ* row `k`); the last row keeps its own sensor faults (they would reach a
//! reading after the horizon). What no Jacobi master can deliver: the sensor faults of the
//! readings at `t₀` (the plant's initial outputs). fmpy's SSP master also starts every connection
//! at 0, so the plant's first step gets no fault at all: φ* row 0's actuator faults and row 1's
//! sensor faults are lost as well (the method document's table of `J` per coupling measures it).

use crate::faults::{ChannelGroup, FaultTable};
use anyhow::{Context, Result, anyhow};

/// The content of the faults FMU's `resources/faults.csv` for a bundle tuned for `coupling`
/// (`Some("jacobi")`: φ* re-timed as the module docs say; otherwise φ* unchanged).
pub fn faults_fmu_table(phi_star: &[u8], coupling: Option<&str>, dof: usize) -> Result<Vec<u8>> {
    if coupling != Some("jacobi") {
        return Ok(phi_star.to_vec());
    }
    let table =
        FaultTable::parse(phi_star, "phi_star.csv", dof).context("re-timing φ* for Jacobi")?;
    let rows = table.times().len();
    let values = (0..table.channels().len())
        .map(|c| {
            let samples = table.samples(c);
            match table.channels()[c].group {
                ChannelGroup::Actuator => samples.to_vec(),
                ChannelGroup::Position | ChannelGroup::Velocity => {
                    (0..rows).map(|k| samples[(k + 1).min(rows - 1)]).collect()
                }
            }
        })
        .collect();
    let played = FaultTable::new(table.times().to_vec(), table.channels().to_vec(), values)
        .map_err(|e| anyhow!("re-timing φ* for Jacobi: {e}"))?;
    let mut out = Vec::new();
    played.write_csv(&mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PHI: &str = "time,phi_p[1],phi_v[1],phi_a[1]\n0,1,10,100\n0.5,2,20,200\n1,3,30,300\n";

    #[test]
    fn feedthrough_plays_phi_star_as_it_is() {
        for coupling in [Some("feedthrough"), None] {
            let out = faults_fmu_table(PHI.as_bytes(), coupling, 1).unwrap();
            assert_eq!(out, PHI.as_bytes());
        }
    }

    #[test]
    fn jacobi_plays_the_sensor_faults_one_row_early() {
        let out = faults_fmu_table(PHI.as_bytes(), Some("jacobi"), 1).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text,
            "time,phi_p[1],phi_v[1],phi_a[1]\n0,2,20,100\n0.5,3,30,200\n1,3,30,300\n"
        );
    }

    #[test]
    fn a_bad_table_is_named() {
        let err = faults_fmu_table(b"time,phi_p[1]\n0,nan\n", Some("jacobi"), 1).unwrap_err();
        let text = format!("{err:#}");
        assert!(text.contains("phi_star.csv"), "{text}");
    }
}

//! Files shared by `synthesize` and `evaluate`: φ*(t) as an fmpy input CSV, trajectory CSVs and
//! plots of an evaluation. Each file is written atomically.

use anyhow::{Result, anyhow};
use faultpid::config::Config;
use faultpid::controller::Gains;
use faultpid::faults::{Channel, FaultTable, FaultVector};
use faultpid::output::figures::simulation_figures;
use faultpid::output::{plots, trajectory_csv, write_atomically, write_atomically_with};
use faultpid::synthesis::report::{Evaluation, case_with};
use std::path::{Path, PathBuf};

/// φ(i) at tᵢ for i = 0..N (the last value held), every channel: an fmpy input file for the plant
/// FMU that a co-simulation master holding inputs over each step replays exactly.
pub fn write_phi_csv<const N: usize>(
    path: &Path,
    times: &[f64],
    faults: &[FaultVector<f64, N>],
) -> Result<()> {
    let channels: Vec<Channel> = Channel::all(N).collect();
    let values: Vec<Vec<f64>> = channels
        .iter()
        .map(|c| {
            faults
                .iter()
                .map(|p| p[(c.joint, c.group.column())])
                .collect()
        })
        .collect();
    let table = FaultTable::new(times.to_vec(), channels, values).map_err(|e| anyhow!(e))?;
    write_atomically_with(path, |w| table.write_csv(w))?;
    Ok(())
}

/// Write the trajectories (and plots, and the direction of μ*(k) as `directions/<stem>_mu_star.csv`)
/// of an evaluation under `dir` with file stem `stem`.
pub fn write_evaluation<const N: usize>(
    dir: &Path,
    config: &Config,
    k: &Gains<f64, N>,
    ev: &Evaluation<N>,
    stem: &str,
    with_plots: bool,
    written: &mut Vec<PathBuf>,
) -> Result<()> {
    let case = case_with(config, k);
    let traj_dir = dir.join("trajectories");
    std::fs::create_dir_all(&traj_dir)?;
    let nominal = traj_dir.join(format!("{stem}_nominal.csv"));
    write_atomically_with(&nominal, |w| trajectory_csv::write(w, &case, &ev.nominal))?;
    written.push(nominal);
    if let Some((t, _)) = &ev.worst {
        let worst = traj_dir.join(format!("{stem}_worst.csv"));
        write_atomically_with(&worst, |w| trajectory_csv::write(w, &case, t))?;
        written.push(worst);
    }
    if let Some(d) = &ev.mu_star_direction {
        // The direction of μ*(k) as an fmpy input file (unit energy; scale it before use).
        let dir_dir = dir.join("directions");
        std::fs::create_dir_all(&dir_dir)?;
        let path = dir_dir.join(format!("{stem}_mu_star.csv"));
        let mut faults = d.clone();
        faults.push(d.last().copied().unwrap_or_else(FaultVector::zeros));
        write_phi_csv(&path, &ev.nominal.times, &faults)?;
        written.push(path);
    }
    if with_plots {
        for (which, traj) in [
            ("nominal", Some(&ev.nominal)),
            ("worst", ev.worst.as_ref().map(|w| &w.0)),
        ] {
            let Some(traj) = traj else { continue };
            let plot_dir = dir.join("plots").join(format!("{stem}_{which}"));
            std::fs::create_dir_all(&plot_dir)?;
            let label = format!(
                "{} ({which}{})",
                ev.report.label,
                if which == "worst" { " case φ*" } else { "" }
            );
            for figure in simulation_figures(&case, traj, &label) {
                written
                    .extend(plots::render(&figure, &plot_dir).map_err(|e| anyhow!("plot: {e}"))?);
            }
        }
    }
    Ok(())
}

/// Write pretty JSON atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    write_atomically(path, text.as_bytes())?;
    Ok(())
}

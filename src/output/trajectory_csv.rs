//! The trajectory CSV: one row per grid point.
//!
//! Columns: `time`, `q[j]`, `qdot[j]`, `qhat[j]` (= q − q_d), `ups[j]`, `u[j]` (controller output,
//! gravity compensation included), `phi_p[j]`, `phi_v[j]`, `phi_a[j]`. The `u` and `phi_*` names are
//! the plant FMU's inputs, so the file is also an fmpy input file that replays the run on the plant.

use super::format_f64;
use crate::faults::Channel;
use crate::robot::Manipulator;
use crate::simulation::{Case, Trajectory, true_state};
use std::io::Write;

/// Column names of the trajectory CSV for an `n`-joint robot.
pub fn header(n: usize) -> Vec<String> {
    let mut names = vec!["time".to_string()];
    for prefix in ["q", "qdot", "qhat", "ups", "u"] {
        names.extend((1..=n).map(|j| format!("{prefix}[{j}]")));
    }
    names.extend(Channel::all(n).map(Channel::csv_name));
    names
}

/// Write a trajectory of `case` as CSV.
pub fn write<R: Manipulator<N>, const N: usize>(
    out: &mut dyn Write,
    case: &Case<R, N>,
    trajectory: &Trajectory<N>,
) -> std::io::Result<()> {
    writeln!(out, "{}", header(N).join(","))?;
    let mut line = String::with_capacity(512);
    for i in 0..trajectory.len() {
        let x = &trajectory.states[i];
        let (q, qdot) = true_state(&case.closed_loop.q_ref, x);
        let s = case.signals_at(trajectory, i);
        line.clear();
        line.push_str(&format_f64(trajectory.times[i]));
        let (q_hat, ups) = (x.column(0), x.column(2));
        let columns = q
            .iter()
            .chain(qdot.iter())
            .chain(q_hat.iter())
            .chain(ups.iter())
            .chain(s.command.iter())
            .chain(trajectory.faults[i].iter());
        for v in columns {
            line.push(',');
            line.push_str(&format_f64(*v));
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

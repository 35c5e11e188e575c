//! Writing results: atomic files, the trajectory CSV, the summary JSON and the plots.

pub mod atomic;
pub mod figures;
pub mod plots;
pub mod trajectory_csv;

pub use atomic::{write_atomically, write_atomically_with};

/// Format a float in its shortest round-trip form (plain notation for moderate magnitudes).
pub fn format_f64(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

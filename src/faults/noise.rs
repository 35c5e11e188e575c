//! Band-limited noise with a seed: a deterministic sum of sinusoids.
//!
//! `φ(t) = Σₖ a·sin(2π fₖ t + ψₖ)` with `fₖ = k·f_c/M` (k = 1..M), phases `ψₖ` uniform from a
//! ChaCha8 stream seeded by the user, and `a = σ·√(2/M)`. Over one period `M/f_c` the mean square
//! is exactly σ² and there is no energy above the cut-off `f_c`; the signal is continuous, so it can
//! be evaluated at any time (fixed-step grid, adaptive reference, FMU communication points) alike.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A band-limited noise signal.
#[derive(Debug, Clone, PartialEq)]
pub struct BandLimitedNoise {
    amplitude: f64,
    angular_frequencies: Vec<f64>,
    phases: Vec<f64>,
}

impl BandLimitedNoise {
    /// Noise of RMS `sigma` with energy in `(0, cutoff]` Hz from `components` sinusoids.
    pub fn new(sigma: f64, cutoff: f64, components: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let m = components as f64;
        let angular_frequencies = (1..=components)
            .map(|k| 2.0 * std::f64::consts::PI * cutoff * k as f64 / m)
            .collect();
        let phases = (0..components)
            .map(|_| rng.random_range(0.0..2.0 * std::f64::consts::PI))
            .collect();
        BandLimitedNoise {
            amplitude: sigma * (2.0 / m).sqrt(),
            angular_frequencies,
            phases,
        }
    }

    /// The period after which the signal repeats, `M/f_c` \[s\].
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.angular_frequencies[0]
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.amplitude
            * self
                .angular_frequencies
                .iter()
                .zip(&self.phases)
                .map(|(w, p)| (w * t + p).sin())
                .sum::<f64>()
    }
}

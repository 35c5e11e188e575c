//! What a solve spent on second-order models: how many it built, in which layout, and the wall
//! time they took (model and Riccati sweep together, [`super::model::BuildPoint::with_backward`]).
//!
//! The Newton iteration counts the report already carries undercount this work: an inner solve
//! of `n` iterations builds `n + 1` models (the last one certifies φ*), and a trial of the outer
//! line search that is rejected leaves no iterations behind at all. (That last model is made over
//! `(x, k, φ)` when an outer Newton step is expected to follow: [`BuildCount::ahead`].) The builds are most of a
//! synthesis' time, so the bisection report and `faultpid bench synth` show them per test.
//!
//! Each [`Solver`](super::Solver) carries its own ledger (interior mutability by atomics, so the
//! solver stays shareable across threads; [`Solver::at_mu`](super::Solver::at_mu) starts a fresh
//! one), never a global.

use serde::Serialize;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Duration;

/// Model builds of one solver: counts and nanoseconds, for the inner layout `(x, φ)` and the
/// outer layout `(x, k, φ)`.
#[derive(Debug, Default)]
pub struct BuildLedger {
    inner: AtomicUsize,
    outer: AtomicUsize,
    ahead: AtomicUsize,
    reused: AtomicUsize,
    inner_nanos: AtomicU64,
    outer_nanos: AtomicU64,
    reused_nanos: AtomicU64,
}

/// A snapshot of a [`BuildLedger`], as the report writes it (`model_builds` of a bisection step).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct BuildCount {
    /// Models built over `(x, φ)`: inner Newton iterations, their certifying last builds, the
    /// line-search trials' solves, μ*(k) placements.
    pub inner: usize,
    /// Models built over `(x, k, φ)`: one per outer Newton iteration, and the final one.
    pub outer: usize,
    /// Of the `outer` builds, those an inner solve made as its last build, for the outer step it
    /// expected to follow ([`super::inner::Ahead`]; their time includes the cut to `(x, φ)` and its
    /// certificate). A correct guess is one build fewer over `(x, φ)`; a wrong one an extra
    /// build over `(x, k, φ)`.
    pub ahead: usize,
    /// Models over `(x, φ)` not built: a test's first, taken from the last feasible test's
    /// solution at the same point and moved to this μ ([`super::mu_terms`]; not in `inner`).
    pub reused: usize,
    /// Wall seconds of the inner builds (model and Riccati sweep).
    pub inner_seconds: f64,
    /// Wall seconds of the outer builds.
    pub outer_seconds: f64,
    /// Wall seconds of the reused models (the copy at this μ and its Riccati sweep).
    pub reused_seconds: f64,
}

impl BuildLedger {
    /// Record one build over the outer layout (`outer`) or the inner one, and its wall time.
    pub fn record(&self, outer: bool, elapsed: Duration) {
        let nanos = u64::try_from(elapsed.as_nanos()).unwrap_or(u64::MAX);
        let (count, time) = if outer {
            (&self.outer, &self.outer_nanos)
        } else {
            (&self.inner, &self.inner_nanos)
        };
        count.fetch_add(1, Ordering::Relaxed);
        time.fetch_add(nanos, Ordering::Relaxed);
    }

    /// Record one build over the outer layout made by an inner solve for the outer step
    /// ([`BuildCount::ahead`]).
    pub fn record_ahead(&self, elapsed: Duration) {
        self.record(true, elapsed);
        self.ahead.fetch_add(1, Ordering::Relaxed);
    }

    /// Record one model taken at another μ instead of built ([`BuildCount::reused`]).
    pub fn record_reused(&self, elapsed: Duration) {
        let nanos = u64::try_from(elapsed.as_nanos()).unwrap_or(u64::MAX);
        self.reused.fetch_add(1, Ordering::Relaxed);
        self.reused_nanos.fetch_add(nanos, Ordering::Relaxed);
    }

    /// The builds recorded so far.
    pub fn count(&self) -> BuildCount {
        BuildCount {
            inner: self.inner.load(Ordering::Relaxed),
            outer: self.outer.load(Ordering::Relaxed),
            ahead: self.ahead.load(Ordering::Relaxed),
            reused: self.reused.load(Ordering::Relaxed),
            inner_seconds: self.inner_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            outer_seconds: self.outer_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            reused_seconds: self.reused_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
        }
    }
}

impl Clone for BuildLedger {
    /// A ledger with the same counts (a cloned solver continues the account; `at_mu` resets it).
    fn clone(&self) -> Self {
        let copy = |a: &AtomicUsize| AtomicUsize::new(a.load(Ordering::Relaxed));
        let copy_nanos = |a: &AtomicU64| AtomicU64::new(a.load(Ordering::Relaxed));
        BuildLedger {
            inner: copy(&self.inner),
            outer: copy(&self.outer),
            ahead: copy(&self.ahead),
            reused: copy(&self.reused),
            inner_nanos: copy_nanos(&self.inner_nanos),
            outer_nanos: copy_nanos(&self.outer_nanos),
            reused_nanos: copy_nanos(&self.reused_nanos),
        }
    }
}

impl BuildCount {
    /// The counts in words, as `synthesize` and `bench synth` print them: `119 models over
    /// (x, φ) in 3.54 s and 60 over (x, k, φ) in 2.70 s (42 of them an inner solve's last, for
    /// the outer step); 15 moved from the last feasible test's solution to the new μ in 0.17 s`.
    pub fn describe(&self) -> String {
        format!(
            "{} models over (x, φ) in {:.2} s and {} over (x, k, φ) in {:.2} s ({} of them an inner solve's last, for the outer step); {} moved from the last feasible test's solution to the new μ in {:.2} s",
            self.inner,
            self.inner_seconds,
            self.outer,
            self.outer_seconds,
            self.ahead,
            self.reused,
            self.reused_seconds
        )
    }
}

/// Summing the builds of several solves (a feasibility test's warm and corner solves).
impl std::ops::AddAssign for BuildCount {
    fn add_assign(&mut self, other: Self) {
        self.inner += other.inner;
        self.outer += other.outer;
        self.ahead += other.ahead;
        self.reused += other.reused;
        self.inner_seconds += other.inner_seconds;
        self.outer_seconds += other.outer_seconds;
        self.reused_seconds += other.reused_seconds;
    }
}

//! Parsing with field paths, and the value checks of every config field.

use super::{Config, Matrix, RobotModel};
use nalgebra::DMatrix;
use std::fmt;

/// A config that cannot be used: the dotted path of the field and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Dotted path such as `robot.cylindrical.m2` (empty when the whole file is at fault).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "invalid config: {}", self.message)
        } else {
            write!(f, "invalid config: `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

/// Deserialise TOML, reporting the path and line of the first error.
pub(super) fn parse(text: &str, origin: &str) -> Result<Config, ConfigError> {
    let deserializer = toml::de::Deserializer::parse(text).map_err(|e| ConfigError {
        field: String::new(),
        message: format!("{origin}{}: {}", line_of(text, e.span()), e.message()),
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        ConfigError {
            field: if field == "." { String::new() } else { field },
            message: format!(
                "{} ({origin}{})",
                inner.message(),
                line_of(text, inner.span())
            ),
        }
    })
}

fn line_of(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span {
        Some(span) => {
            let start = span.start.min(text.len());
            let line = text[..start].matches('\n').count() + 1;
            format!(", line {line}")
        }
        None => String::new(),
    }
}

struct Checker {
    first: Option<ConfigError>,
}

impl Checker {
    fn fail(&mut self, field: &str, message: String) {
        if self.first.is_none() {
            self.first = Some(ConfigError {
                field: field.to_string(),
                message,
            });
        }
    }

    fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(field, format!("must be a finite number, got {v}"));
            false
        }
    }

    fn positive(&mut self, field: &str, v: f64, what: &str) {
        if self.finite(field, v) && v <= 0.0 {
            self.fail(field, format!("must be > 0 ({what}), got {v}"));
        }
    }

    fn non_negative(&mut self, field: &str, v: f64, what: &str) {
        if self.finite(field, v) && v < 0.0 {
            self.fail(field, format!("must be ≥ 0 ({what}), got {v}"));
        }
    }

    /// A per-joint vector must have one entry per joint.
    fn sized(&mut self, field: &str, len: usize, n: usize) -> bool {
        if len == n {
            true
        } else {
            self.fail(
                field,
                format!("has {len} entries, but the robot has {n} joints (one entry per joint)"),
            );
            false
        }
    }

    fn vector(&mut self, field: &str, v: &[f64], n: usize) {
        if self.sized(field, v.len(), n) {
            for (j, x) in v.iter().enumerate() {
                self.finite(&format!("{field}[{j}]"), *x);
            }
        }
    }

    fn positive_vector(&mut self, field: &str, v: &[f64], n: usize, what: &str) {
        if self.sized(field, v.len(), n) {
            for (j, x) in v.iter().enumerate() {
                self.positive(&format!("{field}[{j}]"), *x, what);
            }
        }
    }

    fn matrix(&mut self, field: &str, m: &Matrix, n: usize) -> bool {
        if m.len() != n {
            self.fail(
                field,
                format!(
                    "has {} rows, but the robot has {n} joints (an {n}×{n} matrix)",
                    m.len()
                ),
            );
            return false;
        }
        let mut ok = true;
        for (i, row) in m.iter().enumerate() {
            if row.len() != n {
                self.fail(
                    &format!("{field}[{i}]"),
                    format!(
                        "has {} entries, but the robot has {n} joints (an {n}×{n} matrix)",
                        row.len()
                    ),
                );
                return false;
            }
            for (j, x) in row.iter().enumerate() {
                ok &= self.finite(&format!("{field}[{i}][{j}]"), *x);
            }
        }
        ok
    }

    /// A weight matrix: finite, symmetric, positive semidefinite.
    fn weight(&mut self, field: &str, m: &Matrix, n: usize) {
        if !self.matrix(field, m, n) {
            return;
        }
        let a = DMatrix::<f64>::from_fn(n, n, |i, j| m[i][j]);
        let at = a.transpose();
        let scale = a.amax().max(1.0);
        if (&a - at).amax() > 1e-12 * scale {
            self.fail(field, "must be symmetric".into());
            return;
        }
        let min_eigen = a.symmetric_eigenvalues().min();
        if min_eigen < -1e-12 * scale {
            self.fail(
                field,
                format!("must be positive semidefinite (smallest eigenvalue {min_eigen:e})"),
            );
        }
    }
}

/// Check the values of a parsed config.
pub(super) fn check(config: &Config) -> Result<(), ConfigError> {
    let mut c = Checker { first: None };

    let n = config.dof();
    if config.robot.model == RobotModel::Urdf && config.robot.loaded.is_none() {
        return Err(ConfigError {
            field: "robot.urdf".into(),
            message: "the URDF robot has not been loaded (Config::resolve)".into(),
        });
    }
    let p = &config.robot.cylindrical;
    let at = |k: &str| format!("robot.cylindrical.{k}");
    c.positive(&at("L2"), p.l2, "a length");
    c.positive(&at("L3"), p.l3, "a length");
    c.positive(&at("LA"), p.la, "a length");
    c.positive(&at("m2"), p.m2, "a mass");
    c.positive(&at("m3"), p.m3, "a mass");
    c.positive(&at("I1"), p.i1, "a moment of inertia");
    c.non_negative(&at("g"), p.g, "gravitational acceleration");

    c.vector("initial.q0", &config.initial.q0, n);
    c.vector("initial.qdot0", &config.initial.qdot0, n);

    let k = &config.controller;
    c.vector("controller.q_ref", &k.q_ref, n);
    c.positive_vector(
        "controller.kp",
        &k.kp,
        n,
        "a gain of the positive diagonal KP",
    );
    c.positive_vector(
        "controller.kd",
        &k.kd,
        n,
        "a gain of the positive diagonal KD",
    );
    c.positive_vector(
        "controller.ki",
        &k.ki,
        n,
        "a gain of the positive diagonal KI",
    );

    c.matrix("channels.Fp", &config.channels.fp, n);
    c.matrix("channels.Fv", &config.channels.fv, n);
    c.matrix("channels.Fa", &config.channels.fa, n);

    c.positive("horizon.tf", config.horizon.tf, "a final time in s");
    if config.horizon.steps == 0 {
        c.fail("horizon.N", "must be ≥ 1 (number of steps)".into());
    }
    if config.horizon.steps > 100_000_000 {
        c.fail(
            "horizon.N",
            format!(
                "{} steps is beyond what fits in memory",
                config.horizon.steps
            ),
        );
    }

    let i = &config.integrator;
    c.positive(
        "integrator.stability_limit",
        i.stability_limit,
        "a bound on τ·KD/M",
    );
    c.positive("integrator.rtol", i.rtol, "a tolerance");
    c.positive("integrator.atol", i.atol, "a tolerance");

    let o = &config.objective;
    c.weight("objective.Q", &o.q, n);
    c.weight("objective.R", &o.r, n);
    c.weight("objective.Qf", &o.qf, n);
    c.non_negative("objective.mu", o.mu, "the fault penalty μ");

    let sy = &config.synthesis;
    let lo = sy.k_min.values(n);
    let hi = sy.k_max.values(n);
    for (name, v) in [("k_min", &lo), ("k_max", &hi)] {
        if v.len() != 3 * n {
            c.fail(
                &format!("synthesis.{name}"),
                format!(
                    "has {} entries, but the robot has {n} joints: one number, or 3n = {} \
                     ([KP; KD; KI])",
                    v.len(),
                    3 * n
                ),
            );
        }
    }
    for (j, (l, h)) in lo.iter().zip(&hi).enumerate() {
        c.positive(&format!("synthesis.k_min[{j}]"), *l, "a lower gain bound");
        c.positive(&format!("synthesis.k_max[{j}]"), *h, "an upper gain bound");
        if l.is_finite() && h.is_finite() && l > h {
            c.fail(
                &format!("synthesis.k_max[{j}]"),
                format!("must be ≥ k_min ({l}), got {h}"),
            );
        }
    }
    c.positive("synthesis.eps_newton", sy.eps_newton, "a tolerance");
    c.positive("synthesis.eps_bisection", sy.eps_bisection, "a tolerance");
    if sy.eps_bisection.is_finite() && sy.eps_bisection >= 1.0 {
        c.fail(
            "synthesis.eps_bisection",
            format!("must be < 1 (a relative width), got {}", sy.eps_bisection),
        );
    }
    c.positive(
        "synthesis.start_factor",
        sy.start_factor,
        "a multiple of μ*(K0)",
    );
    c.positive("synthesis.floor_fraction", sy.floor_fraction, "a fraction");
    if sy.floor_fraction.is_finite() && sy.floor_fraction >= 1.0 {
        c.fail(
            "synthesis.floor_fraction",
            format!("must be < 1, got {}", sy.floor_fraction),
        );
    }
    match sy.bracket.as_slice() {
        [] => {}
        [l, h] => {
            c.positive("synthesis.bracket[0]", *l, "μ_l");
            c.positive("synthesis.bracket[1]", *h, "μ_u");
            if l >= h {
                c.fail(
                    "synthesis.bracket",
                    format!("must be [μ_l, μ_u] with μ_l < μ_u, got [{l}, {h}]"),
                );
            }
        }
        other => c.fail(
            "synthesis.bracket",
            format!("must be empty or [μ_l, μ_u], got {} numbers", other.len()),
        ),
    }
    for (name, v) in [
        ("max_inner_iterations", sy.max_inner_iterations),
        ("max_outer_iterations", sy.max_outer_iterations),
        ("max_bisection_steps", sy.max_bisection_steps),
        ("lanczos_iterations", sy.lanczos_iterations),
    ] {
        if v == 0 {
            c.fail(&format!("synthesis.{name}"), "must be ≥ 1".into());
        }
    }
    c.positive(
        "synthesis.lanczos_tolerance",
        sy.lanczos_tolerance,
        "a tolerance",
    );

    if let Some(e) = c.first {
        return Err(e);
    }
    // Faults are checked by building them (a table file must also be readable).
    crate::with_dof!(n, N => config.fault_process::<N>().map(|_| ()), else Err(ConfigError {
        field: "robot".into(),
        message: format!("the robot has {n} joints; faultpid supports 1 to {}", crate::robot::MAX_DOF),
    }))?;
    Ok(())
}

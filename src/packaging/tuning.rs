//! What the packaging takes from a synthesis result (`result.json`): the gains k*, the case's
//! configuration and the figures that say what the gains mean, checked field by field.

use super::parameters::GAIN_KEYS;
use crate::config::Config;
use crate::integrators::Method;
use crate::synthesis::lanczos::LanczosState;
use anyhow::{Context, Result, anyhow, bail};
use serde_json::{Value, json};
use std::path::Path;

/// The result statuses that carry gains.
const STATUSES: [&str; 3] = ["attained", "bound_not_attained", "game_at_mu"];

/// A synthesis result, as the packaging uses it.
#[derive(Debug, Clone)]
pub struct Tuning {
    /// `[KP, KD, KI]`, each with one gain per joint of the case's robot.
    pub gains: Vec<Vec<f64>>,
    /// `attained`, `bound_not_attained` or `game_at_mu`.
    pub status: String,
    /// The result's sentence on what the numbers mean.
    pub message: String,
    /// The case (built-in name or config file).
    pub case: String,
    /// μ of the reported point.
    pub mu: f64,
    /// μ_min when attained.
    pub mu_min: Option<f64>,
    /// `J_μ(k*, φ*)`.
    pub j_star: Option<f64>,
    /// μ*(k*).
    pub mu_star: Option<f64>,
    /// Its Lanczos state (`mu_star_lanczos` of `result.json`; absent in results written before
    /// it existed): not converged ⇒ `mu_star` is a lower bound.
    pub mu_star_lanczos: Option<LanczosState>,
    /// The synthesis' effective configuration (its robot file, if any, resolved).
    pub config: Config,
    /// Where it came from (a path, or `faultpid synthesize`).
    pub origin: String,
}

impl Tuning {
    /// Read `result.json`; errors name the file and the field.
    pub fn read(path: &Path) -> Result<Tuning> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let value: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not valid JSON", path.display()))?;
        Tuning::from_json(&value, &path.display().to_string())
    }

    /// From the JSON of a synthesis result; `origin` names it in errors (and, as a path, is
    /// where a relative robot file is resolved from).
    pub fn from_json(v: &Value, origin: &str) -> Result<Tuning> {
        let err = |field: &str, what: String| anyhow!("{origin}: `{field}`: {what}");
        let status = v
            .get("status")
            .and_then(Value::as_str)
            .ok_or_else(|| err("status", "missing (not a faultpid synthesis result)".into()))?;
        if status == "failed" {
            bail!(
                "{origin}: a failed synthesis (status `failed`, as in failure.json) has no gains to write"
            );
        }
        if !STATUSES.contains(&status) {
            return Err(err(
                "status",
                format!("`{status}` is not one of {}", STATUSES.join(", ")),
            ));
        }
        let gains_v = v
            .get("gains")
            .ok_or_else(|| err("gains", "missing".into()))?;
        let config_v = v
            .get("config")
            .ok_or_else(|| err("config", "missing".into()))?;
        let mut config: Config =
            serde_json::from_value(config_v.clone()).map_err(|e| err("config", e.to_string()))?;
        // A URDF robot's file is named in the config (absolute once resolved): load it.
        config
            .resolve(Path::new(origin).parent())
            .map_err(|e| err("config", e.to_string()))?;
        config
            .validate()
            .map_err(|e| err("config", e.to_string()))?;
        let n = config.dof();
        let mut gains = vec![vec![0.0; n]; 3];
        for (g, (key, _)) in GAIN_KEYS.iter().enumerate() {
            let arr = gains_v
                .get(key)
                .and_then(Value::as_array)
                .ok_or_else(|| err(&format!("gains.{key}"), "missing or not an array".into()))?;
            if arr.len() != n {
                return Err(err(
                    &format!("gains.{key}"),
                    format!("expected {n} numbers (one per joint), got {}", arr.len()),
                ));
            }
            for (j, x) in arr.iter().enumerate() {
                gains[g][j] = x
                    .as_f64()
                    .filter(|x| x.is_finite() && *x > 0.0)
                    .ok_or_else(|| {
                        err(
                            &format!("gains.{key}[{j}]"),
                            format!("must be a finite number > 0, got {x}"),
                        )
                    })?;
            }
        }
        let mu = v
            .get("mu")
            .and_then(Value::as_f64)
            .ok_or_else(|| err("mu", "missing or not a number".into()))?;
        let text = |key: &str| {
            v.get(key)
                .and_then(Value::as_str)
                .unwrap_or_default()
                .to_string()
        };
        Ok(Tuning {
            gains,
            status: status.to_string(),
            message: text("message"),
            case: text("case"),
            mu,
            mu_min: v.get("mu_min").and_then(Value::as_f64),
            j_star: v.get("J_star").and_then(Value::as_f64),
            mu_star: v.get("mu_star").and_then(Value::as_f64),
            mu_star_lanczos: v
                .get("mu_star_lanczos")
                .and_then(|s| serde_json::from_value(s.clone()).ok()),
            config,
            origin: origin.to_string(),
        })
    }

    /// Whether the synthesis attained no bound (gains on the box): worth a warning to the user.
    pub fn bound_not_attained(&self) -> bool {
        self.status == "bound_not_attained"
    }

    /// The gains alone as `name = value` lines (`KP[1] = …`), the format of
    /// `resources/defaults.txt`.
    pub fn gains_text(&self) -> String {
        let mut out = format!("# gains from {} (status {})\n", self.origin, self.status);
        for (row, (_, name)) in self.gains.iter().zip(GAIN_KEYS) {
            for (j, k) in row.iter().enumerate() {
                out.push_str(&format!("{name}[{}] = {k:?}\n", j + 1));
            }
        }
        out
    }

    /// `resources/tuning.json` of an FMU made from this result: where its defaults came from
    /// (case, status, μ, `J_star`, μ*(k*) with its Lanczos state, the gains) and its GUIDs.
    pub fn record(&self, untuned_guid: &str, guid: &str) -> Value {
        let row = |g: usize| self.gains[g].clone();
        json!({
            "tool": format!("faultpid {}", env!("CARGO_PKG_VERSION")),
            "source": self.origin,
            "case": self.case,
            "status": self.status,
            "bound_attained": self.status == "attained",
            "message": self.message,
            "mu": self.mu,
            "mu_min": self.mu_min,
            "J_star": self.j_star,
            "mu_star": self.mu_star,
            "mu_star_lanczos": self.mu_star_lanczos,
            "gains": {"kp": row(0), "kd": row(1), "ki": row(2)},
            "coupling": self.coupling(),
            "untuned_guid": untuned_guid,
            "guid": guid,
        })
    }

    /// The co-simulation coupling the gains were tuned for: `feedthrough` for the one-step games
    /// (the PID reads the plant at tᵢ and the plant steps under that command, at H = τ), `jacobi`
    /// for the one-sample-delay loop (every signal one step late), none for an AB4 game, whose
    /// start-up no co-simulation reproduces.
    pub fn coupling(&self) -> Option<&'static str> {
        match self.config.integrator.method {
            Method::Sampled | Method::Rk4 => Some("feedthrough"),
            Method::SampledDelay => Some("jacobi"),
            Method::Ab4 | Method::Reference => None,
        }
    }
}

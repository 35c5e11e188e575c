//! `faultpid synthesize` / `evaluate`: outputs, failure without gains, field-naming errors.

use assert_cmd::Command;

fn faultpid() -> Command {
    Command::cargo_bin("faultpid").expect("the binary is built")
}

/// The engineering case on 300 steps of 1 ms (short, for speed).
fn short_config(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("short.toml");
    let mut c = faultpid::config::Config::engineering();
    c.horizon.steps = 300;
    c.horizon.tf = 0.3;
    std::fs::write(&path, c.to_toml()).unwrap();
    path
}

#[test]
fn synthesize_at_a_given_mu_writes_result_phi_and_trajectories() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = short_config(dir.path());
    let out = dir.path().join("run");
    faultpid()
        .args(["synthesize", "--no-plots", "--mu", "5000", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(r["status"], "game_at_mu");
    assert_eq!(r["mu"], 5000.0);
    for key in [
        "gains",
        "gains_flat",
        "mu_star",
        "J_star",
        "certificate",
        "inner",
        "outer",
        "comparison",
        "integrator",
        "config",
    ] {
        assert!(r.get(key).is_some(), "result.json lacks {key}");
    }
    assert_eq!(r["certificate"]["concave"], true);
    assert_eq!(r["integrator"]["startup"], "rk4");
    assert_eq!(r["gains_flat"].as_array().unwrap().len(), 9);
    let phi = std::fs::read_to_string(out.join("phi_star.csv")).unwrap();
    let mut lines = phi.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,phi_p[1],phi_p[2],phi_p[3],phi_v[1],phi_v[2],phi_v[3],phi_a[1],phi_a[2],phi_a[3]"
    );
    assert_eq!(lines.count(), 301, "one row per grid point");
    assert!(out.join("trajectories/kstar_worst.csv").exists());
    assert!(!out.join("failure.json").exists());
}

#[test]
fn a_failed_synthesis_exits_non_zero_and_writes_no_gains() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = short_config(dir.path());
    let out = dir.path().join("fail");
    let assert = faultpid()
        .args(["synthesize", "--no-plots", "--mu", "0.001", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .assert()
        .failure();
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("synthesis failed") && err.contains("not concave"),
        "{err}"
    );
    assert!(!out.join("result.json").exists());
    let f: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("failure.json")).unwrap()).unwrap();
    assert_eq!(f["status"], "failed");
    assert!(f.get("gains").is_none());
}

#[test]
fn bad_synthesis_settings_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    for (text, field) in [
        ("[synthesis]\neps_newton = -1\n", "synthesis.eps_newton"),
        (
            "[synthesis]\nk_min = 5.0\nk_max = 1.0\n",
            "synthesis.k_max[0]",
        ),
        ("[synthesis]\nbracket = [3.0, 1.0]\n", "synthesis.bracket"),
    ] {
        std::fs::write(&path, text).unwrap();
        let out = dir.path().join("never");
        let a = faultpid()
            .args(["synthesize", "--config"])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .assert()
            .failure();
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert!(err.contains(field), "`{field}` not named in: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn evaluate_reports_not_concave_below_the_threshold_and_v_above() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = short_config(dir.path());
    let low = faultpid()
        .args(["evaluate", "--no-plots", "--mu", "1", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(dir.path().join("low"))
        .assert()
        .success();
    let text = String::from_utf8(low.get_output().stdout.clone()).unwrap();
    assert!(text.contains("not concave"), "{text}");
    let high = faultpid()
        .args([
            "evaluate",
            "--no-plots",
            "--mu",
            "1e5",
            "--kp",
            "120,100,50",
            "--config",
        ])
        .arg(&cfg)
        .arg("--out")
        .arg(dir.path().join("high"))
        .assert()
        .success();
    let text = String::from_utf8(high.get_output().stdout.clone()).unwrap();
    assert!(text.contains("V_μ(k) = max_φ J_μ(k, φ) ="), "{text}");
    let e: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("high/evaluation.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(e["certified"], true);
    assert!(e["mu_star"].as_f64().unwrap() > 0.0);
}

#[test]
fn synthesize_refuses_initial_gains_that_trip_the_stability_guard_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("guard");
    // τ = 2 ms: K0's joint 1 has τ·KD/M = 0.332 ≥ 0.3.
    let a = faultpid()
        .args([
            "synthesize",
            "--no-plots",
            "--steps",
            "1000",
            "--mu",
            "1e6",
            "--out",
        ])
        .arg(&out)
        .assert()
        .failure();
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("stability guard") && err.contains("--force"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
}

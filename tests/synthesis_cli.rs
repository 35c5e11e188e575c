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

/// τ = 2 ms on the paper case: K0's joint 1 has τ·KD/M = 0.002·110/p = 0.332 ≥ 0.3 at t = 0.
/// Without `--force`, `synthesize` refuses (non-zero exit, an error naming the guard and
/// `--force`, nothing written). With `--force` it goes past the guard and runs the game (at a
/// given μ = 1e11 ≈ 10 μ*(K0): this loop's μ*(K0) ≈ 1e10): success, `result.json` with status
/// `game_at_mu`, `synthesis.force = true` in its config, K0's recorded guard ratio
/// 0.002·110/p (to 1e-12: it is that one product), φ* on the 101 grid points. 100 steps
/// (tf = 0.2 s) keep it under a second.
#[test]
fn synthesize_refuses_initial_gains_that_trip_the_stability_guard_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("short.toml");
    let mut c = faultpid::config::Config::default();
    c.horizon.steps = 100;
    c.horizon.tf = 0.2;
    std::fs::write(&cfg, c.to_toml()).unwrap();
    let run = |force: bool, out: &std::path::Path| {
        let mut cmd = faultpid();
        cmd.args(["synthesize", "--no-plots", "--mu", "1e11", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(out);
        if force {
            cmd.arg("--force");
        }
        cmd.assert()
    };
    let out = dir.path().join("guard");
    let a = run(false, &out).failure();
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("stability guard") && err.contains("--force"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");

    let forced = dir.path().join("forced");
    let a = run(true, &forced).success();
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(!err.contains("stability guard"), "{err}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(forced.join("result.json")).unwrap())
            .unwrap();
    assert_eq!(r["status"], "game_at_mu");
    assert_eq!(r["config"]["synthesis"]["force"], true);
    assert_eq!(r["certificate"]["concave"], true);
    let k0 = r["comparison"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["label"] == "K0")
        .expect("K0 in the comparison");
    let ratio = k0["stability_ratio"].as_f64().unwrap();
    let expected = 0.002 * 110.0 / faultpid::robot::CylindricalRobot::default().p();
    println!(
        "forced: K0's guard ratio {ratio:.6} (expected {expected:.6}, limit 0.3), status {}",
        r["status"]
    );
    assert!(ratio >= 0.3, "the guard would have fired: {ratio}");
    assert!((ratio - expected).abs() <= 1e-12, "{ratio} vs {expected}");
    let phi = std::fs::read_to_string(forced.join("phi_star.csv")).unwrap();
    assert_eq!(
        phi.lines().count(),
        1 + 101,
        "header + one row per grid point"
    );
    assert!(!forced.join("failure.json").exists());
}

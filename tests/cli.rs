//! The `faultpid` command: outputs of `simulate`, the default config, the rejection of bad input
//! with a message naming the field, a non-zero exit and no output written, and results that the
//! binary's machine settings do not change.

use assert_cmd::Command;
use faultpid::config::Config;
use std::path::Path;

fn faultpid() -> Command {
    Command::cargo_bin("faultpid").expect("the binary is built")
}

#[test]
fn print_default_round_trips_to_the_built_in_case() {
    let out = faultpid()
        .args(["config", "--print-default"])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let parsed = Config::from_toml(&text, "stdout").expect("the printed default parses");
    assert_eq!(parsed, Config::default());
}

/// `faultpid simulate` on the default (paper) case writes `summary.json` whose J is the SPEC's
/// check value 143.975 (given to three decimals: absolute 5e-4), with every cost and performance
/// key, the 2001-row trajectory CSV, PNG and SVG plots, and the config it ran.
#[test]
fn simulate_writes_csv_json_and_plots_of_the_default_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    faultpid()
        .args(["simulate", "--out"])
        .arg(&out)
        .assert()
        .success();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // The SPEC's check value 143.975 is given to three decimals: absolute 5e-4.
    let j = summary["J"].as_f64().unwrap();
    println!(
        "summary.json J = {j:.6}: J − 143.975 = {:+.6} (bound ±5e-4)",
        j - 143.975
    );
    assert!((j - 143.975).abs() <= 5e-4, "J = {j}");
    assert_eq!(summary["integrator"]["method"], "ab4");
    assert_eq!(summary["integrator"]["startup"], "rk4");
    assert_eq!(summary["stability_guard"]["fired"], false);
    for key in [
        "state",
        "control",
        "fault_energy",
        "mu",
        "terminal",
        "final_error",
        "settling_time_2pct",
        "peak_torque",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("time,q[1],q[2],q[3],qdot[1]"));
    assert!(header.contains("u[1]") && header.contains("phi_p[1]") && header.contains("phi_a[3]"));
    assert_eq!(lines.count(), 2001);
    for name in ["positions", "errors", "torques", "faults"] {
        let png = std::fs::read(out.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is a PNG");
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("</svg>"),
            "{name}.svg is an SVG"
        );
    }
    let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert_eq!(
        Config::from_toml(&config, "config.toml").unwrap(),
        Config::default()
    );
}

#[test]
fn gains_and_faults_from_the_command_line_are_used() {
    let dir = tempfile::tempdir().unwrap();
    faultpid()
        .args([
            "simulate",
            "--no-plots",
            "--kp",
            "100,80,40",
            "--kd",
            "60,40,20",
            "--ki",
            "10,10,5",
        ])
        .args(["--fault", "bias:channel=p2,value=0.01,onset=0.5", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(
        summary["gains"]["kp"],
        serde_json::json!([100.0, 80.0, 40.0])
    );
    assert_eq!(summary["gains"]["ki"], serde_json::json!([10.0, 10.0, 5.0]));
    let energy = summary["fault_energy"].as_f64().unwrap();
    assert!(
        (energy - 1500.0 * 0.001 * 1e-4).abs() < 1e-12,
        "fault energy {energy}"
    );
}

/// Run `simulate` with a config text and extra args; it must fail naming `expected`, and write
/// nothing into a fresh output directory.
fn assert_rejected(config: Option<&str>, args: &[&str], expected: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut cmd = faultpid();
    cmd.arg("simulate").args(args).arg("--out").arg(&out);
    if let Some(text) = config {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        cmd.arg("--config").arg(&path);
    }
    let output = cmd.assert().failure().get_output().clone();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(expected),
        "expected `{expected}` in: {stderr}"
    );
    assert!(
        !out.exists(),
        "a rejected run must not create {}",
        out.display()
    );
}

#[test]
fn bad_configs_are_rejected_naming_the_field() {
    let cases = [
        ("bogus = 1", "`bogus`: unknown field"),
        ("[robot]\nfoo = 1", "`robot.foo`: unknown field"),
        (
            "[controller]\nkp = [1, 2]",
            "`controller.kp`: has 2 entries, but the robot has 3 joints",
        ),
        (
            "[channels]\nFp = [[1,0,0],[0,1,0]]",
            "`channels.Fp`: has 2 rows, but the robot has 3 joints",
        ),
        (
            "[robot.cylindrical]\nm2 = -1",
            "`robot.cylindrical.m2`: must be > 0 (a mass)",
        ),
        (
            "[robot.cylindrical]\nI1 = 0",
            "`robot.cylindrical.I1`: must be > 0",
        ),
        ("[horizon]\nN = 0", "`horizon.N`: must be ≥ 1"),
        ("[horizon]\nN = -3", "`horizon.N`: invalid value"),
        ("[horizon]\ntf = 0", "`horizon.tf`: must be > 0"),
        ("[horizon]\ntf = -1.5", "`horizon.tf`: must be > 0"),
        ("[horizon]\ntf = \"2\"", "`horizon.tf`: invalid type"),
        (
            "[controller]\nkp = [nan, 1, 1]",
            "`controller.kp[0]`: must be a finite number",
        ),
        (
            "[controller]\nkd = [1, 0, 1]",
            "`controller.kd[1]`: must be > 0",
        ),
        (
            "[initial]\nq0 = [0, inf, 0]",
            "`initial.q0[1]`: must be a finite number",
        ),
        (
            "[objective]\nQ = [[1,2,0],[0,1,0],[0,0,1]]",
            "`objective.Q`: must be symmetric",
        ),
        (
            "[objective]\nR = [[1,0,0],[0,-1,0],[0,0,1]]",
            "`objective.R`: must be positive semidefinite",
        ),
        ("[objective]\nmu = -1", "`objective.mu`: must be ≥ 0"),
        (
            "[integrator]\nmethod = \"euler\"",
            "`integrator.method`: unknown variant `euler`",
        ),
        ("[integrator]\nrtol = 0", "`integrator.rtol`: must be > 0"),
        (
            "[[faults]]\nkind = \"wobble\"",
            "`faults[0].kind`: unknown variant `wobble`",
        ),
        (
            "[[faults]]\nkind = \"bias\"\nchannel = \"p1\"\nvalu = 2",
            "unknown field `valu`",
        ),
        (
            "[[faults]]\nkind = \"gain-drop\"\nchannel = \"p1\"\nrho = 2",
            "`faults[0].rho`: must lie in [0, 1]",
        ),
        (
            "[[faults]]\nkind = \"table\"\npath = \"/nonexistent.csv\"",
            "`faults[0].path`: cannot read",
        ),
        ("x = [", "line 1: unclosed array"),
    ];
    for (text, expected) in cases {
        assert_rejected(Some(text), &[], expected);
    }
}

#[test]
fn bad_command_line_values_are_rejected_naming_the_option() {
    assert_rejected(
        None,
        &["--kp", "1,2"],
        "--kp: expected 3 comma-separated numbers",
    );
    assert_rejected(None, &["--kd", "1,x,3"], "--kd: `x` is not a number");
    assert_rejected(None, &["--ki", "1,-2,3"], "`controller.ki[1]`: must be > 0");
    assert_rejected(
        None,
        &["--fault", "gain-drop:channel=p1,rho=2"],
        "faults[0].rho",
    );
    assert_rejected(
        None,
        &["--fault", "bias:channel=p1,value"],
        "--fault[0]: `value` is not key=value",
    );
    assert_rejected(
        None,
        &["--fault", "spike:channel=p1"],
        "--fault[0].kind: unknown variant `spike`",
    );
    assert_rejected(
        None,
        &["--fault", "bias:channel=z1,value=1"],
        "faults[0].channel",
    );
    assert_rejected(
        None,
        &["--fault-csv", "/nonexistent/phi.csv"],
        "cannot read fault table",
    );
    assert_rejected(None, &["--steps", "0"], "`horizon.N`: must be ≥ 1");
    assert_rejected(
        None,
        &["--config", "/nonexistent/config.toml"],
        "cannot read /nonexistent/config.toml",
    );
}

#[test]
fn a_diverging_run_fails_without_writing_outputs() {
    assert_rejected(None, &["--steps", "100"], "the simulation diverged");
}

fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn a_failed_run_leaves_earlier_outputs_untouched() {
    let dir = tempfile::tempdir().unwrap();
    faultpid()
        .args(["simulate", "--no-plots", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let before = snapshot(dir.path());
    assert_eq!(before.len(), 3);
    faultpid()
        .args(["simulate", "--no-plots", "--steps", "100", "--out"])
        .arg(dir.path())
        .assert()
        .failure();
    faultpid()
        .args(["simulate", "--no-plots", "--kp", "1,2", "--out"])
        .arg(dir.path())
        .assert()
        .failure();
    assert_eq!(
        snapshot(dir.path()),
        before,
        "outputs changed by failed runs"
    );
}

#[test]
fn a_fault_csv_is_replayed() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("phi.csv");
    std::fs::write(&csv, "time,phi_v[1]\n0,0\n1,0.2\n2,0\n").unwrap();
    faultpid()
        .args(["simulate", "--no-plots", "--fault-csv"])
        .arg(&csv)
        .arg("--out")
        .arg(dir.path().join("out"))
        .assert()
        .success();
    let text = std::fs::read_to_string(dir.path().join("out/trajectory.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let column = header.iter().position(|h| *h == "phi_v[1]").unwrap();
    let row_at_half: Vec<&str> = text.lines().nth(501).unwrap().split(',').collect();
    assert_eq!(row_at_half[0], "0.5");
    let value: f64 = row_at_half[column].parse().unwrap();
    assert!((value - 0.1).abs() < 1e-15, "φv1(0.5) = {value}");
}

#[test]
fn a_closed_stdout_pipe_does_not_panic() {
    // `faultpid config --print-default | head -1`: the reader goes away early.
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("faultpid"))
        .args(["config", "--print-default"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `result.json` without what a run's clock gives: `timings` and every `seconds` or `*_seconds`
/// entry.
fn without_times(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            map.retain(|key, _| key != "timings" && key != "seconds" && !key.ends_with("_seconds"));
            map.values_mut().for_each(without_times);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(without_times),
        _ => {}
    }
}

/// The binary's machine settings (`FAULTPID_HUGE_PAGES=1`: transparent huge pages kept;
/// `FAULTPID_THREADS=1`: one thread) change no number of a synthesis (docs/guide.md): the game
/// of the engineering case at μ = 900 gives the same `result.json`, every number to the bit
/// (serde_json reads them back exactly), under the default and under each setting.
#[test]
fn machine_settings_change_no_result() {
    let run = |setting: Option<(&str, &str)>| -> serde_json::Value {
        let dir = tempfile::tempdir().unwrap();
        let mut cmd = faultpid();
        cmd.args([
            "synthesize",
            "--case",
            "engineering",
            "--mu",
            "900",
            "--no-plots",
            "--out",
        ])
        .arg(dir.path())
        .env_remove("FAULTPID_HUGE_PAGES")
        .env_remove("FAULTPID_THREADS");
        if let Some((name, value)) = setting {
            cmd.env(name, value);
        }
        cmd.assert().success();
        let text = std::fs::read_to_string(dir.path().join("result.json")).unwrap();
        let mut result: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(result["status"], "game_at_mu", "{text}");
        without_times(&mut result);
        result
    };
    let default = run(None);
    for setting in [("FAULTPID_HUGE_PAGES", "1"), ("FAULTPID_THREADS", "1")] {
        assert_eq!(
            run(Some(setting)),
            default,
            "under {}={}",
            setting.0,
            setting.1
        );
    }
}

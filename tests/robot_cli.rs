//! The user's own robot through the command line: `faultpid robot`, `simulate` and `config` on
//! the example URDF configs, and every class of bad robot input rejected with a message that
//! names the file and the element or field, a non-zero exit, and nothing written.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn faultpid() -> Command {
    Command::cargo_bin("faultpid").expect("the binary is built")
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn json_of(cmd: &mut Command) -> serde_json::Value {
    let out = cmd.assert().success();
    serde_json::from_slice(&out.get_output().stdout).expect("JSON on stdout")
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|x| match x.as_array() {
            Some(row) => row.iter().map(|y| y.as_f64().unwrap()).collect(),
            None => vec![x.as_f64().unwrap()],
        })
        .collect()
}

fn simulate_j(config: Option<&Path>) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = faultpid();
    cmd.arg("simulate")
        .arg("--no-plots")
        .arg("--out")
        .arg(dir.path());
    if let Some(c) = config {
        cmd.arg("--config").arg(c);
    }
    let out = cmd.assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    text.lines()
        .find(|l| l.starts_with("J = "))
        .expect("a J line")
        .to_string()
}

#[test]
fn the_cylindrical_urdf_reproduces_the_closed_form_run_digit_for_digit() {
    let closed = simulate_j(None);
    let urdf = simulate_j(Some(&examples().join("cylindrical.toml")));
    println!("closed form: {closed}\nURDF:        {urdf}");
    assert!(closed.starts_with("J = 143.974860 "), "{closed}");
    assert_eq!(urdf, closed);
}

#[test]
fn robot_json_of_the_cylindrical_urdf_equals_the_closed_form() {
    let states = [
        ("0.3,-0.1,0.25", "0.7,0.2,-1.1", "1.0,40.0,-2.0"),
        ("-2.0,0.5,-0.3", "-1.5,0.0,2.5", "0.0,0.0,0.0"),
    ];
    let mut worst = 0.0_f64;
    for (q, qdot, u) in states {
        let state = [
            format!("--q={q}"),
            format!("--qdot={qdot}"),
            format!("--u={u}"),
        ];
        let closed = json_of(faultpid().arg("robot").arg("--json").args(&state));
        let urdf = json_of(
            faultpid()
                .arg("robot")
                .arg("--json")
                .arg("--config")
                .arg(examples().join("cylindrical.toml"))
                .args(&state),
        );
        for key in ["M", "nle", "g", "qddot"] {
            let (a, b) = (numbers(&closed[key]), numbers(&urdf[key]));
            assert_eq!(a.len(), b.len(), "{key}");
            for (x, y) in a.iter().zip(&b) {
                let e = (x - y).abs() / x.abs().max(1.0);
                worst = worst.max(e);
                assert!(e <= 1e-12, "{key} at q = {q}: closed {x}, URDF {y}");
            }
        }
        assert_eq!(
            urdf["joints"],
            serde_json::json!(["joint1", "joint2", "joint3"])
        );
    }
    println!("cylindrical URDF vs closed form, worst relative difference {worst:.2e}");
}

#[test]
fn config_check_fills_the_urdf_defaults_sized_to_the_robot() {
    let out = faultpid()
        .args(["config", "--check"])
        .arg(examples().join("ur5like.toml"))
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let config: toml::Table = toml::from_str(&text).expect("the checked config is TOML");
    let controller = config["controller"].as_table().unwrap();
    for key in ["q_ref", "kp", "kd", "ki"] {
        assert_eq!(controller[key].as_array().unwrap().len(), 6, "{key}");
    }
    let fa = config["channels"]["Fa"].as_array().unwrap();
    assert_eq!(fa.len(), 6);
    assert!(fa.iter().all(|r| r.as_array().unwrap().len() == 6));
    let q = config["objective"]["Q"].as_array().unwrap();
    // The Q rule: 2000 / step², steps |q_ref − q0| = 0.5, 0.5707…, 0.5707…, 0.3707…, 0.3707…, 0.5.
    let q11 = q[0].as_array().unwrap()[0].as_float().unwrap();
    assert!((q11 - 2000.0 / 0.25).abs() < 1e-9, "Q11 = {q11}");
}

/// A command that must fail naming `needles`, with `out` (if given) not created.
fn assert_rejected(args: &[&str], config: Option<&Path>, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut cmd = faultpid();
    cmd.args(args);
    if let Some(c) = config {
        cmd.arg("--config").arg(c);
    }
    if args[0] == "simulate" {
        cmd.arg("--out").arg(&out);
    }
    let result = cmd.assert().failure();
    let stderr = String::from_utf8(result.get_output().stderr.clone()).unwrap();
    for n in needles {
        assert!(stderr.contains(n), "expected `{n}` in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "a failed run wrote {}", out.display());
}

/// A config in `dir` naming `urdf` (written there) plus extra TOML.
fn urdf_case(dir: &Path, urdf: &str, extra: &str) -> PathBuf {
    std::fs::write(dir.join("arm.urdf"), urdf).unwrap();
    let config = dir.join("arm.toml");
    std::fs::write(
        &config,
        format!("[robot]\nmodel = \"urdf\"\nurdf = \"arm.urdf\"\n{extra}"),
    )
    .unwrap();
    config
}

const ONE_LINK: &str = r#"<robot name="one">
  <link name="base"/>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
</robot>"#;

#[test]
fn bad_robot_input_names_the_file_and_the_element() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();

    // Missing URDF file.
    let missing = d.join("missing.toml");
    std::fs::write(
        &missing,
        "[robot]\nmodel = \"urdf\"\nurdf = \"nowhere.urdf\"\n",
    )
    .unwrap();
    assert_rejected(
        &["simulate"],
        Some(&missing),
        &["robot.urdf", "nowhere.urdf"],
    );

    // `model = "urdf"` without a file.
    let no_file = d.join("nofile.toml");
    std::fs::write(&no_file, "[robot]\nmodel = \"urdf\"\n").unwrap();
    assert_rejected(&["simulate"], Some(&no_file), &["robot.urdf", "required"]);

    // A URDF key on the closed-form robot.
    let wrong_model = d.join("wrong.toml");
    std::fs::write(&wrong_model, "[robot]\ntip = \"arm\"\n").unwrap();
    assert_rejected(&["simulate"], Some(&wrong_model), &["robot.tip", "urdf"]);

    // Malformed XML.
    let sub = d.join("malformed");
    std::fs::create_dir(&sub).unwrap();
    let c = urdf_case(&sub, "<robot name=\"x\"><link name=\"a\"></robot>", "");
    assert_rejected(&["simulate"], Some(&c), &["arm.urdf"]);

    // Unknown tip link.
    let sub = d.join("tip");
    std::fs::create_dir(&sub).unwrap();
    let c = urdf_case(&sub, ONE_LINK, "tip = \"hand\"\n");
    assert_rejected(&["robot"], Some(&c), &["arm.urdf", "hand"]);

    // An unsupported joint type.
    let sub = d.join("floating");
    std::fs::create_dir(&sub).unwrap();
    let c = urdf_case(
        &sub,
        &ONE_LINK.replace("type=\"revolute\"", "type=\"floating\""),
        "",
    );
    assert_rejected(&["robot"], Some(&c), &["arm.urdf", "hinge", "floating"]);

    // A negative mass.
    let sub = d.join("mass");
    std::fs::create_dir(&sub).unwrap();
    let c = urdf_case(
        &sub,
        &ONE_LINK.replace("<mass value=\"1\"/>", "<mass value=\"-1\"/>"),
        "",
    );
    assert_rejected(&["robot"], Some(&c), &["arm.urdf", "arm"]);

    // Config vectors sized for another robot: the field and the joint count are named.
    let sub = d.join("sizes");
    std::fs::create_dir(&sub).unwrap();
    for (extra, field) in [
        ("[controller]\nkp = [1.0, 2.0]\n", "controller.kp"),
        ("[initial]\nq0 = [0.0, 0.0, 0.0]\n", "initial.q0"),
        ("[channels]\nFp = [[1.0, 0.0], [0.0, 1.0]]\n", "channels.Fp"),
        ("[objective]\nQ = [[1.0, 0.0], [0.0, 1.0]]\n", "objective.Q"),
        ("[synthesis]\nk_min = [1.0, 1.0]\n", "synthesis.k_min"),
    ] {
        let c = urdf_case(&sub, ONE_LINK, extra);
        assert_rejected(&["simulate"], Some(&c), &[field, "1 joints"]);
    }
    // A command-line vector of the wrong size.
    let c = urdf_case(&sub, ONE_LINK, "");
    assert_rejected(
        &["simulate", "--kp", "1,2,3"],
        Some(&c),
        &["--kp", "expected 1 comma-separated"],
    );
    assert_rejected(
        &["robot", "--q", "0.1,0.2"],
        Some(&c),
        &["--q", "expected 1 comma-separated"],
    );
}

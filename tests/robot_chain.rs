//! The URDF chain robot (`faultpid::robot::chain`): against the cylindrical robot's closed form,
//! against hand-derived pendulum / planar-arm formulas, Property 1, dual numbers against finite
//! differences, the reduction semantics (fixed, locked and side-branch joints against a
//! hand-merged URDF), and every class of bad input. Run with `--nocapture` for the margins.

use faultpid::robot::{
    ChainModel, ChainRobot, ChainSelection, CylindricalRobot, JointKind, Manipulator, RobotError,
};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::Arc;

fn example(name: &str) -> ChainModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    ChainModel::from_urdf_file(&path, &ChainSelection::default())
        .unwrap_or_else(|e| panic!("{name} loads: {e}"))
}

fn robot<const N: usize>(model: ChainModel) -> ChainRobot<N> {
    ChainRobot::new(Arc::new(model)).expect("dof matches")
}

fn parse(text: &str) -> Result<ChainModel, RobotError> {
    ChainModel::from_urdf_str(text, "inline.urdf", &ChainSelection::default())
}

fn random_vec<const N: usize>(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> SVector<f64, N> {
    SVector::from_fn(|_, _| rng.random_range(lo..hi))
}

/// `max |a − b| / max(1, max |b|)`.
fn rel_err<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

#[test]
fn cylindrical_urdf_equals_the_closed_form() {
    let chain = robot::<3>(example("cylindrical.urdf"));
    let closed = CylindricalRobot::default();
    assert_eq!(chain.joint_kinds(), closed.joint_kinds());
    assert_eq!(
        chain.model().joint_kinds(),
        vec![
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Prismatic
        ]
    );
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut em, mut enle, mut eg, mut ec, mut ef) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..300 {
        let mut q = random_vec::<3>(&mut rng, -3.0, 3.0);
        q[1] = rng.random_range(-0.5..0.5);
        q[2] = rng.random_range(-0.2..0.6);
        let qd = random_vec::<3>(&mut rng, -2.0, 2.0);
        let u = random_vec::<3>(&mut rng, -20.0, 20.0);
        em = em.max(rel_err(&chain.inertia(&q), &closed.inertia(&q)));
        let nle = chain.coriolis_force(&q, &qd) + chain.gravity(&q);
        let nle_ref = closed.coriolis_force(&q, &qd) + closed.gravity(&q);
        enle = enle.max(rel_err(&nle, &nle_ref));
        eg = eg.max(rel_err(&chain.gravity(&q), &closed.gravity(&q)));
        ec = ec.max(rel_err(
            &chain.coriolis_matrix(&q, &qd),
            &closed.coriolis_matrix(&q, &qd),
        ));
        ef = ef.max(rel_err(
            &chain.forward_dynamics(&q, &qd, &u),
            &closed.forward_dynamics(&q, &qd, &u),
        ));
    }
    println!(
        "cylindrical.urdf vs closed form (300 states, relative): M {em:.2e}, Cq'+g {enle:.2e}, \
         g {eg:.2e}, C {ec:.2e}, forward dynamics {ef:.2e}"
    );
    for (name, e) in [
        ("M", em),
        ("Cq'+g", enle),
        ("g", eg),
        ("C", ec),
        ("q''", ef),
    ] {
        assert!(e <= 1e-12, "{name}: {e}");
    }
}

/// Property 1 and `C q' = coriolis_force` at random states of one robot; returns the margins.
fn property1<const N: usize>(chain: &ChainRobot<N>, seed: u64) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut skew, mut cq) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let q = random_vec::<N>(&mut rng, -3.0, 3.0);
        let qd = random_vec::<N>(&mut rng, -2.0, 2.0);
        let qdual: SVector<Dual64, N> = SVector::from_fn(|i, _| Dual64::new(q[i], qd[i]));
        let mdot = chain.inertia(&qdual).map(|x| x.eps);
        let c = chain.coriolis_matrix(&q, &qd);
        let n = mdot - c * 2.0;
        let scale = mdot.amax().max(1.0);
        skew = skew.max((n + n.transpose()).amax() / scale);
        let f = chain.coriolis_force(&q, &qd);
        cq = cq.max((c * qd - f).amax() / f.amax().max(1.0));
    }
    (skew, cq)
}

#[test]
fn property1_and_coriolis_force_for_every_example() {
    let results = [
        (
            "cylindrical",
            property1(&robot::<3>(example("cylindrical.urdf")), 1),
        ),
        (
            "planar2",
            property1(&robot::<2>(example("planar2.urdf")), 2),
        ),
        (
            "ur5like",
            property1(&robot::<6>(example("ur5like.urdf")), 3),
        ),
        (
            "iiwa7like",
            property1(&robot::<7>(example("iiwa7like.urdf")), 4),
        ),
    ];
    for (name, (skew, cq)) in results {
        println!(
            "{name}: max |N + Nᵀ| (N = Ṁ − 2C) {skew:.2e}, max |C q' − coriolis_force| {cq:.2e}"
        );
        assert!(skew <= 1e-12, "{name}: Ṁ − 2C not skew: {skew}");
        assert!(cq <= 1e-12, "{name}: C q' ≠ coriolis_force: {cq}");
    }
}

/// Forward dynamics' directional derivative via `Dual64` against central differences.
fn dual_vs_fd<const N: usize>(chain: &ChainRobot<N>, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let q = random_vec::<N>(&mut rng, -3.0, 3.0);
        let qd = random_vec::<N>(&mut rng, -2.0, 2.0);
        let u = random_vec::<N>(&mut rng, -10.0, 10.0);
        let (dq, dqd, du) = (
            random_vec::<N>(&mut rng, -1.0, 1.0),
            random_vec::<N>(&mut rng, -1.0, 1.0),
            random_vec::<N>(&mut rng, -1.0, 1.0),
        );
        let dual = |x: &SVector<f64, N>, d: &SVector<f64, N>| -> SVector<Dual64, N> {
            SVector::from_fn(|i, _| Dual64::new(x[i], d[i]))
        };
        let exact = chain
            .forward_dynamics(&dual(&q, &dq), &dual(&qd, &dqd), &dual(&u, &du))
            .map(|x| x.eps);
        let h = 1e-6;
        let fd = (chain.forward_dynamics(&(q + dq * h), &(qd + dqd * h), &(u + du * h))
            - chain.forward_dynamics(&(q - dq * h), &(qd - dqd * h), &(u - du * h)))
            / (2.0 * h);
        worst = worst.max((exact - fd).amax() / exact.amax().max(1.0));
    }
    worst
}

#[test]
fn forward_dynamics_dual_derivative_matches_central_differences() {
    let planar = dual_vs_fd(&robot::<2>(example("planar2.urdf")), 11);
    let ur5 = dual_vs_fd(&robot::<6>(example("ur5like.urdf")), 12);
    println!(
        "d(q'')/dε, Dual64 vs central differences (h = 1e-6): planar2 {planar:.2e}, ur5like {ur5:.2e}"
    );
    assert!(planar < 1e-6 && ur5 < 1e-6, "{planar} {ur5}");
}

#[test]
fn planar_arm_matches_the_textbook_formulas() {
    let chain = robot::<2>(example("planar2.urdf"));
    let (m, l, lc, g) = (1.0, 1.0, 0.5, 9.81);
    let i = m * l * l / 12.0;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut em, mut eg, mut ed) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..200 {
        let q = random_vec::<2>(&mut rng, -3.2, 3.2);
        let qd = random_vec::<2>(&mut rng, -2.0, 2.0);
        let (c1, c2, c12) = (q[0].cos(), q[1].cos(), (q[0] + q[1]).cos());
        let m11 = 2.0 * i + m * lc * lc + m * (l * l + lc * lc + 2.0 * l * lc * c2);
        let m12 = i + m * (lc * lc + l * lc * c2);
        let m22 = i + m * lc * lc;
        let mref = SMatrix::<f64, 2, 2>::new(m11, m12, m12, m22);
        let gref =
            SVector::<f64, 2>::new(-g * m * (lc * c1 + l * c1 + lc * c12), -g * m * lc * c12);
        em = em.max(rel_err(&chain.inertia(&q), &mref));
        eg = eg.max(rel_err(&chain.gravity(&q), &gref));
        // Textbook Coriolis force of the 2-link arm: h = −m l lc sin q2.
        let hh = -m * l * lc * q[1].sin();
        let cref = SVector::<f64, 2>::new(
            hh * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            -hh * qd[0] * qd[0],
        );
        em = em.max(rel_err(&chain.coriolis_force(&q, &qd), &cref));
        let dref = SVector::<f64, 2>::new(0.0, 0.05 * qd[1]);
        ed = ed.max(rel_err(&chain.damping_force(&qd), &dref));
    }
    println!("planar2 vs textbook: M and C q' {em:.2e}, g {eg:.2e}, damping {ed:.2e}");
    assert!(em <= 1e-12 && eg <= 1e-12 && ed == 0.0);
    // forward dynamics subtracts the damping force
    let (q, qd, u) = (
        SVector::<f64, 2>::new(0.3, -0.7),
        SVector::<f64, 2>::new(1.1, 2.0),
        SVector::<f64, 2>::new(0.5, -1.0),
    );
    let rhs = u - chain.coriolis_force(&q, &qd) - chain.gravity(&q) - chain.damping_force(&qd);
    let expect = chain.inertia(&q).lu().solve(&rhs).unwrap();
    let got = chain.forward_dynamics(&q, &qd, &u);
    assert!((got - expect).amax() < 1e-12, "{got} vs {expect}");
}

/// `R = Rz(y) Ry(p) Rx(r)`, written here independently of the loader.
fn rpy(r: f64, p: f64, y: f64) -> SMatrix<f64, 3, 3> {
    let rx =
        SMatrix::<f64, 3, 3>::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry =
        SMatrix::<f64, 3, 3>::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz =
        SMatrix::<f64, 3, 3>::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

#[test]
fn single_pendulum_with_rotated_frames_matches_hand_formulas() {
    // Joint origin with a general rpy, joint axis z of the joint frame, com at (l, 0, 0), and
    // the inertia given in an inertial frame turned by pitch π/2 (its x axis is the link's −z).
    let (m, l, ia, g) = (2.0, 0.7, 0.03, 9.81);
    let (r, p, y) = (0.4, -1.1, 2.3);
    let text = format!(
        r#"<robot name="pendulum">
  <link name="world"/>
  <joint name="swing" type="revolute">
    <parent link="world"/><child link="bob"/>
    <origin xyz="0.1 -0.2 0.3" rpy="{r} {p} {y}"/>
    <axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="{l} 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="{m}"/>
      <inertia ixx="{ia}" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.04"/>
    </inertial>
  </link>
</robot>"#
    );
    let chain = robot::<1>(parse(&text).unwrap());
    let r0 = rpy(r, p, y);
    let gvec = SVector::<f64, 3>::new(0.0, 0.0, -g);
    let mut worst = 0.0f64;
    for k in 0..100 {
        let qv = -3.0 + 0.06 * k as f64;
        let q = SVector::<f64, 1>::new(qv);
        // dp/dq = R0 (−l sin q, l cos q, 0); g(q) = −m gvecᵀ dp/dq
        let dp = r0 * SVector::<f64, 3>::new(-l * qv.sin(), l * qv.cos(), 0.0);
        let gref = -m * gvec.dot(&dp);
        let mref = ia + m * l * l;
        worst = worst
            .max((chain.gravity(&q)[0] - gref).abs() / gref.abs().max(1.0))
            .max((chain.inertia(&q)[(0, 0)] - mref).abs() / mref);
    }
    println!("pendulum (rpy origin, rotated inertial frame) vs hand formulas: {worst:.2e}");
    assert!(worst <= 1e-12, "{worst}");
}

/// Mass, centre of mass and inertia about it of rigid parts `(m, com, diagonal inertia about the
/// part's com)` given in one frame (the parallel-axis theorem, written here by hand).
fn merge(parts: &[(f64, [f64; 3], [f64; 3])]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let m: f64 = parts.iter().map(|p| p.0).sum();
    let c = [0, 1, 2].map(|k| parts.iter().map(|p| p.0 * p.1[k]).sum::<f64>() / m);
    let mut i = [[0.0; 3]; 3];
    for (pm, pc, pd) in parts {
        let d = [pc[0] - c[0], pc[1] - c[1], pc[2] - c[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            i[a][a] += pd[a];
            for b in 0..3 {
                i[a][b] += pm * (if a == b { dd } else { 0.0 } - d[a] * d[b]);
            }
        }
    }
    (m, c, i)
}

fn inertial_xml((m, c, i): (f64, [f64; 3], [[f64; 3]; 3])) -> String {
    format!(
        r#"<inertial><origin xyz="{} {} {}"/><mass value="{m}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        c[0], c[1], c[2], i[0][0], i[0][1], i[0][2], i[1][1], i[1][2], i[2][2]
    )
}

const TREE: &str = r#"<robot name="tree">
  <link name="base"><inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="f1" type="fixed"><parent link="l1"/><child link="l1b"/><origin xyz="0.1 0 0.2"/></joint>
  <link name="l1b"><inertial><origin xyz="0.05 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <joint name="js" type="revolute"><parent link="l1"/><child link="ls"/><origin xyz="0 0.1 0" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <link name="ls"><inertial><origin xyz="0.1 0 0"/><mass value="0.4"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1b"/><child link="l2"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0"/><axis xyz="2 0 0"/><limit lower="-1" upper="1" effort="100" velocity="2"/></joint>
  <link name="l3"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial></link>
  <joint name="j4" type="continuous"><parent link="l3"/><child link="l4"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="l4"><inertial><origin xyz="0 0 0.05"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="l4"/><child link="tool"/><origin xyz="0 0 0.1"/></joint>
  <link name="tool"><inertial><mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
</robot>"#;

fn tree_selection() -> ChainSelection {
    ChainSelection {
        base: None,
        tip: Some("tool".into()),
        locked: [("j3".to_string(), 0.2)].into_iter().collect(),
    }
}

#[test]
fn reduction_equals_a_hand_merged_urdf() {
    let reduced = ChainModel::from_urdf_str(TREE, "tree.urdf", &tree_selection()).unwrap();
    // By hand: body 1 = l1 + l1b (fixed, at (0.1, 0, 0.2)) + ls (side branch at 0: origin
    // (0, 0.1, 0) turned by yaw π/2, so its com is (0, 0.2, 0) and its x/y moments swap);
    // body 2 = l2 + l3 (j3 locked: at x = 0.4 + 0.2); body 3 = l4 + tool (at z = 0.1).
    let b1 = merge(&[
        (2.0, [0.0, 0.0, 0.1], [0.02, 0.02, 0.01]),
        (1.0, [0.15, 0.0, 0.2], [0.01, 0.02, 0.03]),
        (0.4, [0.0, 0.2, 0.0], [0.004, 0.001, 0.005]),
    ]);
    let b2 = merge(&[
        (1.5, [0.2, 0.0, 0.0], [0.003, 0.02, 0.02]),
        (0.5, [0.65, 0.0, 0.0], [0.001, 0.002, 0.003]),
    ]);
    let b3 = merge(&[
        (0.3, [0.0, 0.0, 0.05], [0.001, 0.001, 0.0005]),
        (0.2, [0.0, 0.0, 0.1], [0.0001, 0.0001, 0.0001]),
    ]);
    let merged = format!(
        r#"<robot name="merged">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="b1"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <link name="b1">{}</link>
  <joint name="j2" type="revolute"><parent link="b1"/><child link="b2"/><origin xyz="0.1 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <link name="b2">{}</link>
  <joint name="j4" type="continuous"><parent link="b2"/><child link="b3"/><origin xyz="0.7 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="b3">{}</link>
</robot>"#,
        inertial_xml(b1),
        inertial_xml(b2),
        inertial_xml(b3)
    );
    let hand = parse(&merged).unwrap();
    let names: Vec<String> = reduced.joints().into_iter().map(|j| j.name).collect();
    assert_eq!(names, ["j1", "j2", "j4"]);
    let links: Vec<Vec<String>> = reduced.bodies().into_iter().map(|b| b.links).collect();
    assert_eq!(
        links,
        [
            vec!["l1", "l1b", "ls"],
            vec!["l2", "l3"],
            vec!["l4", "tool"]
        ]
    );
    assert_eq!(reduced.base_links(), ["base"]);
    let masses: Vec<f64> = reduced.bodies().into_iter().map(|b| b.mass).collect();
    assert_eq!(masses, [3.4, 2.0, 0.5]);
    let joints = reduced.joints();
    assert_eq!(joints[2].urdf_type, "continuous");
    assert_eq!((joints[2].lower, joints[2].upper), (None, None));
    assert_eq!(
        (joints[0].lower, joints[0].effort),
        (Some(-3.0), Some(100.0))
    );
    let (a, b) = (robot::<3>(reduced), robot::<3>(hand));
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q = random_vec::<3>(&mut rng, -3.0, 3.0);
        let qd = random_vec::<3>(&mut rng, -2.0, 2.0);
        worst = worst
            .max(rel_err(&a.inertia(&q), &b.inertia(&q)))
            .max(rel_err(&a.gravity(&q), &b.gravity(&q)))
            .max(rel_err(
                &a.coriolis_force(&q, &qd),
                &b.coriolis_force(&q, &qd),
            ));
    }
    println!("reduced tree vs hand-merged URDF (M, g, C q'; 200 states): {worst:.2e}");
    assert!(worst <= 1e-12, "{worst}");
}

#[test]
fn model_round_trips_through_json_and_validates() {
    let mut model = example("ur5like.urdf");
    model.set_gravity([0.0, 0.0, -9.80665]);
    let json = serde_json::to_string(&model).unwrap();
    let back: ChainModel = serde_json::from_str(&json).unwrap();
    assert_eq!(back, model);
    back.validate().unwrap();
    assert_eq!(back.bodies()[5].links, ["wrist_3_link", "tool0"]);
    // A tampered model: a non-unit axis, then a massless chain end.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["joints"][2]["axis"] = serde_json::json!([0.0, 0.0, 2.0]);
    let bad: ChainModel = serde_json::from_value(value).unwrap();
    let e = bad.validate().unwrap_err();
    assert!(
        e.element.contains("elbow_joint") && e.message.contains("unit"),
        "{e}"
    );
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["joints"][5]["mass"] = serde_json::json!(0.0);
    value["joints"][5]["inertia"] =
        serde_json::json!([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let bad: ChainModel = serde_json::from_value(value).unwrap();
    let e = bad.validate().unwrap_err();
    assert!(e.message.contains("wrist_3_joint moves no mass"), "{e}");
    // Wrong N.
    let e = ChainRobot::<5>::new(Arc::new(model)).unwrap_err();
    assert!(e.message.contains("6 movable joints, expected 5"), "{e}");
}

#[test]
fn friction_is_reported_as_a_warning() {
    let text = r#"<robot name="r">
  <link name="a"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><dynamics damping="0.1" friction="0.5"/></joint>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/><dynamics friction="0.2"/></joint>
  <link name="c"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>"#;
    let model = parse(text).unwrap();
    assert_eq!(
        model.warnings(),
        ["joints j1, j2 have <dynamics friction> (Coulomb); it is ignored"]
    );
    assert_eq!(model.joints()[0].damping, 0.1);
    assert_eq!(model.joints()[1].friction, 0.2);
    assert!(example("ur5like.urdf").warnings().is_empty());
}

/// A one-joint URDF with pieces replaced, for the error cases.
fn one_joint(joint_type: &str, extra_joint: &str, inertial: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="a"/>
  <joint name="j1" type="{joint_type}"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>{extra_joint}</joint>
  <link name="b">{inertial}</link>
</robot>"#
    )
}

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn expect_error(result: Result<ChainModel, RobotError>, element: &str, message: &str) {
    let e = result.expect_err("must be refused");
    println!("refused as expected: {e}");
    assert_eq!(e.file, "inline.urdf", "{e}");
    assert!(e.element.contains(element), "element: {e}");
    assert!(e.message.contains(message), "message: {e}");
}

#[test]
fn every_bad_input_is_refused_naming_file_and_element() {
    assert!(parse(&one_joint("revolute", "", GOOD_INERTIAL)).is_ok());
    expect_error(
        parse("<robot name='r'><link name='a'>"),
        "xml",
        "not a readable URDF",
    );
    let sel = |base: Option<&str>, tip: Option<&str>| ChainSelection {
        base: base.map(String::from),
        tip: tip.map(String::from),
        locked: Default::default(),
    };
    let good = one_joint("revolute", "", GOOD_INERTIAL);
    expect_error(
        ChainModel::from_urdf_str(&good, "inline.urdf", &sel(Some("nope"), None)),
        "base link `nope`",
        "no link of that name",
    );
    expect_error(
        ChainModel::from_urdf_str(&good, "inline.urdf", &sel(None, Some("nope"))),
        "tip link `nope`",
        "no link of that name",
    );
    expect_error(
        ChainModel::from_urdf_str(&good, "inline.urdf", &sel(Some("b"), Some("a"))),
        "tip link `a`",
        "is not below the base link `b`",
    );
    expect_error(parse(TREE), "tip", "several leaves (ls, tool)");
    expect_error(
        parse(&one_joint("fixed", "", GOOD_INERTIAL)),
        "chain",
        "no movable joint",
    );
    expect_error(
        parse(&one_joint(
            "revolute",
            "",
            r#"<inertial><mass value="-1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        )),
        "link `b`",
        "negative mass",
    );
    expect_error(
        parse(&one_joint(
            "revolute",
            "",
            r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        )),
        "link `b`",
        "not positive definite",
    );
    expect_error(
        parse(&one_joint(
            "revolute",
            "",
            r#"<inertial><mass value="0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        )),
        "link `b`",
        "mass is 0 but the inertia tensor is not zero",
    );
    expect_error(
        parse(&one_joint(
            "revolute",
            "",
            r#"<inertial><origin xyz="nan 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        )),
        "link `b`",
        "non-finite",
    );
    expect_error(
        parse(&one_joint(
            "revolute",
            r#"<origin xyz="0 inf 0"/>"#,
            GOOD_INERTIAL,
        )),
        "joint `j1`",
        "non-finite",
    );
    expect_error(
        parse(&one_joint("revolute", "", "")),
        "joint `j1`",
        "j1 moves no mass",
    );
    for t in ["floating", "planar"] {
        expect_error(
            parse(&one_joint(t, "", GOOD_INERTIAL)),
            "joint `j1`",
            &format!("type `{t}` is not supported"),
        );
    }
    expect_error(
        parse(&one_joint(
            "revolute",
            r#"<mimic joint="j0"/>"#,
            GOOD_INERTIAL,
        )),
        "joint `j1`",
        "<mimic>",
    );
    let locked = ChainSelection {
        locked: [("jx".to_string(), 0.0)].into_iter().collect(),
        ..Default::default()
    };
    expect_error(
        ChainModel::from_urdf_str(&good, "inline.urdf", &locked),
        "locked joint `jx`",
        "no joint of that name",
    );
    let zero_axis = good.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    expect_error(parse(&zero_axis), "joint `j1`", "zero vector");
    expect_error(
        parse(&one_joint(
            "revolute",
            r#"<dynamics damping="-1"/>"#,
            GOOD_INERTIAL,
        )),
        "joint `j1`",
        "damping",
    );
    let missing = good.replace(r#"<child link="b"/>"#, r#"<child link="c"/>"#);
    expect_error(
        parse(&missing),
        "joint `j1`",
        "child link `c` is not defined",
    );
    let file = ChainModel::from_urdf_file(Path::new("/nonexistent/x.urdf"), &Default::default())
        .unwrap_err();
    assert_eq!(
        (file.file.as_str(), file.element.as_str()),
        ("/nonexistent/x.urdf", "file")
    );
}

#[test]
fn a_floating_joint_above_the_base_is_ignored() {
    // A mobile base's floating joint does not matter when the chain starts below it.
    let text = r#"<robot name="r">
  <link name="world"/>
  <joint name="float" type="floating"><parent link="world"/><child link="a"/></joint>
  <link name="a"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>"#;
    let sel = ChainSelection {
        base: Some("a".into()),
        ..Default::default()
    };
    let model = ChainModel::from_urdf_str(text, "inline.urdf", &sel).unwrap();
    assert_eq!((model.base(), model.tip(), model.dof()), ("a", "b", 1));
    expect_error(
        parse(text),
        "joint `float`",
        "type `floating` is not supported",
    );
}

#[test]
fn triangle_inequality_violations_are_warned_and_nan_states_do_not_panic() {
    let text = one_joint(
        "revolute",
        "",
        r#"<inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/></inertial>"#,
    );
    let model = parse(&text).unwrap();
    assert_eq!(model.warnings().len(), 1);
    assert!(model.warnings()[0].contains("links b have principal moments"));
    let chain = robot::<1>(model);
    let nan = SVector::<f64, 1>::new(f64::NAN);
    assert!(chain.forward_dynamics(&nan, &nan, &nan)[0].is_nan());
}

#[test]
fn chain_robot_is_send_sync_and_runs_on_threads() {
    fn assert_send_sync<T: Send + Sync>(_: &T) {}
    let chain = robot::<6>(example("ur5like.urdf"));
    assert_send_sync(&chain);
    let q = SVector::<f64, 6>::from_fn(|i, _| 0.1 * i as f64);
    let here = chain.gravity(&q);
    let there = std::thread::scope(|s| s.spawn(|| chain.gravity(&q)).join().unwrap());
    assert_eq!(here, there);
}

#[test]
fn forward_dynamics_hyper_dual_second_derivative_matches_differences_of_duals() {
    use num_dual::HyperDual64;
    let chain = robot::<6>(example("ur5like.urdf"));
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let q = random_vec::<6>(&mut rng, -3.0, 3.0);
        let qd = random_vec::<6>(&mut rng, -2.0, 2.0);
        let u = random_vec::<6>(&mut rng, -10.0, 10.0);
        let a = random_vec::<6>(&mut rng, -1.0, 1.0); // direction 1 (in q)
        let b = random_vec::<6>(&mut rng, -1.0, 1.0); // direction 2 (in q')
        let hq = SVector::<HyperDual64, 6>::from_fn(|i, _| HyperDual64::new(q[i], a[i], 0.0, 0.0));
        let hqd =
            SVector::<HyperDual64, 6>::from_fn(|i, _| HyperDual64::new(qd[i], 0.0, b[i], 0.0));
        let hu = u.map(HyperDual64::from);
        let exact = chain.forward_dynamics(&hq, &hqd, &hu).map(|x| x.eps1eps2);
        // d/dt of the Dual64 derivative along b (in q') as q moves along a, by central differences.
        let along_b = |qq: SVector<f64, 6>| {
            let dqd = SVector::<Dual64, 6>::from_fn(|i, _| Dual64::new(qd[i], b[i]));
            chain
                .forward_dynamics(&qq.map(Dual64::from), &dqd, &u.map(Dual64::from))
                .map(|x| x.eps)
        };
        let h = 1e-6;
        let fd = (along_b(q + a * h) - along_b(q - a * h)) / (2.0 * h);
        worst = worst.max((exact - fd).amax() / exact.amax().max(1.0));
    }
    println!("ur5like ∂²q''/∂q∂q' (HyperDual64 vs differences of Dual64): {worst:.2e}");
    assert!(worst < 1e-6, "{worst}");
}

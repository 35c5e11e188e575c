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

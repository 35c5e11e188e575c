//! The cylindrical robot model: Table 3 constants, Property 1, passivity, and the consistency of
//! the Coriolis terms with the inertia matrix (Christoffel symbols from dual numbers).

use faultpid::robot::{CylindricalRobot, JointKind, Manipulator};
use nalgebra::{SMatrix, SVector, Vector3};
use num_dual::Dual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_state(rng: &mut ChaCha8Rng) -> (Vector3<f64>, Vector3<f64>) {
    let q = Vector3::new(
        rng.random_range(-3.0..3.0),
        rng.random_range(-0.5..0.5),
        rng.random_range(-0.2..0.6),
    );
    let qdot = Vector3::from_fn(|_, _| rng.random_range(-2.0..2.0));
    (q, qdot)
}

/// `dM/dq_k` at `q` via a dual number seeded in direction `dir`.
fn inertia_derivative(
    robot: &CylindricalRobot,
    q: &Vector3<f64>,
    dir: &Vector3<f64>,
) -> SMatrix<f64, 3, 3> {
    let qd: SVector<Dual64, 3> = SVector::from_fn(|i, _| Dual64::new(q[i], dir[i]));
    robot.inertia(&qd).map(|m| m.eps)
}

#[test]
// 1.4142 is the value Table 3 prints, not an approximation of √2 we chose.
#[allow(clippy::approx_constant)]
fn table3_constants_match_the_paper_to_four_digits() {
    let c = CylindricalRobot::default().table3_constants();
    for (name, got, printed) in [
        ("a1", c.a1, 0.2408),
        ("a2", c.a2, 0.6633),
        ("c1", c.c1, 0.9192),
        ("d1", c.d1, 1.4142),
        ("c2", c.c2, 1.3),
        ("d2", c.d2, 1.0),
    ] {
        assert!(
            (got - printed).abs() < 5e-5,
            "{name}: computed {got}, Table 3 prints {printed}"
        );
    }
    assert!((CylindricalRobot::default().p() - 0.663_333_333_333).abs() < 1e-9);
}

#[test]
fn joint_kinds_are_rotary_then_two_prismatic() {
    assert_eq!(
        CylindricalRobot::default().joint_kinds(),
        [
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Prismatic
        ]
    );
}

#[test]
fn property_1_mdot_minus_2c_is_skew_symmetric() {
    let robot = CylindricalRobot::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..200 {
        let (q, qdot) = random_state(&mut rng);
        let mdot = inertia_derivative(&robot, &q, &qdot);
        let s = mdot - robot.coriolis_matrix(&q, &qdot) * 2.0;
        let asym = (s + s.transpose()).amax();
        assert!(
            asym <= 1e-12 * (1.0 + s.amax()),
            "S + Sᵀ = {asym:e} at q = {q:?}"
        );
        // And S is not trivially zero: the property is exercised.
        assert!(s.amax() > 0.0 || qdot[0] == 0.0);
    }
}

#[test]
fn coriolis_force_is_the_coriolis_matrix_times_velocity() {
    let robot = CylindricalRobot::default();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..100 {
        let (q, qdot) = random_state(&mut rng);
        let direct = robot.coriolis_force(&q, &qdot);
        let via_matrix = robot.coriolis_matrix(&q, &qdot) * qdot;
        assert!((direct - via_matrix).amax() <= 1e-13 * (1.0 + direct.amax()));
    }
}

#[test]
fn coriolis_terms_follow_from_the_inertia_by_christoffel_symbols() {
    // c_i = Σ_jk ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q'_j q'_k: an independent derivation of
    // C(q, q')q' from M(q) (paper eq. 96 from eq. 94).
    let robot = CylindricalRobot::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..50 {
        let (q, qdot) = random_state(&mut rng);
        let dm: Vec<SMatrix<f64, 3, 3>> = (0..3)
            .map(|k| {
                inertia_derivative(&robot, &q, &Vector3::from_fn(|i, _| (i == k) as u8 as f64))
            })
            .collect();
        let mut c = Vector3::zeros();
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    c[i] +=
                        0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qdot[j] * qdot[k];
                }
            }
        }
        let model = robot.coriolis_force(&q, &qdot);
        assert!(
            (c - model).amax() <= 1e-12 * (1.0 + c.amax()),
            "{c:?} vs {model:?}"
        );
    }
}

#[test]
fn passivity_energy_rate_equals_power_of_the_non_gravity_force() {
    // d/dt(½ q'ᵀMq') = q'ᵀ(u − g) for the forward dynamics (a consequence of Property 1).
    let robot = CylindricalRobot::default();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..100 {
        let (q, qdot) = random_state(&mut rng);
        let u = Vector3::from_fn(|_, _| rng.random_range(-50.0..50.0));
        let qddot = robot.forward_dynamics(&q, &qdot, &u);
        let m = robot.inertia(&q);
        let mdot = inertia_derivative(&robot, &q, &qdot);
        let energy_rate = qdot.dot(&(m * qddot)) + 0.5 * qdot.dot(&(mdot * qdot));
        let power = qdot.dot(&(u - robot.gravity(&q)));
        assert!((energy_rate - power).abs() <= 1e-11 * (1.0 + power.abs()));
    }
}

/// The cylindrical robot without its diagonal shortcuts: exercises the trait's default methods.
struct Generic(CylindricalRobot);

impl Manipulator<3> for Generic {
    fn joint_kinds(&self) -> [JointKind; 3] {
        self.0.joint_kinds()
    }
    fn inertia<D: faultpid::scalar::Real>(&self, q: &SVector<D, 3>) -> SMatrix<D, 3, 3> {
        self.0.inertia(q)
    }
    fn coriolis_matrix<D: faultpid::scalar::Real>(
        &self,
        q: &SVector<D, 3>,
        qdot: &SVector<D, 3>,
    ) -> SMatrix<D, 3, 3> {
        self.0.coriolis_matrix(q, qdot)
    }
    fn gravity<D: faultpid::scalar::Real>(&self, q: &SVector<D, 3>) -> SVector<D, 3> {
        self.0.gravity(q)
    }
}

#[test]
fn default_trait_methods_agree_with_the_specialised_ones() {
    let robot = CylindricalRobot::default();
    let generic = Generic(robot);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..100 {
        let (q, qdot) = random_state(&mut rng);
        let u = Vector3::from_fn(|_, _| rng.random_range(-50.0..50.0));
        let a = robot.forward_dynamics(&q, &qdot, &u);
        let b = generic.forward_dynamics(&q, &qdot, &u);
        assert!((a - b).amax() <= 1e-12 * (1.0 + a.amax()));
    }
}

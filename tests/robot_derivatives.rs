//! The URDF chain's own derivatives of its forward dynamics (`DynamicsDerivatives`: the RNEA's
//! gradient by reverse mode, then implicit differentiation) against dual and hyper-dual numbers
//! pushed through the generic forward dynamics, `Manipulator::forward_dynamics_compensated` — the
//! code the simulation runs (itself checked against Pinocchio). Both are exact, so they agree to
//! rounding: asserted within 1e-13 of each quantity's scale, for every example robot (revolute and
//! prismatic joints, damping, 2 to 7 joints) at random states. Run with `--nocapture` for the
//! margins.

use faultpid::robot::{
    ChainModel, ChainRobot, ChainSelection, DynamicsArg, DynamicsDerivatives, Manipulator,
};
use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, HyperDual64};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::Arc;

/// Agreement asserted, relative to the largest entry of the quantity compared.
const TOL: f64 = 1e-13;

fn robot<const N: usize>(name: &str) -> ChainRobot<N> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let model = ChainModel::from_urdf_file(&path, &ChainSelection::default())
        .unwrap_or_else(|e| panic!("{name} loads: {e}"));
    ChainRobot::new(Arc::new(model)).expect("dof matches")
}

fn random_vec<const N: usize>(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> SVector<f64, N> {
    SVector::from_fn(|_, _| rng.random_range(lo..hi))
}

/// The four arguments `(q, q', q_c, u)` as one flat vector.
fn flat<const N: usize>(args: &[SVector<f64, N>; 4]) -> Vec<f64> {
    args.iter().flat_map(|v| v.iter().copied()).collect()
}

/// `forward_dynamics_compensated` of a flat `(q, q', q_c, u)` over any scalar.
fn fd<D: faultpid::scalar::Real, const N: usize>(r: &ChainRobot<N>, w: &[D]) -> SVector<D, N> {
    let part = |b: usize| SVector::<D, N>::from_fn(|i, _| w[b * N + i]);
    r.forward_dynamics_compensated(&part(0), &part(1), &part(2), &part(3))
}

/// `max |a − b|` over the largest `|b|` (at least 1e-300).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// The argument block and joint of flat index `a`.
fn arg_of<const N: usize>(a: usize) -> (DynamicsArg, usize) {
    let arg = [
        DynamicsArg::Q,
        DynamicsArg::Qdot,
        DynamicsArg::Qc,
        DynamicsArg::U,
    ][a / N];
    (arg, a % N)
}

/// Jacobians and curvature at random points against dual / hyper-dual passes through `fd`;
/// returns the worst relative differences (Jacobians, curvature, gradient of `μᵀ ID`).
fn check<const N: usize>(name: &str, points: usize) -> (f64, f64, f64) {
    let r = robot::<N>(name);
    let mut rng = ChaCha8Rng::seed_from_u64(0xd1ff ^ N as u64);
    let (mut worst_jac, mut worst_hess, mut worst_grad) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..points {
        let q = random_vec::<N>(&mut rng, -1.5, 1.5);
        let qd = random_vec::<N>(&mut rng, -2.0, 2.0);
        let qc = q + random_vec::<N>(&mut rng, -0.2, 0.2);
        let u = random_vec::<N>(&mut rng, -20.0, 20.0);
        let lambda = random_vec::<N>(&mut rng, -1.0, 1.0);
        let w = flat(&[q, qd, qc, u]);

        let jac = r.dynamics_jacobians(&q, &qd, &qc, &u);
        // The value is the simulation's, bit for bit.
        assert_eq!(jac.acceleration, fd::<f64, N>(&r, &w), "{name}: q''");
        // Jacobians: one dual pass per input.
        let blocks = [jac.d_q, jac.d_qdot, jac.d_qc, jac.d_u];
        let (mut ours, mut duals) = (Vec::new(), Vec::new());
        for c in 0..4 * N {
            let wd: Vec<Dual64> = w
                .iter()
                .enumerate()
                .map(|(i, &x)| Dual64::new(x, if i == c { 1.0 } else { 0.0 }))
                .collect();
            let col = fd::<Dual64, N>(&r, &wd);
            for row in 0..N {
                duals.push(col[row].eps);
                ours.push(blocks[c / N][(row, c % N)]);
            }
        }
        worst_jac = worst_jac.max(rel(&ours, &duals));

        // Curvature: one hyper-dual pass per pair, every pair (the zero blocks included).
        let curv = r.dynamics_curvature(&jac, &lambda);
        let (mut ours, mut hyper) = (Vec::new(), Vec::new());
        for a in 0..4 * N {
            for b in a..4 * N {
                let wh: Vec<HyperDual64> = w
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        let e1 = if i == a { 1.0 } else { 0.0 };
                        let e2 = if i == b { 1.0 } else { 0.0 };
                        HyperDual64::new(x, e1, e2, 0.0)
                    })
                    .collect();
                let out = fd::<HyperDual64, N>(&r, &wh);
                hyper.push((0..N).map(|i| lambda[i] * out[i].eps1eps2).sum());
                let ((ea, ia), (eb, ib)) = (arg_of::<N>(a), arg_of::<N>(b));
                ours.push(curv.entry(ea, ia, eb, ib));
            }
        }
        worst_hess = worst_hess.max(rel(&ours, &hyper));

        // A fixed compensation point (the one-sample-delay step): the q_c derivatives are not
        // computed (zero), everything else is the same to the bit.
        let fixed = r.dynamics_jacobians_with(&q, &qd, &qc, &u, None);
        assert!(
            !fixed.compensation_varies && jac.compensation_varies,
            "{name}"
        );
        assert_eq!(
            fixed.d_qc,
            SMatrix::<f64, N, N>::zeros(),
            "{name}: fixed ∂q''/∂q_c"
        );
        let same = [
            (fixed.acceleration.as_slice(), jac.acceleration.as_slice()),
            (fixed.d_q.as_slice(), jac.d_q.as_slice()),
            (fixed.d_qdot.as_slice(), jac.d_qdot.as_slice()),
            (fixed.d_u.as_slice(), jac.d_u.as_slice()),
        ];
        for (x, y) in same {
            assert_eq!(x, y, "{name}: fixed compensation point");
        }
        let fixed_curv = r.dynamics_curvature(&fixed, &lambda);
        assert_eq!(fixed_curv.qc_qc, SMatrix::<f64, N, N>::zeros(), "{name}");
        assert_eq!(fixed_curv.q_q, curv.q_q, "{name}");
        assert_eq!(fixed_curv.q_qdot, curv.q_qdot, "{name}");
        assert_eq!(fixed_curv.qdot_qdot, curv.qdot_qdot, "{name}");
        assert_eq!(fixed_curv.q_u, curv.q_u, "{name}");

        // The gradient of μᵀ ID(q, q', q'') against dual passes of M q'' + C q' + g + D q'.
        let (a, mu) = (jac.acceleration, lambda);
        let (gq, gqd, gqdd) = r.inverse_dynamics_gradient(&q, &qd, &a, &mu);
        let id = |qq: SVector<Dual64, N>, qqd: SVector<Dual64, N>, qqdd: SVector<Dual64, N>| {
            r.inertia(&qq) * qqdd
                + r.coriolis_force(&qq, &qqd)
                + r.gravity(&qq)
                + r.damping_force(&qqd)
        };
        let lift = |v: &SVector<f64, N>, k: Option<usize>| {
            SVector::<Dual64, N>::from_fn(|i, _| {
                Dual64::new(v[i], if Some(i) == k { 1.0 } else { 0.0 })
            })
        };
        let (mut ours, mut duals) = (Vec::new(), Vec::new());
        for k in 0..N {
            let dirs = [
                id(lift(&q, Some(k)), lift(&qd, None), lift(&a, None)),
                id(lift(&q, None), lift(&qd, Some(k)), lift(&a, None)),
                id(lift(&q, None), lift(&qd, None), lift(&a, Some(k))),
            ];
            for (dir, g) in dirs.iter().zip([gq[k], gqd[k], gqdd[k]]) {
                duals.push((0..N).map(|i| mu[i] * dir[i].eps).sum());
                ours.push(g);
            }
        }
        worst_grad = worst_grad.max(rel(&ours, &duals));
    }
    println!(
        "{name}: Jacobians {worst_jac:.2e}, curvature {worst_hess:.2e}, ∇μᵀID {worst_grad:.2e} \
         (relative to each scale; asserted ≤ {TOL:.0e})"
    );
    (worst_jac, worst_hess, worst_grad)
}

fn assert_exact(name: &str, (jac, hess, grad): (f64, f64, f64)) {
    assert!(jac <= TOL, "{name}: Jacobians differ by {jac:e}");
    assert!(hess <= TOL, "{name}: curvature differs by {hess:e}");
    assert!(grad <= TOL, "{name}: gradient of μᵀID differs by {grad:e}");
}

#[test]
fn planar_two_link_with_damping() {
    assert_exact("planar2.urdf", check::<2>("planar2.urdf", 10));
}

#[test]
fn cylindrical_with_prismatic_joints() {
    assert_exact("cylindrical.urdf", check::<3>("cylindrical.urdf", 10));
}

#[test]
fn ur5_class_six_joints() {
    assert_exact("ur5like.urdf", check::<6>("ur5like.urdf", 5));
}

#[test]
fn iiwa_class_seven_joints_with_damping() {
    assert_exact("iiwa7like.urdf", check::<7>("iiwa7like.urdf", 5));
}

//! The chain-rule RK4 stage derivatives against the direct way of computing the same numbers:
//! dual and hyper-dual numbers pushed through the whole four-evaluation RK4 step (the core's
//! `rk4::step_with`, the same code the simulation steps with), one pass per Jacobian column and
//! one per Hessian entry. Both are exact; they differ only in the order of rounding, so they must
//! agree to a few hundred ulps of the entries' scale — far tighter than the finite-difference
//! checks of `synthesis_derivatives.rs`, which these derivatives also pass.

mod common;

use faultpid::closed_loop::ClosedLoop;
use faultpid::config::{Config, RobotModel};
use faultpid::controller::Gains;
use faultpid::faults::FaultVector;
use faultpid::integrators::{Method, rk4};
use faultpid::robot::Robot;
use faultpid::scalar::Real;
use faultpid::synthesis::game::Hold;
use faultpid::synthesis::stage::{Contraction, Input, Layout, Point, StageDerivatives};
use faultpid::synthesis::{Game, Settings, Solver, StageKind};
use nalgebra::{DMatrix, DVector, SMatrix};
use num_dual::{Dual64, HyperDual64};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The inputs of a stage over any scalar: state, previous readings, gains, faults.
struct Lifted<D: Real> {
    x: SMatrix<D, 3, 3>,
    z: SMatrix<D, 3, 2>,
    k: Gains<D, 3>,
    phi: FaultVector<D, 3>,
}

/// `(G, f, v)` of an RK4 stage over any scalar, straight through the composite step (for the
/// one-sample-delay step, `G` includes `z⁺ − z` and `f` has zero rows for `z`).
fn composite<D: Real>(
    cl: &ClosedLoop<Robot<3>, 3>,
    hold: Hold,
    tau: f64,
    input: &Lifted<D>,
) -> Vec<D> {
    let Lifted { x, z, k, phi } = input;
    let (error_now, qdot_now) = cl.readings(x, phi);
    let before = (z.column(0).into_owned(), z.column(1).into_owned());
    let first = hold == Hold::Delayed { first: true };
    let ups = x.column(2).into_owned();
    let (delayed_effort, command) =
        cl.delayed_command((!first).then_some(&before), &ups, k, &error_now);
    let held = cl.signals(x, k, phi);
    let rhs = |s: &SMatrix<D, 3, 3>| match hold {
        Hold::Continuous => cl.rhs(s, k, phi),
        Hold::Sampled => cl.rhs_held(s, &held, phi),
        Hold::Delayed { .. } => cl.rhs_commanded(s, &error_now, &command, phi),
    };
    let f = rhs(x);
    let step = rk4::step_with(rhs, x, tau, Some(f));
    let mut out: Vec<D> = (step - x).iter().copied().collect();
    let v = if let Hold::Delayed { .. } = hold {
        let z1 = SMatrix::<D, 3, 2>::from_columns(&[error_now, qdot_now]);
        out.extend((z1 - z).iter().copied());
        out.extend(f.iter().copied());
        out.extend(std::iter::repeat_n(D::from(0.0), 6));
        delayed_effort
    } else {
        out.extend(f.iter().copied());
        held.effort
    };
    out.extend(v.iter().copied());
    out
}

/// The point over scalar `D` with `seed(input index)` added to each layout input.
fn lifted<D: Real>(layout: &Layout, p: &Point<3>, seed: impl Fn(usize) -> D) -> Lifted<D> {
    let mut x = p.x.map(D::from);
    let mut z = p.z.map(D::from);
    let mut k = p.k.as_columns().map(D::from);
    let mut phi = p.phi.map(D::from);
    for (a, input) in layout.inputs().iter().enumerate() {
        match *input {
            Input::X(j) => x.as_mut_slice()[j] += seed(a),
            Input::Z(j) => z.as_mut_slice()[j] += seed(a),
            Input::K(j) => k.as_mut_slice()[j] += seed(a),
            Input::Phi(j) => phi.as_mut_slice()[j] += seed(a),
        }
    }
    Lifted {
        x,
        z,
        k: Gains::from_columns(&k),
        phi,
    }
}

/// Largest `|a − b|` over the entries, and the larger of the two matrices' largest entries.
fn gap(a: &DMatrix<f64>, b: &DMatrix<f64>) -> (f64, f64) {
    let diff = (a - b).amax();
    (diff, a.amax().max(b.amax()))
}

/// Jacobians `∂(G, f, v)/∂y` and the contracted Hessian of the plain and the sampled RK4 stage,
/// inner and outer layout ((x, φ) and (x, k, φ): 18 and 27 inputs), at 5 random points with random
/// weights, chain rule vs the
/// composite differentiated directly. Tolerance: `|Δ| ≤ 100·ε·scale` (scale = the matrix's
/// largest entry, or 1 for G's Jacobian, whose composite `Φ(x) − x` cancels the identity).
///
/// Twice: on the closed-form cylindrical robot (dual numbers through the loop), and on the same
/// robot read from `examples/cylindrical.urdf`, whose sampled step is differentiated by the
/// chain's own forward-dynamics derivatives (`synthesis::robot_node`).
#[test]
fn chain_rule_rk4_derivatives_equal_the_composite_differentiated_directly() {
    for urdf in [false, true] {
        let mut config = Config::engineering();
        if urdf {
            config.robot.model = RobotModel::Urdf;
            config.robot.urdf = Some(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cylindrical.urdf"),
            );
            config.resolve(None).expect("cylindrical.urdf loads");
        }
        check_against_composite(config, if urdf { "URDF" } else { "closed form" });
    }
}

fn check_against_composite(mut config: Config, robot: &str) {
    config.horizon.steps = 20;
    config.horizon.tf = 0.02;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for method in [Method::Sampled, Method::Rk4, Method::SampledDelay] {
        config.integrator.method = method;
        let game = Game::from_case(&config.case::<3>(), 1e3, true);
        let s = Solver::new(game, Settings::with_gains(9));
        // Both layouts: the sampled step's chain runs over (x, q̄ − q_d, u) and is mapped back
        // to each layout's inputs.
        for engine in [&s.inner_engine, &s.outer_engine] {
            assert_eq!(
                engine.uses_robot_derivatives(),
                robot == "URDF",
                "the URDF robot's sampled step uses its own derivatives"
            );
            let layout = engine.layout().clone();
            let tau = s.game.tau();
            let cl = &s.game.closed_loop;
            // The delay game's first step (u = 0) is a different map from its others: check both.
            let kinds = if method == Method::SampledDelay {
                vec![s.game.kind(0), s.game.kind(1)]
            } else {
                vec![s.game.kind(0)]
            };
            for kind in kinds {
                let StageKind::Rk4 { hold } = kind else {
                    panic!("{method:?} has RK4 stages")
                };
                check_stage(engine, &layout, cl, hold, tau, &mut rng, robot, method);
            }
        }
    }
}

/// One RK4 stage kind: chain rule vs composite at 5 random points.
#[allow(clippy::too_many_arguments)]
fn check_stage(
    engine: &faultpid::synthesis::stage::StageEngine<Robot<3>, 3>,
    layout: &Layout,
    cl: &ClosedLoop<Robot<3>, 3>,
    hold: Hold,
    tau: f64,
    rng: &mut ChaCha8Rng,
    robot: &str,
    method: Method,
) {
    let kind = StageKind::rk4(hold);
    let (n, ny) = (layout.n(), layout.ny());
    // The URDF robot's sampled and delayed steps go through its own dynamics derivatives.
    let by_robot = engine.second_order_passes(kind).gradient > 0;
    assert_eq!(
        by_robot,
        robot == "URDF" && hold != Hold::Continuous,
        "{robot}, {hold:?}: differentiated by the robot's own derivatives"
    );
    {
        let (mut worst_j, mut worst_h) = (0.0_f64, 0.0_f64);
        for _ in 0..5 {
            let p = common::random_stage_point(rng);
            let w = Contraction {
                c_g: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                c_f: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                omega: DVector::from_fn(3, |_, _| rng.random_range(-1.0..1.0)),
            };
            let mut d = StageDerivatives::new(layout);
            engine.evaluate(kind, &p, |_| w.clone(), &mut d);

            // Jacobians: one Dual64 pass per input through the composite.
            let mut jac = DMatrix::zeros(2 * n + 3, ny);
            for col in 0..ny {
                let input = lifted(layout, &p, |a| {
                    Dual64::new(0.0, if a == col { 1.0 } else { 0.0 })
                });
                for (r, o) in composite(cl, hold, tau, &input).iter().enumerate() {
                    jac[(r, col)] = o.eps;
                }
            }
            for (block, mine, scale_floor) in [
                (jac.rows(0, n).into_owned(), &d.jg, 1.0),
                (jac.rows(n, n).into_owned(), &d.jf, 0.0),
                (jac.rows(2 * n, 3).into_owned(), &d.jv, 0.0),
            ] {
                let (diff, scale) = gap(&block, mine);
                let bound = 1e2 * f64::EPSILON * scale.max(scale_floor);
                assert!(
                    diff <= bound,
                    "{method:?} Jacobian: |Δ| {diff:e} > {bound:e}"
                );
                worst_j = worst_j.max(diff / bound);
            }

            // Contracted Hessian: one HyperDual64 pass per pair through the composite.
            let weight: Vec<f64> = w
                .c_g
                .iter()
                .chain(w.c_f.iter())
                .chain(w.omega.iter())
                .copied()
                .collect();
            let mut hess = DMatrix::zeros(ny, ny);
            for a in 0..ny {
                for b in a..ny {
                    let input = lifted(layout, &p, |i| {
                        let e1 = if i == a { 1.0 } else { 0.0 };
                        let e2 = if i == b { 1.0 } else { 0.0 };
                        HyperDual64::new(0.0, e1, e2, 0.0)
                    });
                    let h: f64 = composite(cl, hold, tau, &input)
                        .iter()
                        .zip(&weight)
                        .map(|(o, c)| c * o.eps1eps2)
                        .sum();
                    hess[(a, b)] = h;
                    hess[(b, a)] = h;
                }
            }
            let (diff, scale) = gap(&hess, &d.hess);
            let bound = 1e2 * f64::EPSILON * scale;
            assert!(
                diff <= bound,
                "{method:?} Hessian: |Δ| {diff:e} > {bound:e}"
            );
            worst_h = worst_h.max(diff / bound);
        }
        println!(
            "{robot}, {method:?} ({hold:?}): chain rule vs composite, worst |Δ| {worst_j:.3} (Jacobians) and {worst_h:.3} (Hessian) of the bound"
        );
    }
}

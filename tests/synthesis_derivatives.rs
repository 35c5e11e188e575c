//! Stage derivatives, ∇J, Hessian–vector products, the Riccati Newton step and the reduced Hessian
//! against central finite differences and a dense Hessian (small N: the point of these tests is
//! the algebra, not the horizon).

use faultpid::config::Config;
use faultpid::controller::Gains;
use faultpid::faults::FaultVector;
use faultpid::integrators::{FixedStep, Method, Startup};
use faultpid::robot::Robot;
use faultpid::synthesis::hessian::{dense_hessian, hessian_vector};
use faultpid::synthesis::inner::path_dot;
use faultpid::synthesis::model::{build, build_on};
use faultpid::synthesis::riccati::{backward, forward};
use faultpid::synthesis::stage::{Contraction, Layout, Point, StageDerivatives};
use faultpid::synthesis::{Game, Settings, Solver, StageKind};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A short-horizon variant of the default case with all channels active and non-trivial weights.
fn config(startup: Startup, steps: usize, tf: f64) -> Config {
    let mut c = Config::default();
    c.horizon.steps = steps;
    c.horizon.tf = tf;
    c.integrator.startup = startup;
    c.channels.fa = vec![
        vec![1.0, 0.0, 0.0],
        vec![0.0, 0.5, 0.0],
        vec![0.0, 0.0, 2.0],
    ];
    c.channels.fp = vec![
        vec![1.0, 0.2, 0.0],
        vec![0.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.7],
    ];
    c.objective.q = vec![
        vec![3.0, 0.0, 0.0],
        vec![0.0, 2.0, 0.5],
        vec![0.0, 0.5, 1.0],
    ];
    c.objective.r = vec![
        vec![1.0, 0.1, 0.0],
        vec![0.1, 0.5, 0.0],
        vec![0.0, 0.0, 2.0],
    ];
    c.objective.qf = vec![
        vec![1.0, 0.0, 0.0],
        vec![0.0, 4.0, 0.0],
        vec![0.0, 0.0, 2.0],
    ];
    c
}

fn solver(c: &Config, mu: f64) -> Solver<Robot<3>, 3> {
    let game = Game::from_case(&c.case::<3>(), mu, true);
    Solver::new(game, Settings::with_gains(9))
}

fn random_faults(
    game: &Game<Robot<3>, 3>,
    rng: &mut ChaCha8Rng,
    scale: f64,
) -> Vec<FaultVector<f64, 3>> {
    let flat: Vec<f64> = (0..game.faults_per_stage() * game.steps())
        .map(|_| rng.random_range(-scale..scale))
        .collect();
    game.unflatten(&flat)
}

fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / a.amax().max(b.amax()).max(1e-300)
}

fn random_point(rng: &mut ChaCha8Rng) -> Point<3> {
    Point {
        x: nalgebra::SMatrix::<f64, 3, 3>::from_fn(|_, _| rng.random_range(-1.0..1.0)),
        k: Gains::from_columns(&nalgebra::SMatrix::<f64, 3, 3>::from_fn(|_, _| {
            rng.random_range(5.0..100.0)
        })),
        phi: nalgebra::SMatrix::<f64, 3, 3>::from_fn(|_, _| rng.random_range(-0.5..0.5)),
    }
}

/// Move input `a` of a point by `h`.
fn shifted(layout: &Layout, p: &Point<3>, a: usize, h: f64) -> Point<3> {
    use faultpid::synthesis::stage::Input;
    let mut q = *p;
    match layout.inputs()[a] {
        Input::X(j) => q.x.as_mut_slice()[j] += h,
        Input::K(j) => {
            let mut k = q.k.as_columns();
            k.as_mut_slice()[j] += h;
            q.k = Gains::from_columns(&k);
        }
        Input::Phi(j) => q.phi.as_mut_slice()[j] += h,
    }
    q
}

#[test]
fn stage_jacobians_and_contracted_hessians_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let c = config(Startup::Rk4, 10, 0.01);
    let s = solver(&c, 3.0);
    let engine = &s.outer_engine;
    let layout = engine.layout().clone();
    let (n, ny) = (layout.n(), layout.ny());
    let tau = s.game.tau();
    let mut worst_j: f64 = 0.0;
    let mut worst_h: f64 = 0.0;
    for kind in [
        s.game.kind(0),
        s.game.kind(5),
        StageKind::of(0, FixedStep::Ab4(Startup::Const), tau),
        StageKind::of(0, FixedStep::Sampled, tau),
    ] {
        for _ in 0..5 {
            let p = random_point(&mut rng);
            let w = Contraction {
                c_g: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                c_f: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                omega: DVector::from_fn(3, |_, _| rng.random_range(-1.0..1.0)),
            };
            let mut d = StageDerivatives::new(&layout);
            engine.evaluate(kind, &p, |_| w.clone(), &mut d);
            // Jacobian of f, v, G against central differences of f64 values.
            let mut fd_f = DMatrix::zeros(n, ny);
            let mut fd_v = DMatrix::zeros(3, ny);
            let mut fd_g = DMatrix::zeros(n, ny);
            let eval = |q: &Point<3>| {
                let mut e = StageDerivatives::new(&layout);
                engine.evaluate(kind, q, |_| w.clone(), &mut e);
                e
            };
            let h = 1e-6;
            for a in 0..ny {
                let (plus, minus) = (
                    eval(&shifted(&layout, &p, a, h)),
                    eval(&shifted(&layout, &p, a, -h)),
                );
                fd_f.set_column(a, &((&plus.f - &minus.f) / (2.0 * h)));
                fd_v.set_column(a, &((&plus.v - &minus.v) / (2.0 * h)));
                // G from the Jacobian's definition: G = g·f (Adams) or Φ − x (RK4): check through
                // the exact JG of the neighbours (its FD is the Hessian test below).
                let g_of = |e: &StageDerivatives, q: &Point<3>| -> DVector<f64> {
                    match kind {
                        StageKind::Adams { g, .. } => &e.f * g,
                        StageKind::Rk4 { sampled } => {
                            let cl = &s.game.closed_loop;
                            // The sampled stage holds the PID's signals at the step's start.
                            let held = cl.signals(&q.x, &q.k, &q.phi);
                            let x1 = faultpid::integrators::rk4::step_with(
                                |x| {
                                    if sampled {
                                        cl.rhs_held(x, &held, &q.phi)
                                    } else {
                                        cl.rhs(x, &q.k, &q.phi)
                                    }
                                },
                                &q.x,
                                tau,
                                None,
                            );
                            DVector::from_column_slice((x1 - q.x).as_slice())
                        }
                    }
                };
                let (qp, qm) = (shifted(&layout, &p, a, h), shifted(&layout, &p, a, -h));
                fd_g.set_column(a, &((g_of(&plus, &qp) - g_of(&minus, &qm)) / (2.0 * h)));
            }
            worst_j = worst_j
                .max(rel_err(&d.jf, &fd_f))
                .max(rel_err(&d.jv, &fd_v))
                .max(rel_err(&d.jg, &fd_g));
            // Hessian of s = c_Gᵀ G + c_fᵀ f + ωᵀ v against central differences of the exact gradient.
            let grad = |e: &StageDerivatives| -> DVector<f64> {
                let cf: DVector<f64> = match kind {
                    StageKind::Adams { .. } => w.c_f.clone(),
                    StageKind::Rk4 { .. } => w.c_f.clone(),
                };
                e.jg.tr_mul(&w.c_g) + e.jf.tr_mul(&cf) + e.jv.tr_mul(&w.omega)
            };
            let hh = 1e-5;
            let mut fd_h = DMatrix::zeros(ny, ny);
            for b in 0..ny {
                let gp = grad(&eval(&shifted(&layout, &p, b, hh)));
                let gm = grad(&eval(&shifted(&layout, &p, b, -hh)));
                fd_h.set_column(b, &((gp - gm) / (2.0 * hh)));
            }
            worst_h = worst_h.max(rel_err(&d.hess, &fd_h));
        }
    }
    println!(
        "stage derivatives: worst relative error, Jacobians {worst_j:.2e}, contracted Hessians {worst_h:.2e}"
    );
    assert!(worst_j <= 1e-6, "Jacobian error {worst_j:e}");
    assert!(worst_h <= 1e-6, "Hessian error {worst_h:e}");
}

/// Central difference with one Richardson step: O(h⁴).
fn richardson(f: impl Fn(f64) -> f64, h: f64) -> f64 {
    let d = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (4.0 * d(h / 2.0) - d(h)) / 3.0
}

#[test]
fn gradient_and_hessian_vector_products_match_central_differences() {
    for (method, startup) in [
        (Method::Ab4, Startup::Rk4),
        (Method::Ab4, Startup::Ramp),
        (Method::Ab4, Startup::Const),
        (Method::Sampled, Startup::Rk4),
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut c = config(startup, 300, 0.3);
        c.integrator.method = method;
        let s = solver(&c, 2.0);
        let game = &s.game;
        let k = c.gains::<3>();
        let phi = random_faults(game, &mut rng, 0.2);
        let roll = game.rollout(&k, &phi).unwrap();
        // Outer layout: ∂J/∂φ and ∂J/∂k.
        let model = build(game, &s.outer_engine, &k, &phi, &roll.states);
        let dir = random_faults(game, &mut rng, 1.0);
        let dflat = game.flatten(&dir);
        let dvec: Vec<DVector<f64>> = dflat
            .chunks(game.faults_per_stage())
            .map(DVector::from_column_slice)
            .collect();
        let j_of = |a: f64| {
            game.rollout(&k, &s.step_faults(&phi, &dvec, a))
                .unwrap()
                .cost
                .total
        };
        let fd = richardson(j_of, 1e-3);
        let exact = path_dot(&model.grad_phi, &dvec);
        let e_phi = (fd - exact).abs() / exact.abs();
        let gk = model.grad_k();
        let dk: Vec<f64> = (0..9).map(|_| rng.random_range(-1.0..1.0)).collect();
        let jk = |a: f64| {
            let kk: Vec<f64> = k
                .to_flat()
                .iter()
                .zip(&dk)
                .map(|(x, d)| x + a * d)
                .collect();
            game.rollout(&Gains::from_flat(&kk), &phi)
                .unwrap()
                .cost
                .total
        };
        let fdk = richardson(jk, 1e-3);
        let exk: f64 = gk.iter().zip(&dk).map(|(a, b)| a * b).sum();
        let e_k = (fdk - exk).abs() / exk.abs();
        // Hessian–vector product against differences of the exact gradient (inner layout).
        let inner = build(game, &s.inner_engine, &k, &phi, &roll.states);
        let hv = hessian_vector(&inner, &dvec);
        let w = random_faults(game, &mut rng, 1.0);
        let wvec: Vec<DVector<f64>> = game
            .flatten(&w)
            .chunks(game.faults_per_stage())
            .map(DVector::from_column_slice)
            .collect();
        let gw = |a: f64| {
            let p = s.step_faults(&phi, &dvec, a);
            let r = game.rollout(&k, &p).unwrap();
            path_dot(
                &build(game, &s.inner_engine, &k, &p, &r.states).grad_phi,
                &wvec,
            )
        };
        let fdh = richardson(gw, 1e-3);
        let exh = path_dot(&hv, &wvec);
        let e_h = (fdh - exh).abs() / exh.abs();
        println!(
            "{method} (start-up {startup}): ∇_φJ·d rel err {e_phi:.2e}, ∇_kJ·d rel err {e_k:.2e}, wᵀHv rel err {e_h:.2e}  (exact {exact:.6e}, {exk:.6e}, {exh:.6e})"
        );
        assert!(e_phi <= 1e-6 && e_k <= 1e-6 && e_h <= 1e-6);
    }
}

#[test]
fn riccati_newton_step_and_certificate_agree_with_the_dense_hessian() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let c = config(Startup::Rk4, 40, 0.04);
    let k = c.gains::<3>();
    let phi0 = random_faults(&solver(&c, 0.0).game, &mut rng, 0.1);
    // The threshold of this φ from the dense Hessian at μ = 0: H_μ = H₀ − 2τμ·I.
    let s0 = solver(&c, 0.0);
    let r0 = s0.game.rollout(&k, &phi0).unwrap();
    let h0 = dense_hessian(&build(&s0.game, &s0.inner_engine, &k, &phi0, &r0.states));
    let mu_c = h0.symmetric_eigen().eigenvalues.max() / (2.0 * s0.game.tau());
    for mu in [0.5 * mu_c, 0.999 * mu_c, 1.001 * mu_c, 2.0 * mu_c] {
        let s = solver(&c, mu);
        let game = &s.game;
        let phi = phi0.clone();
        let roll = game.rollout(&k, &phi).unwrap();
        let model = build(game, &s.inner_engine, &k, &phi, &roll.states);
        let h = dense_hessian(&model);
        let sym = (&h - h.transpose()).amax() / h.amax();
        let lmax = h.clone().symmetric_eigen().eigenvalues.max();
        let certified = backward(&model, 0.0);
        println!(
            "μ = {mu}: λmax(H) = {lmax:.4e}, asymmetry {sym:.1e}, certified = {}",
            certified.is_ok()
        );
        assert!(sym < 1e-10);
        assert_eq!(certified.is_ok(), lmax < 0.0, "certificate ⇔ H ≺ 0");
        if let Ok(ric) = certified {
            let step = forward(&model, &ric, None);
            let g = DVector::from_iterator(
                h.nrows(),
                model.grad_phi.iter().flat_map(|v| v.iter().copied()),
            );
            let dense = h.clone().lu().solve(&(-&g)).unwrap();
            let got =
                DVector::from_iterator(h.nrows(), step.iter().flat_map(|v| v.iter().copied()));
            let e = (&got - &dense).amax() / dense.amax();
            println!("  Newton step: Riccati vs dense solve, relative difference {e:.2e}");
            assert!(e < 1e-8);
        }
    }
}

#[test]
fn reduced_hessian_matches_differences_of_the_danskin_gradient() {
    let c = config(Startup::Rk4, 200, 0.2);
    let k = c.gains::<3>();
    let (mu_star, _) = solver(&c, 0.0).mu_star(&k).unwrap();
    let mut s = solver(&c, 1.5 * mu_star);
    s.settings.eps_newton = 1e-9;
    let inner = s.solve_inner(&k, None).expect("certified at μ = 1.5 μ*");
    println!(
        "μ*(K0) = {mu_star:.4}, inner at 1.5 μ*: {} iterations",
        inner.iterations
    );
    let model = build(
        &s.game,
        &s.outer_engine,
        &k,
        &inner.phi,
        &inner.rollout.states,
    );
    let ric = backward(&model, 0.0).unwrap();
    let hr = ric.reduced_hessian(&model.layout);
    let grad_at = |kk: &[f64]| -> DVector<f64> {
        let g = Gains::from_flat(kk);
        let sol = match s.solve_inner(&g, Some(&inner.phi)) {
            Ok(sol) => sol,
            Err(e) => panic!("not certified nearby: {e}"),
        };
        build(&s.game, &s.outer_engine, &g, &sol.phi, &sol.rollout.states).grad_k()
    };
    let k0 = k.to_flat();
    let mut fd = DMatrix::zeros(9, 9);
    for j in 0..9 {
        let h = 1e-3 * k0[j];
        let mut kp = k0.clone();
        kp[j] += h;
        let mut km = k0.clone();
        km[j] -= h;
        fd.set_column(j, &((grad_at(&kp) - grad_at(&km)) / (2.0 * h)));
    }
    let e = rel_err(&hr, &fd);
    println!("reduced Hessian vs differences of the Danskin gradient: relative error {e:.2e}");
    assert!(e <= 1e-5, "{e:e}\n{hr}\n{fd}");
}

#[test]
fn the_model_is_the_same_on_any_number_of_threads() {
    // The stages are evaluated in parallel chunks; the result must not depend on how many.
    for method in [Method::Ab4, Method::Sampled] {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut c = config(Startup::Rk4, 301, 0.301);
        c.integrator.method = method;
        let s = solver(&c, 2.0);
        let k = c.gains::<3>();
        let phi = random_faults(&s.game, &mut rng, 0.2);
        let roll = s.game.rollout(&k, &phi).unwrap();
        let one = build_on(&s.game, &s.outer_engine, &k, &phi, &roll.states, 1);
        for threads in [2, 3, 7] {
            let many = build_on(&s.game, &s.outer_engine, &k, &phi, &roll.states, threads);
            assert_eq!(one.stages.len(), many.stages.len());
            for (a, b) in one.stages.iter().zip(&many.stages) {
                assert_eq!(a.kind, b.kind);
                assert_eq!(a.yy, b.yy, "{method}, {threads} threads");
                assert_eq!(a.lyy, b.lyy, "{method}, {threads} threads");
                assert_eq!(a.ly, b.ly, "{method}, {threads} threads");
            }
            assert_eq!(one.grad_phi, many.grad_phi);
            assert_eq!(one.lambda0, many.lambda0);
        }
    }
}

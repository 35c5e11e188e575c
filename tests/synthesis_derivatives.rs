//! Stage derivatives, ∇J, Hessian–vector products, the Riccati Newton step and the reduced Hessian
//! against central finite differences and a dense Hessian (small N: the point of these tests is
//! the algebra, not the horizon).

mod common;

use faultpid::config::{Config, RobotModel};
use faultpid::controller::Gains;
use faultpid::faults::FaultVector;
use faultpid::integrators::{FixedStep, Method, Startup};
use faultpid::robot::Robot;
use faultpid::synthesis::game::Hold;
use faultpid::synthesis::hessian::{dense_hessian, hessian_vector};
use faultpid::synthesis::inner::path_dot;
use faultpid::synthesis::model::{BuildPoint, Built, build, build_on, build_with_backward_on};
use faultpid::synthesis::riccati::{Riccati, backward, forward};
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

/// The worst entry of an entry-by-entry comparison of an exact matrix with its finite-difference
/// estimate, `|exact − fd| ≤ rtol·|fd| + atol`.
#[derive(Debug, Clone, Default)]
struct Worst {
    /// `|exact − fd| / (rtol·|fd| + atol)`: the entry passes at ≤ 1.
    ratio: f64,
    /// What was compared, and the entry (row, column).
    what: String,
    index: (usize, usize),
    exact: f64,
    fd: f64,
    atol: f64,
    /// Diagnostics: the largest `|exact − fd| / atol` and, over entries with `|fd| ≥ 1e3·atol`, the
    /// largest `|exact − fd| / |fd|`.
    floor_multiple: f64,
    relative_above_floor: f64,
}

impl Worst {
    fn merge(self, other: Worst) -> Worst {
        let floor_multiple = self.floor_multiple.max(other.floor_multiple);
        let relative_above_floor = self.relative_above_floor.max(other.relative_above_floor);
        let mut w = if other.ratio > self.ratio {
            other
        } else {
            self
        };
        w.floor_multiple = floor_multiple;
        w.relative_above_floor = relative_above_floor;
        w
    }
}

impl std::fmt::Display for Worst {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.3} of the bound at {}[{}, {}]: exact {:.12e}, difference quotient {:.12e} (|Δ| = {:.2e}, atol {:.2e}); max |Δ|/atol {:.3}, max |Δ|/|fd| above the floor {:.2e}",
            self.ratio,
            self.what,
            self.index.0,
            self.index.1,
            self.exact,
            self.fd,
            (self.exact - self.fd).abs(),
            self.atol,
            self.floor_multiple,
            self.relative_above_floor
        )
    }
}

/// Compare `exact` with `fd` entry by entry: `|exact − fd| ≤ rtol·|fd| + atol`.
fn compare(what: &str, exact: &DMatrix<f64>, fd: &DMatrix<f64>, rtol: f64, atol: f64) -> Worst {
    assert_eq!(exact.shape(), fd.shape());
    let mut w = Worst::default();
    for j in 0..exact.ncols() {
        for i in 0..exact.nrows() {
            let (a, b) = (exact[(i, j)], fd[(i, j)]);
            let d = (a - b).abs();
            let ratio = d / (rtol * b.abs() + atol);
            w.floor_multiple = w.floor_multiple.max(d / atol);
            if b.abs() >= 1e3 * atol {
                w.relative_above_floor = w.relative_above_floor.max(d / b.abs());
            }
            if ratio > w.ratio || w.what.is_empty() {
                w.ratio = ratio;
                w.what = what.to_string();
                w.index = (i, j);
                w.exact = a;
                w.fd = b;
                w.atol = atol;
            }
        }
    }
    w
}

/// Move input `a` of a point by `h`.
fn shifted(layout: &Layout, p: &Point<3>, a: usize, h: f64) -> Point<3> {
    use faultpid::synthesis::stage::Input;
    let mut q = *p;
    match layout.inputs()[a] {
        Input::X(j) => q.x.as_mut_slice()[j] += h,
        Input::Z(j) => q.z.as_mut_slice()[j] += h,
        Input::K(j) => {
            let mut k = q.k.as_columns();
            k.as_mut_slice()[j] += h;
            q.k = Gains::from_columns(&k);
        }
        Input::Phi(j) => q.phi.as_mut_slice()[j] += h,
    }
    q
}

/// Central difference with one Richardson step, `(4·D(h/2) − D(h))/3` with
/// `D(h) = (F(h) − F(−h))/(2h)`: truncation O(h⁴); an error δ in each value of `F` becomes at
/// most `(4·2δ/h + 2δ/(2h))/3 = 3δ/h` in the result.
fn richardson_vec(f: impl Fn(f64) -> DVector<f64>, h: f64) -> DVector<f64> {
    let d = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (d(h / 2.0) * 4.0 - d(h)) / 3.0
}

/// Relative truncation allowance of the Richardson differences (O(h⁴) with h = 1e-3 on inputs
/// whose nonlinearity scale is ≳ 0.1: (1e-3/0.1)⁴ = 1e-8).
const FD_RTOL: f64 = 1e-8;
/// Rounding of one f64 evaluation of a stage quantity, in units of ε·S (S its scale, see below):
/// a few hundred flops, each within ε/2 of its terms.
const ROUNDING_ULPS: f64 = 100.0;

/// The stage Jacobians `∂(f, v, G)/∂y` and the contracted Hessian `∇²_yy(c_Gᵀ G + c_fᵀ f + ωᵀ v)`
/// of the derivative engine against Richardson central differences (of the f64 values, and of
/// the engine's exact gradient for the Hessian), entry by entry: `|exact − fd| ≤ rtol·|fd| + atol`
/// for 6 stage kinds (RK4 start-up, AB4, AB4 const start-up, sampled, the one-sample-delay
/// game's first and later steps, whose inputs include the previous readings z) × 5 random points.
///
/// Error model of the differences (step h = 1e-3 for both): truncation O(h⁴) → `rtol = 1e-8`;
/// rounding: each differenced value is off by δ ≤ 100·ε·S, which the Richardson step turns into
/// at most 3δ/h → `atol = 3·100·ε·S/h`. S is the magnitude of what the value is computed from:
/// max|f|, max|v|; for G also max|x| (RK4's G = Φ(x) − x cancels x); for the gradient
/// `g = Jᵀc` the largest `Σᵢ |Jᵢⱼ cᵢ|`. The worst entry is printed with the largest `|Δ|/atol`
/// and the largest relative error above the floor.
/// The config's gains K0 and μ*(K0): most tests place their μ relative to it.
fn gains_and_mu_star(c: &Config) -> (Gains<f64, 3>, f64) {
    let k = c.gains::<3>();
    let (mu_star, _) = solver(c, 0.0).mu_star(&k).unwrap();
    (k, mu_star)
}

#[test]
fn stage_jacobians_and_contracted_hessians_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let c = config(Startup::Rk4, 10, 0.01);
    let ab4 = solver(&c, 3.0);
    let mut c_delay = c.clone();
    c_delay.integrator.method = Method::SampledDelay;
    let delay = solver(&c_delay, 3.0);
    let tau = ab4.game.tau();
    let mut worst_j = Worst::default();
    let mut worst_h = Worst::default();
    for (s, kind) in [
        (&ab4, ab4.game.kind(0)),
        (&ab4, ab4.game.kind(5)),
        (&ab4, StageKind::of(0, FixedStep::Ab4(Startup::Const), tau)),
        (&ab4, StageKind::of(0, FixedStep::Sampled, tau)),
        (&delay, delay.game.kind(0)),
        (&delay, delay.game.kind(5)),
    ] {
        let engine = &s.outer_engine;
        let layout = engine.layout().clone();
        let (n, ny) = (layout.n(), layout.ny());
        for _ in 0..5 {
            let p = common::random_stage_point(&mut rng);
            let w = Contraction {
                c_g: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                c_f: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                omega: DVector::from_fn(3, |_, _| rng.random_range(-1.0..1.0)),
            };
            let mut d = StageDerivatives::new(&layout);
            engine.evaluate(kind, &p, |_| w.clone(), &mut d);
            let eval = |q: &Point<3>| {
                let mut e = StageDerivatives::new(&layout);
                engine.evaluate(kind, q, |_| w.clone(), &mut e);
                e
            };
            // G from its definition: G = g·f (Adams) or Φ − x (RK4), Φ by the core's RK4 step.
            let g_of = |e: &StageDerivatives<3>, q: &Point<3>| -> DVector<f64> {
                match kind {
                    StageKind::Adams { g, .. } => &e.f * g,
                    StageKind::Rk4 { hold } => {
                        let cl = &s.game.closed_loop;
                        // The sampled stage holds the PID's signals at the step's start; the
                        // delayed one the command from the previous readings z (none on the
                        // first step) and the rate from the present ones.
                        let held = cl.signals(&q.x, &q.k, &q.phi);
                        let (error_now, _) = cl.readings(&q.x, &q.phi);
                        let before = (q.z.column(0).into_owned(), q.z.column(1).into_owned());
                        let first = hold == Hold::Delayed { first: true };
                        let ups = q.x.column(2).into_owned();
                        let (_, command) =
                            cl.delayed_command((!first).then_some(&before), &ups, &q.k, &error_now);
                        let x1 = faultpid::integrators::rk4::step_with(
                            |x| match hold {
                                Hold::Continuous => cl.rhs(x, &q.k, &q.phi),
                                Hold::Sampled => cl.rhs_held(x, &held, &q.phi),
                                Hold::Delayed { .. } => {
                                    cl.rhs_commanded(x, &error_now, &command, &q.phi)
                                }
                            },
                            &q.x,
                            tau,
                            None,
                        );
                        let mut g: Vec<f64> = (x1 - q.x).as_slice().to_vec();
                        if layout.previous_readings {
                            // z⁺ − z: the readings of the stage less the previous ones.
                            let (e, qdot) = cl.readings(&q.x, &q.phi);
                            let z1 = nalgebra::SMatrix::<f64, 3, 2>::from_columns(&[e, qdot]);
                            g.extend_from_slice((z1 - q.z).as_slice());
                        }
                        DVector::from_vec(g)
                    }
                }
            };
            let h = 1e-3;
            let mut fd_f = DMatrix::zeros(n, ny);
            let mut fd_v = DMatrix::zeros(3, ny);
            let mut fd_g = DMatrix::zeros(n, ny);
            for a in 0..ny {
                // f, v and G stacked, at the point moved by t along input a.
                let fvg = |t: f64| {
                    let q = shifted(&layout, &p, a, t);
                    let e = eval(&q);
                    let g = g_of(&e, &q);
                    DVector::from_iterator(
                        2 * n + 3,
                        e.f.iter().chain(e.v.iter()).chain(g.iter()).copied(),
                    )
                };
                let col = richardson_vec(fvg, h);
                fd_f.set_column(a, &col.rows(0, n));
                fd_v.set_column(a, &col.rows(n, 3));
                fd_g.set_column(a, &col.rows(n + 3, n));
            }
            let atol = |scale: f64| 3.0 * ROUNDING_ULPS * f64::EPSILON * scale / h;
            let g0 = g_of(&d, &p);
            let x_scale = match kind {
                StageKind::Adams { .. } => 0.0,
                StageKind::Rk4 { .. } => p.x.amax().max(p.z.amax()),
            };
            let tag = |m: &str| format!("{m} of {kind:?}");
            worst_j = worst_j
                .merge(compare(
                    &tag("∂f/∂y"),
                    &d.jf,
                    &fd_f,
                    FD_RTOL,
                    atol(d.f.amax()),
                ))
                .merge(compare(
                    &tag("∂v/∂y"),
                    &d.jv,
                    &fd_v,
                    FD_RTOL,
                    atol(d.v.amax()),
                ))
                .merge(compare(
                    &tag("∂G/∂y"),
                    &d.jg,
                    &fd_g,
                    FD_RTOL,
                    atol(g0.amax().max(x_scale)),
                ));
            // The contracted Hessian against differences of the engine's exact gradient.
            let grad = |e: &StageDerivatives<3>| -> DVector<f64> {
                e.jg.tr_mul(&w.c_g) + e.jf.tr_mul(&w.c_f) + e.jv.tr_mul(&w.omega)
            };
            let mut fd_h = DMatrix::zeros(ny, ny);
            for b in 0..ny {
                fd_h.set_column(
                    b,
                    &richardson_vec(|t| grad(&eval(&shifted(&layout, &p, b, t))), h),
                );
            }
            let terms = d.jg.abs().tr_mul(&w.c_g.abs())
                + d.jf.abs().tr_mul(&w.c_f.abs())
                + d.jv.abs().tr_mul(&w.omega.abs());
            worst_h = worst_h.merge(compare(
                &tag("∇²s"),
                &d.hess,
                &fd_h,
                FD_RTOL,
                atol(terms.amax()),
            ));
        }
    }
    println!("stage Jacobians: worst entry {worst_j}");
    println!("stage contracted Hessians: worst entry {worst_h}");
    assert!(worst_j.ratio <= 1.0, "Jacobian: {worst_j}");
    assert!(worst_h.ratio <= 1.0, "Hessian: {worst_h}");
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
        (Method::SampledDelay, Startup::Rk4),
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

/// The Riccati recursion against the dense Hessian H of J_μ in φ (N = 40, 360 unknowns), for
/// every discretisation the synthesis offers: AB4 with the `rk4`, `ramp` and `const` start-ups,
/// `sampled` and RK4. At μ = {0.5, 0.999, 1.001, 2}·μ_c, where μ_c = λ_max(H₀)/(2τ) is this φ's
/// threshold from the dense eigenvalues (H_μ = H₀ − 2τμ·I): the certificate (every stage's
/// φ-block negative definite in the backward sweep) holds iff λ_max(H_μ) < 0 — 0.999/1.001 put
/// λ_max at ∓0.1 % of its scale, so a certificate off by more fails — and, when it holds, the
/// Riccati Newton step equals the dense solve `H⁻¹(−∇_φ J)` to `1e3·κ(H)·ε` of its largest entry
/// (both are backward-stable solves of the same 360-unknown system, each accurate to a modest
/// multiple of κ·ε; κ(H) ≤ 1e3 at 1.001 μ_c, 2 at 2 μ_c: bounds 2e-10 and 4e-13; this was 1e-8
/// for every μ). H is symmetric to 1e-10 of its largest entry (it is assembled from exact second
/// derivatives; measured ≤ 1.1e-16).
#[test]
fn riccati_newton_step_and_certificate_agree_with_the_dense_hessian() {
    for (method, startup) in [
        (Method::Ab4, Startup::Rk4),
        (Method::Ab4, Startup::Ramp),
        (Method::Ab4, Startup::Const),
        (Method::Sampled, Startup::Rk4),
        (Method::Rk4, Startup::Rk4),
        (Method::SampledDelay, Startup::Rk4),
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut c = config(startup, 40, 0.04);
        c.integrator.method = method;
        let variant = if method == Method::Ab4 {
            format!("{method} (start-up {startup})")
        } else {
            format!("{method}")
        };
        let k = c.gains::<3>();
        let s0 = solver(&c, 0.0);
        let phi0 = random_faults(&s0.game, &mut rng, 0.1);
        // The threshold of this φ from the dense Hessian at μ = 0: H_μ = H₀ − 2τμ·I.
        let r0 = s0.game.rollout(&k, &phi0).unwrap();
        let h0 = dense_hessian(&build(&s0.game, &s0.inner_engine, &k, &phi0, &r0.states));
        let mu_c = h0.symmetric_eigen().eigenvalues.max() / (2.0 * s0.game.tau());
        let mut worst_step: f64 = 0.0;
        let mut worst_sym: f64 = 0.0;
        for mu in [0.5 * mu_c, 0.999 * mu_c, 1.001 * mu_c, 2.0 * mu_c] {
            let s = solver(&c, mu);
            let game = &s.game;
            let phi = phi0.clone();
            let roll = game.rollout(&k, &phi).unwrap();
            let model = build(game, &s.inner_engine, &k, &phi, &roll.states);
            let h = dense_hessian(&model);
            let sym = (&h - h.transpose()).amax() / h.amax();
            worst_sym = worst_sym.max(sym);
            let eig = h.clone().symmetric_eigen().eigenvalues;
            let lmax = eig.max();
            let kappa = eig.amax() / eig.abs().min();
            let certified = backward(&model, 0.0);
            println!(
                "{variant}: μ = {:.3}·μ_c = {mu:.6e}: λmax(H) = {lmax:.4e}, κ(H) = {kappa:.2e}, asymmetry {sym:.1e}, certified = {}",
                mu / mu_c,
                certified.is_ok()
            );
            assert!(sym < 1e-10, "{variant}: asymmetry {sym:e}");
            assert_eq!(
                certified.is_ok(),
                lmax < 0.0,
                "{variant}, μ = {mu}: certificate ⇔ H ≺ 0"
            );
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
                let bound = 1e3 * kappa * f64::EPSILON;
                println!(
                    "  Newton step: Riccati vs dense solve, difference {e:.2e} of its largest entry (bound 1e3·κ·ε = {bound:.1e})"
                );
                worst_step = worst_step.max(e / bound);
                assert!(
                    e <= bound,
                    "{variant}, μ = {mu}: step difference {e:e} > {bound:e}"
                );
            }
        }
        println!(
            "{variant}: μ_c = {mu_c:.6e}; worst Newton-step difference {worst_step:.2e} of its bound, worst asymmetry {worst_sym:.1e} (bound 1e-10)"
        );
    }
}

/// The reduced Hessian `∇²V_μ(k)` from the Riccati recursion's `p₀` against Richardson central
/// differences of the Danskin gradient `∇V = ∂J/∂k(k, φ*(k))` (each φ*(k) by a warm-started inner
/// solve), entry by entry, `|exact − fd| ≤ rtol·|fd| + atol_j` (column j: gain kⱼ, step
/// hⱼ = 1e-3·kⱼ).
///
/// Error model: truncation O(hⱼ⁴) (relative steps of 1e-3 → rtol = 1e-8; the plain central
/// difference's O(hⱼ²) ≈ 1e-6 relative error, up to 9e-6 on some entries, is what Richardson
/// removes); rounding: the gradient, accumulated over N = 200 stages, is off by δ ≤ 100·√N·ε·|∇V|
/// (the inner solves end at the rounding floor, Newton being quadratic: their largest final
/// residual is printed), which the Richardson step turns into ≤ 3δ/hⱼ → atol_j = 3δ/hⱼ.
#[test]
fn reduced_hessian_matches_differences_of_the_danskin_gradient() {
    let c = config(Startup::Rk4, 200, 0.2);
    let (k, mu_star) = gains_and_mu_star(&c);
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
    let last_residual = std::cell::Cell::new(0.0f64);
    let grad_at = |kk: &[f64]| -> DVector<f64> {
        let g = Gains::from_flat(kk);
        let sol = match s.solve_inner(&g, Some(&inner.phi)) {
            Ok(sol) => sol,
            Err(e) => panic!("not certified nearby: {e}"),
        };
        last_residual.set(last_residual.get().max(*sol.residuals.last().unwrap()));
        build(&s.game, &s.outer_engine, &g, &sol.phi, &sol.rollout.states).grad_k()
    };
    let k0 = k.to_flat();
    let grad0 = grad_at(&k0);
    let delta = 100.0 * (s.game.steps() as f64).sqrt() * f64::EPSILON * grad0.amax();
    let mut worst = Worst::default();
    for j in 0..9 {
        let h = 1e-3 * k0[j];
        let fd = richardson_vec(
            |t| {
                let mut kk = k0.clone();
                kk[j] += t;
                grad_at(&kk)
            },
            h,
        );
        let exact = hr.column(j).into_owned();
        worst = worst.merge(compare(
            &format!("∇²V column {j}"),
            &DMatrix::from_column_slice(9, 1, exact.as_slice()),
            &DMatrix::from_column_slice(9, 1, fd.as_slice()),
            FD_RTOL,
            3.0 * delta / h,
        ));
    }
    println!(
        "reduced Hessian vs Richardson differences of the Danskin gradient: worst entry {worst} (row index; largest final inner residual {:.1e})",
        last_residual.get()
    );
    assert!(worst.ratio <= 1.0, "{worst}\n{hr}");
}

#[test]
fn the_model_is_the_same_on_any_number_of_threads() {
    // The stages are evaluated in parallel chunks; the result must not depend on how many.
    for method in [Method::Ab4, Method::Sampled, Method::SampledDelay] {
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

/// The two sweeps' factored feedback, per stage, equal to the bit: `Xᵢ`, `sᵢ` and `Lᵢ`.
fn assert_same_feedback(a: &Riccati, b: &Riccati, what: &str) {
    let stages = |r: &Riccati| {
        let matrices = r.scaled_feedback.iter().chain(&r.factor);
        let values: Vec<u64> = matrices.flat_map(|m| bits(m.iter())).collect();
        (
            values,
            r.scaled_feedforward
                .iter()
                .map(|v| bits(v.iter()))
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(stages(a), stages(b), "{what}: X, L and s");
}

/// Every entry as bits (so that `-0.0` and `0.0` differ and NaN equals itself).
fn bits<'a>(values: impl IntoIterator<Item = &'a f64>) -> Vec<u64> {
    values.into_iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_sweep_behind_the_build_equals_build_then_backward() {
    // The Riccati sweep runs behind the model build, stage by stage as the workers finish them:
    // model and sweep must equal `build_on` then `backward` to the bit, on any number of threads,
    // and a failing certificate must fail at the same stage. μ = 10·μ*(K0) is concave at these faults;
    // a tiny μ is not.
    for method in [Method::Ab4, Method::Sampled, Method::SampledDelay] {
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        let mut c = config(Startup::Rk4, 301, 0.301);
        c.integrator.method = method;
        let (k, mu_star) = gains_and_mu_star(&c);
        for mu in [10.0 * mu_star, 1e-9] {
            let s = solver(&c, mu);
            let phi = random_faults(&s.game, &mut rng, 0.01);
            let roll = s.game.rollout(&k, &phi).unwrap();
            for engine in [&s.inner_engine, &s.outer_engine] {
                let model = build_on(&s.game, engine, &k, &phi, &roll.states, 1);
                let expected = backward(&model, 0.0);
                for threads in [1, 2, 3, 7] {
                    let what = format!("{method}, μ = {mu}, {threads} threads");
                    let (m, r) =
                        build_with_backward_on(&s.game, engine, &k, &phi, &roll.states, threads);
                    for (a, b) in m.stages.iter().zip(&model.stages) {
                        assert_eq!(bits(a.yy.iter()), bits(b.yy.iter()), "{what}");
                        assert_eq!(bits(a.lyy.iter()), bits(b.lyy.iter()), "{what}");
                        assert_eq!(bits(a.ly.iter()), bits(b.ly.iter()), "{what}");
                    }
                    assert_eq!(m.stages.len(), model.stages.len(), "{what}");
                    assert_eq!(bits(m.lambda0.iter()), bits(model.lambda0.iter()), "{what}");
                    match (&r, &expected) {
                        (Ok(a), Ok(b)) => {
                            assert_eq!(bits(a.p0.iter()), bits(b.p0.iter()), "{what}: P₀");
                            assert_eq!(bits(a.p0_vec.iter()), bits(b.p0_vec.iter()), "{what}");
                            assert_eq!(a.min_pivot.to_bits(), b.min_pivot.to_bits(), "{what}");
                            assert_same_feedback(a, b, &what);
                        }
                        (Err(a), Err(b)) => assert_eq!(a, b, "{what}"),
                        _ => panic!("{what}: the sweeps disagree on the certificate"),
                    }
                    // The build that may stop at a failing certificate: the same failure, or
                    // the same build.
                    let at = BuildPoint {
                        game: &s.game,
                        engine,
                        k: &k,
                        phi: &phi,
                        states: &roll.states,
                    };
                    let whole = at.with_backward(threads, None, false);
                    match (at.with_backward_or_stop(threads, None, false), &expected) {
                        (Ok(built), Ok(_)) => {
                            assert_same_build(&built, &whole, &format!("{what}, may stop"))
                        }
                        (Err(a), Err(b)) => assert_eq!(&a, b, "{what}, may stop"),
                        _ => panic!("{what}: the stopping build disagrees on the certificate"),
                    }
                }
                // Both outcomes are exercised.
                assert_eq!(expected.is_ok(), mu > 1.0, "{method}, μ = {mu}");
            }
        }
    }
}

/// Model and sweep of two builds equal to the bit.
fn assert_same_build(a: &Built<3>, b: &Built<3>, what: &str) {
    assert_eq!(a.model.stages.len(), b.model.stages.len(), "{what}");
    for (x, y) in a.model.stages.iter().zip(&b.model.stages) {
        assert_eq!(bits(x.yy.iter()), bits(y.yy.iter()), "{what}: Y_y");
        assert_eq!(bits(x.lyy.iter()), bits(y.lyy.iter()), "{what}: L");
        assert_eq!(bits(x.ly.iter()), bits(y.ly.iter()), "{what}: ∇ℓ");
    }
    assert_eq!(
        bits(a.model.lambda0.iter()),
        bits(b.model.lambda0.iter()),
        "{what}"
    );
    for (x, y) in a.model.grad_phi.iter().zip(&b.model.grad_phi) {
        assert_eq!(bits(x.iter()), bits(y.iter()), "{what}: ∂J/∂φ");
    }
    match (&a.riccati, &b.riccati) {
        (Ok(x), Ok(y)) => {
            assert_eq!(bits(x.p0.iter()), bits(y.p0.iter()), "{what}: P₀");
            assert_eq!(bits(x.p0_vec.iter()), bits(y.p0_vec.iter()), "{what}: p₀");
            assert_eq!(x.min_pivot.to_bits(), y.min_pivot.to_bits(), "{what}");
        }
        (Err(x), Err(y)) => assert_eq!(x, y, "{what}"),
        _ => panic!("{what}: the sweeps disagree on the certificate"),
    }
}

#[test]
fn the_outer_build_reusing_the_inner_builds_evaluations_equals_a_fresh_one() {
    // The outer Newton step builds over (x, k, φ) at the point of the inner solve's last build
    // and takes the sampled and one-sample-delay stages' RK4 evaluations from it: model and sweep
    // must equal a fresh outer build to the bit, every such stage must have reused its
    // evaluations and their second derivatives, and a cache from another point must be ignored
    // (nothing reused, the same result). Closed-form robot (dual numbers through the loop) and
    // the same robot from examples/cylindrical.urdf (the robot's own dynamics derivatives).
    for (urdf, method, c) in games_on_both_engines(&EVERY_METHOD) {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let (k, mu_star) = gains_and_mu_star(&c);
        let s = solver(&c, 10.0 * mu_star);
        let phi = random_faults(&s.game, &mut rng, 0.01);
        let other = random_faults(&s.game, &mut rng, 0.01);
        let roll = s.game.rollout(&k, &phi).unwrap();
        let other_roll = s.game.rollout(&k, &other).unwrap();
        let held = (0..s.game.steps())
            .filter(|&i| {
                matches!(
                    s.game.kind(i),
                    StageKind::Rk4 {
                        hold: Hold::Sampled | Hold::Delayed { .. }
                    }
                )
            })
            .count();
        assert_eq!(
            held > 0,
            matches!(method, Method::Sampled | Method::SampledDelay),
            "{method}"
        );
        for threads in [1, 2, 3] {
            let what = format!("{method}, URDF {urdf}, {threads} threads");
            let at = |engine, phi, states| BuildPoint {
                game: &s.game,
                engine,
                k: &k,
                phi,
                states,
            };
            let inner = at(&s.inner_engine, &phi, &roll.states).with_backward(threads, None, true);
            let nodes = inner.nodes.expect("kept");
            assert_eq!(nodes.stages_kept(), held, "{what}");
            let fresh = at(&s.outer_engine, &phi, &roll.states).with_backward(threads, None, false);
            let reusing =
                at(&s.outer_engine, &phi, &roll.states).with_backward(threads, Some(nodes), false);
            assert_same_build(&reusing, &fresh, &what);
            assert_eq!(
                reusing.reused.evaluations, held,
                "{what}: evaluations reused"
            );
            assert_eq!(
                reusing.reused.second_derivatives, held,
                "{what}: second derivatives reused"
            );
            assert!(
                fresh.nodes.is_none() && fresh.reused.evaluations == 0,
                "{what}"
            );
            // A cache from another point: ignored.
            let stale = at(&s.inner_engine, &other, &other_roll.states)
                .with_backward(threads, None, true)
                .nodes;
            let ignoring =
                at(&s.outer_engine, &phi, &roll.states).with_backward(threads, stale, false);
            assert_same_build(&ignoring, &fresh, &format!("{what}, stale cache"));
            assert_eq!(
                ignoring.reused,
                Default::default(),
                "{what}: stale cache reused"
            );
        }
    }
}

/// The robot of [`config`], or the same robot from examples/cylindrical.urdf (its own dynamics
/// derivatives instead of dual numbers through the loop).
fn config_on(urdf: bool, steps: usize, tf: f64) -> Config {
    let mut c = config(Startup::Rk4, steps, tf);
    if urdf {
        c.robot.model = RobotModel::Urdf;
        c.robot.urdf = Some(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cylindrical.urdf"),
        );
        c.resolve(None).expect("cylindrical.urdf loads");
    }
    c
}

/// The four stage kinds' games: sampled, one-sample-delay, RK4, AB4.
const EVERY_METHOD: [Method; 4] = [
    Method::Sampled,
    Method::SampledDelay,
    Method::Rk4,
    Method::Ab4,
];

/// Every game of `methods` on both robot engines ([`config_on`], N = 41): `(urdf, method, config)`.
fn games_on_both_engines(methods: &[Method]) -> Vec<(bool, Method, Config)> {
    let mut games = Vec::new();
    for urdf in [false, true] {
        let mut c = config_on(urdf, 41, 0.041);
        for &method in methods {
            c.integrator.method = method;
            games.push((urdf, method, c.clone()));
        }
    }
    games
}

#[test]
fn the_outer_build_cut_to_the_inner_layout_equals_the_inner_build() {
    // The inner solve makes its last build over (x, k, φ) when the outer step is expected to
    // follow, and takes the model over (x, φ) as that build's cut: the cut and the Riccati sweep on
    // it must equal the inner build and its streamed sweep to the bit, for every stage kind and
    // both robot engines, where the certificate holds (μ = 10·μ*(K0)) and where it fails (tiny μ:
    // at the same stage).
    for (urdf, method, c) in games_on_both_engines(&EVERY_METHOD) {
        let mut rng = ChaCha8Rng::seed_from_u64(37);
        let (k, mu_star) = gains_and_mu_star(&c);
        for mu in [10.0 * mu_star, 1e-9] {
            let s = solver(&c, mu);
            let phi = random_faults(&s.game, &mut rng, 0.01);
            let roll = s.game.rollout(&k, &phi).unwrap();
            for threads in [1, 2, 3] {
                let what = format!("{method}, URDF {urdf}, μ = {mu:.3e}, {threads} threads");
                let at = |engine| BuildPoint {
                    game: &s.game,
                    engine,
                    k: &k,
                    phi: &phi,
                    states: &roll.states,
                };
                let inner = at(&s.inner_engine).with_backward(threads, None, false);
                let outer = at(&s.outer_engine).with_backward(threads, None, false);
                let model = outer.model.without_gains(s.inner_engine.layout());
                assert_eq!(
                    bits(model.terminal_hess.iter().chain(&model.terminal_grad)),
                    bits(
                        inner
                            .model
                            .terminal_hess
                            .iter()
                            .chain(&inner.model.terminal_grad)
                    ),
                    "{what}: terminal cost"
                );
                // The cut then its sweep, and both sweeps streamed behind the build.
                let streamed =
                    at(&s.outer_engine).with_backward_and_cut(threads, s.inner_engine.layout());
                assert_same_build(&streamed.built, &outer, &format!("{what}: streamed"));
                let cuts = [
                    (
                        "cut",
                        Built {
                            riccati: backward(&model, 0.0),
                            model,
                            nodes: None,
                            reused: Default::default(),
                        },
                    ),
                    (
                        "streamed cut",
                        Built {
                            model: streamed.cut,
                            riccati: streamed.cut_riccati,
                            nodes: None,
                            reused: Default::default(),
                        },
                    ),
                ];
                for (which, cut) in &cuts {
                    let what = format!("{what}: {which}");
                    assert_eq!(cut.model.layout, inner.model.layout, "{what}");
                    assert_same_build(cut, &inner, &what);
                    if let (Ok(a), Ok(b)) = (&cut.riccati, &inner.riccati) {
                        assert_same_feedback(a, b, &what);
                    }
                }
                assert_eq!(inner.riccati.is_ok(), mu > 1.0, "{what}: both outcomes");
            }
        }
    }
}

/// Two inner solutions equal to the bit: iterations, residuals, V_μ, φ*, model and certificate.
fn assert_same_solution(
    a: &faultpid::synthesis::inner::InnerSolution<3>,
    b: &faultpid::synthesis::inner::InnerSolution<3>,
    what: &str,
) {
    assert_eq!(a.iterations, b.iterations, "{what}");
    assert_eq!(bits(&a.residuals), bits(&b.residuals), "{what}");
    assert_eq!(a.value().to_bits(), b.value().to_bits(), "{what}: V_μ");
    for (x, y) in a.phi.iter().zip(&b.phi) {
        assert_eq!(bits(x.iter()), bits(y.iter()), "{what}: φ*");
    }
    let as_built = |s: &faultpid::synthesis::inner::InnerSolution<3>| Built {
        model: s.model.clone(),
        riccati: Ok(s.riccati.clone()),
        nodes: None,
        reused: Default::default(),
    };
    assert_same_build(&as_built(a), &as_built(b), what);
}

#[test]
fn an_inner_solve_ending_on_an_outer_build_gives_the_same_solution() {
    // With `Ahead` (an outer step expected to follow), the inner solve makes the build it expects
    // to certify φ* over (x, k, φ). Its solution must be the plain solve's to the bit (faults,
    // residuals, iterations, value, model, certificate), and the outer build it hands on must
    // equal a fresh outer build at φ*. The solve from φ = 0 takes several full Newton steps, so
    // the rate is observed and the last build is made for the outer step; when the outer step
    // would not take the maximum (`accepts` false), no outer build is made.
    use faultpid::synthesis::inner::{Ahead, NewtonRate};
    for (urdf, method, c) in
        games_on_both_engines(&[Method::Sampled, Method::SampledDelay, Method::Ab4])
    {
        let (k, mu_star) = gains_and_mu_star(&c);
        let s = solver(&c, 1.5 * mu_star);
        let what = format!("{method}, URDF {urdf}");
        let plain = s.solve_inner(&k, None).expect("certified");
        for accepted in [true, false] {
            let mut rate = NewtonRate::default();
            let accepts = |_: &faultpid::synthesis::Rollout<3>| accepted;
            let ahead = Ahead {
                accepts: &accepts,
                rate: &mut rate,
            };
            let mut sol = s
                .solve_inner_ahead(&k, None, None, Some(ahead))
                .expect("certified");
            let what = format!("{what}, outer step accepts: {accepted}");
            assert_same_solution(&sol, &plain, &what);
            let outer = sol.outer_build.take();
            assert_eq!(outer.is_some(), accepted, "{what}: an outer build");
            if let Some(outer) = outer {
                assert!(plain.iterations >= 2, "{what}: the rate was observed");
                let (model, riccati) = *outer;
                let fresh = BuildPoint {
                    game: &s.game,
                    engine: &s.outer_engine,
                    k: &k,
                    phi: &sol.phi,
                    states: &sol.rollout.states,
                }
                .with_backward(2, None, false);
                let handed = Built {
                    model,
                    riccati,
                    nodes: None,
                    reused: Default::default(),
                };
                assert_same_build(&handed, &fresh, &format!("{what}: outer build"));
            }
        }
    }
}

#[test]
fn a_model_moved_to_another_mu_equals_a_build_there() {
    // μ enters a build only as −2τμ on L_yy's φφ diagonal, −2τμφ in ∇ℓ and through ∇ℓ in ∂J/∂φ,
    // each the entry's last operation: a model built at μ₁ and moved to μ₂ (`Model::at_mu`)
    // must equal a build at μ₂ at the same point, and so must its backward pass (concave at
    // 3·μ*(K0), not at a tiny μ: the same failing stage), for every stage kind, both robot
    // engines, both layouts, and the cut of the outer layout's model. The moved model records the
    // point it was built at: the same gains and faults, not a one-ulp change of either.
    for (urdf, method, c) in games_on_both_engines(&EVERY_METHOD) {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        let (k, mu_star) = gains_and_mu_star(&c);
        let built_at = solver(&c, 10.0 * mu_star);
        let phi = random_faults(&built_at.game, &mut rng, 0.01);
        let roll = built_at.game.rollout(&k, &phi).unwrap();
        let at = |s: &Solver<Robot<3>, 3>, outer: bool| {
            let engine = if outer {
                &s.outer_engine
            } else {
                &s.inner_engine
            };
            BuildPoint {
                game: &s.game,
                engine,
                k: &k,
                phi: &phi,
                states: &roll.states,
            }
            .with_backward(2, None, false)
        };
        let (inner1, outer1) = (at(&built_at, false), at(&built_at, true));
        for mu in [3.0 * mu_star, 1e-9] {
            let s = solver(&c, mu);
            let what = format!("{method}, URDF {urdf}, μ = {mu:.3e}");
            let moved = |model: &faultpid::synthesis::model::Model| {
                let m = model.at_mu(mu);
                Built {
                    riccati: backward(&m, 0.0),
                    model: m,
                    nodes: None,
                    reused: Default::default(),
                }
            };
            let inner2 = at(&s, false);
            assert_same_build(&moved(&inner1.model), &inner2, &format!("{what}, inner"));
            assert_same_build(
                &moved(&outer1.model),
                &at(&s, true),
                &format!("{what}, outer"),
            );
            let cut = outer1.model.without_gains(s.inner_engine.layout());
            assert_same_build(&moved(&cut), &inner2, &format!("{what}, cut"));
            assert_eq!(inner2.riccati.is_ok(), mu > 1.0, "{what}: both outcomes");
        }
        let terms = &inner1.model.mu_terms;
        assert!(terms.built_at(&k, &phi));
        let mut other = phi.clone();
        other[7][(1, 2)] = f64::from_bits(other[7][(1, 2)].to_bits() + 1);
        assert!(!terms.built_at(&k, &other), "one ulp of one fault");
        let mut gains = k;
        gains.kd[1] *= 1.0 + f64::EPSILON;
        assert!(!terms.built_at(&gains, &phi), "one ulp of one gain");
    }
}

#[test]
fn an_inner_solve_from_a_model_at_another_mu_gives_the_same_solution() {
    // The bisection's next test starts where the last feasible one ended, whose solution holds
    // the model at that point: the inner solve at the new μ takes it (moved to the new μ) instead
    // of its first build. Its solution must be the plain warm-started solve's to the bit, the
    // ledger must count the model as reused and one build fewer; a model of another point is
    // ignored (built afresh, the same solution).
    for (urdf, method, c) in
        games_on_both_engines(&[Method::Sampled, Method::SampledDelay, Method::Ab4])
    {
        let (k, mu_star) = gains_and_mu_star(&c);
        let before = solver(&c, 2.0 * mu_star)
            .solve_inner(&k, None)
            .expect("certified");
        let s = solver(&c, 1.5 * mu_star);
        let plain = s.solve_inner(&k, Some(&before.phi)).expect("certified");
        let plain_builds = s.builds.count();
        let elsewhere = solver(&c, 2.0 * mu_star);
        let zero = elsewhere.game.zero_faults();
        let roll = elsewhere.game.rollout(&k, &zero).unwrap();
        let other_point = build(
            &elsewhere.game,
            &elsewhere.inner_engine,
            &k,
            &zero,
            &roll.states,
        );
        for (start, taken) in [(&before.model, true), (&other_point, false)] {
            let s = solver(&c, 1.5 * mu_star);
            let what = format!("{method}, URDF {urdf}, model taken: {taken}");
            let sol = s
                .solve_inner_ahead(&k, Some(&before.phi), Some(start), None)
                .expect("certified");
            assert_same_solution(&sol, &plain, &what);
            let builds = s.builds.count();
            assert_eq!(builds.reused, usize::from(taken), "{what}");
            assert_eq!(
                builds.inner + usize::from(taken),
                plain_builds.inner,
                "{what}: one build fewer"
            );
        }
        assert!(
            plain.iterations >= 1,
            "{method}: the solve moved from its start"
        );
    }
}

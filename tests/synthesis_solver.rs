//! The solvers: quadratic convergence of the inner Newton, the certificate against μ*(k), a linear
//! plant whose discrete game Riccati recursion gives μ* exactly, the (cF, c²μ) invariance, the
//! saddle property of a synthesised point, and the identity of the solver's J with the simulation's.
//! Short horizons (N = 200–500) where the point does not need N = 2000.

use faultpid::config::Config;
use faultpid::controller::Gains;
use faultpid::faults::{Channel, FaultChannels, FaultProcess, FaultSpec, FaultTable, FaultVector};
use faultpid::integrators::{Grid, Method, Startup};
use faultpid::robot::{JointKind, Manipulator, Robot};
use faultpid::scalar::Real;
use faultpid::synthesis::bisection::BisectionOutcome;
use faultpid::synthesis::inner::NotCertified;
use faultpid::synthesis::outer::Stop;
use faultpid::synthesis::report::solver;
use faultpid::synthesis::{Game, Settings, Solver};
use nalgebra::{DMatrix, SMatrix, SVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The engineering case on a short horizon.
fn short_engineering(steps: usize, tf: f64) -> Config {
    let mut c = Config::engineering();
    c.horizon.steps = steps;
    c.horizon.tf = tf;
    c
}

/// The engineering case at N = 300 over 0.3 s with `method`, its solver at `factor`·μ*(K0), K0
/// and μ*(K0).
fn short_game_at(method: Method, factor: f64) -> (Config, Solver<Robot<3>, 3>, Gains<f64, 3>, f64) {
    let mut c = short_engineering(300, 0.3);
    c.integrator.method = method;
    let base = solver::<3>(&c, 0.0);
    let k = c.gains::<3>();
    let (mu_star, _) = base.mu_star(&k).unwrap();
    let s = base.at_mu(factor * mu_star);
    (c, s, k, mu_star)
}

/// The order estimate of each Newton step in the asymptotic range, against a fixed scale `scale`:
/// `log(r_(j+1)/R) / log(r_j/R)`, which is exactly 2 when `r_(j+1) = r_j²/R`. A step counts
/// when `r_j < 5e-2·R` (asymptotic) and `r_(j+1) > 1e-13·R` (above the rounding floor, which is
/// ≈1e-12 absolute here, ≈3e-15·R). Returns `(j, order)`.
fn newton_orders(r: &[f64], scale: f64) -> Vec<(usize, f64)> {
    r.windows(2)
        .enumerate()
        .filter_map(|(j, w)| {
            let (a, b) = (w[0] / scale, w[1] / scale);
            (a < 5e-2 && b > 1e-13).then(|| (j, b.ln() / a.ln()))
        })
        .collect()
}

/// Quadratic convergence of the inner Newton (exact Hessian via the Riccati step), for every
/// discretisation, over at least two consecutive steps.
///
/// Each method at a μ where the inner problem is certified (for RK4 and `sampled` the nonlinear
/// problem is still unbounded at 1.05 μ*(K0): their certified threshold sits higher). The order
/// of a step is `log(r_(j+1)/R) / log(r_j/R)` with the fixed scale `R = ‖∇_φ J(K0, 0)‖` (the cold
/// run's first residual): 2 for `r_(j+1) = r_j²/R`, and (j+1)/j ≤ 1.5 from the second step on
/// for linear convergence `r_j = R·ρ^j`, so requiring ≥ 1.8 on two consecutive steps rejects linear and
/// (clearly) sub-quadratic rates; 1.8 rather than 2 allows the asymptotic constant to differ from
/// 1/R by a factor ~e^(0.2·|log(r_j/R)|).
///
/// From the cold start φ = 0 the first step lands at ≈1e-4·R (J is nearly quadratic in φ far
/// out) and the next reaches the ≈1e-12 rounding floor, so a cold run shows only ONE asymptotic
/// step (printed and checked, but not enough). A start further away shows more: φ* + 10·d with d
/// a fixed random path (entries uniform in ±1, seed 1). Its first residual is 10–40× R; the run
/// then passes ≥ 2 consecutive steps in the asymptotic range above the floor (measured orders
/// ≈2.2 for AB4, ≈2.2–2.8 for RK4 and `sampled`). R stays the cold scale so that the estimate
/// does not depend on where a run starts. eps_newton = 1e-10 so the run goes down to the floor.
#[test]
fn inner_newton_converges_quadratically() {
    for (method, factor) in [
        (Method::Ab4, 1.05),
        (Method::Rk4, 1.2),
        (Method::Sampled, 1.2),
        (Method::SampledDelay, 1.2),
    ] {
        let mut c = short_engineering(500, 0.5);
        c.integrator.method = method;
        let base = solver::<3>(&c, 0.0);
        let k = c.gains::<3>();
        let (mu_star, _) = base.mu_star(&k).unwrap();
        let mut s = base.at_mu(factor * mu_star);
        s.settings.eps_newton = 1e-10;
        let cold = s.solve_inner(&k, None).expect("certified");
        let scale = cold.residuals[0];
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let d: Vec<f64> = (0..s.game.faults_per_stage() * s.game.steps())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let d = s.game.unflatten(&d);
        let start: Vec<FaultVector<f64, 3>> =
            cold.phi.iter().zip(&d).map(|(p, q)| p + q * 10.0).collect();
        let far = s
            .solve_inner(&k, Some(&start))
            .expect("certified from the far start");
        println!(
            "{method}: μ = {factor} μ*(K0) = {:.4}, R = {scale:.4e}",
            factor * mu_star
        );
        for (name, r) in [("cold", &cold.residuals), ("far", &far.residuals)] {
            let orders = newton_orders(r, scale);
            let quad: Vec<String> = r
                .windows(2)
                .map(|w| format!("{:.2e}", w[1] / (w[0] * w[0])))
                .collect();
            println!("{method} {name}: residuals {r:?}");
            println!("{method} {name}: r_(j+1)/r_j² = {quad:?}");
            println!("{method} {name}: orders (step, log ratio) {orders:.3?}");
            for &(j, order) in &orders {
                assert!(order >= 1.8, "{method} {name}: step {j} has order {order}");
            }
            if name == "far" {
                // The warm start was kept (a rejected one restarts from φ = 0 and repeats the cold run).
                assert!(
                    r[0] > 5.0 * scale,
                    "{method}: the far start was not used: {r:?}"
                );
                let consecutive = orders.windows(2).any(|w| w[1].0 == w[0].0 + 1);
                assert!(
                    consecutive,
                    "{method}: fewer than two consecutive asymptotic steps: {orders:?}"
                );
            } else {
                assert!(
                    !orders.is_empty(),
                    "{method}: no step in the asymptotic range"
                );
            }
        }
        assert!(
            (far.value() - cold.value()).abs() <= 1e-9 * cold.value().abs(),
            "{method}: both starts reach the same maximum"
        );
    }
}

/// The outer line search rejects a trial whose warm start already lies above the Armijo bound
/// without solving its inner problem, on `V_μ(k) ≥ J_μ(k, φ)` for every φ. Its inner ascent
/// bears that out: from warm starts near and far from φ* (φ* + σ·d, d a fixed random path), with
/// the gains moved off the point φ* was solved at, every certified maximum is at least the start's
/// J, to within the ascent's rounding slack (1e-13 relative a step; 1e-12 allowed here).
#[test]
fn an_inner_maximum_is_never_below_its_warm_start() {
    for method in [Method::Ab4, Method::Sampled] {
        let (_, s, k, _) = short_game_at(method, 2.0);
        let cold = s.solve_inner(&k, None).expect("certified at 2 μ*(K0)");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let d: Vec<f64> = (0..s.game.faults_per_stage() * s.game.steps())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let d = s.game.unflatten(&d);
        let mut flat = k.to_flat();
        for g in flat.iter_mut() {
            *g *= 1.05;
        }
        let moved = Gains::from_flat(&flat);
        let mut checked = 0;
        for sigma in [0.01, 0.1, 1.0, 3.0] {
            let start: Vec<FaultVector<f64, 3>> = cold
                .phi
                .iter()
                .zip(&d)
                .map(|(p, q)| p + q * sigma)
                .collect();
            let j_start = s.game.rollout(&moved, &start).expect("bounded").cost.total;
            let Ok(from) = s.solve_inner(&moved, Some(&start)) else {
                continue;
            };
            println!(
                "{method}: σ = {sigma}: J(start) = {j_start:.9}, maximum {:.9}",
                from.value()
            );
            assert!(
                from.value() >= j_start - 1e-12 * j_start.abs(),
                "{method}: σ = {sigma}: the maximum {} is below its start {j_start}",
                from.value()
            );
            checked += 1;
        }
        assert!(
            checked >= 3,
            "{method}: only {checked} starts were certified"
        );
    }
}

/// `φ` held over each step as a fault table (two rows per step: a step at every grid time), so
/// the adaptive reference integrates the continuous loop under exactly that zero-order hold.
fn zero_order_hold(grid: Grid, phi: &[FaultVector<f64, 3>]) -> FaultTable {
    let channels: Vec<Channel> = Channel::all(3).collect();
    let mut times = Vec::new();
    let mut values = vec![Vec::new(); channels.len()];
    for (i, p) in phi.iter().enumerate() {
        times.extend([grid.time(i), grid.time(i + 1)]);
        for (c, ch) in channels.iter().enumerate() {
            let v = p[(ch.joint, ch.group.column())];
            values[c].extend([v, v]);
        }
    }
    FaultTable::new(times, channels, values).expect("a valid table")
}

#[test]
fn the_rk4_worst_case_is_felt_by_the_continuous_loop_and_the_ab4_one_is_partly_an_artifact() {
    // For each discretisation: φ* at 1.5 μ*(K0), then the continuous loop (adaptive reference)
    // under φ* held over each step — what a plant FMU under co-simulation feels. The fault's
    // effect ΔJ = J(φ*) − J(0) must agree for RK4; for AB4 it does not (AB4 weighs a fault that
    // alternates from step to step by up to 160/24 instead of 1), which is why the engineering
    // case uses RK4.
    let dir = tempfile::tempdir().unwrap();
    let mut mismatch = Vec::new();
    for method in [Method::Ab4, Method::Rk4] {
        let (c, s, k, mu_star) = short_game_at(method, 1.5);
        let sol = s.solve_inner(&k, None).expect("certified at 1.5 μ*");
        let zero = s.game.rollout(&k, &s.game.zero_faults()).unwrap();
        let discrete = sol.rollout.cost.total - zero.cost.total;

        let path = dir.path().join(format!("{method}.csv"));
        let mut file = std::fs::File::create(&path).unwrap();
        zero_order_hold(c.case::<3>().grid, &sol.phi)
            .write_csv(&mut file)
            .unwrap();
        let mut r = c.clone();
        r.integrator.method = Method::Reference;
        r.objective.mu = s.game.mu();
        r.faults = vec![FaultSpec::Table { path }];
        let case = r.case::<3>();
        let faulty = case
            .simulate(&mut r.fault_process::<3>().unwrap(), |_| {})
            .unwrap();
        let nominal = case.simulate(&mut FaultProcess::none(), |_| {}).unwrap();
        let continuous = case.cost(&faulty).total - case.cost(&nominal).total;
        let relative = (discrete - continuous).abs() / continuous.abs();
        println!(
            "{method}: μ*(K0) = {mu_star:.3}; ΔJ discrete {discrete:.6}, continuous {continuous:.6} (relative gap {relative:.2e})"
        );
        mismatch.push(relative);
    }
    assert!(
        mismatch[1] <= 1e-3,
        "RK4's worst case must be the continuous loop's: {mismatch:?}"
    );
    assert!(
        mismatch[0] >= 0.1,
        "AB4's gap is the measured artifact: {mismatch:?}"
    );
}

#[test]
fn certificate_fails_below_mu_star_and_holds_above_and_the_certified_threshold_is_measured() {
    let c = short_engineering(400, 0.4);
    let base = solver::<3>(&c, 0.0);
    let k = c.gains::<3>();
    let (mu_star, lz) = base.mu_star(&k).unwrap();
    println!(
        "μ*(K0) = {mu_star:.6} (Lanczos, {} iterations, residual {:.1e})",
        lz.iterations, lz.residual
    );
    for f in [0.5, 0.9, 0.99] {
        let out = base.at_mu(f * mu_star).solve_inner(&k, None);
        assert!(
            matches!(out, Err(NotCertified::NotConcaveAtZero { .. })),
            "μ = {f}·μ*: expected not concave, got {:?}",
            out.map(|s| s.value())
        );
    }
    for f in [1.5, 3.0, 10.0] {
        let out = base.at_mu(f * mu_star).solve_inner(&k, None);
        assert!(
            out.is_ok(),
            "μ = {f}·μ*: expected certified, got {:?}",
            out.err()
        );
    }
    // Where the certified threshold sits: bisection on the inner certificate alone.
    let (mut lo, mut hi) = (0.99 * mu_star, 1.5 * mu_star);
    while (hi - lo) / hi > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if base.at_mu(mid).solve_inner(&k, None).is_ok() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    println!(
        "certified threshold of K0: {hi:.6} = {:.6}·μ*(K0) (the inner problem is nonlinear: it may lie above μ*)",
        hi / mu_star
    );
    assert!(
        hi >= mu_star * (1.0 - 1e-6),
        "certified below μ*: {hi} < {mu_star}"
    );
}

/// A linear plant: constant inertia, no Coriolis or gravity terms.
#[derive(Debug, Clone, Copy)]
struct LinearPlant {
    m: [f64; 3],
}

impl Manipulator<3> for LinearPlant {
    fn joint_kinds(&self) -> [JointKind; 3] {
        [JointKind::Prismatic; 3]
    }
    fn inertia<D: Real>(&self, _q: &SVector<D, 3>) -> SMatrix<D, 3, 3> {
        SMatrix::<D, 3, 3>::from_fn(|i, j| {
            if i == j {
                D::from(self.m[i])
            } else {
                D::zero()
            }
        })
    }
    fn coriolis_matrix<D: Real>(
        &self,
        _q: &SVector<D, 3>,
        _qd: &SVector<D, 3>,
    ) -> SMatrix<D, 3, 3> {
        SMatrix::zeros()
    }
    fn gravity<D: Real>(&self, _q: &SVector<D, 3>) -> SVector<D, 3> {
        SVector::zeros()
    }
}

/// The LQ game built independently: f(x, φ) = A x + B φ and v = Kx x + Kφ φ read off the loop
/// (exact: it is linear), the AB stage maps written out densely, and the discrete game Riccati
/// recursion `Q_φφ(i) = τ(2R_φ − 2μI) + B̂ᵢᵀ Z_{i+1} B̂ᵢ ≺ 0` for all i.
fn game_riccati_concave(game: &Game<LinearPlant, 3>, k: &Gains<f64, 3>, mu: f64) -> bool {
    let n = 9;
    let m = game.faults_per_stage();
    let cl = &game.closed_loop;
    let tau = game.tau();
    let zero_x = SMatrix::<f64, 3, 3>::zeros();
    let zero_p = FaultVector::<f64, 3>::zeros();
    let (f0, _) = cl.rhs_and_effort(&zero_x, k, &zero_p);
    assert!(f0.amax() == 0.0, "the loop is linear and homogeneous");
    let mut a = DMatrix::zeros(n, n);
    let mut cx = DMatrix::zeros(3, n);
    for j in 0..n {
        let mut x = zero_x;
        x.as_mut_slice()[j] = 1.0;
        let (f, v) = cl.rhs_and_effort(&x, k, &zero_p);
        a.set_column(j, &nalgebra::DVector::from_column_slice(f.as_slice()));
        cx.set_column(j, &nalgebra::DVector::from_column_slice(v.as_slice()));
    }
    let mut b = DMatrix::zeros(n, m);
    let mut cp = DMatrix::zeros(3, m);
    for (slot, &j) in game.active_faults.iter().enumerate() {
        let mut p = zero_p;
        p.as_mut_slice()[j] = 1.0;
        let (f, v) = cl.rhs_and_effort(&zero_x, k, &p);
        b.set_column(slot, &nalgebra::DVector::from_column_slice(f.as_slice()));
        cp.set_column(slot, &nalgebra::DVector::from_column_slice(v.as_slice()));
    }
    let w = &game.weights;
    let r = DMatrix::from_fn(3, 3, |i, j| w.r[(i, j)]);
    let mut qx = DMatrix::zeros(n, n);
    for i in 0..3 {
        for j in 0..3 {
            qx[(i, j)] = w.q[(i, j)];
        }
    }
    // Stage cost τ[xᵀ(Qx + CxᵀRCx)x + 2xᵀCxᵀRCφ φ + φᵀ(CφᵀRCφ − μI)φ].
    let lxx = (&qx + cx.transpose() * &r * &cx) * (2.0 * tau);
    let lxp = cx.transpose() * &r * &cp * (2.0 * tau);
    let lpp = (cp.transpose() * &r * &cp - DMatrix::identity(m, m) * mu) * (2.0 * tau);
    // Extended state z = [x; f₋₁; f₋₂; f₋₃] (36), ramp start-up (AB1, AB2, AB3, then AB4).
    let nz = 4 * n;
    let mut z = DMatrix::zeros(nz, nz);
    for i in 0..3 {
        for j in 0..3 {
            z[(i, j)] = 2.0 * w.qf[(i, j)];
        }
    }
    for i in (0..game.steps()).rev() {
        let wts = faultpid::integrators::ab4::adams_weights(i, Startup::Ramp).unwrap();
        let mut az = DMatrix::zeros(nz, nz);
        let mut bz = DMatrix::zeros(nz, m);
        let id = DMatrix::<f64>::identity(n, n);
        az.view_mut((0, 0), (n, n))
            .copy_from(&(&id + &a * (tau * wts[0])));
        for h in 0..3 {
            az.view_mut((0, n * (h + 1)), (n, n))
                .copy_from(&(&id * (tau * wts[h + 1])));
        }
        az.view_mut((n, 0), (n, n)).copy_from(&a);
        az.view_mut((2 * n, n), (n, n)).copy_from(&id);
        az.view_mut((3 * n, 2 * n), (n, n)).copy_from(&id);
        bz.view_mut((0, 0), (n, m))
            .copy_from(&(&b * (tau * wts[0])));
        bz.view_mut((n, 0), (n, m)).copy_from(&b);
        let mut lzz = DMatrix::zeros(nz, nz);
        lzz.view_mut((0, 0), (n, n)).copy_from(&lxx);
        let mut lzp = DMatrix::zeros(nz, m);
        lzp.view_mut((0, 0), (n, m)).copy_from(&lxp);
        let qzz = &lzz + az.transpose() * &z * &az;
        let qzp = &lzp + az.transpose() * &z * &bz;
        let qpp = &lpp + bz.transpose() * &z * &bz;
        let neg = -&qpp;
        let Some(ch) = neg.clone().cholesky() else {
            return false;
        };
        z = &qzz + &qzp * ch.solve(&qzp.transpose());
        z = (&z + z.transpose()) * 0.5;
    }
    true
}

fn linear_game(steps: usize, tf: f64) -> (Game<LinearPlant, 3>, Gains<f64, 3>) {
    let mut c = Config::default();
    c.horizon.steps = steps;
    c.horizon.tf = tf;
    c.integrator.startup = Startup::Ramp;
    let mut case = c.case::<3>();
    let plant = LinearPlant { m: [0.7, 3.5, 1.0] };
    let channels = FaultChannels::new(
        SMatrix::identity() * 0.1,
        SMatrix::identity() * 0.05,
        SMatrix::identity(),
    );
    let cl = faultpid::closed_loop::ClosedLoop::new(plant, channels, case.closed_loop.q_ref);
    case.weights.q = SMatrix::from_diagonal(&SVector::from([40.0, 200.0, 500.0]));
    case.weights.qf = SMatrix::from_diagonal(&SVector::from([1.0, 2.0, 3.0]));
    let gains = Gains::new(
        [20.0, 30.0, 10.0].into(),
        [8.0, 15.0, 6.0].into(),
        [5.0, 4.0, 3.0].into(),
    );
    let case = faultpid::simulation::Case {
        closed_loop: cl,
        gains,
        q0: case.q0,
        qdot0: case.qdot0,
        grid: case.grid,
        method: case.method,
        startup: case.startup,
        tolerances: case.tolerances,
        weights: case.weights,
    };
    (Game::from_case(&case, 0.0, true), gains)
}

#[test]
fn linear_quadratic_case_the_bisection_finds_the_game_riccati_threshold() {
    let (game, k) = linear_game(200, 0.4);
    // μ* from the independent dense game Riccati recursion, bisected to 1e-10.
    let (mut lo, mut hi) = (1e-6, 1.0);
    while !game_riccati_concave(&game, &k, hi) {
        hi *= 2.0;
    }
    while (hi - lo) / hi > 1e-10 {
        let mid = 0.5 * (lo + hi);
        if game_riccati_concave(&game, &k, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let mu_riccati = hi;
    // The synthesis with the gains pinned (k_min = k_max = k): the outer problem is trivial and
    // the bisection's μ_min must be the game's threshold.
    let mut settings = Settings::with_gains(9);
    settings.k_min = k.to_flat();
    settings.k_max = k.to_flat();
    settings.eps_bisection = 1e-4;
    let s = Solver::new(game, settings);
    let (mu_lanczos, _) = s.mu_star(&k).unwrap();
    let b = s.bisect(&k, 2.0 * mu_lanczos, |_| {});
    let BisectionOutcome::Attained {
        mu_min, mu_lower, ..
    } = b.outcome
    else {
        panic!("expected an attained bound, got {:?}", b.steps.last());
    };
    println!(
        "LQ case: game Riccati μ* = {mu_riccati:.10}, Lanczos μ*(k) = {mu_lanczos:.10}, bisection [μ_l, μ_u] = [{mu_lower:.10}, {mu_min:.10}] in {} tests",
        b.steps.len()
    );
    assert!(
        (mu_lanczos - mu_riccati).abs() / mu_riccati < 1e-7,
        "Lanczos vs Riccati"
    );
    assert!(
        mu_lower <= mu_riccati * (1.0 + 1e-9) && mu_riccati <= mu_min * (1.0 + 1e-9),
        "bracket holds μ*"
    );
    assert!((mu_min - mu_riccati) / mu_riccati <= 1e-4, "within ε_bis");
}

#[test]
fn scaling_the_fault_channels_by_c_and_mu_by_c_squared_changes_nothing() {
    let c0 = short_engineering(300, 0.3);
    let k = c0.gains();
    let base = solver::<3>(&c0, 0.0);
    let (mu_star, _) = base.mu_star(&k).unwrap();
    let mu = 2.0 * mu_star;
    let cscale = 3.0;
    let mut c1 = c0.clone();
    for m in [
        &mut c1.channels.fp,
        &mut c1.channels.fv,
        &mut c1.channels.fa,
    ] {
        for row in m.iter_mut() {
            for v in row.iter_mut() {
                *v *= cscale;
            }
        }
    }
    let a = solver::<3>(&c0, mu).solve_inner(&k, None).unwrap();
    let b = solver::<3>(&c1, cscale * cscale * mu)
        .solve_inner(&k, None)
        .unwrap();
    let (mb, _) = solver::<3>(&c1, 0.0).mu_star(&k).unwrap();
    let dv = (a.value() - b.value()).abs() / a.value().abs();
    let dphi = a
        .phi
        .iter()
        .zip(&b.phi)
        .map(|(x, y)| (x - y * cscale).amax())
        .fold(0.0, f64::max)
        / a.phi.iter().map(|x| x.amax()).fold(0.0, f64::max);
    let dmu = (mb - cscale * cscale * mu_star).abs() / mb;
    println!("(cF, c²μ), c = {cscale}: ΔV/V = {dv:.1e}, Δφ*/|φ*| = {dphi:.1e}, Δμ*/μ* = {dmu:.1e}");
    assert!(dv < 1e-10 && dphi < 1e-6 && dmu < 1e-7);
}

#[test]
fn synthesised_point_is_a_saddle() {
    let c = short_engineering(300, 0.3);
    let k0 = c.gains::<3>();
    let base = solver::<3>(&c, 0.0);
    let (mu_star, _) = base.mu_star(&k0).unwrap();
    let mu = 4.0 * mu_star;
    let s = base.at_mu(mu);
    let sol = s
        .solve_outer(&k0, None, |_, _, _| {})
        .expect("outer converges");
    assert_eq!(
        sol.stopped_on,
        Stop::ProjectedGradient,
        "an interior saddle"
    );
    let k = sol.gains.to_flat();
    let v_star = sol.inner.value();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut worse_k, mut tried_k) = (0, 0);
    let mut min_gap_k = f64::INFINITY;
    for _ in 0..12 {
        let kp: Vec<f64> = k
            .iter()
            .zip(s.settings.k_min.iter().zip(&s.settings.k_max))
            .map(|(&x, (&lo, &hi))| (x * (rng.random_range(-0.02..0.02f64)).exp()).clamp(lo, hi))
            .collect();
        if let Ok(other) = s.solve_inner(&Gains::from_flat(&kp), Some(&sol.inner.phi)) {
            tried_k += 1;
            let gap = other.value() - v_star;
            min_gap_k = min_gap_k.min(gap);
            if gap >= -1e-9 * v_star.abs() {
                worse_k += 1;
            }
        }
    }
    let (mut lower_phi, mut tried_phi) = (0, 0);
    let mut min_gap_phi = f64::INFINITY;
    let scale = sol
        .inner
        .phi
        .iter()
        .map(|p| p.amax())
        .fold(0.0, f64::max)
        .max(1e-3);
    for _ in 0..12 {
        let dir: Vec<nalgebra::DVector<f64>> = (0..s.game.steps())
            .map(|_| {
                nalgebra::DVector::from_fn(s.game.faults_per_stage(), |_, _| {
                    rng.random_range(-1.0..1.0) * 0.05 * scale
                })
            })
            .collect();
        let phi = s.step_faults(&sol.inner.phi, &dir, 1.0);
        let j = s.game.rollout(&sol.gains, &phi).unwrap().cost.total;
        tried_phi += 1;
        let gap = v_star - j;
        min_gap_phi = min_gap_phi.min(gap);
        if gap >= -1e-9 * v_star.abs() {
            lower_phi += 1;
        }
    }
    println!(
        "saddle at μ = {mu:.3}: V(k*) = {v_star:.6}; {worse_k}/{tried_k} perturbed certified k have V ≥ V(k*) (min gap {min_gap_k:.2e}); \
         {lower_phi}/{tried_phi} perturbed φ have J ≤ J(k*, φ*) (min gap {min_gap_phi:.2e})"
    );
    assert!(tried_k >= 8 && worse_k == tried_k);
    assert_eq!(lower_phi, tried_phi);
}

#[test]
fn the_solver_objective_is_the_simulation_objective() {
    // φ sampled on the grid, written as the fmpy input table the synthesis writes, replayed by
    // `simulate`: J must agree to rounding.
    // For every discretisation.
    for method in [
        Method::Ab4,
        Method::Rk4,
        Method::Sampled,
        Method::SampledDelay,
    ] {
        let mut c = short_engineering(250, 0.25);
        c.integrator.method = method;
        c.objective.mu = 7.0;
        let s = solver::<3>(&c, 7.0);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let flat: Vec<f64> = (0..s.game.faults_per_stage() * s.game.steps())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let phi = s.game.unflatten(&flat);
        let k = c.gains::<3>();
        let j_solver = s.game.rollout(&k, &phi).unwrap().cost.total;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("phi.csv");
        let channels: Vec<_> = faultpid::faults::Channel::all(3).collect();
        let mut times: Vec<f64> = (0..=s.game.steps()).map(|i| s.game.grid.time(i)).collect();
        times.truncate(s.game.steps() + 1);
        let mut held = phi.clone();
        held.push(*phi.last().unwrap());
        let values = channels
            .iter()
            .map(|ch| {
                held.iter()
                    .map(|p| p[(ch.joint, ch.group.column())])
                    .collect()
            })
            .collect();
        let table = faultpid::faults::FaultTable::new(times, channels, values).unwrap();
        table
            .write_csv(std::fs::File::create(&path).unwrap())
            .unwrap();
        c.faults = vec![FaultSpec::Table { path }];
        let case = c.case::<3>();
        let traj = case
            .simulate(&mut c.fault_process::<3>().unwrap(), |_| {})
            .unwrap();
        let j_sim = case.cost(&traj).total;
        println!("{method}: J: solver {j_solver:.12}, simulate replaying the table {j_sim:.12}");
        assert!((j_solver - j_sim).abs() <= 1e-11 * j_sim.abs());
    }
}

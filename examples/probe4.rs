use faultpid::config::Config;
use faultpid::controller::Gains;
use faultpid::synthesis::model::build;
use faultpid::synthesis::outer::OuterFailure;
use faultpid::synthesis::report::solver;
use faultpid::synthesis::riccati::backward;
fn main() {
    let c = Config::engineering();
    let base = solver(&c, 0.0);
    let k = c.gains();
    let (ms, _) = base.mu_star(&k).unwrap();
    let mut s = base.at_mu(2.0 * ms);
    s.settings.eps_newton = 1e-9;
    let last = match s.solve_outer(&k, None, |_, _, _| {}) {
        Ok(sol) => {
            println!("ok");
            sol.gains.to_flat()
        }
        Err(OuterFailure::NotConverged { history, .. }) => history.last().unwrap().gains.clone(),
        Err(e) => panic!("{e}"),
    };
    println!("k = {last:?}");
    let kk = Gains::from_flat(&last);
    let inner = s.solve_inner(&kk, None).unwrap();
    let model = build(
        &s.game,
        &s.outer_engine,
        &kk,
        &inner.phi,
        &inner.rollout.states,
    );
    let ric = backward(&model, 0.0).unwrap();
    let gd = model.grad_k();
    let gp = ric.reduced_gradient(&model.layout);
    let h = ric.reduced_hessian(&model.layout);
    println!(
        "eig H = {:?}",
        h.clone().symmetric_eigen().eigenvalues.as_slice()
    );
    for j in 0..9 {
        let hh = 1e-4 * last[j];
        let v = |d: f64| {
            let mut x = last.clone();
            x[j] += d;
            s.solve_inner(&Gains::from_flat(&x), Some(&inner.phi))
                .unwrap()
                .value()
        };
        let fd = (v(hh) - v(-hh)) / (2.0 * hh);
        println!("j={j} danskin {:.6e} p0 {:.6e} fd {:.6e}", gd[j], gp[j], fd);
    }
}

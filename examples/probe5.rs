use faultpid::config::Config;
use faultpid::synthesis::outer::OuterFailure;
use faultpid::synthesis::report::solver;
fn main() {
    let c = Config::engineering();
    let base = solver(&c, 0.0);
    let k = c.gains();
    let (ms, _) = base.mu_star(&k).unwrap();
    let s = base.at_mu(2.0 * ms);
    match s.solve_outer(&k, None, |_, _, _| {}) {
        Ok(sol) => println!("ok {:?} its {}", sol.gains.to_flat(), sol.history.len()),
        Err(OuterFailure::NotConverged { history, .. }) => {
            let kl = faultpid::controller::Gains::from_flat(&history.last().unwrap().gains);
            println!(
                "mu = {}, mu*(k_last) = {:?}, inner {:?}",
                s.game.mu(),
                s.mu_star(&kl).map(|m| m.0),
                s.solve_inner(&kl, None)
                    .map(|i| (i.value(), i.iterations))
                    .map_err(|e| e.to_string())
            );
            for h in history {
                println!(
                    "V={:.6} pg={:.3e} a={} rej={} act={} k={:?}",
                    h.value,
                    h.projected_gradient,
                    h.alpha,
                    h.rejected_trials,
                    h.active_bounds,
                    h.gains
                        .iter()
                        .map(|x| format!("{x:.3}"))
                        .collect::<Vec<_>>()
                )
            }
        }
        Err(e) => println!("{e}"),
    }
}
#[allow(dead_code)]
fn unused() {}

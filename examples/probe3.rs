use faultpid::config::Config;
use faultpid::controller::Gains;
use faultpid::synthesis::report::solver;
fn main() {
    let c = Config::default();
    let base = solver(&c, 0.0);
    for start in [1e-3, 0.01, 0.1] {
        let k = Gains::from_flat(&[start; 9]);
        println!("corner {start}: mu* = {:?}", base.mu_star(&k).map(|m| m.0));
        for mu in [1.0, 0.5, 0.1, 0.01] {
            let s = base.at_mu(mu);
            let t = std::time::Instant::now();
            match s.solve_outer(&k, None, |_, _, _| {}) {
                Ok(sol) => println!(
                    "  mu {mu}: ok {} its {:.2}s V={:.6} mu*={:.4} k={:?}",
                    sol.history.len(),
                    t.elapsed().as_secs_f64(),
                    sol.inner.value(),
                    s.mu_star(&sol.gains).unwrap().0,
                    sol.gains
                        .to_flat()
                        .iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                ),
                Err(e) => println!("  mu {mu}: FAIL {e} {:.2}s", t.elapsed().as_secs_f64()),
            }
        }
    }
}

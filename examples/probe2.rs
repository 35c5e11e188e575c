use faultpid::config::Config;
use faultpid::synthesis::outer::OuterFailure;
use faultpid::synthesis::report::solver;
fn main() {
    let c = Config::default();
    let mut base = solver(&c, 0.0);
    if let Ok(e) = std::env::var("EPS") {
        base.settings.eps_newton = e.parse().unwrap();
    }
    let mut k = c.gains();
    let mut phi = None;
    let mut mu_ok = 256472.0;
    let mut mu = mu_ok;
    let mut frac: f64 = 0.5;
    while mu > 0.3 {
        let s = base.at_mu(mu);
        let t = std::time::Instant::now();
        match s.solve_outer(&k, phi.as_deref(), |it, v, pg| {
            if std::env::var("V").is_ok() {
                eprintln!("    it {it} V={v:.8} pg={pg:.3e}")
            }
        }) {
            Ok(sol) => {
                let ms = s.mu_star(&sol.gains).unwrap().0;
                println!(
                    "mu {mu:.4}: ok {} its, {:.2}s, V={:.6} mu*={ms:.4} k={:?}",
                    sol.history.len(),
                    t.elapsed().as_secs_f64(),
                    sol.inner.value(),
                    sol.gains
                        .to_flat()
                        .iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                );
                k = sol.gains;
                phi = Some(sol.inner.phi.clone());
                mu_ok = mu;
                frac = (frac * 2.0).min(0.5);
            }
            Err(OuterFailure::StartNotCertified(_)) => {
                frac *= 0.5;
            }
            Err(e) => {
                println!("mu {mu:.4}: FAIL {e} ({:.2}s)", t.elapsed().as_secs_f64());
                if let OuterFailure::NotConverged { history, .. } = &e {
                    for h in history {
                        println!("      {:?}", h);
                    }
                }
                break;
            }
        }
        if frac < 1e-4 {
            println!("stalled at {mu_ok}");
            break;
        }
        mu = mu_ok * (1.0 - frac);
    }
}

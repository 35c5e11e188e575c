use faultpid::config::Config;
use faultpid::synthesis::model::build;
use faultpid::synthesis::riccati::{backward, forward};
use faultpid::synthesis::{Game, Settings, Solver};
use std::time::Instant;
fn main() {
    let c = Config::default();
    let k = c.gains();
    let s0 = Solver::new(
        Game::from_case(&c.case(), 0.0, false),
        Settings::with_gains(9),
    );
    let t = Instant::now();
    let (ms, lz) = s0.mu_star(&k).unwrap();
    println!("mu*(K0) = {ms} ({} its, {:?})", lz.iterations, t.elapsed());
    let s = s0.at_mu(2.0 * ms);
    let phi = s.game.zero_faults();
    let roll = s.game.rollout(&k, &phi).unwrap();
    for _ in 0..3 {
        let t = Instant::now();
        let m = build(&s.game, &s.inner_engine, &k, &phi, &roll.states);
        let t1 = t.elapsed();
        let r = backward(&m, 0.0).unwrap();
        let t2 = t.elapsed();
        let d = forward(&m, &r, None);
        let t3 = t.elapsed();
        let _ = s.game.rollout(&k, &s.step_faults(&phi, &d, 1.0)).unwrap();
        println!(
            "build {:?} backward {:?} forward {:?} total {:?}",
            t1,
            t2 - t1,
            t3 - t2,
            t.elapsed()
        );
        let t = Instant::now();
        let m = build(&s.game, &s.outer_engine, &k, &phi, &roll.states);
        let t1 = t.elapsed();
        let _r = backward(&m, 0.0).unwrap();
        println!("outer build {:?} backward {:?}", t1, t.elapsed() - t1);
    }
    let t = Instant::now();
    let inner = s.solve_inner(&k, None).unwrap();
    println!(
        "inner: {} its residuals {:?} V={} in {:?}",
        inner.iterations,
        inner.residuals,
        inner.value(),
        t.elapsed()
    );
    let t = Instant::now();
    let o = s.solve_outer(&k, None, |it, v, pg| {
        println!("  outer {it} V={v:.6} pg={pg:.3e}")
    });
    match o {
        Ok(o) => println!(
            "outer ok {:?} gains {:?} in {:?}",
            o.history.len(),
            o.gains.to_flat(),
            t.elapsed()
        ),
        Err(e) => println!("outer failed {e} in {:?}", t.elapsed()),
    }
}

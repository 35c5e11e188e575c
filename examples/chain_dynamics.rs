//! Print a URDF chain's dynamics at seeded random states as JSON, for comparisons with other
//! rigid-body libraries (e.g. Pinocchio's `crba`, `nonLinearEffects`, `computeGeneralizedGravity`,
//! `aba`).
//!
//! `cargo run --release --example chain_dynamics -- FILE.urdf [--base L] [--tip L] [--lock J=V]…
//! [--states K] [--seed S]` prints one JSON object: the model's joints and, per state, `q`,
//! `qdot`, `u`, `M` (row-major), `nle = C q' + g`, `g`, `damping = D q'` and
//! `qddot = M⁻¹(u − C q' − g − D q')`.

use faultpid::robot::{ChainModel, ChainRobot, ChainSelection, Manipulator};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

fn states<const N: usize>(model: ChainModel, count: usize, seed: u64) -> serde_json::Value {
    let robot = ChainRobot::<N>::new(Arc::new(model)).expect("dof checked");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for _ in 0..count {
        let q = SVector::<f64, N>::from_fn(|_, _| rng.random_range(-3.0..3.0));
        let qd = SVector::<f64, N>::from_fn(|_, _| rng.random_range(-2.0..2.0));
        let u = SVector::<f64, N>::from_fn(|_, _| rng.random_range(-10.0..10.0));
        let m = robot.inertia(&q);
        let rows: Vec<Vec<f64>> = (0..N)
            .map(|i| (0..N).map(|j| m[(i, j)]).collect())
            .collect();
        let v = |x: SVector<f64, N>| x.iter().copied().collect::<Vec<f64>>();
        out.push(serde_json::json!({
            "q": v(q), "qdot": v(qd), "u": v(u), "M": rows,
            "nle": v(robot.coriolis_force(&q, &qd) + robot.gravity(&q)),
            "g": v(robot.gravity(&q)),
            "damping": v(robot.damping_force(&qd)),
            "qddot": v(robot.forward_dynamics(&q, &qd, &u)),
        }));
    }
    serde_json::json!({ "joints": robot.model().joints(), "states": out })
}

fn main() {
    let mut args = std::env::args().skip(1);
    let file = args
        .next()
        .expect("usage: chain_dynamics FILE.urdf [options]");
    let mut selection = ChainSelection::default();
    let (mut count, mut seed) = (20usize, 0u64);
    while let Some(a) = args.next() {
        let value = args.next().expect("option value");
        match a.as_str() {
            "--base" => selection.base = Some(value),
            "--tip" => selection.tip = Some(value),
            "--lock" => {
                let (j, x) = value.split_once('=').expect("--lock JOINT=VALUE");
                selection
                    .locked
                    .insert(j.to_string(), x.parse().expect("a number"));
            }
            "--states" => count = value.parse().expect("a count"),
            "--seed" => seed = value.parse().expect("a seed"),
            other => panic!("unknown option {other}"),
        }
    }
    let model =
        ChainModel::from_urdf_file(std::path::Path::new(&file), &selection).unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(1)
        });
    for w in model.warnings() {
        eprintln!("warning: {w}");
    }
    let json = match model.dof() {
        1 => states::<1>(model, count, seed),
        2 => states::<2>(model, count, seed),
        3 => states::<3>(model, count, seed),
        4 => states::<4>(model, count, seed),
        5 => states::<5>(model, count, seed),
        6 => states::<6>(model, count, seed),
        7 => states::<7>(model, count, seed),
        8 => states::<8>(model, count, seed),
        n => {
            eprintln!("error: {n} joints; this example handles 1 to 8");
            std::process::exit(1)
        }
    };
    println!("{json}");
}

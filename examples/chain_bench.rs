//! Time per call of a URDF chain's forward dynamics (f64, `Dual64`, `HyperDual64`), `M(q)`,
//! `C q' + g` and the Christoffel `C(q, q')`, against the closed-form cylindrical robot.
//!
//! `cargo run --release --example chain_bench` (a measurement, not a test).

use faultpid::robot::{ChainModel, ChainRobot, ChainSelection, CylindricalRobot, Manipulator};
use nalgebra::SVector;
use num_dual::{Dual64, HyperDual64};
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

fn time(label: &str, reps: usize, mut f: impl FnMut()) {
    for _ in 0..reps / 10 {
        f();
    }
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    println!(
        "{label:48} {:9.1} ns",
        t.elapsed().as_nanos() as f64 / reps as f64
    );
}

fn bench<const N: usize, R: Manipulator<N>>(name: &str, robot: &R) {
    let q = SVector::<f64, N>::from_fn(|i, _| 0.3 + 0.1 * i as f64);
    let qd = SVector::<f64, N>::from_fn(|i, _| 0.5 - 0.2 * i as f64);
    let u = SVector::<f64, N>::from_fn(|i, _| 1.0 + i as f64);
    let d = |x: &SVector<f64, N>| x.map(|v| Dual64::new(v, 1.0));
    let h = |x: &SVector<f64, N>| x.map(|v| HyperDual64::new(v, 1.0, 1.0, 0.0));
    let reps = 200_000;
    time(&format!("{name}: forward_dynamics f64"), reps, || {
        black_box(robot.forward_dynamics(black_box(&q), black_box(&qd), black_box(&u)));
    });
    let (dq, dqd, du) = (d(&q), d(&qd), d(&u));
    time(&format!("{name}: forward_dynamics Dual64"), reps, || {
        black_box(robot.forward_dynamics(black_box(&dq), black_box(&dqd), black_box(&du)));
    });
    let (hq, hqd, hu) = (h(&q), h(&qd), h(&u));
    time(
        &format!("{name}: forward_dynamics HyperDual64"),
        reps,
        || {
            black_box(robot.forward_dynamics(black_box(&hq), black_box(&hqd), black_box(&hu)));
        },
    );
    time(&format!("{name}: inertia f64"), reps, || {
        black_box(robot.inertia(black_box(&q)));
    });
    time(
        &format!("{name}: coriolis_force + gravity f64"),
        reps,
        || {
            black_box(robot.coriolis_force(black_box(&q), black_box(&qd)) + robot.gravity(&q));
        },
    );
    time(&format!("{name}: coriolis_matrix f64"), reps / 10, || {
        black_box(robot.coriolis_matrix(black_box(&q), black_box(&qd)));
    });
}

fn load(file: &str) -> Arc<ChainModel> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(file);
    Arc::new(ChainModel::from_urdf_file(&path, &ChainSelection::default()).expect("loads"))
}

fn main() {
    bench::<3, _>("cylindrical closed form", &CylindricalRobot::default());
    bench::<3, _>(
        "cylindrical.urdf",
        &ChainRobot::<3>::new(load("cylindrical.urdf")).unwrap(),
    );
    bench::<2, _>(
        "planar2.urdf",
        &ChainRobot::<2>::new(load("planar2.urdf")).unwrap(),
    );
    bench::<6, _>(
        "ur5like.urdf",
        &ChainRobot::<6>::new(load("ur5like.urdf")).unwrap(),
    );
}

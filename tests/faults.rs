//! Each fault scenario produces the φ(t) it promises; fault tables round-trip and interpolate as
//! fmpy does; bad specs are rejected naming the field.

mod common;

use faultpid::config::Config;
use faultpid::faults::noise::BandLimitedNoise;
use faultpid::faults::{Channel, ChannelGroup, FaultChannels, FaultProcess, FaultSpec, FaultTable};
use faultpid::simulation::{Trajectory, true_state};
use nalgebra::Matrix3;

fn run(config: &Config) -> Trajectory<3> {
    let case = config.case::<3>();
    case.simulate(
        &mut config.fault_process::<3>().expect("valid faults"),
        |_| {},
    )
    .expect("simulation succeeds")
}

fn with_faults(faults: Vec<FaultSpec>) -> Config {
    Config {
        faults,
        ..Config::default()
    }
}

/// φ of every other channel is zero at every grid point.
fn only_channel_is_active(trajectory: &Trajectory<3>, row: usize, col: usize) {
    for phi in &trajectory.faults {
        for i in 0..3 {
            for j in 0..3 {
                if (i, j) != (row, col) {
                    assert_eq!(phi[(i, j)], 0.0);
                }
            }
        }
    }
}

#[test]
fn no_fault_gives_zero_phi() {
    let t = run(&with_faults(vec![FaultSpec::None]));
    assert!(t.faults.iter().all(|p| p.amax() == 0.0));
}

#[test]
fn bias_is_constant_from_its_onset() {
    let t = run(&with_faults(vec![FaultSpec::Bias {
        channel: "p2".into(),
        value: 0.01,
        onset: 0.25,
    }]));
    for (time, phi) in t.times.iter().zip(&t.faults) {
        let expected = if *time >= 0.25 { 0.01 } else { 0.0 };
        assert_eq!(phi[(1, 0)], expected, "t = {time}");
    }
    only_channel_is_active(&t, 1, 0);
}

#[test]
fn drift_is_a_ramp_from_its_onset() {
    let t = run(&with_faults(vec![FaultSpec::Drift {
        channel: "v3".into(),
        rate: 0.2,
        onset: 0.5,
    }]));
    for (time, phi) in t.times.iter().zip(&t.faults) {
        let expected = if *time >= 0.5 {
            0.2 * (time - 0.5)
        } else {
            0.0
        };
        assert!((phi[(2, 1)] - expected).abs() <= 1e-15, "t = {time}");
    }
    only_channel_is_active(&t, 2, 1);
}

#[test]
fn gain_drop_scales_the_reading_from_its_onset() {
    for fp in [
        Matrix3::identity(),
        Matrix3::new(2.0, 0.3, 0.0, 0.0, 1.5, 0.0, 0.1, 0.0, 0.8),
    ] {
        let mut c = with_faults(vec![FaultSpec::GainDrop {
            channel: "p1".into(),
            rho: 0.3,
            onset: 0.4,
        }]);
        c.channels.fp = (0..3)
            .map(|i| (0..3).map(|j| fp[(i, j)]).collect())
            .collect();
        let t = run(&c);
        let q_ref = c.case::<3>().closed_loop.q_ref;
        for (i, time) in t.times.iter().enumerate() {
            let (q, _) = true_state(&q_ref, &t.states[i]);
            let reading = q + fp * t.faults[i].column(0);
            let factor = if *time >= 0.4 { 0.7 } else { 1.0 };
            assert!((reading[0] - factor * q[0]).abs() <= 1e-12, "t = {time}");
            assert!((reading[1] - q[1]).abs() <= 1e-12 && (reading[2] - q[2]).abs() <= 1e-12);
        }
    }
}

#[test]
fn velocity_gain_drop_scales_the_velocity_reading() {
    let t = run(&with_faults(vec![FaultSpec::GainDrop {
        channel: "v2".into(),
        rho: 0.5,
        onset: 0.0,
    }]));
    for (x, phi) in t.states.iter().zip(&t.faults) {
        let qdot = x[(1, 1)];
        assert!((qdot + phi[(1, 1)] - 0.5 * qdot).abs() <= 1e-15);
    }
}

#[test]
fn dropout_freezes_or_zeroes_the_reading_in_each_window() {
    use faultpid::faults::scenario::DropoutMode;
    for mode in [DropoutMode::Freeze, DropoutMode::Zero] {
        let c = with_faults(vec![FaultSpec::Dropout {
            channel: "p3".into(),
            mode,
            start: 0.2,
            duration: 0.1,
            period: Some(0.5),
            count: 3,
        }]);
        let t = run(&c);
        let q_ref = c.case::<3>().closed_loop.q_ref;
        let window = |time: f64| {
            (0..3).find(|k| {
                let s = 0.2 + 0.5 * *k as f64;
                time >= s && time < s + 0.1
            })
        };
        let mut frozen: Option<(usize, f64)> = None;
        let mut windows_seen = std::collections::BTreeSet::new();
        for (i, time) in t.times.iter().enumerate() {
            let (q, _) = true_state(&q_ref, &t.states[i]);
            let reading = q[2] + t.faults[i][(2, 0)];
            match window(*time) {
                None => assert_eq!(t.faults[i][(2, 0)], 0.0, "outside windows at t = {time}"),
                Some(k) => {
                    windows_seen.insert(k);
                    match mode {
                        DropoutMode::Zero => assert!(reading.abs() <= 1e-15),
                        DropoutMode::Freeze => {
                            if frozen.map(|(w, _)| w) != Some(k) {
                                // First sample of the window: the reading is the true value.
                                assert!((reading - q[2]).abs() <= 1e-15);
                                frozen = Some((k, q[2]));
                            }
                            assert!((reading - frozen.unwrap().1).abs() <= 1e-15, "t = {time}");
                        }
                    }
                }
            }
        }
        assert_eq!(windows_seen.len(), 3);
        only_channel_is_active(&t, 2, 0);
    }
}

#[test]
fn noise_is_reproducible_band_limited_and_has_the_requested_rms() {
    let (sigma, cutoff, m) = (0.02, 25.0, 32);
    let a = BandLimitedNoise::new(sigma, cutoff, m, 7);
    let b = BandLimitedNoise::new(sigma, cutoff, m, 7);
    let c = BandLimitedNoise::new(sigma, cutoff, m, 8);
    assert_eq!(a.value(0.123), b.value(0.123));
    assert_ne!(a.value(0.123), c.value(0.123));

    // Over one period, sampled at K points, the discrete spectrum is exact.
    let period = a.period();
    assert!((period - m as f64 / cutoff).abs() < 1e-12);
    let k = 256; // > 2M: no aliasing
    let samples: Vec<f64> = (0..k)
        .map(|i| a.value(i as f64 * period / k as f64))
        .collect();
    let mean_square = samples.iter().map(|v| v * v).sum::<f64>() / k as f64;
    assert!(
        (mean_square.sqrt() - sigma).abs() <= 1e-12,
        "RMS {}",
        mean_square.sqrt()
    );
    for bin in 0..k / 2 {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in samples.iter().enumerate() {
            let w = 2.0 * std::f64::consts::PI * (bin * i) as f64 / k as f64;
            re += v * w.cos();
            im += v * w.sin();
        }
        let power = (re * re + im * im).sqrt() / k as f64;
        let frequency = bin as f64 / period;
        if bin == 0 || frequency > cutoff + 1e-9 {
            assert!(
                power <= 1e-12,
                "energy at {frequency} Hz above the cut-off: {power}"
            );
        } else {
            // Each component carries amplitude σ√(2/M), half of it in the positive bin.
            assert!((power - 0.5 * sigma * (2.0 / m as f64).sqrt()).abs() <= 1e-12);
        }
    }
}

#[test]
fn noise_scenario_starts_at_its_onset() {
    let t = run(&with_faults(vec![FaultSpec::Noise {
        channel: "a1".into(),
        sigma: 0.5,
        cutoff: 10.0,
        seed: 3,
        components: 16,
        onset: 1.0,
    }]));
    let reference = BandLimitedNoise::new(0.5, 10.0, 16, 3);
    for (time, phi) in t.times.iter().zip(&t.faults) {
        let expected = if *time >= 1.0 {
            reference.value(*time)
        } else {
            0.0
        };
        assert_eq!(phi[(0, 2)], expected);
    }
}

#[test]
fn faults_add_up() {
    let t = run(&with_faults(vec![
        FaultSpec::Bias {
            channel: "p1".into(),
            value: 0.1,
            onset: 0.0,
        },
        FaultSpec::Drift {
            channel: "p1".into(),
            rate: 1.0,
            onset: 0.0,
        },
    ]));
    for (time, phi) in t.times.iter().zip(&t.faults) {
        assert!((phi[(0, 0)] - (0.1 + time)).abs() <= 1e-15);
    }
}

#[test]
fn fault_table_round_trips_through_csv_and_replays_the_run_exactly() {
    let original = with_faults(vec![
        FaultSpec::Noise {
            channel: "p1".into(),
            sigma: 0.01,
            cutoff: 20.0,
            seed: 1,
            components: 64,
            onset: 0.0,
        },
        FaultSpec::Drift {
            channel: "v2".into(),
            rate: -0.3,
            onset: 0.7,
        },
    ]);
    let t = run(&original);
    // Export φ of the run as a table with all nine channels.
    let channels: Vec<Channel> = Channel::all(3).collect();
    let values = channels
        .iter()
        .map(|c| {
            t.faults
                .iter()
                .map(|p| p[(c.joint, c.group.column())])
                .collect()
        })
        .collect();
    let table = FaultTable::new(t.times.clone(), channels, values).unwrap();
    let mut csv = Vec::new();
    table.write_csv(&mut csv).unwrap();
    let parsed = FaultTable::parse(csv.as_slice(), "memory", 3).unwrap();
    assert_eq!(parsed, table, "write → read is the identity");

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("phi.csv");
    std::fs::write(&path, &csv).unwrap();
    let replay = run(&with_faults(vec![FaultSpec::Table { path }]));
    assert_eq!(replay.faults, t.faults);
    assert_eq!(
        replay.states, t.states,
        "replaying the table reproduces the run bit for bit"
    );
}

#[test]
fn fault_table_interpolates_holds_and_steps_like_fmpy() {
    let csv = "time,phi_p[1],\"phi_v[3]\"\n0.1,1,0\n0.3,3,0\n0.3,10,1\n0.5,20,2\n";
    let table = FaultTable::parse(csv.as_bytes(), "memory", 3).unwrap();
    assert_eq!(
        table.channels()[1],
        Channel {
            group: ChannelGroup::Velocity,
            joint: 2
        }
    );
    assert_eq!(table.value(0, 0.0), 1.0, "held before the first sample");
    assert!(
        (table.value(0, 0.2) - 2.0).abs() < 1e-15,
        "linear in between"
    );
    assert_eq!(
        table.value(0, 0.3),
        10.0,
        "after the step at the event time"
    );
    assert!((table.value(0, 0.4) - 15.0).abs() < 1e-14);
    assert_eq!(table.value(1, 0.9), 2.0, "held after the last sample");
}

#[test]
fn bad_fault_tables_are_rejected_with_the_reason() {
    let cases = [
        ("t,phi_p[1]\n0,1\n", "first column must be `time`"),
        ("time,phi_x[1]\n0,1\n", "unknown column `phi_x[1]`"),
        ("time,phi_p[4]\n0,1\n", "unknown column `phi_p[4]`"),
        (
            "time,phi_p[1]\n0,1\n1,abc\n",
            "line 3, column `phi_p[1]`: `abc` is not a number",
        ),
        ("time,phi_p[1]\n1,1\n0,1\n", "time must not decrease"),
        ("time,phi_p[1]\n", "no rows"),
        ("time,phi_p[1]\n0,nan\n", "not finite"),
        ("time,phi_p[1],phi_p[1]\n0,1,2\n", "appears twice"),
    ];
    for (csv, expected) in cases {
        let err = FaultTable::parse(csv.as_bytes(), "t.csv", 3)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(expected),
            "{csv:?}: got `{err}`, expected `{expected}`"
        );
    }
}

#[test]
fn bad_fault_specs_name_the_field() {
    let channels = FaultChannels::<3>::default();
    let cases: Vec<(FaultSpec, &str)> = vec![
        (
            FaultSpec::Bias {
                channel: "q1".into(),
                value: 1.0,
                onset: 0.0,
            },
            "faults[0].channel",
        ),
        (
            FaultSpec::Bias {
                channel: "p9".into(),
                value: 1.0,
                onset: 0.0,
            },
            "faults[0].channel",
        ),
        (
            FaultSpec::Bias {
                channel: "p1".into(),
                value: f64::NAN,
                onset: 0.0,
            },
            "faults[0].value",
        ),
        (
            FaultSpec::Drift {
                channel: "p1".into(),
                rate: 1.0,
                onset: -1.0,
            },
            "faults[0].onset",
        ),
        (
            FaultSpec::GainDrop {
                channel: "p1".into(),
                rho: 1.5,
                onset: 0.0,
            },
            "faults[0].rho",
        ),
        (
            FaultSpec::GainDrop {
                channel: "a1".into(),
                rho: 0.5,
                onset: 0.0,
            },
            "faults[0].channel",
        ),
        (
            FaultSpec::Dropout {
                channel: "p1".into(),
                mode: Default::default(),
                start: 0.0,
                duration: 0.0,
                period: None,
                count: 1,
            },
            "faults[0].duration",
        ),
        (
            FaultSpec::Dropout {
                channel: "p1".into(),
                mode: Default::default(),
                start: 0.0,
                duration: 0.1,
                period: None,
                count: 2,
            },
            "faults[0].period",
        ),
        (
            FaultSpec::Noise {
                channel: "p1".into(),
                sigma: 1.0,
                cutoff: 0.0,
                seed: 0,
                components: 8,
                onset: 0.0,
            },
            "faults[0].cutoff",
        ),
        (
            FaultSpec::Table {
                path: "/nonexistent/phi.csv".into(),
            },
            "faults[0].path",
        ),
    ];
    for (spec, field) in cases {
        let err =
            FaultProcess::from_specs(std::slice::from_ref(&spec), &channels, "faults").unwrap_err();
        assert_eq!(err.field, field, "{spec:?}: {err}");
    }
    // A reading fault through a singular channel matrix cannot be realised.
    let singular = FaultChannels::new(Matrix3::zeros(), Matrix3::identity(), Matrix3::zeros());
    let spec = FaultSpec::GainDrop {
        channel: "p1".into(),
        rho: 0.5,
        onset: 0.0,
    };
    let err = FaultProcess::from_specs(&[spec], &singular, "faults").unwrap_err();
    assert!(err.message.contains("invertible"), "{err}");
}

#[test]
fn reference_and_ab4_agree_under_time_varying_and_state_dependent_faults() {
    use faultpid::integrators::Method;
    let faults = vec![
        FaultSpec::Drift {
            channel: "p1".into(),
            rate: 0.05,
            onset: 0.5,
        },
        FaultSpec::GainDrop {
            channel: "v2".into(),
            rho: 0.4,
            onset: 0.8,
        },
        FaultSpec::Dropout {
            channel: "p3".into(),
            mode: faultpid::faults::scenario::DropoutMode::Freeze,
            start: 1.2,
            duration: 0.2,
            period: None,
            count: 1,
        },
    ];
    // The faults switch on abruptly, so f jumps: AB4's history straddles each jump and the
    // convergence to the continuous-time reference drops to first order — but it converges.
    let mut errors = Vec::new();
    for steps in [2000usize, 4000] {
        let mut c = with_faults(faults.clone());
        c.horizon.steps = steps;
        let ab4 = run(&c);
        c.integrator.method = Method::Reference;
        let reference = run(&c);
        errors.push(common::max_state_difference(
            &ab4.states,
            1,
            &reference.states,
            1,
        ));
        // The reference records the same drift on the grid.
        for (a, r) in ab4.faults.iter().zip(&reference.faults) {
            assert_eq!(a[(0, 0)], r[(0, 0)]);
        }
    }
    println!(
        "AB4 vs reference under faults: N=2000 {:.3e}, N=4000 {:.3e}",
        errors[0], errors[1]
    );
    assert!(errors[0] <= 2e-3, "{errors:?}");
    assert!(
        errors[1] <= errors[0] / 1.8,
        "the error must shrink with τ: {errors:?}"
    );
}

/// A dropout on a velocity channel acts on the velocity reading the controller sees, `q̄'₂ = q̇₂ +
/// φv₂` (`Fv = I`): inside each window `[0.2 + 0.5k, 0.3 + 0.5k)`, k = 0, 1, 2, the reading is held
/// at the true velocity of the window's first grid sample (`freeze`) or reads 0 (`zero`); outside
/// them φ = 0 and the reading is the true velocity, bit for bit. The reading is checked twice:
/// from φ by the formula, and as the loop's own `qdot_measured` (what the PID is fed).
/// Tolerance: the reading is `q̇ + (target − q̇)`, which rounds to `target` within 2 ulps of
/// `max(|q̇|, |target|)`; 4 ulps are allowed. Each window is checked to matter: the true velocity
/// moves away from the held value by > 1e-4 m/s (freeze) or is > 1e-4 m/s (zero) somewhere in it.
#[test]
fn velocity_dropout_freezes_or_zeroes_the_velocity_reading_in_each_window() {
    use faultpid::faults::scenario::DropoutMode;
    for mode in [DropoutMode::Freeze, DropoutMode::Zero] {
        let c = with_faults(vec![FaultSpec::Dropout {
            channel: "v2".into(),
            mode,
            start: 0.2,
            duration: 0.1,
            period: Some(0.5),
            count: 3,
        }]);
        let t = run(&c);
        let case = c.case::<3>();
        let q_ref = case.closed_loop.q_ref;
        let window = |time: f64| {
            (0..3).find(|k| {
                let s = 0.2 + 0.5 * *k as f64;
                time >= s && time < s + 0.1
            })
        };
        let ulps = |a: f64, b: f64| 4.0 * f64::EPSILON * a.abs().max(b.abs());
        let mut frozen: Option<(usize, f64)> = None;
        let mut moved = [0.0_f64; 3];
        let mut windows_seen = std::collections::BTreeSet::new();
        for (i, time) in t.times.iter().enumerate() {
            let (_, qdot) = true_state(&q_ref, &t.states[i]);
            let reading = qdot[1] + t.faults[i][(1, 1)];
            let measured = case.signals_at(&t, i).qdot_measured;
            assert_eq!(measured[1], reading, "the loop reads q̇ + φv at t = {time}");
            assert_eq!((measured[0], measured[2]), (qdot[0], qdot[2]));
            match window(*time) {
                None => {
                    assert_eq!(t.faults[i][(1, 1)], 0.0, "outside windows at t = {time}");
                    assert_eq!(measured[1], qdot[1]);
                }
                Some(k) => {
                    windows_seen.insert(k);
                    match mode {
                        DropoutMode::Zero => {
                            assert!(reading.abs() <= ulps(qdot[1], 0.0), "t = {time}");
                            moved[k] = moved[k].max(qdot[1].abs());
                        }
                        DropoutMode::Freeze => {
                            if frozen.map(|(w, _)| w) != Some(k) {
                                // First sample of the window: the reading is the true value.
                                assert!((reading - qdot[1]).abs() <= ulps(qdot[1], qdot[1]));
                                frozen = Some((k, qdot[1]));
                            }
                            let held = frozen.unwrap().1;
                            assert!(
                                (reading - held).abs() <= ulps(qdot[1], held),
                                "t = {time}: reading {reading}, held {held}"
                            );
                            moved[k] = moved[k].max((qdot[1] - held).abs());
                        }
                    }
                }
            }
        }
        println!("{mode:?}: largest |q̇₂ − reading| in each window: {moved:?}");
        assert_eq!(windows_seen.len(), 3);
        assert!(
            moved.iter().all(|&m| m > 1e-4),
            "each window must change the reading: {moved:?}"
        );
        only_channel_is_active(&t, 1, 1);
    }
}

/// With `Fa = 0` (the default) an actuator fault cannot reach the joints: however large φa is,
/// the trajectory is bit-identical to the fault-free run, for every integrator (onsets at 0 and
/// on a grid time, so the reference integrator's stops coincide with the grid), and the force
/// reaching the joints equals the controller's command at every grid point. φa itself is
/// recorded (the faults are there), and the same faults through `Fa = I` do move the robot
/// (so the comparison would see a leak).
#[test]
fn actuator_faults_through_a_zero_channel_leave_the_trajectory_bit_identical() {
    use faultpid::integrators::Method;
    let faults = vec![
        FaultSpec::Bias {
            channel: "a1".into(),
            value: 50.0,
            onset: 0.0,
        },
        FaultSpec::Drift {
            channel: "a2".into(),
            rate: 100.0,
            onset: 0.25,
        },
        FaultSpec::Noise {
            channel: "a3".into(),
            sigma: 20.0,
            cutoff: 30.0,
            seed: 5,
            components: 16,
            onset: 0.0,
        },
    ];
    for method in [Method::Ab4, Method::Rk4, Method::Sampled, Method::Reference] {
        let mut c = with_faults(faults.clone());
        c.horizon.tf = 1.0;
        c.horizon.steps = 500;
        c.integrator.method = method;
        let faulty = run(&c);
        let mut clean_config = c.clone();
        clean_config.faults.clear();
        let clean = run(&clean_config);
        assert!(
            (0..3).all(|j| faulty.faults.iter().any(|p| p[(j, 2)] != 0.0)),
            "{method}: φa is recorded on every actuator channel"
        );
        assert_eq!(
            faulty.states, clean.states,
            "{method}: Fa = 0 must leave the run bit-identical"
        );
        let case = c.case::<3>();
        for i in 0..faulty.len() {
            let s = case.signals_at(&faulty, i);
            assert_eq!(s.applied, s.command, "{method}: t = {}", faulty.times[i]);
        }
        let mut through = c.clone();
        through.channels.fa = (0..3)
            .map(|i| (0..3).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        let moved = common::max_state_difference(&run(&through).states, 1, &clean.states, 1);
        println!("{method}: identical with Fa = 0; with Fa = I the states move by {moved:.3e}");
        assert!(moved > 1e-3, "{method}: {moved}");
    }
}

/// Rows of a matrix as a config writes them.
fn rows(m: &Matrix3<f64>) -> Vec<Vec<f64>> {
    (0..3)
        .map(|i| (0..3).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Signal faults on the velocity channels with `Fv ≠ I` — diagonal `diag(0.5, 2, 0)` and a full
/// matrix — reach the controller as `q̄' = q̇ + Fv·φv` exactly: at every grid point the loop's
/// measured velocity equals the formula evaluated in the test (an explicit row sum), and the PID
/// effort is `v = −KP(q̂ + Fp·φp) − KD·q̄' − KI·υ` (Fp = I, φp = 0) with that reading. With
/// `Fv₃₃ = 0` the fault on v3 never reaches the reading. Tolerance: the same few-term sums in
/// another order, a few ulps of the terms' magnitudes (8 ulps allowed); a wrong channel matrix
/// (e.g. `I` or `Fvᵀ`) is off by ≈ |φv| ≈ 1e-2.
#[test]
fn velocity_signal_faults_enter_through_a_non_identity_fv() {
    let faults = vec![
        FaultSpec::Bias {
            channel: "v1".into(),
            value: 0.05,
            onset: 0.0,
        },
        FaultSpec::Drift {
            channel: "v2".into(),
            rate: 0.1,
            onset: 0.3,
        },
        FaultSpec::Noise {
            channel: "v3".into(),
            sigma: 0.02,
            cutoff: 20.0,
            seed: 9,
            components: 16,
            onset: 0.0,
        },
    ];
    let diagonal = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.5, 2.0, 0.0));
    let full = Matrix3::new(1.0, 0.3, 0.0, -0.2, 0.8, 0.5, 0.1, 0.0, 1.5);
    for (name, fv) in [("diag(0.5, 2, 0)", diagonal), ("full", full)] {
        let mut c = with_faults(faults.clone());
        c.horizon.tf = 1.0;
        c.horizon.steps = 1000;
        c.channels.fv = rows(&fv);
        let t = run(&c);
        let case = c.case::<3>();
        let k = case.gains;
        let q_ref = case.closed_loop.q_ref;
        let (mut worst_reading, mut worst_effort, mut largest_fault) = (0.0_f64, 0.0_f64, 0.0_f64);
        for i in 0..t.len() {
            let (_, qdot) = true_state(&q_ref, &t.states[i]);
            let phi = &t.faults[i];
            let s = case.signals_at(&t, i);
            for r in 0..3 {
                let terms: Vec<f64> = (0..3).map(|j| fv[(r, j)] * phi[(j, 1)]).collect();
                let expected = qdot[r] + terms[0] + terms[1] + terms[2];
                let scale = qdot[r].abs() + terms.iter().map(|x| x.abs()).sum::<f64>();
                let gap = (s.qdot_measured[r] - expected).abs();
                assert!(
                    gap <= 8.0 * f64::EPSILON * scale,
                    "{name}: joint {r} at t = {}: {} vs {expected}",
                    t.times[i],
                    s.qdot_measured[r]
                );
                worst_reading = worst_reading.max(gap);
                largest_fault = largest_fault.max((expected - qdot[r]).abs());
                let x = &t.states[i];
                let effort = -k.kp[r] * x[(r, 0)] - k.kd[r] * expected - k.ki[r] * x[(r, 2)];
                let e_scale = (k.kp[r] * x[(r, 0)]).abs()
                    + (k.kd[r] * expected).abs()
                    + (k.ki[r] * x[(r, 2)]).abs();
                let e_gap = (s.effort[r] - effort).abs();
                assert!(
                    e_gap <= 8.0 * f64::EPSILON * e_scale + 8.0 * f64::EPSILON * k.kd[r] * scale,
                    "{name}: effort of joint {r}: {} vs {effort}",
                    s.effort[r]
                );
                worst_effort = worst_effort.max(e_gap);
            }
            if fv[(2, 2)] == 0.0 {
                assert_eq!(s.qdot_measured[2], qdot[2], "Fv₃₃ = 0 blocks v3");
            }
        }
        println!(
            "{name}: |q̄' − (q̇ + Fv·φv)| ≤ {worst_reading:.2e}, effort gap ≤ {worst_effort:.2e}; largest |Fv·φv| = {largest_fault:.3e}"
        );
        assert!(largest_fault > 1e-2, "the faults must be visible");
    }
}

/// Reading faults through a full invertible `Fv`: a gain drop on v2 (ρ = 0.4 from 0.3 s) and a
/// zero-mode dropout on v1 (window [0.5, 0.6)) realise their readings through `φv = Fv⁻¹·d`, so the
/// reading `q̇ + Fv·φv` is `(1 − ρ)q̇₂` on joint 2 after the onset, 0 on joint 1 in the window and
/// the true velocity everywhere else — joint 3 included, although `Fv⁻¹` spreads φv over all three
/// channels (asserted: φv₃ ≠ 0). Tolerance 1e-13 (rad/s or m/s): `Fv·(Fv⁻¹·d)` returns `d` to
/// about κ(Fv)·few ε·|d| (κ ≈ 3, |d| ≲ 12 here, so ≲ 2e-14); taking `φ = d` instead (ignoring Fv)
/// errs by ≈ 0.3·|d|, above 1e-2.
#[test]
fn velocity_reading_faults_through_a_full_fv_produce_the_requested_reading() {
    let fv = Matrix3::new(1.0, 0.3, 0.0, -0.2, 0.8, 0.5, 0.1, 0.0, 1.5);
    let mut c = with_faults(vec![
        FaultSpec::GainDrop {
            channel: "v2".into(),
            rho: 0.4,
            onset: 0.3,
        },
        FaultSpec::Dropout {
            channel: "v1".into(),
            mode: faultpid::faults::scenario::DropoutMode::Zero,
            start: 0.5,
            duration: 0.1,
            period: None,
            count: 1,
        },
    ]);
    c.horizon.tf = 1.0;
    c.horizon.steps = 1000;
    c.channels.fv = rows(&fv);
    let t = run(&c);
    let case = c.case::<3>();
    let q_ref = case.closed_loop.q_ref;
    let (mut worst, mut mixed, mut dropped) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (i, &time) in t.times.iter().enumerate() {
        let (_, qdot) = true_state(&q_ref, &t.states[i]);
        let phi_v = t.faults[i].column(1).into_owned();
        let reading = qdot + fv * phi_v;
        let expected = [
            if (0.5..0.6).contains(&time) {
                0.0
            } else {
                qdot[0]
            },
            if time >= 0.3 { 0.6 * qdot[1] } else { qdot[1] },
            qdot[2],
        ];
        for r in 0..3 {
            let gap = (reading[r] - expected[r]).abs();
            assert!(
                gap <= 1e-13,
                "joint {r} at t = {time}: {} vs {}",
                reading[r],
                expected[r]
            );
            worst = worst.max(gap);
            // The loop feeds the PID this reading.
            let measured = case.signals_at(&t, i).qdot_measured[r];
            assert!((measured - reading[r]).abs() <= 1e-15 * (1.0 + reading[r].abs()));
        }
        mixed = mixed.max(phi_v[2].abs());
        dropped = dropped.max(
            (expected[0] - qdot[0])
                .abs()
                .max((expected[1] - qdot[1]).abs()),
        );
    }
    println!(
        "reading faults through a full Fv: max |reading − requested| = {worst:.2e}; max |φv₃| = {mixed:.3e}; max |requested − q̇| = {dropped:.3e}"
    );
    assert!(mixed > 1e-3, "Fv⁻¹ mixes the channels");
    assert!(dropped > 1e-2, "the faults change the reading");
}

//! The faults FMU through its C interface (the exports of the rlib), from unpacked FMU
//! directories this test writes: a table is played with the documented hold at any
//! communication step, model exchange announces each sample as a time event, the scenario
//! parameters give the documented signals, and bad tables or parameters fail with a logged
//! message. Expected values are computed here from the table and parameters the test chooses.

use faultpid::faults::noise::BandLimitedNoise;
use faultpid_faults::fmi2_exports::*;
use faultpid_faults::*;
use fmi2_layer::types::*;
use fmi2_layer::{Model, Resources, xml};
use fmi2_testing::{self as testing};
use std::ffi::CString;
use std::path::PathBuf;

struct FaultsFmu;

impl testing::Target for FaultsFmu {
    const EXPORTS: testing::Exports = fmi2_testing::test_exports!(faultpid_faults::fmi2_exports);
    fn guid() -> String {
        let setup = Faults::setup(&Resources::none()).unwrap();
        xml::model_description::<Faults>(&setup, &Faults::info(&setup)).1
    }
}

type Fmu = testing::Fmu<FaultsFmu>;

/// The paper's robot: 3 joints, 9 outputs.
const L: Layout = Layout::new(3);

/// A 3-joint table: rows at `k·τ`, `phi_p[2] = 10 + k`, `phi_v[3] = −k/2`, `phi_a[1] = k²`
/// (columns in another order than the FMU's, two channels absent), and a step at 5τ (a
/// repeated time: the second row holds).
const TAU: f64 = 1e-3;
const ROWS: usize = 9;

fn table_csv() -> String {
    let mut s = String::from("time,phi_v[3],phi_p[2],phi_a[1]\n");
    for k in 0..ROWS {
        let t = k as f64 * TAU;
        s.push_str(&format!(
            "{t},{},{},{}\n",
            -(k as f64) / 2.0,
            10.0 + k as f64,
            (k * k) as f64
        ));
        if k == 5 {
            s.push_str(&format!("{t},100,200,300\n"));
        }
    }
    s
}

/// The value the hold must play at row `k` (after the step at 5τ the second row of it).
fn expected(k: usize) -> [f64; 9] {
    let k = k.min(ROWS - 1);
    let mut phi = [0.0; 9];
    if k == 5 {
        phi[1] = 200.0;
        phi[5] = 100.0;
        phi[6] = 300.0;
    } else {
        phi[1] = 10.0 + k as f64; // phi_p[2]
        phi[5] = -(k as f64) / 2.0; // phi_v[3]
        phi[6] = (k * k) as f64; // phi_a[1]
    }
    phi
}

/// An unpacked faults FMU for the paper's robot with `table` as resources/faults.csv (none:
/// no table); its directory, resource URI and GUID.
fn unpacked(tag: &str, table: Option<&str>) -> (PathBuf, CString, String) {
    let dir =
        std::env::temp_dir().join(format!("faultpid-faults-ffi-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let res = dir.join("resources");
    std::fs::create_dir_all(&res).unwrap();
    let robot = robot_resource::canonical_json(&robot_resource::default_robot());
    std::fs::write(res.join("robot.json"), robot).unwrap();
    if let Some(t) = table {
        std::fs::write(res.join("faults.csv"), t).unwrap();
    }
    let setup = Faults::setup(&Resources::at(&res)).unwrap();
    let package = fmi2_layer::describe::package::<Faults>(&setup, &Faults::info(&setup));
    fmi2_layer::describe::write_files(&dir, &package).unwrap();
    let uri = CString::new(format!("file://{}", res.display())).unwrap();
    (dir, uri, package.guid)
}

fn instance(kind: fmi2TypeRaw, uri: &CString, guid: &str) -> Fmu {
    Fmu::from_raw(Fmu::instantiate(kind, guid, Some(uri), false))
}

fn outputs(fmu: &Fmu) -> Vec<f64> {
    fmu.get(&(L.phi()..L.phi() + 9).collect::<Vec<_>>())
}

#[test]
fn a_table_is_held_from_sample_to_sample_at_any_communication_step() {
    let (dir, uri, guid) = unpacked("hold", Some(&table_csv()));
    for (h, label) in [
        (TAU, "H = τ"),
        (TAU / 2.0, "H = τ/2"),
        (2.0 * TAU, "H = 2τ"),
    ] {
        let fmu = instance(fmi2CoSimulation, &uri, &guid);
        fmu.init(None);
        assert_eq!(
            fmu.get_int(L.table()),
            (fmi2OK, 1),
            "the table plays by default"
        );
        assert_eq!(outputs(&fmu), expected(0), "{label}, t = 0");
        // A master that accumulates t += H (its points drift by ulps), as fmpy.ssp does.
        let mut t = 0.0;
        for step in 1..=(12.0 * TAU / h) as usize {
            assert_eq!(fmu.step(t, h), fmi2OK);
            t += h;
            // The row of the last sample time <= t: floor(t/τ), exact for these points.
            let row = (step as f64 * h / TAU + 1e-9).floor() as usize;
            assert_eq!(outputs(&fmu), expected(row), "{label}, t = {t}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn model_exchange_announces_every_sample_as_a_time_event() {
    let (dir, uri, guid) = unpacked("events", Some(&table_csv()));
    let fmu = instance(fmi2ModelExchange, &uri, &guid);
    fmu.init(None);
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let mut t = 0.0;
    let mut events = Vec::new();
    unsafe {
        loop {
            assert_eq!(fmi2NewDiscreteStates(fmu.c, &mut info), fmi2OK);
            assert_eq!(
                outputs(&fmu),
                expected((t / TAU + 1e-9) as usize),
                "at the event t = {t}"
            );
            if info.nextEventTimeDefined == 0 {
                break;
            }
            events.push(info.nextEventTime);
            assert_eq!(fmi2EnterContinuousTimeMode(fmu.c), fmi2OK);
            // Halfway to the event the previous row still holds.
            let mid = 0.5 * (t + info.nextEventTime);
            assert_eq!(fmi2SetTime(fmu.c, mid), fmi2OK);
            assert_eq!(
                outputs(&fmu),
                expected((t / TAU + 1e-9) as usize),
                "t = {mid}"
            );
            t = info.nextEventTime;
            assert_eq!(fmi2SetTime(fmu.c, t), fmi2OK);
            assert_eq!(fmi2EnterEventMode(fmu.c), fmi2OK);
        }
    }
    let samples: Vec<f64> = (1..ROWS).map(|k| k as f64 * TAU).collect();
    assert_eq!(events, samples, "one time event per sample time after 0");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scenario_parameters_give_the_documented_signals() {
    let fmu = Fmu::cs();
    let slot = |group: usize, joint: usize| 3 * group + joint; // Channel::all order
    let p1 = slot(0, 0);
    let v2 = slot(1, 1);
    let a3 = slot(2, 2);
    fmu.set_all(L.block(Block::Bias) + p1, &[0.5]);
    fmu.set_all(L.block(Block::BiasOnset) + p1, &[0.2]);
    fmu.set_all(L.block(Block::Drift) + v2, &[2.0]);
    fmu.set_all(L.block(Block::DriftOnset) + v2, &[0.1]);
    fmu.set_all(L.block(Block::Noise) + a3, &[0.3]);
    fmu.set_all(L.block(Block::NoiseCutoff) + a3, &[5.0]);
    assert_eq!(fmu.set_int(L.block(Block::NoiseSeed) + a3, 7), fmi2OK);
    fmu.init(None);
    assert_eq!(fmu.get_int(L.table()), (fmi2OK, 0), "no table: zeros");
    let noise = BandLimitedNoise::new(0.3, 5.0, 64, 7);
    let h = 0.01;
    for k in 0..50 {
        let t = k as f64 * h;
        let phi = outputs(&fmu);
        let mut want = [0.0; 9];
        want[p1] = if t >= 0.2 { 0.5 } else { 0.0 };
        want[v2] = if t >= 0.1 { 2.0 * (t - 0.1) } else { 0.0 };
        want[a3] = noise.value(t);
        for (c, (got, want)) in phi.iter().zip(want).enumerate() {
            assert!(
                (got - want).abs() <= 1e-15,
                "channel {c} at t = {t}: {got} vs {want}"
            );
        }
        assert_eq!(fmu.step(t, h), fmi2OK);
    }
}

#[test]
fn bad_tables_fail_instantiation_with_a_message() {
    let header = "time,phi_p[1]\n";
    for (table, needle) in [
        (
            "time,phi_q[1]\n0,1\n".to_string(),
            "unknown column `phi_q[1]`",
        ),
        (
            "time,phi_p[4]\n0,1\n".to_string(),
            "unknown column `phi_p[4]`",
        ),
        (
            format!("{header}0,1\n0.002,2\n0.001,3\n"),
            "time must not decrease",
        ),
        (format!("{header}0,1\nnan,2\n"), "time is not finite"),
        (format!("{header}0,1\n0.001,inf\n"), "not finite"),
        (format!("{header}0,1\n0.001,x\n"), "`x` is not a number"),
        (
            "phi_p[1],time\n1,0\n".to_string(),
            "the first column must be `time`",
        ),
    ] {
        // The describe step cannot package such a table: write it over a good one.
        let (dir, uri, guid) = unpacked("bad", Some(&table_csv()));
        std::fs::write(dir.join("resources/faults.csv"), &table).unwrap();
        let (c, log, _f) = Fmu::instantiate(fmi2CoSimulation, &guid, Some(&uri), false);
        assert!(c.is_null(), "{table:?} instantiated");
        let log = log.lock().unwrap();
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!(log[0].0, fmi2Error);
        assert!(
            log[0].2.contains("resources/faults.csv") && log[0].2.contains(needle),
            "expected `{needle}` in {:?}",
            log[0].2
        );
        println!("{needle}: {}", log[0].2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn impossible_parameters_are_refused_by_name() {
    // No table to play: `table = 1` is outside the variable's bounds.
    let fmu = Fmu::cs();
    assert_eq!(fmu.set_int(L.table(), 1), fmi2Error);
    fmu.logged(fmi2Error, "`table`");
    // Noise without a cut-off, and a negative RMS, fail at initialization naming the parameter.
    for (block, value, needle) in [
        (Block::NoiseCutoff, 0.0, "phi_v_noise_cutoff[1]"),
        (Block::Noise, -1.0, "phi_v_noise[1]"),
    ] {
        let fmu = Fmu::cs();
        let v1 = 3;
        fmu.set_all(L.block(Block::Noise) + v1, &[0.2]);
        fmu.set_all(L.block(block) + v1, &[value]);
        unsafe {
            assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
        }
        let log = fmu.take();
        assert!(
            log.iter().any(|(_, _, m)| m.contains(needle)),
            "expected `{needle}` in {log:?}"
        );
    }
}

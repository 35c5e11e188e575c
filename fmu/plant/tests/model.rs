//! The plant's model description: committed XML = generated XML; dependencies = derivatives;
//! value-reference constants = table positions; GUID changes whenever the XML does.

use faultpid::robot::Robot;
use faultpid_plant::*;
use fmi2_layer::{Model, ModelInfo, Resources, defaults, describe, structure, xml};

const L: Layout = Layout::cylindrical();
const FA: usize = L.fa();
const INTEGRATOR: usize = L.integrator();

fn paper() -> (PlantSetup, ModelInfo) {
    let setup = PlantSetup::paper();
    let info = Plant::info(&setup);
    (setup, info)
}

/// The generic core of a plant on the paper's robot.
fn core_of(p: Plant) -> PlantCore<Robot<3>, 3> {
    match p {
        Plant::D3(c) => c,
        other => panic!("the paper's robot has 3 joints, got {other:?}"),
    }
}

#[test]
fn committed_model_description_is_what_the_code_generates() {
    let committed = include_str!("../../../modelDescription/faultpid_plant.xml");
    let generated = describe::default_model_description::<Plant>().unwrap();
    assert!(
        committed == generated,
        "modelDescription/faultpid_plant.xml is stale: run scripts/update-model-descriptions.sh"
    );
}

#[test]
fn layout_matches_the_table_and_keeps_the_paper_robots_value_references() {
    let (_, info) = paper();
    assert_eq!(info.variables.len(), L.len());
    // The value references of the 3-joint FMU before the table became a function of n.
    for (vr, expected, name) in [
        (L.robot(), 1, "L2"),
        (L.robot() + 6, 7, "g"),
        (L.fp(), 8, "Fp[1,1]"),
        (L.fv(), 17, "Fv[1,1]"),
        (L.fa(), 26, "Fa[1,1]"),
        (L.fa() + 8, 34, "Fa[3,3]"),
        (L.q0(), 35, "q0[1]"),
        (L.qdot0(), 38, "qdot0[1]"),
        (L.h(), 41, "h"),
        (L.integrator(), 42, "integrator"),
        (L.u(), 43, "u[1]"),
        (L.phi_p(), 46, "phi_p[1]"),
        (L.phi_v(), 49, "phi_v[1]"),
        (L.phi_a(), 52, "phi_a[1]"),
        (L.q(), 55, "q[1]"),
        (L.qdot(), 58, "qdot[1]"),
        (L.q_meas(), 61, "q_meas[1]"),
        (L.qdot_meas(), 64, "qdot_meas[1]"),
        (L.der_q(), 67, "der(q[1])"),
        (L.der_qdot(), 70, "der(qdot[1])"),
        (L.der_qdot() + 2, 72, "der(qdot[3])"),
    ] {
        assert_eq!(vr, expected, "{name}");
        assert_eq!(info.variables[vr].name, name, "vr {vr}");
    }
    assert_eq!(L.len(), 73);
    // Any n: the blocks tile the table without gaps (n = 7 without robot constants).
    let l7 = Layout::new(7, 0);
    assert_eq!(l7.fp(), 1);
    assert_eq!(l7.q0(), 1 + 3 * 49);
    assert_eq!(l7.len(), 1 + 3 * 49 + 2 * 7 + 2 + 4 * 7 + 4 * 7 + 2 * 7);
}

#[test]
fn declared_dependencies_match_dual_number_derivatives() {
    let (setup, info) = paper();
    structure::verify_with_duals::<Plant>(&setup, &info, 5, 0.3).unwrap();
}

#[test]
fn guid_changes_with_any_start_value_and_defaults_file_round_trips() {
    let (setup, info) = paper();
    let (_, guid) = xml::model_description::<Plant>(&setup, &info);
    let mut tuned = info.clone();
    defaults::apply(&mut tuned, "m3 = 1.25\n", "test").unwrap();
    let (xml2, guid2) = xml::model_description::<Plant>(&setup, &tuned);
    assert_ne!(guid, guid2);
    assert!(xml2.contains(&format!("guid=\"{guid2}\"")));
    assert!(xml2.contains("start=\"1.25\""));
    // Rendering the defaults and reading them back reproduces the same start values exactly.
    let mut back = Plant::info(&setup);
    defaults::apply(&mut back, &defaults::render(&tuned), "rendered").unwrap();
    assert_eq!(back, tuned);
    // Bad defaults files are rejected with the line.
    for (text, what) in [
        ("nope = 1\n", "unknown variable"),
        ("q[1] = 1\n", "no start value"),
        ("m2 = abc\n", "not a number"),
        ("m2 = inf\n", "finite"),
        ("m2 = 1\nm2 = 2\n", "twice"),
        ("m2 1\n", "expected"),
    ] {
        let mut i = Plant::info(&setup);
        let e = defaults::apply(&mut i, text, "f").unwrap_err();
        assert!(e.contains(what) && e.contains("line"), "{text:?}: {e}");
    }
}

#[test]
fn defaults_are_the_core_default_case() {
    let config = faultpid::config::Config::default();
    let (_, info) = paper();
    let start = |name: &str| {
        info.variables[info.vr(name).unwrap() as usize]
            .start
            .unwrap()
    };
    assert_eq!(start("L2"), 0.5);
    assert_eq!(start("m2"), config.robot.cylindrical.m2);
    assert_eq!(start("Fp[2,2]"), 1.0);
    assert_eq!(start("Fp[1,2]"), 0.0);
    assert_eq!(start("Fa[3,3]"), 0.0);
    assert_eq!(start("h"), 1e-3);
    assert_eq!(start("integrator"), 1.0);
    assert_eq!(info.default_experiment.stop, 2.0);
    // Units follow the joint kinds: rotary joint 1, prismatic 2 and 3.
    let unit = |name: &str| {
        info.variables[info.vr(name).unwrap() as usize]
            .unit
            .clone()
            .unwrap()
    };
    assert_eq!(unit("q[1]"), "rad");
    assert_eq!(unit("q[2]"), "m");
    assert_eq!(unit("u[1]"), "N.m");
    assert_eq!(unit("u[3]"), "N");
    assert_eq!(unit("Fp[1,2]"), "rad/m");
    assert_eq!(unit("Fa[1,3]"), "m");
    assert_eq!(unit("der(qdot[1])"), "rad/s2");
}

#[test]
fn integrator_is_an_integer_parameter_with_bounds_in_xml_defaults_and_configure() {
    use fmi2_layer::{Causality, Variability, VariableType};
    let (setup, info) = paper();
    let v = &info.variables[INTEGRATOR];
    assert_eq!(
        v.value_type,
        VariableType::Integer {
            min: Some(1),
            max: Some(2)
        }
    );
    assert_eq!(
        (v.causality, v.variability, v.unit.clone()),
        (Causality::Parameter, Variability::Fixed, None)
    );
    let (xml, _) = xml::model_description::<Plant>(&setup, &info);
    let element = xml
        .split("<ScalarVariable name=\"integrator\"")
        .nth(1)
        .and_then(|rest| rest.split("</ScalarVariable>").next())
        .expect("integrator in the XML");
    assert!(
        element.contains("causality=\"parameter\" variability=\"fixed\" initial=\"exact\"")
            && element.contains("<Integer start=\"1\" min=\"1\" max=\"2\"/>")
            && !element.contains("unit="),
        "{element}"
    );
    assert!(defaults::render(&info).contains("\nintegrator = 1\n"));
    // The defaults file may choose 2, but nothing outside 1..=2 or non-integral.
    let mut two = Plant::info(&setup);
    defaults::apply(&mut two, "integrator = 2\n", "f").unwrap();
    assert_eq!(two.variables[INTEGRATOR].start, Some(2.0));
    for bad in ["integrator = 3\n", "integrator = 0\n", "integrator = 1.5\n"] {
        let e = defaults::apply(&mut Plant::info(&setup), bad, "f").unwrap_err();
        assert!(
            e.contains("`integrator`") && e.contains("line 1"),
            "{bad}: {e}"
        );
    }
    // configure reads it as f64 and names it.
    let mut values = info.start_values();
    assert_eq!(
        core_of(Plant::configure(&setup, &values).unwrap()).integrator,
        cosim::Integrator::Ab4
    );
    values[INTEGRATOR] = 2.0;
    assert_eq!(
        core_of(Plant::configure(&setup, &values).unwrap()).integrator,
        cosim::Integrator::Rk4
    );
    for bad in [0.0, 3.0, 1.5, f64::NAN] {
        values[INTEGRATOR] = bad;
        let e = Plant::configure(&setup, &values).unwrap_err();
        assert!(e.contains("`integrator`"), "{e}");
    }
}

/// `integrator = 2`: every internal step is the core's `rk4::step` with the inputs held — bit for
/// bit, for multiples of h and with the remainder rule — and the solver memory stays zero.
#[test]
fn rk4_mode_is_the_core_rk4_bit_for_bit() {
    use faultpid::integrators::rk4;
    let (setup, info) = paper();
    let mut values = info.start_values();
    values[INTEGRATOR] = 2.0;
    values[FA + 8] = 1.0;
    let plant = core_of(Plant::configure(&setup, &values).unwrap());
    let input = cosim::HeldInput {
        u: nalgebra::Vector3::new(2.0, 9.81 * 3.5 + 1.0, 1.5),
        phi: faultpid::faults::FaultVector::<f64, 3>::from_columns(&[
            nalgebra::Vector3::zeros(),
            nalgebra::Vector3::zeros(),
            nalgebra::Vector3::new(0.0, 0.0, 0.3),
        ]),
    };
    let mut memory = vec![0.0; cosim::memory_len(3)];
    let x0 = cosim::PlantState::<3>::zeros();
    // H = 3h: three RK4 steps of h.
    let fmu = cosim::advance(&plant, &mut memory, x0, &input, 3e-3).unwrap();
    let mut core = x0;
    for _ in 0..3 {
        core = rk4::step(&plant, &core, &input, 1e-3, None);
    }
    assert_eq!(fmu, core);
    // H = 2.5h: two steps of h, then one of the remainder.
    let fmu = cosim::advance(&plant, &mut memory, core, &input, 2.5e-3).unwrap();
    let mut expected = core;
    for _ in 0..2 {
        expected = rk4::step(&plant, &expected, &input, 1e-3, None);
    }
    expected = rk4::step(&plant, &expected, &input, 2.5e-3 - 2.0 * 1e-3, None);
    assert_eq!(fmu, expected);
    assert!(memory.iter().all(|&m| m == 0.0), "memory unused in mode 2");
    // AB4 (mode 1) differs after its start-up.
    let ab4 = core_of(
        Plant::configure(&setup, &{
            let mut v = values.clone();
            v[INTEGRATOR] = 1.0;
            v
        })
        .unwrap(),
    );
    let mut memory = vec![0.0; cosim::memory_len(3)];
    let a = cosim::advance(&ab4, &mut memory, x0, &input, 10e-3).unwrap();
    let mut memory = vec![0.0; cosim::memory_len(3)];
    let r = cosim::advance(&plant, &mut memory, x0, &input, 10e-3).unwrap();
    assert_ne!(a, r);
}

/// The robot comes from `resources/robot.json`: the file the packaging writes gives the same
/// setup back, its content is covered by the GUID, and a missing, corrupt or invalid file is an
/// error naming it (fmi2Instantiate logs it and returns NULL, see tests/ffi.rs).
#[test]
fn robot_description_is_read_from_the_resources() {
    let dir = tempfile_dir("robot");
    let (setup, info) = paper();
    let files = Plant::resource_files(&setup);
    assert_eq!(files.len(), 1);
    assert_eq!(files[0].0, "robot.json");
    std::fs::write(dir.join("robot.json"), &files[0].1).unwrap();
    let back = Plant::setup(&Resources::at(&dir)).unwrap();
    assert_eq!(back, setup);
    assert_eq!(Plant::info(&back), info);
    // Another robot constant: other start values and another GUID.
    let heavier = files[0].1.replace("\"m3\": 1.0", "\"m3\": 1.5");
    assert_ne!(heavier, files[0].1);
    std::fs::write(dir.join("robot.json"), &heavier).unwrap();
    let other = Plant::setup(&Resources::at(&dir)).unwrap();
    let other_info = Plant::info(&other);
    assert_eq!(other_info.variables[L.robot() + 4].start, Some(1.5));
    assert_ne!(
        xml::model_description::<Plant>(&other, &other_info).1,
        xml::model_description::<Plant>(&setup, &info).1
    );
    for (content, needle) in [
        (None, "resources/robot.json is missing"),
        (
            Some("{\"model\": \"cylindrical\", \"L2\": "),
            "not a valid description",
        ),
        (Some("{\"model\": \"scara\"}"), "not a valid description"),
        (Some("{\"model\": \"cylindrical\", \"m2\": -1}"), "m2"),
    ] {
        match content {
            None => std::fs::remove_file(dir.join("robot.json")).unwrap(),
            Some(c) => std::fs::write(dir.join("robot.json"), c).unwrap(),
        }
        let e = Plant::setup(&Resources::at(&dir)).unwrap_err();
        assert!(e.contains(needle), "{content:?}: {e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn tempfile_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "faultpid-plant-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

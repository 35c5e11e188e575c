//! The faults FMU's model description: committed = generated; the variable table's layout.

use faultpid_faults::*;
use fmi2_layer::{Model, Resources, describe};

#[test]
fn committed_model_description_is_what_the_code_generates() {
    let committed = include_str!("../../../modelDescription/faultpid_faults.xml");
    let generated = describe::default_model_description::<Faults>().unwrap();
    assert!(
        committed == generated,
        "modelDescription/faultpid_faults.xml is stale: run scripts/update-model-descriptions.sh"
    );
}

#[test]
fn layout_matches_the_table() {
    let setup = Faults::setup(&Resources::none()).unwrap();
    let info = Faults::info(&setup);
    let l = setup.layout;
    assert_eq!(info.variables.len(), l.len());
    assert_eq!(info.variables[l.table()].name, "table");
    assert_eq!(info.variables[l.phi()].name, "phi_p[1]");
    assert_eq!(info.variables[l.phi() + 8].name, "phi_a[3]");
    assert_eq!(
        info.variables[l.block(Block::Drift) + 4].name,
        "phi_v_drift[2]"
    );
    assert_eq!(
        info.variables[l.block(Block::NoiseSeed)].name,
        "phi_p_noise_seed[1]"
    );
    assert!(info.states.is_empty());
}

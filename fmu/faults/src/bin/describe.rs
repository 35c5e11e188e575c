//! Writes the faults FMU's modelDescription.xml, resources (robot.json, faults.csv) and
//! documentation.
fn main() {
    std::process::exit(fmi2_layer::describe::main::<faultpid_faults::Faults>());
}

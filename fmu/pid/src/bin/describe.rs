//! Writes the PID FMU's modelDescription.xml, resources/defaults.txt and documentation.
fn main() {
    std::process::exit(fmi2_layer::describe::main::<faultpid_pid::Pid>());
}

//! The robot an FMU instance runs, shared by the plant and PID crates (included by both with
//! `#[path]`): read from `resources/robot.json` (the core's serialised
//! [`RobotDescription`]) at `fmi2Instantiate` (and by the describe binary from
//! `--resources DIR`), so one binary serves every robot of 1 to [`MAX_DOF`] joints; the paper's
//! robot when the importer gives no resource location. A missing, corrupt or invalid file is an
//! error naming it.

use faultpid::config::Config;
use faultpid::robot::JointKind;
pub use faultpid::robot::{MAX_DOF, RobotDescription};
use fmi2_layer::Resources;

/// Name of the robot description inside `resources/`.
pub const ROBOT_FILE: &str = "robot.json";

/// The paper's robot (the compiled default).
pub fn default_robot() -> RobotDescription {
    Config::default().robot_description()
}

/// The robot of an FMU's resources (the paper's robot when there is no resource directory).
pub fn load(resources: &Resources) -> Result<RobotDescription, String> {
    let robot = resources
        .read_json::<RobotDescription>(ROBOT_FILE)?
        .unwrap_or_else(default_robot);
    robot
        .validate()
        .map_err(|e| format!("resources/{ROBOT_FILE}: {e}"))?;
    let n = robot.dof();
    if !(1..=MAX_DOF).contains(&n) {
        return Err(format!(
            "resources/{ROBOT_FILE}: the robot has {n} joints; the FMU serves 1 to {MAX_DOF}"
        ));
    }
    Ok(robot)
}

/// The canonical text of `resources/robot.json` for a robot (what the packaging writes and
/// what the GUID covers).
pub fn canonical_json(robot: &RobotDescription) -> String {
    let mut text =
        serde_json::to_string_pretty(robot).expect("a robot description serialises to JSON");
    text.push('\n');
    text
}
/// The joints of a robot as the variable tables name them.
#[derive(Debug, Clone, PartialEq)]
pub struct Joints {
    /// Kind of every joint.
    pub kinds: Vec<JointKind>,
    /// Name of every joint (URDF joint names).
    pub names: Vec<String>,
}

impl Joints {
    /// The joints of `robot`.
    pub fn of(robot: &RobotDescription) -> Joints {
        Joints {
            kinds: robot.joint_kinds(),
            names: robot.joint_names(),
        }
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        self.kinds.len()
    }

    /// `joint 2 'shoulder_lift_joint' (revolute)` for the joint of index `j` (0-based).
    pub fn label(&self, j: usize) -> String {
        let kind = match self.kinds[j] {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        format!("joint {} '{}' ({kind})", j + 1, self.names[j])
    }

    /// Units of the joint positions.
    pub fn position_units(&self) -> Vec<&'static str> {
        self.kinds.iter().map(|k| k.position_unit()).collect()
    }

    /// Units of the joint velocities.
    pub fn velocity_units(&self) -> Vec<&'static str> {
        self.kinds.iter().map(|k| k.velocity_unit()).collect()
    }

    /// Units of the generalised forces.
    pub fn effort_units(&self) -> Vec<&'static str> {
        self.kinds.iter().map(|k| k.effort_unit()).collect()
    }
}

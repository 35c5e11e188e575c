//! # faultpid_pid — the fault-aware PID FMU
//!
//! The controller of SPEC §2 as an FMI 2.0 model core for [`fmi2_layer`], using the core
//! library's [`faultpid::controller::FaultAwarePid`]:
//! `u = −KP(q_meas − q_ref) − KD·qdot_meas − KI·ups + g(q_meas)`, `der(ups) = q_meas − q_ref`.
//! The robot whose gravity it compensates is the one of `resources/robot.json` (the paper's by
//! default), the same description the plant FMU carries; one binary serves 1 to 7 joints, the
//! run-time `n` selecting the monomorphisation of the generic core [`PidCore`]`<R, N>` ([`Pid`]).
//! It sees only the sensor readings, so gravity is compensated with the measured position
//! (for the cylindrical robot `g` is constant and this equals `g(q)`). `u` has direct
//! feedthrough: after inputs are set, outputs reflect them. In co-simulation the integral state
//! is advanced exactly under the held inputs, `ups(t + H) = ups(t) + H·(q_meas − q_ref)`.

#[path = "../../shared/robot_resource.rs"]
pub mod robot_resource;
mod table;

use faultpid::controller::{FaultAwarePid, Gains};
use faultpid::robot::{Manipulator, Robot};
use fmi2_layer::{Model, ModelInfo, Resources, Scalar};
use nalgebra::SVector;
use robot_resource::RobotDescription;
pub use table::*;

/// The configured controller of `N` joints for the robot model `R`.
#[derive(Debug, Clone)]
pub struct PidCore<R, const N: usize> {
    /// Robot model used for gravity compensation.
    pub robot: R,
    /// Gains.
    pub gains: Gains<f64, N>,
    /// Set-point.
    pub q_ref: SVector<f64, N>,
    /// Value references.
    pub layout: Layout,
}

fn vector<D: Scalar, const N: usize>(v: &[D], at: usize) -> SVector<D, N> {
    SVector::<D, N>::from_column_slice(&v[at..at + N])
}

impl<R: Manipulator<N>, const N: usize> PidCore<R, N> {
    /// The controller for `robot` with the gains and set-point in `v`; every gain must be > 0.
    pub fn new(robot: R, layout: Layout, v: &[f64]) -> Result<Self, String> {
        debug_assert_eq!(layout.n, N);
        for (name, at, what) in [
            ("KP", layout.kp(), "KP"),
            ("KD", layout.kd(), "KD"),
            ("KI", layout.ki(), "KI"),
        ] {
            for j in 0..N {
                let k = v[at + j];
                if !(k.is_finite() && k > 0.0) {
                    return Err(format!(
                        "invalid parameter: `{name}[{}]` must be > 0 (a gain of the positive diagonal {what}), got {k}",
                        j + 1
                    ));
                }
            }
        }
        Ok(PidCore {
            robot,
            gains: Gains::new(
                vector(v, layout.kp()),
                vector(v, layout.kd()),
                vector(v, layout.ki()),
            ),
            q_ref: vector(v, layout.q_ref()),
            layout,
        })
    }

    fn controller(&self) -> FaultAwarePid<'_, R, N> {
        FaultAwarePid {
            robot: &self.robot,
            gains: self.gains,
            q_ref: self.q_ref,
        }
    }

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        let l = self.layout;
        let q_meas = vector::<D, N>(v, l.q_meas());
        let qdot_meas = vector::<D, N>(v, l.qdot_meas());
        let ups = vector::<D, N>(v, l.ups());
        let pid = self.controller();
        let u = pid.torque(&self.gains.lift::<D>(), &q_meas, &qdot_meas, &ups);
        let rate = pid.integrator_rate(&q_meas);
        v[l.u()..l.u() + N].copy_from_slice(u.as_slice());
        v[l.der_ups()..l.der_ups() + N].copy_from_slice(rate.as_slice());
    }

    fn cs_step(&self, v: &mut [f64], step: f64) {
        let l = self.layout;
        let rate = self
            .controller()
            .integrator_rate(&vector::<f64, N>(v, l.q_meas()));
        for j in 0..N {
            v[l.ups() + j] += step * rate[j];
        }
    }
}

/// The controller of an instance: the generic core monomorphised for the robot's joint count (the
/// run-time n of `resources/robot.json` selects the variant).
// One value per instance, built at initialization and never moved in a hot loop: the size
// difference between the 1-joint and 7-joint variants costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Pid {
    /// 1 joint.
    D1(PidCore<Robot<1>, 1>),
    /// 2 joints.
    D2(PidCore<Robot<2>, 2>),
    /// 3 joints.
    D3(PidCore<Robot<3>, 3>),
    /// 4 joints.
    D4(PidCore<Robot<4>, 4>),
    /// 5 joints.
    D5(PidCore<Robot<5>, 5>),
    /// 6 joints.
    D6(PidCore<Robot<6>, 6>),
    /// 7 joints.
    D7(PidCore<Robot<7>, 7>),
}

/// Run `$body` with `$p` bound to the core of whichever variant `$pid` is.
macro_rules! with_core {
    ($pid:expr, $p:ident => $body:expr) => {
        match $pid {
            Pid::D1($p) => $body,
            Pid::D2($p) => $body,
            Pid::D3($p) => $body,
            Pid::D4($p) => $body,
            Pid::D5($p) => $body,
            Pid::D6($p) => $body,
            Pid::D7($p) => $body,
        }
    };
}

macro_rules! from_core {
    ($($v:ident $n:literal),*) => {
        $(impl From<PidCore<Robot<$n>, $n>> for Pid {
            fn from(c: PidCore<Robot<$n>, $n>) -> Self {
                Pid::$v(c)
            }
        })*
    };
}
from_core!(D1 1, D2 2, D3 3, D4 4, D5 5, D6 6, D7 7);

impl Model for Pid {
    type Setup = PidSetup;

    fn setup(resources: &Resources) -> Result<PidSetup, String> {
        Ok(PidSetup::new(robot_resource::load(resources)?))
    }

    fn info(setup: &PidSetup) -> ModelInfo {
        table::info(setup)
    }

    fn resource_files(setup: &PidSetup) -> Vec<(String, String)> {
        vec![(
            robot_resource::ROBOT_FILE.to_string(),
            robot_resource::canonical_json(&setup.robot),
        )]
    }

    fn configure(setup: &PidSetup, v: &[f64]) -> Result<Self, String> {
        let l = setup.layout;
        let robot = match &setup.robot {
            RobotDescription::Cylindrical(p) => {
                let at = l.robot();
                let p = faultpid::robot::CylindricalParams {
                    m2: v[at],
                    m3: v[at + 1],
                    g: v[at + 2],
                    ..*p
                };
                let robot = RobotDescription::Cylindrical(p);
                robot
                    .validate()
                    .map_err(|e| format!("invalid parameter: {e}"))?;
                robot
            }
            urdf => urdf.clone(),
        };
        faultpid::with_dof!(l.n, N => {
            let model = robot.build::<N>().map_err(|e| format!("invalid robot: {e}"))?;
            Ok(Pid::from(PidCore::<Robot<N>, N>::new(model, l, v)?))
        }, else Err(format!(
            "the robot has {} joints; the FMU serves 1 to {}",
            l.n,
            robot_resource::MAX_DOF
        )))
    }

    fn initialize(&self, _v: &mut [f64]) {}

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        with_core!(self, p => p.calculate(v))
    }

    fn cs_memory_len(_setup: &PidSetup) -> usize {
        0
    }

    fn cs_reset(&self, _memory: &mut [f64]) {}

    fn cs_step(
        &self,
        _memory: &mut [f64],
        v: &mut [f64],
        _time: f64,
        step: f64,
    ) -> Result<(), String> {
        with_core!(self, p => p.cs_step(v, step));
        Ok(())
    }
}

fmi2_layer::export_fmi2!(crate::Pid);

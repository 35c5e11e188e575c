//! # faultpid_plant — the robot plant FMU
//!
//! The robot of `resources/robot.json` (the paper's 3-DOF cylindrical robot of SPEC §1 by
//! default) with the sensor/actuator fault channels of SPEC §2, as an FMI 2.0 model core for
//! [`fmi2_layer`]. One binary serves every robot of 1 to 7 joints: the joint count, kinds and
//! names come from the robot description at `fmi2Instantiate` ([`PlantSetup`]), the variable
//! table is sized to them ([`Layout`]), and the run-time `n` selects the monomorphisation of the
//! generic core [`PlantCore`]`<R, N>` ([`Plant`]). The equations are the core library's
//! ([`faultpid::robot::Manipulator::forward_dynamics`], [`faultpid::faults::FaultChannels`]), so
//! the dynamics exist once in the project. States `q`, `q'`; inputs the commanded force `u` and
//! the fault signals `φp, φv, φa`; outputs the true state and the sensor readings.
//!
//! Co-simulation integrates at the internal step `h` with the integrator that the Integer
//! parameter `integrator` selects: `1` (default) the core's AB4 (RK4 start-up), `2` the core's
//! classical RK4 with the inputs held over each step (one-step, so the co-simulation is exactly
//! the sampled-data loop of the master). See [`cosim`] for both and for the rule on communication
//! steps that are not multiples of `h`. `integrator` is stored in the same value array as the
//! Reals (as an exact `f64`), set with `fmi2SetInteger` before initialization ends, and
//! validated here in [`Model::configure`].

pub mod cosim;
#[path = "../../shared/robot_resource.rs"]
pub mod robot_resource;
mod table;

use faultpid::faults::{FaultChannels, FaultVector};
use faultpid::robot::{Manipulator, Robot};
use fmi2_layer::{Model, ModelInfo, Resources, Scalar};
use nalgebra::{SMatrix, SVector};
use robot_resource::RobotDescription;
pub use table::*;

/// The configured plant of `N` joints on the robot model `R`: robot, fault channels, internal
/// co-simulation step and integrator, and where its variables are.
#[derive(Debug, Clone)]
pub struct PlantCore<R, const N: usize> {
    /// The robot.
    pub robot: R,
    /// Fault channels Fp, Fv, Fa.
    pub channels: FaultChannels<N>,
    /// Internal step of co-simulation \[s\].
    pub h: f64,
    /// Co-simulation integrator (parameter `integrator`).
    pub integrator: cosim::Integrator,
    /// Value references.
    pub layout: Layout,
}

/// The `N` values at `at`.
fn vector<D: Scalar, const N: usize>(v: &[D], at: usize) -> SVector<D, N> {
    SVector::<D, N>::from_column_slice(&v[at..at + N])
}

/// The row-major `N×N` matrix at `at`.
fn matrix<const N: usize>(v: &[f64], at: usize) -> SMatrix<f64, N, N> {
    SMatrix::<f64, N, N>::from_fn(|i, j| v[at + N * i + j])
}

impl<R: Manipulator<N>, const N: usize> PlantCore<R, N> {
    /// The plant on `robot` with the parameters in `v` (fault channels, `h`, `integrator`).
    pub fn new(robot: R, layout: Layout, v: &[f64]) -> Result<Self, String> {
        debug_assert_eq!(layout.n, N);
        let h = v[layout.h()];
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "invalid parameter: `h` must be > 0 (the internal co-simulation step), got {h}"
            ));
        }
        Ok(PlantCore {
            robot,
            channels: FaultChannels::new(
                matrix(v, layout.fp()),
                matrix(v, layout.fv()),
                matrix(v, layout.fa()),
            ),
            h,
            integrator: cosim::Integrator::from_value(v[layout.integrator()])?,
            layout,
        })
    }

    /// The fault vector `[φp, φv, φa]` of the inputs.
    fn faults<D: Scalar>(&self, v: &[D]) -> FaultVector<D, N> {
        let l = &self.layout;
        FaultVector::<D, N>::from_columns(&[
            vector(v, l.phi_p()),
            vector(v, l.phi_v()),
            vector(v, l.phi_a()),
        ])
    }

    /// Joint accelerations under the force `u` and faults `phi`.
    #[inline]
    pub fn acceleration<D: Scalar>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        u: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> SVector<D, N> {
        let applied = u + self.channels.actuator_fault(phi);
        self.robot.forward_dynamics(q, qdot, &applied)
    }

    fn initialize(&self, v: &mut [f64]) {
        let l = &self.layout;
        v.copy_within(l.q0()..l.q0() + N, l.q());
        v.copy_within(l.qdot0()..l.qdot0() + N, l.qdot());
    }

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        let l = self.layout;
        let q = vector::<D, N>(v, l.q());
        let qdot = vector::<D, N>(v, l.qdot());
        let u = vector::<D, N>(v, l.u());
        let phi = self.faults(v);
        let q_meas = self.channels.measured_position(&q, &phi);
        let qdot_meas = self.channels.measured_velocity(&qdot, &phi);
        let qddot = self.acceleration(&q, &qdot, &u, &phi);
        v[l.q_meas()..l.q_meas() + N].copy_from_slice(q_meas.as_slice());
        v[l.qdot_meas()..l.qdot_meas() + N].copy_from_slice(qdot_meas.as_slice());
        v[l.der_q()..l.der_q() + N].copy_from_slice(qdot.as_slice());
        v[l.der_qdot()..l.der_qdot() + N].copy_from_slice(qddot.as_slice());
    }

    /// The held inputs of the values `v`.
    pub fn held_input(&self, v: &[f64]) -> cosim::HeldInput<N> {
        cosim::HeldInput {
            u: vector(v, self.layout.u()),
            phi: self.faults(v),
        }
    }

    fn cs_step(&self, memory: &mut [f64], v: &mut [f64], step: f64) -> Result<(), String> {
        let l = self.layout;
        let input = self.held_input(v);
        let x = cosim::PlantState::<N>::from_columns(&[vector(v, l.q()), vector(v, l.qdot())]);
        let x = cosim::advance(self, memory, x, &input, step)?;
        let (q, qdot) = x.as_slice().split_at(N);
        v[l.q()..l.q() + N].copy_from_slice(q);
        v[l.qdot()..l.qdot() + N].copy_from_slice(qdot);
        Ok(())
    }
}

/// The plant of an instance: the generic core monomorphised for the robot's joint count (the
/// run-time n of `resources/robot.json` selects the variant).
// One value per instance, built at initialization and never moved in a hot loop: the size
// difference between the 1-joint and 7-joint variants costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Plant {
    /// 1 joint.
    D1(PlantCore<Robot<1>, 1>),
    /// 2 joints.
    D2(PlantCore<Robot<2>, 2>),
    /// 3 joints.
    D3(PlantCore<Robot<3>, 3>),
    /// 4 joints.
    D4(PlantCore<Robot<4>, 4>),
    /// 5 joints.
    D5(PlantCore<Robot<5>, 5>),
    /// 6 joints.
    D6(PlantCore<Robot<6>, 6>),
    /// 7 joints.
    D7(PlantCore<Robot<7>, 7>),
}

/// Run `$body` with `$p` bound to the core of whichever variant `$plant` is.
macro_rules! with_core {
    ($plant:expr, $p:ident => $body:expr) => {
        match $plant {
            Plant::D1($p) => $body,
            Plant::D2($p) => $body,
            Plant::D3($p) => $body,
            Plant::D4($p) => $body,
            Plant::D5($p) => $body,
            Plant::D6($p) => $body,
            Plant::D7($p) => $body,
        }
    };
}

macro_rules! from_core {
    ($($v:ident $n:literal),*) => {
        $(impl From<PlantCore<Robot<$n>, $n>> for Plant {
            fn from(c: PlantCore<Robot<$n>, $n>) -> Self {
                Plant::$v(c)
            }
        })*
    };
}
from_core!(D1 1, D2 2, D3 3, D4 4, D5 5, D6 6, D7 7);

impl Model for Plant {
    type Setup = PlantSetup;

    fn setup(resources: &Resources) -> Result<PlantSetup, String> {
        Ok(PlantSetup::new(robot_resource::load(resources)?))
    }

    fn info(setup: &PlantSetup) -> ModelInfo {
        table::info(setup)
    }

    fn resource_files(setup: &PlantSetup) -> Vec<(String, String)> {
        vec![(
            robot_resource::ROBOT_FILE.to_string(),
            robot_resource::canonical_json(&setup.robot),
        )]
    }

    fn configure(setup: &PlantSetup, v: &[f64]) -> Result<Self, String> {
        let l = setup.layout;
        let robot = match &setup.robot {
            RobotDescription::Cylindrical(_) => {
                let at = l.robot();
                let p = table::cylindrical_from(&v[at..at + CYLINDRICAL_PARAMETERS.len()]);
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
            Ok(Plant::from(PlantCore::<Robot<N>, N>::new(model, l, v)?))
        }, else Err(format!(
            "the robot has {} joints; the FMU serves 1 to {}",
            l.n,
            robot_resource::MAX_DOF
        )))
    }

    fn initialize(&self, v: &mut [f64]) {
        with_core!(self, p => p.initialize(v))
    }

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        with_core!(self, p => p.calculate(v))
    }

    fn cs_memory_len(setup: &PlantSetup) -> usize {
        cosim::memory_len(setup.layout.n)
    }

    fn cs_reset(&self, memory: &mut [f64]) {
        memory.fill(0.0);
    }

    fn cs_step(
        &self,
        memory: &mut [f64],
        v: &mut [f64],
        _time: f64,
        step: f64,
    ) -> Result<(), String> {
        with_core!(self, p => p.cs_step(memory, v, step))
    }
}

fmi2_layer::export_fmi2!(crate::Plant);

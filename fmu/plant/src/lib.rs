//! # faultpid_plant — the robot plant FMU
//!
//! The 3-DOF cylindrical robot of SPEC §1 with the sensor/actuator fault channels of SPEC §2, as
//! an FMI 2.0 model core for [`fmi2_layer`]. The equations are the core library's
//! ([`faultpid::robot::Manipulator::forward_dynamics`], [`faultpid::faults::FaultChannels`]), so
//! the dynamics exist once in the project. States `q`, `q'`; inputs the commanded force `u` and
//! the fault signals `φp, φv, φa`; outputs the true state and the sensor readings.
//!
//! Co-simulation integrates at the internal step `h` with the integrator that the Integer
//! parameter `integrator` selects: `1` (default) the core's AB4 (RK4 start-up), `2` the core's
//! classical RK4 with the inputs held over each step (one-step, so the co-simulation is exactly
//! the sampled-data loop of the master). See [`cosim`] for both and for the rule on communication
//! steps that are not multiples of `h`. `integrator` is the layer's first Integer variable: it is
//! stored in the same value array as the Reals (as an exact `f64`), set with
//! `fmi2SetInteger` before initialization ends, and validated here in [`Model::configure`].

pub mod cosim;
mod table;

use faultpid::faults::{FaultChannels, FaultVector};
use faultpid::robot::{CylindricalParams, CylindricalRobot, Manipulator};
use fmi2_layer::{Model, ModelInfo, Scalar};
use nalgebra::{SMatrix, SVector};
pub use table::*;

/// The configured plant: robot constants, fault channels, internal co-simulation step.
#[derive(Debug, Clone, Copy)]
pub struct Plant {
    /// The robot.
    pub robot: CylindricalRobot,
    /// Fault channels Fp, Fv, Fa.
    pub channels: FaultChannels<3>,
    /// Internal step of co-simulation [s].
    pub h: f64,
    /// Co-simulation integrator (parameter `integrator`).
    pub integrator: cosim::Integrator,
}

fn vec3<D: Scalar>(v: &[D], at: usize) -> SVector<D, 3> {
    SVector::<D, 3>::from_column_slice(&v[at..at + 3])
}

fn matrix(v: &[f64], at: usize) -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::from_fn(|i, j| v[at + 3 * i + j])
}

impl Plant {
    /// The fault vector `[φp, φv, φa]` of the inputs.
    fn faults<D: Scalar>(v: &[D]) -> FaultVector<D, 3> {
        FaultVector::<D, 3>::from_columns(&[vec3(v, PHI_P), vec3(v, PHI_V), vec3(v, PHI_A)])
    }

    /// Joint accelerations under the force `u` and faults `phi`.
    #[inline]
    pub fn acceleration<D: Scalar>(
        &self,
        q: &SVector<D, 3>,
        qdot: &SVector<D, 3>,
        u: &SVector<D, 3>,
        phi: &FaultVector<D, 3>,
    ) -> SVector<D, 3> {
        let applied = u + self.channels.actuator_fault(phi);
        self.robot.forward_dynamics(q, qdot, &applied)
    }
}

impl Model for Plant {
    fn info() -> ModelInfo {
        table::info()
    }

    fn configure(v: &[f64]) -> Result<Self, String> {
        let mut config = faultpid::config::Config::default();
        config.robot.cylindrical = CylindricalParams {
            l2: v[L2],
            l3: v[L3],
            la: v[LA],
            m2: v[M2],
            m3: v[M3],
            i1: v[I1],
            g: v[G],
        };
        let rows = |at: usize| {
            let m = matrix(v, at);
            (0..3).map(|i| (0..3).map(|j| m[(i, j)]).collect()).collect()
        };
        config.channels.fp = rows(FP);
        config.channels.fv = rows(FV);
        config.channels.fa = rows(FA);
        config.initial.q0 = v[Q0..Q0 + 3].to_vec();
        config.initial.qdot0 = v[QDOT0..QDOT0 + 3].to_vec();
        config
            .validate()
            .map_err(|e| format!("invalid parameter: {e}"))?;
        if !(v[H].is_finite() && v[H] > 0.0) {
            return Err(format!(
                "invalid parameter: `h` must be > 0 (the internal co-simulation step), got {}",
                v[H]
            ));
        }
        let integrator = cosim::Integrator::from_value(v[INTEGRATOR])?;
        Ok(Plant {
            robot: CylindricalRobot::new(config.robot.cylindrical),
            channels: config.fault_channels(),
            h: v[H],
            integrator,
        })
    }

    fn initialize(&self, v: &mut [f64]) {
        v.copy_within(Q0..Q0 + 3, Q);
        v.copy_within(QDOT0..QDOT0 + 3, QDOT);
    }

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        let q = vec3(v, Q);
        let qdot = vec3(v, QDOT);
        let u = vec3(v, U);
        let phi = Self::faults(v);
        let q_meas = self.channels.measured_position(&q, &phi);
        let qdot_meas = self.channels.measured_velocity(&qdot, &phi);
        let qddot = self.acceleration(&q, &qdot, &u, &phi);
        v[Q_MEAS..Q_MEAS + 3].copy_from_slice(q_meas.as_slice());
        v[QDOT_MEAS..QDOT_MEAS + 3].copy_from_slice(qdot_meas.as_slice());
        v[DER_Q..DER_Q + 3].copy_from_slice(qdot.as_slice());
        v[DER_QDOT..DER_QDOT + 3].copy_from_slice(qddot.as_slice());
    }

    fn cs_memory_len() -> usize {
        cosim::MEMORY_LEN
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
        let input = cosim::HeldInput {
            u: vec3(v, U),
            phi: Self::faults(v),
        };
        let x = SMatrix::<f64, 3, 2>::from_columns(&[vec3(v, Q), vec3(v, QDOT)]);
        let x = cosim::advance(self, memory, x, &input, step)?;
        let (q, qdot) = x.as_slice().split_at(3);
        v[Q..Q + 3].copy_from_slice(q);
        v[QDOT..QDOT + 3].copy_from_slice(qdot);
        Ok(())
    }
}

fmi2_layer::export_fmi2!(crate::Plant);

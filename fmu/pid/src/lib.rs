//! # faultpid_pid — the fault-aware PID FMU
//!
//! The controller of SPEC §2 as an FMI 2.0 model core for [`fmi2_layer`], using the core
//! library's [`faultpid::controller::FaultAwarePid`]:
//! `u = −KP(q_meas − q_ref) − KD·qdot_meas − KI·ups + g(q_meas)`, `der(ups) = q_meas − q_ref`.
//! It sees only the sensor readings, so gravity is compensated with the measured position
//! (for the cylindrical robot `g` is constant and this equals `g(q)`). `u` has direct
//! feedthrough: after inputs are set, outputs reflect them. In co-simulation the integral state
//! is advanced exactly under the held inputs, `ups(t + H) = ups(t) + H·(q_meas − q_ref)`.

mod table;

use faultpid::controller::{FaultAwarePid, Gains};
use faultpid::robot::{CylindricalParams, CylindricalRobot};
use fmi2_layer::{Model, ModelInfo, Scalar};
use nalgebra::SVector;
pub use table::*;

/// The configured controller.
#[derive(Debug, Clone, Copy)]
pub struct Pid {
    /// Robot model used for gravity compensation (only m2, m3, g matter for it).
    pub robot: CylindricalRobot,
    /// Gains.
    pub gains: Gains<f64, 3>,
    /// Set-point.
    pub q_ref: SVector<f64, 3>,
}

fn vec3<D: Scalar>(v: &[D], at: usize) -> SVector<D, 3> {
    SVector::<D, 3>::from_column_slice(&v[at..at + 3])
}

impl Pid {
    fn controller(&self) -> FaultAwarePid<'_, CylindricalRobot, 3> {
        FaultAwarePid {
            robot: &self.robot,
            gains: self.gains,
            q_ref: self.q_ref,
        }
    }
}

impl Model for Pid {
    fn info() -> ModelInfo {
        table::info()
    }

    fn configure(v: &[f64]) -> Result<Self, String> {
        let mut config = faultpid::config::Config::default();
        let a = |at: usize| v[at..at + 3].to_vec();
        config.controller.kp = a(KP);
        config.controller.kd = a(KD);
        config.controller.ki = a(KI);
        config.controller.q_ref = a(Q_REF);
        config.robot.cylindrical = CylindricalParams {
            m2: v[M2],
            m3: v[M3],
            g: v[G],
            ..config.robot.cylindrical
        };
        config
            .validate()
            .map_err(|e| format!("invalid parameter: {e}"))?;
        Ok(Pid {
            robot: CylindricalRobot::new(config.robot.cylindrical),
            gains: config.gains(),
            q_ref: vec3(v, Q_REF),
        })
    }

    fn initialize(&self, _v: &mut [f64]) {}

    fn calculate<D: Scalar>(&self, v: &mut [D]) {
        let q_meas = vec3(v, Q_MEAS);
        let qdot_meas = vec3(v, QDOT_MEAS);
        let ups = vec3(v, UPS);
        let pid = self.controller();
        let u = pid.torque(&self.gains.lift::<D>(), &q_meas, &qdot_meas, &ups);
        let rate = pid.integrator_rate(&q_meas);
        v[U..U + 3].copy_from_slice(u.as_slice());
        v[DER_UPS..DER_UPS + 3].copy_from_slice(rate.as_slice());
    }

    fn cs_memory_len() -> usize {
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
        let rate = self.controller().integrator_rate(&vec3(v, Q_MEAS));
        for j in 0..3 {
            v[UPS + j] += step * rate[j];
        }
        Ok(())
    }
}

fmi2_layer::export_fmi2!(crate::Pid);

//! The one-sample-delay loop (`integrator.method = "sampled-delay"`) against a recursion written
//! here from its definition, on the robot's own forward dynamics and fault channels (not the
//! closed-loop code under test): the plant steps by classical RK4 under the command that the PID
//! computed from the readings one sample earlier with its present integral (zero over the first
//! step), and the integral moves by τ times the present reading's error.

use faultpid::config::{Config, vector};
use faultpid::faults::{ChannelGroup, FaultSpec};
use faultpid::integrators::Method;
use faultpid::robot::Manipulator;
use nalgebra::{SVector, Vector3};

type V = SVector<f64, 3>;

#[test]
fn the_delay_loop_is_the_recursion_of_its_definition() {
    let mut config = Config {
        faults: vec![
            FaultSpec::Bias {
                channel: "p1".into(),
                value: 0.05,
                onset: 0.0,
            },
            FaultSpec::Drift {
                channel: "v2".into(),
                rate: 0.4,
                onset: 0.1,
            },
            FaultSpec::Bias {
                channel: "a3".into(),
                value: 3.0,
                onset: 0.2,
            },
        ],
        ..Config::default()
    };
    config.channels.fa = (0..3)
        .map(|i| (0..3).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    config.horizon.tf = 0.5;
    config.horizon.steps = 500;
    config.integrator.method = Method::SampledDelay;
    let case = config.case::<3>();
    let trajectory = case
        .simulate(&mut config.fault_process::<3>().unwrap(), |_| {})
        .unwrap();

    let robot = config.robot::<3>();
    let channels = config.fault_channels();
    let (kp, kd, ki) = (
        vector::<3>(&config.controller.kp),
        vector::<3>(&config.controller.kd),
        vector::<3>(&config.controller.ki),
    );
    let q_ref = vector::<3>(&config.controller.q_ref);
    let tau = config.horizon.tf / config.horizon.steps as f64;
    let (mut q, mut qdot, mut ups) = (
        vector::<3>(&config.initial.q0),
        vector::<3>(&config.initial.qdot0),
        V::zeros(),
    );
    let mut before: Option<(V, V)> = None;
    let mut worst_state: f64 = 0.0;
    let mut worst_command: f64 = 0.0;
    for i in 0..config.horizon.steps {
        let x = &trajectory.states[i];
        let expected = [q - q_ref, qdot, ups];
        for (c, e) in expected.iter().enumerate() {
            let scale = e.amax().max(1.0);
            worst_state = worst_state.max((x.column(c) - e).amax() / scale);
        }
        let phi = &trajectory.faults[i];
        let q_meas = q + channels.matrix(ChannelGroup::Position) * phi.column(0);
        let qdot_meas = qdot + channels.matrix(ChannelGroup::Velocity) * phi.column(1);
        let command = match before {
            None => V::zeros(),
            Some((q_b, qdot_b)) => {
                -(kp.component_mul(&(q_b - q_ref))
                    + kd.component_mul(&qdot_b)
                    + ki.component_mul(&ups))
                    + robot.gravity(&q_b)
            }
        };
        let got = case.signals_at(&trajectory, i).command;
        worst_command = worst_command.max((got - command).amax() / command.amax().max(1.0));
        let applied = command + channels.matrix(ChannelGroup::Actuator) * phi.column(2);
        let f = |q: &V, qdot: &V| (*qdot, robot.forward_dynamics(q, qdot, &applied));
        let (k1q, k1v) = f(&q, &qdot);
        let (k2q, k2v) = f(&(q + k1q * (tau / 2.0)), &(qdot + k1v * (tau / 2.0)));
        let (k3q, k3v) = f(&(q + k2q * (tau / 2.0)), &(qdot + k2v * (tau / 2.0)));
        let (k4q, k4v) = f(&(q + k3q * tau), &(qdot + k3v * tau));
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (tau / 6.0);
        qdot += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (tau / 6.0);
        ups += (q_meas - q_ref) * tau;
        before = Some((q_meas, qdot_meas));
    }
    println!(
        "sampled-delay vs its recursion over {} steps: states {worst_state:.1e}, commands {worst_command:.1e} (relative)",
        config.horizon.steps
    );
    // The same operations in another order (RK4's weights, the integral's update): rounding.
    assert!(worst_state <= 1e-12, "{worst_state}");
    assert!(worst_command <= 1e-12, "{worst_command}");
    // The delay is there: the first command is zero, the second uses the readings of t₀.
    assert_eq!(case.signals_at(&trajectory, 0).command, Vector3::zeros());
    let sampled = {
        let mut c = config.clone();
        c.integrator.method = Method::Sampled;
        let case = c.case::<3>();
        let t = case
            .simulate(&mut c.fault_process::<3>().unwrap(), |_| {})
            .unwrap();
        t.states[config.horizon.steps]
    };
    let moved = (sampled - trajectory.states[config.horizon.steps]).amax();
    println!("final state, sampled vs sampled-delay: {moved:.3e}");
    assert!(moved > 1e-6, "{moved}");
}

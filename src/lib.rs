//! # faultpid
//!
//! Robust PID tuning for robot manipulators whose sensors fail, after Milić, Kasać & Lukas,
//! "Min–Max Optimal Control of Robot Manipulators Affected by Sensor Faults", *Sensors* 2023,
//! 23(4), 1952 — as the project's method document (`docs/method.md`) states it, with its
//! departures from the paper where the paper is inconsistent.
//!
//! The crate is layered bottom-up, one concept per module:
//!
//! | module | concept |
//! |---|---|
//! | [`scalar`] | the scalar type all model code is generic over (f64 or dual numbers) |
//! | [`robot`] | the `Manipulator` trait, the cylindrical 3-DOF robot, serial chains from URDF |
//! | [`faults`] | fault channels Fp, Fv, Fa, fault scenarios φ(t), CSV fault tables |
//! | [`controller`] | the fault-aware PID with gravity compensation |
//! | [`closed_loop`] | robot + sensors + PID as one ODE `x' = f(x, k, φ)` |
//! | [`integrators`] | AB4 (with start-ups), RK4 and the adaptive reference |
//! | [`objective`] | `J_μ(k, φ)` with weights Q, R, Qf |
//! | [`simulation`] | running a case into a trajectory |
//! | [`metrics`] | settling time, peak torque, final error, stability guard |
//! | [`limits`] | joint limits and the limits a trajectory violates |
//! | [`config`] | the TOML configuration, its defaults (the paper's case) and validation |
//! | [`output`] | CSV, JSON and plots, written atomically |
//! | [`packaging`] | FMU archives for a robot and case, the tuned bundle (SSP) of a synthesis |
//! | [`report`] | the summary of a simulation |

pub mod closed_loop;
pub mod config;
pub mod controller;
pub mod faults;
pub mod integrators;
pub mod limits;
pub mod metrics;
pub mod objective;
pub mod output;
pub mod packaging;
pub mod report;
pub mod robot;
pub mod scalar;
pub mod simulation;
pub mod synthesis;

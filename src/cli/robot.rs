//! `faultpid robot`: what the robot model is — joints, bodies, and its dynamics at one state.
//!
//! The way a user checks that a URDF file was read as they meant: the joints of the chain in
//! order (type, axis, limits), the bodies with their merged masses, and `M(q)`, `C(q, q')q' + g(q)`,
//! `g(q)` and `q'' = FD(q, q', u)` at the given state (default zero). `--json` prints the same as
//! JSON with stable keys (`joints`, `joint_details`, `bodies`, `q`, `qdot`, `u`, `M`, `nle`, `g`,
//! `qddot`), which the Pinocchio comparison in the test suite reads.

use super::args::{load_config, parse_joint_values, unsupported_dof};
use anyhow::Result;
use clap::Args;
use faultpid::config::Config;
use faultpid::robot::{JointKind, Manipulator, RobotDescription};
use nalgebra::SVector;
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `faultpid robot`.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Config file (TOML) whose `[robot]` section selects the robot (default: the paper's robot).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Joint positions `a,b,…` (one per joint; default 0).
    #[arg(long, value_name = "A,B,…", allow_hyphen_values = true)]
    q: Option<String>,
    /// Joint velocities (default 0).
    #[arg(long, value_name = "A,B,…", allow_hyphen_values = true)]
    qdot: Option<String>,
    /// Generalised joint forces for the forward dynamics (default 0).
    #[arg(long, value_name = "A,B,…", allow_hyphen_values = true)]
    u: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// One joint of the chain, as reported.
#[derive(Debug, Clone, Serialize)]
pub struct JointReport {
    /// Joint name (URDF) or `jointK` (closed-form robot).
    pub name: String,
    /// `revolute`, `continuous` or `prismatic`.
    #[serde(rename = "type")]
    pub joint_type: String,
    /// Axis in the joint frame (URDF robots).
    pub axis: Option<[f64; 3]>,
    /// Lower position limit [rad or m].
    pub lower: Option<f64>,
    /// Upper position limit.
    pub upper: Option<f64>,
    /// Effort limit [N·m or N].
    pub effort: Option<f64>,
    /// Velocity limit [rad/s or m/s].
    pub velocity: Option<f64>,
    /// Viscous damping [N·m·s/rad or N·s/m] (enters the dynamics).
    pub damping: f64,
    /// Coulomb friction (read, not modelled).
    pub friction: f64,
}

/// One body: what a movable joint carries after merging.
#[derive(Debug, Clone, Serialize)]
pub struct BodyReport {
    /// The joint that moves it.
    pub joint: String,
    /// The links merged into it.
    pub links: Vec<String>,
    /// Its mass [kg] (`None`: the closed-form robot's link 1, whose mass does not enter).
    pub mass: Option<f64>,
}

/// The whole report (`--json`).
#[derive(Debug, Clone, Serialize)]
pub struct RobotReport {
    /// `cylindrical` or `urdf`.
    pub model: String,
    /// The URDF file, if any.
    pub urdf: Option<PathBuf>,
    /// Number of joints.
    pub dof: usize,
    /// Joint names in order.
    pub joints: Vec<String>,
    /// Type, axis, limits of every joint.
    pub joint_details: Vec<JointReport>,
    /// Bodies and their masses.
    pub bodies: Vec<BodyReport>,
    /// Gravity [m/s²] in the base frame (URDF robots).
    pub gravity: Option<[f64; 3]>,
    /// Warnings from reading the robot (e.g. friction not modelled).
    pub warnings: Vec<String>,
    /// The state: `q`.
    pub q: Vec<f64>,
    /// `q'`.
    pub qdot: Vec<f64>,
    /// `u`.
    pub u: Vec<f64>,
    /// `M(q)` as rows.
    #[serde(rename = "M")]
    pub inertia: Vec<Vec<f64>>,
    /// `C(q, q')q' + g(q)`.
    pub nle: Vec<f64>,
    /// `g(q)`.
    pub g: Vec<f64>,
    /// `q'' = M⁻¹(u − C q' − g − D q')`.
    pub qddot: Vec<f64>,
}

/// Run `faultpid robot`.
pub fn run(args: RobotArgs) -> Result<()> {
    let config = load_config(args.config.as_deref())?;
    let n = config.dof();
    let state = |flag: &str, v: &Option<String>| -> Result<Vec<f64>> {
        match v {
            Some(text) => parse_joint_values(text, flag, n),
            None => Ok(vec![0.0; n]),
        }
    };
    let (q, qdot, u) = (
        state("--q", &args.q)?,
        state("--qdot", &args.qdot)?,
        state("--u", &args.u)?,
    );
    let report = faultpid::with_dof!(n, N => report::<N>(&config, q, qdot, u), else return Err(unsupported_dof(n)));
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    Ok(())
}

/// The report of the configured robot at `(q, q', u)`.
pub fn report<const N: usize>(
    config: &Config,
    q: Vec<f64>,
    qdot: Vec<f64>,
    u: Vec<f64>,
) -> RobotReport {
    let robot = config.robot::<N>();
    let (qv, qdv, uv) = (
        SVector::<f64, N>::from_column_slice(&q),
        SVector::<f64, N>::from_column_slice(&qdot),
        SVector::<f64, N>::from_column_slice(&u),
    );
    let m = robot.inertia(&qv);
    let g = robot.gravity(&qv);
    let nle = robot.coriolis_force(&qv, &qdv) + g;
    let qddot = robot.forward_dynamics(&qv, &qdv, &uv);
    let description = config.robot_description();
    let (model, joint_details, bodies, gravity, warnings) = match &description {
        RobotDescription::Cylindrical(p) => {
            let kinds = description.joint_kinds();
            let joints = description
                .joint_names()
                .into_iter()
                .zip(kinds)
                .map(|(name, kind)| JointReport {
                    name,
                    joint_type: kind_name(kind).into(),
                    axis: None,
                    lower: None,
                    upper: None,
                    effort: None,
                    velocity: None,
                    damping: 0.0,
                    friction: 0.0,
                })
                .collect();
            let bodies = [(1, None), (2, Some(p.m2)), (3, Some(p.m3))]
                .into_iter()
                .map(|(j, mass)| BodyReport {
                    joint: format!("joint{j}"),
                    links: vec![format!("link{j}")],
                    mass,
                })
                .collect();
            ("cylindrical", joints, bodies, None, Vec::new())
        }
        RobotDescription::Urdf(chain) => {
            let joints = chain
                .joints()
                .into_iter()
                .map(|j| JointReport {
                    name: j.name,
                    joint_type: j.urdf_type,
                    axis: Some(j.axis),
                    lower: j.lower,
                    upper: j.upper,
                    effort: j.effort,
                    velocity: j.velocity,
                    damping: j.damping,
                    friction: j.friction,
                })
                .collect();
            let bodies = chain
                .bodies()
                .into_iter()
                .map(|b| BodyReport {
                    joint: b.joint,
                    links: b.links,
                    mass: Some(b.mass),
                })
                .collect();
            (
                "urdf",
                joints,
                bodies,
                Some(chain.gravity()),
                chain.warnings(),
            )
        }
    };
    RobotReport {
        model: model.into(),
        urdf: config.robot.urdf.clone(),
        dof: N,
        joints: description.joint_names(),
        joint_details,
        bodies,
        gravity,
        warnings,
        q,
        qdot,
        u,
        inertia: (0..N)
            .map(|i| (0..N).map(|j| m[(i, j)]).collect())
            .collect(),
        nle: nle.iter().copied().collect(),
        g: g.iter().copied().collect(),
        qddot: qddot.iter().copied().collect(),
    }
}

fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

fn print_text(r: &RobotReport) {
    match &r.urdf {
        Some(p) => println!("robot: {} ({} joints, URDF)", p.display(), r.dof),
        None => println!(
            "robot: the paper's cylindrical robot ({} joints, closed form)",
            r.dof
        ),
    }
    if let Some(g) = r.gravity {
        println!("gravity: {g:?} m/s²");
    }
    println!("joints (in order):");
    for (i, j) in r.joint_details.iter().enumerate() {
        let range = match (j.lower, j.upper) {
            (Some(l), Some(u)) => format!(" [{l}, {u}]"),
            _ => String::new(),
        };
        let axis = j.axis.map_or(String::new(), |a| format!(" axis {a:?}"));
        let effort = j.effort.map_or(String::new(), |e| format!(" effort ≤ {e}"));
        let velocity = j
            .velocity
            .map_or(String::new(), |v| format!(" velocity ≤ {v}"));
        let damping = if j.damping != 0.0 {
            format!(" damping {}", j.damping)
        } else {
            String::new()
        };
        println!(
            "  {}. {} ({}){axis}{range}{effort}{velocity}{damping}",
            i + 1,
            j.name,
            j.joint_type
        );
    }
    println!("bodies:");
    for b in &r.bodies {
        let mass = b.mass.map_or("-".to_string(), |m| format!("{m} kg"));
        println!("  {} carries {} ({mass})", b.joint, b.links.join(" + "));
    }
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:>12.6}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!("at q = {:?}, q' = {:?}, u = {:?}:", r.q, r.qdot, r.u);
    println!("M(q) =");
    for row in &r.inertia {
        println!("  {}", fmt(row));
    }
    println!("C(q,q')q' + g(q) = {}", fmt(&r.nle));
    println!("g(q)             = {}", fmt(&r.g));
    println!("q''              = {}", fmt(&r.qddot));
}

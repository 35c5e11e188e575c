//! URDF → reduced serial chain, with the semantics of Pinocchio's URDF parser followed by
//! `buildReducedModel`: the base→tip path's movable joints stay, every other joint (fixed,
//! locked, off-chain) is held at its value and its child merged into the body it hangs from.
//!
//! Parsing is urdf-rs's. What urdf-rs gives and how it is read here: a missing `<inertial>` is
//! mass 0 and a zero tensor (a massless link, allowed); a missing `<limit>` is all zeros (read as
//! "no limits"); URDF 1.2's omitted limits are ±∞ (read as none); a missing `<dynamics>` is no
//! damping and no friction; `<mimic>` is kept as data and refused on the chain (see [`load`]);
//! an unknown joint type is an XML error from urdf-rs.

// Small fixed-size numeric kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::ChainSelection;
use super::error::RobotError;
use super::model::{ChainJoint, ChainModel, DEFAULT_GRAVITY, check_inertia, principal_moments};
use super::spatial::{M3, V3};
use crate::robot::JointKind;
use std::collections::{HashMap, HashSet};
use urdf_rs::JointType;

/// A rigid transform `(R, p)`: orientation (row-major) and origin of a frame in another.
#[derive(Debug, Clone, Copy)]
struct Frame {
    r: M3<f64>,
    p: V3<f64>,
}

impl Frame {
    const IDENTITY: Frame = Frame {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };

    /// `self ∘ other`: `other` given in `self`'s frame.
    fn then(&self, o: &Frame) -> Frame {
        let mut r = [[0.0; 3]; 3];
        for (a, row) in r.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| self.r[a][k] * o.r[k][b]).sum();
            }
        }
        let rp = mat_vec(&self.r, &o.p);
        Frame {
            r,
            p: [self.p[0] + rp[0], self.p[1] + rp[1], self.p[2] + rp[2]],
        }
    }

    /// A URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed-axis roll, pitch, yaw).
    fn from_pose(pose: &urdf_rs::Pose) -> Frame {
        let [roll, pitch, yaw] = *pose.rpy;
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        Frame {
            r: [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ],
            p: *pose.xyz,
        }
    }

    /// Rotation by `angle` about the unit `axis` (Rodrigues).
    fn rotation(axis: &V3<f64>, angle: f64) -> Frame {
        let (s, c) = angle.sin_cos();
        let [x, y, z] = *axis;
        let t = 1.0 - c;
        Frame {
            r: [
                [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
                [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
                [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
            ],
            p: [0.0; 3],
        }
    }
}

fn mat_vec(m: &M3<f64>, v: &V3<f64>) -> V3<f64> {
    [0, 1, 2].map(|a| m[a][0] * v[0] + m[a][1] * v[1] + m[a][2] * v[2])
}

/// Accumulated inertia of a merged body about its frame's origin, in its frame.
#[derive(Debug, Clone, Default)]
struct BodyAcc {
    mass: f64,
    /// First moment `Σ m c`.
    h: V3<f64>,
    /// Rotational inertia about the body origin.
    i_o: M3<f64>,
    links: Vec<String>,
}

impl BodyAcc {
    /// Add a link's `<inertial>` with the link frame at `at` in the body frame.
    fn add(&mut self, name: &str, inertial: &urdf_rs::Inertial, at: &Frame) {
        self.links.push(name.to_string());
        let m = inertial.mass.value;
        if m == 0.0 {
            return;
        }
        let f = at.then(&Frame::from_pose(&inertial.origin));
        let t = &inertial.inertia;
        let ic = [
            [t.ixx, t.ixy, t.ixz],
            [t.ixy, t.iyy, t.iyz],
            [t.ixz, t.iyz, t.izz],
        ];
        let c = f.p;
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        for a in 0..3 {
            for b in 0..3 {
                // (R Ic Rᵀ)_ab + m (|c|² δ_ab − c_a c_b)
                let mut rot = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        rot += f.r[a][k] * ic[k][l] * f.r[b][l];
                    }
                }
                let delta = if a == b { cc } else { 0.0 };
                self.i_o[a][b] += rot + m * (delta - c[a] * c[b]);
            }
        }
        for (h, ck) in self.h.iter_mut().zip(c) {
            *h += m * ck;
        }
        self.mass += m;
    }

    /// Mass, centre of mass and the (symmetrised) inertia about the centre of mass.
    fn finish(&self) -> (f64, V3<f64>, M3<f64>) {
        if self.mass == 0.0 {
            return (0.0, [0.0; 3], [[0.0; 3]; 3]);
        }
        let m = self.mass;
        let c = self.h.map(|h| h / m);
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let mut i = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { cc } else { 0.0 };
                i[a][b] = self.i_o[a][b] - m * (delta - c[a] * c[b]);
            }
        }
        for a in 0..3 {
            for b in (a + 1)..3 {
                let s = 0.5 * (i[a][b] + i[b][a]);
                i[a][b] = s;
                i[b][a] = s;
            }
        }
        (m, c, i)
    }
}

fn type_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

fn movable(t: &JointType) -> bool {
    matches!(
        t,
        JointType::Revolute | JointType::Continuous | JointType::Prismatic
    )
}

/// Read a URDF text into a reduced chain.
///
/// Rules (Pinocchio's parser + `buildReducedModel`): the chain is the base→tip link path (default
/// base: the root; default tip: the only leaf below the base); `revolute`, `continuous`,
/// `prismatic` and `fixed` joints are accepted below the base, `floating`, `planar` and
/// `spherical` are refused there. Every movable joint off the path, beyond the tip or named in
/// `selection.locked` is held at its locked value (default 0) and merged. A `<mimic>` joint on
/// the chain is refused; off the chain it is held at `multiplier · value(source) + offset`
/// (refused if its source is a free chain joint).
pub(crate) fn load(
    text: &str,
    origin: &str,
    selection: &ChainSelection,
) -> Result<ChainModel, RobotError> {
    let err = |element: String, message: String| RobotError::new(origin, element, message);
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| err("xml".into(), format!("not a readable URDF: {e}")))?;

    // Links and the tree.
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(err(format!("link `{}`", l.name), "is defined twice".into()));
        }
    }
    let mut joint_index: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_parent = Vec::with_capacity(robot.joints.len());
    let mut joint_child = Vec::with_capacity(robot.joints.len());
    for (k, j) in robot.joints.iter().enumerate() {
        let el = format!("joint `{}`", j.name);
        if joint_index.insert(j.name.as_str(), k).is_some() {
            return Err(err(el, "is defined twice".into()));
        }
        let p = *link_index.get(j.parent.link.as_str()).ok_or_else(|| {
            err(
                el.clone(),
                format!("parent link `{}` is not defined", j.parent.link),
            )
        })?;
        let c = *link_index.get(j.child.link.as_str()).ok_or_else(|| {
            err(
                el.clone(),
                format!("child link `{}` is not defined", j.child.link),
            )
        })?;
        if let Some(other) = parent_joint[c] {
            return Err(err(
                format!("link `{}`", j.child.link),
                format!(
                    "is the child of two joints (`{}` and `{}`)",
                    robot.joints[other].name, j.name
                ),
            ));
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
        joint_parent.push(p);
        joint_child.push(c);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&l| robot.links[l].name.as_str())
            .collect();
        return Err(err(
            "robot".into(),
            if roots.is_empty() {
                "has no root link (no links, or the joints form a cycle)".into()
            } else {
                format!("is not one tree: several root links ({})", names.join(", "))
            },
        ));
    }

    for name in selection.locked.keys() {
        if !joint_index.contains_key(name.as_str()) {
            return Err(err(
                format!("locked joint `{name}`"),
                "no joint of that name in the URDF".into(),
            ));
        }
    }

    // Base, its subtree, the tip and the path.
    let base = match &selection.base {
        Some(b) => *link_index.get(b.as_str()).ok_or_else(|| {
            err(
                format!("base link `{b}`"),
                "no link of that name in the URDF".into(),
            )
        })?,
        None => roots[0],
    };
    let mut subtree = Vec::new(); // links below base (DFS preorder), base first
    let mut in_subtree = vec![false; robot.links.len()];
    let mut stack = vec![base];
    while let Some(l) = stack.pop() {
        in_subtree[l] = true;
        subtree.push(l);
        for &j in children[l].iter().rev() {
            stack.push(joint_child[j]);
        }
    }
    let tip = match &selection.tip {
        Some(t) => {
            let t_idx = *link_index.get(t.as_str()).ok_or_else(|| {
                err(
                    format!("tip link `{t}`"),
                    "no link of that name in the URDF".into(),
                )
            })?;
            if !in_subtree[t_idx] {
                return Err(err(
                    format!("tip link `{t}`"),
                    format!("is not below the base link `{}`", robot.links[base].name),
                ));
            }
            t_idx
        }
        None => {
            let mut leaves: Vec<usize> = subtree
                .iter()
                .copied()
                .filter(|&l| children[l].is_empty())
                .collect();
            leaves.sort_unstable(); // in the file's order
            if leaves.len() > 1 {
                let names: Vec<&str> = leaves
                    .iter()
                    .map(|&l| robot.links[l].name.as_str())
                    .collect();
                return Err(err(
                    "tip".into(),
                    format!(
                        "the tree below the base link `{}` has several leaves ({}); choose one \
                         as the tip",
                        robot.links[base].name,
                        names.join(", ")
                    ),
                ));
            }
            leaves[0]
        }
    };
    let mut path = Vec::new(); // joints base → tip
    let mut l = tip;
    while l != base {
        let j = parent_joint[l].expect("a link below the base has a parent joint");
        path.push(j);
        l = joint_parent[j];
    }
    path.reverse();
    let on_path: HashSet<usize> = path.iter().copied().collect();
    let is_active = |j: usize| {
        on_path.contains(&j)
            && movable(&robot.joints[j].joint_type)
            && robot.joints[j].mimic.is_none()
            && !selection.locked.contains_key(&robot.joints[j].name)
    };

    // Check every joint and link below the base.
    let mut locked_value: HashMap<usize, f64> = HashMap::new();
    let mut warnings = Vec::new();
    let mut triangle = Vec::new();
    for &l in &subtree {
        let link = &robot.links[l];
        check_link(link).map_err(|m| err(format!("link `{}`", link.name), m))?;
        let t = &link.inertial.inertia;
        if link.inertial.mass.value > 0.0 {
            let e = principal_moments(&[
                [t.ixx, t.ixy, t.ixz],
                [t.ixy, t.iyy, t.iyz],
                [t.ixz, t.iyz, t.izz],
            ]);
            if e[0] + e[1] < e[2] * (1.0 - 1e-9) {
                triangle.push(link.name.clone());
            }
        }
        for &j in &children[l] {
            let joint = &robot.joints[j];
            let el = format!("joint `{}`", joint.name);
            if !movable(&joint.joint_type) && joint.joint_type != JointType::Fixed {
                return Err(err(
                    el,
                    format!(
                        "type `{}` is not supported (only revolute, continuous, prismatic and \
                         fixed joints)",
                        type_name(&joint.joint_type)
                    ),
                ));
            }
            check_joint(joint).map_err(|m| err(el.clone(), m))?;
            if joint.mimic.is_some()
                && on_path.contains(&j)
                && !selection.locked.contains_key(&joint.name)
                && movable(&joint.joint_type)
            {
                return Err(err(
                    el,
                    "has <mimic>: coupled joints are not supported on the chain (lock it or \
                     choose another tip)"
                        .into(),
                ));
            }
        }
    }
    // Locked values (off-chain joints at 0 unless given; mimic joints follow their source).
    for &l in &subtree {
        for &j in &children[l] {
            let joint = &robot.joints[j];
            if !movable(&joint.joint_type) || is_active(j) {
                continue;
            }
            let value = if let Some(v) = selection.locked.get(&joint.name) {
                *v
            } else if let Some(mimic) = &joint.mimic {
                let src = *joint_index.get(mimic.joint.as_str()).ok_or_else(|| {
                    err(
                        format!("joint `{}`", joint.name),
                        format!("<mimic> names an unknown joint `{}`", mimic.joint),
                    )
                })?;
                if is_active(src) {
                    return Err(err(
                        format!("joint `{}`", joint.name),
                        format!(
                            "has <mimic> of the chain joint `{}`: coupled joints are not \
                             supported",
                            mimic.joint
                        ),
                    ));
                }
                let src_value = selection
                    .locked
                    .get(&robot.joints[src].name)
                    .copied()
                    .unwrap_or(0.0);
                mimic.multiplier.unwrap_or(1.0) * src_value + mimic.offset.unwrap_or(0.0)
            } else {
                0.0
            };
            if !value.is_finite() {
                return Err(err(
                    format!("locked joint `{}`", joint.name),
                    format!("locked value {value} is not finite"),
                ));
            }
            locked_value.insert(j, value);
        }
    }
    if !triangle.is_empty() {
        warnings.push(format!(
            "links {} have principal moments of inertia that violate the triangle inequality \
             (I1 + I2 ≥ I3); physically impossible, accepted as given",
            triangle.join(", ")
        ));
    }

    // Merge: walk the subtree, carrying each link's frame in its body's frame.
    let active: Vec<usize> = path.iter().copied().filter(|&j| is_active(j)).collect();
    if active.is_empty() {
        return Err(err(
            "chain".into(),
            format!(
                "no movable joint between the base link `{}` and the tip link `{}`",
                robot.links[base].name, robot.links[tip].name
            ),
        ));
    }
    let chain_pos: HashMap<usize, usize> =
        active.iter().enumerate().map(|(k, &j)| (j, k)).collect();
    let mut bodies: Vec<BodyAcc> = vec![BodyAcc::default(); active.len() + 1]; // 0 = base
    let mut placements = vec![Frame::IDENTITY; active.len()];
    let mut stack: Vec<(usize, usize, Frame)> = vec![(base, 0, Frame::IDENTITY)];
    while let Some((l, body, at)) = stack.pop() {
        bodies[body].add(&robot.links[l].name, &robot.links[l].inertial, &at);
        for &j in children[l].iter().rev() {
            let joint = &robot.joints[j];
            let through = at.then(&Frame::from_pose(&joint.origin));
            if let Some(&k) = chain_pos.get(&j) {
                placements[k] = through;
                stack.push((joint_child[j], k + 1, Frame::IDENTITY));
            } else {
                let motion = match (&joint.joint_type, locked_value.get(&j)) {
                    (JointType::Revolute | JointType::Continuous, Some(&v)) => {
                        Frame::rotation(&unit_axis(joint), v)
                    }
                    (JointType::Prismatic, Some(&v)) => {
                        let a = unit_axis(joint);
                        Frame {
                            r: Frame::IDENTITY.r,
                            p: a.map(|x| x * v),
                        }
                    }
                    _ => Frame::IDENTITY,
                };
                stack.push((joint_child[j], body, through.then(&motion)));
            }
        }
    }

    let mut friction = Vec::new();
    let joints: Vec<ChainJoint> = active
        .iter()
        .enumerate()
        .map(|(k, &j)| {
            let joint = &robot.joints[j];
            let (mass, com, inertia) = bodies[k + 1].finish();
            let (damping, fric) = joint
                .dynamics
                .as_ref()
                .map_or((0.0, 0.0), |d| (d.damping, d.friction));
            if fric != 0.0 {
                friction.push(joint.name.clone());
            }
            let lim = &joint.limit;
            let has_limit = *lim != urdf_rs::JointLimit::default();
            let finite = |x: f64| (has_limit && x.is_finite()).then_some(x);
            let continuous = joint.joint_type == JointType::Continuous;
            ChainJoint {
                name: joint.name.clone(),
                kind: if joint.joint_type == JointType::Prismatic {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                },
                urdf_type: type_name(&joint.joint_type).into(),
                axis: unit_axis(joint),
                rotation: placements[k].r,
                translation: placements[k].p,
                mass,
                com,
                inertia,
                lower: if continuous { None } else { finite(lim.lower) },
                upper: if continuous { None } else { finite(lim.upper) },
                effort: finite(lim.effort),
                velocity: finite(lim.velocity),
                damping,
                friction: fric,
                links: bodies[k + 1].links.clone(),
            }
        })
        .collect();
    if !friction.is_empty() {
        let (word, verb) = if friction.len() == 1 {
            ("joint", "has")
        } else {
            ("joints", "have")
        };
        warnings.push(format!(
            "{word} {} {verb} <dynamics friction> (Coulomb); it is ignored",
            friction.join(", ")
        ));
    }
    let model = ChainModel {
        source: origin.to_string(),
        base: robot.links[base].name.clone(),
        tip: robot.links[tip].name.clone(),
        gravity: DEFAULT_GRAVITY,
        joints,
        base_links: bodies[0].links.clone(),
        warnings,
    };
    model.validate()?;
    Ok(model)
}

/// The joint's `<axis>`, normalised (checked non-zero by [`check_joint`]).
fn unit_axis(joint: &urdf_rs::Joint) -> V3<f64> {
    let a = *joint.axis.xyz;
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    a.map(|x| x / n)
}

/// A link's `<inertial>`: finite numbers, mass ≥ 0, PD inertia for a massive link, zero inertia
/// for a massless one.
fn check_link(link: &urdf_rs::Link) -> Result<(), String> {
    let i = &link.inertial;
    let t = &i.inertia;
    let scalars = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let numbers = i
        .origin
        .xyz
        .iter()
        .chain(i.origin.rpy.iter())
        .chain(scalars.iter());
    for x in numbers {
        if !x.is_finite() {
            return Err(format!("<inertial> has a non-finite number ({x})"));
        }
    }
    check_inertia(
        i.mass.value,
        &[
            [t.ixx, t.ixy, t.ixz],
            [t.ixy, t.iyy, t.iyz],
            [t.ixz, t.iyz, t.izz],
        ],
    )
}

/// A joint's numbers: finite origin, finite non-zero axis (movable joints), finite and
/// non-negative damping/friction, limits not NaN.
fn check_joint(joint: &urdf_rs::Joint) -> Result<(), String> {
    for x in joint.origin.xyz.iter().chain(joint.origin.rpy.iter()) {
        if !x.is_finite() {
            return Err(format!("<origin> has a non-finite number ({x})"));
        }
    }
    if movable(&joint.joint_type) {
        let a = *joint.axis.xyz;
        if a.iter().any(|x| !x.is_finite()) {
            return Err("<axis> has a non-finite number".into());
        }
        if a.iter().all(|&x| x == 0.0) {
            return Err("<axis> is the zero vector".into());
        }
    }
    if let Some(d) = &joint.dynamics {
        if !(d.damping.is_finite() && d.damping >= 0.0) {
            return Err(format!(
                "<dynamics damping> must be finite and ≥ 0, got {}",
                d.damping
            ));
        }
        if !(d.friction.is_finite() && d.friction >= 0.0) {
            return Err(format!(
                "<dynamics friction> must be finite and ≥ 0, got {}",
                d.friction
            ));
        }
    }
    let l = &joint.limit;
    if [l.lower, l.upper, l.effort, l.velocity]
        .iter()
        .any(|x| x.is_nan())
    {
        return Err("<limit> has a NaN".into());
    }
    Ok(())
}

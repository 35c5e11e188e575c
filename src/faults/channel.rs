//! Where a fault enters the loop: the channel matrices Fp, Fv, Fa and the signal vector φ.

use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::fmt;

/// The fault signal at one instant, columns `[φp, φv, φa]` (so the flat vector is `[φp; φv; φa]`).
pub type FaultVector<D, const N: usize> = SMatrix<D, N, 3>;

/// The three fault groups: position sensor, velocity sensor, actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ChannelGroup {
    /// Position sensor faults φp, entering as `q̄ = q + Fp·φp`.
    Position,
    /// Velocity sensor faults φv, entering as `q̄' = q' + Fv·φv`.
    Velocity,
    /// Actuator faults φa, entering as `u_applied = u + Fa·φa` (the paper's proposed extension).
    Actuator,
}

impl ChannelGroup {
    /// All groups in the order of the flat fault vector.
    pub const ALL: [ChannelGroup; 3] = [
        ChannelGroup::Position,
        ChannelGroup::Velocity,
        ChannelGroup::Actuator,
    ];

    /// Column of the group in a [`FaultVector`].
    pub fn column(self) -> usize {
        match self {
            ChannelGroup::Position => 0,
            ChannelGroup::Velocity => 1,
            ChannelGroup::Actuator => 2,
        }
    }

    /// One-letter tag used in channel names (`p`, `v`, `a`).
    pub fn letter(self) -> char {
        match self {
            ChannelGroup::Position => 'p',
            ChannelGroup::Velocity => 'v',
            ChannelGroup::Actuator => 'a',
        }
    }
}

/// One scalar fault signal: a group and a 0-based joint index.
///
/// Written `p1`…`p3`, `v1`…`v3`, `a1`…`a3` in configs and on the command line, and
/// `phi_p[1]`…`phi_a[3]` in CSV files (the plant FMU's input names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Channel {
    /// Which fault group.
    pub group: ChannelGroup,
    /// 0-based joint index.
    pub joint: usize,
}

impl Channel {
    /// Parse the short form `p1`, `v3`, `a2` (1-based joint) for a robot with `dof` joints.
    pub fn parse_short(text: &str, dof: usize) -> Result<Channel, String> {
        let mut chars = text.chars();
        let group = match chars.next() {
            Some('p') => ChannelGroup::Position,
            Some('v') => ChannelGroup::Velocity,
            Some('a') => ChannelGroup::Actuator,
            _ => {
                return Err(format!(
                    "channel `{text}` must be p, v or a followed by a joint number (e.g. p1)"
                ));
            }
        };
        let joint: usize = chars
            .as_str()
            .parse()
            .map_err(|_| format!("channel `{text}` must end in a joint number 1..{dof}"))?;
        if joint == 0 || joint > dof {
            return Err(format!("channel `{text}`: joint must be in 1..{dof}"));
        }
        Ok(Channel {
            group,
            joint: joint - 1,
        })
    }

    /// The CSV / FMU variable name, e.g. `phi_p[1]`.
    pub fn csv_name(self) -> String {
        format!("phi_{}[{}]", self.group.letter(), self.joint + 1)
    }

    /// Parse a CSV / FMU variable name such as `phi_v[2]`.
    pub fn parse_csv_name(name: &str, dof: usize) -> Option<Channel> {
        let rest = name.strip_prefix("phi_")?;
        let (letter, index) = rest.split_once('[')?;
        let index = index.strip_suffix(']')?;
        let short = format!("{letter}{index}");
        if letter.len() != 1 {
            return None;
        }
        Channel::parse_short(&short, dof).ok()
    }

    /// Every channel of an `n`-joint robot in flat-vector order.
    pub fn all(n: usize) -> impl Iterator<Item = Channel> {
        ChannelGroup::ALL
            .into_iter()
            .flat_map(move |group| (0..n).map(move |joint| Channel { group, joint }))
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.group.letter(), self.joint + 1)
    }
}

/// A channel matrix with its structure recognised once, so the common cases (`I`, `0`, diagonal)
/// cost nothing per evaluation — which matters most for dual numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ChannelMap<const N: usize> {
    Zero,
    Identity,
    Diagonal(SVector<f64, N>),
    General(SMatrix<f64, N, N>),
}

impl<const N: usize> ChannelMap<N> {
    fn of(m: &SMatrix<f64, N, N>) -> Self {
        let off_diagonal_zero = (0..N).all(|i| (0..N).all(|j| i == j || m[(i, j)] == 0.0));
        if m.iter().all(|&v| v == 0.0) {
            ChannelMap::Zero
        } else if *m == SMatrix::<f64, N, N>::identity() {
            ChannelMap::Identity
        } else if off_diagonal_zero {
            ChannelMap::Diagonal(m.diagonal())
        } else {
            ChannelMap::General(*m)
        }
    }

    #[inline(always)]
    fn apply<D: Real>(&self, x: SVector<D, N>) -> SVector<D, N> {
        match self {
            ChannelMap::Zero => SVector::zeros(),
            ChannelMap::Identity => x,
            ChannelMap::Diagonal(d) => SVector::from_fn(|i, _| x[i] * d[i]),
            ChannelMap::General(m) => mat_vec(m, &x),
        }
    }
}

/// The channel matrices `Fp`, `Fv`, `Fa` (SPEC §2; defaults `I`, `I`, `0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultChannels<const N: usize> {
    fp: SMatrix<f64, N, N>,
    fv: SMatrix<f64, N, N>,
    fa: SMatrix<f64, N, N>,
    maps: [ChannelMap<N>; 3],
}

impl<const N: usize> Default for FaultChannels<N> {
    fn default() -> Self {
        FaultChannels::new(SMatrix::identity(), SMatrix::identity(), SMatrix::zeros())
    }
}

impl<const N: usize> FaultChannels<N> {
    /// Channels from the three matrices.
    pub fn new(fp: SMatrix<f64, N, N>, fv: SMatrix<f64, N, N>, fa: SMatrix<f64, N, N>) -> Self {
        FaultChannels {
            fp,
            fv,
            fa,
            maps: [
                ChannelMap::of(&fp),
                ChannelMap::of(&fv),
                ChannelMap::of(&fa),
            ],
        }
    }

    /// The channel matrix of a group.
    pub fn matrix(&self, group: ChannelGroup) -> &SMatrix<f64, N, N> {
        match group {
            ChannelGroup::Position => &self.fp,
            ChannelGroup::Velocity => &self.fv,
            ChannelGroup::Actuator => &self.fa,
        }
    }

    /// Whether the actuator channel is active (`Fa ≠ 0`).
    pub fn has_actuator_faults(&self) -> bool {
        self.maps[2] != ChannelMap::Zero
    }

    /// Sensor reading of the position, `q̄ = q + Fp·φp`.
    #[inline(always)]
    pub fn measured_position<D: Real>(
        &self,
        q: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> SVector<D, N> {
        q + self.maps[0].apply(phi.column(0).into_owned())
    }

    /// Sensor reading of the velocity, `q̄' = q' + Fv·φv`.
    #[inline(always)]
    pub fn measured_velocity<D: Real>(
        &self,
        qdot: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> SVector<D, N> {
        qdot + self.maps[1].apply(phi.column(1).into_owned())
    }

    /// The actuator fault force `Fa·φa`.
    #[inline(always)]
    pub fn actuator_fault<D: Real>(&self, phi: &FaultVector<D, N>) -> SVector<D, N> {
        self.maps[2].apply(phi.column(2).into_owned())
    }
}

/// `A·x` for a constant `f64` matrix and a generic vector (skips exact zeros).
#[inline(always)]
pub fn mat_vec<D: Real, const N: usize>(
    a: &SMatrix<f64, N, N>,
    x: &SVector<D, N>,
) -> SVector<D, N> {
    SVector::<D, N>::from_fn(|i, _| {
        let mut acc = D::zero();
        for j in 0..N {
            let aij = a[(i, j)];
            if aij != 0.0 {
                acc += x[j] * aij;
            }
        }
        acc
    })
}
